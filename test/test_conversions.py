"""Tests of aerobee_sim.interface.conversions (core NED/FRD <-> ROS ENU/FLU) on hand-made cases.

The expected values are worked out by hand in each test from the frame definitions (REP 103:
ENU world, FLU body; core: NED world, FRD body) and the thesis' 3-2-1 quaternion (eq 2.14).
"""
import math
import random
from types import SimpleNamespace

import pytest

from aerobee_sim.interface import conversions as cv

G = 9.80665
DEG = math.pi / 180.0


def quat_from_euler_321(roll, pitch, yaw):
    """Thesis eq 2.14, written out independently of the code under test."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (cy * cp * cr + sy * sp * sr,
            cy * cp * sr - sy * sp * cr,
            cy * sp * cr + sy * cp * sr,
            sy * cp * cr - cy * sp * sr)


def dcm_from_quat(q):
    """Rotation matrix of a unit scalar-first quaternion (textbook form), rows = a-frame axes."""
    w, x, y, z = q
    return ((1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
            (2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
            (2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)))


def matvec(m, v):
    return tuple(sum(m[i][j] * v[j] for j in range(3)) for i in range(3))


def transpose(m):
    return tuple(tuple(m[j][i] for j in range(3)) for i in range(3))


def assert_vec(actual, expected, tol=1e-12):
    assert len(actual) == len(expected)
    for a, e in zip(actual, expected):
        assert a == pytest.approx(e, abs=tol), (actual, expected)


def ros_rotate(q_xyzw, v):
    x, y, z, w = q_xyzw
    return matvec(dcm_from_quat((w, x, y, z)), v)


def test_ned_to_enu_hand_case_swaps_and_negates():
    assert cv.ned_to_enu((1.0, 2.0, 3.0)) == (2.0, 1.0, -3.0)
    assert cv.enu_to_ned((2.0, 1.0, -3.0)) == (1.0, 2.0, 3.0)


def test_frd_to_flu_hand_case_negates_y_and_z():
    assert cv.frd_to_flu((1.0, 2.0, 3.0)) == (1.0, -2.0, -3.0)
    assert cv.flu_to_frd((1.0, -2.0, -3.0)) == (1.0, 2.0, 3.0)


def test_vector_round_trip_random_returns_input():
    rng = random.Random(1)
    for _ in range(100):
        v = tuple(rng.uniform(-1e4, 1e4) for _ in range(3))
        assert_vec(cv.enu_to_ned(cv.ned_to_enu(v)), v, 0.0)
        assert_vec(cv.flu_to_frd(cv.frd_to_flu(v)), v, 0.0)


def test_q_enu_from_flu_elevation88_north_nose_axis_is_up_and_north():
    # Nose 88 deg above the northern horizon: pitch 88 deg, yaw 0, roll 0 in the core.
    q_core = quat_from_euler_321(0.0, 88.0 * DEG, 0.0)
    q_ros = cv.q_enu_from_flu_xyzw(q_core)
    assert_vec(ros_rotate(q_ros, (1.0, 0.0, 0.0)), (0.0, math.cos(88 * DEG), math.sin(88 * DEG)))
    # Zero roll keeps FRD y pointing east, so FLU y (left) points west.
    assert_vec(ros_rotate(q_ros, (0.0, 1.0, 0.0)), (-1.0, 0.0, 0.0))


def test_q_enu_from_flu_elevation88_east_nose_axis_is_up_and_east():
    q_core = quat_from_euler_321(0.0, 88.0 * DEG, 90.0 * DEG)
    q_ros = cv.q_enu_from_flu_xyzw(q_core)
    assert_vec(ros_rotate(q_ros, (1.0, 0.0, 0.0)), (math.cos(88 * DEG), 0.0, math.sin(88 * DEG)))


def test_q_enu_from_flu_level_north_is_yaw_plus_90_about_up():
    # FRD aligned with NED (nose north, level): in ROS that is heading north = +90 deg about z_up.
    q_ros = cv.q_enu_from_flu_xyzw((1.0, 0.0, 0.0, 0.0))
    s = math.sqrt(0.5)
    expected = (0.0, 0.0, s, s)
    sign = 1.0 if q_ros[3] > 0 else -1.0
    assert_vec(tuple(sign * c for c in q_ros), expected)


def test_q_enu_from_flu_random_attitude_has_unit_norm():
    rng = random.Random(2)
    for _ in range(200):
        q = quat_from_euler_321(rng.uniform(-math.pi, math.pi), rng.uniform(-1.5, 1.5),
                                rng.uniform(-math.pi, math.pi))
        q_ros = cv.q_enu_from_flu_xyzw(q)
        assert math.sqrt(sum(c * c for c in q_ros)) == pytest.approx(1.0, abs=1e-14)


def test_q_enu_from_flu_random_agrees_with_vector_conversions():
    # For any body vector: rotating its FLU components with q_enu_from_flu must equal converting
    # its NED components (rotated with the core quaternion) to ENU.
    rng = random.Random(3)
    for _ in range(200):
        q = quat_from_euler_321(rng.uniform(-math.pi, math.pi), rng.uniform(-1.5, 1.5),
                                rng.uniform(-math.pi, math.pi))
        v_frd = tuple(rng.uniform(-10, 10) for _ in range(3))
        via_ros = ros_rotate(cv.q_enu_from_flu_xyzw(q), cv.frd_to_flu(v_frd))
        via_core = cv.ned_to_enu(matvec(dcm_from_quat(q), v_frd))
        assert_vec(via_ros, via_core, 1e-11)
        assert_vec(cv.quat_rotate(q, v_frd), matvec(dcm_from_quat(q), v_frd), 1e-11)


def test_quaternion_round_trip_random_returns_same_rotation():
    rng = random.Random(4)
    for _ in range(200):
        q = quat_from_euler_321(rng.uniform(-math.pi, math.pi), rng.uniform(-1.5, 1.5),
                                rng.uniform(-math.pi, math.pi))
        back = cv.q_ned_from_frd_wxyz(cv.q_enu_from_flu_xyzw(q))
        # q and -q are the same rotation.
        dot = sum(a * b for a, b in zip(q, back))
        assert abs(dot) == pytest.approx(1.0, abs=1e-12)


def test_euler_321_from_quat_random_recovers_angles():
    rng = random.Random(5)
    for _ in range(200):
        angles = (rng.uniform(-3.1, 3.1), rng.uniform(-1.5, 1.5), rng.uniform(-3.1, 3.1))
        assert_vec(cv.euler_321_from_quat(quat_from_euler_321(*angles)), angles, 1e-9)


def test_imu_on_tower_elevation88_reads_plus_g_along_flu_x():
    # At rest the accelerometer reads minus gravity: (0, 0, -g) in NED (pointing up).
    q_core = quat_from_euler_321(0.0, 88.0 * DEG, 0.0)
    f_frd = matvec(transpose(dcm_from_quat(q_core)), (0.0, 0.0, -G))
    f_flu = cv.frd_to_flu(f_frd)
    # Hand calculation: the nose axis is 2 deg from vertical; FLU z is tilted 2 deg the other way.
    assert_vec(f_flu, (G * math.sin(88 * DEG), 0.0, G * math.cos(88 * DEG)), 1e-12)
    assert f_flu[0] == pytest.approx(G, rel=0.01)
    # And in ENU the same reading is straight up.
    assert_vec(ros_rotate(cv.q_enu_from_flu_xyzw(q_core), f_flu), (0.0, 0.0, G), 1e-12)


def test_ros_kinematics_from_snapshot_then_back_returns_core_state():
    q_core = quat_from_euler_321(0.3, 1.2, -0.4)
    snap = SimpleNamespace(position_ned_m=(100.0, -20.0, -5000.0),
                           velocity_ned_m_s=(10.0, 2.0, -900.0),
                           q_ned_from_body=q_core, v_body_m_s=(900.0, 1.0, -3.0),
                           omega_body_rad_s=(6.28, 0.01, -0.02),
                           specific_force_body_m_s2=(30.0, 0.1, 0.2))
    ros = cv.ros_kinematics_from_snapshot(snap)
    assert ros.position_enu_m == (-20.0, 100.0, 5000.0)
    assert ros.velocity_enu_m_s == (2.0, 10.0, 900.0)
    assert ros.v_flu_m_s == (900.0, -1.0, 3.0)
    assert ros.omega_flu_rad_s == (6.28, -0.01, 0.02)
    assert ros.specific_force_flu_m_s2 == (30.0, -0.1, -0.2)
    core = cv.core_kinematics_from_ros(ros.position_enu_m, ros.q_enu_from_flu_xyzw, ros.v_flu_m_s,
                                       ros.omega_flu_rad_s)
    assert core.position_ned_m == snap.position_ned_m
    assert core.v_body_m_s == snap.v_body_m_s
    assert core.omega_body_rad_s == snap.omega_body_rad_s
    assert_vec(core.euler_rad, (0.3, 1.2, -0.4), 1e-9)
    assert abs(sum(a * b for a, b in zip(core.q_ned_from_body, q_core))) == pytest.approx(1.0)


def test_quat_normalize_zero_raises_value_error():
    with pytest.raises(ValueError, match='no direction'):
        cv.quat_normalize((0.0, 0.0, 0.0, 0.0))


def test_kelvin_to_celsius_standard_sea_level_is_15():
    assert cv.kelvin_to_celsius(288.15) == pytest.approx(15.0, abs=1e-12)

"""Core (NED / FRD) <-> ROS (ENU / FLU) conversions: the ONE place where the frames change.

Pure math, no ROS import, so the core tests and the recorder can use it.

Frames
------
* core world: NED local level at the launch site; ROS world (REP 103/105 ``odom``): ENU there.
  A vector (n, e, d) in NED is (e, n, -d) in ENU.
* core body: FRD at the CG (x along the rocket axis toward the nose); ROS body (``base_link``): FLU.
  A vector (x, y, z) in FRD is (x, -y, -z) in FLU.
* orientation: q_enu_from_flu = q_enu_from_ned * q_ned_from_frd * q_frd_from_flu
  (Hamilton product; ``q_a_from_b`` rotates components in b into components in a).
* quaternion storage: the core (thesis) is scalar-first (w, x, y, z); ROS messages are (x, y, z, w).

Both fixed rotations are half turns, so each is its own inverse: q_enu_from_ned = q_ned_from_enu =
(0, 1/sqrt2, 1/sqrt2, 0) (half turn about the horizontal axis between north and east) and
q_frd_from_flu = q_flu_from_frd = (0, 1, 0, 0) (half turn about x).

References: REP 103 (Standard Units of Measure and Coordinate Conventions), REP 105 (Coordinate
Frames for Mobile Platforms), REP 145 (Conventions for IMU Sensor Drivers); thesis eq 2.12-2.14
(scalar-first Hamilton quaternions; eq 2.14 gives the quaternion of 3-2-1 Euler angles, whose
inverse is ``euler_321_from_quat``).

Functions work on plain tuples of floats (faster than numpy for 3- and 4-vectors at 100 Hz).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

from aerobee_sim.dynamics import quaternion

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]

_HALF_SQRT2 = math.sqrt(0.5)

#: q_enu_from_ned (= q_ned_from_enu), scalar first (w, x, y, z).
Q_ENU_FROM_NED: Quat = (0.0, _HALF_SQRT2, _HALF_SQRT2, 0.0)
#: q_frd_from_flu (= q_flu_from_frd), scalar first (w, x, y, z).
Q_FRD_FROM_FLU: Quat = (0.0, 1.0, 0.0, 0.0)


# --- vectors --------------------------------------------------------------------------------------
def ned_to_enu(v_ned: Sequence[float]) -> Vec3:
    """NED components (n, e, d) -> ENU components (e, n, -d) (REP 103)."""
    return (float(v_ned[1]), float(v_ned[0]), -float(v_ned[2]))


def enu_to_ned(v_enu: Sequence[float]) -> Vec3:
    """ENU components (e, n, u) -> NED components (n, e, -u); the inverse of ``ned_to_enu``."""
    return (float(v_enu[1]), float(v_enu[0]), -float(v_enu[2]))


def frd_to_flu(v_frd: Sequence[float]) -> Vec3:
    """Body FRD components (x, y, z) -> FLU components (x, -y, -z) (REP 103)."""
    return (float(v_frd[0]), -float(v_frd[1]), -float(v_frd[2]))


def flu_to_frd(v_flu: Sequence[float]) -> Vec3:
    """Body FLU components -> FRD components; the inverse of ``frd_to_flu``."""
    return (float(v_flu[0]), -float(v_flu[1]), -float(v_flu[2]))


# --- quaternions (scalar first unless named *_xyzw) -----------------------------------------------
# The quaternion algebra is the core's (thesis eq 2.12-2.13); only the ROS-side helpers live here.
quat_multiply = quaternion.multiply
quat_rotate = quaternion.rotate
quat_conjugate = quaternion.conjugate


def quat_normalize(q: Sequence[float]) -> Quat:
    """Unit quaternion with the same rotation; the sign is kept so series stay continuous.

    Raises
    ------
    ValueError
        If the norm is zero or not finite.
    """
    w, x, y, z = q
    fw, fx, fy, fz = float(w), float(x), float(y), float(z)
    norm = math.sqrt(fw * fw + fx * fx + fy * fy + fz * fz)
    if not math.isfinite(norm) or norm == 0.0:
        raise ValueError(f'quaternion {tuple(q)} has no direction (norm {norm})')
    return (w / norm, x / norm, y / norm, z / norm)


def wxyz_to_xyzw(q: Sequence[float]) -> Quat:
    """Scalar-first (core) -> scalar-last (ROS message order)."""
    return (float(q[1]), float(q[2]), float(q[3]), float(q[0]))


def xyzw_to_wxyz(q: Sequence[float]) -> Quat:
    """Scalar-last (ROS message order) -> scalar-first (core)."""
    return (float(q[3]), float(q[0]), float(q[1]), float(q[2]))


def q_enu_from_flu(q_ned_from_frd: Sequence[float]) -> Quat:
    """Core attitude -> ROS attitude, both scalar first.

    q_enu_from_flu = q_enu_from_ned * q_ned_from_frd * q_frd_from_flu, normalised.
    """
    return quat_normalize(quat_multiply(quat_multiply(Q_ENU_FROM_NED, q_ned_from_frd),
                                        Q_FRD_FROM_FLU))


def q_ned_from_frd(q_enu_from_flu_wxyz: Sequence[float]) -> Quat:
    """ROS attitude -> core attitude, both scalar first (the inverse of ``q_enu_from_flu``).

    q_ned_from_frd = q_ned_from_enu * q_enu_from_flu * q_flu_from_frd (both fixed rotations are
    their own inverses).
    """
    return quat_normalize(quat_multiply(quat_multiply(Q_ENU_FROM_NED, q_enu_from_flu_wxyz),
                                        Q_FRD_FROM_FLU))


def q_enu_from_flu_xyzw(q_ned_from_frd_wxyz: Sequence[float]) -> Quat:
    """Core attitude (w, x, y, z) -> ROS message quaternion (x, y, z, w) of q_enu_from_flu."""
    return wxyz_to_xyzw(q_enu_from_flu(q_ned_from_frd_wxyz))


def q_ned_from_frd_wxyz(q_enu_from_flu_xyzw_: Sequence[float]) -> Quat:
    """ROS message quaternion (x, y, z, w) of q_enu_from_flu -> core q_ned_from_frd (w, x, y, z)."""
    return q_ned_from_frd(xyzw_to_wxyz(q_enu_from_flu_xyzw_))


def q_ecef_from_enu(q_ecef_from_ned: Sequence[float]) -> Quat:
    """Attitude of a site's ENU axes in ECEF from that of its NED axes, both scalar first:
    q_ecef_from_enu = q_ecef_from_ned * q_ned_from_enu (REP 105's earth -> odom rotation)."""
    return quat_normalize(quat_multiply(q_ecef_from_ned, Q_ENU_FROM_NED))


def euler_321_from_quat(q_ned_from_frd_wxyz: Sequence[float]) -> Vec3:
    """Roll, pitch, yaw [rad] (3-2-1 sequence from NED to FRD) of a core attitude quaternion.

    The inverse of thesis eq 2.14 (q = q_z(yaw) q_y(pitch) q_x(roll)); the pitch argument is
    clipped to [-1, 1] so rounding at +-90 deg does not produce NaN.
    """
    w, x, y, z = quat_normalize(q_ned_from_frd_wxyz)
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - x * z))))
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return (roll, pitch, yaw)


# --- whole states ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class RosKinematics:
    """A core state in ROS frames (all SI).

    Attributes
    ----------
    position_enu_m : CG position in the launch-site ENU world frame.
    velocity_enu_m_s : CG velocity relative to the world (= air, no wind), ENU components.
    q_enu_from_flu_xyzw : attitude, ROS message order (x, y, z, w).
    v_flu_m_s : the same velocity in body FLU components (Odometry twist, child frame).
    omega_flu_rad_s : inertial angular velocity of the body, FLU components.
    specific_force_flu_m_s2 : accelerometer reading at the CG, FLU (REP 145).
    """

    position_enu_m: Vec3
    velocity_enu_m_s: Vec3
    q_enu_from_flu_xyzw: Quat
    v_flu_m_s: Vec3
    omega_flu_rad_s: Vec3
    specific_force_flu_m_s2: Vec3


def ros_kinematics_from_snapshot(snapshot: Any) -> RosKinematics:
    """Convert the kinematic fields of a core ``Snapshot`` (NED/FRD) to ROS frames (ENU/FLU)."""
    return RosKinematics(
        position_enu_m=ned_to_enu(snapshot.position_ned_m),
        velocity_enu_m_s=ned_to_enu(snapshot.velocity_ned_m_s),
        q_enu_from_flu_xyzw=q_enu_from_flu_xyzw(snapshot.q_ned_from_body),
        v_flu_m_s=frd_to_flu(snapshot.v_body_m_s),
        omega_flu_rad_s=frd_to_flu(snapshot.omega_body_rad_s),
        specific_force_flu_m_s2=frd_to_flu(snapshot.specific_force_body_m_s2),
    )


@dataclass(frozen=True)
class CoreKinematics:
    """A ROS state converted back to core frames (for the recorder's tables and plots)."""

    position_ned_m: Vec3
    q_ned_from_body: Quat
    euler_rad: Vec3
    v_body_m_s: Vec3
    omega_body_rad_s: Vec3


def core_kinematics_from_ros(position_enu_m: Sequence[float],
                             q_enu_from_flu_xyzw_: Sequence[float],
                             v_flu_m_s: Sequence[float],
                             omega_flu_rad_s: Sequence[float]) -> CoreKinematics:
    """Convert an Odometry-like ROS state (ENU pose, FLU twist) back to NED/FRD.

    ``euler_rad`` is (roll, pitch, yaw), 3-2-1 from NED, as in the core ``Snapshot``.
    """
    q_core = q_ned_from_frd_wxyz(q_enu_from_flu_xyzw_)
    return CoreKinematics(
        position_ned_m=enu_to_ned(position_enu_m),
        q_ned_from_body=q_core,
        euler_rad=euler_321_from_quat(q_core),
        v_body_m_s=flu_to_frd(v_flu_m_s),
        omega_body_rad_s=flu_to_frd(omega_flu_rad_s),
    )


def stamp_ns(stamp: Any) -> int:
    """Integer nanoseconds of a builtin_interfaces/Time (sec, nanosec): the exact sim time key
    the lock-step and the controllers compare."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def kelvin_to_celsius(temperature_k: float) -> float:
    """sensor_msgs/Temperature carries degrees Celsius."""
    return float(temperature_k) - 273.15


# --- control surfaces and the non-rolling frame ----------------------------------------
def fin_joint_names(control: Any, n_panels: int) -> tuple[str, ...]:
    """Joint names of the all-moving panels of a vehicle's ``control`` section (None: none) on
    ``fin_command`` (sensor_msgs/JointState): ``<fin_set>_<i>``, i = 0..n-1 in the fin set's order (panel i's span at psi_i =
    2 pi i / n from +z_FRD towards +y_FRD, ``aerobee_sim.vehicle.aero.control_effectiveness``).

    A panel deflection is a rotation of the panel about its own hinge (span) axis, the same
    number in FRD and FLU (no conversion): delta_i > 0 raises the incidence of panel i for a
    transverse velocity along its normal n_i = (0, cos psi_i, -sin psi_i) in FRD."""
    if control is None:
        return ()
    return tuple(f'{control.fin_set}_{i}' for i in range(int(n_panels)))

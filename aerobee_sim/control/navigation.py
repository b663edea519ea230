"""What the rate autopilot needs from a gyro (issue 12): the body's rate relative to the Earth.

The design and the core's q', r' (and the roll angle phi of B') are rates relative to the
Earth frame E. A gyro measures the rate relative to inertial space, omega_gyro = omega_body +
omega_e (thesis 'Earth rate'; the core's ``Snapshot.omega_inertial_body_rad_s``), so on the
rotating Earth (``earth: wgs84_rotating``) the Earth's rate, 7.292115e-5 rad/s about its axis,
is removed in body axes with the attitude the IMU reports:

    omega_body = omega_gyro - R(q_ned_from_frd)^T omega_e,ned,

omega_e,ned = omega_e (cos lat, 0, -sin lat) in the launch site's NED axes (the frame the
attitude is given in: ROS ``odom`` is fixed to the Earth at the launch site). Left in, it would
be a rate error of up to 7.3e-5 rad/s that the integral action nulls, i.e. the vehicle would
fly a rate off the command by the Earth's. On the flat Earth (the thesis') omega_e = 0 and the
gyro reads omega_body itself. An IMU error model (noise, bias; sim_node ``imu_*``) is not
removed: it is what the controller then gets.
"""
from __future__ import annotations

from aerobee_sim.dynamics import quaternion as quat

Vec3 = tuple[float, float, float]


def earth_model(scenario):
    """The scenario's Earth model (as ``FlightModel`` makes it; no aerodynamics loaded)."""
    import math
    from aerobee_sim.earth import EARTH_MODELS
    from aerobee_sim.environment.geodesy import LaunchSite as GeodeticSite
    launch = scenario.launch
    return EARTH_MODELS[scenario.earth](GeodeticSite(
        math.radians(launch.latitude_deg), math.radians(launch.longitude_deg), launch.height_m))


def earth_rate_site_ned(earth) -> Vec3:
    """The Earth's angular velocity in the launch site's NED axes [rad/s] (zero on the flat
    Earth) from an Earth model (``FlightModel.earth``, :func:`earth_model`)."""
    w = tuple(float(c) for c in earth.rotation_rate_e_rad_s)
    if not any(w):
        return (0.0, 0.0, 0.0)
    return tuple(float(c) for c in earth.vector_to_site_ned(0.0, 0.0, 0.0, w))


def earth_relative_rate(gyro_frd, q_ned_from_frd, earth_rate_ned: Vec3) -> Vec3:
    """The body's angular velocity relative to the Earth, body FRD [rad/s], from a gyro
    sample (body FRD, relative to inertial space) and the attitude (w, x, y, z)."""
    e = quat.rotate_inverse(quat.normalized(q_ned_from_frd), earth_rate_ned)
    return (float(gyro_frd[0]) - e[0], float(gyro_frd[1]) - e[1], float(gyro_frd[2]) - e[2])

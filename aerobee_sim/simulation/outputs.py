"""Diagnostics of a state: the :class:`Snapshot` both drivers publish, flight events and the
flight of a separated body.

The recorder, the ROS node and the batch runner call :func:`snapshot` on accepted states only;
it reads the derivative's ``aux`` (loads and environment sample) rather than evaluating anything
again.
Core frames: NED local level at the launch point, FRD body at the CG.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from aerobee_sim.dynamics import quaternion as quat
from aerobee_sim.environment.atmosphere import viscosity_pa_s



@dataclass(frozen=True)
class Snapshot:
    t_s: float
    phase: str                                   # 'tower' | 'free' | 'impact'
    launched: bool
    position_ned_m: tuple[float, float, float]   # CG relative to its launch position
    velocity_ned_m_s: tuple[float, float, float]
    v_body_m_s: tuple[float, float, float]       # FRD, wrt the Earth frame (ground-relative)
    q_ned_from_body: tuple[float, float, float, float]   # (w, x, y, z)
    omega_body_rad_s: tuple[float, float, float]  # (p, q, r) wrt the Earth frame (twist), FRD
    specific_force_body_m_s2: tuple[float, float, float]  # (F_aero + F_thrust + F_contact) / m
    euler_rad: tuple[float, float, float]        # roll, pitch, yaw (3-2-1 from NED)
    mass_kg: float
    x_cg_m: float
    thrust_n: float
    altitude_m: float                            # geometric, above the WGS84 ellipsoid
    temperature_k: float
    pressure_pa: float
    density_kg_m3: float
    speed_of_sound_m_s: float
    viscosity_pa_s: float
    mach: float                                  # of the air-relative velocity (the loads')
    dynamic_pressure_pa: float                   # 0.5 rho V_air^2
    alpha_total_rad: float
    phi_aero_rad: float
    spin_rate_rad_s: float
    wind_ned_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0)   # air wrt E, site NED axes
    latitude_deg: float = 0.0                    # geodetic (WGS84), the CG's true position
    longitude_deg: float = 0.0
    # wrt inertial space (what a gyro measures): omega_body + the Earth's rate in body axes
    omega_inertial_body_rad_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    # the lowest stage of the body that flies (its aerodynamic table applies): after a
    # separation the upper stage's; '' for a point mass
    aero_stage: str = ''

    @property
    def speed_m_s(self) -> float:
        return math.sqrt(sum(c * c for c in self.v_body_m_s))

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class Event:
    name: str
    t_s: float
    snapshot: Snapshot
    message: str = ''

    def as_dict(self) -> dict:
        s = self.snapshot
        return {
            'event': self.name, 't_s': self.t_s, 'message': self.message,
            'altitude_m': s.altitude_m, 'position_ned_m': list(s.position_ned_m),
            'velocity_ned_m_s': list(s.velocity_ned_m_s), 'speed_m_s': s.speed_m_s,
            'mach': s.mach, 'dynamic_pressure_pa': s.dynamic_pressure_pa,
            'mass_kg': s.mass_kg, 'euler_deg': [math.degrees(a) for a in s.euler_rad],
        }


def snapshot(model, t: float, x, u, phase: str, derivative=None) -> Snapshot:
    """All published quantities of state ``x`` with inputs ``u`` at sim time ``t`` in a phase.

    One evaluation of the derivative (or the caller's ``(xdot, aux)`` at this state) supplies the
    loads and the environment sample: nothing physical is computed twice.
    """
    if derivative is None:
        derivative = model.derivative('tower' if phase == 'tower' else 'free')(t, x, u)
    return _full(model, t, x, u, phase, derivative, _motion(model, x, u, phase, derivative))


def _motion(model, x, u, phase: str, derivative) -> tuple:
    """The motion of state ``x`` from its ``(xdot, aux)``: (position in the Earth model's axes
    [m], site-NED position [m], v_body wrt E (FRD) [m/s], unit q_e_from_body, omega_body wrt E
    (FRD) [rad/s], unit q_ned_from_body, specific force f = (non-gravitational force) / m (FRD)
    [m/s^2], omega_body wrt inertial space (FRD) [rad/s]): what an IMU at the CG, odom and the
    pose read."""
    xdot, aux = derivative
    ld = aux.loads
    pos_e, v_body, q_body, omega_body = model.dynamics.kinematics(x, u)
    # The integrated quaternion's norm is 1 only to the integration tolerance (eq 2.13 keeps it
    # there); outputs use the unit quaternion so that angles near 90 deg pitch stay exact.
    q_body = quat.normalized(q_body)
    earth = model.earth
    q_ned = quat.multiply(quat.conjugate(earth.q_e_from_ned()), q_body)
    if phase == 'tower':
        # The rail carries what gravity and thrust do not: the CG accelerates along x only, and
        # the accelerometer reads that less the frame's non-contact acceleration (gravitation,
        # plus the centrifugal and Coriolis terms on a rotating Earth).
        a_body = quat.rotate_inverse(q_body, aux.accel_e)
        f_body = (xdot[model.layout.slices['velocity']][0] - a_body[0], -a_body[1], -a_body[2])
    else:
        f_body = (ld.fx / ld.mass_kg, ld.fy / ld.mass_kg, ld.fz / ld.mass_kg)
    # A gyro measures the rate wrt inertial space: omega_body + the Earth's rate in body axes.
    e_body = quat.rotate_inverse(q_body, earth.rotation_rate_e_rad_s)
    omega_inertial = (omega_body[0] + e_body[0], omega_body[1] + e_body[1],
                      omega_body[2] + e_body[2])
    return (pos_e, earth.site_ned(*pos_e), v_body, q_body, omega_body, q_ned, f_body,
            omega_inertial)


def _full(model, t: float, x, u, phase: str, derivative, motion: tuple) -> Snapshot:
    """The Snapshot of a state whose ``_motion`` is ``motion``."""
    _xdot, aux = derivative
    ld, env = aux.loads, aux.env
    pos_e, position_ned, v_body, q_body, omega_body, q_ned, f_body, omega_inertial = motion
    earth = model.earth
    v_ned = earth.vector_to_site_ned(*pos_e, quat.rotate(q_body, v_body))
    rho, a_sound = env.density_kg_m3, env.speed_of_sound_m_s
    lat, lon, _ = earth.geodetic(*pos_e)
    return Snapshot(
        t_s=t, phase=phase, launched=u.launched,
        position_ned_m=position_ned, velocity_ned_m_s=v_ned, v_body_m_s=v_body,
        q_ned_from_body=q_ned, omega_body_rad_s=omega_body, specific_force_body_m_s2=f_body,
        euler_rad=quat.to_euler(*q_ned), mass_kg=ld.mass_kg, x_cg_m=ld.x_cg_m,
        thrust_n=ld.thrust_n, altitude_m=env.height_m, temperature_k=env.temperature_k,
        pressure_pa=env.pressure_pa, density_kg_m3=rho, speed_of_sound_m_s=a_sound,
        viscosity_pa_s=env.viscosity_pa_s, mach=ld.mach, dynamic_pressure_pa=ld.qbar_pa,
        alpha_total_rad=ld.alpha_total_rad, phi_aero_rad=ld.phi_aero_rad,
        spin_rate_rad_s=model.attitude.spin_rate(x, u),
        wind_ned_m_s=earth.vector_to_site_ned(*pos_e, env.wind_e_m_s),
        latitude_deg=math.degrees(lat), longitude_deg=math.degrees(lon),
        omega_inertial_body_rad_s=omega_inertial, aero_stage=model.stages[0].name)


class Motion:
    """The motion at one instant: the :class:`Snapshot` fields ``t_s``, ``position_ned_m``,
    ``v_body_m_s``, ``q_ned_from_body``, ``omega_body_rad_s``, ``specific_force_body_m_s2`` and
    ``omega_inertial_body_rad_s`` (units and frames as there), with the snapshot's values (the
    same ``_motion``), at a fraction of its cost: what a real-time driver hands out at an
    instant where only streams reading these are due (``realtime.instant_state``)."""

    __slots__ = ('t_s', 'position_ned_m', 'v_body_m_s', 'q_ned_from_body', 'omega_body_rad_s',
                 'specific_force_body_m_s2', 'omega_inertial_body_rad_s')

    def __init__(self, model, t: float, x, u, phase: str, derivative) -> None:
        _pos_e, self.position_ned_m, self.v_body_m_s, _q, self.omega_body_rad_s, \
            self.q_ned_from_body, self.specific_force_body_m_s2, \
            self.omega_inertial_body_rad_s = _motion(model, x, u, phase, derivative)
        self.t_s = t


def point_snapshot(model, t: float, x, mass_kg: float, phase: str = 'separated') -> Snapshot:
    """The Snapshot of a point mass [position (the Earth model's), velocity wrt E in E axes]:
    where it is and how fast it goes; attitude, loads and incidence do not apply (zeros)."""
    earth = model.earth
    pos = tuple(x[0:3])
    v_e = tuple(x[3:6])
    alt = earth.height_m(*pos)
    # The run's atmosphere (a sounding, a scaled density), the one the point mass flies in.
    temp, pres, rho, a_sound = model.atmosphere(alt)
    mu = viscosity_pa_s(temp)
    lat, lon, _ = earth.geodetic(*pos)
    speed = math.sqrt(sum(c * c for c in v_e))
    zero3 = (0.0, 0.0, 0.0)
    return Snapshot(
        t_s=t, phase=phase, launched=True, position_ned_m=earth.site_ned(*pos),
        velocity_ned_m_s=earth.vector_to_site_ned(*pos, v_e), v_body_m_s=(speed, 0.0, 0.0),
        q_ned_from_body=(1.0, 0.0, 0.0, 0.0), omega_body_rad_s=zero3,
        specific_force_body_m_s2=zero3, euler_rad=zero3, mass_kg=mass_kg, x_cg_m=0.0,
        thrust_n=0.0, altitude_m=alt, temperature_k=temp, pressure_pa=pres, density_kg_m3=rho,
        speed_of_sound_m_s=a_sound, viscosity_pa_s=mu, mach=speed / a_sound,
        dynamic_pressure_pa=0.5 * rho * speed * speed, alpha_total_rad=0.0, phi_aero_rad=0.0,
        spin_rate_rad_s=0.0, latitude_deg=math.degrees(lat), longitude_deg=math.degrees(lon))


@dataclass
class SeparatedFlight:
    """A lower stage (or the recovered payload) flown on as a point mass from its separation to
    its impact."""

    name: str
    t_s: Any                             # (n,) array
    states: Any                          # (n, 6): position (Earth model) and velocity in E
    snapshots: list[Snapshot]
    impact: Event | None

"""The round rotating Earth (aerobee_sim.earth.wgs84_rotating) against independent references.

* drag-free, thrust-free flight with J2 off against the Keplerian two-body solution (Lagrange
  f and g coefficients, Curtis, *Orbital Mechanics for Engineering Students*, 2014, sec. 3.7),
  energy and angular momentum conserved in inertial space;
* a torque-free spinning body keeps its inertial angular momentum (the Euler equations on the
  rotating frame, both attitude formulations);
* the westward Coriolis drift of a vertical shot, (4/3) omega cos(lat) v0^3 / g^2
  (Landau and Lifshitz, *Mechanics*, sec. 39, problem 1);
* at short range the flat and the rotating Earth agree to first order.
"""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from aerobee_sim.dynamics import quaternion as quat
from aerobee_sim.dynamics.attitude import BodyAxes, NonRollingAxes
from aerobee_sim.dynamics.forces import Loads
from aerobee_sim.dynamics.rigid_body import RigidBody6DOF
from aerobee_sim.earth import WGS84Rotating
from aerobee_sim.environment.geodesy import LaunchSite
from aerobee_sim.environment.gravity import GM_M3_S2, OMEGA_E_RAD_S
from aerobee_sim.environment.sample import Environment
from aerobee_sim.environment.wind import Calm
from aerobee_sim.simulation.inputs import Inputs

I1, I2, MASS = 10.0, 1000.0, 300.0
W = OMEGA_E_RAD_S


def _vacuum(h):
    return 288.0, 0.0, 0.0, 340.0


class _NoForces:
    def evaluate(self, t, u, rho, a, uu, v, w, p, q, r, pressure_pa=101325.0):
        return Loads(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, MASS, I1, I2, 4.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def _point_mass(x, y, z):
    r = math.sqrt(x * x + y * y + z * z)
    c = -GM_M3_S2 / r ** 3
    return c * x, c * y, c * z


def _dynamics(frame, lat_deg=30.0, lon_deg=10.0, gravitation=None):
    site = LaunchSite(math.radians(lat_deg), math.radians(lon_deg), 0.0)
    earth = (WGS84Rotating(site) if gravitation is None
             else WGS84Rotating(site, gravitation=gravitation))
    cls = BodyAxes if frame == 'body' else NonRollingAxes
    att = cls(False, 20.0, earth.rotation_rate_e_rad_s)
    return RigidBody6DOF(earth, att, Environment(Calm(), _vacuum), _NoForces()), earth


def _rz(angle, v):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]])


def _state(dyn, r_e, v_rel_e, q_e_from_body, omega_body=(0.0, 0.0, 0.0)):
    """A state at ECEF position r_e with ECEF-relative velocity v_rel_e, the given attitude and
    body rates wrt E."""
    x = dyn.initial_state(quat.multiply(quat.conjugate(dyn.earth.q_e_from_ned()), q_e_from_body),
                          omega_body[0])
    x[0:3] = list(r_e)
    v_body = quat.rotate_inverse(q_e_from_body, tuple(v_rel_e))
    x[3:6] = list(v_body)          # F = B at phi = 0 for both formulations
    if dyn.attitude.name == 'body':
        x[10:13] = list(omega_body)
    else:
        x[12:14] = list(omega_body[1:])
    return x


def _kepler(r0, v0, t):
    """Two-body position at t from (r0, v0), inertial, by Kepler's equation and f, g."""
    mu = GM_M3_S2
    r0n = np.linalg.norm(r0)
    a = 1.0 / (2.0 / r0n - v0 @ v0 / mu)
    n = math.sqrt(mu / a ** 3)
    sigma = r0 @ v0 / math.sqrt(mu)
    # Kepler's equation in the eccentric-anomaly change dE (Curtis eq 3.58 form)
    dE = n * t
    for _ in range(50):
        f = dE - (1 - r0n / a) * math.sin(dE) + sigma / math.sqrt(a) * (1 - math.cos(dE)) - n * t
        df = 1 - (1 - r0n / a) * math.cos(dE) + sigma / math.sqrt(a) * math.sin(dE)
        step = f / df
        dE -= step
        if abs(step) < 1e-15:
            break
    f = 1 - a / r0n * (1 - math.cos(dE))
    g = t - (dE - math.sin(dE)) / n
    return f * r0 + g * v0


@pytest.mark.slow          # 3000 s of orbit in both formulations (CI: 3.12 only)
@pytest.mark.parametrize('frame', ['body', 'non_rolling'])
def test_drag_free_flight_with_j2_off_follows_kepler_and_conserves_energy_and_momentum(frame):
    dyn, earth = _dynamics(frame, gravitation=_point_mass)
    site = LaunchSite(math.radians(30.0), math.radians(10.0), 300e3)
    r0 = np.array(site.origin_ecef)
    up = -np.array(site.dcm_ecef_from_ned)[:, 2]
    east = np.array(site.dcm_ecef_from_ned)[:, 1]
    v_inertial = 7600.0 * east + 400.0 * up               # an eccentric orbit
    omega = np.array([0.0, 0.0, W])
    v_rel = v_inertial - np.cross(omega, r0)
    q = quat.multiply(earth.q_e_from_ned(), quat.from_euler(0.3, 0.2, 1.0))
    x0 = _state(dyn, r0, v_rel, q, (0.5, 0.01, -0.02))
    u = Inputs()
    t_end = 3000.0
    ts = np.linspace(0.0, t_end, 7)
    sol = solve_ivp(lambda t, y: dyn.free(t, list(y), u)[0], (0.0, t_end), x0, method='DOP853',
                    rtol=1e-12, atol=1e-9, t_eval=ts)
    assert sol.success
    e0 = h0 = None
    for t, y in zip(sol.t, sol.y.T):
        r_e = y[0:3]
        # the unit quaternion: the integrated one keeps its norm only to the tolerance
        _, v_body, q_body, _ = dyn.kinematics(list(y), u)
        v_e = np.array(quat.rotate(quat.normalized(q_body), v_body))
        r_i = _rz(W * t, r_e)
        v_i = _rz(W * t, v_e + np.cross(omega, r_e))
        ref = _kepler(r0, v_inertial, t)
        assert np.linalg.norm(r_i - ref) < 0.05, (t, np.linalg.norm(r_i - ref))
        energy = 0.5 * v_i @ v_i - GM_M3_S2 / np.linalg.norm(r_i)
        h = np.cross(r_i, v_i)
        if e0 is None:
            e0, h0 = energy, h
        assert abs(energy - e0) < 1e-10 * abs(e0)
        assert np.linalg.norm(h - h0) < 1e-10 * np.linalg.norm(h0)


@pytest.mark.parametrize('frame', ['body', 'non_rolling'])
def test_torque_free_spinning_body_keeps_its_inertial_angular_momentum(frame):
    # no gravitation: only the rotation is tested (the translation does not couple into it)
    dyn, earth = _dynamics(frame, gravitation=lambda x, y, z: (0.0, 0.0, 0.0))
    site = earth.site
    q = quat.multiply(earth.q_e_from_ned(), quat.from_euler(0.1, 1.2, 0.3))
    x0 = _state(dyn, site.origin_ecef, (0.0, 0.0, 0.0), q, (2 * math.pi, 0.05, -0.02))
    u = Inputs()
    sol = solve_ivp(lambda t, y: dyn.free(t, list(y), u)[0], (0.0, 60.0), x0, method='DOP853',
                    rtol=1e-12, atol=1e-12, t_eval=np.linspace(0.0, 60.0, 61))
    assert sol.success
    h0 = e0 = None
    omega_e = (0.0, 0.0, W)
    for t, y in zip(sol.t, sol.y.T):
        _, _, q_body, w_rel = dyn.kinematics(list(y), u)
        q_body = quat.normalized(q_body)
        e_body = quat.rotate_inverse(q_body, omega_e)
        w_i = np.add(w_rel, e_body)
        h_body = (I1 * w_i[0], I2 * w_i[1], I2 * w_i[2])
        h_inertial = _rz(W * t, quat.rotate(q_body, h_body))
        energy = 0.5 * (I1 * w_i[0] ** 2 + I2 * (w_i[1] ** 2 + w_i[2] ** 2))
        if h0 is None:
            h0, e0 = h_inertial, energy
        assert np.linalg.norm(h_inertial - h0) < 1e-9 * np.linalg.norm(h0), t
        assert abs(energy - e0) < 1e-9 * e0


@pytest.mark.parametrize('lat_deg', [0.0, 45.0])
def test_vertical_shot_lands_west_by_the_coriolis_drift(lat_deg):
    dyn, earth = _dynamics('body', lat_deg=lat_deg, lon_deg=-20.0)
    site = earth.site
    up_e = -np.array(site.dcm_ecef_from_ned)[:, 2]
    q = quat.multiply(earth.q_e_from_ned(), quat.from_euler(0.0, math.radians(90.0), 0.0))
    v0 = 300.0
    x0 = _state(dyn, site.origin_ecef, v0 * up_e, q)
    u = Inputs()

    def landed(t, y):
        return earth.height_m(y[0], y[1], y[2]) - site.height_m
    landed.terminal, landed.direction = True, -1.0
    sol = solve_ivp(lambda t, y: dyn.free(t, list(y), u)[0], (0.0, 100.0), x0, method='DOP853',
                    rtol=1e-12, atol=1e-9, events=landed, first_step=1e-3)
    assert sol.status == 1
    y = sol.y_events[0][0]
    north, east, _ = earth.site_ned(*y[0:3])
    # local plumb-line gravity (gravitation + centrifugal) at the site
    r = np.array(site.origin_ecef)
    g_vec = np.array(earth.gravity_e(*r)) + W ** 2 * np.array([r[0], r[1], 0.0])
    g = np.linalg.norm(g_vec)
    expected = -4.0 / 3.0 * W * math.cos(math.radians(lat_deg)) * v0 ** 3 / g ** 2
    assert east == pytest.approx(expected, rel=0.01)
    assert abs(north) < 0.05 * abs(expected)


def test_flat_and_rotating_earth_agree_to_first_order_at_short_range():
    from aerobee_sim.api import fly
    base = {'integration.t_max_s': 10.0}
    flat = fly('nonrolling_1hz', base)
    rot = fly('nonrolling_1hz', dict(base, earth='wgs84_rotating'))
    a = np.array(flat.snapshots[-1].position_ned_m)
    b = np.array(rot.snapshots[-1].position_ned_m)
    distance = np.linalg.norm(a)
    # Coriolis (omega v t^2) and centrifugal (omega^2 R t^2 / 2) displacements after 10 s
    bound = 2.0 * (W * 260.0 * 10.0 ** 2 + 0.5 * W ** 2 * 6.4e6 * 10.0 ** 2)
    assert 0.0 < np.linalg.norm(a - b) < bound
    assert np.linalg.norm(a - b) < 5e-3 * distance
    assert rot.snapshots[-1].latitude_deg == pytest.approx(37.8433, abs=0.01)


@pytest.mark.parametrize('model', ['flat', 'wgs84_rotating'])
def test_vertical_speed_is_the_rate_of_the_ellipsoidal_height(model):
    # d h / dt along a straight line, by a central difference of the height itself
    from aerobee_sim.earth import EARTH_MODELS
    earth = EARTH_MODELS[model](LaunchSite(math.radians(37.8), math.radians(-75.5), 3.0))
    rng = np.random.default_rng(4)
    for _ in range(20):
        start = np.array(earth.initial_position()) + rng.normal(0.0, 3e4, 3)
        v = rng.normal(0.0, 800.0, 3)
        dt = 1e-3
        fd = (earth.height_m(*(start + dt * v)) - earth.height_m(*(start - dt * v))) / (2 * dt)
        assert earth.vertical_speed(*start, v) == pytest.approx(fd, rel=1e-7, abs=1e-6)

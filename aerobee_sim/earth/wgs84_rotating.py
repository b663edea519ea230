"""A round, rotating Earth: WGS84 ellipsoid, J2 gravitation, the Earth-fixed frame ECEF.

E = ECEF (WGS84: x through latitude 0 / longitude 0, z to the north pole), rotating at
omega_e = 7.292115e-5 rad/s about z (NIMA TR8350.2 Table 3.5). Position: the CG's ECEF
coordinates; velocity: relative to ECEF, so a rocket on its launcher is at rest and carries the
site's Earth-rotation velocity omega_e x r implicitly. In the rotating frame (Zipfel 2007,
section 10.1; Stevens, Lewis and Johnson 2016, eq 1.7-16; thesis eq 2.39)

    dr/dt = v,    dv/dt|_E = F/m + G(r) - 2 omega_e x v - omega_e x (omega_e x r),

with G the J2 gravitation of eq 2.38 at the true position and the Coriolis and centrifugal
terms. Heights, latitudes and longitudes are geodetic (WGS84) along the whole path. The attitude
formulations are told omega_e (``rotation_rate_e_rad_s``) so that their rate states are relative
to E and their Euler equations use the inertial rate.
"""
from __future__ import annotations

import math

from aerobee_sim.dynamics import quaternion as quat
from aerobee_sim.environment.geodesy import LaunchSite, _bowring_lat_h, ecef_to_geodetic
from aerobee_sim.environment.gravity import OMEGA_E_RAD_S, gravitation_ecef


class WGS84Rotating:
    """Translational propagator in ECEF with Coriolis and centrifugal terms.

    Position state: (x, y, z) of the CG, ECEF [m].
    """

    name = 'wgs84_rotating'
    position_names = ('x_ecef_m', 'y_ecef_m', 'z_ecef_m')

    def __init__(self, site: LaunchSite, omega_e_rad_s: float = OMEGA_E_RAD_S,
                 gravitation=gravitation_ecef):
        self.site = site
        self.omega = omega_e_rad_s
        self.rotation_rate_e_rad_s = (0.0, 0.0, omega_e_rad_s)
        self.gravitation = gravitation
        self._c = site._c
        self._q_e_from_ned = quat.from_dcm(site.dcm_ecef_from_ned)   # a constant of the site

    def initial_position(self) -> tuple[float, float, float]:
        """The CG at the launch point (the site's ECEF position)."""
        return tuple(self.site.origin_ecef)

    def q_e_from_ned(self) -> tuple[float, float, float, float]:
        """Attitude of the site's NED axes in ECEF (their direction cosines, [3] eq 2.29)."""
        return self._q_e_from_ned

    def translation(self, x: float, y: float, z: float, vx: float, vy: float, vz: float):
        """(dx/dt, dy/dt, dz/dt, G, a, height), ECEF axes (G and a 3-tuples).

        a = G - 2 omega x v - omega x (omega x r) with omega = (0, 0, omega_e):
        -2 omega x v = 2 omega_e (v_y, -v_x, 0), -omega x (omega x r) = omega_e^2 (x, y, 0).
        """
        gx, gy, gz = self.gravitation(x, y, z)
        w = self.omega
        w2 = w * w
        h = _bowring_lat_h(math.sqrt(x * x + y * y), z)[1]
        return (vx, vy, vz, (gx, gy, gz),
                (gx + w2 * x + 2.0 * w * vy, gy + w2 * y - 2.0 * w * vx, gz), h)

    def vertical_speed(self, x: float, y: float, z: float, v_e) -> float:
        """d(ellipsoidal height)/dt [m/s]: the velocity along the ellipsoid normal (the
        gradient of the height) at the position."""
        lat = _bowring_lat_h(math.sqrt(x * x + y * y), z)[0]
        lon = math.atan2(y, x)
        cl = math.cos(lat)
        return (v_e[0] * cl * math.cos(lon) + v_e[1] * cl * math.sin(lon)
                + v_e[2] * math.sin(lat))

    def height_m(self, x: float, y: float, z: float) -> float:
        """Ellipsoidal height [m] (one Bowring step: better than 1 mm to 1000 km)."""
        return _bowring_lat_h(math.sqrt(x * x + y * y), z)[1]

    def gravity_e(self, x: float, y: float, z: float) -> tuple[float, float, float]:
        """The gravitation at the position, ECEF axes [m/s^2]."""
        return self.gravitation(x, y, z)

    def site_ned(self, x: float, y: float, z: float) -> tuple[float, float, float]:
        """Position in the launch site's (fixed) NED axes from the launch point [m]."""
        x0, y0, z0, c00, c01, c02, c10, c11, c12, c20, c21, c22 = self._c
        dx, dy, dz = x - x0, y - y0, z - z0
        return (c00 * dx + c10 * dy + c20 * dz, c01 * dx + c11 * dy + c21 * dz,
                c02 * dx + c12 * dy + c22 * dz)

    def vector_to_site_ned(self, x: float, y: float, z: float, vector_e):
        """An ECEF vector in the launch site's NED axes."""
        _, _, _, c00, c01, c02, c10, c11, c12, c20, c21, c22 = self._c
        vx, vy, vz = vector_e
        return (c00 * vx + c10 * vy + c20 * vz, c01 * vx + c11 * vy + c21 * vz,
                c02 * vx + c12 * vy + c22 * vz)

    def vector_from_site_ned(self, vector_ned):
        """A vector in the launch site's NED axes, in ECEF axes."""
        _, _, _, c00, c01, c02, c10, c11, c12, c20, c21, c22 = self._c
        n, e, d = vector_ned
        return (c00 * n + c01 * e + c02 * d, c10 * n + c11 * e + c12 * d,
                c20 * n + c21 * e + c22 * d)

    def geodetic(self, x: float, y: float, z: float) -> tuple[float, float, float]:
        """(latitude_rad, longitude_rad, height_m) of the position."""
        return ecef_to_geodetic(x, y, z)

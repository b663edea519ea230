"""GNSS receiver error model: the true geodetic position plus noise in metres, and export limits.

Model
-----
Each fix k adds an error e[k] in the local East-North-Up plane [m] to the true position, one
independent first-order Gauss-Markov process per axis (horizontal axes sigma_h, vertical sigma_v),
stationary from the first fix::

    e[k] = phi e[k-1] + sigma sqrt(1 - phi^2) z[k],   phi = exp(-dt / T),   z[k] ~ N(0, 1)
    e[0] = sigma z[0]

(the exact discrete form of the process dx/dt = -x / T + w; Brown and Hwang, *Introduction to
Random Signals and Applied Kalman Filtering*, 4th ed., sec. 2.9). T = 0 gives white noise. The
metres become geodetic increments through the WGS84 radii of curvature at the true latitude::

    dlat = n / (M + h),     dlon = e / ((N + h) cos lat),     dh = u

Export limits: receivers sold without an export licence stop giving a solution above a speed and
a height (the "CoCom" limits, 1000 knots and 60 000 ft; some firmware applies them with "and",
most with "or"). A fix above either limit here is ``NO_FIX``, with no position (NaN) and
covariance type unknown; the Gauss-Markov state runs on through it. The covariance of a fix is
the model's own: diag(sigma_h^2, sigma_h^2, sigma_v^2) in ENU [m^2].

Noise comes from ``numpy.random.Generator(PCG64(seed))``, three standard normals per fix (east,
north, up), so a run is reproducible from the seed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from aerobee_sim.environment.geodesy import meridian_radius_m, prime_vertical_radius_m
from aerobee_sim.sensors.errors import check_nonneg, check_positive, check_seed

__all__ = ['Gnss', 'GnssFix', 'GnssSpec', 'COCOM_SPEED_M_S', 'COCOM_HEIGHT_M']

#: 1000 knots [m/s] and 60 000 ft [m]: the usual export limits of a GNSS receiver.
COCOM_SPEED_M_S = 1000.0 * 1852.0 / 3600.0
COCOM_HEIGHT_M = 60000.0 * 0.3048


@dataclass(frozen=True)
class GnssSpec:
    """Error parameters of the receiver (immutable; validated on construction, SI units).

    Attributes
    ----------
    rate_hz : float
        Fix rate [Hz], > 0.
    horizontal_std_m, vertical_std_m : float
        Standard deviation of each horizontal axis and of the vertical error [m], >= 0.
    correlation_time_s : float
        Gauss-Markov correlation time T [s], >= 0 (0: white).
    max_speed_m_s, max_height_m : float or None
        Export limits (no fix above either); None: no limit.
    seed : int
        Seed (>= 0) of the noise stream.
    """

    rate_hz: float = 10.0
    horizontal_std_m: float = 0.0
    vertical_std_m: float = 0.0
    correlation_time_s: float = 0.0
    max_speed_m_s: Optional[float] = COCOM_SPEED_M_S
    max_height_m: Optional[float] = COCOM_HEIGHT_M
    seed: int = 0

    def __post_init__(self) -> None:
        name = type(self).__name__
        set_ = object.__setattr__
        set_(self, 'rate_hz', check_positive(name, 'rate_hz', self.rate_hz))
        for field in ('horizontal_std_m', 'vertical_std_m', 'correlation_time_s'):
            set_(self, field, check_nonneg(name, field, getattr(self, field)))
        for field in ('max_speed_m_s', 'max_height_m'):
            value = getattr(self, field)
            if value is not None:
                set_(self, field, check_nonneg(name, field, value))
        set_(self, 'seed', check_seed(name, self.seed))

    @property
    def covariance_enu_m2(self) -> tuple[float, float, float]:
        """Diagonal of the fix covariance, East, North, Up [m^2]."""
        h2, v2 = self.horizontal_std_m ** 2, self.vertical_std_m ** 2
        return (h2, h2, v2)


@dataclass(frozen=True)
class GnssFix:
    """One fix: ``fix`` False above an export limit (then the position is NaN)."""

    fix: bool
    latitude_deg: float
    longitude_deg: float
    height_m: float
    covariance_enu_m2: tuple[float, float, float]


class Gnss:
    """The receiver of :class:`GnssSpec`: true geodetic position and speed in, a fix out."""

    def __init__(self, spec: GnssSpec) -> None:
        if not isinstance(spec, GnssSpec):
            raise TypeError(f'spec must be a GnssSpec, got {type(spec).__name__}')
        self.spec = spec
        t = spec.correlation_time_s
        self._phi = math.exp(-1.0 / (spec.rate_hz * t)) if t > 0.0 else 0.0
        h, v = spec.horizontal_std_m, spec.vertical_std_m
        self._sigma = (h, h, v)
        # the innovation's scale per axis, sigma sqrt(1 - phi^2)
        self._drive = tuple(s * math.sqrt(1.0 - self._phi ** 2) for s in self._sigma)
        self._covariance = spec.covariance_enu_m2
        self.reset()

    def reset(self) -> None:
        """Restart the noise stream at the seed (the next fix is fix 0 again)."""
        self._gen = np.random.Generator(np.random.PCG64(self.spec.seed))
        self._e: Optional[tuple[float, float, float]] = None

    @property
    def error_enu_m(self) -> Optional[np.ndarray]:
        """The position error of the last fix, East, North, Up [m] (None before the first)."""
        return None if self._e is None else np.array(self._e)

    def measure(self, lat_rad: float, lon_rad: float, h_m: float,
                v_ned_m_s: Sequence[float]) -> GnssFix:
        """One fix (one call per 1 / rate_hz) from the true geodetic position of the antenna
        (WGS84 latitude, longitude [rad], ellipsoidal height [m]) and its ground velocity."""
        spec = self.spec
        z1, z2, z3 = self._gen.standard_normal(3).tolist()
        if self._e is None:
            s1, s2, s3 = self._sigma
            e = (s1 * z1, s2 * z2, s3 * z3)
        else:
            phi, (e1, e2, e3), (d1, d2, d3) = self._phi, self._e, self._drive
            e = (phi * e1 + d1 * z1, phi * e2 + d2 * z2, phi * e3 + d3 * z3)
        self._e = e
        vn, ve, vd = v_ned_m_s
        speed = math.sqrt(vn * vn + ve * ve + vd * vd)
        if ((spec.max_speed_m_s is not None and speed > spec.max_speed_m_s)
                or (spec.max_height_m is not None and h_m > spec.max_height_m)):
            nan = math.nan
            return GnssFix(False, nan, nan, nan, self._covariance)
        east, north, up = e
        lat = lat_rad + north / (meridian_radius_m(lat_rad) + h_m)
        lon = lon_rad + east / ((prime_vertical_radius_m(lat_rad) + h_m) * math.cos(lat_rad))
        return GnssFix(True, math.degrees(lat), math.degrees(lon), h_m + up, self._covariance)

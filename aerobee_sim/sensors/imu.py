"""IMU error model on the core's truth: an ideal IMU at the CG plus constant bias and white noise.

Model
-----
The IMU sits at the CG with its axes along the body axes, in the core's body frame **FRD** (x
forward along the rocket axis toward the nose, y right, z down). The ideal sensor reads the core's
truth from :class:`aerobee_sim.simulation.outputs.Snapshot`:

* accelerometer: the specific force f = (F_aero + F_thrust + F_contact) / m [m/s^2]
  (``Snapshot.specific_force_body_m_s2``). Gravity is not sensed, so at rest on the tower it reads
  +g along the upward axis, in the REP 145 sense; in a drag-free coast it reads about 0.
* gyro: the body's angular velocity relative to the inertial local frame, (p, q, r) [rad/s]
  (``Snapshot.omega_body_rad_s``).

Each sample k gets, per axis i, a constant bias and independent Gaussian white noise::

    a_meas[k] = f[k] + b_a + sigma_a * z_a[k],      z_a[k] ~ N(0, I3)
    w_meas[k] = w[k] + b_w + sigma_w * z_w[k],      z_w[k] ~ N(0, I3)

sigma is a per-sample standard deviation at the rate the IMU is sampled, not a noise density: a
density N [unit/sqrt(Hz)] sampled at f_s [Hz] is sigma = N * sqrt(f_s). The noise is isotropic and
zero-mean, so its distribution is the same in FRD and FLU; the biases are vectors and are given in
FRD here (the ROS node converts its FLU parameters with ``aerobee_sim.interface.conversions``).

Random stream
-------------
Noise comes from ``numpy.random.Generator(PCG64(seed))``: sample k uses the standard normals
6k .. 6k+5 of that generator (accel x, y, z, then gyro x, y, z), so a run is reproducible from the
seed, and :meth:`Imu.measure_series` on N samples gives bit for bit what N calls of
:meth:`Imu.measure` give. The stream advances only while some noise is on (a noise-free spec draws
nothing). :meth:`Imu.reset` restarts the stream at the seed.

Per-sample cost (the ROS node calls :meth:`Imu.measure` at the publish rate): the normals are drawn
in blocks of 256 samples and read back as Python floats; timeit gave 0.8 us per call with noise
(0.3 us noise-free), against 1.5 us with one numpy draw of 6 per call and 3.3 us with six
``random.Random.gauss`` calls (CPython 3.11, numpy 2.4). :meth:`Imu.measure_series` costs about
0.15 us per sample.
"""
from __future__ import annotations

import math
import numbers
import operator
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

__all__ = ['Imu', 'ImuSpec', 'ImuSpecError']

Vec3 = tuple[float, float, float]

_ZERO3: Vec3 = (0.0, 0.0, 0.0)
_DRAWS_PER_SAMPLE = 6


class ImuSpecError(ValueError):
    """An :class:`ImuSpec` field is invalid; ``field`` names it (and the message starts with it)."""

    def __init__(self, field: str, reason: str):
        super().__init__(f'ImuSpec.{field}: {reason}')
        self.field = field


def _check_std(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ImuSpecError(name, f'must be a number, got {value!r}')
    value = float(value)
    if not math.isfinite(value) or value < 0.0:
        raise ImuSpecError(name, f'must be finite and >= 0, got {value!r}')
    return value


def _check_vec3(name: str, value: Any) -> Vec3:
    if isinstance(value, (str, bytes)):
        raise ImuSpecError(name, f'must be 3 numbers, got {value!r}')
    try:
        items = list(value)
    except TypeError:
        raise ImuSpecError(name, f'must be 3 numbers, got {value!r}') from None
    if len(items) != 3:
        raise ImuSpecError(name, f'must be 3 numbers (x, y, z in FRD), got {len(items)}: {value!r}')
    if any(isinstance(v, bool) or not isinstance(v, numbers.Real) for v in items):
        raise ImuSpecError(name, f'must be 3 numbers, got {value!r}')
    out = tuple(float(v) for v in items)
    if not all(math.isfinite(v) for v in out):
        raise ImuSpecError(name, f'must be 3 finite numbers, got {value!r}')
    return out  # type: ignore[return-value]


@dataclass(frozen=True)
class ImuSpec:
    """Error parameters of the IMU (immutable; validated on construction, SI units).

    Attributes
    ----------
    accel_noise_std_m_s2 : float
        Per-sample white-noise standard deviation of each accelerometer axis [m/s^2], >= 0.
    gyro_noise_std_rad_s : float
        Per-sample white-noise standard deviation of each gyro axis [rad/s], >= 0.
    accel_bias_m_s2 : 3 floats
        Constant accelerometer bias, body FRD (x forward, y right, z down) [m/s^2].
    gyro_bias_rad_s : 3 floats
        Constant gyro bias, body FRD [rad/s].
    seed : int
        Seed (>= 0) of the noise stream.

    Raises
    ------
    ImuSpecError
        (a ValueError) naming the bad field: a negative, NaN or infinite std, a bias that is not
        3 finite numbers, a seed that is not a non-negative integer.
    """

    accel_noise_std_m_s2: float = 0.0
    gyro_noise_std_rad_s: float = 0.0
    accel_bias_m_s2: Vec3 = _ZERO3
    gyro_bias_rad_s: Vec3 = _ZERO3
    seed: int = 0

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, 'accel_noise_std_m_s2',
             _check_std('accel_noise_std_m_s2', self.accel_noise_std_m_s2))
        set_(self, 'gyro_noise_std_rad_s',
             _check_std('gyro_noise_std_rad_s', self.gyro_noise_std_rad_s))
        set_(self, 'accel_bias_m_s2', _check_vec3('accel_bias_m_s2', self.accel_bias_m_s2))
        set_(self, 'gyro_bias_rad_s', _check_vec3('gyro_bias_rad_s', self.gyro_bias_rad_s))
        seed = self.seed
        if isinstance(seed, bool):
            raise ImuSpecError('seed', f'must be an integer, got {seed!r}')
        try:
            seed = operator.index(seed)
        except TypeError:
            raise ImuSpecError('seed', f'must be an integer, got {seed!r}') from None
        if seed < 0:
            raise ImuSpecError('seed', f'must be >= 0, got {seed}')
        set_(self, 'seed', int(seed))

    @property
    def noise_free(self) -> bool:
        """No white noise on either sensor (the biases may still be non-zero)."""
        return self.accel_noise_std_m_s2 == 0.0 and self.gyro_noise_std_rad_s == 0.0

    @property
    def accel_mean_square_error_m2_s4(self) -> Vec3:
        """E[(a_meas - f)^2] per axis = sigma_a^2 + b_a,i^2 [m^2/s^4] (same in FRD and FLU)."""
        s2 = self.accel_noise_std_m_s2 ** 2
        return tuple(s2 + b * b for b in self.accel_bias_m_s2)  # type: ignore[return-value]

    @property
    def gyro_mean_square_error_rad2_s2(self) -> Vec3:
        """E[(w_meas - w)^2] per axis = sigma_w^2 + b_w,i^2 [rad^2/s^2] (same in FRD and FLU)."""
        s2 = self.gyro_noise_std_rad_s ** 2
        return tuple(s2 + b * b for b in self.gyro_bias_rad_s)  # type: ignore[return-value]


class Imu:
    """The IMU of :class:`ImuSpec`: truth (FRD) in, measurement (FRD) out; see the module doc.

    Parameters
    ----------
    spec : ImuSpec
    block_samples : int
        Samples of noise drawn at a time for :meth:`measure` (speed only; the stream is the same
        for any block size).
    """

    def __init__(self, spec: ImuSpec, *, block_samples: int = 256) -> None:
        if block_samples < 1:
            raise ValueError(f'block_samples must be >= 1, got {block_samples}')
        self._block = _DRAWS_PER_SAMPLE * int(block_samples)
        self._apply(spec)
        self.reset()

    def _apply(self, spec: ImuSpec) -> None:
        if not isinstance(spec, ImuSpec):
            raise TypeError(f'spec must be an ImuSpec, got {type(spec).__name__}')
        self._spec = spec
        self._sa = spec.accel_noise_std_m_s2
        self._sg = spec.gyro_noise_std_rad_s
        self._ab = spec.accel_bias_m_s2
        self._gb = spec.gyro_bias_rad_s
        self._noise_free = spec.noise_free

    @property
    def spec(self) -> ImuSpec:
        return self._spec

    def reset(self) -> None:
        """Restart the noise stream at the seed (the next sample is sample 0 again)."""
        self._gen = np.random.Generator(np.random.PCG64(self._spec.seed))
        self._buf: list[float] = []   # standard normals drawn ahead, a multiple of 6
        self._pos = 0                 # next unused entry of _buf (a multiple of 6)

    def reconfigure(self, spec: ImuSpec) -> None:
        """Use new noise and bias values from the next sample on.

        With the same seed the noise stream goes on where it was; with another seed it restarts
        at the new seed (as after :meth:`reset`).
        """
        reseed = spec.seed != self._spec.seed if isinstance(spec, ImuSpec) else False
        self._apply(spec)
        if reseed:
            self.reset()

    def measure(self, specific_force_body_frd: Sequence[float],
                omega_body_frd: Sequence[float]) -> tuple[Vec3, Vec3]:
        """One IMU sample.

        Parameters
        ----------
        specific_force_body_frd : 3 floats
            True specific force at the CG, body FRD [m/s^2].
        omega_body_frd : 3 floats
            True inertial angular velocity of the body, body FRD [rad/s].

        Returns
        -------
        (accel_frd, gyro_frd) : two 3-tuples of floats
            Measured specific force [m/s^2] and angular rate [rad/s], body FRD.
        """
        fx, fy, fz = specific_force_body_frd
        wx, wy, wz = omega_body_frd
        ab, gb = self._ab, self._gb
        if self._noise_free:
            return ((fx + ab[0], fy + ab[1], fz + ab[2]),
                    (wx + gb[0], wy + gb[1], wz + gb[2]))
        z, i = self._buf, self._pos
        if i >= len(z):
            z = self._buf = self._gen.standard_normal(self._block).tolist()
            i = 0
        self._pos = i + _DRAWS_PER_SAMPLE
        sa, sg = self._sa, self._sg
        return ((fx + ab[0] + sa * z[i], fy + ab[1] + sa * z[i + 1], fz + ab[2] + sa * z[i + 2]),
                (wx + gb[0] + sg * z[i + 3], wy + gb[1] + sg * z[i + 4],
                 wz + gb[2] + sg * z[i + 5]))

    def measure_series(self, specific_force_body_frd: Any,
                       omega_body_frd: Any) -> tuple[np.ndarray, np.ndarray]:
        """N IMU samples at once (headless runs); the same numbers as N calls of :meth:`measure`.

        Parameters
        ----------
        specific_force_body_frd : array-like, shape (N, 3)
            True specific force at the CG, body FRD [m/s^2], one row per sample.
        omega_body_frd : array-like, shape (N, 3)
            True inertial angular velocity, body FRD [rad/s].

        Returns
        -------
        (accel_frd, gyro_frd) : two float arrays of shape (N, 3)
            Measured specific force [m/s^2] and angular rate [rad/s], body FRD (new arrays).

        Raises
        ------
        ValueError
            If an input is not of shape (N, 3) or the two differ in N.
        """
        f = _as_rows('specific_force_body_frd', specific_force_body_frd)
        w = _as_rows('omega_body_frd', omega_body_frd)
        if f.shape[0] != w.shape[0]:
            raise ValueError(f'specific_force_body_frd has {f.shape[0]} rows, omega_body_frd '
                             f'{w.shape[0]}; expected the same number of samples')
        accel = f + np.asarray(self._ab)
        gyro = w + np.asarray(self._gb)
        n = f.shape[0]
        if self._noise_free or n == 0:
            return accel, gyro
        z = self._draw(_DRAWS_PER_SAMPLE * n).reshape(n, _DRAWS_PER_SAMPLE)
        accel += self._sa * z[:, :3]
        gyro += self._sg * z[:, 3:]
        return accel, gyro

    def _draw(self, n: int) -> np.ndarray:
        """The next n standard normals of the stream (what is buffered first, then fresh ones)."""
        i, buf = self._pos, self._buf
        left = len(buf) - i
        if left >= n:
            self._pos = i + n
            return np.array(buf[i:i + n], dtype=float)
        head = np.array(buf[i:], dtype=float)
        self._buf, self._pos = [], 0
        return np.concatenate((head, self._gen.standard_normal(n - left)))


def _as_rows(name: str, value: Any) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f'{name}: expected shape (N, 3), got {arr.shape}')
    return arr

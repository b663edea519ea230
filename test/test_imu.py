"""The core IMU error model (aerobee_sim.sensors.imu) and its headless helper; no rclpy.

Statistical checks use bounds that a correct model fails with probability of order 1e-5 per
assertion (4 sigma for means and correlations, chi-square quantiles at 1e-6 for variances), and
the streams are seeded, so the outcome is fixed.
"""
import dataclasses
import math

import numpy as np
import pytest
from scipy.stats import chi2

from aerobee_sim.results.timeseries import imu_series
from aerobee_sim.interface import conversions, params
from aerobee_sim.sensors.imu import Imu, ImuSpec, ImuSpecError
from aerobee_sim.simulation.outputs import Snapshot

G0 = 9.80665
DEG = math.pi / 180.0
# On the tower at 88 deg elevation, at rest: +g along the upward axis, in FRD (z down).
F_TOWER_FRD = (G0 * math.sin(88 * DEG), 0.0, -G0 * math.cos(88 * DEG))
W_SPIN_FRD = (2.0 * math.pi, 0.01, -0.02)


def _truth(n, seed=1):
    rng = np.random.default_rng(seed)
    return rng.normal(0.0, 20.0, (n, 3)), rng.normal(0.0, 3.0, (n, 3))


# --- exactness -----------------------------------------------------------------------------------
def test_imu_zero_noise_and_bias_returns_truth_exactly():
    imu = Imu(ImuSpec())
    assert imu.measure(F_TOWER_FRD, W_SPIN_FRD) == (F_TOWER_FRD, W_SPIN_FRD)
    f, w = _truth(50)
    a, g = imu.measure_series(f, w)
    assert np.array_equal(a, f) and np.array_equal(g, w)
    assert a is not f and g is not w


def test_imu_bias_adds_exactly_in_frd():
    ba, bg = (0.1, -0.2, 0.3), (0.01, 0.02, -0.03)
    imu = Imu(ImuSpec(accel_bias_m_s2=ba, gyro_bias_rad_s=bg))
    accel, gyro = imu.measure(F_TOWER_FRD, W_SPIN_FRD)
    assert accel == tuple(f + b for f, b in zip(F_TOWER_FRD, ba))
    assert gyro == tuple(w + b for w, b in zip(W_SPIN_FRD, bg))
    f, w = _truth(20)
    a, g = imu.measure_series(f, w)
    assert np.array_equal(a, f + np.array(ba)) and np.array_equal(g, w + np.array(bg))


# --- noise statistics ----------------------------------------------------------------------------
def _check_white_noise(err, sigma):
    n = err.shape[0]
    mean = err.mean(axis=0)
    assert np.all(np.abs(mean) < 4.0 * sigma / math.sqrt(n)), mean
    # (n - 1) s^2 / sigma^2 ~ chi-square with n - 1 degrees of freedom.
    stat = (n - 1) * err.var(axis=0, ddof=1) / sigma ** 2
    low, high = chi2.ppf(1e-6, n - 1), chi2.ppf(1.0 - 1e-6, n - 1)
    assert np.all((low < stat) & (stat < high)), (stat, low, high)
    # Axes independent: correlation coefficients of independent samples have std ~ 1/sqrt(n).
    r = np.corrcoef(err.T)
    off = r[~np.eye(err.shape[1], dtype=bool)]
    assert np.all(np.abs(off) < 4.0 / math.sqrt(n)), r


def test_imu_noise_mean_std_and_independence_within_statistical_bounds():
    sa, sg, n = 0.5, 0.01, 20000
    ba, bg = (0.1, -0.2, 0.3), (1e-3, 0.0, -2e-3)
    spec = ImuSpec(accel_noise_std_m_s2=sa, gyro_noise_std_rad_s=sg, accel_bias_m_s2=ba,
                   gyro_bias_rad_s=bg, seed=7)
    f, w = _truth(n)
    a, g = Imu(spec).measure_series(f, w)
    ea, eg = a - f - np.array(ba), g - w - np.array(bg)
    _check_white_noise(ea, sa)
    _check_white_noise(eg, sg)
    # Accel and gyro noise are independent of each other too.
    _check_white_noise(np.hstack((ea / sa, eg / sg)), 1.0)
    # The per-sample path draws the same numbers.
    imu = Imu(spec)
    one = [imu.measure(f[k], w[k]) for k in range(n)]
    assert np.array_equal(np.array([x[0] for x in one]), a)
    assert np.array_equal(np.array([x[1] for x in one]), g)


def test_imu_mean_square_error_is_sigma2_plus_bias2_per_axis():
    spec = ImuSpec(accel_noise_std_m_s2=0.5, gyro_noise_std_rad_s=0.01,
                   accel_bias_m_s2=(0.1, -0.2, 0.3), gyro_bias_rad_s=(0.0, 0.0, 0.02))
    assert spec.accel_mean_square_error_m2_s4 == pytest.approx((0.26, 0.29, 0.34))
    assert spec.gyro_mean_square_error_rad2_s2 == pytest.approx((1e-4, 1e-4, 5e-4))


# --- the random stream ---------------------------------------------------------------------------
NOISY = ImuSpec(accel_noise_std_m_s2=0.5, gyro_noise_std_rad_s=0.01, seed=42)


def _stream(imu, k=40):
    return [imu.measure(F_TOWER_FRD, W_SPIN_FRD) for _ in range(k)]


def test_imu_same_seed_same_stream_other_seed_differs():
    assert _stream(Imu(NOISY)) == _stream(Imu(NOISY))
    other = _stream(Imu(dataclasses.replace(NOISY, seed=43)))
    mine = _stream(Imu(NOISY))
    assert all(a != b for (a, _), (b, _) in zip(mine, other))
    assert all(a != b for (_, a), (_, b) in zip(mine, other))


def test_imu_reset_restarts_the_stream():
    imu = Imu(NOISY, block_samples=16)
    first = _stream(imu, 50)           # crosses the 16-sample blocks
    assert _stream(imu, 5) != first[:5]
    imu.reset()
    assert _stream(imu, 50) == first
    f, w = _truth(30)
    imu.reset()
    a, g = imu.measure_series(f, w)
    imu.measure_series(f, w)
    imu.reset()
    a2, g2 = imu.measure_series(f, w)
    assert np.array_equal(a, a2) and np.array_equal(g, g2)


def test_imu_stream_independent_of_block_size_and_of_mixing_series_with_single_samples():
    f, w = _truth(1000)
    ref_a, ref_g = Imu(NOISY).measure_series(f, w)
    for block in (1, 7, 256, 5000):
        imu = Imu(NOISY, block_samples=block)
        parts_a, parts_g = [], []
        for lo, hi in ((0, 3), (3, 3), (3, 500), (500, 511), (511, 1000)):
            if hi - lo == 11:   # a run of single samples in the middle
                one = [imu.measure(f[k], w[k]) for k in range(lo, hi)]
                parts_a.append(np.array([x[0] for x in one]))
                parts_g.append(np.array([x[1] for x in one]))
            else:
                a, g = imu.measure_series(f[lo:hi], w[lo:hi])
                parts_a.append(a.reshape(-1, 3))
                parts_g.append(g.reshape(-1, 3))
        assert np.array_equal(np.vstack(parts_a), ref_a), block
        assert np.array_equal(np.vstack(parts_g), ref_g), block


def test_imu_accel_noise_does_not_depend_on_gyro_noise_being_on():
    with_gyro = _stream(Imu(NOISY))
    without = _stream(Imu(dataclasses.replace(NOISY, gyro_noise_std_rad_s=0.0)))
    assert [a for a, _ in with_gyro] == [a for a, _ in without]
    assert all(g == W_SPIN_FRD for _, g in without)


def test_imu_reconfigure_keeps_the_stream_for_the_same_seed_and_restarts_for_another():
    ref = _stream(Imu(NOISY), 20)
    imu = Imu(NOISY)
    head = _stream(imu, 10)
    imu.reconfigure(dataclasses.replace(NOISY, accel_bias_m_s2=(1.0, 0.0, 0.0)))
    tail = _stream(imu, 10)
    assert head == ref[:10]
    for (a, g), (a_ref, g_ref) in zip(tail, ref[10:]):
        assert g == g_ref and a[1:] == a_ref[1:]
        assert a[0] == pytest.approx(a_ref[0] + 1.0, abs=1e-12)
    imu.reconfigure(dataclasses.replace(NOISY, seed=5))
    assert _stream(imu, 5) == _stream(Imu(dataclasses.replace(NOISY, seed=5)), 5)


def test_imu_noise_free_spec_draws_nothing():
    imu = Imu(ImuSpec(seed=NOISY.seed))
    _stream(imu, 10)
    imu.reconfigure(NOISY)
    assert _stream(imu, 10) == _stream(Imu(NOISY), 10)


def test_imu_measure_series_checks_shapes():
    imu = Imu(NOISY)
    with pytest.raises(ValueError, match='specific_force_body_frd'):
        imu.measure_series(np.zeros((4, 2)), np.zeros((4, 3)))
    with pytest.raises(ValueError, match='omega_body_frd'):
        imu.measure_series(np.zeros((4, 3)), np.zeros(3))
    with pytest.raises(ValueError, match='same number'):
        imu.measure_series(np.zeros((4, 3)), np.zeros((5, 3)))
    a, g = imu.measure_series(np.zeros((0, 3)), np.zeros((0, 3)))
    assert a.shape == g.shape == (0, 3)


# --- the spec ------------------------------------------------------------------------------------
@pytest.mark.parametrize('kwargs, field', [
    ({'accel_noise_std_m_s2': -0.1}, 'accel_noise_std_m_s2'),
    ({'accel_noise_std_m_s2': math.nan}, 'accel_noise_std_m_s2'),
    ({'gyro_noise_std_rad_s': math.inf}, 'gyro_noise_std_rad_s'),
    ({'gyro_noise_std_rad_s': -1e-9}, 'gyro_noise_std_rad_s'),
    ({'gyro_noise_std_rad_s': True}, 'gyro_noise_std_rad_s'),
    ({'accel_noise_std_m_s2': '0.1'}, 'accel_noise_std_m_s2'),
    ({'accel_bias_m_s2': (0.0, math.nan, 0.0)}, 'accel_bias_m_s2'),
    ({'accel_bias_m_s2': (0.1, 0.2)}, 'accel_bias_m_s2'),
    ({'accel_bias_m_s2': 0.1}, 'accel_bias_m_s2'),
    ({'gyro_bias_rad_s': [0.0, 0.0, 0.0, 0.0]}, 'gyro_bias_rad_s'),
    ({'gyro_bias_rad_s': (0.0, -math.inf, 0.0)}, 'gyro_bias_rad_s'),
    ({'gyro_bias_rad_s': 'xyz'}, 'gyro_bias_rad_s'),
    ({'seed': -1}, 'seed'),
    ({'seed': 1.5}, 'seed'),
    ({'seed': False}, 'seed'),
])
def test_imu_spec_rejects_bad_fields_naming_them(kwargs, field):
    with pytest.raises(ImuSpecError, match=field) as info:
        ImuSpec(**kwargs)
    assert info.value.field == field
    assert isinstance(info.value, ValueError)


def test_imu_spec_is_immutable_and_normalised():
    spec = ImuSpec(accel_noise_std_m_s2=1, accel_bias_m_s2=[1, 2, 3], gyro_bias_rad_s=np.zeros(3),
                   seed=np.int64(3))
    assert spec.accel_noise_std_m_s2 == 1.0 and isinstance(spec.accel_noise_std_m_s2, float)
    assert spec.accel_bias_m_s2 == (1.0, 2.0, 3.0) and spec.gyro_bias_rad_s == (0.0, 0.0, 0.0)
    assert type(spec.seed) is int
    hash(spec)
    with pytest.raises(dataclasses.FrozenInstanceError):
        spec.seed = 4
    assert ImuSpec().noise_free and not NOISY.noise_free
    with pytest.raises(TypeError):
        Imu({'seed': 1})


# --- the node's FLU parameters -> core FRD -------------------------------------------------------
def test_sim_node_imu_spec_converts_flu_bias_parameters_to_frd():
    settings = params.validate({'imu_accel_noise_std_m_s2': 0.5, 'imu_gyro_noise_std_rad_s': 0.01,
                                'imu_accel_bias_m_s2': [0.1, -0.2, 0.3],
                                'imu_gyro_bias_rad_s': [0.01, 0.02, -0.03],
                                'imu_noise_seed': 7})
    spec = params.imu_spec(settings)
    # FLU -> FRD is a half turn about x: x stays, y and z change sign.
    assert spec.accel_bias_m_s2 == (0.1, 0.2, -0.3)
    assert spec.gyro_bias_rad_s == (0.01, -0.02, 0.03)
    assert (spec.accel_noise_std_m_s2, spec.gyro_noise_std_rad_s, spec.seed) == (0.5, 0.01, 7)
    assert params.imu_spec(params.validate({})) == ImuSpec()


def test_sim_node_imu_pipeline_adds_the_flu_bias_parameter_in_flu():
    """The node's path: FRD truth -> core model (FRD bias) -> frd_to_flu = FLU truth + FLU bias."""
    ba_flu, bg_flu = (0.1, -0.2, 0.3), (0.01, 0.02, -0.03)
    settings = params.validate({'imu_accel_bias_m_s2': list(ba_flu),
                                'imu_gyro_bias_rad_s': list(bg_flu)})
    imu = Imu(params.imu_spec(settings))
    accel, gyro = imu.measure(F_TOWER_FRD, W_SPIN_FRD)
    f_flu, w_flu = conversions.frd_to_flu(F_TOWER_FRD), conversions.frd_to_flu(W_SPIN_FRD)
    assert conversions.frd_to_flu(accel) == pytest.approx(
        tuple(f + b for f, b in zip(f_flu, ba_flu)), abs=1e-15)
    assert conversions.frd_to_flu(gyro) == pytest.approx(
        tuple(w + b for w, b in zip(w_flu, bg_flu)), abs=1e-15)
    # On the tower: +g sin 88 deg along FLU x, +g cos 88 deg along FLU z, plus the FLU bias.
    assert conversions.frd_to_flu(accel) == pytest.approx(
        (G0 * math.sin(88 * DEG) + 0.1, -0.2, G0 * math.cos(88 * DEG) + 0.3), abs=1e-12)


# --- headless helper -----------------------------------------------------------------------------
def _snapshot(t, f, w):
    values = {fl.name: 0.0 for fl in dataclasses.fields(Snapshot)}
    # a gyro measures the rate wrt inertial space; the Earth-relative rate is offset to show
    # which one the series reads
    values.update(t_s=t, phase='free', launched=True, specific_force_body_m_s2=tuple(f),
                  omega_inertial_body_rad_s=tuple(w),
                  omega_body_rad_s=tuple(c - 7.3e-5 for c in w))
    return Snapshot(**values)


def test_imu_series_of_snapshots_uses_their_frd_truth_and_the_seed():
    f, w = _truth(200, seed=3)
    snaps = [_snapshot(0.01 * k, f[k], w[k]) for k in range(len(f))]
    spec = ImuSpec(accel_noise_std_m_s2=0.2, gyro_noise_std_rad_s=0.003,
                   accel_bias_m_s2=(0.0, 0.0, 0.05), seed=11)
    accel, gyro = imu_series(snaps, spec)
    ref_a, ref_g = Imu(spec).measure_series(f, w)
    assert accel.shape == gyro.shape == (200, 3)
    assert np.array_equal(accel, ref_a) and np.array_equal(gyro, ref_g)
    again = imu_series(snaps, spec)           # reproducible: a fresh stream from the seed
    assert np.array_equal(again[0], accel) and np.array_equal(again[1], gyro)
    exact = imu_series(snaps, ImuSpec())
    assert np.array_equal(exact[0], f) and np.array_equal(exact[1], w)
    empty = imu_series([], spec)
    assert empty[0].shape == empty[1].shape == (0, 3)

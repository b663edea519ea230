"""The sensor models chosen once from sim_node's parameters (aerobee_sim.sensors.suite), no ROS.

References: the barometer's first sample after a reset is truth + bias + sigma z0, z0 the first
standard normal of numpy's PCG64 at the seed; the fix covariance is the spec's
diag(sigma_h^2, sigma_h^2, sigma_v^2); an export limit of 0 is none.
"""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from aerobee_sim.interface import params
from aerobee_sim.sensors.gnss import COCOM_HEIGHT_M
from aerobee_sim.sensors.suite import SensorSuite


def _snap(p=90000.0, lat=37.84, lon=-75.48, h=1000.0, v=(0.0, 0.0, -10.0)):
    return SimpleNamespace(pressure_pa=p, latitude_deg=lat, longitude_deg=lon, altitude_m=h,
                           velocity_ned_m_s=v)


def test_parameters_build_the_suite_at_the_stream_rates():
    spec = params.sensor_suite_spec(params.validate({
        'air_data_rate_hz': 10.0, 'navsat_rate_hz': 5.0, 'baro_bias_pa': 12.0,
        'gnss_vertical_std_m': 4.0, 'gnss_max_height_m': COCOM_HEIGHT_M}))
    assert spec.barometer.rate_hz == 10.0 and spec.barometer.bias_pa == 12.0
    assert spec.gnss.rate_hz == 5.0 and spec.gnss.covariance_enu_m2 == (0.0, 0.0, 16.0)
    assert spec.gnss.max_height_m == COCOM_HEIGHT_M and spec.gnss.max_speed_m_s is None  # 0: none
    # 0 = publish_rate_hz for the air data (the default)
    assert params.sensor_suite_spec(params.validate({})).barometer.rate_hz == 100.0


def test_reset_restarts_the_barometer_and_gnss_at_their_seeds():
    sigma, bias, seed = 3.0, 50.0, 11
    suite = SensorSuite(params.sensor_suite_spec(params.validate({
        'baro_noise_std_pa': sigma, 'baro_bias_pa': bias, 'baro_noise_seed': seed,
        'baro_time_constant_s': 1.0})))
    z0 = np.random.Generator(np.random.PCG64(seed)).standard_normal()
    first = suite.static_pressure_pa(_snap())
    assert first == pytest.approx(90000.0 + bias + sigma * z0, abs=1e-9)
    suite.static_pressure_pa(_snap(p=80000.0))      # the lag moves off 90000
    suite.reset()
    assert suite.static_pressure_pa(_snap()) == pytest.approx(first, abs=1e-9)


def test_a_changed_barometer_spec_builds_it_again_and_the_imu_reconfigures():
    values = {'baro_bias_pa': 1.0}
    suite = SensorSuite(params.sensor_suite_spec(params.validate(values)))
    baro = suite.barometer
    suite.reconfigure(params.sensor_suite_spec(params.validate(values)))
    assert suite.barometer is baro                   # same spec: kept (its lag state too)
    suite.reconfigure(params.sensor_suite_spec(params.validate({'baro_bias_pa': 2.0})))
    assert suite.barometer is not baro and suite.static_pressure_pa(_snap()) == 90002.0


def test_no_fix_above_the_speed_limit_given():
    suite = SensorSuite(params.sensor_suite_spec(params.validate({'gnss_max_speed_m_s': 100.0})))
    assert suite.fix(_snap(v=(0.0, 60.0, -79.0))).fix          # 99.2 m/s
    fix = suite.fix(_snap(v=(0.0, 60.0, -81.0)))               # 100.8 m/s
    assert not fix.fix and math.isnan(fix.latitude_deg)

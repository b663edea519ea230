"""sim_node's streams at their own rates, the barometer and GNSS models on their topics, and the
bodies flown apart after a separation (launch-free rclpy tests).

References: a stream at rate f on the physics grid has the stamps k / f (k = 0, 1, ...) up to the
impact and the impact instant itself; the barometer reads truth + bias (no noise), its variance
sigma^2 + b^2; a GNSS fix is the truth + N(0, sigma^2) per axis (white), NO_FIX above the height
limit; a separated body's samples start at its separation event and end at its impact event.
"""
import json
import math

import pytest

from nav_msgs.msg import Odometry
from sensor_msgs.msg import FluidPressure, Imu, NavSatFix, NavSatStatus
from std_msgs.msg import Float64, String

from aerobee_sim.interface import topics
from aerobee_sim.ros import qos
from aerobee_sim.interface.params import ParameterError
from aerobee_sim.ros.sim_node import EXACT_VARIANCE, seconds_from_stamp

SENSOR = qos.subscriber_qos('sensor', 5000)
# Ten times real time: at most some 50 samples of a stream per tick, within the writers' history
# (reliable, keep last 100), so a probe receives every one (at factor 0 a fast IMU outruns it);
# fewer than 5000 of a stream in a flight (the probe's depth).
FAST = 10.0


def wait_matched(h, node, *names, timeout_s=5.0):
    by_topic = {p.topic_name.lstrip('/'): p for p in node.publishers}
    pubs = [by_topic[name] for name in names]
    assert h.spin_until(lambda: all(p.get_subscription_count() > 0 for p in pubs), timeout_s)


def fly(h, node, received, timeout_s=60.0):
    """Launch, fly to the end, and wait until every collected message has arrived."""
    from std_srvs.srv import Trigger
    assert h.call(Trigger, topics.LAUNCH_SERVICE, Trigger.Request()).success
    assert h.spin_until(lambda: node._halted, timeout_s)
    assert h.spin_until(lambda: all(len(msgs) == node.published[name]
                                    for name, msgs in received.items()), 30.0), \
        {name: (len(msgs), node.published[name]) for name, msgs in received.items()}


def expected_stamps(rate_hz, t_end_s):
    """k / rate up to t_end, then t_end itself when it is off that grid."""
    n = math.floor(t_end_s * rate_hz + 1e-6)
    stamps = [k / rate_hz for k in range(n + 1)]
    if abs(stamps[-1] - t_end_s) > 1e-9:
        stamps.append(t_end_s)
    return stamps


def test_each_stream_publishes_at_its_own_rate_with_exact_stamps(harness, fake_factory):
    node = harness.sim_node(fake_factory(), auto_launch=False, real_time_factor=FAST,
                            imu_rate_hz=125.0, odom_rate_hz=50.0, air_data_rate_hz=10.0,
                            navsat_rate_hz=5.0)
    received = {name: harness.collect(name, msg_type, SENSOR) for name, msg_type in (
        (topics.IMU_TOPIC, Imu), (topics.ODOM_TOPIC, Odometry),
        (topics.STATIC_PRESSURE_TOPIC, FluidPressure), (topics.NAVSAT_TOPIC, NavSatFix),
        (topics.MACH_TOPIC, Float64))}
    wait_matched(harness, node, *received)
    fly(harness, node, received)
    t_end = node.simulator.t_s
    for name, rate in ((topics.IMU_TOPIC, 125.0), (topics.ODOM_TOPIC, 50.0),
                       (topics.STATIC_PRESSURE_TOPIC, 10.0), (topics.NAVSAT_TOPIC, 5.0)):
        stamps = [seconds_from_stamp(m.header.stamp) for m in received[name]]
        assert stamps == pytest.approx(expected_stamps(rate, t_end), abs=1e-9), name
    # The unstamped air data go with the stamped ones: one value per air data instant.
    assert len(received[topics.MACH_TOPIC]) == len(received[topics.STATIC_PRESSURE_TOPIC])
    # The same group shares its rate: pose and twist with odom.
    assert node.published[topics.POSE_TOPIC] == node.published[topics.ODOM_TOPIC]


@pytest.mark.parametrize('overrides, name', [
    ({'imu_rate_hz': 300.0}, 'imu_rate_hz'),               # 500 / 300 steps
    ({'navsat_rate_hz': 3.0}, 'navsat_rate_hz'),
    ({'air_data_rate_hz': 1000.0}, 'air_data_rate_hz'),    # faster than the physics
    ({'physics_rate_hz': 400.0}, 'imu_rate_hz'),           # the 500 Hz IMU default off the grid
    ({'clock_rate_hz': 7.0}, 'clock_rate_hz'),
    ({'lockstep_control': True, 'air_data_rate_hz': 10.0}, 'control_period_s'),
])
def test_a_rate_off_the_physics_grid_refuses_start_naming_the_parameter(ros_context, fake_factory,
                                                                       overrides, name):
    from rclpy.parameter import Parameter
    from aerobee_sim.ros.sim_node import SimNode
    with pytest.raises(ParameterError) as info:
        SimNode(simulator_factory=fake_factory(), context=ros_context,
                parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()])
    assert info.value.name == name


def test_barometer_reads_truth_plus_bias_and_its_variance_is_the_models(harness, fake_factory):
    # The stand-in's static pressure is 101325 Pa throughout: a lag changes nothing, so each
    # sample is 101325 + bias + noise.
    sigma, bias = 20.0, 150.0
    node = harness.sim_node(fake_factory(), auto_launch=False, real_time_factor=FAST,
                            air_data_rate_hz=100.0, baro_noise_std_pa=sigma, baro_bias_pa=bias,
                            baro_time_constant_s=0.5, baro_noise_seed=7)
    received = {topics.STATIC_PRESSURE_TOPIC: harness.collect(
        topics.STATIC_PRESSURE_TOPIC, FluidPressure, SENSOR)}
    wait_matched(harness, node, topics.STATIC_PRESSURE_TOPIC)
    fly(harness, node, received)
    msgs = received[topics.STATIC_PRESSURE_TOPIC]
    errors = [m.fluid_pressure - 101325.0 - bias for m in msgs]
    n = len(errors)
    assert n > 500
    mean = sum(errors) / n
    std = math.sqrt(sum((e - mean) ** 2 for e in errors) / (n - 1))
    # Sample mean within 4 standard errors; sample std within 4 of its standard errors
    # (sigma / sqrt(2 (n - 1))).
    assert abs(mean) < 4 * sigma / math.sqrt(n)
    assert abs(std - sigma) < 4 * sigma / math.sqrt(2 * (n - 1))
    assert all(m.variance == pytest.approx(sigma ** 2 + bias ** 2) for m in msgs)


def test_gnss_fix_noise_covariance_and_no_fix_above_the_height_limit(harness, fake_factory):
    sigma_h, sigma_v, limit = 3.0, 5.0, 400.0
    node = harness.sim_node(fake_factory(), auto_launch=False, real_time_factor=FAST,
                            navsat_rate_hz=100.0, gnss_horizontal_std_m=sigma_h,
                            gnss_vertical_std_m=sigma_v, gnss_max_height_m=limit,
                            gnss_noise_seed=3)
    received = {name: harness.collect(name, t, SENSOR) for name, t in (
        (topics.NAVSAT_TOPIC, NavSatFix), (topics.ODOM_TOPIC, Odometry))}
    wait_matched(harness, node, *received)
    fly(harness, node, received)
    # The truth at each fix's stamp: the odom sample of that stamp (ENU z = height above the
    # launch point, at height 0 in the stand-in).
    truth = {m.header.stamp.sec * 10 ** 9 + m.header.stamp.nanosec: m.pose.pose.position.z
             for m in received[topics.ODOM_TOPIC]}
    ups, no_fix = [], 0
    for fix in received[topics.NAVSAT_TOPIC]:
        z = truth[fix.header.stamp.sec * 10 ** 9 + fix.header.stamp.nanosec]
        if z > limit:
            no_fix += 1
            assert fix.status.status == NavSatStatus.STATUS_NO_FIX
            assert math.isnan(fix.latitude) and math.isnan(fix.altitude)
            assert fix.position_covariance_type == NavSatFix.COVARIANCE_TYPE_UNKNOWN
            continue
        assert fix.status.status == NavSatStatus.STATUS_FIX
        assert fix.position_covariance_type == NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
        assert list(fix.position_covariance) == pytest.approx(
            [sigma_h ** 2, 0, 0, 0, sigma_h ** 2, 0, 0, 0, sigma_v ** 2])
        ups.append(fix.altitude - z)
    assert no_fix > 100 and len(ups) > 100
    n = len(ups)
    std = math.sqrt(sum(u * u for u in ups) / n)
    assert abs(std - sigma_v) < 4 * sigma_v / math.sqrt(2 * n)


def test_gnss_and_barometer_default_to_the_truth_with_an_exact_covariance(harness, fake_factory):
    node = harness.sim_node(fake_factory(), real_time_factor=0.0)
    fixes = harness.collect(topics.NAVSAT_TOPIC, NavSatFix, SENSOR)
    baro = harness.collect(topics.STATIC_PRESSURE_TOPIC, FluidPressure, SENSOR)
    assert harness.spin_until(lambda: len(fixes) >= 2 and len(baro) >= 2, 20.0)
    assert all(f.status.status == NavSatStatus.STATUS_FIX for f in fixes)
    assert fixes[-1].position_covariance[0] == EXACT_VARIANCE
    assert baro[-1].fluid_pressure == 101325.0 and baro[-1].variance == EXACT_VARIANCE
    assert node.settings['navsat_rate_hz'] == 10.0


RECOVERY = 'aerobee150a_two_stage_recovery.yaml'


def test_recovery_flight_publishes_each_falling_body_and_its_events(harness, real_factory):
    # Fast: physics 200 Hz, few streams; the whole flight (to the payload's landing, some
    # 1400 s of sim time) at 100 times real time (the ascent runs as fast as the core can; the
    # descents, whose steps cost nothing, at most 5 s of sim time, 50 samples a body, per tick).
    node = harness.sim_node(real_factory, scenario=RECOVERY, auto_launch=False,
                            real_time_factor=100.0, physics_rate_hz=200.0, imu_rate_hz=10.0,
                            air_data_rate_hz=10.0, navsat_rate_hz=1.0, publish_rate_hz=10.0)
    events = harness.collect(topics.EVENTS_TOPIC, String, qos.subscriber_qos('events'))
    bodies = {name: harness.collect(topics.body_odom_topic(name), Odometry, SENSOR)
              for name in ('booster', 'payload')}
    odom = harness.collect(topics.ODOM_TOPIC, Odometry, SENSOR)
    wait_matched(harness, node, topics.body_odom_topic('payload'),
                 topics.body_odom_topic('booster'), topics.ODOM_TOPIC)
    from std_srvs.srv import Trigger
    assert harness.call(Trigger, topics.LAUNCH_SERVICE, Trigger.Request()).success
    assert harness.spin_until(lambda: node._halted, 240.0)
    received = {topics.EVENTS_TOPIC: events, topics.ODOM_TOPIC: odom,
                **{topics.body_odom_topic(n): m for n, m in bodies.items()}}
    assert harness.spin_until(lambda: all(len(m) == node.published[name]
                                          for name, m in received.items()), 30.0)
    by_name = {}
    for msg in events:
        event = json.loads(msg.data)
        by_name.setdefault(event['event'], event)
        assert event['event'] in topics.EVENT_NAMES
    for name in ('booster_separation', 'booster_impact', 'payload_separation', 'drogue_deploy',
                 'main_deploy', 'main_disreef', 'impact', 'payload_impact'):
        assert name in by_name, name
    # Each body: from its separation to its landing, in time order; nothing before.
    for body, sep, land in (('booster', 'booster_separation', 'booster_impact'),
                            ('payload', 'payload_separation', 'payload_impact')):
        stamps = [seconds_from_stamp(m.header.stamp) for m in bodies[body]]
        assert stamps[0] == pytest.approx(by_name[sep]['t_s'], abs=1e-9), body
        assert stamps[-1] == pytest.approx(by_name[land]['t_s'], abs=1e-9), body
        assert all(b > a for a, b in zip(stamps, stamps[1:])), body
        assert len(stamps) > 10
        assert bodies[body][0].child_frame_id == f'base_link_{body}'
    # The payload lands after the spent sustainer (the run ends with it) under its canopies:
    # its last samples descend at a few m/s, the sustainer's landing is far faster.
    assert by_name['payload_impact']['t_s'] > by_name['impact']['t_s']
    assert json.loads(events[-1].data)['event'] == 'payload_impact'
    v = bodies['payload'][-1].twist.twist.linear
    assert 1.0 < math.hypot(v.x, v.y, v.z) < 30.0
    # The payload's first sample is the rocket's state at the separation (same point).
    p0, sep_odom = bodies['payload'][0].pose.pose.position, by_name['payload_separation']
    assert p0.z == pytest.approx(sep_odom["position_enu_m"][2], abs=10.0)

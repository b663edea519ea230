"""sim_node behaviour on a stand-in simulator (test/ros/conftest.py FakeSimulator): topics and
types, stamps, /clock, events, commands, services, failure handling. Launch-free, in-process.

Physics-dependent checks (IMU on the tower, spin-up, batch agreement, real-time rates) run on the
real core in test_sim_node_core.py.
"""
import json
import math

import pytest

from geometry_msgs.msg import Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu
from std_msgs.msg import Float64, String
from std_srvs.srv import Empty, SetBool, Trigger

from aerobee_sim.interface import topics
from aerobee_sim.ros import qos
from aerobee_sim.ros.sim_node import HAVE_TF2_MSGS, seconds_from_stamp

pytestmark = pytest.mark.ros

DEG = math.pi / 180.0


def ns(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def events_of(messages):
    return [json.loads(m.data) for m in messages]


def wait_matched(h, node, *topic_names, timeout_s=5.0):
    """Wait until the node's publishers of ``topic_names`` see the probe's subscriptions."""
    by_topic = {p.topic_name.lstrip('/'): p for p in node.publishers}
    pubs = [by_topic[name.lstrip('/')] for name in topic_names]
    assert h.spin_until(lambda: all(p.get_subscription_count() > 0 for p in pubs), timeout_s)


def start_paused_flight(h, factory, **overrides):
    """A node waiting on the tower (auto_launch false) with probes matched, so nothing is missed."""
    node = h.sim_node(factory, auto_launch=False, **overrides)
    return node


def test_sim_node_topics_exist_with_their_types(harness, fake_factory):
    node = harness.sim_node(fake_factory(), auto_launch=False, publish_clock=True)
    expected = {('/' + s.name if not s.name.startswith('/') else s.name): s.type_name
                for s in topics.PUBLISHED if s.name != topics.TF_TOPIC}
    if HAVE_TF2_MSGS:
        expected[topics.TF_TOPIC] = 'tf2_msgs/msg/TFMessage'
    expected['/' + topics.SPIN_COMMAND_TOPIC] = 'std_msgs/msg/Float64'
    expected['/' + topics.DISTURBANCE_TOPIC] = 'geometry_msgs/msg/WrenchStamped'

    def all_there():
        found = dict(harness.probe.get_topic_names_and_types())
        return all(name in found and typ in found[name] for name, typ in expected.items())
    assert harness.spin_until(all_there, 10.0), dict(harness.probe.get_topic_names_and_types())
    services = dict(node.get_service_names_and_types())
    assert services['/reset'] == ['std_srvs/srv/Trigger']
    assert services['/pause'] == ['std_srvs/srv/SetBool']
    assert services['/launch'] == ['std_srvs/srv/Trigger']
    # Gazebo's names and type (gazebo_ros_init: std_srvs/srv/Empty), as a Gazebo-aware tool calls.
    for name in ('reset_simulation', 'pause_physics', 'unpause_physics'):
        assert services['/' + name] == ['std_srvs/srv/Empty']
    assert {'/' + spec.name for spec in topics.SERVICES} <= set(services)


def test_sim_node_namespace_applies_to_relative_names(harness, fake_factory):
    from rclpy.parameter import Parameter
    from aerobee_sim.ros.sim_node import SimNode
    node = SimNode(simulator_factory=fake_factory(), context=harness.context, namespace='/rocket1',
                   parameter_overrides=[Parameter('auto_launch', value=False)])
    harness._add(node)
    assert node.streams.pub_odom.topic_name == '/rocket1/odom'
    assert node.streams.pub_static_p.topic_name == '/rocket1/air/static_pressure'
    assert node.streams.pub_clock.topic_name == '/clock'


def test_sim_node_stamps_equal_sim_time_and_clock_is_monotonic(harness, fake_factory):
    # Every stream at one rate (publish_rate_hz): the same stamps on each.
    node = start_paused_flight(harness, fake_factory(), real_time_factor=0.0, publish_clock=True,
                               imu_rate_hz=0.0)
    odom = harness.collect(topics.ODOM_TOPIC, Odometry, qos.subscriber_qos('sensor', 5000))
    imu = harness.collect(topics.IMU_TOPIC, Imu, qos.subscriber_qos('sensor', 5000))
    clock = harness.collect(topics.CLOCK_TOPIC, Clock, qos.subscriber_qos('clock', 5000))
    wait_matched(harness, node, topics.ODOM_TOPIC, topics.IMU_TOPIC, topics.CLOCK_TOPIC)
    assert harness.call(Trigger, 'launch', Trigger.Request()).success
    assert harness.spin_until(lambda: node._halted, 20.0)
    # rclpy hands over one message per callback: let the probe drain its queues.
    assert harness.spin_until(lambda: len(odom) == len(imu) == len(clock)
                              == node.published[topics.ODOM_TOPIC], 30.0)
    assert len(odom) > 100
    # Publishing every 5th step of 2 ms: stamps are whole multiples of 10 ms (to the nanosecond),
    # except the final one at the impact instant.
    stamps = [ns(m.header.stamp) for m in odom]
    assert all(s % 10_000_000 == 0 for s in stamps[:-1])
    assert stamps[-1] == round(node.simulator.t_s * 1e9)
    # Same stamps on every stream of a tick.
    assert [ns(m.header.stamp) for m in imu] == stamps
    clock_ns = [ns(m.clock) for m in clock]
    assert clock_ns == stamps
    assert all(b > a for a, b in zip(clock_ns, clock_ns[1:]))
    assert odom[0].header.frame_id == 'odom' and odom[0].child_frame_id == 'base_link'
    assert imu[0].header.frame_id == 'base_link'


def test_sim_node_odom_on_tower_points_nose_88deg_north(harness, fake_factory):
    node = start_paused_flight(harness, fake_factory(), real_time_factor=0.0)
    odom = harness.collect(topics.ODOM_TOPIC, Odometry, qos.subscriber_qos('sensor', 100))
    wait_matched(harness, node, topics.ODOM_TOPIC)
    assert harness.spin_until(lambda: len(odom) > 2)
    q = odom[-1].pose.pose.orientation
    # FLU x axis in ENU: first column of the rotation matrix of (x, y, z, w).
    x_axis = (1 - 2 * (q.y ** 2 + q.z ** 2), 2 * (q.x * q.y + q.w * q.z),
              2 * (q.x * q.z - q.w * q.y))
    assert x_axis == pytest.approx((0.0, math.cos(88 * DEG), math.sin(88 * DEG)), abs=1e-9)
    p = odom[-1].pose.pose.position
    assert (p.x, p.y, p.z) == (0.0, 0.0, 0.0)


def test_sim_node_flight_events_reach_late_subscriber_with_counts(harness, fake_factory):
    # Every stream at publish_rate_hz: one count for all of them.
    node = harness.sim_node(fake_factory(), real_time_factor=0.0, imu_rate_hz=0.0,
                            navsat_rate_hz=0.0)
    assert harness.spin_until(lambda: node._halted, 20.0)
    # Subscribed after impact: transient local delivers the whole history.
    events = harness.collect(topics.EVENTS_TOPIC, String, qos.subscriber_qos('events'))
    assert harness.spin_until(lambda: any('impact' in m.data for m in events), 5.0)
    decoded = events_of(events)
    names = [e['event'] for e in decoded]
    assert names == ['liftoff', 'tower_clear', 'burnout', 'apogee', 'impact']
    times = [e['t_s'] for e in decoded]
    assert times == sorted(times)
    impact = decoded[-1]
    counts = impact[topics.EVENT_KEY_PUBLISHED]
    assert counts == dict(node.published, events=node.published['events'] - 1)
    # One message per stream per tick; events counted before the impact message itself.
    per_tick = [counts[s.name] for s in topics.PER_TICK if s.name in counts]
    assert len(set(per_tick)) == 1
    assert counts[topics.EVENTS_TOPIC] == 4
    assert impact['position_enu_m'][2] == pytest.approx(-impact['position_ned_m'][2])
    # The number of ticks: t = 0, every 10 ms, then the impact instant.
    t_impact = node.simulator.t_s
    assert per_tick[0] == math.floor(t_impact / 0.01 + 1e-9) + 2


def test_sim_node_bad_commands_are_rejected_without_effect(harness, fake_factory):
    factory = fake_factory()
    node = harness.sim_node(factory, auto_launch=False, max_spin_rad_s=20.0,
                            max_disturbance_force_n=100.0, max_disturbance_torque_nm=10.0)
    sim = factory.made[0]
    spin_pub = harness.probe.create_publisher(Float64, topics.SPIN_COMMAND_TOPIC, qos.COMMAND_QOS)
    wrench_pub = harness.probe.create_publisher(WrenchStamped, topics.DISTURBANCE_TOPIC,
                                                qos.COMMAND_QOS)
    assert harness.spin_until(lambda: spin_pub.get_subscription_count() > 0
                              and wrench_pub.get_subscription_count() > 0)

    def wrench(frame, force, torque):
        msg = WrenchStamped()
        msg.header.frame_id = frame
        msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z = force
        msg.wrench.torque.x, msg.wrench.torque.y, msg.wrench.torque.z = torque
        return msg

    bad_spins = [math.nan, math.inf, -math.inf, 20.5, -1000.0]
    bad_wrenches = [wrench('odom', (1.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
                    wrench('', (1.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
                    wrench('base_link', (math.nan, 0.0, 0.0), (0.0, 0.0, 0.0)),
                    wrench('base_link', (0.0, 0.0, 0.0), (0.0, math.inf, 0.0)),
                    wrench('base_link', (80.0, 80.0, 0.0), (0.0, 0.0, 0.0)),   # |F| = 113 N
                    wrench('base_link', (0.0, 0.0, 0.0), (0.0, 0.0, 10.5))]
    for value in bad_spins:
        spin_pub.publish(Float64(data=value))
    for msg in bad_wrenches:
        wrench_pub.publish(msg)
    total = len(bad_spins) + len(bad_wrenches)
    assert harness.spin_until(lambda: node.rejected_commands == total, 5.0), node.last_rejection
    assert sim.spin_commands == [] and sim.disturbances == []
    # Valid ones pass, converted FLU -> FRD (y and z change sign; the roll axis does not).
    spin_pub.publish(Float64(data=-6.0))
    wrench_pub.publish(wrench('base_link', (10.0, 20.0, 30.0), (1.0, 2.0, 3.0)))
    assert harness.spin_until(lambda: sim.spin_commands and sim.disturbances, 5.0)
    assert sim.spin_commands == [-6.0]
    assert sim.disturbances == [((10.0, -20.0, -30.0), (1.0, -2.0, -3.0))]
    assert node.rejected_commands == total


def test_sim_node_wind_command_is_checked_and_converted_enu_to_ned(harness, fake_factory):
    factory = fake_factory()
    node = harness.sim_node(factory, auto_launch=False, max_wind_m_s=30.0)
    sim = factory.made[0]
    pub = harness.probe.create_publisher(Vector3Stamped, topics.WIND_TOPIC, qos.COMMAND_QOS)
    assert harness.spin_until(lambda: pub.get_subscription_count() > 0)

    def wind(frame, v):
        msg = Vector3Stamped()
        msg.header.frame_id = frame
        msg.vector.x, msg.vector.y, msg.vector.z = v
        return msg
    bad = [wind('base_link', (1.0, 0.0, 0.0)), wind('odom', (math.nan, 0.0, 0.0)),
           wind('odom', (25.0, 25.0, 0.0))]                      # 35 m/s > 30
    for msg in bad:
        pub.publish(msg)
    assert harness.spin_until(lambda: node.rejected_commands == len(bad), 5.0), \
        node.last_rejection
    assert sim.winds == []
    pub.publish(wind('odom', (5.0, -2.0, 0.5)))                  # ENU: east 5, south 2, up 0.5
    assert harness.spin_until(lambda: sim.winds, 5.0)
    assert sim.winds == [(-2.0, 5.0, -0.5)]                      # NED


def test_sim_node_pause_stops_sim_time_and_resume_continues(harness, fake_factory):
    node = harness.sim_node(fake_factory(), auto_launch=False, real_time_factor=1.0)
    sim = node.simulator
    assert harness.spin_until(lambda: sim.t_s > 0.1, 5.0)
    response = harness.call(SetBool, 'pause', SetBool.Request(data=True))
    assert response.success and node.paused
    t_paused = sim.t_s
    harness.spin_for(0.4)
    assert sim.t_s == t_paused
    assert harness.call(SetBool, 'pause', SetBool.Request(data=False)).success
    harness.spin_for(0.4)
    # Resumed at real time from where it stopped (no jump for the paused wall time).
    assert 0.2 < sim.t_s - t_paused < 0.6


def test_sim_node_gazebo_named_services_pause_resume_and_reset(harness, fake_factory):
    """pause_physics / unpause_physics / reset_simulation (std_srvs/Empty) over DDS: sim time
    stops, runs on from where it stopped, and goes back to t = 0 (then runs on, not paused)."""
    node = harness.sim_node(fake_factory(), auto_launch=False, real_time_factor=1.0)
    sim = node.simulator
    assert harness.spin_until(lambda: sim.t_s > 0.1, 5.0)
    assert harness.call(Empty, 'pause_physics', Empty.Request()) is not None
    assert node.paused
    t_paused = sim.t_s
    harness.spin_for(0.4)
    assert sim.t_s == t_paused
    harness.call(Empty, 'unpause_physics', Empty.Request())
    assert not node.paused
    harness.spin_for(0.4)
    assert 0.2 < sim.t_s - t_paused < 0.6        # real time, from where it stopped
    # Paused first, so the reset is seen at t = 0 and not a few steps later.
    harness.call(Empty, 'pause_physics', Empty.Request())
    harness.call(Empty, 'reset_simulation', Empty.Request())
    assert sim.reset_count == 1 and sim.t_s == 0.0 and node.paused
    harness.call(Empty, 'unpause_physics', Empty.Request())
    assert harness.spin_until(lambda: sim.t_s > 0.1, 5.0)


def test_sim_node_reset_after_impact_flies_again(harness, fake_factory):
    factory = fake_factory()
    node = harness.sim_node(factory, real_time_factor=0.0)
    events = harness.collect(topics.EVENTS_TOPIC, String, qos.subscriber_qos('events'))
    assert harness.spin_until(lambda: node._halted, 20.0)
    t_impact = node.simulator.t_s
    response = harness.call(Trigger, 'reset', Trigger.Request())
    assert response.success
    assert factory.made[0].reset_count == 1
    assert harness.spin_until(lambda: node._halted and node.simulator.reset_count == 1
                              and sum('impact' in m.data for m in events) == 2, 20.0)
    assert node.simulator.t_s == pytest.approx(t_impact)
    assert [e['event'] for e in events_of(events)].count('liftoff') == 2


def test_sim_node_launch_service_ignites_once(harness, fake_factory):
    node = harness.sim_node(fake_factory(), auto_launch=False, real_time_factor=0.0)
    harness.spin_for(0.2)
    sim = node.simulator
    assert not sim.launched and sim.t_s > 0.0 and sim.pos == [0.0, 0.0, 0.0]
    first = harness.call(Trigger, 'launch', Trigger.Request())
    second = harness.call(Trigger, 'launch', Trigger.Request())
    assert first.success and sim.launched
    assert not second.success and 'already' in second.message


def test_sim_node_non_finite_state_publishes_error_and_stays_up(harness, fake_factory):
    node = harness.sim_node(fake_factory(fail_at_s=1.0), real_time_factor=0.0)
    events = harness.collect(topics.EVENTS_TOPIC, String, qos.subscriber_qos('events'))
    assert harness.spin_until(lambda: any('"error"' in m.data for m in events), 10.0)
    harness.spin_for(0.3)   # a second error event would have arrived by now
    error = [e for e in events_of(events) if e['event'] == 'error']
    assert len(error) == 1
    # Strict JSON: the non-finite state values are null, not NaN.
    assert 'NaN' not in events[-1].data and error[0]['altitude_m'] is None
    assert error[0]['t_s'] == pytest.approx(1.0, abs=0.01)
    assert 'non-finite' in error[0]['message']
    assert error[0][topics.EVENT_KEY_PUBLISHED][topics.ODOM_TOPIC] == node.published['odom']
    t_stop = node.simulator.t_s
    harness.spin_for(0.2)
    assert node.simulator.t_s == t_stop
    # Still serving: reset restarts the flight (which fails again at 1 s).
    assert harness.call(Trigger, 'reset', Trigger.Request()).success
    assert harness.spin_until(lambda: sum('"error"' in m.data for m in events) == 2, 10.0)


def test_sim_node_core_exception_becomes_error_event(harness, fake_factory):
    factory = fake_factory()
    node = harness.sim_node(factory, real_time_factor=0.0, auto_launch=False)
    sim = factory.made[0]

    def broken_step(dt_s):
        raise ZeroDivisionError('boom')
    sim.step = broken_step
    events = harness.collect(topics.EVENTS_TOPIC, String, qos.subscriber_qos('events'))
    assert harness.spin_until(lambda: any('"error"' in m.data for m in events), 5.0)
    assert 'ZeroDivisionError: boom' in events_of(events)[-1]['message']
    assert node._halted


def test_sim_node_imu_noise_seeded_has_configured_std_and_honest_covariance(harness, fake_factory):
    std_a, std_g = 0.5, 0.01
    bias_a = [0.1, -0.2, 0.3]
    node = harness.sim_node(fake_factory(), auto_launch=False, real_time_factor=0.0,
                            initial_spin_rad_s=0.0, imu_accel_noise_std_m_s2=std_a,
                            imu_gyro_noise_std_rad_s=std_g,
                            imu_accel_bias_m_s2=bias_a, imu_noise_seed=7)
    imu = harness.collect(topics.IMU_TOPIC, Imu, qos.subscriber_qos('sensor', 5000))
    wait_matched(harness, node, topics.IMU_TOPIC)
    assert harness.spin_until(lambda: node.published[topics.IMU_TOPIC] >= 2000, 20.0)
    node.paused = True   # stop publishing so the probe can drain its queue
    assert harness.spin_until(lambda: len(imu) == node.published[topics.IMU_TOPIC], 20.0)
    g0 = 9.80665
    truth_a = (g0 * math.sin(88 * DEG), 0.0, g0 * math.cos(88 * DEG))
    n = len(imu)
    for axis, name in enumerate('xyz'):
        samples = [getattr(m.linear_acceleration, name) for m in imu]
        mean = sum(samples) / n
        std = math.sqrt(sum((s - mean) ** 2 for s in samples) / (n - 1))
        # 2000 samples: the standard error of the mean is 0.011, of the std about 1.6 %.
        assert mean == pytest.approx(truth_a[axis] + bias_a[axis], abs=0.05)
        assert std == pytest.approx(std_a, rel=0.08)
        gyro = [getattr(m.angular_velocity, name) for m in imu]
        g_std = math.sqrt(sum(s * s for s in gyro) / n) if axis else None
        if g_std is not None:
            assert g_std == pytest.approx(std_g, rel=0.08)
    cov = list(imu[0].linear_acceleration_covariance)
    assert cov[0] == pytest.approx(std_a ** 2 + 0.1 ** 2)
    assert cov[4] == pytest.approx(std_a ** 2 + 0.2 ** 2)
    assert cov[8] == pytest.approx(std_a ** 2 + 0.3 ** 2)
    assert list(imu[0].angular_velocity_covariance)[0] == pytest.approx(std_g ** 2)
    assert cov[1] == 0.0


def test_sim_node_imu_noise_off_reports_exact_not_unknown_covariance(harness, fake_factory):
    node = harness.sim_node(fake_factory(), auto_launch=False, real_time_factor=0.0,
                            initial_spin_rad_s=0.0)
    imu = harness.collect(topics.IMU_TOPIC, Imu, qos.subscriber_qos('sensor', 100))
    wait_matched(harness, node, topics.IMU_TOPIC)
    assert harness.spin_until(lambda: len(imu) >= 3, 5.0)
    a = imu[-1].linear_acceleration
    assert (a.x, a.y, a.z) == pytest.approx((9.80665 * math.sin(88 * DEG), 0.0,
                                             9.80665 * math.cos(88 * DEG)), abs=1e-9)
    for cov in (imu[-1].linear_acceleration_covariance, imu[-1].angular_velocity_covariance,
                imu[-1].orientation_covariance):
        # All zeros would mean "unknown" (sensor_msgs/Imu); the truth is exact.
        assert 0.0 < cov[0] <= 1e-9 and cov[1] == 0.0


def test_sim_node_stamps_of_events_and_streams_share_sim_time(harness, fake_factory):
    node = harness.sim_node(fake_factory(), real_time_factor=0.0, publish_rate_hz=50.0)
    odom = harness.collect(topics.ODOM_TOPIC, Odometry, qos.subscriber_qos('sensor', 5000))
    assert harness.spin_until(lambda: node._halted, 20.0)
    assert harness.spin_until(lambda: len(odom) == node.published[topics.ODOM_TOPIC], 30.0)
    # The last odom sample is the impact state, stamped at the impact event's time.
    assert seconds_from_stamp(odom[-1].header.stamp) == pytest.approx(node.simulator.t_s, abs=1e-9)
    assert node.settings.publish_decimation == 10


def _diag_values(array):
    (status,) = array.status
    return status, {kv.key: kv.value for kv in status.values}


def test_sim_node_diagnostics_count_rejections_by_reason_phase_and_factor(harness, fake_factory,
                                                                          capfd):
    """/diagnostics at 1 Hz: the rejected commands by topic and reason are the ones sent (level
    WARN, naming the last), the phase is the core's ('tower' while waiting for the launch), and
    at real time the achieved factor is the sim time advanced per second of the statuses'
    (wall-clock) stamps. The log is throttled per topic and reason: each reason has its line."""
    from diagnostic_msgs.msg import DiagnosticArray
    factory = fake_factory()
    node = harness.sim_node(factory, auto_launch=False, max_spin_rad_s=20.0)
    arrays = harness.collect('/diagnostics', DiagnosticArray, qos.subscriber_qos('diagnostics'))
    spin_pub = harness.probe.create_publisher(Float64, topics.SPIN_COMMAND_TOPIC, qos.COMMAND_QOS)
    wrench_pub = harness.probe.create_publisher(WrenchStamped, topics.DISTURBANCE_TOPIC,
                                                qos.COMMAND_QOS)
    assert harness.spin_until(lambda: spin_pub.get_subscription_count() > 0
                              and wrench_pub.get_subscription_count() > 0)
    for value in (math.nan, math.inf, 25.0):
        spin_pub.publish(Float64(data=value))
    odd = WrenchStamped()
    odd.header.frame_id = 'odom'
    wrench_pub.publish(odd)
    assert harness.spin_until(lambda: node.rejected_commands == 4, 5.0)
    n_before = len(arrays)
    assert harness.spin_until(lambda: len(arrays) >= n_before + 3, 6.0)
    status, values = _diag_values(arrays[-1])
    assert status.name == 'sim_node: simulation'
    assert status.level == b'\x01' and status.message.startswith('rejected: '), status.message
    assert values['phase'] == 'tower'
    assert values['rejected_commands'] == '4'
    assert values['rejected spin_command: not_finite'] == '2'
    assert values['rejected spin_command: above_limit'] == '1'
    assert values['rejected disturbance: wrong_frame'] == '1'
    assert float(values['requested_real_time_factor']) == 1.0
    _s0, v0 = _diag_values(arrays[-2])
    dt_wall = ns(arrays[-1].header.stamp) - ns(arrays[-2].header.stamp)
    dt_sim = float(values['sim_time_s']) - float(v0['sim_time_s'])
    assert 0.8e9 < dt_wall < 1.2e9
    assert abs(dt_sim / (dt_wall * 1e-9) - 1.0) < 0.1
    assert abs(float(values['achieved_real_time_factor']) - 1.0) < 0.1
    log = capfd.readouterr().err
    assert 'rejected spin_command: not finite (nan)' in log          # inf: same reason, held
    assert 'rejected spin_command: |25.0| rad/s exceeds' in log
    assert "rejected disturbance: frame_id 'odom'" in log


def test_sim_node_diagnostics_warn_and_count_dropped_catch_up_when_too_slow(harness):
    """A stand-in whose step costs 4 ms cannot run 500 steps per wall second: the node gives up
    the lag beyond max_catch_up_s, and /diagnostics says so (WARN, achieved factor at most 0.5,
    catch_up_dropped_s > 0)."""
    from diagnostic_msgs.msg import DiagnosticArray
    from test_recorder_support import ballistic_factory
    node = harness.sim_node(ballistic_factory(w0_m_s=500.0, step_cost_s=0.004))
    arrays = harness.collect('/diagnostics', DiagnosticArray, qos.subscriber_qos('diagnostics'))
    assert harness.spin_until(lambda: len(arrays) >= 3, 8.0)
    status, values = _diag_values(arrays[-1])
    assert status.level == b'\x01', status.message
    assert 'cannot keep up' in status.message
    # 4 ms per 2 ms step: at most half real time (less on a loaded machine), never stopped.
    assert 0.0 < float(values['achieved_real_time_factor']) < 0.55
    assert float(values['catch_up_dropped_s']) > 0.0 and int(values['catch_up_drops']) > 0
    assert node.stepper.catch_up_dropped_s > 0.0


def test_sim_node_pacing_holds_for_the_pacer_and_stays_within_its_window(harness, fake_factory):
    """pace_subscribers 1 at real_time_factor 0: nothing runs until a pacer speaks; a pacer that
    acknowledges stamp 0 lets out ticks 0 ... 0.50 s (50 ticks ahead at 100 Hz) and no more;
    acknowledging 0.30 s lets the sim on to 0.80 s exactly."""
    from std_msgs.msg import Header
    from aerobee_sim.interface.pacing import PACE_TOPIC, PACE_WINDOW_TICKS
    node = harness.sim_node(fake_factory(burn_time_s=30.0), real_time_factor=0.0,
                            imu_rate_hz=0.0,
                            pace_subscribers=1)
    odom = harness.collect(topics.ODOM_TOPIC, Odometry, qos.subscriber_qos('sensor', 1000))
    pace = harness.probe.create_publisher(Header, PACE_TOPIC, qos.publisher_qos('pace'))
    assert harness.spin_until(lambda: pace.get_subscription_count() > 0)
    harness.spin_for(1.0)
    assert node.published[topics.ODOM_TOPIC] == 0 and node.simulator.t_s == 0.0
    assert node.flight_phase() == 'waiting_for_pacers'

    def ack(t_s):
        msg = Header(frame_id='/probe')
        msg.stamp.sec, msg.stamp.nanosec = int(t_s), int(round((t_s % 1.0) * 1e9))
        pace.publish(msg)
    ack(0.0)
    assert harness.spin_until(lambda: len(odom) == PACE_WINDOW_TICKS + 1, 10.0)
    harness.spin_for(0.5)
    assert node.published[topics.ODOM_TOPIC] == PACE_WINDOW_TICKS + 1 == len(odom)
    assert seconds_from_stamp(odom[-1].header.stamp) == pytest.approx(0.50, abs=1e-9)
    ack(0.30)
    assert harness.spin_until(lambda: len(odom) == PACE_WINDOW_TICKS + 31, 10.0)
    harness.spin_for(0.5)
    assert len(odom) == node.published[topics.ODOM_TOPIC] == PACE_WINDOW_TICKS + 31
    assert seconds_from_stamp(odom[-1].header.stamp) == pytest.approx(0.80, abs=1e-9)

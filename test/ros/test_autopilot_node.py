"""The rate autopilot over DDS: sim_node with fin_command and lock-step, and
autopilot_node, launch-free in one executor at real_time_factor 0.

References: the headless closed loop of aerobee_sim.control.closed_loop (``fly``: the same
fixed-step simulator, the same ScheduledAutopilot and Actuators, the true state), and the
specification test/test_control_autopilot.py asserts headless (Mach 1.5 at 10 km, 30 s after
ignition: a -0.02 rad/s pitch-rate step settles within 5 % in under 1 s with under 10 %
overshoot and no actuator limit active).
"""
import math

import numpy as np
import pytest

pytest.importorskip('control')

from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from sensor_msgs.msg import FluidPressure, JointState  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402

from aerobee_sim.interface import topics  # noqa: E402
from aerobee_sim.ros import qos  # noqa: E402
from aerobee_sim.interface.params import ParameterError  # noqa: E402

pytestmark = pytest.mark.ros

SCENARIO = 'controlled_rate_hold.yaml'
STEP_T_S = 30.0
TARGET = -0.02


@pytest.fixture(scope='module')
def designed():
    """(scenario, flight model, design points): designed once, as autopilot_node does at start."""
    from aerobee_sim.control.closed_loop import design_for
    from aerobee_sim.ros.autopilot_node import load_controlled_scenario
    scenario = load_controlled_scenario(SCENARIO)
    model, points = design_for(scenario)
    return scenario, model, points


def _autopilot(harness, designed, **overrides):
    from aerobee_sim.ros.autopilot_node import AutopilotNode
    _, model, points = designed
    overrides.setdefault('scenario', SCENARIO)
    node = AutopilotNode(context=harness.context, model=model, points=points,
                         parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()])
    harness._add(node)
    return node


def _closed_loop(harness, real_factory, designed, t_end_s, rtf=0.0, scenario=SCENARIO,
                 **autopilot):
    """sim_node (lock-step) + autopilot_node until sim time t_end_s; (sim_node, autopilot,
    the probe's odom messages)."""
    sim = harness.sim_node(real_factory, scenario=scenario, real_time_factor=rtf,
                           lockstep_control=True)
    ap = _autopilot(harness, designed, scenario=scenario, **autopilot)
    odom = harness.collect(topics.ODOM_TOPIC, Odometry, qos.subscriber_qos('sensor', 1000))
    assert harness.spin_until(lambda: sim.simulator.t_s >= t_end_s - 1e-9, 30.0 + 3.0 * t_end_s)
    return sim, ap, odom


def _by_stamp(odom, t_end_s):
    out = {}
    for m in odom:
        t = m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec
        if t <= t_end_s + 1e-9:
            p, tw = m.pose.pose, m.twist.twist
            out[(m.header.stamp.sec, m.header.stamp.nanosec)] = (
                p.position.x, p.position.y, p.position.z, p.orientation.x, p.orientation.y,
                p.orientation.z, p.orientation.w, tw.linear.x, tw.linear.y, tw.linear.z,
                tw.angular.x, tw.angular.y, tw.angular.z)
    return out


def _step_command(t):
    return (TARGET if t >= STEP_T_S - 1e-9 else 0.0, 0.0)


@pytest.fixture(scope='module')
def headless(designed):
    """The headless closed loop of the specification test (engaged 5 s before the step)."""
    from aerobee_sim.control.autopilot import ScheduledAutopilot
    from aerobee_sim.control.closed_loop import fly
    scenario, _, points = designed
    return fly(scenario, ScheduledAutopilot(points), _step_command, t_end_s=STEP_T_S + 3.0,
               t_start_s=STEP_T_S - 5.0).arrays()


def _history(ap):
    h = list(ap.history)
    return {'t_s': np.array([e['t_s'] for e in h]),
            'x_sp': np.array([e['x_sp'] for e in h]),
            'panels': np.array([e['panels_rad'] for e in h]),
            'cmd': np.array([e['rate_command'] for e in h]),
            'saturated': np.array([e['saturated'] for e in h])}


# ----------------------------------------------------------------------------- no ROS
def test_roll_integrator_is_the_trapezoidal_rule_and_restarts_on_a_reset():
    from aerobee_sim.control.navigation import RollIntegrator
    roll = RollIntegrator()
    a, b, dt = 6.283185307179586, 0.3, 0.01
    for k in range(101):                       # p = a + b t: the trapezoidal rule is exact
        phi = roll.add(k * dt, a + b * k * dt)
    assert phi == pytest.approx(a * 1.0 + 0.5 * b * 1.0 ** 2, rel=1e-12)
    assert roll.add(0.0, a) == 0.0             # time went back: a reset
    assert roll.add(dt, a) == pytest.approx(a * dt, rel=1e-12)


def test_body_to_nonrolling_inverts_the_thesis_roll_rotation():
    from aerobee_sim.control.navigation import body_frd_to_nonrolling
    phi, y_nr, z_nr = 0.7, 0.3, -1.1
    c, s = math.cos(phi), math.sin(phi)
    body = (2.0, c * y_nr + s * z_nr, -s * y_nr + c * z_nr)       # thesis eq 2.3
    assert body_frd_to_nonrolling(body, phi) == pytest.approx((2.0, y_nr, z_nr), abs=1e-15)


# ----------------------------------------------------------------------------- fin_command
def test_fin_command_bad_messages_are_rejected_by_reason_and_the_sim_goes_on(harness,
                                                                            real_factory):
    node = harness.sim_node(real_factory, scenario=SCENARIO, real_time_factor=0.0)
    names = [f'canards_{i}' for i in range(4)]
    limit = math.radians(10.0)
    pub = harness.probe.create_publisher(JointState, topics.FIN_COMMAND_TOPIC,
                                         qos.publisher_qos('command'))
    assert harness.spin_until(lambda: pub.get_subscription_count() > 0, 5.0)
    bad = [([0.01] * 3, [], 'wrong_length'), ([0.01, math.nan, 0.0, 0.0], [], 'not_finite'),
           ([0.0, 0.0, 1.01 * limit, 0.0], [], 'above_limit'),
           ([0.01] * 4, ['a', 'b', 'c', 'd'], 'wrong_names')]
    for position, name, _ in bad:
        pub.publish(JointState(name=name, position=position))
    assert harness.spin_until(lambda: node.rejected_commands == len(bad), 5.0), \
        node.last_rejection
    for _, _, reason in bad:
        assert node.rejections.as_values()[f'rejected fin_command: {reason}'] == 1
    assert node.simulator.u.fin_deflection_rad == (0.0,) * 4       # nothing applied
    good = (limit, -0.01, 0.0, 0.02)                                 # the limit itself is allowed
    pub.publish(JointState(name=names, position=list(good)))
    assert harness.spin_until(lambda: node.fin_commands == 1, 5.0), node.last_rejection
    assert node.simulator.u.fin_deflection_rad == good
    t = node.simulator.t_s
    assert harness.spin_until(lambda: node.simulator.t_s > t + 0.5, 10.0)   # the sim goes on
    assert node.rejected_commands == len(bad)


def test_fin_command_to_a_vehicle_without_control_surfaces_is_rejected(harness, fake_factory):
    node = harness.sim_node(fake_factory(), real_time_factor=0.0)
    pub = harness.probe.create_publisher(JointState, topics.FIN_COMMAND_TOPIC,
                                         qos.publisher_qos('command'))
    assert harness.spin_until(lambda: pub.get_subscription_count() > 0, 5.0)
    pub.publish(JointState(position=[0.0] * 4))
    assert harness.spin_until(lambda: node.rejected_commands == 1, 5.0)
    assert node.rejections.as_values()['rejected fin_command: no_control_surfaces'] == 1


def test_lockstep_needs_a_vehicle_with_control_surfaces(harness, fake_factory):
    with pytest.raises(ParameterError) as err:
        harness.sim_node(fake_factory(), lockstep_control=True)
    assert err.value.name == 'lockstep_control'


def test_lockstep_control_period_must_be_whole_publish_periods():
    from aerobee_sim.interface.params import validate
    with pytest.raises(ParameterError) as err:
        validate({'lockstep_control': True, 'control_period_s': 0.015})
    assert err.value.name == 'control_period_s'
    assert validate({'lockstep_control': True, 'control_period_s': 0.02}).control_decimation == 10


# ----------------------------------------------------------------------------- lock-step
def test_lockstep_waits_for_the_stamped_command_and_reports_a_long_wait(harness, real_factory):
    """A stand-in controller (the probe) that answers late: sim_node holds at the control
    instant, reports the wait after lockstep_timeout_s (log, /diagnostics WARN), keeps waiting,
    and steps exactly one control period on per command stamped with its sim time."""
    from aerobee_sim.interface import health
    node = harness.sim_node(real_factory, scenario=SCENARIO, real_time_factor=0.0,
                            lockstep_control=True, control_period_s=0.02,
                            lockstep_timeout_s=0.2)
    odom = harness.collect(topics.ODOM_TOPIC, Odometry, qos.subscriber_qos('sensor', 100))
    harness.collect(topics.MACH_TOPIC, Float64, qos.subscriber_qos('sensor', 100))
    harness.collect(topics.DYNAMIC_PRESSURE_TOPIC, FluidPressure,
                    qos.subscriber_qos('sensor', 100))
    pub = harness.probe.create_publisher(JointState, topics.FIN_COMMAND_TOPIC,
                                         qos.publisher_qos('command'))
    assert harness.spin_until(lambda: len(odom) == 1, 10.0)
    harness.spin_for(0.5)
    assert node.simulator.t_s == 0.0 and len(odom) == 1         # held at t = 0
    assert node.lockstep_timeouts == 1 and node.lockstep_wait_s() > 0.2
    status = node.diagnostic_status()
    assert status.level == bytes([health.WARN]) and 'lock-step' in status.message
    for k in range(1, 4):
        last = odom[-1].header.stamp
        pub.publish(JointState(header=odom[-1].header, position=[0.0] * 4))
        # two published ticks per control period (publish 100 Hz, control 50 Hz)
        assert harness.spin_until(lambda: len(odom) == 1 + 2 * k, 5.0)
        harness.spin_for(0.1)
        assert len(odom) == 1 + 2 * k and odom[-1].header.stamp != last
        assert node.simulator.t_s == pytest.approx(0.02 * k, abs=1e-9)
    assert node.diagnostic_status().level == bytes([health.OK])


def test_lockstep_closed_loop_is_deterministic_at_any_speed(harness, real_factory, designed):
    """Two lock-step runs, as fast as possible and at twice real time: the same states at the
    same stamps, bit for bit, with the autopilot engaged and a rate step in the window."""
    kw = dict(engage_time_s=3.0, rate_command_time_s=3.5, pitch_rate_command_rad_s=TARGET)
    t_end = 4.5
    first = type(harness)(harness.context)       # its nodes are gone before the second run
    try:
        _, ap, odom_fast = _closed_loop(first, real_factory, designed, t_end, rtf=0.0, **kw)
        fast = _by_stamp(odom_fast, t_end)
        assert ap.engaged and any(abs(d) > 1e-4 for d in ap.last['panels_rad'])
    finally:
        first.close()
    _, _, odom_slow = _closed_loop(harness, real_factory, designed, t_end, rtf=2.0, **kw)
    slow = _by_stamp(odom_slow, t_end)
    assert len(fast) == len(slow) >= int(t_end * 100)
    assert fast == slow


# ----------------------------------------------------------------------------- closed loop
def test_closed_loop_over_dds_agrees_with_the_headless_loop_and_meets_the_spec(
        harness, real_factory, designed, headless):
    from aerobee_sim.control.closed_loop import step_metrics
    t_end = STEP_T_S + 3.0
    sim, ap, _ = _closed_loop(harness, real_factory, designed, t_end,
                              engage_time_s=STEP_T_S - 5.0, rate_command_time_s=STEP_T_S,
                              pitch_rate_command_rad_s=TARGET)
    assert sim.rejected_commands == 0 and sim.lockstep_timeouts == 0
    h = _history(ap)
    # (b) the same instants (every control period) and the same response as headless
    idx = {round(t * 100): i for i, t in enumerate(h['t_s'])}
    rows = [(i, idx[round(t * 100)]) for i, t in enumerate(headless['t_s'])
            if round(t * 100) in idx and t <= t_end - 0.01]
    assert len(rows) >= int(t_end * 100) - 2
    i_h, i_d = map(list, zip(*rows))
    q_err = np.abs(h['x_sp'][i_d, 2] - headless['q_rad_s'][i_h]).max()
    r_err = np.abs(h['x_sp'][i_d, 3] - headless['r_rad_s'][i_h]).max()
    p_err = np.abs(h['panels'][i_d] - np.asarray(headless['panels_rad'])[i_h]).max()
    print(f'DDS vs headless: max |dq| {q_err:.3e} rad/s, |dr| {r_err:.3e} rad/s, '
          f'|d panel| {p_err:.3e} rad')
    # Same instants, same fixed step, same controller: what is left is rounding (the roll angle
    # integrated by autopilot_node from the odom roll rate instead of the core's state, the
    # FLU/FRD and B' rotations); a command applied one period late would not stay within 1e-9.
    assert np.abs(np.diff(headless['q_rad_s'])).max() > 1e-6     # what one period late gives
    assert q_err < 1e-9 and r_err < 1e-9
    assert p_err < 1e-9
    # (c) the specification, on what came over DDS
    rise, overshoot, settle = step_metrics(h['t_s'], h['x_sp'][:, 2], STEP_T_S, TARGET)
    print(f'DDS closed loop: rise {rise:.3f} s, overshoot {overshoot:.4f}, settle {settle:.3f} s')
    assert settle < 1.0 and overshoot < 0.10
    assert not h['saturated'].any()
    assert abs(h['x_sp'][-1, 2] - TARGET) < 0.02 * abs(TARGET)
    assert abs(h['x_sp'][-1, 3]) < 0.02 * abs(TARGET)


@pytest.mark.slow      # a lock-step flight over DDS; the 3.10 CI run leaves it out
def test_uncontrolled_vehicle_over_dds_does_not_follow_the_rate_step(harness, real_factory,
                                                                    designed):
    """The same lock-step loop with the autopilot never engaged (zero panels): the airframe
    alone does not follow the commanded rate."""
    t_end = STEP_T_S + 3.0
    _, ap, _ = _closed_loop(harness, real_factory, designed, t_end, engage_time_s=1.0e9,
                            rate_command_time_s=STEP_T_S, pitch_rate_command_rad_s=TARGET)
    h = _history(ap)
    assert not ap.engaged and not np.abs(h['panels']).any()
    assert abs(h['x_sp'][-1, 2] - TARGET) > 0.5 * abs(TARGET)


def test_bad_fin_command_in_a_lockstep_loop_is_rejected_and_the_loop_goes_on(
        harness, real_factory, designed):
    sim = harness.sim_node(real_factory, scenario=SCENARIO, real_time_factor=0.0,
                           lockstep_control=True)
    ap = _autopilot(harness, designed, engage_time_s=2.8)
    pub = harness.probe.create_publisher(JointState, topics.FIN_COMMAND_TOPIC,
                                         qos.publisher_qos('command'))
    assert harness.spin_until(lambda: sim.simulator.t_s >= 1.0, 20.0)
    pub.publish(JointState(position=[math.inf] * 4))
    pub.publish(JointState(position=[0.5] * 4))
    assert harness.spin_until(lambda: sim.rejected_commands == 2, 5.0)
    t = sim.simulator.t_s
    assert harness.spin_until(lambda: sim.simulator.t_s >= t + 2.0, 20.0)
    assert ap.engaged and sim.lockstep_timeouts == 0
    assert sim.rejections.as_values()['rejected fin_command: not_finite'] == 1
    assert sim.rejections.as_values()['rejected fin_command: above_limit'] == 1


def test_lockstep_loop_runs_on_after_a_reset(harness, real_factory, designed):
    from std_srvs.srv import Trigger
    sim = harness.sim_node(real_factory, scenario=SCENARIO, real_time_factor=0.0,
                           lockstep_control=True)
    ap = _autopilot(harness, designed, engage_time_s=2.8)
    assert harness.spin_until(lambda: sim.simulator.t_s >= 3.0, 20.0)
    assert ap.engaged
    assert harness.call(Trigger, topics.RESET_SERVICE, Trigger.Request()).success
    assert harness.spin_until(lambda: 0.0 < sim.simulator.t_s, 5.0)
    assert harness.spin_until(lambda: sim.simulator.t_s >= 3.0, 20.0), sim.simulator.t_s
    assert ap.engaged and ap.last['t_s'] >= 2.8 and sim.lockstep_timeouts == 0


# ----------------------------------------------------------------------------- gust
# Gust rejection (controlled_gust.yaml: a 10 m/s wind step from the west, crossed at 30.0 s,
# Mach 1.5; engaged at 25 s, command zero). Specification, on the transverse rate error
# e = (q', r') - 0 after the onset: peak |e| below 0.2 rad/s, its reversal (the largest
# excursion of the opposite sign along the peak's direction) below 30 % of the peak, |e| back
# within 0.01 rad/s in under 0.5 s and staying there, no actuator limit active, and |e| below
# 1e-3 rad/s 3 s after the onset (integral action).
GUST = 'controlled_gust.yaml'
GUST_PEAK, GUST_REVERSAL, GUST_BAND, GUST_SETTLE_S = 0.2, 0.30, 0.01, 0.5


@pytest.fixture(scope='module')
def gust_designed():
    from aerobee_sim.control.closed_loop import design_for
    from aerobee_sim.ros.autopilot_node import load_controlled_scenario
    scenario = load_controlled_scenario(GUST)
    model, points = design_for(scenario)
    return scenario, model, points


def _onset(wind_msgs):
    """Sim time of the first air/wind sample with a wind (the gust's onset, seen over DDS)."""
    stamps = sorted(m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for m in wind_msgs
                    if math.hypot(m.vector.x, m.vector.y, m.vector.z) > 0.0)
    return stamps[0]


def _gust_figures(t, q, r, t_onset):
    """(peak |e|, reversal fraction, settling time into GUST_BAND) computed here, plainly."""
    after = t >= t_onset - 1e-9
    t, e = t[after] - t_onset, np.column_stack([q[after], r[after]])
    mag = np.hypot(e[:, 0], e[:, 1])
    i = int(np.argmax(mag))
    along = e[i:] @ (e[i] / mag[i])
    outside = np.flatnonzero(mag > GUST_BAND)
    return mag[i], max(0.0, -along.min()) / mag[i], t[outside[-1] + 1]


def _equals_headless(h, scenario, points, command, t_end, label):
    """The same scenario, schedule and engagement flown by the headless loop (``fly``): the DDS
    history must equal it to 1e-9 at every control instant. Returns the headless arrays."""
    from aerobee_sim.control.autopilot import ScheduledAutopilot
    from aerobee_sim.control.closed_loop import fly
    headless = fly(scenario, ScheduledAutopilot(points), command, t_end_s=t_end,
                   t_start_s=25.0).arrays()
    q_err, r_err, p_err = _agreement(h, headless, t_end)
    print(f'DDS vs headless ({label}): max |dq| {q_err:.3e} rad/s, |dr| {r_err:.3e} rad/s, '
          f'|d panel| {p_err:.3e} rad')
    assert q_err < 1e-9 and r_err < 1e-9 and p_err < 1e-9
    return headless


def _agreement(h, headless, t_end):
    """Max |difference| of q', r' and the panels between the DDS history and ``fly`` at the same
    control instants."""
    idx = {round(t * 100): i for i, t in enumerate(h['t_s'])}
    rows = [(i, idx[round(t * 100)]) for i, t in enumerate(headless['t_s'])
            if round(t * 100) in idx and t <= t_end - 0.01]
    assert len(rows) >= int(t_end * 100) - 2
    i_h, i_d = map(list, zip(*rows))
    return (np.abs(h['x_sp'][i_d, 2] - headless['q_rad_s'][i_h]).max(),
            np.abs(h['x_sp'][i_d, 3] - headless['r_rad_s'][i_h]).max(),
            np.abs(h['panels'][i_d] - np.asarray(headless['panels_rad'])[i_h]).max())


@pytest.mark.slow      # a lock-step flight over DDS; the 3.10 CI run leaves it out
def test_gust_over_dds_meets_the_rejection_spec_and_agrees_with_the_headless_loop(
        harness, real_factory, gust_designed):
    from geometry_msgs.msg import Vector3Stamped
    scenario, _, points = gust_designed
    t_end = 33.1
    wind = harness.collect(topics.AIR_WIND_TOPIC, Vector3Stamped,
                           qos.subscriber_qos('sensor', 1000))
    sim, ap, _ = _closed_loop(harness, real_factory, gust_designed, t_end, scenario=GUST,
                              engage_time_s=25.0)
    assert sim.rejected_commands == 0 and sim.lockstep_timeouts == 0 and ap.engaged
    h = _history(ap)
    t_g = _onset(wind)
    # the scenario's shear at 6750-6755 m is crossed at 30.0 s of the nominal climb
    assert 30.0 <= t_g <= 30.05, t_g
    peak, reversal, settle = _gust_figures(h['t_s'], h['x_sp'][:, 2], h['x_sp'][:, 3], t_g)
    print(f'DDS gust, controlled: onset {t_g:.3f} s, peak {peak:.4f} rad/s, reversal '
          f'{100 * reversal:.1f} %, settle ({GUST_BAND} rad/s) {settle:.3f} s, max panel '
          f"{math.degrees(np.abs(h['panels']).max()):.2f} deg")
    assert peak < GUST_PEAK and reversal < GUST_REVERSAL and settle < GUST_SETTLE_S
    assert not h['saturated'].any()
    late = h['t_s'] >= t_g + 3.0 - 1e-9
    assert late.any() and np.hypot(h['x_sp'][late, 2], h['x_sp'][late, 3]).max() < 1e-3
    # the same scenario, schedule and engagement in the headless loop
    headless = _equals_headless(h, scenario, points, None, t_end, 'gust')
    w = np.linalg.norm(headless['wind_ned_m_s'], axis=1)
    assert headless['t_s'][np.argmax(w > 0.0)] == pytest.approx(t_g, abs=1e-9)


@pytest.mark.slow      # another 30 s lock-step flight; the 3.10 CI run leaves it out
def test_uncontrolled_vehicle_over_dds_fails_the_gust_spec(harness, real_factory,
                                                          gust_designed):
    """The same gust over the same lock-step loop, autopilot never engaged (zero panels)."""
    from geometry_msgs.msg import Vector3Stamped
    t_end = 30.0 + 1.6
    wind = harness.collect(topics.AIR_WIND_TOPIC, Vector3Stamped,
                           qos.subscriber_qos('sensor', 1000))
    _, ap, _ = _closed_loop(harness, real_factory, gust_designed, t_end, scenario=GUST,
                            engage_time_s=1.0e9)
    h = _history(ap)
    assert not ap.engaged and not np.abs(h['panels']).any()
    t_g = _onset(wind)
    after = h['t_s'] >= t_g
    mag = np.hypot(h['x_sp'][after, 2], h['x_sp'][after, 3])
    i = int(np.argmax(mag))
    along = h['x_sp'][after, 2:4][i:] @ (h['x_sp'][after, 2:4][i] / mag[i])
    print(f'DDS gust, uncontrolled: peak {mag[i]:.4f} rad/s, reversal '
          f'{100 * max(0.0, -along.min()) / mag[i]:.1f} % (within 1.5 s), |e| {mag[-1]:.4f} '
          f'rad/s at {h["t_s"][-1] - t_g:.2f} s')
    assert mag[i] > GUST_PEAK                      # a larger peak,
    assert -along.min() > GUST_REVERSAL * mag[i]   # a lightly damped swing back,
    assert mag[h['t_s'][after] >= t_g + 1.5 - 1e-9].max() > GUST_BAND   # not settled at 1.5 s


# ----------------------------------------------------------------------------- programme
# controlled_pitch_programme.yaml: engaged at 25 s, the scenario's rate programme from 26 s
# (a 1 s ramp to a -0.02 rad/s pitch-over, held to 29 s, a 0.5 s ramp to zero, held, a 0.01
# rad/s yaw step from 30.51 to 31.51 s). Specification on e = (q', r') - command: on the ramps
# |e| below 30 % of the programme's largest rate (0.02 rad/s); in the last 0.5 s of every hold
# below 10 % of it; the yaw step settling (5 %) in under 1 s with under 10 % overshoot; no
# actuator limit active.
PROGRAMME = 'controlled_pitch_programme.yaml'
PROG_MAX = 0.02
RAMPS = ((26.0, 27.0), (29.0, 29.5))
HOLD_ENDS = ((28.5, 29.0), (30.0, 30.5), (31.0, 31.5), (32.0, 32.5))


def _programme_table():
    """The scenario's points read straight from the YAML (not through the loader)."""
    import yaml
    from aerobee_sim.paths import config_dir
    data = yaml.safe_load((config_dir() / 'scenarios' / PROGRAMME).read_text())
    assert data['rate_programme']['interpolation'] == 'linear'
    return np.array(data['rate_programme']['points'], dtype=float)


def _tracking(t, q, r, q_c, r_c):
    """(max |e| on the ramps, max |e| at the ends of the holds) of the programme."""
    e = np.hypot(q - q_c, r - r_c)

    def worst(windows):
        return max(e[(t >= a - 1e-9) & (t < b - 1e-9)].max() for a, b in windows)
    return worst(RAMPS), worst(HOLD_ENDS)


@pytest.mark.slow          # a whole closed-loop flight over DDS (CI: 3.12 only)
def test_pitch_programme_over_dds_is_tracked_to_spec_and_equals_the_headless_loop(
        harness, real_factory, designed):
    from aerobee_sim.config import load_scenario
    from aerobee_sim.control.closed_loop import fly, step_metrics
    from aerobee_sim.paths import config_dir
    _, model, points = designed        # the programme does not change the nominal (unflown)
    t_end = 32.5
    sim, ap, _ = _closed_loop(harness, real_factory, designed, t_end, scenario=PROGRAMME,
                              engage_time_s=25.0)
    assert sim.rejected_commands == 0 and sim.lockstep_timeouts == 0 and ap.engaged
    h = _history(ap)
    table = _programme_table()
    # the command at every control instant is the table, linearly interpolated, zero before
    expect_q = np.where(h['t_s'] >= table[0, 0] - 1e-9,
                        np.interp(h['t_s'], table[:, 0], table[:, 1]), 0.0)
    expect_r = np.where(h['t_s'] >= table[0, 0] - 1e-9,
                        np.interp(h['t_s'], table[:, 0], table[:, 2]), 0.0)
    assert np.abs(h['cmd'][:, 0] - expect_q).max() < 1e-12
    assert np.abs(h['cmd'][:, 1] - expect_r).max() < 1e-12
    ramp, hold = _tracking(h['t_s'], h['x_sp'][:, 2], h['x_sp'][:, 3], expect_q, expect_r)
    yaw = h['t_s'] < 31.5
    rise, overshoot, settle = step_metrics(h['t_s'][yaw], h['x_sp'][yaw, 3], 30.51, 0.01)
    print(f'DDS programme: max |e| on the ramps {ramp:.4f} rad/s, at the ends of the holds '
          f'{hold:.4f} rad/s; yaw step rise {rise:.3f} s, overshoot {overshoot:.4f}, settle '
          f"{settle:.3f} s; max panel {math.degrees(np.abs(h['panels']).max()):.2f} deg")
    assert ramp < 0.3 * PROG_MAX and hold < 0.1 * PROG_MAX
    assert settle < 1.0 and overshoot < 0.10
    assert not h['saturated'].any()
    scenario = load_scenario(config_dir() / 'scenarios' / PROGRAMME)
    _equals_headless(h, scenario, points, None, t_end, 'programme')
    # the airframe alone (zero panels) does not follow it
    free = fly(scenario, None, None, t_end_s=t_end).arrays()
    _, hold_free = _tracking(free['t_s'], free['q_rad_s'], free['r_rad_s'],
                             free['q_cmd_rad_s'], free['r_cmd_rad_s'])
    assert hold_free > 0.5 * PROG_MAX


@pytest.mark.slow          # a whole closed-loop flight over DDS (CI: 3.12 only)
def test_rate_command_topic_stamped_ahead_is_followed_and_bad_ones_rejected(
        harness, real_factory, designed):
    """A programme sent ahead on rate_command (stamps = the sim times from which each applies;
    FLU axes of B': vector.y = -q', vector.z = -r'), with bad messages among them: the loop
    follows it as the headless loop with the same command, and meets the step spec."""
    from geometry_msgs.msg import Vector3Stamped
    from aerobee_sim.control.closed_loop import step_metrics
    scenario, _, points = designed
    ap = _autopilot(harness, designed, engage_time_s=25.0)
    pub = harness.probe.create_publisher(Vector3Stamped, topics.RATE_COMMAND_TOPIC,
                                         qos.publisher_qos('command'))
    assert harness.spin_until(lambda: pub.get_subscription_count() > 0, 5.0)
    frame = ap.nonrolling_frame_id

    def send(t_s, x, y, z, frame_id=frame):
        m = Vector3Stamped()
        m.header.frame_id = frame_id
        m.header.stamp.sec, m.header.stamp.nanosec = int(t_s), int(round((t_s % 1) * 1e9))
        m.vector.x, m.vector.y, m.vector.z = x, y, z
        pub.publish(m)
        harness.spin_for(0.05)
    send(28.0, 0.0, 0.0, -0.01)            # r' = +0.01 from 28 s (sent first: order by stamp)
    send(26.0, 0.0, 0.02, 0.0)             # q' = -0.02 from 26 s
    send(27.0, 0.0, math.nan, 0.0)         # rejected: not finite
    send(27.0, 0.0, 0.0, 0.0, 'base_link')  # rejected: wrong frame
    send(27.0, 0.1, 0.0, 0.0)              # rejected: a roll rate
    send(27.0, 0.0, 1.5, 0.0)              # rejected: above max_rate_command_rad_s
    assert harness.spin_until(lambda: ap.rejected_commands == 4, 5.0), ap.last_rejection
    assert len(ap.rate_commands.pending) == 2
    assert ap.rejections.as_values() == {f'rejected rate_command: {k}': 1 for k in (
        'above_limit', 'not_finite', 'roll_not_controlled', 'wrong_frame')}
    t_end = 29.5
    sim = harness.sim_node(real_factory, scenario=SCENARIO, real_time_factor=0.0,
                           lockstep_control=True)
    assert harness.spin_until(lambda: sim.simulator.t_s >= t_end - 1e-9, 30.0 + 3.0 * t_end)
    assert sim.lockstep_timeouts == 0

    def command(t):
        return (0.0, 0.01) if t >= 28.0 - 1e-9 else ((-0.02, 0.0) if t >= 26.0 - 1e-9
                                                       else (0.0, 0.0))
    h = _history(ap)
    assert np.array_equal(h['cmd'], np.array([command(t) for t in h['t_s']]))
    pitch = h['t_s'] < 28.0
    _, over_q, settle_q = step_metrics(h['t_s'][pitch], h['x_sp'][pitch, 2], 26.0, -0.02)
    _, over_r, settle_r = step_metrics(h['t_s'], h['x_sp'][:, 3], 28.0, 0.01)
    print(f'DDS rate_command: pitch step overshoot {over_q:.4f}, settle {settle_q:.3f} s; '
          f'yaw step overshoot {over_r:.4f}, settle {settle_r:.3f} s')
    assert settle_q < 1.0 and over_q < 0.10 and settle_r < 1.0 and over_r < 0.10
    assert not h['saturated'].any()
    _equals_headless(h, scenario, points, command, t_end, 'rate_command')


def test_autopilot_diagnostics_report_the_rejected_rate_commands(harness, designed):
    """/diagnostics of autopilot_node: not engaged, nothing sent, and each rejected rate_command
    counted by reason with a WARN level naming the last one."""
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Vector3Stamped
    from aerobee_sim.interface import health
    ap = _autopilot(harness, designed)
    arrays = harness.collect(health.DIAGNOSTICS_TOPIC, DiagnosticArray,
                             qos.subscriber_qos('diagnostics'))
    pub = harness.probe.create_publisher(Vector3Stamped, topics.RATE_COMMAND_TOPIC,
                                         qos.publisher_qos('command'))
    assert harness.spin_until(lambda: pub.get_subscription_count() > 0, 5.0)
    for y, frame in ((math.nan, ap.nonrolling_frame_id), (0.0, 'base_link')):
        m = Vector3Stamped()
        m.header.frame_id = frame
        m.header.stamp.sec = 27
        m.vector.y = y
        pub.publish(m)
    assert harness.spin_until(lambda: ap.rejected_commands == 2, 5.0)

    def status():
        for array in reversed(arrays):
            for st in array.status:
                if st.name == 'autopilot_node: control':
                    return st
        return None
    assert harness.spin_until(
        lambda: (st := status()) is not None and st.level == bytes([health.WARN]), 5.0)
    st = status()
    values = {kv.key: kv.value for kv in st.values}
    assert values['engaged'] == 'false' and values['commands_sent'] == '0'
    assert values['rejected_commands'] == '2'
    assert values['rejected rate_command: not_finite'] == '1'
    assert values['rejected rate_command: wrong_frame'] == '1'
    assert st.message.startswith('rejected: rate_command')


@pytest.mark.parametrize('namespace, prefix, frame', [
    ('/rocket1', 'auto', 'rocket1/base_link_nonrolling'),
    ('/', 'auto', 'base_link_nonrolling'),
    ('/rocket1', '', 'base_link_nonrolling'),
    ('/', 'r2/', 'r2/base_link_nonrolling'),
])
def test_autopilot_nonrolling_frame_takes_the_frame_prefix(harness, designed, namespace, prefix,
                                                           frame):
    """As sim_node's frames: several rockets' rate commands in one graph do not collide."""
    from aerobee_sim.ros.autopilot_node import AutopilotNode
    _, model, points = designed
    node = AutopilotNode(context=harness.context, model=model, points=points, namespace=namespace,
                         parameter_overrides=[Parameter('scenario', value=SCENARIO),
                                              Parameter('frame_prefix', value=prefix)])
    try:
        assert node.nonrolling_frame_id == frame
    finally:
        node.destroy_node()


def test_rate_command_semantics_without_ros():
    from aerobee_sim.ros.autopilot_node import RateCommands, rate_command_from_flu
    rc = RateCommands()
    assert rc.at(10) is None
    rc.add(300, (3.0, 0.0))
    rc.add(100, (1.0, 0.0))
    rc.add(100, (1.5, 0.0))                 # same stamp: the later message wins
    assert rc.at(99) is None and rc.at(100) == (1.5, 0.0) and rc.at(299) == (1.5, 0.0)
    assert rc.at(301) == (3.0, 0.0)
    rc.clear()
    assert rc.at(1000) is None
    frame = 'rocket1/base_link_nonrolling'

    def command(vector, frame_id, *stamps):
        return rate_command_from_flu(vector, frame_id, frame, 1.0, *stamps)
    # FLU of B': y = -q' (nose up is negative y), z = -r'
    assert command((0.0, 0.02, -0.01), frame)[0] == (-0.02, 0.01)
    assert command((0.0, 1.0, 0.0), frame)[0] == (-1.0, 0.0)
    for vec, fid, reason in (((0.0, math.inf, 0.0), frame, 'not_finite'),
                             ((0.0, 0.0, 0.0), '', 'wrong_frame'),
                             ((0.0, 0.0, 0.0), 'base_link_nonrolling', 'wrong_frame'),
                             ((1e-3, 0.0, 0.0), frame, 'roll_not_controlled'),
                             ((0.0, 0.0, -1.0001), frame, 'above_limit')):
        assert command(vec, fid)[:2] == (None, reason)
    # a wall-clock stamp (2026) is far past any flight: it would never apply
    assert command((0.0, 0.0, 0.0), frame, 1.8e9, 900.0)[:2] == (None, 'wrong_stamp')
    assert command((0.0, 0.0, 0.0), frame, 900.0, 900.0)[0] == (0.0, 0.0)


@pytest.mark.parametrize('values, name', [
    ({'control_period_s': 0.0}, 'control_period_s'),
    ({'pitch_rate_command_rad_s': 1.5}, 'pitch_rate_command_rad_s'),
    ({'max_rate_command_rad_s': -0.1}, 'max_rate_command_rad_s'),
    ({'engage_time_s': math.inf}, 'engage_time_s'),
    ({'rate_source': 'gps'}, 'rate_source'),
    ({'nonrolling_frame_id': ' '}, 'nonrolling_frame_id'),
    ({'frame_prefix': '/rocket1'}, 'frame_prefix'),
    ({'rate_sorce': 'imu'}, 'rate_sorce'),
])
def test_autopilot_parameters_refused_naming_the_parameter(values, name):
    from aerobee_sim.interface.params import AUTOPILOT
    with pytest.raises(ParameterError) as info:
        AUTOPILOT.check(values)
    assert info.value.name == name and f"'{name}'" in str(info.value)
    if name == 'rate_sorce':
        assert 'did you mean rate_source?' in str(info.value)


def test_autopilot_step_beside_a_scenario_programme_is_refused():
    from aerobee_sim.ros.autopilot_node import check_programme, load_controlled_scenario
    from aerobee_sim.interface.params import AUTOPILOT
    scenario = load_controlled_scenario('controlled_pitch_programme.yaml')
    check_programme(AUTOPILOT.check({}), scenario)
    with pytest.raises(ParameterError) as info:
        check_programme(AUTOPILOT.check({'yaw_rate_command_rad_s': 0.01}), scenario)
    assert info.value.name == 'yaw_rate_command_rad_s'


@pytest.mark.parametrize('overrides, name', [
    ({'control_period_s': 20.0}, 'control_period_s'),     # descriptor range, refused by rclpy
    ({'engage_time_s': 5}, 'engage_time_s'),              # an integer for a double
    ({'scenario': 'nonrolling_1hz.yaml'}, 'scenario'),    # no control section
    ({'engage_tme_s': 5.0}, 'engage_tme_s'),              # misspelt: not silently ignored
])
def test_autopilot_node_refuses_to_start_naming_the_parameter(ros_context, overrides, name):
    from aerobee_sim.ros.autopilot_node import AutopilotNode
    overrides.setdefault('scenario', SCENARIO)
    with pytest.raises(ParameterError) as info:
        AutopilotNode(context=ros_context, model=object(), points=[],
                      parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()])
    assert info.value.name == name


def test_earth_rate_removal_against_the_closed_form_and_the_core_snapshot():
    """omega_e in the site's NED axes is Omega (cos lat, 0, -sin lat) at the geodetic latitude
    (WGS84 Omega = 7.292115e-5 rad/s); removed from the core's gyro truth it gives the core's
    Earth-relative rate."""
    from aerobee_sim.api import load_scenario, scenario_path
    from aerobee_sim.control.navigation import (
        earth_rate_site_ned, earth_relative_rate)
    from aerobee_sim.earth import earth_of
    from aerobee_sim.simulation.simulator import Simulator
    sc = load_scenario(scenario_path('controlled_rate_hold')).with_overrides(
        earth='wgs84_rotating')
    sim = Simulator(sc)
    lat = math.radians(sc.launch.latitude_deg)
    omega = 7.292115e-5
    assert earth_rate_site_ned(sim.model.earth) == pytest.approx(
        (omega * math.cos(lat), 0.0, -omega * math.sin(lat)), rel=1e-12, abs=1e-18)
    flat = load_scenario(scenario_path('controlled_rate_hold'))
    assert earth_rate_site_ned(earth_of(flat)) == (0.0, 0.0, 0.0)
    assert earth_rate_site_ned(earth_of(sc)) == earth_rate_site_ned(sim.model.earth)
    while sim.t_s < 5.0:
        sim.step(0.01)
    snap = sim.snapshot()
    got = earth_relative_rate(snap.omega_inertial_body_rad_s, snap.q_ned_from_body,
                              earth_rate_site_ned(sim.model.earth))
    assert got == pytest.approx(snap.omega_body_rad_s, abs=1e-15)
    assert max(abs(a - b) for a, b in zip(snap.omega_inertial_body_rad_s,
                                          snap.omega_body_rad_s)) > 3e-5


@pytest.mark.slow      # another 30 s lock-step flight; the 3.10 CI run leaves it out
def test_rates_from_the_imu_on_the_rotating_earth_equal_the_headless_loop(
        harness, real_factory, designed, tmp_path):
    """rate_source:=imu on a rotating Earth: the gyro (inertial rate) less the Earth's rate
    gives the loop of the true Earth-relative state (headless ``fly``); the gyro itself is off
    it by the Earth's rate (tens of microradians per second), more than the loop's agreement."""
    from sensor_msgs.msg import Imu
    from aerobee_sim.config import load_scenario
    from aerobee_sim.control.autopilot import ScheduledAutopilot
    from aerobee_sim.control.closed_loop import fly, step_metrics
    from aerobee_sim.paths import config_dir
    text = (config_dir() / 'scenarios' / SCENARIO).read_text()
    text = text.replace('vehicle: ../vehicle/', f'vehicle: {config_dir()}/vehicle/')
    path = tmp_path / 'controlled_rotating.yaml'
    path.write_text(text + '\nearth: wgs84_rotating\n')
    _, _, points = designed
    t_end = 27.5
    imu = harness.collect(topics.IMU_TOPIC, Imu, qos.subscriber_qos('sensor', 1000))
    sim, ap, odom = _closed_loop(harness, real_factory, designed, t_end, scenario=str(path),
                                 engage_time_s=25.0, rate_command_time_s=26.0,
                                 pitch_rate_command_rad_s=TARGET, rate_source='imu')
    assert sim.lockstep_timeouts == 0 and ap.engaged
    h = _history(ap)
    _, overshoot, settle = step_metrics(h['t_s'], h['x_sp'][:, 2], 26.0, TARGET)
    assert settle < 1.0 and overshoot < 0.10 and not h['saturated'].any()
    scenario = load_scenario(path)
    assert scenario.earth == 'wgs84_rotating'
    headless = fly(scenario, ScheduledAutopilot(points), _step_at(26.0), t_end_s=t_end,
                   t_start_s=25.0).arrays()
    q_err, r_err, p_err = _agreement(h, headless, t_end)
    by_stamp = {(m.header.stamp.sec, m.header.stamp.nanosec): m for m in odom}
    raw = max(max(abs(m.angular_velocity.y - by_stamp[k].twist.twist.angular.y),
                  abs(m.angular_velocity.z - by_stamp[k].twist.twist.angular.z))
              for m in imu if (k := (m.header.stamp.sec, m.header.stamp.nanosec)) in by_stamp)
    print(f'DDS (imu rates, rotating Earth) vs headless: max |dq| {q_err:.3e}, |dr| '
          f'{r_err:.3e} rad/s, |d panel| {p_err:.3e} rad; gyro - odom rate up to {raw:.3e} rad/s')
    assert raw > 1e-5
    assert q_err < 1e-9 and r_err < 1e-9 and p_err < 1e-9


def _step_at(t_step):
    def command(t):
        return (TARGET if t >= t_step - 1e-9 else 0.0, 0.0)
    return command


# ----------------------------------------------------------------------------- refusals
@pytest.mark.parametrize('node, args, name', [
    ('autopilot_node', [], 'scenario'),                        # nonrolling_1hz: no control section
    ('autopilot_node', ['-p', 'control_period_s:=abc'], 'control_period_s'),
    ('autopilot_node', ['-p', f'scenario:={SCENARIO}', '-p', 'pitch_rate_command_rad_s:=5.0'],
     'pitch_rate_command_rad_s'),
    ('autopilot_node', ['-p', f'scenario:={PROGRAMME}', '-p', 'yaw_rate_command_rad_s:=0.01'],
     'yaw_rate_command_rad_s'),                                # the scenario has a programme
    ('autopilot_node', ['-p', f'scenario:={SCENARIO}', '-p', 'max_rate_command_rad_s:=2.0'],
     'max_rate_command_rad_s'),
    ('autopilot_node', ['-p', f'scenario:={SCENARIO}', '-p', 'rate_source:=gyro'],
     'rate_source'),
    ('sim_node', ['-p', 'lockstep_control:=true'], 'lockstep_control'),
    ('sim_node', ['-p', f'scenario:={SCENARIO}', '-p', 'lockstep_control:=true', '-p',
                  'control_period_s:=0.015'], 'control_period_s'),
])
def test_bad_parameters_refuse_start_naming_the_parameter(node, args, name):
    import os
    import subprocess
    import sys
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    proc = subprocess.run([sys.executable, '-m', f'aerobee_sim.ros.{node}', '--ros-args', *args],
                          capture_output=True, text=True, timeout=60, env=env)
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert 'Traceback' not in proc.stderr
    assert f"{node}: refusing to start: parameter '{name}'" in proc.stderr, proc.stderr[-2000:]

"""sim_node's decisions without DDS: command checks (ros/commands.py), the /diagnostics status
(interface/health.py), the one-/clock-source decision (interface/clock_guard.py), the run-time parameter
changes and stepping settings (interface/params.py), the service table (interface/topics.py).

No node, no context: plain values in, plain values out. Frame changes are checked against the
axis definitions (REP 103: FLU x forward, y left, z up; FRD y right, z down; ENU vs NED axes
swapped east/north and up/down), not against the conversion module's own output.
"""
from __future__ import annotations

import math

import pytest

from aerobee_sim.interface import commands, params, topics
from aerobee_sim.interface import health
from aerobee_sim.interface.clock_guard import UNNAMED_CHECKS, UNNAMED_NODE, ClockGuard
from aerobee_sim.simulation import realtime

NAN = float('nan')


# --- commands ---------------------------------------------------------------------------------
def test_spin_command_accepts_up_to_the_limit_and_names_the_reason_beyond():
    assert commands.spin_command(-2.0, 2.0) == (-2.0, '', '')       # at the limit, sign kept
    value, kind, detail = commands.spin_command(2.5, 2.0)
    assert value is None and kind == 'above_limit' and 'max_spin_rad_s' in detail
    for bad in (NAN, math.inf, -math.inf):
        assert commands.spin_command(bad, 2.0)[:2] == (None, 'not_finite')


def test_disturbance_checks_frame_finite_and_magnitudes_and_turns_flu_into_frd():
    ok = commands.disturbance('base_link', 'base_link', (1.0, 2.0, 3.0), (0.1, -0.2, 0.3),
                              100.0, 10.0)
    # FLU -> FRD: forward stays, left = -right, up = -down.
    assert ok == (((1.0, -2.0, -3.0), (0.1, 0.2, -0.3)), '', '')
    assert commands.disturbance('odom', 'base_link', (0, 0, 0), (0, 0, 0), 1, 1)[1] == 'wrong_frame'
    assert commands.disturbance('b', 'b', (NAN, 0, 0), (0, 0, 0), 1, 1)[1] == 'not_finite'
    assert commands.disturbance('b', 'b', (0, 0, 0), (0, math.inf, 0), 1, 1)[1] == 'not_finite'
    # |(3, 4, 0)| = 5 N: accepted at a 5 N limit, refused at 4.9 N; the torque likewise.
    assert commands.disturbance('b', 'b', (3.0, 4.0, 0.0), (0, 0, 0), 5.0, 1.0)[0] is not None
    value, kind, detail = commands.disturbance('b', 'b', (3.0, 4.0, 0.0), (0, 0, 0), 4.9, 1.0)
    assert value is None and kind == 'above_limit' and '|force| 5 N' in detail
    value, kind, detail = commands.disturbance('b', 'b', (0, 0, 0), (0.0, 3.0, 4.0), 1.0, 4.9)
    assert kind == 'above_limit' and 'max_disturbance_torque_nm' in detail


def test_wind_checks_frame_finite_and_speed_and_turns_enu_into_ned():
    # ENU (east 3, north 4, up 1) is NED (north 4, east 3, down -1).
    assert commands.wind('odom', 'odom', (3.0, 4.0, 1.0), 10.0) == ((4.0, 3.0, -1.0), '', '')
    assert commands.wind('map', 'odom', (0, 0, 0), 10.0)[1] == 'wrong_frame'
    assert commands.wind('odom', 'odom', (0, NAN, 0), 10.0)[1] == 'not_finite'
    # |(3, 4, 1)| = sqrt(26) = 5.099 m/s.
    assert commands.wind('odom', 'odom', (3.0, 4.0, 1.0), 5.1)[0] is not None
    assert commands.wind('odom', 'odom', (3.0, 4.0, 1.0), 5.09)[1] == 'above_limit'


def test_fin_command_checks_in_order_and_passes_the_deflections_unchanged():
    names = ('canards_0', 'canards_1', 'canards_2', 'canards_3')
    limit = math.radians(10.0)
    good = (0.01, -0.02, 0.03, -0.04)
    assert commands.fin_command([], good, names, limit) == (good, '', '')
    assert commands.fin_command(list(names), good, names, limit)[0] == good
    assert commands.fin_command([], good, (), None)[1] == 'no_control_surfaces'
    assert commands.fin_command([], good[:3], names, limit)[1] == 'wrong_length'
    assert commands.fin_command(['a', 'b', 'c', 'd'], good, names, limit)[1] == 'wrong_names'
    assert commands.fin_command([], (0.0, NAN, 0.0, 0.0), names, limit)[1] == 'not_finite'
    assert commands.fin_command([], (0.0, 0.0, -1.01 * limit, 0.0), names, limit)[1] \
        == 'above_limit'
    # At the limit after a degree round trip (a rounding step above it) is the limit.
    at_limit = math.radians(math.degrees(limit))
    assert commands.fin_command([], (at_limit, 0, 0, 0), names, limit)[0] is not None
    # The stamp is checked last: a malformed message is refused for its shape first.
    assert commands.fin_command([], good, names, limit, 'not the instant') == \
        (None, 'wrong_stamp', 'not the instant')
    assert commands.fin_command([], good[:2], names, limit, 'not the instant')[1] == 'wrong_length'


def test_limits_read_the_four_parameters():
    settings = params.validate({'max_spin_rad_s': 3.0, 'max_disturbance_force_n': 4.0,
                                'max_disturbance_torque_nm': 5.0, 'max_wind_m_s': 6.0})
    assert commands.Limits.of(settings) == commands.Limits(3.0, 4.0, 5.0, 6.0)


# --- /diagnostics -----------------------------------------------------------------------------
def _status(achieved=1.0, new_drops=0, rejections=None, **values):
    values.setdefault('phase', 'free')
    values.setdefault('halted', False)
    values.setdefault('sim_time_s', 12.5)
    values.setdefault('real_time_factor', 1.0)
    return health.sim_status(health.SimHealth(**values), achieved, new_drops,
                             rejections or health.Rejections())


def test_sim_status_ok_carries_the_phase_and_every_key():
    level, message, values = _status()
    assert (level, message) == (health.OK, 'free')
    assert set(values) == {'phase', 'sim_time_s', 'requested_real_time_factor',
                           'achieved_real_time_factor', 'catch_up_dropped_s', 'catch_up_drops',
                           'rejected_commands', 'pacers', 'pace_slowest_s', 'pacers_lost',
                           'publishing_clock', 'clock_conflict'}
    assert values['sim_time_s'] == 12.5 and values['rejected_commands'] == 0


def test_sim_status_cannot_keep_up_only_while_running_at_a_factor():
    # Below LATE_FRACTION (0.9) of the factor asked for, or a catch-up drop: WARN.
    assert _status(achieved=0.85)[0] == health.WARN
    assert 'cannot keep up' in _status(achieved=0.85)[1]
    assert _status(achieved=0.95)[0] == health.OK
    assert _status(achieved=1.0, new_drops=1)[0] == health.WARN
    # Not while idle (paused, waiting, impact, halted), nor as fast as possible (factor 0).
    for phase in ('paused', 'waiting_for_subscribers', 'waiting_for_pacers', 'impact'):
        assert _status(achieved=0.0, phase=phase)[0] == health.OK
    assert _status(achieved=0.0, halted=True)[0] == health.OK
    assert _status(achieved=0.0, real_time_factor=0.0)[0] == health.OK


def test_sim_status_errors_win_over_warnings_and_the_clock_conflict_over_all():
    rejections = health.Rejections()
    rejections.add('wind', 'wrong_frame', "frame_id 'map' is not the world frame 'odom'")
    level, message, _ = _status(phase='error', rejections=rejections)
    assert level == health.ERROR and 'call reset' in message
    level, message, values = _status(phase='error', clock_conflict='stopped publishing /clock')
    assert (level, message) == (health.ERROR, 'stopped publishing /clock')
    assert values['clock_conflict'] == 'stopped publishing /clock'


def test_sim_status_lockstep_pacers_and_rejections_warn_in_that_order():
    waiting = health.LockstepHealth(waiting_for_s=2.5, wait_s=3.0, timeouts=1, timeout_s=2.0)
    level, message, values = _status(lockstep=waiting, pacers_lost=('recorder',))
    assert level == health.WARN and 'no fin_command stamped 2.500000 s' in message
    assert values['lockstep_control'] is True and values['lockstep_timeouts'] == 1
    assert values['lockstep_waiting_for_s'] == 2.5 and values['lockstep_wait_s'] == 3.0
    short = health.LockstepHealth(NAN, 0.0, 0, 2.0)
    level, message, values = _status(lockstep=short, pacers_lost=('recorder',), pacers=0,
                                     pacers_required=1)
    assert level == health.WARN and message.startswith('pacer(s) recorder went silent')
    assert 'with 0 of 1' in message and values['pacers_lost'] == 'recorder'
    rejections = health.Rejections()
    rejections.add('spin_command', 'not_finite', 'not finite (nan)')
    rejections.add('spin_command', 'not_finite', 'not finite (nan)')
    level, message, values = _status(rejections=rejections)
    assert (level, message) == (health.WARN, 'rejected: spin_command: not finite (nan)')
    assert values['rejected_commands'] == 2 and values['rejected spin_command: not_finite'] == 2
    assert 'lockstep_control' not in values


def test_sim_diagnostics_rate_window_drops_and_period_on_a_fake_clock():
    now = [100.0]
    diag = health.SimDiagnostics(sim_t_s=0.0, period_s=1.0, clock=lambda: now[0])
    now[0] = 100.5
    assert not diag.due()
    now[0] = 100.96                     # 0.95 of the period: due (a timer firing a bit early)
    assert diag.due()
    assert not diag.due()
    now[0] = 102.0                      # 2 wall s for 1 sim s: half real time, one drop
    sampled = health.SimHealth('free', False, 1.0, 1.0, catch_up_drops=3)
    level, message, values = diag.status(sampled, health.Rejections())
    assert values['achieved_real_time_factor'] == pytest.approx(0.5)
    assert level == health.WARN and 'achieved real-time factor 0.500 of 1' in message
    now[0] = 103.0                      # 1 sim s per wall s and no new drop: OK again
    sampled = health.SimHealth('free', False, 2.0, 1.0, catch_up_drops=3)
    assert diag.status(sampled, health.Rejections())[0] == health.OK


def test_node_phase_waits_for_subscribers_unless_failed():
    assert health.node_phase('tower', subscribers_matched=False) == 'waiting_for_subscribers'
    assert health.node_phase('error', subscribers_matched=False) == 'error'
    assert health.node_phase('free', subscribers_matched=True) == 'free'


# --- one /clock source --------------------------------------------------------------------------
def test_clock_guard_names_the_other_publishers_not_itself():
    guard = ClockGuard('stop_publishing', publishing=True)
    assert guard.others(1, ['/sim_node'], '/sim_node') == []
    assert guard.others(3, ['/b/sim_node', '/sim_node', '/a/sim_node'], '/sim_node') == \
        ['/a/sim_node', '/b/sim_node']
    # A namesake elsewhere in the graph is another node: only one copy of its own name goes.
    assert guard.others(2, ['/sim_node', '/sim_node'], '/sim_node') == ['/sim_node']
    assert ClockGuard('stop', publishing=False).others(2, ['/x'], '/sim_node') == []


def test_clock_guard_waits_a_few_checks_for_an_unnamed_publisher():
    guard = ClockGuard('stop_publishing', publishing=True)
    for _ in range(UNNAMED_CHECKS):
        assert guard.others(2, ['/sim_node'], '/sim_node') == []
    assert guard.others(2, ['/sim_node'], '/sim_node') == [UNNAMED_NODE]


def test_clock_guard_verdicts():
    guard = ClockGuard('stop_publishing', publishing=True)
    assert guard.startup_refusal(['/other']) is None and guard.verdict([]) is None
    verdict = guard.verdict(['/other'])
    assert not verdict.stop and '/other publishes it too' in verdict.message
    assert guard.conflict == verdict.message and not guard.publishing
    assert guard.others(2, ['/other', '/sim_node'], '/sim_node') == []     # no source any more
    stop = ClockGuard('stop', publishing=True)
    assert 'clock_conflict' in stop.startup_refusal(['/other'])
    assert stop.startup_refusal([]) is None
    verdict = stop.verdict(['/other'])
    assert verdict.stop and '/other' in verdict.message and 'publish_clock' in verdict.message


# --- parameter changes --------------------------------------------------------------------------
@pytest.fixture(scope='module')
def base(sim_node_defaults):
    return sim_node_defaults


def test_any_time_change_applies_without_rebuild_even_in_flight(base):
    settings, scenario, shown = base
    changes = params.ParameterChanges(settings)
    assert changes.check(shown, [('real_time_factor', 0.5)], scenario, True, 30.0) is None
    pending = changes.take()
    assert not pending.rebuild and pending.scenario is scenario
    assert pending.settings['real_time_factor'] == 0.5
    # The resolved values shown still mean "from the scenario": no override appears.
    assert dict(pending.settings.overrides) == dict(settings.overrides)
    assert changes.take() is None


def test_not_in_flight_change_is_refused_in_flight_and_rebuilds_on_the_ground(base):
    settings, scenario, shown = base
    changes = params.ParameterChanges(settings)
    reason = changes.check(shown, [('elevation_deg', 80.0), ('real_time_factor', 0.5)],
                           scenario, True, 12.345)
    assert 'elevation_deg' in reason and 'mid-flight (t = 12.35 s)' in reason
    assert 'real_time_factor' not in reason and changes.take() is None
    assert changes.check(shown, [('elevation_deg', 80.0)], scenario, False, 0.0) is None
    pending = changes.take()
    assert pending.rebuild and 'elevation_deg' not in pending.from_scenario
    assert pending.scenario.launch.elevation_deg == pytest.approx(80.0)
    assert 'elevation_deg' in changes.from_scenario         # until applied
    changes.applied(pending)
    assert 'elevation_deg' not in changes.from_scenario
    # Set back to NaN: from the scenario again.
    assert changes.check(shown, [('elevation_deg', NAN)], scenario, False, 0.0) is None
    assert 'elevation_deg' in changes.take().from_scenario


def test_invalid_or_foreign_changes(base):
    settings, scenario, shown = base
    changes = params.ParameterChanges(settings)
    assert "'real_time_factor'" in changes.check(shown, [('real_time_factor', -2.0)], scenario,
                                                 False, 0.0)
    assert changes.check(shown, [('use_sim_time', True)], scenario, True, 5.0) is None
    assert changes.take() is None               # nothing of sim_node's: nothing to apply


def test_resolved_updates_report_the_scenario_values(base):
    settings, scenario, _ = base
    updates = dict(params.resolved_updates(scenario, ['elevation_deg', 'frame']))
    assert list(updates) == ['elevation_deg', 'frame']
    assert updates['elevation_deg'] == pytest.approx(scenario.launch.elevation_deg)
    assert updates['frame'] == scenario.frame


# --- stepping settings --------------------------------------------------------------------------
def test_tick_period_is_the_odom_period_capped_and_a_budget_at_factor_zero():
    assert params.tick_period_s(params.validate({'odom_rate_hz': 100.0})) == pytest.approx(0.01)
    slow = params.validate({'odom_rate_hz': 10.0, 'navsat_rate_hz': 10.0})
    assert params.tick_period_s(slow) == params.MAX_TICK_PERIOD_S
    fast = params.validate({'odom_rate_hz': 10.0, 'real_time_factor': 0.0})
    assert params.tick_period_s(fast) == pytest.approx(min(0.05, realtime.BUDGET_S))


def test_stepper_config_and_pace_window_follow_the_parameters():
    settings = params.validate({'physics_rate_hz': 1000.0, 'publish_rate_hz': 100.0,
                                'imu_rate_hz': 500.0, 'real_time_factor': 2.0,
                                'max_catch_up_s': 0.5})
    config = params.stepper_config(settings)
    assert config.dt_s == pytest.approx(1e-3) and config.decimation == 10
    assert config.real_time_factor == 2.0 and config.max_catch_up_s == 0.5
    # 50 samples of the fastest stream (imu, 500 Hz) = 0.1 s of sim time.
    assert params.pace_window_s(settings, 50) == pytest.approx(0.1)


# --- services -----------------------------------------------------------------------------------
def test_service_table_has_gazebo_names_with_empty_and_documented_aliases():
    by_name = {spec.name: spec for spec in topics.SERVICES}
    for name in ('reset_simulation', 'pause_physics', 'unpause_physics'):
        assert by_name[name].type_name == 'std_srvs/srv/Empty'
    assert by_name['reset'].alias_of == 'reset_simulation'
    assert by_name['pause'].type_name == 'std_srvs/srv/SetBool'
    with open(_docs('ros_interface.md'), encoding='utf-8') as f:
        text = f.read()
    for spec in topics.SERVICES:
        assert f'| `{spec.name}` |' in text, spec.name


def test_every_service_has_a_handler_on_sim_node():
    pytest.importorskip('rclpy')
    from aerobee_sim.ros.sim_node import SimNode
    for spec in topics.SERVICES:
        assert callable(getattr(SimNode, f'_on_{spec.name}', None)), spec.name


def _docs(name):
    from pathlib import Path
    return Path(__file__).resolve().parents[2] / 'docs' / name

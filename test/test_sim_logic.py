"""sim_node's decisions without ROS, in the interface layer (the class imported below).

They are driven here as sim_node drives them (attach the streams, start, then commands,
services, parameter changes, start-up holds and /clock checks), with fakes for the node's ports:
a logger recording (severity, message, kwargs), the publishers (``streams``), the stepper's
output and a wall clock moved by hand. The simulator is the real core ``Simulator`` (wrapped to
record the commands handed to it). Expected values come from docs/ros_interface.md and the
docstrings (frame changes from the axis definitions: FLU vs FRD, ENU vs NED), never from the
code's own earlier output.
"""
from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from aerobee_sim.interface import health, params
from aerobee_sim.interface.params import ParameterError
from aerobee_sim.interface.sim_logic import Applied, SimLogic
from aerobee_sim.simulation.simulator import Simulator

NAN = float('nan')
CONTROLLED = 'controlled_rate_hold'     # a shipped scenario whose vehicle has canards


# --- fakes of the node's ports ------------------------------------------------------------------
class FakeClock:
    """Wall seconds, moved only by ``advance``."""

    def __init__(self, now: float = 100.0) -> None:
        self.now = now
        self.per_call = 0.0     # > 0: each reading moves it on (a tick's budget then ends)

    def __call__(self) -> float:
        now = self.now
        self.now += self.per_call
        return now

    def advance(self, dt_s: float) -> None:
        self.now += dt_s


class FakeLogger:
    """rclpy's logger methods, recording (severity, message, kwargs)."""

    def __init__(self) -> None:
        self.lines: list[tuple[str, str, dict]] = []

    def info(self, message, **kwargs):
        self.lines.append(('info', message, kwargs))

    def warning(self, message, **kwargs):
        self.lines.append(('warning', message, kwargs))

    def error(self, message, **kwargs):
        self.lines.append(('error', message, kwargs))

    def of(self, severity: str) -> list[str]:
        return [message for s, message, _ in self.lines if s == severity]


class FakeStreams:
    """The publishers' side the node's logic uses (``sim_publisher.StatePublisher``'s)."""

    def __init__(self, publish_clock: bool = True) -> None:
        self.pub_clock = object() if publish_clock else None
        self.pub_bodies: dict[str, object] = {}
        self.clock_stops = 0
        self.added: list[tuple[str, ...]] = []
        self.sensor_errors: list[object] = []
        self.matched = {'odom': 0, 'imu': 0, 'air/mach': 0}
        self.controller = False

    def stop_clock(self) -> bool:
        was = self.pub_clock is not None
        self.pub_clock = None
        self.clock_stops += 1
        return was

    def add_bodies(self, bodies) -> None:
        bodies = tuple(bodies)
        self.added.append(bodies)
        for name in bodies:
            self.pub_bodies.setdefault(name, object())

    def set_sensor_error(self, spec) -> None:
        self.sensor_errors.append(spec)

    def readers(self) -> dict[str, int]:
        return dict(self.matched)

    def controller_streams_matched(self) -> bool:
        return self.controller


class FakeOutput:
    """What the core stepper hands out (``realtime.Output``), recorded."""

    def __init__(self) -> None:
        self.states: list[tuple[float, tuple[str, ...]]] = []
        self.events: list[tuple[str, float, bool]] = []
        self.logs: list[tuple[str, str]] = []

    def state(self, snap, streams) -> None:
        self.states.append((float(snap.t_s), tuple(streams)))

    def body_state(self, name, snap) -> None:
        pass

    def event(self, name, t_s, snap, message, final) -> None:
        self.events.append((name, float(t_s), bool(final)))

    def log(self, level, message) -> None:
        self.logs.append((level, message))


class RecordingSimulator(Simulator):
    """The core simulator, recording the commands handed to it; ``fail_reset`` makes reset
    raise (a reset the core refuses)."""

    def __init__(self, scenario, auto_launch):
        self.commands: list[tuple] = []
        self.fail_reset = ''
        super().__init__(scenario, auto_launch=auto_launch)

    def reset(self):
        if self.fail_reset:
            raise RuntimeError(self.fail_reset)
        super().reset()

    def set_spin_command(self, rate_rad_s):
        self.commands.append(('spin', rate_rad_s))
        super().set_spin_command(rate_rad_s)

    def set_disturbance(self, force_body_n, torque_body_nm):
        self.commands.append(('disturbance', tuple(force_body_n), tuple(torque_body_nm)))
        super().set_disturbance(force_body_n, torque_body_nm)

    def set_wind(self, wind_ned_m_s):
        self.commands.append(('wind', tuple(wind_ned_m_s)))
        super().set_wind(wind_ned_m_s)

    def set_fin_deflection(self, panels_rad):
        self.commands.append(('fins', tuple(panels_rad)))
        super().set_fin_deflection(panels_rad)


class Factory:
    """``factory(scenario, auto_launch)``: records every call; refuses from call ``refuse_from``
    (1-based) on, as a simulator refusing a scenario does."""

    def __init__(self, refuse_from: int = 0) -> None:
        self.calls: list[tuple[object, bool]] = []
        self.refuse_from = refuse_from

    def __call__(self, scenario, auto_launch):
        self.calls.append((scenario, auto_launch))
        if self.refuse_from and len(self.calls) >= self.refuse_from:
            raise ValueError('no aerodynamic data for this vehicle')
        return RecordingSimulator(scenario, auto_launch)


# --- set-up as sim_node does it -----------------------------------------------------------------
@pytest.fixture(scope='module')
def base(sim_node_defaults):
    return sim_node_defaults


def make(values=None, *, namespace='/', other_clocks=(), factory=None, publish_clock=True,
         start=True):
    """The node's logic built, attached and (``start``) started as sim_node's constructor does."""
    settings = params.validate(dict(values or {}))
    clock, logger = FakeClock(), FakeLogger()
    factory = factory or Factory()
    logic = SimLogic(settings, factory, logger, namespace, clock)
    streams = FakeStreams(publish_clock)
    logic.attach(streams)
    output = FakeOutput()
    if start:
        logic.start(list(other_clocks), output, 'fin_command')
    return SimpleNamespace(logic=logic, clock=clock, logger=logger, streams=streams,
                           output=output, factory=factory)


def shown_values(logic):
    """The parameter values the node shows (and hands to check_change): the settings with the
    "from the scenario" ones at their resolved values."""
    shown = dict(logic.settings.values)
    shown.update(dict(logic.resolved_updates()))
    return shown


def run_for(run, wall_s, tick_s=0.1):
    """Tick the stepper as the node's timer does while the fake wall clock moves ``wall_s``."""
    for _ in range(int(round(wall_s / tick_s))):
        run.clock.advance(tick_s)
        run.logic.stepper.tick()


# --- construction -------------------------------------------------------------------------------
def test_a_simulator_refusing_the_scenario_is_a_scenario_parameter_error(base):
    """A core refusal becomes ParameterError('scenario', ...) with the cause; a ParameterError
    raised by the factory keeps its own parameter name."""
    settings = base[0]
    with pytest.raises(ParameterError) as err:
        SimLogic(settings, Factory(refuse_from=1), FakeLogger(), '/', FakeClock())
    assert err.value.name == 'scenario' and 'no aerodynamic data' in str(err.value)

    def blames_frame(scenario, auto_launch):
        raise ParameterError('frame', 'not for this vehicle')
    with pytest.raises(ParameterError) as err:
        SimLogic(settings, blames_frame, FakeLogger(), '/', FakeClock())
    assert err.value.name == 'frame'


# --- commands -----------------------------------------------------------------------------------
def test_spin_command_reaches_the_core_up_to_max_spin_and_is_rejected_beyond():
    """spin_command: abs(rate) <= max_spin_rad_s (default 60) goes to the core with its sign;
    beyond it, or not finite, nothing reaches the core and the reason is counted."""
    run = make()
    s = run.logic
    s.spin_command(-60.0)
    s.spin_command(60.5)
    s.spin_command(NAN)
    s.spin_command(math.inf)
    assert s.sim.commands == [('spin', -60.0)]
    assert dict(s.rejections.counts) == {'spin_command: above_limit': 1,
                                         'spin_command: not_finite': 2}


def test_disturbance_in_flu_reaches_the_core_in_frd_and_needs_the_body_frame():
    """A wrench in FLU at the CG becomes FRD (x kept, y and z negated); one stamped in another
    frame than body_frame_id, or above max_disturbance_force_n, has no effect."""
    run = make({'max_disturbance_force_n': 10.0})
    s = run.logic
    s.disturbance('base_link', (1.0, 2.0, 3.0), (0.1, -0.2, 0.3))
    s.disturbance('odom', (1.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    s.disturbance('base_link', (6.0, 8.0, 0.1), (0.0, 0.0, 0.0))     # |F| > 10 N
    assert s.sim.commands == [('disturbance', (1.0, -2.0, -3.0), (0.1, 0.2, -0.3))]
    assert dict(s.rejections.counts) == {'disturbance: wrong_frame': 1,
                                         'disturbance: above_limit': 1}


def test_wind_in_enu_reaches_the_core_in_ned_in_the_namespaced_world_frame():
    """In namespace /rocket1 (frame_prefix auto) the frames are 'rocket1/odom' etc.; a wind in
    ENU stamped with that world frame reaches the core as NED, one stamped 'odom' is refused."""
    run = make(namespace='/rocket1')
    s = run.logic
    assert s.frames == ('rocket1/odom', 'rocket1/base_link', 'rocket1/base_link')
    s.wind('odom', (1.0, 0.0, 0.0))
    s.wind('rocket1/odom', (3.0, 4.0, 1.0))      # east 3, north 4, up 1
    assert s.sim.commands == [('wind', (4.0, 3.0, -1.0))]
    assert dict(s.rejections.counts) == {'wind: wrong_frame': 1}
    assert "'rocket1/odom'" in s.rejections.last


def test_fin_command_needs_control_surfaces_and_sets_the_panels_within_their_limit():
    """The default vehicle has no control section: a fin_command is rejected
    ('no_control_surfaces'). With canards (4 panels, max_deflection_deg 10): names empty or
    canards_0..3 and abs(delta) <= 10 deg are accepted unchanged; above the limit or misnamed
    is rejected."""
    plain = make().logic
    assert plain.fin_command([], [0.0, 0.0, 0.0, 0.0], 0) is False
    assert plain.fin_commands == 0 and plain.sim.commands == []
    assert dict(plain.rejections.counts) == {'fin_command: no_control_surfaces': 1}
    run = make({'scenario': CONTROLLED})
    s = run.logic
    names = ['canards_0', 'canards_1', 'canards_2', 'canards_3']
    good = (0.01, -0.02, 0.03, -0.04)
    # Not lock-stepped: an accepted command never asks for an immediate tick.
    assert s.fin_command([], good, 0) is False
    assert s.fin_command(names, good, 123) is False
    s.fin_command([], (0.0, 0.0, math.radians(10.5), 0.0), 0)
    s.fin_command(['a', 'b', 'c', 'd'], good, 0)
    assert s.sim.commands == [('fins', good), ('fins', good)]
    assert s.fin_commands == 2
    assert dict(s.rejections.counts) == {'fin_command: above_limit': 1,
                                         'fin_command: wrong_names': 1}


# --- lock-step ----------------------------------------------------------------------------------
def test_lockstep_takes_only_the_awaited_stamp_and_reports_a_long_wait():
    """lockstep_control needs control surfaces (start refuses it for the default vehicle). The
    physics waits at t = 0 for the fin_command stamped 0 ns: another stamp is rejected
    ('wrong_stamp'); the awaited one asks the node to step on at once, which then runs one
    control period (control_period_s 0.01 s) to the next wait. A wait longer than
    lockstep_timeout_s (2 s) of wall time puts the status at WARN."""
    plain = make({'lockstep_control': True}, start=False)
    with pytest.raises(ParameterError) as err:
        plain.logic.start([], plain.output, 'fin_command')
    assert err.value.name == 'lockstep_control'
    run = make({'scenario': CONTROLLED, 'lockstep_control': True, 'real_time_factor': 0.0})
    s = run.logic
    s.stepper.tick()                    # first state out, then held at the control instant 0
    assert s.sim.t_s == 0.0 and s.lockstep_wait_s() == 0.0
    run.clock.advance(3.0)
    assert s.lockstep_wait_s() == pytest.approx(3.0)
    level, message, values = s.status()
    assert level == health.WARN and 'no fin_command stamped 0.000000 s' in message
    assert values['lockstep_wait_s'] == pytest.approx(3.0)
    assert s.fin_command([], (0.0,) * 4, 1_000_000) is False          # 1 ms: not the instant
    assert dict(s.rejections.counts) == {'fin_command: wrong_stamp': 1}
    assert s.fin_command([], (0.0,) * 4, 0) is True
    s.stepper.tick()
    assert s.sim.t_s == pytest.approx(0.01)
    # The command of an instant already flown is not taken again.
    assert s.fin_command([], (0.0,) * 4, 0) is False
    assert s.fin_commands == 1 and s.rejections.counts['fin_command: wrong_stamp'] == 2
    # Paused: the awaited command is taken, but there is nothing to step at once.
    s.paused = True
    assert s.fin_command([], (0.0,) * 4, 10_000_000) is False
    assert s.fin_commands == 2


# --- rejections and status ----------------------------------------------------------------------
def test_rejections_are_logged_once_per_topic_and_reason_then_once_a_second_and_counted():
    """The first rejection of each (topic, reason) is logged at once; repeats within a second are
    held back and counted, the next line a second later says how many were held."""
    run = make()
    s, log = run.logic, run.logger
    s.spin_command(NAN)
    s.spin_command(NAN)
    s.spin_command(math.inf)
    s.spin_command(100.0)                     # another reason: logged at once
    s.wind('map', (0.0, 0.0, 0.0))            # another topic: logged at once
    run.clock.advance(0.5)
    s.spin_command(NAN)                       # still within the second: held
    assert len(log.of('warning')) == 3
    first, limit, wind = log.of('warning')
    assert first.startswith('rejected spin_command: not finite')
    assert limit.startswith('rejected spin_command: ') and 'max_spin_rad_s' in limit
    assert wind.startswith('rejected wind: ') and "'map'" in wind
    run.clock.advance(0.5)                    # one second after the first line
    s.spin_command(NAN)
    assert len(log.of('warning')) == 4
    assert log.of('warning')[-1].endswith('(3 more of this kind not logged)')
    assert s.rejections.total == 7
    _, _, values = s.status()
    assert values['rejected_commands'] == 7
    assert values['rejected spin_command: not_finite'] == 5
    assert values['rejected spin_command: above_limit'] == 1
    assert values['rejected wind: wrong_frame'] == 1


def test_status_is_ok_while_keeping_up_and_warns_after_a_rejection():
    """One wall second at real_time_factor 1 advances one sim second (OK, the core's phase);
    after a rejected command the status is WARN 'rejected: <topic>: <why>'."""
    run = make()
    s = run.logic
    run_for(run, 1.0)
    level, message, values = s.status()
    assert values['sim_time_s'] == pytest.approx(1.0, abs=s.settings.physics_dt_s)
    assert values['achieved_real_time_factor'] == pytest.approx(1.0, abs=0.01)
    assert level == health.OK and message == values['phase'] != 'waiting_for_subscribers'
    assert values['rejected_commands'] == 0 and values['publishing_clock'] is True
    s.spin_command(NAN)
    run_for(run, 1.0)
    level, message, values = s.status()
    assert level == health.WARN and message.startswith('rejected: spin_command: not finite')
    assert values['rejected_commands'] == 1


# --- start-up holds -----------------------------------------------------------------------------
def test_wait_for_subscribers_holds_until_every_stream_has_its_readers():
    """wait_for_subscribers N: held (phase waiting_for_subscribers, a throttled info naming the
    streams short) until every stream has N readers, or 5 s after the first one has them, then
    it starts with a warning naming the streams still short; all matched at once: no warning."""
    run = make({'wait_for_subscribers': 1})
    s, streams, log = run.logic, run.streams, run.logger
    assert s.subscribers_matched() is False
    assert s.flight_phase() == 'waiting_for_subscribers'
    waiting = [(m, kw) for sev, m, kw in log.lines if sev == 'info' and m.startswith('waiting')]
    assert 'odom' in waiting[-1][0] and 'imu' in waiting[-1][0]
    assert waiting[-1][1].get('throttle_duration_sec', 0) > 0
    streams.matched.update({'odom': 1, 'air/mach': 1})
    assert s.subscribers_matched() is False          # the clock for the others starts now
    run.clock.advance(4.9)
    assert s.subscribers_matched() is False
    run.clock.advance(0.1)
    assert s.subscribers_matched() is True
    assert log.of('warning')[-1].startswith('starting with fewer than 1 matched reader(s) on imu')
    assert s.flight_phase() == 'tower'
    # Real time starts when the gate opens: the 5 s held are not caught up (nor given up).
    run_for(run, 0.1)
    assert s.sim.t_s == pytest.approx(0.1, abs=s.settings.physics_dt_s)
    assert s.stepper.catch_up_drops == 0
    # Every stream matched at the first check: it starts with an info line, no warning.
    run = make({'wait_for_subscribers': 2})
    run.streams.matched = {'odom': 2, 'imu': 3, 'air/mach': 2}
    assert run.logic.subscribers_matched() is True
    assert run.logger.of('warning') == []
    assert any('subscribers matched' in m for m in run.logger.of('info'))


def test_controller_matched_needs_a_fin_command_publisher_and_the_controller_streams():
    """Lock-step start: both a fin_command publisher and the controller's subscriptions."""
    run = make()
    s, streams = run.logic, run.streams
    assert s.controller_matched(1) is False           # no subscribers of odom, air/* yet
    streams.controller = True
    assert s.controller_matched(0) is False           # no controller publishing fin_command
    assert s.controller_matched(2) is True
    assert len([m for m in run.logger.of('info') if m.startswith('lock-step: waiting')]) == 2


def test_pace_ack_resumes_at_once_only_as_fast_as_possible_and_a_silent_pacer_is_dropped():
    """pace_subscribers 1: held until the pacer is heard (waiting_for_pacers); its ack asks for
    an immediate tick at real_time_factor 0; then no more than 50 imu samples (0.1 s at 500 Hz)
    run ahead of it. A pacer silent for pace_timeout_s (5 s) is dropped: WARN, pacer lost. At
    a real_time_factor > 0 an ack never asks for a tick."""
    run = make({'pace_subscribers': 1, 'real_time_factor': 0.0})
    s = run.logic
    s.stepper.tick()
    assert s.flight_phase() == 'waiting_for_pacers' and s.sim.t_s == 0.0
    assert s.pace_ack('recorder', 0.0) is True
    s.stepper.tick()
    assert s.sim.t_s == pytest.approx(0.1)
    assert s.pace_ack('recorder', 0.05) is True
    s.paused = True
    assert s.pace_ack('recorder', 0.05) is False      # paused: no tick to make
    s.paused = False
    run.clock.advance(4.0)
    s.stepper.tick()                                  # 4 s of silence: still a pacer
    assert s.sim.t_s == pytest.approx(0.15) and s.status()[0] == health.OK
    run.clock.advance(1.5)
    run.clock.per_call = 1e-4       # unpaced at factor 0, the tick runs for its wall budget
    s.stepper.tick()                                  # 5.5 s: dropped, runs on unpaced
    level, message, values = s.status()
    assert level == health.WARN and message.startswith('pacer(s) recorder went silent')
    assert values['pacers_lost'] == 'recorder'
    # At a real-time factor the timer paces the ticks: an ack never asks for one.
    run = make({'pace_subscribers': 1})
    run.logic.stepper.tick()
    assert run.logic.pace_ack('recorder', 0.0) is False


# --- /clock -------------------------------------------------------------------------------------
def test_clock_conflict_stop_refuses_to_start_beside_another_clock():
    """clock_conflict 'stop' with another /clock publisher at start-up: ParameterError
    ('clock_conflict') naming it; nothing is started."""
    run = make({'clock_conflict': 'stop'}, start=False)
    with pytest.raises(ParameterError) as err:
        run.logic.start(['/bag_player'], run.output, 'fin_command')
    assert err.value.name == 'clock_conflict' and '/bag_player' in str(err.value)
    assert run.logic.stepper is None and run.streams.clock_stops == 0
    alone = make({'clock_conflict': 'stop'})        # no other source: starts
    assert alone.logic.stepper is not None and alone.logic.exit_reason == ''


def test_clock_conflict_stop_publishing_stops_the_clock_and_flies_on():
    """The default 'stop_publishing' with another source at start-up: /clock is stopped, one
    error names the other node, the run goes on; the status is ERROR for the rest of the run,
    publishing_clock false."""
    run = make(other_clocks=['/bag_player'])
    s = run.logic
    assert run.streams.clock_stops == 1 and run.streams.pub_clock is None
    assert len(run.logger.of('error')) == 1 and '/bag_player' in run.logger.of('error')[0]
    assert s.exit_reason == '' and s.paused is False
    run_for(run, 0.5)
    assert s.sim.t_s == pytest.approx(0.5, abs=s.settings.physics_dt_s)
    level, message, values = s.status()
    assert level == health.ERROR and '/bag_player' in message
    assert values['publishing_clock'] is False and '/bag_player' in values['clock_conflict']


def test_clock_conflict_stop_while_running_pauses_and_gives_the_exit_reason_once():
    """'stop' and another source appearing later: /clock stopped, stepping paused, exit_reason
    set, one error; the node's later checks (ClockGuard.others) find no conflict again, since
    this node no longer publishes /clock."""
    run = make({'clock_conflict': 'stop'})
    s = run.logic
    others = s.clock_guard.others(2, ['/rocket2/sim_node', '/sim_node'], '/sim_node')
    s.clock_conflict_seen(others)
    assert run.streams.clock_stops == 1 and s.paused is True
    assert '/rocket2/sim_node' in s.exit_reason
    s.clock_conflict_seen(s.clock_guard.others(2, ['/rocket2/sim_node', '/sim_node'],
                                               '/sim_node'))
    assert run.streams.clock_stops == 1 and len(run.logger.of('error')) == 1
    assert s.status()[0] == health.ERROR


# --- services -----------------------------------------------------------------------------------
def test_launch_pause_and_reset_services():
    """auto_launch false: on the tower until launch (which then fails as 'already launched');
    pause / resume reply with the state; reset goes back to t = 0, keeps the pause state and
    says '(paused)', and without auto_launch it does not ignite."""
    run = make({'auto_launch': False})
    s = run.logic
    assert s.sim.launched is False and s.in_flight() is False
    assert s.launch() == (True, 'launched at t = 0.000 s')
    assert s.in_flight() is True and s.launch() == (False, 'already launched')
    run_for(run, 0.5)
    assert s.pause(True) == (True, f'paused at t = {s.sim.t_s:.3f} s')
    assert s.flight_phase() == 'paused'
    t_paused = s.sim.t_s
    run_for(run, 0.5)
    assert s.sim.t_s == t_paused                       # no stepping while paused
    assert s.reset() == (True, 't = 0 s (paused)')
    assert s.sim.t_s == 0.0 and s.paused is True and s.sim.launched is False
    assert s.pause(False) == (True, 'running at t = 0.000 s')
    assert s.reset() == (True, 't = 0 s')


def test_a_failed_reset_is_replied_by_reset_and_logged_by_reset_simulation():
    """The core refusing reset: 'reset' replies (False, 'reset failed: <why>'); Gazebo's
    reset_simulation (no reply) logs it as an error."""
    run = make()
    s = run.logic
    s.sim.fail_reset = 'state store locked'
    assert s.reset() == (False, 'reset failed: state store locked')
    s.reset_simulation()
    assert run.logger.of('error') == ['reset_simulation: reset failed: state store locked']


# --- parameter changes --------------------------------------------------------------------------
def test_in_flight_any_time_changes_apply_and_not_in_flight_ones_are_refused(base):
    """max_spin_rad_s and real_time_factor (any time) mid-flight: accepted, the same simulator
    flies on, the new limit and factor are in use, the tick period unchanged; elevation_deg
    (not in flight) is refused mid-flight, an invalid value too."""
    run = make()
    s = run.logic
    shown = base[2]                 # default settings: the values the node shows at start
    sim = s.sim
    assert s.in_flight() is True                       # auto_launch: ignited at t = 0
    assert s.check_change(shown, [('max_spin_rad_s', 1.0), ('real_time_factor', 0.5)]) is None
    assert s.apply_change() == Applied(rebuilt=False, tick_period_s=None)
    assert s.apply_change() is None                    # applied once
    assert s.sim is sim and len(run.factory.calls) == 1
    assert s.stepper.config.real_time_factor == 0.5
    s.spin_command(1.5)
    s.spin_command(-1.0)
    assert sim.commands == [('spin', -1.0)]
    # elevation_deg (not in flight) mid-flight: refused with the reason, nothing rebuilt; an
    # invalid value is refused naming the parameter.
    reason = s.check_change(shown_values(s), [('elevation_deg', 80.0)])
    assert reason.startswith('cannot change elevation_deg mid-flight (t = 0.00 s)')
    assert s.apply_change() is None and len(run.factory.calls) == 1
    assert s.scenario.launch.elevation_deg == pytest.approx(88.0)
    assert s.check_change(shown_values(s), [('real_time_factor', -2.0)]) \
        .startswith("parameter 'real_time_factor'")


@pytest.mark.parametrize('where', ['on the tower', 'after impact'])
def test_not_in_flight_change_rebuilds_on_the_tower_and_never_ignites(where):
    """Not flying (waiting on the tower, or landed): a not-in-flight change rebuilds the
    simulator at t = 0 on the tower, built with auto_launch False although the new settings say
    true; the launch service, or reset with auto_launch, ignites it."""
    if where == 'on the tower':
        run = make({'auto_launch': False})
        change = [('auto_launch', True), ('elevation_deg', 80.0)]
    else:
        run = make()
        run_for(run, 0.2)
        run.logic.sim.finished = True     # the core's own flag once every body is down
        change = [('elevation_deg', 80.0)]
    s = run.logic
    old = s.sim
    assert s.in_flight() is False
    assert s.check_change(shown_values(s), change) is None
    assert s.apply_change() == Applied(rebuilt=True, tick_period_s=None)
    assert s.settings['auto_launch'] is True
    assert run.factory.calls[-1] == (s.scenario, False)
    assert s.sim is not old and s.sim.t_s == 0.0 and s.sim.launched is False
    assert s.scenario.launch.elevation_deg == pytest.approx(80.0)
    assert 'elevation_deg' not in dict(s.resolved_updates())    # set explicitly now
    assert s.stepper.sim is s.sim and s.in_flight() is False
    run_for(run, 0.2)
    assert s.sim.launched is False                   # time runs, the rocket waits
    assert s.reset() == (True, 't = 0 s') and s.sim.launched is True


def test_rebuild_for_a_new_scenario_adds_its_bodies_shows_its_values_and_retimes_the_ticks():
    """A scenario change on the tower: the two-stage vehicle's booster gets its odom stream
    before the flight; the "from the scenario" elevation now shows the new file's 86 deg; with
    odom_rate_hz 50 the stepping timer ticks every 1 / 50 s = 0.02 s."""
    run = make({'auto_launch': False})
    s = run.logic
    assert dict(s.resolved_updates())['elevation_deg'] == pytest.approx(88.0)
    assert s.check_change(shown_values(s), [('scenario', 'aerobee150a_two_stage'),
                                            ('odom_rate_hz', 50.0)]) is None
    assert s.apply_change() == Applied(rebuilt=True, tick_period_s=pytest.approx(0.02))
    assert run.streams.added == [('booster',)]
    assert dict(s.resolved_updates())['elevation_deg'] == pytest.approx(86.0)


def test_a_rebuild_the_simulator_refuses_keeps_the_previous_run():
    """The core refusing the rebuilt scenario: an error is logged, nothing is applied, the
    previous simulator and settings fly on."""
    run = make({'auto_launch': False}, factory=Factory(refuse_from=2))
    s = run.logic
    sim, settings = s.sim, s.settings
    assert s.check_change(shown_values(s), [('elevation_deg', 80.0)]) is None
    assert s.apply_change() is None
    assert s.sim is sim and s.settings is settings and s.stepper.sim is sim
    assert s.scenario.launch.elevation_deg == pytest.approx(88.0)
    error, = run.logger.of('error')
    assert error.startswith('new scenario rejected by the simulator: ')
    assert error.endswith('keeping the previous one')

"""The real-time core (aerobee_sim.simulation.realtime) on a fake clock: no ROS, no DDS.

The references are the definitions of real time: after W wall seconds at factor r the sim time is
r W (to whole steps); published stamps are the whole multiples of decimation x dt; a tick's work
is bounded by its budget whatever the factor.
"""
import math
from types import SimpleNamespace

import pytest

from aerobee_sim.simulation.outputs import Event
from aerobee_sim.simulation.realtime import (LockstepGate, PaceGate, RealTimeStepper,
                                             SeparatedBodies, StateRefused, StepperConfig,
                                             StreamSchedule, Throttle, decimation_of)


class FakeClock:
    def __init__(self, t=100.0):
        self.t = t

    def __call__(self):
        return self.t


class StepSim:
    """A simulator that only keeps time: launched flights end ('impact') at ``t_impact_s``; each
    step costs ``step_cost_s`` of the fake clock."""

    def __init__(self, clock, t_impact_s=math.inf, step_cost_s=0.0, auto_launch=True):
        self.clock, self.t_impact_s, self.step_cost_s = clock, t_impact_s, step_cost_s
        self.auto_launch = auto_launch
        self.resets = self.launches = 0
        self.reset()
        self.resets = 0

    def reset(self):
        self.resets += 1
        self.t_s, self.n = 0.0, 0
        self.launched = self.finished = self.failed = False
        self.failure = ''
        if self.auto_launch:
            self.launch()

    def launch(self):
        self.launches += 1
        self.launched = True

    def snapshot(self):
        return SimpleNamespace(t_s=self.t_s, phase='impact' if self.finished else 'free')

    def step(self, dt_s):
        self.clock.t += self.step_cost_s
        self.n += 1
        self.t_s = self.n * dt_s
        if self.launched and self.t_s >= self.t_impact_s - 1e-12:
            self.t_s = self.t_impact_s
            self.finished = True
            return [Event('impact', self.t_s, self.snapshot(), 'impact')]
        return []


class Sink:
    def __init__(self, refuse_at=None):
        self.states, self.events, self.logs = [], [], []
        self.by_stream, self.order, self.bodies = {}, [], []
        self.refuse_at = refuse_at

    def state(self, snap, streams):
        if self.refuse_at is not None and snap.t_s >= self.refuse_at:
            raise StateRefused(f'not finite at {snap.t_s}')
        self.states.append(snap.t_s)
        self.order.append(streams)
        for name in streams:
            self.by_stream.setdefault(name, []).append(snap.t_s)

    def body_state(self, name, snap):
        self.bodies.append((name, snap.t_s))

    def event(self, name, t_s, snap, message, final):
        self.events.append((name, t_s, final))

    def log(self, level, message):
        self.logs.append((level, message))


def make(rtf=1.0, dt=0.002, decimation=5, period=0.01, catch_up=0.25, sim_kwargs=None, **kw):
    clock = FakeClock()
    sim = StepSim(clock, **(sim_kwargs or {}))
    sink = Sink()
    config = StepperConfig(dt_s=dt, decimation=decimation, real_time_factor=rtf,
                           max_catch_up_s=catch_up, period_s=period)
    return RealTimeStepper(sim, config, sink, clock=clock, **kw), sim, sink, clock


def run_ticks(stepper, clock, n, period=0.01):
    for _ in range(n):
        clock.t += period
        stepper.tick()


@pytest.mark.parametrize('rtf', [1.0, 10.0])
def test_sim_time_is_the_factor_times_the_wall_time(rtf):
    stepper, sim, sink, clock = make(rtf=rtf)
    stepper.tick()                                   # t = 0: the first state goes out
    run_ticks(stepper, clock, 100)                   # 1 s of wall time
    assert sim.t_s == pytest.approx(rtf * 1.0, abs=1e-9)
    assert sim.n == round(rtf / 0.002)
    # Every 5th step of 2 ms: stamps 0, 0.01, 0.02 ... (one per 10 ms of sim time).
    assert len(sink.states) == round(rtf / 0.01) + 1
    assert sink.states == pytest.approx([0.01 * i for i in range(len(sink.states))], abs=1e-9)
    assert stepper.catch_up_drops == 0


def test_decimation_publishes_every_kth_step_and_the_impact_instant():
    stepper, sim, sink, clock = make(rtf=0.0, dt=0.001, decimation=10,
                                     sim_kwargs={'t_impact_s': 0.0555})
    for _ in range(10):
        stepper.tick()
    assert stepper.halted and sim.finished
    # 0, 0.01 ... 0.05, then the impact instant itself (between two published instants).
    assert sink.states == pytest.approx([0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.0555], abs=1e-12)
    assert sink.events == [('impact', 0.0555, True)]
    assert stepper.tick() == 0                      # halted: no more steps


def test_a_late_tick_is_made_up_within_the_cap_and_the_rest_given_up():
    stepper, sim, sink, clock = make(rtf=1.0)
    stepper.tick()
    clock.t += 0.2                                    # a 0.2 s hiccup: within 0.25 s + period
    stepper.tick()
    assert sim.t_s == pytest.approx(0.2, abs=1e-9) and stepper.catch_up_drops == 0
    clock.t += 3.0                                    # 3 s behind: only 0.26 s is made up
    stepper.tick()
    assert sim.t_s == pytest.approx(0.2 + 0.26, abs=1e-9)
    assert stepper.catch_up_drops == 1
    assert stepper.catch_up_dropped_s == pytest.approx(3.0 - 0.26, abs=1e-9)
    t_after = sim.t_s
    run_ticks(stepper, clock, 50)                     # then real time again, no racing
    assert sim.t_s - t_after == pytest.approx(0.5, abs=1e-9)


@pytest.mark.parametrize('rtf', [0.0, 1.0, 1000.0])
def test_one_tick_is_bounded_by_its_wall_budget_at_any_factor(rtf):
    """Steps of 1 ms (of the fake clock) against a 20 ms budget: a tick makes at most 21 steps,
    however far the target is (at factor 1000 a 10 ms tick asks for 5000 steps)."""
    stepper, sim, sink, clock = make(rtf=rtf, sim_kwargs={'step_cost_s': 0.001})
    stepper.tick()
    n0 = sim.n
    clock.t += 0.01
    start = clock.t
    made = stepper.tick()
    assert made == sim.n - n0 and 1 <= made <= 21
    assert clock.t - start <= 0.02 + 0.001 + 1e-12


def test_work_cut_by_the_budget_is_made_up_by_the_next_ticks():
    # Factor 5, 2 ms steps costing 0.5 ms each: a tick stops after 20 ms (40 steps) of work. A
    # 50 ms lag asks for 125 steps (0.25 s of sim), below the cap of 5 x 0.26 s: nothing given up.
    stepper, sim, sink, clock = make(rtf=5.0, sim_kwargs={'step_cost_s': 0.0005})
    stepper.tick()
    clock.t += 0.05
    due_at = clock.t
    assert stepper.tick() in (40, 41) and stepper.budget_cuts == 1   # 20 ms of 0.5 ms steps
    for _ in range(5):                                # ticks told no new wall time passed
        stepper.tick(due_at)
    assert sim.n == 125 and stepper.catch_up_drops == 0


def test_a_stuck_clock_still_bounds_a_tick_by_the_step_cap():
    clock = FakeClock()
    sim = StepSim(clock)
    config = StepperConfig(dt_s=1e-5, decimation=10, real_time_factor=0.0, max_steps_per_tick=500)
    stepper = RealTimeStepper(sim, config, Sink(), clock=clock)
    assert stepper.tick() == 500


def test_pause_holds_and_resume_continues_without_a_jump():
    stepper, sim, sink, clock = make(rtf=1.0)
    stepper.tick()
    run_ticks(stepper, clock, 10)
    stepper.pause()
    t_paused = sim.t_s
    run_ticks(stepper, clock, 100)
    assert sim.t_s == t_paused and stepper.phase() == 'paused'
    stepper.resume()
    run_ticks(stepper, clock, 10)
    assert sim.t_s - t_paused == pytest.approx(0.1, abs=1e-9)


def test_reset_ignites_only_with_launch_on_reset_and_a_rebuild_never():
    stepper, sim, sink, clock = make(rtf=0.0, sim_kwargs={'t_impact_s': 0.05,
                                                          'auto_launch': False},
                                     launch_on_reset=True)
    assert not sim.launched
    assert stepper.launch() == (True, 'launched at t = 0.000 s')
    assert stepper.launch() == (False, 'already launched')
    stepper.tick()
    assert stepper.halted and not stepper.in_flight()
    assert stepper.launch()[0] is False                       # stopped: reset first
    stepper.reset()
    assert sim.resets == 1 and sim.launched and sim.t_s == 0.0 and not stepper.halted
    new = StepSim(clock, t_impact_s=0.05, auto_launch=False)
    stepper.rebuild(new, launch_on_reset=True)
    run_ticks(stepper, clock, 5)
    assert stepper.sim is new and not new.launched and new.t_s > 0.0   # on the tower, waiting
    assert not stepper.in_flight()
    stepper.reset()
    assert new.launched                                       # reset: launch_on_reset applies


def test_lockstep_waits_at_each_instant_for_the_command_of_its_stamp():
    clock = FakeClock()
    sim = StepSim(clock)
    gate = LockstepGate(control_decimation=5, timeout_s=2.0)
    stepper = RealTimeStepper(sim, StepperConfig(dt_s=0.002, decimation=5, real_time_factor=0.0),
                              Sink(), clock=clock, lockstep=gate)
    assert stepper.tick() == 0 and sim.t_s == 0.0              # waits for the command of t = 0
    assert 'not the control instant' in stepper.command_refusal(10_000_000)
    assert stepper.command_refusal(0) is None
    assert gate.accept(0) is True                              # it was waiting: tick again now
    assert stepper.tick() == 5 and sim.t_s == pytest.approx(0.01)   # up to the next instant
    assert stepper.tick() == 0
    clock.t += 2.5                                             # a long wait: reported once
    stepper.tick()
    stepper.tick()
    assert gate.timeouts == 1 and gate.wait_s(clock.t) == pytest.approx(2.5)
    assert sum('lock-step' in m for _lvl, m in stepper.output.logs) == 1
    assert stepper.command_refusal(0) is not None              # a stale command is refused
    gate.accept(10_000_000)
    assert stepper.tick() == 5 and gate.wait_s(clock.t) == 0.0


def test_pacer_gate_holds_for_the_start_then_drops_a_silent_pacer_and_runs_on():
    gate = PaceGate(required=1, window_s=0.5, timeout_s=1.0)
    assert not gate.allows(0.0, now_s=0.0) and gate.holding_for_start
    gate.ack('rec', 0.0, now_s=0.1)
    assert gate.allows(0.5, now_s=0.2) and not gate.allows(0.6, now_s=0.2)
    assert not gate.allows(0.6, now_s=1.0)              # silent 0.9 s: still waited for
    assert gate.allows(50.0, now_s=1.2)                 # silent 1.1 s: dropped, runs on
    assert gate.dropped == ['rec'] and gate.lost == ['rec'] and not gate.holding_for_start
    gate.ack('rec', 49.8, now_s=1.3)                    # heard again: paces again
    assert gate.lost == [] and not gate.allows(50.4, now_s=1.3)



def test_pacer_gate_lets_stepping_reach_a_sample_farther_off_than_the_window():
    """A landed vehicle's bodies sample every 0.1 s: with a window of a few fast IMU samples
    the gate must not hold the stepping short of the next sample when nothing is outstanding
    (the pacer would then wait for a sample never published)."""
    gate = PaceGate(required=1, window_s=0.05, timeout_s=10.0)
    gate.ack('rec', 1.0, now_s=0.0)
    assert not gate.allows(1.08, now_s=0.1)                   # no last_out: the window
    assert gate.allows(1.08, now_s=0.1, last_out_s=1.0)       # every sample let out is acked
    assert gate.allows(1.099, now_s=0.1, last_out_s=0.9)
    assert not gate.allows(1.108, now_s=0.1, last_out_s=1.1)  # 1.1 not acked: the window holds
    assert gate.allows(1.04, now_s=0.1, last_out_s=1.04)

def test_stepper_runs_on_when_its_pacer_dies():
    stepper, sim, sink, clock = make(rtf=0.0, pace=PaceGate(1, 0.5, timeout_s=1.0))
    assert stepper.tick() == 0 and stepper.phase() == 'waiting_for_pacers'
    stepper.pace.ack('rec', 0.0, clock.t)
    while stepper.tick():
        pass
    assert sink.states[-1] == pytest.approx(0.5)       # the window: 50 instants ahead of 0
    clock.t += 1.5                                     # the pacer is dead
    assert stepper.tick() > 0 and sink.states[-1] > 0.5
    assert any('dropped' in m for level, m in sink.logs if level == 'warning')


def test_a_refused_state_stops_with_one_error_event():
    stepper, sim, sink, clock = make(rtf=0.0)
    stepper.output = Sink(refuse_at=0.02)
    stepper.tick()
    stepper.tick()
    assert stepper.halted and stepper.phase() == 'error'
    assert stepper.output.events == [('error', pytest.approx(0.02), True)]
    assert stepper.output.states == pytest.approx([0.0, 0.01])


def test_throttle_passes_the_first_of_every_key_and_counts_the_held():
    clock = FakeClock(0.0)
    throttle = Throttle(1.0, clock)
    assert throttle.allow('spin: not_finite') == 0
    assert throttle.allow('wind: wrong_frame') == 0      # another key is not hidden
    assert throttle.allow('spin: not_finite') is None
    assert throttle.allow('spin: not_finite') is None
    clock.t = 1.0
    assert throttle.allow('spin: not_finite') == 2


def test_invalid_settings_are_refused():
    with pytest.raises(ValueError):
        StepperConfig(dt_s=0.0)
    with pytest.raises(ValueError):
        StepperConfig(dt_s=0.01, real_time_factor=-1.0)
    with pytest.raises(ValueError):
        LockstepGate(0, 1.0)


def test_the_real_time_core_imports_no_ros():
    import subprocess
    import sys
    code = ('import sys, aerobee_sim.simulation.realtime; '
            'sys.exit(any(m.split(".")[0] in ("rclpy", "rcl_interfaces") for m in sys.modules))')
    assert subprocess.run([sys.executable, '-c', code]).returncode == 0


# --- streams at their own rates ----------------------------------------------------------------
def test_each_stream_at_its_own_rate_with_exact_stamps_over_a_span():
    # 400 Hz physics; IMU 400, odom 100, air data 10 Hz: N = 1, 4, 40 steps. Over 1 s of wall
    # time at factor 1 (fake clock): k N dt for k = 0 .. 1 / (N dt), i.e. 401, 101 and 11 samples.
    clock = FakeClock()
    sim = StepSim(clock)
    sink = Sink()
    schedule = StreamSchedule.of_rates(400.0, [('air', 10.0), ('imu', 400.0), ('odom', 100.0)])
    stepper = RealTimeStepper(sim, StepperConfig(dt_s=1 / 400.0, streams=schedule,
                                                 period_s=0.01), sink, clock=clock)
    stepper.tick()
    run_ticks(stepper, clock, 100)
    assert sim.t_s == pytest.approx(1.0, abs=1e-9)
    for name, period in (('imu', 1 / 400.0), ('odom', 0.01), ('air', 0.1)):
        stamps = sink.by_stream[name]
        n = round(1.0 / period) + 1
        assert len(stamps) == n, name
        assert stamps == pytest.approx([k * period for k in range(n)], abs=1e-12), name
    # Every instant carries the streams due, in the schedule's order (air, imu, odom: a reader
    # joining by stamp has the others before odom); an instant with none due is not handed out.
    assert len(sink.states) == 401
    assert sink.order[0] == ('air', 'imu', 'odom') and sink.order[40] == ('air', 'imu', 'odom')
    assert sink.order[4] == ('imu', 'odom') and sink.order[1] == ('imu',)


def test_the_gcd_of_the_streams_sets_the_published_instants_and_impact_ends_every_stream():
    # N = 4 and 6 on 1 ms steps: instants every 2 ms (gcd) where one is due, 4 ms and 6 ms apart.
    stepper, sim, sink, clock = make(rtf=0.0, dt=0.001, sim_kwargs={'t_impact_s': 0.0135})
    stepper.configure(StepperConfig(dt_s=0.001, real_time_factor=0.0,
                                    streams=StreamSchedule((('a', 4), ('b', 6)))))
    for _ in range(5):
        stepper.tick()
    assert sim.finished
    assert sink.by_stream['a'] == pytest.approx([0.0, 0.004, 0.008, 0.012, 0.0135], abs=1e-12)
    assert sink.by_stream['b'] == pytest.approx([0.0, 0.006, 0.012, 0.0135], abs=1e-12)
    assert sink.order[-1] == ('a', 'b')
    assert stepper.config.streams.every == 2


def test_rates_that_do_not_divide_the_physics_rate_are_refused_naming_the_stream():
    assert decimation_of(500.0, 100.0) == 5
    assert decimation_of(400.0, 400.0) == 1
    assert decimation_of(500.0, 400.0) is None          # 1.25 steps
    assert decimation_of(500.0, 1000.0) is None         # faster than the physics
    assert decimation_of(500.0, 0.0) is None
    with pytest.raises(ValueError, match="stream 'imu'"):
        StreamSchedule.of_rates(500.0, [('odom', 100.0), ('imu', 400.0)])
    with pytest.raises(ValueError):
        StreamSchedule((('a', 1), ('a', 2)))            # a name twice
    with pytest.raises(ValueError):
        StreamSchedule((('a', 0),))


class BodiesSim(StepSim):
    """StepSim with a body flown apart at t = 0.05 s, recorded every 0.1 s from there."""

    def step(self, dt_s):
        events = super().step(dt_s)
        if self.t_s >= 0.05 - 1e-12 and not getattr(self, 'separated', None):
            # the first grid point repeats the start to within rounding (as a separation on
            # the recording grid gives): one instant
            times = [0.05, 0.05 + 1e-15] + [0.05 + 0.1 * k for k in range(1, 5)]
            self.separated = [SimpleNamespace(name='booster', t_s=times,
                                              snapshots=[SimpleNamespace(t_s=t) for t in times])]
        return events


def test_separated_bodies_samples_are_handed_out_once_each_at_their_own_stamps():
    clock = FakeClock()
    sim = BodiesSim(clock, t_impact_s=0.3)
    sink = Sink()
    stepper = RealTimeStepper(sim, StepperConfig(dt_s=0.002, decimation=5,
                                                 real_time_factor=0.0), sink, clock=clock)
    for _ in range(5):
        stepper.tick()
    assert sim.finished
    # The samples up to the impact (0.3 s), each once, stamped with its own time.
    assert [n for n, _ in sink.bodies] == ['booster'] * 3
    assert [t for _, t in sink.bodies] == pytest.approx([0.05, 0.15, 0.25], abs=1e-12)
    # A reset starts the bodies again (a new flight).
    bodies = SeparatedBodies(skip=lambda s, b: b.name == 'booster')
    assert bodies.due(sim, 1.0) == []


class LandingsSim(StepSim):
    """The spent stage lands ('impact') at 0.02 s, the payload ('payload_impact') at 0.05 s,
    when the simulator is finished (every body down)."""

    def step(self, dt_s):
        self.clock.t += self.step_cost_s
        self.n += 1
        self.t_s = self.n * dt_s
        out = []
        if abs(self.t_s - 0.02) < 1e-9:
            out.append(Event('impact', self.t_s, self.snapshot(), 'sustainer down'))
        if self.t_s >= 0.05 - 1e-9:
            self.finished = True
            out.append(Event('payload_impact', self.t_s, self.snapshot(), 'payload down'))
        return out


def test_a_landing_before_the_last_body_is_down_does_not_end_the_run():
    clock = FakeClock()
    sim = LandingsSim(clock)
    sink = Sink()
    stepper = RealTimeStepper(sim, StepperConfig(dt_s=0.002, decimation=5,
                                                 real_time_factor=0.0), sink, clock=clock)
    for _ in range(3):
        stepper.tick()
    assert stepper.halted
    assert sink.events == [('impact', pytest.approx(0.02), False),
                           ('payload_impact', pytest.approx(0.05), True)]
    assert sink.states[-1] == pytest.approx(0.05)


class MotionSim(StepSim):
    """A StepSim with a motion state, told apart from its snapshot by ``kind``."""

    def motion(self):
        return SimpleNamespace(t_s=self.t_s, kind='motion')

    def snapshot(self):
        return SimpleNamespace(t_s=self.t_s, kind='snapshot',
                               phase='impact' if self.finished else 'free')


class KindSink(Sink):
    """A Sink that records which state each instant got; it declares no motion streams."""

    def __init__(self):
        super().__init__()
        self.kinds = []

    def state(self, snap, streams):
        super().state(snap, streams)
        self.kinds.append((streams, snap.kind))


class MotionSink(KindSink):
    motion_streams = ('clock', 'imu')     # odom not among them here: its instants get snapshots


def test_an_instant_with_only_motion_streams_due_gets_the_motion_state_and_others_the_snapshot():
    """IMU at 400 Hz, odom at 100 Hz to an impact at step 39: the 40 instants from t = 0; three
    in four carry only the IMU (the motion state), the rest odom too (the snapshot), and the
    impact instant, where the IMU alone would be due, ends every stream with a snapshot; an
    output that declares no motion streams gets snapshots only."""
    schedule = StreamSchedule.of_rates(400.0, [('imu', 400.0), ('odom', 100.0)])
    for sink, expect_motion in ((MotionSink(), True), (KindSink(), False)):
        clock = FakeClock()
        sim = MotionSim(clock, t_impact_s=0.0975)       # step 39: the IMU alone would be due
        stepper = RealTimeStepper(sim, StepperConfig(dt_s=0.0025, decimation=1, streams=schedule,
                                                     real_time_factor=0.0, period_s=0.01),
                                  sink, clock=clock)
        while not stepper.halted:
            clock.t += 0.01
            stepper.tick()
        assert len(sink.kinds) == 40
        assert sum(1 for streams, _ in sink.kinds if streams == ('imu',)) == 29
        for streams, kind in sink.kinds:
            light = streams == ('imu',) and expect_motion
            assert kind == ('motion' if light else 'snapshot'), streams
        assert sink.kinds[-1] == (('imu', 'odom'), 'snapshot')


def test_the_motion_state_has_the_snapshot_values_of_its_instant():
    """``Simulator.motion`` on the tower and in free flight gives the IMU inputs of
    ``Simulator.snapshot`` of the same instant, and it is the snapshot itself before launch."""
    from aerobee_sim.config import default_scenario_path, load_scenario
    from aerobee_sim.simulation.outputs import Motion
    from aerobee_sim.simulation.simulator import Simulator
    held = Simulator(load_scenario(default_scenario_path()), auto_launch=False)
    held.step(0.0025)
    assert not isinstance(held.motion(), Motion)
    sim = Simulator(load_scenario(default_scenario_path()))
    phases = set()
    for k in range(1, 1601):             # 4 s: the rail (its reaction), then free flight
        sim.step(0.0025)
        if k % 100:
            continue
        motion, snap = sim.motion(), sim.snapshot()
        assert isinstance(motion, Motion)
        phases.add(sim.phase)
        for name in Motion.__slots__:
            assert getattr(motion, name) == getattr(snap, name), name
    assert phases == {'tower', 'free'}

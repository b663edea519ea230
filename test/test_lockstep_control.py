"""autopilot_node's decisions without ROS: ``control.lockstep.LockstepControl`` (the control
instant, its inputs, engagement, reset, the rate command in force) and the plain rules of
``interface.autopilot`` (the rate_command check, the scenario, the programme, the status).

References: the module docstrings, docs/ros_interface.md ("autopilot_node") and docs/control.md
("The ROS side"); thesis eq 2.3 for the roll rotation; the closed forms of the control law only
where they do not need its gains (zero error, signs, limits).
"""
import itertools
import math

import pytest

from aerobee_sim.control.lockstep import (INSTANT_TOL, LockstepControl, RateStep,
                                          is_control_instant)
from aerobee_sim.interface import health
from aerobee_sim.interface.autopilot import (check_programme, load_controlled_scenario,
                                             make_lockstep, rate_command_from_flu, status)
from aerobee_sim.interface.params import AUTOPILOT, ParameterError

MS = 1_000_000                  # ns
FRAME = 'base_link_nonrolling'
TOPIC = 'rate_command'          # the topic name the node counts rejections under


class FakeAutopilot:
    """Records what the logic feeds the control law; answers a fixed deflection."""

    def __init__(self, out=(0.01, -0.02)):
        self.calls, self.resets, self.out = [], 0, out

    def update(self, x_sp, rates, mach, qbar, dt):
        self.calls.append(dict(x_sp=tuple(x_sp), rates=tuple(rates), mach=mach, qbar=qbar,
                               dt=dt))
        return self.out

    def reset(self):
        self.resets += 1


class FakeActuators:
    """Passes the mixed command through; counts steps and resets."""

    saturated = False

    def __init__(self):
        self.steps, self.resets = [], 0

    def step(self, panels, dt):
        self.steps.append((tuple(panels), dt))
        return tuple(panels)

    def reset(self):
        self.resets += 1


def _mix(d_pitch, d_yaw, d_roll, roll):
    # four "panels" that show what the logic asked the mixer for
    return (d_pitch, d_yaw, d_roll, roll)


def _logic(period_s=0.01, **kw):
    return LockstepControl(FakeAutopilot(), FakeActuators(), _mix, 4, period_s, **kw)


class _Model:
    """Enough of a flight model for make_lockstep where the law is not flown."""
    n_panels = 4
    control = type('Mix', (), {'mix': staticmethod(_mix)})()


def _point(mach):
    """A design point with zero gains (a schedule needs two)."""
    import numpy as np
    from aerobee_sim.control.autopilot import DesignPoint
    return DesignPoint(0.0, mach, 5.0e4, np.zeros((2, 6)), np.zeros(6), math.inf, 60.0, 1.0)


def _tick(s, stamp_ns, v=(300.0, 0.0, 0.0), w=(0.0, 0.0, 0.0), mach=1.5, qbar=5.0e4,
          gyro=None, q=(1.0, 0.0, 0.0, 0.0), air=True):
    """One published tick in sim_node's order (air, imu, odom); the command, if any."""
    if air:
        s.on_mach(mach)
        s.on_qbar(stamp_ns, qbar)
    if gyro is not None:
        s.on_imu(stamp_ns, gyro, q)
    s.on_odom(stamp_ns, v, w)
    return s.command()


# ----------------------------------------------------------------------------- the instant
def test_control_instant_is_a_whole_period_to_within_the_tolerance():
    period = 0.01
    tol = INSTANT_TOL * period
    assert is_control_instant(0.3, period) and is_control_instant(0.0, period)
    assert is_control_instant(0.3 + 0.5 * tol, period)
    assert is_control_instant(0.3 - 0.5 * tol, period)
    assert not is_control_instant(0.3 + 2.0 * tol, period)
    assert not is_control_instant(0.305, period)
    s = _logic(period_s=0.02)
    assert _tick(s, 0) is not None
    # a published tick between two control instants: its inputs are all in, no command
    assert _tick(s, 10 * MS) is None and not s.ready()
    assert _tick(s, 20 * MS) is not None


def test_one_command_per_instant_stamped_with_it_and_consumed():
    """Odom at 100 Hz, control every 20 ms: one command per instant, with that instant's stamp,
    the controller stepped over one control period each time."""
    s = _logic(period_s=0.02)
    s.on_event('tower_clear')
    got = []
    for k in range(11):
        c = _tick(s, k * 10 * MS)
        if c is not None:
            got.append(c)
            assert s.command() is None          # consumed: never twice for one instant
    assert [c.stamp_ns for c in got] == [k * 20 * MS for k in range(6)]
    assert [c.t_s for c in got] == pytest.approx([0.02 * k for k in range(6)], abs=1e-12)
    assert s.commands == 6 and len(s.history) == 6
    assert [h['t_s'] for h in s.history] == [c.t_s for c in got]
    assert [call['dt'] for call in s.autopilot.calls] == [0.02] * 6
    assert [dt for _, dt in s.actuators.steps] == [0.02] * 6


@pytest.mark.parametrize('order', list(itertools.permutations(('mach', 'qbar', 'odom'))))
def test_command_waits_for_the_fresh_inputs_of_the_instant_in_any_order(order):
    """The qbar of an earlier stamp and the Mach of an earlier tick are stale: the command comes
    when the last input of the instant arrives, and is computed from the fresh values."""
    s = _logic()
    s.on_event('tower_clear')
    assert _tick(s, 0, mach=0.9, qbar=1.0e4) is not None
    stamp = 10 * MS
    feed = {'mach': lambda: s.on_mach(1.6), 'qbar': lambda: s.on_qbar(stamp, 6.0e4),
            'odom': lambda: s.on_odom(stamp, (300.0, 0.0, 0.0), (0.0, 0.0, 0.0))}
    for i, name in enumerate(order):
        feed[name]()
        last = i == len(order) - 1
        assert s.ready() == last, (name, i)
        if not last:
            assert s.command() is None
    c = s.command()
    assert c is not None and c.stamp_ns == stamp
    assert s.autopilot.calls[-1]['mach'] == 1.6 and s.autopilot.calls[-1]['qbar'] == 6.0e4
    assert c.record['mach'] == 1.6 and c.record['qbar_pa'] == 6.0e4


def test_air_data_slower_than_odom_still_gives_a_command_at_every_instant():
    """sim_node accepts air data at 50 Hz beside odom at 100 Hz with a 20 ms control period
    (air data at every control instant): the Mach is the one published with that qbar."""
    from aerobee_sim.interface.params import validate
    assert validate({'lockstep_control': True, 'control_period_s': 0.02,
                     'air_data_rate_hz': 50.0}).control_decimation == 10
    s = _logic(period_s=0.02)
    stamps = []
    for k in range(9):
        c = _tick(s, k * 10 * MS, mach=1.0 + 0.1 * k, air=k % 2 == 0)
        if c is not None:
            stamps.append(c.stamp_ns)
            assert c.record['mach'] == pytest.approx(1.0 + 0.1 * k)
    assert stamps == [k * 20 * MS for k in range(5)]


def test_imu_rates_are_the_gyro_of_the_same_stamp_less_the_earth_rate():
    """With rates from the IMU the odom twist is not used; the command waits for the gyro of the
    instant's stamp; the Earth's rate (NED) is removed in body axes: heading east (yaw +90 deg),
    body x = east, y = south, z = down, so R^T (eN, 0, eD) = (0, -eN, eD)."""
    e_n, e_d = 5.8e-5, -4.5e-5
    s = _logic(earth_rate_ned=(e_n, 0.0, e_d))
    assert s.rates_from_imu
    east = (math.cos(math.pi / 4), 0.0, 0.0, math.sin(math.pi / 4))
    gyro = (0.0, 0.01, -0.02)
    s.on_mach(1.5)
    s.on_qbar(0, 5.0e4)
    s.on_imu(-10 * MS, gyro, east)                      # stale gyro (an earlier stamp)
    s.on_odom(0, (300.0, 0.0, 0.0), (0.0, 0.5, 0.7))    # a twist that must not be used
    assert s.command() is None
    s.on_imu(0, gyro, east)
    c = s.command()
    assert c is not None
    x_sp = c.record['x_sp']
    assert x_sp[2] == pytest.approx(0.01 + e_n, abs=1e-15)
    assert x_sp[3] == pytest.approx(-0.02 - e_d, abs=1e-15)
    # flat Earth: the logic of rate_source imu removes nothing but still waits for the imu
    scenario = load_controlled_scenario('controlled_rate_hold.yaml')
    settings = AUTOPILOT.check({'rate_source': 'imu'})
    flat = make_lockstep(settings, scenario, _Model(), [_point(0.5), _point(2.0)])
    assert flat.rates_from_imu and flat.earth_rate_ned == (0.0, 0.0, 0.0)


def test_roll_angle_integrates_the_roll_rate_and_rotates_the_inputs_into_b_prime():
    """phi = p t for a constant roll rate (trapezoidal rule, every published tick); the body
    vectors built from B' components by thesis eq 2.3 come back as those components, and the
    mixer is given phi."""
    p = 2.0 * math.pi
    s = _logic(period_s=0.02)
    s.on_event('tower_clear')
    v_nr, w_nr = (3.0, -4.0), (0.01, -0.02)             # (v', w') [m/s], (q', r') [rad/s]
    for k in range(11):
        t = 0.01 * k
        phi = p * t
        c_, s_ = math.cos(phi), math.sin(phi)

        def body(y, z):
            return (c_ * y + s_ * z, -s_ * y + c_ * z)  # eq 2.3: B' -> B
        c = _tick(s, k * 10 * MS, v=(300.0, *body(*v_nr)), w=(p, *body(*w_nr)))
    assert c.t_s == pytest.approx(0.1)
    assert c.record['roll_rad'] == pytest.approx(p * 0.1, rel=1e-12)
    assert c.record['x_sp'] == pytest.approx((*v_nr, *w_nr), abs=1e-12)
    assert s.autopilot.calls[-1]['x_sp'] == pytest.approx((*v_nr, *w_nr), abs=1e-12)
    assert c.panels_rad[3] == pytest.approx(p * 0.1, rel=1e-12)     # the roll the mixer got


# ----------------------------------------------------------------------------- engagement
def test_engagement_needs_tower_clear_and_the_engage_time():
    """Zero panels and no control law before; engaged at the first instant at or after
    engage_time_s once tower_clear was seen; engaged_now only then."""
    s = _logic(engage_time_s=0.045)
    for k in range(8):                                   # past the engage time, tower not clear
        s.on_event('liftoff')
        s.on_event(None)
        c = _tick(s, k * 10 * MS)
        assert c.panels_rad == (0.0,) * 4 and not c.engaged_now and not s.engaged
    assert s.autopilot.calls == [] and s.actuators.steps == []
    assert c.record['delta_pitch_rad'] == 0.0 and c.record['saturated'] is False
    s.reset()                                            # start again, at t = 0
    s.on_event('tower_clear')
    flags = [_tick(s, k * 10 * MS).engaged_now for k in range(8)]
    assert flags == [False] * 5 + [True, False, False]   # 0.05 s: first instant >= 0.045 s
    assert len(s.autopilot.calls) == 3 and s.engaged
    assert s.last['panels_rad'] == (0.01, -0.02, 0.0, 0.0)


@pytest.mark.parametrize('first', ['odom', 'imu'])
def test_time_going_back_resets_once_and_engagement_starts_again(first):
    s = _logic(earth_rate_ned=(0.0, 0.0, 0.0))
    s.on_event('tower_clear')
    s.rate_commands.add(0, (0.05, 0.0))
    for k in range(4):
        assert _tick(s, k * 10 * MS, gyro=(0.1, 0.0, 0.0)).record['rate_command'] == (0.05, 0.0)
    assert s.engaged and s.last['roll_rad'] == pytest.approx(0.1 * 0.03)
    s.on_mach(1.5)
    s.on_qbar(0, 5.0e4)
    feeds = {'odom': lambda: s.on_odom(0, (300.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
             'imu': lambda: s.on_imu(0, (0.1, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0))}
    feeds[first]()
    assert s.resets == 1
    feeds['imu' if first == 'odom' else 'odom']()       # the other stream shows it too: no more
    assert s.resets == 1 and s.autopilot.resets == 1 and s.actuators.resets == 1
    assert not s.engaged and not s.tower_clear
    c = s.command()
    assert c.stamp_ns == 0 and c.panels_rad == (0.0,) * 4 and not c.engaged_now
    assert c.record['rate_command'] == (0.0, 0.0)        # the rate commands were cleared
    assert c.record['roll_rad'] == 0.0                   # and the roll angle
    assert not _tick(s, 10 * MS, gyro=(0.1, 0.0, 0.0)).engaged_now   # needs tower_clear again
    s.on_event('tower_clear')
    assert _tick(s, 20 * MS, gyro=(0.1, 0.0, 0.0)).engaged_now


def test_reset_drops_the_instant_waiting_from_before_it():
    """A command for an instant of the run before a reset would be a late command, which
    sim_node rejects (wrong_stamp): after reset() nothing is pending."""
    s = _logic()
    s.on_event('tower_clear')
    s.on_mach(1.5)
    s.on_qbar(30 * MS, 5.0e4)
    s.on_odom(30 * MS, (300.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    assert s.ready()
    s.reset()
    assert not s.ready() and s.command() is None and s.commands == 0


# ----------------------------------------------------------------------------- rate command
def test_rate_command_in_force_is_the_message_then_the_programme_then_the_step():
    """The scenario's programme (linear between its points: half-way from 0 at 26 s to -0.02
    rad/s at 27 s) hides the step; a message applies from its stamp (a stamp between instants:
    from the next one), and later messages replace it."""
    programme = load_controlled_scenario('controlled_pitch_programme.yaml').rate_programme
    step = RateStep(time_s=0.0, q_rad_s=0.3, r_rad_s=0.3)
    s = _logic(programme=programme, step=step)
    ns = 26_000 * MS
    s.rate_commands.add(ns + 505 * MS, (0.0, 0.04))     # sent ahead; applies from 26.51 s
    s.rate_commands.add(ns + 520 * MS, (-0.03, 0.0))
    cmds = {k: _tick(s, ns + k * 10 * MS).record['rate_command'] for k in (49, 50, 51, 52, 53)}
    assert cmds[49] == pytest.approx((-0.0098, 0.0), abs=1e-15)     # the programme at 26.49 s
    assert cmds[50] == pytest.approx((-0.01, 0.0), abs=1e-15)
    assert cmds[51] == (0.0, 0.04)
    assert cmds[52] == cmds[53] == (-0.03, 0.0)
    # no programme: the parameter step, zero before its time
    s = _logic(step=RateStep(time_s=0.02, q_rad_s=-0.02, r_rad_s=0.01))
    assert [_tick(s, k * 10 * MS).record['rate_command'] for k in range(4)] == [
        (0.0, 0.0), (0.0, 0.0), (-0.02, 0.01), (-0.02, 0.01)]


@pytest.mark.parametrize('vector, frame, stamp_s, reason', [
    ((0.0, math.nan, 0.0), FRAME, 0.0, 'not_finite'),
    ((0.0, 0.0, -math.inf), FRAME, 0.0, 'not_finite'),
    ((math.nan, 0.0, 0.0), FRAME, 0.0, 'not_finite'),       # not a roll rate of 0 either
    ((1e-9, 0.0, 0.0), FRAME, 0.0, 'roll_not_controlled'),
    ((0.0, 0.5000001, 0.0), FRAME, 0.0, 'above_limit'),
    ((0.0, 0.0, -0.6), FRAME, 0.0, 'above_limit'),
    ((0.0, 0.01, 0.0), 'base_link', 0.0, 'wrong_frame'),
    ((0.0, 0.01, 0.0), FRAME, 900.000001, 'wrong_stamp'),
    ((0.0, 0.5, -0.5), FRAME, 900.0, None),         # the limit itself, at t_max: accepted
    ((-0.0, 0.0, 0.0), FRAME, 0.0, None),
])
def test_rate_command_check_accepts_or_names_the_reason(vector, frame, stamp_s, reason):
    """Accepted: (q', r') in B' FRD from FLU (y = -q', z = -r'); else the reason and a detail."""
    rates, why, detail = rate_command_from_flu(vector, frame, FRAME, 0.5, stamp_s, 900.0)
    if reason is None:
        assert (rates, why, detail) == ((-vector[1], -vector[2]), '', '')
        return
    assert rates is None and why == reason and detail
    if reason == 'above_limit':
        assert 'max_rate_command_rad_s = 0.5' in detail


def test_rejected_rate_command_leaves_the_previous_in_force_and_status_warns():
    """As autopilot_node handles a message: accepted ones go to the logic, rejected ones are
    counted by reason; the status turns WARN naming the last one."""
    s = _logic()
    s.on_event('tower_clear')
    rejections = health.Rejections()

    def receive(vector, stamp_ns, frame=FRAME):
        rates, reason, detail = rate_command_from_flu(vector, frame, FRAME, 1.0,
                                                      stamp_ns * 1e-9, 900.0)
        if rates is not None:
            s.rate_commands.add(stamp_ns, rates)
        else:
            rejections.add(TOPIC, reason, detail)
    receive((0.0, 0.02, 0.0), 0)                    # q' = -0.02 from t = 0
    assert status(s, rejections, 'odom')[0] == health.OK
    receive((0.0, math.nan, 0.0), 10 * MS)
    receive((0.0, 1.5, 0.0), 10 * MS)
    receive((0.0, -0.02, 0.0), 10 * MS, frame='base_link')
    cmds = [_tick(s, k * 10 * MS).record['rate_command'] for k in range(3)]
    assert cmds == [(-0.02, 0.0)] * 3
    assert [c['rates'] for c in s.autopilot.calls] == [(-0.02, 0.0)] * 3
    level, message, values = status(s, rejections, 'odom')
    assert level == health.WARN
    assert message.startswith('rejected: rate_command: ') and 'base_link' in message
    assert values['rejected_commands'] == 3
    assert {k: v for k, v in values.items() if k.startswith('rejected ')} == {
        'rejected rate_command: above_limit': 1, 'rejected rate_command: not_finite': 1,
        'rejected rate_command: wrong_frame': 1}
    assert values['engaged'] is True and values['commands_sent'] == 3


def test_status_says_whether_engaged_with_the_commands_sent():
    s = _logic(period_s=0.02, engage_time_s=0.04)
    none = health.Rejections()
    level, message, values = status(s, none, 'imu')
    assert (level, message) == (health.OK, 'waiting to engage')
    assert values['engaged'] is False and values['commands_sent'] == 0
    assert math.isnan(values['last_command_t_s'])
    assert values['rate_source'] == 'imu' and values['control_period_s'] == 0.02
    assert values['rejected_commands'] == 0
    s.on_event('tower_clear')
    for k in range(2):
        _tick(s, k * 20 * MS)
    assert status(s, none, 'odom')[:2] == (health.OK, 'waiting to engage')
    assert status(s, none, 'odom')[2]['commands_sent'] == 2     # zero panels count as sent
    _tick(s, 40 * MS)
    level, message, values = status(s, none, 'odom')
    assert (level, message) == (health.OK, 'engaged')
    assert values['commands_sent'] == 3 and values['last_command_t_s'] == pytest.approx(0.04)


# ----------------------------------------------------------------------------- scenario
def test_scenario_must_have_control_and_the_nonrolling_frame(tmp_path):
    from aerobee_sim.paths import config_dir
    scenario = load_controlled_scenario('controlled_rate_hold.yaml')
    assert scenario.vehicle.top.control is not None and scenario.frame == 'non_rolling'
    with pytest.raises(ParameterError) as err:
        load_controlled_scenario('nonrolling_1hz.yaml')
    assert err.value.name == 'scenario' and 'nonrolling_1hz.yaml' in str(err.value)
    assert 'control section' in str(err.value)
    text = (config_dir() / 'scenarios' / 'controlled_rate_hold.yaml').read_text()
    text = text.replace('vehicle: ../vehicle/', f'vehicle: {config_dir()}/vehicle/')
    text = text.replace('frame: non_rolling', 'frame: body')
    path = tmp_path / 'controlled_body.yaml'
    path.write_text(text)
    with pytest.raises(ParameterError) as err:
        load_controlled_scenario(str(path))
    assert err.value.name == 'scenario' and 'non_rolling' in str(err.value)


@pytest.mark.parametrize('name', ['pitch_rate_command_rad_s', 'yaw_rate_command_rad_s'])
def test_a_parameter_step_beside_a_programme_is_refused_naming_it(name):
    programme = load_controlled_scenario('controlled_pitch_programme.yaml')
    plain = load_controlled_scenario('controlled_rate_hold.yaml')
    step = AUTOPILOT.check({name: -0.01})
    check_programme(AUTOPILOT.check({}), programme)
    check_programme(step, plain)                     # no programme: the step is the command
    with pytest.raises(ParameterError) as err:
        check_programme(step, programme)
    assert err.value.name == name and 'rate_programme' in str(err.value)


# ----------------------------------------------------------------------------- the real law
@pytest.fixture(scope='module')
def real():
    """(scenario, flight model, design points) of the controlled scenario: its schedule at two
    Mach numbers of its nominal flight (the shipped design's, fewer of them to stay quick; the
    nominal flown only through Mach 1.6, about 31 s, which is all those two points need)."""
    pytest.importorskip('control')
    import dataclasses
    from aerobee_sim.control.closed_loop import design_schedule
    from aerobee_sim.simulation.batch import run_flight
    from aerobee_sim.simulation.model import FlightModel
    scenario = load_controlled_scenario('controlled_rate_hold.yaml')
    model = FlightModel(scenario)
    ascent = dataclasses.replace(scenario, integration=dataclasses.replace(
        scenario.integration, t_max_s=35.0))
    return scenario, model, design_schedule(run_flight(ascent, record_dt_s=0.05), model,
                                            machs=(1.2, 1.6))


def _real_logic(real, **params):
    scenario, model, points = real
    s = make_lockstep(AUTOPILOT.check(params), scenario, model, points)
    s.on_event('tower_clear')
    return s


def _flight_tick(s, k, q=0.0, r=0.0, p=0.0):
    """A tick at Mach 1.4, 60 kPa (between the design points) with body rates (p, q, r)."""
    return _tick(s, k * 10 * MS, v=(450.0, 0.0, 0.0), w=(p, q, r), mach=1.4, qbar=6.0e4)


@pytest.mark.parametrize('q, r, cmd, sign_pitch, sign_yaw', [
    (0.02, 0.0, (0.0, 0.0), -1, 0),       # pitching up faster than commanded: nose down
    (0.0, 0.0, (0.02, 0.0), +1, 0),       # a nose-up command: nose up
    (0.0, 0.02, (0.0, 0.0), 0, -1),       # yawing right: nose left
    (0.0, 0.0, (0.0, -0.02), 0, -1),      # a nose-left command: nose left
])
def test_real_law_opposes_the_rate_error_through_the_actuator_lag(real, q, r, cmd, sign_pitch,
                                                                 sign_yaw):
    """delta_pitch > 0 nose up, delta_yaw > 0 nose right (B' FRD). From rest, the first
    period's panels are the mixed command times 1 - exp(-T / tau) (the documented zero-order
    hold of the lag; well inside the rate and position limits here)."""
    scenario, model, _ = real
    s = _real_logic(real, rate_command_time_s=0.0, pitch_rate_command_rad_s=cmd[0],
                      yaw_rate_command_rad_s=cmd[1])
    c = _flight_tick(s, 0, q=q, r=r)
    dp, dy = c.record['delta_pitch_rad'], c.record['delta_yaw_rad']
    main, other = (dp, dy) if sign_pitch else (dy, dp)
    assert math.copysign(1.0, main) == (sign_pitch or sign_yaw) and abs(main) > 1e-3
    assert abs(other) < 0.01 * abs(main)                 # the axes are nearly uncoupled
    tau = scenario.vehicle.top.control.time_constant_s
    lag = 1.0 - math.exp(-0.01 / tau)
    expect = [lag * d for d in model.control.mix(dp, dy, 0.0, 0.0)]
    assert max(abs(d) for d in expect) < scenario.vehicle.top.control.max_rate_rad_s * 0.01
    assert c.panels_rad == pytest.approx(expect, rel=1e-12, abs=1e-15)
    assert c.record['saturated'] is False


def test_real_law_saturates_at_the_rate_and_position_limits(real):
    """A large rate error (q' = -0.5 rad/s, command 0) from rest: the panels move at the rate
    limit, then stop at the position limit, never beyond; saturated is reported."""
    scenario, _, _ = real
    control = scenario.vehicle.top.control
    s = _real_logic(real)
    panels = [(0.0,) * 4]
    for k in range(12):
        c = _flight_tick(s, k, q=-0.5)
        assert c.record['delta_pitch_rad'] > 0.0
        assert c.record['saturated'] is True
        panels.append(c.panels_rad)
    first = max(abs(d) for d in panels[1])
    assert first == pytest.approx(control.max_rate_rad_s * 0.01, rel=1e-12)
    for before, after in zip(panels, panels[1:]):
        assert max(abs(a - b) for a, b in zip(after, before)) <= (
            control.max_rate_rad_s * 0.01 * (1 + 1e-12))
        assert max(abs(a) for a in after) <= control.max_deflection_rad
    assert [abs(d) for d in panels[-1]] == pytest.approx([control.max_deflection_rad] * 4,
                                                        rel=1e-12)


def test_real_law_zero_error_gives_zero_deflection_until_integrated_and_after_a_reset(real):
    """On the command the law commands nothing, at any roll angle; after a rate error the
    integrator holds a deflection at zero error; a reset (time going back) and a new engagement
    start it from zero again."""
    s = _real_logic(real)
    for k in range(20):
        c = _flight_tick(s, k, p=2.0 * math.pi)          # spinning, on the command (0, 0)
        assert c.record['delta_pitch_rad'] == 0.0 and c.record['delta_yaw_rad'] == 0.0
        assert c.panels_rad == (0.0,) * 4
    assert s.engaged and c.record['roll_rad'] == pytest.approx(2.0 * math.pi * 0.19)
    for k in range(20, 30):
        _flight_tick(s, k, q=0.05)
    held = _flight_tick(s, 30)                           # zero error now: the integral remains
    assert held.record['delta_pitch_rad'] < 0.0
    assert _flight_tick(s, 0).panels_rad == (0.0,) * 4   # time back: not engaged, zero panels
    assert s.resets == 1 and not s.engaged
    s.on_event('tower_clear')
    c = _flight_tick(s, 1)
    assert c.engaged_now and c.record['delta_pitch_rad'] == 0.0 and c.panels_rad == (0.0,) * 4

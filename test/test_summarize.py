"""``summarize``: flight.csv, summary.json and plots rebuilt from a recorder bag, checked against a
flight known in closed form.

The bag is written with the project's own BagWriter, as the recorder writes it, from a vacuum
ballistic flight (the stand-in of test/ros/test_recorder_support.py):

    up(t) = w0 t - g t^2 / 2,  north(t) = u0 t,  apogee w0^2 / (2 g) at t = w0 / g,
    impact at t = 2 w0 / g, u0 * 2 w0 / g north of the pad (bearing 0 deg).

No ROS process: messages are built and serialised with the rosbags Jazzy type store.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime

from aerobee_sim.cli.summarize import main as summarize_main
from aerobee_sim.results import plots
from aerobee_sim.results.bag import BagWriter, _typestore, recover
from aerobee_sim.results.rebuild import RebuildError, fix_altitude_at, rebuild
from aerobee_sim.results.recorder_csv import COLUMN_NAMES, read_csv
from aerobee_sim.results.recorder_summary import (AFTER_LAST_SAMPLE, BEFORE_FIRST_SAMPLE,
                                                  EventStates, flight_figures)
from aerobee_sim.interface import conversions

G = 9.80665
W0, U0 = 24.5, 3.0                     # m/s up, north
SITE_H = 1216.0                         # m above the WGS84 ellipsoid (flat Earth here)
DT = 0.01                               # odom at 100 Hz
T_APOGEE, APOGEE = W0 / G, W0 ** 2 / (2 * G)
T_IMPACT = 2 * W0 / G
RANGE = U0 * T_IMPACT
RHO = 1.2
_ZERO = QosTime(0, 0)
RELIABLE = Qos(QosHistory.KEEP_LAST, 10, QosReliability.RELIABLE, QosDurability.VOLATILE,
               _ZERO, _ZERO, QosLiveliness.AUTOMATIC, _ZERO, False)
STORE = _typestore()
T = STORE.types


def _header(t_s: float, frame: str = 'odom'):
    ns = round(t_s * 1e9)
    return T['std_msgs/msg/Header'](stamp=T['builtin_interfaces/msg/Time'](
        sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000), frame_id=frame)


def _vec(x, y, z):
    return T['geometry_msgs/msg/Vector3'](x=float(x), y=float(y), z=float(z))


def _cov(n):
    import numpy as np
    return np.zeros(n, dtype=np.float64)


def _up(t):
    return W0 * t - 0.5 * G * t * t


def _qbar(t):
    return 0.5 * RHO * (U0 ** 2 + (W0 - G * t) ** 2)


_ELEV = math.radians(88.0)
_Q = conversions.q_enu_from_flu_xyzw((math.cos(_ELEV / 2), 0.0, math.sin(_ELEV / 2), 0.0))


def _odom(t):
    pose = T['geometry_msgs/msg/Pose'](
        position=T['geometry_msgs/msg/Point'](x=0.0, y=U0 * t, z=_up(t)),
        orientation=T['geometry_msgs/msg/Quaternion'](x=_Q[0], y=_Q[1], z=_Q[2], w=_Q[3]))
    twist = T['geometry_msgs/msg/Twist'](linear=_vec(U0, 0, 0), angular=_vec(0, 0, 0))
    return T['nav_msgs/msg/Odometry'](
        header=_header(t), child_frame_id='base_link',
        pose=T['geometry_msgs/msg/PoseWithCovariance'](pose=pose, covariance=_cov(36)),
        twist=T['geometry_msgs/msg/TwistWithCovariance'](twist=twist, covariance=_cov(36)))


def _fluid(t, value):
    return T['sensor_msgs/msg/FluidPressure'](header=_header(t, 'base_link'),
                                              fluid_pressure=float(value), variance=0.0)


def _fix(t):
    status = T['sensor_msgs/msg/NavSatStatus'](status=0, service=1)
    return T['sensor_msgs/msg/NavSatFix'](header=_header(t, 'base_link'), status=status,
                                          latitude=32.4, longitude=-106.3,
                                          altitude=SITE_H + _up(t), position_covariance=_cov(9),
                                          position_covariance_type=0)


def _event(name, t):
    payload = {'event': name, 't_s': t}
    if name == 'apogee':
        payload.update(altitude_m=SITE_H + APOGEE, position_enu_m=[0.0, U0 * t, APOGEE])
    return T['std_msgs/msg/String'](data=json.dumps(payload))


def _times(t0: float, t1: float) -> list[float]:
    n0, n1 = math.ceil(t0 / DT - 1e-9), math.floor(t1 / DT + 1e-9)
    times = [k * DT for k in range(n0, n1 + 1)]
    if t1 == T_IMPACT:
        # sim_node publishes the state of the impact instant (stamped to the nanosecond)
        times.append(round(T_IMPACT, 9))
    return times


TYPES = {'odom': 'nav_msgs/msg/Odometry', 'air/dynamic_pressure': 'sensor_msgs/msg/FluidPressure',
         'air/mach': 'std_msgs/msg/Float64', 'navsat/fix': 'sensor_msgs/msg/NavSatFix',
         'events': 'std_msgs/msg/String'}


def write_flight_bag(path: Path, t0: float = 0.0, t1: float = T_IMPACT, namespace: str = '',
                     events=(('liftoff', 0.0), ('apogee', T_APOGEE), ('impact', T_IMPACT)),
                     navsat: bool = True, flush_at: float | None = None, close: bool = True) -> dict:
    """The recorder's bag of the ballistic flight between t0 and t1 (events replayed first, as the
    transient-local events topic does to a late recorder). Returns the odom count per state."""
    bag = BagWriter(path)
    for topic, msgtype in TYPES.items():
        if topic != 'navsat/fix' or navsat:
            bag.add_topic(f'{namespace}/{topic}', msgtype, [RELIABLE])
    wall = 1_000_000_000_000

    def put(topic, msg, t):
        bag.write(f'{namespace}/{topic}', wall + round(t * 1e9),
                  STORE.serialize_cdr(msg, TYPES[topic]))

    pending = sorted(events, key=lambda e: e[1])
    counted = {'odom': 0, 'odom_flushed': 0}
    for t in _times(t0, t1):
        while pending and pending[0][1] <= t + 1e-12:
            name, te = pending.pop(0)
            put('events', _event(name, te), max(te, t0))
        put('air/mach', T['std_msgs/msg/Float64'](data=math.hypot(U0, W0 - G * t) / 340.0), t)
        put('air/dynamic_pressure', _fluid(t, _qbar(t)), t)
        if navsat and round(t / DT) % 10 == 0:          # fixes at 10 Hz
            put('navsat/fix', _fix(t), t)
        put('odom', _odom(t), t)
        counted['odom'] += 1
        if flush_at is not None and abs(t - flush_at) < 1e-9:
            bag.flush()
            counted['odom_flushed'] = counted['odom']
    if close:
        bag.close()
    else:
        bag.abort()                     # as SIGKILL leaves it: no summary, no metadata.yaml
    return counted


@pytest.fixture
def keep_figures(monkeypatch):
    figures, close = [], plots.plt.close
    monkeypatch.setattr(plots.plt, 'close', figures.append)
    yield figures
    for fig in figures:
        close(fig)


def test_full_bag_summary_matches_the_closed_form(tmp_path):
    counted = write_flight_bag(tmp_path / 'run' / 'bag')
    assert summarize_main([str(tmp_path / 'run' / 'bag'), '--no-plots']) == 0
    out = tmp_path / 'run' / 'bag_summary'
    summary = json.loads((out / 'summary.json').read_text())
    rows = read_csv(out / 'flight.csv')
    assert len(rows['t_s']) == summary['samples_written'] == counted['odom']
    # apogee sampled at 100 Hz: within 0.5 g (dt/2)^2 = 0.12 mm of w0^2 / 2g
    assert summary['max_height_above_launch_m'] == pytest.approx(APOGEE, abs=2e-4)
    assert summary['t_max_height_s'] == pytest.approx(T_APOGEE, abs=DT / 2 + 1e-9)
    assert summary['apogee_m'] == pytest.approx(SITE_H + APOGEE, abs=1e-9)
    # the last sample is the impact instant: u0 * 2 w0 / g due north
    assert summary['stopped_by'] == 'impact'
    assert summary['impact_range_m'] == pytest.approx(RANGE, abs=1e-6)
    assert summary['impact']['bearing_deg'] == pytest.approx(0.0, abs=1e-9)
    # in vacuum the speed at the pad and at impact is the same: max qbar = rho (u0^2 + w0^2) / 2
    # (the impact stamp is rounded to the ns: 1e-9 relative)
    assert summary['max_dynamic_pressure_pa'] == pytest.approx(_qbar(0.0), rel=1e-9)
    states = {e['event']: e['state'] for e in summary['events']}
    assert states['liftoff']['t_s'] == 0.0
    assert 0.0 <= states['apogee']['t_s'] - T_APOGEE < DT
    assert states['impact']['north_ned_m'] == pytest.approx(RANGE, abs=1e-6)
    assert summary['namespace'] == '/' and summary['topics']['/odom']['recorded'] == counted['odom']
    # existing files are never overwritten
    assert summarize_main([str(tmp_path / 'run' / 'bag'), '--no-plots']) == 2


def test_late_recorder_events_before_the_first_sample_carry_no_state(tmp_path):
    write_flight_bag(tmp_path / 'bag', t0=2.0)
    summary = rebuild(tmp_path / 'bag', make_plots=False)
    by_name = {e['event']: e for e in summary['events']}
    assert by_name['liftoff']['state'] is None
    assert by_name['liftoff']['state_note'] == BEFORE_FIRST_SAMPLE
    assert by_name['apogee']['state']['t_s'] == pytest.approx(T_APOGEE, abs=DT)
    assert summary['topics']['/odom']['first_stamp_s'] == pytest.approx(2.0)


def test_no_impact_figure_without_an_impact_event(tmp_path):
    write_flight_bag(tmp_path / 'bag', t1=3.0, events=(('liftoff', 0.0), ('apogee', T_APOGEE)))
    summary = rebuild(tmp_path / 'bag', make_plots=False)
    assert summary['stopped_by'] == 'end_of_bag'
    assert summary['impact_range_m'] is None and summary['impact'] is None
    assert summary['last_sample_t_s'] == pytest.approx(3.0)


def test_killed_recorder_bag_summarizes_once_recovered(tmp_path, capsys):
    bag = tmp_path / 'run' / 'bag'
    counted = write_flight_bag(bag, flush_at=3.0, close=False)
    assert summarize_main([str(bag)]) == 2
    assert 'recover' in capsys.readouterr().err            # says what to do, no traceback
    recover(bag)
    summary = rebuild(tmp_path / 'run' / 'bag_recovered', make_plots=False)
    # every flushed odom message is a row; nothing after the last flush survived
    assert summary['samples_written'] == counted['odom_flushed'] == round(3.0 / DT) + 1
    assert summary['last_sample_t_s'] == pytest.approx(3.0)
    assert summary['impact'] is None and summary['stopped_by'] == 'end_of_bag'
    assert summary['max_height_above_launch_m'] == pytest.approx(APOGEE, abs=2e-4)


def test_namespaced_bag_plots_are_labelled_as_the_data(tmp_path, keep_figures):
    write_flight_bag(tmp_path / 'run_x' / 'bag', namespace='/rocket1')
    summary = rebuild(tmp_path / 'run_x' / 'bag', scenario='ballistic')
    assert summary['namespace'] == '/rocket1'
    names = {Path(p).name for p in summary['files']['plots']}
    assert {'distance.png', 'trajectory.png', 'dynamic_pressure.png'} <= names
    figs = {f.axes[0].get_title().split(': ')[-1]: f for f in keep_figures}
    assert all(t.startswith('Aerobee 150A, ballistic, /rocket1, run_x: ')
               for t in (f.axes[0].get_title() for f in keep_figures))
    columns = read_csv(tmp_path / 'run_x' / 'bag_summary' / 'flight.csv')
    altitude = fix_altitude_at(columns['t_s'], [k * 0.1 for k in range(50)],
                               [SITE_H + _up(k * 0.1) for k in range(50)])
    # distance: x east, y north, altitude the geodetic height from navsat/fix
    lines = {ln.get_label(): ln for ln in figs['Distance travelled per axis (launch site, ENU)']
             .axes[0].get_lines() if not ln.get_label().startswith('_')}
    assert set(lines) == {'east (x)', 'north (y)', plots.ALTITUDE_LABEL}
    assert list(lines['north (y)'].get_ydata()) == pytest.approx(
        [U0 * t * 1e-3 for t in columns['t_s']], abs=1e-12)
    assert max(lines['east (x)'].get_ydata()) == pytest.approx(0.0, abs=1e-12)
    # trajectory: the geodetic height against the horizontal distance; its top is the apogee
    traj = figs['Trajectory'].axes[0]
    x, y = traj.get_lines()[0].get_xdata(), traj.get_lines()[0].get_ydata()
    finite = [v for v in y if v == v]
    assert max(finite) * 1e3 == pytest.approx(max(a for a in altitude if a == a), abs=1e-9)
    # fixes at 10 Hz interpolated linearly: the chord of the parabola, g dt^2 / 8 = 12 mm low
    assert max(finite) * 1e3 == pytest.approx(SITE_H + APOGEE, abs=0.02)
    assert max(x) * 1e3 == pytest.approx(RANGE, abs=1e-6)
    assert 'downrange' in traj.get_xlabel() and 'geodetic' in traj.get_ylabel()
    marked = {t.get_text() for t in traj.texts}
    assert {'liftoff', 'apogee'} <= marked      # impact lies after the last fix: not drawn
    # dynamic pressure: the column in kPa, the events as vertical lines at their times
    qax = figs['Dynamic pressure'].axes[0]
    assert list(qax.get_lines()[0].get_ydata()) == pytest.approx(
        [_qbar(t) * 1e-3 for t in columns['t_s']], rel=1e-12)
    vlines = sorted(ln.get_xdata()[0] for ln in qax.get_lines()[1:])
    assert vlines == pytest.approx([0.0, T_APOGEE, T_IMPACT])


def test_without_fixes_the_plots_draw_the_height_above_launch_labelled_so(tmp_path, keep_figures):
    write_flight_bag(tmp_path / 'bag', navsat=False)
    rebuild(tmp_path / 'bag')
    traj = next(f for f in keep_figures if f.axes[0].get_title().endswith('Trajectory')).axes[0]
    assert traj.get_ylabel() == f'{plots.HEIGHT_LABEL} [km]'
    assert max(traj.get_lines()[0].get_ydata()) * 1e3 == pytest.approx(APOGEE, abs=2e-4)


def test_several_flights_in_one_bag_need_a_namespace(tmp_path):
    bag = BagWriter(tmp_path / 'bag')
    for ns in ('/a', '/b'):
        bag.add_topic(f'{ns}/odom', TYPES['odom'], [RELIABLE])
        bag.write(f'{ns}/odom', 1, STORE.serialize_cdr(_odom(0.0), TYPES['odom']))
    bag.close()
    with pytest.raises(RebuildError, match='--namespace'):
        rebuild(tmp_path / 'bag', make_plots=False)
    assert rebuild(tmp_path / 'bag', namespace='b', make_plots=False)['namespace'] == '/b'


def _row(t):
    row = [0.0] * len(COLUMN_NAMES)
    row[0] = t
    return row


def test_event_states_first_row_belongs_only_to_events_of_its_own_tick():
    states = EventStates()
    early, own, later, after, far = ({'event': n, 't_s': t} for n, t in
                                     (('liftoff', 0.0), ('tower_clear', 45.995),
                                      ('max_q', 46.015), ('impact', 46.04), ('x', 47.0)))
    for record in (early, own):
        states.event(record)
    for t in (46.0, 46.01, 46.02, 46.03):
        states.row(_row(t))
        if t == 46.01:
            states.event(later)
    states.event(after)
    states.event(far)
    states.finish()
    assert early['state'] is None and early['state_note'] == BEFORE_FIRST_SAMPLE
    assert own['state']['t_s'] == 46.0            # 5 ms before the first 10 ms step: its tick
    assert later['state']['t_s'] == 46.02         # first row at or after
    assert after['state']['t_s'] == 46.03         # within a step after the last row
    assert far['state'] is None and far['state_note'] == AFTER_LAST_SAMPLE


def test_flight_figures_have_no_impact_without_impact_event():
    stats = {'apogee_m': 30.0, 't_apogee_s': 2.5, 'max_mach': 0.1, 't_max_mach_s': 0.0,
             'max_dynamic_pressure_pa': 1.0, 't_max_dynamic_pressure_s': 0.0, 'last_t_s': 3.0}
    last = _row(3.0)
    last[COLUMN_NAMES.index('north_ned_m')], last[COLUMN_NAMES.index('east_ned_m')] = 3.0, -4.0
    assert flight_figures(stats, [{'event': 'apogee', 't_s': 2.5}], last)['impact_range_m'] is None
    impact = flight_figures(stats, [{'event': 'impact', 't_s': 3.0, 'state': None}], last)['impact']
    assert impact['range_m'] == pytest.approx(5.0)
    assert impact['bearing_deg'] == pytest.approx(360.0 - math.degrees(math.atan2(4.0, 3.0)))


# --- the live recorder's side of the same code path, without DDS ------------------------------
def _run_info_text(name='ballistic', namespace='/'):
    from aerobee_sim.results.run_info import describe_run, encode_run_info
    scenario = {'name': name, 'launch': {'elevation_deg': 88.0}}
    return encode_run_info(describe_run({'publish_rate_hz': 100.0, 'elevation_deg': 88.0},
                                        scenario, 'ballistic.yaml', {}, namespace,
                                        f"{namespace.rstrip('/')}/sim_node"))


def test_run_info_round_trips_and_names_what_it_lacks():
    import numpy as np
    from aerobee_sim.results.run_info import decode_run_info, jsonable
    info = decode_run_info(_run_info_text())
    assert info['parameters'] == {'elevation_deg': 88.0, 'publish_rate_hz': 100.0}
    assert info['scenario']['resolved'] == {'name': 'ballistic', 'launch': {'elevation_deg': 88.0}}
    assert jsonable({'a': np.array([1.0, math.nan]), 'p': Path('x/y')}) == {'a': [1.0, None],
                                                                          'p': 'x/y'}
    with pytest.raises(ValueError, match='lacks parameters, scenario'):
        decode_run_info('{"package": "aerobee_sim", "version": "0", "node": "n", "namespace": "/"}')


def _live(tmp_path, now):
    from aerobee_sim.results.recorder import RunRecorder
    names = {n: (n if n.startswith('/') else '/' + n) for n in
             ('odom', 'events', 'run_info', 'air/mach')}
    return RunRecorder(tmp_path, names, '/', impact_grace_s=2.0, make_plots=False,
                       monotonic=lambda: now[0], wall=lambda: 1.0e9 + now[0])


def _feed_live(rec, t0, t1, events):
    from aerobee_sim.results.rebuild import feed_odom
    qos = lambda: [RELIABLE]  # noqa: E731
    pending = sorted(events, key=lambda e: e[1])
    for t in _times(t0, t1):
        while pending and pending[0][1] <= t + 1e-12:
            name, te = pending.pop(0)
            payload = json.loads(_event(name, te).data)
            if name == 'impact':
                payload['published'] = {'odom': len(_times(t0, t1)), 'events': len(events) - 1}
            text = json.dumps(payload)
            rec.message('events', 0, STORE.serialize_cdr(T['std_msgs/msg/String'](data=text),
                                                         'std_msgs/msg/String'), qos)
            rec.event(text)
        odom = _odom(t)
        if rec.message('odom', round(t * 1e9), STORE.serialize_cdr(odom, TYPES['odom']), qos):
            feed_odom(rec.recording, odom)


def test_live_recorder_late_start_no_state_before_first_sample_and_stop_rule(tmp_path):
    now = [0.0]
    rec = _live(tmp_path, now)
    text = _run_info_text()
    rec.message('run_info', 0, STORE.serialize_cdr(T['std_msgs/msg/String'](data=text),
                                                   'std_msgs/msg/String'), lambda: [RELIABLE])
    rec.recording.run_info_text(text)
    _feed_live(rec, 2.0, T_IMPACT, (('liftoff', 0.0), ('apogee', T_APOGEE), ('impact', T_IMPACT)))
    # every message sim_node says it published has arrived: stop now, not after the grace time
    assert rec.stop_due() == 'impact'
    summary = rec.finalize('impact', log_error=pytest.fail)
    by_name = {e['event']: e for e in summary['events']}
    assert by_name['liftoff']['state'] is None
    assert by_name['liftoff']['state_note'] == BEFORE_FIRST_SAMPLE
    assert by_name['impact']['state']['north_ned_m'] == pytest.approx(RANGE, abs=1e-6)
    assert summary['impact']['range_m'] == pytest.approx(RANGE, abs=1e-6)
    assert summary['scenario'] == 'ballistic' and summary['run_info']['parameters'][
        'publish_rate_hz'] == 100.0
    assert summary == json.loads((tmp_path / 'summary.json').read_text())
    rebuilt = rebuild(tmp_path / 'bag', make_plots=False)
    assert rebuilt['run_info'] == summary['run_info'] and rebuilt['impact'] == summary['impact']


def test_live_recorder_stopped_in_flight_has_no_impact_and_waits_out_the_grace(tmp_path):
    now = [0.0]
    rec = _live(tmp_path, now)
    _feed_live(rec, 0.0, 3.0, (('liftoff', 0.0),))
    assert rec.stop_due() is None
    payload = {'event': 'error', 't_s': 3.0, 'published': {'odom': 10_000}}
    rec.event(json.dumps(payload))
    now[0] = 1.9
    assert rec.stop_due() is None                  # odom still short of its published count
    now[0] = 2.0
    assert rec.stop_due() == 'error'
    summary = rec.finalize('error', log_error=pytest.fail)
    assert summary['impact'] is None and summary['impact_range_m'] is None
    assert summary['run_info'] is None and summary['scenario'] is None
    assert summary['topics']['odom']['dropped'] == 10_000 - summary['samples_written']

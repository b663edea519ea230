"""recorder_node end to end: the real recorder (subprocess) records the real sim_node (in-process).

sim_node drives ``BallisticSim`` (test_recorder_support), a vacuum trajectory with a closed-form
apogee w0^2 / (2 g) and impact range u0 * 2 w0 / g, so the recorded figures are checked against
hand calculations. The sim_node is created, then spun only once discovery has matched every stream
to the recorder, so "published == recorded" is a fair test of the transport and the recorder.
"""
from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest
import yaml

import aerobee_sim

from test_recorder_support import (G_M_S2, RECORDED_STREAMS, BallisticSim, fly, make_sim_node,
                                   reap, start_recorder, wait_for_line, wait_recorder_matched)

pytest.importorskip('rclpy')
from rosbags.rosbag2 import Reader  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402

from aerobee_sim.results.bag import recover  # noqa: E402
from aerobee_sim.results.rebuild import rebuild  # noqa: E402
from aerobee_sim.results.recorder_csv import read_csv  # noqa: E402
from aerobee_sim.interface import topics  # noqa: E402

pytestmark = pytest.mark.ros

# /tf exists where tf2_msgs imports (a ROS installation, or the pip route's bootstrap build).
from aerobee_sim.ros.sim_publisher import HAVE_TF2_MSGS  # noqa: E402

EXPECTED_TYPES = {spec.name: spec.type_name for spec in topics.PUBLISHED
                  if spec.name != topics.TF_TOPIC or HAVE_TF2_MSGS}


def fq(name: str, namespace: str = '') -> str:
    """The fully qualified name ROS gives a relative topic under ``namespace`` (absolute stay)."""
    return name if name.startswith('/') else f"{namespace.rstrip('/')}/{name}"


def _finish(proc: subprocess.Popen, timeout_s: float = 30.0) -> tuple[int, str, str]:
    try:
        out, err = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
        raise AssertionError(f'recorder did not stop by itself: {err[-2000:]}') from None
    return proc.returncode, out, err


def _bag_counts(bag_dir: Path) -> dict[str, tuple[str, int]]:
    with Reader(bag_dir) as reader:
        return {c.topic: (c.msgtype, c.msgcount) for c in reader.connections}


def _record_flight(tmp_path: Path, ros_context, rtf: float, namespace: str | None = None,
                   recorder_args=(), also=(), wait_for=RECORDED_STREAMS, stderr=None,
                   **sim_kwargs):
    """Record a BallisticSim flight: (run_dir, summary, sim_node's published counts). The first
    tick waits for the recorder's match of each of ``wait_for``; ``stderr``, a list, receives the
    recorder's log."""
    ns_args = () if namespace is None else ('-r', f'__ns:={namespace}')
    recorder = start_recorder(tmp_path, '-p', 'impact_grace_s:=5.0', *recorder_args, *ns_args)
    try:
        wait_for_line(recorder, 'recording to')
        node = make_sim_node(ros_context, rtf, namespace=namespace, **sim_kwargs)
        try:
            # Both ends matched before the first tick: otherwise the first samples may go
            # before the recorder's reader knows their writer (a CI run lost one, probably so).
            logged = wait_recorder_matched(recorder, [fq(n, namespace or '') for n in wait_for])
            fly(ros_context, node, until=lambda: recorder.poll() is not None, also=also)
            published = dict(node.published)
        finally:
            node.destroy_node()
        status, _out, err = _finish(recorder)
    finally:
        if recorder.poll() is None:
            recorder.kill()
            recorder.wait()
    assert status == 0, err[-2000:]
    if stderr is not None:
        stderr.append(''.join(logged) + err)
    run_dir = tmp_path / 'run'
    summary = json.loads((run_dir / 'summary.json').read_text())
    return run_dir, summary, published


def test_recorder_flight_at_rtf0_bag_csv_summary_agree_with_closed_form(tmp_path, ros_context):
    sim = BallisticSim(w0_m_s=24.5, u0_m_s=3.0)
    # step_cost_s: the stand-in costs what sim_node's target allows per RK4 step (20x real time at
    # 500 Hz = 100 us); unthrottled it would publish ~6000 ticks/s, beyond any Python subscriber.
    # Paced on the recorder (pace:=true, pace_subscribers 1), as run.sh --fast is: unpaced, a
    # machine loaded by other work lost messages here (air/static_pressure 452 of 501).
    run_dir, summary, published = _record_flight(
        tmp_path, ros_context, 0.0, w0_m_s=24.5, u0_m_s=3.0, step_cost_s=100e-6,
        recorder_args=('-p', 'pace:=true'), extra_params=[('pace_subscribers', 1)])

    # Bag: every topic with its type; nothing lost (the pacing guarantees it).
    counts = {topic: counts for topic, counts in _bag_counts(run_dir / 'bag').items()}
    assert set(counts) == {fq(name) for name in EXPECTED_TYPES} | {'/run_info'}
    assert counts['/run_info'] == ('std_msgs/msg/String', 1)
    for topic in EXPECTED_TYPES:
        msgtype, count = counts[fq(topic)]
        assert msgtype == EXPECTED_TYPES[topic], topic
        expected = published[topic]   # sim_node's counters after the flight
        if topic == topics.CLOCK_TOPIC:
            # /clock is offered with depth 1 (qos.py): at rtf 0 a newer time replaces an unsent one.
            assert 0 < count <= expected
        else:
            assert count == expected, topic
        assert summary['topics'][topic]['recorded'] == count
    n_ticks = published[topics.ODOM_TOPIC]
    # 100 Hz from t = 0 to the impact at 2 w0 / g, plus the impact sample itself.
    assert n_ticks == math.floor(sim.t_impact_s * 100.0) + 2

    # The bag's odom messages decode and carry the sim time stamps 0, 0.01, 0.02 ...
    store = get_typestore(Stores.ROS2_JAZZY)
    with Reader(run_dir / 'bag') as reader:
        conns = [c for c in reader.connections if c.topic == '/odom']
        stamps = [store.deserialize_cdr(raw, c.msgtype).header.stamp
                  for c, _t, raw in reader.messages(connections=conns)]
    assert stamps[1].sec == 0 and stamps[1].nanosec == 10_000_000

    # CSV: one row per odom sample, columns parse, apogee = summary = sim's event = closed form.
    columns = read_csv(run_dir / 'flight.csv')
    assert len(columns['t_s']) == n_ticks == summary['samples_written']
    apogee_csv = max(columns['pos_z_enu_m'])
    apogee_event = next(e for e in summary['events'] if e['event'] == 'apogee')
    assert apogee_csv == summary['max_height_above_launch_m']
    assert summary['apogee_m'] == apogee_event['published_by_sim']['altitude_m']
    assert summary['apogee_height_above_launch_m'] == apogee_event['published_by_sim']['position_enu_m'][2]
    # Sampling at 100 Hz misses the apogee by at most 0.5 g (0.005 s)^2 = 0.12 mm.
    assert abs(apogee_csv - apogee_event['published_by_sim']['position_enu_m'][2]) < 1.3e-4
    assert abs(apogee_csv - sim.apogee_m) < 1.3e-4
    assert math.isclose(sim.apogee_m, 24.5 ** 2 / (2 * G_M_S2))
    assert abs(apogee_event['t_s'] - 24.5 / G_M_S2) < 1e-9
    assert math.isclose(summary['impact_range_m'], 3.0 * 2 * 24.5 / G_M_S2, rel_tol=1e-9)
    # Core-frame columns are the inverse of the ROS ones: height = -down, pitch = elevation.
    assert all(z == -d for z, d in zip(columns['pos_z_enu_m'], columns['down_ned_m']))
    assert all(abs(p - 88.0) < 1e-9 for p in columns['pitch_ned_frd_deg'])
    # Joined air data at the same stamp: the stand-in's q = 0.5 rho V^2 in every row.
    for rho, qbar, mach in zip(columns['density_kg_m3'], columns['dynamic_pressure_pa'],
                               columns['mach_1']):
        speed = mach * 340.3
        assert math.isclose(qbar, 0.5 * rho * speed * speed, rel_tol=1e-9)
    assert sum(summary['join_mismatches'].values()) == 0
    assert [e['event'] for e in summary['events']] == ['liftoff', 'apogee', 'impact']
    assert summary['events'][-1]['state'] is not None
    assert summary['stopped_by'] == 'impact'

    # The run describes itself: sim_node's parameters, scenario as flown, namespace, version, in
    # the summary and in the bag's metadata alike.
    info = summary['run_info']
    assert info['parameters']['publish_rate_hz'] == 100.0
    assert info['parameters']['pace_subscribers'] == 1
    assert info['namespace'] == '/' and info['node'] == '/sim_node'
    assert info['version'] == aerobee_sim.__version__
    assert info['scenario']['resolved']['launch']['elevation_deg'] == 88.0
    assert summary['scenario'] == info['scenario']['name']
    meta = yaml.safe_load((run_dir / 'bag' / 'metadata.yaml').read_text())
    meta = meta['rosbag2_bagfile_information']
    assert meta['ros_distro'] == 'jazzy'
    assert json.loads(meta['custom_data']['aerobee_sim.run_info']) == info

    # summarize rebuilds the same flight figures and event states from the bag (one code path).
    rebuilt = rebuild(run_dir / 'bag', make_plots=False)
    for key in ('samples_written', 'apogee_m', 'max_height_above_launch_m', 'max_mach',
                'max_dynamic_pressure_pa', 'impact_range_m', 'impact', 'run_info', 'scenario',
                'join_mismatches'):
        assert rebuilt[key] == summary[key], key
    assert rebuilt['events'] == [{k: v for k, v in e.items() if k != 'received_wall_time'}
                                 for e in summary['events']]


def test_recorder_rtf1_default_rates_no_message_lost(tmp_path, ros_context):
    # w0 = g: a 2 s flight, 201 ticks at the default 100 Hz publish / 500 Hz physics.
    _run_dir, summary, published = _record_flight(tmp_path, ros_context, 1.0,
                                                  w0_m_s=G_M_S2, u0_m_s=1.0)
    for topic, count in published.items():
        report = summary['topics'][topic]
        assert report['published'] == count
        assert report['dropped'] == 0, (topic, report)
        assert report['gaps'] == 0, (topic, report)
    assert summary['messages_dropped'] == 0
    assert summary['gaps_detected'] == 0
    assert summary['samples_written'] == published[topics.ODOM_TOPIC] >= 201


def test_recorder_bag_names_fully_qualified_and_offered_qos_read_by_mcap(tmp_path, ros_context):
    """Under ``-r __ns:=/rocket1`` the bag holds ``/rocket1/odom`` (as ``ros2 bag record`` writes
    it), ``/clock`` stays absolute, and each channel's offered QoS is what the publisher offered.
    Read with an independent MCAP reader (``mcap`` + ``mcap-ros2-support``, which decodes with
    the schema stored in the file): every message decodes; names and counts match summary.json
    and the rosbags reader."""
    import yaml
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    ns = '/rocket1'
    run_dir, summary, published = _record_flight(tmp_path, ros_context, 1.0, namespace=ns,
                                                 w0_m_s=G_M_S2, u0_m_s=1.0)
    counts: dict[str, int] = {}
    qos_by_topic: dict[str, list] = {}
    odom_heights = []
    with open(next((run_dir / 'bag').glob('*.mcap')), 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _schema, channel, _message, decoded in reader.iter_decoded_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            qos_by_topic[channel.topic] = yaml.safe_load(channel.metadata['offered_qos_profiles'])
            if channel.topic == '/rocket1/odom':
                odom_heights.append(decoded.pose.pose.position.z)
    expected = {fq(name, ns) for name in EXPECTED_TYPES} | {fq(topics.RUN_INFO_TOPIC, ns)}
    assert set(counts) == expected
    assert set(_bag_counts(run_dir / 'bag')) == expected
    for name in EXPECTED_TYPES:
        report = summary['topics'][name]
        assert report['bag_topic'] == fq(name, ns)
        assert counts[fq(name, ns)] == report['recorded'] == published[name] == report['received']
    # mcap's decoded odom heights are the CSV's heights, sample for sample.
    assert odom_heights == read_csv(run_dir / 'flight.csv')['pos_z_enu_m']
    # QoS as offered (DDS discovery): reliable state streams (REP 2003), transient-local events.
    for name in ('odom', 'imu', 'air/mach', 'navsat/fix', 'events', 'run_info', '/clock'):
        (profile,) = qos_by_topic[fq(name, ns)]
        assert profile['reliability'] == 1, name          # RMW_QOS_POLICY_RELIABILITY_RELIABLE
        assert profile['durability'] == (1 if name in ('events', 'run_info') else 2), name
    assert summary['run_info']['namespace'] == ns and summary['namespace'] == ns


def test_recorder_diagnostics_received_dropped_per_topic_and_bytes_written(tmp_path, ros_context):
    """recorder_node's /diagnostics during a 6 s real-time flight: per (fully qualified) topic
    the messages received, never more than the flight published and never decreasing; the
    publishers each reader matched; nothing dropped; the bytes written grow and stay within the final size of the bag plus the CSV."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray

    from aerobee_sim.ros import qos
    listener = rclpy.create_node('diag_listener', context=ros_context)
    statuses = []

    def on_array(array):
        statuses.extend(s for s in array.status if s.name == 'recorder_node: recording')
    listener.create_subscription(DiagnosticArray, '/diagnostics', on_array,
                                 qos.subscriber_qos('diagnostics'))
    try:
        # A 6 s flight: at 1 Hz, at least two statuses after discovery has matched the listener,
        # with margin for a loaded machine.
        run_dir, summary, published = _record_flight(tmp_path, ros_context, 1.0, also=(listener,),
                                                     w0_m_s=3.0 * G_M_S2, u0_m_s=1.0)
    finally:
        listener.destroy_node()
    assert len(statuses) >= 2
    values = [{kv.key: kv.value for kv in s.values} for s in statuses]
    for key in ('/odom received', '/imu received', '/air/mach received', 'bytes_written'):
        series = [int(v[key]) for v in values]
        assert series == sorted(series), key
    last = values[-1]
    assert 0 < int(last['/odom received']) <= published['odom']
    # Its readers' own matched status while odom arrives: the one sim_node (a status queued
    # before sim_node existed may say 0).
    receiving = [v for v in values if int(v['/odom received']) > 0]
    assert receiving and all(int(v['/odom publishers matched']) == 1 for v in receiving)
    assert int(last['messages_dropped']) == 0 and all(s.level == b'\x00' for s in statuses)
    assert int(last['bytes_written']) > int(values[0]['bytes_written']) >= 0
    final = (sum(p.stat().st_size for p in (run_dir / 'bag').glob('*.mcap'))
             + (run_dir / 'flight.csv').stat().st_size)
    assert int(last['bytes_written']) <= final
    assert last['run_dir'] == str(run_dir)


@pytest.mark.parametrize('reliability', ['best_effort', 'auto'])
def test_recorder_best_effort_streams_recorded_with_best_effort_qos(tmp_path, ros_context,
                                                                   reliability):
    """sim_node with reliable_streams:=false (best effort) and the recorder asking for best
    effort, or by default ('auto') finding that its reliable readers cannot match and
    subscribing again best effort: recorded, and the bag says best effort (the rosbags reader
    this time)."""
    run_dir, summary, published = _record_flight(
        tmp_path, ros_context, 1.0, recorder_args=('-p', f'stream_reliability:={reliability}'),
        extra_params=[('reliable_streams', False)], w0_m_s=G_M_S2, u0_m_s=1.0)
    with Reader(run_dir / 'bag') as reader:
        offered = {c.topic: c.ext.offered_qos_profiles for c in reader.connections}
    assert [q.reliability.value for q in offered['/odom']] == [2]    # BEST_EFFORT
    assert [q.reliability.value for q in offered['/events']] == [1]  # RELIABLE
    # Best effort promises no delivery: a slow moment (seen on a CI run on Python 3.10: 194 of
    # 201) may drop a few; the recorder must still get nearly all and count them honestly.
    recorded = summary['topics']['odom']['recorded']
    assert published['odom'] > 150
    assert 0.9 * published['odom'] <= recorded <= published['odom']
    with Reader(run_dir / 'bag') as reader:
        in_bag = sum(1 for c, _t, _raw in reader.messages()
                     if c.topic == '/odom')
    assert in_bag == recorded
    # every state stream is recorded, none only partly matched
    for name in ('imu', 'air/mach', 'navsat/fix'):
        assert summary['topics'][name]['recorded'] >= 0.9 * published[name], name
        assert summary['topics'][name]['subscription_reliability'] == 'best_effort'
    assert summary['topics']['events']['subscription_reliability'] == 'reliable'


def test_reliable_only_recorder_records_nothing_of_a_best_effort_sim_and_says_why(tmp_path,
                                                                                ros_context):
    """stream_reliability:=reliable keeps the strict choice: a best-effort sim_node's streams do
    not match, nothing of them is recorded, and the log names the parameter."""
    log = []
    _run_dir, summary, _published = _record_flight(
        tmp_path, ros_context, 1.0, wait_for=('events',), stderr=log,
        recorder_args=('-p', 'stream_reliability:=reliable', '-p', 'impact_grace_s:=1.0'),
        # No stream can match: sim_node must not wait for it (wait_for_subscribers 0).
        extra_params=[('reliable_streams', False), ('wait_for_subscribers', 0)],
        w0_m_s=G_M_S2 / 2, u0_m_s=1.0)
    assert 'stream_reliability:=auto' in log[0]
    assert summary['topics']['odom']['received'] == 0
    assert summary['topics']['events']['received'] > 0      # events stay reliable: matched


BUSY_LOOP = ('import time\n'
             'end = time.monotonic() + 120.0\n'        # bounded, even if never killed
             'while time.monotonic() < end:\n'
             '    pass\n')


@pytest.mark.parametrize('paced', [True])
def test_recorder_paced_rtf0_loses_nothing_on_a_loaded_machine(tmp_path, ros_context, paced):
    """real_time_factor 0 with the recorder as sim_node's pacer (pace:=true, pace_subscribers 1)
    while two busy-loop processes load both cores: every message of every topic (/clock too) is
    in the bag and counted received, as sim_node counted it published; no stamp gap, and each
    odom has its joined partners. The recorder's queues are cut to 100 so that the 1001-tick
    flight would overflow them unpaced: with paced=False this test fails (seen: /clock 495 of
    1001 received); paced, 50 ticks in flight at most fit."""
    import sys
    busy = [subprocess.Popen([sys.executable, '-c', BUSY_LOOP]) for _ in range(2)]
    try:
        run_dir, summary, published = _record_flight(
            tmp_path, ros_context, 0.0,
            recorder_args=('-p', f'pace:={str(paced).lower()}', '-p', 'queue_depth:=100'),
            extra_params=[('pace_subscribers', 1 if paced else 0)], w0_m_s=49.0, u0_m_s=2.0)
    finally:
        for proc in busy:
            proc.kill()
            proc.wait()
    counts = _bag_counts(run_dir / 'bag')
    n_ticks = published[topics.ODOM_TOPIC]
    assert n_ticks == math.floor(2 * 49.0 / G_M_S2 * 100.0) + 2      # 100 Hz to the impact
    for name in EXPECTED_TYPES:
        report = summary['topics'][name]
        assert counts[fq(name)][1] == report['received'] == published[name], name
        assert report['dropped'] == 0 and report['gaps'] == 0, name
    assert summary['messages_dropped'] == 0
    assert summary['samples_written'] == n_ticks
    # (Not asserted here: join_mismatches. Under this load a reliable repair can reach the
    # recorder after the odom of its tick, and the unstamped Float64 streams cannot be matched
    # by stamp; those CSV cells stay empty while the bag holds every message.)


def _signal_mid_flight(tmp_path: Path, ros_context, signum: int) -> subprocess.Popen:
    """Fly at least 1.5 s of a real-time flight, until the recorder has flushed 100 CSV rows
    (a loaded machine delays the recorder, not the assertions), then send ``signum`` to the
    recorder; returns it ended."""
    from rclpy.executors import SingleThreadedExecutor

    recorder = start_recorder(tmp_path, '-p', 'flush_period_s:=0.2')
    node = None
    try:
        wait_for_line(recorder, 'recording to')
        node = make_sim_node(ros_context, 1.0, w0_m_s=30.0)
        wait_recorder_matched(recorder, [fq(n) for n in RECORDED_STREAMS])
        executor = SingleThreadedExecutor(context=ros_context)
        executor.add_node(node)
        csv_path = tmp_path / 'run' / 'flight.csv'

        def csv_rows() -> int:
            return csv_path.read_bytes().count(b'\n') - 1 if csv_path.exists() else 0
        end = time.monotonic() + 30.0
        while ((node.published[topics.ODOM_TOPIC] < 151 or csv_rows() < 100)
               and time.monotonic() < end):
            executor.spin_once(timeout_sec=0.02)
        os.kill(recorder.pid, signum)
        recorder.wait(timeout=20)
        executor.remove_node(node)
        executor.shutdown(timeout_sec=1.0)
    finally:
        reap(recorder)
        if node is not None:
            node.destroy_node()
    return recorder


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM])
def test_recorder_sigint_sigterm_mid_flight_finalize_every_file(tmp_path, ros_context, signum):
    recorder = _signal_mid_flight(tmp_path, ros_context, signum)
    assert recorder.returncode == 0
    run_dir = tmp_path / 'run'
    summary = json.loads((run_dir / 'summary.json').read_text())
    assert summary['stopped_by'] == 'shutdown'
    counts = _bag_counts(run_dir / 'bag')          # metadata.yaml and MCAP summary written
    rows = len(read_csv(run_dir / 'flight.csv')['t_s'])
    assert counts['/odom'][1] == rows == summary['samples_written'] >= 100


def test_recorder_sigkill_mid_flight_csv_parses_and_bag_recovers(tmp_path, ros_context):
    recorder = _signal_mid_flight(tmp_path, ros_context, signal.SIGKILL)
    assert recorder.returncode == -signal.SIGKILL
    csv_path = tmp_path / 'run' / 'flight.csv'
    run_dir = tmp_path / 'run'
    assert not (run_dir / 'summary.json').exists()
    assert not (run_dir / 'bag' / 'metadata.yaml').exists()

    # Rows up to the last flush (<= 0.2 s before the kill) parse, in time order from t = 0.
    columns = read_csv(csv_path)
    t = columns['t_s']
    assert len(t) >= 100                        # >= 1.0 s of the 1.5 s at 100 Hz
    assert t[0] == 0.0 and all(b > a for a, b in zip(t, t[1:]))

    report = recover(run_dir / 'bag')
    assert report.output == run_dir / 'bag_recovered'
    counts = _bag_counts(report.output)
    assert counts['/odom'][0] == 'nav_msgs/msg/Odometry'
    # The bag is flushed just before the CSV in the same timer callback: at least as many odom.
    assert counts['/odom'][1] >= len(t)
    assert report.messages['/odom'] == counts['/odom'][1]
    store = get_typestore(Stores.ROS2_JAZZY)
    with Reader(report.output) as reader:
        conns = [c for c in reader.connections if c.topic == '/odom']
        heights = [store.deserialize_cdr(raw, c.msgtype).pose.pose.position.z
                   for c, _t, raw in reader.messages(connections=conns)]
    assert heights[:len(t)] == columns['pos_z_enu_m']


def test_recorder_existing_run_folder_refused(tmp_path):
    existing = tmp_path / 'run'
    existing.mkdir()
    (existing / 'keep.txt').write_text('old results')
    proc = start_recorder(tmp_path, run_name='run')
    status, _out, err = _finish(proc)
    assert status == 2
    assert 'exists already' in err and str(existing) in err
    assert [p.name for p in existing.iterdir()] == ['keep.txt']


@pytest.mark.parametrize('where', ['under_a_file', 'proc'])
def test_recorder_unwritable_output_dir_refused(tmp_path, where):
    if where == 'under_a_file':
        blocker = tmp_path / 'not_a_dir'
        blocker.write_text('')
        output_dir = blocker / 'results'
    else:
        output_dir = Path('/proc/aerobee_results')   # not creatable, even by root
    proc = start_recorder(output_dir)
    status, _out, err = _finish(proc)
    assert status == 2
    assert 'output_dir' in err and str(output_dir) in err


@pytest.mark.parametrize('bad, named', [('flush_period_s:=2.0', 'flush_period_s'),
                                        ('queue_depth:=0', 'queue_depth'),
                                        ('impact_grace_s:=.nan', 'impact_grace_s'),
                                        ('output_dr:=/tmp/x', 'output_dr')])
def test_recorder_invalid_or_unknown_parameter_refused_naming_it(tmp_path, bad, named):
    recorder = start_recorder(tmp_path / 'out', '-p', bad)
    status, _out, err = _finish(recorder)
    assert status == 2
    assert 'refusing to start' in err and named in err
    if named == 'output_dr':
        assert 'did you mean output_dir?' in err
    assert not (tmp_path / 'out' / 'run').exists()     # nothing written


def test_paced_recorder_first_ack_waits_for_its_readers_match(tmp_path, ros_context):
    """A pacing recorder does not announce itself (its first ``pace`` acknowledgement is what
    lets a paced sim_node start) before its readers have matched: nothing in 1.5 s with no
    publisher, nothing in 1.5 s more with odom's writer alone (the other streams' writers not
    discovered yet), and the acknowledgement once every stream sim_node always publishes has
    a writer, before the recorder's 5 s fallback."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from std_msgs.msg import Header

    from aerobee_sim.interface import pacing
    from aerobee_sim.ros import qos
    recorder = start_recorder(tmp_path, '-p', 'pace:=true')
    node = rclpy.create_node('pace_listener', context=ros_context)
    executor = SingleThreadedExecutor(context=ros_context)
    acks = []
    try:
        wait_for_line(recorder, 'recording to')
        node.create_subscription(Header, pacing.PACE_TOPIC, acks.append, qos.subscriber_qos('pace'))
        executor.add_node(node)

        def spin_for(seconds):
            end = time.monotonic() + seconds
            while time.monotonic() < end and not acks:
                executor.spin_once(timeout_sec=0.05)
        deadline = time.monotonic() + 10.0
        while node.count_publishers(pacing.PACE_TOPIC) == 0:   # the pace writer is discovered
            assert time.monotonic() < deadline
            executor.spin_once(timeout_sec=0.05)
        spin_for(1.5)                                         # three heartbeats' time
        assert acks == []
        specs = {spec.name: spec for spec in topics.PUBLISHED}
        odom = specs.pop(topics.ODOM_TOPIC)
        node.create_publisher(odom.msg_type(), odom.name, qos.publisher_qos(odom.qos))
        spin_for(1.5)
        assert acks == []
        t_rest = time.monotonic()
        for spec in specs.values():
            if spec.name not in (topics.CLOCK_TOPIC, topics.TF_TOPIC):
                node.create_publisher(spec.msg_type(), spec.name, qos.publisher_qos(spec.qos))
        spin_for(10.0)
        assert acks and acks[0].stamp.sec == 0 and acks[0].stamp.nanosec == 0
        assert time.monotonic() - t_rest < 3.0      # matched, not the 5 s fallback
    finally:
        executor.shutdown(timeout_sec=1.0)
        node.destroy_node()
        recorder.send_signal(signal.SIGINT)
        _status, _out, err = _finish(recorder)
    assert 'pacing without a match' not in err


def test_recorder_air_data_at_10_hz_rows_hold_the_latest_air_instant(tmp_path, ros_context):
    """air_data_rate_hz 10 beside the 100 Hz odom: every odom sample still has its row, each
    holding the air data of the latest 0.1 s instant at or before it (air_data_t_s); within a row
    the air columns are of one instant (q = 0.5 rho (Mach a)^2 in every row, the stand-in's
    closed form), and at the fresh rows (air_data_t_s == t_s) q = 0.5 rho V^2 with the odom's own
    ground speed (still air); no join mismatch."""
    run_dir, summary, published = _record_flight(
        tmp_path, ros_context, 0.0, w0_m_s=G_M_S2, u0_m_s=1.0, step_cost_s=100e-6,
        recorder_args=('-p', 'pace:=true'),
        extra_params=[('pace_subscribers', 1), ('air_data_rate_hz', 10.0)])
    columns = read_csv(run_dir / 'flight.csv')
    t = columns['t_s']
    assert len(t) == published[topics.ODOM_TOPIC] == summary['samples_written']
    assert published[topics.DYNAMIC_PRESSURE_TOPIC] < published[topics.ODOM_TOPIC] / 5
    fresh = 0
    for i, t_s in enumerate(t):
        air_t = columns['air_data_t_s'][i]
        # the latest 0.1 s instant at or before t_s (the final instant carries every stream)
        assert air_t <= t_s and (t_s - air_t < 0.1 - 1e-9 or i == len(t) - 1)
        assert abs(air_t * 10.0 - round(air_t * 10.0)) < 1e-6 or air_t == t[-1]
        rho, qbar = columns['density_kg_m3'][i], columns['dynamic_pressure_pa'][i]
        speed = columns['mach_1'][i] * 340.3
        assert math.isclose(qbar, 0.5 * rho * speed * speed, rel_tol=1e-9)
        if air_t == t_s:
            fresh += 1
            v2 = sum(columns[k][i] ** 2 for k in ('vel_x_flu_m_s', 'vel_y_flu_m_s',
                                                    'vel_z_flu_m_s'))
            assert math.isclose(qbar, 0.5 * rho * v2, rel_tol=1e-9, abs_tol=1e-12)
    assert fresh == published[topics.DYNAMIC_PRESSURE_TOPIC]
    assert sum(summary['join_mismatches'].values()) == 0
    assert summary['separated_stages'] == {}

"""Several rockets in one graph: namespaced frames, one /clock source, each recorder its own rocket.

The real sim_nodes (in-process) drive ``BallisticSim`` (test_recorder_support), a vacuum flight
whose apogee w0^2 / (2 g) is known in closed form, so each bag is told apart by its apogee; the
real recorders run as subprocesses under ``-r __ns:=/rocketN``.
"""
from __future__ import annotations

import json
import signal
import subprocess
import time

import pytest

from test_recorder_support import (G_M_S2, PYTHON, REPO, RECORDED_STREAMS, make_sim_node,
                                   start_recorder, wait_for_line, wait_recorder_matched)

pytest.importorskip('rclpy')
from rosbags.rosbag2 import Reader  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402

from aerobee_sim.interface import topics  # noqa: E402
from aerobee_sim.interface import health  # noqa: E402
from aerobee_sim.interface.recorder_join import ClockWatch  # noqa: E402
from aerobee_sim.ros.sim_publisher import HAVE_TF2_MSGS  # noqa: E402

pytestmark = pytest.mark.ros

#: Two rockets told apart by their launch speed: apogee w0^2 / 2g = 30.6 m and 19.6 m.
W0 = {'/rocket1': 24.5, '/rocket2': 19.6133}


def fq(name: str, namespace: str) -> str:
    return name if name.startswith('/') else f'{namespace}/{name}'


# --- no DDS ---------------------------------------------------------------------------------------
def test_frame_prefix_from_namespace_and_its_checks():
    assert topics.frame_prefix('auto', '/rocket1') == 'rocket1/'
    assert topics.frame_prefix('auto', '/a/b') == 'a/b/'
    assert topics.frame_prefix('auto', '/') == ''          # one rocket: odom, base_link as ever
    assert topics.frame_prefix('', '/rocket1') == ''
    assert topics.frame_prefix('r1/', '/rocket1') == 'r1/'
    assert topics.frame_id('rocket1/', 'odom') == 'rocket1/odom'
    for bad in ('/rocket1/', 'rocket1', 'rocket 1/', 'a//'):
        assert topics.frame_prefix_problem(bad) is not None
    for good in ('auto', '', 'rocket1/', 'a/b/'):
        assert topics.frame_prefix_problem(good) is None


def test_frame_prefix_and_clock_conflict_validated_naming_the_parameter():
    from aerobee_sim.interface import params
    for name, value in (('frame_prefix', 'rocket1'), ('clock_conflict', 'ignore')):
        with pytest.raises(params.ParameterError) as err:
            params.validate({name: value})
        assert err.value.name == name


def test_clock_watch_counts_backward_steps_and_the_largest():
    """Two sources interleaved (the 78 68 78 68 of two rockets' sim times): every step from the
    one ahead to the one behind goes back by their offset."""
    watch = ClockWatch()
    ahead, behind = 78_000_000_000, 68_000_000_000
    for k in range(5):
        watch.tick(ahead + k * 10_000_000)
        watch.tick(behind + k * 10_000_000)
    assert watch.backward_steps == 5
    assert watch.largest_step_back_ns == ahead - behind
    assert watch.as_dict()['largest_step_back_s'] == pytest.approx(10.0, abs=1e-9)
    assert watch.as_dict()['single_source'] is False
    one = ClockWatch()
    for k in range(100):
        one.tick(k * 10_000_000)
        one.tick(k * 10_000_000)        # a repeated time is no step back
    assert not one.publishers(1, ['/rocket1/sim_node'])     # one publisher: nothing to warn
    assert one.publishers(2, ['/other'])                    # a second: warn, once
    assert not one.publishers(2)
    assert one.backward_steps == 0
    assert one.as_dict() == {'publishers_max': 2,
                             'publisher_nodes': ['/other', '/rocket1/sim_node'],
                             'backward_steps': 0, 'largest_step_back_s': 0.0,
                             'single_source': False}


# --- frames of a namespaced sim_node and viz_node ------------------------------------------------
def test_namespaced_sim_node_checks_command_frames_against_its_prefixed_frames(harness,
                                                                               fake_factory):
    """Under /rocket1 the wind must be in rocket1/odom and a disturbance in rocket1/base_link:
    the unprefixed ids of a lone rocket are another rocket's frames here, and refused."""
    from geometry_msgs.msg import Vector3Stamped, WrenchStamped  # noqa: PLC0415
    from rclpy.parameter import Parameter  # noqa: PLC0415

    from aerobee_sim.ros import qos  # noqa: PLC0415
    from aerobee_sim.ros.sim_node import SimNode  # noqa: PLC0415
    factory = fake_factory()
    node = SimNode(simulator_factory=factory, context=harness.context, namespace='/rocket1',
                   parameter_overrides=[Parameter('auto_launch', value=False)])
    harness._add(node)  # noqa: SLF001 - the harness spins it with its probe
    sim = factory.made[0]
    wind_pub = harness.probe.create_publisher(Vector3Stamped, '/rocket1/wind', qos.COMMAND_QOS)
    wrench_pub = harness.probe.create_publisher(WrenchStamped, '/rocket1/disturbance',
                                                qos.COMMAND_QOS)
    assert harness.spin_until(lambda: wind_pub.get_subscription_count() > 0
                              and wrench_pub.get_subscription_count() > 0)
    wind, wrench = Vector3Stamped(), WrenchStamped()
    wind.vector.x = 5.0
    wrench.wrench.force.x = 10.0
    wind.header.frame_id, wrench.header.frame_id = 'odom', 'base_link'
    wind_pub.publish(wind)
    wrench_pub.publish(wrench)
    assert harness.spin_until(lambda: node.rejected_commands == 2, 5.0)
    assert "is not the" in node.last_rejection and "'rocket1/" in node.last_rejection
    assert sim.winds == [] and sim.disturbances == []
    wind.header.frame_id, wrench.header.frame_id = 'rocket1/odom', 'rocket1/base_link'
    wind_pub.publish(wind)
    wrench_pub.publish(wrench)
    assert harness.spin_until(lambda: sim.winds and sim.disturbances, 5.0)
    assert sim.winds == [(0.0, 5.0, 0.0)]                       # ENU east -> NED east
    assert node.rejected_commands == 2
    assert node.frame_prefix == 'rocket1/' and node.imu_frame_id == 'rocket1/base_link'


def test_namespaced_viz_node_prefixes_its_tf_frames_not_the_urdf_links(ros_context):
    """viz_node under /rocket1: earth (the rockets' common root) -> rocket1/odom and
    rocket1/airframe -> rocket1/<part> on /tf_static; the URDF keeps its links unprefixed
    (robot_state_publisher's convention), markers are in rocket1/odom."""
    import xml.etree.ElementTree as ET  # noqa: PLC0415

    pytest.importorskip('visualization_msgs.msg')
    from rclpy.executors import SingleThreadedExecutor  # noqa: PLC0415
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy  # noqa: PLC0415
    from std_msgs.msg import String  # noqa: PLC0415

    from aerobee_sim.ros.viz_node import VizNode  # noqa: PLC0415
    rclpy = pytest.importorskip('rclpy')
    if not HAVE_TF2_MSGS:
        pytest.skip('tf2_msgs is not importable')
    from tf2_msgs.msg import TFMessage  # noqa: PLC0415
    viz = VizNode(context=ros_context, namespace='/rocket1')
    probe = rclpy.create_node('probe', context=ros_context)
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    got = {'tf_static': [], 'description': []}
    probe.create_subscription(TFMessage, '/tf_static', got['tf_static'].append, latched)
    probe.create_subscription(String, '/rocket1/robot_description',
                              lambda m: got['description'].append(m.data), latched)
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(viz)
    executor.add_node(probe)
    try:
        end = time.monotonic() + 10.0
        while time.monotonic() < end and not (got['tf_static'] and got['description']):
            executor.spin_once(timeout_sec=0.05)
        pairs = {(t.header.frame_id, t.child_frame_id) for t in got['tf_static'][-1].transforms}
        links = {link.get('name') for link in ET.fromstring(got['description'][-1])
                 .findall('link')}
        assert ('earth', 'rocket1/odom') in pairs
        parts = {child for parent, child in pairs if parent == 'rocket1/airframe'}
        assert parts and all(child.startswith('rocket1/') for child in parts)
        assert {child[len('rocket1/'):] for child in parts} | {'base_link', 'airframe'} == links
        assert viz.markers.frame == 'rocket1/odom'
    finally:
        executor.shutdown(timeout_sec=1.0)
        probe.destroy_node()
        viz.destroy_node()


# --- helpers --------------------------------------------------------------------------------------
def _spin(context, nodes, until, timeout_s: float = 60.0) -> None:
    from rclpy.executors import SingleThreadedExecutor  # noqa: PLC0415
    executor = SingleThreadedExecutor(context=context)
    for node in nodes:
        executor.add_node(node)
    deadline = time.monotonic() + timeout_s
    try:
        while not until():
            assert time.monotonic() < deadline, 'did not finish in time'
            executor.spin_once(timeout_sec=0.02)
    finally:
        for node in nodes:
            executor.remove_node(node)
        executor.shutdown(timeout_sec=1.0)


def _finish(proc: subprocess.Popen, timeout_s: float = 30.0) -> str:
    try:
        _out, err = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        _out, err = proc.communicate()
        raise AssertionError(f'recorder did not stop by itself: {err[-2000:]}') from None
    assert proc.returncode == 0, err[-2000:]
    return err


def _bag_messages(bag_dir) -> dict[str, list]:
    store = get_typestore(Stores.ROS2_JAZZY)
    out: dict[str, list] = {}
    with Reader(bag_dir) as reader:
        for conn, _t, raw in reader.messages():
            out.setdefault(conn.topic, []).append(store.deserialize_cdr(raw, conn.msgtype))
    return out


_FLIGHT = (('publish_rate_hz', 50.0), ('physics_rate_hz', 500.0))


# --- two rockets, one /clock ----------------------------------------------------------------------
def test_two_namespaced_rockets_each_recorder_records_its_own_with_prefixed_frames(tmp_path,
                                                                                  ros_context):
    """rocket1 publishes /clock, rocket2 does not: each bag holds its own rocket's streams (its
    apogee), under its namespace, with frames rocketN/odom and rocketN/base_link, and /clock
    with one publisher and no step back."""
    recorders, nodes = {}, {}
    try:
        for ns in W0:
            recorders[ns] = start_recorder(tmp_path / ns.strip('/'), '-p', 'impact_grace_s:=5.0',
                                           '-r', f'__ns:={ns}')
        for ns, proc in recorders.items():
            wait_for_line(proc, 'recording to')
        for ns in W0:
            nodes[ns] = make_sim_node(ros_context, 2.0, namespace=ns, w0_m_s=W0[ns], u0_m_s=1.0,
                                      extra_params=_FLIGHT + (
                                          ('publish_clock', ns == '/rocket1'),))
        for ns, proc in recorders.items():
            wait_recorder_matched(proc, [fq(n, ns) for n in RECORDED_STREAMS])
        _spin(ros_context, list(nodes.values()),
              until=lambda: all(p.poll() is not None for p in recorders.values()))
        published = {ns: dict(node.published) for ns, node in nodes.items()}
        frames = {ns: (node.world_frame_id, node.body_frame_id) for ns, node in nodes.items()}
    finally:
        for node in nodes.values():
            node.destroy_node()
        for proc in recorders.values():
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    assert frames == {'/rocket1': ('rocket1/odom', 'rocket1/base_link'),
                      '/rocket2': ('rocket2/odom', 'rocket2/base_link')}
    assert topics.CLOCK_TOPIC in published['/rocket1']
    assert topics.CLOCK_TOPIC not in published['/rocket2']
    for ns, proc in recorders.items():
        err = _finish(proc)
        run_dir = tmp_path / ns.strip('/') / 'run'
        summary = json.loads((run_dir / 'summary.json').read_text())
        other = next(o for o in W0 if o != ns)
        messages = _bag_messages(run_dir / 'bag')
        # Its own namespace only (/clock and /tf are absolute, shared by the graph).
        assert all(t.startswith(ns + '/') or t in (topics.CLOCK_TOPIC, topics.TF_TOPIC)
                   for t in messages), sorted(messages)
        assert not any(t.startswith(other + '/') for t in messages)
        odom = messages[f'{ns}/odom']
        prefix = ns.strip('/') + '/'
        assert {m.header.frame_id for m in odom} == {prefix + 'odom'}
        assert {m.child_frame_id for m in odom} == {prefix + 'base_link'}
        assert {m.header.frame_id for m in messages[f'{ns}/imu']} == {prefix + 'base_link'}
        assert {m.header.frame_id for m in messages[f'{ns}/air/wind']} == {prefix + 'odom'}
        # Its own rocket's flight: the apogee of its launch speed, sampled at 50 Hz (within
        # g dt^2 / 8 = 0.5 mm of the peak).
        apogee = max(m.pose.pose.position.z for m in odom)
        assert apogee == pytest.approx(W0[ns] ** 2 / (2 * G_M_S2), abs=1e-3)
        if HAVE_TF2_MSGS and f'{ns}/odom' in messages and topics.TF_TOPIC in messages:
            pairs = {(t.header.frame_id, t.child_frame_id)
                     for m in messages[topics.TF_TOPIC] for t in m.transforms}
            # /tf is shared: both rockets' transforms, each under its own prefix.
            assert (prefix + 'odom', prefix + 'base_link') in pairs
            assert ('odom', 'base_link') not in pairs
        # One /clock source (rocket1's, recorded by both): time never went back.
        clock = summary['clock']
        assert clock['publishers_max'] == 1, err[-2000:]
        assert clock['publisher_nodes'] == ['/rocket1/sim_node']
        assert clock['backward_steps'] == 0 and clock['single_source'] is True
        stamps = [m.clock.sec * 10 ** 9 + m.clock.nanosec for m in messages[topics.CLOCK_TOPIC]]
        assert stamps == sorted(stamps) and len(stamps) > 100


# --- two /clock sources ---------------------------------------------------------------------------
def test_second_sim_node_publishing_clock_yields_naming_the_first(ros_context):
    """clock_conflict stop_publishing (the default): the sim_node that finds /clock already
    published stops publishing it, ERROR on /diagnostics naming the other node, and its flight
    goes on; the first keeps publishing: one source."""
    first = make_sim_node(ros_context, 0.0, namespace='/rocket1', w0_m_s=5.0,
                          extra_params=(('wait_for_subscribers', 0),))
    second = make_sim_node(ros_context, 0.0, namespace='/rocket2', w0_m_s=5.0,
                           extra_params=(('wait_for_subscribers', 0),))
    try:
        def handled() -> bool:
            return bool(second.clock_conflict) and second._halted  # noqa: SLF001
        # Same participant: the graph shows the first's publisher at once, so the second
        # yields at start; spin through a flight and a diagnostics period anyway.
        end = time.monotonic() + 1.5
        _spin(ros_context, [first, second],
              until=lambda: handled() and first._halted and time.monotonic() > end)  # noqa: SLF001
        assert '/rocket1/sim_node' in second.clock_conflict
        assert second.streams.pub_clock is None
        status = second.diagnostic_status()
        assert status.level == bytes([health.ERROR]) and '/rocket1/sim_node' in status.message
        assert not first.clock_conflict and first.streams.pub_clock is not None
        assert first.count_publishers(topics.CLOCK_TOPIC) == 1
        assert second.flight_phase() == 'impact'        # the flight itself went on
    finally:
        second.destroy_node()
        first.destroy_node()


def _clock_intruder(context, name: str = 'clock_intruder'):
    from rclpy.node import Node  # noqa: PLC0415
    from rosgraph_msgs.msg import Clock  # noqa: PLC0415

    from aerobee_sim.ros.qos import publisher_qos  # noqa: PLC0415
    node = Node(name, context=context)
    return node, node.create_publisher(Clock, topics.CLOCK_TOPIC, publisher_qos('clock')), Clock


def test_recorder_flags_a_second_clock_publisher_and_time_going_back(tmp_path, ros_context):
    """A foreign /clock source (as a bag player's) joins mid-flight at 1000 s: the recorder counts
    two publishers, names both, and counts the steps back to rocket1's time (about 1000 s); the
    sim_node stops publishing /clock at its next check (after one more tick of /clock) with ERROR
    naming the intruder, and flies on to impact."""
    ns = '/rocket1'
    recorder = start_recorder(tmp_path, '-p', 'impact_grace_s:=5.0', '-r', f'__ns:={ns}')
    node = intruder = None
    try:
        wait_for_line(recorder, 'recording to')
        node = make_sim_node(ros_context, 1.0, namespace=ns, w0_m_s=12.0,
                             extra_params=_FLIGHT)
        lines = wait_recorder_matched(recorder, [fq(n, ns) for n in RECORDED_STREAMS])
        _spin(ros_context, [node], until=lambda: node.simulator.t_s > 0.5)
        intruder, pub, Clock = _clock_intruder(ros_context)
        deadline = time.monotonic() + 20.0
        while not any('/clock has 2 publishers' in line for line in lines):
            assert time.monotonic() < deadline, ''.join(lines)[-2000:]
            lines.append(recorder.stderr.readline())
        msg = Clock()
        for k in range(5):
            msg.clock.sec, msg.clock.nanosec = 1000, k * 1_000_000
            pub.publish(msg)
        _spin(ros_context, [node, intruder], until=lambda: recorder.poll() is not None)
        conflict = node.clock_conflict
        phase = node.flight_phase()
    finally:
        for n in (node, intruder):
            if n is not None:
                n.destroy_node()
        if recorder.poll() is None:
            recorder.kill()
            recorder.wait()
    assert '/clock_intruder' in conflict
    assert phase == 'impact'
    err = _finish(recorder)
    clock = json.loads((tmp_path / 'run' / 'summary.json').read_text())['clock']
    assert clock['publishers_max'] == 2
    assert clock['publisher_nodes'] == ['/clock_intruder', '/rocket1/sim_node']
    assert clock['single_source'] is False
    # From 1000 s back to rocket1's time, which is at most its 2 w0 / g = 2.45 s of flight.
    assert clock['backward_steps'] >= 1
    assert 1000.0 - 2 * 12.0 / G_M_S2 - 0.1 <= clock['largest_step_back_s'] <= 1000.0
    assert '/clock went backwards' in err


def test_clock_conflict_stop_exits_2_naming_the_other_publisher(ros_context):
    """clock_conflict stop: the sim_node executable ends with exit status 2 and a line naming the
    other /clock publisher (at start if the graph shows it already, else at the next check)."""
    intruder, pub, Clock = _clock_intruder(ros_context)
    proc = subprocess.Popen(
        [PYTHON, '-m', 'aerobee_sim.ros.sim_node', '--ros-args', '-p', 'clock_conflict:=stop',
         '-p', 'real_time_factor:=1.0'],
        cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        from rclpy.executors import SingleThreadedExecutor  # noqa: PLC0415
        executor = SingleThreadedExecutor(context=ros_context)
        executor.add_node(intruder)
        deadline = time.monotonic() + 60.0
        msg = Clock()
        while proc.poll() is None:
            assert time.monotonic() < deadline, 'sim_node did not stop'
            pub.publish(msg)
            executor.spin_once(timeout_sec=0.05)
        executor.shutdown(timeout_sec=1.0)
        _out, err = proc.communicate(timeout=10.0)
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGKILL)
            proc.wait()
        intruder.destroy_node()
    assert proc.returncode == 2, err[-2000:]
    assert '/clock_intruder' in err and 'clock_conflict' in err
    assert 'Traceback' not in err

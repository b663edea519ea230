"""sim_node's loop always answers: at the corners of the allowed rates and real-time factors a
service is answered within 0.5 s and SIGINT / SIGTERM end the process promptly; a pacer that dies
(SIGKILL) is dropped and the flight reaches its impact; a parameter set when not in flight never
ignites a flight by itself. Launch-free; the scheduler itself is tested without DDS in
test/test_realtime.py.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import rclpy
from rclpy.parameter import Parameter
from std_msgs.msg import String
from std_srvs.srv import SetBool, Trigger

from aerobee_sim.interface import topics
from aerobee_sim.ros import qos

pytestmark = pytest.mark.ros

ROOT = Path(__file__).resolve().parents[2]
ANSWER_S = 0.5           # the longest a service may wait for the loop
EXIT_S = 3.0             # SIGINT to exit: one answer plus the node's and rclpy's teardown


def _call_timed(harness, srv_type, name, request, timeout_s=5.0):
    """(response, seconds from the request to its answer) through the harness' probe."""
    client = harness.probe.create_client(srv_type, name)
    assert harness.spin_until(client.service_is_ready, 30.0), f'service {name} not ready'
    start = time.monotonic()
    future = client.call_async(request)
    assert harness.spin_until(future.done, timeout_s), f'service {name} did not answer'
    elapsed = time.monotonic() - start
    harness.probe.destroy_client(client)
    return future.result(), elapsed


@pytest.mark.parametrize('signum, settings', [
    (signal.SIGINT, {'real_time_factor': 1000.0, 'physics_rate_hz': 100000.0,
                     'publish_rate_hz': 10000.0}),
    (signal.SIGTERM, {'real_time_factor': 1000.0, 'max_catch_up_s': 10.0}),
    (signal.SIGINT, {'real_time_factor': 0.0, 'physics_rate_hz': 100000.0,
                     'publish_rate_hz': 0.1}),
], ids=['rtf1000-100kHz-10kHz', 'rtf1000-catch_up10', 'rtf0-100kHz-0.1Hz'])
def test_sim_node_at_extreme_settings_answers_services_and_signals(harness, signum, settings):
    """The real sim_node executable (real core) at a corner of the parameter ranges: where one
    timer tick once ran the whole flight (and ignored signals for minutes), every tick now does
    a bounded amount of work."""
    args = [f'{name}:={value!r}' for name, value in settings.items()]
    proc = subprocess.Popen(
        [sys.executable, '-m', 'aerobee_sim.ros.sim_node', '--ros-args',
         *[item for arg in args for item in ('-p', arg)]],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=dict(os.environ))
    try:
        # Discovery first (not timed), then the answers while the flight runs.
        client = harness.probe.create_client(SetBool, 'pause')
        assert harness.spin_until(client.service_is_ready, 30.0), 'sim_node never came up'
        harness.probe.destroy_client(client)
        harness.spin_for(0.5)
        for pause in (True, False, True, False):
            response, elapsed = _call_timed(harness, SetBool, 'pause', SetBool.Request(data=pause))
            assert response.success and elapsed < ANSWER_S, (pause, elapsed)
        assert proc.poll() is None
        start = time.monotonic()
        proc.send_signal(signum)
        proc.wait(timeout=20.0)
        took = time.monotonic() - start
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        err = proc.stderr.read()
        proc.stdout.close()
        proc.stderr.close()
    assert proc.returncode == 0, err[-2000:]
    assert took < EXIT_S, (took, err[-2000:])
    assert 'Traceback' not in err


def _fly_and_kill_the_pacer(tmp_dir: str) -> None:
    """The body of the test below, run in a process of its own (see there)."""
    from rclpy.executors import SingleThreadedExecutor

    from aerobee_sim.interface import health
    from test_recorder_support import make_sim_node, reap, start_recorder, wait_for_line
    context = rclpy.context.Context()
    rclpy.init(context=context)
    recorder = start_recorder(Path(tmp_dir), '-p', 'pace:=true')
    node = None
    executor = SingleThreadedExecutor(context=context)
    try:
        wait_for_line(recorder, 'recording to')
        # Impact at 2 w0 / g = 6 s of sim time, 3 s of wall time at factor 2.
        node = make_sim_node(context, 2.0, w0_m_s=29.42,
                             extra_params=[('pace_subscribers', 1), ('pace_timeout_s', 1.5)])
        executor.add_node(node)
        deadline = time.monotonic() + 30.0
        while node.simulator.t_s < 1.0:
            assert time.monotonic() < deadline, f'never started: {node.flight_phase()}'
            executor.spin_once(timeout_sec=0.02)
        assert node.stepper.pace.pacers == 1 and node.stepper.pace.lost == []
        recorder.send_signal(signal.SIGKILL)
        recorder.wait(timeout=10.0)
        t_kill = node.simulator.t_s
        deadline = time.monotonic() + 20.0
        while not node._halted:  # noqa: SLF001 - sim_node's own "stepping stopped" flag
            assert time.monotonic() < deadline, f'stuck at t = {node.simulator.t_s}: ' \
                                                f'{node.flight_phase()}'
            executor.spin_once(timeout_sec=0.02)
        assert node.simulator.finished and node.simulator.t_s > t_kill
        status = node.diagnostic_status()
        values = {kv.key: kv.value for kv in status.values}
        assert status.level == bytes([health.WARN]) and 'dropped' in status.message
        assert values['pacers'] == '0' and values['pacers_lost'] != ''
    finally:
        reap(recorder)
        if node is not None:
            executor.remove_node(node)
            node.destroy_node()
        executor.shutdown(timeout_sec=1.0)
        rclpy.try_shutdown(context=context)


def test_sim_node_runs_on_to_impact_when_its_pacing_recorder_is_killed(tmp_path):
    """pace_subscribers 1 with a pacing recorder: SIGKILL the recorder mid-flight; after
    pace_timeout_s the node drops it, says so (WARN on /diagnostics, the lost pacer named) and
    flies on to the impact.

    In a process of its own, under a time limit: with Fast DDS's shared-memory transport a reader
    killed by SIGKILL may leave its port's interprocess lock held, and a publish() to it then
    blocks for good (seen once in a full run of this suite); that must fail this test, not hang
    the suite."""
    code = ('import sys; sys.path.insert(0, sys.argv[1]); import test_sim_node_realtime as t; '
            't._fly_and_kill_the_pacer(sys.argv[2])')
    try:
        proc = subprocess.run([sys.executable, '-c', code, str(Path(__file__).parent),
                               str(tmp_path)], cwd=ROOT, capture_output=True, text=True,
                              timeout=90.0, env=dict(os.environ))
    except subprocess.TimeoutExpired as err:
        raise AssertionError('sim_node blocked after its pacer was killed: '
                             f'{(err.stderr or b"")[-2000:]!r}') from None
    assert proc.returncode == 0, proc.stderr[-3000:]


def test_sim_node_parameter_set_when_not_in_flight_never_ignites(harness, fake_factory):
    """After impact (auto_launch true) a scenario parameter rebuilds the simulator on the tower:
    no liftoff until the launch service; auto_launch may then be changed (not in flight). Before
    launch, setting auto_launch true does not ignite either; reset then does."""
    factory = fake_factory()
    node = harness.sim_node(factory, real_time_factor=0.0)
    events = harness.collect(topics.EVENTS_TOPIC, String, qos.subscriber_qos('events'))
    assert harness.spin_until(lambda: node._halted, 20.0)
    assert harness.spin_until(lambda: sum('impact' in m.data for m in events) == 1, 5.0)
    assert node.set_parameters([Parameter('elevation_deg', value=80.0)])[0].successful
    rebuilt = factory.made[-1]
    assert len(factory.made) == 2 and node.simulator is rebuilt
    harness.spin_for(0.5)
    assert not rebuilt.launched and rebuilt.t_s > 0.0 and not node.in_flight()
    assert sum('liftoff' in m.data for m in events) == 1
    assert node.set_parameters([Parameter('auto_launch', value=False)])[0].successful
    assert node.set_parameters([Parameter('auto_launch', value=True)])[0].successful
    harness.spin_for(0.3)
    assert not factory.made[-1].launched and not node.in_flight()
    assert harness.call(Trigger, 'reset', Trigger.Request()).success     # auto_launch: ignites
    assert factory.made[-1].launched and node.in_flight()
    assert harness.spin_until(lambda: sum('liftoff' in m.data for m in events) == 2, 5.0)

"""recorder_node records every falling body: the recovery flight (two stages, payload under its
canopies) of the real core, flown by the real sim_node (in-process), recorded by the real recorder
(subprocess) pacing it.

Checked against what the flight itself must satisfy, not against earlier output: the payload's
odom starts at its separation and ends at its landing, in the bag as sim_node counted it; the
summary's payload impact is the landing event's point (range = hypot(north, east), the bearing
its atan2) and its descent speed under the main canopy is a few m/s; the recording ends at the
payload's landing, after the sustainer's.
"""
from __future__ import annotations

import json
import math
import time

import pytest

from test_recorder_support import reap, start_recorder, wait_for_line

pytest.importorskip('rclpy')
from rosbags.rosbag2 import Reader  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402

from aerobee_sim.interface import topics  # noqa: E402

# A whole 6-DOF flight to the payload's landing: about a minute of wall time.
pytestmark = [pytest.mark.ros, pytest.mark.slow]

RECOVERY = 'aerobee150a_two_stage_recovery.yaml'


def test_recovery_flight_recorded_to_the_payload_landing(tmp_path, ros_context, real_factory):
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from aerobee_sim.ros.sim_node import SimNode
    # Fast: physics 200 Hz, every stream at 10 Hz (the pacing window is then 50 samples = 5 s
    # of sim time), as fast as the recorder takes it (rtf 0, paced: nothing can be lost).
    recorder = start_recorder(tmp_path, '-p', 'pace:=true', '-p', 'impact_grace_s:=10.0')
    node = None
    try:
        wait_for_line(recorder, 'recording to')
        params = dict(scenario=RECOVERY, real_time_factor=0.0, physics_rate_hz=200.0,
                      imu_rate_hz=10.0, air_data_rate_hz=10.0, navsat_rate_hz=1.0,
                      publish_rate_hz=10.0, pace_subscribers=1, publish_clock=False)
        node = SimNode(simulator_factory=real_factory, context=ros_context,
                       parameter_overrides=[Parameter(k, value=v) for k, v in params.items()])
        executor = SingleThreadedExecutor(context=ros_context)
        executor.add_node(node)
        deadline = time.monotonic() + 240.0
        while recorder.poll() is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.02)
        published = dict(node.published)
        executor.remove_node(node)
        executor.shutdown(timeout_sec=1.0)
        assert recorder.poll() is not None, 'the recorder did not stop by itself'
        err = recorder.stderr.read()
        assert recorder.returncode == 0, err[-3000:]
    finally:
        reap(recorder)
        if node is not None:
            node.destroy_node()
    run_dir = tmp_path / 'run'
    summary = json.loads((run_dir / 'summary.json').read_text())
    events = {e['event']: e for e in summary['events']}

    # The recording ends at the flight's final event, the payload's landing after the sustainer's.
    assert summary['stopped_by'] == 'payload_impact'
    assert summary['events'][-1]['event'] == 'payload_impact'
    assert events['payload_impact']['t_s'] > events['impact']['t_s']
    assert summary['messages_dropped'] == 0

    # The bag holds each body's odom, every message sim_node published on it, from its
    # separation to its landing.
    store = get_typestore(Stores.ROS2_JAZZY)
    stamps: dict[str, list[float]] = {}
    with Reader(run_dir / 'bag') as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        conns = [c for c in reader.connections if c.topic in ('/payload/odom', '/booster/odom')]
        for c, _t, raw in reader.messages(connections=conns):
            h = store.deserialize_cdr(raw, c.msgtype).header.stamp
            stamps.setdefault(c.topic, []).append(h.sec + h.nanosec * 1e-9)
    for body, sep in (('payload', 'payload_separation'), ('booster', 'booster_separation')):
        topic = topics.body_odom_topic(body)
        assert counts[f'/{topic}'] == published[topic] == summary['topics'][topic]['received']
        t = stamps[f'/{topic}']
        assert all(b > a for a, b in zip(t, t[1:]))
        assert t[0] == pytest.approx(events[sep]['t_s'], abs=1e-6)
        assert t[-1] == pytest.approx(events[f'{body}_impact']['t_s'], abs=1e-6)
        entry = summary['separated_stages'][body]
        assert entry['separation_t_s'] == events[sep]['t_s']
        assert entry['odom']['samples'] == len(t)
    # The payload descends long after the sustainer landed: its odom goes on past the impact.
    assert stamps['/payload/odom'][-1] - events['impact']['t_s'] > 10.0

    # summary.json: the payload's impact where its landing event puts it, with the core
    # summary's keys; under the main canopy it lands at a few m/s, far slower than the sustainer.
    impact = summary['separated_stages']['payload']['impact']
    north, east, _down = events['payload_impact']['published_by_sim']['position_ned_m']
    assert impact['t_s'] == events['payload_impact']['t_s']
    assert impact['range_m'] == pytest.approx(math.hypot(north, east), rel=1e-12)
    assert impact['bearing_deg'] == pytest.approx(math.degrees(math.atan2(east, north)) % 360.0)
    assert set(impact) >= {'t_s', 'range_m', 'north_m', 'east_m', 'bearing_deg', 'latitude_deg',
                           'longitude_deg', 'speed_m_s'}
    assert 1.0 < impact['speed_m_s'] < 30.0
    assert impact['speed_m_s'] < 0.2 * events['impact']['published_by_sim']['speed_m_s']
    # The vehicle's own impact (the spent sustainer) stays the summary's 'impact'.
    assert summary['impact']['t_s'] == events['impact']['t_s']

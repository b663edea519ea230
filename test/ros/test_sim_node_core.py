"""sim_node driving the real core Simulator: IMU on the tower, spin command, agreement with the
headless batch flight at real_time_factor 0, and publish rates at real_time_factor 1.

Until config/aero/<vehicle>.npz is built, the core runs on the stand-in aero table of
test/ros/conftest.py (node and batch use the same table, so the comparison stays meaningful).
"""
import json
import math
import time

import pytest

from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu
from std_msgs.msg import Float64, String
from std_srvs.srv import Trigger

from aerobee_sim.interface import topics
from aerobee_sim.ros import qos

pytestmark = pytest.mark.ros

G0 = 9.80665
DEG = math.pi / 180.0


def test_sim_node_core_tower_imu_reads_plus_g_along_rocket_axis(harness, real_factory):
    node = harness.sim_node(real_factory, auto_launch=False, real_time_factor=0.0,
                            initial_spin_rad_s=0.0)
    imu = harness.collect(topics.IMU_TOPIC, Imu, qos.subscriber_qos('sensor', 100))
    assert harness.spin_until(lambda: node.streams.pub_imu.get_subscription_count() > 0)
    assert harness.spin_until(lambda: len(imu) >= 5, 10.0)
    a = imu[-1].linear_acceleration
    # At rest on an 88 deg tower the accelerometer reads the rail's reaction to gravity: +g along
    # the nose axis (times sin 88 = 0.99939) and +g cos 88 along FLU z (up side of the rocket).
    assert a.x == pytest.approx(G0, rel=0.01)
    assert a.x / math.sqrt(a.x ** 2 + a.y ** 2 + a.z ** 2) == pytest.approx(math.sin(88 * DEG),
                                                                           abs=1e-4)
    assert a.z > 0.0 and abs(a.y) < 1e-9
    assert not node.simulator.launched


def test_sim_node_core_navsat_fix_on_the_pad_is_the_launch_site(harness, real_factory):
    from sensor_msgs.msg import NavSatFix, NavSatStatus
    node = harness.sim_node(real_factory, auto_launch=False, real_time_factor=0.0)
    fixes = harness.collect(topics.NAVSAT_TOPIC, NavSatFix, qos.subscriber_qos('sensor', 100))
    assert harness.spin_until(lambda: node.streams.pub_navsat.get_subscription_count() > 0)
    assert harness.spin_until(lambda: len(fixes) >= 3, 10.0)
    fix = fixes[-1]
    site = node.simulator.scenario.launch          # the shipped scenario: Wallops, 3 m
    assert fix.latitude == pytest.approx(site.latitude_deg, abs=1e-9)
    assert fix.longitude == pytest.approx(site.longitude_deg, abs=1e-9)
    assert fix.altitude == pytest.approx(site.height_m, abs=1e-6)   # ellipsoidal height
    assert fix.header.frame_id == 'base_link'
    assert fix.status.status == NavSatStatus.STATUS_FIX
    assert fix.position_covariance_type == NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN


def test_sim_node_core_spin_command_1hz_reaches_2pi_roll_rate(harness, real_factory):
    # The IMU at the physics rate: its last sample is stamped with the time the node paused at.
    node = harness.sim_node(real_factory, real_time_factor=0.0, initial_spin_rad_s=0.0,
                            physics_rate_hz=500.0, imu_rate_hz=500.0)
    imu = harness.collect(topics.IMU_TOPIC, Imu, qos.subscriber_qos('sensor', 1000))
    spin_pub = harness.probe.create_publisher(Float64, topics.SPIN_COMMAND_TOPIC, qos.COMMAND_QOS)
    assert harness.spin_until(lambda: spin_pub.get_subscription_count() > 0
                              and node.streams.pub_imu.get_subscription_count() > 0)
    assert harness.spin_until(lambda: len(imu) >= 3, 10.0)
    assert abs(imu[0].angular_velocity.x) < 1e-9
    spin_pub.publish(Float64(data=2.0 * math.pi))
    assert harness.spin_until(lambda: node.simulator.snapshot().spin_rate_rad_s > 6.0, 10.0)
    t_cmd = node.simulator.t_s
    assert harness.spin_until(lambda: node.simulator.t_s > t_cmd + 1.0, 20.0)
    node.paused = True
    # As fast as possible a busy reader may lose samples the writer's history has dropped; the
    # last one, which the test reads, always arrives (reliable).
    t_end_ns = round(node.simulator.t_s * 1e9)
    assert harness.spin_until(lambda: imu and abs(
        imu[-1].header.stamp.sec * 10**9 + imu[-1].header.stamp.nanosec - t_end_ns) < 1000, 20.0)
    # Held spin mode: the commanded rate is the body roll rate, seen by the gyro about FLU x.
    assert imu[-1].angular_velocity.x == pytest.approx(2.0 * math.pi, rel=1e-3)


@pytest.mark.slow
def test_sim_node_core_rtf0_apogee_matches_batch_flight(harness, real_factory):
    from aerobee_sim.config import default_scenario_path, load_scenario
    from aerobee_sim.simulation.batch import run_flight

    harness.sim_node(real_factory, real_time_factor=0.0)
    events = harness.collect(topics.EVENTS_TOPIC, String, qos.subscriber_qos('events'))
    # 158 s of flight to apogee: 7-30 s of wall time, longer on a loaded machine.
    assert harness.spin_until(lambda: any('"apogee"' in m.data for m in events), 180.0)
    node_apogee = next(json.loads(m.data) for m in events if '"apogee"' in m.data)
    scenario = load_scenario(default_scenario_path())
    batch = run_flight(scenario, aero_db=real_factory.aero_db(scenario), with_snapshots=False)
    assert node_apogee['altitude_m'] == pytest.approx(batch.apogee_m, rel=0.005)
    assert node_apogee['t_s'] == pytest.approx(batch.event('apogee').t_s, rel=0.005)
    names = [json.loads(m.data)['event'] for m in events]
    assert names[:3] == ['liftoff', 'tower_clear', 'max_q'] and 'burnout' in names
    # The event's geodetic position: seen from the Earth's centre, a point n north and e east of
    # the site at height h above its tangent plane subtends n / (R_M + h) and
    # e / ((R_N + h) cos(lat)) over the WGS84 radii of curvature (first order in n/R, e/R).
    a, e2 = 6378137.0, 6.69437999014e-3
    lat0 = math.radians(scenario.launch.latitude_deg)
    w = 1.0 - e2 * math.sin(lat0) ** 2
    r_meridian, r_normal = a * (1.0 - e2) / w ** 1.5, a / math.sqrt(w)
    n, e, d = node_apogee['position_ned_m']
    h = scenario.launch.height_m - d
    assert node_apogee['latitude_deg'] == pytest.approx(
        scenario.launch.latitude_deg + math.degrees(n / (r_meridian + h)), abs=2e-4)
    assert node_apogee['longitude_deg'] == pytest.approx(
        scenario.launch.longitude_deg + math.degrees(e / ((r_normal + h) * math.cos(lat0))),
        abs=2e-4)


def test_sim_node_core_rtf1_publish_rate_within_10_percent(harness, real_factory):
    # IMU at publish_rate_hz too: a Python probe keeps up with 100 Hz streams.
    node = harness.sim_node(real_factory, real_time_factor=1.0, publish_clock=True,
                            imu_rate_hz=0.0)
    arrivals = {name: [] for name in (topics.ODOM_TOPIC, topics.IMU_TOPIC, topics.CLOCK_TOPIC)}
    for name, msg_type, qos_class in ((topics.ODOM_TOPIC, Odometry, 'sensor'),
                                      (topics.IMU_TOPIC, Imu, 'sensor'),
                                      (topics.CLOCK_TOPIC, Clock, 'clock')):
        harness.probe.create_subscription(
            msg_type, name, lambda msg, name=name: arrivals[name].append(time.monotonic()),
            qos.subscriber_qos(qos_class, 1000))
    assert harness.spin_until(lambda: all(p.get_subscription_count() > 0 for p in
                                          (node.streams.pub_odom, node.streams.pub_imu, node.streams.pub_clock)))
    harness.spin_for(0.5)   # settle (the first ticks include discovery)
    t0_sim, t0_wall = node.simulator.t_s, time.monotonic()
    n0 = {name: len(v) for name, v in arrivals.items()}
    harness.spin_for(3.0)
    wall = time.monotonic() - t0_wall
    for name, stamps in arrivals.items():
        rate = (len(stamps) - n0[name]) / wall
        assert rate == pytest.approx(100.0, rel=0.10), name
    assert (node.simulator.t_s - t0_sim) / wall == pytest.approx(1.0, rel=0.10)


def test_sim_node_core_reset_returns_to_t0_on_tower(harness, real_factory):
    node = harness.sim_node(real_factory, real_time_factor=0.0)
    assert harness.spin_until(lambda: node.simulator.t_s > 5.0, 20.0)
    node.paused = True
    assert harness.call(Trigger, 'reset', Trigger.Request()).success
    snap = node.simulator.snapshot()
    assert snap.t_s == 0.0 and snap.phase == 'tower' and snap.position_ned_m == (0.0, 0.0, 0.0)


@pytest.mark.parametrize('executor', ['events', 'single'])
@pytest.mark.parametrize('rtf, signame', [(0.0, 'SIGINT'), (1.0, 'SIGTERM')])
def test_sim_node_core_subprocess_flies_and_stops_cleanly_on_signal(harness, executor, rtf,
                                                                   signame):
    # rtf 1 guards against the EventsExecutor.spin() busy-wait (no tick ever ran, SIGTERM
    # ignored) that only the executable, not an in-process spin_once loop, showed.
    import os
    import signal
    import subprocess
    import sys
    from pathlib import Path
    root = Path(__file__).resolve().parents[2]
    events = harness.collect(topics.EVENTS_TOPIC, String, qos.subscriber_qos('events'))
    proc = subprocess.Popen(
        [sys.executable, '-m', 'aerobee_sim.ros.sim_node', '--ros-args', '--params-file',
         str(root / 'config' / 'sim_node.yaml'), '-p', f'real_time_factor:={rtf}',
         '-p', f'executor:={executor}'],
        cwd=root, env=dict(os.environ), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # Transient local: the subscriber gets lift-off even if it matched late.
        assert harness.spin_until(lambda: any('"tower_clear"' in m.data for m in events), 30.0)
        proc.send_signal(getattr(signal, signame))
        _, stderr = proc.communicate(timeout=15)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, stderr[-2000:]
    assert 'Traceback' not in stderr
    assert [json.loads(m.data)['event'] for m in events][:2] == ['liftoff', 'tower_clear']


def test_sim_node_core_air_wind_reports_the_commanded_wind_in_enu(harness, real_factory):
    """air/wind carries the wind the core uses: still air from the shipped scenario, then the
    steady wind commanded on the wind topic (ENU in odom), back in ENU, stamped with sim time."""
    from geometry_msgs.msg import Vector3Stamped
    node = harness.sim_node(real_factory, auto_launch=False, real_time_factor=1.0)
    winds = harness.collect(topics.AIR_WIND_TOPIC, Vector3Stamped, qos.subscriber_qos('sensor'))
    pub = harness.probe.create_publisher(Vector3Stamped, topics.WIND_TOPIC, qos.COMMAND_QOS)
    assert harness.spin_until(lambda: pub.get_subscription_count() > 0
                              and node.streams.pub_wind.get_subscription_count() > 0)
    assert harness.spin_until(lambda: len(winds) >= 3, 10.0)
    assert (winds[-1].vector.x, winds[-1].vector.y, winds[-1].vector.z) == (0.0, 0.0, 0.0)
    assert winds[-1].header.frame_id == 'odom'
    command = Vector3Stamped()
    command.header.frame_id = 'odom'
    command.vector.x, command.vector.y, command.vector.z = 7.0, -3.0, 0.0   # east 7, south 3
    pub.publish(command)

    def got_it():
        v = winds[-1].vector
        return abs(v.x - 7.0) < 1e-9 and abs(v.y + 3.0) < 1e-9 and abs(v.z) < 1e-9
    assert harness.spin_until(got_it, 5.0), winds[-1].vector
    stamp = winds[-1].header.stamp
    assert abs(stamp.sec + stamp.nanosec * 1e-9 - node.simulator.t_s) < 0.05

"""viz_node in-process (launch-free rclpy): a fake sim_node publishes odom and events; a probe
reads what viz_node publishes (latched description, markers at the odom pose, the trajectory,
/tf_static) and sees the booster dropped after booster_separation."""
import json
import math
import time
import xml.etree.ElementTree as ET

import pytest

rclpy = pytest.importorskip('rclpy')
pytest.importorskip('visualization_msgs.msg')

from nav_msgs.msg import Odometry, Path  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from std_msgs.msg import String  # noqa: E402
from visualization_msgs.msg import Marker, MarkerArray  # noqa: E402

from aerobee_sim.config import load_scenario  # noqa: E402
from aerobee_sim.paths import config_dir  # noqa: E402
from aerobee_sim.interface import conversions  # noqa: E402
from aerobee_sim.ros.qos import publisher_qos  # noqa: E402
from aerobee_sim.ros.viz_node import HAVE_TF2_MSGS, VizNode  # noqa: E402
from aerobee_sim.vehicle.outline import CgModel  # noqa: E402

SCENARIO = config_dir() / 'scenarios' / 'aerobee150a_two_stage.yaml'


def _odom(t_s, position, q_xyzw):
    msg = Odometry()
    msg.header.frame_id, msg.child_frame_id = 'odom', 'base_link'
    msg.header.stamp.sec = int(t_s)
    msg.header.stamp.nanosec = int(round((t_s - int(t_s)) * 1e9))
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    p.x, p.y, p.z = position
    o.x, o.y, o.z, o.w = q_xyzw
    return msg


def test_viz_node_draws_the_flight_and_drops_the_booster(ros_context):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    viz = VizNode(context=ros_context, parameter_overrides=[
        Parameter('scenario', value=str(SCENARIO)), Parameter('marker_period_s', value=0.0)])
    fake = rclpy.create_node('fake_sim', context=ros_context)
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    got = {'description': [], 'markers': [], 'path': [], 'tf_static': []}
    odom_pub = fake.create_publisher(Odometry, 'odom', publisher_qos('sensor'))
    events_pub = fake.create_publisher(String, 'events', publisher_qos('events'))
    fake.create_subscription(String, 'robot_description',
                             lambda m: got['description'].append(m.data), latched)
    fake.create_subscription(MarkerArray, 'markers', got['markers'].append, 10)
    fake.create_subscription(Path, 'trajectory', got['path'].append, 10)
    if HAVE_TF2_MSGS:
        from tf2_msgs.msg import TFMessage
        fake.create_subscription(TFMessage, '/tf_static', got['tf_static'].append, latched)
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(viz)
    executor.add_node(fake)

    def spin_until(cond, timeout=10.0):
        end = time.monotonic() + timeout
        while time.monotonic() < end and not cond():
            executor.spin_once(timeout_sec=0.05)
        return cond()

    try:
        # Latched: a reader that joins after the publication still gets the description.
        assert spin_until(lambda: got['description'])
        links = {link.get('name') for link in ET.fromstring(got['description'][-1])
                 .findall('link')}
        assert {'booster_body', 'booster_fins', 'nose'} <= links
        assert spin_until(lambda: odom_pub.get_subscription_count() >= 1
                          and events_pub.get_subscription_count() >= 1)
        events_pub.publish(String(data=json.dumps({'event': 'liftoff', 't_s': 0.0})))
        # Pitched 80 deg up toward the east (core 3-2-1 NED -> FRD), at a pose off the origin.
        from aerobee_sim.dynamics import quaternion
        q = conversions.q_enu_from_flu_xyzw(quaternion.from_euler(0.0, math.radians(80.0),
                                                                  math.radians(90.0)))
        position = (100.0, 5.0, 2000.0)
        spin_until(lambda: False, 0.3)            # the liftoff event before the odom
        odom_pub.publish(_odom(1.0, position, q))
        assert spin_until(lambda: got['markers'] and got['path'])
        rocket = [m for m in got['markers'][-1].markers if m.ns == 'rocket']
        assert len(rocket) == 5 and all(m.type == Marker.TRIANGLE_LIST for m in rocket)
        # The nose tip frame is x_cg(t) ahead of the CG along the rocket axis (the mass model).
        scenario = load_scenario(SCENARIO)
        x_cg = CgModel(scenario.vehicle, ['booster', 'sustainer']).x_cg_m(1.0)
        axis = conversions.quat_rotate(conversions.xyzw_to_wxyz(q), (1.0, 0.0, 0.0))
        tip = rocket[0].pose.position
        assert (tip.x, tip.y, tip.z) == pytest.approx(
            tuple(p + x_cg * a for p, a in zip(position, axis)), abs=1e-9)
        assert got['path'][-1].poses[-1].pose.position.z == pytest.approx(2000.0)
        if HAVE_TF2_MSGS:
            assert spin_until(lambda: got['tf_static'])
            frames = {(t.header.frame_id, t.child_frame_id)
                      for t in got['tf_static'][-1].transforms}
            assert ('earth', 'odom') in frames and ('airframe', 'booster_body') in frames
        # Booster separation: the description loses the booster, the markers delete its parts
        # from the rocket and draw it as a body of its own where the event put it.
        n_desc = len(got['description'])
        events_pub.publish(String(data=json.dumps({
            'event': 'booster_separation', 't_s': 2.5, 'position_enu_m': [150.0, 5.0, 2500.0],
            'euler_rad': [0.0, math.radians(80.0), math.radians(90.0)]})))
        assert spin_until(lambda: len(got['description']) > n_desc)
        links = {link.get('name') for link in ET.fromstring(got['description'][-1])
                 .findall('link')}
        assert 'booster_body' not in links and 'booster_fins' not in links and 'nose' in links
        n_markers = len(got['markers'])
        odom_pub.publish(_odom(3.0, position, q))
        assert spin_until(lambda: len(got['markers']) > n_markers)
        last = got['markers'][-1].markers
        deleted = {m.id for m in last if m.ns == 'rocket' and m.action == Marker.DELETE}
        assert len(deleted) == 2
        assert {m.ns for m in last if m.action == Marker.ADD} == {'rocket', 'booster'}
        assert len([m for m in last if m.ns == 'rocket' and m.action == Marker.ADD]) == 3
        if HAVE_TF2_MSGS:
            assert spin_until(lambda: ('airframe', 'booster_body') not in {
                (t.header.frame_id, t.child_frame_id) for t in got['tf_static'][-1].transforms})
        # An impact event gives an impact disc and label.
        events_pub.publish(String(data=json.dumps({
            'event': 'booster_impact', 't_s': 40.0, 'position_enu_m': [3000.0, 5.0, -1.0],
            'range_m': 3000.0})))
        spin_until(lambda: False, 0.3)
        odom_pub.publish(_odom(4.0, position, q))
        assert spin_until(lambda: any(m.ns == 'impacts' for m in got['markers'][-1].markers))
    finally:
        executor.shutdown()
        viz.destroy_node()
        fake.destroy_node()

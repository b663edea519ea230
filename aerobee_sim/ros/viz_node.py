"""viz_node: what RViz and Foxglove draw of a flight, from sim_node's topics (in
robot_state_publisher's place for this vehicle). Thin: the geometry is
aerobee_sim.vehicle.outline, the URDF, markers and bookkeeping aerobee_sim.interface.description;
docs/ros_interface.md "viz_node" lists its interface.

Subscribes ``odom`` and ``events`` (sim_node's), and ``<stage>/odom`` of every lower stage and
``payload/odom`` (sim_node publishes each separated body's point-mass flight there; the body is
drawn at its separation event's position until its first sample). Publishes ``robot_description``
(latched; again without a stage once it separates, without the nose once the payload does),
``joint_states`` (the CG joint), ``markers``, ``trajectory``, and, when tf2_msgs is importable,
``/tf`` (base_link -> airframe, the CG joint) and ``/tf_static`` (earth -> world at the launch
site, airframe -> each part).

Run: ``ros2 run aerobee_sim viz_node --ros-args -p scenario:=aerobee150a_two_stage.yaml``.
"""
from __future__ import annotations

import dataclasses
import json
import math
import sys
from typing import Any, Optional

from nav_msgs.msg import Odometry, Path
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from aerobee_sim.interface import conversions, description, topics
from aerobee_sim.interface.params import (SPEC_BY_NAME, Change, ParameterError, ParameterKit,
                                    ParamSpec, load_scenario_file)
from aerobee_sim.ros import markers, node_params
from aerobee_sim.ros.qos import publisher_qos, subscriber_qos
from aerobee_sim.ros.startup import make_executor, spin_until_signal

try:  # tf2_msgs ships with a ROS installation; on the pip route scripts/bootstrap_tf2_msgs.sh
    from tf2_msgs.msg import TFMessage
    HAVE_TF2_MSGS = True
except ImportError:  # pragma: no cover - depends on the installation
    TFMessage = None
    HAVE_TF2_MSGS = False

__all__ = ['SPECS', 'VIZ', 'TOPICS', 'HAVE_TF2_MSGS', 'VizNode', 'main']

_RO = Change.READ_ONLY
#: sim_node's own specs for what means the same here (same names, defaults and checks), then ours.
SPECS: tuple[ParamSpec, ...] = tuple(
    dataclasses.replace(SPEC_BY_NAME[n], change=_RO)
    for n in ('scenario', 'world_frame_id', 'body_frame_id', 'frame_prefix', 'latitude_deg',
              'longitude_deg', 'height_m')) + (
    ParamSpec('earth_frame_id', 'string', 'earth',
              'Earth-fixed frame (REP 105: ECEF, WGS84) of the /tf_static transform to '
              'world_frame_id; not prefixed: the common root of several rockets', change=_RO),
    ParamSpec('marker_period_s', 'double', 0.05,
              'Sim time [s] between two marker arrays (and /tf, joint_states)', (0.0, 60.0), _RO),
    ParamSpec('trajectory_period_s', 'double', 0.5,
              'Sim time [s] between two poses of the trajectory', (0.001, 3600.0), _RO),
    ParamSpec('trajectory_max_poses', 'integer', 20000,
              'Most poses the trajectory keeps (the oldest go first)', (2, 1_000_000), _RO),
)

#: (name, type, QoS class of aerobee_sim.ros.qos or 'latched' = reliable, transient local, depth
#: 1) of what viz_node publishes; the shipped RViz config and Foxglove layout are tested on it.
TOPICS: tuple[tuple[str, str, str], ...] = (
    ('robot_description', 'std_msgs/msg/String', 'latched'),
    ('joint_states', 'sensor_msgs/msg/JointState', 'sensor'),
    ('markers', 'visualization_msgs/msg/MarkerArray', 'sensor'),
    ('trajectory', 'nav_msgs/msg/Path', 'sensor'),
    ('/tf', 'tf2_msgs/msg/TFMessage', 'tf'),
    ('/tf_static', 'tf2_msgs/msg/TFMessage', 'latched'),
)


def _cross_check(values) -> None:
    for name in ('world_frame_id', 'body_frame_id', 'earth_frame_id'):
        if not values[name].strip():
            raise ParameterError(name, 'must not be empty')
    if len({values['world_frame_id'], values['body_frame_id'], values['earth_frame_id']}) < 3:
        raise ParameterError('earth_frame_id', 'earth, world and body frames must differ')


#: viz_node's parameters (the kit of every node: aerobee_sim.interface.params.ParameterKit).
VIZ = ParameterKit(SPECS, _cross_check, nan_means_unset=('latitude_deg', 'longitude_deg',
                                                         'height_m'))


def load(values) -> tuple[Any, tuple[float, float, float]]:
    """(scenario, launch site (lat deg, lon deg, height m)) of the parameters."""
    _, scenario = load_scenario_file(values['scenario'])
    site = tuple(values[n] if not math.isnan(values[n]) else float(getattr(scenario.launch, n))
                 for n in ('latitude_deg', 'longitude_deg', 'height_m'))
    return scenario, site


class VizNode(Node):
    """See the module docstring."""

    def __init__(self, node_name: str = 'viz_node', **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        self.values = node_params.declare(self, VIZ)       # ParameterError naming a bad one
        v = self.values
        # Frame ids on /tf and in headers are prefixed (sim_node's rule, topics.frame_id); the
        # URDF's links are not (robot_state_publisher's convention: RViz's RobotModel takes
        # the prefix as its TF Prefix). The earth frame is the rockets' common root.
        prefix = topics.frame_prefix(v['frame_prefix'], self.get_namespace())
        self.frame = {name: topics.frame_id(prefix, v[f'{name}_frame_id'])
                      for name in ('world', 'body')}
        self.frame['airframe'] = topics.frame_id(prefix, description.AIRFRAME_LINK)
        self._prefix = prefix
        self.scenario, self.site = load(v)
        self.view = description.FlightView(self.scenario.vehicle, v['body_frame_id'],
                                           v['trajectory_period_s'],
                                           v['trajectory_max_poses'])
        self.markers = markers.MarkerBuilder(self.view, self.frame['world'])
        latched = publisher_qos('latched')
        self.pub_description = self.create_publisher(String, 'robot_description', latched)
        self.pub_joints = self.create_publisher(JointState, 'joint_states',
                                                publisher_qos('sensor'))
        self.pub_markers = self.create_publisher(MarkerArray, 'markers',
                                                 publisher_qos('sensor'))
        self.pub_path = self.create_publisher(Path, 'trajectory', publisher_qos('sensor'))
        self.pub_tf = self.pub_tf_static = None
        if HAVE_TF2_MSGS:
            self.pub_tf = self.create_publisher(TFMessage, topics.TF_TOPIC,
                                                publisher_qos('tf'))
            self.pub_tf_static = self.create_publisher(TFMessage, '/tf_static', latched)
        sensor = subscriber_qos('sensor', best_effort=True)   # matches either sim_node QoS
        self.create_subscription(Odometry, topics.ODOM_TOPIC, self._on_odom, sensor)
        self.create_subscription(String, topics.EVENTS_TOPIC, self._on_event,
                                 subscriber_qos('events'))
        for body in [st.name for st in self.scenario.vehicle.stages[:-1]] + ['payload']:
            self.create_subscription(Odometry, f'{body}/odom',
                                     lambda msg, b=body: self._on_body_odom(b, msg), sensor)
        self._next_marker_t = -math.inf
        self._publish_description()

    # --- latched ---------------------------------------------------------------------------
    def _publish_description(self) -> None:
        self.pub_description.publish(String(data=self.view.description()))
        if self.pub_tf_static is None:
            return
        stamp = self.get_clock().now().to_msg()
        v = self.values
        tfs = [markers.transform_msg(v['earth_frame_id'], self.frame['world'], stamp,
                                         *description.earth_to_world(*self.site))]
        tfs += [markers.transform_msg(self.frame['airframe'],
                                          topics.frame_id(self._prefix, p.name), stamp,
                                          (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
                for p in self.view.parts()]
        self.pub_tf_static.publish(TFMessage(transforms=tfs))

    # --- callbacks ---------------------------------------------------------------------------
    def _on_event(self, msg: Any) -> None:
        try:
            event = json.loads(msg.data)
        except ValueError:
            return
        if isinstance(event, dict) and self.view.on_event(event):
            self._publish_description()
            self._next_marker_t = -math.inf      # show the change at once

    def _on_body_odom(self, body: str, msg: Any) -> None:
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        self.view.on_body_odom(body, (p.x, p.y, p.z), (q.x, q.y, q.z, q.w))

    def _on_odom(self, msg: Any) -> None:
        stamp = msg.header.stamp
        t_s = conversions.stamp_ns(stamp) * 1e-9
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        position, q_xyzw = (p.x, p.y, p.z), (q.x, q.y, q.z, q.w)
        if self.view.on_odom(t_s, position, q_xyzw):     # a reset: start again
            self._next_marker_t = -math.inf
            self._publish_description()
        if self.view.trajectory and self.view.trajectory[-1][0] == t_s:   # a new pose
            self.pub_path.publish(markers.path_msg(
                self.view, self.frame['world'], stamp))
        if t_s < self._next_marker_t - 1e-9:
            return
        self._next_marker_t = t_s + self.values['marker_period_s']
        x_cg = self.view.x_cg_m(t_s)
        joints = JointState(name=[description.CG_JOINT], position=[x_cg])
        joints.header.stamp = stamp
        self.pub_joints.publish(joints)
        if self.pub_tf is not None:
            self.pub_tf.publish(TFMessage(transforms=[markers.transform_msg(
                self.frame['body'], self.frame['airframe'], stamp,
                (x_cg, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))]))
        self.pub_markers.publish(self.markers.build(stamp, position, q_xyzw, t_s))



def main(args: Optional[list] = None) -> int:
    """Console entry point; exit 2 on an invalid parameter or scenario."""
    def build():
        return VizNode(), make_executor('single')
    return spin_until_signal('viz_node', args, build, (ParameterError, ValueError))


if __name__ == '__main__':
    sys.exit(main())

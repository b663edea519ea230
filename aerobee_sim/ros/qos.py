"""QoS profiles of the aerobee_sim ROS 2 interface (shared by sim_node and recorder_node).

Publisher side (what sim_node offers):

========== =========== =============== ===== =================================================
class      reliability durability      depth why
========== =========== =============== ===== =================================================
sensor     reliable    volatile        100   REP 2003: drivers publish with the system-default
                                             (reliable) QoS and subscribers choose; a reliable
                                             publisher matches reliable subscribers (RViz, rqt,
                                             robot_localization) and best-effort ones
                                             (``qos_profile_sensor_data``). Depth 100 lets a
                                             reliable subscriber lag up to 1 s at 100 Hz.
                                             Parameter ``reliable_streams:=false`` offers
                                             ``SENSOR_BEST_EFFORT_QOS`` instead.
events     reliable    transient local 50    Few, important messages; a late subscriber gets
                                             them all.
clock      reliable    volatile        100   Matches both the best-effort depth-1 subscription
                                             of the rclpy/rclcpp TimeSource and reliable
                                             subscribers (rosbag2); depth 100 as the state
                                             streams, so a paced recorder loses none.
tf         reliable    volatile        100   ``tf2_ros`` TransformBroadcaster default.
diagnostics reliable   volatile        10    ``diagnostic_updater`` default (system default).
command    reliable    volatile        10    Subscriptions (spin_command, disturbance, wind):
                                             a command must not be lost. A best-effort
                                             publisher will NOT match them.
pace       reliable    volatile        100   Acknowledgements of pacers (aerobee_sim.interface.pacing).
latched    reliable    transient local 1     One message that describes a state (run_info): a
                                             late subscriber gets the latest.
========== =========== =============== ===== =================================================

A subscriber matches a publisher when it asks for no more than is offered: best effort matches
everything, reliable needs a reliable publisher; transient local needs a transient-local publisher.
"""
from __future__ import annotations

from aerobee_sim.interface.topics import EVENTS_DEPTH, SENSOR_DEPTH
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy,
                       qos_profile_sensor_data)

__all__ = ['SENSOR_QOS', 'SENSOR_BEST_EFFORT_QOS', 'EVENTS_QOS', 'CLOCK_QOS', 'TF_QOS',
           'DIAGNOSTICS_QOS', 'COMMAND_QOS', 'PACE_QOS', 'PUBLISHER_QOS', 'EVENTS_DEPTH',
           'SENSOR_DEPTH',
           'publisher_qos', 'stream_qos', 'subscriber_qos']

SENSOR_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=SENSOR_DEPTH,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE)

#: ``reliable_streams:=false``: the ROS sensor-data profile (best effort, volatile, depth 5).
SENSOR_BEST_EFFORT_QOS: QoSProfile = qos_profile_sensor_data

EVENTS_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=EVENTS_DEPTH,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL)

CLOCK_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=SENSOR_DEPTH,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)

TF_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                    reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.VOLATILE)

DIAGNOSTICS_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                             reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.VOLATILE)

COMMAND_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)

PACE_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=SENSOR_DEPTH,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)

LATCHED_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)

#: QoS by the ``TopicSpec.qos`` class name of aerobee_sim.interface.topics.
PUBLISHER_QOS: dict[str, QoSProfile] = {
    'sensor': SENSOR_QOS,
    'events': EVENTS_QOS,
    'clock': CLOCK_QOS,
    'tf': TF_QOS,
    'diagnostics': DIAGNOSTICS_QOS,
    'command': COMMAND_QOS,
    'pace': PACE_QOS,
    'latched': LATCHED_QOS,
}


def publisher_qos(qos_class: str) -> QoSProfile:
    """The profile sim_node publishes (or, for 'command', subscribes) a QoS class with.

    Raises
    ------
    KeyError
        Naming the unknown class and the known ones.
    """
    try:
        return PUBLISHER_QOS[qos_class]
    except KeyError:
        raise KeyError(f'unknown QoS class {qos_class!r}; known: {sorted(PUBLISHER_QOS)}') from None


def stream_qos(reliable: bool = True) -> QoSProfile:
    """The profile of the state streams: ``SENSOR_QOS`` (reliable, the default) or, for
    ``reliable_streams:=false``, ``SENSOR_BEST_EFFORT_QOS``."""
    return SENSOR_QOS if reliable else SENSOR_BEST_EFFORT_QOS


def subscriber_qos(qos_class: str, depth: int | None = None,
                   best_effort: bool = False) -> QoSProfile:
    """A subscription profile compatible with the publisher of ``qos_class``.

    Same policies as the publisher, with an optional deeper queue (a recorder that must not drop
    samples while it writes wants e.g. depth 1000 on the 'sensor' streams). For 'clock' the
    subscription is best effort, like the TimeSource's.

    Parameters
    ----------
    qos_class : str
        'sensor', 'events', 'clock', 'tf', 'diagnostics' or 'command'.
    depth : int, optional
        KEEP_LAST queue depth; default the publisher's depth.
    best_effort : bool
        Ask for best effort (matches a best-effort publisher too, e.g. sim_node with
        ``reliable_streams:=false``; REP 2003's choice for sensor data).
    """
    base = publisher_qos(qos_class)
    if depth is not None and depth < 1:
        raise ValueError(f'depth must be >= 1, got {depth}')
    reliability = (ReliabilityPolicy.BEST_EFFORT if qos_class == 'clock' or best_effort
                   else base.reliability)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST,
                      depth=base.depth if depth is None else depth,
                      reliability=reliability, durability=base.durability)

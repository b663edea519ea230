"""From a received message to the recording, without ROS: which fields of each topic go where.

* :func:`topic_kind` says how a recorded topic is decoded, :func:`feed` puts a decoded message of
  a flight stream into a :class:`~aerobee_sim.results.recording.Recording`; recorder_node and
  ``summarize`` (:mod:`aerobee_sim.results.rebuild`) both use them, on rclpy or rosbags messages
  (the same field names);
* :class:`Reception` is recorder_node's handling of each message: to the bag and counted first
  (:meth:`RunRecorder.message`), then decoded as its topic needs, on demand (pose and twist are
  only gap-checked, from the raw stamp); the events and the run description through the
  :class:`~aerobee_sim.results.recorder.RunRecorder` (the stop rule, the bodies to subscribe),
  /clock through its ``ClockWatch``; it says what the node is to log and which odom stamp a
  pacing recorder acknowledges (:class:`Note`).
"""
from __future__ import annotations

import time
from typing import Any, Callable, Iterable, NamedTuple, Sequence

from aerobee_sim.interface import topics
from aerobee_sim.interface.recorder_join import (JOINED_LATEST, JOINED_STAMPED, raw_stamp_ns,
                                                 stamp_ns)
from aerobee_sim.results.recorder import RunRecorder
from aerobee_sim.results.recording import Recording
from aerobee_sim.simulation.realtime import Throttle

__all__ = ['ODOM', 'STAMPED', 'LATEST', 'FIX', 'BODY', 'EVENT', 'RUN_INFO', 'CLOCK', 'STAMP',
           'topic_kind', 'stamped_values', 'feed_odom', 'feed', 'Note', 'Reception']

# How a topic is decoded (topic_kind).
ODOM, STAMPED, LATEST, FIX, BODY = 'odom', 'stamped', 'latest', 'fix', 'body'
EVENT, RUN_INFO, CLOCK, STAMP = 'event', 'run_info', 'clock', 'stamp'


def topic_kind(name: str, body: str | None = None, stamped: bool = False) -> str | None:
    """How messages of spec ``name`` are decoded: ODOM (a CSV row), STAMPED / LATEST (joined
    into the rows), FIX (navsat), EVENT, RUN_INFO, BODY (``<body>/odom`` of ``body``), CLOCK,
    STAMP (``stamped``: a header stamp, counted and gap-checked only), None (the bag only)."""
    if name == topics.ODOM_TOPIC:
        return ODOM
    if name in JOINED_STAMPED:
        return STAMPED
    if name in JOINED_LATEST:
        return LATEST
    if name == topics.NAVSAT_TOPIC:
        return FIX
    if name == topics.EVENTS_TOPIC:
        return EVENT
    if name == topics.RUN_INFO_TOPIC:
        return RUN_INFO
    if body is not None:
        return BODY
    if name == topics.CLOCK_TOPIC:
        return CLOCK
    return STAMP if stamped else None


def stamped_values(name: str, msg) -> tuple:
    """The CSV values of a message of a stamped joined stream (IMU, pressure, temperature)."""
    if name == topics.IMU_TOPIC:
        a, w = msg.linear_acceleration, msg.angular_velocity
        return (a.x, a.y, a.z, w.x, w.y, w.z)
    if name == topics.TEMPERATURE_TOPIC:
        return (msg.temperature,)
    return (msg.fluid_pressure,)


def feed_odom(recording: Recording, msg) -> int:
    """An nav_msgs/Odometry (rclpy or rosbags) into ``recording``; returns its stamp [ns]."""
    stamp = stamp_ns(msg.header)
    pose, twist = msg.pose.pose, msg.twist.twist
    recording.odom(stamp, (pose.position.x, pose.position.y, pose.position.z),
                   (pose.orientation.x, pose.orientation.y, pose.orientation.z,
                    pose.orientation.w),
                   (twist.linear.x, twist.linear.y, twist.linear.z),
                   (twist.angular.x, twist.angular.y, twist.angular.z))
    return stamp


def feed(recording: Recording, kind: str, name: str, msg, body: str | None = None) -> int | None:
    """A decoded message of a flight stream (kind ODOM, STAMPED, LATEST, FIX or BODY) into
    ``recording``; returns its header stamp [ns] (None for LATEST, which has none)."""
    if kind == ODOM:
        return feed_odom(recording, msg)
    if kind == LATEST:
        recording.latest(name, msg.data)
        return None
    if kind not in (STAMPED, FIX, BODY):
        raise ValueError(f'{kind!r} is not a flight stream kind')
    stamp = stamp_ns(msg.header)
    if kind == STAMPED:
        recording.stamped(name, stamp, stamped_values(name, msg))
    elif kind == FIX:
        recording.fix(stamp, msg.status.status, msg.altitude)
    else:
        p, v = msg.pose.pose.position, msg.twist.twist.linear
        recording.body_odom(body, stamp, (p.x, p.y, p.z), (v.x, v.y, v.z))
    return stamp


class Note(NamedTuple):
    """What a message asks of the node besides recording it."""

    info: str | None = None         #: a line to log (info)
    warning: str | None = None      #: a line to log (warning), throttled already
    bodies: tuple[str, ...] = ()    #: separated bodies to subscribe to (from the run description)
    ack: Any = None                 #: the odom stamp (message) a pacing recorder acknowledges now


class Reception:
    """recorder_node's message handling (module doc).

    Parameters
    ----------
    rec : RunRecorder
        The run being recorded.
    pace : bool
        The node acts as sim_node's pacer: odom stamps are acknowledged.
    monotonic : callable
        Clock [s] of the throttled warnings (tests fake it).
    """

    def __init__(self, rec: RunRecorder, pace: bool = False,
                 monotonic: Callable[[], float] = time.monotonic) -> None:
        self.rec, self.pace = rec, pace
        #: spec name -> body of each ``<body>/odom`` recorded
        self.body_of: dict[str, str] = {}
        #: The stamp [ns] last acknowledged (0: none yet).
        self.ack_ns = 0
        # Decode errors and the later steps back of /clock: one line each every 5 s at most.
        self._throttle = Throttle(5.0, monotonic)

    def new_bodies(self, bodies: Iterable) -> tuple[str, ...]:
        """The bodies a run description names that are not recorded yet (a rebuilt scenario may
        add some; none is ever dropped), valid names only, once each."""
        out: list[str] = []
        for body in bodies:
            if (isinstance(body, str) and body and '/' not in body and body not in out
                    and topics.body_odom_topic(body) not in self.rec.bag_names):
                out.append(body)
        return tuple(out)

    def add_body(self, body: str, bag_name: str) -> str:
        """Record ``<body>/odom`` (fully qualified ``bag_name``) from now on; its spec name."""
        name = self.rec.add_body(body, bag_name)
        self.body_of[name] = body
        return name

    def handler(self, name: str, deserialize: Callable[[bytes], Any],
                offered_qos: Callable[[], Sequence]) -> Callable[[int, bytes], Note | None]:
        """The handling of spec ``name``'s messages: (receive time [ns], CDR bytes) -> a Note or
        None. ``deserialize`` decodes the bytes (only where the topic needs it), ``offered_qos``
        is the publishers' QoS for the bag (asked on the topic's first message)."""
        rec, recording = self.rec, self.rec.recording
        body = self.body_of.get(name)
        kind = topic_kind(name, body, rec.specs[name].stamped)
        decode: Callable[[bytes], Note | None] | None = None
        if kind == ODOM:
            def decode(data: bytes) -> Note | None:
                msg = deserialize(data)
                stamp = feed_odom(recording, msg)
                if not self.pace:
                    return None
                self.ack_ns = stamp
                return Note(ack=msg.header.stamp)
        elif kind in (STAMPED, LATEST, FIX):
            def decode(data: bytes) -> None:
                feed(recording, kind, name, deserialize(data))
        elif kind == EVENT:
            def decode(data: bytes) -> Note:
                record = rec.event(deserialize(data).data)
                return Note(info=f"event {record['event']} at t = {record['t_s']:.3f} s")
        elif kind == RUN_INFO:
            def decode(data: bytes) -> Note:
                info = recording.run_info_text(deserialize(data).data)
                line = (f"run_info: scenario {info['scenario'].get('name')}, {info['node']}, "
                        f"aerobee_sim {info['version']}")
                return Note(info=line, bodies=self.new_bodies(info.get('separated_bodies') or ()))
        elif kind == BODY:
            def decode(data: bytes) -> Note | None:
                msg = deserialize(data)
                stamp = feed(recording, BODY, name, msg, body)
                # Once the vehicle has landed, odom has ended and only the bodies still falling
                # are published: their stamps pace sim_node on (every stream of the vehicle's
                # instants was published before its impact event, so none can be overrun).
                if self.pace and rec.vehicle_landed and stamp > self.ack_ns:
                    self.ack_ns = stamp
                    return Note(ack=msg.header.stamp)
                return None
        elif kind == CLOCK:
            def decode(data: bytes) -> Note | None:
                # rosgraph_msgs/Clock starts with its builtin_interfaces/Time, as a Header does.
                warning = rec.clock.tick_warning(raw_stamp_ns(data))
                # The first step back passes (the first of its key) and starts the 5 s window.
                if warning is None or self._throttle.allow('clock') is None:
                    return None
                return Note(warning=warning)
        elif kind == STAMP:
            def decode(data: bytes) -> None:  # pose, twist: counted and gap-checked only
                recording.stamp(name, raw_stamp_ns(data))

        def handle(timestamp_ns: int, data: bytes) -> Note | None:
            if not rec.message(name, timestamp_ns, data, offered_qos) or decode is None:
                return None
            try:
                return decode(data)
            except Exception as exc:  # noqa: BLE001 - one bad message must not stop a recording
                recording.decode_error(name)
                if self._throttle.allow('decode') is None:
                    return None
                return Note(warning=f'cannot decode a {name} message: {exc}')
        return handle

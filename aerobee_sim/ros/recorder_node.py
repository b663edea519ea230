"""recorder_node: records everything sim_node publishes into one results folder per run.

The ROS side only: parameters, subscriptions (QoS adapted to the publishers), decoding, timers,
pacing acknowledgements, /diagnostics. What is written, and when the recording stops, is
:class:`aerobee_sim.results.recorder.RunRecorder` (no rclpy): under
``<output_dir>/run_YYYYmmdd_HHMMSS[_n]/`` the bag (``bag/``, every message as received, and
sim_node's ``run_info`` in its metadata), ``flight.csv``, ``summary.json`` and ``plots/*.png``
(docs/recorder.md). Records each separated body's ``<body>/odom`` too, subscribed as soon as
sim_node's run description names the bodies (before a pacing recorder lets the flight start).
Stops at the flight's final event (``stop_on_impact``: the last landing, ``payload_impact`` on a
recovery flight) once every published message has arrived or ``impact_grace_s`` has passed, after a write error (a full disk), or at shutdown
(SIGINT / SIGTERM finalise every file). Files are made durable every ``flush_period_s`` (<= 1 s),
the bag before the CSV rows it covers.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any, Callable

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from rclpy.task import Future
from std_msgs.msg import Header

try:
    from aerobee_sim.results.bag import BagWriter, qos_from_profile
except ImportError as _exc:   # rosbags is a pip dependency with no rosdep key
    BagWriter = None
    _BAG_IMPORT_ERROR: ImportError | None = _exc
else:
    _BAG_IMPORT_ERROR = None
from aerobee_sim.results.rebuild import feed_odom, stamped_values
from aerobee_sim.results.recorder import RunRecorder
from aerobee_sim.results.run_files import RunFolderError, make_run_dir
from aerobee_sim.interface import health, pacing, params, topics
from aerobee_sim.interface.params import ParameterError
from aerobee_sim.interface.recorder_join import JOINED_LATEST, JOINED_STAMPED, NS_PER_S, raw_stamp_ns
from aerobee_sim.ros import diagnostics, node_params
from aerobee_sim.ros import qos as aqos
from aerobee_sim.ros.startup import make_executor, spin_until_signal

__all__ = ['RecorderNode', 'RecorderStartError', 'make_run_dir', 'main']

#: Wall time [s] a pacing recorder waits, after its odom reader matched, for its other readers to
#: match before it lets sim_node start without them.
_MATCH_WAIT_S = pacing.MATCH_WAIT_S



class RecorderStartError(RuntimeError):
    """The recorder cannot start (bad parameter, unwritable or existing output folder)."""


class RecorderNode(Node):
    """Subscribes to every sim_node stream and hands each message to a RunRecorder.

    Raises
    ------
    ParameterError
        From the constructor, when a parameter is invalid (``params.RECORDER``).
    RecorderStartError
        From the constructor, when the output folder is unusable.
    """

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('recorder_node', **kwargs)
        p = node_params.declare(self, params.RECORDER)       # ParameterError naming a bad one
        self.executor_kind: str = p['executor']
        rate = p['expected_publish_rate_hz']
        try:
            self.run_dir = make_run_dir(Path(p['output_dir']), p['run_name'])
        except RunFolderError as exc:
            raise RecorderStartError(str(exc)) from None
        self.done: Future = Future()
        self._stream_reliability = p['stream_reliability']
        self._queue_depth = p['queue_depth']
        self._subs: dict[str, Any] = {}
        self._sub_token: dict[str, object] = {}
        #: spec name -> publishers this subscription is matched with now (DDS matched status).
        self.publishers_matched: dict[str, int] = {}
        #: spec name -> fully qualified name (namespace and remapping applied), as in the bag.
        self.bag_names: dict[str, str] = {}
        #: spec names whose reliable reader met a best-effort writer ('auto': subscribed again).
        self.best_effort_streams: set[str] = set()
        self._to_resubscribe: set[str] = set()
        self._pacing_ready = False
        self._odom_matched_at: float | None = None
        self._pub_pace = None
        self._ack_ns = 0
        #: spec name -> body of each ``<body>/odom`` subscribed
        self._body_of: dict[str, str] = {}
        if p['pace']:
            self._pub_pace = self.create_publisher(Header, pacing.PACE_TOPIC,
                                                   aqos.publisher_qos('pace'))
            self._msg_ack = Header(frame_id=self.get_fully_qualified_name())
            self._ack_stamp = self._msg_ack.stamp          # 0: nothing processed yet
        specs = []
        for spec in topics.RECORDED:
            try:
                specs.append((spec, spec.msg_type()))
            except ImportError:
                self.get_logger().info(f'not recording {spec.name}: {spec.type_name} is not installed')
        for spec, _ in specs:
            self.bag_names[spec.name] = self.resolve_topic_name(spec.name)
        self.rec = RunRecorder(self.run_dir, self.bag_names, self.get_namespace(),
                               stop_on_impact=p['stop_on_impact'], stop_on_error=p['stop_on_error'],
                               impact_grace_s=p['impact_grace_s'], make_plots=p['make_plots'],
                               nominal_step_ns=round(NS_PER_S / rate) if rate > 0 else None)
        self.clock = self.rec.clock
        for spec, msg_type in specs:
            self._subscribe(spec, msg_type, spec.qos == 'sensor'
                            and self._stream_reliability == 'best_effort')
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(p['flush_period_s'], self.rec.commit, clock=steady)
        self.create_timer(0.05, self._check_stop, clock=steady)
        self._pub_diagnostics = self.create_publisher(
            DiagnosticArray, health.DIAGNOSTICS_TOPIC, aqos.publisher_qos('diagnostics'))
        self.create_timer(health.DIAGNOSTICS_PERIOD_S, self._publish_diagnostics, clock=steady)
        if self._pub_pace is not None:
            self.create_timer(pacing.PACE_HEARTBEAT_S, self._send_ack, clock=steady)
        if p['progress_period_s'] > 0.0:
            self.create_timer(p['progress_period_s'], self._print_progress, clock=steady)
        self.get_logger().info(f'recording to {self.run_dir}')

    @property
    def finalized(self) -> bool:
        return self.rec.finalized

    # --- subscriptions ----------------------------------------------------------------------------
    def _subscribe(self, spec: topics.TopicSpec, msg_type: Any, best_effort: bool) -> Any:
        """The subscription of one topic, reliable or best effort (raw: bytes to the bag)."""
        depth = None if spec.qos in ('events', 'latched') else self._queue_depth
        qos = aqos.subscriber_qos(spec.qos, depth, best_effort=best_effort)
        if spec.qos == 'clock':
            # sim_node offers /clock reliable: take it reliable (subscriber_qos gives a
            # TimeSource's best effort), so a paced recording loses no tick of it either.
            qos = aqos.subscriber_qos('sensor', depth, best_effort=best_effort)
        # A token per subscription: an event still queued for a destroyed one is ignored.
        token = self._sub_token[spec.name] = object()
        sub = self.create_subscription(
            msg_type, spec.name, self._callback(spec, msg_type), qos, raw=True,
            event_callbacks=SubscriptionEventCallbacks(
                incompatible_qos=lambda status: self._on_incompatible(spec.name, token),
                matched=lambda status: self._on_matched(spec.name, token, status)))
        self._subs[spec.name] = sub
        return sub

    def _offered_qos(self, name: str) -> list:
        """The QoS the topic's publishers offer as discovery reports them (what ``ros2 bag
        record`` stores); our own profile table only when the graph has none."""
        try:
            infos = self.get_publishers_info_by_topic(self.bag_names[name])
        except Exception:  # noqa: BLE001 - the graph query is a nicety; fall back
            infos = []
        return ([qos_from_profile(i.qos_profile) for i in infos]
                or [qos_from_profile(aqos.publisher_qos(self.rec.specs[name].qos))])

    def reliability(self) -> dict[str, str]:
        """Spec name -> the reliability its subscription has now."""
        return {name: 'best_effort' if name in self.best_effort_streams or (
            self._stream_reliability == 'best_effort' and self.rec.specs[name].qos == 'sensor')
            else 'reliable' for name in self._subs}

    def _resubscribe_best_effort(self) -> None:
        """'auto': the streams whose reliable reader met a best-effort writer, subscribed again
        best effort (outside the event callback: a subscription is not destroyed in its own)."""
        for name in sorted(self._to_resubscribe):
            spec = self.rec.specs[name]
            self.destroy_subscription(self._subs.pop(name))
            self.publishers_matched.pop(name, None)
            self._subscribe(spec, spec.msg_type(), best_effort=True)
            self.best_effort_streams.add(name)
            self.get_logger().info(f'{self.bag_names[name]}: the publisher offers best effort; '
                                   'subscribed again best effort (stream_reliability auto)')
        self._to_resubscribe.clear()

    def _on_incompatible(self, name: str, token: object) -> None:
        if self._sub_token.get(name) is not token:
            return
        where = self.bag_names.get(name, name)
        if (self._stream_reliability == 'auto' and self.rec.specs[name].qos in ('sensor', 'clock')
                and name not in self.best_effort_streams):
            if self.publishers_matched.get(name, 0) == 0 and self.rec.recording.streams[name].received == 0:
                self._to_resubscribe.add(name)
                return
            # A reliable writer is being recorded: a second, best-effort one is not worth
            # re-subscribing the stream (and losing what is in flight) for.
            self.get_logger().warning(f'{where}: a best-effort publisher appeared beside the '
                                      'reliable one this stream records; it is not recorded',
                                      throttle_duration_sec=10.0)
            return
        self.get_logger().warning(
            f'{where}: a publisher offers a QoS this subscription cannot match (best effort?); '
            'nothing of it is recorded. Start the recorder with -p stream_reliability:=auto (or '
            'best_effort) for a sim_node with reliable_streams:=false', throttle_duration_sec=10.0)

    def _on_matched(self, name: str, token: object, status: Any) -> None:
        # The reader's own match, not the graph's: a volatile reliable reader takes a writer's
        # samples only from its match on, so a publisher that waits for this line loses none.
        if self._sub_token.get(name) is not token:
            return
        first = name not in self.publishers_matched and status.current_count > 0
        self.publishers_matched[name] = status.current_count
        if name == topics.CLOCK_TOPIC:
            self._check_clock_publishers(status.current_count)
        if first:
            self.get_logger().info(f"subscribed to '{self.bag_names.get(name, name)}': "
                                   f'matched {status.current_count} publisher(s)')

    # --- decoding ---------------------------------------------------------------------------------
    def _callback(self, spec: topics.TopicSpec, msg_type: Any) -> Callable[[bytes], None]:
        name, rec = spec.name, self.rec
        recording = rec.recording
        decode: Callable[[bytes], None] | None = None
        if name == topics.ODOM_TOPIC:
            decode = self._on_odom
        elif name in JOINED_STAMPED:
            def decode(data: bytes) -> None:
                msg = deserialize_message(data, msg_type)
                recording.stamped(name, msg.header.stamp.sec * NS_PER_S + msg.header.stamp.nanosec,
                                  stamped_values(name, msg))
        elif name in JOINED_LATEST:
            def decode(data: bytes) -> None:
                recording.latest(name, deserialize_message(data, msg_type).data)
        elif name == topics.NAVSAT_TOPIC:
            def decode(data: bytes) -> None:
                msg = deserialize_message(data, msg_type)
                recording.fix(raw_stamp_ns(data), msg.status.status, msg.altitude)
        elif name == topics.EVENTS_TOPIC:
            def decode(data: bytes) -> None:
                record = rec.event(deserialize_message(data, msg_type).data)
                self.get_logger().info(f"event {record['event']} at t = {record['t_s']:.3f} s")
        elif name == topics.RUN_INFO_TOPIC:
            def decode(data: bytes) -> None:
                info = recording.run_info_text(deserialize_message(data, msg_type).data)
                self.get_logger().info(f"run_info: scenario {info['scenario'].get('name')}, "
                                       f"{info['node']}, aerobee_sim {info['version']}")
                self._subscribe_bodies(info.get('separated_bodies') or ())
        elif name in self._body_of:
            body = self._body_of[name]

            def decode(data: bytes) -> None:
                msg = deserialize_message(data, msg_type)
                p, v = msg.pose.pose.position, msg.twist.twist.linear
                stamp = msg.header.stamp.sec * NS_PER_S + msg.header.stamp.nanosec
                recording.body_odom(body, stamp, (p.x, p.y, p.z), (v.x, v.y, v.z))
                self._on_body_stamp(msg.header.stamp, stamp)
        elif name == topics.CLOCK_TOPIC:
            decode = self._on_clock
        elif spec.stamped:
            def decode(data: bytes) -> None:  # pose, twist: counted and gap-checked only
                recording.stamp(name, raw_stamp_ns(data))

        def callback(data: bytes) -> None:
            if not rec.message(name, time.time_ns(), data, lambda: self._offered_qos(name)):
                return
            if decode is not None:
                try:
                    decode(data)
                except Exception as exc:  # noqa: BLE001 - one bad message must not stop a recording
                    recording.decode_error(name)
                    self.get_logger().warning(f'cannot decode a {name} message: {exc}',
                                              throttle_duration_sec=5.0)
        return callback

    def _subscribe_bodies(self, bodies) -> None:
        """Subscribe to ``<body>/odom`` of each body the run description names and that is not
        recorded yet (a rebuilt scenario may add some; none is ever dropped)."""
        for body in bodies:
            if not isinstance(body, str) or not body or '/' in body:
                continue
            name = topics.body_odom_topic(body)
            if name in self._subs:
                continue
            spec = topics.body_odom_spec(body)
            self._body_of[name] = body
            self.rec.add_body(body, self.resolve_topic_name(name))
            self.bag_names[name] = self.rec.bag_names[name]
            self._subscribe(spec, spec.msg_type(), self._stream_reliability == 'best_effort')

    def _on_body_stamp(self, stamp: Any, stamp_ns: int) -> None:
        # Once the vehicle has landed, odom has ended and only the bodies still falling are
        # published: their stamps pace sim_node on (every stream of the vehicle's instants was
        # published before its impact event, so none can be overrun).
        if (self._pub_pace is not None and self.rec.vehicle_landed
                and stamp_ns > self._ack_ns):
            self._ack_stamp, self._ack_ns = stamp, stamp_ns
            self._send_ack()

    def _on_odom(self, data: bytes) -> None:
        msg = deserialize_message(data, topics.BY_NAME[topics.ODOM_TOPIC].msg_type())
        feed_odom(self.rec.recording, msg)
        if self._pub_pace is not None:
            self._ack_stamp = msg.header.stamp
            self._ack_ns = msg.header.stamp.sec * NS_PER_S + msg.header.stamp.nanosec
            self._send_ack()

    def _on_clock(self, data: bytes) -> None:
        # rosgraph_msgs/Clock starts with its builtin_interfaces/Time, as a Header does.
        clock = self.clock
        if clock.tick(raw_stamp_ns(data)):
            back = clock.largest_step_back_ns / NS_PER_S
            self.get_logger().warning(
                f'/clock went backwards by {back:.6f} s: more than one source of sim time? '
                '(counted in summary.json clock)' if clock.backward_steps == 1 else
                f'/clock went backwards {clock.backward_steps} times (largest step back '
                f'{back:.6f} s)', throttle_duration_sec=0.0 if clock.backward_steps == 1 else 5.0)

    def _check_clock_publishers(self, matched: int = 0) -> None:
        """Note the /clock publishers (this reader's match count, or the graph's if larger) and
        warn, naming their nodes, when there are more than one."""
        name = self.bag_names.get(topics.CLOCK_TOPIC)
        if name is None:
            return
        infos = self.get_publishers_info_by_topic(name)
        if self.clock.publishers(max(matched, len(infos)), topics.endpoint_nodes(infos)):
            self.get_logger().warning(
                f'/clock has {self.clock.publishers_max} publishers '
                f"({', '.join(sorted(self.clock.publisher_nodes)) or 'nodes not known yet'}): "
                'sim time from more than one source jumps between them (flagged in '
                'summary.json clock)')

    # --- pacing -----------------------------------------------------------------------------------
    def _readers_matched(self) -> bool:
        """Whether every reader of a topic sim_node always publishes has matched as many writers
        as the graph shows on it (at least one): the reader's side of discovery done, so no
        first sample can be missed. At most _MATCH_WAIT_S after the odom reader matched."""
        if self._pacing_ready:
            return True
        if self.publishers_matched.get(topics.ODOM_TOPIC, 0) < 1:
            return False
        now = time.monotonic()
        if self._odom_matched_at is None:
            self._odom_matched_at = now
        # The run description names the separated bodies, whose odom must be subscribed (and
        # matched, below) before the flight starts: wait for it where sim_node publishes one.
        info_sub = self._subs.get(topics.RUN_INFO_TOPIC)
        if (info_sub is not None and self.rec.recording.run_info is None
                and info_sub.get_publisher_count() > 0
                and now - self._odom_matched_at < _MATCH_WAIT_S):
            return False
        # run_info is latched (a late match still gets it); /clock and /tf are optional.
        unmatched = [self.bag_names[name] for name, sub in self._subs.items()
                     if self.publishers_matched.get(name, 0) < max(
                         sub.get_publisher_count(), 0 if name in topics.OPTIONAL
                         or name == topics.RUN_INFO_TOPIC else 1)]
        if unmatched and now - self._odom_matched_at < _MATCH_WAIT_S:
            return False
        if unmatched:
            # An incompatible QoS (already warned) never matches: pace what does match.
            self.get_logger().warning(f'pacing without a match on {", ".join(unmatched)} after '
                                      f'{_MATCH_WAIT_S:g} s')
        self._pacing_ready = True
        return True

    def _send_ack(self) -> None:
        """Tell sim_node (pace_subscribers) which odom stamp this recorder has processed; the
        first acknowledgement (which lets a paced sim_node start) waits for the readers' match."""
        if self._pub_pace is not None and not self.finalized and self._readers_matched():
            self._msg_ack.stamp = self._ack_stamp
            self._pub_pace.publish(self._msg_ack)

    # --- timers -----------------------------------------------------------------------------------
    def _check_stop(self) -> None:
        if self._to_resubscribe and not self.finalized:
            self._resubscribe_best_effort()
        reason = self.rec.stop_due()
        if reason is not None:
            self.finalize(reason)

    def _print_progress(self) -> None:
        if not self.finalized:
            print(self.rec.progress_line(), flush=True)

    def diagnostic_status(self) -> Any:
        """The recorder's DiagnosticStatus now: per topic received, dropped, matched; bytes."""
        rec = self.rec
        sizes = rec.bytes_written()
        dropped = rec.dropped()
        values: dict[str, Any] = {
            'run_dir': str(self.run_dir),
            'messages_received': sum(s.received for s in rec.recording.streams.values()),
            'bytes_written': sizes['bag_bytes'] + sizes['csv_bytes'], **sizes,
            'csv_rows': rec.files.rows_written,
            'dropped_from': 'stamp gaps' if rec.published is None else 'published counts'}
        for name, state in rec.recording.streams.items():
            values[f'{self.bag_names[name]} received'] = state.received
            values[f'{self.bag_names[name]} dropped'] = dropped[name]
            values[f'{self.bag_names[name]} publishers matched'] = self.publishers_matched.get(name, 0)
        total = values['messages_dropped'] = sum(dropped.values())
        clock = self.clock
        values['clock publishers max'] = clock.publishers_max
        values['clock backward steps'] = clock.backward_steps
        level = health.WARN if total else health.OK
        message = (f'{total} messages dropped' if total else
                   ('finished' if self.finalized else 'recording'))
        if clock.publishers_max > 1 or clock.backward_steps:
            level = health.WARN
            message = (f'/clock: {clock.publishers_max} publishers seen, '
                       f'{clock.backward_steps} steps back; ' + message)
        if rec.files.write_error:
            level, message = health.ERROR, rec.files.write_error
        return diagnostics.make_status(f'{self.get_name()}: recording', level, message, values)

    def _publish_diagnostics(self) -> None:
        if not self.finalized:
            self._check_clock_publishers()
            self._pub_diagnostics.publish(diagnostics.make_array(
                self.get_clock().now().to_msg(), [self.diagnostic_status()]))

    def finalize(self, reason: str) -> dict | None:
        """Close every file, draw the plots, write summary.json; idempotent. Returns the summary."""
        summary = self.rec.finalize(reason, self.reliability(), self.get_logger().error)
        if summary is not None and not self.done.done():
            self.done.set_result(summary)
        return summary


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run aerobee_sim recorder_node`` (``startup.spin_until_signal``):
    exit 0 after a normal stop (impact or error event, SIGINT, SIGTERM: every file finalised),
    2 on a refused start (nothing written), 1 on a failure (the files finalised as far as they
    can be)."""
    def build():
        if _BAG_IMPORT_ERROR is not None:
            raise RecorderStartError('the rosbags package is needed to write the bag (pip install '
                                     f'rosbags==0.11.9): {_BAG_IMPORT_ERROR}')
        node = RecorderNode()
        print(f'recorder_node: recording to {node.run_dir}', flush=True)
        # The run is complete (finalised after impact or error): end the spin loop, status 0.
        node.done.add_done_callback(lambda _done: setattr(node, 'exit_status', 0))
        return node, make_executor(node.executor_kind)

    def finish(node: RecorderNode, reason: str) -> None:
        if node.finalize(reason) is not None or node.done.done():
            print(f'recorder_node: results in {node.run_dir}', flush=True)
    return spin_until_signal('recorder_node', args, build, (ParameterError, RecorderStartError),
                             finish)


if __name__ == '__main__':
    sys.exit(main())

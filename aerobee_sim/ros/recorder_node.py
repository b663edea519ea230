"""recorder_node: records everything sim_node publishes into one results folder per run.

The ROS side only: parameters, subscriptions (QoS adapted to the publishers), deserialising,
timers, publishing the pacing acknowledgements and /diagnostics. Every decision is made without
rclpy: what is written, and when the recording stops, by
:class:`aerobee_sim.results.recorder.RunRecorder`, which fields of each message go where by
:class:`aerobee_sim.results.recorder_feed.Reception`, what to do about the readers' DDS statuses
(best-effort adaptation, the pacing recorder's start gate) by
:class:`aerobee_sim.interface.recorder_join.ReaderMatches`. The files: under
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
from typing import Any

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
from aerobee_sim.results.recorder import RunRecorder
from aerobee_sim.results.recorder_feed import Note, Reception
from aerobee_sim.results.run_files import RunFolderError, make_run_dir
from aerobee_sim.interface import health, pacing, params, topics
from aerobee_sim.interface.params import ParameterError
from aerobee_sim.interface.recorder_join import NS_PER_S, ReaderMatches
from aerobee_sim.ros import diagnostics, node_params
from aerobee_sim.ros import qos as aqos
from aerobee_sim.ros.startup import make_executor, spin_until_signal

__all__ = ['RecorderNode', 'RecorderStartError', 'make_run_dir', 'main']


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
        self._queue_depth = p['queue_depth']
        self._subs: dict[str, Any] = {}
        self._msg_types: dict[str, Any] = {}
        specs = []
        for spec in topics.RECORDED:
            try:
                specs.append((spec, spec.msg_type()))
            except ImportError:
                self.get_logger().info(f'not recording {spec.name}: {spec.type_name} is not installed')
        bag_names = {spec.name: self.resolve_topic_name(spec.name) for spec, _ in specs}
        self.rec = RunRecorder(self.run_dir, bag_names, self.get_namespace(),
                               stop_on_impact=p['stop_on_impact'], stop_on_error=p['stop_on_error'],
                               impact_grace_s=p['impact_grace_s'], make_plots=p['make_plots'],
                               nominal_step_ns=round(NS_PER_S / rate) if rate > 0 else None)
        self.reception = Reception(self.rec, pace=p['pace'])
        self.matches = ReaderMatches(p['stream_reliability'], self.rec.specs, self.rec.bag_names)
        self._pub_pace = None
        if p['pace']:
            self._pub_pace = self.create_publisher(Header, pacing.PACE_TOPIC,
                                                   aqos.publisher_qos('pace'))
            self._msg_ack = Header(frame_id=self.get_fully_qualified_name())   # stamp 0: none yet
        for spec, msg_type in specs:
            self._subscribe(spec.name, msg_type)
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

    @property
    def bag_names(self) -> dict[str, str]:
        """Spec name -> fully qualified name (namespace and remapping applied), as in the bag."""
        return self.rec.bag_names

    # --- subscriptions ----------------------------------------------------------------------------
    def _subscribe(self, name: str, msg_type: Any) -> Any:
        """The subscription of one topic, reliable or best effort (raw: bytes to the bag)."""
        spec = self.rec.specs[name]
        self._msg_types[name] = msg_type
        depth = None if spec.qos in ('events', 'latched') else self._queue_depth
        # sim_node offers /clock reliable: take it reliable (subscriber_qos('clock') gives a
        # TimeSource's best effort), so a paced recording loses no tick of it either.
        qos = aqos.subscriber_qos('sensor' if spec.qos == 'clock' else spec.qos, depth,
                                  best_effort=self.matches.best_effort(name))
        token = self.matches.subscribed(name)
        handle = self.reception.handler(name, lambda data: deserialize_message(data, msg_type),
                                        lambda: self._offered_qos(name))

        def callback(data: bytes) -> None:
            note = handle(time.time_ns(), data)
            if note is not None:
                self._act(note)
        sub = self.create_subscription(
            msg_type, name, callback, qos, raw=True,
            event_callbacks=SubscriptionEventCallbacks(
                incompatible_qos=lambda status: self._on_incompatible(name, token),
                matched=lambda status: self._on_matched(name, token, status)))
        self._subs[name] = sub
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
        return self.matches.reliability(self._subs)

    def _on_incompatible(self, name: str, token: object) -> None:
        if self.matches.current(name, token):
            warning = self.matches.on_incompatible(name, self.rec.recording.streams[name].received)
            if warning is not None:
                self.get_logger().warning(warning)

    def _on_matched(self, name: str, token: object, status: Any) -> None:
        if not self.matches.current(name, token):
            return
        first = self.matches.on_matched(name, status.current_count)
        if name == topics.CLOCK_TOPIC:
            self._check_clock_publishers(status.current_count)
        if first:
            self.get_logger().info(f"subscribed to '{self.bag_names.get(name, name)}': "
                                   f'matched {status.current_count} publisher(s)')

    def _act(self, note: Note) -> None:
        """Log what a message says, subscribe to the bodies it names, acknowledge its stamp."""
        if note.info is not None:
            self.get_logger().info(note.info)
        if note.warning is not None:
            self.get_logger().warning(note.warning)
        for body in note.bodies:
            spec = topics.body_odom_spec(body)
            self.reception.add_body(body, self.resolve_topic_name(spec.name))
            self._subscribe(spec.name, spec.msg_type())
        if note.ack is not None:
            self._msg_ack.stamp = note.ack
            self._send_ack()

    def _check_clock_publishers(self, matched: int = 0) -> None:
        """Note the /clock publishers (this reader's match count, or the graph's if larger)."""
        name = self.bag_names.get(topics.CLOCK_TOPIC)
        if name is not None:
            infos = self.get_publishers_info_by_topic(name)
            warning = self.rec.clock.publishers_warning(max(matched, len(infos)),
                                                        topics.endpoint_nodes(infos))
            if warning is not None:
                self.get_logger().warning(warning)

    # --- pacing -----------------------------------------------------------------------------------
    def _readers_matched(self) -> bool:
        if self.matches.ready:
            return True
        if not self.matches.readers_matched(
                lambda: {n: sub.get_publisher_count() for n, sub in self._subs.items()},
                self.rec.recording.run_info is not None):
            return False
        if self.matches.short:
            self.get_logger().warning(f'pacing without a match on {", ".join(self.matches.short)} '
                                      f'after {self.matches.wait_s:g} s')
        return True

    def _send_ack(self) -> None:
        """Tell sim_node (pace_subscribers) which odom stamp this recorder has processed; the
        first acknowledgement (which lets a paced sim_node start) waits for the readers' match."""
        if self._pub_pace is not None and not self.finalized and self._readers_matched():
            self._pub_pace.publish(self._msg_ack)

    # --- timers -----------------------------------------------------------------------------------
    def _check_stop(self) -> None:
        if self.matches.to_resubscribe and not self.finalized:
            # 'auto', outside the event callback: a subscription is not destroyed in its own.
            for name in self.matches.take_resubscribe():
                self.destroy_subscription(self._subs.pop(name))
                self._subscribe(name, self._msg_types[name])
                self.get_logger().info(f'{self.bag_names[name]}: the publisher offers best effort; '
                                       'subscribed again best effort (stream_reliability auto)')
        reason = self.rec.stop_due()
        if reason is not None:
            self.finalize(reason)

    def _print_progress(self) -> None:
        line = self.rec.progress()
        if line is not None:
            print(line, flush=True)

    def diagnostic_status(self) -> Any:
        """The recorder's DiagnosticStatus now (``RunRecorder.status``)."""
        level, message, values = self.rec.status(self.matches.matched)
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

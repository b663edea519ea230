"""sim_node: the real-time ROS 2 node that runs the aerobee_sim 6-DOF core.

Wiring only: parameters in, messages to plain values, the logic's decisions out as messages.
Every decision lives in code without rclpy, tested without DDS: what the node does with a
command, a service call, a parameter change, a /clock conflict in
``aerobee_sim.interface.sim_logic`` (``SimLogic``, built on ``interface.params``,
``commands``, ``health``, ``pacing``, ``clock_guard``); the real-time scheduler in the core's
``aerobee_sim.simulation.realtime`` (a steady-clock timer calls ``tick``, one bounded budget of
work per call). The messages are ``aerobee_sim.ros.sim_publisher``'s; ROS frames (ENU / FLU)
come from ``aerobee_sim.interface.conversions``. Interface: docs/ros_interface.md.

Run: ``ros2 run aerobee_sim sim_node --ros-args --params-file config/sim_node.yaml`` or
``python -m aerobee_sim.ros.sim_node --ros-args -p real_time_factor:=0.0``.
"""
from __future__ import annotations

import sys
from typing import Any, Callable, Optional

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped, WrenchStamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Header
from std_srvs.srv import Empty, SetBool, Trigger

from aerobee_sim.config import default_scenario_path
from aerobee_sim.interface import conversions, health, pacing, params, topics
from aerobee_sim.interface.params import ParameterError
from aerobee_sim.interface.sim_logic import REBUILT, SimLogic
from aerobee_sim.ros import diagnostics, node_params
from aerobee_sim.ros.qos import publisher_qos
from aerobee_sim.ros.run_info import RunInfoPublisher
from aerobee_sim.ros.sim_publisher import (EXACT_VARIANCE, HAVE_TF2_MSGS, StatePublisher,
                                           StepperOutput, seconds_from_stamp, stamp_from_seconds)
from aerobee_sim.ros.startup import EXIT_REFUSED, make_executor, spin_until_signal

# EXACT_VARIANCE, HAVE_TF2_MSGS and the stamp helpers live in sim_publisher; re-exported.
__all__ = ['SimNode', 'main', 'make_executor', 'EXACT_VARIANCE', 'HAVE_TF2_MSGS',
           'stamp_from_seconds', 'seconds_from_stamp']


def _logic_property(name: str, doc: str) -> property:
    return property(lambda self: getattr(self.logic, name), doc=doc)


class SimNode(Node):
    """The simulation node. ``simulator_factory(scenario, auto_launch)`` (default: the core
    ``Simulator``; tests inject fakes), ``node_name`` and ``rclpy.node.Node``'s keywords; raises
    ``ParameterError`` naming an invalid parameter."""

    def __init__(self, *, simulator_factory: Optional[Callable[[Any, bool], Any]] = None,
                 node_name: str = 'sim_node', **node_kwargs: Any) -> None:
        super().__init__(node_name, **node_kwargs)
        self.logic = s = SimLogic(
            params.validate(node_params.declare(
                self, params.SIM_NODE, {'scenario': str(default_scenario_path())})),
            simulator_factory, self.get_logger(), self.get_namespace())
        self._resolving = False
        self._show_resolved()
        self.frame_prefix = s.frame_prefix
        self.world_frame_id, self.body_frame_id, self.imu_frame_id = s.frames
        self._create_interfaces()
        s.attach(self.streams)
        s.start(self._other_clock_publishers(), StepperOutput(self.streams, self.get_logger()),
                self.resolve_topic_name(topics.FIN_COMMAND_TOPIC))
        # Fixed for the node's life (a rebuild keeps the stepper): the tick path reads them.
        self._stepper, self._match_gate, self._lockstep, self._diag = (
            s.stepper, s.match_gate, s.lockstep, s.diag)
        if self._stepper.pace.enabled:
            self.create_subscription(Header, pacing.PACE_TOPIC, self._on_pace,
                                     publisher_qos('pace'))
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.add_post_set_parameters_callback(self._after_set_parameters)
        self._steady_clock = Clock(clock_type=ClockType.STEADY_TIME)
        self._timer = self.create_timer(params.tick_period_s(s.settings), self._on_tick,
                                        clock=self._steady_clock)
        self.create_timer(self._diag.period_s, self._publish_diagnostics, clock=self._steady_clock)
        self.get_logger().info(params.start_summary(s.settings, s.scenario))
        self.run_info = RunInfoPublisher(self)       # latched: what this run is
        self.run_info.publish(s.settings, s.scenario)

    def _create_interfaces(self) -> None:
        s = self.logic
        self.streams = StatePublisher(self, s.settings, s.sensors,
                                      (self.world_frame_id, self.body_frame_id, self.imu_frame_id),
                                      topics.separated_bodies(s.scenario.vehicle))
        self._pub_diagnostics = self.create_publisher(
            DiagnosticArray, health.DIAGNOSTICS_TOPIC, publisher_qos('diagnostics'))
        for msg_type, name, callback in (
                (Float64, topics.SPIN_COMMAND_TOPIC, self._on_spin_command),
                (WrenchStamped, topics.DISTURBANCE_TOPIC, self._on_disturbance),
                (Vector3Stamped, topics.WIND_TOPIC, self._on_wind),
                (JointState, topics.FIN_COMMAND_TOPIC, self._on_fin_command)):
            self.create_subscription(msg_type, name, callback, publisher_qos('command'))
        for spec in topics.SERVICES:      # the table is the interface: one handler per row
            self.create_service(spec.srv_type(), spec.name, getattr(self, f'_on_{spec.name}'))

    # ------------------------------------------------------------------------------ state
    simulator = _logic_property('sim', 'The core simulator being driven.')
    settings = _logic_property('settings', 'The validated parameters in use.')
    stepper = _logic_property('stepper', 'The core real-time scheduler.')
    limits = _logic_property('limits', 'The command limits in use (commands.Limits).')
    rejections = _logic_property('rejections', 'The refused commands (health.Rejections).')
    fin_commands = _logic_property('fin_commands', 'Accepted fin_command messages.')
    exit_reason = _logic_property('exit_reason', "Why the node must end ('' while it runs).")
    in_flight = _logic_property('in_flight', 'Launched, not yet at impact or failed.')
    lockstep_wait_s = _logic_property('lockstep_wait_s', 'Wall s the lock-step wait lasts.')
    flight_phase = _logic_property('flight_phase', 'The phase shown on /diagnostics.')
    exit_status = property(lambda self: EXIT_REFUSED if self.logic.exit_reason else None,
                           doc='Set when this node must end; startup.spin_until_signal reads it.')
    published = property(lambda self: self.streams.published,
                         doc='{topic: messages published since the node started} (reset keeps it).')
    rejected_commands = property(lambda self: self.logic.rejections.total,
                                 doc='Commands refused since start, all topics and reasons.')
    last_rejection = property(lambda self: self.logic.rejections.last,
                              doc="'<topic>: <why>' of the last.")
    clock_conflict = property(lambda self: self.logic.clock_guard.conflict,
                              doc="Why this node stopped publishing /clock ('' if it did not).")
    _halted = property(lambda self: self._stepper.halted, doc='Finished or failed: no stepping.')
    lockstep_timeouts = property(lambda self: self.logic.lockstep_timeouts(),
                                 doc='Lock-step waits that outlasted lockstep_timeout_s.')
    paused = property(lambda self: self.logic.paused,
                      lambda self, value: setattr(self.logic, 'paused', value))

    def diagnostic_status(self) -> Any:
        """The node's DiagnosticStatus now (also sampled by the /diagnostics timer)."""
        return diagnostics.make_status(f'{self.get_name()}: simulation', *self.logic.status())

    # ------------------------------------------------------------------------------ stepping
    def _on_tick(self) -> None:
        """The start-up holds that need the DDS graph, one bounded tick of the core, the status."""
        stepper = self._stepper
        if not (stepper.paused or stepper.halted) \
                and (self._match_gate.open or self._subscribers_matched()) \
                and (not self._lockstep or stepper.started or self._controller_matched()):
            stepper.tick()
        self._publish_diagnostics()

    def _subscribers_matched(self) -> bool:
        return self.logic.subscribers_matched()

    def _controller_matched(self) -> bool:
        return self.logic.controller_matched(self.count_publishers(topics.FIN_COMMAND_TOPIC))

    def _on_pace(self, msg: Header) -> None:
        if self.logic.pace_ack(msg.frame_id, seconds_from_stamp(msg.stamp)):
            self._on_tick()     # resume at once rather than at the next timer tick

    def _publish_diagnostics(self) -> None:
        # Also called at the end of every tick: a long tick can starve the timer.
        if not self._diag.due():
            return
        self.logic.clock_conflict_seen(self._other_clock_publishers())
        self._pub_diagnostics.publish(diagnostics.make_array(
            self.get_clock().now().to_msg(), [self.diagnostic_status()]))

    def _other_clock_publishers(self) -> list[str]:
        """The other /clock publishers' nodes (``ClockGuard.others`` of the graph now)."""
        guard, count = self.logic.clock_guard, self.count_publishers(topics.CLOCK_TOPIC)
        nodes = (topics.endpoint_nodes(self.get_publishers_info_by_topic(topics.CLOCK_TOPIC))
                 if guard.needs_names(count) else [])
        return guard.others(count, nodes, self.get_fully_qualified_name())

    # ------------------------------------------------------------------------------ commands
    def _on_spin_command(self, msg: Float64) -> None:
        self.logic.spin_command(msg.data)

    def _on_disturbance(self, msg: WrenchStamped) -> None:
        f, t = msg.wrench.force, msg.wrench.torque
        self.logic.disturbance(msg.header.frame_id, (f.x, f.y, f.z), (t.x, t.y, t.z))

    def _on_wind(self, msg: Vector3Stamped) -> None:
        v = msg.vector
        self.logic.wind(msg.header.frame_id, (v.x, v.y, v.z))

    def _on_fin_command(self, msg: JointState) -> None:
        if self.logic.fin_command(msg.name, msg.position,
                                    conversions.stamp_ns(msg.header.stamp)):
            self._on_tick()     # the awaited command: step on at once, not at the next tick

    # ------------------------------------------------------------------------------ services
    def _on_reset(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        response.success, response.message = self.logic.reset()
        return response

    def _on_pause(self, request: SetBool.Request, response: SetBool.Response) -> SetBool.Response:
        response.success, response.message = self.logic.pause(bool(request.data))
        return response

    def _on_launch(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        response.success, response.message = self.logic.launch()
        return response

    # Gazebo's names (std_srvs/Empty: no reply to fill).
    def _on_reset_simulation(self, request: Empty.Request, response: Empty.Response) -> Any:
        self.logic.reset_simulation()
        return response

    def _on_pause_physics(self, request: Empty.Request, response: Empty.Response) -> Any:
        self.logic.pause(True)
        return response

    def _on_unpause_physics(self, request: Empty.Request, response: Empty.Response) -> Any:
        self.logic.pause(False)
        return response

    # ------------------------------------------------------------------------------ parameters
    def _show_resolved(self) -> None:
        """Set the "from the scenario" parameters to the values in use; our own update, so the
        callbacks below let it through with no rebuild, no other effect."""
        updates = [Parameter(name, value=value) for name, value in self.logic.resolved_updates()]
        if not updates:
            return
        self._resolving = True
        try:
            self.set_parameters(updates)
        finally:
            self._resolving = False

    def _on_set_parameters(self, changed: list) -> SetParametersResult:
        if self._resolving:
            return SetParametersResult(successful=True)
        reason = self.logic.check_change(node_params.read(self, params.SIM_NODE),
                                           [(p.name, p.value) for p in changed])
        return SetParametersResult(successful=reason is None, reason=reason or '')

    def _after_set_parameters(self, changed: list) -> None:
        applied = None if self._resolving else self.logic.apply_change()
        if applied is None:
            return
        if applied.rebuilt:
            self._show_resolved()
            self.get_logger().info(REBUILT)
        if applied.tick_period_s is not None:
            self.destroy_timer(self._timer)
            self._timer = self.create_timer(applied.tick_period_s, self._on_tick,
                                            clock=self._steady_clock)
        self.run_info.publish(self.logic.settings, self.logic.scenario)


def main(args: Optional[list[str]] = None) -> int:
    """Console entry point: spin the node until SIGINT / SIGTERM or shutdown; exit 2 on an
    invalid parameter (`startup.spin_until_signal`)."""
    def build():
        node = SimNode()
        return node, make_executor(node.settings['executor'])
    return spin_until_signal('sim_node', args, build, ParameterError)


if __name__ == '__main__':
    sys.exit(main())

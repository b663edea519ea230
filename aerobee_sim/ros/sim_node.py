"""sim_node: the real-time ROS 2 node that runs the aerobee_sim 6-DOF core.

Wiring only: parameters in, commands and services to the core, messages out. The physics is the
core ``Simulator`` (NED / FRD) and its sensor models (``aerobee_sim.sensors.suite``);
``aerobee_sim.interface.conversions`` gives the ROS frames (ENU / FLU, REP 103/105/145). Every decision
lives in code without rclpy, tested without DDS: the real-time scheduler, lock-step and pacing
in the core's ``aerobee_sim.simulation.realtime`` (a steady-clock timer calls ``tick``, one bounded
budget of work per call at every real-time factor); the parameters, what they build and which
changes rebuild, apply at once or are refused in flight in ``aerobee_sim.interface.params``; the
command checks in ``aerobee_sim.interface.commands``; the /diagnostics status in
``aerobee_sim.interface.health``; the one-/clock-source decision in ``aerobee_sim.interface.clock_guard``.
The messages are ``aerobee_sim.ros.sim_publisher``'s. Interface: docs/ros_interface.md.

Run: ``ros2 run aerobee_sim sim_node --ros-args --params-file config/sim_node.yaml`` or
``python -m aerobee_sim.ros.sim_node --ros-args -p real_time_factor:=0.0``.
"""
from __future__ import annotations

import sys
import time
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
from aerobee_sim.interface import commands, conversions, health, pacing, params, topics
from aerobee_sim.interface.clock_guard import ClockGuard
from aerobee_sim.interface.params import ParameterError
from aerobee_sim.ros import diagnostics, node_params
from aerobee_sim.ros.qos import publisher_qos
from aerobee_sim.ros.run_info import RunInfoPublisher
from aerobee_sim.ros.sim_publisher import (EXACT_VARIANCE, HAVE_TF2_MSGS, StatePublisher,
                                           StepperOutput, seconds_from_stamp, stamp_from_seconds)
from aerobee_sim.ros.startup import EXIT_REFUSED, make_executor, spin_until_signal
from aerobee_sim.sensors.suite import SensorSuite

# EXACT_VARIANCE, HAVE_TF2_MSGS and the stamp helpers live in sim_publisher; re-exported.
__all__ = ['SimNode', 'main', 'make_executor', 'EXACT_VARIANCE', 'HAVE_TF2_MSGS',
           'stamp_from_seconds', 'seconds_from_stamp']


def _default_simulator_factory(scenario: Any, auto_launch: bool) -> Any:
    from aerobee_sim.simulation.simulator import Simulator
    return Simulator(scenario, auto_launch=auto_launch)


class SimNode(Node):
    """The simulation node. ``simulator_factory(scenario, auto_launch)`` (default: the core
    ``Simulator``; tests inject fakes), ``node_name`` and ``rclpy.node.Node``'s keywords; raises
    ``ParameterError`` naming an invalid parameter."""

    def __init__(self, *, simulator_factory: Optional[Callable[[Any, bool], Any]] = None,
                 node_name: str = 'sim_node', **node_kwargs: Any) -> None:
        super().__init__(node_name, **node_kwargs)
        self._factory = simulator_factory or _default_simulator_factory
        self._settings = s = params.validate(node_params.declare(
            self, params.SIM_NODE, {'scenario': str(default_scenario_path())}))
        self._scenario = params.build_scenario(s)
        try:
            self._sim = self._factory(self._scenario, bool(s['auto_launch']))
        except ParameterError:
            raise
        except Exception as err:  # noqa: BLE001 - the core names the cause; report it as a param
            raise ParameterError('scenario', f'the simulator refused the scenario: {err}') from err
        self._changes = params.ParameterChanges(s)
        self._resolving = False
        self._show_resolved(self._scenario)
        # Frame ids as published and checked: prefixed (several rockets in one graph).
        self.frame_prefix: str = topics.frame_prefix(s['frame_prefix'], self.get_namespace())
        self.world_frame_id, self.body_frame_id, self.imu_frame_id = (
            topics.frame_id(self.frame_prefix, s[n])
            for n in ('world_frame_id', 'body_frame_id', 'imu_frame_id'))
        # Set when this node must end (clock_conflict 'stop'); startup.spin_until_signal reads it.
        self.exit_status: Optional[int] = None
        self.exit_reason = ''
        self.rejections = health.Rejections()
        self.fin_commands = 0          # accepted fin_command messages
        # The core sensor models, chosen once here (IMU, barometer, GNSS; docs/ros_interface.md).
        self._sensors = SensorSuite(params.sensor_suite_spec(s))
        self._create_interfaces()
        self._clock_guard = ClockGuard(s['clock_conflict'], self.streams.pub_clock is not None)
        others = self._other_clock_publishers()
        refusal = self._clock_guard.startup_refusal(others)
        if refusal:
            raise ParameterError('clock_conflict', refusal)
        self._handle_clock_conflict(others)
        self._match_gate = pacing.MatchGate(s['wait_for_subscribers'])
        self._fin_interface()
        self._lockstep = bool(s['lockstep_control'])
        if self._lockstep and not self._fin_names:
            raise ParameterError('lockstep_control', 'the vehicle of the scenario has no control '
                                 'surfaces (no control section): nothing to lock-step with')
        self._stepper = params.make_stepper(
            self._sim, s, StepperOutput(self.streams, self.get_logger()), pacing.PACE_WINDOW_TICKS,
            self.resolve_topic_name(topics.FIN_COMMAND_TOPIC),
            # The spent top stage after the payload separation is the body odom carries on.
            lambda sim, body: body.name not in self.streams.pub_bodies)
        self._apply_runtime_settings(s)
        if self._stepper.pace.enabled:
            self.create_subscription(Header, pacing.PACE_TOPIC, self._on_pace,
                                     publisher_qos('pace'))
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.add_post_set_parameters_callback(self._after_set_parameters)
        self._steady_clock = Clock(clock_type=ClockType.STEADY_TIME)
        self._timer = self.create_timer(params.tick_period_s(s), self._on_tick,
                                        clock=self._steady_clock)
        self._diag = health.SimDiagnostics(self._sim.t_s,
                                                1.0 / float(s['diagnostics_rate_hz']))
        self.create_timer(self._diag.period_s, self._publish_diagnostics, clock=self._steady_clock)
        self.get_logger().info(params.start_summary(s, self._scenario))
        self.run_info = RunInfoPublisher(self)       # latched: what this run is
        self.run_info.publish(self._settings, self._scenario)

    # ------------------------------------------------------------------------------ set-up
    def _create_interfaces(self) -> None:
        self.streams = StatePublisher(self, self._settings, self._sensors,
                                      (self.world_frame_id, self.body_frame_id, self.imu_frame_id),
                                      topics.separated_bodies(self._scenario.vehicle))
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

    def _fin_interface(self) -> None:
        """Panel names and position limit of the scenario's vehicle (none: no control)."""
        control = self._scenario.vehicle.top.control
        self._fin_limit_rad = None if control is None else float(control.max_deflection_rad)
        self._fin_names = conversions.fin_joint_names(control, self._sim.n_panels)

    def _apply_runtime_settings(self, settings: params.Settings) -> None:
        """Hand the ANY_TIME parameters to the command checks, sensors and stepper."""
        self.limits = commands.Limits.of(settings)
        spec = params.sensor_suite_spec(settings)   # FLU IMU biases -> core FRD, once per change
        self._sensors.reconfigure(spec)
        self.streams.set_sensor_error(spec)
        params.configure_stepper(self._stepper, settings, pacing.PACE_WINDOW_TICKS)

    # ------------------------------------------------------------------------------ state
    simulator = property(lambda self: self._sim, doc='The core simulator being driven.')
    settings = property(lambda self: self._settings, doc='The validated parameters in use.')
    stepper = property(lambda self: self._stepper, doc='The core real-time scheduler.')
    published = property(lambda self: self.streams.published,
                         doc='{topic: messages published since the node started} (reset keeps it).')
    rejected_commands = property(lambda self: self.rejections.total,
                                 doc='Commands refused since start, all topics and reasons.')
    last_rejection = property(lambda self: self.rejections.last, doc="'<topic>: <why>' of the last.")
    clock_conflict = property(lambda self: self._clock_guard.conflict,
                              doc="Why this node stopped publishing /clock ('' if it did not).")
    _halted = property(lambda self: self._stepper.halted, doc='Finished or failed: no stepping.')

    lockstep_timeouts = property(
        lambda self: 0 if self._stepper.lockstep is None else self._stepper.lockstep.timeouts,
        doc='Lock-step waits that outlasted lockstep_timeout_s.')
    paused = property(lambda self: self._stepper.paused,
                      lambda self, value: self._stepper.pause() if value else self._stepper.resume())

    def in_flight(self) -> bool:
        """Launched and not yet at impact or failed: unsafe to change the scenario."""
        return self._stepper.in_flight()

    def lockstep_wait_s(self) -> float:
        """Wall time [s] the current lock-step wait has lasted (0 when not waiting)."""
        gate = self._stepper.lockstep
        return 0.0 if gate is None else gate.wait_s(time.monotonic())

    def flight_phase(self) -> str:
        """'waiting_for_subscribers', or the core stepper's phase (docs/ros_interface.md)."""
        return health.node_phase(self._stepper.phase(), self._match_gate.open)

    def diagnostic_status(self) -> Any:
        """The node's DiagnosticStatus now (also sampled by the /diagnostics timer)."""
        sampled = health.SimHealth.of_stepper(
            self._stepper, self.flight_phase(), time.monotonic(),
            self.streams.pub_clock is not None, self.clock_conflict)
        level, message, values = self._diag.status(sampled, self.rejections)
        return diagnostics.make_status(f'{self.get_name()}: simulation', level, message, values)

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
        """wait_for_subscribers (``pacing.MatchGate`` on the writers' matched readers)."""
        readers, gate = self.streams.readers(), self._match_gate
        if not gate.passes(readers, time.monotonic()):
            self.get_logger().info(
                f'waiting for {gate.n_readers} matched reader(s) of every stream before '
                f"starting; short: {', '.join(gate.unmatched(readers))}",
                throttle_duration_sec=10.0)
            return False
        if gate.short:
            self.get_logger().warning(f'starting with fewer than {gate.n_readers} matched '
                                      f"reader(s) on {', '.join(gate.short)} after {gate.wait_s:g} s")
        else:
            self.get_logger().info('subscribers matched on every stream: starting the simulation')
        self._stepper.reanchor()
        return True

    def _controller_matched(self) -> bool:
        """Lock-step start: a fin_command publisher and the controller's streams subscribed, so
        the first instant is not lost to discovery (the wait would then never end)."""
        if self.count_publishers(topics.FIN_COMMAND_TOPIC) > 0 \
                and self.streams.controller_streams_matched():
            return True
        self.get_logger().info(
            'lock-step: waiting for a controller (a fin_command publisher and subscribers of '
            'odom, air/mach, air/dynamic_pressure) before starting', throttle_duration_sec=10.0)
        return False

    def _on_pace(self, msg: Header) -> None:
        stepper = self._stepper
        stepper.pace.ack(msg.frame_id or '?', seconds_from_stamp(msg.stamp), time.monotonic())
        if stepper.pace_blocked and stepper.config.real_time_factor == 0.0 \
                and not stepper.paused and not stepper.halted:
            self._on_tick()     # resume at once rather than at the next timer tick

    def _publish_diagnostics(self) -> None:
        # Also called at the end of every tick: a long tick can starve the timer.
        if not self._diag.due():
            return
        self._handle_clock_conflict(self._other_clock_publishers())
        self._pub_diagnostics.publish(diagnostics.make_array(
            self.get_clock().now().to_msg(), [self.diagnostic_status()]))

    # ------------------------------------------------------------------------------ /clock
    def _other_clock_publishers(self) -> list[str]:
        """The other /clock publishers' nodes (``ClockGuard.others`` of the graph now)."""
        count = self.count_publishers(topics.CLOCK_TOPIC)
        nodes = (topics.endpoint_nodes(self.get_publishers_info_by_topic(topics.CLOCK_TOPIC))
                 if count > 1 and self._clock_guard.publishing else [])
        return self._clock_guard.others(count, nodes, self.get_fully_qualified_name())

    def _handle_clock_conflict(self, others: list[str]) -> None:
        """/clock has one source (``ClockGuard``): stop publishing it, or end the node."""
        verdict = self._clock_guard.verdict(others)
        if verdict is None:
            return
        self.streams.stop_clock()
        if verdict.stop:
            self.exit_status, self.exit_reason = EXIT_REFUSED, verdict.message
            self._stepper.pause()
        self.get_logger().error(verdict.message)

    # ------------------------------------------------------------------------------ commands
    def _take(self, what: str, checked: tuple[Any, str, str]) -> Any:
        """A checked command's value, or None once its rejection is counted and logged."""
        value, kind, detail = checked
        if value is None:
            line = self.rejections.add(what, kind, detail)
            if line is not None:
                self.get_logger().warning(line)
        return value

    def _on_spin_command(self, msg: Float64) -> None:
        rate = self._take(topics.SPIN_COMMAND_TOPIC,
                          commands.spin_command(msg.data, self.limits.max_spin_rad_s))
        if rate is not None:
            self._sim.set_spin_command(rate)

    def _on_disturbance(self, msg: WrenchStamped) -> None:
        f, t = msg.wrench.force, msg.wrench.torque
        wrench = self._take(topics.DISTURBANCE_TOPIC, commands.disturbance(
            msg.header.frame_id, self.body_frame_id, (f.x, f.y, f.z), (t.x, t.y, t.z),
            self.limits.max_force_n, self.limits.max_torque_nm))
        if wrench is not None:
            self._sim.set_disturbance(*wrench)

    def _on_wind(self, msg: Vector3Stamped) -> None:
        v = msg.vector
        wind_ned = self._take(topics.WIND_TOPIC, commands.wind(
            msg.header.frame_id, self.world_frame_id, (v.x, v.y, v.z), self.limits.max_wind_m_s))
        if wind_ned is not None:
            self._sim.set_wind(wind_ned)

    def _on_fin_command(self, msg: JointState) -> None:
        stepper, stamp_ns = self._stepper, conversions.stamp_ns(msg.header.stamp)
        panels = self._take(topics.FIN_COMMAND_TOPIC, commands.fin_command(
            msg.name, msg.position, self._fin_names, self._fin_limit_rad,
            stepper.command_refusal(stamp_ns)))     # lock-step: the awaited stamp only
        if panels is None:
            return
        self._sim.set_fin_deflection(panels)
        self.fin_commands += 1
        awaited = stepper.lockstep is not None and stepper.lockstep.accept(stamp_ns)
        if awaited and not stepper.paused and not stepper.halted:
            self._on_tick()     # the awaited command: step on at once, not at the next tick

    # ------------------------------------------------------------------------------ services
    def _on_reset(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        try:
            self._stepper.reset()
        except Exception as err:  # noqa: BLE001 - report, keep serving
            response.success, response.message = False, f'reset failed: {err}'
            return response
        self._sensors.reset()           # the barometer's lag and GNSS error restart too
        self._diag.restart(self._sim.t_s)
        response.success = True
        response.message = f't = {self._sim.t_s:g} s' + (' (paused)' if self.paused else '')
        self.get_logger().info('reset to the initial state')
        return response

    def _on_pause(self, request: SetBool.Request, response: SetBool.Response) -> SetBool.Response:
        self.paused = bool(request.data)
        state = 'paused' if self.paused else 'running'
        response.success, response.message = True, f'{state} at t = {self._sim.t_s:.3f} s'
        return response

    def _on_reset_simulation(self, request: Empty.Request, response: Empty.Response) -> Any:
        message = self._on_reset(Trigger.Request(), Trigger.Response()).message
        if message.startswith('reset failed'):      # Empty has no reply to carry it: log it
            self.get_logger().error(f'reset_simulation: {message}')
        return response

    def _on_pause_physics(self, request: Empty.Request, response: Empty.Response) -> Any:
        self.paused = True
        return response

    def _on_unpause_physics(self, request: Empty.Request, response: Empty.Response) -> Any:
        self.paused = False
        return response

    def _on_launch(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        response.success, response.message = self._stepper.launch()
        return response

    # ------------------------------------------------------------------------------ parameters
    def _show_resolved(self, scenario: Any) -> None:
        """Set the "from the scenario" parameters to the values in use (``ros2 param get
        elevation_deg`` then says 86.0, not nan); no rebuild, no other effect."""
        updates = [Parameter(name, value=value) for name, value
                   in params.resolved_updates(scenario, self._changes.from_scenario)]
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
        reason = self._changes.check(node_params.read(self, params.SIM_NODE),
                                     [(p.name, p.value) for p in changed], self._scenario,
                                     self.in_flight(), self._sim.t_s)
        return SetParametersResult(successful=reason is None, reason=reason or '')

    def _after_set_parameters(self, changed: list) -> None:
        pending = None if self._resolving else self._changes.take()
        if pending is None:
            return
        if pending.rebuild:
            # Built on the tower whatever auto_launch says: a parameter set when not in flight
            # never ignites a flight by itself (the launch service, or reset with auto_launch,
            # does).
            try:
                sim = self._factory(pending.scenario, False)
            except Exception as err:  # noqa: BLE001
                self.get_logger().error(f'new scenario rejected by the simulator: {err}; '
                                        'keeping the previous one')
                return
            self._sim, self._scenario = sim, pending.scenario
            self._fin_interface()
            self.streams.add_bodies(topics.separated_bodies(pending.scenario.vehicle))
            self._sensors.reset()
        old_period = params.tick_period_s(self._settings)
        self._settings = settings = pending.settings
        self._apply_runtime_settings(settings)
        self._changes.applied(pending)
        if pending.rebuild:
            params.rebuild_stepper(self._stepper, self._sim, settings)
            self._diag.restart(self._sim.t_s)
            self._show_resolved(pending.scenario)
            self.get_logger().info('parameters changed: simulator rebuilt at t = 0, on the tower '
                                   '(launch service to ignite)')
        if params.tick_period_s(settings) != old_period:
            self.destroy_timer(self._timer)
            self._timer = self.create_timer(params.tick_period_s(settings), self._on_tick,
                                            clock=self._steady_clock)
        self.run_info.publish(self._settings, self._scenario)


def main(args: Optional[list[str]] = None) -> int:
    """Console entry point: spin the node until SIGINT / SIGTERM or shutdown; exit 2 on an
    invalid parameter (`startup.spin_until_signal`)."""
    def build():
        node = SimNode()
        return node, make_executor(node.settings['executor'])
    return spin_until_signal('sim_node', args, build, ParameterError)


if __name__ == '__main__':
    sys.exit(main())

"""autopilot_node: the gain-scheduled rate autopilot of aerobee_sim.control over ROS 2.

Thin: no physics and no control law here. At start-up it designs the schedule from the scenario
as the headless loop does (``closed_loop.design_schedule`` on the nominal flight of the scenario:
``run_flight``), then each control period it feeds ``ScheduledAutopilot.update`` and
``Actuators.step`` (aerobee_sim.control.autopilot) with the state sim_node published, mixes the
B' commands onto the panels (``ControlEffectiveness.mix``) and publishes the panel deflections on
``fin_command`` (sensor_msgs/JointState) stamped with the sim time of that period, which is what
sim_node's lock-step (``lockstep_control``) waits for.

What the controller needs and where it comes from (docs/control.md, "The ROS side"):

* v', w' [m/s]: the body velocity of ``odom`` (twist, FLU in base_link) -> FRD
  (``conversions.flu_to_frd``) -> B' by the roll angle phi (``navigation.body_frd_to_nonrolling``).
* q', r' [rad/s]: with ``rate_source`` ``odom`` (default) the body angular velocity of ``odom``
  (relative to the Earth frame, as the core's q', r') -> FRD -> B'. With ``imu`` the gyro of
  ``imu`` (relative to inertial space) less the Earth's rate in body axes at the attitude of
  the same message (``aerobee_sim.control.navigation``; zero on the flat Earth), -> B'; the
  IMU error model, if sim_node has one on, is what the controller gets.
* phi [rad]: the roll angle of the body relative to B' (thesis eq 2.3; B' = B at t = 0),
  integrated (``navigation.RollIntegrator``) from the roll rate p (of ``odom``, or of the
  Earth-relative gyro rate; FLU x = FRD x) by
  the trapezoidal rule over the published ticks; exact for a roll rate constant between ticks
  (spin_mode held).
* Mach and qbar [Pa]: ``air/mach`` and ``air/dynamic_pressure``.

A command is computed for an odom sample whose stamp is a multiple of ``control_period_s``, once
the dynamic pressure of the same stamp and the Mach sample of the same air-data tick are in,
and sent once sim_node's fin_command reader is matched (a 50 ms timer retries, so a command is
not lost to discovery).
Before engagement (sim time >= ``engage_time_s`` and the ``tower_clear`` event seen) the panels
are commanded to zero, as the headless loop leaves them. The rate command [rad/s, B', FRD: q' > 0
nose up, r' > 0 nose right], at each control instant t, is the first that applies of:

1. the last accepted ``rate_command`` message (geometry_msgs/Vector3Stamped) whose stamp is at
   or before t: a stamp is the sim time from which the command applies, so a programme can be
   sent ahead and the lock-step loop stays deterministic (a stamp already past applies at the
   next control instant computed; ``reset`` clears them all);
2. the scenario's ``rate_programme`` (``RateProgramme.rates_at``, as ``closed_loop.fly``);
3. zero before ``rate_command_time_s`` and (``pitch_rate_command_rad_s``,
   ``yaw_rate_command_rad_s``) from then on (refused with a scenario programme, which it would
   silently hide).

``rate_command`` is the angular velocity commanded in the non-rolling frame with FLU axes
(REP 103: x along the rocket axis, y = -y_B', z = -z_B'; ``header.frame_id`` =
``nonrolling_frame_id`` after ``frame_prefix``, as sim_node's frames): vector.y = -q'_c, vector.z = -r'_c, vector.x (roll) 0. Rejected, with
a throttled warning and no effect (the run goes on; counted in ``rejections``): a wrong frame id
(``wrong_frame``), a non-finite component (``not_finite``), a roll component other than 0
(``roll_not_controlled``: the autopilot does not command roll) or abs(q'_c) or abs(r'_c) above
``max_rate_command_rad_s`` (``above_limit``), a stamp after the scenario's ``t_max_s``
(``wrong_stamp``: a wall-clock stamp, which would never apply).

Run: ``ros2 run aerobee_sim autopilot_node --ros-args -p scenario:=controlled_rate_hold.yaml``.
"""
from __future__ import annotations

import json
import sys
from typing import Any, Optional

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from sensor_msgs.msg import FluidPressure, Imu, JointState
from std_msgs.msg import Float64, String

from aerobee_sim.control.lockstep import RateCommands
from aerobee_sim.interface import autopilot as rules
from aerobee_sim.interface import conversions, health, params, topics
from aerobee_sim.interface.autopilot import (check_programme, load_controlled_scenario,
                                             rate_command_from_flu)
from aerobee_sim.interface.params import ParameterError
from aerobee_sim.ros import diagnostics, node_params
from aerobee_sim.ros.qos import publisher_qos, stream_qos
from aerobee_sim.ros.startup import spin_until_signal

# The plain rules are re-exported: they were first defined here.
__all__ = ['check_programme', 'RateCommands', 'rate_command_from_flu',
           'load_controlled_scenario', 'AutopilotNode', 'main']

_stamp_ns = conversions.stamp_ns


def _vec(v: Any) -> tuple[float, float, float]:
    return (v.x, v.y, v.z)


class AutopilotNode(Node):
    """See the module docstring; the decisions are ``control.lockstep.LockstepControl``'s.
    ``model`` and ``points`` (the flight model and the design points of
    ``closed_loop.design_for``) may be given to skip the design at start-up (tests)."""

    def __init__(self, *, model: Any = None, points: Optional[list] = None,
                 node_name: str = 'autopilot_node', **node_kwargs: Any) -> None:
        super().__init__(node_name, **node_kwargs)
        self.settings = s = node_params.declare(self, params.AUTOPILOT)
        #: The frame id a rate_command must carry (prefixed as sim_node's frames).
        self.nonrolling_frame_id = topics.frame_id(
            topics.frame_prefix(s.frame_prefix, self.get_namespace()), s.nonrolling_frame_id)
        self.scenario = load_controlled_scenario(s.scenario)
        check_programme(s, self.scenario)
        self.rejections = health.Rejections()
        if points is None:
            self.get_logger().info('designing the gain schedule on the nominal flight ...')
            from aerobee_sim.control.closed_loop import design_for
            model, points = design_for(self.scenario)
        self.model = model
        self.logic = rules.make_lockstep(s, self.scenario, model, points)
        self.joint_names = conversions.fin_joint_names(self.scenario.vehicle.top.control,
                                                       model.n_panels)
        sensor = stream_qos(s.reliable_streams)
        self.pub = self.create_publisher(JointState, topics.FIN_COMMAND_TOPIC,
                                         publisher_qos('command'))
        self.create_subscription(String, topics.EVENTS_TOPIC, self._on_event,
                                 publisher_qos('events'))
        self.create_subscription(Float64, topics.MACH_TOPIC, self._on_mach, sensor)
        self.create_subscription(FluidPressure, topics.DYNAMIC_PRESSURE_TOPIC, self._on_qbar,
                                 sensor)
        self.create_subscription(Odometry, topics.ODOM_TOPIC, self._on_odom, sensor)
        if self.logic.rates_from_imu:
            self.create_subscription(Imu, topics.IMU_TOPIC, self._on_imu, sensor)
        self.create_subscription(Vector3Stamped, topics.RATE_COMMAND_TOPIC,
                                 self._on_rate_command, publisher_qos('command'))
        self.create_timer(0.05, self._try_command)     # a command held back by discovery
        self._pub_diagnostics = self.create_publisher(
            DiagnosticArray, health.DIAGNOSTICS_TOPIC, publisher_qos('diagnostics'))
        self.create_timer(health.DIAGNOSTICS_PERIOD_S, self._publish_diagnostics,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(
            f'{len(points)} design points, control period {s.control_period_s:g} s, '
            f'engaged from t = {s.engage_time_s:g} s')

    # -------------------------------------------------------------- the logic's state
    autopilot = property(lambda self: self.logic.autopilot)
    actuators = property(lambda self: self.logic.actuators)
    rate_commands = property(lambda self: self.logic.rate_commands)
    engaged = property(lambda self: self.logic.engaged)
    tower_clear = property(lambda self: self.logic.tower_clear)
    commands = property(lambda self: self.logic.commands)
    last = property(lambda self: self.logic.last)
    history = property(lambda self: self.logic.history)
    #: Rate commands refused since start, all reasons; the last one.
    rejected_commands = property(lambda self: self.rejections.total)
    last_rejection = property(lambda self: self.rejections.last)

    def rate_command_at(self, t_s: float, t_ns: int) -> tuple[float, float]:
        """The rate command (q'_c, r'_c) [rad/s, B' FRD] in force at a control instant."""
        return self.logic.rate_command_at(t_s, t_ns)

    # -------------------------------------------------------------- diagnostics
    def diagnostic_status(self) -> Any:
        """The autopilot's DiagnosticStatus now (``interface.autopilot.status``)."""
        return diagnostics.make_status(
            f'{self.get_name()}: control',
            *rules.status(self.logic, self.rejections, self.settings.rate_source))

    def _publish_diagnostics(self) -> None:
        self._pub_diagnostics.publish(diagnostics.make_array(
            self.get_clock().now().to_msg(), [self.diagnostic_status()]))

    # -------------------------------------------------------------- inputs
    def _on_event(self, msg: Any) -> None:
        try:
            name = json.loads(msg.data).get(topics.EVENT_KEY_EVENT)
        except (ValueError, AttributeError):
            return
        self.logic.on_event(name)

    def _on_rate_command(self, msg: Any) -> None:
        stamp_ns = _stamp_ns(msg.header.stamp)
        rates, reason, detail = rate_command_from_flu(
            _vec(msg.vector), msg.header.frame_id, self.nonrolling_frame_id,
            self.settings.max_rate_command_rad_s, stamp_ns * 1e-9,
            self.scenario.integration.t_max_s)
        if rates is not None:
            self.logic.rate_commands.add(stamp_ns, rates)
            return
        line = self.rejections.add(topics.RATE_COMMAND_TOPIC, reason, detail)
        if line is not None:
            self.get_logger().warning(line)

    def _on_mach(self, msg: Any) -> None:
        self.logic.on_mach(msg.data)
        self._try_command()

    def _on_qbar(self, msg: Any) -> None:
        self.logic.on_qbar(_stamp_ns(msg.header.stamp), msg.fluid_pressure)
        self._try_command()

    def _on_imu(self, msg: Any) -> None:
        o = msg.orientation
        self.logic.on_imu(_stamp_ns(msg.header.stamp),
                            conversions.flu_to_frd(_vec(msg.angular_velocity)),
                            conversions.q_ned_from_frd_wxyz((o.x, o.y, o.z, o.w)))
        self._try_command()

    def _on_odom(self, msg: Any) -> None:
        twist = msg.twist.twist
        self.logic.on_odom(_stamp_ns(msg.header.stamp),
                             conversions.flu_to_frd(_vec(twist.linear)),
                             conversions.flu_to_frd(_vec(twist.angular)))
        self._try_command()

    # -------------------------------------------------------------- the command
    def _try_command(self) -> None:
        # Held back until sim_node's fin_command reader is matched (the timer retries).
        if not self.logic.ready() or self.pub.get_subscription_count() == 0:
            return
        command = self.logic.command()
        if command.engaged_now:
            self.get_logger().info(f'autopilot engaged at t = {command.t_s:.3f} s')
        msg = JointState(name=list(self.joint_names), position=list(command.panels_rad))
        msg.header.stamp = Time(sec=command.stamp_ns // 1_000_000_000,
                                nanosec=command.stamp_ns % 1_000_000_000)
        self.pub.publish(msg)


def main(args: Optional[list] = None) -> int:
    """Console entry point; exit 2 on an invalid parameter or scenario
    (`startup.spin_until_signal`)."""
    return spin_until_signal('autopilot_node', args,
                             lambda: (AutopilotNode(), SingleThreadedExecutor()), ParameterError)


if __name__ == '__main__':
    sys.exit(main())

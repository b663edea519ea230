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
the dynamic pressure of the same stamp and a Mach sample of the same tick (one per odom) are in,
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

import collections
import json
import math
import sys
from typing import Any, Optional

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from sensor_msgs.msg import FluidPressure, Imu, JointState
from std_msgs.msg import Float64, String

from aerobee_sim.control.autopilot import Actuators, ScheduledAutopilot
from aerobee_sim.control.navigation import (RollIntegrator, body_frd_to_nonrolling,
                                            earth_rate_site_ned, earth_relative_rate)
from aerobee_sim.earth import earth_of
from aerobee_sim.interface import conversions, health, params, topics
from aerobee_sim.ros import diagnostics, node_params
from aerobee_sim.interface.params import ParameterError
from aerobee_sim.ros.qos import publisher_qos, stream_qos
from aerobee_sim.ros.startup import spin_until_signal

__all__ = ['check_programme', 'RateCommands', 'rate_command_from_flu',
           'load_controlled_scenario', 'AutopilotNode', 'main']

_TOL = 1e-6       # a stamp within this share of a period of k * period is the control instant
_stamp_ns = conversions.stamp_ns


def check_programme(settings: params.Values, scenario: Any) -> None:
    """A scenario rate programme and a parameter rate step are not both given."""
    if scenario.rate_programme is None:
        return
    for name in ('pitch_rate_command_rad_s', 'yaw_rate_command_rad_s'):
        if settings[name] != 0.0:
            raise ParameterError(name, 'the scenario has a rate_programme, which commands the '
                                       'rates; leave the parameter step at 0')


class RateCommands:
    """The ``rate_command`` messages accepted: each applies from its stamp [ns of sim time]
    until the next; :meth:`at` gives the one in force at a control instant (None: none yet)."""

    def __init__(self) -> None:
        self.pending: list[tuple[int, int, tuple[float, float]]] = []   # (stamp, seq, rates)
        self.active: Optional[tuple[float, float]] = None
        self._seq = 0

    def add(self, stamp_ns: int, rates: tuple[float, float]) -> None:
        self._seq += 1
        self.pending.append((stamp_ns, self._seq, rates))
        self.pending.sort()

    def at(self, t_ns: int) -> Optional[tuple[float, float]]:
        while self.pending and self.pending[0][0] <= t_ns:
            self.active = self.pending.pop(0)[2]
        return self.active

    def clear(self) -> None:
        self.pending.clear()
        self.active = None


def rate_command_from_flu(vector: tuple[float, float, float], frame_id: str,
                          nonrolling_frame_id: str, max_rate_rad_s: float, stamp_s: float = 0.0,
                          t_max_s: float = math.inf) -> tuple[Optional[tuple[float, float]],
                                                              str, str]:
    """((q'_c, r'_c) in B' FRD, '', '') for an acceptable rate_command vector (FLU axes of B',
    frame ``frame_id``) stamped ``stamp_s`` [s of sim time], else (None, reason, detail)."""
    if stamp_s > t_max_s:
        return None, 'wrong_stamp', (f'stamp {stamp_s:.9g} s is after the end of the simulation '
                                     f'(t_max_s {t_max_s:g} s): a wall-clock stamp? The stamp '
                                     'is the sim time from which the command applies (0: at once)')
    if frame_id != nonrolling_frame_id:
        return None, 'wrong_frame', (f"frame_id '{frame_id}' is not the non-rolling frame "
                                     f"'{nonrolling_frame_id}'")
    if not all(math.isfinite(c) for c in vector):
        return None, 'not_finite', f'non-finite component {tuple(vector)}'
    if vector[0] != 0.0:
        return None, 'roll_not_controlled', f'roll rate {vector[0]} rad/s: the autopilot ' \
                                            'commands pitch and yaw only (x must be 0)'
    _, q, r = conversions.flu_to_frd(vector)
    limit = max_rate_rad_s
    if max(abs(q), abs(r)) > limit:
        return None, 'above_limit', (f'|rate| {max(abs(q), abs(r)):g} rad/s exceeds '
                                     f'max_rate_command_rad_s = {limit:g}')
    return (float(q), float(r)), '', ''


def load_controlled_scenario(text: str) -> Any:
    """The scenario of the ``scenario`` parameter (resolved as sim_node resolves it), refused
    unless it can be flown by the rate autopilot."""
    path, scenario = params.load_scenario_file(text)
    if scenario.vehicle.top.control is None:
        raise ParameterError('scenario', f'{path.name}: the vehicle has no control section '
                                         '(the shipped controlled scenario: '
                                         'controlled_rate_hold.yaml, for sim_node too)')
    if scenario.frame != 'non_rolling':
        raise ParameterError('scenario', f'{path.name}: the rate autopilot works in the '
                             'non-rolling frame (frame: non_rolling)')
    return scenario


class AutopilotNode(Node):
    """See the module docstring. ``model`` and ``points`` (the flight model and the design
    points of ``closed_loop.design_for``) may be given to skip the design at start-up (tests)."""

    def __init__(self, *, model: Any = None, points: Optional[list] = None,
                 node_name: str = 'autopilot_node', **node_kwargs: Any) -> None:
        super().__init__(node_name, **node_kwargs)
        self.settings = s = node_params.declare(self, params.AUTOPILOT)
        #: The frame id a rate_command must carry (prefixed as sim_node's frames).
        self.nonrolling_frame_id = topics.frame_id(
            topics.frame_prefix(s.frame_prefix, self.get_namespace()), s.nonrolling_frame_id)
        self.scenario = load_controlled_scenario(s.scenario)
        check_programme(s, self.scenario)
        self.programme = self.scenario.rate_programme
        self.rate_commands = RateCommands()
        self.rejections = health.Rejections()
        if points is None:
            self.get_logger().info('designing the gain schedule on the nominal flight ...')
            from aerobee_sim.control.closed_loop import design_for
            model, points = design_for(self.scenario)
        self.model = model
        self.autopilot = ScheduledAutopilot(points)
        control = self.scenario.vehicle.top.control
        self.actuators = Actuators.of(control, model.n_panels)
        self.joint_names = conversions.fin_joint_names(control, model.n_panels)
        self._roll = RollIntegrator()
        self._odom: Optional[tuple] = None      # (stamp, t, v_frd, w_frd) awaiting a command
        self._odom_seq = self._mach_seq = 0
        self._mach = math.nan
        self._qbar: tuple[int, float] = (-1, math.nan)
        self.tower_clear = False
        self.engaged = False
        self.commands = 0
        self.last: dict = {}
        #: every command sent (the dicts of ``last``), for tests and tools
        self.history: collections.deque = collections.deque(maxlen=1_000_000)
        sensor = stream_qos(s.reliable_streams)
        self.pub = self.create_publisher(JointState, topics.FIN_COMMAND_TOPIC,
                                         publisher_qos('command'))
        self.create_subscription(String, topics.EVENTS_TOPIC, self._on_event,
                                 publisher_qos('events'))
        self.create_subscription(Float64, topics.MACH_TOPIC, self._on_mach, sensor)
        self.create_subscription(FluidPressure, topics.DYNAMIC_PRESSURE_TOPIC, self._on_qbar,
                                 sensor)
        self.create_subscription(Odometry, topics.ODOM_TOPIC, self._on_odom, sensor)
        self._use_imu = s.rate_source == 'imu'
        # (stamp, omega FRD wrt E, roll) of the last imu sample
        self._imu: tuple[int, tuple, float] = (-1, (math.nan,) * 3, math.nan)
        self._last_t: dict = {'odom': None, 'imu': None}     # for telling a reset
        if self._use_imu:
            self.earth_rate_ned = earth_rate_site_ned(earth_of(self.scenario))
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

    # -------------------------------------------------------------- diagnostics
    @property
    def rejected_commands(self) -> int:
        """Rate commands refused since start, all reasons."""
        return self.rejections.total

    def diagnostic_status(self) -> Any:
        """The autopilot's DiagnosticStatus now: engaged or not, commands sent, the rate
        source, the last command, the rejected rate commands by reason."""
        last = self.last or {}
        values: dict[str, Any] = {
            'engaged': self.engaged, 'commands_sent': self.commands,
            'rate_source': self.settings.rate_source,
            'control_period_s': self.settings.control_period_s,
            'last_command_t_s': float(last.get('t_s', math.nan)),
            'rejected_commands': self.rejected_commands,
            **self.rejections.as_values()}
        if self.rejected_commands:
            level, message = health.WARN, f'rejected: {self.rejections.last}'
        else:
            level = health.OK
            message = 'engaged' if self.engaged else 'waiting to engage'
        return diagnostics.make_status(f'{self.get_name()}: control', level, message,
                                       values)

    def _publish_diagnostics(self) -> None:
        self._pub_diagnostics.publish(diagnostics.make_array(
            self.get_clock().now().to_msg(), [self.diagnostic_status()]))

    # -------------------------------------------------------------- inputs
    def _on_event(self, msg: Any) -> None:
        try:
            name = json.loads(msg.data).get(topics.EVENT_KEY_EVENT)
        except (ValueError, AttributeError):
            return
        if name == 'tower_clear':
            self.tower_clear = True

    def _on_rate_command(self, msg: Any) -> None:
        v = msg.vector
        rates, reason, detail = rate_command_from_flu(
            (v.x, v.y, v.z), msg.header.frame_id, self.nonrolling_frame_id,
            self.settings.max_rate_command_rad_s, _stamp_ns(msg.header.stamp) * 1e-9,
            self.scenario.integration.t_max_s)
        if rates is None:
            line = self.rejections.add(topics.RATE_COMMAND_TOPIC, reason, detail)
            if line is not None:
                self.get_logger().warning(line)
            return
        self.rate_commands.add(_stamp_ns(msg.header.stamp), rates)

    def rate_command_at(self, t_s: float, t_ns: int) -> tuple[float, float]:
        """The rate command (q'_c, r'_c) [rad/s, B' FRD] in force at a control instant."""
        topic = self.rate_commands.at(t_ns)
        if topic is not None:
            return topic
        if self.programme is not None:
            return self.programme.rates_at(t_s)
        s = self.settings
        return ((s.pitch_rate_command_rad_s, s.yaw_rate_command_rad_s)
                if t_s >= s.rate_command_time_s - 1e-9 else (0.0, 0.0))

    def _on_mach(self, msg: Any) -> None:
        self._mach = float(msg.data)
        self._mach_seq += 1
        self._try_command()

    def _on_qbar(self, msg: Any) -> None:
        self._qbar = (_stamp_ns(msg.header.stamp), float(msg.fluid_pressure))
        self._try_command()

    def _on_imu(self, msg: Any) -> None:
        stamp_ns = _stamp_ns(msg.header.stamp)
        t = stamp_ns * 1e-9
        self._check_reset('imu', t)
        g, o = msg.angular_velocity, msg.orientation
        omega = earth_relative_rate(
            conversions.flu_to_frd((g.x, g.y, g.z)),
            conversions.q_ned_from_frd_wxyz((o.x, o.y, o.z, o.w)), self.earth_rate_ned)
        self._imu = (stamp_ns, omega, self._roll.add(t, omega[0]))
        self._try_command()

    def _check_reset(self, kind: str, t: float) -> None:
        """Time went back on a stream: the simulation was reset (once per reset, whichever
        stream shows it first)."""
        last = self._last_t[kind]
        if last is not None and t < last:
            self._reset()
        self._last_t[kind] = t

    def _on_odom(self, msg: Any) -> None:
        stamp = msg.header.stamp
        t = _stamp_ns(stamp) * 1e-9
        lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
        self._check_reset('odom', t)
        if not self._use_imu:
            # FLU x = FRD x: the roll rate keeps its sign.
            self._roll.add(t, float(ang.x))
        self._odom_seq += 1
        period = self.settings.control_period_s
        k = round(t / period)
        if abs(t - k * period) > _TOL * period:
            return
        self._odom = (stamp, t, conversions.flu_to_frd((lin.x, lin.y, lin.z)),
                      conversions.flu_to_frd((ang.x, ang.y, ang.z)), self._roll.roll_rad)
        self._try_command()

    def _reset(self) -> None:
        self._roll = RollIntegrator()
        self.autopilot.reset()
        self.actuators.reset()
        self.engaged = self.tower_clear = False
        self.rate_commands.clear()
        self._last_t = {'odom': None, 'imu': None}
        self._imu = (-1, (math.nan,) * 3, math.nan)
        # _odom_seq / _mach_seq run on: one of each per tick, across resets too

    # -------------------------------------------------------------- the command
    def _try_command(self) -> None:
        if self._odom is None:
            return
        stamp, t, v_frd, w_frd, roll = self._odom
        if self._qbar[0] != _stamp_ns(stamp) or self._mach_seq < self._odom_seq:
            return
        if self._use_imu:
            if self._imu[0] != _stamp_ns(stamp):
                return      # the gyro of this tick (and its roll increment) not in yet
            _, w_frd, roll = self._imu
        if self.pub.get_subscription_count() == 0:
            return      # sim_node's fin_command reader not matched yet: retried by the timer
        self._odom = None
        s = self.settings
        if not self.engaged and self.tower_clear and t >= s.engage_time_s - 1e-9:
            self.engaged = True
            self.get_logger().info(f'autopilot engaged at t = {t:.3f} s')
        panels = (0.0,) * len(self.joint_names)
        d_pitch = d_yaw = 0.0
        v_nr = body_frd_to_nonrolling(v_frd, roll)
        w_nr = body_frd_to_nonrolling(w_frd, roll)
        cmd = self.rate_command_at(t, _stamp_ns(stamp))
        if self.engaged:
            d_pitch, d_yaw = self.autopilot.update(
                (v_nr[1], v_nr[2], w_nr[1], w_nr[2]), cmd, self._mach, self._qbar[1],
                s.control_period_s)
            panels = self.actuators.step(self.model.control.mix(d_pitch, d_yaw, 0.0, roll),
                                         s.control_period_s)
        msg = JointState()
        msg.header.stamp = stamp
        msg.name = list(self.joint_names)
        msg.position = [float(d) for d in panels]
        self.pub.publish(msg)
        self.commands += 1
        self.last = {'t_s': t, 'x_sp': (v_nr[1], v_nr[2], w_nr[1], w_nr[2]),
                     'rate_command': tuple(cmd),
                     'mach': self._mach, 'qbar_pa': self._qbar[1],
                     'delta_pitch_rad': d_pitch, 'delta_yaw_rad': d_yaw,
                     'panels_rad': tuple(panels), 'roll_rad': roll,
                     'saturated': bool(self.actuators.saturated) if self.engaged else False}
        self.history.append(self.last)



def main(args: Optional[list] = None) -> int:
    """Console entry point; exit 2 on an invalid parameter or scenario
    (`startup.spin_until_signal`)."""
    return spin_until_signal('autopilot_node', args,
                             lambda: (AutopilotNode(), SingleThreadedExecutor()), ParameterError)


if __name__ == '__main__':
    sys.exit(main())

"""What sim_node does with a command, a service call, a parameter change, without ROS.

``SimLogic`` owns the run: the settings, the scenario and the core simulator it flies, the core
real-time stepper, the sensor models, the command limits and rejections, the start-up gates and
the one-/clock-source guard. The node (``aerobee_sim.ros.sim_node``) turns messages into the
plain values these methods take and publishes what they decide; a test drives them with fakes.

Two ports are handed in, duck-typed: ``logger`` (``info`` / ``warning`` / ``error``, with
rclpy's ``throttle_duration_sec``; each call site here keeps one severity, as rclpy requires)
and, once the node has made them, ``streams`` (the publishers: ``pub_clock``, ``pub_bodies``,
``stop_clock``, ``add_bodies``, ``set_sensor_error``, ``readers``,
``controller_streams_matched``).
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Callable, Optional, Sequence

from aerobee_sim.interface import commands, conversions, health, pacing, params, topics
from aerobee_sim.interface.clock_guard import ClockGuard
from aerobee_sim.interface.params import ParameterError

__all__ = ['SimLogic', 'Applied', 'default_simulator_factory', 'REBUILT']

#: Logged when a NOT_IN_FLIGHT change has rebuilt the simulator.
REBUILT = 'parameters changed: simulator rebuilt at t = 0, on the tower (launch service to ignite)'


def default_simulator_factory(scenario: Any, auto_launch: bool) -> Any:
    """The core ``Simulator`` of ``scenario``."""
    from aerobee_sim.simulation.simulator import Simulator
    return Simulator(scenario, auto_launch=auto_launch)


@dataclass(frozen=True)
class Applied:
    """An accepted parameter change now in use: whether it rebuilt the simulator, and the new
    tick period [s] of the stepping timer (None when unchanged)."""

    rebuilt: bool
    tick_period_s: Optional[float]


class SimLogic:
    """The run of one sim_node: validated ``settings`` (``params.validate``),
    ``factory(scenario, auto_launch)`` building the simulator, the node's ``logger`` and
    ``namespace``; ``clock`` is the wall clock [s] (tests pass a fake). Raises
    ``ParameterError`` naming the parameter the scenario or the simulator refuses."""

    def __init__(self, settings: params.Settings, factory: Optional[Callable[[Any, bool], Any]],
                 logger: Any, namespace: str = '/',
                 clock: Callable[[], float] = time.monotonic) -> None:
        from aerobee_sim.sensors.suite import SensorSuite
        self.settings, self.logger, self.clock = settings, logger, clock
        self._factory = factory or default_simulator_factory
        self.scenario = params.build_scenario(settings)
        try:
            self.sim = self._factory(self.scenario, bool(settings['auto_launch']))
        except ParameterError:
            raise
        except Exception as err:  # noqa: BLE001 - the core names the cause; report it as a param
            raise ParameterError('scenario', f'the simulator refused the scenario: {err}') from err
        self.changes = params.ParameterChanges(settings)
        # Frame ids as published and checked: prefixed (several rockets in one graph).
        self.frame_prefix: str = topics.frame_prefix(settings['frame_prefix'], namespace)
        self.frames: tuple[str, str, str] = tuple(
            topics.frame_id(self.frame_prefix, settings[n])
            for n in ('world_frame_id', 'body_frame_id', 'imu_frame_id'))
        self.rejections = health.Rejections(clock=clock)   # throttled on the wall clock given
        self.fin_commands = 0          # accepted fin_command messages
        #: Why the node must end (clock_conflict 'stop'); '' while it runs on.
        self.exit_reason = ''
        # The core sensor models, chosen once here (IMU, barometer, GNSS; docs/ros_interface.md).
        self.sensors = SensorSuite(params.sensor_suite_spec(settings))
        self._fin_interface()
        self.streams: Any = None
        self.clock_guard: Optional[ClockGuard] = None
        self.stepper: Any = None

    # ------------------------------------------------------------------------------ set-up
    def attach(self, streams: Any) -> None:
        """The node's publishers are made: the /clock guard knows whether it publishes."""
        self.streams = streams
        self.clock_guard = ClockGuard(self.settings['clock_conflict'],
                                      streams.pub_clock is not None)

    def start(self, other_clocks: Sequence[str], output: Any, lockstep_what: str,
              pace_window_ticks: int = pacing.PACE_WINDOW_TICKS) -> None:
        """Refuse another /clock source (``stop``), build the start-up gates and the core
        stepper (handing out to ``output``) and apply the ANY_TIME settings."""
        s = self.settings
        refusal = self.clock_guard.startup_refusal(other_clocks)
        if refusal:
            raise ParameterError('clock_conflict', refusal)
        self.clock_conflict_seen(other_clocks)
        self.match_gate = pacing.MatchGate(s['wait_for_subscribers'])
        self.lockstep = bool(s['lockstep_control'])
        if self.lockstep and not self.fin_names:
            raise ParameterError('lockstep_control', 'the vehicle of the scenario has no control '
                                 'surfaces (no control section): nothing to lock-step with')
        self._pace_window_ticks = pace_window_ticks
        self.stepper = params.make_stepper(
            self.sim, s, output, pace_window_ticks, lockstep_what,
            # The spent top stage after the payload separation is the body odom carries on.
            lambda sim, body: body.name not in self.streams.pub_bodies,
            # One wall clock: the lock-step wait, the pacers' acknowledgements and the status
            # are read with it (lockstep_wait_s, pace_ack, status).
            self.clock)
        self.apply_runtime_settings(s)
        self.diag = health.SimDiagnostics(self.sim.t_s, 1.0 / float(s['diagnostics_rate_hz']),
                                          self.clock)

    def _fin_interface(self) -> None:
        """Panel names and position limit of the scenario's vehicle (none: no control)."""
        control = self.scenario.vehicle.top.control
        self.fin_limit_rad = None if control is None else float(control.max_deflection_rad)
        self.fin_names = conversions.fin_joint_names(control, self.sim.n_panels)

    def apply_runtime_settings(self, settings: params.Settings) -> None:
        """Hand the ANY_TIME parameters to the command checks, sensors and stepper."""
        self.limits = commands.Limits.of(settings)
        spec = params.sensor_suite_spec(settings)   # FLU IMU biases -> core FRD, once per change
        self.sensors.reconfigure(spec)
        self.streams.set_sensor_error(spec)
        params.configure_stepper(self.stepper, settings, self._pace_window_ticks)

    # ------------------------------------------------------------------------------ state
    @property
    def paused(self) -> bool:
        return self.stepper.paused

    @paused.setter
    def paused(self, value: bool) -> None:
        self.stepper.pause() if value else self.stepper.resume()

    def in_flight(self) -> bool:
        """Launched and not yet at impact or failed: unsafe to change the scenario."""
        return self.stepper.in_flight()

    def lockstep_timeouts(self) -> int:
        """Lock-step waits that outlasted lockstep_timeout_s."""
        return 0 if self.stepper.lockstep is None else self.stepper.lockstep.timeouts

    def lockstep_wait_s(self) -> float:
        """Wall time [s] the current lock-step wait has lasted (0 when not waiting)."""
        gate = self.stepper.lockstep
        return 0.0 if gate is None else gate.wait_s(self.clock())

    def flight_phase(self) -> str:
        """'waiting_for_subscribers', or the core stepper's phase (docs/ros_interface.md)."""
        return health.node_phase(self.stepper.phase(), self.match_gate.open)

    def status(self) -> tuple[int, str, dict]:
        """(level, message, values) of the /diagnostics status now (``health.SimDiagnostics``)."""
        sampled = health.SimHealth.of_stepper(
            self.stepper, self.flight_phase(), self.clock(),
            self.streams.pub_clock is not None, self.clock_guard.conflict)
        return self.diag.status(sampled, self.rejections)

    # ------------------------------------------------------------------------------ start-up holds
    def subscribers_matched(self) -> bool:
        """wait_for_subscribers (``pacing.MatchGate`` on the writers' matched readers); the
        stepper re-anchors when the gate opens, so the wait is not caught up."""
        readers, gate = self.streams.readers(), self.match_gate
        if not gate.passes(readers, self.clock()):
            self.logger.info(
                f'waiting for {gate.n_readers} matched reader(s) of every stream before '
                f"starting; short: {', '.join(gate.unmatched(readers))}",
                throttle_duration_sec=10.0)
            return False
        if gate.short:
            self.logger.warning(f'starting with fewer than {gate.n_readers} matched '
                                f"reader(s) on {', '.join(gate.short)} after {gate.wait_s:g} s")
        else:
            self.logger.info('subscribers matched on every stream: starting the simulation')
        self.stepper.reanchor()
        return True

    def controller_matched(self, fin_command_publishers: int) -> bool:
        """Lock-step start: a fin_command publisher and the controller's streams subscribed, so
        the first instant is not lost to discovery (the wait would then never end)."""
        if fin_command_publishers > 0 and self.streams.controller_streams_matched():
            return True
        self.logger.info(
            'lock-step: waiting for a controller (a fin_command publisher and subscribers of '
            'odom, air/mach, air/dynamic_pressure) before starting', throttle_duration_sec=10.0)
        return False

    def _can_step(self) -> bool:
        return not self.stepper.paused and not self.stepper.halted

    def pace_ack(self, who: str, stamp_s: float) -> bool:
        """A pacer's acknowledgement; True when the node should tick at once (as fast as
        possible and held by the pace gate) rather than at the next timer tick."""
        stepper = self.stepper
        stepper.pace.ack(who or '?', stamp_s, self.clock())
        return stepper.pace_blocked and stepper.config.real_time_factor == 0.0 \
            and self._can_step()

    # ------------------------------------------------------------------------------ /clock
    def clock_conflict_seen(self, others: Sequence[str]) -> None:
        """/clock has one source (``ClockGuard``): stop publishing it, or end the node."""
        verdict = self.clock_guard.verdict(others)
        if verdict is None:
            return
        self.streams.stop_clock()
        if verdict.stop:
            self.exit_reason = verdict.message
            if self.stepper is not None:     # at start-up 'stop' has refused already
                self.stepper.pause()
        self.logger.error(verdict.message)

    # ------------------------------------------------------------------------------ commands
    def _take(self, what: str, checked: tuple[Any, str, str]) -> Any:
        """A checked command's value, or None once its rejection is counted and logged."""
        value, kind, detail = checked
        if value is None:
            line = self.rejections.add(what, kind, detail)
            if line is not None:
                self.logger.warning(line)
        return value

    def spin_command(self, rate_rad_s: float) -> None:
        """``spin_command``: the roll rate [rad/s] to the core, or a counted rejection."""
        rate = self._take(topics.SPIN_COMMAND_TOPIC,
                          commands.spin_command(rate_rad_s, self.limits.max_spin_rad_s))
        if rate is not None:
            self.sim.set_spin_command(rate)

    def disturbance(self, frame_id: str, force_flu: commands.Vec3,
                    torque_flu: commands.Vec3) -> None:
        """``disturbance``: the FLU wrench, as FRD, to the core, or a counted rejection."""
        wrench = self._take(topics.DISTURBANCE_TOPIC, commands.disturbance(
            frame_id, self.frames[1], force_flu, torque_flu,
            self.limits.max_force_n, self.limits.max_torque_nm))
        if wrench is not None:
            self.sim.set_disturbance(*wrench)

    def wind(self, frame_id: str, wind_enu: commands.Vec3) -> None:
        """``wind``: the ENU wind, as NED, to the core, or a counted rejection."""
        wind_ned = self._take(topics.WIND_TOPIC, commands.wind(
            frame_id, self.frames[0], wind_enu, self.limits.max_wind_m_s))
        if wind_ned is not None:
            self.sim.set_wind(wind_ned)

    def fin_command(self, names: Sequence[str], positions: Sequence[float],
                    stamp_ns: int) -> bool:
        """``fin_command``: the deflections to the core, or a counted rejection; True when it
        is the command the lock-step awaits and the node should step on at once."""
        stepper = self.stepper
        panels = self._take(topics.FIN_COMMAND_TOPIC, commands.fin_command(
            names, positions, self.fin_names, self.fin_limit_rad,
            stepper.command_refusal(stamp_ns)))     # lock-step: the awaited stamp only
        if panels is None:
            return False
        self.sim.set_fin_deflection(panels)
        self.fin_commands += 1
        awaited = stepper.lockstep is not None and stepper.lockstep.accept(stamp_ns)
        return awaited and self._can_step()

    # ------------------------------------------------------------------------------ services
    def reset(self) -> tuple[bool, str]:
        """``reset``: (success, message); the stepper keeps its pause state."""
        try:
            self.stepper.reset()
        except Exception as err:  # noqa: BLE001 - report, keep serving
            return False, f'reset failed: {err}'
        self.sensors.reset()           # the barometer's lag and GNSS error restart too
        self.diag.restart(self.sim.t_s)
        self.logger.info('reset to the initial state')
        return True, f't = {self.sim.t_s:g} s' + (' (paused)' if self.paused else '')

    def reset_simulation(self) -> None:
        """Gazebo's ``reset_simulation``: a reset whose failure, with no reply to carry it
        (std_srvs/Empty), is logged."""
        ok, message = self.reset()
        if not ok:
            self.logger.error(f'reset_simulation: {message}')

    def pause(self, pause: bool) -> tuple[bool, str]:
        """``pause`` (true) / resume (false): (success, message)."""
        self.paused = pause
        state = 'paused' if self.paused else 'running'
        return True, f'{state} at t = {self.sim.t_s:.3f} s'

    def launch(self) -> tuple[bool, str]:
        """``launch``: ignite the flight on the tower (the core stepper's answer)."""
        return self.stepper.launch()

    # ------------------------------------------------------------------------------ parameters
    def resolved_updates(self) -> list[tuple[str, Any]]:
        """(name, value in use) of the parameters "from the scenario": shown back to the user
        (``ros2 param get elevation_deg`` says 86.0, not nan)."""
        return params.resolved_updates(self.scenario, self.changes.from_scenario)

    def check_change(self, values: Any, changed: Sequence[tuple[str, Any]]) -> Optional[str]:
        """Why the change is refused (mid-flight, invalid), or None (``ParameterChanges``)."""
        return self.changes.check(values, changed, self.scenario, self.in_flight(), self.sim.t_s)

    def apply_change(self) -> Optional[Applied]:
        """Put the accepted change in use (None when there is none, or the simulator refuses
        the rebuilt scenario: the previous one flies on)."""
        pending = self.changes.take()
        if pending is None:
            return None
        if pending.rebuild:
            # Built on the tower whatever auto_launch says: a parameter set when not in flight
            # never ignites a flight by itself (the launch service, or reset with auto_launch,
            # does).
            try:
                sim = self._factory(pending.scenario, False)
            except Exception as err:  # noqa: BLE001
                self.logger.error(f'new scenario rejected by the simulator: {err}; '
                                  'keeping the previous one')
                return None
            self.sim, self.scenario = sim, pending.scenario
            self._fin_interface()
            self.streams.add_bodies(topics.separated_bodies(pending.scenario.vehicle))
            self.sensors.reset()
        old_period = params.tick_period_s(self.settings)
        self.settings = settings = pending.settings
        self.apply_runtime_settings(settings)
        self.changes.applied(pending)
        if pending.rebuild:
            params.rebuild_stepper(self.stepper, self.sim, settings)
            self.diag.restart(self.sim.t_s)
        period = params.tick_period_s(settings)
        return Applied(pending.rebuild, None if period == old_period else period)

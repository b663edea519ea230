"""The rate autopilot in lock-step with a stepping simulation, fed sample by sample (no ROS).

``LockstepControl`` takes the published state as plain samples (stamps in integer nanoseconds
of sim time, vectors in body FRD) and decides what autopilot_node sends on ``fin_command``:

* a control instant is an odom stamp within ``INSTANT_TOL`` of a period of k *
  ``period_s``;
* its command is computed once every input of that instant is in: the dynamic pressure of the
  same stamp, the Mach sample of the same air-data tick (sim_node publishes one Mach with each
  dynamic pressure; the air data may run slower than odom) and, with rates from the IMU, the
  gyro of the same stamp; then it is consumed (:meth:`LockstepControl.command`);
* the controller flies from the first instant with t >= ``engage_time_s`` after ``tower_clear``
  (zero panels before, as ``closed_loop.fly``);
* time going back on the odom or imu stream is a reset of the simulation: everything starts
  again (once, whichever stream shows it first);
* the rate command at an instant is the first of: the ``rate_command`` messages accepted
  (:class:`RateCommands`), the scenario's programme, the parameter step.

The roll angle phi of the body relative to B' is integrated from the roll rate of every sample
(``navigation.RollIntegrator``), the inputs are rotated into B' by it (thesis eq 2.3,
``navigation.body_frd_to_nonrolling``) and the IMU's gyro has the Earth's rate removed
(``navigation.earth_relative_rate``).
"""
from __future__ import annotations

import collections
import math
from dataclasses import dataclass
from typing import Any, Callable, Optional, Sequence

from aerobee_sim.control.navigation import (RollIntegrator, body_frd_to_nonrolling,
                                            earth_relative_rate)

__all__ = ['INSTANT_TOL', 'is_control_instant', 'RateCommands', 'RateStep', 'Command',
           'LockstepControl']

Vec3 = tuple[float, float, float]
Rates = tuple[float, float]
#: a stamp within this share of a period of k * period is the control instant
INSTANT_TOL = 1e-6
_T_EPS_S = 1e-9     # sim-time comparisons (engagement, the step) forgive rounding of the stamp


def is_control_instant(t_s: float, period_s: float) -> bool:
    """t is k * period (k an integer) within ``INSTANT_TOL`` of a period."""
    return abs(t_s - round(t_s / period_s) * period_s) <= INSTANT_TOL * period_s


class RateCommands:
    """The ``rate_command`` messages accepted: each applies from its stamp [ns of sim time]
    until the next; :meth:`at` gives the one in force at a control instant (None: none yet)."""

    def __init__(self) -> None:
        self.pending: list[tuple[int, int, Rates]] = []   # (stamp, seq, rates)
        self.active: Optional[Rates] = None
        self._seq = 0

    def add(self, stamp_ns: int, rates: Rates) -> None:
        self._seq += 1      # with the same stamp the later message wins
        self.pending.append((stamp_ns, self._seq, rates))
        self.pending.sort()

    def at(self, t_ns: int) -> Optional[Rates]:
        while self.pending and self.pending[0][0] <= t_ns:
            self.active = self.pending.pop(0)[2]
        return self.active

    def clear(self) -> None:
        self.pending.clear()
        self.active = None


@dataclass(frozen=True)
class RateStep:
    """The parameter step: (q'_c, r'_c) [rad/s] from ``time_s`` on, zero before."""

    time_s: float = 0.0
    q_rad_s: float = 0.0
    r_rad_s: float = 0.0

    def rates_at(self, t_s: float) -> Rates:
        return (self.q_rad_s, self.r_rad_s) if t_s >= self.time_s - _T_EPS_S else (0.0, 0.0)


@dataclass(frozen=True)
class Command:
    """What to send for one control instant: the panel deflections [rad] stamped ``stamp_ns``;
    ``record`` the controller's inputs and outputs (``LockstepControl.last``); ``engaged_now``
    True at the instant the autopilot engaged."""

    stamp_ns: int
    t_s: float
    panels_rad: tuple[float, ...]
    record: dict
    engaged_now: bool


class LockstepControl:
    """See the module docstring. ``autopilot``: ``update(x_sp, rates, mach, qbar, dt) ->
    (delta_pitch, delta_yaw)`` and ``reset()`` (``ScheduledAutopilot``); ``actuators``:
    ``step(panels, dt)``, ``saturated``, ``reset()`` (``Actuators``); ``mix(d_pitch, d_yaw,
    d_roll, roll) -> panels`` (``ControlEffectiveness.mix``). ``earth_rate_ned`` not None: the
    rates and the roll rate come from the imu gyro less it, else from the odom twist."""

    def __init__(self, autopilot: Any, actuators: Any, mix: Callable, n_panels: int,
                 period_s: float, engage_time_s: float = 0.0, step: RateStep = RateStep(),
                 programme: Any = None, earth_rate_ned: Optional[Vec3] = None,
                 history: int = 1_000_000) -> None:
        self.autopilot, self.actuators, self._mix = autopilot, actuators, mix
        self.n_panels, self.period_s, self.engage_time_s = n_panels, period_s, engage_time_s
        self.step, self.programme, self.earth_rate_ned = step, programme, earth_rate_ned
        self.rate_commands = RateCommands()
        self.tower_clear = self.engaged = False
        self.commands = self.resets = 0
        self.last: dict = {}
        #: every command sent (the dicts of ``last``), for tests and tools
        self.history: collections.deque = collections.deque(maxlen=history)
        # one Mach with each dynamic pressure (the same air-data tick): a Mach count behind the
        # qbar's is not in yet. Not per odom sample: air data may be published at a lower rate.
        self._qbar_seq = self._mach_seq = 0     # run on across resets
        self._mach = math.nan
        self._qbar: tuple[int, float] = (-1, math.nan)      # (stamp, qbar) of the last tick
        self._odom: Optional[tuple] = None      # (stamp, t, v_frd, w_frd, roll) awaiting
        self._clear()

    @property
    def rates_from_imu(self) -> bool:
        return self.earth_rate_ned is not None

    def _clear(self) -> None:
        self._roll = RollIntegrator()
        # an instant of the run before a reset is not commanded (the air data are kept: the new
        # run's first tick publishes them before the odom and imu that show the reset)
        self._odom = None
        self._imu: tuple[int, Vec3, float] = (-1, (math.nan,) * 3, math.nan)
        self._last_t: dict = {'odom': None, 'imu': None}

    # -------------------------------------------------------------- inputs
    def on_event(self, name: Optional[str]) -> None:
        if name == 'tower_clear':
            self.tower_clear = True

    def on_mach(self, mach: float) -> None:
        self._mach = float(mach)
        self._mach_seq += 1

    def on_qbar(self, stamp_ns: int, qbar_pa: float) -> None:
        self._qbar = (stamp_ns, float(qbar_pa))
        self._qbar_seq += 1

    def on_imu(self, stamp_ns: int, gyro_frd: Sequence[float],
               q_ned_from_frd: Sequence[float]) -> None:
        """A gyro sample (body FRD, relative to inertial space) and the attitude (w, x, y, z)."""
        t = stamp_ns * 1e-9
        self._check_reset('imu', t)
        omega = earth_relative_rate(gyro_frd, q_ned_from_frd, self.earth_rate_ned or (0.0,) * 3)
        self._imu = (stamp_ns, omega, self._roll.add(t, omega[0]))

    def on_odom(self, stamp_ns: int, v_frd: Vec3, w_frd: Vec3) -> None:
        """The body velocity [m/s] and angular velocity [rad/s] (FRD, relative to the Earth)."""
        t = stamp_ns * 1e-9
        self._check_reset('odom', t)
        if not self.rates_from_imu:
            self._roll.add(t, float(w_frd[0]))
        if is_control_instant(t, self.period_s):
            self._odom = (stamp_ns, t, tuple(v_frd), tuple(w_frd), self._roll.roll_rad)

    def _check_reset(self, kind: str, t: float) -> None:
        last = self._last_t[kind]
        if last is not None and t < last:
            self.reset()
        self._last_t[kind] = t

    def reset(self) -> None:
        """The simulation started again: the controller, actuators, roll, engagement and rate
        commands too."""
        self.resets += 1
        self._clear()
        self.autopilot.reset()
        self.actuators.reset()
        self.engaged = self.tower_clear = False
        self.rate_commands.clear()

    # -------------------------------------------------------------- the command
    def rate_command_at(self, t_s: float, t_ns: int) -> Rates:
        """The rate command (q'_c, r'_c) [rad/s, B' FRD] in force at a control instant."""
        topic = self.rate_commands.at(t_ns)
        if topic is not None:
            return topic
        if self.programme is not None:
            return self.programme.rates_at(t_s)
        return self.step.rates_at(t_s)

    def ready(self) -> bool:
        """Every input of the pending control instant is in."""
        if self._odom is None:
            return False
        stamp = self._odom[0]
        if self._qbar[0] != stamp or self._mach_seq < self._qbar_seq:
            return False
        return not self.rates_from_imu or self._imu[0] == stamp

    def command(self) -> Optional[Command]:
        """The command of the pending control instant (consumed), or None when not ready."""
        if not self.ready():
            return None
        stamp, t, v_frd, w_frd, roll = self._odom
        self._odom = None
        if self.rates_from_imu:
            _, w_frd, roll = self._imu
        engaged_now = (not self.engaged and self.tower_clear
                       and t >= self.engage_time_s - _T_EPS_S)
        self.engaged = self.engaged or engaged_now
        panels = (0.0,) * self.n_panels
        d_pitch = d_yaw = 0.0
        v_nr = body_frd_to_nonrolling(v_frd, roll)
        w_nr = body_frd_to_nonrolling(w_frd, roll)
        x_sp = (v_nr[1], v_nr[2], w_nr[1], w_nr[2])
        cmd = self.rate_command_at(t, stamp)
        if self.engaged:
            d_pitch, d_yaw = self.autopilot.update(x_sp, cmd, self._mach, self._qbar[1],
                                                   self.period_s)
            panels = self.actuators.step(self._mix(d_pitch, d_yaw, 0.0, roll), self.period_s)
        panels = tuple(float(d) for d in panels)
        self.commands += 1
        self.last = {'t_s': t, 'x_sp': x_sp, 'rate_command': tuple(cmd),
                     'mach': self._mach, 'qbar_pa': self._qbar[1],
                     'delta_pitch_rad': d_pitch, 'delta_yaw_rad': d_yaw,
                     'panels_rad': panels, 'roll_rad': roll,
                     'saturated': bool(self.actuators.saturated) if self.engaged else False}
        self.history.append(self.last)
        return Command(stamp, t, panels, self.last, engaged_now)

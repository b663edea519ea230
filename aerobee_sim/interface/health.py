"""``/diagnostics`` (diagnostic_msgs/DiagnosticArray) of sim_node and recorder_node.

Both nodes publish one ``DiagnosticStatus`` a second on the absolute topic ``/diagnostics`` (the
topic ``diagnostic_aggregator`` and ``rqt_robot_monitor`` read), reliable, keep last 10 (the
``diagnostic_updater`` default). The key names of every status are listed in
docs/ros_interface.md (sim_node) and docs/recorder.md (recorder_node). Values are strings, as
``diagnostic_msgs/KeyValue`` requires: numbers are written with ``repr`` precision so a reader can
parse them back exactly.

sim_node's status is assembled here from plain values (``SimHealth``, ``sim_status``,
``SimDiagnostics``), so its levels and keys are tested without DDS; the node only samples its core
stepper into a ``SimHealth`` and publishes the message.
"""
from __future__ import annotations

import math
import time
from collections import Counter
from dataclasses import dataclass
from typing import Any, Callable, Optional

from aerobee_sim.interface.topics import DIAGNOSTICS_TOPIC
from aerobee_sim.simulation.realtime import LATE_FRACTION, Throttle

__all__ = ['DIAGNOSTICS_TOPIC', 'DIAGNOSTICS_PERIOD_S', 'OK', 'WARN', 'ERROR', 'format_value',
           'RateWindow', 'Rejections', 'node_phase', 'LockstepHealth',
           'SimHealth', 'sim_status', 'SimDiagnostics']

DIAGNOSTICS_PERIOD_S = 1.0

# diagnostic_msgs/DiagnosticStatus levels (bytes in the message).
OK, WARN, ERROR = 0, 1, 2


def format_value(value: Any) -> str:
    """A KeyValue value: floats with full precision ('nan' when not finite), bools lower case."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else 'nan'
    return str(value)


class RateWindow:
    """Sim seconds per wall second between two calls of ``sample`` (the achieved real-time
    factor over the last diagnostics period)."""

    def __init__(self, sim_t_s: float, clock: Callable[[], float] = time.monotonic) -> None:
        self._clock = clock
        self._wall = clock()
        self._sim = sim_t_s

    def restart(self, sim_t_s: float) -> None:
        self._wall = self._clock()
        self._sim = sim_t_s

    def sample(self, sim_t_s: float) -> float:
        now = self._clock()
        elapsed = now - self._wall
        factor = (sim_t_s - self._sim) / elapsed if elapsed > 0 else math.nan
        self._wall, self._sim = now, sim_t_s
        return factor


class Rejections:
    """Rejected commands counted by topic and reason (``'spin_command: not_finite'``), with the
    last one and a log line throttled per topic and reason: the first of each reason is always
    logged, later ones at most once per ``period_s`` with the number held back."""

    def __init__(self, period_s: float = 1.0, clock=time.monotonic) -> None:
        self.counts: Counter[str] = Counter()
        self.last = ''
        self._throttle = Throttle(period_s, clock)

    def add(self, topic: str, reason: str, detail: str = '') -> str | None:
        """Count one rejection (``reason``: a short name, 'not_finite'); the line to log, or None
        while that topic and reason are throttled."""
        key = f'{topic}: {reason}'
        self.counts[key] += 1
        self.last = f'{topic}: {detail or reason}'
        held = self._throttle.allow(key)
        if held is None:
            return None
        more = f' ({held} more of this kind not logged)' if held else ''
        return f'rejected {topic}: {detail or reason}{more}'

    @property
    def total(self) -> int:
        return sum(self.counts.values())

    def as_values(self) -> dict[str, int]:
        """``{'rejected spin_command: not_finite': 3, ...}``, sorted by key."""
        return {f'rejected {key}': n for key, n in sorted(self.counts.items())}


# --- sim_node's status ----------------------------------------------------------------------------
#: Phases in which the simulation is not expected to advance (no "cannot keep up" then).
_IDLE_PHASES = ('error', 'paused', 'waiting_for_subscribers', 'waiting_for_pacers', 'impact')


def node_phase(core_phase: str, subscribers_matched: bool) -> str:
    """sim_node's phase: the core stepper's (``tower``, ``free``, ``paused``, ``error``...), or
    ``waiting_for_subscribers`` while the ``wait_for_subscribers`` gate is shut (an error wins)."""
    if core_phase != 'error' and not subscribers_matched:
        return 'waiting_for_subscribers'
    return core_phase


@dataclass(frozen=True)
class LockstepHealth:
    """The lock-step gate now: the sim time [s] whose fin_command it waits for (nan when not
    waiting), the wall time [s] of that wait, the waits that outlasted ``timeout_s`` so far."""

    waiting_for_s: float
    wait_s: float
    timeouts: int
    timeout_s: float


@dataclass(frozen=True)
class SimHealth:
    """What sim_node's status reports, as plain values (sampled from the core stepper by
    ``of_stepper``, or written by a test)."""

    phase: str
    halted: bool
    sim_time_s: float
    real_time_factor: float
    catch_up_dropped_s: float = 0.0
    catch_up_drops: int = 0
    pacers: int = 0
    pacers_required: int = 0
    pace_slowest_s: float = math.nan
    pacers_lost: tuple[str, ...] = ()
    publishing_clock: bool = True
    clock_conflict: str = ''
    lockstep: Optional[LockstepHealth] = None

    @classmethod
    def of_stepper(cls, stepper: Any, phase: str, now_s: float, publishing_clock: bool,
                   clock_conflict: str) -> 'SimHealth':
        """Sample a core ``realtime.RealTimeStepper`` (its pace and lock-step gates) at wall time
        ``now_s``."""
        pace, gate = stepper.pace, stepper.lockstep
        slowest = pace.slowest_s()
        lockstep = None if gate is None else LockstepHealth(
            math.nan if gate.since is None else gate.want_s, gate.wait_s(now_s), gate.timeouts,
            gate.timeout_s)
        return cls(phase=phase, halted=stepper.halted, sim_time_s=float(stepper.sim.t_s),
                   real_time_factor=float(stepper.config.real_time_factor),
                   catch_up_dropped_s=stepper.catch_up_dropped_s,
                   catch_up_drops=stepper.catch_up_drops, pacers=pace.pacers,
                   pacers_required=pace.required,
                   pace_slowest_s=math.nan if slowest is None else slowest,
                   pacers_lost=tuple(pace.lost), publishing_clock=publishing_clock,
                   clock_conflict=clock_conflict, lockstep=lockstep)


def sim_status(h: SimHealth, achieved: float, new_drops: int,
               rejections: Rejections) -> tuple[int, str, dict[str, Any]]:
    """(level, message, values) of sim_node's status (docs/ros_interface.md, /diagnostics).

    ERROR for a /clock conflict, then for an error phase; WARN, first that applies: cannot keep
    up (``new_drops`` catch-up drops since the last status, or the ``achieved`` factor below
    ``LATE_FRACTION`` of the requested one, while running at a factor > 0), a lock-step wait
    longer than its timeout, a pacer lost, a rejected command; else OK with the phase.
    """
    rtf = h.real_time_factor
    running = h.phase not in _IDLE_PHASES and not h.halted
    level, message = OK, h.phase
    if h.clock_conflict:
        level, message = ERROR, h.clock_conflict
    elif h.phase == 'error':
        level, message = ERROR, 'simulation stopped on an error; call reset'
    elif running and rtf > 0.0 and (new_drops or achieved < LATE_FRACTION * rtf):
        level, message = WARN, f'cannot keep up: achieved real-time factor {achieved:.3f} of {rtf:g}'
    values: dict[str, Any] = {
        'phase': h.phase,
        'sim_time_s': h.sim_time_s,
        'requested_real_time_factor': rtf,
        'achieved_real_time_factor': achieved,
        'catch_up_dropped_s': h.catch_up_dropped_s,
        'catch_up_drops': h.catch_up_drops,
        'rejected_commands': rejections.total,
        'pacers': h.pacers,
        'pace_slowest_s': h.pace_slowest_s,
        'pacers_lost': ', '.join(h.pacers_lost),
        'publishing_clock': h.publishing_clock,
        'clock_conflict': h.clock_conflict,
    }
    gate = h.lockstep
    if gate is not None:
        values['lockstep_control'] = True
        values['lockstep_waiting_for_s'] = gate.waiting_for_s
        values['lockstep_wait_s'] = gate.wait_s
        values['lockstep_timeouts'] = gate.timeouts
        if gate.wait_s > gate.timeout_s and level == OK:
            level = WARN
            message = (f'lock-step: no fin_command stamped {gate.waiting_for_s:.6f} s for '
                       f'{gate.wait_s:.1f} s (still waiting)')
    if h.pacers_lost and level == OK:
        level = WARN
        message = (f"pacer(s) {', '.join(h.pacers_lost)} went silent and were dropped; running "
                   f'on with {h.pacers} of {h.pacers_required}')
    if rejections.total and level == OK:
        level, message = WARN, f'rejected: {rejections.last}'
    values.update(rejections.as_values())
    return level, message, values


class SimDiagnostics:
    """sim_node's status over time: the achieved factor between two statuses (``RateWindow``),
    the catch-up drops since the last one, and the publishing period (``due``).

    Parameters
    ----------
    sim_t_s : float
        Sim time [s] at the start.
    period_s : float
        Wall period [s] of the status (1 / ``diagnostics_rate_hz``).
    clock : callable
        Wall clock [s] (monotonic); tests pass a fake one.
    """

    #: A status is due after this fraction of the period: a timer firing a little early still
    #: publishes, and the extra call at the end of each tick does not double the rate.
    DUE_FRACTION = 0.95

    def __init__(self, sim_t_s: float, period_s: float,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.period_s = float(period_s)
        self._clock = clock
        self._window = RateWindow(sim_t_s, clock)
        self._drops_seen = 0
        self._last_wall = clock()

    def restart(self, sim_t_s: float) -> None:
        """Start the achieved-factor window again (reset, rebuild)."""
        self._window.restart(sim_t_s)

    def due(self) -> bool:
        """Whether a status is due now (and, if so, count this one as published)."""
        now = self._clock()
        if now - self._last_wall < self.DUE_FRACTION * self.period_s:
            return False
        self._last_wall = now
        return True

    def status(self, health: SimHealth, rejections: Rejections) -> tuple[int, str, dict[str, Any]]:
        """``sim_status`` of ``health``, with the factor achieved and the drops since the last."""
        achieved = self._window.sample(health.sim_time_s)
        new_drops = health.catch_up_drops - self._drops_seen
        self._drops_seen = health.catch_up_drops
        return sim_status(health, achieved, new_drops, rejections)

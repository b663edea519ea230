"""Real-time stepping of a fixed-step simulator against a wall clock, without ROS.

The scheduler of a real-time driver (the ROS node ``aerobee_sim.ros.sim_node`` is one) as plain
classes, driven by an injectable clock (a callable returning monotonic seconds), so that pacing,
catch-up, decimation and the lock-step order are testable with a fake clock:

* ``RealTimeStepper`` advances a ``Simulator`` (``aerobee_sim.simulation.simulator``) in fixed steps
  of ``dt_s`` up to ``anchor_sim + real_time_factor * (wall - anchor_wall)`` (the JSBSim real-time
  pattern: a late call is made up by more steps, never by a longer step). Each output stream
  has its own rate, a whole divisor of the physics rate (``StreamSchedule``): at every step where
  one or more streams are due, the state of that instant is handed to the output with the names
  of the streams due, so each stream's stamps are exactly the multiples of its period. The
  events are handed on as they happen, and the samples of the bodies flown apart after a
  separation (``SeparatedBodies``) as the sim time reaches them.
* ``LockstepGate`` holds the physics at every control instant until the command stamped with that
  instant has been accepted.
* ``PaceGate`` holds it while the slowest acknowledging subscriber (a *pacer*) is too far behind.
* ``Throttle`` limits repeated log lines per key (each key is logged at least once).

Bounded work: one ``tick`` makes at most ``max_steps_per_tick`` steps and stops once
``budget_s`` of wall time has passed (checked after every step), at any factor (0 = as fast as
possible included), so the caller's loop serves its signals, services and parameters between
ticks. Work cut off by the budget is not lost: the next tick steps on toward the same target; a
lag beyond ``max_catch_up_s`` is given up (re-anchored) and counted.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Optional, Protocol

__all__ = ['Clock', 'Output', 'StateRefused', 'Throttle', 'PaceGate', 'LockstepGate',
           'StreamSchedule', 'SeparatedBodies', 'decimation_of', 'StepperConfig',
           'RealTimeStepper', 'BUDGET_S', 'MAX_STEPS_PER_TICK', 'DEFAULT_STREAM']

#: A clock: monotonic seconds.
Clock = Callable[[], float]

#: Wall time [s] one tick may take: the longest a caller's loop is kept from its other work.
BUDGET_S = 0.02
#: Physics steps one tick may make, whatever the clock says (a bound that needs no clock).
MAX_STEPS_PER_TICK = 20000
#: Wall window [s] over which the achieved factor is measured and a shortfall reported.
RATE_WINDOW_S = 2.0
#: A factor below this share of the requested one is reported as "cannot keep up".
LATE_FRACTION = 0.9
_WARN_THROTTLE_S = 5.0
#: The one stream of a ``StepperConfig`` given no ``streams``: every ``decimation``-th step.
DEFAULT_STREAM = 'state'
_RATIO_TOL = 1e-9
#: Longest cycle of stream decimations (lcm, in steps) tabulated by ``StreamSchedule``.
_MAX_CYCLE = 10000


def instant_state(sim: Any, due: tuple[str, ...], light: frozenset) -> Any:
    """The state handed out at an instant where the streams ``due`` are: the simulator's
    ``motion()`` when every one is among the ``light`` streams (an output's
    ``motion_streams``), else its ``snapshot()``."""
    if light and light.issuperset(due):
        return sim.motion()
    return sim.snapshot()


class StateRefused(Exception):
    """Raised by ``Output.state`` for a state that cannot be handed on (non-finite): the stepper
    stops with an error event instead."""


class Output(Protocol):
    """Where a ``RealTimeStepper`` sends what it produces, in order, during ``tick``."""

    def state(self, snap: Any, streams: tuple[str, ...]) -> None:
        """The state of one published instant and the streams due at it, in the schedule's
        order (may raise ``StateRefused``)."""

    def event(self, name: str, t_s: float, snap: Any, message: str, final: bool) -> None:
        """A flight event; ``final`` for the terminal one (impact, error)."""

    def log(self, level: str, message: str) -> None:
        """A log line ('info', 'warning', 'error'), already throttled."""

    # Optional: ``body_state(name, snap)``, one sample of a body flown apart after a separation
    # (``SeparatedBodies``); an output without it gets none. ``motion_streams``, the streams
    # whose messages read only the fields of ``outputs.Motion``: at an instant where only those
    # are due, the stepper hands out the simulator's ``motion()`` instead of its snapshot.


class Throttle:
    """At most one line per ``period_s`` for each key; the first of every key always passes.

    ``allow(key)`` returns None (suppressed) or the number of lines of that key suppressed since
    the last one that passed (0 for a first line)."""

    def __init__(self, period_s: float, clock: Clock = time.monotonic) -> None:
        self.period_s = float(period_s)
        self._clock = clock
        self._last: dict[str, float] = {}
        self._held: dict[str, int] = {}

    def allow(self, key: str) -> Optional[int]:
        now = self._clock()
        last = self._last.get(key)
        if last is not None and now - last < self.period_s:
            self._held[key] = self._held.get(key, 0) + 1
            return None
        self._last[key] = now
        return self._held.pop(key, 0)


class PaceGate:
    """Which published instants a driver may let out, given the pacers' acknowledgements.

    A pacer acknowledges the stamp of the last state it has fully processed. Before the start the
    gate holds until ``required`` pacers are live; from then on no instant more than ``window_s``
    ahead of the slowest live pacer's stamp passes. A pacer silent for ``timeout_s`` (it died) is
    dropped and listed in ``lost``; the gate then runs on with the others, or unpaced when none
    is left, so a dead pacer cannot hang the driver. A pacer heard again rejoins.

    Parameters
    ----------
    required : int
        Pacers that must be live before anything runs; 0 = no pacing.
    window_s : float
        Largest lead [s of sim time] of a let-out stamp over the slowest acknowledged stamp.
    timeout_s : float
        A pacer not heard from for this long [s of wall time] is dropped.
    """

    def __init__(self, required: int, window_s: float, timeout_s: float = 5.0) -> None:
        if required < 0 or not window_s > 0.0 or not timeout_s > 0.0:
            raise ValueError('required must be >= 0, window_s > 0 and timeout_s > 0, got '
                             f'{required}, {window_s}, {timeout_s}')
        self.required = int(required)
        self.window_s = float(window_s)
        self.timeout_s = float(timeout_s)
        #: name -> (acknowledged stamp [s], wall time of the last message [s])
        self._acks: dict[str, tuple[float, float]] = {}
        self.started = False
        self.dropped: list[str] = []     # pacers dropped by the last allows() call
        self.lost: list[str] = []        # pacers dropped since the start and not heard again

    @property
    def enabled(self) -> bool:
        return self.required > 0

    @property
    def pacers(self) -> int:
        return len(self._acks)

    @property
    def holding_for_start(self) -> bool:
        """Pacing on and not yet started (fewer than ``required`` pacers heard so far)."""
        return self.enabled and not self.started

    def slowest_s(self) -> Optional[float]:
        """The smallest acknowledged stamp [s], None without pacers."""
        return min((stamp for stamp, _ in self._acks.values()), default=None)

    def ack(self, who: str, stamp_s: float, now_s: float) -> None:
        """Record pacer ``who``'s acknowledgement (its last processed stamp) at wall time
        ``now_s``."""
        if math.isfinite(stamp_s):
            self._acks[who] = (float(stamp_s), float(now_s))
            if who in self.lost:
                self.lost.remove(who)

    def restart(self) -> None:
        """Stamps start again at 0 (reset, rebuild): every pacer is taken to be at 0."""
        self._acks = {who: (0.0, seen) for who, (_stamp, seen) in self._acks.items()}

    def allows(self, t_next_s: float, now_s: float, last_out_s: float = math.inf) -> bool:
        """Whether the instant stamped ``t_next_s`` may be let out at wall time ``now_s``;
        ``last_out_s``: the stamp of the last sample let out, of any stream. When every pacer
        has acknowledged it nothing is outstanding, so stepping goes on to the next sample
        however far off it is (a landed vehicle's bodies sample every 0.1 s, more than a
        window of fast IMU samples)."""
        if not self.enabled:
            return True
        self.dropped = [who for who, (_s, seen) in self._acks.items()
                        if now_s - seen > self.timeout_s]
        for who in self.dropped:
            del self._acks[who]
            if self.started:
                self.lost.append(who)
        if not self.started:
            if len(self._acks) < self.required:
                return False
            self.started = True
        slowest = self.slowest_s()
        if slowest is None:
            return True          # every pacer gone: run on unpaced
        if last_out_s <= slowest + 1e-12:
            return True          # every sample let out is acknowledged
        return t_next_s - slowest <= self.window_s * (1.0 + 1e-9) + 1e-12


class LockstepGate:
    """The lock-step order: at every ``control_decimation``-th physics step (a control instant)
    the next step waits until the command stamped with that instant's sim time is accepted.

    Stamps are integer nanoseconds of sim time (``round(t_s * 1e9)``), compared exactly. A wait
    longer than ``timeout_s`` of wall time is counted in ``timeouts`` and reported once; the gate
    keeps waiting (never skips a command). ``what`` names the command in that report.
    """

    def __init__(self, control_decimation: int, timeout_s: float, what: str = 'command') -> None:
        if control_decimation < 1:
            raise ValueError(f'control_decimation must be >= 1, got {control_decimation}')
        self.control_decimation = int(control_decimation)
        self.timeout_s = float(timeout_s)
        self.what = what
        self.timeouts = 0
        self.commands = 0
        self.restart()

    def restart(self) -> None:
        """A new flight: no command accepted, no wait."""
        self.stamp_ns = -1
        self.since: Optional[float] = None
        self.want_s = math.nan
        self.blocked = False
        self._warned = False

    def instant_ns(self, steps: int, t_s: float) -> Optional[int]:
        """Stamp [ns] of the control instant the physics stands at (after ``steps`` steps, at
        ``t_s``); None between instants."""
        if steps % self.control_decimation:
            return None
        return int(round(float(t_s) * 1e9))

    def ready(self, steps: int, t_s: float, now: float) -> tuple[bool, Optional[str]]:
        """(whether the next step may run, a warning to log or None)."""
        instant = self.instant_ns(steps, t_s)
        if instant is None:
            return True, None
        if self.stamp_ns == instant:
            self.since = None
            self.blocked = False
            return True, None
        warning = None
        if self.since is None or self.want_s != t_s:
            self.since, self.want_s, self._warned = now, float(t_s), False
        elif now - self.since > self.timeout_s and not self._warned:
            self._warned = True
            self.timeouts += 1
            warning = f'for {now - self.since:.1f} s; still waiting'
        self.blocked = True
        return False, warning

    def refusal(self, stamp_ns: int, steps: int, t_s: float) -> Optional[str]:
        """Why a command stamped ``stamp_ns`` is not the one awaited now, or None."""
        instant = self.instant_ns(steps, t_s)
        if stamp_ns == instant:
            return None
        # Only the command of the instant the physics stands at: a late one (from before a
        # reset, or a duplicate) must not replace it.
        now = 'between instants' if instant is None else f'{instant * 1e-9:.6f} s'
        return (f'stamp {stamp_ns * 1e-9:.6f} s is not the control instant of the lock-step '
                f'({now})')

    def accept(self, stamp_ns: int) -> bool:
        """Record the awaited command; True when the physics was waiting for it."""
        self.stamp_ns = int(stamp_ns)
        self.commands += 1
        return self.blocked

    def wait_s(self, now: float) -> float:
        """Wall time [s] the current wait has lasted (0 when not waiting)."""
        return 0.0 if self.since is None else now - self.since


def decimation_of(physics_rate_hz: float, rate_hz: float) -> Optional[int]:
    """Physics steps per sample of a stream at ``rate_hz``: N = physics_rate_hz / rate_hz when
    that is a whole number >= 1 (to 1e-9 relative), else None (the stream cannot be sampled on
    the physics grid with exact stamps)."""
    if not (rate_hz > 0.0 and physics_rate_hz > 0.0):
        return None
    ratio = physics_rate_hz / rate_hz
    n = round(ratio)
    if n < 1 or abs(ratio - n) > _RATIO_TOL * ratio:
        return None
    return int(n)


@dataclass(frozen=True)
class StreamSchedule:
    """Which streams a physics step publishes: stream ``name`` after every ``N_name``-th step
    (its rate is physics_rate / N_name), and every stream at the first instant (t = 0) and at
    the last one (impact). Step k (k steps since t = 0) publishes the streams with k mod N = 0,
    so a stream's stamps are exactly k N dt; the streams of one instant come in the order given
    (a reader joining by stamp gets the others before the last one).

    ``decimations``: (name, N) pairs in publish order, N >= 1, names unique.
    """

    decimations: tuple[tuple[str, int], ...]

    def __post_init__(self) -> None:
        pairs = tuple((str(name), int(n)) for name, n in self.decimations)
        names = [name for name, _ in pairs]
        if not pairs or len(set(names)) != len(names) or any(n < 1 for _, n in pairs):
            raise ValueError(f'a stream schedule needs unique names and decimations >= 1, got '
                             f'{self.decimations!r}')
        object.__setattr__(self, 'decimations', pairs)
        object.__setattr__(self, '_names', tuple(names))
        object.__setattr__(self, '_every', math.gcd(*(n for _, n in pairs)))
        # The due streams repeat every lcm(N) steps: a table of one cycle (when it is short)
        # turns the per-step question into one lookup.
        cycle = math.lcm(*(n for _, n in pairs))
        object.__setattr__(self, '_cycle', cycle if cycle <= _MAX_CYCLE else 0)
        object.__setattr__(self, '_table', tuple(self._due(k) for k in range(cycle))
                           if cycle <= _MAX_CYCLE else ())

    @classmethod
    def of_rates(cls, physics_rate_hz: float,
                 rates_hz: Iterable[tuple[str, float]]) -> 'StreamSchedule':
        """The schedule of (name, rate [Hz]) pairs; ValueError naming the first stream whose rate
        is not a whole divisor of the physics rate."""
        pairs = []
        for name, rate in rates_hz:
            n = decimation_of(physics_rate_hz, rate)
            if n is None:
                raise ValueError(f'stream {name!r}: {physics_rate_hz:g} Hz / {rate:g} Hz is not a '
                                 'whole number >= 1')
            pairs.append((name, n))
        return cls(tuple(pairs))

    @property
    def names(self) -> tuple[str, ...]:
        return self._names          # type: ignore[attr-defined]

    @property
    def every(self) -> int:
        """Steps between two instants at which some stream is due (gcd of the decimations)."""
        return self._every          # type: ignore[attr-defined]

    def due(self, step: int) -> tuple[str, ...]:
        """The streams due after ``step`` steps, in publish order."""
        cycle = self._cycle         # type: ignore[attr-defined]
        if cycle:
            return self._table[step % cycle]     # type: ignore[attr-defined]
        return self._due(step)

    def _due(self, step: int) -> tuple[str, ...]:
        if step % self._every:      # type: ignore[attr-defined]
            return ()
        return tuple(name for name, n in self.decimations if step % n == 0)

    def rate_hz(self, name: str, physics_rate_hz: float) -> float:
        return physics_rate_hz / dict(self.decimations)[name]


class SeparatedBodies:
    """The samples of the bodies a simulator has flown apart (``sim.separated``: a stage at its
    separation, the payload and the spent stage at the payload's), handed out as the sim time
    reaches them: each sample once, stamped with its own time (the separated flights are
    recorded at their own sample times, so no sample is moved onto the physics grid).

    ``skip(sim, body)``: bodies not to hand out (the one the main streams already carry).
    """

    def __init__(self, skip: Optional[Callable[[Any, Any], bool]] = None) -> None:
        self._skip = skip
        self.restart()

    def restart(self) -> None:
        self._next: dict[int, int] = {}       # id(body) -> index of its next sample
        self._last: dict[int, float] = {}     # id(body) -> time of its last sample handed out

    def due(self, sim: Any, t_s: float) -> list[tuple[str, Any]]:
        """(body name, snapshot) of every sample at or before ``t_s`` not handed out yet, in
        time order."""
        out = []
        for body in getattr(sim, 'separated', ()) or ():
            if self._skip is not None and self._skip(sim, body):
                continue
            key = id(body)
            k = self._next.get(key, 0)
            last = self._last.get(key, -math.inf)
            times = body.t_s
            n = len(times)
            while k < n and times[k] <= t_s + 1e-9:
                t_k = float(times[k])
                # A recorded grid point within 1 ns of the start (a separation on the grid) is
                # the same instant: handed out once.
                if t_k > last + 1e-9:
                    out.append((t_k, body.name, body.snapshots[k]))
                    last = t_k
                k += 1
            self._next[key], self._last[key] = k, last
        out.sort(key=lambda item: item[0])
        return [(name, snap) for _t, name, snap in out]


@dataclass(frozen=True)
class StepperConfig:
    """The stepping settings (SI units; the real-time factor is sim s per wall s, 0 = as fast as
    possible); changeable at run time with ``RealTimeStepper.configure``.

    ``streams``: the output streams and their decimations; None = one stream ``DEFAULT_STREAM``
    every ``decimation``-th step.
    """

    dt_s: float
    decimation: int = 1
    real_time_factor: float = 1.0
    max_catch_up_s: float = 0.25
    period_s: float = 0.01            # wall period of the caller's tick() calls
    budget_s: float = BUDGET_S
    max_steps_per_tick: int = MAX_STEPS_PER_TICK
    streams: Optional[StreamSchedule] = field(default=None)

    def __post_init__(self) -> None:
        if not (self.dt_s > 0.0 and self.decimation >= 1 and self.real_time_factor >= 0.0
                and self.max_catch_up_s >= 0.0 and self.period_s > 0.0 and self.budget_s > 0.0
                and self.max_steps_per_tick >= 1):
            raise ValueError(f'invalid stepper settings: {self}')
        if self.streams is None:
            object.__setattr__(self, 'streams',
                               StreamSchedule(((DEFAULT_STREAM, int(self.decimation)),)))


class RealTimeStepper:
    """Drives a fixed-step simulator in real time (see the module docstring).

    Parameters
    ----------
    sim : Simulator
        ``step(dt) -> events``, ``snapshot()`` (and optionally ``motion()``, see
        ``instant_state``), ``reset()``, ``launch()``, ``t_s``, ``launched``,
        ``finished``, ``failed`` (``failure``: why).
    config : StepperConfig
    output : Output
        Receives the states, events and log lines, in order, while ``tick`` runs.
    clock : callable
        Monotonic seconds (``time.monotonic``; a fake one in tests).
    pace : PaceGate, optional
    lockstep : LockstepGate, optional
    launch_on_reset : bool
        Whether ``reset`` ignites (auto launch). A ``rebuild`` never ignites by itself.
    bodies : SeparatedBodies, optional
        Hands the separated bodies' samples to ``output.body_state`` (default: every body).
    """

    def __init__(self, sim: Any, config: StepperConfig, output: Output,
                 clock: Clock = time.monotonic, pace: Optional[PaceGate] = None,
                 lockstep: Optional[LockstepGate] = None, launch_on_reset: bool = False,
                 bodies: Optional[SeparatedBodies] = None) -> None:
        self.sim = sim
        self.output = output
        self.bodies = bodies or SeparatedBodies()
        self._body_state = getattr(output, 'body_state', None)
        self.clock = clock
        self.pace = pace or PaceGate(0, 1.0)
        self.lockstep = lockstep
        self.launch_on_reset = bool(launch_on_reset)
        self.paused = False
        self.catch_up_dropped_s = 0.0     # sim time given up by the catch-up cap, in total
        self.catch_up_drops = 0           # ticks that gave some up
        self.budget_cuts = 0              # ticks stopped by the wall budget or the step cap
        self.achieved_factor = math.nan   # sim s per wall s over the last window (factor > 0)
        self.pace_blocked = False         # the last tick was held by the pacers
        self._throttle = Throttle(_WARN_THROTTLE_S, clock)
        self.config = config
        self._restart()

    # ------------------------------------------------------------------ state
    @property
    def steps(self) -> int:
        """Physics steps since the simulator was (re)built or reset."""
        return self._steps

    @property
    def halted(self) -> bool:
        """Finished or failed: no more stepping until reset or rebuild."""
        return self._halted

    @property
    def error_published(self) -> bool:
        return self._error_published

    @property
    def started(self) -> bool:
        """Whether the first state of this flight has been handed out."""
        return self._started

    def in_flight(self) -> bool:
        """Launched and not yet at impact or failed."""
        sim = self.sim
        return bool(sim.launched) and not (sim.finished or sim.failed or self._halted)

    def phase(self) -> str:
        """'error', 'waiting_for_pacers', 'paused', or the simulator's phase."""
        if self.sim.failed or (self._halted and self._error_published):
            return 'error'
        if self.pace.holding_for_start:
            return 'waiting_for_pacers'
        if self.paused:
            return 'paused'
        try:
            return str(self.sim.snapshot().phase)
        except Exception:  # noqa: BLE001 - a broken state has no phase
            return 'error'

    def next_published_t(self) -> float:
        """Sim time of the next published instant (of any stream)."""
        dec = self.config.streams.every
        return self.sim.t_s + (dec - self._steps % dec) * self.config.dt_s

    # ------------------------------------------------------------------ control
    def configure(self, config: StepperConfig) -> None:
        """New settings from now on (re-anchored: no catch-up for the time before)."""
        self.config = config
        self.reanchor()

    def reanchor(self, now: Optional[float] = None) -> None:
        """Real time starts again from the present state (after a hold, a pause, a change)."""
        now = self.clock() if now is None else now
        self._anchor_wall = now
        self._anchor_sim = self.sim.t_s
        self._window_wall = now
        self._window_sim = self.sim.t_s
        self._lag_dropped = False

    def pause(self) -> None:
        self.paused = True

    def resume(self) -> None:
        """Resume from where it stopped (no jump for the paused wall time)."""
        if self.paused:
            self.paused = False
            self.reanchor()

    def launch(self) -> tuple[bool, str]:
        """Ignite now: (success, message)."""
        if self.sim.launched:
            return False, 'already launched'
        if self._halted:
            return False, 'simulation stopped; call reset first'
        self.sim.launch()
        return True, f'launched at t = {self.sim.t_s:.3f} s'

    def reset(self) -> None:
        """Back to t = 0 on the tower; ignites if ``launch_on_reset``. Raises what the
        simulator's reset raises (nothing changed then)."""
        self.sim.reset()
        if self.launch_on_reset and not self.sim.launched:
            self.sim.launch()
        self._restart()

    def rebuild(self, sim: Any, launch_on_reset: bool) -> None:
        """Drive a newly built simulator from its t = 0; it is not ignited here."""
        self.sim = sim
        self.launch_on_reset = bool(launch_on_reset)
        self._restart()

    def _restart(self) -> None:
        # The cheaper motion state where the output and the simulator both have it.
        self._light = frozenset(getattr(self.output, 'motion_streams', ())) \
            if hasattr(self.sim, 'motion') else frozenset()
        self._halted = False
        self._error_published = False
        self._steps = 0
        self._started = False
        self._last_published_t: dict[str, float] = {}     # stream -> stamp of its last sample
        self._last_out_t = -math.inf                     # stamp of the last sample, any stream
        self.bodies.restart()
        if self.lockstep is not None:
            self.lockstep.restart()
        self.pace.restart()
        self.reanchor()

    # ------------------------------------------------------------------ gates
    def _paced(self, t_next_s: float, now: float) -> bool:
        allowed = self.pace.allows(t_next_s, now, self._last_out_t)
        for who in self.pace.dropped:
            self.output.log('warning', f'pacer {who} silent for {self.pace.timeout_s:g} s: '
                                       'dropped, running on without it')
        if not allowed and self.pace.holding_for_start and \
                self._throttle.allow('pacers') is not None:
            self.output.log('info', f'waiting for {self.pace.required} pacer(s) '
                                    f'({self.pace.pacers} so far)')
        self.pace_blocked = not allowed
        return allowed

    def _lockstep_ready(self, now: float) -> bool:
        if self.lockstep is None:
            return True
        ready, warning = self.lockstep.ready(self._steps, self.sim.t_s, now)
        if warning:
            self.output.log('warning', f'lock-step: no {self.lockstep.what} stamped '
                                       f'{self.lockstep.want_s:.6f} s {warning}')
        return ready

    def command_refusal(self, stamp_ns: int) -> Optional[str]:
        """Why the lock-step refuses a command stamped ``stamp_ns`` now (None: it is awaited)."""
        if self.lockstep is None:
            return None
        return self.lockstep.refusal(stamp_ns, self._steps, self.sim.t_s)

    # ------------------------------------------------------------------ stepping
    def tick(self, now: Optional[float] = None) -> int:
        """Advance toward real time (or for one budget at factor 0); returns the steps made.

        Holds (0 steps) while paused, halted, held by the pacers or by the lock-step."""
        if self.paused or self._halted:
            return 0
        cfg = self.config
        now = self.clock() if now is None else now
        if self.pace.enabled and not self._paced(self.sim.t_s, now):
            return 0
        if not self._started:
            self._publish_state(self.sim.snapshot(), cfg.streams.names)
            if self._halted:
                return 0
        deadline = self.clock() + cfg.budget_s
        limit = cfg.max_steps_per_tick
        if cfg.real_time_factor > 0.0:
            target_sim = self._anchor_sim + cfg.real_time_factor * (now - self._anchor_wall)
            n_steps = int(math.floor((target_sim - self.sim.t_s) / cfg.dt_s + 1e-6))
            n_max = int(math.ceil(cfg.real_time_factor * (cfg.period_s + cfg.max_catch_up_s)
                                  / cfg.dt_s))
            if n_steps > n_max:
                # Too far behind: make up what the cap allows and forget the rest, so the sim
                # does not race afterwards; the achieved factor reports the loss.
                self.catch_up_dropped_s += (n_steps - n_max) * cfg.dt_s
                self.catch_up_drops += 1
                n_steps = n_max
                self._anchor_sim = self.sim.t_s + n_max * cfg.dt_s
                self._anchor_wall = now
                self._lag_dropped = True
            limit = min(limit, max(n_steps, 0))
        done = self._run(limit, deadline, cfg)
        if cfg.real_time_factor > 0.0:
            self._check_achieved_factor(self.clock())
        return done

    def _run(self, limit: int, deadline: float, cfg: StepperConfig) -> int:
        done = 0
        clock, every = self.clock, cfg.streams.every
        paced, lockstep = self.pace.enabled, self.lockstep is not None
        while done < limit and not self._halted:
            now = clock()
            if done and now >= deadline:
                break
            if paced and self._steps % every == 0 \
                    and not self._paced(self.next_published_t(), now):
                return done
            if lockstep and not self._lockstep_ready(now):
                return done
            done += 1
            if not self._step_once(cfg):
                return done
        if done < limit and not self._halted and cfg.real_time_factor > 0.0:
            self.budget_cuts += 1
        return done

    def _check_achieved_factor(self, now: float) -> None:
        elapsed = now - self._window_wall
        if elapsed < RATE_WINDOW_S:
            return
        rtf = self.config.real_time_factor
        achieved = (self.sim.t_s - self._window_sim) / elapsed
        self.achieved_factor = achieved
        if (self._lag_dropped or achieved < LATE_FRACTION * rtf) and \
                self._throttle.allow('late') is not None:
            self.output.log('warning', f'cannot keep up: achieved real-time factor '
                                       f'{achieved:.3f} of the requested {rtf:g} over the last '
                                       f'{elapsed:.1f} s (physics {1.0 / self.config.dt_s:g} Hz)')
        self._window_wall = now
        self._window_sim = self.sim.t_s
        self._lag_dropped = False

    def _step_once(self, cfg: StepperConfig) -> bool:
        """One physics step, its events, the separated bodies' samples it reached and (for the
        streams due at it) the state; False once halted."""
        sim = self.sim
        try:
            events = sim.step(cfg.dt_s)
        except Exception as err:  # noqa: BLE001 - a core exception must not kill the driver
            self._fail(f'simulator raised {type(err).__name__}: {err}')
            return False
        self._steps += 1
        # A landing ends the run only once the simulator is finished (every body down): after
        # the payload's separation the spent stage's 'impact' comes first and the payload flies
        # on to its own; the last landing is then the final event.
        finished = bool(sim.finished)
        terminal = []
        if events:
            last_landing = None
            if finished and not any(e.name == 'impact' for e in events):
                landings = [e for e in events if e.name.endswith('_impact')]
                last_landing = landings[-1] if landings else None
            for event in events:
                if event.name == 'error' or (event.name == 'impact' and finished) \
                        or event is last_landing:
                    terminal.append(event)
                else:
                    self._event(event.name, event.t_s, event.snapshot, event.message)
        failed = sim.failed or any(e.name == 'error' for e in terminal)
        if self._body_state is not None and not failed and getattr(sim, 'separated', None):
            for name, body_snap in self.bodies.due(sim, sim.t_s):
                self._body_state(name, body_snap)
                self._last_out_t = max(self._last_out_t, body_snap.t_s)
        # A failed state is not published: the streams end at the last good instant; the last
        # instant (impact) ends every stream.
        due = cfg.streams.names if (sim.finished or terminal) else cfg.streams.due(self._steps)
        if not failed and due:
            self._publish_state(instant_state(sim, due, self._light), due)
        if not (failed or sim.finished or terminal):
            return True
        self._halted = True
        for event in terminal:
            if event.name == 'error':
                if self._error_published:
                    continue
                self._error_published = True
            self._event(event.name, event.t_s, event.snapshot, event.message, final=True)
        if sim.failed and not self._error_published:
            self._fail(str(getattr(sim, 'failure', '') or 'state became non-finite'))
        elif sim.finished and not any(e.name != 'error' for e in terminal):
            snap = sim.snapshot()
            self._event('impact', snap.t_s, snap, 'impact', final=True)
        if sim.failed:
            self.output.log('error', f'simulation failed at t = {sim.t_s:.3f} s: '
                                     f'{getattr(sim, "failure", "")}; call reset to restart')
        else:
            self.output.log('info', f'impact at t = {sim.t_s:.3f} s; stepping stopped')
        return False

    def _publish_state(self, snap: Any, due: tuple[str, ...]) -> None:
        # A state already handed to a stream is not handed again (after the payload separation
        # the simulator's state is its spent stage's latest recorded sample, held between them).
        last, t_s = self._last_published_t, snap.t_s
        if t_s <= self._last_out_t:     # else no stream can have had it (none is past it)
            due = tuple(name for name in due if last.get(name) != t_s)
            if not due:
                return
        try:
            self.output.state(snap, due)
        except StateRefused as err:
            self._fail(str(err))
            return
        self._started = True
        if t_s > self._last_out_t:
            self._last_out_t = t_s
        for name in due:
            last[name] = t_s

    def _event(self, name: str, t_s: float, snap: Any, message: str, final: bool = False) -> None:
        self.output.event(name, t_s, snap, message, final)

    def _fail(self, message: str) -> None:
        self._halted = True
        if self._error_published:
            return
        self._error_published = True
        try:
            snap = self.sim.snapshot()
        except Exception:  # noqa: BLE001 - the snapshot of a broken state may fail too
            snap = None
        self._event('error', float(self.sim.t_s), snap, message, final=True)
        self.output.log('error', f'simulation stopped: {message}; call reset to restart')

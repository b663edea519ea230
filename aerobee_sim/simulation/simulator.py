"""Fixed-step simulator for real-time drivers (the ROS node): ``step(dt)`` advances the flight.

Each call integrates exactly ``dt`` with classical RK4, split at the scheduled inputs inside the
step (ignition, thrust-table points and burnouts, the scenario's inputs: the registry of
:mod:`aerobee_sim.simulation.events`) so that no step straddles a jump. The state events of that
registry are evaluated on the accepted states; a sign change is located by a secant search on
the RK4 sub-step, so a reported event state (and the impact point) lies on its root.

The simulator holds the only mutable state of a real-time run: ``t_s``, the state ``y``, the
segment's inputs ``u`` (an immutable value, replaced by the commands) and the phase.
"""
from __future__ import annotations

import math

from aerobee_sim.config import Scenario
from aerobee_sim.environment.sample import CALM
from aerobee_sim.simulation import events as ev
from aerobee_sim.simulation.integrators import rk4_step
from aerobee_sim.simulation.model import FlightModel
from aerobee_sim.simulation.outputs import Event, Motion, Snapshot, snapshot

__all__ = ['Simulator', 'Snapshot', 'Event']

_EPS_T = 1e-9


class Simulator:
    """A flight advanced by fixed steps."""

    def __init__(self, scenario: Scenario, auto_launch: bool = True, aero_db=None):
        self.scenario = scenario
        self._aero_db = aero_db
        self.model = FlightModel(scenario, aero_db)
        self.auto_launch = auto_launch
        self.reset()

    # ------------------------------------------------------------------ commands
    def reset(self) -> None:
        """Back to the initial state at t = 0 (same scenario); launches again if auto_launch."""
        m = self.model
        self.t_s = 0.0
        # Sitting on the tower before ignition the rocket does not spin; the initial spin (or a
        # spin command received meanwhile) starts at ignition.
        self.y = m.initial_state(0.0)
        self.u = m.initial_inputs()
        self._spin_command = self.scenario.initial_spin_rad_s
        self.phase = 'tower'
        self.finished = False
        self.failed = False
        self.warnings: list[str] = []    # recovery triggers that did not fire, ...
        self.failure = ''
        self.events: list[Event] = []
        self.aero_clamp_count = 0
        self._schedule: list[ev.Scheduled] = []
        self._fired: set[str] = set()
        self._g_prev: dict[str, float] = {}
        self._k1 = None            # (xdot, aux) at the current state, if known
        self.launched = False
        self.separated = []          # SeparatedFlight of each stage that has left
        self._pending_events: list[Event] = []   # a separated stage's impact, due later
        if self.model.stack_from:
            self.model = FlightModel(self.scenario, self._aero_db)
        if self.auto_launch:
            self.launch()

    @property
    def moving(self) -> bool:
        return 'liftoff' in self._fired

    def launch(self) -> bool:
        """Ignite the motors now; False if already launched."""
        if self.launched:
            return False
        self.launched = True
        t0 = self.t_s
        self.y, self.u = ev.ignite(self.model, t0, self.y, self.u, self._spin_command)
        self._t_ignition = t0
        self._schedule = ev.build_schedule(self.model, t0)
        self._k1 = None
        self._arm()
        self._apply_due(t0)
        # Released with thrust above the weight along the rail: lift-off is this instant (no
        # root to find later); reported by the next step, like the events inside a step.
        for spec in ev.due_at_start(self.model, self.phase, t0, self.y, self.u, self._fired):
            self._fired.add(spec.name)
            self._pending_events.insert(0, Event(spec.name, t0, self.snapshot(), spec.message))
        return True

    def set_spin_command(self, rate_rad_s: float) -> None:
        """Spin command from now on: held mode holds the rate; free mode restarts the roll rate.

        Before ignition the command is kept and applied at launch.
        """
        self._spin_command = float(rate_rad_s)
        if self.launched:
            self.y, self.u, _ = ev.apply_scheduled(
                self.model, ev.Scheduled(self.t_s, 'spin', float(rate_rad_s)), self.y, self.u)
            self._k1 = None

    def set_disturbance(self, force_body_n, torque_body_nm) -> None:
        """Disturbance wrench in body FRD at the CG, held until replaced (zero clears)."""
        self.u = self.u.replace(force_body_n=tuple(float(f) for f in force_body_n),
                                torque_body_nm=tuple(float(m) for m in torque_body_nm))
        self._k1 = None

    @property
    def n_panels(self) -> int:
        """Number of all-moving panels of the flying body (0: no control surfaces)."""
        return self.model.n_panels

    def set_fin_deflection(self, panels_rad) -> None:
        """Deflections of the controlled vehicle's all-moving panels [rad], held until replaced
        (the actuator model is the controller's side)."""
        if self.model.control is None:
            raise ValueError('this vehicle has no control surfaces (no control section)')
        panels = tuple(float(d) for d in panels_rad)
        if len(panels) != len(self.model.control.normals):
            raise ValueError(f'{len(panels)} deflections for '
                             f'{len(self.model.control.normals)} panels')
        self.u = self.u.replace(fin_deflection_rad=panels)
        self._k1 = None

    def set_wind(self, wind_ned_m_s) -> None:
        """A steady wind [m/s] in the launch site's NED axes, added to the scenario's wind model
        until replaced (zero clears it)."""
        wind = tuple(float(c) for c in wind_ned_m_s)
        self.u = self.u.replace(wind_e_m_s=self.model.earth.vector_from_site_ned(wind)
                                if any(wind) else CALM)
        self._k1 = None

    # ------------------------------------------------------------------ stepping
    def _derivative(self):
        """(xdot, aux) at the current state, evaluated once and reused as the next RK4 k1."""
        if self._k1 is None:
            self._k1 = self.model.derivative(self.phase)(self.t_s, self.y, self.u)
        return self._k1

    def snapshot(self) -> Snapshot:
        if self.phase == 'separated':
            # after the payload separation the top stage is a point mass flown headless: its
            # latest recorded sample
            body = self._top_body
            import bisect
            k = max(bisect.bisect_right(body.t_s, self.t_s + _EPS_T) - 1, 0)
            return body.snapshots[k]
        if self.phase == 'impact' or not self.launched:
            return snapshot(self.model, self.t_s, self.y, self.u, self.phase)
        return snapshot(self.model, self.t_s, self.y, self.u, self.phase, self._derivative())

    def motion(self) -> Motion | Snapshot:
        """The motion now (``outputs.Motion``: the IMU, odom and pose fields, the snapshot's
        values); on the tower before launch, after the separation and at impact, the snapshot."""
        if self.phase in ('separated', 'impact') or not self.launched:
            return self.snapshot()
        return Motion(self.model, self.t_s, self.y, self.u, self.phase, self._derivative())

    def step(self, dt_s: float) -> list[Event]:
        """Advance by ``dt_s`` and return the events that happened inside the step."""
        if self.finished or self.failed or dt_s <= 0.0:
            return []
        out: list[Event] = []
        self._release_pending(out)          # those due now (a lift-off at the launch instant)
        t_end = self.t_s + dt_s
        while self.t_s < t_end - _EPS_T and not (self.finished or self.failed):
            t_next = t_end
            if self._schedule and self._schedule[0].t_s < t_next - _EPS_T:
                # Land exactly on a scheduled time (burnout, an input): no stage of this step
                # may straddle the discontinuity.
                t_next = max(self._schedule[0].t_s, self.t_s)
            if t_next - self.t_s > _EPS_T:
                self._substep(t_next, out)
            else:
                self.t_s = t_next
            if not (self.finished or self.failed):
                self._apply_due(self.t_s, out)
        if not (self.finished or self.failed):
            self.t_s = t_end
        self._release_pending(out)
        return out

    def _release_pending(self, out: list[Event]) -> None:
        """Report the pending events whose time the sim has reached."""
        while self._pending_events and self._pending_events[0].t_s <= self.t_s + _EPS_T:
            event = self._pending_events.pop(0)
            self.events.append(event)
            out.append(event)
        if self.phase == 'separated' and not self._pending_events:
            self.finished = True        # every body that fell is down

    def _rhs(self, phase: str):
        f = self.model.derivative(phase)
        u = self.u
        return lambda t, y: f(t, y, u)[0]

    def _substep(self, t_target: float, out: list[Event]) -> None:
        t0, y0 = self.t_s, self.y
        h = t_target - t0
        if not self.launched or self.phase == 'separated':
            # on the tower before ignition: time runs, nothing moves; after the payload
            # separation the bodies were flown headless at once (their events come when due)
            self.t_s = t_target
            return
        rhs = self._rhs(self.phase)
        y1 = rk4_step(rhs, t0, y0, h, self._derivative()[0])
        # a finite sum means every component is finite (NaN and inf propagate); only a
        # non-finite sum (or an overflow of huge finite ones) needs the component check
        if not math.isfinite(sum(y1)) and not all(math.isfinite(v) for v in y1):
            self.failed = True
            self.failure = f'state became non-finite at t = {t_target:.6f} s'
            out.append(self._event('error', t0, self.failure, y0))
            return
        self.t_s, self.y = t_target, y1
        self._k1 = None
        d1 = self._derivative()
        if d1[1].loads.aero_clamped:
            self.aero_clamp_count += 1
        # State events of this phase, in time order of their roots within the step.
        hits = []
        memo: dict = {}
        for spec in ev.events_of(self.phase, self.model):
            if spec.name in self._fired:
                continue
            g1 = spec.g(self.model, t_target, y1, self.u, d1[0], d1[1], memo)
            g0 = self._g_prev.get(spec.name)
            self._g_prev[spec.name] = g1
            if g0 is None or not _crossed(g0, g1, spec.direction):
                continue
            c, yc = _secant(rhs, t0, y0, h, lambda t, y, s=spec: s.g(self.model, t, y, self.u),
                            g0, y1, g1)
            if spec.accept is not None and not spec.accept(self.model, t0 + c, yc, self.u):
                continue
            hits.append((c, spec, yc))
        for c, spec, yc in sorted(hits, key=lambda hit: hit[0]):
            if spec.once:
                self._fired.add(spec.name)
            if not spec.terminal:
                out.append(self._event(spec.name, t0 + c, spec.message, yc))
                continue
            # A terminal event ends the phase at its root: the rest of the step (if any) is
            # flown in the next phase.
            self.t_s, self.y = t0 + c, yc
            self._k1 = None
            if spec.name == 'tower_clear':
                self.phase = spec.next_phase
                out.append(self._event(spec.name, self.t_s,
                                       f'left the {self.model.tower_length_m:g} m rail'))
                self._arm()
                if t_target - self.t_s > _EPS_T:
                    self._substep(t_target, out)
                else:
                    self.t_s = t_target
            elif spec.name == 'payload_separation':
                out.append(self._event(spec.name, self.t_s, spec.message))
                self._release()
                self.t_s = t_target
            else:
                self.phase = spec.next_phase
                self.finished = True
                out.append(self._event(spec.name, self.t_s, spec.message))
            return

    def _arm(self) -> None:
        """Values of the phase's event functions at the current state (the first bracket end)."""
        d = self._derivative()
        memo: dict = {}
        self._g_prev = {spec.name: spec.g(self.model, self.t_s, self.y, self.u, d[0], d[1], memo)
                        for spec in ev.events_of(self.phase, self.model)
                        if spec.name not in self._fired}

    def _apply_due(self, t: float, out: list[Event] | None = None) -> None:
        while self._schedule and self._schedule[0].t_s <= t + _EPS_T:
            item = self._schedule.pop(0)
            if item.kind == 'spin':
                self.set_spin_command(item.value)
                continue
            if item.kind == 'separation':
                self._separate(item, out)
                continue
            self.y, self.u, name = ev.apply_scheduled(self.model, item, self.y, self.u)
            self._k1 = None
            if name is not None and out is not None:
                out.append(self._event(name, item.t_s, 'motor burned out'))

    def _separate(self, item, out) -> None:
        """The lowest stage leaves: the upper body flies on; the separated one is flown to its
        impact at once (a point mass, headless), and its impact event is emitted when the sim
        time reaches it."""
        from aerobee_sim.simulation.batch import _fly_separated
        stage = self.model.stages[0]
        parent = self.model
        new, self.y, self.u, low_state, low_mass = ev.separate(parent, item.t_s, self.y, self.u)
        self.model = new
        self._k1 = None
        self._schedule = [s for s in ev.build_schedule(new, self._t_ignition)
                          if s.t_s > item.t_s - _EPS_T]
        pending: list[Event] = []
        body = _fly_separated(stage, item.t_s, low_state, low_mass, parent,
                              self.scenario.integration, 0.1, pending)
        self.separated.append(body)
        self._pending_events += pending
        if out is not None:
            out.append(self._event(f'{stage.name}_separation', item.t_s,
                                   f'{stage.name} separated ({low_mass:.1f} kg)'))
        self._arm()

    def _release(self) -> None:
        """The payload separates: the 6-DOF flight ends; the payload and the stage left over
        are flown to the ground at once (point masses, aerobee_sim.simulation.recovery), their
        events emitted when the sim time reaches them."""
        from aerobee_sim.simulation import recovery
        from aerobee_sim.simulation.batch import _fly_separated
        integ = self.scenario.integration
        pending: list[Event] = []
        (s_state, s_mass), (p_state, p_mass) = recovery.release(self.model, self.t_s, self.y,
                                                                 self.u)
        payload = recovery.fly_payload(self.model, self.t_s, p_state, p_mass, integ, 0.1,
                                       pending, self.warnings)
        stage = _fly_separated(recovery.spent_stage(self.model), self.t_s, s_state, s_mass,
                               self.model, integ, 0.1, pending, 'impact')
        self.separated += [payload, stage]
        self._top_body = stage
        self._pending_events = sorted(self._pending_events + pending, key=lambda e: e.t_s)
        self.phase = 'separated'
        self._k1 = None

    def _event(self, name: str, t: float, message: str, y=None) -> Event:
        """An event at time ``t`` with the state ``y`` there (default: the current state)."""
        snap = self.snapshot() if y is None else snapshot(self.model, t, y, self.u, self.phase)
        event = Event(name=name, t_s=t, snapshot=snap, message=message)
        self.events.append(event)
        return event


def _crossed(g0: float, g1: float, direction: float) -> bool:
    """A sign change of g from g0 to g1 in the event's direction (through or onto zero)."""
    if direction > 0.0:
        return g0 < 0.0 <= g1
    return g0 > 0.0 >= g1


def _secant(f, t0: float, y0, h: float, g, ga: float, yb, gb: float):
    """Step length c in [0, h] with g(t0 + c, rk4(y0, c)) = 0, by the secant method (g changes
    sign over the step, from ga at y0 to gb at yb = rk4(y0, h)); returns (c, state)."""
    a, b = 0.0, h
    for _ in range(12):
        if gb == ga or abs(gb) < 1e-9:
            break
        c = min(max(b - gb * (b - a) / (gb - ga), 0.0), h)
        yc = rk4_step(f, t0, y0, c)
        a, ga, b, gb, yb = b, gb, c, g(t0 + c, yc), yc
    return b, yb

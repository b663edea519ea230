"""Dormand-Prince 5(4) on plain Python lists, with dense output and event location.

The batch runner's adaptive integrator. It is scipy's RK45 (same tableau, error estimate, step
control and 4th-order continuous extension: Dormand and Prince 1980; Shampine 1986; Hairer,
Norsett and Wanner, *Solving ODEs I*, section II.4-II.6) written for a 13-14 element state, where
scipy's per-step array overhead costs more than the derivative itself (bench/bench_core.py shows
both). Events follow scipy's contract: ``g(t, y)`` with ``terminal`` and ``direction``; a sign
change over an accepted step is located by Brent's method on the dense output. An event function
with a true attribute ``disarmed`` is skipped (single-shot events stop costing evaluations); one
with a true ``takes_derivative`` is called ``g(t, y, ydot)`` at the end of each accepted step,
with the derivative there (the first-same-as-last stage), and ``g(t, y)`` in root finding.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from scipy.optimize import brentq

_C2, _C3, _C4, _C5 = 1 / 5, 3 / 10, 4 / 5, 8 / 9
_A21 = 1 / 5
_A31, _A32 = 3 / 40, 9 / 40
_A41, _A42, _A43 = 44 / 45, -56 / 15, 32 / 9
_A51, _A52, _A53, _A54 = 19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729
_A61, _A62, _A63, _A64, _A65 = 9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656
_B1, _B3, _B4, _B5, _B6 = 35 / 384, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84
_E1, _E3, _E4, _E5, _E6, _E7 = (-71 / 57600, 71 / 16695, -71 / 1920, 17253 / 339200,
                                -22 / 525, 1 / 40)
# Dense output: y(t + theta h) = y + h * sum_i K_i * (P_i1 theta + ... + P_i4 theta^4).
_P = ((1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432),
      (0.0, 0.0, 0.0, 0.0),
      (0.0, 131558114200 / 32700410799, -68118460800 / 10900136933,
       87487479700 / 32700410799),
      (0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072),
      (0.0, 127303824393 / 49829197408, -318862633887 / 49829197408,
       701980252875 / 199316789632),
      (0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844),
      (0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423))
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0


@dataclass
class Solution:
    t: float
    y: list[float]
    status: int                      # 0: reached t_end, 1: terminal event
    nfev: int
    h_next: float
    samples: list[tuple[float, list[float]]] = field(default_factory=list)
    events: list[tuple[int, float, list[float]]] = field(default_factory=list)


class _Step:
    """One accepted step and its continuous extension."""

    __slots__ = ('t', 'h', 'y', 'q')

    def __init__(self, t, h, y, ks):
        self.t, self.h, self.y = t, h, y
        k1, _, k3, k4, k5, k6, k7 = ks
        (_, p11, p12, p13), _, (_, p31, p32, p33), (_, p41, p42, p43), \
            (_, p51, p52, p53), (_, p61, p62, p63), (_, p71, p72, p73) = _P
        # Q_j = sum_i K_i P_ij per component (row 2 of P is zero, column 0 only has P_10 = 1).
        self.q = [(a, a * p11 + c * p31 + d * p41 + e * p51 + f * p61 + g * p71,
                   a * p12 + c * p32 + d * p42 + e * p52 + f * p62 + g * p72,
                   a * p13 + c * p33 + d * p43 + e * p53 + f * p63 + g * p73)
                  for a, c, d, e, f, g in zip(k1, k3, k4, k5, k6, k7)]

    def __call__(self, t: float) -> list[float]:
        th = (t - self.t) / self.h
        th2 = th * th
        h = self.h
        return [yk + h * (q0 * th + q1 * th2 + q2 * th2 * th + q3 * th2 * th2)
                for yk, (q0, q1, q2, q3) in zip(self.y, self.q)]


def integrate(f, t0: float, y0: list[float], t_end: float, *, rtol: float, atol: float,
              max_step: float, h0: float | None = None, events=(), sample_times=(),
              on_step=None) -> Solution:
    """Integrate y' = f(t, y) from t0 to t_end (or the first terminal event).

    ``sample_times``: increasing times in (t0, t_end] at which the dense output is sampled.
    ``on_step(t, y)``: called at the end of every accepted step short of a terminal event, when
    the last evaluation of ``f`` was the one at (t, y) (the first-same-as-last stage).
    ``atol``: one absolute tolerance for every component, or one per component (scipy's
    contract); a component's error is measured against atol_i + rtol max(|y_i|, |y_new_i|).
    """
    n = len(y0)
    atols = [atol] * n if isinstance(atol, (int, float)) else [float(a) for a in atol]
    if len(atols) != n:
        raise ValueError(f'atol has {len(atols)} components for a state of {n}')
    t, y = t0, list(y0)
    k1 = f(t, y)
    nfev = 1
    h = h0 if h0 else _initial_step(f, t, y, k1, rtol, atols, max_step)
    nfev += 0 if h0 else 1
    sol = Solution(t, y, 0, nfev, h)
    samples = list(sample_times)
    si = 0
    with_ydot = [getattr(ev, 'takes_derivative', False) for ev in events]
    g_prev = [0.0 if getattr(ev, 'disarmed', False) else (ev(t, y, k1) if w else ev(t, y))
              for ev, w in zip(events, with_ydot)]
    while t < t_end:
        h = min(h, max_step, t_end - t)
        if t_end - (t + h) < 1e-12 * max(1.0, abs(t_end)):
            h = t_end - t
        while True:                                  # try steps until one is accepted
            # zip rather than indexing: the same arithmetic, a third less interpreter work
            k2 = f(t + _C2 * h, [yi + h * _A21 * a for yi, a in zip(y, k1)])
            k3 = f(t + _C3 * h, [yi + h * (_A31 * a + _A32 * b) for yi, a, b in zip(y, k1, k2)])
            k4 = f(t + _C4 * h, [yi + h * (_A41 * a + _A42 * b + _A43 * c)
                                 for yi, a, b, c in zip(y, k1, k2, k3)])
            k5 = f(t + _C5 * h, [yi + h * (_A51 * a + _A52 * b + _A53 * c + _A54 * d)
                                 for yi, a, b, c, d in zip(y, k1, k2, k3, k4)])
            k6 = f(t + h, [yi + h * (_A61 * a + _A62 * b + _A63 * c + _A64 * d + _A65 * e)
                           for yi, a, b, c, d, e in zip(y, k1, k2, k3, k4, k5)])
            y_new = [yi + h * (_B1 * a + _B3 * c + _B4 * d + _B5 * e + _B6 * g)
                     for yi, a, c, d, e, g in zip(y, k1, k3, k4, k5, k6)]
            k7 = f(t + h, y_new)
            nfev += 6
            err2 = 0.0
            for yi, yn, a, c, d, e, g, k, at in zip(y, y_new, k1, k3, k4, k5, k6, k7, atols):
                e_i = h * (_E1 * a + _E3 * c + _E4 * d + _E5 * e + _E6 * g + _E7 * k)
                sc = at + rtol * max(abs(yi), abs(yn))
                err2 += (e_i / sc) ** 2
            err = math.sqrt(err2 / n)
            if err <= 1.0:
                factor = _MAX_FACTOR if err == 0.0 else min(_MAX_FACTOR, _SAFETY * err ** -0.2)
                break
            h *= max(_MIN_FACTOR, _SAFETY * err ** -0.2)
            if h < 1e-12:
                raise RuntimeError(f'step size underflow at t = {t:.6f} s')
        step = None
        t_new = t + h
        # Events on the accepted step.
        hit = None
        for i, ev in enumerate(events):
            if getattr(ev, 'disarmed', False):
                continue
            g1 = ev(t_new, y_new, k7) if with_ydot[i] else ev(t_new, y_new)
            g0 = g_prev[i]
            rising, falling = g0 < 0.0 <= g1, g0 > 0.0 >= g1
            direction = getattr(ev, 'direction', 0.0)
            if (rising and direction >= 0.0) or (falling and direction <= 0.0):
                if step is None:
                    step = _Step(t, h, y, (k1, k2, k3, k4, k5, k6, k7))
                te = brentq(lambda s: ev(s, step(s)), t, t_new, xtol=1e-10, rtol=1e-12)
                ye = step(te)
                sol.events.append((i, te, ye))
                if getattr(ev, 'terminal', False) and (hit is None or te < hit[0]):
                    hit = (te, ye)
            g_prev[i] = g1
        t_stop = hit[0] if hit else t_new
        while si < len(samples) and samples[si] <= t_stop + 1e-12:
            if step is None:
                step = _Step(t, h, y, (k1, k2, k3, k4, k5, k6, k7))
            ts = samples[si]
            sol.samples.append((ts, y_new if ts == t_new else step(ts)))
            si += 1
        if hit:
            sol.t, sol.y, sol.status = hit[0], hit[1], 1
            sol.events = [e for e in sol.events if e[1] <= hit[0]]
            sol.nfev, sol.h_next = nfev, h
            return sol
        if on_step is not None:
            on_step(t_new, y_new)
        t, y, k1 = t_new, y_new, k7
        h *= factor
    sol.t, sol.y, sol.nfev, sol.h_next = t, y, nfev, h
    return sol


def _initial_step(f, t, y, f0, rtol, atols, max_step):
    """Hairer, Norsett and Wanner (1993), II.4, the starting step algorithm (as scipy does)."""
    n = len(y)
    sc = [a + abs(v) * rtol for a, v in zip(atols, y)]
    d0 = math.sqrt(sum((y[i] / sc[i]) ** 2 for i in range(n)) / n)
    d1 = math.sqrt(sum((f0[i] / sc[i]) ** 2 for i in range(n)) / n)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    h0 = min(h0, max_step)
    y1 = [y[i] + h0 * f0[i] for i in range(n)]
    f1 = f(t + h0, y1)
    d2 = math.sqrt(sum(((f1[i] - f0[i]) / sc[i]) ** 2 for i in range(n)) / n) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** 0.2
    return min(100 * h0, h1, max_step)

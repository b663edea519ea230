"""The fixed-step simulator stops with an error event when a step leaves the state non-finite
(NaN or an infinity in any component), and flies on otherwise."""
from __future__ import annotations

import math

import pytest

from aerobee_sim.api import load_scenario, scenario_path
from aerobee_sim.simulation.simulator import Simulator

DT = 0.002


def _in_free_flight() -> Simulator:
    sim = Simulator(load_scenario(scenario_path('nonrolling_1hz')))
    while sim.phase != 'free':
        sim.step(DT)
    return sim


@pytest.mark.parametrize('bad', [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize('index', [0, 4, 9])          # a position, a velocity, the attitude
def test_a_non_finite_state_component_fails_the_step_with_an_error_event(bad, index):
    sim = _in_free_flight()
    t0 = sim.t_s
    free = sim.model.dynamics.free
    calls = []

    def spoilt(t, x, u):
        # RK4's last stage (k2, k3, k4: k1 is the last step's end) gives one non-finite rate,
        # so the step's result is non-finite without a stage evaluated there (the atmosphere
        # refuses a non-finite height outright)
        calls.append(t)
        xdot, aux = free(t, x, u)
        if len(calls) == 3:
            xdot = list(xdot)
            xdot[index] = bad
        return xdot, aux
    sim.model.dynamics.free = spoilt
    events = sim.step(DT)
    assert sim.failed and 'non-finite' in sim.failure
    assert [e.name for e in events] == ['error']
    assert sim.t_s == pytest.approx(t0)                 # the step did not advance
    assert all(math.isfinite(v) for v in sim.y)         # the last good state is kept
    assert sim.step(DT) == []                           # and no later step runs


def test_a_finite_state_flies_on():
    sim = _in_free_flight()
    for _ in range(500):
        sim.step(DT)
    assert not sim.failed and all(math.isfinite(v) for v in sim.y)

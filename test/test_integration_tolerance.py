"""Per-state absolute tolerances (``integration.atol_by_state``), the dispersion file's
integration settings, and the per-process caches of parsed files and aerodynamic tables."""
import math
import os

import pytest

from aerobee_sim.config import ConfigError, Integration, load_scenario
from aerobee_sim.dispersion.spec import load_dispersion
from aerobee_sim.paths import config_dir
from aerobee_sim.simulation import model as model_mod
from aerobee_sim.simulation.dopri5 import integrate
from aerobee_sim.simulation.model import FlightModel

SCENARIOS = config_dir() / 'scenarios'


def _decay_and_small_oscillator(t, y):
    # y0 decays from 1; (y1, y2) is an oscillator of 1e-6 amplitude at 10 rad/s
    return [-y[0], y[2], -100.0 * y[1]]


def _traced(sol):
    return sol.t, sol.y, sol.nfev, [(t, list(y)) for t, y in sol.samples], sol.events


def test_one_atol_per_component_equal_to_the_scalar_is_the_same_arithmetic():
    def top(t, y):
        return y[1]
    times = [0.3 * k for k in range(1, 30)]
    args = dict(rtol=1e-7, max_step=0.5, sample_times=times, events=[top])
    a = integrate(_decay_and_small_oscillator, 0.0, [1.0, 1e-6, 0.0], 8.0, atol=1e-9, **args)
    b = integrate(_decay_and_small_oscillator, 0.0, [1.0, 1e-6, 0.0], 8.0,
                  atol=[1e-9, 1e-9, 1e-9], **args)
    assert _traced(a) == _traced(b)


def test_a_component_atol_governs_that_component_only():
    """A loose absolute tolerance on the small oscillator frees the step size; the decaying
    component stays within its own tolerance of exp(-t)."""
    y0 = [1.0, 1e-6, 0.0]
    tight = integrate(_decay_and_small_oscillator, 0.0, y0, 10.0, rtol=1e-8, atol=1e-12,
                      max_step=10.0)
    loose = integrate(_decay_and_small_oscillator, 0.0, y0, 10.0, rtol=1e-8,
                      atol=[1e-12, 1e-3, 1e-3], max_step=10.0)
    assert loose.nfev < 0.5 * tight.nfev
    for sol in (tight, loose):
        assert sol.y[0] == pytest.approx(math.exp(-10.0), rel=1e-6)
    # and the tight run did hold the small oscillator: amplitude 1e-6 at 10 rad/s
    assert tight.y[1] == pytest.approx(1e-6 * math.cos(100.0), abs=1e-11)


def test_an_atol_of_the_wrong_length_is_refused():
    with pytest.raises(ValueError, match='atol has 2 components for a state of 3'):
        integrate(_decay_and_small_oscillator, 0.0, [1.0, 0.0, 0.0], 1.0, rtol=1e-6,
                  atol=[1e-6, 1e-6], max_step=1.0)


def test_atol_by_state_is_read_validated_and_laid_out_on_the_state():
    sc = load_scenario(SCENARIOS / 'aerobee150a_two_stage.yaml',
                       {'integration.atol_by_state': {'velocity': 1e-2, 'attitude': 1e-5}})
    assert sc.integration.atol_by_state == (('velocity', 1e-2), ('attitude', 1e-5))
    layout = FlightModel(sc).layout
    atol = sc.integration.atol_for(layout.slices, layout.size)
    assert atol == [1e-6] * 3 + [1e-2] * 3 + [1e-5] * (layout.size - 6)
    # without the key the scalar itself (the thesis' arithmetic exactly)
    assert Integration().atol_for(layout.slices, layout.size) == 1e-6
    with pytest.raises(ConfigError, match=r'integration\.atol_by_state\.velocty: unknown key; '
                                          r'did you mean velocity'):
        load_scenario(SCENARIOS / 'nonrolling_1hz.yaml',
                      {'integration.atol_by_state': {'velocty': 1e-2}})
    with pytest.raises(ConfigError, match=r'integration\.atol_by_state\.velocity: must be > 0|'
                                          r'integration\.atol_by_state\.velocity: must be >='):
        load_scenario(SCENARIOS / 'nonrolling_1hz.yaml',
                      {'integration.atol_by_state': {'velocity': 0.0}})


def test_a_dispersion_file_sets_the_study_integration_and_refuses_other_keys(tmp_path):
    shipped = load_dispersion('aerobee150a')
    ov = shipped.scenario_overrides
    assert ov['integration.rtol'] == 1e-5
    assert ov['integration.atol_by_state'] == {'velocity': 1e-2}
    # the zero-dispersion study flies with the same settings as the dispersed one
    assert shipped.zeroed().scenario_overrides == ov
    load_scenario(SCENARIOS / 'aerobee150a_two_stage.yaml', ov)      # valid for the scenario
    bad = tmp_path / 'bad.yaml'
    bad.write_text('name: bad\ninputs: []\nintegration: {rtol: 1.0e-5, method: RK23}\n')
    with pytest.raises(ConfigError, match=r'integration\.method: unknown key'):
        load_dispersion(bad)


def test_the_aerodynamic_table_is_loaded_once_per_process_and_still_checked():
    path = SCENARIOS / 'nonrolling_1hz.yaml'
    a = FlightModel(load_scenario(path))
    b = FlightModel(load_scenario(path, {'vehicle.mass.payload.mass_kg': 60.0}))
    assert a.aero_db is b.aero_db
    # a geometry the cached table was not built from is refused, cache or not
    with pytest.raises(ConfigError, match='was built from other aerodynamic inputs'):
        FlightModel(load_scenario(path, {'vehicle.geometry.tail_fins.span_m': 0.70}))
    assert any(key[0].endswith('aerobee_150a.npz') for key in model_mod._TABLES)


def test_an_edited_scenario_file_is_read_again(tmp_path):
    text = (SCENARIOS / 'nonrolling_1hz.yaml').read_text()
    vehicle = (config_dir() / 'vehicle' / 'aerobee_150a.yaml').resolve()
    text = text.replace('vehicle: ../vehicle/aerobee_150a.yaml', f'vehicle: {vehicle}')
    path = tmp_path / 's.yaml'
    path.write_text(text)
    first = load_scenario(path)
    path.write_text(text.replace('elevation_deg: 88.0', 'elevation_deg: 87.0'))
    st = path.stat()
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + 10_000_000))
    assert first.launch.elevation_deg == 88.0
    assert load_scenario(path).launch.elevation_deg == 87.0


@pytest.mark.slow
def test_the_shipped_dispersion_tolerances_keep_the_integration_error_far_below_the_dispersion():
    """The aerobee150a study's settings against rtol = atol = 1e-9 on the nominal and one
    dispersed sample. Bounds: 50 m of impact and 20 m of apogee are 0.2 % of the 1-sigma impact
    ellipse's semi-axes (about 22 km) and of the apogee's sigma (about 9 km): the integration
    error must be negligible against the dispersion it is used to estimate."""
    from aerobee_sim.dispersion.flights import fly_sample
    from aerobee_sim.dispersion.spec import NominalTrees, sample_overrides
    scenario = SCENARIOS / 'aerobee150a_two_stage.yaml'
    spec = load_dispersion('aerobee150a')
    names = ['booster', 'sustainer']
    trees = NominalTrees.read(scenario)
    reference = {'integration.rtol': 1e-9, 'integration.atol': 1e-9,
                 'integration.max_step_s': 1.0}
    for overrides in ({}, sample_overrides(spec, trees, spec.draw(1, 0))):
        ref, reason, _ = fly_sample(scenario, {**overrides, **reference}, names)
        assert not reason
        got, reason, _ = fly_sample(scenario, {**overrides, **spec.scenario_overrides}, names)
        assert not reason
        for stage, bound in (('sustainer', 50.0), ('booster', 5.0)):
            miss = math.hypot(got[f'{stage}_impact_east_m'] - ref[f'{stage}_impact_east_m'],
                              got[f'{stage}_impact_north_m'] - ref[f'{stage}_impact_north_m'])
            assert miss < bound, (stage, miss)
        assert abs(got['apogee_m'] - ref['apogee_m']) < 20.0
        own, reason, _ = fly_sample(scenario, overrides, names)      # the scenario's settings
        assert not reason and got['nfev'] < 0.5 * own['nfev']


def test_step_loads_are_the_loads_at_the_accepted_steps():
    """Against an independent fact of the flight: the max-q event, located by root finding on
    d(qbar)/dt, is the ascent's largest dynamic pressure, so no accepted step of the ascent
    may exceed it, and the steps next to it come within a fraction of a percent."""
    from aerobee_sim.simulation.batch import run_flight
    sc = load_scenario(SCENARIOS / 'nonrolling_1hz.yaml')
    r = run_flight(sc, record_dt_s=5.0, with_snapshots=False)
    steps = r.step_loads
    assert steps.shape[1] == 4 and len(steps) > 500
    assert (steps[1:, 0] > steps[:-1, 0]).all()
    mq = r.event('max_q')
    ascent = steps[steps[:, 0] <= r.event('apogee').t_s]
    assert ascent[:, 1].max() <= mq.snapshot.dynamic_pressure_pa * (1 + 1e-9)
    near = ascent[abs(ascent[:, 0] - mq.t_s) < 0.5, 1]
    assert near.max() > 0.995 * mq.snapshot.dynamic_pressure_pa
    # Mach and alpha' at the step closest to burnout against the burnout event's snapshot
    b = r.event('burnout')
    k = int(abs(steps[:, 0] - b.t_s).argmin())
    assert abs(steps[k, 0] - b.t_s) < 0.2
    assert steps[k, 2] == pytest.approx(b.snapshot.mach, rel=2e-2)
    rk45 = run_flight(load_scenario(SCENARIOS / 'nonrolling_1hz.yaml',
                                    {'integration.method': 'RK45', 'integration.t_max_s': 3.0}),
                      record_dt_s=1.0, with_snapshots=False)
    assert rk45.step_loads.shape == (0, 4)


def test_on_step_comes_right_after_the_evaluation_at_the_step_end():
    last = []
    seen = []

    def f(t, y):
        last[:] = [t, list(y)]
        return _decay_and_small_oscillator(t, y)

    def on_step(t, y):
        seen.append((t, list(y)) == (last[0], last[1]))

    def top(t, y):
        return y[2]
    sol = integrate(f, 0.0, [1.0, 1e-6, 0.0], 5.0, rtol=1e-6, atol=1e-9, max_step=0.5,
                    events=[top], sample_times=[0.7, 2.2], on_step=on_step)
    assert sol.status == 0 and len(seen) > 10 and all(seen)

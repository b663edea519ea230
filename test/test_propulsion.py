"""Propulsion: mass flow at constant specific impulse and the altitude thrust of the nozzle
exit, against closed forms (Sutton and Biblarz, Rocket Propulsion Elements, eq 2-5, 3-21)."""
import pytest

from aerobee_sim.config import ConfigError, Propulsion, load_scenario
from aerobee_sim.environment.atmosphere import atmosphere
from aerobee_sim.paths import config_dir
from aerobee_sim.vehicle.propulsion import P_SL_PA, Motor


def _motor(times, thrusts, mass_flow='thrust_curve', exit_area=0.0, propellant=100.0):
    spec = Propulsion(burn_time_s=times[-1], time_s=tuple(times), thrust_n=tuple(thrusts),
                      mass_flow=mass_flow, nozzle_exit_area_m2=exit_area)
    return Motor(spec, propellant)


def test_constant_thrust_gives_the_same_flow_under_either_law():
    by_isp = _motor([0.0, 51.0], [18000.0, 18000.0])
    linear = _motor([0.0, 51.0], [18000.0, 18000.0], mass_flow='constant')
    for t in (0.0, 3.3, 25.5, 50.0, 51.0, 60.0):
        assert by_isp.propellant_fraction(t) == pytest.approx(linear.propellant_fraction(t),
                                                              abs=1e-15)


def test_ramp_thrust_burns_propellant_in_proportion_to_the_impulse():
    # F = 10 kN + 2 kN/s t over 5 s: I(t) = 1e4 t + 1e3 t^2, I(5) = 75 kN s
    m = _motor([0.0, 5.0], [10000.0, 20000.0])
    assert m.total_impulse_ns == pytest.approx(75000.0, rel=1e-12)
    for t in (0.5, 2.0, 4.5):
        assert m.propellant_fraction(t) == pytest.approx(1.0 - (1e4 * t + 1e3 * t * t) / 75000.0,
                                                         rel=1e-12)
    # constant specific impulse: mdot / F the same all along the burn
    h = 1e-4
    ratios = [(m.propellant_fraction(t - h) - m.propellant_fraction(t + h)) / (2 * h)
              / (10000.0 + 2000.0 * t) for t in (0.5, 2.5, 4.5)]
    assert max(ratios) == pytest.approx(min(ratios), rel=1e-6)


def test_altitude_thrust_adds_the_pressure_thrust_of_the_exit():
    m = _motor([0.0, 51.0], [18000.0, 18000.0], exit_area=0.05)
    p20 = atmosphere(20000.0)[1]
    assert p20 == pytest.approx(5529.3, rel=1e-4)     # US 1976 Table I, geometric 20 km
    _, thrust = m.state(10.0, 0.0, True, p20)
    assert thrust == pytest.approx(18000.0 + (101325.0 - p20) * 0.05, rel=1e-12)
    _, at_sea_level = m.state(10.0, 0.0, True, P_SL_PA)
    assert at_sea_level == 18000.0
    no_exit = _motor([0.0, 51.0], [18000.0, 18000.0])
    assert no_exit.state(10.0, 0.0, True, p20)[1] == 18000.0   # the thesis: sea-level thrust


def test_mass_flow_law_is_validated_and_the_thesis_keeps_its_constant_flow():
    sc = load_scenario(config_dir() / 'scenarios' / 'nonrolling_1hz.yaml')
    assert sc.vehicle.top.motor.mass_flow == 'constant'
    assert sc.vehicle.top.motor.nozzle_exit_area_m2 == 0.0
    with pytest.raises(ConfigError, match='propulsion.mass_flow: must be one of thrust_curve, '
                                          'constant'):
        load_scenario(config_dir() / 'scenarios' / 'nonrolling_1hz.yaml',
                      {'vehicle.propulsion.mass_flow': 'constnt'})
    # an altitude-compensated sustainer climbs higher
    from aerobee_sim.api import fly
    base = fly('nonrolling_1hz', {'integration.t_max_s': 60.0}, record_dt_s=1.0)
    alt = fly('nonrolling_1hz', {'integration.t_max_s': 60.0,
                                 'vehicle.propulsion.nozzle_exit_area_m2': 0.03},
              record_dt_s=1.0)
    assert alt.event('burnout').snapshot.speed_m_s > base.event('burnout').snapshot.speed_m_s


def test_jet_damping_uses_the_instantaneous_mass_flow():
    # At constant specific impulse mdot = propellant * F / I_total: on a ramp it grows with F.
    m = _motor([0.0, 5.0], [10000.0, 20000.0], propellant=50.0)
    assert m.mass_flow_at(1.0, m.thrust(1.0)) == pytest.approx(50.0 * 12000.0 / 75000.0,
                                                               rel=1e-12)
    assert m.mass_flow_at(4.0, m.thrust(4.0)) == pytest.approx(50.0 * 18000.0 / 75000.0,
                                                               rel=1e-12)
    constant = _motor([0.0, 5.0], [10000.0, 20000.0], mass_flow='constant', propellant=50.0)
    assert constant.mass_flow_at(4.0, constant.thrust(4.0)) == pytest.approx(10.0, rel=1e-12)
    # the forces' form, from the motor time alone
    assert m.mass_flow(4.0) == pytest.approx(50.0 * 18000.0 / 75000.0, rel=1e-12)
    assert constant.mass_flow(4.0) == pytest.approx(10.0, rel=1e-12)

"""Second-order shock-expansion body lift (`components.shock_expansion`, the optional
`aerodynamics.body_supersonic_lift: second_order_shock_expansion`) against independent results:

* Taylor-Maccoll cones: the shock angle of a 10 deg cone at Mach 2 and 3 (NACA Report 1135,
  Ames Research Staff 1953, cone charts: 31.2 and 21.7 deg) and the small-angle surface pressure
  Cp = delta^2 (2 ln(2/(beta delta)) - 1) (von Karman & Moore 1932);
* a cone is returned unchanged: its input CN_a = 2 per base area, CP at 2/3 of its length;
* the ogive-cylinder CN_a and CP of USAF DATCOM Fig. 4.2.1.1-21a and Fig. 4.2.2.1-23a (supersonic
  ogive-cylinders against beta/(l_N/d) and l_A/l_N), for the Aerobee's 5.85-calibre nose.
"""
import math

import numpy as np
import pytest

from aerobee_sim.vehicle.aero import builder
from aerobee_sim.vehicle.aero.components.body import (OgiveCylinder, body_normal_force,
                                                      potential_lift)
from aerobee_sim.vehicle.aero.components.shock_expansion import cone_table, ogive_cylinder_lift

D, LN = 0.381, 2.230374


@pytest.mark.parametrize('mach, shock_deg', [(2.0, 31.2), (3.0, 21.7)])
def test_taylor_maccoll_shock_angle_of_a_10_deg_cone(mach, shock_deg):
    delta, _, _, sigma = cone_table(mach)
    assert math.degrees(np.interp(math.radians(10.0), delta, sigma)) == pytest.approx(
        shock_deg, abs=0.15)


@pytest.mark.parametrize('mach', [1.5, 2.0, 3.0])
def test_taylor_maccoll_tends_to_slender_cone_theory(mach):
    delta, cp, _, _ = cone_table(mach)
    d = math.radians(2.0)
    beta = math.sqrt(mach * mach - 1)
    assert np.interp(d, delta, cp) == pytest.approx(d * d * (2 * math.log(2 / (beta * d)) - 1),
                                                    rel=0.05)


def test_a_cone_keeps_its_slender_lift_and_two_thirds_cp():
    x = np.linspace(0.0, 1.0, 401)
    cna, x_cp, *_ = ogive_cylinder_lift(3.0, x, x * math.tan(math.radians(8.0)))
    assert cna == pytest.approx(2.0, rel=1e-9)
    assert x_cp == pytest.approx(2.0 / 3.0, abs=2e-3)


# DATCOM Fig. 4.2.1.1-21a (CN_a per rad on the base area) and Fig. 4.2.2.1-23a (x_cp over the body
# length from the tip) at beta/(l_N/d) = 0.4, 0.6, 0.8, 1.0 for l_A/l_N = 0, 1.2, 2.0.
DATCOM = {0.0: ((2.46, 2.42, 2.33, 2.21), (0.541, 0.540, 0.534, 0.526)),
          1.2: ((2.78, 2.95, 3.04, 3.09), (0.295, 0.318, 0.339, 0.356)),
          2.0: ((2.81, 3.01, 3.13, 3.25), (0.210, 0.239, 0.262, 0.288))}


@pytest.mark.parametrize('afterbody', sorted(DATCOM))
def test_ogive_cylinder_matches_datcom_charts(afterbody):
    fn = LN / D
    length = LN + afterbody * LN + (1e-4 if afterbody == 0.0 else 0.0)
    body = OgiveCylinder(length_m=length, diameter_m=D, nose_length_m=LN,
                         supersonic_lift='second_order_shock_expansion')
    for x1, cna_chart, xcp_chart in zip((0.4, 0.6, 0.8, 1.0), *DATCOM[afterbody]):
        k, x_cp = potential_lift(body, math.sqrt(1 + (x1 * fn) ** 2))
        assert 2 * k == pytest.approx(cna_chart, rel=0.12)    # found +3 to +10 %
        assert x_cp / length == pytest.approx(xcp_chart, abs=0.02)


def test_sose_is_selectable_and_off_by_default():
    vehicle = builder.Path(__file__).resolve().parents[1] / 'config' / 'vehicle' \
        / 'aerobee_150a_two_stage.yaml'

    def sustainer(lift=None):
        tree = builder.stage_tree(vehicle, 'sustainer')
        if lift is not None:
            tree['aerodynamics']['body_supersonic_lift'] = lift
        return builder.load_geometry(vehicle, tree)

    assert sustainer().body.supersonic_lift == 'slender_body'
    with pytest.raises(ValueError, match='aerodynamics.body_supersonic_lift'):
        sustainer('van_dyke')
    body = sustainer('second_order_shock_expansion').body
    a = np.radians([0.0, 0.5, 10.0, 120.0])
    slender = sustainer().body
    for m in (0.5, 1.2):                         # slender-body theory up to the join
        assert np.array_equal(body_normal_force(body, m, a, 0.114)[0],
                              body_normal_force(slender, m, a, 0.114)[0])
    cn, _, _ = body_normal_force(body, 3.5, a, 0.114)
    cn0, _, _ = body_normal_force(slender, 3.5, a, 0.114)
    assert cn[1] > 1.5 * cn0[1] - 0.2 and cn[3] == pytest.approx(cn0[3])   # reversed flow as before


def test_sose_refuses_body_sections():
    with pytest.raises(ValueError, match='nose and one cylinder'):
        OgiveCylinder(length_m=3.0, diameter_m=0.4, nose_length_m=1.0,
                      sections=(builder.BodySection(2.0, 1.0, 0.3),),
                      supersonic_lift='second_order_shock_expansion')

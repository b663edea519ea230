"""Linear supersonic lifting-surface theory (Mach box, `components.supersonic_wing`) and the fin
method 'linear_theory' that uses it, against independent results:

* rectangular wing, beta A >= 1: CN_a = (4/beta)(1 - 1/(2 beta A)) exactly, CP at
  (c/2)(1 - 2/(3 beta A))/(1 - 1/(2 beta A)) (the tip Mach cones carry half the two-dimensional
  load; Ashley & Landahl, Aerodynamics of Wings and Bodies, 1965, section 7.3);
* delta wing: 4/beta with supersonic leading edges (Puckett 1946), 2 pi tan(eps)/E(k),
  k = sqrt(1 - (beta tan eps)^2) with subsonic ones (Stewart 1946); CP at 2/3 of the root chord
  (conical flow);
* USAF DATCOM Fig. 4.1.3.2-56 (theoretical supersonic CN_a of straight-tapered wings), read for
  the Aerobee tail fins' planform (A tan(LE) = 0.98 ~ 1, taper 0.69 between the chart's 0.5 and
  1.0 curves).
"""
import math

import numpy as np
import pytest
from scipy.special import ellipe

from aerobee_sim.vehicle.aero import builder
from aerobee_sim.vehicle.aero.components.fins import FinSet
from aerobee_sim.vehicle.aero.components.supersonic_wing import lift_slope_and_centre

# Aerobee 150A tail fins (config/vehicle/aerobee_150a_two_stage.yaml, both stages): two panels
# joined at the root, 45 deg leading edge.
CR, CT, S = 0.989584, 0.6858, 0.409702


@pytest.mark.parametrize('mach, semi_span', [(2.0, 1.0), (3.0, 0.5), (1.5, 1.5)])
def test_rectangular_wing_matches_the_exact_linear_theory(mach, semi_span):
    beta = math.sqrt(mach * mach - 1)
    ba = beta * 2 * semi_span
    cna, x_cp = lift_slope_and_centre(mach, 1.0, 1.0, semi_span, 0.0)
    assert cna == pytest.approx(4 / beta * (1 - 1 / (2 * ba)), rel=0.005)
    assert x_cp == pytest.approx(0.5 * (1 - 2 / (3 * ba)) / (1 - 1 / (2 * ba)), abs=0.01)


@pytest.mark.parametrize('mach, tan_eps', [(2.0, 1.0), (1.2, 0.5), (1.5, 0.5), (3.0, 0.25)])
def test_delta_wing_matches_puckett_and_stewart(mach, tan_eps):
    beta = math.sqrt(mach * mach - 1)
    bt = beta * tan_eps
    exact = 4 / beta if bt >= 1 else 2 * math.pi * tan_eps / ellipe(1 - bt * bt)
    cna, x_cp = lift_slope_and_centre(mach, 1.0, 0.0, tan_eps, 1.0)
    assert cna == pytest.approx(exact, rel=0.02)
    assert x_cp == pytest.approx(2 / 3, abs=0.01)


# DATCOM Fig. 4.1.3.2-56, A tan(LE) = 1: beta CN_a (beta >= 1 side of the chart) for taper 0.5 and
# 1.0, interpolated to the fins' 0.693.
DATCOM_BETA = (1.111, 1.25, 1.429, 1.667, 2.0, 2.5, 2.941, 4.167, 7.143)
DATCOM_TAPER_05 = (2.13, 2.40, 2.60, 2.88, 3.12, 3.39, 3.51, 3.71, 3.87)
DATCOM_TAPER_10 = (2.13, 2.32, 2.51, 2.75, 2.97, 3.20, 3.35, 3.58, 3.80)


@pytest.mark.parametrize('i', range(len(DATCOM_BETA)))
def test_aerobee_fin_planform_matches_datcom_figure(i):
    w = (CT / CR - 0.5) / 0.5
    beta = DATCOM_BETA[i]
    chart = ((1 - w) * DATCOM_TAPER_05[i] + w * DATCOM_TAPER_10[i]) / beta
    cna, _ = lift_slope_and_centre(math.sqrt(1 + beta * beta), CR, CT, S, S)
    assert cna == pytest.approx(chart, rel=0.03)      # found -0.3 to -1.8 %


def test_mach_box_tends_to_ackerets_value_with_the_tip_loss_at_high_beta_a():
    # beta A = 7: the tip Mach cone stays off the root, where the rectangular-tip loss is exact.
    m = 7.2
    beta = math.sqrt(m * m - 1)
    area = 0.5 * (CR + CT) * S
    ackeret = 4 / beta * (1 - CT ** 2 / (4 * beta * area))
    assert lift_slope_and_centre(m, CR, CT, S, S)[0] == pytest.approx(ackeret, rel=0.015)


def _fins(method):
    return FinSet(name='tail_fins', count=4, x_root_le_m=6.350254, x_tip_le_m=6.759956,
                  root_chord_m=CR, tip_chord_m=CT, span_m=S, thickness_m=0.02794,
                  roll_angles_deg=(45, 135, 225, 315), cant_deg=0.0, body_radius_m=0.1905,
                  supersonic_method=method)


def test_linear_theory_fins_are_continuous_and_equal_diederich_subsonic():
    lin, ack = _fins('linear_theory'), _fins('ackeret')
    for m in (0.3, 0.8, 0.9):
        assert lin.cna_panel(m) == ack.cna_panel(m)
        assert lin.x_cp_linear_m(m) == pytest.approx(float(ack.x_cp_linear_m(m)), abs=1e-12)
    m_hi = lin.linear_theory_min_mach()
    assert m_hi == pytest.approx(ack.supersonic_validity_mach())       # supersonic LE
    for m in (0.9, m_hi):
        lo, hi = lin.cna_panel(m - 1e-7), lin.cna_panel(m + 1e-7)
        assert hi == pytest.approx(lo, rel=1e-4)
        assert float(lin.x_cp_linear_m(m + 1e-7)) == pytest.approx(
            float(lin.x_cp_linear_m(m - 1e-7)), abs=1e-5)
    # Reversed flow mirrors the CP on the MAC, as for the 'ackeret' rule.
    x, xr = float(lin.x_cp_linear_m(3.0)), float(lin.x_cp_linear_m(3.0, True))
    assert 0.5 * (x + xr) == pytest.approx(lin.x_mac_le_m + 0.5 * lin.mac_m)


@pytest.mark.parametrize('mach', [1.25, 1.3, 1.35, 1.4, 1.45])
def test_transonic_join_agrees_with_the_mach_box_of_subsonic_leading_edges(mach):
    # Below M_hi = 1.46 the leading edge is subsonic and the builder joins Diederich (Mach 0.9)
    # to linear theory (M_hi) by a cubic Hermite. The Mach box solved there all the same (its
    # subsonic-edge results checked on the delta wing above) gives the same slope within 1.5 %
    # and a CP no further aft (found 6 cm forward at Mach 1.25 to 6 mm at 1.35): the join is not
    # what leaves the sustainer's CP forward of the measured one at Mach 1.3-1.4, and linear
    # theory there would move it further forward (docs/aerodynamics.md section 7).
    lin = _fins('linear_theory')
    assert mach < lin.linear_theory_min_mach()
    cna, x_cp = lift_slope_and_centre(mach, CR, CT, S, S)
    assert lin.cna_panel(mach) == pytest.approx(float(cna), rel=0.015)
    assert lin.x_root_le_m + float(x_cp) <= float(lin.x_cp_linear_m(mach)) + 0.005


def test_linear_theory_lowers_the_low_supersonic_fin_lift():
    lin, ack = _fins('linear_theory'), _fins('ackeret')
    assert lin.cna_panel(1.5) < 0.8 * ack.cna_panel(1.5)
    assert lin.cna_panel(6.0) == pytest.approx(ack.cna_panel(6.0), rel=0.02)


def test_unknown_fin_method_refused_naming_the_key(tmp_path):
    vehicle = (builder.Path(__file__).resolve().parents[1] / 'config' / 'vehicle'
               / 'aerobee_150a_two_stage.yaml')
    tree = builder.stage_tree(vehicle, 'sustainer')
    assert tree['aerodynamics']['fin_supersonic_lift'] == 'linear_theory'
    tree['aerodynamics']['fin_supersonic_lift'] = 'busemann'
    with pytest.raises(ValueError, match='aerodynamics.fin_supersonic_lift'):
        builder.load_geometry(vehicle, tree)


def test_linear_theory_needs_a_supersonic_trailing_edge():
    with pytest.raises(ValueError, match='trailing edge'):
        lift_slope_and_centre(1.1, 1.0, 1.0, 0.5, -1.0)   # trailing edge swept 63 deg forward
    with pytest.raises(ValueError, match='M > 1'):
        lift_slope_and_centre(0.9, 1.0, 1.0, 0.5, 0.0)
    assert np.isfinite(lift_slope_and_centre(1.1, 1.0, 1.0, 0.5, 0.0)[0])

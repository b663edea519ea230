"""Second-order shock-expansion normal-force slope and CP of a pointed ogive-cylinder at small alpha.

An optional supersonic body-lift model (`aerodynamics.body_supersonic_lift:
second_order_shock_expansion`); the default, and the real vehicle's stages, keep the slender-body
value CN_a = 2 (docs/aerodynamics.md section 7 says why: with the afterbody carry-over this
method, like DATCOM's chart, predicts, the real sustainer's CP lands 0.3-0.9 cal forward of the
measured one).

Method (Syvertson & Dennis, NACA Report 1328, 1957, as summarised here):

* the tip is a cone of the nose's tip angle: surface pressure and Mach number from the exact
  Taylor-Maccoll solution (integrated here, RK4 from the shock; Taylor & Maccoll, Proc. Roy. Soc.
  A 139, 1933; checked against the small-angle theory of von Karman & Moore and NACA Report 1135
  in test/test_shock_expansion.py);
* along the surface, element by element: a Prandtl-Meyer expansion through each turn, then the
  second-order relaxation of the pressure toward the tangent-cone value p_c of the local
  inclination, p = p_c - (p_c - p_2) exp(-eta), eta = (dp/ds)_2 (s - s_2)/(p_c - p_2), with the
  gradient just behind the turn (dp/ds)_2 = (B_2/r)(Omega_1/Omega_2 sin d_1 - sin d_2)
  + (B_2/B_1)(Omega_1/Omega_2)(dp/ds)_1, B = gamma p M^2/(2(M^2 - 1)), Omega the area ratio
  A/A* of M; on the cylinder p_c = p_inf (the same law carries the nose's expansion onto the
  afterbody); where the gradient points away from p_c (hypersonic Mach numbers, near the tip)
  the relaxation is suspended (eta clipped at 0), where the law would otherwise diverge;
* near zero lift each meridian is such a body at the local inclination d + alpha cos(phi): the
  first-order pressure dCp/dalpha starts at the tip from the cone's lift (slender-body value
  CN_a = 2 per base area, i.e. dCp/dalpha = 4 tan d at the cone), is carried through each
  expansion in proportion to dp/dtheta = gamma p M^2/sqrt(M^2 - 1) (the flow-angle perturbation
  is conserved) and relaxes with the same exp(-eta) toward the tangent cone's (zero on the
  cylinder); CN_a = (pi/A_b) Int (dCp/dalpha) r dx.

Valid where the flow is supersonic everywhere (attached tip shock, supersonic cone surface
flow); the builder uses it from Mach `SOSE_MIN_MACH` and joins it to slender-body theory below.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

GAMMA = 1.4

#: Lowest Mach of the method in the builder (its tip flow must be well supersonic); below
#: `SOSE_JOIN_MACH` slender-body theory, linear in Mach between.
SOSE_MIN_MACH = 1.5
SOSE_JOIN_MACH = 1.2


def prandtl_meyer(mach):
    """Prandtl-Meyer angle nu(M) [rad]."""
    m = np.asarray(mach, dtype=float)
    a = np.sqrt((GAMMA + 1) / (GAMMA - 1))
    b = np.sqrt(np.maximum(m * m - 1, 0.0))
    return a * np.arctan(b / a) - np.arctan(b)


_M_GRID = 1.0 + np.geomspace(1e-6, 300.0, 40001)
_NU_GRID = prandtl_meyer(_M_GRID)


def _mach_from_nu(nu: float) -> float:
    """Inverse Prandtl-Meyer function: a dense table, refined by one Newton step."""
    m = float(np.interp(nu, _NU_GRID, _M_GRID))
    # d nu / dM = sqrt(M^2 - 1) / (M (1 + (gamma - 1)/2 M^2))
    slope = np.sqrt(m * m - 1) / (m * (1 + 0.5 * (GAMMA - 1) * m * m))
    return m - (float(prandtl_meyer(m)) - nu) / slope


def _p_over_p0(mach):
    return (1 + 0.5 * (GAMMA - 1) * mach * mach) ** (-GAMMA / (GAMMA - 1))


def _mach_from_p_ratio(r):
    return np.sqrt(2 / (GAMMA - 1) * (r ** (-(GAMMA - 1) / GAMMA) - 1))


@lru_cache(maxsize=128)
def cone_table(mach: float, n_sigma: int = 80, n_steps: int = 400):
    """Taylor-Maccoll cones at Mach `mach`: (half-angle [rad], surface Cp, surface Mach, shock
    angle [rad]) for attached weak shocks, from the free stream (half-angle 0) up to the largest
    half-angle with an attached shock.  Vectorised RK4 in the polar angle from each shock angle
    to the surface (radial velocity component -> 0); velocities over the limiting speed.
    """
    mu = np.arcsin(1.0 / mach)
    sig = mu + np.linspace(0, 1, n_sigma + 1)[1:] ** 3 * (np.radians(65.0) - mu)
    mn1 = mach * np.sin(sig)
    p21 = 1 + 2 * GAMMA / (GAMMA + 1) * (mn1 ** 2 - 1)
    mn2 = np.sqrt((1 + 0.5 * (GAMMA - 1) * mn1 ** 2) / (GAMMA * mn1 ** 2 - 0.5 * (GAMMA - 1)))
    theta_d = np.arctan(2 / np.tan(sig) * (mn1 ** 2 - 1)
                        / (mach ** 2 * (GAMMA + np.cos(2 * sig)) + 2))
    m2 = mn2 / np.sin(sig - theta_d)
    v2 = (2 / ((GAMMA - 1) * m2 ** 2) + 1) ** -0.5
    u, v = v2 * np.cos(sig - theta_d), -v2 * np.sin(sig - theta_d)

    def rhs(theta, u, v):
        a2 = 0.5 * (GAMMA - 1) * (1 - u * u - v * v)
        return v, (v * v * u - a2 * (2 * u + v / np.tan(theta))) / (a2 - v * v)

    # Steps clustered at the shock (quadratically), where a weak shock makes the equation stiff
    # (a^2 - v^2 -> 0 as the shock tends to a Mach wave).
    frac = (np.arange(n_steps + 1) / n_steps) ** 2
    theta = sig.copy()
    done = np.zeros(sig.shape, bool)
    delta = np.full(sig.shape, np.nan)
    u_c = np.full(sig.shape, np.nan)
    for k in range(n_steps):
        step = sig * (frac[k + 1] - frac[k])
        k1 = rhs(theta, u, v)
        k2 = rhs(theta - step / 2, u - step / 2 * k1[0], v - step / 2 * k1[1])
        k3 = rhs(theta - step / 2, u - step / 2 * k2[0], v - step / 2 * k2[1])
        k4 = rhs(theta - step, u - step * k3[0], v - step * k3[1])
        un = u - step / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        vn = v - step / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        cross = ~done & (vn >= 0)
        w = v / np.where(cross, v - vn, 1.0)
        delta = np.where(cross, theta - w * step, delta)
        u_c = np.where(cross, u + w * (un - u), u_c)
        done |= cross
        u, v, theta = un, vn, theta - step
        if done.all():
            break
    m_c = np.sqrt(2 / (GAMMA - 1) * u_c ** 2 / (1 - u_c ** 2))
    p_c = p21 * ((1 + 0.5 * (GAMMA - 1) * m2 ** 2)
                 / (1 + 0.5 * (GAMMA - 1) * m_c ** 2)) ** (GAMMA / (GAMMA - 1))
    cp = 2 / (GAMMA * mach ** 2) * (p_c - 1)
    last = int(np.nanargmax(np.where(np.isfinite(delta), delta, -1.0)))   # weak branch
    return (np.concatenate([[0.0], delta[:last + 1]]), np.concatenate([[0.0], cp[:last + 1]]),
            np.concatenate([[mach], m_c[:last + 1]]), np.concatenate([[mu], sig[:last + 1]]))


def _omega(m):
    return (1 / m) * ((1 + 0.5 * (GAMMA - 1) * m * m) / (0.5 * (GAMMA + 1))) ** (
        (GAMMA + 1) / (2 * (GAMMA - 1)))


def ogive_cylinder_lift(mach: float, x_m, r_m):
    """CN_a [per rad, on the base area] and CP [m from the tip] of the pointed body of revolution
    given by stations `x_m` (from 0) and radii `r_m` (r(0) = 0), by the method of the module
    docstring; also the stations, dCp/dalpha and the zero-lift Cp of each element."""
    x = np.asarray(x_m, dtype=float)
    r = np.asarray(r_m, dtype=float)
    delta_t, cp_t, mach_t, _ = cone_table(float(mach))
    q = 0.5 * GAMMA * mach ** 2               # free-stream q over p_inf
    de = np.arctan2(np.diff(r), np.diff(x))    # element inclinations
    ds = np.hypot(np.diff(x), np.diff(r))
    if de[0] > delta_t[-1]:
        raise ValueError(f'the tip shock detaches at Mach {mach} (tip half-angle '
                         f'{np.degrees(de[0]):.1f} deg)')

    def cone(d):
        return 1 + q * np.interp(d, delta_t, cp_t), np.interp(d, delta_t, mach_t)

    p1, m1 = cone(de[0])
    if m1 <= 1.05:
        raise ValueError(f'the tip cone flow is not supersonic at Mach {mach}')
    p_total = p1 / _p_over_p0(m1)
    g1 = 0.0
    cpa1 = 4.0 * np.tan(de[0])                 # slender-body cone: CN_a = 2 per base area
    p_out, cpa_out = [p1], [cpa1]
    for i in range(1, de.size):
        d1, d2 = de[i - 1], de[i]
        m2 = _mach_from_nu(float(prandtl_meyer(m1)) + (d1 - d2))
        p2 = p_total * _p_over_p0(m2)
        b1 = GAMMA * p1 * m1 ** 2 / (2 * (m1 ** 2 - 1))
        b2 = GAMMA * p2 * m2 ** 2 / (2 * (m2 ** 2 - 1))
        om = _omega(m1) / _omega(m2)
        g2 = b2 / r[i] * (om * np.sin(d1) - np.sin(d2)) + b2 / b1 * om * g1
        p_c = cone(d2)[0] if d2 > 0.0 else 1.0
        cpa_c = 4.0 * np.tan(max(d2, 0.0))
        lam = (p2 * m2 ** 2 / np.sqrt(m2 ** 2 - 1)) / (p1 * m1 ** 2 / np.sqrt(m1 ** 2 - 1))
        if abs(p_c - p2) > 1e-14:
            # Where the gradient points away from p_c (hypersonic, near the tip) the law would
            # diverge: the relaxation is suspended there (eta clipped at 0).
            e = np.exp(-max(g2 * ds[i] / (p_c - p2), 0.0))
            p3, g3 = p_c - (p_c - p2) * e, g2 * e
        else:
            e, p3, g3 = 1.0, p2, g2
        cpa1 = (1 - e) * cpa_c + e * lam * cpa1
        p1, m1, g1 = p3, float(_mach_from_p_ratio(p3 / p_total)), g3
        p_out.append(p3)
        cpa_out.append(cpa1)
    cpa = np.array(cpa_out)
    xm, rm, dx = 0.5 * (x[1:] + x[:-1]), 0.5 * (r[1:] + r[:-1]), np.diff(x)
    load = cpa * rm * dx
    cna = np.pi / (np.pi * r[-1] ** 2) * float(np.sum(load))
    return cna, float(np.sum(load * xm) / np.sum(load)), xm, cpa, (np.array(p_out) - 1) / q

"""Outline of a vehicle as a viewer draws it: the nose, the body pieces and the fin panels of each
stage, as solids built from the vehicle file's parsed geometry (``Stage.shape``), and the CG they
are drawn about.

Stations x are metres aft of the nose tip, as in the vehicle file. Points are in core body axes
(FRD: x along the rocket axis toward the nose, z down) with the origin at the nose tip, so a
station x is at body x = -x; about the CG at station x_cg a point is at x_cg - x (ROS FLU is a
half turn about x away: aerobee_sim.interface.conversions). The solids:

* the nose (``vehicle.geometry.NOSE_SHAPES``): the tangent ogive of the aerodynamic model
  (``OgiveCylinder.radius_at``, [3] App. A) or a cone, as ``nose_slices`` stacked frusta;
* the body: the forward cylinder and each ``geometry.body.sections`` piece (a cylinder or a
  conical shoulder / boattail) as a frustum;
* each fin set: flat trapezoidal panels (root chord on the body surface, ``span_m`` the exposed
  semi-span) at the set's DATCOM PHIF roll angles (clockwise from the top looking forward: span
  direction (0, sin phi, -cos phi) in FRD, as ``FinSet.panel_angles_a_rad``), ``thickness_m``
  thick.

Every part belongs to the stage that adds it to the stack (``config.stack_aero_sections``: a
lower stage lists only its own components), so a separated stage's parts can be dropped. Pure
(numpy); no ROS.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterable, Optional, Sequence

import numpy as np

from aerobee_sim.vehicle.geometry import NOSE_SHAPES, Body, FinSetGeometry

__all__ = ['Frustum', 'FinPanel', 'Part', 'Outline', 'vehicle_outline', 'triangles',
           'CgModel', 'cg_station_m', 'NOSE_SHAPES']

_EPS_X = 1e-9


@dataclass(frozen=True)
class Frustum:
    """A truncated cone between two stations [m aft of the nose tip] with its end radii [m]."""

    x_fore_m: float
    x_aft_m: float
    r_fore_m: float
    r_aft_m: float

    @property
    def length_m(self) -> float:
        return self.x_aft_m - self.x_fore_m


@dataclass(frozen=True)
class FinPanel:
    """One trapezoidal panel of the fin set ``planform`` (its chords, span, thickness), at
    ``root_radius_m`` from the axis; ``roll_deg`` is its DATCOM PHIF angle."""

    planform: FinSetGeometry
    root_radius_m: float
    roll_deg: float

    def span_direction_frd(self) -> tuple[float, float, float]:
        """Unit vector from the root to the tip, FRD: (0, sin phi, -cos phi)."""
        phi = math.radians(self.roll_deg)
        return (0.0, math.sin(phi), -math.cos(phi))

    def corners(self) -> tuple[tuple[float, float], ...]:
        """(station [m], distance from the axis [m]) of root LE, root TE, tip TE, tip LE."""
        f = self.planform
        r0, r1 = self.root_radius_m, self.root_radius_m + f.span_m
        return ((f.x_root_le_m, r0), (f.x_root_le_m + f.root_chord_m, r0),
                (f.x_tip_le_m + f.tip_chord_m, r1), (f.x_tip_le_m, r1))


@dataclass(frozen=True)
class Part:
    """A solid of the outline: ``kind`` 'nose', 'body' or 'fins'; ``stage`` the stage it leaves
    with; ``name`` unique in the outline ('nose', '<stage>_body' or the fin set's key)."""

    name: str
    stage: str
    kind: str
    frusta: tuple[Frustum, ...] = ()
    panels: tuple[FinPanel, ...] = ()

    def extent_m(self) -> tuple[float, float]:
        """(foremost, aftmost) station of the part [m]."""
        xs = [f.x_fore_m for f in self.frusta] + [f.x_aft_m for f in self.frusta]
        for p in self.panels:
            xs += [x for x, _ in p.corners()]
        return min(xs), max(xs)


@dataclass(frozen=True)
class Outline:
    """The parts of a vehicle, top stage's first (nose, body, fin sets), then each lower stage's."""

    vehicle_name: str
    parts: tuple[Part, ...]

    def of_stages(self, stages: Iterable[str]) -> tuple[Part, ...]:
        """The parts that belong to the given stages."""
        wanted = set(stages)
        return tuple(p for p in self.parts if p.stage in wanted)

    def part(self, name: str) -> Part:
        for p in self.parts:
            if p.name == name:
                return p
        raise KeyError(f'the outline has no part {name!r}; it has '
                       f'{", ".join(p.name for p in self.parts)}')

    def length_m(self, parts: Optional[Sequence[Part]] = None) -> float:
        """From the foremost to the aftmost point of the parts (all by default) [m]."""
        ext = [p.extent_m() for p in (self.parts if parts is None else parts)]
        return max(b for _, b in ext) - min(a for a, _ in ext)


def _nose_radius(body: Body, x: np.ndarray) -> np.ndarray:
    r, ln = body.radius_m, body.nose.length_m
    if body.nose.shape == 'cone':
        return r * np.clip(x / ln, 0.0, 1.0)
    # The aerodynamic model's tangent ogive: one source of the ogive equation.
    from aerobee_sim.vehicle.aero.components.body import OgiveCylinder
    return np.asarray(OgiveCylinder(length_m=body.length_m, diameter_m=body.diameter_m,
                                    nose_length_m=ln).radius_at(x), dtype=float)


def _fin_panels(fins: FinSetGeometry, radius_at) -> tuple[FinPanel, ...]:
    r0 = float(radius_at(fins.x_root_le_m))
    return tuple(FinPanel(fins, r0, a) for a in fins.roll_angles_deg)


def vehicle_outline(vehicle: Any, nose_slices: int = 16) -> Outline:
    """The outline of a parsed vehicle (``config.load_vehicle`` or a scenario's ``vehicle``).

    The lowest stage's geometry is the whole stack's (``Stage.shape``, composed as flown and
    parsed by ``vehicle.geometry``); each stage owns what its geometry adds to the stage's
    above.
    """
    if nose_slices < 1:
        raise ValueError(f'nose_slices must be >= 1, got {nose_slices}')
    stages = list(vehicle.stages)
    if any(st.shape is None for st in stages):
        raise ValueError(f'{vehicle.name}: geometry.body is missing: no outline')
    body = stages[0].shape.body
    # Radius along the whole stack: the nose, then the piecewise-linear body.
    ln = body.nose.length_m
    xs, rs = body.profile()

    def radius_at(x: float) -> float:
        if x < ln:
            return float(_nose_radius(body, np.array([x]))[0])
        return float(np.interp(x, xs, rs))

    parts: list[Part] = []
    x_edges = np.linspace(0.0, ln, nose_slices + 1)
    r_edges = _nose_radius(body, x_edges)
    top = stages[-1]
    parts.append(Part('nose', top.name, 'nose', tuple(
        Frustum(float(a), float(b), float(ra), float(rb))
        for a, b, ra, rb in zip(x_edges[:-1], x_edges[1:], r_edges[:-1], r_edges[1:]))))
    # Body pieces between the stations where the profile changes, each to the stage whose
    # geometry first reaches it (top down).
    ends = [(st.name, st.shape.body.length_m) for st in reversed(stages)]
    joints = sorted({ln, body.length_m}
                    | {s.x_fore_m for s in body.sections}
                    | {s.x_fore_m + s.length_m for s in body.sections})
    by_stage: dict[str, list[Frustum]] = {}
    for a, b in zip(joints[:-1], joints[1:]):
        if b - a <= _EPS_X:
            continue
        owner = next((name for name, end in ends if 0.5 * (a + b) < end), stages[0].name)
        ra = float(np.interp(a + _EPS_X, xs, rs))
        rb = float(np.interp(b - _EPS_X, xs, rs))
        by_stage.setdefault(owner, []).append(Frustum(a, b, ra, rb))
    seen: set[str] = set()
    for st in reversed(stages):
        if st.name in by_stage:
            parts.append(Part(f'{st.name}_body', st.name, 'body', tuple(by_stage[st.name])))
        for fins in st.shape.fin_sets:
            if fins.name in seen:
                continue
            seen.add(fins.name)
            parts.append(Part(fins.name, st.name, 'fins', panels=_fin_panels(fins, radius_at)))
    return Outline(vehicle_name=str(vehicle.name), parts=tuple(parts))


def _ring(x: float, r: float, segments: int) -> np.ndarray:
    """Points of a circle of radius r at station x, FRD about the nose tip."""
    a = np.linspace(0.0, 2.0 * math.pi, segments, endpoint=False)
    return np.stack([np.full(segments, -x), r * np.cos(a), r * np.sin(a)], axis=1)


def triangles(part: Part, segments: int = 24) -> np.ndarray:
    """The part's surface as triangles, shape (n, 3, 3), FRD about the nose tip [m]: each frustum's
    side (and, at the aft end of a body part, its base disc); each panel as a thin box (both
    faces, the four edges)."""
    tris: list[np.ndarray] = []
    for f in part.frusta:
        a, b = _ring(f.x_fore_m, f.r_fore_m, segments), _ring(f.x_aft_m, f.r_aft_m, segments)
        a2, b2 = np.roll(a, -1, axis=0), np.roll(b, -1, axis=0)
        tris += [np.stack([a, b, b2], axis=1), np.stack([a, b2, a2], axis=1)]
    if part.kind == 'body' and part.frusta:
        last = part.frusta[-1]
        ring = _ring(last.x_aft_m, last.r_aft_m, segments)
        centre = np.broadcast_to(np.array([-last.x_aft_m, 0.0, 0.0]), ring.shape)
        tris.append(np.stack([centre, np.roll(ring, -1, axis=0), ring], axis=1))
    for p in part.panels:
        span = np.array(p.span_direction_frd())
        normal = np.cross([1.0, 0.0, 0.0], span)       # unit: span is perpendicular to x
        half = 0.5 * max(p.planform.thickness_m, 1e-3) * normal
        quad = np.array([[-x, 0.0, 0.0] + r * span for x, r in p.corners()])
        up, down = quad + half, quad - half
        # Wound so that every normal points out of the plate (counter-clockwise seen from out).
        tris += [np.array([up[0], up[2], up[1]])[None], np.array([up[0], up[3], up[2]])[None],
                 np.array([down[0], down[1], down[2]])[None],
                 np.array([down[0], down[2], down[3]])[None]]
        for i in range(4):
            j = (i + 1) % 4
            tris += [np.array([up[i], down[j], down[i]])[None],
                     np.array([up[i], up[j], down[j]])[None]]
    return np.concatenate(tris, axis=0) if tris else np.zeros((0, 3, 3))


class CgModel:
    """CG station [m aft of the nose tip] of some stages' mass items (thesis eq 3.1) over their
    burns, less the mass items named in ``without`` (the payload's, after its separation); every
    motor of those stages ignites at the same time, as the simulator lights them."""

    def __init__(self, vehicle: Any, stages: Sequence[str], without: Sequence[str] = ()):
        from aerobee_sim.vehicle.stack import stack_models
        chosen = [st for st in vehicle.stages if st.name in set(stages)]
        if not chosen:
            raise ValueError(f'no stage of {vehicle.name!r} among {list(stages)}')
        self.motors, self.mass = stack_models(chosen)
        self.without = frozenset(without)

    def x_cg_m(self, t_burn_s: Optional[float]) -> float:
        """At ``t_burn_s`` after ignition (None: before ignition, full tanks)."""
        from aerobee_sim.vehicle.mass_properties import combine
        fractions = [1.0 if t_burn_s is None else m.propellant_fraction(t_burn_s)
                     for m in self.motors]
        if not self.without:
            return float(self.mass.at(fractions).x_cg_m)
        parts = [(item, m) for item, m in self.mass.parts(fractions)
                 if item.name not in self.without]
        return float(combine(parts).x_cg_m)

    def range_m(self) -> tuple[float, float]:
        """(lowest, highest) CG station [m] over the burns, sampled at ignition and at 65 times
        of the longest burn (a URDF joint's limits)."""
        burn = max((m.burn_time_s for m in self.motors), default=0.0)
        xs = [self.x_cg_m(None)] + [self.x_cg_m(burn * k / 64.0) for k in range(65)]
        return min(xs), max(xs)


def cg_station_m(vehicle: Any, stages: Sequence[str], t_burn_s: Optional[float],
                 without: Sequence[str] = ()) -> float:
    """:meth:`CgModel.x_cg_m` in one call."""
    return CgModel(vehicle, stages, without).x_cg_m(t_burn_s)

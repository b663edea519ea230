"""The vehicle outline in ROS terms, for viz_node: the URDF of ``robot_description``, the marker
geometry, the transforms, and the bookkeeping of a flight (``FlightView``: which parts fly
together, where the separated bodies and the impacts are, the decimated trajectory).

Pure data and math (no rclpy); the message classes are imported only by the ``*_msg`` builders.

Frames (REP 103/105): ``body_frame_id`` (base_link) is FLU at the CG as flown; the URDF's
``airframe`` link is FLU with its origin at the nose tip, joined to base_link by the prismatic
joint ``cg_to_nose_tip`` along x, whose position is the CG station x_cg(t) [m aft of the nose
tip] (the nose tip is x_cg ahead of the CG); every part's link (``nose``, ``<stage>_body``, fin
sets by their keys) sits on ``airframe`` by a fixed joint at the same origin, its visuals at their
stations (body x = -station). URDF has no cone, so each frustum is drawn as a cylinder of its mean
radius (the nose as 16 stacked slices) and each fin panel as a box of its mean chord, span and
thickness centred on the mid-chord at mid-span; the markers carry the exact outline (triangles).
The URDF's link names are unprefixed (robot_state_publisher's convention); viz_node puts its
``frame_prefix`` (``topics.frame_id``) on the same names where it publishes them as tf frames.
"""
from __future__ import annotations

import collections
import math
from dataclasses import dataclass, field
from typing import Any, Optional, Sequence
from xml.sax.saxutils import quoteattr

from aerobee_sim.interface import conversions
from aerobee_sim.vehicle.outline import CgModel, Outline, Part, triangles, vehicle_outline

__all__ = ['AIRFRAME_LINK', 'CG_JOINT', 'COLORS', 'urdf', 'airframe_points_flu', 'offset_pose',
           'earth_to_world', 'pose_from_event', 'Body', 'Impact', 'FlightView']

AIRFRAME_LINK = 'airframe'
CG_JOINT = 'cg_to_nose_tip'
#: RGBA by part kind; a lower stage's parts are drawn in BOOSTER_COLOR.
COLORS = {'nose': (0.92, 0.92, 0.95, 1.0), 'body': (0.72, 0.74, 0.78, 1.0),
          'fins': (0.20, 0.24, 0.30, 1.0)}
BOOSTER_COLOR = (0.95, 0.55, 0.15, 1.0)
_MIN_THICKNESS_M = 1e-3


def part_color(part: Part, top_stage: str) -> tuple[float, float, float, float]:
    return COLORS[part.kind] if part.stage == top_stage else BOOSTER_COLOR


def _f(x: float) -> str:
    return f'{x:.6g}'


def _visuals(part: Part) -> list[str]:
    """URDF <visual> elements of a part in its link frame (FLU, origin at the nose tip)."""
    out = []
    for f in part.frusta:
        # A cylinder's axis is its z: pitch it by +90 deg onto x.
        out.append(f'    <visual>\n      <origin xyz="{_f(-0.5 * (f.x_fore_m + f.x_aft_m))} 0 0" '
                   f'rpy="0 {_f(math.pi / 2)} 0"/>\n      <geometry><cylinder radius='
                   f'"{_f(0.5 * (f.r_fore_m + f.r_aft_m))}" length="{_f(f.length_m)}"/></geometry>'
                   f'\n      <material name="{part.name}"/>\n    </visual>')
    for p in part.panels:
        span = conversions.frd_to_flu(p.span_direction_frd())
        roll = math.atan2(span[2], span[1])        # turns the box's y onto the span
        f = p.planform
        x_mid = 0.5 * ((f.x_root_le_m + 0.5 * f.root_chord_m)
                       + (f.x_tip_le_m + 0.5 * f.tip_chord_m))
        r_mid = p.root_radius_m + 0.5 * f.span_m
        chord = 0.5 * (f.root_chord_m + f.tip_chord_m)
        out.append(f'    <visual>\n      <origin xyz="{_f(-x_mid)} {_f(r_mid * span[1])} '
                   f'{_f(r_mid * span[2])}" rpy="{_f(roll)} 0 0"/>\n      <geometry><box size='
                   f'"{_f(chord)} {_f(f.span_m)} {_f(max(f.thickness_m, _MIN_THICKNESS_M))}"/>'
                   f'</geometry>\n      <material name="{part.name}"/>\n    </visual>')
    return out


def urdf(outline: Outline, parts: Sequence[Part], body_frame_id: str = 'base_link',
         cg_range_m: tuple[float, float] = (0.0, 0.0), top_stage: str = '') -> str:
    """URDF text of ``parts`` of the outline (see the module docstring for links and joints)."""
    name = quoteattr(outline.vehicle_name)
    lines = ['<?xml version="1.0"?>', f'<robot name={name}>']
    for part in parts:
        r, g, b, a = part_color(part, top_stage)
        lines.append(f'  <material name="{part.name}"><color rgba="{_f(r)} {_f(g)} {_f(b)} '
                     f'{_f(a)}"/></material>')
    lines += [f'  <link name={quoteattr(body_frame_id)}/>', f'  <link name="{AIRFRAME_LINK}"/>',
              f'  <joint name="{CG_JOINT}" type="prismatic">',
              f'    <parent link={quoteattr(body_frame_id)}/>',
              f'    <child link="{AIRFRAME_LINK}"/>', '    <axis xyz="1 0 0"/>',
              f'    <limit lower="{_f(cg_range_m[0])}" upper="{_f(cg_range_m[1])}" effort="0" '
              'velocity="1000"/>', '  </joint>']
    for part in parts:
        lines.append(f'  <link name="{part.name}">')
        lines += _visuals(part)
        lines += ['  </link>', f'  <joint name="{part.name}_joint" type="fixed">',
                  f'    <parent link="{AIRFRAME_LINK}"/>', f'    <child link="{part.name}"/>',
                  '    <origin xyz="0 0 0" rpy="0 0 0"/>', '  </joint>']
    lines.append('</robot>')
    return '\n'.join(lines) + '\n'


def airframe_points_flu(part: Part, segments: int = 24) -> list[tuple[float, float, float]]:
    """The part's triangles (``outline.triangles``) as a TRIANGLE_LIST's points, FLU about the
    nose tip (three points a triangle)."""
    return [conversions.frd_to_flu(v) for v in triangles(part, segments).reshape(-1, 3)]


def offset_pose(position: Sequence[float], q_xyzw: Sequence[float],
                x_body_m: float) -> tuple[tuple[float, float, float], tuple[float, ...]]:
    """The pose of the frame ``x_body_m`` ahead of a body's origin along its FLU x (the nose tip,
    x_cg ahead of the CG): p + R(q) (x, 0, 0), same orientation."""
    d = conversions.quat_rotate(conversions.xyzw_to_wxyz(q_xyzw), (x_body_m, 0.0, 0.0))
    return (float(position[0]) + d[0], float(position[1]) + d[1],
            float(position[2]) + d[2]), tuple(float(c) for c in q_xyzw)


def earth_to_world(latitude_deg: float, longitude_deg: float, height_m: float):
    """(translation [m], rotation xyzw) of the world frame (ENU at the launch point) in ECEF:
    the launch point's WGS84 position and the ENU axes' attitude there (REP 105 earth -> odom)."""
    from aerobee_sim.dynamics import quaternion
    from aerobee_sim.environment.geodesy import LaunchSite
    site = LaunchSite(math.radians(latitude_deg), math.radians(longitude_deg), height_m)
    q = conversions.q_ecef_from_enu(quaternion.from_dcm(site.dcm_ecef_from_ned))
    return tuple(float(c) for c in site.origin_ecef), conversions.wxyz_to_xyzw(q)


def pose_from_event(event: dict):
    """(position ENU, q_enu_from_flu xyzw) of an events message's state, or None without one
    (``euler_rad``: the core's 3-2-1 roll, pitch, yaw from NED to FRD, thesis eq 2.14)."""
    from aerobee_sim.dynamics import quaternion
    p, e = event.get('position_enu_m'), event.get('euler_rad')
    if not (isinstance(p, list) and len(p) == 3 and all(isinstance(c, (int, float)) for c in p)):
        return None
    if isinstance(e, list) and len(e) == 3 and all(isinstance(c, (int, float)) for c in e):
        q = conversions.q_enu_from_flu_xyzw(quaternion.from_euler(*e))
    else:
        q = (0.0, 0.0, 0.0, 1.0)
    return tuple(float(c) for c in p), q


@dataclass
class Body:
    """A separated body: its parts and its last known pose, that of a point ``x_cg_m`` aft of
    the nose tip (the separation event's body, then its own CG once its own odom arrives)."""

    name: str
    parts: tuple[Part, ...]
    x_cg_m: float
    position: tuple[float, float, float]
    q_xyzw: tuple[float, float, float, float]
    own_x_cg_m: float = 0.0


@dataclass(frozen=True)
class Impact:
    name: str
    t_s: float
    position: tuple[float, float, float]
    range_m: float


@dataclass
class FlightView:
    """What viz_node draws, from the odom and events streams (no ROS).

    ``on_event`` returns True when the stack changed (the description must be republished);
    ``on_odom`` returns True when the sim time went back (a reset: everything starts again).
    """

    vehicle: Any
    body_frame_id: str = 'base_link'
    trajectory_period_s: float = 0.5
    trajectory_max_poses: int = 20000
    outline: Outline = field(init=False)
    attached: list = field(init=False)
    released: bool = field(init=False)
    t_ignition_s: Optional[float] = field(init=False)
    bodies: dict = field(init=False)
    impacts: list = field(init=False)
    trajectory: collections.deque = field(init=False)
    dropped_parts: list = field(init=False)

    def __post_init__(self) -> None:
        self.outline = vehicle_outline(self.vehicle)
        self._cg_models: dict = {}
        self.reset()

    def reset(self) -> None:
        self.attached = [st.name for st in self.vehicle.stages]
        self.released = False
        self.t_ignition_s = None
        self.bodies = {}
        self.impacts = []
        self.trajectory = collections.deque(maxlen=self.trajectory_max_poses)
        self.dropped_parts = []          # parts to delete from the rocket's markers
        self._last_t: Optional[float] = None
        self._last_pose_t = -math.inf

    @property
    def top_stage(self) -> str:
        return self.vehicle.stages[-1].name

    def _payload_items(self) -> tuple[str, ...]:
        rec = getattr(self.vehicle, 'recovery', None)
        return tuple(rec.mass_items) if rec is not None else ()

    def _cg(self, stages: Sequence[str], without: Sequence[str] = ()) -> CgModel:
        key = (tuple(stages), tuple(without))
        if key not in self._cg_models:
            self._cg_models[key] = CgModel(self.vehicle, stages, without)
        return self._cg_models[key]

    def cg_model(self) -> CgModel:
        """The mass model of what flies on odom now."""
        return self._cg(self.attached, self._payload_items() if self.released else ())

    def parts(self) -> tuple[Part, ...]:
        """The parts flying on odom now (the nose leaves with the payload)."""
        parts = self.outline.of_stages(self.attached)
        return tuple(p for p in parts if not (self.released and p.kind == 'nose'))

    def t_burn(self, t_s: float) -> Optional[float]:
        return None if self.t_ignition_s is None else t_s - self.t_ignition_s

    def x_cg_m(self, t_s: float) -> float:
        """CG station [m aft of the nose tip] of what flies on odom at sim time ``t_s``."""
        return self.cg_model().x_cg_m(self.t_burn(t_s))

    def description(self) -> str:
        return urdf(self.outline, self.parts(), self.body_frame_id, self.cg_model().range_m(),
                    self.top_stage)

    def on_event(self, event: dict) -> bool:
        name, t_s = event.get('event'), event.get('t_s')
        if not isinstance(name, str) or not isinstance(t_s, (int, float)):
            return False
        pose = pose_from_event(event)
        lower = [st.name for st in self.vehicle.stages[:-1]]
        if name == 'liftoff':
            self.t_ignition_s = float(t_s)
        elif name.endswith('_separation') and name[:-len('_separation')] in lower:
            stage = name[:-len('_separation')]
            if stage not in self.attached:
                return False
            self.attached.remove(stage)
            parts = self.outline.of_stages([stage])
            self.dropped_parts += list(parts)
            if pose is not None:
                # The event's state is the body flying on (its CG): the nose tip, common to both,
                # is that body's x_cg ahead; the stage's own odom, if any, is at its own CG.
                self.bodies[stage] = Body(stage, parts, self.x_cg_m(float(t_s)), *pose,
                                          own_x_cg_m=self._cg([stage]).x_cg_m(
                                              self.t_burn(float(t_s))))
            return True
        elif name == 'payload_separation' and not self.released:
            nose = tuple(p for p in self.outline.of_stages(self.attached) if p.kind == 'nose')
            self.released = True
            self.dropped_parts += list(nose)
            if pose is not None:
                # As above (the event's state is the stage left over); the payload's own CG is
                # not in the vehicle's outline terms, so its own odom is drawn about the same.
                x_cg = self.x_cg_m(float(t_s))
                self.bodies['payload'] = Body('payload', nose, x_cg, *pose, own_x_cg_m=x_cg)
            return True
        elif name == 'impact' or name.endswith('_impact'):
            if pose is not None and not any(i.name == name for i in self.impacts):
                rng = event.get('range_m')
                self.impacts.append(Impact(name, float(t_s), pose[0],
                                           float(rng) if isinstance(rng, (int, float)) else
                                           math.hypot(pose[0][0], pose[0][1])))
        return False

    def on_body_odom(self, body: str, position: Sequence[float], q_xyzw: Sequence[float]) -> None:
        """A separated body's own odom (``<stage>/odom``, ``payload/odom``) moves its marker.

        sim_node flies a separated body as a point mass, whose odom carries the identity
        orientation (it has none): the marker then keeps the attitude it separated with."""
        if body in self.bodies:
            self.bodies[body].x_cg_m = self.bodies[body].own_x_cg_m
            self.bodies[body].position = tuple(float(c) for c in position)
            if tuple(float(c) for c in q_xyzw) != (0.0, 0.0, 0.0, 1.0):
                self.bodies[body].q_xyzw = tuple(float(c) for c in q_xyzw)

    def on_odom(self, t_s: float, position: Sequence[float], q_xyzw: Sequence[float]) -> bool:
        """Record the rocket's pose; True after a jump back in time (the simulation was reset)."""
        went_back = self._last_t is not None and t_s < self._last_t - 1e-9
        if went_back:
            self.reset()
        self._last_t = t_s
        if t_s >= self._last_pose_t + self.trajectory_period_s - 1e-9:
            self.trajectory.append((t_s, tuple(position), tuple(q_xyzw)))
            self._last_pose_t = t_s
        return went_back

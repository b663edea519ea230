"""The messages RViz and Foxglove draw of a ``FlightView``: markers, the trajectory, transforms.

The geometry (parts, colours, poses, the trajectory and impacts) is ``aerobee_sim.interface.
description``, without ROS; this fills ``visualization_msgs``, ``nav_msgs`` and ``geometry_msgs``.
"""
from __future__ import annotations

from typing import Any

from geometry_msgs.msg import Point, PoseStamped, TransformStamped
from nav_msgs.msg import Path
from visualization_msgs.msg import Marker, MarkerArray

from aerobee_sim.interface.description import (FlightView, Part, airframe_points_flu, offset_pose,
                                               part_color)

__all__ = ['MarkerBuilder', 'path_msg', 'transform_msg', 'IMPACT_DISC_DIAMETER_M',
           'IMPACT_TEXT_HEIGHT_M']

IMPACT_DISC_DIAMETER_M = 500.0   # seen from a whole flight's view (tens of km)
IMPACT_TEXT_HEIGHT_M = 400.0


class MarkerBuilder:
    """visualization_msgs/MarkerArray of a FlightView: one TRIANGLE_LIST per part (namespace
    'rocket' for what flies on odom, the body's name for a separated one; id = the part's index
    in the outline), an impact disc and label per impact (namespaces 'impacts',
    'impact_labels'), DELETE of the parts that left the rocket. Points cached per part."""

    def __init__(self, view: FlightView, world_frame_id: str, segments: int = 24):
        self.view, self.frame, self.segments = view, world_frame_id, segments
        self._points: dict = {}
        self._ids = {p.name: i for i, p in enumerate(view.outline.parts)}

    def _part_marker(self, ns: str, part: Part, stamp: Any, position, q_xyzw) -> Any:
        m = Marker()
        m.header.frame_id, m.header.stamp = self.frame, stamp
        m.ns, m.id, m.type, m.action = ns, self._ids[part.name], Marker.TRIANGLE_LIST, Marker.ADD
        p, o = m.pose.position, m.pose.orientation
        p.x, p.y, p.z = position
        o.x, o.y, o.z, o.w = q_xyzw
        m.scale.x = m.scale.y = m.scale.z = 1.0
        m.color.r, m.color.g, m.color.b, m.color.a = part_color(part, self.view.top_stage)
        if part.name not in self._points:
            self._points[part.name] = [Point(x=x, y=y, z=z)
                                       for x, y, z in airframe_points_flu(part, self.segments)]
        m.points = self._points[part.name]
        return m

    def build(self, stamp: Any, position, q_xyzw, t_s: float) -> Any:
        """The array at the rocket's odom pose (its CG) at sim time ``t_s``."""
        view, out = self.view, MarkerArray()
        for part in view.dropped_parts:
            m = Marker()
            m.header.frame_id, m.header.stamp = self.frame, stamp
            m.ns, m.id, m.action = 'rocket', self._ids[part.name], Marker.DELETE
            out.markers.append(m)
        view.dropped_parts = []
        tip = offset_pose(position, q_xyzw, view.x_cg_m(t_s))
        out.markers += [self._part_marker('rocket', p, stamp, *tip) for p in view.parts()]
        for body in view.bodies.values():
            tip = offset_pose(body.position, body.q_xyzw, body.x_cg_m)
            out.markers += [self._part_marker(body.name, p, stamp, *tip) for p in body.parts]
        for k, imp in enumerate(view.impacts):
            disc, text = Marker(), Marker()
            for m in (disc, text):
                m.header.frame_id, m.header.stamp = self.frame, stamp
                m.id, m.action = k, Marker.ADD
                m.pose.position.x, m.pose.position.y, m.pose.position.z = imp.position
                m.pose.orientation.w = 1.0
            disc.ns, disc.type = 'impacts', Marker.CYLINDER
            disc.scale.x = disc.scale.y = IMPACT_DISC_DIAMETER_M
            disc.scale.z = 1.0
            disc.color.r, disc.color.g, disc.color.b, disc.color.a = 0.9, 0.1, 0.1, 0.8
            text.ns, text.type = 'impact_labels', Marker.TEXT_VIEW_FACING
            text.pose.position.z += IMPACT_TEXT_HEIGHT_M
            text.scale.z = IMPACT_TEXT_HEIGHT_M
            text.color.r = text.color.g = text.color.b = text.color.a = 1.0
            text.text = f'{imp.name} t = {imp.t_s:.1f} s, {imp.range_m / 1000.0:.2f} km'
            out.markers += [disc, text]
        return out


def path_msg(view: FlightView, world_frame_id: str, stamp: Any) -> Any:
    """nav_msgs/Path of the decimated trajectory (the CG's poses, each stamped with its time)."""
    out = Path()
    out.header.frame_id, out.header.stamp = world_frame_id, stamp
    for t_s, p, q in view.trajectory:
        ps = PoseStamped()
        ps.header.frame_id = world_frame_id
        ns = int(round(t_s * 1e9))
        ps.header.stamp.sec, ps.header.stamp.nanosec = ns // 1_000_000_000, ns % 1_000_000_000
        ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = p
        o = ps.pose.orientation
        o.x, o.y, o.z, o.w = q
        out.poses.append(ps)
    return out


def transform_msg(parent: str, child: str, stamp: Any, translation, q_xyzw) -> Any:
    """geometry_msgs/TransformStamped parent -> child."""
    t = TransformStamped()
    t.header.frame_id, t.header.stamp, t.child_frame_id = parent, stamp, child
    tr, r = t.transform.translation, t.transform.rotation
    tr.x, tr.y, tr.z = (float(c) for c in translation)
    r.x, r.y, r.z, r.w = (float(c) for c in q_xyzw)
    return t

"""Render viz_node's marker geometry along a headless flight (matplotlib, no ROS).

    .venv/bin/python scripts/render_markers.py [--scenario aerobee150a_two_stage] \
        [--out docs/img/viz_markers.png]

The same code path as viz_node: ``description.FlightView`` fed with the flight's events (as
sim_node's events topic carries them) and poses (odom: ENU, FLU), the parts' triangles
(``airframe_points_flu``) placed at ``offset_pose`` of the CG as flown. Left: the stack on the
way up, at true scale; middle: just after booster separation, the sustainer and the booster
where they parted; right: the whole trajectory (the decimated path) with the outline drawn 3000
times larger at a few poses and the impact points.
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np


def _world(points_flu, tip, q_xyzw):
    from aerobee_sim.interface import conversions
    q = conversions.xyzw_to_wxyz(q_xyzw)
    return np.array([np.add(tip, conversions.quat_rotate(q, p)) for p in points_flu])


def _pose(snap):
    from aerobee_sim.interface import conversions
    return conversions.ned_to_enu(snap.position_ned_m), conversions.q_enu_from_flu_xyzw(
        snap.q_ned_from_body)


def _event(ev):
    from aerobee_sim.interface import conversions
    s = ev.snapshot
    return {'event': ev.name, 't_s': ev.t_s,
            'position_enu_m': list(conversions.ned_to_enu(s.position_ned_m)),
            'euler_rad': list(s.euler_rad), 'range_m': math.hypot(*s.position_ned_m[:2])}


def _draw(ax, view, t_s, pose, scale=1.0, colors=True):
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from aerobee_sim.interface import description
    bodies = [(view.parts(), view.x_cg_m(t_s), pose)]
    bodies += [(b.parts, b.x_cg_m, (b.position, b.q_xyzw)) for b in view.bodies.values()]
    for parts, x_cg, (position, q) in bodies:
        tip, q = description.offset_pose(position, q, scale * x_cg)
        for part in parts:
            pts = [tuple(scale * c for c in p) for p in description.airframe_points_flu(part, 16)]
            tris = _world(pts, tip, q).reshape(-1, 3, 3)
            color = description.part_color(part, view.top_stage)
            ax.add_collection3d(Poly3DCollection(tris, facecolor=color[:3], edgecolor='none',
                                                 alpha=1.0 if colors else 0.6))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--scenario', default='aerobee150a_two_stage')
    parser.add_argument('--out', default='docs/img/viz_markers.png')
    args = parser.parse_args(argv)
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    from aerobee_sim.api import fly
    from aerobee_sim.interface import description
    result = fly(args.scenario)
    snaps = result.snapshots
    events = sorted(result.events, key=lambda e: e.t_s)

    def view_at(t_s):
        view = description.FlightView(result.scenario.vehicle)
        for ev in events:
            if ev.t_s <= t_s:
                view.on_event(_event(ev))
        for s in snaps:
            if s.t_s <= t_s + 1e-9:
                view.on_odom(s.t_s, *_pose(s))
        return view

    def snap_at(t_s):
        return min(snaps, key=lambda s: abs(s.t_s - t_s))

    sep = next((e.t_s for e in events if e.name.endswith('_separation')), None)
    fig = plt.figure(figsize=(15, 5.6))
    panels = [(1.5, 'the stack at t = {:.2f} s (true scale)')]
    if sep is not None:
        panels.append((sep + 0.05, 't = {:.2f} s: the sustainer and the booster it left'))
    for k, (t_s, title) in enumerate(panels):
        ax = fig.add_subplot(1, 3, k + 1, projection='3d')
        snap = snap_at(t_s)
        view = view_at(snap.t_s)
        _draw(ax, view, snap.t_s, _pose(snap))
        c = np.array(_pose(snap)[0])
        if view.bodies:      # centred between the bodies
            c = 0.5 * (c + np.array(next(iter(view.bodies.values())).position))
        half = 12.0
        ax.set_xlim(c[0] - half, c[0] + half)
        ax.set_ylim(c[1] - half, c[1] + half)
        ax.set_zlim(c[2] - half, c[2] + half)
        ax.set_box_aspect((1, 1, 1))
        ax.set_xlabel('east [m]')
        ax.set_ylabel('north [m]')
        ax.set_zlabel('up [m]')
        ax.set_title(title.format(snap.t_s), fontsize=10)
    ax = fig.add_subplot(1, 3, 3, projection='3d')
    end = snaps[-1].t_s
    view = view_at(end)
    path = np.array([p for _, p, _ in view.trajectory]) / 1000.0
    ax.plot(path[:, 0], path[:, 1], path[:, 2], color='orange', lw=1.5, label='trajectory')
    for imp in view.impacts:
        x, y, z = (c / 1000.0 for c in imp.position)
        ax.scatter([x], [y], [z], color='red', s=30)
        ax.text(x, y, z, f' {imp.name}', fontsize=8)
    for frac in (0.05, 0.25, 0.5, 0.75):
        s = snap_at(frac * end)
        v = view_at(s.t_s)
        v.bodies = {}
        position, q = _pose(s)
        _draw(ax, v, s.t_s, (tuple(c / 1000.0 for c in position), q), scale=3.0)
    ax.set_xlabel('east [km]')
    ax.set_ylabel('north [km]')
    ax.set_zlabel('up [km]')
    ax.set_title('trajectory and impacts (outline x3000)', fontsize=10)
    fig.suptitle(f'viz_node markers, {result.scenario.vehicle.name}, scenario {args.scenario}',
                 fontsize=11)
    fig.tight_layout()
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    print(f'wrote {out}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

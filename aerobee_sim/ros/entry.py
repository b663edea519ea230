"""The console entry points of the nodes (``ros2 run aerobee_sim <node>``, ``.venv/bin/<node>``).

Python spends most of a second importing rclpy, the messages and the node before the node's
``main`` installs its signal handlers (``startup.spin_until_signal``). A Ctrl-C in that time
ends the program as one while the node is being built does: one line, status 0, no traceback.
"""
from __future__ import annotations

import importlib
import sys


def _main(node: str) -> int:
    try:
        import rclpy  # noqa: F401 - the bulk of a node's start-up time
        module = importlib.import_module(f'aerobee_sim.ros.{node}')
        return module.main()
    except KeyboardInterrupt:
        print(f'{node}: stopped while starting (SIGINT)', file=sys.stderr, flush=True)
        return 0


def sim_node() -> int:
    """``sim_node``: :func:`aerobee_sim.ros.sim_node.main`."""
    return _main('sim_node')


def recorder_node() -> int:
    """``recorder_node``: :func:`aerobee_sim.ros.recorder_node.main`."""
    return _main('recorder_node')


def autopilot_node() -> int:
    """``autopilot_node``: :func:`aerobee_sim.ros.autopilot_node.main`."""
    return _main('autopilot_node')


def viz_node() -> int:
    """``viz_node``: :func:`aerobee_sim.ros.viz_node.main`."""
    return _main('viz_node')

"""The layers of the package, read from every import statement (function-level ones too).

* Only ``aerobee_sim.ros`` imports rclpy or a ROS message or launch package: the physics core,
  the results tools and ``aerobee_sim.interface`` (names, parameter rules, launch arguments,
  frame conversions) run and are tested without ROS.
* Nothing outside ``aerobee_sim.ros`` imports it: the adapters depend on the core, never back.
* Every module of ``aerobee_sim.ros`` needs ROS: a rule that runs without rclpy belongs in
  ``aerobee_sim.interface`` or the core, where a plain test reaches it.
"""
from __future__ import annotations

import ast
from pathlib import Path

from test_import_graph import _modules

#: Distributions of the ROS client and of the ROS interfaces the package uses.
ROS_PACKAGES = frozenset({
    'rclpy', 'rcl_interfaces', 'builtin_interfaces', 'std_msgs', 'std_srvs', 'geometry_msgs',
    'sensor_msgs', 'nav_msgs', 'rosgraph_msgs', 'diagnostic_msgs', 'visualization_msgs',
    'tf2_msgs', 'launch', 'launch_ros', 'rosidl_runtime_py'})


def imported_names(path: Path) -> set[str]:
    """Every absolute module name an import statement of ``path`` names (anywhere in it)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'), str(path))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
            out.add(node.module)
            out.update(f'{node.module}.{a.name}' for a in node.names)
    return out


def _ros_imports(path: Path) -> set[str]:
    return {n for n in imported_names(path) if n.split('.')[0] in ROS_PACKAGES}


def _is_adapter(module: str) -> bool:
    return module == 'aerobee_sim.ros' or module.startswith('aerobee_sim.ros.')


def test_the_reader_sees_function_level_imports(tmp_path):
    f = tmp_path / 'm.py'
    f.write_text('import math\n\ndef g():\n    from std_msgs.msg import String\n    return String\n')
    assert _ros_imports(f) == {'std_msgs.msg', 'std_msgs.msg.String'}


def test_only_the_ros_adapters_import_ros():
    modules = _modules()
    assert 'aerobee_sim.interface.params' in modules and 'aerobee_sim.ros.sim_node' in modules
    offenders = {m: sorted(_ros_imports(p)) for m, p in modules.items()
                 if not _is_adapter(m) and _ros_imports(p)}
    assert not offenders, f'ROS imported outside aerobee_sim.ros: {offenders}'


def test_nothing_outside_the_adapters_imports_them():
    offenders = {m: sorted(n for n in imported_names(p) if _is_adapter(n))
                 for m, p in _modules().items() if not _is_adapter(m)}
    offenders = {m: names for m, names in offenders.items() if names}
    assert not offenders, f'aerobee_sim.ros imported from outside it: {offenders}'


def test_every_adapter_needs_ros():
    idle = [m for m, p in _modules().items()
            if _is_adapter(m) and p.name != '__init__.py' and not _ros_imports(p)]
    assert not idle, f'modules of aerobee_sim.ros that do not use ROS (move them out): {idle}'

"""Both launch files through launch's own API: LaunchDescription introspection, the
OpaqueFunction in a real LaunchContext, and LaunchService runs of short flights with the real
nodes (the package installed where ament finds it: a colcon workspace or a venv prefix).

``launch`` and ``launch_ros`` are not on PyPI, so without a ROS command line this file skips.
The flights are short: sim_node's ``elevation_deg`` 10 (a params file) puts the impact about
5 s after ignition instead of 288 s, which the test checks against the headless core.
"""
from __future__ import annotations

import json
import logging
import time
from pathlib import Path

import pytest

# launch_ros first: in a checkout, ``import launch`` alone finds the launch/ folder (a namespace
# package) when the real one is absent.
pytest.importorskip('launch_ros')
launch = pytest.importorskip('launch')
from launch.actions import GroupAction, IncludeLaunchDescription  # noqa: E402
from launch.launch_description_sources import PythonLaunchDescriptionSource  # noqa: E402

from aerobee_sim.interface import launch_args as la  # noqa: E402

pytestmark = pytest.mark.ros

ROOT = Path(__file__).resolve().parents[2]
SINGLE = ROOT / 'launch' / 'aerobee.launch.py'
TWO = ROOT / 'launch' / 'two_rockets.launch.py'
ELEVATION_DEG = 10.0


def installed() -> bool:
    try:
        from ament_index_python.packages import get_package_prefix
        prefix = Path(get_package_prefix('aerobee_sim'))
    except Exception:  # noqa: BLE001 - not installed where ament looks
        return False
    return (prefix / 'lib' / 'aerobee_sim' / 'sim_node').exists()


needs_install = pytest.mark.skipif(not installed(), reason='aerobee_sim is not installed in an '
                                   'ament prefix (colcon build, then source install/setup.bash)')


def description(path: Path):
    return PythonLaunchDescriptionSource(str(path)).try_get_launch_description_without_context()


class Captured(logging.Handler):
    def __init__(self):
        super().__init__()
        self.lines: list[str] = []

    def emit(self, record):
        self.lines.append(record.getMessage())


def run(path: Path, arguments: dict, timeout_s: float = 240.0, parent=None):
    """(exit status, launch's log lines, wall time) of ``ros2 launch``'s own way of running a
    file: an IncludeLaunchDescription with the arguments, in a LaunchService."""
    service = launch.LaunchService(argv=[f'{k}:={v}' for k, v in arguments.items()])
    include = IncludeLaunchDescription(PythonLaunchDescriptionSource(str(path)),
                                       launch_arguments=list(arguments.items()))
    service.include_launch_description(launch.LaunchDescription(parent or [include]))
    handler = Captured()
    logging.getLogger('launch').addHandler(handler)
    start = time.monotonic()
    try:
        import asyncio
        loop = asyncio.new_event_loop()
        try:
            status = loop.run_until_complete(asyncio.wait_for(service.run_async(), timeout_s))
        finally:
            loop.close()
    finally:
        logging.getLogger('launch').removeHandler(handler)
    return status, handler.lines, time.monotonic() - start


def short_flight_params(tmp_path: Path) -> str:
    path = tmp_path / 'short.yaml'
    path.write_text(f'/**:\n  ros__parameters:\n    elevation_deg: {ELEVATION_DEG}\n')
    return str(path)


@pytest.fixture(scope='module')
def headless_impact_s():
    from aerobee_sim.api import fly
    events = fly('nonrolling_1hz', {'launch.elevation_deg': ELEVATION_DEG}).events
    return [e.t_s for e in events if e.name == 'impact'][0]


def summary_of(output_dir: Path) -> dict:
    [run_dir] = [p for p in output_dir.iterdir() if p.is_dir()]
    return json.loads((run_dir / 'summary.json').read_text())


# --- introspection --------------------------------------------------------------------------------
@pytest.mark.parametrize('path, arguments', [(SINGLE, la.ARGUMENTS),
                                             (TWO, la.TWO_ROCKET_ARGUMENTS)])
def test_declared_arguments_as_ros2_launch_show_args_sees_them(path, arguments):
    declared = description(path).get_launch_arguments()
    assert [(d.name, d.default_value[0].text if d.default_value else None, d.description)
            for d in declared] == [(a.name, a.default, a.description) for a in arguments]


def test_the_opaque_function_in_a_launch_context_builds_the_nodes():
    from launch_ros.actions import Node
    context = launch.LaunchContext()
    entities = description(SINGLE).entities
    for entity in entities[:-1]:
        entity.visit(context)                    # DeclareLaunchArgument: the defaults
    context.launch_configurations.update({'viz': 'true', 'namespace': 'rocket1'})
    nodes = entities[-1].visit(context)
    assert all(isinstance(n, Node) for n in nodes)
    assert [(n.node_package, n.node_executable) for n in nodes] == [
        ('aerobee_sim', 'recorder_node'), ('aerobee_sim', 'sim_node'), ('aerobee_sim', 'viz_node')]
    context.launch_configurations['bogus'] = '1'
    with pytest.raises(la.LaunchArgumentError, match="'bogus'"):
        entities[-1].visit(context)


# --- LaunchService runs ---------------------------------------------------------------------------
def test_unknown_argument_ends_the_launch_at_once_with_the_list():
    status, lines, wall = run(SINGLE, {'bogus': '1'}, timeout_s=60)
    assert status == 1 and wall < 30
    [line] = [x for x in lines if "'bogus'" in x]
    assert all(a.name in line for a in la.ARGUMENTS)
    assert not [x for x in lines if 'process started' in x]


def test_missing_scenario_ends_the_launch_naming_it():
    status, lines, _ = run(SINGLE, {'scenario': 'nope.yaml'}, timeout_s=60)
    assert status == 1
    assert [x for x in lines if "launch argument 'scenario'" in x and 'nope.yaml' in x]
    assert not [x for x in lines if 'process started' in x]


@needs_install
def test_a_node_refusing_to_start_ends_the_launch_rather_than_hangs(tmp_path):
    """sim_node refuses elevation_deg 120 (exit 2); the recorder would wait for it forever."""
    bad = tmp_path / 'bad.yaml'
    bad.write_text('/**:\n  ros__parameters:\n    elevation_deg: 120.0\n')
    status, lines, wall = run(SINGLE, {'params_file': str(bad), 'output_dir': str(tmp_path / 'o'),
                                       'real_time_factor': '0'}, timeout_s=120)
    assert status == 1
    assert [x for x in lines if 'sim_node exited with status 2' in x]


@needs_install
def test_a_short_fast_flight_recorded_under_a_namespace(tmp_path, headless_impact_s):
    out = tmp_path / 'runs'
    status, lines, wall = run(SINGLE, {'real_time_factor': '0', 'namespace': 'rocket1',
                                       'params_file': short_flight_params(tmp_path),
                                       'output_dir': str(out), 'log_level': 'warn'})
    assert status == 0, lines[-20:]
    summary = summary_of(out)
    assert summary['stopped_by'] == 'impact'
    [impact] = [e for e in summary['events'] if e['event'] == 'impact']
    # the params file reached sim_node: impact a few seconds after ignition, as the headless
    # core flies it (fixed 2 ms RK4 steps against the adaptive integrator: within 1 %)
    assert impact['t_s'] == pytest.approx(headless_impact_s, rel=0.01)
    streams = json.dumps(summary)
    assert '/rocket1/odom' in streams


@needs_install
def test_two_rockets_each_recorded_one_clock(tmp_path, headless_impact_s):
    out = tmp_path / 'pair'
    status, lines, _ = run(TWO, {'real_time_factor': '0', 'output_dir': str(out),
                                 'params_file': short_flight_params(tmp_path),
                                 'log_level': 'warn'}, timeout_s=360)
    assert status == 0, lines[-20:]
    for rocket in ('rocket1', 'rocket2'):
        summary = summary_of(out / rocket)
        assert summary['stopped_by'] == 'impact'
        assert f'/{rocket}/odom' in json.dumps(summary)
        assert summary['clock']['publishers_max'] == 1, summary['clock']


@needs_install
def test_included_from_a_parent_launch_through_a_group_that_forwards_nothing(tmp_path):
    """A parent's own launch configurations are not this file's: passed through a GroupAction
    with forwarding=False, only the given ones reach it (here a missing scenario, to stop
    before any node starts: the failure named is the scenario, not the parent's argument)."""
    from launch.actions import DeclareLaunchArgument
    from launch.substitutions import LaunchConfiguration
    parent = [DeclareLaunchArgument('my_scenario', default_value='nope_too.yaml'),
              GroupAction([IncludeLaunchDescription(PythonLaunchDescriptionSource(str(SINGLE)))],
                          forwarding=False,
                          launch_configurations={'scenario': LaunchConfiguration('my_scenario')})]
    status, lines, _ = run(SINGLE, {}, parent=parent, timeout_s=60)
    assert status == 1
    assert [x for x in lines if "launch argument 'scenario'" in x and 'nope_too.yaml' in x]
    assert not [x for x in lines if 'my_scenario' in x]

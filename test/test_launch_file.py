"""launch/aerobee.launch.py and launch/two_rockets.launch.py without a ROS installation: ``launch``
and ``launch_ros`` are not on PyPI, so minimal stand-ins record what the files ask for. The test
checks the wiring: the declared arguments are launch_args' own, the nodes are those of
``launch_args.nodes`` (the same as scripts/run.sh by default), and how a node's exit ends the
launch. test/ros/test_launch_api.py runs the same files through the real launch."""
import importlib.util
import sys
import types
from pathlib import Path
from types import SimpleNamespace

import pytest

from aerobee_sim.interface import launch_args as la

ROOT = Path(__file__).resolve().parents[1]


class _Recorder:
    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs


def _stub_modules():
    mods = {}
    for name in ('launch', 'launch.actions', 'launch_ros', 'launch_ros.actions'):
        mods[name] = types.ModuleType(name)
    mods['launch'].LaunchDescription = lambda entities: list(entities)
    for name in ('DeclareLaunchArgument', 'OpaqueFunction', 'Shutdown'):
        setattr(mods['launch.actions'], name, type(name, (_Recorder,), {}))
    mods['launch_ros.actions'].Node = type('Node', (_Recorder,), {})
    return mods


def load(monkeypatch, file_name):
    for name, mod in _stub_modules().items():
        monkeypatch.setitem(sys.modules, name, mod)
    spec = importlib.util.spec_from_file_location(file_name.replace('.', '_'),
                                                  ROOT / 'launch' / file_name)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def run_opaque(entities, configurations):
    """Declared defaults, then the given values, as launch sets them; then the OpaqueFunction."""
    values = {e.args[0]: e.kwargs['default_value'] for e in entities
              if type(e).__name__ == 'DeclareLaunchArgument'}
    values.update(configurations)
    context = SimpleNamespace(launch_configurations=values, is_shutdown=False)
    [opaque] = [e for e in entities if type(e).__name__ == 'OpaqueFunction']
    return opaque.kwargs['function'](context), context


@pytest.mark.parametrize('file_name, arguments', [
    ('aerobee.launch.py', la.ARGUMENTS), ('two_rockets.launch.py', la.TWO_ROCKET_ARGUMENTS)])
def test_declares_launch_args_arguments(monkeypatch, file_name, arguments):
    entities = load(monkeypatch, file_name).generate_launch_description()
    declared = [(e.args[0], e.kwargs['default_value'], e.kwargs['description'])
                for e in entities if type(e).__name__ == 'DeclareLaunchArgument']
    assert declared == [(a.name, a.default, a.description) for a in arguments]


def test_default_launch_starts_recorder_then_sim_node_like_run_sh(monkeypatch):
    entities = load(monkeypatch, 'aerobee.launch.py').generate_launch_description()
    nodes, _ = run_opaque(entities, {})
    assert [n.kwargs['executable'] for n in nodes] == ['recorder_node', 'sim_node']
    assert all(n.kwargs['package'] == 'aerobee_sim' for n in nodes)
    sim_params = nodes[1].kwargs['parameters'][-1]
    assert sim_params['wait_for_subscribers'] == 1
    assert sim_params['pace_subscribers'] == 1 and nodes[0].kwargs['parameters'][0]['pace'] is True
    run_sh = (ROOT / 'scripts' / 'run.sh').read_text()
    assert 'wait_for_subscribers:=1' in run_sh
    assert 'pace_subscribers:=1' in run_sh and 'pace:=true' in run_sh


def test_unknown_argument_stops_before_any_node(monkeypatch):
    entities = load(monkeypatch, 'aerobee.launch.py').generate_launch_description()
    with pytest.raises(la.LaunchArgumentError, match="'bogus'.*scenario, namespace"):
        run_opaque(entities, {'bogus': '1'})
    with pytest.raises(la.LaunchArgumentError, match='nope.yaml'):
        run_opaque(entities, {'scenario': 'nope.yaml'})


def test_recorder_end_ends_the_launch_and_a_failed_node_fails_it(monkeypatch):
    entities = load(monkeypatch, 'aerobee.launch.py').generate_launch_description()
    nodes, context = run_opaque(entities, {'viz': 'true'})
    recorder, sim, viz = nodes
    [shutdown] = recorder.kwargs['on_exit'](SimpleNamespace(returncode=0), context)
    assert type(shutdown).__name__ == 'Shutdown' and 'finished' in shutdown.kwargs['reason']
    for node in (sim, viz, recorder):
        with pytest.raises(RuntimeError, match='status 2'):
            node.kwargs['on_exit'](SimpleNamespace(returncode=2), context)
    # once shutting down, a node stopped by the signal is not a failure
    context.is_shutdown = True
    assert type(sim.kwargs['on_exit'](SimpleNamespace(returncode=-2), context)[0]).__name__ \
        == 'Shutdown'


def test_two_rockets_end_when_both_recorders_have(monkeypatch, tmp_path):
    entities = load(monkeypatch, 'two_rockets.launch.py').generate_launch_description()
    nodes, context = run_opaque(entities, {'output_dir': str(tmp_path)})
    assert [(n.kwargs['namespace'], n.kwargs['executable']) for n in nodes] == [
        ('/rocket1', 'recorder_node'), ('/rocket1', 'sim_node'),
        ('/rocket2', 'recorder_node'), ('/rocket2', 'sim_node')]
    recorders = [n for n in nodes if n.kwargs['executable'] == 'recorder_node']
    exited = SimpleNamespace(returncode=0)
    assert recorders[1].kwargs['on_exit'](exited, context) is None      # rocket1 still flying
    [shutdown] = recorders[0].kwargs['on_exit'](exited, context)
    assert 'both recorders' in shutdown.kwargs['reason']
    with pytest.raises(la.LaunchArgumentError, match='namespace'):
        run_opaque(entities, {'namespace': 'x'})

"""Both executables refuse a bad command line with one clear line and exit status 2, never a
traceback: a missing or broken params file, ``-p name:=`` without a value (both rejected by
rclpy.init itself), a wrongly typed value (with the hint for that type), and sim_node's frame and
scenario refusals naming the right parameter and the scenario path once."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.ros

ROOT = Path(__file__).resolve().parents[2]
NODES = ('sim_node', 'recorder_node')


def _run(node: str, *ros_args: str, tmp_path: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    extra = ['-p', f'output_dir:={tmp_path / "out"}'] if node == 'recorder_node' else []
    return subprocess.run([sys.executable, '-m', f'aerobee_sim.ros.{node}', '--ros-args',
                           *ros_args, *extra], capture_output=True, text=True, timeout=60,
                          env=env, cwd=ROOT)


def _refused(proc: subprocess.CompletedProcess, node: str) -> str:
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert 'Traceback' not in proc.stderr, proc.stderr[-2000:]
    lines = [line for line in proc.stderr.splitlines() if line.startswith(f'{node}: refusing')]
    assert len(lines) == 1, proc.stderr[-2000:]
    return lines[0]


@pytest.mark.parametrize('node', NODES)
def test_missing_params_file_refused_naming_it(node, tmp_path):
    missing = tmp_path / 'missing.yaml'
    line = _refused(_run(node, '--params-file', str(missing), tmp_path=tmp_path), node)
    assert f"params file '{missing}' does not exist" in line


@pytest.mark.parametrize('node', NODES)
def test_broken_params_file_refused_naming_it(node, tmp_path):
    broken = tmp_path / 'broken.yaml'
    broken.write_text('sim_node: [ros__parameters\n')
    line = _refused(_run(node, '--params-file', str(broken), tmp_path=tmp_path), node)
    assert f"params file '{broken}' is not a valid ROS 2 params file" in line


@pytest.mark.parametrize('node, name', [('sim_node', 'body_frame_id'),
                                        ('recorder_node', 'run_name')])
def test_override_without_value_refused_naming_the_parameter(node, name, tmp_path):
    line = _refused(_run(node, '-p', f'{name}:=', tmp_path=tmp_path), node)
    assert f"parameter '{name}'" in line and 'has no value' in line


@pytest.mark.parametrize('node, name', [('sim_node', 'auto_launch'),
                                        ('recorder_node', 'make_plots')])
def test_bool_given_a_word_gets_the_bool_hint(node, name, tmp_path):
    line = _refused(_run(node, '-p', f'{name}:=maybe', tmp_path=tmp_path), node)
    assert f"parameter '{name}'" in line and 'write true or false' in line
    assert '500.0' not in line        # not the double's hint


def test_sim_node_double_given_an_integer_gets_the_double_hint(tmp_path):
    line = _refused(_run('sim_node', '-p', 'physics_rate_hz:=500', tmp_path=tmp_path), 'sim_node')
    assert "parameter 'physics_rate_hz'" in line and '500.0 rather than 500' in line


def test_sim_node_world_frame_equal_to_body_frame_blames_world_frame_id(tmp_path):
    line = _refused(_run('sim_node', '-p', 'world_frame_id:=base_link', tmp_path=tmp_path),
                    'sim_node')
    assert "parameter 'world_frame_id'" in line


def test_sim_node_broken_scenario_file_names_its_path_once(tmp_path):
    broken = tmp_path / 'broken_scenario.yaml'
    broken.write_text('vehicle: [unclosed\n')
    line = _refused(_run('sim_node', '-p', f'scenario:={broken}', tmp_path=tmp_path), 'sim_node')
    assert "parameter 'scenario'" in line
    assert line.count(str(broken)) == 1, line


_FINISH_FAILS = '''
import sys
from rclpy.node import Node
from aerobee_sim.ros.startup import make_executor, spin_until_signal

def build():
    node = Node('finish_fails')
    node.exit_status = 0                  # the run is complete at once
    return node, make_executor('single')

def finish(node, reason):
    raise OSError(28, 'No space left on device')

sys.exit(spin_until_signal('finish_fails', [], build, (), finish))
'''


def test_a_failure_while_finishing_is_one_line_and_status_1():
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    proc = subprocess.run([sys.executable, '-c', _FINISH_FAILS], capture_output=True, text=True,
                          timeout=60, env=env, cwd=ROOT)
    assert proc.returncode == 1, proc.stderr[-2000:]
    assert 'Traceback' not in proc.stderr, proc.stderr[-2000:]
    assert 'finish_fails: failed while finishing: OSError: [Errno 28] No space left on device' \
        in proc.stderr


#: What the console script ``sim_node`` (setup.py's entry point) runs.
_CONSOLE_SCRIPT = 'import sys; from aerobee_sim.ros.entry import sim_node; sys.exit(sim_node())'


@pytest.mark.skipif(not Path('/proc/self/maps').exists(), reason='reads /proc/<pid>/maps')
def test_ctrl_c_while_importing_rclpy_is_one_line_and_status_0():
    import signal
    import time
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    proc = subprocess.Popen([sys.executable, '-c', _CONSOLE_SCRIPT], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env, cwd=ROOT)
    maps = Path(f'/proc/{proc.pid}/maps')
    deadline = time.monotonic() + 30.0
    # rclpy's C extension is mapped: the process is importing rclpy, before any handler of ours
    while 'rclpy' not in maps.read_text() and time.monotonic() < deadline:
        time.sleep(0.002)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, err[-2000:]
    assert 'Traceback' not in err and 'KeyboardInterrupt' not in err, err[-2000:]
    assert err.strip().splitlines()[-1] == 'sim_node: stopped while starting (SIGINT)', err

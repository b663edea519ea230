"""Shared helpers of the recorder tests: an analytic stand-in for the core Simulator, and runners.

``BallisticSim`` has the interface of ``aerobee_sim.simulation.simulator.Simulator`` that sim_node
drives, with a vacuum trajectory whose apogee and impact are known in closed form, so the recorder
tests check the recorded flight against hand calculations rather than against the 6-DOF core:

    up(t) = w0 t - g t^2 / 2,   apogee  h = w0^2 / (2 g) at t = w0 / g,   impact at t = 2 w0 / g,
    north(t) = u0 t,            impact range = u0 * 2 w0 / g.
"""
from __future__ import annotations

import math
import os
import subprocess
import sys
import time
from pathlib import Path

from aerobee_sim.interface import conversions
from aerobee_sim.simulation.outputs import Event, Snapshot

G_M_S2 = 9.80665
REPO = Path(__file__).resolve().parents[2]
PYTHON = sys.executable


class BallisticSim:
    """Point-mass vacuum flight in the north-up plane, attitude fixed at 88 deg elevation north."""

    n_panels = 0        # no control surfaces

    def __init__(self, w0_m_s: float = 24.5, u0_m_s: float = 3.0, auto_launch: bool = True,
                 step_cost_s: float = 0.0) -> None:
        # step_cost_s: busy time per step, to give the stand-in the CPU cost of the real RK4 step.
        self.step_cost_s = step_cost_s
        self.w0 = w0_m_s
        self.u0 = u0_m_s
        self.auto_launch = auto_launch
        elevation = math.radians(88.0)
        # q_ned_from_body of the 3-2-1 angles (roll 0, pitch = elevation, yaw 0), thesis eq 2.14.
        self.q = (math.cos(elevation / 2), 0.0, math.sin(elevation / 2), 0.0)
        self.euler = (0.0, elevation, 0.0)
        self.reset()

    @property
    def t_apogee_s(self) -> float:
        return self.w0 / G_M_S2

    @property
    def apogee_m(self) -> float:
        return self.w0 ** 2 / (2.0 * G_M_S2)

    @property
    def t_impact_s(self) -> float:
        return 2.0 * self.w0 / G_M_S2

    @property
    def impact_range_m(self) -> float:
        return self.u0 * self.t_impact_s

    def reset(self) -> None:
        self.t_s = 0.0
        self.launched = self.auto_launch
        self.finished = False
        self.failed = False
        self.failure = ''
        self._t_launch = 0.0
        self._events_done: set[str] = set()

    def launch(self) -> None:
        if not self.launched:
            self.launched = True
            self._t_launch = self.t_s

    def set_spin_command(self, rate_rad_s: float) -> None:
        pass

    def set_disturbance(self, force_body_n, torque_body_nm) -> None:
        pass

    def _at(self, t_s: float) -> Snapshot:
        tau = max(0.0, t_s - self._t_launch) if self.launched else 0.0
        tau = min(tau, self.t_impact_s)
        up = self.w0 * tau - 0.5 * G_M_S2 * tau * tau
        v_ned = (self.u0, 0.0, -(self.w0 - G_M_S2 * tau)) if self.launched else (0.0, 0.0, 0.0)
        v_body = conversions.quat_rotate(conversions.quat_conjugate(self.q), v_ned)
        speed = math.sqrt(sum(c * c for c in v_ned))
        rho = 1.225 * math.exp(-up / 8500.0)
        phase = 'impact' if self.finished else ('free' if self.launched else 'tower')
        # In free fall an accelerometer reads 0; at rest on the tower +g along the upward axis.
        f_body = ((0.0, 0.0, 0.0) if self.launched else
                  conversions.quat_rotate(conversions.quat_conjugate(self.q), (0.0, 0.0, -G_M_S2)))
        return Snapshot(
            t_s=t_s, phase=phase, launched=self.launched,
            position_ned_m=(self.u0 * tau, 0.0, -up), velocity_ned_m_s=v_ned, v_body_m_s=v_body,
            q_ned_from_body=self.q, omega_body_rad_s=(0.0, 0.0, 0.0),
            specific_force_body_m_s2=f_body, euler_rad=self.euler, mass_kg=500.0, x_cg_m=4.0,
            thrust_n=0.0, altitude_m=up, temperature_k=288.15 - 0.0065 * up,
            pressure_pa=101325.0 * math.exp(-up / 8434.0), density_kg_m3=rho,
            speed_of_sound_m_s=340.3, viscosity_pa_s=1.8e-5, mach=speed / 340.3,
            dynamic_pressure_pa=0.5 * rho * speed * speed, alpha_total_rad=0.01, phi_aero_rad=0.0,
            spin_rate_rad_s=0.0)

    def snapshot(self) -> Snapshot:
        return self._at(self.t_s)

    def step(self, dt_s: float) -> list[Event]:
        if self.finished or self.failed:
            return []
        if self.step_cost_s:
            busy_until = time.perf_counter() + self.step_cost_s
            while time.perf_counter() < busy_until:
                pass
        t0, t1 = self.t_s, self.t_s + dt_s
        events = []
        if self.launched:
            launch = self._t_launch
            for name, t_event in (('liftoff', launch), ('apogee', launch + self.t_apogee_s),
                                  ('impact', launch + self.t_impact_s)):
                if name not in self._events_done and t0 <= t_event < t1 + 1e-12:
                    self._events_done.add(name)
                    if name == 'impact':
                        self.t_s = t_event
                        self.finished = True
                    events.append(Event(name, t_event, self._at(t_event), name))
        if not self.finished:
            self.t_s = t1
        return events


def ballistic_factory(**kwargs):
    """A sim_node ``simulator_factory`` making ``BallisticSim(**kwargs)``."""
    def factory(scenario, auto_launch):
        return BallisticSim(auto_launch=auto_launch, **kwargs)
    return factory


def start_recorder(output_dir: Path, *extra: str, run_name: str = 'run') -> subprocess.Popen:
    """recorder_node as a subprocess (the real ``main``), stdout/stderr piped, env inherited."""
    cmd = [PYTHON, '-m', 'aerobee_sim.ros.recorder_node', '--ros-args',
           '-p', f'output_dir:={output_dir}', '-p', f'run_name:={run_name}',
           '-p', 'make_plots:=false', *extra]
    return subprocess.Popen(cmd, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=dict(os.environ))


def reap(proc: subprocess.Popen) -> None:
    """End a recorder subprocess whatever state it is in, and close its pipes."""
    if proc.poll() is None:
        proc.kill()
        proc.wait()
    proc.stdout.close()
    proc.stderr.close()


def wait_for_line(proc: subprocess.Popen, text: str, timeout_s: float = 20.0) -> str:
    """Read the process' stdout until a line containing ``text`` (or fail with its stderr)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if text in line:
            return line
        if not line and proc.poll() is not None:
            raise AssertionError(f'process exited ({proc.returncode}) before {text!r}: '
                                 f'{proc.stderr.read()}')
    raise AssertionError(f'no {text!r} within {timeout_s} s')


def wait_recorder_matched(proc: subprocess.Popen, bag_names, timeout_s: float = 20.0) -> list[str]:
    """Read the recorder's stderr until it logged its own (DDS reader side) match of every topic.

    The graph (``count_subscribers``) shows the writer's side only; a volatile reliable reader
    that matches its writer later takes only the samples after its match. Returns the lines read,
    for the error report."""
    wanted = set(bag_names)
    lines = []
    deadline = time.monotonic() + timeout_s
    while wanted and time.monotonic() < deadline:
        line = proc.stderr.readline()
        if not line and proc.poll() is not None:
            raise AssertionError(f'recorder exited ({proc.returncode}): {"".join(lines)}')
        lines.append(line)
        for name in list(wanted):
            if f"subscribed to '{name}': matched" in line:
                wanted.discard(name)
    if wanted:
        raise AssertionError(f'recorder matched no publisher of {sorted(wanted)} within '
                             f'{timeout_s} s: {"".join(lines)[-2000:]}')
    return lines


def test_ballistic_sim_apogee_and_impact_match_closed_form():
    """The stand-in itself: apogee w0^2/2g at w0/g, impact back at the launch height at 2 w0/g."""
    sim = BallisticSim(w0_m_s=19.6133, u0_m_s=2.0)   # w0 = 2 g: apogee 2 g = 19.6133 m at 2 s
    events = []
    while not sim.finished:
        events += sim.step(0.002)
    by_name = {e.name: e for e in events}
    assert math.isclose(by_name['apogee'].t_s, 2.0, rel_tol=1e-12)
    assert math.isclose(by_name['apogee'].snapshot.altitude_m, 19.6133, rel_tol=1e-12)
    assert math.isclose(by_name['impact'].t_s, 4.0, rel_tol=1e-12)
    assert abs(by_name['impact'].snapshot.position_ned_m[2]) < 1e-9
    assert math.isclose(by_name['impact'].snapshot.position_ned_m[0], 8.0, rel_tol=1e-12)


def make_sim_node(context, rtf: float, namespace: str | None = None, extra_params=(),
                  **sim_kwargs):
    """The real sim_node, driving a ``BallisticSim``, not spun yet (its timer waits for spinning).

    It waits for one matched reader of every stream (``wait_for_subscribers`` 1, the writer's own
    DDS matched status) before its first step. ``extra_params``: more ``(name, value)`` parameter
    overrides."""
    from rclpy.parameter import Parameter  # noqa: PLC0415
    from aerobee_sim.ros.sim_node import SimNode  # noqa: PLC0415
    kwargs = {} if namespace is None else {'namespace': namespace}
    return SimNode(simulator_factory=ballistic_factory(**sim_kwargs), context=context,
                   parameter_overrides=[Parameter('real_time_factor', value=float(rtf)),
                                        Parameter('publish_clock', value=True),
                                        Parameter('wait_for_subscribers', value=1)]
                   + [Parameter(name, value=value) for name, value in extra_params],
                   **kwargs)


RECORDED_STREAMS = ('odom', 'pose', 'twist', 'imu', 'air/static_pressure', 'air/temperature',
                    'air/dynamic_pressure', 'air/density', 'air/speed_of_sound', 'air/mach',
                    'air/alpha_total', 'air/phi_aero', 'air/wind', 'navsat/fix', 'events', '/clock')


def fly(context, node, timeout_s: float = 60.0, until=None, also=()) -> None:
    """Spin sim_node until it has published its impact (or error) event, then, if ``until`` is
    given, go on spinning (at most 30 s) until ``until()`` is true: the reliable events reach a
    subscriber only while their publisher is alive."""
    from rclpy.executors import SingleThreadedExecutor  # noqa: PLC0415
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    for other in also:       # more nodes spun with it (e.g. a listener of the recorder)
        executor.add_node(other)
    deadline = time.monotonic() + timeout_s
    try:
        while not node._halted:  # noqa: SLF001 - sim_node's own "stepping stopped" flag
            assert time.monotonic() < deadline, 'flight did not end in time'
            executor.spin_once(timeout_sec=0.05)
        # Keep serving discovery / transient-local requests briefly for the late events reader.
        end = time.monotonic() + (30.0 if until is not None else 0.2)
        while time.monotonic() < end and not (until is not None and until()):
            executor.spin_once(timeout_sec=0.02)
    finally:
        for other in (node, *also):
            executor.remove_node(other)
        executor.shutdown(timeout_sec=1.0)

"""Benchmark of sim_node against its targets: under 10 % of one core at real time, and at
least 20x real time at real_time_factor 0; at the default stream rates, or another
configuration of ``STREAM_CONFIGS`` (``--rates 0``: every stream at 100 Hz on 500 Hz physics).

Measures, on the default scenario with the real core:
* physics only: Simulator.step loop without ROS (the ceiling for any real-time factor);
* rtf 1: CPU time per simulated second (time.process_time of this process) and timer-tick jitter
  (p50 / p99 of |tick interval - period|), with a subscriber to every stream in a child process so
  that DDS really sends (its CPU is not counted);
* rtf 0: the largest real-time factor sustained while publishing everything (sim s / wall s),
  and its CPU per simulated second.

``--streams`` compares, at real time, the stream rates of three configurations (``STREAM_CONFIGS``:
every stream at 100 Hz on 500 Hz physics as before per-stream rates; IMU 400 / odom 100 / air data
and navsat 10 Hz on 400 Hz physics; the defaults) in CPU seconds per sim second, and the ROS side
of each (the node's CPU less the core's) against a bare rclpy node that publishes the same
messages (types, QoS, counts) from a 100 Hz timer on the same executor, beside the same core work
(the same physics steps and states, run in its timer): both ROS sides are the process's CPU less
its core timed in the run (the CPU time of the ``Simulator.step``, ``snapshot`` and ``motion``
calls, on the thread that runs them), so that whatever the physics costs the rest of a process
(caches, the other core's DDS threads) weighs on both alike. The core headless (the same steps
and states in a loop of their own, 30 sim s) is printed beside. ``--repeats N`` runs N rounds
over the configurations, interleaved, and prints the medians.

``--publish-path`` times, without DDS, sim_node's work per published instant alone:
``StatePublisher.publish_state`` (conversions, sensor models, message fields) on the states of
the first 20 sim s recorded beforehand, each configuration's streams due as in flight, with
publishers that drop the message (no serialisation); the best of 5 passes. Beside it, the core
stepper's own work around the steps (``realtime.RealTimeStepper`` at factor 0 on the same 20 sim
s, handing the states to an output that drops them): its CPU less that of the
``Simulator.step``, ``snapshot`` and ``motion`` calls it makes.

``--against CHECKOUT`` compares the free run (rtf 0, every stream at 100 Hz, a subscriber of
every stream) of this checkout with another one's, each in a process of its own with its own
package on ``PYTHONPATH`` and its own bench: a git worktree of an earlier commit
(``git worktree add ../before <commit>``). ``--repeats N`` rounds, the order alternating; the
medians, the paired ratio this / other per round, and a distribution-free 95 % interval of
its median (order statistics; from 6 rounds).

Run: ``.venv/bin/python bench/bench_sim_node.py [--rt-seconds 10] [--fast-seconds 10]``,
``.venv/bin/python bench/bench_sim_node.py --streams [--rt-seconds 10] [--repeats 5]``,
``.venv/bin/python bench/bench_sim_node.py --publish-path`` or
``.venv/bin/python bench/bench_sim_node.py --against ../before --repeats 20``
(sets LOCALHOST discovery and a domain id of its own unless given).
"""
from __future__ import annotations

import argparse
import os
import random
import signal
import subprocess
import sys
import time

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(random.randint(150, 199)))


def _subscriber_main(duration_s: float, best_effort: bool = False) -> None:
    """Child process: subscribe to every stream sim_node publishes, count, print the counts."""
    import rclpy
    from aerobee_sim.interface import topics
    from aerobee_sim.ros import qos
    rclpy.init()
    node = rclpy.create_node('bench_subscriber')
    counts = {}
    for spec in topics.PUBLISHED:
        try:
            msg_type = spec.msg_type()
        except ImportError:
            continue
        counts[spec.name] = 0

        def cb(_msg, name=spec.name):
            counts[name] += 1
        depth = 1000 if spec.qos in ('sensor', 'clock') else None
        node.create_subscription(msg_type, spec.name, cb,
                                 qos.subscriber_qos(spec.qos, depth, best_effort=best_effort))
    from rclpy.executors import ExternalShutdownException
    deadline = time.monotonic() + duration_s
    try:
        while time.monotonic() < deadline and rclpy.ok():
            rclpy.spin_once(node, timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    print('subscriber counts', counts, flush=True)
    node.destroy_node()
    rclpy.try_shutdown()


def _percentile(values, q):
    ordered = sorted(values)
    if not ordered:
        return float('nan')
    k = min(len(ordered) - 1, max(0, int(round(q / 100.0 * (len(ordered) - 1)))))
    return ordered[k]


def bench_physics_only(sim_seconds: float) -> float:
    from aerobee_sim.config import default_scenario_path, load_scenario
    from aerobee_sim.simulation.simulator import Simulator
    sim = Simulator(load_scenario(default_scenario_path()))
    wall0, cpu0 = time.perf_counter(), time.process_time()
    n = 0
    while sim.t_s < sim_seconds and not sim.finished:
        sim.step(0.002)
        n += 1
        if n % 5 == 0:
            sim.snapshot()
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    factor = sim.t_s / wall
    print(f'physics only (Simulator.step 500 Hz + snapshot 100 Hz): {sim.t_s:.1f} sim s in '
          f'{wall:.2f} s wall -> {factor:.1f}x real time, '
          f'CPU {cpu / sim.t_s * 1e3:.1f} ms per sim s')
    return factor


#: name -> sim_node parameters of one stream-rate configuration (``--streams``).
STREAM_CONFIGS = {
    'all streams 100 Hz, physics 500 Hz': {
        'physics_rate_hz': 500.0, 'publish_rate_hz': 100.0, 'imu_rate_hz': 100.0,
        'odom_rate_hz': 100.0, 'air_data_rate_hz': 100.0, 'navsat_rate_hz': 100.0,
        'clock_rate_hz': 100.0},
    'IMU 400, odom 100, air data + navsat 10 Hz, physics 400 Hz': {
        'physics_rate_hz': 400.0, 'publish_rate_hz': 100.0, 'imu_rate_hz': 400.0,
        'odom_rate_hz': 100.0, 'air_data_rate_hz': 10.0, 'navsat_rate_hz': 10.0,
        'clock_rate_hz': 100.0},
    'defaults (IMU 500, odom + air data 100, navsat 10 Hz, physics 500 Hz)': {},
}


def _topics_per_second(overrides: dict) -> dict:
    """{topic: messages per sim second} sim_node publishes with these parameters."""
    from aerobee_sim.interface import params, topics
    from aerobee_sim.ros import sim_publisher
    settings = params.validate(overrides)
    rates = params.stream_rates_hz(settings.values)
    out = {}
    for stream, names in topics.STREAM_TOPICS.items():
        for name in names:
            if name == topics.TF_TOPIC and not sim_publisher.HAVE_TF2_MSGS:
                continue
            out[name] = rates[stream]
    return out


def bench_core(overrides: dict, sim_seconds: float) -> float:
    """CPU [s] per sim s of the core alone: the physics steps and a state at every instant some
    stream is due (what sim_node computes before any message exists)."""
    from aerobee_sim.config import default_scenario_path, load_scenario
    from aerobee_sim.interface import params
    from aerobee_sim.ros.sim_publisher import StepperOutput
    from aerobee_sim.simulation.realtime import instant_state
    from aerobee_sim.simulation.simulator import Simulator
    settings = params.validate(overrides)
    schedule = params.stream_schedule(settings)
    light = frozenset(StepperOutput.motion_streams)
    dt = settings.physics_dt_s
    sim = Simulator(load_scenario(default_scenario_path()))
    cpu0 = time.process_time()
    n = 0
    while sim.t_s < sim_seconds and not sim.finished:
        sim.step(dt)
        n += 1
        due = schedule.due(n)
        if due:      # the state the stepper hands out
            instant_state(sim, due, light)
    return (time.process_time() - cpu0) / sim.t_s


def _timed_simulator_factory(totals: dict):
    """A ``SimNode`` simulator factory whose ``Simulator`` adds the CPU time (this thread's) of
    each ``step``, ``snapshot`` and ``motion`` call to ``totals['core_cpu_s']``: the core's share
    of the run (a call made inside another, ``motion`` falling back to ``snapshot``, once)."""
    from aerobee_sim.simulation.simulator import Simulator
    clock = time.thread_time
    depth = [0]

    def timed(method):
        def call(self, *args):
            if depth[0]:
                return method(self, *args)
            depth[0] += 1
            t0 = clock()
            try:
                return method(self, *args)
            finally:
                totals['core_cpu_s'] += clock() - t0
                depth[0] -= 1
        return call

    class TimedSimulator(Simulator):
        step = timed(Simulator.step)
        snapshot = timed(Simulator.snapshot)
        motion = timed(Simulator.motion)

    def factory(scenario, auto_launch):
        return TimedSimulator(scenario, auto_launch=auto_launch)
    return factory


def bench_bare(overrides: dict, wall_seconds: float, executor_kind: str = 'events',
               with_core: bool = False) -> dict:
    """A bare rclpy node: the messages of sim_node's topics (same types, QoS, rates and shape as
    with ``overrides``: ``_shaped``), filled once, published from a 100 Hz steady timer, as many per tick as the
    rate asks; a subscriber of every stream in a child process. CPU [s] per wall second.

    ``with_core``: each tick also runs the core's work of the same wall period (the physics
    steps and the states at the instants some stream is due, as sim_node's stepper at real
    time), timed as in sim_node's run (``_timed_simulator_factory``), so that the bare node's
    messages are published beside the same physics as sim_node's; ``core_cpu_per_s`` is that
    core's CPU per wall second."""
    import rclpy
    from rclpy.clock import Clock, ClockType
    from aerobee_sim.interface import topics
    from aerobee_sim.ros import qos
    from aerobee_sim.ros.sim_node import make_executor
    per_s = _topics_per_second(overrides)
    child = subprocess.Popen([sys.executable, __file__, '--subscriber', str(wall_seconds + 8.0)],
                             stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    context = rclpy.context.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('bare_publisher', context=context)
    pubs = []
    for name, rate in per_s.items():
        spec = topics.BY_NAME[name]
        msg_type = spec.msg_type()
        q = qos.stream_qos(True) if spec.qos == 'sensor' else qos.publisher_qos(spec.qos)
        pubs.append((node.create_publisher(msg_type, name, q), _shaped(msg_type()), rate))
    tick_hz = 100.0
    due = [0.0] * len(pubs)
    count = [0]
    totals = {'core_cpu_s': 0.0}
    core_tick = _core_ticker(overrides, tick_hz, totals) if with_core else None

    def tick():
        if core_tick is not None:
            core_tick()
        for i, (pub, msg, rate) in enumerate(pubs):
            due[i] += rate / tick_hz
            while due[i] >= 1.0 - 1e-9:
                due[i] -= 1.0
                if hasattr(msg, 'header'):
                    msg.header.stamp.nanosec = (msg.header.stamp.nanosec + 1) % 1_000_000_000
                pub.publish(msg)
                count[0] += 1
    node.create_timer(1.0 / tick_hz, tick, clock=Clock(clock_type=ClockType.STEADY_TIME))
    executor = make_executor(executor_kind, context=context)
    executor.add_node(node)
    deadline = time.monotonic() + 20.0
    while pubs[-1][0].get_subscription_count() == 0 and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    count[0] = 0
    wall0, cpu0, core0 = time.monotonic(), time.process_time(), totals['core_cpu_s']
    while time.monotonic() < wall0 + wall_seconds:
        executor.spin_once(timeout_sec=0.05)
    wall, cpu = time.monotonic() - wall0, time.process_time() - cpu0
    core_cpu = totals['core_cpu_s'] - core0
    executor.remove_node(node)
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=context)
    child.send_signal(signal.SIGINT)
    try:
        child.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        child.kill()
        child.communicate()
    return {'cpu_per_s': cpu / wall, 'messages_per_s': count[0] / wall,
            'core_cpu_per_s': core_cpu / wall}


def _shaped(msg):
    """``msg`` with the shape of sim_node's (what the serialiser walks): frame ids in headers
    and child frames, one transform in a TFMessage."""
    if hasattr(msg, 'transforms'):
        from geometry_msgs.msg import TransformStamped
        msg.transforms = [_shaped(TransformStamped())]
    if hasattr(msg, 'header'):
        msg.header.frame_id = 'odom'
    if hasattr(msg, 'child_frame_id'):
        msg.child_frame_id = 'base_link'
    return msg


def _core_ticker(overrides: dict, tick_hz: float, totals: dict):
    """A callable doing one ``1 / tick_hz`` wall period of the core's work at real time: the
    physics steps of that period and, at the instants some stream is due, the state the stepper
    hands out (motion or snapshot); their CPU is added to ``totals['core_cpu_s']``."""
    from aerobee_sim.config import default_scenario_path, load_scenario
    from aerobee_sim.interface import params
    from aerobee_sim.ros.sim_publisher import StepperOutput
    from aerobee_sim.simulation.realtime import instant_state
    settings = params.validate(overrides)
    schedule = params.stream_schedule(settings)
    light = frozenset(StepperOutput.motion_streams)
    dt = settings.physics_dt_s
    steps_per_tick = round(1.0 / (tick_hz * dt))
    sim = _timed_simulator_factory(totals)(load_scenario(default_scenario_path()), True)
    n = [0]

    def tick():
        for _ in range(steps_per_tick):
            if sim.finished:
                return
            sim.step(dt)
            n[0] += 1
            due = schedule.due(n[0])
            if due:
                instant_state(sim, due, light)
    return tick


def bench_publish_path(sim_seconds: float = 20.0, passes: int = 5) -> None:
    """The ``--publish-path`` timing (see the module docstring)."""
    from aerobee_sim.config import default_scenario_path, load_scenario
    from aerobee_sim.interface import params
    from aerobee_sim.ros.sim_publisher import StatePublisher, StepperOutput
    from aerobee_sim.simulation.realtime import instant_state
    from aerobee_sim.sensors.suite import SensorSuite
    from aerobee_sim.simulation.simulator import Simulator

    class DropPublisher:
        def publish(self, _msg):
            pass

    class DropNode:
        def create_publisher(self, *_args, **_kwargs):
            return DropPublisher()

    for label, overrides in STREAM_CONFIGS.items():
        settings = params.validate(overrides)
        schedule = params.stream_schedule(settings)
        light = frozenset(StepperOutput.motion_streams)
        sim = Simulator(load_scenario(default_scenario_path()))
        states, n = [], 0
        while sim.t_s < sim_seconds and not sim.finished:
            sim.step(settings.physics_dt_s)
            n += 1
            due = schedule.due(n)
            if due:
                states.append((instant_state(sim, due, light), due))
        spec = params.sensor_suite_spec(settings)
        streams = StatePublisher(DropNode(), settings, SensorSuite(spec),
                                 ('odom', 'base_link', 'imu_link'))
        streams.set_sensor_error(spec)
        best = float('inf')
        for _ in range(passes):
            cpu0 = time.process_time()
            for snap, due in states:
                streams.publish_state(snap, due)
            best = min(best, time.process_time() - cpu0)
        stepper_s, t_s = _stepper_bookkeeping(overrides, sim_seconds)
        print(f'{label}: publish_state {best / len(states) * 1e6:.1f} us per instant '
              f'({len(states) / sim.t_s:.0f} instants per sim s) = {best / sim.t_s * 1e3:.2f} ms '
              f'CPU per sim s; stepper bookkeeping {stepper_s / t_s * 1e3:.2f} ms per sim s',
              flush=True)


def _stepper_bookkeeping(overrides: dict, sim_seconds: float) -> tuple[float, float]:
    """(CPU [s] of the core stepper less its simulator calls, sim s flown) at factor 0."""
    from aerobee_sim.config import default_scenario_path, load_scenario
    from aerobee_sim.interface import params

    from aerobee_sim.ros.sim_publisher import StepperOutput

    class DropOutput:
        motion_streams = StepperOutput.motion_streams

        def state(self, _snap, _streams):
            pass

        def body_state(self, _name, _snap):
            pass

        def event(self, *_args):
            pass

        def log(self, *_args):
            pass

    totals = {'core_cpu_s': 0.0}
    settings = params.validate(dict(overrides, real_time_factor=0.0))
    sim = _timed_simulator_factory(totals)(load_scenario(default_scenario_path()), True)
    stepper = params.make_stepper(sim, settings, DropOutput(), 4)
    cpu0 = time.thread_time()
    while sim.t_s < sim_seconds and not stepper.halted:
        stepper.tick()
    return time.thread_time() - cpu0 - totals['core_cpu_s'], sim.t_s


def bench_streams(wall_seconds: float, executor_kind: str, repeats: int = 1) -> None:
    """The ``--streams`` comparison (see the module docstring): ``repeats`` rounds, each running
    every configuration once (sim_node, then the bare node with the same core beside it), then
    the medians over the rounds."""
    import statistics
    headless = {label: bench_core(overrides, 30.0) for label, overrides in STREAM_CONFIGS.items()}
    runs: dict = {label: [] for label in STREAM_CONFIGS}
    for round_ in range(1, repeats + 1):
        for label, overrides in STREAM_CONFIGS.items():
            node = bench_node(1.0, wall_seconds, executor_kind, overrides=overrides)
            bare = bench_bare(overrides, wall_seconds, executor_kind, with_core=True)
            ros_side = node['cpu_per_sim_s'] - node['core_cpu_per_sim_s']
            bare_side = bare['cpu_per_s'] - bare['core_cpu_per_s']
            runs[label].append((node['cpu_per_sim_s'], node['core_cpu_per_sim_s'], ros_side,
                                bare['cpu_per_s'], bare['core_cpu_per_s'], bare_side))
            print(f"round {round_}, {label}: sim_node {node['cpu_per_sim_s'] * 1e3:.1f} ms CPU "
                  f"per sim s (factor {node['factor']:.3f}, {node['messages_per_s']:.0f} "
                  f"messages/s), core in the run {node['core_cpu_per_sim_s'] * 1e3:.1f} ms, ROS "
                  f"side {ros_side * 1e3:.1f} ms; bare node + the same core "
                  f"{bare['cpu_per_s'] * 1e3:.1f} ms per s ({bare['messages_per_s']:.0f} "
                  f"messages/s), its core {bare['core_cpu_per_s'] * 1e3:.1f} ms, its ROS side "
                  f"{bare_side * 1e3:.1f} ms -> ROS side / bare {ros_side / bare_side:.2f}; "
                  f'load average {os.getloadavg()[0]:.2f}', flush=True)
    print(f'medians over {repeats} round(s), ms CPU per sim s:')
    for label, rows in runs.items():
        med = [statistics.median(col) * 1e3 for col in zip(*rows)]
        ratios = sorted(r[2] / r[5] for r in rows)
        print(f'  {label}: sim_node {med[0]:.1f} (core in the run {med[1]:.1f}, headless '
              f'{headless[label] * 1e3:.1f}), ROS side {med[2]:.1f}; bare node + core '
              f'{med[3]:.1f} (core {med[4]:.1f}), its ROS side {med[5]:.1f}; ROS side / bare '
              f"median {statistics.median(ratios):.2f}, range {ratios[0]:.2f}-{ratios[-1]:.2f}",
              flush=True)


#: One free run of a checkout's sim_node, in a process of its own (``--against``): argv is the
#: checkout's bench_sim_node.py and the wall seconds; every stream at 100 Hz (the first
#: configuration of ``STREAM_CONFIGS`` where the checkout has per-stream rates, its defaults
#: before them), the plain simulator, a subscriber of every stream; prints one JSON line.
_FREE_RUN = """
import importlib.util, inspect, json, sys
spec = importlib.util.spec_from_file_location('bench_sim_node', sys.argv[1])
bench = importlib.util.module_from_spec(spec)
spec.loader.exec_module(bench)
params = inspect.signature(bench.bench_node).parameters
kwargs = {}
if 'overrides' in params:
    kwargs['overrides'] = dict(next(iter(bench.STREAM_CONFIGS.values())))
if 'time_core' in params:
    kwargs['time_core'] = False
r = bench.bench_node(0.0, float(sys.argv[2]), subscriber=True, **kwargs)
print(json.dumps({k: r[k] for k in ('factor', 'cpu_per_sim_s', 'sim_s')}))
"""


def _free_run(checkout: str, wall_seconds: float) -> dict:
    """``_FREE_RUN`` for the package of ``checkout`` (its own bench, its own subscriber)."""
    import json
    env = dict(os.environ, PYTHONPATH=checkout)
    out = subprocess.run([sys.executable, '-c', _FREE_RUN,
                          os.path.join(checkout, 'bench', 'bench_sim_node.py'), str(wall_seconds)],
                         env=env, cwd=checkout, capture_output=True, text=True)
    if out.returncode != 0 or not out.stdout.strip():
        raise SystemExit(f'free run of {checkout} failed (status {out.returncode}):\n'
                         f'{out.stderr[-2000:]}')
    return json.loads(out.stdout.strip().splitlines()[-1])


def bench_against(other: str, wall_seconds: float, repeats: int) -> None:
    """The ``--against`` comparison: the free run of this checkout and of ``other``, interleaved
    (A B, then B A in the next round, so a drift of the machine weighs on both), ``repeats``
    rounds; per round the factors, then medians, means, how many rounds each was faster and
    the interval of the median paired ratio (``_median_interval``)."""
    import statistics
    this = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    other = os.path.abspath(other)
    if not os.path.isfile(os.path.join(other, 'bench', 'bench_sim_node.py')):
        raise SystemExit(f'--against: {other} is not a checkout of this package (no '
                         'bench/bench_sim_node.py); make one with git worktree add')
    rows = []
    for round_ in range(1, repeats + 1):
        order = (this, other) if round_ % 2 else (other, this)
        got = {checkout: _free_run(checkout, wall_seconds) for checkout in order}
        a, b = got[this], got[other]
        rows.append((a['factor'], b['factor'], a['cpu_per_sim_s'], b['cpu_per_sim_s']))
        print(f"round {round_}: this {a['factor']:.2f}x ({a['cpu_per_sim_s'] * 1e3:.1f} ms CPU "
              f"per sim s over {a['sim_s']:.1f} sim s), other {b['factor']:.2f}x "
              f"({b['cpu_per_sim_s'] * 1e3:.1f} ms over {b['sim_s']:.1f} sim s); load average "
              f"{os.getloadavg()[0]:.2f}", flush=True)
    fa, fb, ca, cb = zip(*rows)
    ratios = sorted(x / y for x, y in zip(fa, fb))
    lo, hi, coverage = _median_interval(ratios)
    print(f'{repeats} rounds: factor median this {statistics.median(fa):.2f}x, other '
          f'{statistics.median(fb):.2f}x (means {statistics.mean(fa):.2f}, '
          f'{statistics.mean(fb):.2f}); CPU per sim s median this '
          f'{statistics.median(ca) * 1e3:.1f} ms, other {statistics.median(cb) * 1e3:.1f} ms; '
          f'this / other per round: median {statistics.median(ratios):.3f}, range '
          f'{ratios[0]:.3f}-{ratios[-1]:.3f}, this faster in {sum(r > 1.0 for r in ratios)} '
          f'of {repeats}' + (f'; {100 * coverage:.0f} % interval of the median ratio '
                             f'{lo:.3f}-{hi:.3f}' if coverage else ''))


def _median_interval(values: list[float], level: float = 0.95) -> tuple[float, float, float]:
    """A distribution-free interval of the median of sorted ``values``: the order statistics
    (k, n + 1 - k) with the largest k whose coverage 1 - 2 P(Binomial(n, 1/2) < k) is at least
    ``level``; (nan, nan, 0) when n is too small for any."""
    from math import comb
    n = len(values)
    best = None
    for k in range(1, n // 2 + 1):
        coverage = 1.0 - 2.0 * sum(comb(n, i) for i in range(k)) / 2.0 ** n
        if coverage < level:
            break
        best = (values[k - 1], values[n - k], coverage)
    return best if best is not None else (float('nan'), float('nan'), 0.0)


def bench_node(rtf: float, wall_seconds: float, executor_kind: str = 'events',
               subscriber: bool = True, best_effort: bool = False,
               overrides: dict | None = None, time_core: bool = True) -> dict:
    """sim_node at ``rtf`` for ``wall_seconds`` after launch, with ``overrides``; a subscriber
    of every stream in a child process unless ``subscriber`` is false. ``time_core``: the
    simulator is wrapped to time its calls (``core_cpu_per_sim_s``); off, it is the plain one a
    user runs (``core_cpu_per_sim_s`` is NaN)."""
    import rclpy
    from rclpy.parameter import Parameter
    from aerobee_sim.ros.sim_node import SimNode, make_executor

    child = (subprocess.Popen([sys.executable, __file__, '--subscriber', str(wall_seconds + 8.0)]
                              + (['--best-effort'] if best_effort else []),
                              stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
             if subscriber else None)
    context = rclpy.context.Context()
    rclpy.init(context=context)
    totals = {'core_cpu_s': 0.0}
    factory = _timed_simulator_factory(totals) if time_core else None
    node = SimNode(simulator_factory=factory, context=context, parameter_overrides=[
        Parameter('real_time_factor', value=rtf), Parameter('auto_launch', value=False),
        Parameter('reliable_streams', value=not best_effort)]
        + [Parameter(k, value=v) for k, v in (overrides or {}).items()])
    executor = make_executor(executor_kind, context=context)
    executor.add_node(node)
    ticks = []
    original = node._on_tick

    def timed_tick():
        ticks.append(time.monotonic())
        original()
    node._timer.callback = timed_tick
    # Wait for the subscriber to match, then fly.
    deadline = time.monotonic() + 20.0
    while subscriber and node.streams.pub_odom.get_subscription_count() == 0 \
            and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    node.simulator.launch()
    node.stepper.reanchor()
    ticks.clear()
    t_sim0, wall0, cpu0 = node.simulator.t_s, time.monotonic(), time.process_time()
    core0 = totals['core_cpu_s']
    published0 = node.published['odom']
    total0 = sum(node.published.values())
    end = wall0 + wall_seconds
    while time.monotonic() < end and not node._halted:
        executor.spin_once(timeout_sec=0.05)
    wall, cpu = time.monotonic() - wall0, time.process_time() - cpu0
    core_cpu = totals['core_cpu_s'] - core0
    sim_s = node.simulator.t_s - t_sim0
    published = node.published['odom'] - published0
    messages = sum(node.published.values()) - total0
    executor.remove_node(node)
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=context)
    out = ''
    if child is not None:
        child.send_signal(signal.SIGINT)
        try:
            out, _ = child.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            child.kill()
            child.communicate()
    period = 1.0 / 100.0
    intervals = [b - a for a, b in zip(ticks, ticks[1:])]
    jitter = [abs(dt - period) for dt in intervals]
    result = {'rtf': rtf, 'sim_s': sim_s, 'wall_s': wall, 'factor': sim_s / wall,
              'cpu_per_sim_s': cpu / sim_s if sim_s else float('nan'),
              'core_cpu_per_sim_s': (core_cpu / sim_s if sim_s and time_core
                                     else float('nan')),
              'cpu_share_at_rtf': cpu / wall, 'odom_rate_hz': published / wall,
              'messages_per_s': messages / wall,
              'jitter_p50_ms': _percentile(jitter, 50) * 1e3,
              'jitter_p99_ms': _percentile(jitter, 99) * 1e3, 'ticks': len(ticks),
              'subscriber': out.strip().splitlines()[-1] if out.strip() else ''}
    return result


def _run_mode(header: str, run) -> int:
    """One of the comparisons: ``header`` with the machine's CPUs and load, ``run()``, the load
    after."""
    print(f'{header}; {os.cpu_count()} CPUs; load average {os.getloadavg()[0]:.2f}', flush=True)
    run()
    print(f'load average after: {os.getloadavg()[0]:.2f}')
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--rt-seconds', type=float, default=10.0, help='wall seconds at rtf 1')
    parser.add_argument('--fast-seconds', type=float, default=10.0, help='wall seconds at rtf 0')
    parser.add_argument('--executor', choices=('events', 'single'), default='events',
                        help="executor, as sim_node's 'executor' parameter (default events)")
    parser.add_argument('--best-effort', action='store_true',
                        help='state streams best effort (reliable_streams:=false) and a '
                             'best-effort subscriber; default reliable (REP 2003)')
    parser.add_argument('--streams', action='store_true',
                        help='compare the stream-rate configurations of STREAM_CONFIGS at rtf 1 '
                             'and each ROS side against a bare rclpy node')
    parser.add_argument('--rates', type=int, choices=range(len(STREAM_CONFIGS)),
                        default=len(STREAM_CONFIGS) - 1,
                        help='stream rates of the default run: the index of STREAM_CONFIGS '
                             '(0 every stream at 100 Hz, 1 IMU 400 / odom 100 / air + navsat '
                             '10 Hz, 2 the defaults; default 2)')
    parser.add_argument('--repeats', type=int, default=1,
                        help='--streams, --against: rounds (medians reported)')
    parser.add_argument('--publish-path', action='store_true',
                        help="time StatePublisher.publish_state alone without DDS, per "
                             'configuration of STREAM_CONFIGS')
    parser.add_argument('--against', metavar='CHECKOUT', default=None,
                        help='free runs (rtf 0, every stream at 100 Hz, a subscriber of every '
                             'stream) of this checkout and of another (a git worktree of an '
                             'earlier commit), interleaved, --repeats rounds')
    parser.add_argument('--subscriber', type=float, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.subscriber is not None:
        _subscriber_main(args.subscriber, args.best_effort)
        return 0
    domain = f'ROS_DOMAIN_ID={os.environ["ROS_DOMAIN_ID"]}'
    if args.against:
        return _run_mode(f'{domain}, default scenario, free runs of {args.fast_seconds:g} s wall',
                         lambda: bench_against(args.against, args.fast_seconds, args.repeats))
    if args.publish_path:
        return _run_mode('default scenario, first 20 sim s', bench_publish_path)
    if args.streams:
        return _run_mode(f'{domain}, default scenario, {args.executor} executor, reliable '
                         f'streams, {args.rt_seconds:g} s per run',
                         lambda: bench_streams(args.rt_seconds, args.executor, args.repeats))
    rates = list(STREAM_CONFIGS.values())[args.rates]
    print(f'{domain}, {list(STREAM_CONFIGS)[args.rates]}, '
          f'default scenario, {args.executor} executor, state streams '
          f"{'best effort' if args.best_effort else 'reliable'}; {os.cpu_count()} CPUs; "
          f'load average {os.getloadavg()[0]:.2f}')
    bench_physics_only(60.0)
    rt = bench_node(1.0, args.rt_seconds, args.executor, best_effort=args.best_effort,
                    overrides=rates)
    print(f"rtf 1: {rt['sim_s']:.2f} sim s in {rt['wall_s']:.2f} s wall "
          f"(factor {rt['factor']:.3f}), "
          f"odom {rt['odom_rate_hz']:.1f} Hz; CPU {rt['cpu_per_sim_s'] * 1e3:.1f} ms per sim s "
          f"= {100 * rt['cpu_share_at_rtf']:.1f} % of one core (target < 10 %); tick jitter "
          f"p50 {rt['jitter_p50_ms']:.3f} ms, p99 {rt['jitter_p99_ms']:.3f} ms over "
          f"{rt['ticks']} ticks")
    print(f"  {rt['subscriber']}")
    for with_sub in (False, True):
        fast = bench_node(0.0, args.fast_seconds, args.executor, subscriber=with_sub,
                          best_effort=args.best_effort, overrides=rates, time_core=False)
        who = ('with a Python subscriber of every stream in another process' if with_sub
               else 'without subscribers (DDS sends nothing)')
        print(f"rtf 0, {who}: {fast['sim_s']:.1f} sim s in {fast['wall_s']:.2f} s wall -> largest "
              f"sustained factor {fast['factor']:.1f}x (target >= 20x), odom "
              f"{fast['odom_rate_hz']:.0f} msg/s wall; "
              f"CPU {fast['cpu_per_sim_s'] * 1e3:.1f} ms per sim s "
              f"({100 * fast['cpu_share_at_rtf']:.0f} % of one core)")
        if fast['subscriber']:
            print(f"  {fast['subscriber']}")
    return 0


if __name__ == '__main__':
    sys.exit(main())

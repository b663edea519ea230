"""The derivative before and after the core redesign (issue 8), timed in one process.

    .venv/bin/python bench/bench_redesign.py            (needs the git history)
    .venv/bin/python bench/bench_redesign.py --before HEAD   (the working tree against a commit)

Commit b9971d4 is the last core before the redesign. Its package is exported from git into a
scratch directory and imported under another name, so both right-hand sides run in the same
interpreter, alternately, on the same free-flight state (15 km, 600 m/s, small incidence, 10 s
after ignition: the motor burning in both);
alternating in one process cancels most of this shared machine's drift, which two separate runs
do not. Prints the best of 30 rounds of 3000 evaluations for each, in microseconds, and the
median and quartiles of the rounds' after / before ratios (a round's pair ran back to back).
"""
from __future__ import annotations

import io
import re
import subprocess
import sys
import tarfile
import tempfile
import timeit
from pathlib import Path

BEFORE = 'b9971d4'
ROOT = Path(__file__).resolve().parents[1]


def _export_before(dest: Path, before: str = BEFORE) -> Path:
    """The package of commit ``before`` as ``aerobee_old`` under ``dest``."""
    blob = subprocess.run(['git', '-C', str(ROOT), 'archive', before, 'aerobee_sim', 'config'],
                          check=True, capture_output=True).stdout
    with tarfile.open(fileobj=io.BytesIO(blob)) as tar:
        tar.extractall(dest, filter='data')
    pkg = dest / 'aerobee_sim'
    for path in pkg.rglob('*.py'):
        path.write_text(re.sub(r'\baerobee_sim\b', 'aerobee_old', path.read_text()))
    pkg.rename(dest / 'aerobee_old')
    return dest


def _timed_call(model, events):
    """A call of the free-flight derivative of a model of today's layout on the bench's state
    (after ignition; 15 km, 600 m/s, small incidence)."""
    x, u = events.ignite(model, 0.0, model.initial_state(), model.initial_inputs(),
                         model.scenario.initial_spin_rad_s)
    x[model.layout.slices['velocity']] = [600.0, 8.0, -12.0]
    x[model.layout.index('down_m')] = -15000.0
    f = model.derivative('free')

    def call(f=f, x=x, u=u):
        return f(10.0, x, u)
    return call


def main() -> None:
    import argparse
    p = argparse.ArgumentParser()
    p.add_argument('--before', default=BEFORE, help=f'the commit to compare with ({BEFORE}: '
                   'the last core before the redesign)')
    p.add_argument('--rounds', type=int, default=30, help='alternating rounds of 3000 calls')
    args = p.parse_args()
    before_rev, rounds = args.before, args.rounds
    with tempfile.TemporaryDirectory() as tmp:
        old_root = _export_before(Path(tmp), before_rev)
        sys.path.insert(0, str(old_root))
        import aerobee_old.paths as old_paths
        old_paths.config_dir = lambda: old_root / 'config'
        from aerobee_old.config import load_scenario as old_load
        from aerobee_old.simulation.model import FlightModel as OldModel

        from aerobee_sim.config import load_scenario
        from aerobee_sim.simulation import events
        from aerobee_sim.simulation.model import FlightModel
        print(f'one free-flight derivative evaluation, before ({before_rev}) and after, best of '
              f'{rounds} rounds, and the after / before ratio of the rounds\' pairs:')
        for name in ('body_0hz', 'body_1hz', 'nonrolling_1hz'):
            om = OldModel(old_load(old_root / 'config' / 'scenarios' / f'{name}.yaml'))
            if hasattr(om, 'eom'):                   # the core before the redesign
                # Ignited at t = 0, as its run_flight did: at t = 10 s the motor burns in both
                # (the comparison used to time this core coasting, without its thrust look-up).
                om.inputs.t_ignition_s = 0.0
                y = om.initial_state()
                y[3], y[4], y[5], y[2] = 600.0, 8.0, -12.0, -15000.0
                before = om.eom.rhs_free

                def call_before(before=before, y=y):
                    return before(10.0, y)
            else:                                    # a core of today's layout
                from aerobee_old.simulation import events as old_events
                call_before = _timed_call(om, old_events)
            m = FlightModel(load_scenario(ROOT / 'config' / 'scenarios' / f'{name}.yaml'))
            call_after = _timed_call(m, events)
            times_a, times_b = [], []
            for _ in range(rounds):
                times_a.append(timeit.timeit(call_before, number=3000) / 3000)
                times_b.append(timeit.timeit(call_after, number=3000) / 3000)
            a, b = min(times_a), min(times_b)
            # Each round's pair ran back to back, so its ratio sees one state of the machine.
            ratios = sorted(tb / ta for ta, tb in zip(times_a, times_b))
            q1, med, q3 = (ratios[int(f * (len(ratios) - 1))] for f in (0.25, 0.5, 0.75))
            print(f'  {name:16s} before {1e6 * a:6.2f} us   after {1e6 * b:6.2f} us   '
                  f'({100.0 * (b / a - 1.0):+.1f} %)   pairs: median {100.0 * (med - 1.0):+.1f} %, '
                  f'quartiles {100.0 * (q1 - 1.0):+.1f} / {100.0 * (q3 - 1.0):+.1f} %')


if __name__ == '__main__':
    main()

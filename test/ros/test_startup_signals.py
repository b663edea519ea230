"""SIGINT or SIGTERM while a node is still being built (a scenario loading) stops the executable
at once with status 0 and one line, even through loading code that catches ``Exception``."""
from __future__ import annotations

import os
import signal
import time

import pytest

from aerobee_sim.ros.startup import spin_until_signal

pytestmark = pytest.mark.ros


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_a_signal_while_building_stops_at_once(sig, capsys):
    reached = []

    def build():
        os.kill(os.getpid(), sig)
        try:
            time.sleep(10.0)             # a long load: the signal must cut it short
        except Exception:                # noqa: BLE001 - loading code that swallows errors
            pass
        reached.append('end of build')
        raise AssertionError('build ran to its end')

    start = time.monotonic()
    status = spin_until_signal('probe', [], build, refusals=(ValueError,))
    assert time.monotonic() - start < 5.0
    assert status == 0 and not reached
    err = capsys.readouterr().err
    assert f'probe: stopped while starting ({sig.name})' in err and 'Traceback' not in err


def test_the_handlers_are_restored_after_the_run():
    before = signal.getsignal(signal.SIGINT)

    def build():
        raise ValueError('bad parameter')

    assert spin_until_signal('probe', [], build, refusals=(ValueError,)) == 2
    assert signal.getsignal(signal.SIGINT) is before

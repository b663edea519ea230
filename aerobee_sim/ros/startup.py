"""Start-up of the aerobee_sim executables: ``rclpy.init`` with a clear refusal instead of a traceback.

``rclpy.init`` raises ``RCLError`` for a command line that rcl cannot parse (a ``--params-file``
that does not exist or is not valid YAML, ``-p name:=`` without a value). ``init_or_refuse`` turns
that into one line on stderr that names the file or the parameter, and exit status 2, like every
other refusal of the executables; ``spin_until_signal`` is the one life (init, build, spin,
stop on a signal, clean up) of every node's ``main``.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path
from typing import Any, Optional, Sequence

__all__ = ['init_or_refuse', 'explain_rcl_error', 'type_hint', 'make_executor', 'spin_until_signal',
           'EXIT_REFUSED']

#: Exit status of a refused start (bad parameter, bad command line).
EXIT_REFUSED = 2

_PARAMS_FILE_RE = re.compile(r"Couldn't parse params file: '--params-file (?P<path>.*?)'")
_OVERRIDE_RE = re.compile(r"Couldn't parse parameter override rule: '-p (?P<rule>.*?)'")


def type_hint(kind: str) -> str:
    """How to write a value of a parameter kind on the ROS command line."""
    return {
        'double': 'write a number with a decimal point, e.g. 500.0 rather than 500',
        'integer': 'write a whole number, e.g. 1',
        'bool': 'write true or false',
        'string': "write text; quote one that looks like a number or a bool, e.g. -p name:=\"'1'\"",
        'double_array': 'write a list of numbers, e.g. [0.0, 0.0, 0.0]',
    }.get(kind, f'write a {kind}')


def _ros_args(args: Sequence[str]) -> list[str]:
    out = []
    inside = False
    for arg in args:
        if arg == '--ros-args':
            inside = True
        elif arg == '--':
            inside = False
        elif inside:
            out.append(arg)
    return out


def explain_rcl_error(message: str, args: Sequence[str]) -> str:
    """A one-line explanation of rcl's refusal of a command line (``RCLError`` text)."""
    match = _PARAMS_FILE_RE.search(message)
    if match:
        path = match.group('path')
        target = Path(path).expanduser()
        if not target.exists():
            return f'params file {path!r} does not exist'
        if not target.is_file():
            return f'params file {path!r} is not a file'
        detail = message.split('Error:', 1)[-1].split(', at ')[0].strip()
        return (f'params file {path!r} is not a valid ROS 2 params file ({detail}); it needs '
                "'<node name or /**>: ros__parameters: {name: value}'")
    match = _OVERRIDE_RE.search(message)
    if match:
        rule = match.group('rule')
        name, _, value = rule.partition(':=')
        if not value:
            return (f"parameter '{name}': '-p {rule}' has no value; write -p {name}:=VALUE "
                    "(an empty string is -p " + name + ":=\"''\")")
        return f"parameter '{name}': rcl cannot parse '-p {rule}' (a YAML value is expected)"
    # Anything else rcl refuses: its message without the C source locations.
    return 'rcl refused the command line: ' + message.split(', at ')[0]


def init_or_refuse(prog: str, args: Optional[Sequence[str]], **init_kwargs: Any) -> Optional[int]:
    """``rclpy.init(args=args, **init_kwargs)``; on an unparsable command line print
    ``<prog>: refusing to start: <why>`` to stderr and return 2, else return None."""
    import rclpy
    from rclpy._rclpy_pybind11 import RCLError
    try:
        rclpy.init(args=args, **init_kwargs)
    except RCLError as err:
        argv = list(sys.argv if args is None else args)
        print(f'{prog}: refusing to start: {explain_rcl_error(str(err), _ros_args(argv))}',
              file=sys.stderr, flush=True)
        return EXIT_REFUSED
    return None


def make_executor(kind: str = 'events', context: Any = None) -> Any:
    """The executor an executable spins: 'events' (rclpy.experimental.EventsExecutor, the
    default) or 'single' (SingleThreadedExecutor).

    The events executor wakes for a timer tick at a fraction of the cost of the Python wait-set
    executor (bench/bench_sim_node.py: about 3 % instead of 8.5 % of a core for the bare 100 Hz
    timer of sim_node). It falls back to the single-threaded executor where the experimental one
    is missing.
    """
    if kind == 'events':
        try:
            from rclpy.experimental import EventsExecutor
            return EventsExecutor(context=context)
        except ImportError:  # pragma: no cover - older rclpy
            pass
    from rclpy.executors import SingleThreadedExecutor
    return SingleThreadedExecutor(context=context)


class _StopWhileStarting(BaseException):
    """SIGINT / SIGTERM during ``build``: a BaseException, so no ``except Exception`` in the
    loading code swallows it."""


def spin_until_signal(prog: str, args: Optional[Sequence[str]], build, refusals,
                      finish=None) -> int:
    """The life of an executable: init (refusing an unparsable command line), ``build()`` ->
    (node, executor), spin until SIGINT / SIGTERM, shutdown or the node's own end, clean up;
    returns the exit status.

    An exception of the ``refusals`` types from ``build`` (an invalid parameter) prints
    ``<prog>: refusing to start: <why>`` and returns 2. A node that sets ``exit_status`` while
    spinning ends the loop with that status (with a non-empty ``exit_reason``, printed as
    ``<prog>: stopping: <why>``: sim_node with ``clock_conflict`` 'stop'; recorder_node sets 0
    when its run is complete). Any other exception while spinning prints ``<prog>: failed:
    <type>: <why>`` and returns 1. ``finish(node, reason)``, if given, runs last before the node
    is destroyed, ``reason`` 'shutdown' or 'error' (recorder_node closes its files there); an
    exception from it prints ``<prog>: failed while finishing: ...`` and returns 1.
    SIGINT or SIGTERM during ``build`` (a scenario still loading) stops at once with status 0:
    there is nothing to finish yet. After it, SIGINT and SIGTERM only raise a flag that the spin loop reads between callbacks: rclpy's own
    handlers (and Python's KeyboardInterrupt) would stop the node inside a callback (the
    recorder between the bag write and the CSV row of one message) and print a traceback for a
    normal stop. A bounded spin_once loop rather than spin(): rclpy 7.1's EventsExecutor.spin()
    was seen to busy-wait in native code without ever running a node's timer.
    """
    import signal

    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.signals import SignalHandlerOptions
    refused = init_or_refuse(prog, args, signal_handler_options=SignalHandlerOptions.NO)
    if refused is not None:
        return refused
    stop: dict[str, Any] = {'signal': None, 'building': True}

    def _request_stop(signum, _frame):
        stop['signal'] = signum
        if stop['building']:        # nothing to finish yet: stop now, not after loading
            raise _StopWhileStarting(signum)
    previous = {sig: signal.signal(sig, _request_stop) for sig in (signal.SIGINT, signal.SIGTERM)}
    status = 0
    try:
        try:
            node, executor = build()
        except refusals as err:
            print(f'{prog}: refusing to start: {err}', file=sys.stderr, flush=True)
            return EXIT_REFUSED
        except _StopWhileStarting as err:
            print(f'{prog}: stopped while starting ({signal.Signals(err.args[0]).name})',
                  file=sys.stderr, flush=True)
            return 0
        finally:
            stop['building'] = False
        try:
            executor.add_node(node)
            while rclpy.ok() and stop['signal'] is None \
                    and getattr(node, 'exit_status', None) is None:
                executor.spin_once(timeout_sec=0.1)
            status = getattr(node, 'exit_status', None) or 0
            if getattr(node, 'exit_reason', ''):
                print(f'{prog}: stopping: {node.exit_reason}', file=sys.stderr, flush=True)
        except ExternalShutdownException:
            pass
        except Exception as exc:  # noqa: BLE001 - one line and a status, then clean up
            print(f'{prog}: failed: {type(exc).__name__}: {exc}', file=sys.stderr, flush=True)
            status = 1
        finally:
            try:
                if finish is not None:
                    finish(node, 'error' if status == 1 else 'shutdown')
            except Exception as exc:  # noqa: BLE001 - closing the files failed: say so, status 1
                print(f'{prog}: failed while finishing: {type(exc).__name__}: {exc}',
                      file=sys.stderr, flush=True)
                status = 1
            finally:
                executor.shutdown(timeout_sec=1.0)
                node.destroy_node()
    finally:
        rclpy.try_shutdown()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    return int(status)

"""What a run was: the description sim_node publishes on ``run_info`` and the recorder keeps.

One JSON object (:func:`describe_run`), the same in the bag (the ``run_info`` topic and the
metadata's ``custom_data``) and in summary.json (``run_info``):

* ``package``, ``version``: ``aerobee_sim`` and its version;
* ``node``, ``namespace``: the publishing node's fully qualified name and namespace;
* ``parameters``: every sim_node parameter, name -> value in use;
* ``scenario``: ``name`` and ``path`` of the scenario file, ``overrides`` (the parameters that
  replaced scenario fields) and ``resolved``, the scenario as flown: every field of the
  validated scenario after the overrides, the vehicle included (arrays as lists, paths as
  strings);
* ``separated_bodies``: the bodies that fly apart and get a ``<body>/odom`` topic
  (``topics.separated_bodies`` of the vehicle: each lower stage, the payload with a recovery
  section), which the recorder subscribes to.

No rclpy: built from plain values, decoded with :func:`decode_run_info` by ``summarize`` too.
"""
from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import Any, Mapping

import aerobee_sim
from aerobee_sim.results.json_safe import finite_or_none
from aerobee_sim.interface import topics

__all__ = ['describe_run', 'separated_bodies_of', 'encode_run_info', 'decode_run_info', 'jsonable', 'RUN_INFO_KEYS',
           'CUSTOM_DATA_KEY']

#: Keys every run description has.
RUN_INFO_KEYS = ('package', 'version', 'node', 'namespace', 'parameters', 'scenario')
#: Key of the description in the bag metadata's ``custom_data`` (values there are strings).
CUSTOM_DATA_KEY = 'aerobee_sim.run_info'


def jsonable(value: Any) -> Any:
    """``value`` as JSON-ready data: dataclasses -> dicts of their fields (private ones, named
    ``_...``, left out), mappings -> dicts with string keys, sequences and numpy arrays -> lists,
    paths -> strings, non-finite floats -> None; other objects -> their ``repr``."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: jsonable(getattr(value, f.name)) for f in dataclasses.fields(value)
                if not f.name.startswith('_')}
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (str, bool)) or value is None:
        return value
    if isinstance(value, int):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, Path):
        return str(value)
    if hasattr(value, 'tolist'):            # numpy arrays and scalars
        return jsonable(value.tolist())
    if isinstance(value, (list, tuple, set, frozenset)):
        return [jsonable(v) for v in value]
    return repr(value)


def describe_run(parameters: Mapping[str, Any], scenario: Any, scenario_path: Path | str | None,
                 overrides: Mapping[str, Any], namespace: str, node: str) -> dict:
    """The run description (module doc) of a sim_node with these parameter values, flying
    ``scenario`` (the core Scenario built from ``scenario_path`` with ``overrides``)."""
    return {
        'package': 'aerobee_sim',
        'version': aerobee_sim.__version__,
        'node': node,
        'namespace': namespace or '/',
        'parameters': {name: jsonable(parameters[name]) for name in sorted(parameters)},
        'scenario': {'name': (scenario.get('name') if isinstance(scenario, Mapping)
                              else getattr(scenario, 'name', None)),
                     'path': None if scenario_path is None else str(scenario_path),
                     'overrides': jsonable(dict(overrides)),
                     'resolved': jsonable(scenario)},
        'separated_bodies': list(separated_bodies_of(scenario)),
    }


def separated_bodies_of(scenario: Any) -> tuple[str, ...]:
    """The separated bodies of a core Scenario (``topics.separated_bodies``); () for anything
    without a vehicle."""
    vehicle = getattr(scenario, 'vehicle', None)
    if vehicle is None or not hasattr(vehicle, 'stages'):
        return ()
    return tuple(topics.separated_bodies(vehicle))


def encode_run_info(info: Mapping) -> str:
    """The message text: compact JSON, keys sorted, no NaN (``null`` instead)."""
    return json.dumps(finite_or_none(dict(info)), sort_keys=True, allow_nan=False,
                      separators=(',', ':'))


def decode_run_info(text: str) -> dict:
    """A run description from its message text.

    Raises
    ------
    ValueError
        If the text is not a JSON object with every key of :data:`RUN_INFO_KEYS` (names the
        missing ones).
    """
    try:
        info = json.loads(text)
    except ValueError as exc:
        raise ValueError(f'run_info is not JSON: {exc}') from None
    if not isinstance(info, dict):
        raise ValueError(f'run_info is not a JSON object: {text[:80]!r}')
    missing = [k for k in RUN_INFO_KEYS if k not in info]
    if missing:
        raise ValueError(f'run_info lacks {", ".join(missing)}')
    return info

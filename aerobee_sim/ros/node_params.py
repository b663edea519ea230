"""Declaring and reading a node's parameters: the rclpy side of ``aerobee_sim.interface.params``.

The tables, checks and the docs' descriptions are rclpy-free (``interface.params.ParameterKit``);
here each spec becomes a ``ParameterDescriptor`` (type, range, read-only, the change rule) and
rclpy's own refusal of an override is turned into a ``ParameterError`` naming the parameter.
"""
from __future__ import annotations

from typing import Any, Mapping

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType
from rclpy.exceptions import InvalidParameterTypeException, ParameterException

from aerobee_sim.interface.params import Change, ParameterError, ParameterKit, ParamSpec, Values
from aerobee_sim.ros.startup import type_hint

__all__ = ['declare', 'read', 'descriptor']

_TYPES = {'double': ParameterType.PARAMETER_DOUBLE, 'integer': ParameterType.PARAMETER_INTEGER,
          'bool': ParameterType.PARAMETER_BOOL, 'string': ParameterType.PARAMETER_STRING,
          'double_array': ParameterType.PARAMETER_DOUBLE_ARRAY}


def declare(node: Any, kit: ParameterKit, defaults: Mapping[str, Any] | None = None) -> Values:
    """Declare every parameter on ``node`` with its descriptor, refuse an override of a name
    the node does not have, and return the checked values (``check``).

    Raises
    ------
    ParameterError
        For an override of the wrong type or out of range (rclpy refuses it while
        declaring; this names the parameter and how to write the value), an unknown name, or
        a value ``check`` refuses.
    """
    for spec in kit.specs:
        default = (defaults or {}).get(spec.name, spec.default)
        try:
            node.declare_parameter(spec.name, default, descriptor(spec))
        except InvalidParameterTypeException as err:
            raise ParameterError(spec.name, f'wrong type, expected {spec.kind} '
                                 f'({type_hint(spec.kind)}): {err}') from err
        except ParameterException as err:
            given = getattr((getattr(node, '_parameter_overrides', None) or {}).get(spec.name),
                            'value', None)
            if spec.value_range is not None and isinstance(given, (int, float)):
                lo, hi = spec.value_range
                # rclpy's own text repeats the name and the range three times
                raise ParameterError(spec.name, f'{given!r} is outside the allowed range '
                                                f'[{lo}, {hi}]') from err
            raise ParameterError(spec.name, f'invalid value: {err}') from err
    # rclpy silently ignores an override it was given for an undeclared name (its own table
    # _parameter_overrides), so a misspelt one would run with the default.
    kit.refuse_unknown(name for name in getattr(node, '_parameter_overrides', {}) or {}
                       if not node.has_parameter(name)
                       and not name.startswith('qos_overrides.'))
    return kit.check(read(node, kit))


def read(node: Any, kit: ParameterKit) -> dict[str, Any]:
    """Current values of every parameter of ``kit``'s table on ``node``."""
    return {spec.name: node.get_parameter(spec.name).value for spec in kit.specs}


def descriptor(spec: ParamSpec) -> ParameterDescriptor:
    """The ``ParameterDescriptor`` of ``spec`` (what ``ros2 param describe`` shows)."""
    out = ParameterDescriptor(
        name=spec.name, type=_TYPES[spec.kind], description=spec.description,
        additional_constraints=f'change: {spec.change.value}',
        read_only=spec.change is Change.READ_ONLY)
    if spec.value_range is not None and spec.kind == 'double':
        out.floating_point_range = [FloatingPointRange(
            from_value=float(spec.value_range[0]), to_value=float(spec.value_range[1]), step=0.0)]
    if spec.value_range is not None and spec.kind == 'integer':
        out.integer_range = [IntegerRange(
            from_value=int(spec.value_range[0]), to_value=int(spec.value_range[1]), step=1)]
    return out

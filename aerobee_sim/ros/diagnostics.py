"""``diagnostic_msgs`` of the aerobee_sim nodes' ``/diagnostics``.

The levels, keys and values are assembled without ROS in ``aerobee_sim.interface.health``; this
makes the messages.
"""
from __future__ import annotations

from typing import Any, Mapping

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from aerobee_sim.interface.health import format_value

__all__ = ['make_status', 'make_array']


def make_status(name: str, level: int, message: str, values: Mapping[str, Any],
                hardware_id: str = 'aerobee_sim') -> Any:
    """A ``diagnostic_msgs/DiagnosticStatus`` (imported on demand)."""
    status = DiagnosticStatus()
    status.level = bytes([level])
    status.name = name
    status.message = message
    status.hardware_id = hardware_id
    status.values = [KeyValue(key=str(k), value=format_value(v)) for k, v in values.items()]
    return status


def make_array(stamp: Any, statuses: list) -> Any:
    """A ``diagnostic_msgs/DiagnosticArray`` with ``header.stamp`` = ``stamp``."""
    array = DiagnosticArray()
    array.header.stamp = stamp
    array.status = statuses
    return array

"""The checks of sim_node's command topics, without ROS: message fields in, core values out.

Each check takes the fields of one message (plain tuples and strings, so a test needs no DDS) and
returns ``(value, '', '')`` for an acceptable command, the value in the core's frames (FRD / NED,
through ``aerobee_sim.interface.conversions``), or ``(None, reason, detail)``: ``reason`` is the short
name counted on /diagnostics (``not_finite``, ``above_limit``, ``wrong_frame``, and for the fin
command ``no_control_surfaces``, ``wrong_length``, ``wrong_names``, ``wrong_stamp``), ``detail``
the sentence logged. Whether a fin command's stamp is the one the lock-step awaits is the core
stepper's decision (``RealTimeStepper.command_refusal``), handed in. The limits are sim_node's
``max_*`` parameters (docs/ros_interface.md, Subscriptions).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Optional, Sequence

from aerobee_sim.interface import conversions

__all__ = ['Limits', 'spin_command', 'disturbance', 'wind', 'fin_command']

Vec3 = tuple[float, float, float]
#: A deflection this much above the actuator limit (relative) is still taken as at the limit: a
#: controller that clips to the limit in degrees and converts back lands a rounding step above it.
FIN_LIMIT_REL_TOL = 1e-9


@dataclass(frozen=True)
class Limits:
    """The command limits in use (the ANY_TIME parameters ``max_spin_rad_s``,
    ``max_disturbance_force_n``, ``max_disturbance_torque_nm``, ``max_wind_m_s``)."""

    max_spin_rad_s: float
    max_force_n: float
    max_torque_nm: float
    max_wind_m_s: float

    @classmethod
    def of(cls, settings: Any) -> 'Limits':
        """The limits of validated sim_node parameters (``params.Settings``)."""
        return cls(float(settings['max_spin_rad_s']), float(settings['max_disturbance_force_n']),
                   float(settings['max_disturbance_torque_nm']), float(settings['max_wind_m_s']))


def _finite(values: Sequence[float]) -> bool:
    return all(math.isfinite(c) for c in values)


def spin_command(rate_rad_s: float, max_spin_rad_s: float) -> tuple[Optional[float], str, str]:
    """The commanded roll rate p [rad/s] of a ``spin_command`` (FLU x = FRD x: the sign stays)."""
    if not math.isfinite(rate_rad_s):
        return None, 'not_finite', f'not finite ({rate_rad_s})'
    if abs(rate_rad_s) > max_spin_rad_s:
        return None, 'above_limit', f'|{rate_rad_s}| rad/s exceeds max_spin_rad_s = {max_spin_rad_s}'
    return float(rate_rad_s), '', ''


def disturbance(frame_id: str, body_frame_id: str, force_flu: Vec3, torque_flu: Vec3,
                max_force_n: float, max_torque_nm: float
                ) -> tuple[Optional[tuple[Vec3, Vec3]], str, str]:
    """(force [N], torque [N m]) in body FRD of a ``disturbance`` wrench given in FLU
    (``conversions.flu_to_frd``), which must be stamped in the body frame ``body_frame_id``."""
    if frame_id != body_frame_id:
        return None, 'wrong_frame', (f"frame_id '{frame_id}' is not the body frame "
                                     f"'{body_frame_id}'")
    if not _finite(tuple(force_flu) + tuple(torque_flu)):
        return None, 'not_finite', 'non-finite component'
    force = math.hypot(*force_flu)
    if force > max_force_n:
        return None, 'above_limit', (f'|force| {force:g} N exceeds max_disturbance_force_n = '
                                     f'{max_force_n:g}')
    torque = math.hypot(*torque_flu)
    if torque > max_torque_nm:
        return None, 'above_limit', (f'|torque| {torque:g} N m exceeds max_disturbance_torque_nm '
                                     f'= {max_torque_nm:g}')
    return (conversions.flu_to_frd(force_flu), conversions.flu_to_frd(torque_flu)), '', ''


def wind(frame_id: str, world_frame_id: str, wind_enu: Vec3, max_wind_m_s: float
         ) -> tuple[Optional[Vec3], str, str]:
    """The steady wind [m/s] in NED of a ``wind`` vector given in ENU
    (``conversions.enu_to_ned``), which must be stamped in the world frame ``world_frame_id``."""
    if frame_id != world_frame_id:
        return None, 'wrong_frame', (f"frame_id '{frame_id}' is not the world frame "
                                     f"'{world_frame_id}'")
    if not _finite(wind_enu):
        return None, 'not_finite', 'non-finite component'
    speed = math.sqrt(sum(c * c for c in wind_enu))
    if speed > max_wind_m_s:
        return None, 'above_limit', (f'|wind| {speed:g} m/s exceeds max_wind_m_s = '
                                     f'{max_wind_m_s:g}')
    return conversions.enu_to_ned(wind_enu), '', ''


def fin_command(names: Sequence[str], positions: Sequence[float], panel_names: Sequence[str],
                limit_rad: Optional[float], stamp_refusal: Optional[str] = None
                ) -> tuple[Optional[tuple[float, ...]], str, str]:
    """The panel deflections [rad] of a ``fin_command`` JointState (``name`` empty or the panels'
    ``panel_names``, one ``position`` per panel, abs <= ``limit_rad``; ``stamp_refusal``: why
    its stamp is not the awaited one, checked last). A deflection is an angle about the panel's
    own hinge, the same in FRD and FLU, so no frame change."""
    panel_names = tuple(panel_names)
    if not panel_names or limit_rad is None:
        return None, 'no_control_surfaces', 'the vehicle has no control surfaces'
    panels = tuple(float(d) for d in positions)
    if len(panels) != len(panel_names):
        return None, 'wrong_length', f'{len(panels)} positions for {len(panel_names)} panels'
    if len(names) and tuple(names) != panel_names:
        return None, 'wrong_names', (f'names {list(names)} are not the panels '
                                     f'{list(panel_names)} (or empty)')
    if not _finite(panels):
        return None, 'not_finite', 'non-finite deflection'
    worst = max(abs(d) for d in panels)
    if worst > limit_rad * (1.0 + FIN_LIMIT_REL_TOL):
        return None, 'above_limit', (f'|deflection| {worst:g} rad exceeds the actuator limit '
                                     f'{limit_rad:g} rad')
    if stamp_refusal is not None:
        return None, 'wrong_stamp', stamp_refusal
    return panels, '', ''

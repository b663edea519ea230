"""autopilot_node's rules without ROS: the scenario it flies, the parameter step beside a
programme, the check of a ``rate_command`` message, its lock-step logic and its status on
/diagnostics (docs/ros_interface.md, "autopilot_node"; docs/control.md, "The ROS side").
"""
from __future__ import annotations

import math
from typing import Any, Optional

from aerobee_sim.control.lockstep import LockstepControl, RateStep
from aerobee_sim.interface import conversions, health, params
from aerobee_sim.interface.params import ParameterError

__all__ = ['check_programme', 'rate_command_from_flu', 'load_controlled_scenario',
           'make_lockstep', 'status']


def check_programme(settings: params.Values, scenario: Any) -> None:
    """A scenario rate programme and a parameter rate step are not both given."""
    if scenario.rate_programme is None:
        return
    for name in ('pitch_rate_command_rad_s', 'yaw_rate_command_rad_s'):
        if settings[name] != 0.0:
            raise ParameterError(name, 'the scenario has a rate_programme, which commands the '
                                       'rates; leave the parameter step at 0')


def rate_command_from_flu(vector: tuple[float, float, float], frame_id: str,
                          nonrolling_frame_id: str, max_rate_rad_s: float, stamp_s: float = 0.0,
                          t_max_s: float = math.inf) -> tuple[Optional[tuple[float, float]],
                                                              str, str]:
    """((q'_c, r'_c) in B' FRD, '', '') for an acceptable rate_command vector (FLU axes of B',
    frame ``frame_id``) stamped ``stamp_s`` [s of sim time], else (None, reason, detail)."""
    if stamp_s > t_max_s:
        return None, 'wrong_stamp', (f'stamp {stamp_s:.9g} s is after the end of the simulation '
                                     f'(t_max_s {t_max_s:g} s): a wall-clock stamp? The stamp '
                                     'is the sim time from which the command applies (0: at once)')
    if frame_id != nonrolling_frame_id:
        return None, 'wrong_frame', (f"frame_id '{frame_id}' is not the non-rolling frame "
                                     f"'{nonrolling_frame_id}'")
    if not all(math.isfinite(c) for c in vector):
        return None, 'not_finite', f'non-finite component {tuple(vector)}'
    if vector[0] != 0.0:
        return None, 'roll_not_controlled', f'roll rate {vector[0]} rad/s: the autopilot ' \
                                            'commands pitch and yaw only (x must be 0)'
    _, q, r = conversions.flu_to_frd(vector)
    limit = max_rate_rad_s
    if max(abs(q), abs(r)) > limit:
        return None, 'above_limit', (f'|rate| {max(abs(q), abs(r)):g} rad/s exceeds '
                                     f'max_rate_command_rad_s = {limit:g}')
    return (float(q), float(r)), '', ''


def load_controlled_scenario(text: str) -> Any:
    """The scenario of the ``scenario`` parameter (resolved as sim_node resolves it), refused
    unless it can be flown by the rate autopilot."""
    path, scenario = params.load_scenario_file(text)
    if scenario.vehicle.top.control is None:
        raise ParameterError('scenario', f'{path.name}: the vehicle has no control section '
                                         '(the shipped controlled scenario: '
                                         'controlled_rate_hold.yaml, for sim_node too)')
    if scenario.frame != 'non_rolling':
        raise ParameterError('scenario', f'{path.name}: the rate autopilot works in the '
                             'non-rolling frame (frame: non_rolling)')
    return scenario


def make_lockstep(settings: params.Values, scenario: Any, model: Any,
                 points: list) -> LockstepControl:
    """The lock-step logic of checked ``AUTOPILOT`` values: the schedule of ``points`` on the
    flight model ``model`` (``closed_loop.design_for``) and the scenario's actuators."""
    from aerobee_sim.control.autopilot import Actuators, ScheduledAutopilot
    from aerobee_sim.control.navigation import earth_rate_site_ned
    from aerobee_sim.earth import earth_of
    s = settings
    earth_rate = (earth_rate_site_ned(earth_of(scenario)) if s.rate_source == 'imu' else None)
    return LockstepControl(
        ScheduledAutopilot(points), Actuators.of(scenario.vehicle.top.control, model.n_panels),
        model.control.mix, model.n_panels, s.control_period_s, s.engage_time_s,
        RateStep(s.rate_command_time_s, s.pitch_rate_command_rad_s, s.yaw_rate_command_rad_s),
        scenario.rate_programme, earth_rate)


def status(logic: LockstepControl, rejections: health.Rejections, rate_source: str
           ) -> tuple[int, str, dict[str, Any]]:
    """(level, message, values) of autopilot_node's status: engaged or not, commands sent, the
    rate source, the last command, the rejected rate commands by reason (WARN once there is one)."""
    values: dict[str, Any] = {
        'engaged': logic.engaged, 'commands_sent': logic.commands,
        'rate_source': rate_source, 'control_period_s': logic.period_s,
        'last_command_t_s': float(logic.last.get('t_s', math.nan)),
        'rejected_commands': rejections.total, **rejections.as_values()}
    if rejections.total:
        return health.WARN, f'rejected: {rejections.last}', values
    return health.OK, 'engaged' if logic.engaged else 'waiting to engage', values

"""The parameter kit of the aerobee_sim nodes, and sim_node's parameters and the scenario they build.

A node's parameters are one table of ``ParamSpec`` (type, default, unit, range, checks, how it may
change at run time) and one ``ParameterKit`` built from it: ``check`` (types, finite numbers,
ranges, each spec's own check, then the node's cross-checks), ``describe`` (the docs' table),
``refuse_unknown`` (a misspelt name is refused, not silently ignored) and, on the ROS side,
``declare`` (descriptors; rclpy's refusal of an override named) and ``read``. The table part is
pure (no ROS), so the rules are unit-testable; ``ParameterError`` names the parameter.

The tables: sim_node's ``SPECS`` (kit ``SIM_NODE``), recorder_node's ``RECORDER_SPECS``
(``RECORDER``), autopilot_node's ``AUTOPILOT_SPECS`` (``AUTOPILOT``); docs/ros_interface.md and
docs/recorder.md show ``describe()`` of each. ``change`` says when one may change:

* ``ANY_TIME``: applied at once (real-time factor, command limits, IMU noise).
* ``NOT_IN_FLIGHT``: accepted only while the rocket is not flying (waiting on the tower for the
  launch service, or after impact / failure); accepting one rebuilds the simulator at t = 0.
  Refused with ``SetParametersResult(successful=False)`` mid-flight.
* ``READ_ONLY``: fixed at start-up (descriptor ``read_only``): frame ids and which publishers exist.

Scenario overrides (``frame``, ``spin_mode``, ``initial_spin_rad_s``, the launch-site values)
default to "take it from the scenario file": the empty string for strings, NaN (``.nan`` in YAML)
for numbers.
"""
from __future__ import annotations

import enum
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Optional

from aerobee_sim.config import (MAX_PROGRAMME_RATE_RAD_S, ConfigError, default_scenario_path,
                                did_you_mean, load_scenario)
from aerobee_sim.interface.topics import frame_prefix_problem

__all__ = ['Change', 'ParamSpec', 'ParameterKit', 'Values', 'ParameterError', 'one_of',
           'not_blank', 'SPECS', 'SPEC_BY_NAME', 'SIM_NODE', 'SCENARIO_OVERRIDES', 'Settings',
           'validate', 'build_scenario', 'load_scenario_file', 'resolved_overrides',
           'is_from_scenario', 'imu_spec',
           'CLOCK_CONFLICT_ACTIONS', 'RECORDER_SPECS', 'RECORDER', 'AUTOPILOT_SPECS', 'AUTOPILOT',
           'STREAM_RATE_PARAMETERS', 'stream_rates_hz', 'stream_schedule', 'sensor_suite_spec',
           'from_scenario_names', 'resolved_updates', 'PendingChange', 'ParameterChanges',
           'MAX_TICK_PERIOD_S', 'tick_period_s', 'pace_window_s', 'stepper_config',
           'make_stepper', 'configure_stepper', 'rebuild_stepper', 'start_summary']


class Change(enum.Enum):
    """When a parameter may be changed after start-up."""

    ANY_TIME = 'any time'
    NOT_IN_FLIGHT = 'not in flight'
    READ_ONLY = 'read only'


class ParameterError(ValueError):
    """An invalid parameter value; ``name`` is the parameter, ``reason`` says why."""

    def __init__(self, name: str, reason: str) -> None:
        super().__init__(f"parameter '{name}': {reason}")
        self.name = name
        self.reason = reason


def one_of(*choices: str) -> Callable[[str], Optional[str]]:
    """A spec check: the value is one of ``choices``."""
    def check(value: str) -> Optional[str]:
        return None if value in choices else f"must be one of {', '.join(choices)}, got {value!r}"
    return check


def not_blank(value: str) -> Optional[str]:
    """A spec check: a string that is not empty or blanks."""
    return None if value.strip() else 'must not be empty'


@dataclass(frozen=True)
class ParamSpec:
    """One parameter: name, ROS type ('double', 'integer', 'bool', 'string', 'double_array'),
    default, description (with units), inclusive range (None: none), change rule and ``check``
    (value -> why it is refused, or None)."""

    name: str
    kind: str
    default: Any
    description: str
    value_range: tuple[float, float] | None = None
    change: Change = Change.ANY_TIME
    check: Optional[Callable[[Any], Optional[str]]] = None


class Values(dict):
    """Checked parameter values by name; also readable as attributes (``values.rate_source``)."""

    def __getattr__(self, name: str) -> Any:
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None


def _check_type(spec: ParamSpec, value: Any) -> Any:
    kind = spec.kind
    if kind == 'double':
        # An integer is accepted here (pure validation); ROS itself insists on 500.0, not 500.
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParameterError(spec.name, f'must be a number, got {value!r}')
        return float(value)
    if kind == 'integer':
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParameterError(spec.name, f'must be an integer, got {value!r}')
        return int(value)
    if kind == 'bool':
        if not isinstance(value, bool):
            raise ParameterError(spec.name, f'must be true or false, got {value!r}')
        return value
    if kind == 'string':
        if not isinstance(value, str):
            raise ParameterError(spec.name, f'must be a string, got {value!r}')
        return value
    if kind == 'double_array':
        try:
            items = [float(v) for v in value]
        except (TypeError, ValueError):
            raise ParameterError(spec.name, f'must be a list of 3 numbers, got {value!r}') from None
        if len(items) != 3 or not all(math.isfinite(v) for v in items):
            raise ParameterError(spec.name, f'must be 3 finite numbers, got {value!r}')
        return tuple(items)
    raise AssertionError(f'unknown parameter kind {kind!r}')


def _markdown(value: Any) -> str:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float) and math.isnan(value):
        return '.nan'
    return "''" if value == '' else str(value)


class ParameterKit:
    """The parameters of one node, from its spec table.

    Parameters
    ----------
    specs : iterable of ParamSpec
        The table, in declaration (and documentation) order.
    cross_check : callable, optional
        ``cross_check(values)`` after every value passed its own checks: rules between
        parameters; raises ``ParameterError``.
    nan_means_unset : iterable of str
        Doubles for which NaN is a value ("from the scenario"); every other double is finite.
    """

    def __init__(self, specs: Iterable[ParamSpec],
                 cross_check: Optional[Callable[[Values], None]] = None,
                 nan_means_unset: Iterable[str] = ()) -> None:
        self.specs = tuple(specs)
        self.by_name = {spec.name: spec for spec in self.specs}
        self.cross_check = cross_check
        self.nan_means_unset = frozenset(nan_means_unset)

    def defaults(self) -> Values:
        """The default values (unchecked)."""
        return Values((spec.name, spec.default) for spec in self.specs)

    def refuse_unknown(self, names: Iterable[str]) -> None:
        """``ParameterError`` for the first name not in the table, with the nearest known one."""
        for name in names:
            if name not in self.by_name:
                raise ParameterError(name, 'unknown parameter' + did_you_mean(name, self.by_name))

    def check(self, values: Mapping[str, Any]) -> Values:
        """Every value checked (missing ones take their defaults), then the cross-checks.

        Raises
        ------
        ParameterError
            Naming the first bad parameter and why (unknown name, wrong type, not finite, out
            of range, its own check, a cross-check).
        """
        self.refuse_unknown(sorted(values))
        out = Values()
        for spec in self.specs:
            value = _check_type(spec, values.get(spec.name, spec.default))
            if spec.kind == 'double' and not math.isfinite(value) and not (
                    spec.name in self.nan_means_unset and math.isnan(value)):
                raise ParameterError(spec.name, f'must be finite, got {value}' + (
                    ' (or NaN = from the scenario)' if spec.name in self.nan_means_unset else ''))
            if spec.value_range is not None and spec.kind in ('double', 'integer'):
                low, high = spec.value_range
                if not low <= value <= high:
                    raise ParameterError(spec.name, f'{value} is outside [{low}, {high}]')
            problem = None if spec.check is None else spec.check(value)
            if problem is not None:
                raise ParameterError(spec.name, problem)
            out[spec.name] = value
        if self.cross_check is not None:
            self.cross_check(out)
        return out

    def describe(self) -> str:
        """The Markdown table of the parameters (docs): name, type, default, range, change,
        description."""
        def number(spec: ParamSpec, x: float) -> str:
            return str(int(x)) if spec.kind == 'integer' else f'{x:g}'
        lines = ['| name | type | default | range | change | description |', '|---|---|---|---|---|---|']
        for s in self.specs:
            rng = '' if s.value_range is None else \
                f'[{number(s, s.value_range[0])}, {number(s, s.value_range[1])}]'
            lines.append(f'| `{s.name}` | {s.kind} | `{_markdown(s.default)}` | {rng} | '
                         f'{s.change.value} | {s.description} |')
        return '\n'.join(lines) + '\n'


# --- sim_node ----------------------------------------------------------------------------------
#: Values of ``clock_conflict``.
CLOCK_CONFLICT_ACTIONS: tuple[str, ...] = ('stop_publishing', 'stop')
_NAN = float('nan')
_FROM_SCENARIO = ' (NaN = from the scenario file)'

SPECS: tuple[ParamSpec, ...] = (
    # --- scenario --------------------------------------------------------------------------------
    ParamSpec('scenario', 'string', '',
              'Scenario YAML: a path (absolute, or relative to the working directory or to the '
              "package's config/scenarios) or a shipped scenario's name (aerobee150a_two_stage); "
              "default (and '') = "
              'config/scenarios/nonrolling_1hz.yaml',
              change=Change.NOT_IN_FLIGHT),
    ParamSpec('frame', 'string', '',
              "Equations of motion frame: 'body' or 'non_rolling'; '' = from the scenario file",
              change=Change.NOT_IN_FLIGHT),
    ParamSpec('spin_mode', 'string', '',
              "Spin mode: 'held' (roll rate held at the command) or 'free'; '' = from the scenario",
              change=Change.NOT_IN_FLIGHT),
    ParamSpec('initial_spin_rad_s', 'double', _NAN,
              'Initial roll rate about the rocket axis [rad/s]' + _FROM_SCENARIO,
              change=Change.NOT_IN_FLIGHT),
    ParamSpec('latitude_deg', 'double', _NAN, 'Launch site geodetic latitude [deg], -90..90'
              + _FROM_SCENARIO, change=Change.NOT_IN_FLIGHT),
    ParamSpec('longitude_deg', 'double', _NAN, 'Launch site longitude [deg], -180..180'
              + _FROM_SCENARIO, change=Change.NOT_IN_FLIGHT),
    ParamSpec('height_m', 'double', _NAN, 'Launch site height above the WGS84 ellipsoid [m]'
              + _FROM_SCENARIO, change=Change.NOT_IN_FLIGHT),
    ParamSpec('elevation_deg', 'double', _NAN, 'Launch tower elevation above the horizon [deg]'
              + _FROM_SCENARIO, change=Change.NOT_IN_FLIGHT),
    ParamSpec('azimuth_deg', 'double', _NAN, 'Launch azimuth, clockwise from north [deg]'
              + _FROM_SCENARIO, change=Change.NOT_IN_FLIGHT),
    ParamSpec('tower_length_m', 'double', _NAN, 'Launch tower (rail) length [m]' + _FROM_SCENARIO,
              change=Change.NOT_IN_FLIGHT),
    ParamSpec('auto_launch', 'bool', True,
              'Ignite at t = 0; false: sit on the tower until the launch service is called',
              change=Change.NOT_IN_FLIGHT),
    ParamSpec('reliable_streams', 'bool', True,
              'Publish the state streams (odom, pose, twist, imu, navsat/fix, air/*) reliable, '
              'keep last 100 (REP 2003; reliable and best-effort subscribers both match); '
              'false = best effort, keep last 5 (qos_profile_sensor_data)',
              change=Change.READ_ONLY),
    ParamSpec('wait_for_subscribers', 'integer', 0,
              'Hold the simulation at t = 0, publishing nothing, until every stream published '
              'in every tick (topics.ALWAYS: all but /clock and /tf) has this many readers '
              "matched, as each writer's own DDS matched status counts them (e.g. 1 for a "
              'recorder); once one stream has them, the others get 5 s more, then it starts and '
              'warns naming the streams still short; 0 = start at once',
              value_range=(0, 1000), change=Change.READ_ONLY),
    ParamSpec('pace_subscribers', 'integer', 0,
              "Flow control (aerobee_sim.interface.pacing): hold until this many pacers (e.g. "
              "recorder_node with pace:=true) have announced themselves on 'pace', then never "
              'run more than 50 ticks ahead of the slowest one, so nothing is lost at any '
              'real_time_factor (0 included); 0 = no pacing',
              value_range=(0, 100), change=Change.READ_ONLY),
    ParamSpec('pace_timeout_s', 'double', 5.0,
              'Wall time [s] after which a silent pacer (a recorder that died) is dropped; the '
              'simulation then runs on, paced by the pacers left or unpaced, and /diagnostics '
              'says WARN; at least twice the pacers\' heartbeat period (0.5 s)', (1.0, 600.0)),
    # --- stepping --------------------------------------------------------------------------------
    # The floor: fixed-step RK4 at 10 Hz diverges in the default scenario's dense-air descent
    # (20 Hz lands within 1 m of 500 Hz on every shipped scenario); 50 Hz keeps a margin.
    ParamSpec('physics_rate_hz', 'double', 500.0,
              'Fixed RK4 step rate of the physics [Hz]; must be a multiple of publish_rate_hz',
              (50.0, 100000.0), Change.NOT_IN_FLIGHT),
    ParamSpec('publish_rate_hz', 'double', 100.0,
              'Rate [Hz] (sim time) of every state stream whose own rate parameter is 0 (odom and '
              '/clock by default); physics_rate_hz / publish_rate_hz must be an integer',
              (0.1, 10000.0), Change.NOT_IN_FLIGHT),
    ParamSpec('imu_rate_hz', 'double', 500.0,
              'Rate [Hz] (sim time) of imu; a whole divisor of physics_rate_hz; 0 = '
              'publish_rate_hz', (0.0, 100000.0), Change.NOT_IN_FLIGHT),
    ParamSpec('odom_rate_hz', 'double', 0.0,
              'Rate [Hz] of odom, pose, twist and /tf; a whole divisor of physics_rate_hz; 0 = '
              'publish_rate_hz', (0.0, 100000.0), Change.NOT_IN_FLIGHT),
    ParamSpec('air_data_rate_hz', 'double', 0.0,
              'Rate [Hz] of the air/* streams (the barometer on air/static_pressure samples at '
              'it); a whole divisor of physics_rate_hz; 0 = publish_rate_hz (lockstep_control '
              'needs the air data at every control instant; the recorder takes any rate: each '
              'CSV row holds the latest air data at or before its odom stamp)',
              (0.0, 100000.0), Change.NOT_IN_FLIGHT),
    ParamSpec('navsat_rate_hz', 'double', 10.0,
              'Rate [Hz] of navsat/fix (the GNSS model fixes at it); a whole divisor of '
              'physics_rate_hz; 0 = publish_rate_hz', (0.0, 100000.0), Change.NOT_IN_FLIGHT),
    ParamSpec('clock_rate_hz', 'double', 0.0,
              'Rate [Hz] of /clock; a whole divisor of physics_rate_hz; 0 = publish_rate_hz',
              (0.0, 100000.0), Change.NOT_IN_FLIGHT),
    ParamSpec('diagnostics_rate_hz', 'double', 1.0,
              'Rate [Hz] of /diagnostics, on the wall clock (it reports while paused or held too, '
              'so it is not on the physics grid)', (0.01, 100.0), Change.READ_ONLY),
    ParamSpec('real_time_factor', 'double', 1.0,
              'Sim seconds per wall second: 1 = real time, >1 faster, 0 = as fast as possible',
              (0.0, 1000.0)),
    ParamSpec('executor', 'string', 'events',
              "Executor of the sim_node executable: 'events' (rclpy.experimental.EventsExecutor, "
              "about half the CPU per tick) or 'single' (SingleThreadedExecutor)",
              change=Change.READ_ONLY, check=one_of('events', 'single')),
    ParamSpec('max_catch_up_s', 'double', 0.25,
              'Largest wall-time lag [s] one timer tick makes up; a longer lag is dropped with a '
              'warning (the simulation then runs slower than real_time_factor)', (0.0, 10.0)),
    # --- frames ----------------------------------------------------------------------------------
    ParamSpec('world_frame_id', 'string', 'odom',
              'World frame id: ENU at the launch point (REP 105)', change=Change.READ_ONLY,
              check=not_blank),
    ParamSpec('body_frame_id', 'string', 'base_link',
              'Body frame id: FLU at the CG, x along the rocket axis toward the nose (REP 103)',
              change=Change.READ_ONLY, check=not_blank),
    ParamSpec('imu_frame_id', 'string', 'base_link',
              'Frame id of the IMU messages; the IMU is at the CG with axes aligned to the body '
              'frame', change=Change.READ_ONLY, check=not_blank),
    ParamSpec('frame_prefix', 'string', 'auto',
              "Prefix of every frame id published and checked (prefix + world_frame_id, ...), for "
              "several rockets in one graph: 'auto' = from the node's namespace (/rocket1 -> "
              "'rocket1/'; none in the root namespace), '' = none, or a prefix ending in '/'",
              change=Change.READ_ONLY, check=frame_prefix_problem),
    # --- publishers ------------------------------------------------------------------------------
    ParamSpec('publish_clock', 'bool', True,
              'Publish /clock (rosgraph_msgs/Clock) for use_sim_time nodes',
              change=Change.READ_ONLY),
    ParamSpec('clock_conflict', 'string', 'stop_publishing',
              "What to do when another node publishes /clock too (checked at start and every "
              "second; two sources make sim time jump back and forth): 'stop_publishing' = stop "
              'publishing /clock for the rest of the run, ERROR in the log and on /diagnostics '
              "naming the other node, the flight and its other streams go on (the default: no "
              "listener sees time go backwards from then on and no flight data is lost); 'stop' "
              '= shut the node down with an error (exit status 2)',
              change=Change.READ_ONLY, check=one_of(*CLOCK_CONFLICT_ACTIONS)),
    ParamSpec('publish_tf', 'bool', True,
              'Publish /tf world -> body (only if tf2_msgs is importable)',
              change=Change.READ_ONLY),
    # --- IMU error model (default off) -----------------------------------------------------------
    ParamSpec('imu_accel_noise_std_m_s2', 'double', 0.0,
              'White noise standard deviation of each accelerometer sample [m/s^2] (0 = off)',
              (0.0, 100.0)),
    ParamSpec('imu_gyro_noise_std_rad_s', 'double', 0.0,
              'White noise standard deviation of each gyro sample [rad/s] (0 = off)', (0.0, 10.0)),
    ParamSpec('imu_accel_bias_m_s2', 'double_array', [0.0, 0.0, 0.0],
              'Constant accelerometer bias, IMU frame (FLU) [m/s^2], 3 values'),
    ParamSpec('imu_gyro_bias_rad_s', 'double_array', [0.0, 0.0, 0.0],
              'Constant gyro bias, IMU frame (FLU) [rad/s], 3 values'),
    ParamSpec('imu_noise_seed', 'integer', 0,
              'Seed of the IMU noise generator (reproducible runs)', (0, 2 ** 31 - 1),
              Change.READ_ONLY),
    # --- barometer (air/static_pressure) and GNSS (navsat/fix) error models (default off) ---------
    ParamSpec('baro_noise_std_pa', 'double', 0.0,
              'Barometer white noise standard deviation per sample [Pa] (0 = off)', (0.0, 1.0e4),
              Change.NOT_IN_FLIGHT),
    ParamSpec('baro_bias_pa', 'double', 0.0, 'Barometer constant bias [Pa]', (-1.0e4, 1.0e4),
              Change.NOT_IN_FLIGHT),
    ParamSpec('baro_time_constant_s', 'double', 0.0,
              'Barometer first-order lag time constant [s] (0 = no lag)', (0.0, 100.0),
              Change.NOT_IN_FLIGHT),
    ParamSpec('baro_noise_seed', 'integer', 0,
              'Seed of the barometer noise (reproducible runs; restarted by reset)',
              (0, 2 ** 31 - 1), Change.READ_ONLY),
    ParamSpec('gnss_horizontal_std_m', 'double', 0.0,
              'GNSS error standard deviation of each horizontal axis [m] (0 = off)', (0.0, 1.0e4),
              Change.NOT_IN_FLIGHT),
    ParamSpec('gnss_vertical_std_m', 'double', 0.0,
              'GNSS vertical error standard deviation [m] (0 = off)', (0.0, 1.0e4),
              Change.NOT_IN_FLIGHT),
    ParamSpec('gnss_correlation_time_s', 'double', 0.0,
              'GNSS error Gauss-Markov correlation time [s] (0 = white)', (0.0, 1.0e5),
              Change.NOT_IN_FLIGHT),
    ParamSpec('gnss_max_speed_m_s', 'double', 0.0,
              'GNSS export limit: NO_FIX above this ground speed [m/s] (CoCom: 514.4); 0 = no '
              'limit', (0.0, 1.0e5), Change.NOT_IN_FLIGHT),
    ParamSpec('gnss_max_height_m', 'double', 0.0,
              'GNSS export limit: NO_FIX above this ellipsoidal height [m] (CoCom: 18288); 0 = no '
              'limit', (0.0, 1.0e7), Change.NOT_IN_FLIGHT),
    ParamSpec('gnss_noise_seed', 'integer', 0,
              'Seed of the GNSS noise (reproducible runs; restarted by reset)', (0, 2 ** 31 - 1),
              Change.READ_ONLY),
    # --- command limits --------------------------------------------------------------------------
    ParamSpec('max_spin_rad_s', 'double', 60.0,
              'Largest abs(spin_command) accepted [rad/s]; larger commands are rejected',
              (0.0, 1000.0)),
    ParamSpec('max_disturbance_force_n', 'double', 50000.0,
              'Largest disturbance force magnitude accepted [N]', (0.0, 1.0e7)),
    ParamSpec('max_disturbance_torque_nm', 'double', 20000.0,
              'Largest disturbance torque magnitude accepted [N m]', (0.0, 1.0e7)),
    ParamSpec('max_wind_m_s', 'double', 100.0,
              'Largest commanded wind speed accepted on the wind topic [m/s]', (0.0, 500.0)),
    # --- control surfaces and lock-step -------------------------------------------
    ParamSpec('lockstep_control', 'bool', False,
              'Lock-step with a controller: at every control period hold the physics until a '
              'fin_command stamped with that period\'s sim time has arrived (deterministic closed '
              'loop at any speed); needs a vehicle with control surfaces',
              change=Change.READ_ONLY),
    ParamSpec('control_period_s', 'double', 0.01,
              'Control period of the lock-step [s of sim time]; with lockstep_control a whole '
              'number of odom and air data periods (the state at every control instant is '
              'published)',
              (0.0001, 10.0), Change.READ_ONLY),
    ParamSpec('lockstep_timeout_s', 'double', 2.0,
              'Wall time [s] a lock-step wait may last before it is reported (warning in the log '
              'and WARN on /diagnostics); the node keeps waiting', (0.01, 3600.0)),
)

SPEC_BY_NAME: dict[str, ParamSpec] = {spec.name: spec for spec in SPECS}

#: Parameters passed to Scenario.with_overrides under the same name when set.
SCENARIO_OVERRIDES: tuple[str, ...] = ('frame', 'spin_mode', 'initial_spin_rad_s', 'latitude_deg',
                                       'longitude_deg', 'height_m', 'elevation_deg', 'azimuth_deg',
                                       'tower_length_m')

_RATIO_TOL = 1e-9

#: sim_node's output streams (aerobee_sim.simulation.realtime.StreamSchedule names), in publish
#: order within an instant (odom last), and the parameter that sets each one's rate.
STREAM_RATE_PARAMETERS: tuple[tuple[str, str], ...] = (
    ('clock', 'clock_rate_hz'), ('air', 'air_data_rate_hz'), ('imu', 'imu_rate_hz'),
    ('navsat', 'navsat_rate_hz'), ('odom', 'odom_rate_hz'))


def stream_rates_hz(values: Mapping[str, Any]) -> dict[str, float]:
    """{stream: rate [Hz]} of checked parameter values: each stream's own rate, or
    publish_rate_hz where that is 0."""
    return {stream: (values[name] or values['publish_rate_hz'])
            for stream, name in STREAM_RATE_PARAMETERS}


def _check_stream_rates(checked: Mapping[str, Any]) -> None:
    """Each stream's rate a whole divisor of the physics rate; with the lock-step, the control period a whole number of
    odom and air data periods (the controller reads both at every control instant)."""
    from aerobee_sim.simulation.realtime import decimation_of
    physics = checked['physics_rate_hz']
    rates = stream_rates_hz(checked)
    for stream, name in STREAM_RATE_PARAMETERS:
        if decimation_of(physics, rates[stream]) is None:
            own = name if checked[name] else f'{name} (0 = publish_rate_hz)'
            raise ParameterError(name, f'physics_rate_hz / {own} = {physics:g} / '
                                 f'{rates[stream]:g} is not a whole number >= 1 (a stream is '
                                 'sampled every N-th physics step)')
    if checked['lockstep_control']:
        for stream, name in (('odom', 'odom_rate_hz'), ('air', 'air_data_rate_hz')):
            periods = checked['control_period_s'] * rates[stream]
            if round(periods) < 1 or abs(periods - round(periods)) > _RATIO_TOL * periods:
                raise ParameterError('control_period_s', f'control_period_s * {name} = '
                                     f'{periods:g} is not a whole number >= 1 (the controller '
                                     'reads odom, air/mach and air/dynamic_pressure at every '
                                     'control instant)')


def stream_schedule(settings: 'Settings') -> Any:
    """The core schedule (``realtime.StreamSchedule``) of the validated rates."""
    from aerobee_sim.simulation.realtime import StreamSchedule
    rates = stream_rates_hz(settings.values)
    return StreamSchedule.of_rates(settings['physics_rate_hz'],
                                   [(stream, rates[stream]) for stream, _ in STREAM_RATE_PARAMETERS])


@dataclass(frozen=True)
class Settings:
    """Validated parameter values of sim_node (SI units)."""

    values: Mapping[str, Any]
    scenario_path: Path
    overrides: Mapping[str, Any]
    physics_dt_s: float
    publish_decimation: int
    control_decimation: int = 5     # physics steps per control period (lock-step)
    imu_accel_bias_m_s2: tuple[float, float, float] = field(default=(0.0, 0.0, 0.0))
    imu_gyro_bias_rad_s: tuple[float, float, float] = field(default=(0.0, 0.0, 0.0))

    def __getitem__(self, name: str) -> Any:
        return self.values[name]


def _resolve_scenario(text: str) -> Path:
    """The scenario file of a ``scenario`` parameter: '' = the default, else a path (absolute,
    or relative to the working directory, config/scenarios or config) or a shipped
    scenario's name, as the launch file and the Python API take it (``paths.resolve_input``)."""
    from aerobee_sim.errors import ConfigError
    from aerobee_sim.paths import resolve_input
    if text.strip() == '':
        return Path(default_scenario_path())
    path = Path(text.strip()).expanduser()
    try:
        path = Path(resolve_input(path, 'scenarios'))
    except ConfigError as err:
        raise ParameterError('scenario', str(err)) from None
    if not path.is_file():
        raise ParameterError('scenario', f'{text!r} is not a file')
    return path.resolve()


def load_scenario_file(text: str) -> tuple[Path, Any]:
    """(path, core Scenario) of a ``scenario`` parameter: '' = the default scenario, else a path
    (absolute, or relative to the working directory, config/scenarios or config) or a shipped
    scenario's name (``paths.resolve_input``)."""
    path = _resolve_scenario(text)
    try:
        return path, load_scenario(path)
    except ConfigError as err:
        # The core's message usually starts with the path already; never print it twice.
        where = '' if str(path) in str(err) else f'{path}: '
        raise ParameterError('scenario', f'{where}{err}') from err


def _ratio(numerator: float, denominator: float) -> Optional[int]:
    """numerator / denominator as a whole number >= 1, or None."""
    ratio = numerator / denominator
    whole = round(ratio)
    return int(whole) if whole >= 1 and abs(ratio - whole) <= _RATIO_TOL * ratio else None


def _sim_cross_check(v: Values) -> None:
    if v['world_frame_id'] == v['body_frame_id']:
        # Blame the one that was changed from its default (world_frame_id:=base_link is the
        # world frame's fault, not the body frame's).
        changed = ('world_frame_id' if v['body_frame_id'] == SPEC_BY_NAME['body_frame_id']
                   .default else 'body_frame_id')
        raise ParameterError(changed, f"world_frame_id and body_frame_id must differ (both are "
                             f"{v['world_frame_id']!r})")
    if _ratio(v['physics_rate_hz'], v['publish_rate_hz']) is None:
        raise ParameterError('publish_rate_hz', f"physics_rate_hz / publish_rate_hz = "
                             f"{v['physics_rate_hz'] / v['publish_rate_hz']:g} is not a whole "
                             'number >= 1 (publishing happens every N-th physics step)')
    _check_stream_rates(v)
    if v['lockstep_control'] and _ratio(v['control_period_s'], 1.0 / v['publish_rate_hz']) is None:
        raise ParameterError('control_period_s', f"control_period_s * publish_rate_hz = "
                             f"{v['control_period_s'] * v['publish_rate_hz']:g} is not a whole "
                             'number >= 1 (the lock-step waits at published ticks)')
    if v['lockstep_control'] and not v['reliable_streams']:
        # The controller matches air/mach (std_msgs/Float64, no stamp) to its tick by count: a
        # sample lost to best effort would hold the lock-step for good.
        raise ParameterError('reliable_streams', 'lockstep_control needs reliable_streams '
                             'true: the controller pairs each air/mach sample with the '
                             'dynamic pressure of its tick by count (Float64 has no stamp)')


#: sim_node's parameter kit.
SIM_NODE = ParameterKit(SPECS, _sim_cross_check, nan_means_unset=SCENARIO_OVERRIDES)


def validate(values: Mapping[str, Any]) -> Settings:
    """Check a full set of sim_node parameter values (``SIM_NODE.check``; missing names take
    their defaults) and derive the stepping settings.

    Raises
    ------
    ParameterError
        Naming the first bad parameter and why (unknown name, wrong type, out of range, not
        finite, rates that do not divide).
    """
    checked = SIM_NODE.check(values)
    overrides: dict[str, Any] = {}
    for name in SCENARIO_OVERRIDES:
        value = checked[name]
        if isinstance(value, str):
            if value.strip():
                overrides[name] = value.strip()
        elif not math.isnan(value):
            overrides[name] = value
    decimation = _ratio(checked['physics_rate_hz'], checked['publish_rate_hz'])
    control_ticks = _ratio(checked['control_period_s'], 1.0 / checked['publish_rate_hz']) or 1
    return Settings(values=checked, scenario_path=_resolve_scenario(checked['scenario']),
                    overrides=overrides, physics_dt_s=1.0 / checked['physics_rate_hz'],
                    publish_decimation=decimation, control_decimation=decimation * control_ticks,
                    imu_accel_bias_m_s2=checked['imu_accel_bias_m_s2'],
                    imu_gyro_bias_rad_s=checked['imu_gyro_bias_rad_s'])


def build_scenario(settings: Settings) -> Any:
    """Load the scenario file and apply the overrides (core ``load_scenario`` / ``with_overrides``).

    Raises
    ------
    ParameterError
        For 'scenario' when the file is invalid, or for the override parameter whose key the
        core's ConfigError carries.
    """
    _path, scenario = load_scenario_file(str(settings.scenario_path))
    if not settings.overrides:
        return scenario
    try:
        return scenario.with_overrides(**settings.overrides)
    except ConfigError as err:
        # The core's key is 'launch.elevation_deg' or 'frame'; the parameter is the last part.
        name = (err.key or '').rpartition('.')[2]
        raise ParameterError(name if name in settings.overrides else 'scenario', str(err)) from err


def resolved_overrides(scenario: Any) -> dict[str, Any]:
    """The value in use of every scenario-override parameter (``SCENARIO_OVERRIDES``), read from
    the scenario that was built: what a parameter "from the scenario" reports once resolved."""
    launch = scenario.launch
    return {
        'frame': str(scenario.frame),
        'spin_mode': str(scenario.spin_mode),
        'initial_spin_rad_s': float(scenario.initial_spin_rad_s),
        'latitude_deg': float(launch.latitude_deg),
        'longitude_deg': float(launch.longitude_deg),
        'height_m': float(launch.height_m),
        'elevation_deg': float(launch.elevation_deg),
        'azimuth_deg': float(launch.azimuth_deg),
        'tower_length_m': float(launch.tower_length_m),
    }


def is_from_scenario(name: str, value: Any) -> bool:
    """Whether ``value`` of override parameter ``name`` means "take it from the scenario"."""
    if SPEC_BY_NAME[name].kind == 'string':
        return isinstance(value, str) and not value.strip()
    return isinstance(value, float) and math.isnan(value)


def imu_spec(settings: Settings) -> Any:
    """The core IMU error model's spec (``aerobee_sim.sensors.imu.ImuSpec``) of the parameters.

    The bias parameters are in the IMU frame, FLU (REP 145); the core model works in body FRD, so
    they are converted here, once per accepted parameter set, with ``conversions.flu_to_frd``
    (x stays, y and z change sign). The noise stds are isotropic and need no conversion.
    """
    from aerobee_sim.interface.conversions import flu_to_frd
    from aerobee_sim.sensors.imu import ImuSpec
    return ImuSpec(accel_noise_std_m_s2=settings['imu_accel_noise_std_m_s2'],
                   gyro_noise_std_rad_s=settings['imu_gyro_noise_std_rad_s'],
                   accel_bias_m_s2=flu_to_frd(settings.imu_accel_bias_m_s2),
                   gyro_bias_rad_s=flu_to_frd(settings.imu_gyro_bias_rad_s),
                   seed=settings['imu_noise_seed'])


def sensor_suite_spec(settings: Settings) -> Any:
    """The core sensor models' spec (``aerobee_sim.sensors.suite.SensorSuiteSpec``): the IMU
    of :func:`imu_spec`, the barometer sampled at the air data rate, the GNSS receiver at the
    navsat rate (an export limit of 0 = none)."""
    from aerobee_sim.sensors.barometer import BarometerSpec
    from aerobee_sim.sensors.gnss import GnssSpec
    from aerobee_sim.sensors.suite import SensorSuiteSpec
    rates = stream_rates_hz(settings.values)
    return SensorSuiteSpec(
        imu=imu_spec(settings),
        barometer=BarometerSpec(rate_hz=rates['air'],
                                time_constant_s=settings['baro_time_constant_s'],
                                noise_std_pa=settings['baro_noise_std_pa'],
                                bias_pa=settings['baro_bias_pa'], seed=settings['baro_noise_seed']),
        gnss=GnssSpec(rate_hz=rates['navsat'], horizontal_std_m=settings['gnss_horizontal_std_m'],
                      vertical_std_m=settings['gnss_vertical_std_m'],
                      correlation_time_s=settings['gnss_correlation_time_s'],
                      max_speed_m_s=settings['gnss_max_speed_m_s'] or None,
                      max_height_m=settings['gnss_max_height_m'] or None,
                      seed=settings['gnss_noise_seed']))




# --- sim_node's stepping settings of the parameters (no ROS) -----------------------------------
#: Longest wall period [s] of sim_node's stepping timer: a tick cut short by its budget is
#: followed soon by the next one even at a low stream rate.
MAX_TICK_PERIOD_S = 0.05


def tick_period_s(settings: Settings) -> float:
    """Wall period [s] of sim_node's stepping timer: one tick per odom period (faster streams go
    out several samples per tick, each stamped with its own step), at most ``MAX_TICK_PERIOD_S``;
    as fast as possible (``real_time_factor`` 0) at most one wall budget (``realtime.BUDGET_S``),
    so the next budget starts as soon as the executor has served the rest."""
    from aerobee_sim.simulation.realtime import BUDGET_S
    period = min(1.0 / stream_rates_hz(settings.values)['odom'], MAX_TICK_PERIOD_S)
    if float(settings['real_time_factor']) == 0.0:
        period = min(period, BUDGET_S)
    return period


def pace_window_s(settings: Settings, window_samples: int) -> float:
    """Sim time [s] the slowest pacer may lag: ``window_samples`` samples of the fastest stream
    (the writers' keep-last history then still holds every sample not acknowledged)."""
    return window_samples / max(stream_rates_hz(settings.values).values())


def stepper_config(settings: Settings) -> Any:
    """The core stepper's settings (``realtime.StepperConfig``) of the parameters."""
    from aerobee_sim.simulation.realtime import StepperConfig
    return StepperConfig(dt_s=settings.physics_dt_s, decimation=settings.publish_decimation,
                         streams=stream_schedule(settings),
                         real_time_factor=float(settings['real_time_factor']),
                         max_catch_up_s=float(settings['max_catch_up_s']),
                         period_s=tick_period_s(settings))


def make_stepper(sim: Any, settings: Settings, output: Any, pace_window_samples: int,
                 lockstep_what: str = 'command',
                 skip_body: Optional[Callable[[Any, Any], bool]] = None,
                 clock: Callable[[], float] = time.monotonic) -> Any:
    """The core real-time stepper (``realtime.RealTimeStepper``) of the parameters on the wall
    ``clock`` [s]: its pace gate (``pace_subscribers``, ``pace_timeout_s``, a window of
    ``pace_window_samples``), its lock-step gate (``lockstep_control``; ``lockstep_what`` names
    the command in its reports), the separated bodies handed out unless ``skip_body(sim, body)``."""
    from aerobee_sim.simulation import realtime
    pace = realtime.PaceGate(settings['pace_subscribers'],
                             pace_window_s(settings, pace_window_samples), settings['pace_timeout_s'])
    lockstep = (realtime.LockstepGate(settings.control_decimation, settings['lockstep_timeout_s'],
                                      what=lockstep_what)
                if settings['lockstep_control'] else None)
    return realtime.RealTimeStepper(
        sim, stepper_config(settings), output, clock=clock, pace=pace, lockstep=lockstep,
        launch_on_reset=bool(settings['auto_launch']),
        bodies=realtime.SeparatedBodies(skip=skip_body))


def configure_stepper(stepper: Any, settings: Settings, pace_window_samples: int) -> None:
    """Apply the ANY_TIME stepping parameters to a running stepper (factor, catch-up, the pace
    window and timeout, the lock-step timeout); it re-anchors."""
    stepper.pace.window_s = pace_window_s(settings, pace_window_samples)
    stepper.pace.timeout_s = float(settings['pace_timeout_s'])
    if stepper.lockstep is not None:
        stepper.lockstep.timeout_s = float(settings['lockstep_timeout_s'])
    stepper.configure(stepper_config(settings))


def rebuild_stepper(stepper: Any, sim: Any, settings: Settings) -> None:
    """Hand a rebuilt simulator (at t = 0, on the tower) to the stepper, with the lock-step's
    control period of the new settings."""
    if stepper.lockstep is not None:
        stepper.lockstep.control_decimation = settings.control_decimation
    stepper.rebuild(sim, launch_on_reset=bool(settings['auto_launch']))


def start_summary(settings: Settings, scenario: Any) -> str:
    """sim_node's start-up log line: scenario, frame, spin mode, rates, factor, auto launch."""
    rates = stream_rates_hz(settings.values)
    streams = ', '.join(f'{name} {rates[name]:g} Hz' for name, _ in STREAM_RATE_PARAMETERS)
    return (f'scenario {settings.scenario_path.name} ({scenario.frame}, {scenario.spin_mode}), '
            f"physics {settings['physics_rate_hz']:g} Hz, streams {streams}, real_time_factor "
            f"{settings['real_time_factor']:g}, auto_launch {settings['auto_launch']}")


# --- sim_node's parameter changes at run time (no ROS: the node's callbacks feed them) ----------
def from_scenario_names(settings: Settings) -> set[str]:
    """The scenario-override parameters left at "from the scenario" (NaN / '')."""
    return {name for name in SCENARIO_OVERRIDES if name not in settings.overrides}


def resolved_updates(scenario: Any, from_scenario: Iterable[str]) -> list[tuple[str, Any]]:
    """(name, value in use) of each parameter of ``from_scenario``, sorted: what ``ros2 param
    get`` shows for them once the scenario is built (86.0, not nan)."""
    resolved = resolved_overrides(scenario)
    return [(name, resolved[name]) for name in sorted(from_scenario)]


@dataclass(frozen=True)
class PendingChange:
    """An accepted parameter change, applied once rclpy has stored the values: the new
    settings, the scenario they fly (rebuilt when ``rebuild``), the names still "from the
    scenario"."""

    settings: Settings
    scenario: Any
    rebuild: bool
    from_scenario: frozenset


class ParameterChanges:
    """Which parameter changes sim_node accepts, and what they need (``Change`` of each spec).

    ``ANY_TIME`` ones apply at once; ``NOT_IN_FLIGHT`` ones are refused mid-flight and otherwise
    rebuild the simulator at t = 0 with a scenario built from the new values. A scenario override
    set back to NaN / '' follows the scenario again; one showing its resolved value (set by
    ``resolved_updates``) still means "from the scenario".
    """

    def __init__(self, settings: Settings) -> None:
        self.from_scenario: set[str] = from_scenario_names(settings)
        self.pending: Optional[PendingChange] = None

    def check(self, values: Mapping[str, Any], changed: Iterable[tuple[str, Any]],
              scenario: Any, in_flight: bool, t_s: float) -> Optional[str]:
        """Why the change ``changed`` [(name, value)] of the parameters now at ``values`` is
        refused (mid-flight at sim time ``t_s``, or invalid), or None when accepted; an accepted
        change waits in ``pending`` (None when it named none of sim_node's parameters)."""
        self.pending = None
        values = dict(values)
        from_scenario = set(self.from_scenario)
        names = []
        for name, value in changed:
            if name not in SPEC_BY_NAME:
                continue
            values[name] = value
            names.append(name)
            if name in SCENARIO_OVERRIDES:
                if is_from_scenario(name, value):
                    from_scenario.add(name)
                else:
                    from_scenario.discard(name)
        if not names:
            return None
        for name in from_scenario:
            values[name] = SPEC_BY_NAME[name].default
        locked = [n for n in names if SPEC_BY_NAME[n].change is Change.NOT_IN_FLIGHT]
        if locked and in_flight:
            return (f"cannot change {', '.join(locked)} mid-flight (t = {t_s:.2f} s); change it "
                    'before launch (auto_launch false) or after impact')
        try:
            settings = validate(values)
            scenario = build_scenario(settings) if locked else scenario
        except ParameterError as err:
            return str(err)
        self.pending = PendingChange(settings, scenario, bool(locked), frozenset(from_scenario))
        return None

    def take(self) -> Optional[PendingChange]:
        """The accepted change, once (None when there is none)."""
        pending, self.pending = self.pending, None
        return pending

    def applied(self, pending: PendingChange) -> None:
        """``pending`` is in use: its "from the scenario" names become the current ones."""
        self.from_scenario = set(pending.from_scenario)


# --- recorder_node (every parameter read at start-up only, so all read only) --------------------
_RO = Change.READ_ONLY
RECORDER_SPECS: tuple[ParamSpec, ...] = (
    ParamSpec('output_dir', 'string', 'runs',
              'Folder for the run folders; created if missing; refused if it cannot be created or '
              'written', change=_RO, check=not_blank),
    ParamSpec('run_name', 'string', '',
              "Run folder name; '' = run_YYYYmmdd_HHMMSS[_n]; an existing one is refused",
              change=_RO),
    ParamSpec('stop_on_impact', 'bool', True,
              "Finalise and exit after the flight's final landing (the impact event, or the last "
              'body down: payload_impact with a recovery section)', change=_RO),
    ParamSpec('stop_on_error', 'bool', True,
              "Finalise and exit after an 'error' event (the simulation stopped stepping)",
              change=_RO),
    ParamSpec('impact_grace_s', 'double', 2.0,
              'After the final landing or an error, wait until every published message has '
              'arrived, at most '
              'this long [s of wall time]', (0.0, 60.0), _RO),
    ParamSpec('flush_period_s', 'double', 0.5,
              'Wall period [s] of the CSV write + fsync and the MCAP chunk flush + fsync (what a '
              'SIGKILL can lose)', (0.05, 1.0), _RO),
    ParamSpec('queue_depth', 'integer', 1000,
              'KEEP_LAST depth of the state stream subscriptions [messages]', (1, 100000), _RO),
    ParamSpec('pace', 'bool', False,
              "Act as sim_node's pacer (sim_node pace_subscribers:=1): acknowledge every odom "
              "sample on 'pace', so sim_node never runs more than 50 ticks ahead of what the "
              'recorder has taken; nothing is lost at any real_time_factor. The first '
              'acknowledgement, which lets sim_node start, waits until every stream sim_node '
              'always publishes (all but /clock and /tf) has a matched reader, and every reader '
              'as many writers as the graph shows on its topic; at most 5 s after the odom '
              'reader matched, then with a warning naming the unmatched topics', change=_RO),
    ParamSpec('progress_period_s', 'double', 0.0,
              "Print 'progress: t, phase, height, speed, Mach, messages recorded' to stdout every "
              'this many wall seconds; 0 = never', (0.0, 3600.0), _RO),
    ParamSpec('stream_reliability', 'string', 'auto',
              "Reliability asked for: 'auto' subscribes reliable and, for a state stream or "
              '/clock whose reader meets only a best-effort publisher before it has matched '
              'anything, subscribes again best effort and logs it (as ros2 bag record adapts); '
              "'reliable' keeps reliable only (a best-effort publisher is then not recorded, "
              "with a warning); 'best_effort' asks best effort on the state streams from the "
              'start (/clock stays reliable); events stays reliable and transient local',
              change=_RO, check=one_of('auto', 'reliable', 'best_effort')),
    ParamSpec('make_plots', 'bool', True, 'Write the PNG plots when the flight ends', change=_RO),
    ParamSpec('expected_publish_rate_hz', 'double', 0.0,
              "sim_node's publish rate [Hz] for the gap detection; 0 = learn it from the stamps",
              (0.0, 100000.0), _RO),
    ParamSpec('executor', 'string', 'events',
              "'events' (rclpy's C++ EventsExecutor, about twice the throughput) or 'single' "
              '(SingleThreadedExecutor)', change=_RO, check=one_of('events', 'single')),
)
RECORDER = ParameterKit(RECORDER_SPECS)

# --- autopilot_node (read only: the schedule is designed once at start-up) ------------------------
_RATE = (-MAX_PROGRAMME_RATE_RAD_S, MAX_PROGRAMME_RATE_RAD_S)    # what a scenario programme may ask
AUTOPILOT_SPECS: tuple[ParamSpec, ...] = (
    ParamSpec('scenario', 'string', '',
              "Scenario YAML (resolved as sim_node's scenario; give both nodes the same file): the "
              'vehicle must have a control section and the frame be non_rolling, else the node '
              'refuses to start', change=_RO),
    ParamSpec('control_period_s', 'double', 0.01,
              "Control period [s of sim time]; the same as sim_node's control_period_s",
              (0.0001, 10.0), _RO),
    ParamSpec('engage_time_s', 'double', 0.0,
              'Sim time [s] from which the autopilot flies (at the first control instant after '
              'it and after the tower_clear event); zero panels before', change=_RO),
    ParamSpec('rate_command_time_s', 'double', 0.0, 'Sim time [s] of the rate command step',
              change=_RO),
    ParamSpec('pitch_rate_command_rad_s', 'double', 0.0,
              "Commanded pitch rate q' in B' (FRD, > 0 nose up) [rad/s] from rate_command_time_s",
              _RATE, _RO),
    ParamSpec('yaw_rate_command_rad_s', 'double', 0.0,
              "Commanded yaw rate r' in B' (FRD, > 0 nose right) [rad/s] from "
              'rate_command_time_s. Both step parameters must stay 0 with a scenario '
              'rate_programme', _RATE, _RO),
    ParamSpec('max_rate_command_rad_s', 'double', 1.0,
              "Largest abs(q'_c), abs(r'_c) of a rate_command accepted [rad/s]",
              (0.0, MAX_PROGRAMME_RATE_RAD_S), _RO),
    ParamSpec('nonrolling_frame_id', 'string', 'base_link_nonrolling',
              "The header.frame_id (after frame_prefix) a rate_command must carry: the "
              "non-rolling frame B' with FLU axes (not published on /tf)", change=_RO,
              check=not_blank),
    ParamSpec('frame_prefix', 'string', 'auto',
              "Prefix of nonrolling_frame_id, as sim_node's frame_prefix: 'auto' = from the "
              "node's namespace (/rocket1 -> 'rocket1/'), '' = none, or a prefix ending in '/'",
              change=_RO, check=frame_prefix_problem),
    ParamSpec('rate_source', 'string', 'odom',
              "'odom': q', r' and the roll rate from the odom twist (relative to the Earth); "
              "'imu': from the imu gyro (relative to inertial space) less the Earth's rate in "
              "body axes at the IMU's attitude (zero on the flat Earth)", change=_RO,
              check=one_of('odom', 'imu')),
    ParamSpec('reliable_streams', 'bool', True,
              "QoS of the state subscriptions; sim_node's reliable_streams", change=_RO),
)
AUTOPILOT = ParameterKit(AUTOPILOT_SPECS)

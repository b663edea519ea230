"""The arguments of launch/aerobee.launch.py and launch/two_rockets.launch.py, without ``launch``.

The launch files are thin: they declare ``ARGUMENTS`` (or ``TWO_ROCKET_ARGUMENTS``), then hand
the values ``ros2 launch`` set (``LaunchContext.launch_configurations``, all strings) to
:func:`check_known`, :func:`parse` and :func:`nodes`, and start one launch_ros ``Node`` per
:class:`NodeSpec`. Everything a user can get wrong is decided here, in plain Python, so it is
tested without ROS: an unknown argument, a scenario or params file that does not exist, a value
of the wrong type or out of range. Each error is a :class:`LaunchArgumentError` naming the
argument; the launch reports its message on one line and ends before any node starts.

Node parameters follow the nodes' own specs (``aerobee_sim.interface.params``: ranges, frames), so the
launch cannot accept what sim_node would refuse. An argument left at ``''`` sets nothing: the
node then takes the value from ``params_file``, else its own default.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping

__all__ = ['Argument', 'LaunchArgumentError', 'ARGUMENTS', 'TWO_ROCKET_ARGUMENTS',
           'ROCKET_NAMESPACES', 'ROS2_LAUNCH_OPTIONS', 'Options', 'NodeSpec', 'check_known',
           'parse', 'parse_two_rockets', 'nodes', 'exit_problem']

PACKAGE = 'aerobee_sim'


@dataclass(frozen=True)
class Argument:
    """One launch argument: its name, default (a string, as launch holds every value) and the
    description ``ros2 launch --show-args`` prints."""

    name: str
    default: str
    description: str


class LaunchArgumentError(ValueError):
    """A bad launch argument; ``name`` is the argument."""

    def __init__(self, name: str, reason: str) -> None:
        super().__init__(f"launch argument '{name}': {reason}")
        self.name = name
        self.reason = reason


_UNSET = " ('' = the params file's value, else sim_node's default: {})"

ARGUMENTS: tuple[Argument, ...] = (
    Argument('scenario', '',
             "Scenario YAML: a path, or a shipped scenario's name (aerobee150a_two_stage, "
             "controlled_rate_hold, ...); '' = the params file's, else nonrolling_1hz. Given to "
             'every node'),
    Argument('namespace', '',
             "ROS namespace of every node (e.g. rocket1): topics, services and, by sim_node's "
             "frame_prefix 'auto', frame ids follow it; '' = the root namespace"),
    Argument('params_file', '',
             'sim_node parameters file (the format of config/sim_node.yaml: a /** or sim_node '
             "section); the arguments of this launch win over it; '' = none"),
    Argument('record', 'true',
             'true: recorder_node records the run to output_dir and paces sim_node (nothing lost '
             'at any real_time_factor); the launch ends when it has written the run. false: no '
             'recorder, the launch runs until Ctrl-C'),
    Argument('output_dir', 'runs', 'Folder receiving the run folder of the recorder'),
    Argument('autopilot', 'false',
             'true: autopilot_node flies the rate autopilot in lock-step with sim_node '
             '(lockstep_control); needs a controlled scenario, e.g. controlled_rate_hold'),
    Argument('viz', 'false',
             'true: viz_node publishes robot_description, markers and the trajectory for RViz '
             'and Foxglove'),
    Argument('use_sim_time', 'false',
             "use_sim_time of every node (true or false); the nodes' own timing runs on the "
             'steady clock either way'),
    Argument('real_time_factor', '',
             'Sim seconds per wall second, 0 = as fast as possible' + _UNSET.format('1.0')),
    Argument('frame', '',
             "Equations of motion frame, 'body' or 'non_rolling' ('' = the params file's, else "
             "the scenario's)"),
    Argument('publish_clock', '',
             'true or false: sim_node publishes /clock' + _UNSET.format('true')),
    Argument('log_level', 'info', 'Log level of every node: debug, info, warn, error or fatal'),
)

#: The namespaces of the two-rocket example; rocket1 is the one /clock source.
ROCKET_NAMESPACES: tuple[str, str] = ('/rocket1', '/rocket2')

_TWO = {'scenario', 'params_file', 'record', 'viz', 'use_sim_time', 'real_time_factor',
        'log_level'}
TWO_ROCKET_ARGUMENTS: tuple[Argument, ...] = tuple(a for a in ARGUMENTS if a.name in _TWO) + (
    Argument('scenario2', '', "rocket2's scenario; '' = the same as rocket1's (scenario)"),
    Argument('output_dir', 'runs',
             'Folder receiving rocket1/ and rocket2/, each with the run folder of its recorder'),
)

#: Launch configurations that ``ros2 launch`` itself sets from its options (--launch-prefix,
#: --launch-prefix-filter), read by every launch_ros Node; not arguments of these files.
ROS2_LAUNCH_OPTIONS: tuple[str, ...] = ('launch-prefix', 'launch-prefix-filter')

_BOOL = {'true': True, '1': True, 'false': False, '0': False}     # launch's IfCondition spellings
_LOG_LEVELS = ('debug', 'info', 'warn', 'error', 'fatal')
_NAME_TOKEN = re.compile(r'[A-Za-z_][A-Za-z0-9_]*')


@dataclass(frozen=True)
class Options:
    """Checked values of ``ARGUMENTS`` for one rocket (``None``: not set by the launch)."""

    scenario: str = ''                  # absolute path, or '' (params file's, else default)
    namespace: str = ''                 # '' or '/rocket1'
    params_file: str = ''               # absolute path or ''
    record: bool = True
    output_dir: str = 'runs'
    autopilot: bool = False
    viz: bool = False
    use_sim_time: bool = False
    real_time_factor: float | None = None
    frame: str = ''
    publish_clock: bool | None = None
    log_level: str = 'info'


@dataclass(frozen=True)
class NodeSpec:
    """What one launch_ros ``Node`` gets: ``parameters`` in launch_ros order (a params file
    path, then dicts; later ones win). ``ends_run``: its exit (status 0) is the end of the run."""

    executable: str
    namespace: str
    parameters: tuple[Any, ...]
    ros_arguments: tuple[str, ...] = ()
    ends_run: bool = False
    package: str = PACKAGE
    name: str = field(default='')

    def __post_init__(self) -> None:
        if not self.name:
            object.__setattr__(self, 'name', self.executable)

    @property
    def fully_qualified_name(self) -> str:
        return f'{self.namespace}/{self.name}'


def check_known(given: Iterable[str], arguments: tuple[Argument, ...] = ARGUMENTS,
                launch_file: str = 'aerobee.launch.py') -> None:
    """Refuse any name in ``given`` (the launch configurations) that ``arguments`` does not
    declare, listing the names it does."""
    from aerobee_sim.config import did_you_mean
    known = [a.name for a in arguments]
    unknown = sorted(set(given) - set(known) - set(ROS2_LAUNCH_OPTIONS))
    if unknown:
        hint = did_you_mean(unknown[0], known) if len(unknown) == 1 else ''
        hint = f' ({hint[2:]})' if 'did you mean' in hint else ''
        raise LaunchArgumentError(unknown[0], f'{launch_file} has no such argument'
                                  + (f' (nor {", ".join(unknown[1:])})' if unknown[1:] else '')
                                  + f'{hint}; its arguments: {", ".join(known)}')


def _bool(name: str, text: str) -> bool:
    try:
        return _BOOL[text.strip().lower()]
    except KeyError:
        raise LaunchArgumentError(name, f'{text!r} is not true or false') from None


def _namespace(text: str) -> str:
    text = text.strip()
    if text in ('', '/'):
        return ''
    tokens = text.strip('/').split('/')
    if not all(_NAME_TOKEN.fullmatch(t) for t in tokens):
        raise LaunchArgumentError('namespace', f'{text!r} is not a ROS namespace (names of '
                                  'letters, digits and _ not starting with a digit, separated '
                                  "by '/', e.g. rocket1)")
    return '/' + '/'.join(tokens)


def _scenario_path(name: str, text: str) -> str:
    from aerobee_sim.config import ConfigError
    from aerobee_sim.paths import resolve_input
    try:
        return str(Path(resolve_input(text.strip(), 'scenarios')).resolve())
    except ConfigError as err:
        raise LaunchArgumentError(name, str(err)) from None


def _params_file(text: str) -> tuple[str, dict]:
    """(absolute path, parsed YAML) of a params file; '' -> ('', {})."""
    if not text.strip():
        return '', {}
    import yaml
    path = Path(text.strip()).expanduser()
    if not path.is_file():
        raise LaunchArgumentError('params_file', f'no file at {text!r}')
    try:
        content = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as err:
        mark = getattr(err, 'problem_mark', None)
        where = f' (line {mark.line + 1})' if mark is not None else ''
        raise LaunchArgumentError('params_file', f'{path} is not valid YAML{where}') from None
    if not isinstance(content, dict) or not all(
            isinstance(v, dict) and isinstance(v.get('ros__parameters', {}), dict)
            for v in content.values()):
        raise LaunchArgumentError('params_file', f'{path}: expected node sections, each with '
                                  'ros__parameters (as config/sim_node.yaml)')
    return str(path.resolve()), content


def _applies(key: str, fully_qualified_name: str) -> bool:
    """Whether a params file section ``key`` applies to the node (rcl's rule: the node's
    fully qualified name, '/' in front if missing; ``*`` one name, ``**`` any number)."""
    parts = []
    for token in ('/' + key.lstrip('/')).split('/')[1:]:
        parts.append('(/[^/]+)*' if token == '**' else '/[^/]+' if token == '*'
                     else '/' + re.escape(token))
    return re.fullmatch(''.join(parts), fully_qualified_name) is not None


def _scenario_of_params_file(content: dict, namespace: str) -> str:
    """The ``scenario`` the params file gives sim_node under ``namespace`` ('' if none)."""
    found = ''
    for key, section in content.items():
        params = section.get('ros__parameters', {})
        if _applies(str(key), f'{namespace}/sim_node') and params.get('scenario'):
            found = str(params['scenario'])     # rcl: a later section wins
    return found


def parse(values: Mapping[str, str], *, namespace: str | None = None,
          scenario_name: str = 'scenario') -> Options:
    """Checked :class:`Options` of the launch configurations ``values`` (missing ones take
    their default). ``namespace`` overrides the argument (the two-rocket launch)."""
    v = {a.name: a.default for a in ARGUMENTS}
    v.update({k: str(x) for k, x in values.items()})
    from aerobee_sim.config import FRAMES
    from aerobee_sim.interface.params import SPEC_BY_NAME
    ns = _namespace(v['namespace'] if namespace is None else namespace)
    params_file, content = _params_file(v['params_file'])
    scenario_text = v[scenario_name].strip() or _scenario_of_params_file(content, ns)
    scenario = _scenario_path(scenario_name, scenario_text) if scenario_text else ''
    rtf = None
    if v['real_time_factor'].strip():
        low, high = SPEC_BY_NAME['real_time_factor'].value_range
        try:
            rtf = float(v['real_time_factor'])
        except ValueError:
            raise LaunchArgumentError('real_time_factor',
                                      f"{v['real_time_factor']!r} is not a number") from None
        if not low <= rtf <= high:
            raise LaunchArgumentError('real_time_factor', f'{rtf:g} is outside [{low:g}, '
                                      f'{high:g}] (0 = as fast as possible)')
    frame = v['frame'].strip()
    if frame and frame not in FRAMES:
        raise LaunchArgumentError('frame', f"{frame!r} is not one of {', '.join(FRAMES)} "
                                  "('' = the scenario's)")
    log_level = v['log_level'].strip().lower()
    if log_level not in _LOG_LEVELS:
        raise LaunchArgumentError('log_level', f"{v['log_level']!r} is not one of "
                                  f"{', '.join(_LOG_LEVELS)}")
    output_dir = v['output_dir'].strip()
    if not output_dir:
        raise LaunchArgumentError('output_dir', 'must not be empty')
    return Options(
        scenario=scenario, namespace=ns, params_file=params_file,
        record=_bool('record', v['record']), output_dir=output_dir,
        autopilot=_bool('autopilot', v['autopilot']), viz=_bool('viz', v['viz']),
        use_sim_time=_bool('use_sim_time', v['use_sim_time']), real_time_factor=rtf,
        frame=frame, log_level=log_level,
        publish_clock=(_bool('publish_clock', v['publish_clock'])
                       if v['publish_clock'].strip() else None))


def parse_two_rockets(values: Mapping[str, str]) -> list[Options]:
    """One :class:`Options` per rocket of ``ROCKET_NAMESPACES``: rocket1 publishes /clock,
    rocket2 does not (one source; docs/ros_interface.md, "Several rockets in one graph");
    each records under ``output_dir/<rocket>``."""
    v = {a.name: a.default for a in TWO_ROCKET_ARGUMENTS}
    v.update({k: str(x) for k, x in values.items()})
    if not v['scenario2'].strip():
        v['scenario2'] = v['scenario']
    out = []
    for k, ns in enumerate(ROCKET_NAMESPACES):
        options = parse(dict(v, output_dir=str(Path(v['output_dir']) / ns.strip('/'))),
                        namespace=ns, scenario_name='scenario' if k == 0 else 'scenario2')
        out.append(_replace(options, publish_clock=(k == 0)))
    return out


def _replace(options: Options, **changes: Any) -> Options:
    import dataclasses
    return dataclasses.replace(options, **changes)


def nodes(options: Options) -> list[NodeSpec]:
    """The nodes of one rocket and their parameters, the recorder first (subscribed before
    sim_node's first sample), then sim_node, autopilot_node, viz_node."""
    common: dict[str, Any] = {'use_sim_time': options.use_sim_time}
    if options.scenario:
        common['scenario'] = options.scenario
    ros_args = ('--log-level', options.log_level)
    ns = options.namespace
    out = []
    if options.record:
        out.append(NodeSpec('recorder_node', ns, ({'output_dir': options.output_dir,
                                                   'pace': True,
                                                   'use_sim_time': options.use_sim_time},),
                            ros_args, ends_run=True))
    sim: dict[str, Any] = dict(common)
    if options.record:
        # Start when the recorder reads every stream and never run ahead of it (pacing.py).
        sim.update(wait_for_subscribers=1, pace_subscribers=1)
    if options.autopilot:
        sim['lockstep_control'] = True
    for name in ('real_time_factor', 'frame', 'publish_clock'):
        value = getattr(options, name)
        if value not in (None, ''):
            sim[name] = value
    files = (options.params_file,) if options.params_file else ()
    out.append(NodeSpec('sim_node', ns, files + (sim,), ros_args))
    if options.autopilot:
        out.append(NodeSpec('autopilot_node', ns, (dict(common),), ros_args))
    if options.viz:
        out.append(NodeSpec('viz_node', ns, (dict(common),), ros_args))
    return out


def exit_problem(spec: NodeSpec, returncode: int | None) -> str | None:
    """Why the launch must fail when ``spec``'s process ended (``None``: it did not fail)."""
    if returncode == 0:
        return None
    return (f'{spec.fully_qualified_name} exited with status {returncode} (its log above says '
            'why); stopping the launch')

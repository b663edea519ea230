"""The launch files' argument rules (aerobee_sim.interface.launch_args) without ROS or launch: unknown
names, bad values, and what each node is given."""
from pathlib import Path

import pytest

from aerobee_sim.paths import config_dir
from aerobee_sim.interface import launch_args as la
from aerobee_sim.interface.launch_args import LaunchArgumentError

ROOT = Path(__file__).resolve().parents[1]
NAMES = [a.name for a in la.ARGUMENTS]


def by_exe(specs):
    return {s.executable: s for s in specs}


def sim_params(specs):
    """The merged parameters sim_node gets from the dicts (a params file path is not opened)."""
    merged = {}
    for p in by_exe(specs)['sim_node'].parameters:
        if isinstance(p, dict):
            merged.update(p)
    return merged


# --- names ----------------------------------------------------------------------------------------
def test_the_arguments_a_user_drives():
    for name in ('scenario', 'namespace', 'params_file', 'record', 'autopilot', 'use_sim_time',
                 'real_time_factor', 'output_dir', 'frame', 'viz'):
        assert name in NAMES
    assert len(set(NAMES)) == len(NAMES)


def test_an_unknown_argument_is_refused_with_the_list_of_known_ones():
    with pytest.raises(LaunchArgumentError) as err:
        la.check_known(NAMES + ['bogus'])
    assert err.value.name == 'bogus'
    message = str(err.value)
    assert "'bogus'" in message and 'aerobee.launch.py' in message
    assert all(name in message for name in NAMES)


def test_a_misspelt_argument_gets_the_nearest_name_and_all_unknown_ones_are_named():
    with pytest.raises(LaunchArgumentError, match='did you mean scenario'):
        la.check_known(['scenaro'])
    with pytest.raises(LaunchArgumentError) as err:
        la.check_known(['zz_one', 'zz_two'])
    assert 'zz_one' in str(err.value) and 'zz_two' in str(err.value)


def test_declared_names_and_ros2_launch_options_pass():
    la.check_known(NAMES + list(la.ROS2_LAUNCH_OPTIONS))
    la.check_known([a.name for a in la.TWO_ROCKET_ARGUMENTS], la.TWO_ROCKET_ARGUMENTS)
    # the two-rocket launch sets the namespaces itself
    with pytest.raises(LaunchArgumentError, match='two_rockets.launch.py'):
        la.check_known(['namespace'], la.TWO_ROCKET_ARGUMENTS, 'two_rockets.launch.py')


# --- values ---------------------------------------------------------------------------------------
def test_defaults_record_the_default_scenario_paced():
    specs = la.nodes(la.parse({}))
    assert [s.executable for s in specs] == ['recorder_node', 'sim_node']
    rec = by_exe(specs)['recorder_node']
    assert rec.ends_run and rec.parameters[0]['output_dir'] == 'runs'
    assert rec.parameters[0]['pace'] is True
    sim = sim_params(specs)
    assert sim['wait_for_subscribers'] == 1 and sim['pace_subscribers'] == 1
    # '' sets nothing: sim_node's own defaults (and its default scenario) apply
    for name in ('scenario', 'real_time_factor', 'frame', 'publish_clock'):
        assert name not in sim
    assert all(s.namespace == '' for s in specs)
    assert all(s.ros_arguments == ('--log-level', 'info') for s in specs)


def test_a_scenario_name_or_path_is_resolved_and_given_to_every_node():
    expected = str((config_dir() / 'scenarios' / 'aerobee150a_two_stage.yaml').resolve())
    for text in ('aerobee150a_two_stage', 'aerobee150a_two_stage.yaml', expected):
        options = la.parse({'scenario': text, 'viz': 'true'})
        assert options.scenario == expected
        specs = la.nodes(options)
        assert sim_params(specs)['scenario'] == expected
        assert by_exe(specs)['viz_node'].parameters[0]['scenario'] == expected


def test_a_missing_scenario_is_refused_naming_it_and_the_shipped_ones():
    with pytest.raises(LaunchArgumentError) as err:
        la.parse({'scenario': 'nope.yaml'})
    assert err.value.name == 'scenario'
    assert 'nope.yaml' in str(err.value) and 'nonrolling_1hz' in str(err.value)


@pytest.mark.parametrize('text, value', [('0', 0.0), ('0.0', 0.0), ('2', 2.0), ('1e3', 1000.0)])
def test_real_time_factor_is_passed_as_a_double(text, value):
    rtf = sim_params(la.nodes(la.parse({'real_time_factor': text})))['real_time_factor']
    assert type(rtf) is float and rtf == value     # '0' would be an integer to ROS


@pytest.mark.parametrize('name, text', [
    ('real_time_factor', '-1'), ('real_time_factor', '1001'), ('real_time_factor', 'fast'),
    ('record', 'yes'), ('autopilot', 'on'), ('viz', ''), ('use_sim_time', 'maybe'),
    ('publish_clock', 'no'), ('frame', 'ned'), ('log_level', 'loud'), ('output_dir', ' '),
    ('namespace', 'rocket 1'), ('namespace', '1rocket'), ('namespace', 'a//b'),
    ('params_file', '/nonexistent/sim.yaml')])
def test_a_bad_value_is_refused_naming_the_argument(name, text):
    with pytest.raises(LaunchArgumentError) as err:
        la.parse({name: text})
    assert err.value.name == name
    if text.strip():
        assert text.strip() in str(err.value)


def test_the_real_time_factor_range_is_sim_nodes():
    from aerobee_sim.interface.params import SPEC_BY_NAME
    low, high = SPEC_BY_NAME['real_time_factor'].value_range
    assert la.parse({'real_time_factor': str(high)}).real_time_factor == high
    with pytest.raises(LaunchArgumentError):
        la.parse({'real_time_factor': str(high * 1.001)})
    with pytest.raises(LaunchArgumentError):
        la.parse({'real_time_factor': str(low - 1e-9)})


@pytest.mark.parametrize('text, value', [('true', True), ('True', True), ('1', True),
                                         ('false', False), ('FALSE', False), ('0', False)])
def test_booleans_take_launchs_spellings(text, value):
    assert la.parse({'use_sim_time': text}).use_sim_time is value


@pytest.mark.parametrize('text, ns', [('', ''), ('/', ''), ('rocket1', '/rocket1'),
                                      ('/rocket1', '/rocket1'), ('/a/b/', '/a/b')])
def test_namespace_is_normalised_and_given_to_every_node(text, ns):
    specs = la.nodes(la.parse({'namespace': text, 'viz': 'true', 'autopilot': 'true'}))
    assert {s.namespace for s in specs} == {ns}
    assert by_exe(specs)['sim_node'].fully_qualified_name == f'{ns}/sim_node'


def test_sim_node_waits_for_and_is_paced_by_a_recorder_only_when_there_is_one():
    specs = la.nodes(la.parse({'record': 'false'}))
    assert [s.executable for s in specs] == ['sim_node']
    sim = sim_params(specs)
    assert 'wait_for_subscribers' not in sim and 'pace_subscribers' not in sim


def test_autopilot_puts_sim_node_in_lock_step_on_the_same_scenario():
    specs = la.nodes(la.parse({'autopilot': 'true', 'scenario': 'controlled_rate_hold'}))
    assert [s.executable for s in specs] == ['recorder_node', 'sim_node', 'autopilot_node']
    sim = sim_params(specs)
    assert sim['lockstep_control'] is True
    assert by_exe(specs)['autopilot_node'].parameters[0]['scenario'] == sim['scenario']
    assert 'lockstep_control' not in sim_params(la.nodes(la.parse({})))


def test_use_sim_time_reaches_every_node():
    specs = la.nodes(la.parse({'use_sim_time': 'true', 'viz': 'true', 'autopilot': 'true'}))
    assert len(specs) == 4
    for s in specs:
        assert [p['use_sim_time'] for p in s.parameters if isinstance(p, dict)][-1] is True


def test_every_parameter_set_is_one_the_node_declares():
    from aerobee_sim.interface import params
    from aerobee_sim.ros import viz_node
    declared = {
        'sim_node': set(params.SIM_NODE.by_name),
        'viz_node': set(viz_node.VIZ.by_name),
        'autopilot_node': set(params.AUTOPILOT.by_name),
        'recorder_node': set(params.RECORDER.by_name),
    }
    assert {'output_dir', 'pace'} <= declared['recorder_node']
    options = la.parse({'viz': 'true', 'autopilot': 'true', 'real_time_factor': '0',
                        'frame': 'non_rolling', 'publish_clock': 'false',
                        'scenario': 'controlled_rate_hold'})
    for spec in la.nodes(options):
        for p in spec.parameters:
            if isinstance(p, dict):
                assert set(p) - {'use_sim_time'} <= declared[spec.executable], spec


# --- params file ----------------------------------------------------------------------------------
def write(path, text):
    path.write_text(text)
    return str(path)


def test_params_file_goes_first_to_sim_node_so_the_launch_arguments_win(tmp_path):
    f = write(tmp_path / 'p.yaml', '/**:\n  ros__parameters:\n    real_time_factor: 5.0\n')
    specs = la.nodes(la.parse({'params_file': f, 'real_time_factor': '0'}))
    sim = by_exe(specs)['sim_node'].parameters
    assert sim[0] == str(Path(f).resolve()) and sim[-1]['real_time_factor'] == 0.0
    # launch_ros applies them in order, later ones winning; the file goes to sim_node only
    assert all(isinstance(p, dict) for s in specs if s.executable != 'sim_node'
               for p in s.parameters)
    assert 'real_time_factor' not in sim_params(la.nodes(la.parse({'params_file': f})))


def test_the_params_files_scenario_is_every_nodes_unless_the_argument_gives_one(tmp_path):
    f = write(tmp_path / 'p.yaml', '/**:\n  ros__parameters:\n    scenario: body_1hz.yaml\n')
    body = str((config_dir() / 'scenarios' / 'body_1hz.yaml').resolve())
    options = la.parse({'params_file': f, 'viz': 'true'})
    assert options.scenario == body
    assert by_exe(la.nodes(options))['viz_node'].parameters[0]['scenario'] == body
    assert la.parse({'params_file': f, 'scenario': 'body_0hz'}).scenario.endswith('body_0hz.yaml')
    bad = write(tmp_path / 'q.yaml', 'sim_node:\n  ros__parameters:\n    scenario: nope.yaml\n')
    with pytest.raises(LaunchArgumentError, match='nope.yaml'):
        la.parse({'params_file': bad})


def test_a_params_file_section_applies_by_rcls_node_name_rules(tmp_path):
    f = write(tmp_path / 'p.yaml', '/rocket2/sim_node:\n  ros__parameters:\n'
                                   '    scenario: body_1hz.yaml\n')
    assert la.parse({'params_file': f, 'namespace': 'rocket2'}).scenario.endswith('body_1hz.yaml')
    assert la.parse({'params_file': f, 'namespace': 'rocket1'}).scenario == ''
    assert la.parse({'params_file': f}).scenario == ''
    cases = [('/**', '/sim_node', True), ('/**', '/a/b/sim_node', True),
             ('sim_node', '/sim_node', True), ('sim_node', '/rocket1/sim_node', False),
             ('/**/sim_node', '/rocket1/sim_node', True), ('/*/sim_node', '/a/b/sim_node', False),
             ('/rocket1/*', '/rocket1/sim_node', True), ('/rocket1/*', '/rocket2/sim_node', False)]
    for key, fqn, applies in cases:
        assert la._applies(key, fqn) is applies, (key, fqn)


@pytest.mark.parametrize('text, what', [('a: [1, 2\n', 'line'), ('- 1\n- 2\n', 'node sections'),
                                        ('sim_node: 3\n', 'node sections')])
def test_a_params_file_that_is_not_one_is_refused_naming_it(tmp_path, text, what):
    f = write(tmp_path / 'bad.yaml', text)
    with pytest.raises(LaunchArgumentError) as err:
        la.parse({'params_file': f})
    assert err.value.name == 'params_file' and what in str(err.value) and 'bad.yaml' in str(
        err.value)


def test_the_shipped_sim_node_params_file_is_accepted():
    options = la.parse({'params_file': str(config_dir() / 'sim_node.yaml')})
    assert options.params_file.endswith('sim_node.yaml') and options.scenario == ''


# --- two rockets ----------------------------------------------------------------------------------
def test_two_rockets_namespaced_one_clock_source_a_recorder_each(tmp_path):
    rockets = la.parse_two_rockets({'output_dir': str(tmp_path), 'real_time_factor': '0'})
    assert [o.namespace for o in rockets] == list(la.ROCKET_NAMESPACES)
    specs = [s for o in rockets for s in la.nodes(o)]
    sims = [s for s in specs if s.executable == 'sim_node']
    clocks = [[p for p in s.parameters if isinstance(p, dict)][-1]['publish_clock'] for s in sims]
    assert clocks == [True, False]
    recorders = [s for s in specs if s.executable == 'recorder_node']
    dirs = [r.parameters[0]['output_dir'] for r in recorders]
    assert dirs == [str(tmp_path / 'rocket1'), str(tmp_path / 'rocket2')]
    assert all(r.ends_run for r in recorders)
    assert {s.fully_qualified_name for s in specs} == {
        '/rocket1/recorder_node', '/rocket1/sim_node', '/rocket2/recorder_node',
        '/rocket2/sim_node'}
    # frame ids follow the namespace: sim_node's frame_prefix stays 'auto' (not set here)
    assert all('frame_prefix' not in p for s in sims for p in s.parameters if isinstance(p, dict))


def test_two_rockets_second_scenario_defaults_to_the_first():
    one, two = la.parse_two_rockets({'scenario': 'body_1hz'})
    assert one.scenario == two.scenario and one.scenario.endswith('body_1hz.yaml')
    one, two = la.parse_two_rockets({'scenario': 'body_1hz', 'scenario2': 'body_0hz'})
    assert two.scenario.endswith('body_0hz.yaml')
    with pytest.raises(LaunchArgumentError) as err:
        la.parse_two_rockets({'scenario2': 'nope'})
    assert err.value.name == 'scenario2'


def test_a_failed_node_is_a_failed_launch():
    spec = la.NodeSpec('sim_node', '/rocket1', ({},))
    assert la.exit_problem(spec, 0) is None
    message = la.exit_problem(spec, 2)
    assert '/rocket1/sim_node' in message and 'status 2' in message


def test_docs_list_every_argument():
    doc = (ROOT / 'docs' / 'ros_interface.md').read_text()
    section = doc[doc.index('## Launch files'):]
    section = section[:section.index('\n## ', 4)]
    for a in la.ARGUMENTS + la.TWO_ROCKET_ARGUMENTS:
        assert f'`{a.name}`' in section, a.name

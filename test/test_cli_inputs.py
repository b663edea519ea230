"""What ``flight`` and ``dispersion`` refuse before flying, and the names they accept: one line on
stderr, exit code 2, nothing flown; shipped names resolved as the Python API resolves them."""
import os

import pytest

from aerobee_sim import api
from aerobee_sim.cli import dispersion as dispersion_cli
from aerobee_sim.cli import flight as flight_cli
from aerobee_sim.config import ConfigError
from aerobee_sim.dispersion.spec import load_dispersion
from aerobee_sim.paths import config_dir, resolve_input

SCENARIOS = config_dir() / 'scenarios'


@pytest.fixture
def no_flight(monkeypatch):
    """Any flight or dispersion run fails the test: the refusals come before."""
    def refuse(*args, **kwargs):
        raise AssertionError('flown although the input was refused')
    import aerobee_sim.dispersion.runner as runner
    import aerobee_sim.simulation.batch as batch
    monkeypatch.setattr(batch, 'run_flight', refuse)
    monkeypatch.setattr(runner, 'run_dispersion', refuse)


def _one_line(capsys) -> str:
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    return err


# ----------------------------------------------------------------------------- --out
@pytest.mark.parametrize('command', ['flight', 'dispersion'])
def test_an_out_that_is_a_file_or_lies_under_one_is_refused_before_flying(command, tmp_path,
                                                                         capsys, no_flight):
    a_file = tmp_path / 'results.txt'
    a_file.write_text('not a directory\n')
    for out, says in ((a_file, 'exists and is not a directory'),
                      (a_file / 'run', f'{a_file} is not a directory')):
        if command == 'flight':
            rc = flight_cli.main(['nonrolling_1hz', '--out', str(out), '--quiet'])
        else:
            rc = dispersion_cli.main(['nonrolling_1hz', '-n', '4', '--out', str(out)])
        assert rc == 2
        err = _one_line(capsys)
        assert err.startswith(f'{command}: --out ') and says in err
    assert a_file.read_text() == 'not a directory\n'


@pytest.mark.skipif(os.geteuid() == 0, reason='root writes into any directory')
def test_an_unwritable_out_is_refused_before_flying(tmp_path, capsys, no_flight):
    locked = tmp_path / 'locked'
    locked.mkdir()
    locked.chmod(0o500)
    try:
        assert flight_cli.main(['nonrolling_1hz', '--out', str(locked), '--quiet']) == 2
        assert 'not writable' in _one_line(capsys)
        assert flight_cli.main(['nonrolling_1hz', '--out', str(locked / 'new'), '--quiet']) == 2
        assert 'cannot be created' in _one_line(capsys)
    finally:
        locked.chmod(0o700)


def test_out_dir_problem_on_directories_new_and_unwritable(tmp_path, monkeypatch):
    from aerobee_sim import cli
    assert cli.out_dir_problem(tmp_path) is None
    assert cli.out_dir_problem(tmp_path / 'a' / 'b') is None            # created by the run
    assert not (tmp_path / 'a').exists()                                # and not before it
    # an unwritable ancestor (root writes anywhere: the permission is what the check reads)
    monkeypatch.setattr(cli.os, 'access', lambda path, mode: False)
    assert 'not writable' in cli.out_dir_problem(tmp_path)
    assert f'cannot be created, {tmp_path} is not writable' in cli.out_dir_problem(
        tmp_path / 'new')


# ----------------------------------------------------------------------------- -n
@pytest.mark.parametrize('n', ['0', '-3'])
def test_dispersion_refuses_fewer_than_one_sample(n, tmp_path, capsys, no_flight):
    assert dispersion_cli.main(['nonrolling_1hz', '-n', n, '--out', str(tmp_path / 'mc')]) == 2
    assert f'--samples: must be >= 1, got {n}' in _one_line(capsys)
    assert not (tmp_path / 'mc').exists()


# ----------------------------------------------------------------------------- names
def test_shipped_names_resolve_to_the_shipped_files():
    assert resolve_input('aerobee150a_two_stage', 'scenarios') == \
        SCENARIOS / 'aerobee150a_two_stage.yaml'
    assert resolve_input('body_0hz.yaml', 'scenarios') == SCENARIOS / 'body_0hz.yaml'
    assert resolve_input('aerobee150a', 'dispersions') == \
        config_dir() / 'dispersions' / 'aerobee150a.yaml'
    # the API resolves with the same function
    assert api.scenario_path('nonrolling_1hz') == SCENARIOS / 'nonrolling_1hz.yaml'


def test_a_path_under_the_config_folders_resolves_for_every_entry_point(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)             # not the repository: only the package's config
    for given in ('scenarios/body_1hz.yaml', 'body_1hz.yaml'):
        assert resolve_input(given, 'scenarios').resolve() == SCENARIOS / 'body_1hz.yaml'
    assert api.scenario_path('scenarios/body_1hz.yaml').resolve() == SCENARIOS / 'body_1hz.yaml'
    # sim_node's parameter and the launch file's argument take it as the CLI and the API do
    from aerobee_sim.interface import launch_args, params
    assert params.load_scenario_file('scenarios/body_1hz.yaml')[0] == SCENARIOS / 'body_1hz.yaml'
    assert launch_args._scenario_path('scenario', 'scenarios/body_1hz.yaml') \
        == str(SCENARIOS / 'body_1hz.yaml')
    with pytest.raises(ConfigError):
        resolve_input('scenarios/body_9hz.yaml', 'scenarios')


def test_a_path_that_exists_wins_over_a_shipped_name(tmp_path, monkeypatch):
    mine = tmp_path / 'nonrolling_1hz'
    mine.write_text('# a file of that name here\n')
    monkeypatch.chdir(tmp_path)
    assert resolve_input('nonrolling_1hz', 'scenarios') == mine.relative_to(tmp_path)


def test_flight_flies_a_shipped_scenario_by_name(tmp_path, capsys):
    out = tmp_path / 'two_stage'
    assert flight_cli.main(['aerobee150a_two_stage', '--out', str(out), '--quiet', '--no-plots',
                            '--set', 'integration.t_max_s=3']) == 0
    assert (out / 'summary.json').exists()
    assert 'cannot read' not in capsys.readouterr().err


def test_dispersion_resolves_the_shipped_names_before_running(tmp_path, monkeypatch):
    seen = {}

    def run(scenario, samples, out, **kwargs):
        seen.update(scenario=scenario, dispersion=kwargs['dispersion'], samples=samples)
        raise KeyboardInterrupt     # stop there: exit 130, nothing flown
    import aerobee_sim.dispersion.runner as runner
    monkeypatch.setattr(runner, 'run_dispersion', run)
    assert dispersion_cli.main(['aerobee150a_two_stage', '-n', '2', '--out',
                                str(tmp_path / 'mc'), '--dispersion', 'aerobee150a']) == 130
    assert seen == {'scenario': SCENARIOS / 'aerobee150a_two_stage.yaml',
                    'dispersion': config_dir() / 'dispersions' / 'aerobee150a.yaml',
                    'samples': 2}


@pytest.mark.parametrize('argv, hint', [
    (['flight', 'body_0h'], "did you mean 'body_0hz'?"),
    (['flight', 'aerobee150a_two_stag'], "did you mean 'aerobee150a_two_stage'?"),
    (['dispersion', 'nonrolling_1hz', '--dispersion', 'aerobee150'],
     "did you mean 'aerobee150a'?"),
    (['dispersion', 'nonrolling1hz'], "did you mean 'nonrolling_1hz'?"),
])
def test_a_misspelt_name_gets_the_nearest_shipped_one(argv, hint, tmp_path, capsys, no_flight):
    command, *args = argv
    if command == 'flight':
        rc = flight_cli.main(args + ['--out', str(tmp_path / 'x'), '--quiet'])
    else:
        rc = dispersion_cli.main(args + ['-n', '2', '--out', str(tmp_path / 'x')])
    assert rc == 2
    err = _one_line(capsys)
    assert hint in err and 'no such file, nor a shipped' in err and 'cannot read' not in err


def test_a_misspelt_path_gets_the_nearest_file_beside_it(tmp_path, capsys, no_flight):
    wrong = SCENARIOS / 'body_0h.yaml'
    assert flight_cli.main([str(wrong), '--out', str(tmp_path / 'x'), '--quiet']) == 2
    assert f"did you mean '{SCENARIOS / 'body_0hz.yaml'}'?" in _one_line(capsys)


def test_the_python_api_gives_the_same_hints():
    with pytest.raises(ConfigError, match="did you mean 'body_0hz'"):
        api.fly('body_0h')
    with pytest.raises(ConfigError, match="did you mean 'aerobee150a'"):
        load_dispersion('aerobee150')


# ----------------------------------------------------------------------------- control section
def test_flight_says_at_start_that_it_does_not_fly_a_control_section(tmp_path, capsys):
    assert flight_cli.main(['controlled_rate_hold', '--out', str(tmp_path / 'c'), '--quiet',
                            '--no-plots', '--set', 'integration.t_max_s=1']) == 0
    err = capsys.readouterr().err
    notice = next(line for line in err.splitlines() if 'control section' in line)
    assert 'zero deflection' in notice and 'autopilot_node' in notice and 'lock-step' in notice
    assert 'closed_loop.fly' in notice and 'docs/control.md' in notice
    assert err.index(notice) < err.index('ended before impact')        # said first
    # the pointers are real: the doc names them
    doc = (config_dir().parent / 'docs' / 'control.md').read_text()
    assert 'autopilot_node' in doc and 'closed_loop.fly' in doc and 'lock-step' in doc
    # an uncontrolled vehicle: no notice
    assert flight_cli.main(['nonrolling_1hz', '--out', str(tmp_path / 'u'), '--quiet',
                            '--no-plots', '--set', 'integration.t_max_s=1']) == 0
    assert 'control section' not in capsys.readouterr().err

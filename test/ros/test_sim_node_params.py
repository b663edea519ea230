"""sim_node parameters: validation, refusal to start naming the parameter, the params file, and
run-time changes (allowed, refused mid-flight, read-only)."""
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from rclpy.parameter import Parameter

from aerobee_sim.interface import params
from aerobee_sim.interface.params import ParameterError

pytestmark = pytest.mark.ros

ROOT = Path(__file__).resolve().parents[2]
PARAMS_FILE = ROOT / 'config' / 'sim_node.yaml'


# --- pure validation ------------------------------------------------------------------------------
def test_params_validate_defaults_give_500hz_steps_published_every_5th():
    settings = params.validate({})
    assert settings.physics_dt_s == pytest.approx(0.002)
    assert settings.publish_decimation == 5
    assert settings.overrides == {}
    assert settings.scenario_path.name == 'nonrolling_1hz.yaml'


def test_params_scenario_takes_a_shipped_name_as_the_launch_file_does(tmp_path):
    """A bare name is a shipped scenario (with or without .yaml); a path that exists wins; a
    near miss is refused naming the parameter and suggesting the shipped name."""
    shipped = ROOT / 'config' / 'scenarios' / 'aerobee150a_two_stage.yaml'
    for text in ('aerobee150a_two_stage', 'aerobee150a_two_stage.yaml'):
        assert params.validate({'scenario': text}).scenario_path == shipped.resolve()
    mine = tmp_path / 'mine.yaml'
    mine.write_text(shipped.read_text())
    assert params.validate({'scenario': str(mine)}).scenario_path == mine.resolve()
    with pytest.raises(ParameterError) as info:
        params.validate({'scenario': 'aerobee150a_two_stag'})
    assert info.value.name == 'scenario'
    assert "did you mean 'aerobee150a_two_stage'" in str(info.value)
    # a path under the package's config folder, as before
    assert params.validate({'scenario': 'scenarios/aerobee150a_two_stage.yaml'}) \
        .scenario_path == shipped.resolve()
    assert params.validate({'physics_rate_hz': 50.0, 'publish_rate_hz': 50.0,
                            'imu_rate_hz': 50.0, 'odom_rate_hz': 50.0, 'air_data_rate_hz': 50.0,
                            'navsat_rate_hz': 10.0, 'clock_rate_hz': 50.0}).physics_dt_s == 0.02


@pytest.mark.parametrize('values, name', [
    ({'publish_rate_hz': 300.0}, 'publish_rate_hz'),              # 500 / 300 is not whole
    ({'publish_rate_hz': 1000.0}, 'publish_rate_hz'),             # faster than the physics
    ({'real_time_factor': -1.0}, 'real_time_factor'),
    ({'physics_rate_hz': math.nan}, 'physics_rate_hz'),
    ({'physics_rate_hz': 'fast'}, 'physics_rate_hz'),
    ({'auto_launch': 1}, 'auto_launch'),
    ({'imu_accel_bias_m_s2': [0.1, 0.2]}, 'imu_accel_bias_m_s2'),
    ({'imu_gyro_bias_rad_s': [0.0, math.inf, 0.0]}, 'imu_gyro_bias_rad_s'),
    ({'body_frame_id': ' '}, 'body_frame_id'),
    ({'body_frame_id': 'odom'}, 'body_frame_id'),
    ({'elevation_deg': math.inf}, 'elevation_deg'),
    ({'imu_noise_seed': -3}, 'imu_noise_seed'),
    ({'scenario': '/no/such/scenario.yaml'}, 'scenario'),
    ({'physics_rate': 1000.0}, 'physics_rate'),
    ({'physics_rate_hz': 49.0, 'publish_rate_hz': 49.0, 'imu_rate_hz': 49.0,
      'odom_rate_hz': 49.0, 'air_data_rate_hz': 49.0, 'navsat_rate_hz': 49.0,
      'clock_rate_hz': 49.0}, 'physics_rate_hz'),                 # below the 50 Hz floor
    ({'lockstep_control': True, 'reliable_streams': False}, 'reliable_streams'),
])
def test_params_validate_bad_value_names_the_parameter(values, name):
    with pytest.raises(ParameterError) as info:
        params.validate(values)
    assert info.value.name == name
    if name == 'physiks_rate_hz':
        assert 'did you mean physics_rate_hz?' in str(info.value)
    assert f"'{name}'" in str(info.value)


def test_params_validate_overrides_skip_nan_and_empty():
    settings = params.validate({'elevation_deg': 80.0, 'azimuth_deg': math.nan, 'frame': 'body',
                                'spin_mode': ''})
    assert settings.overrides == {'elevation_deg': 80.0, 'frame': 'body'}


@pytest.mark.parametrize('values, name', [
    ({'elevation_deg': 120.0}, 'elevation_deg'),
    ({'frame': 'sideways'}, 'frame'),
    ({'tower_length_m': -1.0}, 'tower_length_m'),
])
def test_params_build_scenario_core_rejection_names_the_parameter(values, name):
    with pytest.raises(ParameterError) as info:
        params.build_scenario(params.validate(values))
    assert info.value.name == name
    if name == 'physiks_rate_hz':
        assert 'did you mean physics_rate_hz?' in str(info.value)


def test_params_build_scenario_applies_overrides():
    scenario = params.build_scenario(params.validate({'elevation_deg': 80.0, 'frame': 'body',
                                                      'tower_length_m': 30.0}))
    assert scenario.launch.elevation_deg == 80.0
    assert scenario.launch.tower_length_m == 30.0
    assert scenario.frame == 'body'


def test_params_file_declares_every_parameter_once():
    import yaml
    data = yaml.safe_load(PARAMS_FILE.read_text())
    names = list(data['/**']['ros__parameters'])
    assert sorted(names) == sorted(params.SPEC_BY_NAME)


# --- node start-up --------------------------------------------------------------------------------
@pytest.mark.parametrize('overrides, name', [
    ({'physics_rate_hz': -5.0}, 'physics_rate_hz'),      # descriptor range, rejected by rclpy
    ({'physics_rate_hz': 500}, 'physics_rate_hz'),       # integer for a double
    ({'publish_rate_hz': 70.0}, 'publish_rate_hz'),
    ({'elevation_deg': 120.0}, 'elevation_deg'),         # refused by the core's validation
    ({'physiks_rate_hz': 500.0}, 'physiks_rate_hz'),     # misspelt: not silently ignored
])
def test_sim_node_invalid_parameter_refuses_start_naming_it(ros_context, fake_factory, overrides,
                                                            name):
    from aerobee_sim.ros.sim_node import SimNode
    with pytest.raises(ParameterError) as info:
        SimNode(simulator_factory=fake_factory(), context=ros_context,
                parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()])
    assert info.value.name == name
    if name == 'physiks_rate_hz':
        assert 'did you mean physics_rate_hz?' in str(info.value)
    if overrides == {'physics_rate_hz': -5.0}:     # the value and the range, said once
        assert str(info.value) == ("parameter 'physics_rate_hz': -5.0 is outside the allowed "
                                   'range [50.0, 100000.0]')


def test_sim_node_params_file_starts_with_defaults(ros_context, fake_factory):
    from aerobee_sim.ros.sim_node import SimNode
    node = SimNode(simulator_factory=fake_factory(), context=ros_context,
                   cli_args=['--ros-args', '--params-file', str(PARAMS_FILE)])
    try:
        # repr: NaN ("from the scenario") compares equal to itself that way.
        assert ({k: repr(v) for k, v in node.settings.values.items()}
                == {k: repr(v) for k, v in params.validate({}).values.items()})
        assert node.settings.scenario_path.name == 'nonrolling_1hz.yaml'
        descriptor = node.describe_parameter('physics_rate_hz')
        assert descriptor.floating_point_range[0].from_value == 50.0
        assert 'Hz' in descriptor.description
        assert node.describe_parameter('world_frame_id').read_only
    finally:
        node.destroy_node()


def test_sim_node_main_invalid_parameter_exits_nonzero_naming_it():
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    proc = subprocess.run(
        [sys.executable, '-m', 'aerobee_sim.ros.sim_node', '--ros-args', '-p',
         'physics_rate_hz:=-5.0'], capture_output=True, text=True, timeout=60, env=env, cwd=ROOT)
    assert proc.returncode == 2
    assert "parameter 'physics_rate_hz'" in proc.stderr


# --- run-time changes -----------------------------------------------------------------------------
def test_sim_node_runtime_changes_unsafe_mid_flight_are_refused(harness, fake_factory):
    factory = fake_factory()
    node = harness.sim_node(factory, real_time_factor=0.0)
    assert harness.spin_until(lambda: node.simulator.t_s > 0.5)
    node.paused = True
    assert node.in_flight()
    result = node.set_parameters([Parameter('elevation_deg', value=80.0)])[0]
    assert not result.successful and 'mid-flight' in result.reason
    result = node.set_parameters([Parameter('physics_rate_hz', value=1000.0)])[0]
    assert not result.successful and 'physics_rate_hz' in result.reason
    assert len(factory.made) == 1
    # Read-only and out-of-range values are refused too.
    assert not node.set_parameters([Parameter('world_frame_id', value='map')])[0].successful
    assert not node.set_parameters([Parameter('real_time_factor', value=-2.0)])[0].successful
    # Safe ones apply at once.
    assert node.set_parameters([Parameter('real_time_factor', value=0.5)])[0].successful
    assert node.stepper.config.real_time_factor == 0.5
    assert node.set_parameters([Parameter('max_spin_rad_s', value=10.0)])[0].successful
    assert node.limits.max_spin_rad_s == 10.0


def test_sim_node_runtime_scenario_change_before_launch_rebuilds(harness, fake_factory):
    factory = fake_factory()
    node = harness.sim_node(factory, auto_launch=False, real_time_factor=0.0)
    assert not node.in_flight()
    # 300 Hz physics leaves the 500 Hz IMU default off the grid: refused, naming imu_rate_hz.
    result = node.set_parameters_atomically([Parameter('physics_rate_hz', value=300.0)])
    assert not result.successful and "'imu_rate_hz'" in result.reason
    result = node.set_parameters_atomically([Parameter('elevation_deg', value=80.0),
                                             Parameter('physics_rate_hz', value=300.0),
                                             Parameter('imu_rate_hz', value=300.0)])
    assert result.successful
    assert len(factory.made) == 2
    assert factory.made[1].elevation_rad == pytest.approx(math.radians(80.0))
    assert node.simulator is factory.made[1]
    assert node.stepper.config.dt_s == pytest.approx(1.0 / 300.0)
    assert node.stepper.config.decimation == 3
    # A value the core refuses is refused, naming the parameter; nothing changes.
    result = node.set_parameters([Parameter('elevation_deg', value=95.0)])[0]
    assert not result.successful and 'elevation_deg' in result.reason
    assert len(factory.made) == 2
    result = node.set_parameters([Parameter('publish_rate_hz', value=70.0)])[0]
    assert not result.successful and 'publish_rate_hz' in result.reason


def test_sim_node_runtime_scenario_change_after_impact_is_allowed(harness, fake_factory):
    factory = fake_factory()
    node = harness.sim_node(factory, real_time_factor=0.0)
    assert harness.spin_until(lambda: node._halted, 20.0)
    assert not node.in_flight()
    assert node.set_parameters([Parameter('azimuth_deg', value=90.0)])[0].successful
    assert factory.made[-1].azimuth_rad == pytest.approx(math.pi / 2)
    assert not node._halted and node.simulator.t_s == 0.0


def test_sim_node_wait_for_subscribers_holds_until_every_stream_matched(ros_context):
    """With wait_for_subscribers 1 nothing is published and time stays at 0 until every stream
    of a tick has a matched reader; a subscriber of every stream then gets each stream's first
    sample, stamped t = 0 (nothing lost to discovery), and the node started at once, not on the
    5 s timeout."""
    import time as _time

    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from aerobee_sim.interface import topics
    from aerobee_sim.ros import qos
    from aerobee_sim.ros.sim_node import SimNode

    node = SimNode(context=ros_context, parameter_overrides=[
        Parameter('wait_for_subscribers', Parameter.Type.INTEGER, 1),
        Parameter('real_time_factor', Parameter.Type.DOUBLE, 0.0)])
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(node)
    try:
        end = _time.monotonic() + 1.0
        while _time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
        assert node.simulator.t_s == 0.0
        assert node.flight_phase() == 'waiting_for_subscribers'
        assert sum(node.published.values()) == 0
        listener = rclpy.create_node('listener', context=ros_context)
        first: dict[str, object] = {}

        def subscribe(name):
            spec = topics.BY_NAME[name]
            listener.create_subscription(spec.msg_type(), name,
                                         lambda msg: first.setdefault(name, msg),
                                         qos.subscriber_qos('sensor', 1000))
        # odom's reader first: a gate on odom alone would start here and the other streams'
        # first samples would go before their readers exist.
        subscribe(topics.ODOM_TOPIC)
        ex.add_node(listener)
        t_first = _time.monotonic()
        while _time.monotonic() < t_first + 1.0:
            ex.spin_once(timeout_sec=0.05)
        assert node.simulator.t_s == 0.0 and not first
        for name in topics.ALWAYS:
            if name != topics.ODOM_TOPIC:
                subscribe(name)
        end = _time.monotonic() + 15.0
        while len(first) < len(topics.ALWAYS) and _time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
        assert set(first) == set(topics.ALWAYS)
        assert _time.monotonic() - t_first < 5.0    # opened on the matches, not the timeout
        for name, msg in first.items():
            if hasattr(msg, 'header'):
                assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (0, 0), name
        listener.destroy_node()
    finally:
        node.destroy_node()


def test_sim_node_state_streams_reliable_by_default_best_effort_on_request(ros_context):
    """REP 2003: by default every state stream is offered reliable, so a reliable subscriber
    (RViz's default) and a best-effort one both receive it; reliable_streams:=false offers best
    effort, which only the best-effort subscriber receives. The offered QoS is read back from the
    ROS graph (what DDS discovery reports), not from our own profile table."""
    import time as _time

    import rclpy
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data

    from aerobee_sim.interface import topics
    from aerobee_sim.ros.sim_node import SimNode

    def run(reliable):
        overrides = [Parameter('real_time_factor', Parameter.Type.DOUBLE, 1.0)]
        if reliable is not None:
            overrides.append(Parameter('reliable_streams', Parameter.Type.BOOL, reliable))
        node = SimNode(context=ros_context, parameter_overrides=overrides)
        listener = rclpy.create_node('qos_listener', context=ros_context)
        got_reliable, got_best_effort = [], []
        listener.create_subscription(Odometry, topics.ODOM_TOPIC, got_reliable.append,
                                     QoSProfile(depth=10))   # reliable, like RViz
        listener.create_subscription(Odometry, topics.ODOM_TOPIC, got_best_effort.append,
                                     qos_profile_sensor_data)
        ex = SingleThreadedExecutor(context=ros_context)
        ex.add_node(node)
        ex.add_node(listener)
        try:
            end = _time.monotonic() + 2.0
            while _time.monotonic() < end:
                ex.spin_once(timeout_sec=0.02)
            offered = {info.qos_profile.reliability for name in
                       ('/odom', '/imu', '/air/mach', '/navsat/fix')
                       for info in listener.get_publishers_info_by_topic(name)}
        finally:
            listener.destroy_node()
            node.destroy_node()
        return len(got_reliable), len(got_best_effort), offered

    n_rel, n_be, offered = run(None)
    assert n_rel > 50 and n_be > 50
    assert offered == {ReliabilityPolicy.RELIABLE}
    n_rel, n_be, offered = run(False)
    assert n_rel == 0 and n_be > 50
    assert offered == {ReliabilityPolicy.BEST_EFFORT}


def test_sim_node_from_scenario_parameters_report_the_resolved_value(harness, fake_factory):
    """A parameter left at "from the scenario" (NaN / '') reports the value in use, read here
    from the scenario YAML itself; it follows a scenario change, an explicit value sticks across
    one, and setting NaN / '' again goes back to the scenario's value."""
    import yaml

    def scenario_yaml(name):
        return yaml.safe_load((ROOT / 'config' / 'scenarios' / name).read_text())

    def get(node, name):
        return node.get_parameter(name).value

    default = scenario_yaml('nonrolling_1hz.yaml')
    factory = fake_factory()
    node = harness.sim_node(factory, auto_launch=False)
    for key in ('latitude_deg', 'longitude_deg', 'height_m', 'elevation_deg', 'azimuth_deg',
                'tower_length_m'):
        assert get(node, key) == float(default['launch'][key]), key
    assert get(node, 'frame') == default['frame'] == 'non_rolling'
    assert get(node, 'spin_mode') == default['spin_mode']
    assert get(node, 'initial_spin_rad_s') == default['initial_spin_rad_s']

    other = scenario_yaml('body_0hz.yaml')
    assert node.set_parameters([Parameter('elevation_deg', value=80.0)])[0].successful
    assert node.set_parameters([Parameter('scenario', value='body_0hz.yaml')])[0].successful
    assert get(node, 'frame') == other['frame'] == 'body'
    assert get(node, 'initial_spin_rad_s') == other['initial_spin_rad_s'] == 0.0
    assert get(node, 'elevation_deg') == 80.0                     # explicit: kept
    assert factory.made[-1].elevation_rad == pytest.approx(math.radians(80.0))
    assert factory.made[-1].scenario.frame == 'body'
    assert node.set_parameters([Parameter('elevation_deg', value=math.nan)])[0].successful
    assert get(node, 'elevation_deg') == float(other['launch']['elevation_deg'])
    assert factory.made[-1].elevation_rad == pytest.approx(
        math.radians(other['launch']['elevation_deg']))
    assert node.set_parameters([Parameter('frame', value='')])[0].successful
    assert get(node, 'frame') == 'body'

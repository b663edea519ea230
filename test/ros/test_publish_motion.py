"""The motion state the core hands out where only StepperOutput.motion_streams are due gives
the messages the full snapshot gives, field by field (no DDS: publishers that keep copies)."""
import copy

from aerobee_sim.config import default_scenario_path, load_scenario
from aerobee_sim.interface import params
from aerobee_sim.ros.sim_publisher import StatePublisher, StepperOutput
from aerobee_sim.sensors.suite import SensorSuite
from aerobee_sim.simulation.outputs import Motion
from aerobee_sim.simulation.simulator import Simulator


class KeepPublisher:
    def __init__(self, topic, sent):
        self.topic, self.sent = topic, sent

    def publish(self, msg):
        self.sent.append((self.topic, copy.deepcopy(msg)))


class KeepNode:
    """Stands in for the node: each publisher keeps a copy of what it is given."""

    def __init__(self):
        self.sent = []

    def create_publisher(self, _msg_type, topic, *_args, **_kwargs):
        return KeepPublisher(topic, self.sent)


def _publisher(settings):
    spec = params.sensor_suite_spec(settings)
    node = KeepNode()
    streams = StatePublisher(node, settings, SensorSuite(spec), ('odom', 'base_link', 'imu_link'))
    streams.set_sensor_error(spec)
    return streams, node.sent


def test_motion_streams_publish_the_snapshots_messages_in_flight():
    """On the tower and in free flight, with IMU noise and biases on (the same seed on both
    sides), every message of the motion streams is the same from either state."""
    settings = params.validate({'imu_accel_noise_std_m_s2': 0.05, 'imu_gyro_noise_std_rad_s': 1e-3,
                                'imu_accel_bias_m_s2': [0.01, 0.0, -0.02], 'imu_noise_seed': 3})
    due = tuple(StepperOutput.motion_streams)
    from_motion, sent_motion = _publisher(settings)
    from_snapshot, sent_snapshot = _publisher(settings)
    sim = Simulator(load_scenario(default_scenario_path()))
    checked = []
    for k in range(1, 2001):            # 4 s at 500 Hz: the tower, then free flight
        sim.step(0.002)
        if k % 250:
            continue
        motion, snap = sim.motion(), sim.snapshot()
        assert isinstance(motion, Motion)
        from_motion.publish_state(motion, due)
        from_snapshot.publish_state(snap, due)
        checked.append(sim.phase)
    assert {'tower', 'free'} <= set(checked)
    assert len(sent_motion) == len(sent_snapshot) > 0
    assert {topic for topic, _ in sent_motion} >= {'imu', 'odom', 'pose', 'twist'}
    for (topic_m, msg_m), (topic_s, msg_s) in zip(sent_motion, sent_snapshot):
        assert topic_m == topic_s and msg_m == msg_s, topic_m


def test_the_motion_state_is_the_snapshot_where_there_is_no_flight():
    """Before the launch the state handed out is the snapshot itself."""
    sim = Simulator(load_scenario(default_scenario_path()), auto_launch=False)
    sim.step(0.002)
    assert not isinstance(sim.motion(), Motion)
    assert sim.motion().phase == sim.snapshot().phase

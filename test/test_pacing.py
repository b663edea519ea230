"""PaceGate and MatchGate, the flow-control and start-up bookkeeping of sim_node (no ROS)."""
import pytest

pytest.importorskip('rclpy')        # aerobee_sim.ros.qos imports rclpy.qos
from aerobee_sim.interface.pacing import PACE_WINDOW_TICKS, MatchGate, PaceGate  # noqa: E402
from aerobee_sim.ros.qos import SENSOR_DEPTH  # noqa: E402


def test_window_is_below_the_publishers_depth():
    assert 0 < PACE_WINDOW_TICKS < SENSOR_DEPTH


def test_gate_holds_until_enough_pacers_then_keeps_within_the_window():
    gate = PaceGate(required=2, window_s=0.5, timeout_s=5.0)
    assert not gate.allows(0.0, now_s=0.0)             # nobody yet
    gate.ack('a', 0.0, now_s=0.1)
    assert not gate.allows(0.0, now_s=0.1)             # one of two
    gate.ack('b', 0.0, now_s=0.1)
    assert gate.allows(0.5, now_s=0.2)                 # exactly the window ahead
    assert not gate.allows(0.51, now_s=0.2)
    gate.ack('a', 2.0, now_s=0.3)
    assert not gate.allows(0.51, now_s=0.3)            # b, the slowest, decides
    gate.ack('b', 1.0, now_s=0.3)
    assert gate.slowest_s() == 1.0 and gate.allows(1.5, now_s=0.3)


def test_silent_pacer_is_dropped_and_reset_restarts_the_stamps():
    gate = PaceGate(required=1, window_s=0.5, timeout_s=5.0)
    gate.ack('a', 10.0, now_s=0.0)
    gate.ack('b', 3.0, now_s=4.0)
    assert not gate.allows(4.0, now_s=4.5)             # b at 3.0 holds 4.0 back
    assert gate.allows(3.4, now_s=4.5)
    assert gate.allows(10.5, now_s=8.5) is False       # a silent 8.5 s: dropped; b holds
    assert gate.dropped == ['a'] and gate.pacers == 1
    gate.restart()
    assert gate.slowest_s() == 0.0 and gate.allows(0.5, now_s=8.6) and not gate.allows(0.6, 8.6)
    assert PaceGate(required=0, window_s=1.0).allows(1e9, now_s=0.0)   # pacing off


def test_gate_rejects_a_bad_configuration():
    with pytest.raises(ValueError):
        PaceGate(required=-1, window_s=1.0)
    with pytest.raises(ValueError):
        PaceGate(required=1, window_s=0.0)


def test_match_gate_waits_for_every_stream_then_opens():
    gate = MatchGate(n_readers=2, wait_s=5.0)
    readers = {'odom': 0, 'imu': 0, 'air/mach': 0}
    assert not gate.passes(readers, now_s=0.0)
    assert not gate.passes(readers, now_s=1000.0)        # nobody at all: no timeout runs
    readers.update(odom=2, imu=1)
    assert not gate.passes(readers, now_s=1000.0)        # odom has its readers; imu has one
    assert gate.unmatched(readers) == ['imu', 'air/mach']
    readers.update(imu=2, **{'air/mach': 3})
    assert gate.passes(readers, now_s=1000.1) and gate.open and gate.short == []
    readers.update(odom=0)
    assert gate.passes(readers, now_s=1000.2)            # once open, stays open (reset too)


def test_match_gate_opens_on_its_timeout_naming_the_streams_still_short():
    gate = MatchGate(n_readers=1, wait_s=5.0)
    readers = {'odom': 1, 'imu': 0, 'air/mach': 0}       # a subscriber of odom only
    assert not gate.passes(readers, now_s=10.0)          # the wait starts at the first match
    assert not gate.passes(readers, now_s=14.99)
    assert gate.passes(readers, now_s=15.0)
    assert gate.short == ['imu', 'air/mach']


def test_match_gate_of_zero_readers_is_open():
    assert MatchGate(0).passes({'odom': 0}, now_s=0.0)

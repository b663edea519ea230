"""recorder_node's message handling without DDS: ``results.recorder_feed.Reception`` over a
``RunRecorder`` whose bag is a fake, fed plain message-like objects, checked against what
docs/recorder.md promises (/clock steps back counted and warned about, the stop at the flight's
final event, the bodies subscribed from the run description, the pacing acknowledgements, the
/diagnostics levels and keys)."""
from __future__ import annotations

import errno
import json
import struct
from types import SimpleNamespace as NS

import pytest

from aerobee_sim.interface import health, topics
from aerobee_sim.results import recorder_feed as feed
from aerobee_sim.results.recorder import RunRecorder
from aerobee_sim.results.recorder_csv import CsvWriter
from aerobee_sim.results.run_files import RunFiles

NS_PER_S = 1_000_000_000
NAMES = ('odom', 'imu', 'air/mach', 'navsat/fix', 'pose', 'events', 'run_info', '/clock')


class FakeBag:
    """The bag writer's interface; ``full`` makes every write fail as on a full disk."""

    def __init__(self) -> None:
        self.counts: dict[str, int] = {}
        self.full = False

    def has_topic(self, topic):
        return topic in self.counts

    def add_topic(self, topic, msgtype, qos):
        self.counts[topic] = 0

    def write(self, topic, timestamp_ns, data):
        if self.full:
            raise OSError(errno.ENOSPC, 'No space left on device')
        self.counts[topic] += 1

    def flush(self):
        pass

    def set_custom_data(self, key, value):
        pass

    def close(self):
        pass

    def abort(self):
        pass


class Clock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def _cdr(stamp_ns: int) -> bytes:
    """A little-endian CDR message starting with a builtin_interfaces/Time (Header, Clock)."""
    return b'\x00\x01\x00\x00' + struct.pack('<iI', *divmod(stamp_ns, NS_PER_S)) + b'\x00' * 8


def _time(stamp_ns: int):
    sec, nanosec = divmod(stamp_ns, NS_PER_S)
    return NS(sec=sec, nanosec=nanosec)


def _odom(stamp_ns: int, up_m: float = 0.0):
    v = NS(x=0.0, y=0.0, z=0.0)
    return NS(header=NS(stamp=_time(stamp_ns)),
              pose=NS(pose=NS(position=NS(x=0.0, y=0.0, z=up_m),
                              orientation=NS(x=0.0, y=0.0, z=0.0, w=1.0))),
              twist=NS(twist=NS(linear=v, angular=v)))


def _string(text: str):
    return NS(data=text)


def _run_info(bodies) -> str:
    return json.dumps({'package': 'aerobee_sim', 'version': '1.0', 'node': '/sim_node',
                       'namespace': '/', 'parameters': {}, 'scenario': {'name': 'recovery'},
                       'separated_bodies': list(bodies)})


class Rig:
    """A Reception over a RunRecorder on fake files, with a fake wall and monotonic clock."""

    def __init__(self, tmp_path, pace: bool = False, names=NAMES) -> None:
        self.clock = Clock()
        self.bag = FakeBag()
        files = RunFiles(tmp_path, bag=self.bag, csv=CsvWriter(tmp_path / 'flight.csv'))
        self.rec = RunRecorder(tmp_path, {n: n if n.startswith('/') else '/' + n for n in names},
                               impact_grace_s=2.0, make_plots=False, files=files,
                               monotonic=self.clock, wall=lambda: 1.0e9 + self.clock.now)
        self.reception = feed.Reception(self.rec, pace=pace, monotonic=self.clock)
        self._handlers: dict = {}
        self._msg = None

    def send(self, name: str, msg=None, stamp_ns: int = 0):
        """Deliver one message of spec ``name`` (``msg`` is what deserialising returns)."""
        if name not in self._handlers:
            self._handlers[name] = self.reception.handler(name, lambda _data: self._msg,
                                                          lambda: [])
        self._msg = msg
        return self._handlers[name](0, _cdr(stamp_ns))

    def event(self, name: str, t_s: float, published=None):
        payload = {'event': name, 't_s': t_s}
        if published is not None:
            payload['published'] = published
        return self.send('events', _string(json.dumps(payload)))


def test_topic_kinds_decide_which_fields_go_where():
    assert feed.topic_kind('odom') == feed.ODOM
    assert feed.topic_kind('imu') == feed.STAMPED
    assert feed.topic_kind('air/mach') == feed.LATEST
    assert feed.topic_kind('navsat/fix') == feed.FIX
    assert feed.topic_kind('events') == feed.EVENT
    assert feed.topic_kind('run_info') == feed.RUN_INFO
    assert feed.topic_kind('payload/odom', 'payload') == feed.BODY
    assert feed.topic_kind('/clock') == feed.CLOCK
    assert feed.topic_kind('pose', stamped=True) == feed.STAMP
    assert feed.topic_kind('/tf') is None
    with pytest.raises(ValueError, match='not a flight stream'):
        feed.feed(None, feed.EVENT, 'events', _string('{}'))


def test_clock_going_backwards_is_counted_and_warned_first_at_once_then_every_5_s(tmp_path):
    rig = Rig(tmp_path)
    clock = rig.rec.clock
    assert rig.send('/clock', stamp_ns=2 * NS_PER_S) is None
    assert rig.send('/clock', stamp_ns=1000 * NS_PER_S) is None       # forward: nothing
    note = rig.send('/clock', stamp_ns=3 * NS_PER_S)                  # back by 997 s
    assert clock.backward_steps == 1
    assert clock.largest_step_back_ns == 997 * NS_PER_S
    assert note.warning.startswith('/clock went backwards by 997.000000 s')
    rig.send('/clock', stamp_ns=1000 * NS_PER_S)
    assert rig.send('/clock', stamp_ns=4 * NS_PER_S) is None          # second: within 5 s
    rig.clock.now = 5.0
    rig.send('/clock', stamp_ns=1000 * NS_PER_S)
    note = rig.send('/clock', stamp_ns=5 * NS_PER_S)
    assert note.warning == '/clock went backwards 3 times (largest step back 997.000000 s)'
    assert clock.backward_steps == 3
    assert rig.rec.recording.decode_errors == {}
    assert clock.as_dict()['single_source'] is False
    assert clock.as_dict()['largest_step_back_s'] == pytest.approx(997.0, abs=1e-9)


def test_a_second_clock_publisher_is_flagged_once_with_its_nodes(tmp_path):
    rig = Rig(tmp_path)
    clock = rig.rec.clock
    assert clock.publishers_warning(1, ['/sim_node']) is None
    warning = clock.publishers_warning(2, ['/player'])
    assert warning.startswith('/clock has 2 publishers (/player, /sim_node)')
    assert clock.publishers_warning(2, ['/player']) is None           # not a new maximum
    assert clock.publishers_warning(3).startswith('/clock has 3 publishers')
    level, message, values = rig.rec.status({})
    assert level == health.WARN and message.startswith('/clock: 3 publishers seen, 0 steps back')
    assert values['clock publishers max'] == 3 and values['clock backward steps'] == 0
    summary = rig.rec.finalize('shutdown', log_error=pytest.fail)
    assert summary['clock']['publisher_nodes'] == ['/player', '/sim_node']
    assert summary['clock']['publishers_max'] == 3 and not summary['clock']['single_source']


def test_the_recording_stops_at_the_final_event_once_every_message_arrived(tmp_path):
    rig = Rig(tmp_path)
    note = rig.event('liftoff', 0.0)
    assert note.info == 'event liftoff at t = 0.000 s'
    for k in range(3):
        rig.send('odom', _odom(k * NS_PER_S // 100))
    assert rig.rec.stop_due() is None
    # The impact counts 4 odom samples (one still in flight) and the event before it.
    assert rig.event('impact', 2.5, {'odom': 4, 'events': 1}).info == 'event impact at t = 2.500 s'
    assert rig.rec.stop_due() is None
    rig.send('odom', _odom(3 * NS_PER_S // 100))
    assert rig.rec.stop_due() == 'impact'


def test_a_recovery_flight_ends_at_the_payload_landing_not_the_vehicle_impact(tmp_path):
    rig = Rig(tmp_path)
    for name, t in (('liftoff', 0.0), ('payload_separation', 60.0), ('impact', 300.0)):
        rig.event(name, t)
    rig.clock.now = 100.0
    assert rig.rec.stop_due() is None           # the payload still descends
    rig.event('payload_impact', 900.0, {'odom': 0, 'events': 3})
    assert rig.rec.stop_due() == 'payload_impact'


def test_without_counts_a_final_event_waits_out_the_grace_time(tmp_path):
    rig = Rig(tmp_path)
    rig.event('liftoff', 0.0)
    rig.event('impact', 2.0)                    # no published counts: the vehicle has landed
    rig.clock.now = 1.99
    assert rig.rec.stop_due() is None
    rig.clock.now = 2.0
    assert rig.rec.stop_due() == 'impact'


def test_run_info_names_the_bodies_to_subscribe_once_each_and_valid_only(tmp_path):
    rig = Rig(tmp_path)
    note = rig.send('run_info', _string(_run_info(['booster', 'payload', 'booster', '', 'a/b', 3])))
    assert note.info == 'run_info: scenario recovery, /sim_node, aerobee_sim 1.0'
    assert note.bodies == ('booster', 'payload')
    assert rig.reception.add_body('payload', '/payload/odom') == 'payload/odom'
    note = rig.send('run_info', _string(_run_info(['payload', 'booster'])))
    assert note.bodies == ('booster',)          # payload/odom is recorded already
    assert rig.rec.bag_names['payload/odom'] == '/payload/odom'


def test_a_paced_recorder_acknowledges_odom_then_the_falling_bodies_stamps(tmp_path):
    rig = Rig(tmp_path, pace=True)
    rig.reception.add_body('payload', '/payload/odom')
    odom = _odom(NS_PER_S)
    assert rig.send('odom', odom).ack is odom.header.stamp
    # Before the vehicle's impact the odom stamps pace: a body's are not acknowledged.
    assert rig.send('payload/odom', _odom(2 * NS_PER_S, 50.0)) is None
    rig.event('impact', 3.0)
    body = _odom(4 * NS_PER_S, 40.0)
    assert rig.send('payload/odom', body).ack is body.header.stamp
    assert rig.send('payload/odom', _odom(4 * NS_PER_S, 40.0)) is None     # not newer
    track = rig.rec.recording.bodies['payload']
    assert track.samples == 3 and track.max_height_m == 50.0      # every sample recorded
    (tmp_path / 'u').mkdir()
    unpaced = Rig(tmp_path / 'u', pace=False)
    assert unpaced.send('odom', _odom(NS_PER_S)) is None


def test_a_bad_message_is_counted_and_warned_about_at_most_every_5_s(tmp_path):
    rig = Rig(tmp_path)
    note = rig.send('events', _string('not json'))
    assert note.warning.startswith('cannot decode a events message: ')
    assert rig.send('imu', NS(header=None)) is None           # within 5 s: counted only
    rig.clock.now = 5.0
    assert rig.send('events', _string('[1]')).warning.startswith('cannot decode a events')
    assert rig.rec.recording.decode_errors == {'events': 2, 'imu': 1}
    assert rig.rec.recording.streams['events'].received == 2     # in the bag all the same
    assert rig.bag.counts['/events'] == 2


def test_stamped_only_streams_are_gap_checked_from_the_raw_stamp(tmp_path):
    rig = Rig(tmp_path)
    for k in (0, 1, 2, 5):                       # 10 ms steps, then a gap of two samples
        assert rig.send('pose', object(), stamp_ns=k * 10_000_000) is None
    state = rig.rec.recording.streams['pose']
    assert state.received == 4 and state.gaps == 1 and state.missing_estimate == 2


def test_nothing_is_recorded_after_finalize(tmp_path):
    rig = Rig(tmp_path)
    rig.send('odom', _odom(0))
    rig.rec.finalize('shutdown', log_error=pytest.fail)
    assert rig.send('odom', _odom(NS_PER_S // 100)) is None
    assert rig.rec.recording.streams['odom'].received == 1
    assert rig.rec.progress() is None


def test_diagnostics_levels_and_keys(tmp_path):
    rig = Rig(tmp_path)
    level, message, values = rig.rec.status({'odom': 1})
    assert (level, message) == (health.OK, 'recording')
    for name in NAMES:
        fq = name if name.startswith('/') else '/' + name
        for key in ('received', 'dropped', 'publishers matched'):
            assert f'{fq} {key}' in values
    assert values['/odom publishers matched'] == 1 and values['/imu publishers matched'] == 0
    for key in ('run_dir', 'messages_received', 'messages_dropped', 'bytes_written', 'bag_bytes',
                'csv_bytes', 'csv_rows', 'dropped_from', 'clock publishers max',
                'clock backward steps'):
        assert key in values
    assert values['dropped_from'] == 'stamp gaps'
    rig.send('odom', _odom(0))
    rig.send('odom', _odom(NS_PER_S // 100))                # the 10 ms step
    rig.send('odom', _odom(4 * NS_PER_S // 100))            # two samples missing in the gap
    level, message, values = rig.rec.status({})
    assert (level, message) == (health.WARN, '2 messages dropped')
    assert values['messages_received'] == 3 and values['/odom dropped'] == 2
    rig.event('impact', 0.04, {'odom': 3, 'events': 0})
    level, message, values = rig.rec.status({})
    assert (level, message, values['dropped_from']) == (health.OK, 'recording', 'published counts')
    rig.bag.full = True
    rig.send('odom', _odom(5 * NS_PER_S // 100))
    level, message, _ = rig.rec.status({})
    assert level == health.ERROR and message == 'ENOSPC writing the bag: No space left on device'
    assert rig.rec.stop_due() == 'write_error'


def test_finished_after_finalize_and_progress_line_while_recording(tmp_path):
    rig = Rig(tmp_path)
    rig.event('liftoff', 0.0)
    rig.send('odom', _odom(0, 1500.0))
    rig.rec.recording.finish()
    line = rig.rec.progress()
    assert line.startswith('progress: t =    0.00 s  tower') and 'height   1.500 km' in line
    rig.rec.finalize('shutdown', log_error=pytest.fail)
    assert rig.rec.status({})[:2] == (health.OK, 'finished')
    assert topics.ODOM_TOPIC in rig.rec.summary['topics']

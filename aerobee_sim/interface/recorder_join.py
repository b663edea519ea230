"""The recorder's reception side without ROS: per-topic bookkeeping and the CSV row join.

``StreamState`` counts one topic's messages and checks its stamps (gaps, out of order).
``RowJoiner`` builds one CSV row per ``odom`` sample (aerobee_sim.results.recorder_csv lists the
columns): the odom pose and twist, the same state back in the core frames
(``aerobee_sim.interface.conversions``), the latest sample at or before the odom stamp of each stamped
stream (IMU, static pressure, temperature, dynamic pressure: each may run at its own rate and
arrive before or after its odom) with the stamps of the IMU and air-data samples used, and the
latest value of each unstamped Float64 stream (sim_node publishes odom last at an instant). A row
waits for its stamped partners for up to ``ROW_WAIT`` (50) odom samples, then is written with
what it has, counted as join mismatches. recorder_node (aerobee_sim.ros.recorder_node) feeds it
decoded values and gives it the function that writes a row.

The recorder's side of the graph, also without ROS: ``ClockWatch`` (/clock's sources and steps
back) and ``ReaderMatches`` (per topic the publishers its reader matched, the best-effort
adaptation of ``stream_reliability`` 'auto', and the readers-matched gate of a pacing recorder's
first acknowledgement). recorder_node feeds them the DDS statuses and logs what they return.
"""
from __future__ import annotations

import math
import struct
import time
from collections import OrderedDict
from typing import Callable, Mapping, Sequence

from aerobee_sim.interface import conversions, topics
from aerobee_sim.interface.conversions import core_kinematics_from_ros
from aerobee_sim.interface.pacing import MATCH_WAIT_S
from aerobee_sim.simulation.realtime import Throttle

__all__ = ['StreamState', 'RowJoiner', 'ClockWatch', 'ReaderMatches', 'raw_stamp_ns', 'JOINED_STAMPED',
           'JOINED_LATEST', 'NS_PER_S', 'ROW_WAIT']

NS_PER_S = 1_000_000_000
#: Stamped streams joined into the CSV row of the odom sample with the same stamp.
JOINED_STAMPED = (topics.IMU_TOPIC, topics.STATIC_PRESSURE_TOPIC, topics.TEMPERATURE_TOPIC,
                  topics.DYNAMIC_PRESSURE_TOPIC)
#: Unstamped Float64 streams: the latest value before the odom sample belongs to its row.
JOINED_LATEST = (topics.DENSITY_TOPIC, topics.SPEED_OF_SOUND_TOPIC, topics.MACH_TOPIC,
                 topics.ALPHA_TOTAL_TOPIC, topics.PHI_AERO_TOPIC)
_JOINED_WIDTH = {topics.IMU_TOPIC: 6, topics.STATIC_PRESSURE_TOPIC: 1, topics.TEMPERATURE_TOPIC: 1,
                 topics.DYNAMIC_PRESSURE_TOPIC: 1}
_JOIN_BUFFER = 4096      # samples kept per stamped stream while rows wait for them
#: The air-data stream whose stamp is the row's ``air_data_t_s`` (all air/* share their instants).
_AIR_STAMP_TOPIC = topics.DYNAMIC_PRESSURE_TOPIC
# Odom rows kept waiting for late stamped samples before writing with gaps: the pacing window
# (aerobee_sim.interface.pacing, 50 ticks), since reliable repairs can arrive that late on a busy machine.
ROW_WAIT = 50
GAPS_LISTED = 20       # gaps listed per topic in summary.json (all are counted)
_GAP_FACTOR = 1.5      # a stamp step above 1.5 nominal periods is a gap


class ClockWatch:
    """/clock's health as one recorder sees it: how many publishers it had at most (one source
    is the rule: two make sim time jump between them) and how often, and how far, time went
    backwards from one message to the next."""

    __slots__ = ('publishers_max', 'publisher_nodes', 'backward_steps', 'largest_step_back_ns',
                 'last_ns')

    def __init__(self) -> None:
        self.publishers_max = 0
        self.publisher_nodes: set[str] = set()
        self.backward_steps = 0
        self.largest_step_back_ns = 0
        self.last_ns: int | None = None

    def publishers(self, count: int, nodes=()) -> bool:
        """Note a publisher count (and the nodes behind it); True when it is a new maximum above
        one (a second source: worth a warning)."""
        self.publisher_nodes.update(nodes)
        if count <= self.publishers_max:
            return False
        self.publishers_max = count
        return count > 1

    def tick(self, clock_ns: int) -> bool:
        """One /clock message; True when its time is before the previous message's."""
        last, self.last_ns = self.last_ns, clock_ns
        if last is None or clock_ns >= last:
            return False
        self.backward_steps += 1
        self.largest_step_back_ns = max(self.largest_step_back_ns, last - clock_ns)
        return True

    def publishers_warning(self, count: int, nodes=()) -> str | None:
        """``publishers``, and the warning of a new maximum above one (None otherwise)."""
        if not self.publishers(count, nodes):
            return None
        return (f'/clock has {self.publishers_max} publishers '
                f"({', '.join(sorted(self.publisher_nodes)) or 'nodes not known yet'}): "
                'sim time from more than one source jumps between them (flagged in '
                'summary.json clock)')

    def tick_warning(self, clock_ns: int) -> str | None:
        """``tick``, and the warning of a step back (None otherwise); the caller throttles the
        later ones (docs/recorder.md: the first at once, the others at most every 5 s)."""
        if not self.tick(clock_ns):
            return None
        back = self.largest_step_back_ns / NS_PER_S
        if self.backward_steps == 1:
            return (f'/clock went backwards by {back:.6f} s: more than one source of sim time? '
                    '(counted in summary.json clock)')
        return (f'/clock went backwards {self.backward_steps} times (largest step back '
                f'{back:.6f} s)')

    def as_dict(self) -> dict:
        """The summary's ``clock`` entry (docs/recorder.md)."""
        return {'publishers_max': self.publishers_max,
                'publisher_nodes': sorted(self.publisher_nodes),
                'backward_steps': self.backward_steps,
                'largest_step_back_s': self.largest_step_back_ns / NS_PER_S,
                'single_source': self.publishers_max <= 1 and self.backward_steps == 0}


class ReaderMatches:
    """The recorder's readers as their DDS statuses report them, and the decisions on them.

    * ``matched``: per topic, the publishers its reader is matched with now (the reader's own
      status: a volatile reliable reader takes a writer's samples only from its match on);
    * ``stream_reliability`` 'auto': a state stream or /clock whose reliable reader meets a
      best-effort writer before it has matched or received anything is subscribed again best
      effort (``take_resubscribe``, as ``ros2 bag record`` adapts); beside a reliable writer being
      recorded it is only warned about. 'reliable': warned about; 'best_effort': asked from the
      start on the state streams;
    * ``readers_matched``: a pacing recorder's first acknowledgement (which lets sim_node start)
      waits until every reader has matched as many writers as the graph shows on its topic, and
      for the run description where one is published; at most ``wait_s`` after the odom reader
      matched (``short``: the topics left unmatched then).

    Parameters
    ----------
    stream_reliability : str
        The parameter: 'auto', 'reliable' or 'best_effort'.
    specs, bag_names : mapping
        Spec name -> TopicSpec / fully qualified name of every topic recorded (shared with the
        recorder, which adds the bodies).
    """

    def __init__(self, stream_reliability: str, specs: Mapping[str, topics.TopicSpec],
                 bag_names: Mapping[str, str], wait_s: float = MATCH_WAIT_S,
                 monotonic: Callable[[], float] = time.monotonic) -> None:
        self.stream_reliability = stream_reliability
        self.specs, self.bag_names = specs, bag_names
        self.wait_s = wait_s
        self._monotonic = monotonic
        self.matched: dict[str, int] = {}
        #: spec names whose reliable reader met a best-effort writer ('auto': subscribed again).
        self.best_effort_streams: set[str] = set()
        self.to_resubscribe: set[str] = set()
        self.ready = False
        self.short: list[str] = []
        self._odom_matched_at: float | None = None
        self._tokens: dict[str, object] = {}
        # One line per kind of warning every 10 s (a graph keeps reporting the same mismatch).
        self._throttle = Throttle(10.0, monotonic)

    def best_effort(self, name: str) -> bool:
        """Whether the subscription of ``name`` is best effort: asked for or adapted to."""
        return name in self.best_effort_streams or (
            self.stream_reliability == 'best_effort' and self.specs[name].qos == 'sensor')

    def reliability(self, names) -> dict[str, str]:
        """Spec name -> the reliability its subscription has now, for ``names``."""
        return {name: 'best_effort' if self.best_effort(name) else 'reliable' for name in names}

    def subscribed(self, name: str) -> object:
        """A new subscription of ``name``: its token (a status still queued for the one it
        replaced carries the old token and is ignored)."""
        token = self._tokens[name] = object()
        return token

    def current(self, name: str, token: object) -> bool:
        """Whether ``token`` is that of the subscription of ``name`` now."""
        return self._tokens.get(name) is token

    def on_matched(self, name: str, count: int) -> bool:
        """A matched status: ``count`` publishers now; True at the reader's first match."""
        first = name not in self.matched and count > 0
        self.matched[name] = count
        return first

    def on_incompatible(self, name: str, received: int) -> str | None:
        """An incompatible-QoS status, ``received`` messages recorded so far: the warning to log,
        or None (to subscribe again best effort, or the same warning within 10 s)."""
        where = self.bag_names.get(name, name)
        if (self.stream_reliability == 'auto' and self.specs[name].qos in ('sensor', 'clock')
                and name not in self.best_effort_streams):
            if self.matched.get(name, 0) == 0 and received == 0:
                self.to_resubscribe.add(name)
                return None
            # A reliable writer is being recorded: a second, best-effort one is not worth
            # re-subscribing the stream (and losing what is in flight) for.
            if self._throttle.allow('beside') is None:
                return None
            return (f'{where}: a best-effort publisher appeared beside the reliable one this '
                    'stream records; it is not recorded')
        if self._throttle.allow('incompatible') is None:
            return None
        return (f'{where}: a publisher offers a QoS this subscription cannot match (best '
                'effort?); nothing of it is recorded. Start the recorder with -p '
                'stream_reliability:=auto (or best_effort) for a sim_node with '
                'reliable_streams:=false')

    def take_resubscribe(self) -> list[str]:
        """The streams to subscribe again best effort now (sorted), marked so."""
        names = sorted(self.to_resubscribe)
        self.to_resubscribe.clear()
        for name in names:
            self.matched.pop(name, None)
            self.best_effort_streams.add(name)
        return names

    def readers_matched(self, graph_counts: Callable[[], Mapping[str, int]],
                        run_info_known: bool) -> bool:
        """Whether a pacing recorder may acknowledge (class doc), given the graph's publisher
        count of each subscribed topic (asked only once the odom reader matched) and whether the
        run description has arrived."""
        if self.ready:
            return True
        if self.matched.get(topics.ODOM_TOPIC, 0) < 1:
            return False
        now = self._monotonic()
        if self._odom_matched_at is None:
            self._odom_matched_at = now
        waiting = now - self._odom_matched_at < self.wait_s
        counts = graph_counts()
        # The run description names the separated bodies, whose odom must be subscribed (and
        # matched, below) before the flight starts: wait for it where sim_node publishes one.
        if (not run_info_known and counts.get(topics.RUN_INFO_TOPIC, 0) > 0 and waiting):
            return False
        # run_info is latched (a late match still gets it); /clock and /tf are optional.
        unmatched = [self.bag_names[name] for name, n in counts.items()
                     if self.matched.get(name, 0) < max(n, 0 if name in topics.OPTIONAL
                                                       or name == topics.RUN_INFO_TOPIC else 1)]
        if unmatched and waiting:
            return False
        # An incompatible QoS (already warned) never matches: pace what does match.
        self.ready, self.short = True, unmatched
        return True


class StreamState:
    """Per-topic reception bookkeeping: counts, stamp gaps, out-of-order stamps."""

    __slots__ = ('received', 'last_stamp_ns', 'min_step_ns', 'gaps', 'missing_estimate',
                 'gap_list', 'out_of_order', 'first_stamp_ns')

    def __init__(self) -> None:
        self.received = 0
        self.last_stamp_ns: int | None = None
        self.first_stamp_ns: int | None = None
        self.min_step_ns: int | None = None
        self.gaps = 0
        self.missing_estimate = 0
        self.gap_list: list[dict] = []
        self.out_of_order = 0

    def stamp(self, stamp_ns: int, nominal_step_ns: int | None) -> None:
        """Check the stamp step against the nominal (or the smallest seen) publish period."""
        last = self.last_stamp_ns
        self.last_stamp_ns = stamp_ns
        if last is None:
            self.first_stamp_ns = stamp_ns
            return
        step = stamp_ns - last
        if step <= 0:
            self.out_of_order += 1  # also after a reset of the sim (stamps restart at 0)
            return
        if nominal_step_ns is None:
            if self.min_step_ns is None or step < self.min_step_ns:
                self.min_step_ns = step
            nominal_step_ns = self.min_step_ns
        if step > _GAP_FACTOR * nominal_step_ns:
            self.gaps += 1
            self.missing_estimate += round(step / nominal_step_ns) - 1
            if len(self.gap_list) < GAPS_LISTED:
                self.gap_list.append({'after_t_s': last / NS_PER_S,
                                      'before_t_s': stamp_ns / NS_PER_S})


def raw_stamp_ns(data: bytes) -> int:
    """header.stamp of a CDR message whose first field is a std_msgs/Header, without decoding it.

    CDR (OMG DDS-XTypes 1.3, 7.4.3.4): a 4-byte encapsulation header, then the Header's
    builtin_interfaces/Time (int32 sec, uint32 nanosec) at offset 4, little endian for CDR_LE.
    """
    sec, nanosec = struct.unpack_from('<iI' if data[1] == 1 else '>iI', data, 4)
    return sec * NS_PER_S + nanosec


def stamp_ns(header) -> int:
    """Nanoseconds of a std_msgs/Header's stamp (``conversions.stamp_ns``)."""
    return conversions.stamp_ns(header.stamp)


class RowJoiner:
    """Joins the streams of each instant into one CSV row (see the module docstring).

    Each stream may run at its own rate (``air_data_rate_hz`` 10 Hz beside a 100 Hz odom): a row
    holds, for each stamped stream, its **latest sample at or before** the odom stamp, and the
    stamp of the IMU and air-data samples it holds (``imu_t_s``, ``air_data_t_s``: equal to
    ``t_s`` when fresh, earlier when the stream is slower). A row waits until each stamped stream
    has shown a sample at or after its stamp (per topic the samples of one writer arrive in
    order, so nothing earlier is still to come), or for ``ROW_WAIT`` odom samples at most.

    The unstamped Float64 streams (density, Mach...) are taken at the odom's arrival: the latest
    value received before it, held between air-data instants. At a row whose air data are fresh
    (``air_data_t_s == t_s``) a Float64 stream that sent nothing since the previous odom has its
    value still in flight: its cell is left empty rather than show the previous instant beside
    the fresh pressures, and counted.

    ``join_mismatch`` counts per topic the rows written without a sample of it (empty cells: none
    yet, or given up on after ``ROW_WAIT``), given up on before their sample was known to be the
    latest, or (Float64) with two values since the previous odom (one never reached a row).

    Parameters
    ----------
    write_row : callable
        Called with each complete (or given-up-on) row, in odom order.
    """

    def __init__(self, write_row: Callable[[list], None]) -> None:
        self._write_row = write_row
        #: per stamped stream: {stamp: values}, ascending; the latest at or before the oldest
        #: waiting row is kept
        self._joined: dict[str, OrderedDict[int, tuple]] = {t: OrderedDict()
                                                            for t in JOINED_STAMPED}
        #: per stamped stream: the largest stamp seen (None before any)
        self._seen: dict[str, int | None] = {t: None for t in JOINED_STAMPED}
        self._latest: dict[str, float | None] = {t: None for t in JOINED_LATEST}
        self._fresh: dict[str, int] = {t: 0 for t in JOINED_LATEST}
        #: Per topic: rows written without its sample of the instant (class doc).
        self.join_mismatch: dict[str, int] = {t: 0 for t in JOINED_STAMPED + JOINED_LATEST}
        #: stamp -> (row without the joined values, Float64 values, their fresh counts)
        self._pending_rows: OrderedDict[int, tuple[list, list, list]] = OrderedDict()
        self._last_odom_ns: int | None = None

    def stamped(self, name: str, stamp_ns: int, values: tuple) -> None:
        """A sample of a stamped stream (JOINED_STAMPED) with its values in CSV column order."""
        seen = self._seen[name]
        if seen is not None and stamp_ns < seen:
            # The sim was reset (stamps restart): the rows of before take what they have.
            self.emit(everything=True)
            self._joined[name].clear()
        buffer = self._joined[name]
        buffer[stamp_ns] = values
        self._seen[name] = stamp_ns if seen is None else max(seen, stamp_ns)
        if len(buffer) > _JOIN_BUFFER:
            buffer.popitem(last=False)
        self.emit()

    def latest(self, name: str, value: float) -> None:
        """A value of an unstamped stream (JOINED_LATEST): it belongs to the next odom row."""
        self._latest[name] = value
        self._fresh[name] += 1

    def odom(self, stamp_ns: int, pos: Sequence[float], quat: Sequence[float],
             vel: Sequence[float], omega: Sequence[float]) -> None:
        """An odom sample (ENU pose, FLU twist): starts the row of its instant."""
        core = core_kinematics_from_ros(pos, quat, vel, omega)
        roll, pitch, yaw = core.euler_rad
        row: list[float | None] = [stamp_ns / NS_PER_S, *pos, *quat, *vel, *omega,
                                   *core.position_ned_m,
                                   math.degrees(roll), math.degrees(pitch), math.degrees(yaw),
                                   *core.v_body_m_s, *core.omega_body_rad_s]
        latest = [self._latest[name] for name in JOINED_LATEST]
        fresh = [self._fresh[name] for name in JOINED_LATEST]
        for name in JOINED_LATEST:
            self._fresh[name] = 0
        if self._last_odom_ns is not None and stamp_ns <= self._last_odom_ns:
            self.emit(everything=True)   # the sim was reset: stamps restart
        self._last_odom_ns = stamp_ns
        self._pending_rows[stamp_ns] = (row, latest, fresh)
        self.emit()

    def _complete(self, stamp_ns: int) -> bool:
        return all(seen is not None and seen >= stamp_ns for seen in self._seen.values())

    def _sample_at(self, name: str, stamp_ns: int) -> tuple[int, tuple] | None:
        """(stamp, values) of the latest buffered sample of ``name`` at or before ``stamp_ns``;
        the older ones are dropped (no later row needs them)."""
        buffer = self._joined[name]
        best = None
        for stamp in buffer:
            if stamp > stamp_ns:
                break
            best = stamp
        if best is None:
            return None
        while next(iter(buffer)) < best:
            buffer.popitem(last=False)
        return best, buffer[best]

    def emit(self, everything: bool = False) -> None:
        """Write the complete rows at the front of the queue, and any row too old to wait for
        (``everything``: all of them, at the end)."""
        pending = self._pending_rows
        while pending:
            stamp = next(iter(pending))
            complete = self._complete(stamp)
            if not complete and not everything and len(pending) <= ROW_WAIT:
                return
            base, latest, fresh = pending.pop(stamp)
            row = base
            stamps: dict[str, int | None] = {}
            for name in JOINED_STAMPED:
                found = self._sample_at(name, stamp)
                seen = self._seen[name]
                if found is None:
                    self.join_mismatch[name] += 1
                    stamps[name] = None
                    row.extend([None] * _JOINED_WIDTH[name])
                    continue
                if not everything and (seen is None or seen < stamp):
                    self.join_mismatch[name] += 1   # given up on: a later sample may be lost
                stamps[name] = found[0]
                row.extend(found[1])
            air_fresh = stamps[_AIR_STAMP_TOPIC] == stamp
            for name, value, count in zip(JOINED_LATEST, latest, fresh):
                if value is None or count > 1 or (air_fresh and count == 0):
                    self.join_mismatch[name] += 1
                    if air_fresh and count == 0:
                        value = None       # this instant's value is still in flight
                row.append(value)
            for name in (topics.IMU_TOPIC, _AIR_STAMP_TOPIC):
                row.append(None if stamps[name] is None else stamps[name] / NS_PER_S)
            self._write_row(row)

"""One recording's flight side, shared by the live recorder and ``summarize``: one code path.

:class:`Recording` is fed the decoded messages of a run in the order they arrived, by
recorder_node (from DDS) or by :func:`aerobee_sim.results.rebuild.rebuild` (from a bag), and
holds what summary.json and the plots are made of:

* the CSV rows (:class:`aerobee_sim.interface.recorder_join.RowJoiner`, handed to ``write_row``), the
  running flight statistics (:class:`~aerobee_sim.results.recorder_csv.FlightStats`) and each
  event's state (:class:`~aerobee_sim.results.recorder_summary.EventStates`: none before the
  first sample);
* per-topic reception (:class:`~aerobee_sim.interface.recorder_join.StreamState`) and decode errors;
* each separated body's ``<body>/odom`` samples
  (:class:`~aerobee_sim.results.recorder_summary.BodyTrack`) and which event ends the flight
  (:meth:`Recording.is_final`);
* the GNSS altitudes (``navsat/fix``) for the plots' geodetic altitude;
* sim_node's run description (``run_info``, :mod:`aerobee_sim.results.run_info`).

:meth:`Recording.summary` builds summary.json (the keys both writers share; each adds its own),
:meth:`Recording.plot` the figures (:func:`aerobee_sim.results.plots.plot_flight`), and
:func:`write_summary` writes the file atomically. No rclpy.
"""
from __future__ import annotations

import json
import math
from bisect import bisect_left
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

from aerobee_sim.results.json_safe import finite_or_none
from aerobee_sim.results.recorder_csv import COLUMN_NAMES, FlightStats, plot_columns, read_csv
from aerobee_sim.results.recorder_summary import (BodyTrack, EventStates, flight_figures,
                                                  separated_figures)
from aerobee_sim.results.run_info import decode_run_info
from aerobee_sim.interface import topics
from aerobee_sim.interface.recorder_join import NS_PER_S, RowJoiner, StreamState

__all__ = ['Recording', 'write_summary', 'fix_altitude_at', 'NO_FIX']

#: sensor_msgs/NavSatStatus STATUS_NO_FIX: such a fix carries no position.
NO_FIX = -1


def fix_altitude_at(times_s: Sequence[float], fix_times_s: Sequence[float],
                    fix_altitudes_m: Sequence[float]) -> list[float]:
    """GNSS altitudes linearly interpolated at ``times_s``; NaN outside the span of the fixes
    (no extrapolation) and NaN everywhere without fixes. ``fix_times_s`` ascending."""
    out = []
    n = len(fix_times_s)
    for t in times_s:
        i = bisect_left(fix_times_s, t)
        if n == 0 or t != t or (i == n) or (i == 0 and t < fix_times_s[0]):
            out.append(math.nan)
        elif fix_times_s[i] == t or i == 0:
            out.append(float(fix_altitudes_m[i]))
        else:
            t0, t1 = fix_times_s[i - 1], fix_times_s[i]
            a0, a1 = fix_altitudes_m[i - 1], fix_altitudes_m[i]
            out.append(a0 + (a1 - a0) * (t - t0) / (t1 - t0))
    return out


class Recording:
    """The flight side of one recording (module doc).

    Parameters
    ----------
    write_row : callable
        Receives every CSV row (``COLUMN_NAMES`` order), in odom order.
    names : sequence of str
        The topic spec names recorded (``topics.RECORDED`` names), for the per-topic counts.
    nominal_step_ns : int, optional
        The publish period for gap detection; None = learn it from the stamps.
    """

    def __init__(self, write_row: Callable[[list], None], names: Sequence[str],
                 nominal_step_ns: int | None = None) -> None:
        self._write = write_row
        self.nominal_step_ns = nominal_step_ns
        self.stats = FlightStats()
        self.states = EventStates()
        self.joiner = RowJoiner(self._row)
        self.streams: dict[str, StreamState] = {name: StreamState() for name in names}
        self.decode_errors: dict[str, int] = {}
        self.events: list[dict] = []
        #: (t_s, ellipsoidal altitude [m]) of every navsat fix with a position.
        self.fixes: list[tuple[float, float]] = []
        #: sim_node's run description, the last one received (None before any).
        self.run_info: dict | None = None
        #: body -> its ``<body>/odom`` samples (bodies with a stream: ``add_body``).
        self.bodies: dict[str, BodyTrack] = {}
        self.finished = False

    def add_stream(self, name: str) -> None:
        """Count a topic recorded from now on (a body's odom, subscribed once the run
        description names it); nothing if it is counted already."""
        self.streams.setdefault(name, StreamState())

    def add_body(self, body: str) -> str:
        """Record ``<body>/odom`` (its stream and its track); returns the topic's spec name."""
        name = topics.body_odom_topic(body)
        self.add_stream(name)
        self.bodies.setdefault(body, BodyTrack())
        return name

    # --- feeding ------------------------------------------------------------------------------
    def _row(self, row: list) -> None:
        self._write(row)
        self.stats.update(row)
        self.states.row(row)

    def received(self, name: str) -> StreamState:
        """Count one message of ``name``; returns its StreamState."""
        state = self.streams[name]
        state.received += 1
        return state

    def stamp(self, name: str, stamp_ns: int) -> None:
        """The header stamp of a message of ``name`` (gap and order checks)."""
        self.streams[name].stamp(stamp_ns, self.nominal_step_ns)

    def decode_error(self, name: str) -> None:
        self.decode_errors[name] = self.decode_errors.get(name, 0) + 1

    def odom(self, stamp_ns: int, pos: Sequence[float], quat: Sequence[float],
             vel: Sequence[float], omega: Sequence[float]) -> None:
        """An odom sample (ENU pose, FLU twist): starts its CSV row."""
        self.stamp(topics.ODOM_TOPIC, stamp_ns)
        self.joiner.odom(stamp_ns, pos, quat, vel, omega)

    def body_odom(self, body: str, stamp_ns: int, pos: Sequence[float],
                  vel: Sequence[float]) -> None:
        """A sample of a separated body (``<body>/odom``: ENU position, twist linear velocity);
        counted on its stream (which ``add_body`` made) and its track. No CSV row: the CSV is the
        flight of ``odom``."""
        self.stamp(topics.body_odom_topic(body), stamp_ns)
        self.bodies[body].sample(stamp_ns / NS_PER_S, pos, vel)

    # --- the end of the flight ----------------------------------------------------------------
    def is_final(self, record: Mapping) -> bool:
        """Whether an event record ends the flight: the one that carries sim_node's published
        counts (the last landing, or ``error``); from a publisher without counts, ``error``, or a
        landing (``impact``, ``<body>_impact``) once the vehicle (``impact``) and every body that
        separated (``<body>_separation``) have landed. Call after :meth:`event` recorded it."""
        name = record.get('event')
        if isinstance((record.get('published_by_sim') or {}).get(topics.EVENT_KEY_PUBLISHED),
                      dict) or name == 'error':
            return True
        if not (name == 'impact' or (isinstance(name, str) and name.endswith('_impact'))):
            return False
        return self.all_landed()

    def all_landed(self) -> bool:
        """The vehicle's ``impact`` and the ``<body>_impact`` of each body whose
        ``<body>_separation`` came are among the events."""
        names = {e['event'] for e in self.events}
        if 'impact' not in names:
            return False
        separated = [n[:-len('_separation')] for n in names
                     if isinstance(n, str) and n.endswith('_separation')]
        return all(f'{body}_impact' in names for body in separated)

    def falling(self) -> list[str]:
        """The bodies separated and not landed yet (their events), in separation order."""
        names = [e['event'] for e in self.events]
        return [n[:-len('_separation')] for n in names
                if isinstance(n, str) and n.endswith('_separation')
                and f"{n[:-len('_separation')]}_impact" not in names]

    def stamped(self, name: str, stamp_ns: int, values: tuple) -> None:
        """A sample of a stamped joined stream (IMU, pressures, temperature)."""
        self.stamp(name, stamp_ns)
        self.joiner.stamped(name, stamp_ns, values)

    def latest(self, name: str, value: float) -> None:
        """A value of an unstamped joined stream (density, Mach...)."""
        self.joiner.latest(name, value)

    def fix(self, stamp_ns: int, status: int, altitude_m: float) -> None:
        """A navsat fix: its stamp checked, its altitude kept when it has a position."""
        self.stamp(topics.NAVSAT_TOPIC, stamp_ns)
        if status != NO_FIX and math.isfinite(altitude_m):
            self.fixes.append((stamp_ns / NS_PER_S, float(altitude_m)))

    def event(self, text: str, received_wall_time: float | None = None) -> dict:
        """An events message (sim_node's JSON); returns its record.

        Raises
        ------
        ValueError
            If the text is not a JSON object with an "event" key.
        """
        payload = json.loads(text)
        if not isinstance(payload, dict) or topics.EVENT_KEY_EVENT not in payload:
            raise ValueError(f'event message is not a JSON object with an "event" key: '
                             f'{text[:80]!r}')
        record: dict[str, Any] = {'event': payload[topics.EVENT_KEY_EVENT],
                                  't_s': float(payload.get(topics.EVENT_KEY_T_S, math.nan))}
        if received_wall_time is not None:
            record['received_wall_time'] = received_wall_time
        record['published_by_sim'] = payload
        record['state'] = None
        self.events.append(record)
        self.states.event(record)
        return record

    def run_info_text(self, text: str) -> dict:
        """A ``run_info`` message; returns the description (ValueError if malformed)."""
        self.run_info = decode_run_info(text)
        return self.run_info

    def finish(self) -> None:
        """The end of the messages: the rows still waiting written, the events' states settled;
        idempotent."""
        if self.finished:
            return
        self.finished = True
        self.joiner.emit(everything=True)
        self.states.finish()

    # --- results ------------------------------------------------------------------------------
    @property
    def scenario_name(self) -> str | None:
        """The scenario's name from the run description (None without one)."""
        scenario = (self.run_info or {}).get('scenario')
        name = scenario.get('name') if isinstance(scenario, dict) else None
        return name if isinstance(name, str) and name else None

    def phase(self) -> str:
        """The flight phase the events so far imply: waiting, tower, boost, coast, descent,
        impact (or error)."""
        after = {'liftoff': 'tower', 'tower_clear': 'boost', 'burnout': 'coast',
                 'apogee': 'descent', 'impact': 'impact', 'error': 'error'}
        phase = 'waiting'
        for event in self.events:
            phase = after.get(event['event'], phase)
        if phase == 'impact' and self.falling():
            # the vehicle is down, a body still descends (the payload under its canopies)
            phase = f'{self.falling()[-1]} descent'
        return phase

    def stream_report(self, name: str) -> dict:
        """The per-topic figures both summaries have: gaps, order, first/last stamp, errors."""
        state = self.streams[name]
        return {
            'gaps': state.gaps, 'missing_in_gaps': state.missing_estimate,
            'gap_list': state.gap_list, 'out_of_order_stamps': state.out_of_order,
            'first_stamp_s': None if state.first_stamp_ns is None else state.first_stamp_ns / NS_PER_S,
            'last_stamp_s': None if state.last_stamp_ns is None else state.last_stamp_ns / NS_PER_S,
            'decode_errors': self.decode_errors.get(name, 0)}

    def plot(self, csv_path: Path, out_dir: Path, title: str) -> list[Path]:
        """The figures of the flight from its CSV (``plot_flight``), the altitude the GNSS
        fixes' (interpolated at the rows' stamps), the events marked."""
        from aerobee_sim.results.plots import plot_flight  # noqa: PLC0415 - matplotlib on demand
        columns = read_csv(csv_path)
        fixes = sorted(self.fixes)
        altitude = fix_altitude_at(columns['t_s'], [f[0] for f in fixes], [f[1] for f in fixes])
        return plot_flight(plot_columns(columns, altitude_m=altitude), out_dir, title,
                           events=[(e['event'], e['t_s']) for e in self.events
                                   if math.isfinite(e['t_s'])])

    def summary(self, *, stopped_by: str, namespace: str, files: Mapping, samples_written: int,
                topic_report: Mapping[str, Mapping], scenario: str | None = None,
                head: Mapping | None = None, tail: Mapping | None = None) -> dict:
        """summary.json (docs/recorder.md): ``head`` keys, then the keys every summary has, then
        ``tail`` keys. ``scenario`` names the scenario where the run description does not."""
        self.finish()
        return {
            **(head or {}),
            'scenario': scenario or self.scenario_name,
            'namespace': namespace or '/',
            'stopped_by': stopped_by,
            'files': dict(files),
            'samples_written': samples_written,
            **flight_figures(self.stats.as_dict(), self.events, self.stats.last),
            'separated_stages': separated_figures(
                self.events, self.bodies, {b: topics.body_odom_topic(b) for b in self.bodies}),
            'events': self.events,
            'gaps_detected': sum(s.get('gaps', 0) for s in topic_report.values()),
            'join_mismatches': dict(self.joiner.join_mismatch),
            **(tail or {}),
            'topics': dict(topic_report),
            'csv_columns': list(COLUMN_NAMES),
            'run_info': self.run_info,
        }


def _json_default(value: Any) -> Any:
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f'{type(value).__name__} is not JSON serialisable')


def write_summary(path: Path, summary: Mapping) -> None:
    """Write summary.json atomically (a temporary file renamed over it): strict JSON, NaN as
    null, paths as strings."""
    path = Path(path)
    tmp = path.with_suffix('.json.tmp')
    tmp.write_text(json.dumps(finite_or_none(dict(summary)), indent=2, allow_nan=False,
                              default=_json_default) + '\n')
    tmp.replace(path)

"""The recorder without ROS: one run's files, bookkeeping, stop rule, report and summary.

recorder_node (aerobee_sim.ros.recorder_node) subscribes, decodes and calls :class:`RunRecorder`;
everything it writes is decided here, testable without DDS:

* every message goes to the bag first (:meth:`RunRecorder.message`), decoded values to the
  :class:`~aerobee_sim.results.recording.Recording` (CSV rows, statistics, events, run
  description), the files through :class:`~aerobee_sim.results.run_files.RunFiles` (bag durable
  before the CSV rows);
* the separated bodies' ``<body>/odom`` streams, added when the run description names them
  (:meth:`RunRecorder.add_body`);
* the stop rule (:meth:`RunRecorder.stop_due`): after the flight's final event (the one carrying
  sim_node's published counts: the last landing, ``payload_impact`` on a recovery flight, or
  ``error``; :meth:`Recording.is_final`), once every message sim_node says it published has
  arrived or ``impact_grace_s`` has passed; at once after a write error (a full disk);
* its ``/diagnostics`` status (:meth:`RunRecorder.status`) and progress line
  (:meth:`RunRecorder.progress`);
* :meth:`RunRecorder.finalize` closes the files (the run description in the bag's metadata),
  draws the plots and writes summary.json through :meth:`Recording.summary`, the function
  ``summarize`` uses too.
"""
from __future__ import annotations

import datetime as _dt
import math
import os
import time
from pathlib import Path
from typing import Callable, Mapping, Sequence

from aerobee_sim.results.recorder_csv import row_as_dict
from aerobee_sim.results.recording import Recording, write_summary
from aerobee_sim.results.run_files import RunFiles
from aerobee_sim.results.run_info import CUSTOM_DATA_KEY, encode_run_info
from aerobee_sim.interface import health, topics
from aerobee_sim.interface.recorder_join import ClockWatch

__all__ = ['RunRecorder']


class RunRecorder:
    """One run being recorded (module doc).

    Parameters
    ----------
    run_dir : Path
        The new run folder.
    bag_names : mapping
        Spec name -> topic name in the bag (namespace and remapping applied), every topic
        recorded.
    namespace : str
        The recorder's namespace (summary ``namespace``, plot titles).
    stop_on_impact, stop_on_error : bool
        Finish after the final landing / the error event.
    impact_grace_s : float
        Wall time [s] to wait after it for messages in flight.
    make_plots : bool
        Draw the figures at the end.
    nominal_step_ns : int, optional
        Publish period for gap detection (None: learnt from the stamps).
    files : RunFiles, optional
        The files (tests: with fake writers); default ``RunFiles(run_dir)``.
    monotonic, wall : callables
        Clocks [s] (tests fake them).
    """

    def __init__(self, run_dir: Path, bag_names: Mapping[str, str], namespace: str = '/', *,
                 stop_on_impact: bool = True, stop_on_error: bool = True,
                 impact_grace_s: float = 2.0, make_plots: bool = True,
                 nominal_step_ns: int | None = None, files: RunFiles | None = None,
                 monotonic: Callable[[], float] = time.monotonic,
                 wall: Callable[[], float] = time.time) -> None:
        self.run_dir = Path(run_dir)
        self.bag_names = dict(bag_names)
        self.namespace = namespace or '/'
        self.stop_on_impact, self.stop_on_error = stop_on_impact, stop_on_error
        self.impact_grace_s = impact_grace_s
        self.make_plots = make_plots
        self._monotonic, self._wall = monotonic, wall
        self.start_wall = wall()
        self.files = files if files is not None else RunFiles(self.run_dir)
        self.summary_path = self.run_dir / 'summary.json'
        self.recording = Recording(self.files.write_row, list(self.bag_names), nominal_step_ns)
        #: /clock's sources and steps back (one source is the rule; summary 'clock').
        self.clock = ClockWatch()
        #: spec name -> TopicSpec of every topic recorded (``topics.recorded_spec``).
        self.specs = {name: topics.recorded_spec(name) for name in self.bag_names}
        #: sim_node's published counts (from its final event), None before.
        self.published: dict[str, int] | None = None
        self.stop_deadline: float | None = None
        self.stop_reason = 'impact'
        self.finalized = False
        self.stopped_by: str | None = None
        self.summary: dict | None = None

    # --- reception ----------------------------------------------------------------------------
    def message(self, name: str, timestamp_ns: int, data: bytes,
                offered_qos: Callable[[], Sequence]) -> bool:
        """One received message of spec ``name``, to the bag and counted; False once nothing is
        recorded any more (finalised, or a write error)."""
        if self.finalized:
            return False
        if not self.files.write_message(self.bag_names[name], self.specs[name].type_name,
                                        offered_qos, timestamp_ns, data):
            return False
        self.recording.received(name)
        return True

    def add_body(self, body: str, bag_name: str) -> str:
        """Record the separated body ``body`` on ``<body>/odom`` (bag topic ``bag_name``) from
        now on; returns the spec name. Nothing if it is recorded already."""
        name = topics.body_odom_topic(body)
        if name not in self.bag_names:
            self.bag_names[name] = bag_name
            self.specs[name] = topics.body_odom_spec(body)
        self.recording.add_body(body)
        return name

    def event(self, text: str) -> dict:
        """An events message: recorded, and for the final event (the last landing or error,
        :meth:`Recording.is_final`) the published counts taken and the stop deadline set
        (ValueError if malformed)."""
        record = self.recording.event(text, received_wall_time=self._wall())
        name, payload = record['event'], record['published_by_sim']
        if self.recording.is_final(record):
            published = payload.get(topics.EVENT_KEY_PUBLISHED)
            if isinstance(published, dict):
                self.published = {self.spec_name(k): int(v) for k, v in published.items()}
                # sim_node counts the events published before this one; count the impact itself.
                if topics.EVENTS_TOPIC in self.published:
                    self.published[topics.EVENTS_TOPIC] += 1
            stop = self.stop_on_error if name == 'error' else self.stop_on_impact
            if stop and self.stop_deadline is None:
                self.stop_deadline = self._monotonic() + self.impact_grace_s
                self.stop_reason = name
        return record

    def spec_name(self, name: str) -> str:
        """A topic name as sim_node reports it -> the spec name ('odom', '/clock')."""
        if name in self.bag_names:
            return name
        ns = self.namespace.rstrip('/') + '/'
        for candidate in (name[len(ns):] if name.startswith(ns) else None, name.lstrip('/'),
                          '/' + name.lstrip('/')):
            if candidate in self.bag_names:
                return candidate
        return name

    # --- when to stop -------------------------------------------------------------------------
    def all_received(self) -> bool:
        """Every message sim_node says it published has arrived (False before its counts)."""
        if self.published is None:
            return False
        streams = self.recording.streams
        return all(streams[name].received >= count for name, count in self.published.items()
                   if name in streams)

    @property
    def vehicle_landed(self) -> bool:
        """The vehicle's own ``impact`` event has come: ``odom`` and the streams of its
        instants have ended (a body may still fall, on its ``<body>/odom``)."""
        return any(e['event'] == 'impact' for e in self.recording.events)

    def stop_due(self) -> str | None:
        """Why to finalise now ('write_error', or the final event's name: 'impact',
        'payload_impact', 'error'), None to go on."""
        if self.finalized:
            return None
        if self.files.write_error is not None:
            return 'write_error'
        if self.stop_deadline is not None and (self.all_received()
                                               or self._monotonic() >= self.stop_deadline):
            return self.stop_reason
        return None

    def commit(self) -> None:
        """Make the files durable (bag, then the CSV rows it covers)."""
        if not self.finalized:
            self.files.commit()

    # --- reports ------------------------------------------------------------------------------
    def topic_report(self, reliability: Mapping[str, str] | None = None) -> dict[str, dict]:
        """Per topic: received / recorded / published / dropped, gaps, stamps, errors."""
        report = {}
        counts = getattr(self.files.bag, 'counts', {})
        for name, state in self.recording.streams.items():
            published = None if self.published is None else self.published.get(name)
            report[name] = {
                'type': self.specs[name].type_name,
                'received': state.received,
                'bag_topic': self.bag_names[name],
                'recorded': counts.get(self.bag_names[name], 0),
                'published': published,
                'dropped': None if published is None else max(0, published - state.received),
                **self.recording.stream_report(name),
                'subscription_reliability': (reliability or {}).get(name, 'reliable'),
            }
        return report

    def dropped(self) -> dict[str, int]:
        """Per topic: published - received once sim_node's counts are in, before that the
        samples missing in the stamp gaps."""
        out = {}
        for name, state in self.recording.streams.items():
            published = None if self.published is None else self.published.get(name)
            out[name] = (state.missing_estimate if published is None
                         else max(0, published - state.received))
        return out

    def bytes_written(self) -> dict[str, int]:
        """Bytes on disk now of the bag's MCAP file and the CSV."""
        sizes = {}
        for key, path in (('bag_bytes', getattr(self.files.bag, 'mcap_path', None)),
                          ('csv_bytes', getattr(self.files.csv, 'path', None))):
            try:
                sizes[key] = os.path.getsize(path)
            except (OSError, TypeError):
                sizes[key] = 0
        return sizes

    def progress_line(self) -> str:
        """One line: sim time, phase, height above the launch point, speed, Mach, messages
        recorded."""
        recorded = sum(getattr(self.files.bag, 'counts', {}).values())
        phase = self.recording.phase()
        last = self.recording.stats.last
        if last is None:
            return f'progress: {phase}, no sample yet, {recorded} messages recorded'
        row = row_as_dict(last)
        speed = math.sqrt(sum((row[k] or 0.0) ** 2 for k in
                              ('vel_x_flu_m_s', 'vel_y_flu_m_s', 'vel_z_flu_m_s')))
        mach = row['mach_1']
        return (f"progress: t = {row['t_s']:7.2f} s  {phase:<8}  "
                f"height {row['pos_z_enu_m'] / 1000.0:7.3f} km  speed {speed:7.1f} m/s  "
                f"Mach {'n/a' if mach is None else format(mach, '5.2f')}  "
                f'{recorded} messages recorded')

    def progress(self) -> str | None:
        """The progress line to print now (None once finalised)."""
        return None if self.finalized else self.progress_line()

    def status(self, publishers_matched: Mapping[str, int]) -> tuple[int, str, dict]:
        """The /diagnostics status now (docs/recorder.md): level, message and values (per
        topic received, dropped and its reader's ``publishers_matched``; bytes; /clock)."""
        sizes = self.bytes_written()
        dropped = self.dropped()
        values: dict = {
            'run_dir': str(self.run_dir),
            'messages_received': sum(s.received for s in self.recording.streams.values()),
            'bytes_written': sizes['bag_bytes'] + sizes['csv_bytes'], **sizes,
            'csv_rows': self.files.rows_written,
            'dropped_from': 'stamp gaps' if self.published is None else 'published counts'}
        for name, state in self.recording.streams.items():
            values[f'{self.bag_names[name]} received'] = state.received
            values[f'{self.bag_names[name]} dropped'] = dropped[name]
            values[f'{self.bag_names[name]} publishers matched'] = publishers_matched.get(name, 0)
        total = values['messages_dropped'] = sum(dropped.values())
        clock = self.clock
        values['clock publishers max'] = clock.publishers_max
        values['clock backward steps'] = clock.backward_steps
        level = health.WARN if total else health.OK
        message = (f'{total} messages dropped' if total else
                   ('finished' if self.finalized else 'recording'))
        if clock.publishers_max > 1 or clock.backward_steps:
            level = health.WARN
            message = (f'/clock: {clock.publishers_max} publishers seen, '
                       f'{clock.backward_steps} steps back; ' + message)
        if self.files.write_error:
            level, message = health.ERROR, self.files.write_error
        return level, message, values

    # --- the end ------------------------------------------------------------------------------
    def finalize(self, reason: str, reliability: Mapping[str, str] | None = None,
                 log_error: Callable[[str], None] = print) -> dict | None:
        """Close the files, draw the plots, write summary.json; idempotent (None after the
        first call). Returns the summary."""
        if self.finalized:
            return None
        self.finalized = True
        rec = self.recording
        rec.finish()
        info = rec.run_info
        self.files.close({CUSTOM_DATA_KEY: encode_run_info(info)} if info else None)
        if self.files.write_error is not None:
            log_error(f'recording stopped: {self.files.write_error}')
        self.stopped_by = reason
        plots: list[str] = []
        plot_error = None
        if self.make_plots and self.files.rows_written > 1:
            from aerobee_sim.results.plots import plot_title  # noqa: PLC0415 - matplotlib
            try:
                plots = [str(p) for p in rec.plot(
                    self.files.csv.path, self.run_dir / 'plots',
                    plot_title(rec.scenario_name, self.namespace if self.namespace != '/'
                               else None, self.run_dir.name))]
            except Exception as exc:  # noqa: BLE001 - a plot failure must not lose the summary
                plot_error = f'{type(exc).__name__}: {exc}'
                log_error(f'plots failed: {plot_error}')
        report = self.topic_report(reliability)
        wall_now = self._wall()
        summary = rec.summary(
            stopped_by=reason, namespace=self.namespace,
            files={'bag': str(self.run_dir / 'bag'), 'csv': str(self.run_dir / 'flight.csv'),
                   'plots': plots},
            samples_written=self.files.rows_written, topic_report=report,
            head={'run_dir': str(self.run_dir),
                  'wall_start_utc': _dt.datetime.fromtimestamp(
                      self.start_wall, _dt.timezone.utc).isoformat(),
                  'wall_duration_s': wall_now - self.start_wall},
            tail={'plot_error': plot_error,
                  'write_error': self.files.write_error,
                  'rows_dropped_on_write_error': self.files.rows_dropped,
                  'messages_received': sum(s['received'] for s in report.values()),
                  'messages_dropped': (None if self.published is None else
                                       sum(s['dropped'] or 0 for s in report.values())),
                  'clock': self.clock.as_dict()})
        try:
            write_summary(self.summary_path, summary)
        except OSError as exc:
            log_error(f'summary.json not written: {exc}')
        self.summary = summary
        return summary

"""Rebuild a run's flight.csv, summary.json and plots from a recorder bag (``summarize``).

The bag is read with ``rosbags`` (a run folder's ``bag/``, or a bag made readable by
``python -m aerobee_sim.results.bag recover``) and its messages are replayed, in the order the
recorder received them (the bag's receive timestamps), into the recorder's own
:class:`aerobee_sim.results.recording.Recording` (row join, CSV, statistics, event states, run
description) and summary, so the rebuilt files are those the recorder writes, from whatever the
bag holds. The geodetic altitude of the plots is the ``navsat/fix`` altitude (WGS84 ellipsoidal
height) interpolated at the odom stamps; without fixes the plots draw the height above launch
(ENU z), labelled so.

No rclpy: this works where only the bag is at hand.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Sequence

from aerobee_sim.results.bag import _typestore
from aerobee_sim.results.recorder_csv import CsvWriter
from aerobee_sim.results.recorder_feed import (BODY, EVENT, FIX, LATEST, ODOM, RUN_INFO, STAMP,
                                               STAMPED, feed, feed_odom, stamped_values,
                                               topic_kind)
from aerobee_sim.results.recording import Recording, fix_altitude_at, write_summary
from aerobee_sim.interface import topics
from aerobee_sim.interface.recorder_join import raw_stamp_ns

__all__ = ['rebuild', 'fix_altitude_at', 'bag_namespace', 'body_topics', 'RebuildError',
           'feed_odom', 'stamped_values']


#: The topic kinds deserialised (the others, /clock and /tf, are in the bag only).
_DECODED = frozenset({ODOM, STAMPED, LATEST, FIX, BODY, EVENT, RUN_INFO})


class RebuildError(ValueError):
    """The bag cannot be summarised (the message says why and what to do)."""


def bag_namespace(topic_names: Sequence[str], namespace: str | None = None) -> str:
    """The namespace prefix of the flight in a bag ('' or '/rocket1'), from its ``odom`` topic.

    Raises RebuildError when there is no odom topic, or several and ``namespace`` is not given.
    """
    names = set(topic_names)
    # A flight's odom has its events beside it; a separated body's (<ns>/<body>/odom) has not.
    odoms = sorted(t for t in names if t.rstrip('/').split('/')[-1] == topics.ODOM_TOPIC
                   and f'{t[:-len(topics.ODOM_TOPIC)]}{topics.EVENTS_TOPIC}' in names) or sorted(
        t for t in names if t.rstrip('/').split('/')[-1] == topics.ODOM_TOPIC)
    spaces = [t[:-len(topics.ODOM_TOPIC)].rstrip('/') for t in odoms]
    if namespace is not None:
        want = '/' + namespace.strip('/') if namespace.strip('/') else ''
        if want not in spaces:
            raise RebuildError(f'no {want}/odom in the bag (odom topics: {odoms or "none"})')
        return want
    if not spaces:
        raise RebuildError(f'the bag has no odom topic (topics: {sorted(topic_names)})')
    if len(spaces) > 1:
        raise RebuildError(f'the bag holds several flights ({", ".join(odoms)}): choose one with '
                           '--namespace')
    return spaces[0]


def body_topics(connections: Sequence[tuple[str, str]], prefix: str) -> dict[str, str]:
    """{bag topic: body} of the separated bodies' odom in a bag: ``<prefix>/<body>/odom`` of
    type nav_msgs/msg/Odometry (``topics.body_odom_topic``), from (topic, type) pairs."""
    out = {}
    for topic, msgtype in connections:
        if msgtype != 'nav_msgs/msg/Odometry' or not topic.startswith(prefix + '/'):
            continue
        body, _, suffix = topic[len(prefix) + 1:].rpartition('/')
        if body and '/' not in body and suffix == topics.BODY_ODOM_SUFFIX:
            out[topic] = body
    return out


def _known_scenario(bag: Path) -> str | None:
    """The scenario name the run folder's summary.json records, if any."""
    path = bag.parent / 'summary.json'
    try:
        scenario = json.loads(path.read_text()).get('scenario')
    except (OSError, ValueError, AttributeError):
        return None
    if isinstance(scenario, dict):
        scenario = scenario.get('name')
    return scenario if isinstance(scenario, str) and scenario else None


def rebuild(bag: Path, out_dir: Path | None = None, scenario: str | None = None,
            namespace: str | None = None, make_plots: bool = True) -> dict:
    """Write ``flight.csv``, ``summary.json`` and ``plots/*.png`` of the flight in ``bag``.

    Parameters
    ----------
    bag : Path
        A readable rosbag2 bag directory (with ``metadata.yaml``).
    out_dir : Path, optional
        Folder for the files; default ``<bag>_summary`` beside the bag. Existing files are never
        overwritten (``FileExistsError``).
    scenario, namespace : str, optional
        For the titles and the summary; the scenario defaults to the bag's ``run_info`` (then to
        what the run folder's summary.json says), the namespace to that of the bag's odom topic.

    Returns
    -------
    dict
        The summary written.
    """
    from rosbags.rosbag2 import Reader  # noqa: PLC0415 - keep the import of this module light
    from aerobee_sim.results.plots import plot_title  # noqa: PLC0415 - matplotlib on demand
    bag = Path(bag)
    if bag.is_dir() and not (bag / 'metadata.yaml').exists():
        raise RebuildError(f'{bag} has no metadata.yaml (the recorder did not close it): make it '
                           f'readable first with `python -m aerobee_sim.results.bag recover {bag}` '
                           'and summarize the <bag>_recovered folder it writes')
    if not bag.is_dir():
        raise RebuildError(f'{bag} is not a bag directory')
    out = Path(out_dir) if out_dir is not None else bag.with_name(bag.name + '_summary')
    csv_path, summary_path = out / 'flight.csv', out / 'summary.json'
    for path in (csv_path, summary_path):
        if path.exists():
            raise FileExistsError(f'{path} exists already; not overwriting (choose --output)')
    store = _typestore()
    with Reader(bag) as reader:
        prefix = bag_namespace([c.topic for c in reader.connections], namespace)
        by_topic = {}
        for spec in topics.RECORDED:
            by_topic[spec.name if spec.name.startswith('/') else f'{prefix}/{spec.name}'] = spec.name
        bodies = body_topics([(c.topic, c.msgtype) for c in reader.connections], prefix)
        by_topic.update({topic: topics.body_odom_topic(body) for topic, body in bodies.items()})
        body_of = {topics.body_odom_topic(body): body for body in bodies.values()}
        connections = [c for c in reader.connections if c.topic in by_topic]
        out.mkdir(parents=True, exist_ok=True)
        csv = CsvWriter(csv_path)
        recording = Recording(csv.write_row, list(by_topic.values()))
        for body in bodies.values():
            recording.add_body(body)
        types = {}
        stamped = {spec.name for spec in topics.RECORDED if spec.stamped}
        kinds = {name: topic_kind(name, body_of.get(name), name in stamped)
                 for name in by_topic.values()}
        for connection, _log_time, raw in reader.messages(connections=connections):
            name = by_topic[connection.topic]
            types[name] = connection.msgtype
            recording.received(name)
            kind = kinds[name]
            try:
                if kind == STAMP:               # pose, twist...: counted and gap-checked only
                    recording.stamp(name, raw_stamp_ns(raw))
                    continue
                if kind not in _DECODED:
                    continue
                msg = store.deserialize_cdr(raw, connection.msgtype)
                if kind == EVENT:
                    recording.event(msg.data)
                elif kind == RUN_INFO:
                    recording.run_info_text(msg.data)
                else:
                    feed(recording, kind, name, msg, body_of.get(name))
            except Exception:  # noqa: BLE001 - one bad message must not stop the rebuild
                recording.decode_error(name)
        recording.finish()
        csv.close()
    scenario = scenario or recording.scenario_name or _known_scenario(bag)
    plots: list[str] = []
    if make_plots and recording.stats.samples > 1:
        plots = [str(p) for p in recording.plot(
            csv_path, out / 'plots', plot_title(scenario, prefix or None, bag.parent.name or None))]
    topic_report = {}
    for bag_name, name in by_topic.items():
        state = recording.streams[name]
        if state.received == 0:
            continue
        topic_report[bag_name] = {'type': types.get(name), 'recorded': state.received,
                                  **recording.stream_report(name)}
    final = next((e['event'] for e in recording.events if recording.is_final(e)), None)
    summary = recording.summary(
        stopped_by=final or 'end_of_bag', namespace=prefix,
        files={'csv': str(csv_path), 'plots': plots}, samples_written=csv.rows_durable,
        topic_report=topic_report, scenario=scenario,
        head={'rebuilt_from_bag': str(bag)},
        tail={'messages_recorded': sum(s['recorded'] for s in topic_report.values())})
    write_summary(summary_path, summary)
    return summary

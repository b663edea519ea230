"""One source of ``/clock`` in a graph: sim_node's decision, without ROS.

Two publishers of ``/clock`` (two rockets in one graph, a bag played beside the simulation) make
sim time jump back and forth for every node with ``use_sim_time``. sim_node feeds ``ClockGuard``
with what the graph says (the number of ``/clock`` publishers and their nodes' names) at start-up
and with every status; on another publisher it stops publishing ``/clock`` and runs on
(``clock_conflict`` ``stop_publishing``), or stops the run with exit status 2 (``stop``): refused
at start-up, or ended while spinning (``startup.spin_until_signal`` reads ``exit_status``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence

__all__ = ['ClockGuard', 'Verdict', 'UNNAMED_CHECKS', 'UNNAMED_NODE']

#: Checks that find only an unnamed other publisher before it is reported anyway: discovery
#: knows an endpoint before its node's name.
UNNAMED_CHECKS = 3
UNNAMED_NODE = 'a node discovery has not named'
_ONE_SOURCE = 'give one node publish_clock true, the others false'


@dataclass(frozen=True)
class Verdict:
    """What to do about another ``/clock`` publisher: the message (logged, on /diagnostics), and
    whether the node must end (``stop``) or only stop publishing ``/clock``."""

    message: str
    stop: bool


class ClockGuard:
    """Parameters: ``action``, the ``clock_conflict`` parameter (``stop_publishing`` or
    ``stop``); ``publishing``, whether this node publishes ``/clock`` (``publish_clock``)."""

    def __init__(self, action: str, publishing: bool) -> None:
        self.action = action
        self.publishing = bool(publishing)
        #: Why this node stopped publishing /clock ('' while it has no conflict).
        self.conflict = ''
        self._unnamed_checks = 0

    def others(self, count: int, nodes: Sequence[str], own: str) -> list[str]:
        """The nodes other than ``own`` (this node's fully qualified name) publishing ``/clock``,
        given the graph's publisher ``count`` and the named publishers' ``nodes`` (one per
        endpoint; the caller may skip them unless :meth:`needs_names`). None while this node does
        not publish it: it is no source then."""
        if not self.publishing or count <= 1:
            return []
        nodes = list(nodes)
        if own in nodes:
            nodes.remove(own)       # once: a namesake elsewhere in the graph still counts
        if not nodes and self._unnamed_checks < UNNAMED_CHECKS:
            self._unnamed_checks += 1       # name it at a later check
            return []
        return sorted(nodes) or [UNNAMED_NODE]

    def needs_names(self, count: int) -> bool:
        """Whether :meth:`others` reads the publishers' node names at a graph ``count`` (the
        caller may skip the look-up otherwise)."""
        return self.publishing and count > 1

    def startup_refusal(self, others: Sequence[str]) -> Optional[str]:
        """Why the node refuses to start (``stop`` with another publisher already there), or
        None."""
        if not others or self.action != 'stop':
            return None
        return (f"/clock is already published by {', '.join(others)} (clock_conflict 'stop'); "
                f'{_ONE_SOURCE}')

    def verdict(self, others: Sequence[str]) -> Optional[Verdict]:
        """The decision on ``others`` (None when there are none); from then on this node does
        not publish ``/clock`` (``publishing`` false, ``conflict`` set)."""
        if not others:
            return None
        who = ', '.join(others)
        self.publishing = False
        if self.action == 'stop':
            self.conflict = (f'/clock is published by {who} too (clock_conflict stop): sim time '
                             f'would jump between the sources; {_ONE_SOURCE}')
            return Verdict(self.conflict, stop=True)
        self.conflict = (f'stopped publishing /clock: {who} publishes it too (two sources make '
                         'sim time jump back and forth); the other streams go on')
        return Verdict(self.conflict, stop=False)

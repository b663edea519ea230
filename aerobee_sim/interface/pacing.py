"""Flow control between sim_node and the subscribers that must not lose a message (a recorder).

A *pacer* is a subscriber that publishes, on the ``pace`` topic (``std_msgs/Header``, reliable),
``frame_id`` = its own name and ``stamp`` = the stamp of the last ``odom`` sample it has fully
processed, after every odom sample and as a heartbeat twice a second. With parameter
``pace_subscribers`` N > 0, sim_node

* holds the simulation until N pacers have announced themselves, and
* never publishes a tick whose stamp is more than ``PACE_WINDOW_TICKS`` publish periods ahead of
  the slowest pacer's acknowledged stamp,

so it runs as fast as the slowest pacer, and at any ``real_time_factor`` (0 included) no reliable
stream overflows: at most ``PACE_WINDOW_TICKS`` samples per topic are unacknowledged, fewer than
the publishers' keep-last depth (``aerobee_sim.interface.topics.SENSOR_DEPTH``) and the recorder's queue.
A pacer silent for ``pace_timeout_s`` (default ``PACE_TIMEOUT_S``; it died) is dropped with a
warning and sim_node runs on, paced by the pacers left or unpaced (WARN on /diagnostics), so the
simulation cannot hang on a dead recorder. The N pacers are awaited only at the start.

The pacing bookkeeping is the core's ``aerobee_sim.simulation.realtime.PaceGate`` (no ROS, tested
with a fake clock); sim_node feeds it. ``MatchGate`` is the start-up gate of
``wait_for_subscribers`` (no ROS either).
"""
from __future__ import annotations

from typing import Optional

from aerobee_sim.interface.topics import SENSOR_DEPTH
from aerobee_sim.simulation.realtime import PaceGate

__all__ = ['PACE_TOPIC', 'PACE_WINDOW_TICKS', 'PACE_TIMEOUT_S', 'PACE_HEARTBEAT_S', 'PaceGate',
           'MATCH_WAIT_S', 'MatchGate']

PACE_TOPIC = 'pace'
#: Ticks a pacer may be behind; half the publishers' depth, so no reliable sample is overwritten
#: before the pacer has it.
PACE_WINDOW_TICKS = SENSOR_DEPTH // 2
PACE_TIMEOUT_S = 5.0
PACE_HEARTBEAT_S = 0.5
#: Wall time [s] a start-up gate waits for the other streams' matches once the first stream has
#: matched (sim_node's wait_for_subscribers, a pacing recorder's first acknowledgement): discovery
#: of one participant's endpoints takes milliseconds on loopback, so a stream still unmatched
#: after this has no reader coming.
MATCH_WAIT_S = 5.0


class MatchGate:
    """sim_node's start-up gate (parameter ``wait_for_subscribers`` N): hold the simulation
    until every stream published in every tick has N matched readers, as its writer sees them.

    A reliable, volatile writer delivers a sample only to the readers it is matched with when it
    writes, so the writer's own matched count is what decides; the two ends of a DDS match are
    discovered independently, and a count of subscriptions on one topic says nothing of the
    others. Once one stream has N readers, the others get ``wait_s`` more; then the gate opens
    and names the streams still short (a subscriber of some streams only).

    Parameters
    ----------
    n_readers : int
        Readers each stream must have; 0 = no gate.
    wait_s : float
        Wall time [s] allowed for the other streams after the first has matched.
    """

    def __init__(self, n_readers: int, wait_s: float = MATCH_WAIT_S) -> None:
        self.n_readers = int(n_readers)
        self.wait_s = float(wait_s)
        self.open = self.n_readers <= 0
        self._first_matched_at: Optional[float] = None
        #: Streams still short of readers when the gate opened on its timeout (empty otherwise).
        self.short: list[str] = []

    def passes(self, readers: dict[str, int], now_s: float) -> bool:
        """Whether the simulation may start, given ``readers`` {stream: matched readers} of
        the streams published in every tick, at wall time ``now_s``."""
        if self.open:
            return True
        short = [name for name, n in readers.items() if n < self.n_readers]
        if not short:
            self.open = True
            return True
        if len(short) == len(readers):
            return False
        if self._first_matched_at is None:
            self._first_matched_at = now_s
        if now_s - self._first_matched_at < self.wait_s:
            return False
        self.open = True
        self.short = short
        return True

    def unmatched(self, readers: dict[str, int]) -> list[str]:
        """The streams of ``readers`` short of ``n_readers``."""
        return [name for name, n in readers.items() if n < self.n_readers]

"""The rejection book of the nodes (aerobee_sim.interface.health.Rejections): counted by topic and
reason, logged per topic and reason with a throttle that never hides a new reason."""
from aerobee_sim.interface.health import Rejections


class FakeClock:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


def test_each_reason_is_logged_at_once_and_repeats_are_throttled_with_their_count():
    clock = FakeClock()
    book = Rejections(period_s=1.0, clock=clock)
    assert book.add('spin_command', 'not_finite', 'not finite (nan)') == \
        'rejected spin_command: not finite (nan)'
    assert book.add('spin_command', 'not_finite', 'not finite (inf)') is None
    # another reason of the same topic, and the same reason of another topic, are not hidden
    assert book.add('spin_command', 'above_limit', '|rate| 1e3') is not None
    assert book.add('disturbance', 'not_finite') == 'rejected disturbance: not_finite'
    clock.t += 0.5
    assert book.add('spin_command', 'not_finite', 'x') is None
    clock.t += 0.6
    assert book.add('spin_command', 'not_finite', 'not finite (nan)') == \
        'rejected spin_command: not finite (nan) (2 more of this kind not logged)'
    assert book.total == 6 and book.last == 'spin_command: not finite (nan)'
    assert book.as_values() == {'rejected disturbance: not_finite': 1,
                                'rejected spin_command: above_limit': 1,
                                'rejected spin_command: not_finite': 4}

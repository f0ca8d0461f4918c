"""The recorder's pacing core: which progress to report, when the drain at shutdown is over."""
import math

import pytest

from emobot_bag.pacing import Drain, Progress

MS = 1_000_000


def test_progress_reports_the_first_stamp_then_at_most_one_per_period():
    progress = Progress(500 * MS)
    stamps = [k * 50 * MS for k in range(25)]           # 20 Hz ticks over 1.2 s
    assert [s for s in stamps if progress.due(s)] == [0, 500 * MS, 1000 * MS]


def test_progress_with_period_zero_reports_every_new_stamp_but_never_a_repeat_or_a_step_back():
    progress = Progress(0)
    assert ([progress.due(s) for s in (0, 50, 50, 100, 20, 150)]
            == [True, True, False, True, False, True])
    assert progress.reported_ns == 150


def test_a_negative_progress_period_is_refused():
    with pytest.raises(ValueError, match='progress period'):
        Progress(-1)


def test_the_drain_ends_once_the_readers_are_idle():
    drain = Drain(started=100.0, idle=0.25, bound=5.0)
    assert not drain.over(100.2)
    for t in (100.2, 100.4, 100.6):
        drain.message(t)
    assert not drain.over(100.8)
    assert drain.over(100.85)
    assert drain.taken == 3
    assert (drain.summary(100.85)
            == 'took 3 queued messages in 0.85 s before closing (readers idle)')


def test_the_drain_ends_at_its_bound_while_messages_still_come():
    drain = Drain(started=0.0, idle=0.25, bound=1.0)
    k = 0
    while not drain.over(k / 10):
        drain.message(k / 10)
        k += 1
    t = k / 10
    assert t == 1.0 and drain.taken == 10
    assert drain.summary(t).endswith('(bound of 1 s reached)')


@pytest.mark.parametrize('idle, bound', [(0.0, 1.0), (2.0, 1.0), (0.1, math.inf), (math.nan, 1.0)])
def test_a_drain_without_a_finite_end_is_refused(idle, bound):
    with pytest.raises(ValueError, match='drain'):
        Drain(0.0, idle, bound)

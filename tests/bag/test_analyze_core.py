"""The computations behind analyze's summary, and the tally, without a bag."""

import pytest

from emobot_bag import analyze


def test_rising_edges_count_discoveries_not_ticks():
    assert analyze.rising_edges([]) == 0
    assert analyze.rising_edges([True, True, False, True, False, False, True]) == 3


def test_path_length():
    assert analyze.path_length([(0, 0), (3, 4), (3, 5)]) == pytest.approx(6.0)
    assert analyze.path_length([(1, 1)]) == 0.0


def test_time_per_behaviour_holds_each_choice_until_the_next():
    timeline = [(0.0, 'a'), (1.5, 'b'), (2.0, 'a')]
    assert analyze.time_per_behaviour(timeline, 5.0) == {'a': 4.5, 'b': 0.5}
    # ends at its last point
    assert analyze.time_per_behaviour(timeline, 1.0) == {'a': 1.5, 'b': 0.5}


def test_segments_merge_consecutive_ticks_of_one_behaviour():
    timeline = [(0.0, 'a'), (0.05, 'a'), (0.1, 'b'), (0.15, 'a')]
    assert analyze.segments(timeline, 0.15) == [('a', 0.0, 0.1), ('b', 0.1, 0.15),
                                                ('a', 0.15, 0.15)]


def test_behaviours_at():
    timeline = [(0.0, 'a'), (1.5, 'b')]
    assert analyze.behaviours_at(timeline, [-1.0, 1.4, 1.5, 9.0]) == [None, 'a', 'b', 'b']


def test_mean_abs_ignores_non_finite_values():
    assert analyze.mean_abs([0.5, -1.0, float('nan'), float('inf')]) == pytest.approx(0.75)
    assert analyze.mean_abs([]) is None


def test_matrix_rows_are_row_major_over_the_axes():
    rows = analyze.matrix_rows(['fatigue', 'hunger'], ['vL', 'L', 'H', 'vH'])
    assert len(rows) == 16
    assert rows[:2] == ['fatigue=vL,hunger=vL', 'fatigue=vL,hunger=L']
    assert rows[4] == 'fatigue=L,hunger=vL'


def test_topics_resolve_under_a_namespace():
    assert analyze.resolve('ivs/state') == '/ivs/state'
    assert analyze.resolve('ivs/state', '/robot1/') == '/robot1/ivs/state'
    assert analyze.resolve('/clock', 'robot1') == '/clock'


def _pose(x, y):
    from types import SimpleNamespace as N
    return N(pose=N(pose=N(position=N(x=x, y=y))))


def test_summarize_uses_the_fallback_topics_and_skips_non_finite_poses():
    from types import SimpleNamespace as N
    nan = float('nan')
    messages = {
        'odom': [(0.0, 0, _pose(0.0, 0.0)), (1.0, 0, _pose(nan, 1.0)), (2.0, 0, _pose(3.0, 4.0))],
        'behaviour': [(0.0, 0, N(data='forward')), (1.5, 0, N(data='sit_and_rest'))],
        'virtual/food': [(t, 0, N(data=v))
                         for t, v in ((0, False), (1, True), (2, True), (3, False), (4, True))],
        'ivs/hunger': [(0.0, 0, N(data=-0.5)), (1.0, 0, N(data=0.25))],
    }
    summary = analyze.summarize(messages, (0.0, 4.0))
    assert summary['distance_travelled'] == pytest.approx(5.0)
    assert summary['duration'] == 2.0
    assert (summary['food_found'] == 2 and summary['home_visits'] is None
            and summary['contacts'] is None)
    assert summary['time_per_behaviour'] == {'forward': 1.5, 'sit_and_rest': 2.5}
    assert summary['mean_abs_drive_each']['hunger'] == pytest.approx(0.375)
    assert summary['mean_abs_drive'] == pytest.approx(0.375)

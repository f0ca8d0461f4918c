"""The same scenario at 10 Hz and 50 Hz: drives equal to 1e-9, emotions within 0.02 (issue 5)."""
import numpy as np
import pytest

from emobot_ivs.replay import replay
from emobot_ivs.scenario import episodes, sample


@pytest.mark.parametrize('value_set', ['emobot', 'sim62'])
def test_ten_and_fifty_hertz_agree(value_set):
    spans = episodes(duration=1200.0, seed=3)
    assert all(spans[name] for name in spans)        # the scenario exercises every input
    names, slow = replay(sample(spans, 10.0, 1200.0), {'value_set': value_set})
    _, fast = replay(sample(spans, 50.0, 1200.0), {'value_set': value_set})
    slow = np.array([values for _, values in slow])
    fast = np.array([values for _, values in fast])[::5]   # the 50 Hz rows at the 10 Hz instants
    assert slow.shape == fast.shape == (12001, len(names))
    error = np.abs(slow - fast).max(axis=0)
    # every §6.2 value is drive-like (piecewise linear)
    drives = 4 if value_set == 'emobot' else len(names)
    assert error[:drives].max() < 1e-9, dict(zip(names, error))
    assert error[drives:].max(initial=0.0) < 0.02, dict(zip(names, error))
    assert np.ptp(slow, axis=0).min() > 0.1                # and every value really moved


def test_sampling_keeps_switching_times_at_every_rate():
    spans = {'active': [(1.0, 2.5)], 'food': [], 'home': [], 'distraction': []}
    for rate in (10.0, 20.0, 50.0):
        rows = sample(spans, rate, 3.0)
        on = [t for t, x in rows if x.active]
        assert on[0] == pytest.approx(1.0 + 1.0 / rate) and on[-1] == pytest.approx(2.5)


def test_the_scripted_scenario_is_reproducible_and_well_formed():
    spans = episodes(duration=1200.0, seed=1)
    assert spans == episodes(duration=1200.0, seed=1) != episodes(duration=1200.0, seed=2)
    for name, intervals in spans.items():
        assert intervals, name
        for (a, b), (c, _) in zip(intervals, intervals[1:] + [(1200.0, None)]):
            assert 0.0 <= a < b <= c <= 1200.0, (name, a, b, c)
    moving = spans['active']
    for a, b in spans['food'] + spans['distraction']:  # lights and distraction only while moving
        assert any(s <= a and b <= e for s, e in moving)
    for a, b in spans['home']:                         # at home the robot rests
        assert not any(s < b and a < e for s, e in moving)

"""Selection rules (paper §5.6): winner-takes-all, probability ∝ priority, softmax."""
import math

import numpy as np
import pytest

from emobot_selector.selection import choose, probabilities, shares

N_DRAWS = 20000


def draw_frequencies(priorities, rule, temperature=1.0, seed=3):
    rng = np.random.default_rng(seed)
    counts = np.bincount([choose(priorities, rule, temperature, rng) for _ in range(N_DRAWS)],
                         minlength=len(priorities))
    return counts / N_DRAWS


def assert_within_sampling_error(freq, p):
    # each count is binomial(N, p_i): 5 standard deviations is a false alarm about once
    # in 3 million
    sigma = np.sqrt(p * (1 - p) / N_DRAWS)
    assert np.all(np.abs(freq - p) <= 5 * sigma + 1e-12), (freq, p)


def test_wta_picks_the_highest_and_first_of_equals():
    assert choose([95.0, 99.0, 97.0], 'wta', 1.0, None) == 1
    assert choose([5.0, 7.0, 7.0], 'wta', 1.0, None) == 1
    assert list(probabilities([5.0, 7.0, 7.0], 'wta')) == [0.0, 1.0, 0.0]


def test_proportional_frequencies_match_priorities():
    priorities = np.array([10.0, 30.0, 60.0, 0.0])
    p = probabilities(priorities, 'proportional')
    assert np.allclose(p, [0.1, 0.3, 0.6, 0.0])
    freq = draw_frequencies(priorities, 'proportional')
    assert_within_sampling_error(freq, p)
    assert freq[3] == 0.0


def test_proportional_with_nothing_positive_is_uniform():
    assert np.allclose(probabilities([0.0, -4.0], 'proportional'), [0.5, 0.5])


def test_softmax_frequencies_match_temperature():
    priorities = np.array([100.0, 98.0, 95.0])
    temperature = 2.0
    z = np.exp(priorities / temperature)
    p = z / z.sum()
    assert np.allclose(probabilities(priorities, 'softmax', temperature), p)
    assert_within_sampling_error(draw_frequencies(priorities, 'softmax', temperature), p)
    # hotter is more even, colder is greedier
    assert (probabilities(priorities, 'softmax', 100.0).max() < p.max()
            < probabilities(priorities, 'softmax', 0.5).max())


def test_softmax_of_large_priorities_does_not_overflow():
    p = probabilities([1e6, 1e6 - 1.0], 'softmax', 1.0)
    assert np.all(np.isfinite(p)) and math.isclose(p.sum(), 1.0)


def test_same_seed_same_choices():
    def run(seed):
        rng = np.random.default_rng(seed)
        return [choose([1.0, 2.0, 3.0], 'proportional', 1.0, rng) for _ in range(50)]
    assert run(7) == run(7)
    assert run(7) != run(8)


def test_bad_rule_and_temperature():
    with pytest.raises(ValueError, match='unknown selection rule'):
        probabilities([1.0], 'greedy')
    with pytest.raises(ValueError, match='temperature'):
        probabilities([1.0], 'softmax', 0.0)


def test_shares_for_mixing_are_the_rule_probabilities_and_plain_shares_under_wta():
    priorities = np.array([100.0, 10.0, 10.0, 30.0])
    assert np.allclose(shares(priorities, 'wta'), priorities / priorities.sum())
    assert np.allclose(shares(priorities, 'proportional'),
                       probabilities(priorities, 'proportional'))
    assert np.allclose(shares(priorities, 'softmax', 20.0),
                       probabilities(priorities, 'softmax', 20.0))
    assert shares(priorities, 'softmax', 20.0).sum() == pytest.approx(1.0)

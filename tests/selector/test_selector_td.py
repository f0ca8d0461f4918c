"""TD credit by hand: the 'relief' and 'drive_relief' sources, the ε-greedy rule and the
Q-learning step."""
import json
import math

import numpy as np
import pytest

from emobot_selector.reinforcement import SOURCES, ReinforcementConfig, ReinforcementSources
from emobot_selector.selection import choose, probabilities
from emobot_selector.selector import Selector, SelectorConfig

NO_LEARNING = dict.fromkeys(SOURCES, 0.0)
DRIVES = {'fatigue': 0.0, 'hunger': 0.2, 'homesickness': 0.0, 'curiosity': 0.0}


def emotions(fear, anger, boredom, happiness):
    return dict(DRIVES, fear=fear, anger=anger, boredom=boredom, happiness=happiness)


def test_relief_is_the_fall_of_the_emotions_mean_distance_from_zero():
    sources = ReinforcementSources(ReinforcementConfig())
    # nothing to compare yet
    assert sources.update(0.0, 0.0, emotions(0.4, -0.2, 0.1, 0.3), None) == {}
    # A = (0.4 + 0.2 + 0.1 + 0.3)/4 = 0.25, then (0.2 + 0.2 + 0.1 + 0.1)/4 = 0.15: relief 0.10
    assert (sources.update(0.05, 0.05, emotions(0.2, -0.2, 0.1, -0.1), None)['relief']
            == pytest.approx(0.10))
    # growing again (A = 0.35): -0.20; a sign change alone (|x| the same) is no relief
    assert (sources.update(0.1, 0.05, emotions(0.6, -0.2, 0.1, -0.5), None)['relief']
            == pytest.approx(-0.20))
    assert 'relief' not in sources.update(0.15, 0.05, emotions(-0.6, 0.2, -0.1, 0.5), None)


def test_drive_relief_is_the_fall_of_the_drives_mean_distance_from_zero():
    sources = ReinforcementSources(ReinforcementConfig())
    values = emotions(0.0, 0.0, 0.0, 0.0)
    sources.update(0.0, 0.0, dict(values, fatigue=0.6, hunger=-0.2, homesickness=0.0,
                                  curiosity=0.2), None)
    # D = (0.6 + 0.2 + 0 + 0.2)/4 = 0.25, then (0.2 + 0.2 + 0.1 + 0.1)/4 = 0.15: 0.10
    out = sources.update(0.05, 0.05, dict(values, fatigue=0.2, hunger=0.2, homesickness=-0.1,
                                          curiosity=0.1), None)
    assert out['drive_relief'] == pytest.approx(0.10) and 'relief' not in out
    # the §6.2 value set has no drives: no drive relief, and no error
    assert 'drive_relief' not in sources.update(0.1, 0.05, {'tiredness': 0.3}, None)


def test_drive_relief_is_credited_by_temporal_difference_as_relief_is():
    sel = Selector(td_config(weights=dict(NO_LEARNING, drive_relief=100.0)), seed=0)
    hungry = dict(emotions(0.0, 0.0, 0.0, 0.0), hunger=0.6)
    box = sel.layout.box_of(hungry)
    assert sel.step(0.0, hungry) == 'braitenberg_3b'                  # first of equals
    sel.step(1.0, dict(hungry, hunger=0.2))     # D falls by 0.4/4: earned 100 * 0.1 = 10
    # target 100 + 10 + e^-0.1 * (100 - 100); step 0.5 from 100
    assert sel.matrix()[box, 0] == pytest.approx(105.0) and sel.matrix()[box, 1] == 100.0


def test_epsilon_greedy_probabilities_and_draws():
    assert np.allclose(probabilities([1.0, 3.0, 2.0], 'epsilon', epsilon=0.3), [0.1, 0.8, 0.1])
    assert np.allclose(probabilities([1.0, 3.0, 2.0], 'epsilon', epsilon=0.0), [0.0, 1.0, 0.0])
    rng = np.random.default_rng(4)
    counts = np.bincount([choose([1.0, 3.0, 2.0], 'epsilon', 1.0, rng, 0.3) for _ in range(20000)],
                         minlength=3)
    assert np.allclose(counts / counts.sum(), [0.1, 0.8, 0.1], atol=0.015)
    with pytest.raises(ValueError, match='epsilon'):
        probabilities([1.0, 2.0], 'epsilon', epsilon=1.5)


def td_config(weights=None, **extra):
    """Hunger alone, two behaviours, flat at 100 (action value 0), greedy, α 0.5, horizon 10 s;
    relief at 100 unless `weights` says otherwise."""
    return SelectorConfig(axes=('hunger',), behaviours=('braitenberg_3b', 'wall_follow_right'),
                          init='random', init_low=100.0, init_high=100.0, rule='epsilon',
                          epsilon=0.0, min_dwell=1.0, hysteresis=0.0, td_rate=0.5, td_horizon=10.0,
                          reward_step=1.0, punish_step=1.0,
                          weights=weights or dict(NO_LEARNING, relief=100.0), **extra)


def test_a_decision_moves_its_pair_towards_what_it_earned_plus_the_discounted_best_of_the_next_box():  # noqa: E501
    sel = Selector(td_config(), seed=0)
    box = sel.layout.box_of(DRIVES)
    assert sel.step(0.0, emotions(0.4, 0.0, 0.0, 0.0)) == 'braitenberg_3b'  # first of equals
    sel.step(0.5, emotions(0.2, 0.0, 0.0, 0.0))      # relief (0.1 - 0.05) * 100 = 5 ...
    assert sel.matrix()[box, 0] == 100.0             # ... held until the decision ends
    sel.step(1.0, emotions(0.0, 0.0, 0.0, 0.0))      # ... + 5: earned 10;
                                                     # target 100 + 10 + e^-0.1 * (100 - 100)
    assert sel.matrix()[box, 0] == pytest.approx(105.0)
    assert sel.decision.behaviour == 'braitenberg_3b'  # now the best of the box
    sel.step(2.0, emotions(0.2, 0.0, 0.0, 0.0))      # earned -5; target 95 + e^-0.1 * (105 - 100)
    target = 95.0 + math.exp(-0.1) * 5.0
    assert sel.matrix()[box, 0] == pytest.approx(105.0 + 0.5 * (target - 105.0))
    assert sel.matrix()[box, 1] == 100.0
    assert sel.decision.behaviour == 'braitenberg_3b'  # 102.26 still beats 100
    sel.step(3.0, emotions(0.6, 0.0, 0.0, 0.0))      # earned -10:
                                                     # 102.26 + 0.5 * (90 + e^-0.1 * 2.26 - 102.26)
    assert sel.matrix()[box, 0] < 100.0 and sel.decision.behaviour == 'wall_follow_right'


def test_the_bootstrap_uses_the_box_the_decision_ended_in():
    sel = Selector(td_config(), seed=0)
    low = dict(DRIVES, hunger=-0.7)
    high_box, low_box = sel.layout.box_of(DRIVES), sel.layout.box_of(low)
    sel.policy.matrix.priorities[low_box] = [120.0, 90.0]  # the box it will end in is worth 20
    sel.step(0.0, emotions(0.0, 0.0, 0.0, 0.0))
    sel.step(1.0, dict(low, fear=0.0, anger=0.0, boredom=0.0, happiness=0.0))        # earned 0
    assert sel.matrix()[high_box, 0] == pytest.approx(100.0 + 0.5 * math.exp(-0.1) * 20.0)


def test_td_state_survives_a_checkpoint(tmp_path):
    path = tmp_path / 'cp.json'

    def drive(sel, ticks):
        for k in ticks:
            sel.step(round(0.05 * k, 9),
                     emotions(0.5 * math.sin(0.07 * k), 0.3 * math.cos(0.05 * k), 0.0, 0.1))

    config = dict(checkpoint_interval=1.3)
    reference = Selector(td_config(), seed=3)
    drive(reference, range(0, 200))
    saved = Selector(td_config(checkpoint_path=str(path), **config), seed=3)
    drive(saved, range(0, 140))                      # last checkpoint mid-decision, at 6.5 s
    assert json.loads(path.read_text())['learner']['td'] is not None
    restarted = Selector(td_config(checkpoint_path=str(path), **config), seed=3)
    drive(restarted, range(131, 200))
    assert np.array_equal(restarted.matrix(), reference.matrix())


def test_td_credit_is_refused_for_the_neural_policy_and_must_name_sources():
    with pytest.raises(ValueError, match='matrix policy'):
        Selector(td_config(policy='neural'))
    with pytest.raises(ValueError, match="td_credit: reinforcement source 'calm'"):
        Selector(td_config(td_credit=('calm',)))
    with pytest.raises(ValueError, match=r"\['relief'\] are in both trace_credit and td_credit"):
        Selector(td_config(trace_credit=('valence', 'relief')))

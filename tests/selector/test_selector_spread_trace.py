"""Credit spread to neighbouring boxes, the valence-change source and its eligibility trace."""
import json
import math

import numpy as np
import pytest

from emobot_selector.layout import MatrixLayout
from emobot_selector.reinforcement import ReinforcementConfig, ReinforcementSources
from emobot_selector.selector import Selector, SelectorConfig

DT = 0.05
DRIVES4 = ('fatigue', 'hunger', 'homesickness', 'curiosity')
CALM = {'fear': 0.0, 'anger': 0.0, 'boredom': 0.0, 'happiness': 0.0}


def test_spread_kernel_weights_by_distance_in_level_steps():
    layout = MatrixLayout(DRIVES4, behaviours=('orbit',))
    assert np.array_equal(layout.spread_kernel(0.0), np.eye(256))
    kernel = layout.spread_kernel(1.0)
    box = layout.box_index(('L', 'H', 'L', 'H'))
    assert kernel[box, box] == 1.0
    assert kernel[box, layout.box_index(('H', 'H', 'L', 'H'))] == pytest.approx(math.exp(-0.5))
    assert kernel[box, layout.box_index(('H', 'vH', 'L', 'H'))] == pytest.approx(math.exp(-1.0))
    assert kernel[box, layout.box_index(('vH', 'H', 'L', 'H'))] == pytest.approx(math.exp(-2.0))
    assert np.array_equal(kernel, kernel.T)
    with pytest.raises(ValueError, match='sigma'):
        layout.spread_kernel(-1.0)


def punished(spread):
    """Fig. 10 matrix; one human punishment, credited to the pair of 1.5 s earlier."""
    sel = Selector(SelectorConfig(credit_spread=spread, weights={'human': 1.0}), seed=1)
    values = {'fatigue': 0.25, 'hunger': 0.25, 'homesickness': -0.25, 'curiosity': 0.25}
    before = sel.matrix()
    for k in range(60):
        sel.step(k * DT, values)
    sel.reward(59 * DT, -1.0)
    sel.step(60 * DT, values)
    return sel, before, sel.matrix() - before


def test_a_punishment_reaches_the_same_behaviour_in_the_neighbouring_boxes():
    sel, before, change = punished(0.0)
    box, index = sel.decision.box, sel.decision.index
    # punish_step 2, the box alone
    assert np.count_nonzero(change) == 1 and change[box, index] == -2.0

    sel, before, change = punished(1.0)
    kernel = sel.layout.spread_kernel(1.0)
    expected = np.clip(before[:, index] - 2.0 * kernel[box], 0.0, 1000.0) - before[:, index]
    assert np.allclose(change[:, index], expected)
    assert change[box, index] == -2.0
    others = np.delete(change, index, axis=1)
    assert not others.any()                          # other behaviours untouched
    assert np.count_nonzero(change[:, index]) > 200  # nearly every box, a little


def test_valence_change_telescopes():
    sources = ReinforcementSources(ReinforcementConfig())
    states = [CALM, dict(CALM, happiness=0.4), dict(CALM, happiness=0.4, fear=0.2),
              dict(CALM, anger=-0.2)]
    changes = [sources.update(k * DT, DT, values, None, wanted={'valence'}).get('valence', 0.0)
               for k, values in enumerate(states)]
    assert changes == pytest.approx([0.0, 0.1, -0.05, -0.0])
    assert sum(changes) == pytest.approx((0.0 - (-0.2)) / 4.0)              # V(end) - V(start)
    # no emotions, no signal
    assert 'valence' not in sources.update(9.0, DT, {'fatigue': 0.0}, None)


def valence_selector(tau=2.0, spread=0.0, rule='softmax', **overrides):
    config = SelectorConfig(axes=('hunger',), behaviours=('braitenberg_3b', 'wall_follow_right'),
                            init='random', init_low=50.0, init_high=50.0, min_dwell=0.0,
                            reward_step=1.0, punish_step=1.0, rule=rule,
                            weights={'valence': 100.0}, trace_tau=tau, credit_spread=spread,
                            **overrides)
    return Selector(config, seed=1)


def ten_seconds_low_then_one_high(sel):
    """Hunger vL 10 s, then H 1 s, calm emotions (valence unchanged); then valence +0.25."""
    t = 0.0
    for k in range(220):
        t = k * DT
        sel.step(t, dict(CALM, hunger=-0.8 if k < 200 else 0.2))
    before = sel.matrix()
    sel.step(t + DT, dict(CALM, hunger=0.2, happiness=1.0))  # valence +0.25: 100 × 0.25 = 25
    return sel.matrix() - before


def test_the_trace_credits_the_boxes_of_the_last_seconds_centred_on_the_rules_expectation():
    sel = valence_selector(tau=2.0)  # softmax over equal priorities: each behaviour expected half
    change = ten_seconds_low_then_one_high(sel)
    trace = sel.policy.trace
    vl, h = sel.layout.box_index(('vL',)), sel.layout.box_index(('H',))
    share_h = 1.0 - math.exp(-1.0 / 2.0)  # box H for the last 1.0 s
    assert trace[h].sum() == pytest.approx(share_h)
    assert trace[vl].sum() == pytest.approx((1.0 - share_h) * (1.0 - math.exp(-10.0 / 2.0)),
                                            rel=1e-3)
    assert np.allclose(change, 25.0 * (trace - 0.5 * trace.sum(axis=1, keepdims=True)))
    # a box's behaviours share what happened to the box
    assert np.allclose(change.sum(axis=1), 0.0)
    assert np.abs(change[h]).sum() > 0.0


def test_under_winner_takes_all_the_trace_teaches_nothing():
    """The winner is what the rule expected: centred credit is zero, learning needs exploration."""
    assert not ten_seconds_low_then_one_high(valence_selector(rule='wta')).any()


def test_the_trace_is_part_of_a_checkpoint(tmp_path):
    def drive(sel, ticks):
        for k in ticks:
            sel.step(round(k * DT, 9),
                     dict(CALM, hunger=math.sin(k / 15.0), happiness=math.cos(k / 7.0)))

    path = tmp_path / 'cp.json'
    first = valence_selector(checkpoint_path=str(path), checkpoint_interval=1.0)
    drive(first, range(0, 130))
    assert json.loads(path.read_text())['learner']['trace']
    reference = valence_selector()
    drive(reference, range(0, 121))
    restarted = valence_selector(checkpoint_path=str(path), checkpoint_interval=1.0)
    drive(reference, range(121, 200))
    drive(restarted, range(121, 200))
    assert np.array_equal(restarted.matrix(), reference.matrix())


def test_bad_trace_and_spread_settings_are_refused():
    with pytest.raises(ValueError, match='both current_credit and trace_credit'):
        SelectorConfig(current_credit=('valence',)).validate()
    with pytest.raises(ValueError, match='trace_tau'):
        SelectorConfig(trace_tau=0.0).validate()
    with pytest.raises(ValueError, match='credit_spread'):
        SelectorConfig(credit_spread=-0.5).validate()

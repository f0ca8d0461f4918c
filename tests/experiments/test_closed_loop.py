"""The closed loop of all cores in one process and its metrics."""
import math

import numpy as np
import pytest

from emobot_common.contract import INTERNAL_VALUES

from emobot_experiments.closed_loop import ClosedLoop, Metrics, Tick


class FixedSelector:
    """Always the same behaviour; records what the loop hands the selector."""

    def __init__(self, behaviour):
        self.behaviour, self.calls = behaviour, []

    def step(self, t, values, obs):
        self.calls.append((t, dict(values), obs))
        return self.behaviour


def test_ticks_follow_the_protocol_order_and_stamps():
    selector = FixedSelector('forward')
    loop = ClosedLoop(selector, seed=3)
    x0 = loop.sim.pose[0]
    ticks = []
    loop.run(2.0, ticks.append)
    period = loop.sim.period
    assert len(ticks) == loop.ticks == round(2.0 / period)
    stamps = [t for t, _, _ in selector.calls]
    assert stamps == pytest.approx([k * period for k in range(len(ticks))])
    assert all(set(values) == set(INTERNAL_VALUES) for _, values, _ in selector.calls)
    assert selector.calls[-1][2].contact_count == loop.sim.contacts
    assert all(t.behaviour == 'forward' for t in ticks)
    assert ticks[-1].v > 0.0 and loop.sim.pose[0] - x0 > 0.2        # it did drive forward
    fatigue = [values['fatigue'] for _, values, _ in selector.calls]
    assert fatigue[-1] > fatigue[5]                                   # eq. (1): moving makes tired


def test_same_seed_same_run_and_a_resting_robot_stays():
    poses = []
    for _ in range(2):
        loop = ClosedLoop(FixedSelector('random_move'), seed=7)
        loop.run(3.0)
        poses.append(loop.sim.pose)
    assert poses[0] == poses[1]
    loop = ClosedLoop(FixedSelector('sit_and_rest'), seed=7)
    start = loop.sim.pose
    loop.run(2.0)
    assert np.allclose(loop.sim.pose[:2], start[:2], atol=1e-3)
    with pytest.raises(ValueError):
        loop.run(math.nan)


def _tick(stamp, food=False, contacts=0, **values):
    named = dict.fromkeys(INTERNAL_VALUES, 0.0)
    named.update(values)
    return Tick(stamp, named, 'forward', food, False, contacts, 0.0, 0.0)


def test_a_mixing_loop_blends_the_selectors_shares_and_a_mismatch_is_refused():
    from emobot_selector.selector import Selector, SelectorConfig
    loop = ClosedLoop(Selector(SelectorConfig(controller='mix'), seed=1), seed=1, controller='mix')
    for _ in range(40):
        loop.tick()
    assert loop.bank.active == set(loop.selector.layout.behaviours)  # every behaviour has a share
    with pytest.raises(ValueError, match='mix'):
        ClosedLoop(Selector(SelectorConfig(), seed=1), controller='mix')
    with pytest.raises(ValueError, match='mix'):
        ClosedLoop(Selector(SelectorConfig(controller='mix'), seed=1))


def test_metrics_count_rising_edges_and_rates():
    metrics = Metrics()
    metrics.add(
        _tick(0.0, contacts=2, fatigue=0.4, hunger=-0.4, fear=-0.1, anger=-0.1, boredom=-0.1))
    metrics.add(_tick(0.05, food=True, contacts=3, anger=0.3))
    metrics.add(_tick(0.10, food=True, contacts=3, happiness=-0.1))
    metrics.add(_tick(0.15, food=False, contacts=4, fear=0.2))
    summary = metrics.summary(0.05)
    hours = 4 * 0.05 / 3600.0
    assert summary['food_per_hour'] == pytest.approx(1 / hours)
    assert summary['contacts_per_hour'] == pytest.approx(2 / hours)
    assert summary['mean_abs_drive'] == pytest.approx(0.8 / 4 / 4)
    # good (the selector's definition): fear, anger, boredom < 0.25 and happiness >= 0 -- the first
    # and the last tick; anger 0.3 and happiness -0.1 are not
    assert summary['good_emotion_fraction'] == pytest.approx(0.5)
    with pytest.raises(ValueError):
        Metrics().summary(0.05)

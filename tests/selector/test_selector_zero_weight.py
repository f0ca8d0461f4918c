"""A reinforcement source of weight 0 is not computed, and that changes nothing.

The Selector asks ReinforcementSources only for the sources whose weight is not 0;
the objective function (closeness over the 18 ranges, every tick) is then skipped.
The reference here is the computation of every source, which is what the Selector
did before: forcing `wanted` to all sources must give the very same decisions,
priorities, update count and source state over a scripted run that exercises every
source (contacts, Food and Home edges, unwanted emotions, the periodic timer,
human rewards).
"""
import math

import numpy as np
import pytest

from emobot_common.contract import IR_MIN_RANGE, NUM_IR

from emobot_selector import reinforcement
from emobot_selector.reinforcement import (
    SOURCES,
    ReinforcementConfig,
    ReinforcementInput,
    ReinforcementSources,
)
from emobot_selector.selector import Selector, SelectorConfig

DT = 0.05
DRIVES = ('fatigue', 'hunger', 'homesickness', 'curiosity')
EMOTIONS = ('fear', 'anger', 'boredom', 'happiness')


def scripted_tick(k):
    """Internal values and an observation for tick k: every source speaks now and then."""
    values = {name: 0.95 * math.sin(0.011 * k * (i + 1) + i)
              for i, name in enumerate(DRIVES + EMOTIONS)}
    ranges = np.full(NUM_IR, math.inf)
    ranges[k % NUM_IR] = 0.1 + 0.5 * (1.0 + math.sin(0.07 * k))
    if k % 97 == 0:
        ranges[3] = -math.inf
    if k % 89 == 0:
        ranges[5] = math.nan
    obs = ReinforcementInput(food=(k // 40) % 3 == 0, home=(k // 55) % 4 == 0,
                             contact_count=float(k // 150), in_contact=k % 150 < 4, ranges=ranges,
                             v=0.2 * math.sin(0.05 * k), omega=math.cos(0.03 * k))
    return values, obs


def run(config, compute_everything, ticks=2400, seed=3):
    sel = Selector(config, seed=seed)
    if compute_everything:
        update = sel.sources.update
        sel.sources.update = lambda t, dt, values, obs, wanted=SOURCES: update(
            t, dt, values, obs, SOURCES)
    decisions = []
    for k in range(ticks):
        values, obs = scripted_tick(k)
        if k % 170 == 0:
            sel.reward(k * DT, 1.0 if k % 340 else -2.0)
        decisions.append((sel.step(k * DT, values, obs), sel.decision.box))
    return decisions, sel.matrix(), sel.updates, sel.sources.state()


CONFIGS = {
    'defaults (objective, emotion, periodic at 0)': {},
    'only the objective at 0': {'objective': 0.0, 'human': 1.0, 'events': 1.0, 'emotion': 0.5,
                                'periodic': 1.0},
    'everything but the objective at 0': {'objective': 1.0, 'human': 0.0, 'events': 0.0,
                                          'emotion': 0.0, 'periodic': 0.0},
    'all at 0': {name: 0.0 for name in SOURCES},
}


@pytest.mark.parametrize('weights', CONFIGS.values(), ids=CONFIGS.keys())
@pytest.mark.parametrize('rule', ['wta', 'proportional'])
def test_skipping_zero_weight_sources_gives_the_same_run_as_computing_them(weights, rule):
    def config():
        return SelectorConfig(
            rule=rule, min_dwell=0.2, weights=dict(SelectorConfig().weights, **weights),
            reinforcement=ReinforcementConfig(periodic_interval=7.0, good_max=0.3))
    skipped = run(config(), compute_everything=False)
    computed = run(config(), compute_everything=True)
    assert skipped[0] == computed[0]
    assert np.array_equal(skipped[1], computed[1])
    assert skipped[2] == computed[2] and skipped[3] == computed[3]
    if any(weights.get(name, SelectorConfig().weights[name]) for name in SOURCES):
        # the run did learn something: the comparison is not of two idle runs
        assert skipped[2] > 0


def test_the_objective_is_not_computed_while_its_weight_is_0(monkeypatch):
    calls = []
    real = reinforcement.closeness
    monkeypatch.setattr(reinforcement, 'closeness', lambda *a: calls.append(a) or real(*a))
    values, obs = scripted_tick(1)
    Selector(SelectorConfig(), seed=0).step(0.0, values, obs)
    assert calls == []
    Selector(SelectorConfig(weights=dict(SelectorConfig().weights, objective=1.0)),
             seed=0).step(0.0, values, obs)
    assert len(calls) == 1


def test_sources_left_out_still_follow_their_inputs():
    """Edge detectors and the timer move on whatever is wanted, so a state saved with some weights
    at 0 continues exactly as one saved with every source on."""
    some, every = (ReinforcementSources(ReinforcementConfig()),
                   ReinforcementSources(ReinforcementConfig()))
    for k in range(300):
        values, obs = scripted_tick(k)
        got = some.update(k * DT, DT, values, obs, wanted={'human'})
        assert got == {}
        every.update(k * DT, DT, values, obs)
    assert some.state() == every.state()


def test_closeness_is_that_of_the_nearest_valid_reading():
    """closeness() takes the nearest reading, not the worst: same number, reading by reading."""
    rng = np.random.default_rng(4)
    for _ in range(500):
        ranges = rng.uniform(0.0, 1.0, NUM_IR)
        ranges[rng.random(NUM_IR) < 0.2] = math.inf
        ranges[rng.random(NUM_IR) < 0.1] = math.nan
        worst = max([0.0] + [min(1.0, max(0.0, (0.3 - r) / (0.3 - IR_MIN_RANGE)))
                             for r in ranges if not math.isnan(r)])
        assert reinforcement.closeness(ranges, 0.3) == worst
    assert reinforcement.closeness(np.full(NUM_IR, math.nan), 0.3) == 0.0

"""Credit: a reinforcement goes to the (box, behaviour) active credit_delay earlier (Fig. 11)."""
import pytest

from emobot_selector.credit import History
from emobot_selector.reinforcement import ReinforcementConfig, ReinforcementInput
from emobot_selector.selector import Selector, SelectorConfig

DT = 0.05
BEHAVIOURS = ('braitenberg_3b', 'wall_follow_right')


def test_history_at():
    history = History(horizon=1.5)
    assert history.at(0.0) is None
    for k in range(100):
        history.record(k * DT, k // 20, k % 2)
    entry = history.at(99 * DT - 1.5)
    assert entry[0] == pytest.approx(69 * DT)
    assert history.at(99 * DT)[0] == pytest.approx(99 * DT)
    assert history.at(-5.0) == history.at(0.0)      # before the kept history: the oldest entry
    assert len(history) <= 1.5 / DT + 2             # bounded by the horizon


def hunger_selector(**overrides):
    """One-axis Hunger matrix, WTA: Brb wins in box vL, WR in box H; only Food events reinforce."""
    settings = dict(axes=('hunger',), behaviours=BEHAVIOURS, init='random', init_low=50.0,
                    init_high=50.0, min_dwell=0.0, reward_step=1.0, punish_step=1.0,
                    weights={'events': 1.0})
    config = SelectorConfig(**dict(settings, **overrides))
    selector = Selector(config, seed=1)
    layout = selector.layout
    selector.policy.matrix.priorities[layout.box_index(('vL',))] = [60.0, 50.0]
    selector.policy.matrix.priorities[layout.box_index(('H',))] = [50.0, 60.0]
    return selector


def food_scenario(selector, food_at=3.0):
    """Hunger very low until t = 2 s, then high; Food is discovered at food_at. Returns the
    priorities before it."""
    before = None
    for k in range(int(round(food_at / DT)) + 1):
        t = k * DT
        if k == int(round(food_at / DT)):
            before = selector.policy.matrix.priorities.copy()
        hunger = -0.8 if k < 40 else 0.2
        selector.step(t, {'hunger': hunger},
                      ReinforcementInput(food=k >= int(round(food_at / DT))))
    return before, selector.policy.matrix.priorities


def test_food_reward_goes_to_the_pair_of_1_5_s_earlier():
    """Food at t = 3 s rewards the pair of t = 1.5 s (box vL, Brb), not the current one
    (box H, WR)."""
    selector = hunger_selector(credit_delay=1.5)
    before, after = food_scenario(selector)
    vl, h = selector.layout.box_index(('vL',)), selector.layout.box_index(('H',))
    assert selector.decision.behaviour == 'wall_follow_right'
    assert after[vl, 0] == before[vl, 0] + 1.0
    assert (after - before).sum() == 1.0
    assert after[h, 1] == before[h, 1]


def test_delay_zero_credits_the_current_pair():
    selector = hunger_selector(credit_delay=0.0)
    before, after = food_scenario(selector)
    h = selector.layout.box_index(('H',))
    assert after[h, 1] == before[h, 1] + 1.0
    assert (after - before).sum() == 1.0


def test_periodic_punishment_hits_the_current_pair_whatever_the_delay():
    selector = hunger_selector(credit_delay=1.5, weights={'periodic': 1.0},
                               reinforcement=ReinforcementConfig(periodic_interval=2.5))
    before, after = food_scenario(selector, food_at=2.5)
    h = selector.layout.box_index(('H',))
    assert after[h, 1] == before[h, 1] - 1.0       # WR in box H was active at 2.45 s
    assert (after - before).sum() == -1.0


def test_punishment_and_reward_step_sizes():
    selector = hunger_selector(credit_delay=0.0, reward_step=3.0, punish_step=0.5,
                               weights={'human': 2.0})
    selector.step(0.0, {'hunger': 0.2})
    selector.reward(0.0, 1.0)
    selector.step(DT, {'hunger': 0.2})
    h = selector.layout.box_index(('H',))
    assert selector.policy.matrix.priorities[h, 1] == 60.0 + 3.0 * 2.0
    selector.reward(DT, -4.0)
    selector.step(2 * DT, {'hunger': 0.2})
    assert selector.policy.matrix.priorities[h, 1] == 66.0 - 0.5 * 2.0 * 4.0

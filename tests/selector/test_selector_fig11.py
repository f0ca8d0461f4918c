"""The learning set-up of Fig. 11 (paper-readings §4), closed around a toy world.

One axis (Hunger), two actions (Brb, WR), priorities uniformly random in [95, 100],
winner-takes-all; every 30 s the current action in the current box is punished,
each Food discovery rewards the action in the box of 1.5 s earlier. The world is
not the paper's arena: here wall following passes the Food lights three times as
often as Braitenberg (a Poisson process), and Hunger follows equation (2) as read
in paper-readings §1 (+Δt/60 s, −2/3 per discovery). The selector should learn
what this world rewards: WR in every box the robot visits.
"""
import numpy as np

from emobot_selector.reinforcement import ReinforcementConfig, ReinforcementInput
from emobot_selector.selector import Selector, SelectorConfig

DT = 0.05
RATE = {'braitenberg_3b': 1 / 60.0, 'wall_follow_right': 1 / 20.0}  # Food discoveries per second


def fig11_selector(seed):
    config = SelectorConfig(
        axes=('hunger',), behaviours=('braitenberg_3b', 'wall_follow_right'), init='random',
        init_low=95.0, init_high=100.0, rule='wta', min_dwell=0.0, credit_delay=1.5,
        reward_step=2.0, punish_step=2.0, weights={'events': 1.0, 'periodic': 1.0},
        reinforcement=ReinforcementConfig(periodic_interval=30.0, event_food=1.0,
                                          event_contact=0.0, event_home=0.0))
    return Selector(config, seed=seed)


def run(sel, minutes, seed):
    world = np.random.default_rng(seed)
    hunger, food_until, discoveries = 0.0, -1.0, 0
    visits = np.zeros(sel.layout.n_boxes, dtype=int)
    for k in range(int(minutes * 60 / DT)):
        t = k * DT
        behaviour = sel.step(t, {'hunger': hunger}, ReinforcementInput(food=t < food_until))
        visits[sel.decision.box] += 1
        hunger = min(1.0, hunger + DT / 60.0)
        if t >= food_until and world.random() < RATE[behaviour] * DT:
            discoveries += 1
            food_until = t + 1.0                    # the light is seen for a second
            hunger = max(-1.0, hunger - 2.0 / 3.0)
    return discoveries, visits


def test_fig11_learning_favours_the_action_that_finds_food():
    # learnt: the visited boxes where the random start favoured Brb, which learning turned round
    learnt = 0
    for seed in (1, 2, 3):
        sel = fig11_selector(seed)
        initial = sel.winners()
        discoveries, visits = run(sel, 20.0, seed)
        assert discoveries > 20                      # rewards happened...
        assert sel.updates > discoveries + 30        # ...and the 40 periodic punishments
        # the boxes visited for more than 30 s
        visited = [box for box in range(sel.layout.n_boxes) if visits[box] > 30 * 20]
        assert visited
        assert all(sel.winners()[box] == 'wall_follow_right' for box in visited), (
            seed, initial, sel.winners(), visits)
        learnt += sum(initial[box] == 'braitenberg_3b' for box in visited)
    assert learnt >= 2

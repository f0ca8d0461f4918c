"""The Selector core: re-sent stamps of the tick protocol, dwell, human reward, checkpoints."""
import json
import math
import os

import numpy as np
import pytest

from emobot_selector.reinforcement import ReinforcementConfig, ReinforcementInput
from emobot_selector.selector import Selector, SelectorConfig

DT = 0.05
CALM = {'fatigue': -0.8, 'hunger': -0.8, 'homesickness': -0.8, 'curiosity': -0.8}


def wandering_values(k):
    """A deterministic walk through the drive space that visits many boxes."""
    return {name: math.sin(0.013 * k * (i + 1) + i) for i, name in enumerate(CALM)}


def test_default_is_fig10_winner_takes_all():
    sel = Selector(SelectorConfig(), seed=0)
    assert sel.step(0.0, CALM) == 'braitenberg_3b'
    assert sel.decision.box_label == 'fatigue=vL,hunger=vL,homesickness=vL,curiosity=vL'
    assert sel.decision.priorities.max() == 100.0


def test_weights_are_one_hot_when_switching_and_the_boxs_shares_when_mixing():
    switching = Selector(SelectorConfig(), seed=0)
    mixing = Selector(SelectorConfig(controller='mix'), seed=0)
    behaviours = switching.layout.behaviours
    for sel in (switching, mixing):
        assert sel.step(0.0, CALM) == 'braitenberg_3b'  # the decision is the rule's in both
    one_hot = switching.weights()
    assert one_hot.sum() == 1.0 and one_hot[behaviours.index('braitenberg_3b')] == 1.0
    graded = mixing.weights()
    assert graded.sum() == pytest.approx(1.0) and (graded > 0.0).sum() == len(behaviours)
    assert graded[behaviours.index('braitenberg_3b')] == pytest.approx(100.0 / (100.0 + 9 * 10.0))
    with pytest.raises(ValueError, match='controller'):
        Selector(SelectorConfig(controller='blend'))


def test_same_stamp_returns_the_cached_decision_and_does_not_learn():
    sel = Selector(
        SelectorConfig(weights={'periodic': 1.0},
                       reinforcement=ReinforcementConfig(periodic_interval=DT)), seed=0)
    sel.step(0.0, CALM)
    first = sel.step(DT, CALM)
    matrix = sel.matrix()
    assert sel.step(DT, dict(CALM, fatigue=0.9)) == first       # re-sent tick: same answer
    assert np.array_equal(sel.matrix(), matrix)


def test_time_going_back_keeps_the_matrix_and_restarts_the_clock():
    """A new run (or episode) on a learnt matrix: stamps start again from 0."""
    sel = Selector(
        SelectorConfig(weights={'periodic': 1.0},
                       reinforcement=ReinforcementConfig(periodic_interval=1.0), credit_delay=0.0),
        seed=0)
    for k in range(50):
        sel.step(k * DT, CALM)
    learnt = sel.matrix()
    # punished at 1 s and 2 s
    assert learnt.sum() == Selector(SelectorConfig(), seed=0).matrix().sum() - 2 * 2.0
    assert sel.step(0.0, CALM) == 'braitenberg_3b'
    assert sel.clock_restarts == 1
    assert np.array_equal(sel.matrix(), learnt)
    for k in range(1, 20):                  # the periodic timer starts again: nothing before 1 s
        sel.step(k * DT, CALM)
    assert np.array_equal(sel.matrix(), learnt)
    sel.step(1.0, CALM)
    assert sel.matrix().sum() == learnt.sum() - 2.0


def test_min_dwell_holds_a_decision():
    config = SelectorConfig(rule='proportional', min_dwell=0.5, init='random', init_low=1.0,
                            init_high=1.0)
    sel = Selector(config, seed=4)
    choices = [sel.step(k * DT, CALM) for k in range(200)]
    switches = [k for k in range(1, 200) if choices[k] != choices[k - 1]]
    assert switches, 'exploration with equal priorities must switch sometimes'
    assert all(k % 10 == 0 for k in switches)          # only at decisions, every 0.5 s = 10 ticks


def test_no_dwell_redecides_every_tick():
    sel = Selector(
        SelectorConfig(rule='proportional', min_dwell=0.0, init='random', init_low=1.0,
                       init_high=1.0), seed=4)
    choices = [sel.step(k * DT, CALM) for k in range(200)]
    assert any(choices[k] != choices[k - 1] for k in range(1, 200) if k % 10)


def test_same_seed_same_run_different_seed_different_run():
    def run(seed):
        sel = Selector(SelectorConfig(rule='proportional', min_dwell=0.0), seed=seed)
        return [sel.step(k * DT, wandering_values(k)) for k in range(300)]
    assert run(5) == run(5)
    assert run(5) != run(6)


def test_human_reward_is_dropped_when_not_finite_and_clipped_beyond_the_bound():
    sel = Selector(SelectorConfig(reward_bound=2.0, credit_delay=0.0, reward_step=1.0), seed=0)
    sel.step(0.0, CALM)
    assert sel.reward(0.0, math.nan) is None
    assert sel.reward(0.0, math.inf) is None
    assert sel.reward(0.0, 5.0) == 2.0
    assert sel.reward(0.0, -0.5) == -0.5
    before = sel.matrix()
    sel.step(DT, CALM)
    change = sel.matrix() - before
    # reward_step 1, punish_step 2 (default)
    assert change.sum() == pytest.approx(2.0 * 1.0 - 0.5 * 2.0)
    assert np.count_nonzero(change) == 1                        # box vL.., braitenberg_3b


def test_human_reward_waits_for_the_next_tick():
    sel = Selector(SelectorConfig(credit_delay=0.0), seed=0)
    sel.step(0.0, CALM)
    before = sel.matrix()
    sel.reward(0.0, 1.0)
    assert np.array_equal(sel.matrix(), before)
    sel.step(DT, CALM)
    assert sel.matrix().sum() == before.sum() + 1.0


def test_priorities_are_clamped():
    sel = Selector(
        SelectorConfig(credit_delay=0.0, priority_min=0.0, priority_max=105.0, reward_bound=100.0),
        seed=0)
    sel.step(0.0, CALM)
    sel.reward(0.0, 100.0)
    sel.step(DT, CALM)
    assert sel.decision.priorities.max() == 105.0
    for k in range(2, 6):
        sel.reward(k * DT, -100.0)
        sel.step(k * DT, CALM)
    assert sel.matrix().min() == 0.0


def test_reset_restores_the_initial_matrix():
    config = SelectorConfig(init='random', weights={'periodic': 1.0},
                            reinforcement=ReinforcementConfig(periodic_interval=0.5))
    sel = Selector(config, seed=2)
    initial = sel.matrix()
    for k in range(100):
        sel.step(k * DT, wandering_values(k))
    assert not np.array_equal(sel.matrix(), initial)
    sel.reset()
    assert np.array_equal(sel.matrix(), initial)
    assert sel.decision is None


def test_bad_config_is_refused_with_a_message():
    with pytest.raises(ValueError, match="'rule' = 'greedy': must be one of"):
        Selector(SelectorConfig(rule='greedy'))
    with pytest.raises(ValueError, match="weight_joy: 'joy' is not one of"):
        Selector(SelectorConfig(weights={'joy': 1.0}))
    with pytest.raises(ValueError, match='Fig. 10'):
        Selector(SelectorConfig(axes=('hunger',)))
    with pytest.raises(ValueError, match='not one of the configured behaviours'):
        # Fig. 10 needs the others
        Selector(SelectorConfig(behaviours=('braitenberg_3b', 'wall_follow_right')))


def test_nan_internal_value_is_an_error_naming_it():
    sel = Selector(SelectorConfig(), seed=0)
    with pytest.raises(ValueError, match="'hunger' is nan"):
        sel.step(0.0, dict(CALM, hunger=math.nan))


# --- checkpoints --------------------------------------------------------------------------------
def learning_config(path, **extra):
    return SelectorConfig(rule='proportional', min_dwell=0.0, init='random',
                          checkpoint_path=str(path), checkpoint_interval=1.0,
                          weights={'periodic': 1.0, 'events': 1.0},
                          reinforcement=ReinforcementConfig(periodic_interval=0.3), **extra)


def drive(sel, ticks):
    for k in ticks:
        sel.step(round(k * DT, 9), wandering_values(k), ReinforcementInput(food=(k % 37) < 3))


def test_checkpoint_written_every_interval_and_restart_continues(tmp_path):
    path = tmp_path / 'cp.json'
    sel = Selector(learning_config(path), seed=9)
    drive(sel, range(0, 130))            # 6.45 s: checkpoints at 1, 2, ..., 6 s
    stamp = json.loads(path.read_text())['learner']['stamp']
    assert stamp == pytest.approx(6.0)

    # the uninterrupted run, for comparison
    reference = Selector(learning_config(tmp_path / 'other.json'), seed=9)
    drive(reference, range(0, 121))      # up to the checkpoint's stamp, 6.0 s
    restarted = Selector(learning_config(path), seed=9)
    assert restarted.restored_from == str(path)
    assert np.array_equal(restarted.matrix(), reference.matrix())

    # both continue identically: delayed credit (the Food events) reaches into the saved history
    drive(reference, range(121, 200))
    drive(restarted, range(121, 200))
    assert np.array_equal(restarted.matrix(), reference.matrix())
    assert restarted.decision.behaviour == reference.decision.behaviour


def test_checkpoint_of_another_layout_is_refused(tmp_path):
    path = tmp_path / 'cp.json'
    Selector(learning_config(path), seed=1).save(str(path))
    with pytest.raises(ValueError, match=r"axes: configured \['hunger'\], file has \['fatigue'"):
        Selector(learning_config(path, axes=('hunger',)), seed=1)


def test_no_temporary_files_left(tmp_path):
    path = tmp_path / 'cp.json'
    sel = Selector(learning_config(path), seed=1)
    drive(sel, range(0, 100))
    assert os.listdir(tmp_path) == ['cp.json']


def test_pure_punishment_teaches_the_robot_to_avoid_an_action():
    """Paper §6.3: a trainer who only punishes one action makes it (almost) vanish in about 10 min.

    Exploration (proportional) over Fig. 10's behaviours while the drives cycle
    through the same 54 boxes once a minute; the trainer watches and, 0.5 s after
    seeing escape (its reaction time, = credit_delay), punishes with -10.
    """
    config = SelectorConfig(rule='proportional', min_dwell=0.5, credit_delay=0.5, punish_step=5.0,
                            weights={'human': 1.0})
    sel = Selector(config, seed=2)
    ticks_per_minute = int(60 / DT)
    due = []

    def minute(m):
        count = 0
        for k in range(m * ticks_per_minute, (m + 1) * ticks_per_minute):
            t = k * DT
            phase = 2 * math.pi * k / ticks_per_minute
            behaviour = sel.step(t, {name: 0.95 * math.sin(phase * (i + 1) + i)
                                     for i, name in enumerate(CALM)})
            if due and t >= due[0] - 1e-9:
                sel.reward(t, -10.0)
                due.pop()
            if behaviour == 'escape':
                count += 1
                if not due:
                    due.append(t + 0.5)
        return count

    untrained = minute(0)
    for m in range(1, 10):
        minute(m)
    trained = [minute(m) for m in range(10, 15)]
    assert untrained > 100                                   # about 11 % of the time at first
    assert sum(trained) / len(trained) < untrained / 5, (untrained, trained)


def test_hysteresis_stops_the_rest_move_chatter_at_fatigue_zero():
    """Fatigue as equation (1) reads it (paper-readings §1) under Fig. 10: without hysteresis the
    robot alternates between resting and moving every min_dwell; with it, once per excursion."""
    def switches(hysteresis):
        sel = Selector(SelectorConfig(hysteresis=hysteresis, min_dwell=0.5), seed=0)
        fatigue, changes = 0.0, 0
        for k in range(int(120 / DT)):
            values = {'fatigue': fatigue, 'hunger': -0.8, 'homesickness': -0.8, 'curiosity': -0.8}
            behaviour = sel.step(k * DT, values)
            changes += sel.decision.changed and k > 0
            resting = behaviour == 'sit_and_rest'
            fatigue += -DT / 40.0 if resting else DT / 120.0
        return changes
    plain, held = switches(0.0), switches(0.05)
    assert plain > 100
    assert held < plain / 5     # measured: 119 switches in 120 s without, 13 with h = 0.05
    assert held >= 4            # it still rests and moves, only less often

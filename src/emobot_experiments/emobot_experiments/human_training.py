"""A scripted human trainer teaches the robot to avoid one behaviour
(paper §6.3: "approx 5-10 minutes").

The robot runs the designed Fig. 10 matrix with winner-takes-all selection; the
only reinforcement is the human one (the selector's 'human' source, weight 1),
spread over drive space by `credit_spread` (the selector's parameter; 0 gives the
paper's one box).
The trainer watches the selected behaviour and, whenever the chosen one is
active, decides to press "punish" (at most once every `press_interval` seconds);
the press comes `reaction` seconds after what it judges and calls the selector
core's reward(t, −1): the same path the `reward` topic takes in the node. The
selector credits it, as it credits any human reward, to the pair active
`credit_delay` earlier; the trainer's reaction time is the selector's credit
delay (1.5 s), so a press lands on the pair the trainer saw.

Minutes to avoid: the simulated time of the last tick on which the behaviour
was still selected, provided it then stayed unselected for at least `hold`
seconds until the end of the run; otherwise the run did not learn to avoid it
and counts as longer than the run in the median. Training minutes: the same
from the first tick the behaviour was selected (the trainer cannot teach before
the robot shows it; under the regulated drives Fig. 10 may first choose it late).
"""
from collections import deque
import os

import numpy as np

from emobot_experiments.closed_loop import ClosedLoop
from emobot_experiments.framework import ExperimentError, save_figure
from emobot_selector.selector import Selector, SelectorConfig

NAME = 'human_training'
DESCRIPTION = ('A scripted trainer punishes one behaviour through the reward path until it is '
               'avoided')
DEFAULT_SEEDS = 10
HEADLINE = ('minutes_to_avoid_median', 'training_minutes_median', 'avoided_runs', 'runs')
PARAMS = {
    'target': 'wall_follow_right',  # the behaviour the trainer punishes
    'duration': 1800.0,             # simulated seconds a run
    'hold': 300.0,                  # s the behaviour must stay unselected to count as avoided
    'press_interval': 2.0,          # s between the trainer's key presses while it is active
    'reaction': 1.5,                # s from seeing the behaviour to the press (credit_delay)
    'punishment': -5.0,             # the value the trainer sends (scaled by punish_step);
                                    # teleop_reward's size keys reach 10
    'assigned_priority': 100.0,     # Fig. 10: priority of a box's designed behaviour (default)
    'unassigned_priority': 10.0,    # Fig. 10: priority of the others (the selector's default)
    'credit_spread': 10.0,          # σ in level steps (0 = the paper's box): the trainer judges
                                    # what the robot does, not its drives, which it cannot see;
                                    # with 10 a press reaches every box of the 4-level drive
                                    # space with >= 83 % of its weight
    'world': 'default',
    'first_seed': 1,
}


def selector_config(params) -> SelectorConfig:
    return SelectorConfig(rule='wta', assigned_priority=params['assigned_priority'],
                          unassigned_priority=params['unassigned_priority'],
                          credit_spread=params['credit_spread'],
                          weights={'objective': 0.0, 'human': 1.0, 'events': 0.0,
                                   'emotion': 0.0, 'periodic': 0.0})


def tasks(params, seeds):
    bank = selector_config(params).behaviours
    if params['target'] not in bank:
        raise ExperimentError(
            f"target {params['target']!r} is not in the selector's bank {list(bank)}")
    if not params['assigned_priority'] > params['unassigned_priority']:
        raise ExperimentError(
            'assigned_priority must exceed unassigned_priority, or Fig. 10 is not what wins')
    if not (params['duration'] > params['hold'] > 0.0 and params['press_interval'] > 0.0
            and params['reaction'] >= 0.0):
        raise ExperimentError('need duration > hold > 0, press_interval > 0 and reaction >= 0')
    try:
        selector_config(params).validate()
    except ValueError as error:
        raise ExperimentError(str(error)) from None
    if not params['punishment'] < 0.0:
        raise ExperimentError('punishment must be negative')
    return [dict(params, seed=params['first_seed'] + i) for i in range(seeds)]


def run_task(task):
    selector = Selector(selector_config(task), seed=task['seed'])
    loop = ClosedLoop(selector, world=task['world'], seed=task['seed'])
    target = task['target']
    state = {'next_press': 0.0, 'first_seen': None, 'last_seen': None, 'presses': 0,
             'on_target': 0, 'share': []}
    pending = deque()           # times of the presses decided on, each `reaction` after it
    minute = {'ticks': 0, 'target': 0}

    def on_tick(tick):
        while pending and pending[0] <= tick.stamp + 1e-9:
            pending.popleft()
            selector.reward(tick.stamp, task['punishment'])
            state['presses'] += 1
            # the pair the selector will credit it to (the one active credit_delay before)
            credited = selector.history.at(tick.stamp - selector.config.credit_delay)
            state['on_target'] += selector.layout.behaviours[credited[2]] == target
        if tick.behaviour == target:
            if state['first_seen'] is None:
                state['first_seen'] = tick.stamp
            state['last_seen'] = tick.stamp
            minute['target'] += 1
            if tick.stamp >= state['next_press'] - 1e-9:
                pending.append(tick.stamp + task['reaction'])
                state['next_press'] = tick.stamp + task['press_interval']
        minute['ticks'] += 1
        if minute['ticks'] * loop.sim.period >= 60.0 - 1e-9:
            state['share'].append(minute['target'] / minute['ticks'])
            minute['ticks'] = minute['target'] = 0

    loop.run(task['duration'], on_tick)
    end = loop.sim.time
    first, last = state['first_seen'], state['last_seen']
    avoided = last is None or end - last >= task['hold']
    return {'seed': task['seed'], 'avoided': avoided,
            'minutes_to_avoid': (0.0 if last is None else last / 60.0) if avoided else None,
            'first_seen_minutes': None if first is None else first / 60.0,
            'training_minutes': ((0.0 if last is None else (last - first) / 60.0)
                                 if avoided else None),
            'presses': state['presses'], 'presses_on_target': state['on_target'],
            'share_per_minute': state['share']}


def summarise(params, seeds, results):
    # A run that never avoided the behaviour counts as longer than any that did; a
    # median that falls on such a run is unknown (null), not the median of the rest.
    minutes = [r['minutes_to_avoid'] if r['avoided'] else np.inf for r in results]
    median = float(np.median(minutes))
    training = float(
        np.median([r['training_minutes'] if r['avoided'] else np.inf for r in results]))
    return {
        'target': params['target'],
        'runs': len(results),
        'avoided_runs': sum(r['avoided'] for r in results),
        'minutes_to_avoid_median': round(median, 2) if np.isfinite(median) else None,
        'minutes_to_avoid': [
            None if r['minutes_to_avoid'] is None else round(r['minutes_to_avoid'], 2)
            for r in results],
        'presses': [r['presses'] for r in results],
        'presses_on_target': [r['presses_on_target'] for r in results],
        'training_minutes_median': round(training, 2) if np.isfinite(training) else None,
        'training_minutes': [
            None if r['training_minutes'] is None else round(r['training_minutes'], 2)
            for r in results],
        'first_seen_minutes': [
            None if r['first_seen_minutes'] is None else round(r['first_seen_minutes'], 2)
            for r in results],
        'paper': {'minutes_to_avoid': '5-10'},
    }


def figures(params, summary, results, out_dir):
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.6))
    for result in results:
        share = result['share_per_minute']
        ax.plot(np.arange(1, len(share) + 1), share, lw=1, alpha=0.7)
    ax.axvspan(5, 10, color='tab:green', alpha=0.12, label='paper: 5-10 min')
    ax.set_xlabel('simulated minute')
    ax.set_ylabel(f'share of ticks with {params["target"]}')
    median = summary['minutes_to_avoid_median']
    ax.set_title(f'Scripted trainer punishing {params["target"]}: median '
                 f'{"not reached" if median is None else f"{median:.1f} min"} '
                 f'({summary["avoided_runs"]}/{summary["runs"]} runs)', fontsize=9)
    ax.legend(fontsize=8)
    return [save_figure(fig, os.path.join(out_dir, 'human_training.png'))]

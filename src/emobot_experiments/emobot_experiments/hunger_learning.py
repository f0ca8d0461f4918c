"""The learning experiment behind the paper's Fig. 11 (paper-readings §4), in the simulated arena.

One axis (Hunger, 4 boxes), two behaviours (braitenberg_3b, wall_follow_right),
priorities drawn uniformly from [95, 100], winner-takes-all selection. Every 30 s
the current behaviour in the current box is punished (the selector's 'periodic'
source, credited to the current pair); each Food discovery rewards the behaviour
that was active in the box of 1.5 s earlier (the 'events' source with only Food
counting, credit_delay 1.5 s). All of it is the selector core's own learning; this
module only configures it, runs the closed loop and reads the matrix.
A run succeeds when, after the run, braitenberg_3b wins in the very-low-Hunger box
and wall_follow_right in the other three, as in the paper.

Whether the learning does what it is meant to is judged apart from the paper's
result (`forager_agreement`): box by box and seed by seed, is the learned winner
the behaviour that earned more Food per active second in that box in that run?
"""
from collections import deque
import os
import time

import numpy as np

from emobot_common.contract import LEVELS

from emobot_experiments.closed_loop import ClosedLoop
from emobot_experiments.framework import ExperimentError, save_figure
from emobot_selector.reinforcement import ReinforcementConfig
from emobot_selector.selector import Selector, SelectorConfig
from emobot_sim.world import load_world

NAME = 'hunger_learning'
DESCRIPTION = 'Fig. 11: learning Braitenberg vs wall following right over the Hunger boxes'
DEFAULT_SEEDS = 10
HEADLINE = ('runs', 'success_rate', 'winner_matches_forager_rate', 'mean_wall_seconds_per_run')
BEHAVIOURS = ('braitenberg_3b', 'wall_follow_right')
EXPECTED = ('braitenberg_3b', 'wall_follow_right', 'wall_follow_right', 'wall_follow_right')
"""The paper's result, box by box in the order vL, L, H, vH of Hunger."""
VERDICTS = ('match', 'mismatch', 'tie-match', 'tie-mismatch', 'one-sided', 'short')
PARAMS = {
    'duration': 1200.0,            # simulated seconds a run (20 min)
    'world': 'default',
    'punish_interval': 30.0,       # s between periodic punishments
    'credit_delay': 1.5,           # s: Food rewards the pair active this long before
    'reward_step': 1.0,            # priority added per reward
    'punish_step': 2.0,            # priority taken per punishment
    'init_low': 95.0,
    'init_high': 100.0,
    'trace_interval': 5.0,         # s between samples of the priorities for the figure
    'path_interval': 1.0,          # s between samples of the ground-truth path for the figure
    'judge_min_seconds': 60.0,     # a box is judged when the run spent at least this long in it
    'judge_z': 2.0,                # ... and its two Food rates differ by > this many std. errors
    'first_seed': 1,
}


def forager_agreement(active, found, winners, min_seconds: float, z: float = 2.0) -> list:
    """One run's verdicts, box by box: is the learned winner the better forager there?

    active[box][behaviour]: seconds active; found[box][behaviour]: Food discoveries credited
    to it (within credit_delay after it was active); winners: the learned winner of each box.
    A box the run spent less than `min_seconds` in is not judged ('short'), nor one where a
    behaviour was never active ('one-sided': there is nothing to compare). Otherwise, with
    the Food rates r = n/T of the two behaviours, a difference is measurable when it exceeds
    z standard errors of a Poisson count, |r_a − r_b| > z·sqrt(n_a/T_a² + n_b/T_b²): the
    verdict is then 'match' when the winner is the one with the higher rate and 'mismatch'
    otherwise; a box where neither measurably earns more is a 'tie' (either winner is right),
    with 'tie-match' when the winner has at least the other's rate and 'tie-mismatch' when not.
    """
    verdicts = []
    for box, winner in enumerate(winners):
        seconds = np.asarray(active[box], float)
        if seconds.sum() < min_seconds:
            verdicts.append('short')
            continue
        if not np.all(seconds > 0.0):
            verdicts.append('one-sided')
            continue
        counts = np.asarray(found[box], float)
        rate = counts / seconds
        better = rate[BEHAVIOURS.index(winner)] >= rate.max()
        error = np.sqrt(np.sum(counts / seconds ** 2))
        measurable = abs(rate[0] - rate[1]) > z * error
        verdicts.append(('match' if better else 'mismatch') if measurable else
                        ('tie-match' if better else 'tie-mismatch'))
    return verdicts


def selector_config(params) -> SelectorConfig:
    return SelectorConfig(
        axes=('hunger',), behaviours=BEHAVIOURS, init='random',
        init_low=params['init_low'], init_high=params['init_high'], rule='wta',
        reward_step=params['reward_step'], punish_step=params['punish_step'],
        credit_delay=params['credit_delay'], current_credit=('periodic',),
        weights={'objective': 0.0, 'human': 0.0, 'events': 1.0, 'emotion': 0.0, 'periodic': 1.0},
        reinforcement=ReinforcementConfig(event_food=1.0, event_home=0.0, event_contact=0.0,
                                          periodic_interval=params['punish_interval']))


def tasks(params, seeds):
    if not (params['duration'] > 0.0 and params['trace_interval'] > 0.0
            and params['path_interval'] > 0.0):
        raise ExperimentError('duration, trace_interval and path_interval must be > 0')
    if not (params['judge_min_seconds'] >= 0.0 and params['judge_z'] >= 0.0):
        raise ExperimentError('judge_min_seconds and judge_z must be >= 0')
    try:
        selector_config(params).validate()
    except ValueError as error:
        raise ExperimentError(str(error)) from None
    return [dict(params, seed=params['first_seed'] + i) for i in range(seeds)]


def run_task(task):
    start = time.monotonic()
    selector = Selector(selector_config(task), seed=task['seed'])
    loop = ClosedLoop(selector, world=task['world'], seed=task['seed'])
    initial = selector.matrix().tolist()
    trace_t, trace_p = [0.0], [initial]
    state = {'next': task['trace_interval'], 'next_path': 0.0, 'food': None}
    path = []   # ground truth x, y and the behaviour's index, every path_interval
    # Diagnostics: seconds each behaviour was active in each box, and the Food
    # discoveries that followed it within credit_delay (what the reward credits).
    period = loop.sim.period
    recent = deque(maxlen=max(1, int(round(task['credit_delay'] / period)) + 1))
    active = np.zeros((len(LEVELS), len(BEHAVIOURS)))
    found = np.zeros((len(LEVELS), len(BEHAVIOURS)))

    def on_tick(tick):
        pair = (selector.decision.box, BEHAVIOURS.index(tick.behaviour))
        recent.append(pair)
        active[pair] += period
        if tick.food and state['food'] is False:
            found[recent[0]] += 1
        state['food'] = tick.food
        if tick.stamp >= state['next_path'] - 1e-9:
            x, y, _ = loop.sim.pose
            path.append([round(x, 3), round(y, 3), pair[1]])
            state['next_path'] += task['path_interval']
        if tick.stamp >= state['next'] - 1e-9:
            trace_t.append(tick.stamp)
            trace_p.append(selector.matrix().tolist())
            state['next'] += task['trace_interval']

    loop.run(task['duration'], on_tick)
    winners = selector.winners()
    return {'seed': task['seed'], 'winners': winners, 'success': tuple(winners) == EXPECTED,
            'initial': initial, 'final': selector.matrix().tolist(),
            'food_events': int(found.sum()), 'updates': selector.updates,
            'active_seconds': active.tolist(), 'food_credited': found.tolist(),
            'trace_t': trace_t, 'trace': trace_p, 'path': path,
            'wall_seconds': time.monotonic() - start}


def summarise(params, seeds, results):
    successes = [r['success'] for r in results]
    active = np.sum([r['active_seconds'] for r in results], axis=0)
    found = np.sum([r['food_credited'] for r in results], axis=0)
    with np.errstate(invalid='ignore', divide='ignore'):
        rate = np.where(active > 0, found / active, np.nan)
    initial_winners = [[BEHAVIOURS[int(np.argmax(row))] for row in r['initial']] for r in results]
    verdicts = [forager_agreement(r['active_seconds'], r['food_credited'], r['winners'],
                                  params['judge_min_seconds'], params['judge_z']) for r in results]
    flat = [v for run in verdicts for v in run]
    judged = [v for v in flat if v in ('match', 'mismatch')]
    compared = [v for v in flat if v in ('match', 'mismatch', 'tie-match', 'tie-mismatch')]
    return {
        'winner_matches_forager_rate': (round(judged.count('match') / len(judged), 4)
                                        if judged else None),
        'forager_judged_boxes': len(judged),
        'winner_has_higher_food_rate_rate': (round(sum(v in ('match', 'tie-match')
                                                       for v in compared) / len(compared), 4)
                                             if compared else None),
        'forager_compared_boxes': len(compared),
        'forager_verdicts_by_box': {level: {verdict: sum(run[i] == verdict for run in verdicts)
                                            for verdict in VERDICTS}
                                    for i, level in enumerate(LEVELS)},
        'runs': len(results),
        'success_rate': sum(successes) / len(results),
        'box_success_rate': {
            level: float(np.mean([r['winners'][i] == EXPECTED[i] for r in results]))
            for i, level in enumerate(LEVELS)},
        'time_share_by_box': {level: round(float(active[i].sum() / active.sum()), 4)
                              for i, level in enumerate(LEVELS)},
        'winner_kept_from_initial_by_box': {
            level: float(np.mean([r['winners'][i] == first[i]
                                  for r, first in zip(results, initial_winners)]))
            for i, level in enumerate(LEVELS)},
        'mean_wall_seconds_per_run': round(
            float(np.mean([r['wall_seconds'] for r in results])), 3),
        'expected_winners': dict(zip(LEVELS, EXPECTED)),
        'per_seed': [{'seed': r['seed'], 'success': r['success'],
                      'winners': dict(zip(LEVELS, r['winners'])), 'food_events': r['food_events'],
                      'forager_verdicts': dict(zip(LEVELS, v)),
                      'updates': r['updates'],
                      'final_priorities': {
                          level: dict(zip(BEHAVIOURS, [round(p, 2) for p in row]))
                          for level, row in zip(LEVELS, r['final'])}}
                     for r, v in zip(results, verdicts)],
        'foraging_by_box': {
            level: {name: {'active_seconds': round(float(active[i, j]), 1),
                           'food_per_minute': (None if np.isnan(rate[i, j])
                                               else round(60.0 * float(rate[i, j]), 3))}
                    for j, name in enumerate(BEHAVIOURS)}
            for i, level in enumerate(LEVELS)},
        'break_even_food_per_minute': round(
            60.0 * params['punish_step'] / (params['reward_step'] * params['punish_interval']), 3),
        'paper': {
            'result': 'braitenberg_3b wins only in the very-low-Hunger box after 20 minutes'},
    }


def figures(params, summary, results, out_dir):
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(LEVELS), figsize=(14, 3.6), sharey=True)
    colours = {'braitenberg_3b': 'tab:orange', 'wall_follow_right': 'tab:blue'}
    for box, (ax, level) in enumerate(zip(axes, LEVELS)):
        for number, result in enumerate(results):
            t = np.array(result['trace_t']) / 60.0
            trace = np.array(result['trace'])
            for j, name in enumerate(BEHAVIOURS):
                ax.plot(t, trace[:, box, j], color=colours[name], lw=2.0 if number == 0 else 0.6,
                        alpha=1.0 if number == 0 else 0.35,
                        label=(name if number == 0 else None))
        ax.set_title(f'Hunger {level}: expected {EXPECTED[box]}', fontsize=9)
        ax.set_xlabel('simulated minutes')
    axes[0].set_ylabel('priority')
    axes[0].legend(fontsize=8)
    fig.suptitle(f'Priorities while learning (cf. Fig. 11): seed {results[0]["seed"]} bold, '
                 f'{len(results) - 1} more seeds faint; success rate '
                 f'{summary["success_rate"]:.2f}')
    written = [save_figure(fig, os.path.join(out_dir, 'hunger_learning_priorities.png'))]
    written.append(_paths_figure(plt, params, results[:3], out_dir))
    return written


def _paths_figure(plt, params, results, out_dir):
    """Where the robot went in the first seeds, coloured by the behaviour in charge: the
    foraging of each behaviour is a matter of where it takes the robot past the lights."""
    world = load_world(params['world'])
    fig, axes = plt.subplots(1, len(results), figsize=(5.2 * len(results), 4.2), squeeze=False)
    colours = ('tab:orange', 'tab:blue')
    for ax, result in zip(axes[0], results):
        path = np.array(result['path'])
        for j, name in enumerate(BEHAVIOURS):
            mine = path[path[:, 2] == j]
            ax.scatter(mine[:, 0], mine[:, 1], s=2, color=colours[j], label=name)
        for x0, y0, x1, y1 in np.vstack([wall.segments() for wall in world.walls]):
            ax.plot([x0, x1], [y0, y1], color='k', lw=1.5)
        ax.scatter([light.x for light in world.lights], [light.y for light in world.lights],
                   marker='*', s=160, color='gold', edgecolor='k', zorder=3, label='food light')
        ax.set_aspect('equal')
        ax.set_title(f"seed {result['seed']}: winners "
                     f"{'/'.join(w[:4] for w in result['winners'])}", fontsize=9)
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], ls='', marker='o', color=c, label=n)
               for c, n in zip(colours, BEHAVIOURS)]
    handles.append(
        Line2D([], [], ls='', marker='*', ms=10, color='gold', mec='k', label='food light'))
    axes[0][0].legend(handles=handles, fontsize=7, loc='lower right')
    fig.suptitle(f'Ground-truth path every {params["path_interval"]:g} s over '
                 f'{params["duration"] / 60:g} min (vL, L, H, vH winners in the titles)')
    return save_figure(fig, os.path.join(out_dir, 'hunger_learning_paths.png'))

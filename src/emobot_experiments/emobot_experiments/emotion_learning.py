"""The full 256-box matrix learned from emotions, against three other ways to choose
(paper §5.5, §6.3).

Policies, each run for `duration` simulated seconds per seed in the closed loop:
- `emotion_learned`: the selector core from equal priorities (every action value 0),
  with only the emotion-based reinforcement (source 'relief': the fall of the
  emotions' mean distance from 0, gain `emotion_gain`, equal reward and punishment
  steps), credited by temporal difference with the same learner settings as
  `q_learning` (ε-greedy ε `q_epsilon`, step `q_alpha`, horizon 1/(1 − `q_gamma`)
  decisions of `decision_period` s): the two differ only in where the reward
  comes from, the emotions or the drives;
- `emotion_learned_som`: `emotion_learned` over an adaptive partition (paper §5.7):
  the boxes are the `som_units` units of a self-organising map of the drives,
  adapted each tick from the states visited (selector partition 'som', som.py);
- `emotion_valence`: from uniformly random priorities [95, 100], source 'valence' (the
  change of the emotional valence, credited by an eligibility trace over the last
  `trace_tau` seconds, gain `valence_gain`), selecting by softmax at
  `valence_temperature`;
- `emotion_state`: the same random start and the paper-literal emotional-state source
  (source 'emotion': reward while in a good emotional state, punishment when Fear,
  Anger or Boredom crosses the unwanted threshold), probability-proportional
  selection;
- `fig10`: the designed matrix of Fig. 10, winner-takes-all, no learning;
- `random`: every decision uniformly at random over the same behaviours (the
  selector core with equal priorities and proportional selection, no learning);
- `q_learning`: `emotion_learned` with the reward from the drives instead: source
  'drive_relief', the fall of the drives' mean distance from 0 (the homeostatic
  drive-reduction reward of Keramati & Gutkin), gain `drive_gain`: tabular
  Q-learning over the same boxes, the standard reinforcement-learning baseline.
Every policy decides at most every min_dwell = 0.5 s (the temporal-difference
learners every decision_period = 1 s) and drives the same bank of behaviours.

Reported per policy, mean and spread over seeds: mean |drive| (the mean over
ticks of the mean absolute value of the four drives), Food discoveries and
contact events per simulated hour, and the fraction of ticks in the selector's
good emotional state. `late_*` are the same over the last quarter of each run,
after most of the learning.
"""
import math
import os

from emobot_experiments.closed_loop import ClosedLoop, Metrics
from emobot_experiments.framework import (
    ExperimentError,
    plot_policies,
    policy_names,
    save_figure,
    spread,
)
from emobot_selector.reinforcement import SOURCES
from emobot_selector.selector import Selector, SelectorConfig

NAME = 'emotion_learning'
DESCRIPTION = 'Emotion-learned 256-box matrix vs Fig. 10 vs uniform random vs Q-learning'
DEFAULT_SEEDS = 10
POLICIES = ('emotion_learned', 'emotion_learned_som', 'emotion_valence', 'emotion_state', 'fig10',
            'random', 'q_learning')
METRICS = ('mean_abs_drive', 'food_per_hour', 'contacts_per_hour', 'good_emotion_fraction')
HEADLINE = ('policies_mean',)
NO_LEARNING = dict.fromkeys(SOURCES, 0.0)
PARAMS = {
    'duration': 7200.0,            # simulated seconds a run (2 h)
    'policies': ('emotion_learned,emotion_learned_som,emotion_valence,emotion_state,fig10,random,'
                 'q_learning'),
    'world': 'default',
    'emotion_gain': 100.0,         # priority per unit of relief (weight of the 'relief' source)
    'drive_gain': 100.0,           # q_learning: the same for the drives ('drive_relief')
    'valence_gain': 1000.0,        # priority per unit of valence change ('valence' source)
    'valence_temperature': 10.0,   # priority units
    'trace_tau': 6.0,              # s: the eligibility trace (the emotions relax with 6 s)
    'q_alpha': 0.1,                # Sutton & Barto's tabular settings (α 0.1, ε 0.1) ...
    'q_gamma': 0.99,               # ... and γ for a horizon 1/(1 − γ) = 100 decisions (drives)
    'q_epsilon': 0.1,
    'decision_period': 1.0,        # s a decision of the temporal-difference learners lasts
    'som_units': 64,               # emotion_learned_som: units of the map (8 x 8), its rows
    'first_seed': 1,
}


def temporal_difference_learner(source: str, gain: float, seed: int, params: dict,
                                partition: str = 'tiling'):
    """The selector core learning by temporal difference from one source: emotion_learned
    ('relief'), emotion_learned_som (the same on a SOM) and q_learning ('drive_relief').

    Every action value starts at 0 (all priorities 100, the middle of the initial range), as
    tabular Q-learning starts (docs/experiments.md, "The emotion-based reinforcement")."""
    period = params['decision_period']
    som = dict(som_units=int(params['som_units'])) if partition == 'som' else {}
    return Selector(SelectorConfig(init='random', init_low=100.0, init_high=100.0, rule='epsilon',
                                   epsilon=params['q_epsilon'],
                                   reward_step=1.0, punish_step=1.0, min_dwell=period,
                                   td_rate=params['q_alpha'],
                                   td_horizon=-period / math.log(params['q_gamma']),
                                   weights=dict(NO_LEARNING, **{source: gain}),
                                   partition=partition, **som),
                    seed=seed)


def make_policy(name: str, seed: int, params: dict):
    if name in ('emotion_learned', 'emotion_learned_som'):
        return temporal_difference_learner('relief', params['emotion_gain'], seed, params,
                                           'som' if name.endswith('_som') else 'tiling')
    if name == 'q_learning':
        return temporal_difference_learner('drive_relief', params['drive_gain'], seed, params)
    if name == 'emotion_valence':
        return Selector(
            SelectorConfig(init='random', rule='softmax',
                           temperature=params['valence_temperature'], reward_step=1.0,
                           punish_step=1.0, trace_tau=params['trace_tau'],
                           weights=dict(NO_LEARNING, valence=params['valence_gain'])),
            seed=seed)
    if name == 'emotion_state':
        return Selector(SelectorConfig(init='random', rule='proportional',
                                       weights=dict(NO_LEARNING, emotion=1.0)), seed=seed)
    if name == 'fig10':
        return Selector(SelectorConfig(init='file', rule='wta', weights=dict(NO_LEARNING)),
                        seed=seed)
    if name == 'random':
        return Selector(
            SelectorConfig(init='random', init_low=100.0, init_high=100.0, rule='proportional',
                           weights=dict(NO_LEARNING)),
            seed=seed)
    raise ExperimentError(f'unknown policy {name!r} (one of {list(POLICIES)})')


def _policies(params):
    return policy_names(params['policies'], POLICIES)


def tasks(params, seeds):
    if not params['duration'] > 0.0:
        raise ExperimentError('duration must be > 0')
    names = _policies(params)
    for name in names:
        try:
            make_policy(name, 0, params)
        except ValueError as error:
            raise ExperimentError(f'{name}: {error}') from None
    return [dict(params, policy=name, seed=params['first_seed'] + i)
            for name in names for i in range(seeds)]


def run_task(task):
    policy = make_policy(task['policy'], task['seed'], task)
    loop = ClosedLoop(policy, world=task['world'], seed=task['seed'])
    whole, late = Metrics(), Metrics()
    late_from = 0.75 * task['duration']

    def on_tick(tick):
        whole.add(tick)
        if tick.stamp >= late_from:
            late.add(tick)

    loop.run(task['duration'], on_tick)
    period = loop.sim.period
    return {'policy': task['policy'], 'seed': task['seed'], 'whole': whole.summary(period),
            'late': late.summary(period)}




def summarise(params, seeds, results):
    policies = {}
    for name in _policies(params):
        runs = [r for r in results if r['policy'] == name]
        entry = {'seeds': len(runs)}
        for metric in METRICS:
            entry[metric] = spread([r['whole'][metric] for r in runs])
            entry['late_' + metric] = spread([r['late'][metric] for r in runs])
        share = {}
        for r in runs:
            for behaviour, fraction in r['whole']['behaviour_fraction'].items():
                share[behaviour] = share.get(behaviour, 0.0) + fraction / len(runs)
        entry['behaviour_fraction'] = {k: round(v, 4) for k, v in sorted(share.items())}
        policies[name] = entry
    means = {name: {metric: entry[metric]['mean'] for metric in METRICS}
             for name, entry in policies.items()}
    return {'policies': policies, 'policies_mean': means,
            'simulated_hours_per_run': params['duration'] / 3600.0}


def figures(params, summary, results, out_dir):
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(METRICS), figsize=(15, 3.8))
    plot_policies(axes, METRICS, summary, results)
    fig.suptitle(f'Policies over {params["duration"] / 3600.0:g} simulated h per seed '
                 f'(bars: mean ± std over seeds; dots: seeds)')
    return [save_figure(fig, os.path.join(out_dir, 'emotion_learning.png'))]

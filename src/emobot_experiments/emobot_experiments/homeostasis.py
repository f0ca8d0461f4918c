"""Homeostasis: how well the designed Fig. 10 matrix keeps the drives in balance
in the closed loop.

The designed matrix (winner-takes-all, no learning) drives the bank of behaviours
in the closed loop for `duration` simulated seconds per seed. Reported per seed
and as means over seeds (closed_loop.Metrics defines every key): mean |drive|,
the fraction of ticks each drive is balanced and each emotion saturated, the
good emotional state, home visits, meals, rest, behaviour switches and contacts.
`goals` compares the means with the targets the project sets for a controller
that regulates itself (docs/regulation.md).

`--set readings="PART.NAME=VALUE ..."` changes parameters of the cores for one
run, space-separated: PART is `sensors` (the virtual sensors' parameters), `ivs`,
`gains` (the behaviour bank) or `selector` (its numeric parameters), NAME the
parameter's name as the node declares it. docs/regulation.md measures each
reading against its alternative this way.
"""
from dataclasses import replace
import os

import numpy as np

from emobot_common.contract import DRIVES, EMOTIONS, INTERNAL_VALUES
from emobot_common.schema import from_params, param_specs

from emobot_behaviours.gains import DEFAULTS as GAIN_DEFAULTS
from emobot_experiments.closed_loop import ClosedLoop, Metrics
from emobot_experiments.framework import ExperimentError, save_figure
from emobot_ivs.parameters import DEFAULTS as IVS_DEFAULTS
from emobot_selector.selector import Selector, SelectorConfig
from emobot_sensors.parameters import DEFAULTS as SENSOR_DEFAULTS

NAME = 'homeostasis'
DESCRIPTION = ('The designed Fig. 10 matrix in the closed loop: drives, emotions, home, food, '
               'switches')
DEFAULT_SEEDS = 3
HEADLINE = ('mean_abs_drive', 'balanced_fraction', 'saturated_fraction', 'good_emotion_fraction',
            'home_visits_per_hour', 'food_per_hour', 'rest_fraction', 'switches_per_minute',
            'contacts_per_hour', 'goals')
NO_LEARNING = {'objective': 0.0, 'human': 0.0, 'events': 0.0, 'emotion': 0.0, 'periodic': 0.0}
PARAMS = {
    'duration': 1800.0,            # simulated seconds a run (30 min)
    'world': 'default',            # a shipped world's name or a world file's path
    'trace_interval': 1.0,         # s between samples of the internal values for the figures
    'first_seed': 1,
    'readings': '',                # "PART.NAME=VALUE ..." (see the module docstring)
}
READING_PARTS = {'sensors': SENSOR_DEFAULTS, 'ivs': IVS_DEFAULTS, 'gains': GAIN_DEFAULTS,
                 'selector': {spec.name: spec.default for spec in param_specs(SelectorConfig)
                              if isinstance(spec.default, float)}}
GOALS = (
    # (key, what, test)
    ('mean_abs_drive', '<= 0.45', lambda s: s['mean_abs_drive'] <= 0.45),
    ('balanced_fraction', 'every drive >= 0.20',
     lambda s: min(s['balanced_fraction'].values()) >= 0.20),
    ('saturated_fraction', 'every emotion <= 0.30',
     lambda s: max(s['saturated_fraction'].values()) <= 0.30),
    ('good_emotion_fraction', '0.05 .. 0.95',
     lambda s: 0.05 <= s['good_emotion_fraction'] <= 0.95),
    ('home_visits_per_hour', '>= 6', lambda s: s['home_visits_per_hour'] >= 6.0),
    ('switches_per_minute', '<= 6', lambda s: s['switches_per_minute'] <= 6.0),
    ('contacts_per_hour', '<= 1', lambda s: s['contacts_per_hour'] <= 1.0),
)


def designed_selector(seed: int, **readings) -> Selector:
    """Fig. 10 as designed: winner-takes-all, every reinforcement source off;
    `readings` are parameters."""
    config = replace(from_params(SelectorConfig, readings), init='file', rule='wta',
                     weights=dict(NO_LEARNING))
    return Selector(config, seed=seed)


def parse_readings(text: str) -> dict:
    """{part: {name: value}} from "PART.NAME=VALUE ..."; an unknown part or name
    raises ExperimentError."""
    parts = {part: {} for part in READING_PARTS}
    for item in text.split():
        key, sep, value = item.partition('=')
        part, dot, name = key.partition('.')
        if not (sep and dot) or part not in READING_PARTS:
            raise ExperimentError(
                f"readings: expected PART.NAME=VALUE with PART one of {list(READING_PARTS)}, "
                f"got {item!r}")
        if name not in READING_PARTS[part]:
            raise ExperimentError(f"readings: {part} has no parameter {name!r} "
                                  f"(known: {', '.join(sorted(READING_PARTS[part]))})")
        try:
            parts[part][name] = float(value)
        except ValueError:
            raise ExperimentError(f'readings: {item!r}: {value!r} is not a number') from None
    return parts


def closed_loop(task) -> ClosedLoop:
    readings = parse_readings(task['readings'])
    return ClosedLoop(designed_selector(task['seed'], **readings['selector']), world=task['world'],
                      seed=task['seed'], sensor_params=readings['sensors'],
                      ivs_params=readings['ivs'], gains=readings['gains'])


def tasks(params, seeds):
    if not (params['duration'] > 0.0 and params['trace_interval'] > 0.0):
        raise ExperimentError('duration and trace_interval must be > 0')
    try:
        closed_loop(dict(params, seed=0))
    except ValueError as error:
        raise ExperimentError(str(error)) from None
    return [dict(params, seed=params['first_seed'] + i) for i in range(seeds)]


def run_task(task):
    loop = closed_loop(task)
    metrics = Metrics()
    trace = {'t': [], **{name: [] for name in INTERNAL_VALUES}, 'behaviour': []}
    state = {'next': 0.0}

    def on_tick(tick):
        metrics.add(tick)
        if tick.stamp >= state['next'] - 1e-9:
            state['next'] += task['trace_interval']
            trace['t'].append(tick.stamp)
            for name in INTERNAL_VALUES:
                trace[name].append(round(tick.values[name], 4))
            trace['behaviour'].append(tick.behaviour)

    loop.run(task['duration'], on_tick)
    return {'seed': task['seed'], 'world': loop.sim.world.name, **metrics.summary(loop.sim.period),
            'trace': trace}


def _mean(values):
    """The mean over seeds of numbers, or of dicts of numbers key by key."""
    if isinstance(values[0], dict):
        keys = sorted(set().union(*values))
        return {key: _mean([v.get(key, 0.0) for v in values]) for key in keys}
    return round(float(np.mean(values)), 4)


def summarise(params, seeds, results):
    keys = [key for key in results[0] if key not in ('seed', 'world', 'trace')]
    summary = {key: _mean([r[key] for r in results]) for key in keys}
    summary['goals'] = {key: {'goal': what, 'value': summary[key], 'met': bool(test(summary))}
                        for key, what, test in GOALS}
    summary['world'] = results[0]['world']
    summary['per_seed'] = [{key: (_mean([r[key]]) if key not in ('seed', 'world') else r[key])
                            for key in r if key != 'trace'} for r in results]
    return summary


def figures(params, summary, results, out_dir):
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    first = results[0]
    trace = first['trace']
    minutes = np.asarray(trace['t']) / 60.0
    behaviours = sorted(set(trace['behaviour']))
    fig, axes = plt.subplots(3, 1, figsize=(11, 7.5), sharex=True,
                             gridspec_kw={'height_ratios': [3, 3, 1.4]})
    for ax, names, label in ((axes[0], DRIVES, 'drives'), (axes[1], EMOTIONS, 'emotions')):
        for name in names:
            ax.plot(minutes, trace[name], label=name, linewidth=1.0)
        ax.axhspan(-0.5, 0.5, color='green', alpha=0.06)
        ax.set_ylim(-1.05, 1.05)
        ax.set_ylabel(label)
        ax.legend(loc='upper right', ncol=4, fontsize='small')
        ax.grid(alpha=0.3)
    index = [behaviours.index(b) for b in trace['behaviour']]
    axes[2].scatter(minutes, index, s=2, c=index, cmap='tab10', vmin=0, vmax=9)
    axes[2].set_yticks(range(len(behaviours)), behaviours, fontsize=7)
    axes[2].set_xlabel('time (min)')
    fig.suptitle(f'Fig. 10 matrix in the closed loop, {summary["world"]}, seed {first["seed"]}: '
                 f'mean |drive| {first["mean_abs_drive"]:.2f}')
    paths = [save_figure(fig, os.path.join(out_dir, 'homeostasis_trace.png'))]

    fig, axes = plt.subplots(2, 4, figsize=(13, 5.5), sharex=True)
    bins = np.linspace(-1.0, 1.0, 41)
    for ax, name in zip(axes.flat, INTERNAL_VALUES):
        values = np.concatenate([r['trace'][name] for r in results])
        ax.hist(values, bins=bins, color='tab:blue' if name in DRIVES else 'tab:orange',
                weights=np.full(values.size, 1.0 / values.size))
        ax.set_title(name, fontsize=9)
        ax.axvspan(-0.5, 0.5, color='green', alpha=0.06)
    fig.suptitle(f'Distribution of the internal values over {len(results)} seeds × '
                 f'{params["duration"] / 60.0:g} min, {summary["world"]} (share of samples)')
    paths.append(save_figure(fig, os.path.join(out_dir, 'homeostasis_distributions.png')))
    return paths

"""The paper's second realisation (§6.2, the real-valued simulation): five rangers, 12 primitives,
five internal values, an MLP selector trained from reinforcement.

The closed loop runs the five-sensor robot (`robot`, default `five_sensor`) in the Fig. 7 world
(`world`, default `obstacles`), the IVS with the §6.2 value set (Boredom, Curiosity, Home sweet
Home, Joy, Tiredness) and the selector over those five values choosing among the 12 primitives of
§6.2 (contract.SIM62_BEHAVIOURS). Policies, each run for `duration` simulated seconds per seed:

- `trained`: the neural selector (paper §5.8, emobot_selector.neural: an MLP with `hidden` tanh
  units from the five values to the 12 primitives, winner of the 1-of-n decision vector), trained
  online: the reinforcement is the change of the §6.2 valence (minus the mean of the five values,
  emobot_selector.reinforcement.valence) each tick, gain `gain`, and every decision of the last
  `window` seconds gets the teacher vector Y + δ·exp(−age/τ)·DV (τ = `tau`) and one
  backpropagation step; selection by softmax at `temperature` over the priorities (Y + 1)/2;
  With `sensors` = 1 the network's input is the five values and the nearness of the robot's rangers
  (§5.8: "with respect to the sensor and internal values");
- `untrained`: the same network from the same initial weights and the same selection rule, no
  learning;
- `random`: every decision uniformly at random over the 12 primitives.
The virtual sensors let Distraction on about `distraction_share` of the ticks (their default, 2 %,
holds the EMOBOT Curiosity, eq. 4, in balance; the §6.2 Boredom falls 12 times faster than it rises
and needs 1/13 ≈ 7.7 % for balance, so at 2 % it sits at +1 and its change teaches nothing). Every
policy decides at most every `dwell` seconds (the selector's min_dwell, 3 s: a 0.5 s dwell cuts the
finite primitives — forward 4 body lengths takes 9 s — short before they act).

Reported per policy (mean and spread over seeds): the behaviour mix (share of each primitive, in
`bins` stretches of the run, and its effective number exp(entropy)), coverage (the fraction of the
free cells of a `cell`-metre grid the robot's centre has visited), home visits and food
discoveries per hour, contacts per hour, the mean of each internal value and the valence.
"""
import math
import os

import numpy as np

from emobot_common.contract import SIM62_BEHAVIOURS, SIM62_VALUES
from emobot_common.robot_model import load_robot
from emobot_common.schema import from_params

from emobot_experiments.closed_loop import ClosedLoop
from emobot_experiments.framework import (
    ExperimentError,
    plot_policies,
    policy_names,
    save_figure,
    spread,
)
from emobot_selector.reinforcement import SOURCES, valence
from emobot_selector.selector import SIM62_PRESET, Selector, SelectorConfig
from emobot_sim.world import load_world

NAME = 'realvalued'
DESCRIPTION = ('Paper §6.2: five-sensor robot, Fig. 7 world, 12 primitives, 5 values; '
               'trained MLP vs untrained vs random')
DEFAULT_SEEDS = 5
POLICIES = ('trained', 'untrained', 'random')
METRICS = ('coverage', 'home_visits_per_hour', 'food_per_hour', 'contacts_per_hour',
           'mean_valence', 'effective_behaviours', 'switches_per_minute')
HEADLINE = ('policies_mean',)
PARAMS = {
    'duration': 1200.0,          # simulated seconds a run
    'policies': 'trained,untrained,random',
    'world': 'obstacles',
    'robot': 'five_sensor',
    # the selector of `run --value-set sim62` (emobot_selector.selector.SIM62_PRESET), by default
    'hidden': SIM62_PRESET['hidden'],                  # hidden units of the MLP (0: perceptron)
    'learning_rate': SIM62_PRESET['learning_rate'],
    'gain': SIM62_PRESET['weight_valence'],            # teacher-vector step per unit of
                                                       # valence change
    'tau': SIM62_PRESET['discount_tau'],               # s: temporal discount of the teacher vector
    'window': SIM62_PRESET['discount_window'],         # s of recent decisions a reinforcement
                                                       # reaches
    'temperature': SIM62_PRESET['temperature'],        # softmax over priorities in [0, 1]
    'baseline_tau': SIM62_PRESET['baseline_tau'],      # s: the valence change relative to its
                                                       # running mean
    'dwell': SIM62_PRESET['min_dwell'],                # s a decision is held, so that the
                                                       # finite primitives act
    'sensors': 0,                # 1: the network's input is the values and the nearness of the
                                 # robot's rangers
    'distraction_share': 0.05,   # the virtual sensors' distraction_share (default 0.02: see the
                                 # module docstring)
    'cell': 0.25,                # m: coverage grid
    'bins': 4,                   # stretches of the run for the behaviour mix over time
    'first_seed': 1,
}


def make_policy(name: str, seed: int, params: dict) -> Selector:
    if name not in POLICIES:
        raise ExperimentError(f'unknown policy {name!r} (one of {list(POLICIES)})')
    settings = dict(SIM62_PRESET, hidden=params['hidden'], learning_rate=params['learning_rate'],
                    discount_tau=params['tau'], discount_window=params['window'],
                    temperature=params['temperature'], baseline_tau=params['baseline_tau'],
                    min_dwell=params['dwell'],
                    **{f'weight_{source}': 0.0 for source in SOURCES})
    if params['sensors']:
        settings['neural_rangers'] = len(load_robot(params['robot']).ir)
    if name == 'trained':
        settings['weight_valence'] = params['gain']
    if name == 'random':
        settings.update(policy='matrix', init='random', init_low=100.0, init_high=100.0,
                        rule='proportional')
    return Selector(from_params(SelectorConfig, settings), seed=seed)


def _policies(params):
    return policy_names(params['policies'], POLICIES)


def free_cells(world, cell: float) -> np.ndarray:
    """Boolean grid [ix, iy] of the cells of the floor whose centre lies outside every closed
    obstacle (every closed wall but the first, the outer one) and at least half a cell from the
    outer wall."""
    nx, ny = int(math.ceil(world.size[0] / cell)), int(math.ceil(world.size[1] / cell))
    cx, cy = np.meshgrid((np.arange(nx) + 0.5) * cell, (np.arange(ny) + 0.5) * cell, indexing='ij')
    free = ((cx > cell / 2) & (cx < world.size[0] - cell / 2) & (cy > cell / 2) &
            (cy < world.size[1] - cell / 2))
    for wall in world.walls[1:]:
        if not wall.closed:
            continue
        inside = np.zeros_like(free)
        pts = np.asarray(wall.points)
        for (x0, y0), (x1, y1) in zip(pts, np.roll(pts, -1, axis=0)):
            crosses = (y0 > cy) != (y1 > cy)
            with np.errstate(divide='ignore', invalid='ignore'):
                at = x0 + (cy - y0) * (x1 - x0) / (y1 - y0)
            inside ^= crosses & (cx < at)
        free &= ~inside
    return free


class RunRecord:
    """What one run gives: behaviour per bin, visited cells, home and food edges, the values."""

    def __init__(self, world, params, period):
        self.cell, self.period = params['cell'], period
        self.free = free_cells(world, self.cell)
        self.visited = np.zeros_like(self.free)
        self.bins = params['bins']
        self.bin_length = params['duration'] / self.bins
        self.mix = [dict() for _ in range(self.bins)]
        self.ticks = self.home = self.food = self.switches = 0
        self.sums = dict.fromkeys(SIM62_VALUES, 0.0)
        self.valence = 0.0
        self.trace = {'t': [], **{name: [] for name in SIM62_VALUES}, 'behaviour': []}
        self._last = None
        self._contacts0 = None
        self.contacts = 0

    def add(self, tick):
        last = self._last
        if last is None:
            self._contacts0 = tick.contacts
        self.ticks += 1
        ix, iy = int(tick.x / self.cell), int(tick.y / self.cell)
        if 0 <= ix < self.visited.shape[0] and 0 <= iy < self.visited.shape[1]:
            self.visited[ix, iy] = True
        b = min(int(tick.stamp / self.bin_length), self.bins - 1)
        self.mix[b][tick.behaviour] = self.mix[b].get(tick.behaviour, 0) + 1
        for name in SIM62_VALUES:
            self.sums[name] += tick.values[name]
        self.valence += valence(tick.values)
        if last is not None:
            self.home += tick.home and not last.home
            self.food += tick.food and not last.food
            self.switches += tick.behaviour != last.behaviour
        self.contacts = tick.contacts - self._contacts0
        if self.ticks % 20 == 1:                 # 1 s of the trace
            self.trace['t'].append(round(tick.stamp, 2))
            for name in SIM62_VALUES:
                self.trace[name].append(round(tick.values[name], 4))
            self.trace['behaviour'].append(SIM62_BEHAVIOURS.index(tick.behaviour))
        self._last = tick

    def summary(self) -> dict:
        hours = self.ticks * self.period / 3600.0
        n = self.ticks
        total = {}
        for counts in self.mix:
            for k, c in counts.items():
                total[k] = total.get(k, 0) + c
        shares = np.array([total.get(k, 0) / n for k in SIM62_BEHAVIOURS])
        nonzero = shares[shares > 0]
        return {'coverage': float((self.visited & self.free).sum() / self.free.sum()),
                'home_visits_per_hour': self.home / hours, 'food_per_hour': self.food / hours,
                'contacts_per_hour': self.contacts / hours,
                'switches_per_minute': self.switches / (hours * 60.0),
                'mean_valence': self.valence / n,
                'mean_value': {k: v / n for k, v in self.sums.items()},
                'effective_behaviours': float(np.exp(-(nonzero * np.log(nonzero)).sum())),
                'behaviour_fraction': {k: total.get(k, 0) / n for k in SIM62_BEHAVIOURS},
                'behaviour_fraction_by_bin': [
                    {k: c.get(k, 0) / max(1, sum(c.values())) for k in SIM62_BEHAVIOURS}
                    for c in self.mix],
                'visited': np.argwhere(self.visited).tolist()}


def tasks(params, seeds):
    if not params['duration'] > 0.0:
        raise ExperimentError('duration must be > 0')
    if params['bins'] < 1 or not params['cell'] > 0.0:
        raise ExperimentError('bins must be >= 1 and cell > 0')
    names = _policies(params)
    for name in names:
        try:
            make_policy(name, 0, params)
        except ValueError as error:
            raise ExperimentError(f'{name}: {error}') from None
    try:
        load_world(params['world'])
    except ValueError as error:
        raise ExperimentError(str(error)) from None
    return [dict(params, policy=name, seed=params['first_seed'] + i)
            for name in names for i in range(seeds)]


def run_task(task):
    policy = make_policy(task['policy'], task['seed'], task)
    loop = ClosedLoop(policy, world=task['world'], seed=task['seed'], robot=task['robot'],
                      value_set='sim62',
                      sensor_params={'distraction_share': task['distraction_share']})
    record = RunRecord(loop.sim.world, task, loop.sim.period)
    loop.run(task['duration'], record.add)
    return {'policy': task['policy'], 'seed': task['seed'], 'whole': record.summary(),
            'trace': record.trace, 'updates': policy.updates}




def summarise(params, seeds, results):
    policies = {}
    for name in _policies(params):
        runs = [r for r in results if r['policy'] == name]
        entry = {'seeds': len(runs), 'updates': spread([r['updates'] for r in runs])}
        for metric in METRICS:
            entry[metric] = spread([r['whole'][metric] for r in runs])
        entry['mean_value'] = {k: spread([r['whole']['mean_value'][k] for r in runs])
                               for k in SIM62_VALUES}
        entry['behaviour_fraction'] = {
            k: round(float(np.mean([r['whole']['behaviour_fraction'][k] for r in runs])), 4)
            for k in SIM62_BEHAVIOURS}
        entry['behaviour_fraction_by_bin'] = [
            {k: round(float(np.mean([r['whole']['behaviour_fraction_by_bin'][b][k]
                                     for r in runs])), 4)
             for k in SIM62_BEHAVIOURS} for b in range(params['bins'])]
        policies[name] = entry
    means = {name: {metric: entry[metric]['mean'] for metric in METRICS}
             for name, entry in policies.items()}
    return {'policies': policies, 'policies_mean': means,
            'simulated_hours_per_run': params['duration'] / 3600.0}


def figures(params, summary, results, out_dir):
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    names = list(summary['policies'])
    paths = []
    fig, axes = plt.subplots(1, len(METRICS), figsize=(18, 3.6))
    plot_policies(axes, METRICS, summary, results)
    fig.suptitle(f'§6.2 realisation, {params["duration"] / 60.0:g} simulated min per seed '
                 '(bars: mean ± std over seeds; dots: seeds)')
    paths.append(save_figure(fig, os.path.join(out_dir, 'realvalued_metrics.png')))

    fig, axes = plt.subplots(1, len(names), figsize=(5 * len(names), 3.8), sharey=True,
                             squeeze=False)
    for ax, name in zip(axes[0], names):
        by_bin = summary['policies'][name]['behaviour_fraction_by_bin']
        bottom = np.zeros(len(by_bin))
        for j, behaviour in enumerate(SIM62_BEHAVIOURS):
            share = np.array([b[behaviour] for b in by_bin])
            ax.bar(range(len(by_bin)), share, bottom=bottom, color=plt.get_cmap('tab20')(j),
                   label=behaviour)
            bottom += share
        ax.set_title(name)
        ax.set_xlabel(f'stretch of the run ({params["duration"] / len(by_bin) / 60.0:g} min each)')
    axes[0][0].set_ylabel('share of ticks')
    axes[0][-1].legend(fontsize=7, loc='center left', bbox_to_anchor=(1.0, 0.5))
    fig.suptitle('behaviour mix over time (mean over seeds)')
    paths.append(save_figure(fig, os.path.join(out_dir, 'realvalued_mix.png')))

    first = {name: next(r for r in results if r['policy'] == name) for name in names}
    world = load_world(params['world'])
    fig, axes = plt.subplots(2, len(names), figsize=(5 * len(names), 7), squeeze=False)
    for k, name in enumerate(names):
        trace = first[name]['trace']
        ax = axes[0][k]
        for value in SIM62_VALUES:
            ax.plot(trace['t'], trace[value], label=value, lw=1)
        ax.set_ylim(-1.05, 1.05)
        ax.set_title(f'{name}, seed {first[name]["seed"]}: internal values')
        ax.set_xlabel('t (s)')
        ax = axes[1][k]
        for wall in world.walls:
            pts = np.asarray(wall.points)
            if wall.closed:
                pts = np.vstack([pts, pts[:1]])
            ax.plot(pts[:, 0], pts[:, 1], 'k-', lw=1)
        cells = np.asarray(first[name]['whole']['visited'], dtype=float)
        if len(cells):
            ax.scatter((cells[:, 0] + 0.5) * params['cell'], (cells[:, 1] + 0.5) * params['cell'],
                       s=12, marker='s', color='tab:blue', alpha=0.5)
        ax.add_patch(
            plt.Circle((world.home.x, world.home.y), world.home.rx, color='gold', alpha=0.6))
        ax.set_aspect('equal')
        ax.set_title(f'visited cells (coverage {first[name]["whole"]["coverage"]:.2f})')
    axes[0][-1].legend(fontsize=7)
    paths.append(save_figure(fig, os.path.join(out_dir, 'realvalued_trace.png')))
    return paths

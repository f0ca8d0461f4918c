"""Clearance: how near each primitive alone brings the body to a wall,
in shipped and generated worlds.

Each primitive of the bank runs alone (weight 1) for `duration` simulated
seconds per seed and world, from a start pose drawn from the seed anywhere in
the room with the body `start_clearance` from every wall
(emobot_sim.generated.free_pose). The measure is the simulator's ground truth
(emobot_sim.clearance: the footprint rectangle against the walls), which the
controller never sees, and its contact count. `worlds` lists shipped worlds by
name and generated ones as `generated:N` (emobot_sim.generated.random_world(N));
the defaults 2001-2003 were not used while the safety layer was built.

Reported: the worst clearance and the contacts of every primitive in every
world, the worst over the shipped and over the generated worlds, and whether
every primitive kept more than the rangers' 0.10 m with no contact (the goal of
paper §6.2). docs/behaviours.md carries the table of the default run.
"""
from dataclasses import replace
import math
import os
import zlib

import numpy as np

from emobot_common.contract import IR_MIN_RANGE

from emobot_behaviours.bank import BehaviourBank
from emobot_experiments.framework import ExperimentError, save_figure
from emobot_sim.clearance import clearance
from emobot_sim.generated import free_pose, random_world
from emobot_sim.simulator import Simulator
from emobot_sim.world import load_world

NAME = 'clearance'
DESCRIPTION = ('Each primitive alone: the worst ground-truth clearance and the contacts, '
               'shipped and generated worlds')
DEFAULT_SEEDS = 3
HEADLINE = ('worst_by_primitive', 'contacts', 'goal_met')
GENERATED = 'generated:'
PARAMS = {
    'duration': 60.0,                      # simulated seconds per run
    'worlds': 'default,open_room,generated:2001,generated:2002,generated:2003',
    'primitives': '',                      # comma-separated ids; empty: every primitive
    'start_clearance': 0.25,               # m from every wall at the start
    'controller': 'switch_before',
    'first_seed': 1,
}


def world_of(spec: str):
    """A shipped world by name or path, or `generated:N`."""
    if spec.startswith(GENERATED):
        return random_world(int(spec[len(GENERATED):]))
    return load_world(spec)


def tasks(params, seeds):
    if not params['duration'] > 0.0:
        raise ExperimentError('duration must be > 0')
    ids = BehaviourBank().ids
    primitives = [p for p in params['primitives'].split(',') if p] or list(ids)
    unknown = [p for p in primitives if p not in ids]
    if unknown:
        raise ExperimentError(f'unknown primitives {unknown}')
    worlds = [w for w in params['worlds'].split(',') if w]
    try:
        for spec in worlds:
            world_of(spec)
        BehaviourBank(controller=params['controller'])
    except ValueError as error:
        raise ExperimentError(str(error)) from None
    return [dict(params, world=w, primitive=p, seed=params['first_seed'] + i)
            for w in worlds for p in primitives for i in range(seeds)]


def run_task(task):
    world = world_of(task['world'])
    rng = np.random.default_rng([task['seed'], zlib.crc32(task['world'].encode())])
    start = free_pose(world, rng, task['start_clearance'])
    sim = Simulator(replace(world, start=start), seed=task['seed'])
    bank = BehaviourBank(robot=sim.robot, seed=task['seed'], controller=task['controller'])
    frame, poses = sim.observe(), [sim.pose]
    weights = {task['primitive']: 1.0}
    for _ in range(int(round(task['duration'] * sim.sensor_rate))):
        cmd = bank.step(frame, weights)
        frame = sim.step(cmd.v, cmd.omega)
        poses.append(sim.pose)
    poses = np.array(poses)
    cl = clearance(poses, sim.robot, sim.walls())
    return {'world': task['world'], 'primitive': task['primitive'], 'seed': task['seed'],
            'start': [round(v, 3) for v in start], 'worst_clearance': round(float(cl.min()), 4),
            'contacts': int(sim.contacts),
            'path_length': round(float(np.hypot(*np.diff(poses[:, :2], axis=0).T).sum()), 3)}


def summarise(params, seeds, results):
    table, contacts = {}, {}
    for r in results:
        cell = table.setdefault(r['primitive'], {}).setdefault(r['world'], math.inf)
        table[r['primitive']][r['world']] = min(cell, r['worst_clearance'])
        contacts[r['primitive']] = contacts.get(r['primitive'], 0) + r['contacts']
    worst = {p: min(by_world.values()) for p, by_world in table.items()}
    shipped = {p: min((c for w, c in by_world.items() if not w.startswith(GENERATED)),
                      default=None)
               for p, by_world in table.items()}
    generated = {p: min((c for w, c in by_world.items() if w.startswith(GENERATED)), default=None)
                 for p, by_world in table.items()}
    return {'worst_by_primitive': worst, 'worst_shipped': shipped, 'worst_generated': generated,
            'worst_by_world': table, 'contacts': contacts,
            'goal_met': bool(all(c > IR_MIN_RANGE for c in worst.values())
                             and not any(contacts.values())),
            'runs': results}


def figures(params, summary, results, out_dir):
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    names = list(summary['worst_by_primitive'])
    fig, ax = plt.subplots(figsize=(8, 0.3 * len(names) + 1.5))
    y = np.arange(len(names))
    for offset, key, label in ((-0.2, 'worst_shipped', 'shipped worlds'),
                               (0.2, 'worst_generated', 'generated worlds')):
        values = [summary[key][n] if summary[key][n] is not None else np.nan for n in names]
        ax.barh(y + offset, values, height=0.4, label=label)
    ax.axvline(IR_MIN_RANGE, color='red', linewidth=1.0, label='0.10 m: the rangers see no nearer')
    ax.set_yticks(y, names, fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel('worst clearance of the body to a wall (m, ground truth)')
    ax.legend(fontsize=8, loc='lower right')
    ax.set_title(f'Each primitive alone, {params["duration"]:g} s x '
                 f'{len(set(r["seed"] for r in results))} seeds')
    fig.tight_layout()
    return [save_figure(fig, os.path.join(out_dir, 'clearance.png'))]

"""Closed-loop runs of the behaviour bank on the headless simulator core; ground-truth measures.

The primitives see only the simulated sensors (SensorFrame); the measures
(emobot_sim.clearance) use the simulator's ground truth (pose, contacts, walls),
which the primitives never get.
"""
from dataclasses import dataclass, field, replace
import math

import numpy as np

from emobot_behaviours.bank import BehaviourBank
from emobot_sim.simulator import Simulator
from emobot_sim.world import World, load_world

ROOM = {'id': 'outer', 'closed': True, 'points': [[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]]}


def world(name='default', start=None, walls=None):
    """A shipped world, or a 4 x 3 m room with extra `walls` (dicts as in a world file)."""
    if walls is None:
        w = load_world(name)
    else:
        w = World.from_dict({
            'name': 'test', 'size': [4.0, 3.0], 'walls': [ROOM] + list(walls), 'lights': [],
            'home': {'x': 0.5, 'y': 0.5, 'rx': 0.2, 'ry': 0.2, 'lux': 400.0},
            'start': {'x': 1.0, 'y': 1.0, 'yaw': 0.0}})
    if start is not None:
        w = replace(w, start=(start[0], start[1], math.radians(start[2])))
    return w


@dataclass
class Run:
    poses: np.ndarray                  # (N, 3) true x, y, yaw after each tick (row 0: the start)
    statuses: list
    commands: np.ndarray               # (N-1, 2) v, omega sent
    contacts: int
    sim: Simulator = field(repr=False)

    @property
    def path_length(self) -> float:
        return float(np.hypot(*np.diff(self.poses[:, :2], axis=0).T).sum())


def run(w, weights, seconds, *, seed=0, controller='switch_before', gains=None, until=None,
        noise=True, override=None):
    """Drive the bank on the simulator for `seconds` of sim time (or until until(sim, status)).

    weights: a behaviour id, {id: weight}, or a function of the tick number giving {id: weight};
    override: a function of the tick number giving a teleoperated (v, omega) or None (the bank's).
    """
    sim = Simulator(w, seed=seed, noise=noise)
    bank = BehaviourBank(seed=seed, controller=controller, gains=gains)
    if isinstance(weights, str):
        weights = {weights: 1.0}
    schedule = weights if callable(weights) else (lambda _: weights)
    frame = sim.observe()
    poses, statuses, commands = [sim.pose], [], []
    for k in range(int(round(seconds * sim.sensor_rate))):
        cmd = bank.step(frame, schedule(k), override(k) if override is not None else None)
        frame = sim.step(cmd.v, cmd.omega)
        poses.append(sim.pose)
        statuses.append(cmd.status)
        commands.append((cmd.v, cmd.omega))
        if until is not None and until(sim, cmd.status):
            break
    return Run(np.array(poses), statuses, np.array(commands), sim.contacts, sim)

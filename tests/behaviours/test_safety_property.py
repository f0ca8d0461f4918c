"""Property: in generated worlds, under random sequences of primitives and every controller, the
body keeps more than 0.10 m from every wall and never touches one (paper §6.2; the safety layer's
promise).

Each case is drawn from its seed: a world of emobot_sim.generated (a room with wall stubs, free
walls, pillars, 2-5 cm posts and a passage of 0.5-0.9 m), a controller, and 60 s of segments of
2-10 s, each one behaviour of the bank (for the mix: one to three, with random weights). Measured
on the simulator's ground truth (emobot_sim.clearance), which the controller never sees. A failure
names the seed, the controller, the segment and the world, so that it can be run again alone:
    scripts/emobot test tests/behaviours/test_safety_property.py -k 'case_17'
The default suite runs CASES cases; EMOBOT_SLOW=1 runs SLOW_CASES more (about 10 minutes: 12 cases
take 30 s).
"""
import json
import os

import numpy as np
import pytest

from emobot_common.contract import CONTROLLERS, IR_MIN_RANGE
from emobot_common.robot_model import load_robot

from emobot_behaviours.bank import BehaviourBank
from emobot_sim.clearance import clearance
from emobot_sim.generated import random_world
from emobot_sim.simulator import Simulator

ROBOT = load_robot()
CASES = 12
SLOW_CASES = 240
SECONDS = 60.0
WORLD_SEEDS = 500                      # world of case k: random_world(WORLD_SEEDS + k)


def schedule(seed, ids):
    """(the controller, [(start tick, end tick, {id: weight})] covering SECONDS) from the seed."""
    rng = np.random.default_rng([seed, 14])
    controller = CONTROLLERS[seed % len(CONTROLLERS)]
    segments, tick, end = [], 0, int(SECONDS * 20)
    while tick < end:
        length = int(rng.uniform(2.0, 10.0) * 20)
        count = int(rng.integers(1, 4)) if controller == 'mix' else 1
        names = rng.choice(len(ids), size=count, replace=False)
        weights = rng.dirichlet(np.ones(count))
        segments.append((tick, min(end, tick + length),
                         {ids[i]: float(w) for i, w in zip(names, weights)}))
        tick += length
    return controller, segments


def run_case(seed):
    world = random_world(WORLD_SEEDS + seed)
    controller, segments = schedule(seed, BehaviourBank().ids)
    sim = Simulator(world, seed=seed)
    bank = BehaviourBank(seed=seed, controller=controller)
    frame, poses = sim.observe(), [sim.pose]
    for start, end, weights in segments:
        for _ in range(start, end):
            cmd = bank.step(frame, weights)
            frame = sim.step(cmd.v, cmd.omega)
            poses.append(sim.pose)
    return (world, controller, segments, clearance(np.array(poses), ROBOT, sim.walls()),
            sim.contacts)


def check(seed):
    world, controller, segments, cl, contacts = run_case(seed)
    worst = int(np.argmin(cl))
    segment = next(s for s in segments if s[0] <= max(worst - 1, 0) < s[1])
    where = (f'case {seed}: {controller}, worst clearance {cl[worst]:.3f} m '
             f'at t={worst / 20:.2f} s during {segment[2]} '
             f'({segment[0] / 20:.1f}-{segment[1] / 20:.1f} s), {contacts} contacts; '
             f'world random_world({WORLD_SEEDS + seed}): ' +
             json.dumps({'start': [round(v, 3) for v in world.start],
                         'walls': {w.id: w.points.round(3).tolist() for w in world.walls}}))
    assert contacts == 0 and cl[worst] > IR_MIN_RANGE, where


@pytest.mark.parametrize('seed', range(CASES), ids=[f'case_{k}' for k in range(CASES)])
def test_generated_worlds_and_random_primitives_keep_the_body_clear(seed):
    check(seed)


@pytest.mark.skipif(not os.environ.get('EMOBOT_SLOW'), reason='the long sweep: EMOBOT_SLOW=1')
def test_many_more_generated_worlds_keep_the_body_clear():
    failures = []
    for seed in range(CASES, CASES + SLOW_CASES):
        try:
            check(seed)
        except AssertionError as failure:
            failures.append(str(failure))
    assert not failures, '\n'.join(failures)

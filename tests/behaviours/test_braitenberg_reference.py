"""Braitenberg 3b's activations against the formula they implement, and RandomMove's use of them.

activations() is a hand-written loop over Python floats (the hottest part of the
bank); it must give exactly max_i w_i min(1, (reach - d_i) / (reach - min_range))
with free space and invalid readings read as reach, as the docstring says.
"""
import math

import numpy as np

from emobot_common.contract import NUM_IR
from emobot_common.sensor_frame import SensorFrame

from emobot_behaviours.bank import BehaviourBank
from emobot_behaviours.perception import Perception


def reference(braitenberg, percept):
    ctx = braitenberg.ctx
    reach = min(ctx.gains['braitenberg_range'], ctx.max_range)
    span = reach - ctx.min_range

    def strongest(indices, weights):
        distances = percept.distance_list
        capped = [distances[i] if distances[i] < reach else reach for i in indices]
        return max(w * min(1.0, (reach - d) / span) for w, d in zip(weights, capped))
    return (strongest(braitenberg.left, braitenberg.w_left),
            strongest(braitenberg.right, braitenberg.w_right))


def random_frames(count, seed=0):
    rng = np.random.default_rng(seed)
    for k in range(count):
        ranges = rng.uniform(0.0, 0.9, NUM_IR)
        ranges[rng.random(NUM_IR) < 0.3] = math.inf
        ranges[rng.random(NUM_IR) < 0.05] = math.nan
        ranges[rng.random(NUM_IR) < 0.05] = -math.inf
        yield SensorFrame(stamp=0.05 * k, ranges=ranges, yaw=rng.uniform(-3.0, 3.0))


def test_activations_are_the_weighted_strongest_reading_per_side():
    bank = BehaviourBank(seed=0)
    braitenberg = bank.primitives['braitenberg_3b']
    for frame in random_frames(2000):
        percept = Perception(frame, bank.sectors)
        assert braitenberg.activations(percept) == reference(braitenberg, percept)


def test_random_move_avoids_with_the_activations_it_looked_at():
    """RandomMove hands its activations to the avoider (drive) instead of computing them twice:
    the command is that of a fresh Braitenberg vehicle stepped on the same frames."""
    bank = BehaviourBank(seed=0)
    mover = bank.primitives['random_move']
    twin = BehaviourBank(seed=0).primitives['braitenberg_3b']
    frames = list(random_frames(400, seed=1))
    mover.reset(Perception(frames[0], bank.sectors))
    twin.reset(None)
    avoided = 0
    for frame in frames:
        percept = Perception(frame, bank.sectors)
        left, right = twin.activations(percept)
        avoiding = max(left, right) > 0.35 or twin.spin
        v, omega, phase = mover.step(percept)
        if avoiding:
            expected = twin.step(percept)
            assert (v, omega) == expected[:2] and phase == 'avoiding'
            avoided += 1
        else:
            assert phase == 'wandering'
    assert avoided > 50

"""The closed loop computes exactly what it computed when the experiments' numbers were measured.

Speed-ups of the cores (the ray cast, the obstacle memory, the physics step, ...) must not change a
single bit of a run: the numbers in docs/ (homeostasis, emotion learning, the clearance study, ...)
were measured on the tree these hashes were recorded on. Each hash covers 2 000 ticks (100
simulated s) of the default world with noise: every tick's stamp, internal values, behaviour,
virtual sensors, contact count and command, and the sensor frame and ground-truth pose that follow
it. A change that moves a float by its last bit fails here. The hashes hold for the pinned
requirements (numpy, its BLAS, pymunk): a dependency upgrade that changes them changes the
experiments' numbers too.
"""
import hashlib
import struct

import numpy as np
import pytest

from emobot_experiments.closed_loop import ClosedLoop
from emobot_experiments.emotion_learning import PARAMS, make_policy
from emobot_selector.selector import Selector, SelectorConfig

TICKS = 2000
RECORDED = {
    ('fig10', 1): 'c43258e794c0f7ce',
    ('emotion_learned', 1): '14f9803ee6307e3f',
}


def fingerprint(loop, ticks):
    digest = hashlib.sha256()
    for _ in range(ticks):
        tick = loop.tick()
        digest.update(struct.pack('d', tick.stamp))
        digest.update(repr(tick.values).encode())
        digest.update(tick.behaviour.encode())
        digest.update(
            struct.pack('????i', tick.food, tick.home, tick.active, tick.distraction,
                        tick.contacts))
        digest.update(struct.pack('dd', tick.v, tick.omega))
        frame = loop.frame
        digest.update(np.asarray(frame.ranges, dtype=float).tobytes())
        digest.update(
            struct.pack('8d', frame.stamp, frame.light_right, frame.light_ceiling, frame.x,
                        frame.y, frame.yaw, frame.v, frame.omega))
        digest.update(struct.pack('3d', *loop.sim.pose))
    return digest.hexdigest()[:16]


def _selector(policy, seed):
    if policy == 'fig10':
        # the bench's and the node's default: Fig. 10, wta
        return Selector(SelectorConfig(), seed=seed)
    return make_policy(policy, seed, PARAMS)  # learns: epsilon rule, TD credit from relief


@pytest.mark.parametrize('policy, seed', sorted(RECORDED))
def test_a_run_is_bit_identical_to_the_recorded_one(policy, seed):
    loop = ClosedLoop(_selector(policy, seed), seed=seed)
    assert fingerprint(loop, TICKS) == RECORDED[policy, seed]


def test_the_fingerprint_sees_a_last_bit_change():
    loops = [ClosedLoop(_selector('fig10', 1), seed=1) for _ in range(2)]
    loops[1].sim.body.position = (loops[1].sim.body.position[0] + 1e-15,
                                  loops[1].sim.body.position[1])
    assert fingerprint(loops[0], 20) != fingerprint(loops[1], 20)

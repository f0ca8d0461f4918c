"""ChangeWindow and nearness against the plain computation they replace.

ChangeWindow keeps the window's samples as consecutive rows of one array that it
compacts and grows in place; nearness works on Python floats. Both must give
exactly the numbers of the obvious computation: a deque of (stamp, sample), the
samples stacked each tick, max - min per sensor, the mean.
"""
from collections import deque
import math

import numpy as np
import pytest

from emobot_common.contract import IR_MAX_RANGE, IR_MIN_RANGE, NUM_IR
from emobot_sensors.virtual_sensors import ChangeWindow, nearness


class Reference:
    def __init__(self, window):
        self.window, self.samples = window, deque()

    def update(self, stamp, sample):
        if self.samples and stamp < self.samples[-1][0]:
            self.samples.clear()
        self.samples.append((stamp, np.array(sample, dtype=float)))
        while self.samples[0][0] <= stamp - self.window + 1e-9:
            self.samples.popleft()
        stack = np.array([s for _, s in self.samples])
        return float(np.mean(stack.max(axis=0) - stack.min(axis=0)))


@pytest.mark.parametrize('window, rate', [(1.0, 20.0), (4.0, 50.0), (0.05, 20.0), (2.5, 7.0)])
def test_change_window_matches_the_stacked_computation(window, rate):
    """Long enough to fill, compact and grow the row array many times; irregular steps, a restart."""
    rng = np.random.default_rng(int(window * 100 + rate))
    fast, slow = ChangeWindow(window), Reference(window)
    stamp = 0.0
    for k in range(3000):
        stamp += rng.uniform(0.5, 1.5) / rate
        if k == 1700:
            stamp = 0.3              # time goes back: both start afresh
        sample = nearness(np.where(rng.random(NUM_IR) < 0.3, math.inf, rng.uniform(0.0, 1.0, NUM_IR)))
        assert fast.update(stamp, sample) == slow.update(stamp, sample)


def test_a_sample_of_another_width_starts_the_window_afresh():
    window = ChangeWindow(1.0)
    window.update(0.0, [0.0, 0.0])
    assert window.update(0.1, [1.0, 1.0]) == 1.0
    assert window.update(0.2, [0.5, 0.5, 0.5]) == 0.0


def test_nearness_matches_the_array_formula():
    rng = np.random.default_rng(3)
    r = rng.uniform(-0.2, 1.2, 5000)
    r[rng.random(r.size) < 0.05] = math.nan
    r[rng.random(r.size) < 0.05] = math.inf
    r[rng.random(r.size) < 0.05] = -math.inf
    with np.errstate(invalid='ignore'):
        valid = np.isfinite(r) & (r >= IR_MIN_RANGE) & (r <= IR_MAX_RANGE)
    expected = np.where(valid, (IR_MAX_RANGE - np.where(valid, r, IR_MAX_RANGE)) / (IR_MAX_RANGE - IR_MIN_RANGE), 0.0)
    assert nearness(r) == expected.tolist()

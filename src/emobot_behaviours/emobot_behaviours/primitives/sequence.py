"""Sequences: primitives one after the other, and a reactive primitive run for a distance.

Mid-level-2 primitives and the finite §6.2 moves are sequences (turn by an angle,
drive a distance, run a reactive controller for a distance, go back to the start),
so that "escape", "side step right" or "20° left turn" are the same machinery with
different steps instead of copies. A finished sequence holds still and reports
DONE until the selector chooses again.
"""
import math

from emobot_behaviours.primitives.base import DONE, Context, Primitive


class Sequence(Primitive):
    """Steps (primitives) one after the other, each until it reports DONE; `names` label the
    phases. repeat=True starts over when done."""

    def __init__(self, steps, names, repeat: bool = False):
        if len(steps) != len(names) or not steps:
            raise ValueError('a sequence needs one name per step')
        self.steps, self.names, self.repeat = list(steps), list(names), repeat
        self.index = None

    def reset(self, percept):
        self.index = 0
        self.steps[0].reset(percept)

    def step(self, percept):
        for _ in range(len(self.steps) + 1):    # a step may finish at once: go on to the next
            if self.index >= len(self.steps):
                return 0.0, 0.0, DONE
            v, omega, phase = self.steps[self.index].step(percept)
            if phase != DONE:
                return v, omega, self.names[self.index]
            self.index += 1
            if self.index == len(self.steps) and self.repeat:
                self.index = 0
            if self.index < len(self.steps):
                self.steps[self.index].reset(percept)
        return 0.0, 0.0, self.names[self.index % len(self.steps)]


class Run(Primitive):
    """Run a reactive primitive until the odometry path length reaches `distance_gain` (a gain's
    name), or for as long as the sequence stays selected when it is None."""

    def __init__(self, ctx: Context, primitive: Primitive, distance_gain: str = None):
        self.ctx, self.primitive, self.distance_gain = ctx, primitive, distance_gain

    def reset(self, percept):
        self.primitive.reset(percept)
        self.last, self.path = (percept.x, percept.y), 0.0

    def step(self, percept):
        self.path += math.hypot(percept.x - self.last[0], percept.y - self.last[1])
        self.last = (percept.x, percept.y)
        if self.distance_gain is not None and self.path >= self.ctx.gains[self.distance_gain]:
            return 0.0, 0.0, DONE
        return self.primitive.step(percept)

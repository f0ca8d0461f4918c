"""Reactive: Braitenberg's vehicle 3b, and random moves that it keeps off obstacles."""
import math

import numpy as np

from emobot_common.angles import wrap_angle

from emobot_behaviours.primitives.base import Context, Primitive


class Braitenberg3b(Primitive):
    """Braitenberg's vehicle 3b (crossed, inhibitory): it slows down near obstacles and turns away.

    Each ranger of the front half (headings up to ±95°) inhibits the track on the
    *other* side in proportion to its activation a = (reach - d) / (reach -
    min_range), reach = the gain braitenberg_range, weighted towards the front
    (0.2 + 0.8 cos heading). An obstacle on the left slows the right track, so
    the robot turns right, away from it; inhibition beyond 1 lets a track
    reverse. Head-on to a wall or in a corner the two sides cancel and the
    vehicle stalls; then, or with an obstacle closer than reflex_distance ahead,
    a reflex turns on the spot towards the freer side (chosen once), by at least
    45° and until the front is clear again.
    """

    def __init__(self, ctx: Context):
        self.ctx = ctx
        sectors = ctx.sectors
        headings = np.degrees(sectors.heading)
        self.left = np.flatnonzero((headings >= 0.0) & (headings <= 95.0)).tolist()
        self.right = np.flatnonzero((headings <= 0.0) & (headings >= -95.0)).tolist()
        weight = 0.2 + 0.8 * np.cos(sectors.heading)
        self.w_left, self.w_right = weight[self.left].tolist(), weight[self.right].tolist()
        self.track_width = ctx.robot.track_width
        self.spin = 0           # the reflex turn's sign while it lasts, else 0

    def reset(self, percept):
        self.spin = 0

    def activations(self, percept):
        """(left, right): the strongest weighted activation of each side's rangers."""
        ctx, distances = self.ctx, percept.distance_list
        reach = min(ctx.gains['braitenberg_range'], ctx.max_range)
        span = reach - ctx.min_range

        def strongest(indices, weights):
            best = -math.inf
            for i, weight in zip(indices, weights):
                # free space and invalid (nan) read as reach: no activation
                distance = distances[i] if distances[i] < reach else reach
                activation = (reach - distance) / span
                activation = weight * (activation if activation < 1.0 else 1.0)
                if activation > best:
                    best = activation
            return best
        return strongest(self.left, self.w_left), strongest(self.right, self.w_right)

    def step(self, percept):
        return self.drive(percept, *self.activations(percept))

    def drive(self, percept, left, right):
        """The step for activations already computed (RandomMove looks at them first)."""
        gains = self.ctx.gains
        front = percept.nearest(self.ctx.sectors.front)
        speed, gain = gains['speed'], gains['braitenberg_gain']
        track_left = speed * (1.0 - gain * right)
        track_right = speed * (1.0 - gain * left)
        v = (track_left + track_right) / 2.0
        omega = (track_right - track_left) / self.track_width
        stalled = v < 0.25 * speed and abs(omega) < 0.3
        if self.spin == 0 and (front < gains['reflex_distance'] or stalled):
            self.spin, self.spun, self.last_yaw = (1 if left <= right else -1), 0.0, percept.yaw
        if self.spin != 0:
            self.spun += abs(wrap_angle(percept.yaw - self.last_yaw))
            self.last_yaw = percept.yaw
            if self.spun >= math.radians(45.0) and front > gains['reflex_distance'] + 0.15:
                self.spin = 0
            else:
                return 0.0, self.spin * gains['turn_rate'], 'turning away'
        return v, omega, 'avoiding'


class RandomMove(Primitive):
    """Random (v, omega) segments of random length; Braitenberg avoidance takes over near
    obstacles ahead, and a curve towards a wall close beside the robot is mirrored away from it.

    The generator is reseeded at each activation from the bank's seed and the
    tick's stamp (in ms), so a run is reproducible whichever controller computes
    it, however often the primitive was reset in the background.
    """

    def __init__(self, ctx: Context, avoid: Braitenberg3b):
        self.ctx, self.avoid = ctx, avoid
        self.rng = None
        self.until = -math.inf          # stamp at which the segment ends
        self.segment = (0.0, 0.0)

    def reset(self, percept):
        self.rng = np.random.default_rng([self.ctx.seed, int(round(abs(percept.stamp) * 1000.0))])
        self.until = -math.inf
        self.avoid.reset(percept)

    def step(self, percept):
        gains = self.ctx.gains
        if percept.stamp >= self.until:
            self.until = percept.stamp + self.rng.exponential(gains['random_segment'])
            self.segment = (gains['speed'] * self.rng.uniform(0.3, 1.0),
                            gains['turn_rate'] * self.rng.uniform(-0.5, 0.5))
        left, right = self.avoid.activations(percept)
        if max(left, right) > 0.35 or self.avoid.spin:
            v, omega, _ = self.avoid.drive(percept, left, right)
            return v, omega, 'avoiding'
        v, omega = self.segment
        towards = 1 if omega > 0.0 else -1
        sectors = self.ctx.sectors
        if percept.nearest(sectors.side(towards) + sectors.front_side(towards)) < 0.45:
            # never curve into a wall beside the robot (the front rangers do not see it)
            omega = -omega
        return v, omega, 'wandering'

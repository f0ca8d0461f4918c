"""Approach: face the nearest object ahead and stop at a set distance (position_at_object)."""
import math

import numpy as np

from emobot_behaviours.primitives.base import Context, Primitive, clip


class PositionAtObject(Primitive):
    """Face the nearest object ahead and stop at a set distance from it.

    The bearing of the object is that of the centroid of the obstacle points the
    front rangers see (those within 0.15 m of the nearest); the robot turns to
    zero bearing and drives (forward or back) to the set front distance. With
    nothing ahead it turns on the spot to look for something.
    """

    def __init__(self, ctx: Context):
        self.ctx = ctx
        sectors = ctx.sectors
        self.arc = tuple(sorted(set(sectors.front) | set(sectors.front_left)
                                | set(sectors.front_right)))
        self.cos = np.cos(sectors.heading)
        self.sin = np.sin(sectors.heading)
        self.centre = tuple(i for i in sectors.front
                            if abs(sectors.heading[i]) < math.radians(20.0))

    def step(self, percept):
        gains, sectors = self.ctx.gains, self.ctx.sectors
        rangers = np.array(self.arc)
        distances = percept.distances[rangers]
        seen = np.isfinite(distances)
        if not seen.any():
            return 0.0, 0.5 * gains['turn_rate'], 'searching'
        rangers, distances = rangers[seen], distances[seen]
        near = distances <= distances.min() + 0.15
        points_x = sectors.x[rangers[near]] + distances[near] * self.cos[rangers[near]]
        points_y = sectors.y[rangers[near]] + distances[near] * self.sin[rangers[near]]
        bearing = math.atan2(float(points_y.mean()), float(points_x.mean()))
        front = percept.nearest(self.centre)
        if not math.isfinite(front):
            front = float(distances.min())
        error = front - gains['object_distance']
        omega = clip(3.0 * bearing, -gains['turn_rate'], gains['turn_rate'])
        v = (clip(1.5 * error, -gains['speed'], gains['speed'])
             * clip(1.0 - abs(bearing) / 0.5, 0.0, 1.0))
        if abs(error) < 0.02 and abs(bearing) < math.radians(4.0):
            return v, omega, 'in position'
        return v, omega, 'approaching'

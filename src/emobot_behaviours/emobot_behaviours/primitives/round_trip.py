"""Round trip: out with Braitenberg avoidance, then back to the start on odometry (round_trip)."""
import math

from emobot_common.angles import wrap_angle

from emobot_behaviours.primitives.base import DONE, Context, Primitive, clip
from emobot_behaviours.primitives.reactive import Braitenberg3b
from emobot_behaviours.primitives.sequence import Run, Sequence
from emobot_behaviours.primitives.wall_following import WallFollow


class GoBack(Primitive):
    """Head back to `home()` (odometry x, y; asked at the start), going round what is in the way.

    A small bug algorithm: drive towards home; an obstacle ahead starts a detour
    that follows its outline (wall following, the obstacle on the side it was seen
    on) until home lies ahead or on the far side and the way ahead is clear. DONE
    within `tolerance` of home.
    """

    def __init__(self, ctx: Context, home, tolerance: float = 0.15):
        self.ctx, self.home, self.tolerance = ctx, home, tolerance
        self.detours = {+1: WallFollow(ctx, +1), -1: WallFollow(ctx, -1)}

    def reset(self, percept):
        self.goal, self.detour = self.home(), None

    def step(self, percept):
        gains, sectors = self.ctx.gains, self.ctx.sectors
        dx, dy = self.goal[0] - percept.x, self.goal[1] - percept.y
        distance = math.hypot(dx, dy)
        if distance < self.tolerance:
            return 0.0, 0.0, DONE
        bearing = wrap_angle(math.atan2(dy, dx) - percept.yaw)
        front = percept.nearest(sectors.front)
        if self.detour is None and front < gains['front_distance'] and front < distance:
            left = percept.nearest(sectors.front_left + sectors.left)
            right = percept.nearest(sectors.front_right + sectors.right)
            side = 1 if left <= right else -1
            self.detour, self.detour_from = side, (percept.x, percept.y)
            self.detours[side].reset(percept)
        if self.detour is not None:
            moved = math.hypot(percept.x - self.detour_from[0], percept.y - self.detour_from[1])
            free_way = abs(bearing) < 0.3 or bearing * self.detour < 0.0
            if moved > 0.2 and free_way and front > gains['front_distance'] + 0.1:
                self.detour = None
            else:
                v, omega, _ = self.detours[self.detour].step(percept)
                return v, omega, 'going round'
        omega = clip(2.5 * bearing, -gains['turn_rate'], gains['turn_rate'])
        v = (gains['speed'] * clip(1.0 - abs(bearing) / 0.8, 0.0, 1.0)
             * clip(distance / 0.3, 0.3, 1.0))
        return v, omega, 'heading back'


class RoundTrip(Sequence):
    """Out for `round_trip_distance` of path with Braitenberg avoidance, then back to where it
    started (GoBack)."""

    def __init__(self, ctx: Context):
        super().__init__([Run(ctx, Braitenberg3b(ctx), 'round_trip_distance'),
                          GoBack(ctx, home=lambda: self.start)], ['outward', 'returning'])

    def reset(self, percept):
        self.start = (percept.x, percept.y)
        super().reset(percept)

"""Passage search: follow a wall to a gap wide enough and go through it (search_passage)."""
import math

from emobot_behaviours.primitives.base import Context, Primitive, clip
from emobot_behaviours.primitives.motion import Drive, Turn
from emobot_behaviours.primitives.sequence import Sequence
from emobot_behaviours.primitives.wall_following import WallFollow


class SearchPassage(Primitive):
    """Follow a wall until it opens into a gap wide enough, then turn into it and drive through.

    While following (wall on `side`), the forward side ranger losing the wall marks
    the near edge of a gap; the robot drives on straight, and the same ranger
    finding the wall again marks the far edge, which gives the gap's width on
    odometry. A wide enough gap: back up to put the body's centre on the gap's
    centre, turn 90° into it and drive through, centring between its edges. A gap
    that does not close within 1.5 m is the end of a wall: following resumes
    (the wall follower goes round it).
    """

    def __init__(self, ctx: Context, side: int):
        self.ctx, self.side = ctx, side
        self.follow = WallFollow(ctx, side)
        self.sensor = self.follow.side_front
        self.offset = float(ctx.sectors.x[self.sensor])
        self.state = 'following'
        self.plan = None

    def reset(self, percept):
        self.follow.reset(percept)
        self.state, self.plan, self.wall_seen = 'following', None, False

    def _wall(self, percept) -> bool:
        return percept.distances[self.sensor] < self.ctx.gains['wall_distance'] + 0.3

    def step(self, percept):
        if self.state == 'following':
            v, omega, phase = self.follow.step(percept)
            wall = self._wall(percept)
            if (phase != 'inner corner' and self.wall_seen and not wall
                    and not math.isnan(percept.distances[self.sensor])):
                self.state, self.gap_start = 'measuring', (percept.x, percept.y)
                return self.step(percept)
            self.wall_seen = wall and phase == 'following'
            return v, omega, 'following'
        if self.state == 'measuring':
            travelled = math.hypot(percept.x - self.gap_start[0], percept.y - self.gap_start[1])
            if self._wall(percept) or travelled > 1.5:
                if travelled > 1.5 or travelled < self.ctx.gains['passage_width']:
                    self.state, self.wall_seen = 'following', False
                    return self.step(percept)
                back = travelled / 2.0 - self.offset
                self.plan = Sequence(
                    [Drive(self.ctx, -back), Turn(self.ctx, self.side * math.pi / 2.0),
                     Drive(self.ctx, 2.0 * self.ctx.robot.length + 0.3)],
                    ['aligning', 'turning into gap', 'passing'])
                self.plan.reset(percept)
                self.state = 'passing'
                return self.step(percept)
            return self.ctx.gains['speed'] * 0.6, 0.0, 'measuring gap'
        v, omega, phase = self.plan.step(percept)
        if phase == 'passing':
            sectors = self.ctx.sectors
            left = percept.nearest(sectors.left + sectors.front_left)
            right = percept.nearest(sectors.right + sectors.front_right)
            if math.isfinite(left) and math.isfinite(right):
                omega = clip(2.0 * (left - right), -1.0, 1.0)
        return v, omega, phase

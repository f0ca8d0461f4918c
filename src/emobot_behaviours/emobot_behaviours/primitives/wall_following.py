"""Wall following: keep a wall on one side (wall_follow_left/right) or circle an object (orbit)."""
import math

import numpy as np

from emobot_common.angles import wrap_angle

from emobot_behaviours.primitives.base import Context, Primitive, clip


class WallFollow(Primitive):
    """Keep a wall (or an object's side) at a set clearance on one side, round corners and ends.

    side = +1 follows a wall on the left, -1 on the right. Three cases, by what the
    rangers on the wall's side (90°, and the 50° and 130° diagonals) and in front see:
    - *following*: the front and rear 90° rangers both see the wall: a proportional
      law on the clearance (the nearest side reading, corrected by the angle, or the
      50° ranger where the wall converges ahead) plus the angle to the wall;
    - *inner corner*: something ahead on the wall's side or straight ahead, closer
      than front_distance (closer than stop_distance + 0.12 m while rounding an end,
      so that the robot squeezes through a gap past a wall end): slow down and turn
      away from the wall; an obstacle only ahead on the far side steers the robot a
      little towards its wall instead;
    - *outer corner*: the wall ends (an outer corner, the 2 cm end of a wall, the
      far side of an object): the robot circles the last wall point it saw, kept in
      odometry, at the clearance (the body's centre at clearance + half the width
      from it), so that it comes round the end onto the wall's other face; after
      270° without seeing a wall again it gives the point up and drives straight on
      ('searching') until it finds one.

    Following the inside of a room turns the robot away from its wall side overall;
    going round a free-standing object turns it towards that side, a full turn per
    lap. With `leave_islands` (wall following) the robot leaves an object once it has
    wound a full turn round it: it turns a quarter turn away and drives straight on
    for `leave_distance` before it follows whatever wall it meets ('leaving'), so
    that a pillar does not hold it for ever. Without it (orbit) it circles the object.
    """

    def __init__(self, ctx: Context, side: int, distance_gain: str = 'wall_distance',
                 leave_islands: bool = True, leave_distance: float = 0.6):
        self.ctx, self.side, self.distance_gain = ctx, side, distance_gain
        self.leave_islands, self.leave_distance = leave_islands, leave_distance
        sectors = ctx.sectors
        headings = sectors.heading
        # the 90° rangers, front first
        self.side_rangers = tuple(sorted(sectors.side(side), key=lambda i: -sectors.x[i]))
        self.side_front, self.side_rear = self.side_rangers[0], self.side_rangers[-1]
        self.side_baseline = float(sectors.x[self.side_front] - sectors.x[self.side_rear])
        self.front_diagonal = tuple(i for i in sectors.front_side(side)
                                    if abs(math.degrees(headings[i])) > 40.0)
        self.rear_diagonal = tuple(i for i, h in enumerate(headings)
                                   if 110.0 <= side * math.degrees(h) <= 150.0)
        self.wall_rangers = self.front_diagonal + self.side_rangers + self.rear_diagonal
        self.centre = tuple(i for i in sectors.front if abs(headings[i]) < 0.01)
        self.front_own = tuple(i for i in sectors.front if side * headings[i] > 0.01)
        self.front_far = tuple(i for i in sectors.front if side * headings[i] < -0.01)
        self.ranger_x, self.ranger_y = sectors.x.tolist(), sectors.y.tolist()
        self.ranger_cos, self.ranger_sin = np.cos(headings).tolist(), np.sin(headings).tolist()
        self.reset(None)

    def reset(self, percept):
        self.anchor = None           # odometry position of the nearest wall point last seen
        self.turned = 0.0            # yaw turned round the anchor since the wall was last seen
        self.last_yaw = None         # for `turned` and `wound`
        self.wound = 0.0             # net turn towards the wall side (never below 0)
        # while leaving an object: (turned so far, odometry x, y where it went straight)
        self.leaving = None

    def _remember(self, percept, reach):
        """Keep the nearest wall-side point the rangers see (if any) as the anchor, in odometry."""
        distances, best, point = percept.distance_list, math.inf, None
        for i in self.wall_rangers:
            if distances[i] < reach:
                px = self.ranger_x[i] + distances[i] * self.ranger_cos[i]
                py = self.ranger_y[i] + distances[i] * self.ranger_sin[i]
                squared = px * px + py * py
                if squared < best:
                    best, point = squared, (px, py)
        if point is not None:
            cos_yaw, sin_yaw = math.cos(percept.yaw), math.sin(percept.yaw)
            self.anchor = (percept.x + cos_yaw * point[0] - sin_yaw * point[1],
                           percept.y + sin_yaw * point[0] + cos_yaw * point[1])
            self.turned = 0.0
        return point is not None

    def _leave(self, percept, dyaw):
        """A quarter turn away from the object, then straight on for leave_distance; None when
        done."""
        gains = self.ctx.gains
        turned, x0, y0 = self.leaving
        if turned < math.pi / 2.0:
            self.leaving = (turned + abs(dyaw), percept.x, percept.y)
            return 0.0, -self.side * gains['turn_rate'], 'leaving'
        if (math.hypot(percept.x - x0, percept.y - y0) < self.leave_distance
                and percept.nearest(self.ctx.sectors.front) > gains['front_distance']):
            return gains['speed'], 0.0, 'leaving'
        self.leaving, self.anchor, self.wound = None, None, 0.0
        return None

    def step(self, percept):
        gains, ctx, side, distances = self.ctx.gains, self.ctx, self.side, percept.distance_list
        dyaw = 0.0 if self.last_yaw is None else wrap_angle(percept.yaw - self.last_yaw)
        self.last_yaw = percept.yaw
        if self.leaving is not None:
            command = self._leave(percept, dyaw)
            if command is not None:
                return command
        target = gains[self.distance_gain]
        reach = min(ctx.max_range, target + 0.35)
        stop, front_distance = gains['stop_distance'], gains['front_distance']
        seen = self._remember(percept, reach)
        if self.anchor is not None:
            self.wound = max(0.0, self.wound + side * dyaw)
            if self.leave_islands and self.wound > 2.0 * math.pi:
                self.leaving = (0.0, percept.x, percept.y)
                return self._leave(percept, 0.0)
        following = distances[self.side_front] < reach and distances[self.side_rear] < reach
        anchor = None
        if self.anchor is not None:
            cos_yaw, sin_yaw = math.cos(percept.yaw), math.sin(percept.yaw)
            dx, dy = self.anchor[0] - percept.x, self.anchor[1] - percept.y
            anchor = (cos_yaw * dx + sin_yaw * dy, -sin_yaw * dx + cos_yaw * dy)   # in base_link
        # the anchor abeam or behind: rounding an end
        rounding = not following and anchor is not None and anchor[0] <= 0.05
        ahead = min(percept.nearest(self.centre), percept.nearest(self.front_own))
        if ahead < (stop + 0.12 if rounding else front_distance):
            closeness = clip((front_distance - ahead) / (front_distance - stop), 0.0, 1.0)
            v = gains['speed'] * 0.5 * (1.0 - closeness)
            return v, -side * gains['turn_rate'] * clip(closeness, 0.4, 1.0), 'inner corner'
        far = percept.nearest(self.front_far)
        squeeze = side * 0.5 * gains['turn_rate'] * clip(
            (front_distance - far) / (front_distance - stop), 0.0, 1.0)
        if following:
            # > 0: heading away from the wall
            angle = math.atan2(distances[self.side_front] - distances[self.side_rear],
                               self.side_baseline)
            clearance = percept.nearest(self.side_rangers) * math.cos(angle)
            diagonal = percept.nearest(self.front_diagonal)
            # the 50° ranger sees a wall converging ahead before the side ones do
            if diagonal < reach:
                clearance = min(clearance,
                                diagonal * abs(self.ranger_sin[self.front_diagonal[0]]) - 0.01)
            omega = side * (gains['wall_gain'] * (clearance - target)
                            + gains['wall_angle_gain'] * angle) + squeeze
            omega = clip(omega, -gains['turn_rate'], gains['turn_rate'])
            v = gains['speed'] * (1.0 - 0.5 * abs(omega) / gains['turn_rate'])
            return v, omega, 'following'
        if anchor is not None and not seen:
            self.turned += abs(dyaw)
        if anchor is None or self.turned > 1.5 * math.pi:
            self.anchor, self.wound = None, 0.0
            return gains['speed'], squeeze, 'searching'
        radius = target + ctx.half_width
        # mirrored: +90° is abeam on the wall's side
        bearing = math.atan2(side * anchor[1], anchor[0])
        v = gains['speed']
        omega = side * (v / radius + 2.0 * (math.hypot(*anchor) - radius)
                        + 1.5 * (bearing - math.pi / 2.0))
        omega = clip(omega + squeeze, -gains['turn_rate'], gains['turn_rate'])
        return v * (1.0 - 0.5 * abs(omega) / gains['turn_rate']), omega, 'outer corner'

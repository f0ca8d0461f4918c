"""The behaviour primitives: closed-loop controllers on the rangers, lights and odometry.

Every primitive follows the same small protocol: ``reset(percept)`` when it becomes
active (the bank calls it when its weight rises from zero), then ``step(percept)``
once per tick, returning ``(v, omega, phase)``. The phase is a short word for the
status topic ('following', 'turning', 'done', ...). A primitive never sees ground
truth or a map (paper §6.2: walls may be moved during a run); the safety layer
(safety.py) sits underneath all of them.

Mid-level-2 primitives and the finite §6.2 moves are *sequences* of steps (turn by
an angle, drive a distance, run a reactive controller for a distance, go back to
the start), so that "escape", "side step right" or "20° left turn" are the same
machinery with different steps instead of copies. A finished sequence holds
still and reports 'done' until the selector chooses again.
"""
import math

import numpy as np


def wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


def clip(value: float, lo: float, hi: float) -> float:
    return lo if value < lo else hi if value > hi else value


class Context:
    """What every primitive is built from: the robot model, its ranger sectors and the gains."""

    def __init__(self, robot, sectors, gains, seed: int):
        self.robot = robot
        self.sectors = sectors
        self.gains = gains
        self.seed = int(seed)
        self.half_width = robot.width / 2.0
        self.max_range = robot.ir_max_range
        self.min_range = robot.ir_min_range


class Primitive:
    def reset(self, percept):
        """Start afresh from this tick (the primitive has just been selected)."""

    def step(self, percept):
        raise NotImplementedError


class Constant(Primitive):
    """Low level (paper §6.2): a fixed (v, omega), e.g. forward at 0.2 m/s or turning at 96°/s."""

    def __init__(self, v: float, omega: float, phase: str = 'moving'):
        self.command = (float(v), float(omega), phase)

    def step(self, percept):
        return self.command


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
        robot, s = ctx.robot, ctx.sectors
        headings = np.degrees(s.heading)
        self.left = np.flatnonzero((headings >= 0.0) & (headings <= 95.0)).tolist()
        self.right = np.flatnonzero((headings <= 0.0) & (headings >= -95.0)).tolist()
        weight = 0.2 + 0.8 * np.cos(s.heading)
        self.w_left, self.w_right = weight[self.left].tolist(), weight[self.right].tolist()
        self.track_width = robot.track_width
        self.spin = 0

    def reset(self, percept):
        self.spin = 0

    def activations(self, percept):
        """(left, right): the strongest weighted activation of each side's rangers."""
        ctx, d = self.ctx, percept.distance_list
        reach = min(ctx.gains['braitenberg_range'], ctx.max_range)
        span = reach - ctx.min_range

        def strongest(indices, weights):
            best = -math.inf
            for i, w in zip(indices, weights):
                r = d[i] if d[i] < reach else reach     # free space and invalid (nan) read as reach: 0
                a = (reach - r) / span
                a = w * (a if a < 1.0 else 1.0)
                if a > best:
                    best = a
            return best
        return strongest(self.left, self.w_left), strongest(self.right, self.w_right)

    def step(self, percept):
        return self.drive(percept, *self.activations(percept))

    def drive(self, percept, left, right):
        """The step for activations already computed (RandomMove looks at them first)."""
        g = self.ctx.gains
        front = percept.nearest(self.ctx.sectors.front)
        v0, k = g['speed'], g['braitenberg_gain']
        track_left = v0 * (1.0 - k * right)
        track_right = v0 * (1.0 - k * left)
        v, omega = (track_left + track_right) / 2.0, (track_right - track_left) / self.track_width
        stalled = v < 0.25 * v0 and abs(omega) < 0.3
        if self.spin == 0 and (front < g['reflex_distance'] or stalled):
            self.spin, self.spun, self.last_yaw = (1 if left <= right else -1), 0.0, percept.yaw
        if self.spin != 0:
            self.spun += abs(wrap(percept.yaw - self.last_yaw))
            self.last_yaw = percept.yaw
            if self.spun >= math.radians(45.0) and front > g['reflex_distance'] + 0.15:
                self.spin = 0
            else:
                return 0.0, self.spin * g['turn_rate'], 'turning away'
        return v, omega, 'avoiding'


class WallFollow(Primitive):
    """Keep a wall (or an object's side) at a set clearance on one side, round its corners and ends.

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
        s = ctx.sectors
        self.side_idx = tuple(sorted(s.side(side), key=lambda i: -s.x[i]))      # the 90° rangers, front first
        self.side_front, self.side_rear = self.side_idx[0], self.side_idx[-1]
        self.base = float(s.x[self.side_front] - s.x[self.side_rear])
        self.diag = tuple(i for i in s.front_side(side) if abs(math.degrees(s.heading[i])) > 40.0)
        self.rear_diag = tuple(i for i, h in enumerate(s.heading) if 110.0 <= side * math.degrees(h) <= 150.0)
        self.wall_idx = self.diag + self.side_idx + self.rear_diag
        self.centre = tuple(i for i in s.front if abs(s.heading[i]) < 0.01)
        self.front_own = tuple(i for i in s.front if side * s.heading[i] > 0.01)
        self.front_far = tuple(i for i in s.front if side * s.heading[i] < -0.01)
        self.ranger_x, self.ranger_y = s.x.tolist(), s.y.tolist()
        self.ranger_cos, self.ranger_sin = np.cos(s.heading).tolist(), np.sin(s.heading).tolist()
        self.reset(None)

    def reset(self, percept):
        self.anchor = None           # odometry position of the nearest wall point last seen
        self.turned = 0.0            # yaw turned round the anchor since the wall was last seen
        self.last_yaw = None         # for `turned` and `wound`
        self.wound = 0.0             # net turn towards the wall side (never below 0)
        self.leaving = None          # while leaving an object: (turned so far, odometry x, y where it went straight)

    def _remember(self, percept, reach):
        """Keep the nearest wall-side point the rangers see (if any) as the anchor, in odometry."""
        d, best, point = percept.distance_list, math.inf, None
        for i in self.wall_idx:
            if d[i] < reach:
                px = self.ranger_x[i] + d[i] * self.ranger_cos[i]
                py = self.ranger_y[i] + d[i] * self.ranger_sin[i]
                r = px * px + py * py
                if r < best:
                    best, point = r, (px, py)
        if point is not None:
            c, s = math.cos(percept.yaw), math.sin(percept.yaw)
            self.anchor = (percept.x + c * point[0] - s * point[1], percept.y + s * point[0] + c * point[1])
            self.turned = 0.0
        return point is not None

    def _leave(self, percept, dyaw):
        """A quarter turn away from the object, then straight on for leave_distance; None when done."""
        g = self.ctx.gains
        turned, x0, y0 = self.leaving
        if turned < math.pi / 2.0:
            self.leaving = (turned + abs(dyaw), percept.x, percept.y)
            return 0.0, -self.side * g['turn_rate'], 'leaving'
        if math.hypot(percept.x - x0, percept.y - y0) < self.leave_distance and percept.nearest(self.ctx.sectors.front) > \
                g['front_distance']:
            return g['speed'], 0.0, 'leaving'
        self.leaving, self.anchor, self.wound = None, None, 0.0
        return None

    def step(self, percept):
        g, ctx, side, d = self.ctx.gains, self.ctx, self.side, percept.distance_list
        dyaw = 0.0 if self.last_yaw is None else wrap(percept.yaw - self.last_yaw)
        self.last_yaw = percept.yaw
        if self.leaving is not None:
            command = self._leave(percept, dyaw)
            if command is not None:
                return command
        target = g[self.distance_gain]
        reach = min(ctx.max_range, target + 0.35)
        stop, front_distance = g['stop_distance'], g['front_distance']
        seen = self._remember(percept, reach)
        if self.anchor is not None:
            self.wound = max(0.0, self.wound + side * dyaw)
            if self.leave_islands and self.wound > 2.0 * math.pi:
                self.leaving = (0.0, percept.x, percept.y)
                return self._leave(percept, 0.0)
        following = d[self.side_front] < reach and d[self.side_rear] < reach
        anchor = None
        if self.anchor is not None:
            c, s = math.cos(percept.yaw), math.sin(percept.yaw)
            dx, dy = self.anchor[0] - percept.x, self.anchor[1] - percept.y
            anchor = (c * dx + s * dy, -s * dx + c * dy)               # the anchor in base_link
        rounding = not following and anchor is not None and anchor[0] <= 0.05   # abeam or behind: an end
        ahead = min(percept.nearest(self.centre), percept.nearest(self.front_own))
        if ahead < (stop + 0.12 if rounding else front_distance):
            closeness = clip((front_distance - ahead) / (front_distance - stop), 0.0, 1.0)
            v = g['speed'] * 0.5 * (1.0 - closeness)
            return v, -side * g['turn_rate'] * clip(closeness, 0.4, 1.0), 'inner corner'
        far = percept.nearest(self.front_far)
        squeeze = side * 0.5 * g['turn_rate'] * clip((front_distance - far) / (front_distance - stop), 0.0, 1.0)
        if following:
            angle = math.atan2(d[self.side_front] - d[self.side_rear], self.base)   # > 0: heading away
            clearance = percept.nearest(self.side_idx) * math.cos(angle)
            diag = percept.nearest(self.diag)
            if diag < reach:       # the 50° ranger sees the wall converging ahead before the side ones do
                clearance = min(clearance, diag * abs(self.ranger_sin[self.diag[0]]) - 0.01)
            omega = side * (g['wall_gain'] * (clearance - target) + g['wall_angle_gain'] * angle) + squeeze
            omega = clip(omega, -g['turn_rate'], g['turn_rate'])
            return g['speed'] * (1.0 - 0.5 * abs(omega) / g['turn_rate']), omega, 'following'
        if anchor is not None and not seen:
            self.turned += abs(dyaw)
        if anchor is None or self.turned > 1.5 * math.pi:
            self.anchor, self.wound = None, 0.0
            return g['speed'], squeeze, 'searching'
        radius = target + ctx.half_width
        bearing = math.atan2(side * anchor[1], anchor[0])          # mirrored: +90° is abeam on the wall's side
        v = g['speed']
        omega = side * (v / radius + 2.0 * (math.hypot(*anchor) - radius) + 1.5 * (bearing - math.pi / 2.0))
        omega = clip(omega + squeeze, -g['turn_rate'], g['turn_rate'])
        return v * (1.0 - 0.5 * abs(omega) / g['turn_rate']), omega, 'outer corner'


class PositionAtObject(Primitive):
    """Face the nearest object ahead and stop at a set distance from it.

    The bearing of the object is that of the centroid of the obstacle points the
    front rangers see (those within 0.15 m of the nearest); the robot turns to
    zero bearing and drives (forward or back) to the set front distance. With
    nothing ahead it turns on the spot to look for something.
    """

    def __init__(self, ctx: Context):
        self.ctx = ctx
        s = ctx.sectors
        self.arc = tuple(sorted(set(s.front) | set(s.front_left) | set(s.front_right)))
        self.cos = np.cos(s.heading)
        self.sin = np.sin(s.heading)
        self.centre = tuple(i for i in s.front if abs(s.heading[i]) < math.radians(20.0))

    def step(self, percept):
        g, s = self.ctx.gains, self.ctx.sectors
        idx = np.array(self.arc)
        d = percept.distances[idx]
        seen = np.isfinite(d)
        if not seen.any():
            return 0.0, 0.5 * g['turn_rate'], 'searching'
        idx, d = idx[seen], d[seen]
        near = d <= d.min() + 0.15
        px = s.x[idx[near]] + d[near] * self.cos[idx[near]]
        py = s.y[idx[near]] + d[near] * self.sin[idx[near]]
        bearing = math.atan2(float(py.mean()), float(px.mean()))
        front = percept.nearest(self.centre)
        if not math.isfinite(front):
            front = float(d.min())
        error = front - g['object_distance']
        omega = clip(3.0 * bearing, -g['turn_rate'], g['turn_rate'])
        v = clip(1.5 * error, -g['speed'], g['speed']) * clip(1.0 - abs(bearing) / 0.5, 0.0, 1.0)
        if abs(error) < 0.02 and abs(bearing) < math.radians(4.0):
            return v, omega, 'in position'
        return v, omega, 'approaching'


class RandomMove(Primitive):
    """Random (v, omega) segments of random length; Braitenberg avoidance takes over near obstacles
    ahead, and a curve towards a wall close beside the robot is mirrored away from it.

    The generator is reseeded at each activation from the bank's seed and the
    tick's stamp (in ms), so a run is reproducible whichever controller computes
    it, however often the primitive was reset in the background.
    """

    def __init__(self, ctx: Context, avoid: Braitenberg3b):
        self.ctx, self.avoid = ctx, avoid
        self.rng = None
        self.until = -math.inf
        self.segment = (0.0, 0.0)

    def reset(self, percept):
        self.rng = np.random.default_rng([self.ctx.seed, int(round(abs(percept.stamp) * 1000.0))])
        self.until = -math.inf
        self.avoid.reset(percept)

    def step(self, percept):
        g = self.ctx.gains
        if percept.stamp >= self.until:
            self.until = percept.stamp + self.rng.exponential(g['random_segment'])
            self.segment = (g['speed'] * self.rng.uniform(0.3, 1.0), g['turn_rate'] * self.rng.uniform(-0.5, 0.5))
        left, right = self.avoid.activations(percept)
        if max(left, right) > 0.35 or self.avoid.spin:
            v, omega, _ = self.avoid.drive(percept, left, right)
            return v, omega, 'avoiding'
        v, omega = self.segment
        towards = 1 if omega > 0.0 else -1
        s = self.ctx.sectors
        if percept.nearest(s.side(towards) + s.front_side(towards)) < 0.45:
            omega = -omega      # never curve into a wall beside the robot (the front rangers do not see it)
        return v, omega, 'wandering'


# --- sequences of steps ----------------------------------------------------------

class Stall:
    """Whether a step has made no progress (STALL_DISTANCE or STALL_ANGLE on odometry) for STALL_TIME:
    the safety layer holds its motion back (an obstacle the step itself does not look for, a turn that
    would sweep a corner into a wall). The step then ends instead of holding the robot there for ever."""

    def start(self, percept):
        self.stamp, self.x, self.y, self.yaw = percept.stamp, percept.x, percept.y, percept.yaw

    def stalled(self, percept) -> bool:
        if (math.hypot(percept.x - self.x, percept.y - self.y) >= STALL_DISTANCE
                or abs(wrap(percept.yaw - self.yaw)) >= STALL_ANGLE):
            self.start(percept)
            return False
        return percept.stamp - self.stamp > STALL_TIME


STALL_TIME, STALL_DISTANCE, STALL_ANGLE = 1.0, 0.01, math.radians(2.0)


class Turn:
    """Turn on the spot by `angle` (rad, + left), measured on odometry. away=True: the sign is
    chosen at the start, towards the side with more free space. Ends early when it stalls."""

    def __init__(self, ctx: Context, angle: float, away: bool = False):
        self.ctx, self.angle, self.away = ctx, angle, away

    def start(self, percept, origin):
        self.sign = math.copysign(1.0, self.angle)
        if self.away:
            s = self.ctx.sectors
            left = percept.nearest(s.left + s.front_left)
            right = percept.nearest(s.right + s.front_right)
            self.sign = 1.0 if left >= right else -1.0
        self.last, self.turned = percept.yaw, 0.0
        self.stall = Stall()
        self.stall.start(percept)

    def update(self, percept):
        self.turned += wrap(percept.yaw - self.last) * self.sign
        self.last = percept.yaw
        remaining = abs(self.angle) - self.turned
        if remaining <= math.radians(2.0) or self.stall.stalled(percept):
            return 0.0, 0.0, True
        rate = self.ctx.gains['turn_rate'] * clip(remaining / 0.5, 0.25, 1.0)
        return 0.0, self.sign * rate, False


class Drive:
    """Drive straight (forward for distance > 0, back for < 0) on odometry, or until `until(percept)`;
    ends early when it stalls."""

    def __init__(self, ctx: Context, distance: float, until=None):
        self.ctx, self.distance, self.until = ctx, distance, until

    def start(self, percept, origin):
        self.x0, self.y0 = percept.x, percept.y
        self.stall = Stall()
        self.stall.start(percept)
        self.blocked = False             # it ended because it stalled

    def update(self, percept):
        travelled = math.hypot(percept.x - self.x0, percept.y - self.y0)
        remaining = abs(self.distance) - travelled
        if remaining <= 0.01 or (self.until is not None and self.until(percept)):
            return 0.0, 0.0, True
        if self.stall.stalled(percept):
            self.blocked = True
            return 0.0, 0.0, True
        speed = self.ctx.gains['speed'] * clip(remaining / 0.15, 0.3, 1.0)
        return math.copysign(speed, self.distance), 0.0, False


class TurnUntil:
    """Turn on the spot (sign +1 left, -1 right) until `until(percept)`, by at least `at_least()` (rad,
    asked at the start); ends early when it stalls."""

    def __init__(self, ctx: Context, sign: float, until, at_least=lambda: 0.0):
        self.ctx, self.sign, self.until, self.minimum = ctx, sign, until, at_least

    def start(self, percept, origin):
        self.last, self.turned, self.at_least = percept.yaw, 0.0, self.minimum()
        self.stall = Stall()
        self.stall.start(percept)

    def update(self, percept):
        self.turned += abs(wrap(percept.yaw - self.last))
        self.last = percept.yaw
        if (self.turned >= self.at_least and self.until(percept)) or self.stall.stalled(percept):
            return 0.0, 0.0, True
        return 0.0, self.sign * self.ctx.gains['turn_rate'], False


class Run:
    """Run a reactive primitive until the odometry path length reaches `distance_gain` (a gain's name),
    or for as long as the sequence stays selected when it is None."""

    def __init__(self, ctx: Context, primitive: Primitive, distance_gain: str = None):
        self.ctx, self.primitive, self.distance_gain = ctx, primitive, distance_gain

    def start(self, percept, origin):
        self.primitive.reset(percept)
        self.last, self.path = (percept.x, percept.y), 0.0

    def update(self, percept):
        self.path += math.hypot(percept.x - self.last[0], percept.y - self.last[1])
        self.last = (percept.x, percept.y)
        if self.distance_gain is not None and self.path >= self.ctx.gains[self.distance_gain]:
            return 0.0, 0.0, True
        v, omega, _ = self.primitive.step(percept)
        return v, omega, False


class GoBack:
    """Head back to where the sequence started (odometry), going round what is in the way.

    A small bug algorithm: drive towards the start; an obstacle ahead starts a
    detour that follows its outline (wall following, the obstacle on the side it
    was seen on) until the start lies ahead or on the far side and the way ahead
    is clear.
    """

    def __init__(self, ctx: Context, tolerance: float = 0.15):
        self.ctx, self.tolerance = ctx, tolerance
        self.detours = {+1: WallFollow(ctx, +1), -1: WallFollow(ctx, -1)}

    def start(self, percept, origin):
        self.goal, self.detour = origin, None

    def update(self, percept):
        g, s = self.ctx.gains, self.ctx.sectors
        dx, dy = self.goal[0] - percept.x, self.goal[1] - percept.y
        distance = math.hypot(dx, dy)
        if distance < self.tolerance:
            return 0.0, 0.0, True
        bearing = wrap(math.atan2(dy, dx) - percept.yaw)
        front = percept.nearest(s.front)
        if self.detour is None and front < g['front_distance'] and front < distance:
            side = 1 if percept.nearest(s.front_left + s.left) <= percept.nearest(s.front_right + s.right) else -1
            self.detour, self.detour_from = side, (percept.x, percept.y)
            self.detours[side].reset(percept)
        if self.detour is not None:
            moved = math.hypot(percept.x - self.detour_from[0], percept.y - self.detour_from[1])
            free_way = abs(bearing) < 0.3 or bearing * self.detour < 0.0
            if moved > 0.2 and free_way and front > g['front_distance'] + 0.1:
                self.detour = None
            else:
                v, omega, _ = self.detours[self.detour].step(percept)
                return v, omega, False
        omega = clip(2.5 * bearing, -g['turn_rate'], g['turn_rate'])
        v = g['speed'] * clip(1.0 - abs(bearing) / 0.8, 0.0, 1.0) * clip(distance / 0.3, 0.3, 1.0)
        return v, omega, False


class Sequence(Primitive):
    """Steps one after the other; `names` label the phases. repeat=True starts over when done."""

    def __init__(self, steps, names, repeat: bool = False):
        if len(steps) != len(names) or not steps:
            raise ValueError('a sequence needs one name per step')
        self.steps, self.names, self.repeat = list(steps), list(names), repeat
        self.index = None

    def reset(self, percept):
        self.origin = (percept.x, percept.y, percept.yaw)
        self.index = 0
        self.steps[0].start(percept, self.origin)

    def step(self, percept):
        for _ in range(len(self.steps) + 1):    # a step may finish at once: go on to the next
            if self.index >= len(self.steps):
                return 0.0, 0.0, 'done'
            v, omega, done = self.steps[self.index].update(percept)
            if not done:
                return v, omega, self.names[self.index]
            self.index += 1
            if self.index == len(self.steps) and self.repeat:
                self.index = 0
            if self.index < len(self.steps):
                self.steps[self.index].start(percept, self.origin)
        return 0.0, 0.0, self.names[self.index % len(self.steps)]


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
            if phase != 'inner corner' and self.wall_seen and not wall and not math.isnan(percept.distances[self.sensor]):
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
            s = self.ctx.sectors
            left = percept.nearest(s.left + s.front_left)
            right = percept.nearest(s.right + s.front_right)
            if math.isfinite(left) and math.isfinite(right):
                omega = clip(2.0 * (left - right), -1.0, 1.0)
        return v, omega, phase

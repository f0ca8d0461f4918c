"""The behaviour primitives: closed-loop controllers on the rangers, lights and odometry.

Every primitive follows the same small protocol: ``reset(obs)`` when it becomes
active (the bank calls it when its weight rises from zero), then ``step(obs)``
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
    def reset(self, obs):
        """Start afresh from this tick (the primitive has just been selected)."""

    def step(self, obs):
        raise NotImplementedError


class Constant(Primitive):
    """Low level (paper §6.2): a fixed (v, omega), e.g. forward at 0.2 m/s or turning at 96°/s."""

    def __init__(self, v: float, omega: float, phase: str = 'moving'):
        self.command = (float(v), float(omega), phase)

    def step(self, obs):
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

    def reset(self, obs):
        self.spin = 0

    def activations(self, obs):
        """(left, right): the strongest weighted activation of each side's rangers."""
        ctx, d = self.ctx, obs.dl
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

    def step(self, obs):
        return self.drive(obs, *self.activations(obs))

    def drive(self, obs, left, right):
        """The step for activations already computed (RandomMove looks at them first)."""
        g = self.ctx.gains
        front = obs.nearest(self.ctx.sectors.front)
        v0, k = g['speed'], g['braitenberg_gain']
        track_left = v0 * (1.0 - k * right)
        track_right = v0 * (1.0 - k * left)
        v, omega = (track_left + track_right) / 2.0, (track_right - track_left) / self.track_width
        stalled = v < 0.25 * v0 and abs(omega) < 0.3
        if self.spin == 0 and (front < g['reflex_distance'] or stalled):
            self.spin, self.spun, self.last_yaw = (1 if left <= right else -1), 0.0, obs.yaw
        if self.spin != 0:
            self.spun += abs(wrap(obs.yaw - self.last_yaw))
            self.last_yaw = obs.yaw
            if self.spun >= math.radians(45.0) and front > g['reflex_distance'] + 0.15:
                self.spin = 0
            else:
                return 0.0, self.spin * g['turn_rate'], 'turning away'
        return v, omega, 'avoiding'


class WallFollow(Primitive):
    """Keep a wall (or an object's side) at a set clearance on one side.

    side = +1 follows a wall on the left, -1 on the right. A proportional law on
    the side clearance plus the angle to the wall (from the front and rear side
    rangers); an obstacle ahead (an inner corner) turns the robot away from the
    wall; when the wall is lost (an outer corner, the end of a wall, the far side
    of an object) it drives on until the last point it saw of the wall (kept in
    odometry) is beside it, so that the front corner clears a thin wall end in
    the rangers' blind gap between 50° and 90°, then curves towards the wall's
    side for up to 270°, and after that drives straight on until it finds a wall
    again. `orbit` is this controller round a free-standing object, with its own
    clearance.
    """

    def __init__(self, ctx: Context, side: int, distance_gain: str = 'wall_distance'):
        self.ctx, self.side = ctx, side
        self.distance_gain = distance_gain
        s = ctx.sectors
        side_idx = sorted(s.side(side), key=lambda i: -s.x[i])
        self.side_idx = tuple(side_idx)
        self.side_front, self.side_rear = side_idx[0], side_idx[-1]
        self.base = float(s.x[self.side_front] - s.x[self.side_rear])
        self.diag = tuple(i for i in s.front_side(side) if abs(math.degrees(s.heading[i])) > 40.0)
        self.lost_yaw = None
        self.lost_turned = math.inf      # no wall yet: search straight ahead
        self.anchor = None               # odometry position of the last wall point seen

    def reset(self, obs):
        self.lost_yaw = None
        self.lost_turned = math.inf
        self.anchor = None

    def remember(self, obs, lost):
        """Keep the nearest point of the wall that the side rangers see, in the odometry frame."""
        d, nearest, k = obs.dl, lost, None
        for i in self.side_idx + self.diag:
            if d[i] < nearest:
                nearest, k = d[i], i
        if k is None:
            return
        s = self.ctx.sectors
        px, py = s.x[k] + nearest * math.cos(s.heading[k]), s.y[k] + nearest * math.sin(s.heading[k])
        c, sn = math.cos(obs.yaw), math.sin(obs.yaw)
        self.anchor = (obs.x + c * px - sn * py, obs.y + sn * px + c * py)

    def step(self, obs):
        g, ctx, side = self.ctx.gains, self.ctx, self.side
        target = g[self.distance_gain]
        lost = min(ctx.max_range, target + 0.35)
        front = obs.nearest(ctx.sectors.front)
        near_side = obs.nearest(self.side_idx + self.diag)
        stop = g['stop_distance']
        if front < g['front_distance']:
            self.lost_yaw, self.lost_turned = None, 0.0
            self.remember(obs, lost)
            closeness = (g['front_distance'] - front) / (g['front_distance'] - stop)
            v = g['speed'] * 0.5 * clip(1.0 - closeness, 0.0, 1.0)
            return v, -side * g['turn_rate'] * clip(closeness, 0.4, 1.0), 'inner corner'
        if near_side < lost:
            self.lost_yaw, self.lost_turned = None, 0.0
            self.remember(obs, lost)
            d = obs.capped(self.side_idx, lost)
            angle = math.atan2(d[0] - d[-1], self.base)         # > 0: heading away from the wall
            clearance = min(d) * math.cos(angle)
            diag = obs.nearest(self.diag)
            if math.isfinite(diag):
                # the 50° ranger sees the wall converging ahead before the side ones do
                heading = abs(float(ctx.sectors.heading[self.diag[0]]))
                clearance = min(clearance, diag * math.sin(heading) - 0.01)
            omega = side * (g['wall_gain'] * (clearance - target) + g['wall_angle_gain'] * angle)
            omega = clip(omega, -g['turn_rate'], g['turn_rate'])
            v = g['speed'] * (1.0 - 0.5 * abs(omega) / g['turn_rate'])
            return v, omega, 'following'
        if self.lost_yaw is not None:
            self.lost_turned += abs(wrap(obs.yaw - self.lost_yaw))
        self.lost_yaw = obs.yaw
        v = g['speed'] * 0.6
        if self.anchor is not None:
            dx, dy = self.anchor[0] - obs.x, self.anchor[1] - obs.y
            if math.cos(obs.yaw) * dx + math.sin(obs.yaw) * dy > 0.0:
                return v, 0.0, 'outer corner'           # the wall's end is still ahead of the centre
            self.anchor = None
        if self.lost_turned < 1.5 * math.pi:
            return v, side * v / (target + ctx.half_width), 'outer corner'
        return g['speed'], 0.0, 'searching'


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

    def step(self, obs):
        g, s = self.ctx.gains, self.ctx.sectors
        idx = np.array(self.arc)
        d = obs.d[idx]
        seen = np.isfinite(d)
        if not seen.any():
            return 0.0, 0.5 * g['turn_rate'], 'searching'
        idx, d = idx[seen], d[seen]
        near = d <= d.min() + 0.15
        px = s.x[idx[near]] + d[near] * self.cos[idx[near]]
        py = s.y[idx[near]] + d[near] * self.sin[idx[near]]
        bearing = math.atan2(float(py.mean()), float(px.mean()))
        front = obs.nearest(self.centre)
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

    def reset(self, obs):
        self.rng = np.random.default_rng([self.ctx.seed, int(round(abs(obs.stamp) * 1000.0))])
        self.until = -math.inf
        self.avoid.reset(obs)

    def step(self, obs):
        g = self.ctx.gains
        if obs.stamp >= self.until:
            self.until = obs.stamp + self.rng.exponential(g['random_segment'])
            self.segment = (g['speed'] * self.rng.uniform(0.3, 1.0), g['turn_rate'] * self.rng.uniform(-0.5, 0.5))
        left, right = self.avoid.activations(obs)
        if max(left, right) > 0.35 or self.avoid.spin:
            v, omega, _ = self.avoid.drive(obs, left, right)
            return v, omega, 'avoiding'
        v, omega = self.segment
        towards = 1 if omega > 0.0 else -1
        s = self.ctx.sectors
        if obs.nearest(s.side(towards) + s.front_side(towards)) < 0.45:
            omega = -omega      # never curve into a wall beside the robot (the front rangers do not see it)
        return v, omega, 'wandering'


# --- sequences of steps ----------------------------------------------------------

class Turn:
    """Turn on the spot by `angle` (rad, + left), measured on odometry. away=True: the sign is
    chosen at the start, towards the side with more free space."""

    def __init__(self, ctx: Context, angle: float, away: bool = False):
        self.ctx, self.angle, self.away = ctx, angle, away

    def start(self, obs, origin):
        self.sign = math.copysign(1.0, self.angle)
        if self.away:
            s = self.ctx.sectors
            left = obs.nearest(s.left + s.front_left)
            right = obs.nearest(s.right + s.front_right)
            self.sign = 1.0 if left >= right else -1.0
        self.last, self.turned = obs.yaw, 0.0

    def update(self, obs):
        self.turned += wrap(obs.yaw - self.last) * self.sign
        self.last = obs.yaw
        remaining = abs(self.angle) - self.turned
        if remaining <= math.radians(2.0):
            return 0.0, 0.0, True
        rate = self.ctx.gains['turn_rate'] * clip(remaining / 0.5, 0.25, 1.0)
        return 0.0, self.sign * rate, False


class Drive:
    """Drive straight (forward for distance > 0, back for < 0) on odometry, or until `until(obs)`."""

    def __init__(self, ctx: Context, distance: float, until=None):
        self.ctx, self.distance, self.until = ctx, distance, until

    def start(self, obs, origin):
        self.x0, self.y0 = obs.x, obs.y

    def update(self, obs):
        travelled = math.hypot(obs.x - self.x0, obs.y - self.y0)
        remaining = abs(self.distance) - travelled
        if remaining <= 0.01 or (self.until is not None and self.until(obs)):
            return 0.0, 0.0, True
        speed = self.ctx.gains['speed'] * clip(remaining / 0.15, 0.3, 1.0)
        return math.copysign(speed, self.distance), 0.0, False


class TurnUntil:
    """Turn on the spot (sign +1 left, -1 right) until `until(obs)`."""

    def __init__(self, ctx: Context, sign: float, until):
        self.ctx, self.sign, self.until = ctx, sign, until

    def start(self, obs, origin):
        pass

    def update(self, obs):
        if self.until(obs):
            return 0.0, 0.0, True
        return 0.0, self.sign * self.ctx.gains['turn_rate'], False


class Run:
    """Run a reactive primitive until the odometry path length reaches `distance` (a gain name)."""

    def __init__(self, ctx: Context, primitive: Primitive, distance_gain: str):
        self.ctx, self.primitive, self.distance_gain = ctx, primitive, distance_gain

    def start(self, obs, origin):
        self.primitive.reset(obs)
        self.last, self.path = (obs.x, obs.y), 0.0

    def update(self, obs):
        self.path += math.hypot(obs.x - self.last[0], obs.y - self.last[1])
        self.last = (obs.x, obs.y)
        if self.path >= self.ctx.gains[self.distance_gain]:
            return 0.0, 0.0, True
        v, omega, _ = self.primitive.step(obs)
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

    def start(self, obs, origin):
        self.goal, self.detour = origin, None

    def update(self, obs):
        g, s = self.ctx.gains, self.ctx.sectors
        dx, dy = self.goal[0] - obs.x, self.goal[1] - obs.y
        distance = math.hypot(dx, dy)
        if distance < self.tolerance:
            return 0.0, 0.0, True
        bearing = wrap(math.atan2(dy, dx) - obs.yaw)
        front = obs.nearest(s.front)
        if self.detour is None and front < g['front_distance'] and front < distance:
            side = 1 if obs.nearest(s.front_left + s.left) <= obs.nearest(s.front_right + s.right) else -1
            self.detour, self.detour_from = side, (obs.x, obs.y)
            self.detours[side].reset(obs)
        if self.detour is not None:
            moved = math.hypot(obs.x - self.detour_from[0], obs.y - self.detour_from[1])
            free_way = abs(bearing) < 0.3 or bearing * self.detour < 0.0
            if moved > 0.2 and free_way and front > g['front_distance'] + 0.1:
                self.detour = None
            else:
                v, omega, _ = self.detours[self.detour].step(obs)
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

    def reset(self, obs):
        self.origin = (obs.x, obs.y, obs.yaw)
        self.index = 0
        self.steps[0].start(obs, self.origin)

    def step(self, obs):
        for _ in range(len(self.steps) + 1):    # a step may finish at once: go on to the next
            if self.index >= len(self.steps):
                return 0.0, 0.0, 'done'
            v, omega, done = self.steps[self.index].update(obs)
            if not done:
                return v, omega, self.names[self.index]
            self.index += 1
            if self.index == len(self.steps) and self.repeat:
                self.index = 0
            if self.index < len(self.steps):
                self.steps[self.index].start(obs, self.origin)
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

    def reset(self, obs):
        self.follow.reset(obs)
        self.state, self.plan, self.wall_seen = 'following', None, False

    def _wall(self, obs) -> bool:
        return obs.d[self.sensor] < self.ctx.gains['wall_distance'] + 0.3

    def step(self, obs):
        if self.state == 'following':
            v, omega, phase = self.follow.step(obs)
            wall = self._wall(obs)
            if phase == 'following' and self.wall_seen and not wall and not math.isnan(obs.d[self.sensor]):
                self.state, self.gap_start = 'measuring', (obs.x, obs.y)
                return self.step(obs)
            self.wall_seen = wall and phase == 'following'
            return v, omega, 'following'
        if self.state == 'measuring':
            travelled = math.hypot(obs.x - self.gap_start[0], obs.y - self.gap_start[1])
            if self._wall(obs) or travelled > 1.5:
                if travelled > 1.5 or travelled < self.ctx.gains['passage_width']:
                    self.state, self.wall_seen = 'following', False
                    return self.step(obs)
                back = travelled / 2.0 - self.offset
                self.plan = Sequence(
                    [Drive(self.ctx, -back), Turn(self.ctx, self.side * math.pi / 2.0),
                     Drive(self.ctx, 2.0 * self.ctx.robot.length + 0.3)],
                    ['aligning', 'turning into gap', 'passing'])
                self.plan.reset(obs)
                self.state = 'passing'
                return self.step(obs)
            return self.ctx.gains['speed'] * 0.6, 0.0, 'measuring gap'
        v, omega, phase = self.plan.step(obs)
        if phase == 'passing':
            s = self.ctx.sectors
            left = obs.nearest(s.left + s.front_left)
            right = obs.nearest(s.right + s.front_right)
            if math.isfinite(left) and math.isfinite(right):
                omega = clip(2.0 * (left - right), -1.0, 1.0)
        return v, omega, phase

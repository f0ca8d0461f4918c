"""Motion: fixed commands (forward, backward, turn, curve, sit and rest) and the finite moves.

The finite moves (Turn, Drive, TurnUntil) are measured on odometry and end with
phase DONE; the §6.2 moves (20° turns, forward 4, step back, side step, search
exit, search object, wander) are sequences of them (sequence.Sequence).
"""
import math

from emobot_common.angles import wrap_angle

from emobot_behaviours.primitives.base import DONE, Context, Primitive, clip

STALL_TIME, STALL_DISTANCE, STALL_ANGLE = 1.0, 0.01, math.radians(2.0)
"""A finite move that advances less than STALL_DISTANCE (m) and turns less than STALL_ANGLE for
STALL_TIME (s) has stalled."""


class Constant(Primitive):
    """Low level (paper §6.2): a fixed (v, omega), e.g. forward at 0.2 m/s or turning at 96°/s."""

    def __init__(self, v: float, omega: float, phase: str = 'moving'):
        self.command = (float(v), float(omega), phase)

    def step(self, percept):
        return self.command


class StallWatch:
    """Whether a move has made no progress (STALL_DISTANCE or STALL_ANGLE on odometry) for
    STALL_TIME: the safety layer holds its motion back (an obstacle the move itself does not look
    for, a turn that would sweep a corner into a wall). The move then ends instead of holding the
    robot there for ever."""

    def reset(self, percept):
        self.stamp, self.x, self.y, self.yaw = percept.stamp, percept.x, percept.y, percept.yaw

    def stalled(self, percept) -> bool:
        if (math.hypot(percept.x - self.x, percept.y - self.y) >= STALL_DISTANCE
                or abs(wrap_angle(percept.yaw - self.yaw)) >= STALL_ANGLE):
            self.reset(percept)
            return False
        return percept.stamp - self.stamp > STALL_TIME


class Turn(Primitive):
    """Turn on the spot by `angle` (rad, + left), measured on odometry. away=True: the sign is
    chosen at the start, towards the side with more free space. Ends early when it stalls."""

    def __init__(self, ctx: Context, angle: float, away: bool = False):
        self.ctx, self.angle, self.away = ctx, angle, away
        self.stall = StallWatch()

    def reset(self, percept):
        self.sign = math.copysign(1.0, self.angle)
        if self.away:
            sectors = self.ctx.sectors
            left = percept.nearest(sectors.left + sectors.front_left)
            right = percept.nearest(sectors.right + sectors.front_right)
            self.sign = 1.0 if left >= right else -1.0
        self.last_yaw, self.turned = percept.yaw, 0.0
        self.stall.reset(percept)

    def step(self, percept):
        self.turned += wrap_angle(percept.yaw - self.last_yaw) * self.sign
        self.last_yaw = percept.yaw
        remaining = abs(self.angle) - self.turned
        if remaining <= math.radians(2.0) or self.stall.stalled(percept):
            return 0.0, 0.0, DONE
        rate = self.ctx.gains['turn_rate'] * clip(remaining / 0.5, 0.25, 1.0)
        return 0.0, self.sign * rate, 'turning'


class Drive(Primitive):
    """Drive straight (forward for distance > 0, back for < 0) on odometry, or until
    `until(percept)`; ends early when it stalls (and is then `blocked`)."""

    def __init__(self, ctx: Context, distance: float, until=None):
        self.ctx, self.distance, self.until = ctx, distance, until
        self.stall = StallWatch()

    def reset(self, percept):
        self.start_x, self.start_y = percept.x, percept.y
        self.stall.reset(percept)
        self.blocked = False

    def step(self, percept):
        travelled = math.hypot(percept.x - self.start_x, percept.y - self.start_y)
        remaining = abs(self.distance) - travelled
        if remaining <= 0.01 or (self.until is not None and self.until(percept)):
            return 0.0, 0.0, DONE
        if self.stall.stalled(percept):
            self.blocked = True
            return 0.0, 0.0, DONE
        speed = self.ctx.gains['speed'] * clip(remaining / 0.15, 0.3, 1.0)
        return math.copysign(speed, self.distance), 0.0, 'driving'


class TurnUntil(Primitive):
    """Turn on the spot (sign +1 left, -1 right) until `until(percept)`, by at least `at_least()`
    (rad, asked at the start); ends early when it stalls."""

    def __init__(self, ctx: Context, sign: float, until, at_least=lambda: 0.0):
        self.ctx, self.sign, self.until, self.minimum = ctx, sign, until, at_least
        self.stall = StallWatch()

    def reset(self, percept):
        self.last_yaw, self.turned, self.at_least = percept.yaw, 0.0, self.minimum()
        self.stall.reset(percept)

    def step(self, percept):
        self.turned += abs(wrap_angle(percept.yaw - self.last_yaw))
        self.last_yaw = percept.yaw
        if (self.turned >= self.at_least and self.until(percept)) or self.stall.stalled(percept):
            return 0.0, 0.0, DONE
        return 0.0, self.sign * self.ctx.gains['turn_rate'], 'turning'

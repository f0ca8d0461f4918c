"""The safety layer underneath every primitive and every controller variant.

The infrared rangers are blind below 0.10 m (paper §6.2), so the controller must
keep the body farther than that from obstacles. Whatever the bank computes goes
through `Safety.apply` last, on what the robot senses (rangers and odometry,
never ground truth), so it works unchanged on the real robot:

1. a non-finite command becomes zero;
2. (v, omega) are clamped to the robot's nominal limits; forward speed is limited
   linearly from `slow_distance` down to zero at `stop_distance` by the nearest
   front ranger (backward speed likewise by the rear rangers); a ranger reading
   "too close" (-inf) stops that direction; while every ranger of that direction
   is invalid (nan) the speed is limited to `blind_speed`; then both are scaled
   together so that neither track exceeds its speed limit (the curvature is kept);
3. the swept body: the obstacle points of the short-term memory (obstacles.py:
   where the beams saw something during the last metre of travel, in odometry,
   so that a wall end that has slipped between two beams is still known) are
   checked against the body's rectangle moved along the command's arc for
   `safety_horizon` seconds (SAMPLES poses). The command is scaled down to the
   largest fraction whose sweep keeps the clearance to every point (the distance
   from the rectangle) at least min(`stop_distance`, its clearance now): motion
   that would bring the body nearer than `stop_distance` to anything it has seen
   is slowed to a stop, and what is already nearer (an overshoot, a wall that
   moved in) may not come nearer still. This limits turning as well: turning on
   the spot swings the corners out to 0.285 m from the centre, 6 cm beyond the
   front and rear faces and 11 cm beyond the sides. Scaling with the free time
   ahead makes the approach to `stop_distance` exponential, with the time
   constant `safety_horizon`, within the robot's acceleration (0.25 s asks at
   most 0.8 m/s^2 of a track, which manages 1.5).

   Before a command is held back, the memory forgets the points that a beam of
   this tick sees through (a wall taken away, the phantom edge of a wall's end:
   ObstacleMemory.clear_seen_through). When a command with a turn still cannot
   be carried out in full, a few other commands are tried the same way — its
   turn alone, its straight motion alone, its straight motion steering the other
   way at half the rate, its turn about the middle of a side (backing, so that
   the front corners do not advance, or driving on, so that the rear ones do not)
   — and the admissible one nearest to the command (speeds normalised by their
   limits) is sent. So a turn that would sweep a front corner into a wall is made
   while backing away from it, and a curve into a wall end steers past it.
   A command that drives nearly straight past something beside a corner (a wall's
   end) also tries its straight motion steering clear of the nearest point at half
   the turn rate (the front away from it going forward, the rear going back), so
   that it goes past instead of creeping at the speed its own small turn allows. A turn
   on the spot is never reversed (turning the other way is farther from the
   command than stopping); when the turn is blocked both ways the robot backs off
   straight away from the nearest point, or stops if that is blocked too, so
   that a primitive insisting on a blocked turn gets room instead of freezing;
   it backs off too when all that is left of the command is straight motion the
   front (rear) limit already holds back, which would only creep on to
   `stop_distance` with the turn still blocked, and once backing off it goes on
   backing while the turn stays blocked (driving on again between, it would go
   back and forth until the memory forgot what blocks the turn). Boxed in, so
   that backing off is blocked too, it edges out (`_edge_out`). A
   blocked straight command is slowed, then stopped, when what blocks it is
   ahead (`forward` means forward); when it is beside the body (a wall's end by
   a front corner), steering clear of it at half the turn rate is taken instead
   where that is nearer the command, since slowed alone the robot would stand
   beside the end for ever.

The status names what acted: `front limit`, `rear limit`, `slowed`, `turn only`, `straight only`,
`steering away`, `steering clear`, `turn backing`, `turn forward`, `backing off`, `edging out`
(boxed in: `_edge_out`), `stopped`. The silence watchdog (no sensor frame for `sensor_timeout`)
lives in the bank.
"""
import math

import numpy as np

from emobot_behaviours.obstacles import ObstacleMemory
from emobot_behaviours.primitives.base import clip

SAMPLES = 8
"""Poses along the horizon where the body is checked (a corner moves at most 2 cm between two)."""
INSIDE = 0.02
"""m: a remembered point this deep in the body cannot be there (drift, a moved wall): ignored."""
EDGE_FLOOR = 0.115
"""m: the clearance a boxed-in robot edging out may come down to (rangers' blind range + 15 mm)."""
TOLERANCE = 1e-4
"""m: how much a clearance may shrink through rounding before it counts as shrinking."""


def body_clearance(points, half_length, half_width):
    """Signed distance from points (x + iy, body frame) to the body's rectangle: < 0 inside."""
    ax = np.abs(points.real) - half_length
    ay = np.abs(points.imag) - half_width
    return np.hypot(np.maximum(ax, 0.0), np.maximum(ay, 0.0)) + np.minimum(np.maximum(ax, ay), 0.0)


class Safety:
    def __init__(self, robot, sectors, gains):
        self.robot, self.sectors, self.gains = robot, sectors, gains
        self.memory = ObstacleMemory(robot, sectors, gains)
        self.half_length, self.half_width = robot.length / 2.0, robot.width / 2.0
        self.corner = math.hypot(self.half_length, self.half_width)
        self.horizon = gains['safety_horizon']
        self.times = self.horizon * np.arange(SAMPLES + 1) / SAMPLES
        self.reach = (robot.max_speed + robot.max_turn_rate * self.corner) * self.horizon
        self.backing = False            # the last command backed off from a blocked turn

    def observe(self, percept):
        """Take in the tick's readings: called every tick before any command, even when stopped."""
        self.memory.update(percept)
        self.distances = percept.distances

    def _limit(self, percept, indices) -> float:
        g = self.gains
        if not percept.known(indices):
            return g['blind_speed']
        nearest = percept.nearest(indices)
        scale = clip((nearest - g['stop_distance']) / (g['slow_distance'] - g['stop_distance']),
                     0.0, 1.0)
        return self.robot.max_speed * scale

    def _track_limited(self, v, omega):
        robot = self.robot
        track = abs(v) + abs(omega) * robot.track_width / 2.0
        if track > robot.max_track_speed:
            scale = robot.max_track_speed / track
            return v * scale, omega * scale
        return v, omega

    def _pivot(self, omega, direction, limit):
        """The turn `omega` about the middle of a side: backing (direction -1) the front corners do
        not advance, driving (+1) the rear ones do not; within the speed `limit` of that
        direction."""
        v = direction * self.half_width * abs(omega)
        if abs(v) > limit:
            v, omega = v * limit / abs(v), omega * limit / abs(v)
        return self._track_limited(v, omega)

    def apply(self, v: float, omega: float, percept):
        """Returns (v, omega, note); note names what was limited, or is ''."""
        notes = []
        if not (math.isfinite(v) and math.isfinite(omega)):
            return 0.0, 0.0, 'invalid command'
        robot = self.robot
        v = clip(v, -robot.max_speed, robot.max_speed)
        omega = clip(omega, -robot.max_turn_rate, robot.max_turn_rate)
        front = self._limit(percept, self.sectors.front)
        rear = self._limit(percept, self.sectors.rear)
        if v > front:
            v = front
            notes.append('front limit')
        elif -v > rear:
            v = -rear
            notes.append('rear limit')
        held = bool(notes)  # the rangers limit the straight motion
        v, omega = self._track_limited(v, omega)
        note = ''
        if v != 0.0 or omega != 0.0:
            v, omega, note = self._sweep(v, omega, front, rear, held or self.backing)
            if note:
                notes.append(note)
        self.backing = note == 'backing off'
        return v, omega, ','.join(notes)

    # --- the swept body ---------------------------------------------------------------
    def _nearby(self, reach):
        """The remembered points a sweep of this reach could come near: those whose clearance could
        be within stop_distance + reach (by a cheap lower bound of it). A point well inside the
        body cannot be there (drift, a wall moved away) and is left out."""
        points = self.memory.around(self.corner + self.gains['stop_distance'] + reach)
        bound = np.maximum(np.abs(points.real) - self.half_length,
                           np.abs(points.imag) - self.half_width)
        return points[(bound <= self.gains['stop_distance'] + reach) & (bound > -INSIDE)]

    def _sweep(self, v, omega, front, rear, held):
        reach = (abs(v) + abs(omega) * self.corner) * self.horizon
        points = self._nearby(reach)
        if len(points) == 0:                                    # nothing the sweep could come near
            return v, omega, ''
        fraction = self._fractions([(v, omega)], points)[0]
        if fraction < 1.0 and self.memory.clear_seen_through(
                self.distances, self.corner + self.gains['stop_distance'] + self.reach):
            points = self._nearby(reach)  # what held the command back may be gone
            fraction = self._fractions([(v, omega)], points)[0] if len(points) else 1.0
        if fraction >= 1.0:
            return v, omega, ''
        nearest = points[int(np.argmin(body_clearance(points, self.half_length, self.half_width)))]
        options, retreats = self._options(v, omega, nearest, front, rear)
        commands = [command for _, command in options] + retreats
        others = (self._fractions(commands[1:], self._nearby(self.reach))
                  if len(commands) > 1 else [])
        scaled = np.array(commands) * np.concatenate([[fraction], others])[:, None]
        cost = (((scaled[:, 0] - v) / self.robot.max_speed) ** 2
                + ((scaled[:, 1] - omega) / self.robot.max_turn_rate) ** 2)
        best = int(np.argmin(cost[:len(options)]))  # the admissible option nearest the command
        v_out, omega_out = float(scaled[best, 0]), float(scaled[best, 1])
        if abs(omega_out) < 0.1 * abs(omega) and (abs(v_out) < 0.01 or held):
            # The turn is blocked (both ways round the corners that would hit): move away from the
            # nearest point, so that the turn the primitive wants gets room; stop if that is
            # blocked too. Straight motion the rangers already hold back is no way out: it creeps
            # towards the stop distance, where the turn is blocked still (wall following stood
            # 250 s in an inner corner). Nor, once backing off, is driving on again: it goes back
            # and forth, and the travel makes the memory forget what blocked the turn (a wall end
            # in a gap between the beams) before it is past.
            v_out = float(scaled[len(options), 0])
            if abs(v_out) < 0.005:
                return self._edge_out(omega, *retreats)
            return v_out, 0.0, 'backing off'
        if v_out == 0.0 and omega_out == 0.0:
            return 0.0, 0.0, 'stopped'
        return v_out, omega_out, options[best][0]

    def _options(self, v, omega, nearest, front, rear):
        """What is tried when the sweep holds (v, omega) back: the options by name, the command
        itself ('slowed') first, the one nearest the command being sent; and for a turn the two
        ways of backing off (straight away from the nearest point, then towards it), taken only
        when the turn is blocked.

        A straight command's option is steering clear of the nearest point at half the turn rate
        (the front away from it going forward, the rear going back) when that point is beside the
        body (a wall's end by a front corner): slowed alone, the approach to the floor is
        exponential and the robot would stand beside the end for ever (nothing a beam sees there
        changes, and standing still forgets nothing). A turn's are its turn alone, its straight
        motion alone, steering the other way at half the rate, steering clear, and its turn about
        the middle of a side, backing or driving on (_pivot)."""
        clear = ('steering clear',
                 (v, math.copysign(0.5 * self.robot.max_turn_rate, -v * nearest.imag)))
        if omega == 0.0:
            return ([('slowed', (v, 0.0))]
                    + ([clear] if abs(nearest.imag) >= self.half_width else []), [])
        options = [('slowed', (v, omega)), ('turn only', (0.0, omega)),
                   ('straight only', (v, 0.0))]
        if v != 0.0:  # without straight motion these stand still
            options += [('steering away', (v, -0.5 * omega)), clear]
        options += [('turn backing', self._pivot(omega, -1.0, rear)),
                    ('turn forward', self._pivot(omega, +1.0, front))]
        half = 0.5 * self.robot.max_speed
        away = -1.0 if nearest.real > 0.0 else 1.0  # straight away from the nearest point
        retreats = [(away * min(half, rear if away < 0.0 else front), 0.0),
                    (-away * min(half, front if away < 0.0 else rear), 0.0)]
        return options, retreats

    def _edge_out(self, omega, away, other):
        """Boxed in (between a wall's end ahead and a pillar behind, nearer than stop_distance to
        both), every move brings some point nearer: the turn, or else backing off either way, is
        let bring points as near as EDGE_FLOOR, the larger admissible move first; stopped if none
        is. Standing, nothing a beam sees changes, and the robot stood boxed in for 24 minutes of a
        homeostasis run."""
        commands = [(0.0, omega), away, other]
        fractions = self._fractions(commands, self._nearby(self.reach), floor=EDGE_FLOOR)
        if fractions[0] >= 0.5:
            return 0.0, omega * fractions[0], 'edging out'
        i = 1 + int(np.argmax(fractions[1:] * np.abs([away[0], other[0]])))
        v = commands[i][0] * fractions[i]
        return (v, 0.0, 'edging out') if abs(v) >= 0.005 else (0.0, 0.0, 'stopped')

    def _fractions(self, commands, points, floor=None):
        """For each command (v, omega), the largest fraction in [0, 1] of it whose sweep keeps the
        clearance to each point (base_link, x + iy) at least min(floor, its clearance now);
        floor: stop_distance."""
        if len(points) == 0:
            return np.ones(len(commands))
        v = np.array([[c[0]] for c in commands])
        # straight: a very wide arc
        omega = np.array([[c[1] if abs(c[1]) > 1e-9 else 1e-9] for c in commands])
        turn = np.exp(1j * omega * self.times)                  # (C, K + 1), the first at t = 0
        pose = (v / omega) * -1j * (turn - 1.0)                 # the body's centre along the arc
        clear = body_clearance((points - pose[:, :, None]) * turn.conj()[:, :, None],
                               self.half_length, self.half_width)          # (C, K + 1, N)
        floor = np.minimum(clear[0, 0], self.gains['stop_distance'] if floor is None else floor)
        slack = (clear - floor).min(axis=2)                     # (C, K + 1), slack[:, 0] >= 0
        bad = slack < -TOLERANCE
        fractions = np.ones(len(commands))
        for i in np.flatnonzero(bad.any(axis=1)):
            k = int(np.argmax(bad[i]))
            t0, s0 = self.times[k - 1], max(slack[i, k - 1], 0.0)
            t_free = t0 + (self.times[k] - t0) * s0 / (s0 - slack[i, k])
            fractions[i] = t_free / self.horizon
        return fractions

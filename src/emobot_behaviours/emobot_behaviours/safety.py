"""The safety layer underneath every primitive and every controller variant.

The infrared rangers are blind below 0.10 m (paper §6.2), so the controller must
keep the body farther than that from obstacles. Whatever the bank computes goes
through `Safety.apply` last:

1. a non-finite command becomes zero;
2. forward speed is limited linearly from `slow_distance` down to zero at
   `stop_distance`, by the nearest front ranger (backward speed likewise by the
   rear rangers); a ranger reading "too close" (-inf) stops that direction; while
   every ranger of that direction is invalid (nan) the speed is limited to
   `blind_speed`;
3. (v, omega) are clamped to the robot's nominal limits and then scaled together
   so that neither track exceeds its speed limit (which keeps the curvature).

Turning on the spot is never limited: it is how the robot gets away from a wall.
The silence watchdog (no sensor frame for `sensor_timeout`) lives in the bank.
"""
import math

from emobot_behaviours.primitives import clip


class Safety:
    def __init__(self, robot, sectors, gains):
        self.robot, self.sectors, self.gains = robot, sectors, gains

    def _limit(self, obs, indices) -> float:
        g = self.gains
        if not obs.known(indices):
            return g['blind_speed']
        nearest = obs.nearest(indices)
        scale = clip((nearest - g['stop_distance']) / (g['slow_distance'] - g['stop_distance']), 0.0, 1.0)
        return self.robot.max_speed * scale

    def apply(self, v: float, omega: float, obs):
        """Returns (v, omega, note); note names what was limited, or is ''."""
        notes = []
        if not (math.isfinite(v) and math.isfinite(omega)):
            return 0.0, 0.0, 'invalid command'
        robot = self.robot
        v = clip(v, -robot.max_speed, robot.max_speed)
        omega = clip(omega, -robot.max_turn_rate, robot.max_turn_rate)
        if v > 0.0:
            limit = self._limit(obs, self.sectors.front)
            if v > limit:
                v = limit
                notes.append('front limit')
        elif v < 0.0:
            limit = self._limit(obs, self.sectors.rear)
            if -v > limit:
                v = -limit
                notes.append('rear limit')
        track = abs(v) + abs(omega) * robot.track_width / 2.0
        if track > robot.max_track_speed:
            scale = robot.max_track_speed / track
            v, omega = v * scale, omega * scale
        return v, omega, ','.join(notes)

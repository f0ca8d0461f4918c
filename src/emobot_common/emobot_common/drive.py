"""The skid-steer drive rules the simulator and the hardware driver share.

- `track_speeds`: a body twist becomes left/right track speeds. The robot has
  three wheels a side driven by one motor each (paper §6.2), so it steers like
  a differential drive, v = (v_r + v_l) / 2, omega = (v_r - v_l) / W.
- `CommandGate`: which cmd_vel to take and for how long, like
  diff_drive_controller. A command that is not a number (NaN, inf) or is
  absurd (ABSURD_FACTOR times beyond the robot's limits) is refused and the
  last valid one is held; after `timeout` seconds without a valid command the
  robot stops. Commands merely above the limits are taken, and clipped by
  `track_speeds`.
"""
import math

ABSURD_FACTOR = 10.0


def track_speeds(v: float, omega: float, track_width: float, max_track_speed: float,
                 max_speed: float = math.inf, max_turn_rate: float = math.inf):
    """(left, right) track speeds in m/s for a body twist.

    The twist is first clipped to the robot's nominal limits (|v| <= max_speed,
    |omega| <= max_turn_rate, robot.yaml). When a track would then exceed
    max_track_speed both are scaled by the same factor, which keeps the
    curvature of the path (the shape of a wall-following arc) and gives up speed.
    """
    if not (math.isfinite(v) and math.isfinite(omega)):
        raise ValueError(f'command must be finite, got v={v}, omega={omega}')
    v = max(-max_speed, min(max_speed, v))
    omega = max(-max_turn_rate, min(max_turn_rate, omega))
    half = omega * track_width / 2.0
    left, right = v - half, v + half
    peak = max(abs(left), abs(right))
    if peak > max_track_speed:
        scale = max_track_speed / peak
        left, right = left * scale, right * scale
    return left, right


class CommandGate:
    def __init__(self, max_speed: float, max_turn_rate: float, timeout: float):
        self.max_speed = max_speed * ABSURD_FACTOR
        self.max_turn_rate = max_turn_rate * ABSURD_FACTOR
        self.timeout = timeout
        self._last = (0.0, 0.0)
        self._since = None
        self.refused = 0
        self.timeouts = 0          # times a held command went stale

    def offer(self, v: float, omega: float, now: float):
        """Take (v, omega) at time `now`; return None, or why it was refused."""
        if not (math.isfinite(v) and math.isfinite(omega)):
            reason = f'not finite (v={v}, omega={omega})'
        elif abs(v) > self.max_speed or abs(omega) > self.max_turn_rate:
            reason = (f'absurd (v={v:g} m/s, omega={omega:g} rad/s; limits x{ABSURD_FACTOR:g}: '
                      f'{self.max_speed:g} m/s, {self.max_turn_rate:g} rad/s)')
        else:
            self._last, self._since = (float(v), float(omega)), now
            return None
        self.refused += 1
        return reason

    def clear(self):
        """Drop the held command: the robot stays stopped until a new one comes
        (e.g. after a link outage)."""
        self._since = None

    def command(self, now: float) -> tuple:
        """The command to apply at time `now`: the last valid one, or a stop once it is stale."""
        if self._since is None:
            return 0.0, 0.0
        if now - self._since > self.timeout + 1e-9:
            self._since = None
            self.timeouts += 1
            return 0.0, 0.0
        return self._last

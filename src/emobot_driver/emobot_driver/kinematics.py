"""Skid-steer odometry from encoder counts (the twist -> track rule is emobot_common.drive).

The robot has three wheels a side driven by one motor each (paper §6.2), so it
steers like a differential drive whose effective track width W is somewhat
wider than the geometric one (the wheels slip sideways in a turn):
    v = (v_r + v_l) / 2,   omega = (v_r - v_l) / W.
"""
from dataclasses import dataclass
import math

from emobot_common.angles import wrap_angle

INT32_SPAN = 2 ** 32
UINT32_SPAN = 2 ** 32


def wrap_delta(new: int, old: int, span: int) -> int:
    """new - old for a counter that wraps at `span` (signed result, |delta| < span / 2)."""
    return (new - old + span // 2) % span - span // 2


@dataclass
class OdomState:
    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    v: float = 0.0
    omega: float = 0.0


class EncoderOdometry:
    """Integrates cumulative track encoder counts into a pose in the odom frame.

    The counts are cumulative, so a lost frame loses no distance: the next one
    carries it, and so does the first frame after a link outage, when the
    robot may have coasted on (up to the board's 250 ms watchdog). That holds
    while it is the same board session, which the two clocks tell: the board's
    must have advanced as far as the receiver's since the previous frame.
    When they disagree:
    - the board clock reads less than the time since the previous frame: the
      board restarted meanwhile and counts from zero (docs/driver-protocol.md),
      so this frame's counts are the motion since the restart (`restarts`);
    - otherwise the receiver was held up (a stalled host reads late frames in a
      burst): this frame becomes the new zero of the counters, losing at most
      its own motion instead of risking a jump (`resyncs`).
    """

    CLOCK_SLACK = 0.5     # s: receipt delays on a loaded host
    CLOCK_DRIFT = 0.05    # relative: board oscillators are far better than this

    def __init__(self, counts_per_metre: float, track_width: float):
        self._m_per_count = 1.0 / counts_per_metre
        self._width = track_width
        self.state = OdomState()
        self.restarts = 0
        self.resyncs = 0
        self._last = None  # (enc_left, enc_right, board ms, receiver s) of the previous frame

    def update(self, enc_left: int, enc_right: int, time_ms: int, received: float) -> OdomState:
        """One frame: counters, the board clock (ms), and the receiver's clock at receipt (s)."""
        last, self._last = self._last, (enc_left, enc_right, time_ms, received)
        if last is None:           # the first frame: the board may have counted for hours
            self.state.v = self.state.omega = 0.0
            return self.state
        board_dt = wrap_delta(time_ms, last[2], UINT32_SPAN) * 1e-3
        host_dt = received - last[3]
        slack = self.CLOCK_SLACK + self.CLOCK_DRIFT * abs(host_dt)
        if board_dt < 0.0 or abs(board_dt - host_dt) > slack:
            if time_ms * 1e-3 > host_dt + slack:
                self.resyncs += 1
                self.state.v = self.state.omega = 0.0
                return self.state
            self.restarts += 1
            last, board_dt = (0, 0), time_ms * 1e-3
        d_left = wrap_delta(enc_left, last[0], INT32_SPAN) * self._m_per_count
        d_right = wrap_delta(enc_right, last[1], INT32_SPAN) * self._m_per_count
        ds = (d_right + d_left) / 2.0
        dyaw = (d_right - d_left) / self._width
        # Midpoint rule: exact for a straight line, second order on an arc.
        mid = self.state.yaw + dyaw / 2.0
        self.state.x += ds * math.cos(mid)
        self.state.y += ds * math.sin(mid)
        self.state.yaw = wrap_angle(self.state.yaw + dyaw)
        if board_dt > 0.0:
            self.state.v, self.state.omega = ds / board_dt, dyaw / board_dt
        return self.state

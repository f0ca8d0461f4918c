"""The serial link's state machine (no I/O here).

Link states (docs/driver.md, "Faults"):
- connected: the port is open and a valid frame came within link_timeout;
- lost: the link was connected and went down (I/O error, device gone, or
  silence); the port is closed and the first reopen waits one back-off;
- retrying: an attempt failed, i.e. the port would not open, or it opened
  but no valid frame came within link_timeout; each failure doubles the
  back-off up to backoff_max. (Also the state before the first frame.)
Opening the port does not make the link connected: the first valid frame
does, and only then does the back-off return to backoff_min, so that a port
that opens but never speaks is not hammered at the shortest interval.
"""
import enum

from emobot_driver.protocol import BOARD_HEARTBEAT_PERIOD

DEFAULT_LINK_TIMEOUT = 3 * BOARD_HEARTBEAT_PERIOD
"""Silence that means the link is lost: three board heartbeats, so that one lost or late heartbeat
(seen: 1 % late, and once exactly 0.5 s apart under load, against a timeout of 0.5 s) does not drop
a working link."""


class LinkState(str, enum.Enum):
    CONNECTED = 'connected'
    LOST = 'lost'
    RETRYING = 'retrying'


class LinkMonitor:
    def __init__(self, link_timeout: float, backoff_min: float, backoff_max: float):
        if not 0.0 < backoff_min <= backoff_max:
            raise ValueError(
                f'reconnect back-off: need 0 < min ({backoff_min}) <= max ({backoff_max})')
        self.link_timeout = link_timeout
        self.backoff_min = backoff_min
        self.backoff_max = backoff_max
        self.state = LinkState.RETRYING
        self.port_open = False
        self.backoff = backoff_min
        self.last_error = ''
        self.losses = 0            # connected -> lost transitions
        self.failed_attempts = 0   # opens that failed, or opened ports that stayed silent
        self.connections = 0       # times the link became connected
        self._next_attempt = float('-inf')   # the first attempt is immediate
        self._last_rx = 0.0

    def due(self, now: float) -> bool:
        """True when the port is closed and it is time to try opening it."""
        return not self.port_open and now >= self._next_attempt

    def next_attempt(self) -> float:
        return self._next_attempt

    def opened(self, now: float):
        self.port_open = True
        self._last_rx = now            # the board gets link_timeout to say its first word

    def received(self, now: float):
        """A valid frame arrived."""
        self._last_rx = now
        if self.state != LinkState.CONNECTED:
            self.state = LinkState.CONNECTED
            self.connections += 1
            self.backoff = self.backoff_min

    def timed_out(self, now: float) -> bool:
        return self.port_open and now - self._last_rx > self.link_timeout

    def failed(self, now: float, error: str):
        """The port would not open, or failed or fell silent while open; it is closed now."""
        self.port_open = False
        self.last_error = error
        if self.state == LinkState.CONNECTED:
            self.state = LinkState.LOST
            self.losses += 1
        else:
            self.state = LinkState.RETRYING
            self.failed_attempts += 1
        self._next_attempt = now + self.backoff
        self.backoff = min(2.0 * self.backoff, self.backoff_max)

"""The recorder's side of a lossless lockstep run: progress reports and the drain at shutdown.

A lockstep run has no deadline, so the simulator can wait for the recorder as it
waits for cmd_vel: the recorder reports the stamp of the last /clock message it
has written (``recorder/progress``), and a simulator with ``max_recorder_lag`` does
not step further ahead of it (docs/interfaces.md, 'Pacing by the recorder').
What is still queued in the recorder's readers when the runner sends SIGINT is
taken before the bag is closed (Drain), so the tail of a run is not lost.
"""
import math


class Progress:
    """Which written /clock stamps to report: at most one per ``period_ns`` of simulated time.

    The first stamp is always reported; a stamp that does not advance (a repeated tick,
    a restarted clock) never is.
    """

    def __init__(self, period_ns: int):
        if period_ns < 0:
            raise ValueError(f'progress period must be >= 0 ns, got {period_ns}')
        self.period_ns = period_ns
        self.reported_ns = None

    def due(self, stamp_ns: int) -> bool:
        """True when ``stamp_ns`` is to be reported now (and it is then taken as reported)."""
        last = self.reported_ns
        if last is not None and (stamp_ns <= last or stamp_ns - last < self.period_ns):
            return False
        self.reported_ns = stamp_ns
        return True


class Drain:
    """After a stop request: keep taking messages until the readers have been idle for
    ``idle`` seconds, or ``bound`` seconds have passed (a graph still publishing must not
    keep the recorder from closing its bag). Times are wall-clock seconds (monotonic)."""

    def __init__(self, started: float, idle: float, bound: float):
        if not (idle > 0 and bound >= idle and math.isfinite(bound)):
            raise ValueError(
                f'drain needs 0 < idle <= bound < inf, got idle={idle}, bound={bound}')
        self.started, self.idle, self.bound = started, idle, bound
        self.last_message = started
        self.taken = 0

    def message(self, now: float) -> None:
        self.last_message = now
        self.taken += 1

    def over(self, now: float) -> bool:
        return now - self.last_message >= self.idle or now - self.started >= self.bound

    def summary(self, now: float) -> str:
        reason = ('readers idle' if now - self.last_message >= self.idle
                  else f'bound of {self.bound:g} s reached')
        return (f'took {self.taken} queued messages in {now - self.started:.2f} s '
                f'before closing ({reason})')

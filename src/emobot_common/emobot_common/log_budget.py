"""Logging a repeated warning without hiding what differs and without flooding the log.

rclpy's `throttle_duration_sec` keeps one message per call site per period and
drops the rest unseen: two different bad values within the period show as one.
A LogBudget lets through up to `burst` messages per `period` (each with its own
values) and, with the next one let through, says how many were held back.
"""
from typing import Optional


class LogBudget:
    def __init__(self, period: float = 5.0, burst: int = 5):
        if not (period > 0 and burst >= 1):
            raise ValueError(f'log budget: need period > 0 and burst >= 1, got {period}, {burst}')
        self.period, self.burst = period, burst
        self._window_start = None
        self._used = 0
        self.held_back = 0

    def take(self, now: float) -> Optional[int]:
        """None: hold this message back.
        Otherwise log it: the number held back since the last one."""
        if self._window_start is None or now - self._window_start >= self.period:
            self._window_start, self._used = now, 0
        if self._used >= self.burst:
            self.held_back += 1
            return None
        self._used += 1
        held, self.held_back = self.held_back, 0
        return held

    @staticmethod
    def suffix(held: int) -> str:
        return f' ({held} more like it not logged before this one)' if held else ''

"""The teleoperation override of the behaviours node (docs/behaviours.md, "Teleoperation").

A command on `teleop/cmd_vel` is kept with the wall time it arrived at. While the newest
one is at most `timeout` wall seconds old, each tick the behaviours node computes uses it
instead of the bank's primitives (BehaviourBank.step's `override`, through the safety
layer all the same); older, the bank's selection drives again. Wall time, not the tick's
stamp: the human presses keys in wall time, and at --speed max a tick's stamp runs many
times faster. The override is read when a tick is computed and is not an input the tick
waits for, so the lockstep protocol never waits for a human.
"""
import math
from typing import Optional, Tuple


class Override:
    def __init__(self, timeout: float):
        if not (math.isfinite(timeout) and timeout > 0.0):
            raise ValueError(f'teleop_timeout = {timeout}: must be a positive number of seconds')
        self.timeout = float(timeout)
        self.command = None     # (v, omega) of the newest teleop command
        self.at = None          # the wall time it arrived at
        self.engaged = False    # the last tick used it

    def offer(self, v: float, omega: float, now: float) -> None:
        self.command, self.at = (float(v), float(omega)), now

    def current(self, now: float) -> Optional[Tuple[float, float]]:
        """The teleop command while fresh (at most `timeout` old at wall time `now`), else None."""
        if self.at is None or now - self.at > self.timeout:
            return None
        return self.command

    def take(self, now: float):
        """(command or None, change) for a tick computed at `now`: change is 'teleop' when the
        override takes over, 'bank' when the bank takes back, else None (for the node's log)."""
        command = self.current(now)
        change = None
        if (command is not None) != self.engaged:
            self.engaged = command is not None
            change = 'teleop' if self.engaged else 'bank'
        return command, change

"""The console status line of `scripts/emobot run`: what it says and when it is written (no ROS).

One line: the time of the last tick (the stamp of ivs/state: simulated time
under the simulator; with the hardware driver, whose stamps are wall-clock
times, counted from the first tick seen), the speed factor (tick time over wall time, over the last
SPEED_WINDOW wall seconds), the active behaviour, the box of the action-selection
matrix (each axis with its level), each drive and emotion, and the size of the
bag. On a terminal it is redrawn in place every TTY_PERIOD (carriage return,
clear to the end of the line, cut to the terminal's width so that it never
wraps); written anywhere else (a pipe, CI, a file) it is a full line every
LINE_PERIOD.
"""
from collections import deque
from dataclasses import dataclass, field
import os
from typing import Optional

TTY_PERIOD = 0.5
LINE_PERIOD = 5.0
SPEED_WINDOW = 5.0
CLEAR_TO_END = '\033[K'


@dataclass
class Snapshot:
    time: Optional[float] = None          # s, the stamp of the last ivs/state
    speed: Optional[float] = None         # tick time / wall time
    behaviour: Optional[str] = None
    box: tuple = ()                       # ((axis, level name), ...)
    values: tuple = ()                    # ((name, value in [-1, 1]), ...): drives, then emotions
    bag_bytes: Optional[int] = None       # None: not recording


def _size(count: int) -> str:
    if count < 1000:
        return f'{count} B'
    for unit in ('kB', 'MB', 'GB'):
        count /= 1000
        if count < 1000 or unit == 'GB':
            return f'{count:.1f} {unit}'


def format_status(snapshot: Snapshot, width: Optional[int] = None) -> str:
    """The status line, e.g.
    `t 61.2 s  x15.3  escape  box fa:H hu:vL ho:L cu:H  fa +0.12 ...  bag 3.1 MB`."""
    s = snapshot
    parts = [
        f't {s.time:.1f} s' if s.time is not None else 't -',
        f'x{s.speed:.1f}' if s.speed is not None else 'x-',
        s.behaviour or '-',
        'box ' + (' '.join(f'{axis[:2]}:{level}' for axis, level in s.box) or '-'),
        ' '.join(f'{name[:2]} {value:+.2f}' for name, value in s.values) or '-',
    ]
    if s.bag_bytes is not None:
        parts.append(f'bag {_size(s.bag_bytes)}')
    line = '  '.join(parts)
    return line[:max(width - 1, 0)] if width else line


class SpeedMeter:
    """Tick time over wall time, over the last SPEED_WINDOW wall seconds."""

    def __init__(self, window: float = SPEED_WINDOW):
        self.window = window
        self._samples = deque()       # (wall, tick time)

    def add(self, wall: float, time: float) -> Optional[float]:
        if self._samples and time < self._samples[-1][1]:
            self._samples.clear()      # time went back: the source restarted
        self._samples.append((wall, time))
        while len(self._samples) > 2 and wall - self._samples[1][0] >= self.window:
            self._samples.popleft()
        first_wall, first_time = self._samples[0]
        if wall - first_wall <= 0:
            return None
        return (time - first_time) / (wall - first_wall)


@dataclass
class StatusLine:
    """When to write the line and how: redrawn in place on a terminal, full lines elsewhere."""
    tty: bool
    _next: float = 0.0
    _drawn: bool = field(default=False)

    @property
    def period(self) -> float:
        return TTY_PERIOD if self.tty else LINE_PERIOD

    def due(self, now: float) -> bool:
        if now < self._next:
            return False
        self._next = now + self.period
        return True

    def render(self, text: str) -> str:
        self._drawn = True
        return f'\r{text}{CLEAR_TO_END}' if self.tty else text + '\n'

    def finish(self) -> str:
        """What ends the line drawn in place, so that other output starts on a line of its own
        (the last state stays on the terminal); the next render starts a new one."""
        drawn, self._drawn = self._drawn, False
        return '\n' if self.tty and drawn else ''


def bag_bytes(path: str) -> int:
    """The size of the files of a bag directory (0 before the recorder made it)."""
    try:
        entries = list(os.scandir(path))
    except OSError:
        return 0
    total = 0
    for entry in entries:
        try:
            if entry.is_file():
                total += entry.stat().st_size
        except OSError:
            continue
    return total

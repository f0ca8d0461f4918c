"""The binary virtual sensors of the sensory upstream (paper §4.2) and the levels behind them.

- Active: the robot is doing something: odometry speed or turn rate above a threshold.
  Level: the motion as a fraction of the nominal speed or turn rate, whichever is larger.
- Food: the right-facing light sensor sees a food light; on at `food_on_lux`, off again
  below `food_off_lux` (hysteresis, so a flickering reading near the threshold does not
  make a train of rising edges: each rising edge is one meal for the Hunger drive, eq. 2).
  Level: the right light reading in lux.
- Home: the ceiling light sensor sees the lit home spot. Level: the ceiling reading in lux.
- Distraction: "the flow of information through the sensors" (eq. 4). Each IR reading is
  turned into a nearness in [0, 1] (1 at min_range, 0 at max_range and for "nothing
  seen"); the level is the mean over the 18 sensors of how far each nearness moved
  (max - min) within the last `distraction_window` seconds, so it lies in [0, 1] and does
  not grow with the sensor rate. Distraction when the level exceeds the threshold.

Bad readings never become numbers: an IR reading that is NaN, infinite (REP 117 uses
+inf and -inf) or outside [min_range, max_range] counts as "nothing seen"; a non-finite
odometry speed counts as no motion; a non-finite light reading leaves Food and Home as
they were (a dropped reading must not fake a rising Food edge) and gives a NaN level.
"""
from collections import deque
from dataclasses import dataclass
import math

import numpy as np

from emobot_common.contract import (IR_MAX_RANGE, IR_MIN_RANGE, NOMINAL_SPEED, NOMINAL_TURN_RATE_DEG,
                                    VIRTUAL_SENSORS)
from emobot_common.sensor_frame import SensorFrame

NOMINAL_TURN_RATE = math.radians(NOMINAL_TURN_RATE_DEG)

SNAPSHOT_NAMES = VIRTUAL_SENSORS + tuple(name + '_level' for name in VIRTUAL_SENSORS)
"""Order of the `virtual/state` snapshot: the four sensors (0/1), then their levels."""


@dataclass(frozen=True)
class VirtualReading:
    active: bool
    food: bool
    home: bool
    distraction: bool
    active_level: float
    food_level: float
    home_level: float
    distraction_level: float

    def snapshot(self) -> list:
        """Values in SNAPSHOT_NAMES order; the binary sensors as 0.0 / 1.0."""
        return [float(getattr(self, name)) for name in SNAPSHOT_NAMES]


def nearness(ranges, min_range: float = IR_MIN_RANGE, max_range: float = IR_MAX_RANGE) -> list:
    """Map IR ranges to [0, 1]: 1 at min_range, 0 at max_range; 0 for anything not a valid distance.

    Plain Python over the 18 readings: several times faster than numpy's element-wise
    passes at this size. NaN and +-inf fail the range test, so they give 0."""
    span = max_range - min_range
    return [(max_range - r) / span if min_range <= r <= max_range else 0.0
            for r in np.asarray(ranges, dtype=float).tolist()]


def motion_level(v: float, omega: float) -> float:
    """max(|v| / nominal speed, |omega| / nominal turn rate); non-finite parts count as 0."""
    v = abs(v) if math.isfinite(v) else 0.0
    omega = abs(omega) if math.isfinite(omega) else 0.0
    return max(v / NOMINAL_SPEED, omega / NOMINAL_TURN_RATE)


class Hysteresis:
    """A threshold switch: on at >= `on`, off at < `off`; a non-finite input keeps the state."""

    def __init__(self, on: float, off: float, state: bool = False):
        if off > on:
            raise ValueError(f'hysteresis off threshold {off} is above its on threshold {on}')
        self.on, self.off, self.state = on, off, state

    def update(self, value: float) -> bool:
        if math.isfinite(value):
            if value >= self.on:
                self.state = True
            elif value < self.off:
                self.state = False
        return self.state


class ChangeWindow:
    """Mean over sensors of (max - min) of their nearness within the last `window` seconds.

    The samples of the window are consecutive rows of one array (appended at the
    end, dropped from the start, moved to the front when the array is full), so
    the max and min over the window are two numpy reductions over a view, with no
    per-tick stacking of the samples."""

    def __init__(self, window: float):
        if not window > 0:
            raise ValueError(f'distraction window must be positive, got {window}')
        self.window = window
        self._stamps = deque()      # stamps of the samples in the window, oldest first
        self._rows = None           # samples; those in the window are rows [_start, _start + len(_stamps))
        self._start = 0

    def update(self, stamp: float, sample) -> float:
        if self._stamps and stamp < self._stamps[-1]:
            self._stamps.clear()    # time went back (a restarted source): start afresh
        if self._rows is None or len(sample) != self._rows.shape[1]:
            self._stamps.clear()
            self._rows = np.empty((64, len(sample)))
        if not self._stamps:
            self._start = 0
        end = self._start + len(self._stamps)
        if end == len(self._rows):  # full: move the window to the front, in a larger array if it fills half
            live = self._rows[self._start:end]
            if 2 * len(live) > len(self._rows):
                self._rows = np.empty((2 * len(self._rows), self._rows.shape[1]))
            self._rows[:len(live)] = live
            self._start, end = 0, len(live)
        self._rows[end] = sample
        self._stamps.append(stamp)
        while self._stamps[0] <= stamp - self.window + 1e-9:   # keep (t - window, t]; 1 ns for rounding
            self._stamps.popleft()
            self._start += 1
        live = self._rows[self._start:end + 1]
        change = live.max(axis=0) - live.min(axis=0)
        return float(change.sum()) / change.size


class VirtualSensors:
    """One update per SensorFrame; `params` holds the entries of parameters.PARAMETERS by name."""

    def __init__(self, params: dict, min_range: float = IR_MIN_RANGE, max_range: float = IR_MAX_RANGE):
        if params['food_off_lux'] > params['food_on_lux']:
            raise ValueError(f"food_off_lux ({params['food_off_lux']}) must not exceed "
                             f"food_on_lux ({params['food_on_lux']})")
        self.params = dict(params)
        self.min_range, self.max_range = min_range, max_range
        self._food = Hysteresis(params['food_on_lux'], params['food_off_lux'])
        self._home = Hysteresis(params['home_lux'], params['home_lux'])
        self._change = ChangeWindow(params['distraction_window'])

    def update(self, frame: SensorFrame) -> VirtualReading:
        p = self.params
        active = ((math.isfinite(frame.v) and abs(frame.v) > p['active_speed_threshold'])
                  or (math.isfinite(frame.omega) and abs(frame.omega) > p['active_turn_threshold']))
        food = self._food.update(frame.light_right)
        home = self._home.update(frame.light_ceiling)
        change = self._change.update(frame.stamp, nearness(frame.ranges, self.min_range, self.max_range))
        return VirtualReading(
            active=bool(active), food=food, home=home, distraction=change > p['distraction_threshold'],
            active_level=motion_level(frame.v, frame.omega),
            food_level=_level(frame.light_right), home_level=_level(frame.light_ceiling),
            distraction_level=change)


def _level(value: float) -> float:
    return float(value) if math.isfinite(value) else math.nan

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
from dataclasses import dataclass
import math

import numpy as np

from emobot_common.contract import (
    IR_MAX_RANGE,
    IR_MIN_RANGE,
    NOMINAL_SPEED,
    NOMINAL_TURN_RATE_DEG,
    VIRTUAL_SENSORS,
)
from emobot_common.schema import resolve
from emobot_common.sensor_frame import SensorFrame

from emobot_sensors.parameters import PARAMETERS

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
    """Map IR ranges to [0, 1]: 1 at min_range, 0 at max_range; 0 for anything
    not a valid distance.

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


class SensoryMemory:
    """How new the current pattern of IR nearness is, against the patterns
    of the last `span` seconds.

    A pattern is stored every `interval` seconds and forgotten `span` seconds later.
    The novelty of a pattern is its distance to the nearest stored one, the mean over
    the sensors of |n_i - m_i|, so it lies in [0, 1]: 0 for a scene the robot has seen
    within the span (standing still, a straight wall sliding past), large for a
    corner, a wall end, an opening or a new room. The stored patterns are rows of a
    ring buffer, so a tick is one numpy reduction over at most span / interval rows.
    """

    def __init__(self, span: float, interval: float, weights=None):
        """`weights` of the sensors in the mean (None: equal), or a function of the pattern's size
        that gives them (the number of rangers is the robot's, known with the first frame)."""
        if not (span > 0 and interval > 0 and interval <= span):
            raise ValueError(
                f'distraction memory: need 0 < interval ({interval}) <= span ({span})')
        self.span, self.interval = float(span), float(interval)
        self._capacity = int(math.ceil(span / interval)) + 1
        self._rows = None
        self._stamps = np.full(self._capacity, -math.inf)
        self._next = 0               # ring index the next stored pattern goes to
        self._last_stored = -math.inf
        self._weights_for = weights if callable(weights) else None
        self._weights = None if weights is None or callable(weights) else self._normalised(weights)

    @staticmethod
    def _normalised(weights):
        return np.asarray(weights, dtype=float) / float(np.sum(weights))

    def clear(self):
        self._stamps[:] = -math.inf
        self._last_stored = -math.inf

    def update(self, stamp: float, pattern) -> float:
        """The novelty of `pattern` at `stamp` (0 when nothing is remembered yet);
        stores it when due."""
        pattern = np.asarray(pattern, dtype=float)
        if self._rows is None or self._rows.shape[1] != pattern.size:
            self._rows = np.zeros((self._capacity, pattern.size))
            if self._weights_for is not None:
                self._weights = self._normalised(self._weights_for(pattern.size))
            self.clear()
        if stamp < self._last_stored:
            self.clear()            # time went back (a restarted source): start afresh
        live = self._stamps > stamp - self.span
        if not live.any():
            novelty = 0.0
        elif self._weights is None:
            novelty = float(np.abs(self._rows[live] - pattern).mean(axis=1).min())
        else:
            novelty = float((np.abs(self._rows[live] - pattern) @ self._weights).min())
        if stamp - self._last_stored >= self.interval - 1e-9:
            self._rows[self._next] = pattern
            self._stamps[self._next] = stamp
            self._next = (self._next + 1) % self._capacity
            self._last_stored = stamp
        return novelty


class Habituation:
    """The novelty a tick needs to distract, adapting so that about `share` of the ticks distract.

    A novelty detector habituates: what is news in a bare room is ordinary in a
    cluttered one. The threshold rises (multiplicatively) on a tick that distracts
    and falls on one that does not, at rates whose ratio holds the share of
    distracting ticks at `share`; `time_constant` sets how fast it follows a new
    world. It never falls below `floor`, the novelty of sensor noise, so a robot
    at rest is not distracted by noise. The level of a tick is novelty / threshold:
    it distracts at a level of 1 and above.
    """

    def __init__(self, share: float, time_constant: float, floor: float):
        if not (0.0 < share < 1.0 and time_constant > 0 and floor > 0):
            raise ValueError(
                f'habituation: need 0 < share ({share}) < 1, time constant ({time_constant}) > 0 '
                f'and floor ({floor}) > 0')
        self.share, self.time_constant, self.floor = (float(share), float(time_constant),
                                                      float(floor))
        self.threshold = float(floor)
        self._stamp = None

    def update(self, stamp: float, novelty: float, distracted: bool) -> float:
        """The level of this tick's novelty; `distracted` is whether the previous tick
        distracted."""
        dt = 0.0 if self._stamp is None or stamp < self._stamp else stamp - self._stamp
        self._stamp = stamp
        rate = (((1.0 - self.share) if distracted else -self.share) /
                (self.share * self.time_constant))
        self.threshold = max(self.floor, self.threshold * math.exp(rate * dt))
        return novelty / self.threshold


class VirtualSensors:
    """One update per SensorFrame; `params` holds values of parameters.PARAMETERS by name (missing
    ones take their defaults; every one is checked against its range)."""

    def __init__(self, params: dict, min_range: float = IR_MIN_RANGE,
                 max_range: float = IR_MAX_RANGE):
        params = resolve(PARAMETERS, params)
        switches = {}
        for name, unit in (('active', 'level'), ('food', 'lux'), ('home', 'lux'),
                           ('distraction', 'level')):
            on, off = f'{name}_on_{unit}', f'{name}_off_{unit}'
            if params[off] > params[on]:
                raise ValueError(f'{off} ({params[off]}) must not exceed {on} ({params[on]})')
            switches[name] = Hysteresis(params[on], params[off])
        self.params = dict(params)
        self.min_range, self.max_range = min_range, max_range
        self._active, self._food, self._home, self._distraction = (switches[name]
                                                                   for name in VIRTUAL_SENSORS)
        light = params['distraction_light_weight']
        # the rangers share 1 − 2·light equally, however many; each light sensor has `light`
        self._memory = SensoryMemory(
            params['distraction_memory'], params['distraction_interval'],
            lambda size: [(1.0 - 2.0 * light) / (size - 2)] * (size - 2) + [light, light])
        self._habit = Habituation(params['distraction_share'], params['distraction_habituation'],
                                  params['distraction_floor'])

    def update(self, frame: SensorFrame) -> VirtualReading:
        motion = motion_level(frame.v, frame.omega)
        active = self._active.update(motion)
        lights = [_fraction(frame.light_right, self.params['food_on_lux']),
                  _fraction(frame.light_ceiling, self.params['home_on_lux'])]
        novelty = self._memory.update(
            frame.stamp, nearness(frame.ranges, self.min_range, self.max_range) + lights)
        level = self._habit.update(frame.stamp, novelty, self._distraction.state)
        return VirtualReading(
            active=active, food=self._food.update(frame.light_right),
            home=self._home.update(frame.light_ceiling),
            distraction=self._distraction.update(level),
            active_level=motion, food_level=_level(frame.light_right),
            home_level=_level(frame.light_ceiling), distraction_level=level)


def _fraction(lux: float, full: float) -> float:
    """A light reading as a fraction of the reading that switches its sensor on, in [0, 1];
    0 if not finite."""
    return min(1.0, max(0.0, lux / full)) if math.isfinite(lux) and full > 0.0 else 0.0


def _level(value: float) -> float:
    return float(value) if math.isfinite(value) else math.nan

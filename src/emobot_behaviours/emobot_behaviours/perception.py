"""What a primitive sees of one tick: the ranger ring as distances, odometry, lights.

The primitives work on the infrared rangers, the light sensors and the wheel
odometry only (paper §6.2: no map, no ground truth). REP 117 range values are
read once here, so that every controller treats them the same way:

- ``+inf`` (nothing within max_range) stays ``+inf``: free space;
- ``-inf`` (closer than min_range) becomes ``0.0``: the worst case, an obstacle
  touching the sensor;
- ``nan`` (invalid) stays ``nan`` and is ignored; a sector whose every sensor is
  invalid is reported as unknown (``Perception.known`` is False).
"""
from dataclasses import dataclass
import math

import numpy as np


@dataclass(frozen=True)
class Command:
    """One control output: twist in base_link and what the bank is doing."""
    v: float
    omega: float
    status: str
    error: str = None
    """Set when the bank refused its input (an unknown id, bad weights); logged as a warning."""


SIDE_SECTORS = ('left', 'right')
"""Sectors a robot may lack (the five-ranger robot has none to the sides): the primitives that
follow a wall beside the robot are then left out of its bank (primitives.build_primitives)."""


class Sectors:
    """Groups of rangers by the direction they face, from the robot model (CCW from the front).

    Every robot needs rangers to the front, front left, front right and rear; one without rangers
    to the sides has empty `left` and `right` (`has_sides` False): nearest() of them is +inf."""

    def __init__(self, robot):
        self.robot = robot
        self.count = len(robot.ir)
        self.front = robot.sensors_facing(-35.0, 35.0)
        self.front_left = robot.sensors_facing(5.0, 60.0)
        self.front_right = robot.sensors_facing(-60.0, -5.0)
        self.left = robot.sensors_facing(80.0, 100.0)
        self.right = robot.sensors_facing(-100.0, -80.0)
        self.rear = tuple(i for i, p in enumerate(robot.ir)
                          if abs(math.degrees(p.heading)) >= 170.0)
        self.x = np.array([p.x for p in robot.ir])
        self.y = np.array([p.y for p in robot.ir])
        self.heading = np.array([p.heading for p in robot.ir])
        for name in ('front', 'front_left', 'front_right', 'left', 'right', 'rear'):
            if not getattr(self, name) and name not in SIDE_SECTORS:
                raise ValueError(f'robot model has no ranger in the {name} sector')
        self.has_sides = bool(self.left and self.right)

    def side(self, sign: int) -> tuple:
        """The side rangers: +1 left, -1 right."""
        return self.left if sign > 0 else self.right

    def front_side(self, sign: int) -> tuple:
        return self.front_left if sign > 0 else self.front_right


def distances(ranges, count: int) -> np.ndarray:
    """REP 117 ranges as distances for the controllers (module docstring); `count` rangers."""
    d = np.array(ranges, dtype=float)
    if d.shape != (count,):
        raise ValueError(f'expected {count} ranges, got shape {d.shape}')
    d[d == -math.inf] = 0.0
    return d


class Perception:
    """One tick as the primitives see it (built once per tick, shared by the whole bank)."""

    def __init__(self, frame, sectors: Sectors):
        self.stamp = float(frame.stamp)
        self.distances = distances(frame.ranges, sectors.count)
        """The rangers' distances (module docstring), m, as an array for vector arithmetic."""
        self.distance_list = self.distances.tolist()
        """The same as Python floats: the primitives read single values, faster from a list."""
        self.x, self.y, self.yaw = float(frame.x), float(frame.y), float(frame.yaw)
        self.v, self.omega = float(frame.v), float(frame.omega)
        self.light_right, self.light_ceiling = float(frame.light_right), float(frame.light_ceiling)
        self.sectors = sectors
        if not (math.isfinite(self.stamp) and math.isfinite(self.x) and math.isfinite(self.y)
                and math.isfinite(self.yaw)):
            raise ValueError('sensor frame with a non-finite stamp or odometry pose')

    # Plain Python over a list: on 18 values it is several times faster than numpy,
    # and the bank calls these many times per tick.
    def nearest(self, indices) -> float:
        """Smallest valid distance of the rangers; +inf if none sees anything or none is valid."""
        distances, best = self.distance_list, math.inf
        for i in indices:
            if distances[i] < best:      # nan compares false: skipped
                best = distances[i]
        return best

    def known(self, indices) -> bool:
        """At least one of the rangers gives a valid reading."""
        distances = self.distance_list
        return any(distances[i] == distances[i] for i in indices)

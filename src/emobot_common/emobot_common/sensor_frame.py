"""One control tick of raw sensor data, and its assembly from separate messages.

The simulator (and the hardware driver) publish every sensor of a tick with the
same header stamp: one Range per ranger (18 on the EMOBOT robot), 2 Illuminance,
1 Odometry. Consumers that need them together (the virtual sensors, the behaviour
primitives) collect them by stamp, like message_filters' exact-time policy. This
is what keeps a lockstep run deterministic: a node computes on a complete tick,
never on a mix of two.
"""
from dataclasses import dataclass, field
import math

import numpy as np

from emobot_common.contract import NUM_IR


@dataclass
class SensorFrame:
    stamp: float                        # s (simulated time under the simulator)
    ranges: np.ndarray = field(default_factory=lambda: np.full(NUM_IR, math.inf))
    """Metres, REP 117: +inf nothing within max_range, -inf too close, nan invalid; one per
    ranger of the robot description (18 on the EMOBOT robot, the default)."""
    light_right: float = 0.0            # lux
    light_ceiling: float = 0.0          # lux
    x: float = 0.0                      # odometry pose in the odom frame
    y: float = 0.0
    yaw: float = 0.0
    v: float = 0.0                      # odometry twist in base_link
    omega: float = 0.0


def stamp_parts(t: float) -> tuple:
    """(sec, nanosec) of builtin_interfaces/Time for `t` seconds,
    as every stamp of the graph is sent."""
    sec = math.floor(t)
    nanosec = int(round((t - sec) * 1e9))
    if nanosec >= 1_000_000_000:
        sec, nanosec = sec + 1, nanosec - 1_000_000_000
    return int(sec), nanosec


def carried_stamp(t: float) -> float:
    """The seconds a node reads back from the stamp of `t` (ROS stamps hold whole nanoseconds)."""
    sec, nanosec = stamp_parts(t)
    return sec + nanosec * 1e-9


def as_carried(frame: SensorFrame) -> SensorFrame:
    """The SensorFrame a node of the graph receives for `frame`: its stamp through a ROS
    stamp, its ranges rounded to float32 as sensors/frame and sensor_msgs/Range carry
    them. The headless closed loop uses it to compute on exactly what the nodes see."""
    return SensorFrame(stamp=carried_stamp(frame.stamp),
                       ranges=np.asarray(frame.ranges, dtype=np.float32).astype(float),
                       light_right=frame.light_right, light_ceiling=frame.light_ceiling, x=frame.x,
                       y=frame.y, yaw=frame.yaw, v=frame.v, omega=frame.omega)


class FrameAssembler:
    """Collects the parts of each stamp; returns a SensorFrame once all have come.

    Parts of older stamps that never complete (a message lost on a best-effort
    link) are dropped when a newer stamp completes, so memory stays bounded.
    """

    def __init__(self, max_pending: int = 8, num_ir: int = NUM_IR):
        self._pending = {}
        self._max_pending = max_pending
        self._num_ir = num_ir
        self._parts = num_ir + 3

    def _slot(self, stamp):
        slot = self._pending.get(stamp)
        if slot is None:
            slot = self._pending[stamp] = [
                SensorFrame(stamp=stamp, ranges=np.full(self._num_ir, math.inf)), set()]
            while len(self._pending) > self._max_pending:
                del self._pending[min(self._pending)]
        return slot

    def _complete(self, stamp, slot, part):
        slot[1].add(part)
        if len(slot[1]) < self._parts:
            return None
        for old in [s for s in self._pending if s <= stamp]:
            del self._pending[old]
        return slot[0]

    def add_range(self, stamp: float, index: int, value: float):
        slot = self._slot(stamp)
        slot[0].ranges[index] = value
        return self._complete(stamp, slot, ('ir', index))

    def add_light(self, stamp: float, which: str, lux: float):
        slot = self._slot(stamp)
        setattr(slot[0], 'light_' + which, lux)
        return self._complete(stamp, slot, ('light', which))

    def add_odom(self, stamp: float, x: float, y: float, yaw: float, v: float, omega: float):
        slot = self._slot(stamp)
        frame = slot[0]
        frame.x, frame.y, frame.yaw, frame.v, frame.omega = x, y, yaw, v, omega
        return self._complete(stamp, slot, 'odom')

"""Conversions between ROS messages and the plain types of the cores.

The graph's own stamped values travel as emobot_interfaces messages (docs/interfaces.md,
'Messages'); the cores take plain values: a SensorFrame, and dicts of named floats.
"""
from array import array
import math

from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
import numpy as np

from emobot_common.contract import FRAME_BASE, VIRTUAL_SENSORS
from emobot_common.sensor_frame import SensorFrame, stamp_parts
from emobot_interfaces.msg import (
    Contacts,
    InternalValues,
    Selection,
    SensorFrame as SensorFrameMsg,
    VirtualSensors,
)


def stamp_to_sec(stamp) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def sec_to_stamp(t: float) -> Time:
    sec, nanosec = stamp_parts(t)
    return Time(sec=sec, nanosec=nanosec)


def yaw_from_quaternion(q) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def quaternion_from_yaw(yaw: float):
    """(x, y, z, w) of a rotation about z."""
    return 0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)


def odometry_msg(stamp: Time, frame_id: str, x: float, y: float, yaw: float, v: float,
                 omega: float, vy: float = 0.0) -> Odometry:
    """nav_msgs/Odometry of base_link in `frame_id` (REP 105): the pose,
    and the twist in base_link."""
    msg = Odometry()
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    msg.child_frame_id = FRAME_BASE
    msg.pose.pose.position.x, msg.pose.pose.position.y = float(x), float(y)
    q = msg.pose.pose.orientation
    q.x, q.y, q.z, q.w = quaternion_from_yaw(yaw)
    msg.twist.twist.linear.x, msg.twist.twist.linear.y = float(v), float(vy)
    msg.twist.twist.angular.z = float(omega)
    return msg


VIRTUAL_FIELDS = VIRTUAL_SENSORS + tuple(name + '_level' for name in VIRTUAL_SENSORS)
"""The fields of emobot_interfaces/VirtualSensors besides the header:
the four sensors, then their levels."""


def _header(msg, stamp: float, frame_id: str = ''):
    msg.header.stamp = sec_to_stamp(stamp)
    msg.header.frame_id = frame_id
    return msg


def virtual_sensors_msg(stamp: float, values: dict) -> VirtualSensors:
    """virtual/state from {name: value} of VIRTUAL_FIELDS (the sensors as bools or 0/1)."""
    msg = _header(VirtualSensors(), stamp)
    for name in VIRTUAL_SENSORS:
        setattr(msg, name, bool(values[name]))
        setattr(msg, name + '_level', float(values[name + '_level']))
    return msg


def virtual_values(msg: VirtualSensors) -> dict:
    """{name: float} of a virtual/state, the sensors as 0.0 / 1.0
    (the selector's and the IVS's input)."""
    return {name: float(getattr(msg, name)) for name in VIRTUAL_FIELDS}


def internal_values_msg(stamp: float, value_set: str, names, values) -> InternalValues:
    msg = _header(InternalValues(), stamp)
    msg.value_set = value_set
    msg.names = list(names)
    msg.values = [float(v) for v in values]
    return msg


def internal_values(msg: InternalValues) -> dict:
    """{name: value} of an ivs/state; ValueError when names and values do not pair up."""
    if len(msg.names) != len(msg.values):
        raise ValueError(f'ivs/state has {len(msg.names)} names but {len(msg.values)} values')
    return dict(zip(msg.names, msg.values))


def contacts_msg(stamp: Time, count: int, in_contact: bool) -> Contacts:
    msg = Contacts(count=int(count), in_contact=bool(in_contact))
    msg.header.stamp = stamp
    return msg


def contacts_values(msg: Contacts) -> dict:
    """The selector's view of `contacts`:
    {'count': cumulative contacts, 'in_contact': 0.0 / 1.0}."""
    return {'count': float(msg.count), 'in_contact': 1.0 if msg.in_contact else 0.0}


def selection_msg(stamp: float, behaviours, weights, behaviour: str, axes=(), levels=(),
                  priorities=()) -> Selection:
    """`selection`: the weights over the bank, the chosen id,
    the box (axes, level indices 0..3), its priorities."""
    msg = _header(Selection(), stamp)
    msg.behaviours = list(behaviours)
    msg.weights = [float(w) for w in weights]
    msg.behaviour = behaviour
    msg.axes = list(axes)
    msg.levels = [int(level) for level in levels]
    msg.priorities = array('d', np.asarray(priorities, dtype=float).tobytes())
    return msg


def selection_weights(msg: Selection) -> dict:
    """{behaviour id: weight} of a `selection`; ValueError when they do not pair up."""
    if len(msg.behaviours) != len(msg.weights):
        raise ValueError(
            f'selection with {len(msg.behaviours)} behaviours and {len(msg.weights)} weights')
    return dict(zip(msg.behaviours, msg.weights))


def sensor_frame_msg(frame: SensorFrame, stamp: Time = None) -> SensorFrameMsg:
    """The `sensors/frame` message of one tick (contract.TOPIC_SENSOR_FRAME).

    `stamp` lets a publisher give it the very Time it gives the standard topics of
    the tick; by default it is made from frame.stamp. The ranges are float32, as
    sensor_msgs/Range carries them, so that a node reading the frame and one reading
    the 21 topics see the same numbers; +-inf and nan pass through (REP 117).
    """
    msg = SensorFrameMsg()
    msg.header.stamp = sec_to_stamp(frame.stamp) if stamp is None else stamp
    msg.header.frame_id = FRAME_BASE
    msg.ranges = array('f', np.asarray(frame.ranges, dtype=np.float32).tobytes())
    msg.light_right, msg.light_ceiling = float(frame.light_right), float(frame.light_ceiling)
    msg.x, msg.y, msg.yaw, msg.v, msg.omega = (float(frame.x), float(frame.y), float(frame.yaw),
                                               float(frame.v), float(frame.omega))
    return msg


def sensor_frame_from_msg(msg: SensorFrameMsg) -> SensorFrame:
    """The SensorFrame of a `sensors/frame` message (ranges as float64 of the float32 carried)."""
    return SensorFrame(stamp=stamp_to_sec(msg.header.stamp),
                       ranges=np.asarray(msg.ranges, dtype=float), light_right=msg.light_right,
                       light_ceiling=msg.light_ceiling, x=msg.x, y=msg.y, yaw=msg.yaw, v=msg.v,
                       omega=msg.omega)

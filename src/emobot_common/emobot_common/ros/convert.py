"""Conversions between ROS messages and the plain types of the cores."""
from array import array
import math

from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
import numpy as np
from sensor_msgs.msg import JointState

from emobot_common.contract import FRAME_BASE, NUM_IR, SENSOR_FRAME_NAMES
from emobot_common.sensor_frame import SensorFrame


def stamp_to_sec(stamp) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def sec_to_stamp(t: float) -> Time:
    sec = math.floor(t)
    nanosec = int(round((t - sec) * 1e9))
    if nanosec >= 1_000_000_000:
        sec, nanosec = sec + 1, nanosec - 1_000_000_000
    return Time(sec=int(sec), nanosec=nanosec)


def yaw_from_quaternion(q) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def quaternion_from_yaw(yaw: float):
    """(x, y, z, w) of a rotation about z."""
    return 0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)


def odometry_msg(stamp: Time, frame_id: str, x: float, y: float, yaw: float, v: float, omega: float,
                 vy: float = 0.0) -> Odometry:
    """nav_msgs/Odometry of base_link in `frame_id` (REP 105): the pose, and the twist in base_link."""
    msg = Odometry()
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    msg.child_frame_id = FRAME_BASE
    msg.pose.pose.position.x, msg.pose.pose.position.y = float(x), float(y)
    q = msg.pose.pose.orientation
    q.x, q.y, q.z, q.w = quaternion_from_yaw(yaw)
    msg.twist.twist.linear.x, msg.twist.twist.linear.y = float(v), float(vy)
    msg.twist.twist.angular.z = float(omega)
    return msg


def named_values_msg(stamp: float, names, values, frame_id: str = '') -> JointState:
    """A stamped vector of named values (see docs/interfaces.md, 'Snapshots')."""
    msg = JointState()
    msg.header.stamp = sec_to_stamp(stamp)
    msg.header.frame_id = frame_id
    msg.name = list(names)
    msg.position = [float(v) for v in values]
    return msg


def named_values(msg: JointState) -> dict:
    return dict(zip(msg.name, msg.position))


_FRAME_NAMES = list(SENSOR_FRAME_NAMES)


def sensor_frame_msg(frame: SensorFrame, stamp: Time = None) -> JointState:
    """The `sensors/frame` bundle of one tick (contract.TOPIC_SENSOR_FRAME).

    `stamp` lets a publisher give the bundle the very Time it gives the standard
    topics of the tick; by default it is made from frame.stamp. The ranges are
    rounded to float32, as sensor_msgs/Range carries them, so that a node reading
    the bundle and one reading the 21 topics see the same numbers; +-inf and nan
    pass through unchanged (REP 117). The values go in as an array('d'), which
    rclpy takes without checking element by element.
    """
    msg = JointState()
    msg.header.stamp = sec_to_stamp(frame.stamp) if stamp is None else stamp
    msg.header.frame_id = FRAME_BASE
    msg.name = _FRAME_NAMES
    values = array('d', np.asarray(frame.ranges, dtype=np.float32).astype(float).tobytes())
    values.extend((frame.light_right, frame.light_ceiling, frame.x, frame.y, frame.yaw, frame.v, frame.omega))
    msg.position = values
    return msg


def sensor_frame_from_msg(msg: JointState) -> SensorFrame:
    """The SensorFrame of a `sensors/frame` bundle; ValueError naming what is wrong.

    The publishers send the names in contract order, which is checked in one
    comparison; a bundle with the same names in another order is read by name.
    """
    names, values = msg.name, msg.position
    if len(values) != len(names):
        raise ValueError(f'sensors/frame has {len(names)} names but {len(values)} values')
    if names != _FRAME_NAMES:
        index = {name: i for i, name in enumerate(names)}
        missing = [name for name in SENSOR_FRAME_NAMES if name not in index]
        if missing:
            raise ValueError(f'sensors/frame lacks {missing}')
        values = [values[index[name]] for name in SENSOR_FRAME_NAMES]
    light_right, light_ceiling, x, y, yaw, v, omega = values[NUM_IR:]
    return SensorFrame(stamp=stamp_to_sec(msg.header.stamp), ranges=np.array(values[:NUM_IR], dtype=float),
                       light_right=light_right, light_ceiling=light_ceiling, x=x, y=y, yaw=yaw, v=v, omega=omega)

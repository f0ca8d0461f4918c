"""Publish and subscribe to the raw sensors of the contract, a whole tick at a time.

Two sources give the same SensorFrame (docs/interfaces.md, 'The sensor frame'):
`frame`, the `sensors/frame` bundle the simulator and the EMOBOT driver publish,
one message a tick; or `topics`, the 21 standard messages (18 Range, 2
Illuminance, Odometry) collected by stamp, for a robot driver that publishes
only those. The bundle is the default because every message costs a callback,
a take and a deserialisation in each node that reads it.
"""
from functools import partial
import math

from nav_msgs.msg import Odometry
from sensor_msgs.msg import Illuminance, Range

from emobot_common.contract import (
    FRAME_LIGHT_CEILING,
    FRAME_LIGHT_RIGHT,
    FRAME_ODOM,
    NUM_IR,
    SENSOR_INPUTS,
    TOPIC_LIGHT_CEILING,
    TOPIC_LIGHT_RIGHT,
    TOPIC_ODOM,
    TOPIC_SENSOR_FRAME,
    ir_frame,
    ir_topic,
)
from emobot_common.param_spec import ParamSpec
from emobot_common.ros.convert import (
    odometry_msg,
    sensor_frame_from_msg,
    sensor_frame_msg,
    stamp_to_sec,
    yaw_from_quaternion,
)
from emobot_common.ros.qos import SENSOR_PUB, SENSOR_SUB
from emobot_common.sensor_frame import FrameAssembler
from emobot_interfaces.msg import SensorFrame as SensorFrameMsg

SENSOR_INPUT_PARAM = ParamSpec(
    'sensor_input', SENSOR_INPUTS[0],
    f'where sensor ticks come from: frame ({TOPIC_SENSOR_FRAME}, one message a tick) or topics '
    '(the 21 standard Range/Illuminance/Odometry topics, e.g. from a third-party driver)',
    choices=SENSOR_INPUTS, read_only=True)
"""Declared by every node that takes sensor frames; its value goes to SensorSubscriber."""


class SensorPublisher:
    """The sensor side of a robot (the simulator, the hardware driver): one SensorFrame a tick
    goes out as the `sensors/frame` bundle, then on each standard topic (18 Range, 2
    Illuminance, Odometry) that has a reader. A message nobody reads is neither built nor
    sent: publishing costs a serialisation and a DDS write even with no reader; the recorder,
    RViz and a controller with sensor_input:=topics subscribe, so they get them."""

    def __init__(self, node, robot, qos=SENSOR_PUB):
        self.frame_pub = node.create_publisher(SensorFrameMsg, TOPIC_SENSOR_FRAME, qos)
        count = len(robot.ir)     # one Range topic per ranger of the robot description
        self.range_pubs = [node.create_publisher(Range, ir_topic(i), qos) for i in range(count)]
        self.light_pubs = (
            (node.create_publisher(Illuminance, TOPIC_LIGHT_RIGHT, qos), FRAME_LIGHT_RIGHT),
            (node.create_publisher(Illuminance, TOPIC_LIGHT_CEILING, qos), FRAME_LIGHT_CEILING))
        self.odom_pub = node.create_publisher(Odometry, TOPIC_ODOM, qos)
        fov = 2.0 * math.atan2(robot.ir_beam_width / 2.0, robot.ir_max_range)
        self._ranges = [Range(radiation_type=Range.INFRARED, field_of_view=fov,
                              min_range=robot.ir_min_range, max_range=robot.ir_max_range)
                        for _ in range(count)]
        for i, msg in enumerate(self._ranges):
            msg.header.frame_id = ir_frame(i)

    def publish(self, frame, stamp):
        """All of one tick, each message stamped `stamp`
        (builtin_interfaces/Time of frame.stamp)."""
        self.frame_pub.publish(sensor_frame_msg(frame, stamp))
        for msg, pub, value in zip(self._ranges, self.range_pubs, frame.ranges):
            if pub.get_subscription_count():
                msg.header.stamp = stamp
                msg.range = float(value)
                pub.publish(msg)
        for (pub, frame_id), lux in zip(self.light_pubs, (frame.light_right, frame.light_ceiling)):
            if pub.get_subscription_count():
                msg = Illuminance(illuminance=float(lux), variance=0.0)
                msg.header.stamp, msg.header.frame_id = stamp, frame_id
                pub.publish(msg)
        if self.odom_pub.get_subscription_count():
            self.odom_pub.publish(
                odometry_msg(stamp, FRAME_ODOM, frame.x, frame.y, frame.yaw, frame.v, frame.omega))


class SensorSubscriber:
    """Subscribes `node` to one sensor source; calls on_frame(SensorFrame) per complete tick.

    `num_ir`: the rangers of the robot (the topics source subscribes to that many Range topics)."""

    def __init__(self, node, on_frame, qos=SENSOR_SUB, source: str = SENSOR_INPUTS[0],
                 num_ir: int = NUM_IR):
        if source not in SENSOR_INPUTS:
            raise ValueError(f'sensor_input {source!r}: must be one of {list(SENSOR_INPUTS)}')
        self._node = node
        self._on_frame = on_frame
        self.source = source
        if source == 'frame':
            self.subscriptions = [node.create_subscription(SensorFrameMsg, TOPIC_SENSOR_FRAME,
                                                           self._bundle, qos)]
            return
        self._assembler = FrameAssembler(num_ir=num_ir)
        self.subscriptions = [
            node.create_subscription(Range, ir_topic(i), partial(self._range, i), qos)
            for i in range(num_ir)]
        for topic, side in ((TOPIC_LIGHT_RIGHT, 'right'), (TOPIC_LIGHT_CEILING, 'ceiling')):
            self.subscriptions.append(
                node.create_subscription(Illuminance, topic, partial(self._light, side), qos))
        self.subscriptions.append(node.create_subscription(Odometry, TOPIC_ODOM, self._odom, qos))

    def _bundle(self, msg):
        self._on_frame(sensor_frame_from_msg(msg))

    def _deliver(self, frame):
        if frame is not None:
            self._on_frame(frame)

    def _range(self, index, msg):
        self._deliver(self._assembler.add_range(stamp_to_sec(msg.header.stamp), index, msg.range))

    def _light(self, which, msg):
        self._deliver(
            self._assembler.add_light(stamp_to_sec(msg.header.stamp), which, msg.illuminance))

    def _odom(self, msg):
        pose, twist = msg.pose.pose, msg.twist.twist
        self._deliver(
            self._assembler.add_odom(stamp_to_sec(msg.header.stamp),
                                     pose.position.x, pose.position.y,
                                     yaw_from_quaternion(pose.orientation),
                                     twist.linear.x, twist.angular.z))

"""Subscribe to the raw sensor topics of the contract and hand over whole ticks."""
from functools import partial

from nav_msgs.msg import Odometry
from sensor_msgs.msg import Illuminance, Range

from emobot_common.contract import NUM_IR, TOPIC_LIGHT_CEILING, TOPIC_LIGHT_RIGHT, TOPIC_ODOM, ir_topic
from emobot_common.ros.convert import stamp_to_sec, yaw_from_quaternion
from emobot_common.ros.qos import SENSOR_SUB
from emobot_common.sensor_frame import FrameAssembler


class SensorSubscriber:
    """Creates the 21 sensor subscriptions on `node`; calls on_frame(SensorFrame) per complete tick."""

    def __init__(self, node, on_frame, qos=SENSOR_SUB):
        self._assembler = FrameAssembler()
        self._on_frame = on_frame
        self.subscriptions = [
            node.create_subscription(Range, ir_topic(i), partial(self._range, i), qos) for i in range(NUM_IR)]
        self.subscriptions.append(node.create_subscription(Illuminance, TOPIC_LIGHT_RIGHT, partial(self._light, 'right'), qos))
        self.subscriptions.append(node.create_subscription(Illuminance, TOPIC_LIGHT_CEILING, partial(self._light, 'ceiling'), qos))
        self.subscriptions.append(node.create_subscription(Odometry, TOPIC_ODOM, self._odom, qos))

    def _deliver(self, frame):
        if frame is not None:
            self._on_frame(frame)

    def _range(self, index, msg):
        self._deliver(self._assembler.add_range(stamp_to_sec(msg.header.stamp), index, msg.range))

    def _light(self, which, msg):
        self._deliver(self._assembler.add_light(stamp_to_sec(msg.header.stamp), which, msg.illuminance))

    def _odom(self, msg):
        pose, twist = msg.pose.pose, msg.twist.twist
        self._deliver(self._assembler.add_odom(stamp_to_sec(msg.header.stamp), pose.position.x, pose.position.y,
                                               yaw_from_quaternion(pose.orientation), twist.linear.x, twist.angular.z))

"""A tiny controller for the sim_node tests: an in-test rclpy node on its own context.

It assembles each tick's SensorFrame (the same SensorSubscriber the real nodes
use), answers it with one cmd_vel from a policy function, answers a repeated
tick again with the same command (the tick protocol), and records the ground
truth, the contacts and the markers.
"""

from geometry_msgs.msg import Twist, TwistStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
import rclpy
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Illuminance, Range
from visualization_msgs.msg import MarkerArray

from emobot_common.contract import (
    TOPIC_CLOCK,
    TOPIC_CMD_VEL,
    TOPIC_CONTACTS,
    TOPIC_GROUND_TRUTH,
    TOPIC_LIGHT_RIGHT,
    TOPIC_MARKERS,
    TOPIC_ODOM,
    ir_topic,
)
from emobot_common.ros.convert import (
    contacts_values,
    sec_to_stamp,
    stamp_to_sec,
    yaw_from_quaternion,
)
from emobot_common.ros.qos import LATCHED, PIPELINE
from emobot_common.ros.sensors import SensorSubscriber
from emobot_interfaces.msg import Contacts

from support.probe import spin_until


class Controller:
    def __init__(self, domain_id: int, policy, stamped: bool = True):
        """policy(frame) -> (v, omega), or None to leave the tick unanswered."""
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = Node('sim_test_controller', context=self.context)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.policy, self.stamped = policy, stamped
        self.frames, self.answers, self.truth, self.contacts, self.markers = [], {}, {}, [], []
        self.pub = self.node.create_publisher(TwistStamped if stamped else Twist,
                                              TOPIC_CMD_VEL, PIPELINE)
        self.sensors = SensorSubscriber(self.node, self.on_frame, qos=PIPELINE)
        self.node.create_subscription(Odometry, TOPIC_GROUND_TRUTH, self.on_truth, PIPELINE)
        self.node.create_subscription(Contacts, TOPIC_CONTACTS,
                                      lambda m: self.contacts.append(contacts_values(m)), PIPELINE)
        self.node.create_subscription(MarkerArray, TOPIC_MARKERS, self.markers.append, LATCHED)
        self.clock = []
        self.node.create_subscription(Clock, TOPIC_CLOCK,
                                      lambda m: self.clock.append(stamp_to_sec(m.clock)), PIPELINE)
        self.last = {}                  # topic -> last raw message, to check headers and fields
        for topic, msg_type in ((ir_topic(0), Range), (TOPIC_ODOM, Odometry),
                                (TOPIC_LIGHT_RIGHT, Illuminance), (TOPIC_GROUND_TRUTH, Odometry)):
            self.node.create_subscription(msg_type, topic,
                                          lambda m, t=topic: self.last.__setitem__(t, m), PIPELINE)
        self.params = self.node.create_client(SetParameters, '/sim/set_parameters')

    def on_frame(self, frame):
        self.frames.append(frame)
        if frame.stamp not in self.answers:
            answer = self.policy(frame)
            if answer is None:
                return
            self.answers[frame.stamp] = answer
        v, omega = self.answers[frame.stamp]
        twist = Twist()
        twist.linear.x, twist.angular.z = float(v), float(omega)
        if self.stamped:
            msg = TwistStamped(twist=twist)
            msg.header.stamp = sec_to_stamp(frame.stamp)
            self.pub.publish(msg)
        else:
            self.pub.publish(twist)

    def on_truth(self, msg):
        pose = msg.pose.pose
        self.truth[stamp_to_sec(msg.header.stamp)] = (pose.position.x, pose.position.y,
                                                      yaw_from_quaternion(pose.orientation),
                                                      msg.twist.twist.linear.x)

    def spin_until(self, condition, timeout: float) -> bool:
        return spin_until(self.executor, condition, timeout)

    def set_parameter(self, name, value, timeout=30.0):
        """Set one parameter of /sim; returns the SetParametersResult."""
        if isinstance(value, bool):
            pv = ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=value)
        else:
            pv = ParameterValue(type=ParameterType.PARAMETER_DOUBLE_ARRAY,
                                double_array_value=list(value))
        assert self.params.wait_for_service(timeout_sec=timeout)
        future = self.params.call_async(
            SetParameters.Request(parameters=[Parameter(name=name, value=pv)]))
        assert self.spin_until(future.done, timeout)
        return future.result().results[0]

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)

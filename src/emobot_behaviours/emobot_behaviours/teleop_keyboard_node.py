"""teleop_keyboard: drive the robot by hand, publishing TwistStamped on `teleop/cmd_vel`.

    scripts/emobot exec emobot_behaviours teleop_keyboard [--ros-args -p speed:=0.1]

teleop_twist_keyboard's keys and speed keys (twist_keys.py). The behaviours node drives with
these commands instead of the bank while they come, through its safety layer
(docs/behaviours.md, "Teleoperation"). A key press is republished at repeat_rate for
key_timeout wall seconds, so a held key (the terminal's repeats) drives without gaps.
The terminal loop is emobot_common.ros.keyboard's, shared with teleop_reward.
"""
import time

from geometry_msgs.msg import TwistStamped
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from emobot_common.contract import FRAME_BASE, TOPIC_TELEOP_CMD_VEL
from emobot_common.ros.keyboard import run_keyboard
from emobot_common.ros.params import ParamSpec, declare_parameters
from emobot_common.ros.qos import PIPELINE

from emobot_behaviours.twist_keys import TwistKeys, banner

PARAMS = [
    ParamSpec('speed', 0.2, 'linear speed of the move keys at start '
              '(m/s; the safety layer clamps to the robot)', min=1e-3, max=10.0),
    ParamSpec('turn', 1.0, 'angular speed of the move keys at start (rad/s)', min=1e-3, max=20.0),
    ParamSpec('key_timeout', 0.6,
              'wall s a key press holds its command (longer than the terminal\'s repeat delay)',
              min=0.05, max=10.0),
    ParamSpec('repeat_rate', 10.0, 'Hz at which a held command is published again',
              min=1.0, max=100.0),
]


class TeleopKeyboard(Node):
    def __init__(self, show):
        super().__init__('teleop_keyboard')
        p = declare_parameters(self, PARAMS)
        self.keys = TwistKeys(p['speed'], p['turn'], p['key_timeout'])
        self.show = show
        self.pub = self.create_publisher(TwistStamped, TOPIC_TELEOP_CMD_VEL, PIPELINE)
        # Wall time: the node may join a run with use_sim_time, whose clock can run at --speed max.
        self.create_timer(1.0 / p['repeat_rate'], self.on_repeat,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))

    def key(self, key: str):
        command, line = self.keys.handle(key, time.monotonic())
        if command is not None:
            self.publish(command)
        if line:
            self.show(line)

    def on_repeat(self):
        command = self.keys.repeat(time.monotonic())
        if command is not None:
            self.publish(command)

    def publish(self, command):
        msg = TwistStamped()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = FRAME_BASE
        msg.twist.linear.x, msg.twist.angular.z = float(command[0]), float(command[1])
        self.pub.publish(msg)

    def close(self):
        """Quitting while a key holds: a zero command, lest the robot go on for teleop_timeout."""
        if self.keys.repeat(time.monotonic()) is not None:
            self.publish((0.0, 0.0))


def main(args=None):
    run_keyboard('teleop_keyboard', TeleopKeyboard, lambda node: banner(node.keys), args)

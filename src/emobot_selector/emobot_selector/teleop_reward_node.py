"""teleop_reward: the human trainer's keyboard, publishing std_msgs/Float32 on `reward`.

    scripts/emobot exec emobot_selector teleop_reward [--ros-args -p reward_size:=2.0]

Runs in a terminal in raw mode (emobot_common.ros.keyboard, shared with teleop_keyboard), restored
on exit; also reads keys from a pipe.
It echoes the behaviour being judged from the latched `behaviour` topic.
"""
from rclpy.node import Node
from std_msgs.msg import Float32, String

from emobot_common.contract import TOPIC_BEHAVIOUR, TOPIC_REWARD
from emobot_common.ros.keyboard import run_keyboard
from emobot_common.ros.params import ParamSpec, declare_parameters
from emobot_common.ros.qos import LATCHED, PIPELINE

from emobot_selector.teleop_keys import RewardKeys, banner, judging

PARAMS = [
    ParamSpec('reward_size', 1.0, 'size of one reward or punishment at start', min=0.01, max=10.0),
    ParamSpec('reward_bound', 10.0,
              'largest size the q key can reach (the selector clips to its own bound)', min=0.01,
              max=1000.0),
]


class TeleopReward(Node):
    def __init__(self, show):
        super().__init__('teleop_reward')
        p = declare_parameters(self, PARAMS)
        self.keys = RewardKeys(min(p['reward_size'], p['reward_bound']), p['reward_bound'])
        self.show = show
        self.pub = self.create_publisher(Float32, TOPIC_REWARD, PIPELINE)
        self.create_subscription(String, TOPIC_BEHAVIOUR, lambda msg: self.show(judging(msg.data)),
                                 LATCHED)

    def key(self, key: str):
        value, line = self.keys.handle(key)
        if value is not None:
            self.pub.publish(Float32(data=value))
        if line:
            self.show(line)


def main(args=None):
    run_keyboard('teleop_reward', TeleopReward, lambda node: banner(node.keys), args)

"""bench_pingpong: two bare rclpy processes bounce a message, the floor under the lockstep graph.

Started twice by `bench`: `role:=pong` echoes every `bench/ping` on `bench/pong`;
`role:=ping` waits until both directions are matched, sends one ping at a time
(the next one when the answer came back, as the lockstep simulator waits for its
cmd_vel), and after `count` round trips prints one JSON line
{"rtt_ms": [...]} on stdout and shuts down. The first `warmup` trips are left out.
"""
import json
import time

import rclpy
from rclpy.node import Node
from std_msgs.msg import Float64

from emobot_common.ros.params import ParamSpec, declare_parameters
from emobot_common.ros.qos import PIPELINE
from emobot_common.ros.spin import main_for

PARAMS = [
    ParamSpec('role', 'ping', 'ping measures, pong echoes', choices=('ping', 'pong'),
              read_only=True),
    ParamSpec('count', 500, 'round trips to measure (ping)', min=1, max=1000000, read_only=True),
    ParamSpec('warmup', 50, 'round trips sent first and not measured (ping)', min=0, max=100000,
              read_only=True),
    ParamSpec('timeout', 30.0, 'give up after this many wall seconds (ping)', min=0.1, max=3600.0,
              read_only=True),
]


class PingPongNode(Node):
    def __init__(self):
        super().__init__('bench_pingpong')
        p = declare_parameters(self, PARAMS)
        self.role = p['role']
        if self.role == 'pong':
            self.pub = self.create_publisher(Float64, 'bench/pong', PIPELINE)
            self.create_subscription(Float64, 'bench/ping', self.pub.publish, PIPELINE)
            return
        self.count, self.warmup = p['count'], p['warmup']
        self.deadline = time.monotonic() + p['timeout']
        self.pub = self.create_publisher(Float64, 'bench/ping', PIPELINE)
        self.sub = self.create_subscription(Float64, 'bench/pong', self.on_pong, PIPELINE)
        self.rtts, self.sent, self.started = [], 0, False
        self.timer = self.create_timer(0.01, self.on_timer)

    def send(self):
        self.sent += 1
        self.pub.publish(Float64(data=time.perf_counter()))

    def on_timer(self):
        if time.monotonic() > self.deadline:
            self.finish(f'timed out after {len(self.rtts)} of {self.count} round trips')
        elif (not self.started and self.pub.get_subscription_count()
              and self.sub.get_publisher_count()):
            self.started = True
            self.send()

    def on_pong(self, msg):
        rtt = (time.perf_counter() - msg.data) * 1000.0
        if self.sent > self.warmup:
            self.rtts.append(rtt)
        if len(self.rtts) >= self.count:
            self.finish(None)
        else:
            self.send()

    def finish(self, error):
        print(json.dumps({'rtt_ms': self.rtts, 'error': error}), flush=True)
        self.timer.cancel()
        rclpy.try_shutdown()


main = main_for(PingPongNode)

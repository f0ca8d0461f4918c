"""bench_latency_probe: how long after a tick's sensor message the cmd_vel it causes arrives.

Run beside a real-time graph (cmd_vel as TwistStamped, stamp = the sensor
stamp t_k it answers). For each stamp the probe notes the wall
time the `sensors/frame` bundle of t_k arrived (the first sensor message of a
tick, and the one the controller nodes read) and the wall time the cmd_vel
stamped t_k arrived, both in this process, so no clocks need to agree. After `duration` wall
seconds it prints one JSON line {"latency_ms": [...], "unanswered": n} and ends.
"""
import json
import time

from geometry_msgs.msg import TwistStamped
import rclpy
from rclpy.node import Node

from emobot_common.contract import TOPIC_CMD_VEL, TOPIC_SENSOR_FRAME
from emobot_common.ros.convert import stamp_to_sec
from emobot_common.ros.params import ParamSpec, declare_parameters
from emobot_common.ros.qos import PIPELINE, SENSOR_SUB
from emobot_common.ros.spin import main_for
from emobot_interfaces.msg import SensorFrame

PARAMS = [
    ParamSpec('duration', 20.0, 'wall seconds to listen', min=0.5, max=3600.0, read_only=True),
]


class LatencyProbeNode(Node):
    def __init__(self):
        super().__init__('bench_latency_probe')
        p = declare_parameters(self, PARAMS)
        self.sensed, self.latencies, self.unmatched = {}, [], 0
        self.create_subscription(SensorFrame, TOPIC_SENSOR_FRAME, self.on_frame, SENSOR_SUB)
        self.create_subscription(TwistStamped, TOPIC_CMD_VEL, self.on_cmd, PIPELINE)
        self.timer = self.create_timer(p['duration'], self.finish)

    def on_frame(self, msg):
        self.sensed[stamp_to_sec(msg.header.stamp)] = time.perf_counter()

    def on_cmd(self, msg):
        now = time.perf_counter()
        sensed = self.sensed.pop(stamp_to_sec(msg.header.stamp), None)
        if sensed is None:
            self.unmatched += 1
        else:
            self.latencies.append((now - sensed) * 1000.0)

    def finish(self):
        print(json.dumps({'latency_ms': self.latencies, 'unanswered': len(self.sensed),
                          'unmatched_cmd_vel': self.unmatched}), flush=True)
        self.timer.cancel()
        rclpy.try_shutdown()


main = main_for(LatencyProbeNode)

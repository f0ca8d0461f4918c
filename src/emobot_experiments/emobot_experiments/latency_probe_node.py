"""bench_latency_probe: how long after a tick's sensor message the cmd_vel it causes arrives.

Run beside a real-time graph (cmd_vel as TwistStamped, stamp = the sensor
stamp t_k it answers). For each stamp the probe notes the wall
time the `sensors/frame` bundle of t_k arrived (the first sensor message of a
tick, and the one the controller nodes read) and the wall time the cmd_vel
stamped t_k arrived, both in this process, so no clocks need to agree. It listens
`duration` wall seconds from the first frame it sees (or gives up `timeout` s after
its start without one), then prints one JSON line and ends:
{"latency_ms": [...], "sensed_s": [...], "unanswered": n, "unmatched_cmd_vel": m, "frames": f,
 "gc": [[start_s, end_s, generation], ...], "gc_counts": [n0, n1, n2]}.
`sensed_s` are the frames' arrival times of the answered ticks and `gc` this process's own garbage
collections of 0.05 ms or more (`gc.callbacks`), both on CLOCK_MONOTONIC, the clock /proc and other
processes share, so that a stall can be set beside what else happened at the time.
"""
import gc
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
    ParamSpec('duration', 20.0, 'wall seconds to listen from the first sensor frame', min=0.5,
              max=3600.0, read_only=True),
    ParamSpec('timeout', 120.0, 'wall seconds to wait for a first sensor frame', min=0.5,
              max=3600.0, read_only=True),
]
GC_KEPT_S = 0.05e-3
"""Collections shorter than this are only counted (gc_counts), not listed."""


class LatencyProbeNode(Node):
    def __init__(self):
        super().__init__('bench_latency_probe')
        self.p = declare_parameters(self, PARAMS)
        (self.sensed, self.latencies, self.answered_at, self.unmatched,
         self.frames) = {}, [], [], 0, 0
        self.collections, self.gc_counts, self._gc_start = [], [0, 0, 0], None
        gc.callbacks.append(self.on_gc)
        self.create_subscription(SensorFrame, TOPIC_SENSOR_FRAME, self.on_frame, SENSOR_SUB)
        self.create_subscription(TwistStamped, TOPIC_CMD_VEL, self.on_cmd, PIPELINE)
        self.timer = self.create_timer(self.p['timeout'], self.finish)

    def on_gc(self, phase, info):
        now = time.monotonic()
        if phase == 'start':
            self._gc_start = now
        elif self._gc_start is not None:
            generation = info.get('generation', 0)
            self.gc_counts[min(generation, 2)] += 1
            if now - self._gc_start >= GC_KEPT_S:
                self.collections.append([self._gc_start, now, generation])
            self._gc_start = None

    def on_frame(self, msg):
        now = time.monotonic()
        if self.frames == 0:        # listen `duration` from here on
            self.timer.cancel()
            self.timer = self.create_timer(self.p['duration'], self.finish)
        self.frames += 1
        self.sensed[stamp_to_sec(msg.header.stamp)] = now

    def on_cmd(self, msg):
        now = time.monotonic()
        sensed = self.sensed.pop(stamp_to_sec(msg.header.stamp), None)
        if sensed is None:
            self.unmatched += 1
        else:
            self.latencies.append((now - sensed) * 1000.0)
            self.answered_at.append(sensed)

    def finish(self):
        gc.callbacks.remove(self.on_gc)
        print(json.dumps({'latency_ms': self.latencies, 'sensed_s': self.answered_at,
                          'unanswered': len(self.sensed), 'unmatched_cmd_vel': self.unmatched,
                          'frames': self.frames, 'gc': self.collections,
                          'gc_counts': self.gc_counts}), flush=True)
        self.timer.cancel()
        rclpy.try_shutdown()


main = main_for(LatencyProbeNode)

"""A small rclpy harness for the selector's integration tests: one probe node in the test process.

The probe gets its own rclpy Context on the test's ROS_DOMAIN_ID (from the ros_env
fixture), so it neither needs nor disturbs the global rclpy state.
"""
from collections import defaultdict
import os
import subprocess
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TIMEOUT = 60.0


def executable(name):
    return os.path.join(ROOT, 'install', 'emobot_selector', 'lib', 'emobot_selector', name)


def start_selector(env, log_path, **params):
    args = [executable('selector_node'), '--ros-args']
    for name, value in params.items():
        args += ['-p', f'{name}:={value}']
    log = open(log_path, 'a')
    return subprocess.Popen(args, env=env, stdout=log, stderr=subprocess.STDOUT, text=True)


class Probe:
    def __init__(self, env, name='selector_probe'):
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=int(env['ROS_DOMAIN_ID']))
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.received = defaultdict(list)

    def subscribe(self, msg_type, topic, qos):
        self.node.create_subscription(msg_type, topic, self.received[topic].append, qos)

    def publisher(self, msg_type, topic, qos):
        return self.node.create_publisher(msg_type, topic, qos)

    def spin_until(self, predicate, what, process=None, timeout=TIMEOUT):
        deadline = time.monotonic() + timeout
        while not predicate():
            if process is not None and process.poll() is not None:
                raise AssertionError(
                    f'process ended (code {process.returncode}) while waiting for {what}')
            if time.monotonic() > deadline:
                raise AssertionError(f'timed out after {timeout} s waiting for {what}')
            self.executor.spin_once(timeout_sec=0.05)

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def stop(process, timeout=TIMEOUT):
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()

"""An in-test rclpy node that listens to topics of a running graph and counts real messages."""
import time

import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy


def spin_until(executor, condition, timeout: float) -> bool:
    """Spin `executor` until `condition()` holds (True) or `timeout` wall seconds pass (False)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
        if condition():
            return True
    return False


class TopicProbe:
    def __init__(self, domain_id: int, topics: dict, keep=()):
        """topics: {name: (type, latched)}; messages of `keep` stored, of the others counted."""
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = Node('emobot_test_probe', context=self.context)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.counts = {name: 0 for name in topics}
        self.messages = {name: [] for name in keep}
        for name, (msg_type, latched) in topics.items():
            qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                             durability=(DurabilityPolicy.TRANSIENT_LOCAL if latched
                                         else DurabilityPolicy.VOLATILE))
            self.node.create_subscription(msg_type, name, self._callback(name), qos)

    def _callback(self, name):
        def on_message(msg):
            self.counts[name] += 1
            if name in self.messages:
                self.messages[name].append(msg)
        return on_message

    def spin_until(self, condition, timeout: float) -> bool:
        return spin_until(self.executor, condition, timeout)

    def silent(self):
        return sorted(name for name, count in self.counts.items() if count == 0)

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)

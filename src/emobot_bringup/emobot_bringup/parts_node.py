"""A part of a split graph tells the others what it starts, and hears what they start (parts.py).

One rclpy node in the runner of each `run --nodes`, on the run's domain (runner_node.py): it
publishes the part's announcement on `run/parts`, latched (a part that starts later still gets
it), and takes the others' when the runner looks (`check()`), about every 0.1 s.

A part that finds a disagreement stops, and its announcement would go with it: the other part
may have sent its own (which is how this one found out) before it has matched this one's, and
would then wait for ever for the nodes that stopped. So `close(disagreed=True)` first waits, up
to SETTLE seconds, until a reader of each part heard from is matched and has acknowledged the
announcement.
"""
import time

import rclpy
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from emobot_common.ros.lean_node import LeanEntities

from emobot_bringup import parts
from emobot_bringup.runner_node import runner_context

ANNOUNCED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)
HEARD = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=16,
                   reliability=ReliabilityPolicy.RELIABLE,
                   durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""A reader keeps more than one sample: every part's writer hands it its latched one."""
SETTLE = 5.0
"""Wall seconds a disagreeing part waits at most for the others to have its announcement."""


class _Parts(LeanEntities, Node):
    def __init__(self, context, mine: dict):
        super().__init__('run_parts', context=context, start_parameter_services=False)
        self.heard = []
        self.create_subscription(String, parts.TOPIC, self._on_part, HEARD)
        self.announcer = self.create_publisher(String, parts.TOPIC, ANNOUNCED)
        self.announcer.publish(String(data=parts.encode(mine)))

    def _on_part(self, msg):
        self.heard.append(msg.data)


class PartsWatch:
    """`check()` from the runner's loop: the problems with the parts heard since the last look."""

    def __init__(self, env: dict, mine: dict):
        self._mine = mine
        self._context = runner_context(env)
        self._node = _Parts(self._context, mine)
        self._executor = SingleThreadedExecutor(context=self._context)
        self._executor.add_node(self._node)
        self.others = {}            # part -> its nodes, for the report

    def check(self) -> list:
        for _ in range(4):          # a callback per call; parts are few
            self._executor.spin_once(timeout_sec=0)
        heard, self._node.heard = self._node.heard, []
        problems = []
        for text in heard:
            try:
                theirs = parts.decode(text)
            except ValueError as exc:
                problems.append(f'{parts.TOPIC}: {exc}')
                continue
            if theirs['part'] == self._mine['part'] or theirs['part'] in self.others:
                continue
            self.others[theirs['part']] = theirs['nodes']
            problems += [f"with the part {theirs['part']} ({', '.join(theirs['nodes'])}): "
                         f'{problem}' for problem in parts.disagreements(self._mine, theirs)]
        return problems

    def close(self, disagreed=False) -> None:
        if disagreed:
            # this part's own reader, and one of each other part
            deadline = time.monotonic() + SETTLE
            while (self._node.announcer.get_subscription_count() < 1 + len(self.others)
                   and time.monotonic() < deadline):
                self._executor.spin_once(timeout_sec=0.05)
            self._node.announcer.wait_for_all_acked(
                Duration(seconds=max(0.0, deadline - time.monotonic())))
        self._executor.shutdown()
        self._node.destroy_node()
        rclpy.try_shutdown(context=self._context)

"""A part of a split graph tells the others what it starts, and hears what they start (parts.py).

One rclpy node in the runner of each `run --nodes`, on the run's domain (runner_node.py): it
publishes the part's announcement on `run/parts`, latched (a part that starts later still gets
it), and takes the others' when the runner looks (`check()`), about every 0.1 s.
"""
import rclpy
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


class _Parts(LeanEntities, Node):
    def __init__(self, context, mine: dict):
        super().__init__('run_parts', context=context, start_parameter_services=False)
        self.heard = []
        self.create_subscription(String, parts.TOPIC, self._on_part, HEARD)
        self.create_publisher(String, parts.TOPIC, ANNOUNCED).publish(
            String(data=parts.encode(mine)))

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

    def close(self) -> None:
        self._executor.shutdown()
        self._node.destroy_node()
        rclpy.try_shutdown(context=self._context)

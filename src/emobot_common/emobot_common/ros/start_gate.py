"""The first tick of a sensor source waits for the graph (the simulator, the hardware driver).

A message published before a reader is matched never reaches it: at the start of
a run the recorder (and the controller) would miss the first ticks. So the
source holds its first tick until a controller publishes cmd_vel, every node of
`wait_for_nodes` reads one of READER_TOPICS, and the graph has been still for
`start_delay` wall seconds (no new publisher or subscriber of cmd_vel and of
the source's main topics): a late-discovered reader (the recorder's other
subscriptions, a test probe) is then matched too. The runner lists the rest of
its graph, the recorder included, at every speed.
"""
import math

from emobot_common import contract

WAITING_LOG_PERIOD = 5.0        # wall s between "waiting for ..." messages
WATCHED_TOPICS = (contract.TOPIC_SENSOR_FRAME, contract.TOPIC_GROUND_TRUTH, contract.ir_topic(0),
                  contract.TOPIC_ODOM, contract.TOPIC_CLOCK)
READER_TOPICS = (contract.TOPIC_CLOCK, contract.TOPIC_SENSOR_FRAME, contract.ir_topic(0),
                 contract.TOPIC_VIRTUAL_STATE, contract.TOPIC_IVS_STATE)
"""A node of wait_for_nodes is up once it reads one of these: the /clock of a node on
simulated time, or the input that starts its part of a tick (sensors/frame, or the standard
topics with sensor_input:=topics, for virtual_sensors; virtual/state for ivs; ivs/state for
the selector), since only the nodes that read their clock get use_sim_time."""


def node_names(text: str) -> set:
    """The names of a comma-separated wait_for_nodes parameter."""
    return {name.strip() for name in text.split(',') if name.strip()}


class StartGate:
    def __init__(self, node, wait_for_nodes: set, start_delay: float,
                 what: str = 'the first tick'):
        self.node = node
        self.wait_for_nodes = set(wait_for_nodes)
        self.start_delay = start_delay
        self.what = what
        self.open = False
        self._seen, self._still_since = None, 0.0
        self._last_log = -math.inf

    def ready(self, now: float) -> bool:
        """True from the moment the graph is up and still (see the module);
        `now` in wall seconds."""
        if self.open:
            return True
        node = self.node
        graph = (node.count_publishers(contract.TOPIC_CMD_VEL),
                 *(node.count_subscribers(topic) for topic in WATCHED_TOPICS))
        if graph != self._seen:
            self._seen, self._still_since = graph, now
        readers = {info.node_name for topic in READER_TOPICS
                   for info in node.get_subscriptions_info_by_topic(topic)}
        missing = self.wait_for_nodes - readers
        if graph[0] > 0 and not missing and now - self._still_since >= self.start_delay:
            node.get_logger().info(
                f'{self.what}: starting; subscribers of {", ".join(WATCHED_TOPICS)}: '
                f'{", ".join(map(str, graph[1:]))}')
            self.open = True
            return True
        if now - self._last_log >= WAITING_LOG_PERIOD:
            self._last_log = now
            node.get_logger().info(
                f'{self.what}: waiting for a cmd_vel publisher' if graph[0] == 0 else
                f'{self.what}: waiting for {", ".join(sorted(missing))}' if missing else
                f'{self.what}: waiting for the graph to settle')
        return False

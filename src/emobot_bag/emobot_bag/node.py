"""recorder_node: records the graph's topics into a rosbag2-compatible MCAP bag.

At start it subscribes to the run's topics (contract_topics.py), and every
``discovery_period`` it looks at the graph and subscribes, as serialized
messages, to every topic with a publisher (or only to those in ``topics``), with
the QoS rosbag2 would choose (qos.recording_qos), so new topics are picked up
while it runs and a subscription whose type or QoS does not fit the publishers is
made again. A topic enters the bag at its first message, with the offered QoS and
type hash of its publishers as the graph reports them. Each message goes to the
bag (bag.BagWriter) with log time = receive time on the node's clock: under
``use_sim_time`` that is simulated time, as with rosbag2, so a ``--speed max``
run has a bag on the run's own timeline.
It reports the stamp of each /clock message it has written on ``recorder/progress``
(rosgraph_msgs/Clock, at most one per ``progress_period``), which a lockstep
simulator with ``max_recorder_lag`` waits for (pacing.py). SIGINT/SIGTERM first
take what is still queued in the readers (until they are idle for ``drain_idle``,
at most ``drain_timeout``), then close the bag completely; a second signal closes
at once. Every ``chunk_period`` (wall clock) the chunk being built goes to disk,
so a killed recorder loses at most that much. The tally of received, written,
dropped and missed messages (tally.py) is logged at the end and saved in the bag
directory (``recorder_tally.json``, also refreshed while recording, where
``written`` counts what is in complete chunks on disk). A write that fails (a
full disk) stops the recorder with an error naming the file.
"""
from dataclasses import dataclass
from functools import partial
import os
import signal
import sys
import time

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from rclpy.signals import uninstall_signal_handlers
from rosgraph_msgs.msg import Clock as ClockMsg

from emobot_common import contract
from emobot_common.ros.params import ParamSpec, declare_parameters
from emobot_common.ros.qos import PIPELINE
from emobot_common.ros.spin import StartupError, main_for

from emobot_bag import contract_topics
from emobot_bag.bag import BagError, BagWriter
from emobot_bag.msgdefs import DefinitionError
from emobot_bag.pacing import Drain, Progress
from emobot_bag.tally import Tally
from emobot_bag.topics_node import TypeNotLoadable, offered, published_topics, raw_subscription

QUEUE_DEPTH = 1000
"""Reader history per topic: room for 1000 ticks, so a recorder that falls behind a
--speed max run for a while loses nothing (every publisher of the run is reliable)."""
DRAIN_CHECK = 0.05
"""Wall seconds between looks at the drain."""

PARAMS = (
    ParamSpec('bag', '', 'bag directory to create (must not exist or be empty); '
              "'' = rosbag2_YYYY_MM_DD-HH_MM_SS in the working directory"),
    ParamSpec('topics', [''], "topics to record (absolute names); [''] or [] = every topic"),
    ParamSpec('split_size', 0, 'start a new .mcap file after this many bytes (0 = never)',
              min=0, max=2**40),
    ParamSpec('split_duration', 0.0, 'start a new .mcap file after this many seconds of log time '
              '(0 = never)', min=0.0, max=1e9),
    ParamSpec('chunk_size', 1024 * 1024, 'bytes of messages per zstd chunk: at most this much '
              'is lost when the recorder is killed', min=1024, max=2**30),
    ParamSpec('chunk_period', 1.0, 'wall seconds after which the chunk being built goes to disk '
              'even when it is smaller than chunk_size: at most this long is lost when the '
              'recorder is killed (0 = by size only)', min=0.0, max=3600.0),
    ParamSpec('contract_topics', True, "subscribe at start to the run's topics "
              '(contract_topics.py), so that nothing published before discovery sees a '
              'publisher is lost'),
    ParamSpec('discovery_period', 0.5, 'seconds (wall clock) between looks for new topics',
              min=0.01, max=60.0),
    ParamSpec('progress_period', 0.5, 'simulated seconds between reports on recorder/progress '
              'of the last /clock written (0 = every /clock message)', min=0.0, max=3600.0),
    ParamSpec('drain_idle', 0.25, 'after SIGINT/SIGTERM: wall seconds without a message after '
              'which what was queued counts as taken and the bag is closed', min=0.01, max=60.0),
    ParamSpec('drain_timeout', 5.0, 'after SIGINT/SIGTERM: wall seconds the drain takes at most '
              "(the runner's grace before SIGKILL is 10 s)", min=0.01, max=3600.0),
)


@dataclass
class _Recording:
    subscription: object
    type_name: str
    qos: dict                   # {'reliability', 'durability'} subscribed with


class RecorderNode(Node):
    def __init__(self, handle_signals: bool = True, message_info: bool = True, **node_options):
        """For a process that holds other nodes too (emobot_bringup.compose):

        handle_signals=False: no signal handlers and no guard condition; that process handles the
        signals and calls request_stop(). message_info=False: the callbacks take no MessageInfo
        (rclpy's EventsExecutor in Jazzy fails on one that does), so the tally counts no gaps
        in the publishers' sequence numbers and a message's publish time in the bag is its
        receive time.
        """
        super().__init__('recorder', **node_options)
        self._message_info = message_info
        p = declare_parameters(self, PARAMS)
        bag_dir = p['bag'] or time.strftime('rosbag2_%Y_%m_%d-%H_%M_%S')
        self._wanted = {t for t in p['topics'] if t}
        try:
            self._writer = BagWriter(bag_dir, chunk_size=p['chunk_size'],
                                     split_size=p['split_size'],
                                     split_duration=int(p['split_duration'] * 1e9))
        except (BagError, OSError) as exc:
            raise StartupError(str(exc)) from None
        self._bag_dir = bag_dir
        self._tally = Tally()
        self._recording = {}            # absolute topic name -> _Recording
        self._refused = set()           # topics not recordable (several types, no definition)
        self._closed = False
        self._clock_topic = self.resolve_topic_name(contract.TOPIC_CLOCK)
        self._progress_topic = self.resolve_topic_name(contract.TOPIC_RECORDER_PROGRESS)
        self._progress = Progress(int(round(p['progress_period'] * 1e9)))
        self._progress_pub = self.create_publisher(
            ClockMsg, contract.TOPIC_RECORDER_PROGRESS, PIPELINE)
        self._drain = None
        self._drain_idle, self._drain_timeout = (p['drain_idle'],
                                                 max(p['drain_idle'], p['drain_timeout']))
        self._failure = None            # why writing failed (a full disk): the recorder stops
        self._stop_signal, self._stop_guard = None, None
        if handle_signals:
            self._install_stop_handlers()
        self.get_logger().info(f'recording into {os.path.abspath(bag_dir)}')
        if not message_info:
            self.get_logger().info(
                'taking messages without their MessageInfo: the tally counts no gaps in the '
                "publishers' sequence numbers, and a message's publish time is its receive time")
        if p['contract_topics']:
            for name, type_name in contract_topics.run_topics().items():
                resolved = self.resolve_topic_name(name)
                if self._is_wanted(resolved):
                    self._subscribe(resolved, type_name, contract_topics.initial_qos(name))
        self._discover()
        # Discovery runs on the wall clock: under use_sim_time
        # a ROS-time timer would wait for /clock.
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(p['discovery_period'], self._on_timer, clock=steady)
        if p['chunk_period'] > 0:
            self.create_timer(p['chunk_period'], self._flush_chunk, clock=steady)

    def _is_wanted(self, name):
        """Wanted and not our own progress topic: the bag holds the run, not the
        recorder's bookkeeping."""
        return (name not in self._refused and name != self._progress_topic
                and (not self._wanted or name in self._wanted))

    # --- stopping: take what is queued, then close -------------------------------------------
    def _install_stop_handlers(self):
        """SIGINT/SIGTERM start the drain instead of shutting the context down at once.

        rclpy's own handlers shut every context down inside the signal, after which
        nothing queued in the readers can be taken. Ours only note the request and wake
        the executor through a guard condition, whose callback starts the drain from
        inside the executor. (Python runs a handler when the main thread is back in
        Python code: at once while messages come, at the latest at the next discovery
        timer when the recorder is idle.)
        """
        uninstall_signal_handlers()
        self._stop_guard = self.create_guard_condition(self._start_drain)
        signal.signal(signal.SIGINT, self._on_signal)
        signal.signal(signal.SIGTERM, self._on_signal)

    def _on_signal(self, signum, _frame):
        if self._stop_signal is not None:       # a second signal: close now
            self.context.try_shutdown()
            return
        self.request_stop(signal.Signals(signum).name)

    def request_stop(self, reason: str):
        """Take what is queued, then close the bag and shut the context down, as on SIGINT.

        From the signal handler through the guard condition; without handle_signals, by the
        process that holds the node, between two spins of its executor, with the drain
        starting at once. `reason` is named in the log.
        """
        if self._stop_signal is None:
            self._stop_signal = reason
            if self._stop_guard is not None:
                self._stop_guard.trigger()
            else:
                self._start_drain()

    def _start_drain(self):
        if self._drain is not None:
            return
        self._drain = Drain(time.monotonic(), self._drain_idle, self._drain_timeout)
        self.get_logger().info(
            f'{self._stop_signal}: taking what is queued before closing the bag')
        self.create_timer(DRAIN_CHECK, self._check_drain,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _check_drain(self):
        now = time.monotonic()
        if self._drain.over(now):
            self.get_logger().info(self._drain.summary(now))
            self.context.try_shutdown()

    def _on_timer(self):
        if self._drain is not None or self._closed:
            return
        self._discover()
        self._save_tally()

    def _flush_chunk(self):
        """The chunk being built goes to disk: a killed recorder loses at most chunk_period."""
        if self._closed:
            return
        try:
            if self._writer.flush():
                self._save_tally()
        except BagError as exc:
            self._fail(exc)

    def _save_tally(self, closed=False):
        try:
            return self._tally.save(self._bag_dir, closed, self._writer.durable_counts())
        except OSError as exc:
            if closed:
                raise
            self.get_logger().warning(
                f'cannot refresh the tally in {self._bag_dir}: {exc.strerror}',
                throttle_duration_sec=10.0)
            return None

    def _fail(self, exc):
        """Writing failed (a full disk): stop recording; the node ends with an error."""
        if self._failure is None:
            self._failure = str(exc)
            self.get_logger().error(f'{exc}: the recorder stops')
        self.context.try_shutdown()

    def _discover(self):
        """Subscribe to new topics; re-subscribe where the publishers need another type or QoS."""
        for topic in published_topics(self, self._is_wanted):
            if len(topic.types) != 1:
                self._refuse(topic.name, f'has several types {list(topic.types)}')
                continue
            self._tally.publishers_seen(topic.name, topic.publishers)
            self._subscribe(topic.name, topic.types[0], topic.qos)

    def _subscribe(self, name, type_name, chosen):
        current = self._recording.get(name)
        if current is not None:
            if (current.type_name, current.qos) == (type_name, chosen):
                return
            if name in self._writer.topics and self._writer.topics[name].type != type_name:
                self._refuse(name, f'changed type to {type_name} after recording '
                                   f'{self._writer.topics[name].type}')
                return
            self.destroy_subscription(current.subscription)
        try:
            subscription = raw_subscription(self, name, type_name, chosen, QUEUE_DEPTH,
                                            partial(self._on_message, name) if self._message_info
                                            else partial(self._on_message_only, name))
        except TypeNotLoadable as exc:
            self._refuse(name, str(exc))
            return
        self._recording[name] = _Recording(subscription, type_name, chosen)
        self.get_logger().info(f'recording {name} [{type_name}] '
                               f'({chosen["reliability"]}, {chosen["durability"]})')

    def _refuse(self, name, why):
        self._refused.add(name)
        recording = self._recording.pop(name, None)
        if recording is not None:
            self.destroy_subscription(recording.subscription)
        self.get_logger().warning(f'not recording {name}: {why}')

    def _register(self, topic):
        """Add the topic to the bag at its first message,
        with the publishers' QoS and type hash."""
        endpoints = self.get_publishers_info_by_topic(topic)
        type_name = self._recording[topic].type_name
        hashes = [str(e.topic_type_hash) for e in endpoints if e.topic_type == type_name]
        self._writer.add_topic(topic, type_name, [offered(e) for e in endpoints],
                               hashes[0] if hashes else '')

    def _on_message_only(self, topic, data):
        self._on_message(topic, data, {})

    def _on_message(self, topic, data, info):
        log_time = self.get_clock().now().nanoseconds
        recording = self._recording.get(topic)
        if recording is None:           # refused while the message was on its way
            return
        sequence = info.get('publication_sequence_number')
        self._tally.received(topic, sequence, topic not in contract_topics.PER_NODE,
                             lambda: self.count_publishers(topic))
        if self._closed or self._failure is not None:
            return
        if topic not in self._writer.topics:
            try:
                self._register(topic)
            except (DefinitionError, ValueError) as exc:
                self._refuse(topic, str(exc))
                return
        try:
            if self._writer.write(topic, data, log_time, publish_time=info.get('source_timestamp'),
                                  sequence=sequence or 0):
                self._save_tally()          # a chunk went to disk: the tally says what is there
        except BagError as exc:
            self._fail(exc)
            return
        if self._drain is not None:
            self._drain.message(time.monotonic())
        if topic == self._clock_topic:
            self._report_progress(data)

    def _report_progress(self, data):
        stamp = deserialize_message(data, ClockMsg).clock
        if self._progress.due(stamp.sec * 1_000_000_000 + stamp.nanosec):
            self._progress_pub.publish(ClockMsg(clock=stamp))

    def close(self):
        """Called once by main_for after the spin ends (SIGINT, SIGTERM, shutdown)."""
        if self._closed:
            return
        self._closed = True
        lines = []
        try:
            metadata = self._writer.close()
        except BagError as exc:
            self._failure = self._failure or str(exc)
            metadata = None
        try:
            path = self._save_tally(closed=metadata is not None)
        except OSError as exc:
            path = f'not saved ({exc.strerror})'
        lines += list(self._tally.lines(self._writer.durable_counts()))
        if metadata is not None:
            lines.append(
                f'bag closed: {metadata["message_count"]} messages in {len(metadata["files"])} '
                f'file(s); tally in {path}')
        # The context is already shut down here, so rclpy's logger could not reach /rosout.
        for line in lines:
            print(f'[{self.get_name()}] {line}', file=sys.stderr, flush=True)
        if self._failure is not None:
            raise BagError(self._failure)


main = main_for(RecorderNode)

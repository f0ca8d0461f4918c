"""foxglove_bridge: the running graph as a live Foxglove view,
over the Foxglove WebSocket protocol.

The server is the one of the official Foxglove SDK (``foxglove-sdk``). Every
``discovery_period`` the node looks at the graph and advertises each topic with a
publisher as a channel (foxglove_channels.ChannelTable: ``cdr`` messages, a
``ros2msg`` schema with the definition text the recorder writes into bags), so a
topic that appears later is advertised too and one that goes is taken back. While
at least one client is subscribed to a channel the node reads its topic as raw
CDR bytes (emobot_bag.topics_node, as the recorder does) and passes each message
on unchanged, stamped with its receive time (wall clock); nothing is deserialised.

The server calls its listener (on_subscribe, on_unsubscribe) from a thread of
its own; the listener only queues the request and wakes the executor, which
creates and destroys the subscriptions. A client that disconnects is
unsubscribed by the server like one that asks to be; a subscription to an
unknown channel is answered by the server with an error status to that client.
"""
from functools import partial
import queue

import foxglove
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from emobot_common.ros.lean_node import LeanEntities
from emobot_common.ros.params import ParamSpec, declare_parameters
from emobot_common.ros.spin import StartupError, main_for

from emobot_bag.topics_node import TypeNotLoadable, published_topics, raw_subscription
from emobot_bringup.foxglove_channels import (
    DEFAULT_ADDRESS,
    DEFAULT_PORT,
    MESSAGE_ENCODING,
    SCHEMA_ENCODING,
    ChannelTable,
    Demand,
)

PARAMS = (
    ParamSpec('port', DEFAULT_PORT,
              'TCP port of the WebSocket server (0: any free port, named in the log)',
              min=0, max=65535, read_only=True),
    ParamSpec('address', DEFAULT_ADDRESS,
              "address the server listens on ('0.0.0.0': every interface)", read_only=True),
    ParamSpec('discovery_period', 0.5, 'wall seconds between looks for new topics',
              min=0.01, max=60.0),
    ParamSpec('queue_depth', 10, 'reader history per topic: a view that falls behind skips '
              'messages, it never holds up a publisher', min=1, max=10000, read_only=True),
)


class _Listener:
    """The server's callbacks (foxglove.websocket.ServerListener), called from its own thread."""

    def __init__(self, bridge):
        self._bridge = bridge

    def on_subscribe(self, client, channel):
        self._bridge.request(True, client.id, channel.id)

    def on_unsubscribe(self, client, channel):
        self._bridge.request(False, client.id, channel.id)


class FoxgloveBridge(LeanEntities, Node):
    def __init__(self, request_poll=None, **node_options):
        """request_poll: wall seconds between looks at the server's requests, instead of a guard
        condition that wakes the executor (for an executor without guard conditions, such as
        rclpy's EventsExecutor in emobot_bringup.compose)."""
        super().__init__('foxglove_bridge', **node_options)
        p = declare_parameters(self, PARAMS)
        self._depth = p['queue_depth']
        self._table = ChannelTable()
        self._demand = Demand()
        self._channels = {}             # topic -> foxglove.Channel
        self._topic_of = {}             # channel id -> topic
        self._qos = {}                  # topic -> the QoS its publishers call for (topics_node)
        self._readers = {}              # topic -> (subscription, QoS it was made with)
        self._requests = queue.SimpleQueue()  # (subscribe?, client id, channel id) from the server
        self._closing = False
        if request_poll is None:
            self._wake = self.create_guard_condition(self._apply_requests)
        else:
            self._wake = None
            self.create_timer(request_poll, self._apply_requests,
                              clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._view = foxglove.Context()
        try:
            self._server = foxglove.start_server(name='EMOBOT', host=p['address'], port=p['port'],
                                                 server_listener=_Listener(self),
                                                 context=self._view)
        except RuntimeError as exc:
            reason = str(exc).removeprefix('FoxgloveError: ')
            raise StartupError(f'cannot serve the Foxglove view on {p["address"]}:{p["port"]}: '
                               f'{reason}') from None
        self.get_logger().info(f'Foxglove view at ws://{p["address"]}:{self._server.port}')
        self._discover()
        self.create_timer(p['discovery_period'], self._discover,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))

    def request(self, subscribe, client, channel):
        """From the server's thread (_Listener): queue the request and wake the executor."""
        if self._closing:               # the server unsubscribes every client as it stops
            return
        self._requests.put((subscribe, client, channel))
        if self._wake is not None:
            self._wake.trigger()

    # --- in the executor -------------------------------------------------------------------
    def _apply_requests(self):
        while True:
            try:
                subscribe, client, channel_id = self._requests.get_nowait()
            except queue.Empty:
                return
            topic = self._topic_of.get(channel_id)
            if topic is None:           # the channel was taken back meanwhile
                continue
            if subscribe and self._demand.subscribe(client, topic):
                self._read(topic)
            elif not subscribe and self._demand.unsubscribe(client, topic):
                self._stop_reading(topic)

    def _discover(self):
        published = {}
        for topic in published_topics(self):
            published[topic.name] = topic.types
            self._qos[topic.name] = topic.qos
        changes = self._table.update(published)
        for topic in changes.removed:
            self._take_back(topic)
        for topic, why in changes.refused:
            self.get_logger().warning(f'not serving {topic}: {why}')
        for spec in changes.added:
            schema = foxglove.Schema(name=spec.type_name, encoding=SCHEMA_ENCODING,
                                     data=spec.schema.encode())
            channel = foxglove.Channel(spec.topic, schema=schema,
                                       message_encoding=MESSAGE_ENCODING, context=self._view)
            self._channels[spec.topic] = channel
            self._topic_of[channel.id()] = spec.topic
        for topic, (_, made_with) in list(self._readers.items()):
            if self._qos.get(topic, made_with) != made_with:       # e.g. a latched publisher came
                self._stop_reading(topic)
                self._read(topic)

    def _take_back(self, topic):
        channel = self._channels.pop(topic)
        self._topic_of.pop(channel.id(), None)
        self._demand.drop(topic)
        self._stop_reading(topic)
        self._qos.pop(topic, None)
        channel.close()

    def _read(self, topic):
        spec, chosen = self._table.channels[topic], self._qos[topic]
        try:
            subscription = raw_subscription(self, topic, spec.type_name, chosen, self._depth,
                                            partial(self._forward, self._channels[topic]))
        except TypeNotLoadable as exc:
            self.get_logger().warning(f'cannot read {topic}: {exc}', throttle_duration_sec=10.0)
            return
        self._readers[topic] = (subscription, chosen)

    def _stop_reading(self, topic):
        reader = self._readers.pop(topic, None)
        if reader is not None:
            self.destroy_subscription(reader[0])

    @staticmethod
    def _forward(channel, data):
        channel.log(data)

    def close(self):
        """Called once by main_for after the spin ends: the clients see the server go."""
        self._closing = True
        self._server.stop()


main = main_for(FoxgloveBridge)

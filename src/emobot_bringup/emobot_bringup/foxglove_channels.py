"""What the Foxglove bridge advertises, and which ROS topics it must read: the rules,
without rclpy.

Every topic of the graph with a publisher is a Foxglove channel of message
encoding ``cdr`` and schema encoding ``ros2msg``, the schema named like the ROS
type (``std_msgs/msg/String``) and holding the same definition text the recorder
writes into a bag's schemas (emobot_bag.msgdefs). A client's message data frame is
the CDR bytes DDS delivered, so Foxglove decodes them as it decodes a bag.

The bridge reads a topic only while a client is subscribed to its channel
(Demand): an idle view costs the graph nothing, and the per-value topics, which
are published only while someone reads them (docs/interfaces.md), stay silent.
"""
from dataclasses import dataclass, field
import errno
import socket

from emobot_bag import msgdefs

MESSAGE_ENCODING = 'cdr'
SCHEMA_ENCODING = msgdefs.ENCODING
DEFAULT_ADDRESS = '127.0.0.1'
DEFAULT_PORT = 8765
LAYOUT = 'foxglove_emobot.json'
"""The Foxglove layout shipped with the package (layouts/ in its source and share directories)."""


@dataclass(frozen=True)
class ChannelSpec:
    topic: str
    type_name: str       # pkg/msg/Type, also the schema's name
    schema: str          # the ros2msg definition text


@dataclass
class Changes:
    added: list = field(default_factory=list)    # ChannelSpec to advertise
    removed: list = field(default_factory=list)  # topics whose channel goes (gone, type changed)
    refused: list = field(default_factory=list)  # (topic, why): each told once


class ChannelTable:
    """The advertised channels, kept in step with the topics the graph publishes."""

    def __init__(self, definition=msgdefs.full_definition):
        self.channels = {}          # topic -> ChannelSpec
        self._definition = definition
        self._refused = {}          # topic -> the types it was refused with

    def update(self, published: dict) -> Changes:
        """`published`: {topic: (type, ...)} of every topic with a publisher now."""
        changes = Changes()
        for topic in sorted(set(self.channels) - set(published)):
            changes.removed.append(topic)
            del self.channels[topic]
        for topic, types in sorted(published.items()):
            types = tuple(types)
            current = self.channels.get(topic)
            if current is not None and (current.type_name,) == types:
                continue
            if current is not None:
                changes.removed.append(topic)
                del self.channels[topic]
            if self._refused.get(topic) == types:
                continue
            schema, why = self._schema(types)
            if why is not None:
                self._refused[topic] = types
                changes.refused.append((topic, why))
                continue
            self._refused.pop(topic, None)
            spec = ChannelSpec(topic, types[0], schema)
            self.channels[topic] = spec
            changes.added.append(spec)
        return changes

    def _schema(self, types):
        """(the single type's definition text, None), or (None, why the topic cannot be served)."""
        if len(types) != 1:
            return None, f'has several types {list(types)}'
        try:
            return self._definition(types[0]), None
        except msgdefs.DefinitionError as exc:
            return None, str(exc)


class Demand:
    """Which clients are subscribed to which topic's channel."""

    def __init__(self):
        self._clients = {}          # topic -> {client id}

    def subscribe(self, client: int, topic: str) -> bool:
        """True when this is the first client on the topic: the bridge starts reading it."""
        clients = self._clients.setdefault(topic, set())
        first = not clients
        clients.add(client)
        return first

    def unsubscribe(self, client: int, topic: str) -> bool:
        """True when the last client left the topic: the bridge stops reading it."""
        clients = self._clients.get(topic)
        if not clients or client not in clients:
            return False
        clients.discard(client)
        if clients:
            return False
        del self._clients[topic]
        return True

    def drop(self, topic: str) -> None:
        """The topic's channel went away: the server has unsubscribed its clients."""
        self._clients.pop(topic, None)

    def wanted(self, topic: str) -> bool:
        return bool(self._clients.get(topic))


def port_in_use(address: str, port: int) -> bool:
    """True when a TCP server cannot listen on (address, port) because another socket holds it.

    Binds with SO_REUSEADDR as the bridge's server does, so a port left in TIME_WAIT
    by a run that just ended does not count as taken. Any other failure (an address
    not of this machine, a port that needs privileges) raises OSError.
    """
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind((address, port))
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                return True
            raise
    return False


def port_problem(address: str, port: int):
    """None when the view can listen on the port, else the one line the runner tells
    (the run goes on)."""
    try:
        if not port_in_use(address, port):
            return None
        why = 'is in use by another program'
    except OSError as exc:
        why = f'cannot be listened on ({exc.strerror})'
    return (f'Foxglove view off: port {port} on {address} {why} (--foxglove-port N takes another, '
            f'--no-foxglove turns the view off); the run goes on without it')

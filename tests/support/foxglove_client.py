"""A Foxglove WebSocket protocol client for the tests.

The Foxglove SDK's server speaks the protocol under the subprotocol name
foxglove.sdk.v1 (the same messages as the older name foxglove.websocket.v1, which
it refuses). The client speaks it as the Foxglove app does: JSON text frames for serverInfo,
advertise, unadvertise, status, subscribe and unsubscribe; binary frames for
message data (opcode 1, uint32 subscription id, uint64 log time in ns, little
endian, then the payload).
"""
import json
import socket
import struct
import time

from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

SUBPROTOCOL = 'foxglove.sdk.v1'
MESSAGE_DATA = 0x01


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(('127.0.0.1', 0))
        return probe.getsockname()[1]


class FoxgloveClient:
    def __init__(self, port: int, timeout: float = 60.0):
        deadline = time.monotonic() + timeout
        while True:
            try:
                self.ws = connect(f'ws://127.0.0.1:{port}', subprotocols=[SUBPROTOCOL],
                                  open_timeout=5, legacy=True, max_size=None)
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.2)
        self.subprotocol = self.ws.subprotocol
        self.server_info = None
        self.channels = {}          # topic -> advertised channel (dict)
        self.statuses = []
        self.data = {}              # subscription id -> [(log time, payload)]
        self._next_id = 1

    def _receive(self, timeout):
        frame = self.ws.recv(timeout=timeout)
        if isinstance(frame, bytes):
            if frame[0] == MESSAGE_DATA:
                subscription, log_time = struct.unpack_from('<IQ', frame, 1)
                self.data.setdefault(subscription, []).append((log_time, frame[13:]))
            return
        message = json.loads(frame)
        op = message['op']
        if op == 'serverInfo':
            self.server_info = message
        elif op == 'advertise':
            for channel in message['channels']:
                self.channels[channel['topic']] = channel
        elif op == 'unadvertise':
            gone = set(message['channelIds'])
            self.channels = {t: c for t, c in self.channels.items() if c['id'] not in gone}
        elif op == 'status':
            self.statuses.append(message)

    def wait_for(self, condition, timeout: float) -> bool:
        """Take frames until condition() holds (True) or timeout wall seconds passed (False)."""
        deadline = time.monotonic() + timeout
        while not condition():
            left = deadline - time.monotonic()
            if left <= 0:
                return False
            try:
                self._receive(min(left, 0.5))
            except TimeoutError:
                continue
        return True

    def send(self, message: dict) -> None:
        self.ws.send(json.dumps(message))

    def subscribe(self, topic: str, channel_id=None) -> int:
        subscription = self._next_id
        self._next_id += 1
        channel = self.channels[topic]['id'] if channel_id is None else channel_id
        self.send(
            {'op': 'subscribe', 'subscriptions': [{'id': subscription, 'channelId': channel}]})
        return subscription

    def unsubscribe(self, subscription: int) -> None:
        self.send({'op': 'unsubscribe', 'subscriptionIds': [subscription]})

    def close(self) -> None:
        try:
            self.ws.close()
        except ConnectionClosed:
            pass

    def drop(self) -> None:
        """Go away without a closing handshake, as a killed app does."""
        self.ws.socket.shutdown(socket.SHUT_RDWR)
        self.ws.socket.close()

"""Watching a run live: the Foxglove view and the status line of `scripts/emobot run`, against the
real graph over real DDS, with a client that speaks the Foxglove WebSocket protocol."""
import fcntl
import json
import os
import pty
import re
import signal
import socket
import struct
import subprocess
import termios
import time

import pytest
import rclpy
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from std_msgs.msg import Float32, String
from visualization_msgs.msg import Marker, MarkerArray
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from emobot_common import contract
from emobot_interfaces.msg import InternalValues

from emobot_bag import msgdefs
from support.foxglove_client import SUBPROTOCOL, FoxgloveClient, free_port
from support.processes import leftovers
from support.terminal import Terminal

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EMOBOT = os.path.join(ROOT, 'scripts', 'emobot')
WAIT = 120.0
"""Wall seconds a step may take on a loaded machine (a bound, not a speed)."""
CLEAR = '\033[K'
STATUS = re.compile(
    r'^t (?P<t>[\d.]+) s  x(?P<speed>[\d.]+|-)  (?P<behaviour>\w+)  box (?P<box>(?:\w\w:\w+ ?)+)  '
    r'(?P<values>(?:\w\w [+-]\d\.\d\d ?){8})(?:  bag (?P<bag>[\d.]+) (?P<unit>[kMG]?B))?$')


def start_run(env, run_dir, *args):
    argv = [EMOBOT, 'run', '--run-dir', str(run_dir), '--domain-id', env['ROS_DOMAIN_ID'], *args]
    return subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def frames(client, subscription, count):
    assert client.wait_for(lambda: len(client.data.get(subscription, [])) >= count, WAIT), \
        f'fewer than {count} messages on subscription {subscription}; statuses: {client.statuses}'
    return [payload for _, payload in client.data[subscription]]


def test_a_client_sees_every_topic_and_gets_the_messages_as_cdr_while_the_graph_runs(
        ros_env, tmp_path):
    run_dir, port = tmp_path / 'run', free_port()
    run = start_run(ros_env, run_dir, '--speed', '1', '--no-record', '--foxglove-port', str(port))
    late = None
    try:
        client = FoxgloveClient(port, timeout=WAIT)
        assert client.subprotocol == SUBPROTOCOL
        # the protocol's older name: the SDK's server refuses it
        with pytest.raises(InvalidStatus):
            connect(f'ws://127.0.0.1:{port}', subprotocols=['foxglove.websocket.v1'],
                    legacy=True).close()
        wanted = {'/' + t for t in (contract.TOPIC_IVS_STATE, contract.TOPIC_SELECTION,
                                    contract.TOPIC_MARKERS, contract.TOPIC_SENSOR_FRAME,
                                    contract.ivs_topic('hunger'))} | {'/clock'}
        assert client.wait_for(lambda: wanted <= set(client.channels),
                               WAIT), sorted(client.channels)
        for topic, channel in client.channels.items():
            assert (channel['encoding'], channel['schemaEncoding']) == ('cdr', 'ros2msg'), topic
        state = client.channels['/ivs/state']
        assert state['schemaName'] == 'emobot_interfaces/msg/InternalValues'
        assert state['schema'] == msgdefs.full_definition('emobot_interfaces/msg/InternalValues')

        values = client.subscribe('/ivs/state')
        markers = client.subscribe('/arena/markers')         # latched: the scene comes at once
        hunger = client.subscribe('/ivs/hunger')             # published only while read
        for payload in frames(client, values, 5):
            msg = deserialize_message(payload, InternalValues)
            assert list(msg.names) == list(contract.INTERNAL_VALUES)
            assert all(-1.0 <= v <= 1.0 for v in msg.values)
        scene = deserialize_message(frames(client, markers, 1)[0], MarkerArray)
        assert scene.markers[0].action == Marker.DELETEALL and len(scene.markers) > 5
        assert all(-1.0 <= deserialize_message(p, Float32).data <= 1.0
                   for p in frames(client, hunger, 3))

        # Bad input: subscribing to a channel that does not exist, an unsubscribe nobody asked for.
        client.subscribe('/ivs/state', channel_id=999999)
        client.unsubscribe(424242)
        assert client.wait_for(lambda: client.statuses, WAIT)
        assert 'Unknown channel' in client.statuses[0]['message']
        before = len(client.data[values])
        frames(client, values, before + 3)

        # A topic that appears later is advertised too.
        context = rclpy.Context()
        rclpy.init(context=context, domain_id=int(ros_env['ROS_DOMAIN_ID']))
        late = Node('emobot_test_late_publisher', context=context)
        publisher = late.create_publisher(String, 'late/topic', 10)
        assert client.wait_for(lambda: '/late/topic' in client.channels,
                               WAIT), sorted(client.channels)
        assert client.channels['/late/topic']['schemaName'] == 'std_msgs/msg/String'
        text = client.subscribe('/late/topic')

        def published_and_received():
            publisher.publish(String(data='hello'))
            return client.wait_for(lambda: client.data.get(text), 0.2)
        assert any(published_and_received() for _ in range(int(WAIT / 0.2)))
        assert deserialize_message(client.data[text][0][1], String).data == 'hello'

        # A client that goes away mid-stream: the next one is served as the first was.
        client.drop()
        again = FoxgloveClient(port, timeout=WAIT)
        assert again.wait_for(lambda: '/ivs/state' in again.channels, WAIT)
        frames(again, again.subscribe('/ivs/state'), 3)
        assert run.poll() is None
        run.send_signal(signal.SIGINT)          # Ctrl-C while a client is connected and served
        out, err = run.communicate(timeout=WAIT)
        again.close()
    finally:
        if late is not None:
            late.destroy_node()
            rclpy.shutdown(context=context)
        if run.poll() is None:
            run.kill()
            run.communicate()
    assert run.returncode == 0, err
    assert 'Traceback' not in err
    summary = json.loads((run_dir / 'run.json').read_text())
    assert summary['ended_by'] == 'SIGINT'
    assert summary['nodes']['foxglove_bridge']['exit_code'] == 0, summary
    assert 'Traceback' not in (run_dir / 'logs' / 'foxglove_bridge.log').read_text()
    assert leftovers(run_dir) == []


def test_a_busy_port_is_told_in_one_line_and_the_run_goes_on_with_its_status_lines(
        ros_env, tmp_path):
    run_dir, bag = tmp_path / 'run', tmp_path / 'bag'
    with socket.socket() as holder:
        holder.bind(('127.0.0.1', 0))
        holder.listen()
        port = holder.getsockname()[1]
        run = start_run(ros_env, run_dir, '--speed', '1', '--duration', '12', '--bag', str(bag),
                        '--foxglove-port', str(port))
        out, err = run.communicate(timeout=4 * WAIT)
    assert run.returncode == 0, err
    told = [line for line in err.splitlines() if 'Foxglove view off' in line]
    assert len(told) == 1 and f'port {port} ' in told[0] and 'in use' in told[0], err
    summary = json.loads((run_dir / 'run.json').read_text())
    assert summary['ended_by'] == 'duration' and 'foxglove_bridge' not in summary['nodes']
    assert summary['failed'] == []

    # stdout is a pipe: full lines every few seconds, and the last state at the end.
    lines = out.splitlines()
    assert len(lines) >= 2 and '\r' not in out and '\033' not in out, out
    for line in lines:
        match = STATUS.match(line)
        assert match, line
        assert 0 < float(match['t']) <= 12.0 + 1e-6
        assert match['behaviour'] in contract.CANONICAL_BEHAVIOURS
        assert ([pair.split(':')[0] for pair in match['box'].split()]
                == [d[:2] for d in contract.DRIVES])
        values = match['values'].split()
        assert values[0::2] == [name[:2] for name in contract.INTERNAL_VALUES]
        assert all(-1.0 <= float(v) <= 1.0 for v in values[1::2])
        assert match['bag'] is not None
    times = [float(STATUS.match(line)['t']) for line in lines]
    assert times == sorted(times) and times[-1] >= 6.0  # the last line is from the end of the run
    assert float(STATUS.match(lines[-1])['speed']) > 0
    assert leftovers(run_dir) == []


def test_on_a_terminal_the_line_is_redrawn_in_place_and_ctrl_c_ends_it_cleanly(ros_env, tmp_path):
    run_dir = tmp_path / 'run'
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack('HHHH', 24, 100, 0, 0))        # 100 columns
    argv = [EMOBOT, 'run', '--run-dir', str(run_dir), '--domain-id', ros_env['ROS_DOMAIN_ID'],
            '--speed', '1', '--no-record', '--foxglove-port', str(free_port())]
    run = subprocess.Popen(argv, env=ros_env, stdin=slave, stdout=slave, stderr=slave,
                           start_new_session=True)
    os.close(slave)
    terminal = Terminal(master)
    try:
        deadline = time.monotonic() + WAIT
        while (terminal.read().count(CLEAR) < 3 and time.monotonic() < deadline
               and run.poll() is None):
            time.sleep(0.2)
        os.killpg(run.pid, signal.SIGINT)          # Ctrl-C: the terminal's foreground group
        run.wait(timeout=WAIT)
        text = terminal.read()
    finally:
        if run.poll() is None:
            run.kill()
            run.wait()
        os.close(master)
    assert run.returncode == 0, text
    drawn = [part.split(CLEAR)[0] for part in text.split('\r') if CLEAR in part]
    assert len(drawn) >= 3, text
    assert all(STATUS.match(line) or len(line) == 99 for line in drawn), drawn  # cut to the width
    # after the line, not on it
    assert '\nemobot run: stopping (SIGINT)' in text.replace('\r\n', '\n')
    assert 'Traceback' not in text
    summary = json.loads((run_dir / 'run.json').read_text())
    assert all(node['exit_code'] == 0 for node in summary['nodes'].values()), summary
    assert leftovers(run_dir) == []

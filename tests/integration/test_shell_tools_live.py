"""`scripts/emobot topic|param|service` on a live run, as a user types them in a second terminal.

One real-time run of the whole graph (no recorder, no view) with a checkpoint
path for the selector; the tools join it through its live record (no domain
given) or by --domain-id, and list, echo, measure, publish, move the wall and
save the matrix.
"""
import json
import os
import signal
import subprocess
import time

import pytest

from support.contract_topics import run_topics
from support.probe import TopicProbe

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EMOBOT = os.path.join(ROOT, 'scripts', 'emobot')
TIMEOUT = 180.0         # wall s, only against hangs


def tool(env, *args, timeout=TIMEOUT):
    return subprocess.run([EMOBOT, *args], env=env, capture_output=True, text=True,
                          timeout=timeout)


@pytest.fixture
def live_run(ros_env, tmp_path):
    """(a domain-less second terminal's env, domain id, checkpoint path) of a running graph."""
    ros_env = dict(ros_env, EMOBOT_LIVE_DIR=str(tmp_path / 'live'))
    checkpoint = tmp_path / 'selector_state.json'
    params = tmp_path / 'params.yaml'
    params.write_text(f'selector:\n  ros__parameters:\n    checkpoint_path: {checkpoint}\n')
    run = subprocess.Popen([EMOBOT, 'run', '--no-record', '--no-foxglove', '--no-status',
                            '--run-dir', str(tmp_path / 'run'),
                            '--domain-id', ros_env['ROS_DOMAIN_ID'],
                            '--params-file', str(params)],
                           env=ros_env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                           text=True)
    probe = TopicProbe(int(ros_env['ROS_DOMAIN_ID']),
                       {'ivs/state': run_topics('sim')['ivs/state']})
    try:
        assert probe.spin_until(lambda: probe.counts['ivs/state'] > 0 or run.poll() is not None,
                                timeout=TIMEOUT)
        assert run.poll() is None, run.stderr.read()
        terminal = {key: value for key, value in ros_env.items() if key != 'ROS_DOMAIN_ID'}
        yield terminal, ros_env['ROS_DOMAIN_ID'], checkpoint
    finally:
        probe.close()
        run.send_signal(signal.SIGINT)
        run.communicate(timeout=TIMEOUT)


def test_the_shell_tools_watch_and_steer_a_live_run(live_run):
    env, domain, checkpoint = live_run

    # topic list: the graph's topics, with types; the tool says which run it joined.
    for _ in range(10):  # discovery on a loaded machine: list again until the graph is seen
        listing = tool(env, 'topic', 'list', '-t', '--spin-time', '3')
        assert listing.returncode == 0, listing.stderr
        if '/ivs/state [emobot_interfaces/msg/InternalValues]' in listing.stdout.splitlines():
            break
    assert ('/ivs/state [emobot_interfaces/msg/InternalValues]'
            in listing.stdout.splitlines()), listing.stdout
    assert f'(ROS_DOMAIN_ID={domain})' in listing.stderr and 'joined the run' in listing.stderr

    # topic echo --once, whole and one field.
    echo = tool(env, 'topic', 'echo', 'ivs/state', '--once')
    assert echo.returncode == 0, echo.stderr
    assert echo.stdout.startswith('header:\n  stamp:\n') and echo.stdout.endswith('---\n')
    assert '\nnames:\n- fatigue\n- hunger\n' in echo.stdout
    field = tool(env, 'topic', 'echo', '--domain-id', domain, 'ivs/state', '--once', '--field',
                 'names.3')
    assert field.returncode == 0, field.stderr
    assert field.stdout == 'curiosity\n---\n'
    assert '--domain-id' in field.stderr

    # topic hz over a window of the per-tick sensor frame.
    hz = tool(env, 'topic', 'hz', 'sensors/frame', '--duration', '3')
    assert hz.returncode == 0, hz.stderr
    rates = [float(line.split(':')[1]) for line in hz.stdout.splitlines()
             if line.startswith('average rate:')]
    assert rates and all(rate > 0 for rate in rates), hz.stdout

    # topic pub --once, heard by a topic echo started before it.
    listener = subprocess.Popen(
        [EMOBOT, 'topic', 'echo', 'shell_test', 'std_msgs/msg/Float32', '--once'], env=env,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # the listener is a process of its own: on a loaded machine it may take longer than the
        # default 10 s to start and be matched, and a message published before that is lost
        pub = tool(env, 'topic', 'pub', 'shell_test', 'std_msgs/msg/Float32', '{data: 2.5}',
                   '--once', '--wait-matching-subscriptions', '1', '--max-wait-time-secs', '150')
        assert pub.returncode == 0, pub.stderr
        assert 'publishing #1: std_msgs.msg.Float32(data=2.5)' in pub.stdout
        out, err = listener.communicate(timeout=TIMEOUT)
    finally:
        if listener.poll() is None:
            listener.kill()
            listener.communicate()
    assert listener.returncode == 0, err
    assert out == 'data: 2.5\n---\n'

    # param get/set: move the wooden wall; a read-only parameter is refused with the node's reason.
    before = tool(env, 'param', 'get', 'sim', 'walls.wooden_wall.offset')
    assert before.stdout == 'Double array value is: [0.0, 0.0, 0.0]\n', before.stderr
    moved = tool(env, 'param', 'set', '/sim', 'walls.wooden_wall.offset', '[0.0, -0.4, 0]')
    assert moved.returncode == 0 and moved.stdout == 'Set parameter successful\n', moved.stderr
    after = tool(env, 'param', 'get', 'sim', 'walls.wooden_wall.offset')
    assert after.stdout == 'Double array value is: [0.0, -0.4, 0.0]\n', after.stderr
    refused = tool(env, 'param', 'set', 'sim', 'seed', '3')
    assert refused.returncode == 1 and 'read-only' in refused.stderr
    listing = tool(env, 'param', 'list', 'selector')
    assert (listing.returncode == 0
            and '  checkpoint_path' in listing.stdout.splitlines()), listing.stderr
    missing = tool(env, 'param', 'get', 'no_such_node', 'x', '--timeout', '1')
    assert missing.returncode == 1 and 'no service /no_such_node/get_parameters' in missing.stderr

    # service call: the selector saves its matrix (the type found from the graph, and given).
    assert not checkpoint.exists()
    saved = tool(env, 'service', 'call', '/selector/save')
    assert saved.returncode == 0, saved.stderr
    assert f'response:\nsuccess: true\nmessage: saved to {checkpoint}' in saved.stdout
    assert json.loads(checkpoint.read_text())
    stamp = checkpoint.stat().st_mtime_ns
    time.sleep(0.01)
    again = tool(env, 'service', 'call', 'selector/save', 'std_srvs/srv/Trigger')
    assert again.returncode == 0 and 'success: true' in again.stdout, again.stderr
    assert checkpoint.stat().st_mtime_ns != stamp

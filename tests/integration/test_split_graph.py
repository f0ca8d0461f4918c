"""The graph split across two "machines": `run --nodes` in two netns joined by a veth pair.

The robot's side (sim, virtual_sensors, ivs) runs in one namespace, the
controller's side (selector, behaviours, recorder) in the other, each a
`scripts/emobot run` with the same options, `--discovery subnet` and one
--domain-id, in lockstep. Each namespace has only its loopback and its end of
the veth pair (10.200.N.1/24 and .2/24), with a route for multicast (DDS
discovery) over it; Fast DDS is held to UDP (FASTDDS_BUILTIN_TRANSPORTS=UDPv4)
so that no message takes the shared memory the two namespaces of one host
share. The loop closes when the simulator in the first reaches its end time,
which in lockstep it does only tick by tick on the cmd_vel of the behaviours in
the second, and the recorder in the second has the ivs/state of the first and
the selections the selector made from them.

Needs root (network namespaces); skipped otherwise, with the reason.
"""
import json
import os
import re
import shutil
import signal
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                'bag'))
import harness  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EMOBOT = os.path.join(ROOT, 'scripts', 'emobot')
TIMEOUT = 300.0         # wall s, only against hangs
DURATION = 20.0         # simulated s
ROBOT = 'sim,virtual_sensors,ivs'
CONTROLLER = 'selector,behaviours,recorder'


def ip(*args, check=True):
    return subprocess.run(['ip', *args], capture_output=True, text=True, check=check, timeout=30)


@pytest.fixture
def namespaces():
    """Two network namespaces joined by a veth pair: [(name, address), (name, address)]."""
    if os.geteuid() != 0 or shutil.which('ip') is None:
        pytest.skip('network namespaces need root and iproute2 (ip)')
    tag = os.getpid() % 100000
    subnet = 10 + os.getpid() % 240
    pair = [(f'emb{tag}r', f'10.200.{subnet}.1'), (f'emb{tag}c', f'10.200.{subnet}.2')]
    made = []
    try:
        for name, _ in pair:
            created = ip('netns', 'add', name, check=False)
            if created.returncode != 0:
                pytest.skip(f'cannot create a network namespace: {created.stderr.strip()}')
            made.append(name)
        (robot, _), (controller, _) = pair
        ip('link', 'add', 'veth0', 'netns', robot, 'type', 'veth', 'peer', 'name', 'veth1',
           'netns', controller)
        for (name, address), device in zip(pair, ('veth0', 'veth1')):
            ip('-n', name, 'link', 'set', 'lo', 'up')
            ip('-n', name, 'addr', 'add', f'{address}/24', 'dev', device)
            ip('-n', name, 'link', 'set', device, 'up')
            ip('-n', name, 'route', 'add', '224.0.0.0/4', 'dev', device)
        yield pair
    finally:
        for name in made:
            ip('netns', 'del', name, check=False)


def received_packets(namespace, device):
    stats = json.loads(ip('-n', namespace, '-s', '-j', 'link', 'show', device).stdout)[0]
    return stats['stats64']['rx']['packets']


def start(namespace, env, run_dir, nodes, domain, bag):
    argv = ['ip', 'netns', 'exec', namespace, EMOBOT, 'run', '--nodes', nodes,
            '--domain-id', domain, '--discovery', 'subnet', '--speed', 'max',
            '--duration', f'{DURATION:g}', '--bag', str(bag), '--run-dir', str(run_dir),
            '--no-foxglove', '--no-status']
    return subprocess.Popen(argv, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True)


def test_the_loop_closes_across_two_network_namespaces(namespaces, ros_env, tmp_path):
    (robot_ns, _), (controller_ns, _) = namespaces
    env = dict(ros_env, FASTDDS_BUILTIN_TRANSPORTS='UDPv4', EMOBOT_LIVE_DIR=str(tmp_path / 'live'))
    domain, bag = ros_env['ROS_DOMAIN_ID'], tmp_path / 'bag'
    controller = start(controller_ns, env, tmp_path / 'controller', CONTROLLER, domain, bag)
    robot = start(robot_ns, env, tmp_path / 'robot', ROBOT, domain, bag)
    try:
        _, robot_err = robot.communicate(timeout=TIMEOUT)
        controller.send_signal(signal.SIGINT)      # the controller's side has no end of its own
        _, controller_err = controller.communicate(timeout=TIMEOUT)
    finally:
        for run in (robot, controller):
            if run.poll() is None:
                run.kill()
                run.communicate()
    assert robot.returncode == 0, robot_err
    assert controller.returncode == 0, controller_err
    assert ('a part of the graph: sim, virtual_sensors, ivs; the others '
            '(recorder, behaviours, selector)' in robot_err)
    robot_run = json.loads((tmp_path / 'robot' / 'run.json').read_text())
    assert robot_run['ended_by'] == 'duration' and set(robot_run['nodes']) == set(ROBOT.split(','))
    controller_run = json.loads((tmp_path / 'controller' / 'run.json').read_text())
    assert set(controller_run['nodes']) == set(CONTROLLER.split(','))
    # Each part heard the other's announcement across the pair, and they agreed.
    for run, other in ((robot_run, CONTROLLER), (controller_run, ROBOT)):
        assert run['parts']['disagreements'] == []
        assert [sorted(nodes) for nodes in run['parts']['others'].values()] == [
            sorted(other.split(','))]
    # Lockstep: every tick up to the end time was answered from the other namespace.
    ticks = int(re.search(r'reached after (\d+) ticks',
                          (tmp_path / 'robot' / 'logs' / 'sim.log').read_text())[1])
    assert ticks >= round(DURATION / 0.05)
    # ... over the veth pair: far more packets than discovery alone sends, a tick's worth each way
    # at least.
    assert received_packets(controller_ns, 'veth1') > ticks
    assert received_packets(robot_ns, 'veth0') > ticks
    counts = {t['topic_metadata']['name']: t['message_count']
              for t in harness.metadata(str(bag))['topics_with_message_count']}
    assert counts.get('/ivs/state', 0) > 0, counts            # produced in the robot's namespace
    assert counts.get('/selection', 0) > 0, counts            # made from them in the controller's
    assert counts.get('/cmd_vel', 0) >= ticks, counts


def test_parts_that_do_not_make_one_graph_both_stop_and_say_why(ros_env, tmp_path):
    """On this host: the controller's part was given another seed and also starts ivs."""
    def start_part(name, nodes, seed):
        argv = [EMOBOT, 'run', '--nodes', nodes, '--domain-id', ros_env['ROS_DOMAIN_ID'],
                '--speed', 'max', '--duration', '60', '--seed', str(seed), '--no-record',
                '--run-dir', str(tmp_path / name), '--no-foxglove', '--no-status']
        return subprocess.Popen(argv, env=dict(ros_env, EMOBOT_LIVE_DIR=str(tmp_path / 'live')),
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)

    runs = [start_part('robot', ROBOT, 0), start_part('controller', 'ivs,selector,behaviours', 1)]
    try:
        errors = [run.communicate(timeout=120)[1] for run in runs]
    finally:
        for run in runs:
            if run.poll() is None:
                run.kill()
                run.communicate()
    assert [run.returncode for run in runs] == [1, 1], errors
    for err, seeds in zip(errors, ('seed: 0 here, 1 there', 'seed: 1 here, 0 there')):
        assert 'the parts of the graph do not make one graph' in err, err
        assert 'both start ivs' in err and seeds in err, err
    summary = json.loads((tmp_path / 'robot' / 'run.json').read_text())
    assert summary['ended_by'] == 'parts disagree'
    assert 'seed: 0 here, 1 there' in ' '.join(summary['parts']['disagreements'])
    # Every node stopped when told: at exit code 0, or by the SIGINT itself when it came while
    # the node was still importing (the disagreement can be found that early); none was killed.
    assert all(not node['killed'] and node['exit_code'] in (0, -signal.SIGINT)
               for node in summary['nodes'].values()), summary['nodes']

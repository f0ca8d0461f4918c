"""`scripts/emobot run --compose`: the graph as nodes of one process, against the separate ones."""
import json
import os
import re
import signal
import subprocess
import sys
import time

from rclpy.serialization import deserialize_message

from emobot_common import contract
from emobot_interfaces.msg import InternalValues

from support.contract_topics import run_topics
from support.foxglove_client import FoxgloveClient, free_port
from support.probe import TopicProbe
from support.processes import leftovers

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                'bag'))
import harness  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EMOBOT = os.path.join(ROOT, 'scripts', 'emobot')
DURATION = 20.0
PERIOD = 0.05
PIPELINE_TOPICS = ['/' + contract.ir_topic(i) for i in range(contract.NUM_IR)] + [
    '/odom', '/ground_truth/odom', '/light/right', '/light/ceiling', '/contacts', '/sensors/frame',
    '/virtual/state', '/ivs/state', '/selection', '/cmd_vel']
ONLY_COMPOSED_SEES = {'/parameter_events'}
"""In one process the recorder is built before the other nodes and hears them declare their
parameters; a recorder process of its own starts reading after they have."""


def start_run(env, run_dir, *args, domain=True):
    argv = [EMOBOT, 'run', '--run-dir', str(run_dir), *args]
    if domain:
        argv += ['--domain-id', env['ROS_DOMAIN_ID']]
    return subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def stamp(msg) -> int:
    return round((msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9) / PERIOD)


def check_bag(bag, ticks):
    """Closed, all received written, every tick on each topic from its first recorded tick on."""
    tally = harness.read_tally(bag)
    meta = harness.metadata(bag)
    assert tally['closed']
    assert tally['totals']['received'] == tally['totals']['written'] == meta['message_count']
    by_topic, counts = harness.read_with_rosbags(bag)
    for topic in PIPELINE_TOPICS:
        recorded = {stamp(m) for m in by_topic[topic]}
        assert recorded == set(range(min(recorded), ticks)), topic
    return by_topic, counts


def test_a_composed_lockstep_run_records_what_the_separate_processes_do(ros_env, tmp_path):
    """Same topics, every tick of each and (lockstep is deterministic for a seed) the same path."""
    composed_dir, separate_dir = tmp_path / 'composed', tmp_path / 'separate'
    common = ('--speed', 'max', '--duration', f'{DURATION:g}', '--seed', '3', '--no-status')
    composed = start_run(ros_env, composed_dir, '--compose',
                         '--bag', str(tmp_path / 'composed_bag'),
                         '--foxglove-port', str(free_port()), *common)
    separate = start_run(ros_env, separate_dir, '--bag', str(tmp_path / 'separate_bag'),
                         '--no-foxglove', *common, domain=False)
    _, composed_err = composed.communicate(timeout=600)
    _, separate_err = separate.communicate(timeout=600)
    assert composed.returncode == 0, composed_err
    assert separate.returncode == 0, separate_err

    summary = json.loads((composed_dir / 'run.json').read_text())
    assert summary['ended_by'] == 'duration'
    assert summary['nodes'].keys() == {'compose'}
    assert (summary['nodes']['compose']['exit_code'] == 0
            and not summary['nodes']['compose']['killed'])
    log = (composed_dir / 'logs' / 'compose.log').read_text()
    assert ('[compose] recorder, behaviours, selector, ivs, virtual_sensors, sim, foxglove_bridge '
            'in one process on a EventsExecutor') in log
    # said in the log, since the tally cannot count gaps
    assert 'taking messages without their MessageInfo' in log
    ticks = int(re.search(r'reached after (\d+) ticks', log).group(1))
    separate_ticks = int(re.search(r'reached after (\d+) ticks',
                                   (separate_dir / 'logs' / 'sim.log').read_text()).group(1))
    assert ticks == separate_ticks == round(DURATION / PERIOD) + 1

    composed_topics, composed_counts = check_bag(str(tmp_path / 'composed_bag'), ticks)
    separate_topics, _ = check_bag(str(tmp_path / 'separate_bag'), ticks)
    contract_topics = {name if name.startswith('/') else '/' + name for name in run_topics('sim')}
    assert contract_topics <= {topic for topic, count in composed_counts.items() if count > 0}
    assert set(composed_topics) ^ set(separate_topics) <= ONLY_COMPOSED_SEES

    def path(by_topic):
        return {stamp(m): (m.pose.pose.position.x, m.pose.pose.position.y,
                           m.pose.pose.orientation.z)
                for m in by_topic['/ground_truth/odom']}

    composed_path, separate_path = path(composed_topics), path(separate_topics)
    both = composed_path.keys() & separate_path.keys()
    assert len(both) > ticks // 2
    assert {t: composed_path[t] for t in both} == {t: separate_path[t] for t in both}
    assert leftovers(composed_dir) == [] and leftovers(separate_dir) == []


def test_ctrl_c_stops_a_composed_run_cleanly_and_closes_its_bag(ros_env, tmp_path):
    """With a Foxglove client served from the same process (its requests are polled, not woken)."""
    run_dir, bag, port = tmp_path / 'run', tmp_path / 'bag', free_port()
    run = start_run(ros_env, run_dir, '--compose', '--speed', '1', '--bag', str(bag),
                    '--foxglove-port', str(port))
    try:
        client = FoxgloveClient(port, timeout=120)
        assert client.wait_for(lambda: '/ivs/state' in client.channels,
                               120), sorted(client.channels)
        values = client.subscribe('/ivs/state')
        assert client.wait_for(lambda: len(client.data.get(values, [])) >= 5, 120), client.statuses
        msg = deserialize_message(client.data[values][-1][1], InternalValues)
        assert list(msg.names) == list(contract.INTERNAL_VALUES)
        run.send_signal(signal.SIGINT)          # Ctrl-C while a client is connected and served
        out, err = run.communicate(timeout=120)
        client.close()
    finally:
        if run.poll() is None:
            run.kill()
            run.communicate()
    assert run.returncode == 0, err
    summary = json.loads((run_dir / 'run.json').read_text())
    assert summary['ended_by'] == 'SIGINT'
    assert (summary['nodes']['compose']['exit_code'] == 0
            and not summary['nodes']['compose']['killed']), summary
    log = (run_dir / 'logs' / 'compose.log').read_text()
    assert '[compose] stopping (SIGINT)' in log and 'Traceback' not in log
    assert 'SIGINT: taking what is queued before closing the bag' in log
    tally = harness.read_tally(str(bag))
    assert (tally['closed']
            and tally['totals']['written'] == harness.metadata(str(bag))['message_count'] > 0)
    assert leftovers(run_dir) == []


def test_a_misspelled_parameter_stops_a_composed_run_naming_the_key_and_the_node(
        ros_env, tmp_path):
    params = tmp_path / 'params.yaml'
    params.write_text('selector:\n  ros__parameters:\n    checkpoint_pth: /tmp/matrix.json\n')
    run = start_run(ros_env, tmp_path / 'run', '--compose', '--params-file', str(params),
                    '--no-record', '--speed', 'max', '--duration', '5', '--no-foxglove')
    out, err = run.communicate(timeout=180)
    assert run.returncode == 1, err
    assert 'node compose died' in err
    log = (tmp_path / 'run' / 'logs' / 'compose.log').read_text()
    assert ("[selector] error: node 'selector' has no parameter 'checkpoint_pth'" in log
            and str(params) in log)
    assert 'Traceback' not in log
    assert leftovers(tmp_path / 'run') == []


def test_a_composed_graph_stops_by_itself_when_its_runner_is_killed_and_closes_its_bag(
        ros_env, tmp_path):
    run_dir, bag = tmp_path / 'run', tmp_path / 'bag'
    probe = TopicProbe(int(ros_env['ROS_DOMAIN_ID']), {'cmd_vel': run_topics('sim')['cmd_vel']})
    try:
        run = start_run(ros_env, run_dir, '--compose', '--speed', '1', '--bag', str(bag),
                        '--no-foxglove')
        assert probe.spin_until(lambda: probe.counts['cmd_vel'] > 10,
                                timeout=120), 'the graph never ran'
    finally:
        probe.close()
    try:
        run.kill()  # SIGKILL: the runner cannot stop anything itself
        run.communicate(timeout=30)
        deadline = time.monotonic() + 60.0
        while leftovers(run_dir) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert leftovers(run_dir) == []
    finally:
        for pid in leftovers(run_dir):
            os.kill(pid, signal.SIGKILL)
    log = (run_dir / 'logs' / 'compose.log').read_text()
    assert 'the runner (pid' in log and '[compose] stopping (SIGINT)' in log
    tally = harness.read_tally(str(bag))
    assert (tally['closed']
            and tally['totals']['written'] == harness.metadata(str(bag))['message_count'] > 0)

"""`scripts/emobot run` under faults (issue 16): a killed runner, a closed terminal, a taken
domain, bad options and misspelled parameters, against the real node graph over real DDS."""
import json
import os
import signal
import subprocess
import time

import pytest

from emobot_bringup.domains import DomainLease
from support.contract_topics import run_topics
from support.probe import TopicProbe
from support.processes import leftovers, pid_of

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EMOBOT = os.path.join(ROOT, 'scripts', 'emobot')
ORPHAN_WAIT = 60.0
"""Wall seconds the nodes of a killed runner get to end by themselves (a bound, not a speed)."""


def start_run(env, run_dir, *args, domain=True):
    argv = [EMOBOT, 'run', '--run-dir', str(run_dir), *args]
    if domain:
        argv += ['--domain-id', env['ROS_DOMAIN_ID']]
    return subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def wait_until_gone(run_dir, timeout):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if not leftovers(run_dir):
            return True
        time.sleep(0.2)
    return False


def wait_for_cmd_vel(env, run, count=10):
    probe = TopicProbe(int(env['ROS_DOMAIN_ID']), {'cmd_vel': run_topics('sim')['cmd_vel']})
    try:
        ran = probe.spin_until(lambda: probe.counts['cmd_vel'] > count or run.poll() is not None,
                               timeout=120)
    finally:
        probe.close()
    assert ran and run.poll() is None, 'the graph never ran'


def test_the_nodes_of_a_killed_runner_stop_by_themselves_and_the_bag_is_closed(ros_env, tmp_path):
    run_dir, bag = tmp_path / 'run', tmp_path / 'bag'
    run = start_run(ros_env, run_dir, '--speed', '1', '--bag', str(bag))
    try:
        wait_for_cmd_vel(ros_env, run)
        assert len(leftovers(run_dir)) >= 6
        run.kill()                                  # SIGKILL: no handler, no clean-up of its own
        run.communicate(timeout=30)
        killed_at = time.monotonic()
        assert wait_until_gone(run_dir, ORPHAN_WAIT), f'still running: {leftovers(run_dir)}'
        print(f'nodes gone {time.monotonic() - killed_at:.1f} s after the runner was killed')
    finally:
        for pid in leftovers(run_dir):
            os.kill(pid, signal.SIGKILL)
    # Each node stopped as on Ctrl-C: the recorder closed its bag completely.
    assert (bag / 'metadata.yaml').is_file()
    tally = json.loads((bag / 'recorder_tally.json').read_text())
    assert tally['closed'] is True and tally['totals']['written'] > 0
    for name in ('recorder', 'sim', 'behaviours'):
        assert 'the runner (pid' in (run_dir / 'logs' / f'{name}.log').read_text()


def test_a_closed_terminal_stops_the_run_in_order_and_a_real_time_bag_has_its_first_tick(
        ros_env, tmp_path):
    run_dir, bag = tmp_path / 'run', tmp_path / 'bag'
    run = start_run(ros_env, run_dir, '--speed', '1', '--bag', str(bag))
    wait_for_cmd_vel(ros_env, run)
    run.send_signal(signal.SIGHUP)
    out, err = run.communicate(timeout=120)
    assert run.returncode == 0, err
    summary = json.loads((run_dir / 'run.json').read_text())
    assert summary['ended_by'] == 'SIGHUP'
    assert all(node['exit_code'] == 0 and not node['killed']
               for node in summary['nodes'].values()), summary
    assert leftovers(run_dir) == []
    # Real time too: the recorder was subscribed before the first tick (it lost 0.1-3.2 s in half
    # the runs).
    assert (bag / 'metadata.yaml').is_file()
    tally = json.loads((bag / 'recorder_tally.json').read_text())
    for topic in ('/clock', '/sensors/frame', '/ground_truth/odom', '/cmd_vel', '/ivs/state'):
        assert tally['topics'][topic]['missed_at_start'] == 0, (topic, tally['topics'][topic])
    first = first_stamps(bag, ('/clock', '/sensors/frame'))
    assert first == {'/clock': 0.0, '/sensors/frame': 0.0}, first


def first_stamps(bag, topics):
    """The stamp of the first message of each topic in the bag (mcap's reader, log-time order)."""
    import glob

    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    found = {}
    for path in sorted(glob.glob(str(bag / '*.mcap'))):
        with open(path, 'rb') as handle:
            reader = make_reader(handle, decoder_factories=[DecoderFactory()])
            for _, channel, _, msg in reader.iter_decoded_messages(topics=list(topics)):
                if channel.topic not in found:
                    stamp = msg.clock if channel.topic == '/clock' else msg.header.stamp
                    found[channel.topic] = stamp.sec + stamp.nanosec * 1e-9
    return found


def test_a_stalled_lockstep_names_the_node_that_stopped_answering(ros_env, tmp_path):
    run_dir = tmp_path / 'run'
    run = start_run(ros_env, run_dir, '--speed', 'max', '--no-record')
    try:
        wait_for_cmd_vel(ros_env, run, count=20)
        ivs = pid_of(run_dir, 'ivs_node')
        os.kill(ivs, signal.SIGSTOP)            # alive, in the graph, but answering nothing
        log = run_dir / 'logs' / 'sim.log'
        deadline = time.monotonic() + 60
        while 'ivs has not answered' not in log.read_text() and time.monotonic() < deadline:
            time.sleep(0.2)
        os.kill(ivs, signal.SIGCONT)
        assert 'ivs has not answered (ivs/state: ' in log.read_text(), log.read_text()[-2000:]
    finally:
        run.send_signal(signal.SIGINT)
        out, err = run.communicate(timeout=120)
    assert run.returncode == 0, err


def second_run_beside_a_running_one(env, tmp_path):
    """Start a run, then a second one on its domain; the second must be refused before it starts a
    node, the first must go on and stop cleanly. Returns (the second's stderr, the first's pid)."""
    first = start_run(env, tmp_path / 'first', '--speed', '1', '--no-record')
    try:
        wait_for_cmd_vel(env, first, count=1)
        second = start_run(env, tmp_path / 'second', '--speed', '1', '--no-record')
        _, refusal = second.communicate(timeout=60)
        assert second.returncode == 2, refusal
        assert not (tmp_path / 'second' / 'logs').exists()      # no node was started
        assert first.poll() is None
    finally:
        first.send_signal(signal.SIGINT)
        _, err = first.communicate(timeout=120)
    assert first.returncode == 0, err
    return refusal, first.pid


def test_a_second_run_on_the_domain_of_a_running_one_is_refused(ros_env, tmp_path):
    with DomainLease() as domain_id:
        pass                        # a free domain, claimed next by the first run itself
    refusal, first = second_run_beside_a_running_one(dict(ros_env, ROS_DOMAIN_ID=str(domain_id)),
                                                     tmp_path)
    assert (f'ROS_DOMAIN_ID {domain_id} is in use by another run on this machine (pid {first} '
            in refusal)


def test_a_run_inside_a_lease_of_its_caller_is_accepted_once(ros_env, tmp_path):
    """A test or a benchmark leases a domain and starts a run on it: the run goes ahead, a second
    one on the same lease is refused."""
    refusal, first = second_run_beside_a_running_one(ros_env, tmp_path)
    assert f'already has a run (pid {first} ' in refusal


BAD_OPTIONS = [
    (['--speed', 'inf'], '--speed'),
    (['--speed', '1e-9'], '--speed'),
    (['--speed', 'fast'], '--speed'),
    (['--duration', 'inf'], '--duration'),
    (['--duration', '-3'], '--duration'),
    (['--seed', '-1'], '--seed'),
    (['--grace', '-1'], '--grace'),
    (['--world', 'no_such_world'], 'no_such_world'),
    (['--world', '/nonexistent/world.yaml'], '/nonexistent/world.yaml'),
    (['--robot', 'six_sensor'], "--robot: robot 'six_sensor': not a shipped robot"),
    (['--value-set', 'sim63'], '--value-set'),
    (['--params-file', '/nonexistent/params.yaml'], '/nonexistent/params.yaml'),
    (['--bag', '/'], '--bag: /: exists and is not an empty directory'),
]


@pytest.mark.parametrize('options, named', BAD_OPTIONS, ids=[' '.join(o) for o, _ in BAD_OPTIONS])
def test_a_bad_option_is_refused_before_any_node_starts(ros_env, tmp_path, options, named):
    run = start_run(ros_env, tmp_path / 'run', *options)
    out, err = run.communicate(timeout=60)
    assert run.returncode == 2, err
    assert named in err and 'Traceback' not in err
    assert not (tmp_path / 'run' / 'logs').exists()


@pytest.mark.parametrize('content, named', [
    ('', 'is empty'),
    ('selector:\n  ros__parameters:\n    seed: 1\n  seed: 2\n', "'ros__parameters'"),
    ('selector:\n  ros__parameters:\n    seed: 1\n    seed: 2\n', "key 'seed' given twice"),
    ('selectr:\n  ros__parameters:\n    seed: 1\n', "'selectr' names no node of this run"),
    ('/**:\n  ros__parameters:\n    weights: [1, two]\n', 'weights'),
], ids=['empty', 'stray key', 'duplicate', 'misspelled node', 'mixed list'])
def test_a_malformed_parameter_file_is_refused_before_any_node_starts(
        ros_env, tmp_path, content, named):
    params = tmp_path / 'params.yaml'
    params.write_text(content)
    run = start_run(ros_env, tmp_path / 'run', '--params-file', str(params))
    out, err = run.communicate(timeout=60)
    assert run.returncode == 2, err
    assert str(params) in err and named in err and 'Traceback' not in err
    assert not (tmp_path / 'run' / 'logs').exists()


def test_a_run_directory_that_cannot_be_made_is_refused(ros_env, tmp_path):
    (tmp_path / 'file').write_text('not a directory')
    run = start_run(ros_env, tmp_path / 'file' / 'run')
    out, err = run.communicate(timeout=60)
    assert (run.returncode == 2
            and f'--run-dir: {tmp_path / "file" / "run"}: cannot create' in err), err


def test_a_start_pose_inside_a_wall_is_refused(ros_env, tmp_path):
    world = tmp_path / 'walled_in.yaml'
    default = open(os.path.join(ROOT, 'src', 'emobot_sim', 'emobot_sim', 'worlds',
                                'default.yaml')).read()
    world.write_text(default.replace('start: {x: 0.6, y: 0.75', 'start: {x: 0.05, y: 0.05'))
    assert 'x: 0.05' in world.read_text()
    run = start_run(ros_env, tmp_path / 'run', '--world', str(world))
    out, err = run.communicate(timeout=60)
    assert run.returncode == 2, err
    assert f'{world}: start:' in err and 'overlaps wall' in err


def test_a_misspelled_parameter_stops_the_run_naming_the_key_and_the_node(ros_env, tmp_path):
    params = tmp_path / 'params.yaml'
    params.write_text('selector:\n  ros__parameters:\n    checkpoint_pth: /tmp/matrix.json\n'
                      '/**:\n  ros__parameters:\n    sensor_input: frame\n')
    run = start_run(ros_env, tmp_path / 'run', '--params-file', str(params), '--no-record',
                    '--speed', 'max', '--duration', '5')
    out, err = run.communicate(timeout=180)
    assert run.returncode == 1, err
    assert 'node selector died' in err
    log = (tmp_path / 'run' / 'logs' / 'selector.log').read_text()
    assert "node 'selector' has no parameter 'checkpoint_pth'" in log and str(params) in log
    assert 'checkpoint_path' in log                         # the parameters it has are listed
    # The /** key is the other nodes' business: declared by some, noted by the rest.
    assert 'Traceback' not in log
    assert "'sensor_input'" in (tmp_path / 'run' / 'logs' / 'ivs.log').read_text()
    assert leftovers(tmp_path / 'run') == []

"""`scripts/emobot run` against the real node graph over real DDS (issue 2 acceptance)."""
import json
import os
import signal
import subprocess

from support.contract_topics import run_topics
from support.foxglove_client import free_port
from support.probe import TopicProbe
from support.processes import leftovers, pid_of

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EMOBOT = os.path.join(ROOT, 'scripts', 'emobot')


def start_run(env, run_dir, *args):
    argv = [EMOBOT, 'run', '--run-dir', str(run_dir), '--domain-id', env['ROS_DOMAIN_ID'], *args]
    return subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def test_a_lockstep_run_ends_by_itself_and_every_topic_carries_messages(ros_env, tmp_path):
    run_dir = tmp_path / 'run'
    topics = run_topics('sim')
    probe = TopicProbe(int(ros_env['ROS_DOMAIN_ID']), topics)
    try:
        run = start_run(ros_env, run_dir, '--duration', '30', '--speed', 'max', '--bag',
                        str(tmp_path / 'bag'), '--foxglove-port', str(free_port()))
        probe.spin_until(lambda: run.poll() is not None, timeout=240)
        out, err = run.communicate(timeout=60)
    finally:
        probe.close()
    assert run.returncode == 0, err
    assert probe.silent() == [], f'topics without messages: {probe.silent()}\n{err}'
    summary = json.loads((run_dir / 'run.json').read_text())
    assert summary['ended_by'] == 'duration'
    assert set(summary['nodes']) == {'recorder', 'behaviours', 'selector', 'ivs',
                                     'virtual_sensors', 'sim', 'foxglove_bridge'}
    assert all(node['exit_code'] == 0 and not node['killed'] for node in summary['nodes'].values())
    for name in summary['nodes']:
        assert (run_dir / 'logs' / f'{name}.log').is_file()
    assert leftovers(run_dir) == []


def test_a_node_that_dies_is_named_and_the_others_are_stopped(ros_env, tmp_path):
    run_dir = tmp_path / 'run'
    probe = TopicProbe(int(ros_env['ROS_DOMAIN_ID']),
                       {'ivs/state': run_topics('sim')['ivs/state']})
    try:
        run = start_run(ros_env, run_dir, '--speed', '1', '--no-record')
        assert probe.spin_until(lambda: probe.counts['ivs/state'] > 5,
                                timeout=120), 'the graph never ran'
        os.kill(pid_of(run_dir, 'ivs_node'), signal.SIGKILL)
        out, err = run.communicate(timeout=120)
    finally:
        probe.close()
    assert run.returncode == 1
    assert 'node ivs died' in err
    summary = json.loads((run_dir / 'run.json').read_text())
    assert summary['failed'] == ['ivs']
    assert all(n['exit_code'] == 0 for name, n in summary['nodes'].items()
               if name != 'ivs'), summary
    assert leftovers(run_dir) == []


def test_ctrl_c_stops_every_node_cleanly(ros_env, tmp_path):
    run_dir = tmp_path / 'run'
    probe = TopicProbe(int(ros_env['ROS_DOMAIN_ID']), {'cmd_vel': run_topics('sim')['cmd_vel']})
    try:
        run = start_run(ros_env, run_dir, '--speed', '1', '--bag', str(tmp_path / 'bag'))
        assert probe.spin_until(lambda: probe.counts['cmd_vel'] > 10,
                                timeout=120), 'the graph never ran'
        run.send_signal(signal.SIGINT)
        out, err = run.communicate(timeout=120)
    finally:
        probe.close()
    assert run.returncode == 0, err
    summary = json.loads((run_dir / 'run.json').read_text())
    assert summary['ended_by'] == 'SIGINT'
    assert all(node['exit_code'] == 0 and not node['killed']
               for node in summary['nodes'].values()), summary
    assert (tmp_path / 'bag' / 'metadata.yaml').is_file()      # the recorder closed its bag
    assert leftovers(run_dir) == []

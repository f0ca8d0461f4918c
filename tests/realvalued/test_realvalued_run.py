"""The second realisation as a node graph:
`scripts/emobot run --robot five_sensor --world obstacles --value-set sim62 --speed max` runs, and
its bag shows five rangers, the five §6.2 values and the selector choosing among the 12 primitives
of §6.2, each choice the one the headless closed loop of the `realvalued` experiment makes for the
same seed (the trained network, learning as it goes)."""
import json
import os
import subprocess

from emobot_common.contract import SIM62_BEHAVIOURS, SIM62_VALUES
from emobot_common.schema import from_params

from emobot_bag.reading import read_messages
from emobot_experiments.closed_loop import ClosedLoop
from emobot_selector.selector import SIM62_PRESET, Selector, SelectorConfig
from support.processes import leftovers

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EMOBOT = os.path.join(ROOT, 'scripts', 'emobot')
DURATION = 45.0


def test_the_realvalued_graph_runs_and_chooses_among_the_twelve_primitives(ros_env, tmp_path):
    run_dir, bag = tmp_path / 'run', tmp_path / 'bag'
    done = subprocess.run([EMOBOT, 'run', '--run-dir', str(run_dir),
                           '--domain-id', ros_env['ROS_DOMAIN_ID'], '--robot', 'five_sensor',
                           '--world', 'obstacles', '--value-set', 'sim62',
                           '--duration', str(DURATION), '--speed', 'max', '--bag', str(bag),
                           '--no-foxglove', '--no-status'],
                          env=ros_env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    summary = json.loads((run_dir / 'run.json').read_text())
    assert summary['ended_by'] == 'duration'
    assert all(node['exit_code'] == 0 and not node['killed'] for node in summary['nodes'].values())
    assert leftovers(run_dir) == []
    assert "value set 'sim62'" in (run_dir / 'logs' / 'ivs.log').read_text()

    messages = read_messages(
        str(bag), ['/sensors/frame', '/ivs/state', '/selection', '/ir/range_04', '/ir/range_05'])
    frames = messages['/sensors/frame']
    assert len(frames) >= DURATION * 20 * 0.9 and all(len(msg.ranges) == 5 for _, _, msg in frames)
    assert messages.get('/ir/range_04') and not messages.get('/ir/range_05')  # five Range topics
    states = messages['/ivs/state']
    assert all(msg.value_set == 'sim62' and tuple(msg.names) == SIM62_VALUES
               for _, _, msg in states)
    selections = [msg for _, _, msg in messages['/selection']]
    assert all(tuple(msg.behaviours) == SIM62_BEHAVIOURS for msg in selections)
    chosen = [msg.behaviour for msg in selections]
    assert set(chosen) <= set(SIM62_BEHAVIOURS)
    switches = sum(a != b for a, b in zip(chosen, chosen[1:]))
    assert len(set(chosen)) >= 3 and switches >= 3, (set(chosen), switches)

    # the same choices and the same path as the cores in one process (seed 0, the run's default);
    # by stamp, since a lockstep tick may be sent again
    chosen_at = {_stamp(msg): msg.behaviour for _, _, msg in messages['/selection']}
    truth_at = {
        _stamp(msg): (msg.pose.pose.position.x, msg.pose.pose.position.y)
        for _, _, msg in read_messages(str(bag), ['/ground_truth/odom'])['/ground_truth/odom']
    }
    selector = Selector(from_params(SelectorConfig, SIM62_PRESET), seed=0)
    loop = ClosedLoop(selector, world='obstacles', seed=0, robot='five_sensor', value_set='sim62',
                      as_graph=True)
    expected_choice, expected_path = {}, {}
    for _ in range(len(chosen_at)):
        expected_path[round(loop.sim.time, 6)] = loop.sim.pose[:2]
        tick = loop.tick()
        expected_choice[round(tick.stamp, 6)] = tick.behaviour
    assert chosen_at == expected_choice
    assert {t: truth_at[t] for t in expected_path} == expected_path
    assert selector.updates > 0                                 # the network learnt on the way


def _stamp(msg):
    return round(msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9, 6)

"""teleop_reward driven through a pty; its rewards arrive on `reward` (issue 7, Acceptance)."""
import os
import pty
import subprocess

import pytest
from std_msgs.msg import Float32, String

from emobot_common.ros.qos import LATCHED, PIPELINE

from emobot_selector.teleop_keys import RewardKeys, banner
from selector_ros import Probe, executable, stop
from support.terminal import Terminal


def test_keys_without_a_terminal():
    keys = RewardKeys(size=2.0, bound=3.0)
    assert keys.handle('r') == (2.0, 'reward +2.00')
    assert keys.handle('-') == (-2.0, 'punish -2.00')
    assert keys.handle('q') == (None, 'currently: reward +2.20  punishment -2.20')
    for _ in range(10):
        keys.handle('q')
    assert keys.size == 3.0                              # never beyond the bound
    assert keys.handle('x') == (None, None)
    assert 'r or +  : reward' in banner(keys) and 'currently: reward +3.00' in banner(keys)
    with pytest.raises(ValueError, match='reward size'):
        RewardKeys(size=0.0)


def test_teleop_reward_through_a_pty(ros_env):
    probe = Probe(ros_env, 'teleop_probe')
    master, slave = pty.openpty()
    process = subprocess.Popen(
        [executable('teleop_reward'), '--ros-args', '-p', 'reward_size:=0.5'], env=ros_env,
        stdin=slave, stdout=slave, stderr=slave, start_new_session=True)
    os.close(slave)
    term = Terminal(master)
    try:
        probe.subscribe(Float32, 'reward', PIPELINE)
        behaviour = probe.publisher(String, 'behaviour', LATCHED)
        behaviour.publish(String(data='wall_follow_right'))
        probe.spin_until(lambda: 'judging: wall_follow_right' in term.read(),
                         'the judged behaviour', process)
        assert 'currently: reward +0.50  punishment -0.50' in term.text
        probe.spin_until(lambda: (probe.node.count_subscribers('reward') == 1
                                  and probe.node.count_publishers('reward') == 1),
                         'reward to be matched', process)
        rewards = probe.received['reward']

        term.write('r')
        probe.spin_until(lambda: len(rewards) == 1, 'the first reward', process)
        term.write('q')                                  # size 0.5 -> 0.55
        probe.spin_until(lambda: 'reward +0.55' in term.read(), 'the new size on screen', process)
        term.write('p')
        term.write('+')
        probe.spin_until(lambda: len(rewards) == 3, 'three rewards', process)
        assert [round(m.data, 6) for m in rewards] == [0.5, -0.55, 0.55]
        probe.spin_until(lambda: 'punish -0.55' in term.read(), 'the punishment echoed', process)

        behaviour.publish(String(data='sit_and_rest'))
        probe.spin_until(lambda: 'judging: sit_and_rest' in term.read(),
                         'the new behaviour', process)

        term.write('\x03')                               # Ctrl-C in the terminal
        assert process.wait(timeout=60) == 0
    finally:
        stop(process)
        os.close(master)
        probe.close()

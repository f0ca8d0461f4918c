"""Keys pressed in a pseudo-terminal steer the running graph: teleop_reward changes a priority,
teleop_keyboard drives the robot.

The whole graph runs (`scripts/emobot run`, real time, its own DDS domain) with only
the human source learning (trigger events off by a parameter file, the other sources
are off by default). The punish key of teleop_reward publishes −1 on `reward`; the
selector node queues it, credits it to the pair of 1.5 s earlier and scales it by
punish_step 2, so the next `selector/matrix` differs from the one before the press
in exactly one entry, by −2.

teleop_keyboard, started as the README gives it (`scripts/emobot exec`), drives a real-time run:
while a key is held the behaviours node answers with the teleop's command (`behaviour/status`
`teleop`), and let go, the bank drives again.
"""
import os
import pty
import signal
import subprocess
import time

from geometry_msgs.msg import TwistStamped
import numpy as np
from std_msgs.msg import Float32, Float32MultiArray, String

from emobot_common.ros.qos import PIPELINE

from selector.selector_ros import Probe, executable, stop
from support.terminal import Terminal

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EMOBOT = os.path.join(ROOT, 'scripts', 'emobot')
TIMEOUT = 180.0  # wall s, only against hangs: the graph starts five processes on a shared machine


def test_the_punish_key_lowers_one_priority_in_the_running_graph(ros_env, tmp_path):
    params = tmp_path / 'params.yaml'
    params.write_text('selector:\n  ros__parameters:\n    weight_events: 0.0\n')
    run = subprocess.Popen([EMOBOT, 'run', '--duration', '3600', '--no-record',
                            '--run-dir', str(tmp_path / 'run'),
                            '--domain-id', ros_env['ROS_DOMAIN_ID'],
                            '--params-file', str(params)],
                           env=ros_env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                           text=True)
    probe = Probe(ros_env, 'teleop_graph_probe')
    master, slave = pty.openpty()
    teleop = subprocess.Popen([executable('teleop_reward')], env=ros_env, stdin=slave,
                              stdout=slave, stderr=slave, start_new_session=True)
    os.close(slave)
    term = Terminal(master)
    try:
        probe.subscribe(Float32MultiArray, 'selector/matrix', PIPELINE)
        probe.subscribe(Float32, 'reward', PIPELINE)
        matrices, rewards = probe.received['selector/matrix'], probe.received['reward']
        # the selector is up and deciding (teleop shows its latched behaviour), its matrix arrives,
        # and the reward topic is matched: teleop publishes, the selector and the probe subscribe
        probe.spin_until(lambda: ('judging:' in term.read() and len(matrices) >= 2
                                  and probe.node.count_publishers('reward') == 1
                                  and probe.node.count_subscribers('reward') == 2),
                         'the running graph', run, TIMEOUT)
        before, seen = np.array(matrices[-1].data), len(matrices)
        term.write('p')
        probe.spin_until(lambda: len(rewards) == 1, 'the punishment on reward', run, TIMEOUT)
        assert rewards[0].data == -1.0
        probe.spin_until(
            lambda: any(not np.array_equal(np.array(m.data), before) for m in matrices[seen:]),
            'a changed matrix', run, TIMEOUT)
        after = next(np.array(m.data) for m in matrices[seen:]
                     if not np.array_equal(np.array(m.data), before))
        change = after - before
        assert np.count_nonzero(change) == 1 and change[np.flatnonzero(change)[0]] == -2.0
        term.write('\x03')
        assert teleop.wait(timeout=60) == 0
        run.send_signal(signal.SIGINT)
        _, err = run.communicate(timeout=120)
        assert run.returncode == 0, err
    finally:
        stop(teleop)
        stop(run)
        os.close(master)
        probe.close()


def test_a_held_key_of_teleop_keyboard_drives_the_running_graph_and_the_bank_takes_back(
        ros_env, tmp_path):
    run = subprocess.Popen([EMOBOT, 'run', '--duration', '3600', '--no-record', '--no-foxglove',
                            '--no-status', '--run-dir', str(tmp_path / 'run'),
                            '--domain-id', ros_env['ROS_DOMAIN_ID']],
                           env=ros_env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                           text=True)
    probe = Probe(ros_env, 'teleop_keyboard_probe')
    master, slave = pty.openpty()
    teleop = subprocess.Popen([EMOBOT, 'exec', '--domain-id', ros_env['ROS_DOMAIN_ID'],
                               'emobot_behaviours', 'teleop_keyboard'],
                              env=ros_env, stdin=slave, stdout=slave, stderr=slave,
                              start_new_session=True)
    os.close(slave)
    term = Terminal(master)
    try:
        probe.subscribe(String, 'behaviour/status', PIPELINE)
        probe.subscribe(TwistStamped, 'cmd_vel', PIPELINE)
        statuses, cmds = probe.received['behaviour/status'], probe.received['cmd_vel']
        probe.spin_until(lambda: ('currently:' in term.read() and len(statuses) >= 20
                                  and probe.node.count_subscribers('teleop/cmd_vel') == 1
                                  and probe.node.count_publishers('teleop/cmd_vel') == 1),
                         'the running graph', run, TIMEOUT)
        assert not any(m.data.startswith('teleop') for m in statuses)
        pressed = 0.0

        def held():                                 # the key held: the terminal repeats it
            nonlocal pressed
            if time.monotonic() - pressed > 0.2:
                term.write('j')
                pressed = time.monotonic()
            return sum(m.data.startswith('teleop') for m in statuses) >= 10
        probe.spin_until(held, 'ten ticks driven by the teleop', run, TIMEOUT)
        driven = [(m.twist.linear.x, m.twist.angular.z) for m in cmds[-5:]]
        released = len(statuses)
        probe.spin_until(lambda: any(not m.data.startswith('teleop') for m in statuses[released:]),
                         'the bank taking back', run, TIMEOUT)
        back = len(statuses)
        probe.spin_until(lambda: len(statuses) >= back + 20, 'twenty more ticks', run, TIMEOUT)
        assert not any(m.data.startswith('teleop') for m in statuses[back:])
        # j turns left on the spot; the safety layer may slow it near a wall, never reverse it
        assert all(v == 0.0 and omega > 0.0 for v, omega in driven), driven
        term.write('\x03')
        assert teleop.wait(timeout=60) == 0
        run.send_signal(signal.SIGINT)
        _, err = run.communicate(timeout=120)
        assert run.returncode == 0, err
    finally:
        stop(teleop)
        stop(run)
        os.close(master)
        probe.close()

"""The shared node main (emobot_common.ros.spin) and the runner watch (emobot_common.lifeline),
on real rclpy processes."""
import os
import signal
import subprocess
import sys

import pytest

NODE = '''
import sys, time
from rclpy.node import Node
from std_msgs.msg import String
from emobot_common.ros.params import ParamSpec, declare_parameters
from emobot_common.ros.spin import StartupError, run_node

class Probe(Node):
    def __init__(self):
        super().__init__('probe')
        p = declare_parameters(self, [ParamSpec('mode', 'idle', 'what to do'), ParamSpec('rate', 2.0, 'Hz')])
        if p['mode'] == 'refuse':
            raise StartupError('mode refuse: configuration refused')
        self.mode = p['mode']
        self.ticks = 0
        self.create_timer(0.05, self.tick)

    def tick(self):
        self.ticks += 1
        if self.ticks == 1:
            print('spinning', flush=True)
        if self.mode == 'fail':
            raise ValueError('boom in a callback')
        if self.mode == 'shutdown_in_callback':
            # What a SIGINT during a callback does: the context goes away under the callback's feet.
            self.context.try_shutdown()
            self.create_publisher(String, 'after', 10).publish(String(data='too late'))

    def close(self):
        print('closed', flush=True)

sys.exit(run_node(Probe))
'''  # noqa: E501


def start(ros_env, *ros_args, env=None):
    return subprocess.Popen([sys.executable, '-c', NODE, '--ros-args', *ros_args],
                            env=env or ros_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def finish(process, timeout=30):
    out, err = process.communicate(timeout=timeout)
    return process.returncode, out, err


def test_an_error_in_a_callback_ends_the_node_with_its_traceback(ros_env):
    code, out, err = finish(start(ros_env, '-p', 'mode:=fail'))
    assert code == 1
    assert 'Traceback' in err and 'in tick' in err and 'ValueError: boom in a callback' in err
    assert 'closed' in out                                  # and it still closed on the way out


def test_a_shutdown_during_a_callback_is_a_clean_stop(ros_env):
    """rclpy raises RCLError from a callback or the executor whose context SIGINT shut down."""
    code, out, err = finish(start(ros_env, '-p', 'mode:=shutdown_in_callback'))
    assert code == 0 and 'Traceback' not in err, err
    assert 'closed' in out


def test_a_startup_error_is_one_line(ros_env):
    code, out, err = finish(start(ros_env, '-p', 'mode:=refuse'))
    assert code == 1
    assert (err.strip().endswith('] error: mode refuse: configuration refused')
            and len(err.splitlines()) == 1)


def test_a_parameter_the_node_does_not_declare_is_refused_naming_it_and_the_node(
        ros_env, tmp_path):
    code, out, err = finish(start(ros_env, '-p', 'rat:=5.0'))
    assert code == 1
    assert "node 'probe' has no parameter 'rat' from the command line (-p)" in err
    assert 'mode, rate' in err and 'Traceback' not in err
    params = tmp_path / 'p.yaml'
    params.write_text('probe:\n  ros__parameters:\n    mdoe: fail\n')
    code, out, err = finish(start(ros_env, '--params-file', str(params)))
    assert code == 1 and f"'mdoe' from {params}, section 'probe'" in err


def test_a_wildcard_key_of_other_nodes_is_noted_not_refused(ros_env, tmp_path):
    params = tmp_path / 'p.yaml'
    params.write_text('/**:\n  ros__parameters:\n    seed: 3\n    rate: 4.0\n')
    process = start(ros_env, '--params-file', str(params))
    assert process.stdout.readline().strip() == 'spinning'
    process.send_signal(signal.SIGINT)
    code, out, err = finish(process)
    assert code == 0, err
    assert "parameter 'seed'" in err and 'not a parameter of this node' in err


def test_a_node_stops_as_on_sigint_when_its_runner_is_gone(ros_env):
    runner = subprocess.Popen(['sleep', '600'])
    env = dict(ros_env, EMOBOT_RUNNER_PID=str(runner.pid), EMOBOT_RUNNER_GRACE='10')
    process = start(ros_env, env=env)
    try:
        assert process.stdout.readline().strip() == 'spinning'
        runner.kill()
        runner.wait()
        code, out, err = finish(process, timeout=30)
    finally:
        if process.poll() is None:
            process.kill()
    assert code == 0, err                                   # a clean stop, as on Ctrl-C
    assert f'the runner (pid {runner.pid}) is gone' in err and 'closed' in out


def test_a_node_whose_runner_is_already_gone_does_not_stay(ros_env):
    runner = subprocess.Popen(['true'])
    runner.wait()
    env = dict(ros_env, EMOBOT_RUNNER_PID=str(runner.pid))
    code, out, err = finish(start(ros_env, env=env), timeout=30)
    assert code == 0 and 'is gone' in err


def test_a_node_that_ignores_sigint_is_killed_after_the_grace(tmp_path):
    """The watch alone, without ROS: a process deaf to SIGINT is killed `grace` seconds later."""
    code = (
        'import signal, sys, time; sys.path.insert(0, sys.argv[1])\n'
        'from emobot_common import lifeline\n'
        'signal.signal(signal.SIGINT, signal.SIG_IGN)\n'
        'lifeline.watch_runner("deaf").arm(); print("watching", flush=True); time.sleep(120)\n')
    runner = subprocess.Popen(['sleep', '600'])
    env = dict(os.environ, EMOBOT_RUNNER_PID=str(runner.pid), EMOBOT_RUNNER_GRACE='0.5')
    src = os.path.join(
        os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
        'src', 'emobot_common')
    deaf = subprocess.Popen([sys.executable, '-c', code, src], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    assert deaf.stdout.readline().strip() == 'watching'
    runner.kill()
    runner.wait()
    out, err = deaf.communicate(timeout=30)
    assert deaf.returncode == -signal.SIGKILL and 'SIGKILL' in err


@pytest.mark.parametrize('value', ['abc', '-4'])
def test_a_bad_runner_pid_is_a_clear_error(ros_env, value):
    code, out, err = finish(start(ros_env, env=dict(ros_env, EMOBOT_RUNNER_PID=value)))
    assert code == 1 and 'EMOBOT_RUNNER_PID' in err

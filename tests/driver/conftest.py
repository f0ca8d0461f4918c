"""Fixtures of the driver tests: the emulated board, a driver_node process, a ROS probe."""
import os
import signal
import subprocess
import time

import pytest

from board_emulator import BoardEmulator

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DRIVER_EXE = os.path.join(ROOT, 'install', 'emobot_driver', 'lib', 'emobot_driver', 'driver_node')
TIMEOUT = 30.0  # generous bound on any wait: a hang fails the test instead of blocking the suite


@pytest.fixture
def board(tmp_path):
    # Start 0.5 m from the x = 0 wall, turned a little: the rear rangers see the wall, the front
    # ones nothing.
    with BoardEmulator(tmp_path / 'ttyEMOBOT', seed=1, start=(0.5, 2.0, 0.2)) as emulator:
        yield emulator


class DriverProcess:
    def __init__(self, port, env, log_path, **params):
        if not os.access(DRIVER_EXE, os.X_OK):
            pytest.fail(f'{DRIVER_EXE} is not built: run the tests through scripts/emobot test')
        args = [DRIVER_EXE, '--ros-args', '-p', f'port:={port}']
        for name, value in params.items():
            args += ['-p', f'{name}:={value}']
        self.log_path = log_path
        self._log = open(log_path, 'w')
        self.proc = subprocess.Popen(args, env=env, stdout=self._log, stderr=subprocess.STDOUT)

    def log(self):
        with open(self.log_path) as stream:
            return stream.read()

    def stop(self):
        """SIGINT, as Ctrl-C; returns the exit code."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout=TIMEOUT)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._log.close()
        return self.proc.returncode


@pytest.fixture
def start_driver(ros_env, tmp_path):
    started = []

    def start(port, **params):
        params.setdefault('reconnect_backoff_min', 0.1)
        params.setdefault('reconnect_backoff_max', 0.4)
        # The emulator shares this process (and its GIL) with the probe, on a loaded machine:
        # keep a starved emulator from looking like a silent board, except where that is the test.
        params.setdefault('link_timeout', 2.0)
        driver = DriverProcess(port, ros_env, tmp_path / f'driver{len(started)}.log', **params)
        started.append(driver)
        return driver

    yield start
    for driver in started:
        code = driver.stop()
        # Shown by pytest only when the test failed.
        print(f'--- {driver.log_path} (exit {code}) ---\n{driver.log()}')


class Probe:
    """The test's own ROS node, in the domain of the processes under test."""

    def __init__(self, domain_id, stamped=True):
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import Twist, TwistStamped
        from nav_msgs.msg import Odometry
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from sensor_msgs.msg import Range

        from emobot_common.ros.qos import PIPELINE, SENSOR_SUB
        from emobot_common.ros.sensors import SensorSubscriber

        self.Twist, self.TwistStamped = Twist, TwistStamped
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node('driver_test_probe', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.frames, self.odom, self.range_msgs, self.diagnostics = [], [], [], []
        # complete ticks, as consumers see them
        self.sensors = SensorSubscriber(self.node, self.frames.append)
        self.node.create_subscription(Odometry, 'odom', self.odom.append, SENSOR_SUB)
        self.node.create_subscription(Range, 'ir/range_09', self.range_msgs.append, SENSOR_SUB)
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self.diagnostics.append, 10)
        self._stamped = stamped     # one participant cannot have both types on one topic
        self.cmd = self.node.create_publisher(TwistStamped if stamped else Twist,
                                              'cmd_vel', PIPELINE)

    def spin_until(self, condition, what, timeout=TIMEOUT, every=None):
        """Spin until condition() is true; `every` is called on each turn (e.g. to publish)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if every is not None:
                every()
            self.executor.spin_once(timeout_sec=0.05)
            if condition():
                return
        raise AssertionError(f'timed out after {timeout} s waiting for {what}')

    def send(self, v, omega):
        msg = self.TwistStamped() if self._stamped else self.Twist()
        twist = msg.twist if self._stamped else msg
        twist.linear.x, twist.angular.z = float(v), float(omega)
        self.cmd.publish(msg)

    def diag(self):
        """The latest driver status as {key: value}, or {}."""
        if not self.diagnostics:
            return {}
        status = self.diagnostics[-1].status[0]
        return {kv.key: kv.value for kv in status.values}

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()


@pytest.fixture
def probe(ros_env):
    p = Probe(int(ros_env['ROS_DOMAIN_ID']))
    yield p
    p.close()


@pytest.fixture
def twist_probe(ros_env):
    """Sends plain Twist, as a third-party teleop tool does."""
    p = Probe(int(ros_env['ROS_DOMAIN_ID']), stamped=False)
    yield p
    p.close()

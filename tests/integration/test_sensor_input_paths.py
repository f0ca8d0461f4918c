"""sensor_input: the `sensors/frame` bundle and the 21 standard topics give the same ticks.

The controller nodes read the bundle by default and the standard Range,
Illuminance and Odometry topics with sensor_input:=topics (a third-party robot
driver publishes only those). Against a real sim_node, one probe reads both ways
at once and every tick must come out the same; then the nodes themselves run on
the standard topics, and refuse a sensor_input that is neither.
"""
import math
import os
import subprocess

from geometry_msgs.msg import TwistStamped
import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor

from emobot_common import contract
from emobot_common.ros.qos import PIPELINE
from emobot_common.ros.sensors import SensorSubscriber
from emobot_interfaces.msg import VirtualSensors

from support.probe import spin_until

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
INSTALL = os.path.join(ROOT, 'install')
TIMEOUT = 90.0      # wall s, only against hangs on a loaded machine
TICKS = 40


def exe(pkg, name):
    path = os.path.join(INSTALL, pkg, 'lib', pkg, name)
    if not os.access(path, os.X_OK):
        pytest.fail(f'{path} is not built: run the tests through scripts/emobot test')
    return path


def start(env, pkg, name, **params):
    args = [exe(pkg, name), '--ros-args']
    for key, value in params.items():
        args += ['-p', f'{key}:={value}']
    return subprocess.Popen(args, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)


def stop(proc):
    if proc.poll() is None:
        proc.send_signal(2)
        try:
            proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()


class Probe:
    def __init__(self, domain_id):
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node('sensor_input_probe', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.cmd = self.node.create_publisher(TwistStamped, contract.TOPIC_CMD_VEL, PIPELINE)

    def spin_until(self, condition, what, timeout=TIMEOUT, drive=False):
        def step():
            if drive:           # keep the robot turning, so that odometry and rangers change
                msg = TwistStamped()  # at real time the simulator takes it whatever its stamp
                msg.twist.linear.x, msg.twist.angular.z = 0.15, 0.8
                self.cmd.publish(msg)
            return condition()

        assert spin_until(self.executor, step, timeout), (
            f'timed out after {timeout} s waiting for {what}')

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


@pytest.fixture
def probe(ros_env):
    p = Probe(int(ros_env['ROS_DOMAIN_ID']))
    yield p
    p.close()


@pytest.fixture
def sim(ros_env):
    proc = start(ros_env, 'emobot_sim', 'sim_node', seed=3, speed=2.0)
    yield proc
    stop(proc)


def test_the_bundle_and_the_standard_topics_give_the_same_frames(sim, probe):
    frames = {'frame': {}, 'topics': {}}
    readers = [SensorSubscriber(probe.node, lambda f, s=source: frames[s].__setitem__(f.stamp, f),
                                source=source) for source in frames]
    assert [r.source for r in readers] == ['frame', 'topics']
    assert (len(readers[0].subscriptions) == 1
            and len(readers[1].subscriptions) == contract.NUM_IR + 3)
    common = lambda: sorted(set(frames['frame']) & set(frames['topics']))     # noqa: E731
    probe.spin_until(lambda: len(common()) >= TICKS, f'{TICKS} ticks read both ways', drive=True)
    moved = 0.0
    for stamp in common():
        a, b = frames['frame'][stamp], frames['topics'][stamp]
        assert np.array_equal(a.ranges, b.ranges, equal_nan=True), (stamp, a.ranges, b.ranges)
        for name in ('light_right', 'light_ceiling', 'x', 'y', 'v', 'omega'):
            assert getattr(a, name) == getattr(b, name), (stamp, name)
        # The standard path carries yaw as a quaternion: equal up to that conversion's rounding.
        assert math.isclose(a.yaw, b.yaw, abs_tol=1e-12), (stamp, a.yaw, b.yaw)
        moved = max(moved, abs(a.yaw - frames['frame'][common()[0]].yaw))
    assert moved > 0.05, 'the robot did not turn: odometry was not compared in motion'
    assert any(np.isfinite(f.ranges).any()
               for f in frames['frame'].values()), 'no ranger saw anything'


@pytest.mark.parametrize('pkg, name, output, msg_type', [
    ('emobot_sensors', 'virtual_sensors_node', contract.TOPIC_VIRTUAL_STATE, VirtualSensors),
    ('emobot_behaviours', 'behaviour_node', contract.TOPIC_CMD_VEL, TwistStamped),
])
def test_a_node_runs_on_the_standard_topics(ros_env, sim, probe, pkg, name, output, msg_type):
    node = start(ros_env, pkg, name, sensor_input='topics')
    try:
        got = []
        probe.node.create_subscription(msg_type, output, got.append, PIPELINE)
        # Nothing reads the bundle here, and the node reads only the standard topics.
        probe.spin_until(lambda: len(got) >= 10, f'{output} from {name} with sensor_input:=topics')
        subscribers = {
            t: probe.node.count_subscribers(t)
            for t in (contract.TOPIC_SENSOR_FRAME, contract.ir_topic(5), contract.TOPIC_ODOM)
        }
        assert subscribers == {contract.TOPIC_SENSOR_FRAME: 0, contract.ir_topic(5): 1,
                               contract.TOPIC_ODOM: 1}
    finally:
        stop(node)


@pytest.mark.parametrize('pkg, name', [('emobot_sensors', 'virtual_sensors_node'),
                                       ('emobot_behaviours', 'behaviour_node'),
                                       ('emobot_selector', 'selector_node')])
def test_an_unknown_sensor_input_is_refused(ros_env, pkg, name):
    proc = start(ros_env, pkg, name, sensor_input='bundle')
    out, _ = proc.communicate(timeout=TIMEOUT)
    assert proc.returncode == 1, out
    assert 'sensor_input' in out and 'frame' in out and 'topics' in out, out

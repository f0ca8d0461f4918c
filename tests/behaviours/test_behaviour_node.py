"""behaviour_node as a real process, fed ticks and selections by an in-test rclpy node.

The test plays the sensor source and the selector of the tick protocol: per tick
it publishes /clock, the sensors (one `sensors/frame`, or with sensor_input:=topics
18 Range, 2 Illuminance and odom) and a `selection`, all with one stamp, and waits
for the TwistStamped `cmd_vel` of that stamp (re-sending the tick when none comes,
as the simulator does). It checks one answer per tick and
the right command for a one-hot selection, a mix, an unknown id (stop and a
warning), a re-sent tick (the cached answer) and sensor silence (stop); and, with
teleop_keyboard in a pseudo-terminal, the teleop override of the bank and its end.
"""
import math
import os
import pty
import signal
import subprocess
import time

import numpy as np
import pytest

from support.probe import TopicProbe
from support.terminal import Terminal

rclpy = pytest.importorskip('rclpy')
from geometry_msgs.msg import Twist, TwistStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import Illuminance, Range  # noqa: E402
from std_msgs.msg import String  # noqa: E402

from emobot_common.contract import (  # noqa: E402
    NOMINAL_SPEED,
    NOMINAL_TURN_RATE_DEG,
    NUM_IR,
    TOPIC_BEHAVIOUR,
    TOPIC_BEHAVIOUR_STATUS,
    TOPIC_CMD_VEL,
    TOPIC_LIGHT_CEILING,
    TOPIC_LIGHT_RIGHT,
    TOPIC_ODOM,
    TOPIC_SELECTION,
    TOPIC_SENSOR_FRAME,
    TOPIC_TELEOP_CMD_VEL,
    ir_topic,
)
from emobot_common.ros.convert import sec_to_stamp, selection_msg, sensor_frame_msg, stamp_to_sec  # noqa: E402
from emobot_common.ros.qos import LATCHED, PIPELINE, SENSOR_PUB  # noqa: E402
from emobot_common.sensor_frame import SensorFrame  # noqa: E402
from emobot_interfaces.msg import Selection, SensorFrame as SensorFrameMsg  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXE = os.path.join(ROOT, 'install', 'emobot_behaviours', 'lib', 'emobot_behaviours',
                   'behaviour_node')
TELEOP = os.path.join(ROOT, 'install', 'emobot_behaviours', 'lib', 'emobot_behaviours',
                      'teleop_keyboard')
T0, DT = 50.0, 0.05
TURN = math.radians(NOMINAL_TURN_RATE_DEG)

# (selection for the tick, expected (v, omega) or None for "stopped")
PLAN = ([({'forward': 1.0, 'turn_left': 0.0}, (NOMINAL_SPEED, 0.0))] * 5
        + [({'forward': 0.5, 'turn_left': 0.5}, None)] * 3        # the mix, checked below
        + [({'moonwalk': 1.0}, (0.0, 0.0))] * 3
        + [({'turn_left': 1.0}, (0.0, TURN))] * 3)
REPEATED = 2


class Source:
    """The simulator's and the selector's side of the tick protocol.

    bundle: the sensors as one `sensors/frame` a tick (the node's default
    sensor_input); otherwise as the 21 standard topics (sensor_input:=topics).
    """

    def __init__(self, node, bundle=True):
        self.bundle = bundle
        self.clock = node.create_publisher(Clock, '/clock', SENSOR_PUB)
        self.selection = node.create_publisher(Selection, TOPIC_SELECTION, PIPELINE)
        if bundle:
            self.frame = node.create_publisher(SensorFrameMsg, TOPIC_SENSOR_FRAME, SENSOR_PUB)
            self.all = [self.frame, self.selection]
            return
        self.ranges = [node.create_publisher(Range, ir_topic(i), SENSOR_PUB)
                       for i in range(NUM_IR)]
        self.lights = [node.create_publisher(Illuminance, t, SENSOR_PUB)
                       for t in (TOPIC_LIGHT_RIGHT, TOPIC_LIGHT_CEILING)]
        self.odom = node.create_publisher(Odometry, TOPIC_ODOM, SENSOR_PUB)
        self.all = [*self.ranges, *self.lights, self.odom, self.selection]

    def connected(self):
        return all(pub.get_subscription_count() > 0 for pub in self.all)

    def tick(self, k, weights=None):
        """The sensors of tick k, and a selection of the same stamp unless weights is None."""
        t = T0 + k * DT
        stamp = sec_to_stamp(t)
        self.clock.publish(Clock(clock=stamp))
        if self.bundle:
            ranges = np.full(NUM_IR, math.inf)
            ranges[9] = math.nan
            self.frame.publish(sensor_frame_msg(
                SensorFrame(stamp=t, ranges=ranges, light_right=20.0, light_ceiling=20.0), stamp))
        else:
            self._standard_topics(stamp)
        if weights is not None:
            chosen = max(weights, key=weights.get) if weights else ''
            self.selection.publish(selection_msg(t, weights.keys(), weights.values(), chosen))
        return stamp_to_sec(stamp)

    def _standard_topics(self, stamp):
        for i, pub in enumerate(self.ranges):
            # nothing seen; one invalid rear ranger
            msg = Range(radiation_type=Range.INFRARED, field_of_view=0.1, min_range=0.1,
                        max_range=0.8, range=math.inf if i != 9 else math.nan)
            msg.header.stamp, msg.header.frame_id = stamp, f'ir_{i:02d}_link'
            pub.publish(msg)
        for pub in self.lights:
            msg = Illuminance(illuminance=20.0)
            msg.header.stamp = stamp
            pub.publish(msg)
        odom = Odometry()
        odom.header.stamp, odom.header.frame_id, odom.child_frame_id = stamp, 'odom', 'base_link'
        odom.pose.pose.orientation.w = 1.0
        self.odom.publish(odom)


def start(env, *params):
    assert os.access(EXE, os.X_OK), (
        f'{EXE} not installed: run the tests through scripts/emobot test')
    argv = [EXE, '--ros-args', '-p', 'use_sim_time:=true'] + [a for p in params for a in ('-p', p)]
    return subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def stop(node):
    if node.poll() is None:
        node.send_signal(signal.SIGINT)
    try:
        _, err = node.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        node.kill()
        _, err = node.communicate()
    return node.returncode, err


def test_behaviour_node_answers_every_tick_and_stops_on_an_unknown_id(ros_env):
    topics = {TOPIC_CMD_VEL: (TwistStamped, False), TOPIC_BEHAVIOUR_STATUS: (String, False)}
    probe = TopicProbe(int(ros_env['ROS_DOMAIN_ID']), topics, keep=topics)
    node = start(ros_env, 'lockstep:=true', 'controller:=mix', 'sensor_timeout:=0.5')
    cmds = probe.messages[TOPIC_CMD_VEL]
    statuses = probe.messages[TOPIC_BEHAVIOUR_STATUS]
    try:
        source = Source(probe.node)
        assert probe.spin_until(
            lambda: source.connected() and all(s.get_publisher_count() > 0
                                               for s in probe.node.subscriptions),
            timeout=60), node.poll()
        plan = list(range(len(PLAN)))
        plan.insert(REPEATED + 1, REPEATED)  # one tick re-sent, as the simulator does
        for k in plan:
            before = len(cmds)
            for _ in range(5):
                stamp = source.tick(k, PLAN[k][0])
                if probe.spin_until(lambda: (len(cmds) > before
                                             and stamp_to_sec(cmds[-1].header.stamp) == stamp),
                                    timeout=5.0):
                    break
            else:
                pytest.fail(f'no cmd_vel for tick {k}; node: {node.poll()}')
        # silence: time goes on (the clock), no sensor frame comes
        last = T0 + (len(PLAN) - 1) * DT
        for j in range(1, 21):
            source.clock.publish(Clock(clock=sec_to_stamp(last + 0.1 * j)))
            if probe.spin_until(lambda: statuses and 'sensors silent' in statuses[-1].data,
                                timeout=0.5):
                break
        silent_cmd = cmds[-1]
    finally:
        code, err = stop(node)
        probe.close()
    assert code == 0, err

    by_stamp = {}
    for msg in cmds[:-1]:
        by_stamp.setdefault(stamp_to_sec(msg.header.stamp), []).append(
            (msg.twist.linear.x, msg.twist.angular.z))
    assert len(by_stamp) == len(PLAN)                        # every tick answered
    repeated = by_stamp[stamp_to_sec(sec_to_stamp(T0 + REPEATED * DT))]
    assert len(repeated) >= 2 and len(set(repeated)) == 1    # the re-sent tick: the cached answer
    for k, (weights, expected) in enumerate(PLAN):
        v, omega = by_stamp[stamp_to_sec(sec_to_stamp(T0 + k * DT))][0]
        if expected is None:                                 # the mix: half of each
            expected = (NOMINAL_SPEED / 2.0, TURN / 2.0)
        assert (v, omega) == pytest.approx(expected, abs=1e-6), (k, weights)
    assert any('unknown behaviour' in s.data and 'moonwalk' in s.data for s in statuses)
    assert 'moonwalk' in err and 'unknown behaviour' in err  # the warning in the node's log
    assert 'sensors silent' in statuses[-1].data
    assert (silent_cmd.twist.linear.x, silent_cmd.twist.angular.z) == (0.0, 0.0)


def test_behaviour_node_follows_a_behaviour_chosen_by_hand(ros_env):
    """No selector: a `behaviour` message selects; without lockstep every frame is answered
    (plain Twist); the primitives' gains are node parameters."""
    probe = TopicProbe(int(ros_env['ROS_DOMAIN_ID']), {TOPIC_CMD_VEL: (Twist, False)},
                       keep=[TOPIC_CMD_VEL])
    # speed: a primitive gain, as a parameter
    node = start(ros_env, 'speed:=0.15', 'sensor_input:=topics', 'stamped:=false')
    cmds = probe.messages[TOPIC_CMD_VEL]
    try:
        source = Source(probe.node, bundle=False)
        by_hand = probe.node.create_publisher(String, TOPIC_BEHAVIOUR, LATCHED)
        assert probe.spin_until(
            lambda: (all(p.get_subscription_count() > 0 for p in source.all[:-1] + [by_hand])
                     and all(s.get_publisher_count() > 0 for s in probe.node.subscriptions)),
            timeout=60), node.poll()
        expected = {'turn_right': (0.0, -TURN), 'moonwalk': (0.0, 0.0), 'backward': (-0.15, 0.0)}
        k, answers = 0, []

        def answer():
            nonlocal k
            before = len(cmds)
            for _ in range(5):
                source.tick(k)
                if probe.spin_until(lambda: len(cmds) > before, timeout=5.0):
                    k += 1
                    return cmds[-1].linear.x, cmds[-1].angular.z
            pytest.fail(f'no cmd_vel for tick {k}; node: {node.poll()}')

        for choice in ('turn_right', 'moonwalk', 'backward'):
            by_hand.publish(String(data=choice))
            for _ in range(40):  # the choice reaches the node within a few ticks
                if answer() == pytest.approx(expected[choice], abs=1e-6):
                    break
            else:
                pytest.fail(f'{choice!r} never took effect')
            answers += [(choice, *answer()) for _ in range(3)]    # and then holds on every tick
    finally:
        code, err = stop(node)
        probe.close()
    assert code == 0, err
    for choice, v, omega in answers:
        assert (v, omega) == pytest.approx(expected[choice], abs=1e-6), choice
    assert 'moonwalk' in err


def test_behaviour_node_refuses_a_bad_parameter_with_one_line(ros_env):
    node = start(ros_env, 'controller:=fuzzy')
    _, err = node.communicate(timeout=60)
    assert node.returncode == 1
    assert 'controller' in err and 'Traceback' not in err


def test_a_key_of_teleop_keyboard_takes_over_cmd_vel_and_the_bank_resumes_after_it(ros_env):
    """In lockstep, the test plays the source and the selector (`forward` every tick);
    teleop_keyboard runs in a pseudo-terminal. While `j` is held (pressed again and again, as a
    terminal repeats a held key) every tick's cmd_vel is its turn on the spot, through the safety
    layer, instead of the bank's; let go, the command lapses and the bank drives forward again.
    Ticks go on throughout: the teleop command is never an input the lockstep waits for."""
    topics = {TOPIC_CMD_VEL: (TwistStamped, False), TOPIC_BEHAVIOUR_STATUS: (String, False),
              TOPIC_TELEOP_CMD_VEL: (TwistStamped, False)}
    probe = TopicProbe(int(ros_env['ROS_DOMAIN_ID']), topics, keep=topics)
    node = start(ros_env, 'lockstep:=true', 'teleop_timeout:=0.5')
    master, slave = pty.openpty()
    teleop = subprocess.Popen([TELEOP, '--ros-args', '-p', 'turn:=0.8'], env=ros_env, stdin=slave,
                              stdout=slave, stderr=slave, start_new_session=True)
    os.close(slave)
    term = Terminal(master)
    cmds, statuses = probe.messages[TOPIC_CMD_VEL], probe.messages[TOPIC_BEHAVIOUR_STATUS]
    k, answers = 0, []

    def tick():
        """Tick k with `forward` selected; its (v, omega, status)."""
        nonlocal k
        before, said = len(cmds), len(statuses)
        for _ in range(5):
            stamp = source.tick(k, {'forward': 1.0})
            if probe.spin_until(lambda: (len(cmds) > before
                                         and stamp_to_sec(cmds[-1].header.stamp) == stamp
                                         and len(statuses) > said), timeout=5.0):
                k += 1
                answers.append(
                    (cmds[-1].twist.linear.x, cmds[-1].twist.angular.z, statuses[-1].data))
                return answers[-1]
        pytest.fail(f'no cmd_vel for tick {k}; node: {node.poll()}, teleop: {teleop.poll()}')

    def until(condition, what, press=None):
        deadline = time.monotonic() + 60.0                  # only against hangs
        pressed = 0.0
        while time.monotonic() < deadline:
            if press and time.monotonic() - pressed > 0.2:
                term.write(press)
                pressed = time.monotonic()
            if condition(*tick()):
                return
        pytest.fail(f'{what} never came; the last answers: {answers[-3:]}')

    try:
        source = Source(probe.node)
        assert probe.spin_until(
            lambda: (source.connected() and 'currently:' in term.read()
                     and probe.node.count_publishers(TOPIC_TELEOP_CMD_VEL) == 1
                     and probe.node.count_subscribers(TOPIC_TELEOP_CMD_VEL) == 2
                     and all(s.get_publisher_count() > 0 for s in probe.node.subscriptions)),
            timeout=60), (node.poll(), teleop.poll(), term.read())
        assert 'u    i    o' in term.text and 'no holonomic keys' in term.text
        until(lambda v, omega, status: status.startswith('forward'), 'the bank driving forward')
        bank_first = len(answers) - 1
        until(lambda v, omega, status: status.startswith('teleop'), 'the teleop taking over',
              press='j')
        first = len(answers) - 1
        while len(answers) - first < 5:                     # held for five more ticks
            term.write('j')
            tick()
        held = answers[first:]
        until(lambda v, omega, status: status.startswith('forward'), 'the bank taking back')
        resumed = answers[-1]
        term.write('\x03')
        assert teleop.wait(timeout=60) == 0
    finally:
        stop_teleop(teleop)
        os.close(master)
        code, err = stop(node)
        probe.close()
    assert code == 0, err
    assert answers[bank_first][:2] == pytest.approx((NOMINAL_SPEED, 0.0))
    assert all(status == 'teleop' and (v, omega) == pytest.approx((0.0, 0.8))
               for v, omega, status in held), held
    assert resumed[:2] == pytest.approx((NOMINAL_SPEED, 0.0))
    teleops = probe.messages[TOPIC_TELEOP_CMD_VEL]
    assert teleops and all((m.twist.linear.x, m.twist.angular.z) == (0.0, 0.8) for m in teleops)
    assert 'takes over' in err and 'the behaviours drive again' in err


def stop_teleop(process):
    if process.poll() is None:
        process.kill()
        process.wait()

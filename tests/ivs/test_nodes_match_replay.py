"""virtual_sensors_node and ivs_node as real processes fed ticks by the test, against ivs_replay.

The test plays the sensor source of the tick protocol as a third-party driver would
(virtual_sensors with sensor_input:=topics): per tick it publishes /clock, 18 Range,
2 Illuminance and odom with one stamp, and waits for the `ivs/state` of
that stamp before the next tick (re-sending the tick if none comes, as the simulator
does). It then replays the recorded `virtual/state` inputs through ivs_replay with
the node's parameter overrides and requires the same values.
"""
from collections import Counter
import math
import os
import signal
import subprocess

from nav_msgs.msg import Odometry
import pytest
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Illuminance, Range

from emobot_common.contract import (
    INTERNAL_VALUES,
    NUM_IR,
    TOPIC_IVS_STATE,
    TOPIC_LIGHT_CEILING,
    TOPIC_LIGHT_RIGHT,
    TOPIC_ODOM,
    TOPIC_VIRTUAL_STATE,
    VIRTUAL_SENSORS,
    ir_topic,
)
from emobot_common.ros.convert import sec_to_stamp, stamp_to_sec, virtual_values
from emobot_common.ros.qos import SENSOR_PUB
from emobot_interfaces.msg import InternalValues, VirtualSensors

from support.probe import TopicProbe

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SENSORS_EXE = os.path.join(ROOT, 'install', 'emobot_sensors', 'lib', 'emobot_sensors',
                           'virtual_sensors_node')
IVS_EXE = os.path.join(ROOT, 'install', 'emobot_ivs', 'lib', 'emobot_ivs', 'ivs_node')
REPLAY_EXE = os.path.join(ROOT, 'install', 'emobot_ivs', 'lib', 'emobot_ivs', 'ivs_replay')

SENSOR_PARAMS = ['sensor_input:=topics', 'food_on_lux:=50.0', 'food_off_lux:=30.0',
                 'home_on_lux:=100.0', 'home_off_lux:=60.0', 'distraction_memory:=0.5',
                 'distraction_interval:=0.1', 'distraction_floor:=0.05',
                 'distraction_habituation:=10000.0', 'distraction_light_weight:=0.0']
IVS_PARAMS = {'fear_decay': '0.02', 'hunger_initial': '0.9', 'curiosity_rise_time': '10.0'}
TICKS = 140
DT = 0.05
T0 = 100.0
REPEATED_TICK = 45


def scripted_tick(k):
    """Tick k's raw sensors: motion, turns, food lights, a home visit, IR changes, bad readings."""
    v = 0.1 if 10 <= k < 60 else 0.0
    omega = 0.5 if 80 <= k < 95 else 0.0
    light_right = 80.0 if 30 <= k < 40 or 70 <= k < 75 else (40.0 if 40 <= k < 45 else 5.0)
    light_ceiling = 150.0 if 50 <= k < 66 else 10.0
    ranges = [math.inf] * NUM_IR
    if 20 <= k < 35:
        ranges[0] = ranges[1] = 0.8 - 0.04 * (k - 20)          # an object coming closer
    if 100 <= k < 110:
        ranges[5:9] = [0.3, math.nan, -math.inf, 0.05]         # one real reading, three bad ones
    return v, omega, light_right, light_ceiling, ranges


class TickSource:
    def __init__(self, node):
        self.clock = node.create_publisher(Clock, '/clock', SENSOR_PUB)
        self.ranges = [node.create_publisher(Range, ir_topic(i), SENSOR_PUB)
                       for i in range(NUM_IR)]
        self.light_right = node.create_publisher(Illuminance, TOPIC_LIGHT_RIGHT, SENSOR_PUB)
        self.light_ceiling = node.create_publisher(Illuminance, TOPIC_LIGHT_CEILING, SENSOR_PUB)
        self.odom = node.create_publisher(Odometry, TOPIC_ODOM, SENSOR_PUB)
        self.all = [self.clock, *self.ranges, self.light_right, self.light_ceiling, self.odom]

    def connected(self):
        return all(pub.get_subscription_count() > 0 for pub in self.all[1:])

    def publish(self, k):
        stamp = sec_to_stamp(T0 + k * DT)
        v, omega, light_right, light_ceiling, ranges = scripted_tick(k)
        self.clock.publish(Clock(clock=stamp))
        for i, pub in enumerate(self.ranges):
            msg = Range(radiation_type=Range.INFRARED, field_of_view=0.1, min_range=0.1,
                        max_range=0.8, range=ranges[i])
            msg.header.stamp, msg.header.frame_id = stamp, f'ir_{i:02d}_link'
            pub.publish(msg)
        for pub, lux in ((self.light_right, light_right), (self.light_ceiling, light_ceiling)):
            msg = Illuminance(illuminance=lux)
            msg.header.stamp = stamp
            pub.publish(msg)
        odom = Odometry()
        odom.header.stamp, odom.header.frame_id, odom.child_frame_id = stamp, 'odom', 'base_link'
        odom.pose.pose.orientation.w = 1.0
        odom.twist.twist.linear.x, odom.twist.twist.angular.z = v, omega
        self.odom.publish(odom)
        return stamp_to_sec(stamp)


def set_parameter(probe, node, name, value):
    """Try to change a parameter of a running node; return whether it was accepted."""
    client = probe.node.create_client(SetParameters, f'/{node}/set_parameters')
    assert probe.spin_until(client.service_is_ready, timeout=30), f'no parameter service on {node}'
    future = client.call_async(
        SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()]))
    assert probe.spin_until(future.done, timeout=30)
    return future.result().results[0].successful


def start(exe, env, params):
    assert os.access(exe, os.X_OK), (
        f'{exe} not installed: run the tests through scripts/emobot test')
    argv = [exe, '--ros-args', '-p', 'use_sim_time:=true'] + [a for p in params for a in ('-p', p)]
    return subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def stop(process):
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
    try:
        out, err = process.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        process.kill()
        out, err = process.communicate()
    return process.returncode, err


def test_the_running_nodes_publish_what_ivs_replay_computes(ros_env):
    topics = {TOPIC_VIRTUAL_STATE: (VirtualSensors, False),
              TOPIC_IVS_STATE: (InternalValues, False)}
    probe = TopicProbe(int(ros_env['ROS_DOMAIN_ID']), topics, keep=topics)
    nodes = [start(SENSORS_EXE, ros_env, SENSOR_PARAMS),
             start(IVS_EXE, ros_env, [f'{name}:={value}' for name, value in IVS_PARAMS.items()])]
    try:
        source = TickSource(probe.node)
        subs = probe.node.subscriptions
        chain = lambda: (  # noqa: E731
            source.connected() and all(s.get_publisher_count() > 0 for s in subs)
            and len(probe.node.get_subscriptions_info_by_topic('/' + TOPIC_VIRTUAL_STATE)) >= 2)
        assert probe.spin_until(chain, timeout=60), [n.poll() for n in nodes]
        resent = 0
        outputs = probe.messages[TOPIC_IVS_STATE]
        plan = list(range(TICKS))
        plan.insert(REPEATED_TICK + 1, REPEATED_TICK)  # tick 45 sent twice, as the sim re-sends
        for k in plan:
            before = len(outputs)
            for attempt in range(5):
                resent += attempt > 0
                stamp = source.publish(k)
                if probe.spin_until(lambda: any(stamp_to_sec(m.header.stamp) == stamp
                                                for m in outputs[before:]), timeout=5.0):
                    break
            else:
                pytest.fail(
                    f'no ivs/state for tick {k} ({stamp}); nodes: {[n.poll() for n in nodes]}')
        probe.spin_until(lambda: False, timeout=0.5)           # let late duplicates arrive, if any
        changes = (('ivs', 'fear_decay', 0.5), ('virtual_sensors', 'food_on_lux', 10.0),
                   ('ivs', 'use_sim_time', True))
        accepted = [set_parameter(probe, node, name, value) for node, name, value in changes]
    finally:
        results = [stop(n) for n in nodes]
        probe.close()
    assert [code for code, _ in results] == [0, 0], [err for _, err in results]
    # ours are read-only at run time; a writable one is accepted
    assert accepted == [False, False, True]

    virtual = probe.messages[TOPIC_VIRTUAL_STATE]
    ivs = probe.messages[TOPIC_IVS_STATE]
    # exactly one ivs/state per input; a tick re-sent because its first answer went missing may
    # have lost its first virtual/state on the way to ivs_node, so only then can there be fewer
    count = lambda messages: Counter(stamp_to_sec(m.header.stamp) for m in messages)  # noqa: E731
    assert set(count(ivs)) == set(count(virtual)) and len(count(ivs)) == TICKS
    assert all(count(ivs)[t] <= n for t, n in count(virtual).items())
    assert len(virtual) - len(ivs) <= resent and len(ivs) >= len(plan)
    for message in ivs:
        assert list(message.names) == list(INTERNAL_VALUES) and message.value_set == 'emobot'

    # a repeated stamp is answered with the cached values, no second step
    repeats = {}
    for message in ivs:
        repeats.setdefault(stamp_to_sec(message.header.stamp), []).append(list(message.values))
    assert all(rows.count(rows[0]) == len(rows) for rows in repeats.values())
    assert len(repeats[stamp_to_sec(sec_to_stamp(T0 + REPEATED_TICK * DT))]) >= 2

    # the virtual sensors saw what the script showed them
    first = {}
    for message in virtual:
        first.setdefault(stamp_to_sec(message.header.stamp), virtual_values(message))
    series = [first[t] for t in sorted(first)]
    assert ([round(row['active']) for row in series]
            == [int(10 <= k < 60 or 80 <= k < 95) for k in range(TICKS)])
    assert ([round(row['food']) for row in series]
            == [int(30 <= k < 45 or 70 <= k < 75) for k in range(TICKS)])
    assert [round(row['home']) for row in series] == [int(50 <= k < 66) for k in range(TICKS)]
    distracted = [k for k, row in enumerate(series) if row['distraction']]
    assert distracted and set(distracted) <= set(range(21, 46)) | set(range(100, 121))

    # ivs_replay over the same inputs gives the same values
    lines = ['t,' + ','.join(VIRTUAL_SENSORS)]
    lines += [','.join([repr(t)] + [str(round(first[t][name])) for name in VIRTUAL_SENSORS])
              for t in sorted(first)]
    sets = [a for name, value in IVS_PARAMS.items() for a in ('--set', f'{name}={value}')]
    replay = subprocess.run([REPLAY_EXE, *sets], input='\n'.join(lines) + '\n',
                            capture_output=True, text=True, timeout=60)
    assert replay.returncode == 0, replay.stderr
    rows = [[float(v) for v in line.split(',')] for line in replay.stdout.splitlines()[1:]]
    assert len(rows) == TICKS
    for row in rows:
        published = repeats[row[0]][0]
        assert published == pytest.approx(row[1:], abs=1e-12), row[0]
    hunger = [row[2] for row in rows]
    meals = [k for k in range(1, TICKS) if hunger[k] < hunger[k - 1] - 0.5]
    assert meals == [30, 70]  # one reduction per rising edge of Food

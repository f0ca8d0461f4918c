"""selector_node as a real process: tick protocol, introspection, rewards, kill and restart."""
import json
import math
import signal
import time

from nav_msgs.msg import Odometry
import numpy as np
import pytest
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from sensor_msgs.msg import Illuminance, Range
from std_msgs.msg import Float32, Float32MultiArray, String
from std_srvs.srv import Trigger

from emobot_common.contract import (
    INTERNAL_VALUES,
    LEVELS,
    NUM_IR,
    TOPIC_CONTACTS,
    TOPIC_LIGHT_CEILING,
    TOPIC_LIGHT_RIGHT,
    TOPIC_ODOM,
    TOPIC_SENSOR_FRAME,
    ir_frame,
    ir_topic,
)
from emobot_common.ros.convert import (
    contacts_msg,
    internal_values_msg,
    sec_to_stamp,
    sensor_frame_msg,
    stamp_to_sec,
    virtual_sensors_msg,
)
from emobot_common.ros.qos import LATCHED, PIPELINE, SENSOR_PUB
from emobot_common.sensor_frame import SensorFrame
from emobot_interfaces.msg import Contacts, InternalValues, Selection, VirtualSensors

from emobot_selector.layout import MatrixLayout
from emobot_selector.reinforcement import ReinforcementConfig, ReinforcementInput
from emobot_selector.selector import Selector, SelectorConfig
from selector_ros import Probe, start_selector, stop

DT = 0.05
CALM = {'fatigue': -0.8, 'hunger': -0.8, 'homesickness': -0.8, 'curiosity': -0.8,
        'fear': 0.0, 'anger': 0.0, 'boredom': 0.0, 'happiness': 0.0}
RESEND = 2.0      # s of wall time before a tick is sent again, as the simulator does in lockstep


class Driver:
    """Plays the upstream nodes: virtual/state and ivs/state each tick, then awaits `selection`."""

    def __init__(self, probe, process):
        self.probe, self.process = probe, process
        probe.subscribe(Selection, 'selection', PIPELINE)
        probe.subscribe(String, 'selector/box', PIPELINE)
        probe.subscribe(Float32MultiArray, 'selector/matrix', PIPELINE)
        probe.subscribe(String, 'behaviour', LATCHED)
        probe.subscribe(String, 'selector/matrix_info', LATCHED)
        self.ivs = probe.publisher(InternalValues, 'ivs/state', PIPELINE)
        self.virtual = probe.publisher(VirtualSensors, 'virtual/state', PIPELINE)
        self.reward = probe.publisher(Float32, 'reward', PIPELINE)
        probe.spin_until(lambda: (self.ivs.get_subscription_count()
                                  and self.reward.get_subscription_count()
                                  and probe.received['selector/matrix_info']),
                         'the selector to appear', process)

    def stamped(self, topic, stamp):
        return [m for m in self.probe.received[topic]
                if abs(stamp_to_sec(m.header.stamp) - stamp) < 1e-6]

    def selections(self, stamp):
        return self.stamped('selection', stamp)

    def tick(self, stamp, values, food=None, resent=False, ivs_last=True, extra=None):
        """Send one tick; return the selected behaviour id once its selection (and, unless it is a
        re-sent tick, its box) have arrived. The trigger goes last, as in the graph,
        unless ivs_last is false (in lockstep the selector must then wait for the rest); extra()
        publishes any further inputs of the tick."""
        count = len(self.selections(stamp))
        boxes = len(self.probe.received['selector/box'])

        def send():
            messages = [(self.ivs, internal_values_msg(stamp, 'emobot', list(values),
                                                       list(values.values())))]
            if food is not None:
                virtual = (self.virtual, virtual_sensors_msg(stamp, dict(
                    active=False, food=food, home=False, distraction=False, active_level=0.0,
                    food_level=0.0, home_level=0.0, distraction_level=0.0)))
                messages.insert(0 if ivs_last else 1, virtual)
            if extra is not None:
                extra()
            for publisher, msg in messages:
                publisher.publish(msg)
            return time.monotonic()

        sent = send()

        def answered():
            nonlocal sent
            if len(self.selections(stamp)) > count and (
                    resent or len(self.probe.received['selector/box']) > boxes):
                return True
            if time.monotonic() - sent > RESEND:
                sent = send()
            return False
        self.probe.spin_until(answered, f'the selection of stamp {stamp}', self.process)
        msg = self.selections(stamp)[-1]
        assert sum(msg.weights) == 1.0 and set(msg.weights) <= {0.0, 1.0}
        assert msg.behaviour == msg.behaviours[list(msg.weights).index(1.0)]
        assert (len(msg.priorities) == len(msg.behaviours)
                and list(msg.axes) == ['fatigue', 'hunger', 'homesickness', 'curiosity'])
        return msg.behaviour


def call(probe, service, process):
    client = probe.node.create_client(Trigger, service)
    probe.spin_until(client.service_is_ready, f'service {service}', process)
    future = client.call_async(Trigger.Request())
    probe.spin_until(future.done, f'the answer of {service}', process)
    return future.result().success, future.result().message


@pytest.fixture
def probe(ros_env):
    p = Probe(ros_env)
    yield p
    p.close()


def test_tick_protocol_and_introspection(ros_env, probe, tmp_path):
    log = tmp_path / 'selector.log'
    process = start_selector(ros_env, log, lockstep='true', learning_inputs="['virtual']",
                             min_dwell=0.0, credit_delay=0.0, reward_bound=10.0, reward_step=1.0,
                             weight_events=1.0, event_food=2.0)
    try:
        d = Driver(probe, process)
        info = json.loads(probe.received['selector/matrix_info'][-1].data)
        assert info['axes'] == ['fatigue', 'hunger', 'homesickness', 'curiosity']
        assert info['levels'] == ['vL', 'L', 'H', 'vH'] and len(info['behaviours']) == 10

        assert d.tick(1.0, CALM, food=False) == 'braitenberg_3b'
        assert (probe.received['selector/box'][-1].data
                == 'fatigue=vL,hunger=vL,homesickness=vL,curiosity=vL')
        probe.spin_until(lambda: probe.received['selector/matrix'], 'the matrix snapshot', process)
        matrix = probe.received['selector/matrix'][-1]
        assert ([(dim.label, dim.size) for dim in matrix.layout.dim]
                == [('box', 256), ('behaviour', 10)])
        assert len(matrix.data) == 2560
        probe.spin_until(lambda: probe.received['behaviour'], 'the latched behaviour', process)
        assert probe.received['behaviour'][-1].data == 'braitenberg_3b'

        # a re-sent tick gets the same answer again, and counts once per input
        assert d.tick(1.0, dict(CALM, fatigue=0.9), food=False, resent=True) == 'braitenberg_3b'
        assert len(d.selections(1.0)) == 2

        # Food discovered: the current pair (credit_delay 0) gets event_food x reward_step
        assert d.tick(1.05, CALM, food=True) == 'braitenberg_3b'
        last = probe.received['selection'][-1]
        assert dict(zip(last.behaviours, last.priorities))['braitenberg_3b'] == 102.0
        assert stamp_to_sec(last.header.stamp) == pytest.approx(1.05)
        assert list(last.levels) == [Selection.LEVEL_VERY_LOW] * 4

        # the human reward: NaN dropped, 100 clipped to the bound 10; applied at a following tick
        d.reward.publish(Float32(data=math.nan))
        d.reward.publish(Float32(data=math.inf))
        d.reward.publish(Float32(data=100.0))
        stamp = 1.10

        def rewarded():
            nonlocal stamp
            d.tick(stamp, CALM, food=True)
            stamp = round(stamp + DT, 6)
            last = probe.received['selection'][-1]
            return dict(zip(last.behaviours, last.priorities))['braitenberg_3b'] != 102.0
        probe.spin_until(rewarded, 'the reward to be applied', process)
        last = probe.received['selection'][-1]
        assert dict(zip(last.behaviours, last.priorities))['braitenberg_3b'] == 112.0

        # Fatigue very high: the behaviour changes to rest, published once on the latched topic
        before = len(probe.received['behaviour'])
        assert d.tick(stamp, dict(CALM, fatigue=0.9), food=True) == 'sit_and_rest'
        probe.spin_until(lambda: len(probe.received['behaviour']) > before,
                         'the behaviour change', process)
        assert [m.data for m in probe.received['behaviour'][before:]] == ['sit_and_rest']

        # NaN internal values: the last decision is kept and published with the new stamp
        stamp = round(stamp + DT, 6)
        assert d.tick(stamp, dict(CALM, hunger=math.nan), food=True, resent=True) == 'sit_and_rest'

        # the services: no checkpoint_path, so ~/save refuses; ~/reset brings Fig. 10 back
        assert call(probe, '/selector/save', process) == (False, 'no checkpoint_path configured')
        assert call(probe, '/selector/reset', process)[0] is True
        stamp = round(stamp + DT, 6)
        assert d.tick(stamp, CALM, food=False) == 'braitenberg_3b'
        last = probe.received['selection'][-1]
        assert dict(zip(last.behaviours, last.priorities))['braitenberg_3b'] == 100.0
    finally:
        stop(process)
    text = log.read_text()
    assert 'dropped a non-finite reward (nan)' in text
    assert 'dropped a non-finite reward (inf)' in text       # each bad reward, not one per 5 s
    assert 'clipped to 10.0' in text
    assert "'hunger' is nan" in text


def learning_params(checkpoint):
    return dict(lockstep='true', learning_inputs="['virtual']", seed=11, init='random',
                rule='proportional', min_dwell=0.0, weight_periodic=1.0, weight_human=0.0,
                weight_events=1.0, credit_delay=0.5, periodic_interval=0.25,
                checkpoint_path=str(checkpoint), checkpoint_interval=1.0)


def learning_config(checkpoint):
    return SelectorConfig(init='random', rule='proportional', min_dwell=0.0, credit_delay=0.5,
                          weights={'periodic': 1.0, 'human': 0.0, 'events': 1.0,
                                   'objective': 0.0, 'emotion': 0.0},
                          reinforcement=ReinforcementConfig(periodic_interval=0.25),
                          checkpoint_path=str(checkpoint), checkpoint_interval=1.0)


def values_at(k):
    return {name: math.sin(0.02 * k * (i + 1) + i) for i, name in enumerate(INTERNAL_VALUES)}


def food_at(k):
    return k % 23 < 4


def test_killed_mid_learning_restart_continues_from_the_last_checkpoint(ros_env, probe, tmp_path):
    checkpoint = tmp_path / 'selector.json'
    log = tmp_path / 'selector.log'
    process = start_selector(ros_env, log, **learning_params(checkpoint))
    try:
        d = Driver(probe, process)
        for k in range(1, 111):                      # 5.5 s of learning, a checkpoint every 1 s
            d.tick(round(k * DT, 6), values_at(k), food=food_at(k), ivs_last=k % 2 == 0)
        process.send_signal(signal.SIGKILL)
        process.wait(timeout=60)
    finally:
        stop(process)
    saved = json.loads(checkpoint.read_text())
    last_tick = 110 * DT
    assert last_tick - 1.0 <= saved['learner']['stamp'] <= last_tick  # lost at most one interval

    # the checkpoint holds exactly what the core learns from the same ticks up to its stamp
    reference = Selector(learning_config(tmp_path / 'reference.json'), seed=11)
    k = 1
    while round(k * DT, 6) <= saved['learner']['stamp'] + 1e-9:
        reference.step(round(k * DT, 6), values_at(k), ReinforcementInput(food=food_at(k)))
        k += 1
    assert np.array_equal(np.array(saved['priorities']), reference.matrix())
    assert not np.allclose(reference.matrix(),
                           Selector(learning_config(tmp_path / 'fresh.json'), seed=11).matrix())

    # restarted, the node continues from the checkpoint: it answers the next ticks as the core does
    probe.received.clear()
    process = start_selector(ros_env, log, **learning_params(checkpoint))
    try:
        d = Driver(probe, process)
        for k in range(111, 151):
            stamp = round(k * DT, 6)
            expected = reference.step(stamp, values_at(k), ReinforcementInput(food=food_at(k)))
            assert d.tick(stamp, values_at(k), food=food_at(k)) == expected
        probe.spin_until(lambda: (probe.received['behaviour']
                                  and probe.received['behaviour'][-1].data == expected),
                         f'the latched behaviour after the restart to be {expected}', process)
        probe.spin_until(lambda: any(abs(stamp_to_sec(m.header.stamp) - 150 * DT) < 1e-6
                                     for m in probe.received['selection']),
                         'the last selection', process)
        process.send_signal(signal.SIGINT)
        process.wait(timeout=60)
        assert process.returncode == 0
    finally:
        stop(process)
    text = log.read_text()
    assert f'continuing from {checkpoint}' in text
    final = json.loads(checkpoint.read_text())  # the clean shutdown saved the latest state
    assert final['learner']['stamp'] == pytest.approx(150 * DT)
    assert np.array_equal(np.array(final['priorities']), reference.matrix())


def test_bad_matrix_file_stops_the_node_naming_the_entry(ros_env, tmp_path):
    bad = tmp_path / 'bad.csv'
    bad.write_text('fatigue,hunger,homesickness,curiosity,behaviour\nvL,vL,vL,vL,moonwalk\n')
    process = start_selector(ros_env, tmp_path / 'bad.log', matrix_file=str(bad))
    assert process.wait(timeout=60) == 1
    text = (tmp_path / 'bad.log').read_text()
    assert f"{bad}: line 2: unknown behaviour 'moonwalk'" in text
    assert 'Traceback' not in text


def sensor_messages(stamp, ranges, v, omega, source='topics'):
    """(topic, message) of one tick of the raw sensors, all stamped `stamp`: the 21 standard
    messages, or with source 'frame' the one `sensors/frame` bundle of the same values."""
    if source == 'frame':
        frame = SensorFrame(stamp=stamp, ranges=np.array(ranges, dtype=float), light_right=100.0,
                            light_ceiling=100.0, v=v, omega=omega)
        return [(TOPIC_SENSOR_FRAME, sensor_frame_msg(frame))]
    out = []
    for i in range(NUM_IR):
        msg = Range(radiation_type=Range.INFRARED, min_range=0.10, max_range=0.80,
                    range=float(ranges[i]))
        msg.header.stamp, msg.header.frame_id = sec_to_stamp(stamp), ir_frame(i)
        out.append((ir_topic(i), msg))
    for topic in (TOPIC_LIGHT_RIGHT, TOPIC_LIGHT_CEILING):
        msg = Illuminance(illuminance=100.0)
        msg.header.stamp = sec_to_stamp(stamp)
        out.append((topic, msg))
    odom = Odometry()
    odom.header.stamp = sec_to_stamp(stamp)
    odom.pose.pose.orientation.w = 1.0
    odom.twist.twist.linear.x, odom.twist.twist.angular.z = v, omega
    out.append((TOPIC_ODOM, odom))
    return out


@pytest.mark.parametrize('sensor_input', ['frame', 'topics'])
def test_objective_from_sensors_and_contacts_in_lockstep(ros_env, probe, tmp_path, sensor_input):
    """All learning inputs (virtual/state, contacts, the SensorFrame) paired by stamp; the
    objective function and the contact event change the priorities exactly as the core computes,
    whether the sensors come as the bundle or as the standard topics."""
    process = start_selector(ros_env, tmp_path / 'selector.log', lockstep='true', min_dwell=0.0,
                             credit_delay=0.0, weight_objective=1.0, weight_events=1.0,
                             weight_human=0.0, sensor_input=sensor_input)
    reference = Selector(
        SelectorConfig(min_dwell=0.0, credit_delay=0.0,
                       weights={'objective': 1.0, 'events': 1.0, 'human': 0.0}), seed=0)
    try:
        d = Driver(probe, process)
        publishers = {
            topic: probe.publisher(type(msg), topic, SENSOR_PUB)
            for topic, msg in sensor_messages(0.0, [1.0] * NUM_IR, 0.0, 0.0, sensor_input)
        }
        publishers[TOPIC_CONTACTS] = probe.publisher(Contacts, TOPIC_CONTACTS, SENSOR_PUB)
        probe.spin_until(lambda: all(p.get_subscription_count() for p in publishers.values()),
                         'the sensor subscriptions', process)
        ticks = [  # (ranges, v, omega, contact count, in contact)
            ([1.0] * NUM_IR, 0.2, 0.0, 0.0, 0.0),
            ([0.2] + [math.inf] * (NUM_IR - 1), 0.1, 0.8, 0.0, 0.0),
            ([-math.inf] * NUM_IR, 0.0, 1.5, 1.0, 1.0),
            ([0.15] * NUM_IR, -0.1, 0.0, 1.0, 1.0),
        ]
        for k, (ranges, v, omega, count, touching) in enumerate(ticks):
            stamp = 2.0 + k * DT

            def sensors():
                for topic, msg in sensor_messages(stamp, ranges, v, omega, sensor_input):
                    publishers[topic].publish(msg)
                publishers[TOPIC_CONTACTS].publish(
                    contacts_msg(sec_to_stamp(stamp), count, touching > 0.5))
            got = d.tick(stamp, CALM, food=False, extra=sensors)
            expected = reference.step(stamp, CALM, ReinforcementInput(
                food=False, home=False, contact_count=count, in_contact=touching > 0.5,
                # float32, as Range and the bundle carry them
                ranges=np.array(ranges, dtype=np.float32).astype(float),
                v=v, omega=omega))
            assert got == expected
            assert np.allclose(d.selections(stamp)[-1].priorities, reference.decision.priorities,
                               rtol=0.0, atol=1e-9)
        # the objective and the contact did punish
        assert reference.decision.priorities.min() < 100.0 - 0.1
    finally:
        stop(process)


def set_parameters(probe, process, atomically=False, **values):
    """Set parameters of the running selector through its parameter services, as `ros2 param set`
    does; returns the SetParametersResult of each (atomically: one for all)."""
    client = AsyncParameterClient(probe.node, 'selector')
    probe.spin_until(client.services_are_ready, 'the parameter services', process)
    method = client.set_parameters_atomically if atomically else client.set_parameters
    future = method([Parameter(name, value=value) for name, value in values.items()])
    probe.spin_until(future.done, 'the answer of set_parameters', process)
    return [future.result().result] if atomically else future.result().results


def all_escape(path, axes=('fatigue', 'hunger', 'homesickness', 'curiosity')):
    """An assignment CSV over `axes` giving escape to every box."""
    rows = [','.join(list(axes) + ['behaviour'])]
    rows += [','.join(list(levels) + ['escape'])
             for levels in MatrixLayout(axes, LEVELS, ('escape',)).all_box_levels()]
    path.write_text('\n'.join(rows) + '\n')
    return str(path)


def test_setting_matrix_file_loads_it_into_the_running_selector(ros_env, probe, tmp_path):
    process = start_selector(ros_env, tmp_path / 'selector.log', min_dwell=0.0)
    try:
        d = Driver(probe, process)
        assert d.tick(1.0, CALM) == 'braitenberg_3b'                      # Fig. 10
        assert list(d.selections(1.0)[-1].priorities)[2] == 100.0
        path = all_escape(tmp_path / 'escape.csv')
        (result,) = set_parameters(probe, process, matrix_file=path)
        assert result.successful, result.reason
        assert d.tick(2.0, CALM) == 'escape'
        priorities = list(d.selections(2.0)[-1].priorities)
        escape = list(d.selections(2.0)[-1].behaviours).index('escape')
        assert priorities[escape] == 100.0 and sorted(set(priorities)) == [10.0, 100.0]
        probe.spin_until(lambda: any(np.array(m.data).reshape(256, 10)[:, escape].min() == 100.0
                                     for m in probe.received['selector/matrix']),
                         'the loaded matrix', process)
    finally:
        stop(process)
    log = (tmp_path / 'selector.log').read_text()
    assert f'matrix_file loaded (replace): all 256 boxes replaced from {path}' in log


def test_a_matrix_file_that_does_not_fit_is_refused_and_the_matrix_kept(ros_env, probe, tmp_path):
    process = start_selector(ros_env, tmp_path / 'selector.log', min_dwell=0.0)
    try:
        d = Driver(probe, process)
        assert d.tick(1.0, CALM) == 'braitenberg_3b'
        path = all_escape(tmp_path / 'three_axes.csv', axes=('fatigue', 'hunger', 'homesickness'))
        (result,) = set_parameters(probe, process, matrix_file=path)
        assert not result.successful
        assert 'differ from the configured axes' in result.reason and path in result.reason
        (result,) = set_parameters(probe, process, atomically=True,
                                   matrix_file=all_escape(tmp_path / 'good.csv'),
                                   reload_mode='merge')
        assert not result.successful and 'reload_mode must be one of' in result.reason
        assert d.tick(2.0, CALM) == 'braitenberg_3b'                      # the old matrix goes on
        client = AsyncParameterClient(probe.node, 'selector')
        future = client.get_parameters(['matrix_file', 'reload_mode'])
        probe.spin_until(future.done, 'get_parameters', process)
        assert [v.string_value for v in future.result().values] == ['', 'replace']
    finally:
        stop(process)
    assert 'matrix_file refused' in (tmp_path / 'selector.log').read_text()


def test_a_som_partition_in_the_node_answers_as_the_core(ros_env, probe, tmp_path):
    """partition:=som reaches the core by the node's parameters: same units, labels, behaviours."""
    params = dict(lockstep='true', learning_inputs="['virtual']", seed=5, init='random',
                  rule='proportional', min_dwell=0.0, partition='som', som_units=16,
                  weight_events=1.0, credit_delay=0.0)
    process = start_selector(ros_env, tmp_path / 'som.log', **params)
    config = SelectorConfig(init='random', rule='proportional', min_dwell=0.0, partition='som',
                            som_units=16, credit_delay=0.0)
    reference = Selector(config, seed=5)
    try:
        d = Driver(probe, process)
        for k in range(20):
            values = dict(CALM, fatigue=0.9 * math.sin(0.3 * k), hunger=0.5 * math.cos(0.2 * k))
            stamp = round(1.0 + DT * k, 6)
            expected = reference.step(stamp, values, ReinforcementInput(food=k % 7 == 3))
            assert d.tick(stamp, values, food=k % 7 == 3) == expected
            assert probe.received['selector/box'][-1].data == reference.decision.box_label
        assert reference.decision.box_label.startswith('unit ')
        info = json.loads(probe.received['selector/matrix_info'][-1].data)
        assert (info['policy'], info['partition'], info['behaviours']) == (
            'matrix', 'som', list(reference.layout.behaviours))
        last = probe.received['selection'][-1]
        assert list(last.priorities) == pytest.approx(reference.decision.priorities.tolist())
        probe.spin_until(lambda: probe.received['selector/matrix'], 'the matrix snapshot', process)
        assert ([(dim.label, dim.size)
                 for dim in probe.received['selector/matrix'][-1].layout.dim]
                == [('box', 16), ('behaviour', 10)])
    finally:
        stop(process)


def test_a_som_partition_refuses_fig10_and_stops_the_node(ros_env, tmp_path):
    process = start_selector(ros_env, tmp_path / 'som.log', partition='som')
    assert process.wait(timeout=60) == 1
    text = (tmp_path / 'som.log').read_text()
    assert 'partition=som cannot start from Fig. 10' in text and 'Traceback' not in text

"""The graph's own messages (emobot_interfaces) carry what the cores compute (docs/interfaces.md).

Converted both ways by emobot_common.ros.convert, and through the CDR
serialisation DDS uses, a sensor frame must keep every value, the REP 117
infinities and nan included, and come out as emobot_common.sensor_frame.as_carried
says (what the headless closed loop computes on); the other snapshots must keep
their values; malformed ones are refused with a message.
"""
import math

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message

from emobot_common import contract
from emobot_common.ros.convert import (
    contacts_msg,
    contacts_values,
    internal_values,
    internal_values_msg,
    sec_to_stamp,
    selection_msg,
    selection_weights,
    sensor_frame_from_msg,
    sensor_frame_msg,
    stamp_to_sec,
    virtual_sensors_msg,
    virtual_values,
)
from emobot_common.sensor_frame import SensorFrame, as_carried, carried_stamp
from emobot_interfaces.msg import (
    Contacts,
    InternalValues,
    Selection,
    VirtualSensors,
)

SCALARS = ('light_right', 'light_ceiling', 'x', 'y', 'yaw', 'v', 'omega')


def a_frame(stamp=12.35):
    ranges = np.linspace(0.1, 0.8, contract.NUM_IR)
    ranges[3], ranges[7], ranges[11] = math.inf, -math.inf, math.nan
    ranges[0] = 0.123456789012345     # not a float32: the message rounds it as Range would
    return SensorFrame(stamp=stamp, ranges=ranges, light_right=431.5, light_ceiling=17.25, x=1.5,
                       y=-2.25, yaw=-3.1, v=0.2, omega=-1.675)


def assert_same_frame(got, want):
    assert got.stamp == want.stamp
    assert np.array_equal(got.ranges, want.ranges, equal_nan=True), (got.ranges, want.ranges)
    for name in SCALARS:
        assert getattr(got, name) == getattr(want, name), name


def wire(msg):
    return deserialize_message(serialize_message(msg), type(msg))


def test_a_frame_survives_the_message_and_its_serialisation_as_carried_says():
    frame = a_frame()
    msg = sensor_frame_msg(frame)
    assert msg.header.frame_id == contract.FRAME_BASE
    back = sensor_frame_from_msg(wire(msg))
    assert_same_frame(back, as_carried(frame))
    assert math.isinf(back.ranges[3]) and back.ranges[3] > 0
    assert math.isinf(back.ranges[7]) and back.ranges[7] < 0
    assert math.isnan(back.ranges[11])
    assert (back.ranges[0] != 0.123456789012345
            and back.ranges[0] == pytest.approx(0.123456789, rel=1e-7))


@pytest.mark.parametrize('t', [0.0, 0.05, 12.35, 1234.5678901234, 0.9999999999])
def test_carried_stamps_are_what_a_node_reads_back(t):
    assert carried_stamp(t) == stamp_to_sec(sec_to_stamp(t))


def test_the_given_stamp_is_used_as_is():
    stamp = sec_to_stamp(99.95)
    msg = sensor_frame_msg(a_frame(stamp=1.0), stamp)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (99, 950_000_000)


def test_a_frame_message_carries_the_rangers_of_its_robot():
    """float32[]: 18 on the EMOBOT robot, 5 on the five-sensor robot, each value as float32."""
    for count in (contract.NUM_IR, 5):
        ranges = np.linspace(0.1, 0.8, count)
        back = sensor_frame_from_msg(wire(sensor_frame_msg(SensorFrame(stamp=1.0, ranges=ranges))))
        assert back.ranges.shape == (count,)
        assert np.array_equal(back.ranges, ranges.astype(np.float32).astype(float))


def test_the_virtual_sensors_keep_their_values():
    values = dict(active=True, food=False, home=True, distraction=False, active_level=0.5,
                  food_level=70.25, home_level=math.nan, distraction_level=0.125)
    back = virtual_values(wire(virtual_sensors_msg(3.5, values)))
    assert back['active'] == 1.0 and back['food'] == 0.0 and back['home'] == 1.0
    assert (back['active_level'] == 0.5 and back['food_level'] == 70.25
            and math.isnan(back['home_level']))


def test_internal_values_keep_names_values_and_value_set():
    msg = wire(internal_values_msg(1.0, 'emobot', contract.INTERNAL_VALUES,
                                   [0.1 * k - 0.4 for k in range(8)]))
    assert msg.value_set == 'emobot' and internal_values(msg)['hunger'] == 0.1 - 0.4
    msg.values = msg.values[:-1]
    with pytest.raises(ValueError, match='ivs/state has 8 names but 7 values'):
        internal_values(msg)


def test_a_selection_carries_weights_box_and_priorities():
    msg = wire(selection_msg(2.0, ('forward', 'escape'), (0.0, 1.0), 'escape',
                             ('fatigue', 'hunger'), (0, 3), np.array([97.5, 99.0])))
    assert selection_weights(msg) == {'forward': 0.0, 'escape': 1.0}
    assert (msg.behaviour == 'escape'
            and list(msg.levels) == [Selection.LEVEL_VERY_LOW, Selection.LEVEL_VERY_HIGH])
    assert list(msg.priorities) == [97.5, 99.0]
    msg.weights = [1.0]
    with pytest.raises(ValueError, match='selection with 2 behaviours and 1 weights'):
        selection_weights(msg)


def test_contacts_keep_count_and_touch():
    back = contacts_values(wire(contacts_msg(sec_to_stamp(1.0), 7, True)))
    assert back == {'count': 7.0, 'in_contact': 1.0}
    assert isinstance(Contacts().count, int) and isinstance(VirtualSensors().food, bool)
    assert isinstance(InternalValues().names, list)

"""The `sensors/frame` bundle: one JointState a tick carries a whole SensorFrame (docs/interfaces.md).

Converted both ways by emobot_common.ros.convert, and through the CDR
serialisation DDS uses, the bundle must keep every value, the REP 117
infinities and nan included; a malformed bundle is refused with a message.
"""
import math

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState

from emobot_common import contract
from emobot_common.ros.convert import sec_to_stamp, sensor_frame_from_msg, sensor_frame_msg
from emobot_common.sensor_frame import SensorFrame

SCALARS = ('light_right', 'light_ceiling', 'x', 'y', 'yaw', 'v', 'omega')


def a_frame(stamp=12.35):
    ranges = np.linspace(0.1, 0.8, contract.NUM_IR)
    ranges[3], ranges[7], ranges[11] = math.inf, -math.inf, math.nan
    ranges[0] = 0.123456789012345     # not a float32: the bundle rounds it as Range would
    return SensorFrame(stamp=stamp, ranges=ranges, light_right=431.5, light_ceiling=17.25, x=1.5, y=-2.25,
                       yaw=-3.1, v=0.2, omega=-1.675)


def assert_same_frame(got, want, ranges_as_float32=True):
    assert got.stamp == pytest.approx(want.stamp, abs=1e-9)
    expected = np.asarray(want.ranges, dtype=np.float32).astype(float) if ranges_as_float32 else want.ranges
    assert np.array_equal(got.ranges, expected, equal_nan=True), (got.ranges, expected)
    for name in SCALARS:
        assert getattr(got, name) == getattr(want, name), name


def test_the_names_are_the_contract_order():
    names = contract.SENSOR_FRAME_NAMES
    assert len(names) == contract.NUM_IR + 7 and len(set(names)) == len(names)
    assert names[:contract.NUM_IR] == tuple(f'ir_{i:02d}' for i in range(contract.NUM_IR))
    assert names[contract.NUM_IR:] == ('light_right', 'light_ceiling') + contract.SENSOR_FRAME_ODOM


def test_a_frame_survives_the_message_and_its_serialisation():
    frame = a_frame()
    msg = sensor_frame_msg(frame)
    assert list(msg.name) == list(contract.SENSOR_FRAME_NAMES)
    assert msg.header.frame_id == contract.FRAME_BASE
    assert_same_frame(sensor_frame_from_msg(msg), frame)
    wire = deserialize_message(serialize_message(msg), JointState)
    back = sensor_frame_from_msg(wire)
    assert_same_frame(back, frame)
    assert math.isinf(back.ranges[3]) and back.ranges[3] > 0
    assert math.isinf(back.ranges[7]) and back.ranges[7] < 0
    assert math.isnan(back.ranges[11])
    assert back.ranges[0] != 0.123456789012345 and back.ranges[0] == pytest.approx(0.123456789, rel=1e-7)


def test_the_given_stamp_is_used_as_is():
    stamp = sec_to_stamp(99.95)
    msg = sensor_frame_msg(a_frame(stamp=1.0), stamp)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (99, 950_000_000)


def test_names_in_another_order_are_read_by_name():
    frame = a_frame()
    msg = sensor_frame_msg(frame)
    pairs = list(zip(msg.name, msg.position))[::-1]
    msg.name = [name for name, _ in pairs]
    msg.position = [value for _, value in pairs]
    assert_same_frame(sensor_frame_from_msg(msg), frame)


@pytest.mark.parametrize('change, message', [
    (lambda m: setattr(m, 'position', list(m.position)[:-1]), '25 names but 24 values'),
    (lambda m: (setattr(m, 'name', list(m.name)[:-1]), setattr(m, 'position', list(m.position)[:-1])),
     "lacks ['odom_omega']"),
    (lambda m: setattr(m, 'name', ['ir_00'] * len(m.name)), 'lacks'),
    (lambda m: (setattr(m, 'name', []), setattr(m, 'position', [])), 'lacks'),
])
def test_a_malformed_bundle_is_refused_with_a_message(change, message):
    msg = sensor_frame_msg(a_frame())
    change(msg)
    with pytest.raises(ValueError, match='sensors/frame') as error:
        sensor_frame_from_msg(msg)
    assert message in str(error.value)

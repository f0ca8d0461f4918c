"""The virtual sensors core: thresholds, hysteresis, sensory memory, habituation, bad readings."""
import math

import numpy as np
import pytest

from emobot_common.contract import IR_MAX_RANGE, IR_MIN_RANGE, NUM_IR
from emobot_common.sensor_frame import SensorFrame

from emobot_sensors.parameters import DEFAULTS, PARAMETERS
from emobot_sensors.virtual_sensors import (
    SNAPSHOT_NAMES,
    Habituation,
    Hysteresis,
    SensoryMemory,
    VirtualSensors,
    motion_level,
    nearness,
)

PARAMS = {
    **DEFAULTS, 'active_on_level': 0.1, 'active_off_level': 0.05, 'food_on_lux': 50.0,
    'food_off_lux': 30.0, 'home_on_lux': 100.0, 'home_off_lux': 60.0,
    'distraction_light_weight': 0.0, 'distraction_memory': 0.5, 'distraction_interval': 0.1,
    'distraction_floor': 0.05, 'distraction_share': 0.02, 'distraction_habituation': 1e4
}


def frame(stamp, **fields):
    return SensorFrame(stamp=stamp, **fields)


def test_nearness_maps_the_reliable_range_to_one_through_zero_and_everything_else_to_nothing_seen():  # noqa: E501
    ranges = [0.10, 0.45, 0.80, 0.05, 0.95, math.inf, -math.inf, math.nan]
    assert nearness(ranges) == pytest.approx([1.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])


def test_nearness_matches_the_array_formula():
    rng = np.random.default_rng(3)
    r = rng.uniform(-0.2, 1.2, 5000)
    r[rng.random(r.size) < 0.05] = math.nan
    r[rng.random(r.size) < 0.05] = math.inf
    r[rng.random(r.size) < 0.05] = -math.inf
    with np.errstate(invalid='ignore'):
        valid = np.isfinite(r) & (r >= IR_MIN_RANGE) & (r <= IR_MAX_RANGE)
    expected = np.where(valid, (IR_MAX_RANGE - np.where(valid, r, IR_MAX_RANGE))
                        / (IR_MAX_RANGE - IR_MIN_RANGE), 0.0)
    assert nearness(r) == expected.tolist()


def test_active_from_the_motion_level_with_hysteresis():
    core = VirtualSensors(PARAMS)
    assert not core.update(frame(0.0, v=0.019, omega=-0.1)).active       # below 10 %: not yet
    assert core.update(frame(0.1, v=-0.03)).active                       # reversing counts
    assert core.update(frame(0.2, v=0.012)).active                       # slowing to 6 %: still on
    assert not core.update(frame(0.3, v=0.009)).active                   # below 5 %: off
    assert core.update(frame(0.4, omega=-0.2)).active                    # turning on the spot too
    assert not core.update(frame(0.5, v=math.nan, omega=math.inf)).active
    assert motion_level(0.1, 0.0) == pytest.approx(0.5)                  # half the nominal 0.2 m/s
    assert motion_level(0.0, -math.radians(48)) == pytest.approx(0.5)    # half the nominal 96°/s
    assert motion_level(math.nan, math.nan) == 0.0


def test_food_switches_with_hysteresis_and_holds_through_a_bad_reading():
    core = VirtualSensors(PARAMS)
    lux = [10, 49, 50, 40, 31, math.nan, 29, 45, 60]
    food = [core.update(frame(0.1 * k, light_right=value)).food for k, value in enumerate(lux)]
    assert food == [False, False, True, True, True, True, False, False, True]
    reading = core.update(frame(1.0, light_right=math.inf))
    assert reading.food and math.isnan(reading.food_level)


def test_home_from_the_ceiling_light_with_hysteresis():
    core = VirtualSensors(PARAMS)
    lux = [99.0, 100.0, 70.0, 95.0, 61.0, 59.0, 99.0, 150.0, 20.0]
    assert [core.update(frame(0.1 * k, light_ceiling=v)).home for k, v in enumerate(lux)] \
        == [False, True, True, True, True, False, False, True, False]
    assert core.update(frame(1.0, light_ceiling=120.0)).home_level == 120.0


def test_distraction_is_a_pattern_not_seen_within_the_memory():
    core = VirtualSensors(PARAMS)
    quiet = np.full(NUM_IR, math.inf)
    # nothing remembered yet
    assert core.update(frame(0.0, ranges=quiet.copy())).distraction_level == 0.0
    moved = quiet.copy()
    moved[:3] = 0.45                                  # three sensors see something at nearness 0.5
    reading = core.update(frame(0.1, ranges=moved))
    # in units of the floor
    assert reading.distraction_level == pytest.approx(3 * 0.5 / NUM_IR / 0.05)
    assert reading.distraction                        # novelty 0.083 above the threshold 0.05
    held = [core.update(frame(0.1 * k, ranges=moved.copy())) for k in range(2, 5)]
    assert all(r.distraction_level == 0.0 for r in held)                # remembered since t = 0.1
    assert not held[-1].distraction
    later = [core.update(frame(0.3 + 0.1 * k, ranges=quiet.copy())) for k in range(1, 8)]
    assert later[0].distraction_level == 0.0  # the quiet pattern of t = 0 is still remembered ...
    core = VirtualSensors(PARAMS)
    core.update(frame(0.0, ranges=quiet.copy()))
    for k in range(1, 8):
        core.update(frame(0.1 * k, ranges=moved.copy()))
    # ... but forgotten 0.5 s later
    assert core.update(frame(0.8, ranges=quiet.copy())).distraction


def test_the_light_sensors_are_part_of_the_pattern():
    core = VirtualSensors({**PARAMS, 'distraction_light_weight': 0.25})
    core.update(frame(0.0, light_right=20.0))
    # a food light in view: 0.4 -> 1.0 of food_on_lux
    reading = core.update(frame(0.1, light_right=50.0))
    assert reading.distraction_level == pytest.approx(0.25 * 0.6 / 0.05)


def test_sensory_memory_forgets_and_starts_afresh_when_time_goes_back():
    memory = SensoryMemory(span=1.0, interval=0.5)
    assert memory.update(5.0, np.zeros(2)) == 0.0
    assert memory.update(5.5, np.ones(2)) == 1.0
    assert memory.update(5.6, np.ones(2)) == 0.0          # stored at 5.5
    assert memory.update(6.2, np.zeros(2)) == 1.0         # the zeros of 5.0 are forgotten at 6.0
    assert memory.update(0.0, np.ones(2)) == 0.0          # time went back: nothing remembered
    with pytest.raises(ValueError):
        SensoryMemory(span=0.5, interval=1.0)


def test_habituation_holds_the_share_of_distracting_ticks_in_any_world():
    """Whatever the novelty's scale (bare room or cluttered), about `share` of ticks distract."""
    for scale in (0.03, 0.3):
        rng = np.random.default_rng(1)
        habit, on = Habituation(share=0.02, time_constant=60.0, floor=0.01), False
        states = []
        for k in range(200000):
            level = habit.update(0.05 * k, scale * rng.exponential(), on)
            on = level >= 1.0
            states.append(on)
        assert np.mean(states[50000:]) == pytest.approx(0.02, rel=0.15), scale
        assert habit.threshold > scale                         # it adapted to the scale


def test_habituation_never_goes_below_the_floor():
    habit = Habituation(share=0.02, time_constant=10.0, floor=0.05)
    for k in range(10000):
        level = habit.update(0.05 * k, 0.01, False)            # noise only, never distracting
    assert habit.threshold == 0.05 and level == pytest.approx(0.2)


def test_readings_outside_the_reliable_range_count_as_nothing_seen_not_as_distances():
    core = VirtualSensors(PARAMS)
    ranges = np.full(NUM_IR, math.inf)
    core.update(frame(0.0, ranges=ranges))
    bad = np.array([math.nan, -math.inf, 0.02, 5.0] + [math.inf] * (NUM_IR - 4))
    assert core.update(frame(0.1, ranges=bad)).distraction_level == 0.0


def test_hysteresis_refuses_an_off_threshold_above_the_on_threshold():
    with pytest.raises(ValueError):
        Hysteresis(on=10.0, off=20.0)
    for name, value in (('food_off_lux', 80.0), ('home_off_lux', 200.0), ('active_off_level', 0.5),
                        ('distraction_off_level', 2.0)):
        with pytest.raises(ValueError, match=name):
            VirtualSensors({**PARAMS, name: value})


def test_snapshot_order_is_the_sensors_then_their_levels():
    assert SNAPSHOT_NAMES == ('active', 'food', 'home', 'distraction',
                              'active_level', 'food_level', 'home_level', 'distraction_level')
    reading = VirtualSensors(PARAMS).update(frame(0.0, v=0.1, light_right=70.0, light_ceiling=5.0))
    assert reading.snapshot() == [1.0, 1.0, 0.0, 0.0, pytest.approx(0.5), 70.0, 5.0, 0.0]


def test_the_parameter_table_is_complete_and_consistent():
    for entry in PARAMETERS:
        assert entry.min <= entry.default <= entry.max and entry.description
    for name, unit in (('active', 'level'), ('food', 'lux'), ('home', 'lux'),
                       ('distraction', 'level')):
        assert DEFAULTS[f'{name}_off_{unit}'] <= DEFAULTS[f'{name}_on_{unit}']
    VirtualSensors(DEFAULTS)

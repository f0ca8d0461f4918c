"""The virtual sensors core: thresholds, hysteresis, the IR change window and bad readings."""
import math

import numpy as np
import pytest

from emobot_common.contract import NUM_IR
from emobot_common.sensor_frame import SensorFrame
from emobot_sensors.parameters import DEFAULTS, PARAMETERS
from emobot_common.tick_cache import TickCache
from emobot_sensors.virtual_sensors import (SNAPSHOT_NAMES, ChangeWindow, Hysteresis, VirtualSensors, motion_level,
                                            nearness)

PARAMS = {**DEFAULTS, 'active_speed_threshold': 0.02, 'active_turn_threshold': 0.1, 'food_on_lux': 50.0,
          'food_off_lux': 30.0, 'home_lux': 100.0, 'distraction_window': 0.5, 'distraction_threshold': 0.05}


def frame(stamp, **fields):
    return SensorFrame(stamp=stamp, **fields)


def test_nearness_maps_the_reliable_range_to_one_through_zero_and_everything_else_to_nothing_seen():
    ranges = [0.10, 0.45, 0.80, 0.05, 0.95, math.inf, -math.inf, math.nan]
    assert nearness(ranges) == pytest.approx([1.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])


def test_active_from_speed_or_turn_rate_above_its_threshold():
    core = VirtualSensors(PARAMS)
    assert not core.update(frame(0.0, v=0.02, omega=-0.1)).active        # at the thresholds: not yet
    assert core.update(frame(0.1, v=-0.03)).active                       # reversing counts
    assert core.update(frame(0.2, omega=-0.2)).active                    # turning on the spot counts
    assert not core.update(frame(0.3, v=math.nan, omega=math.inf)).active
    assert motion_level(0.1, 0.0) == pytest.approx(0.5)                  # half the nominal 0.2 m/s
    assert motion_level(0.0, -math.radians(48)) == pytest.approx(0.5)    # half the nominal 96 deg/s
    assert motion_level(math.nan, math.nan) == 0.0


def test_food_switches_with_hysteresis_and_holds_through_a_bad_reading():
    core = VirtualSensors(PARAMS)
    lux = [10, 49, 50, 40, 31, math.nan, 29, 45, 60]
    food = [core.update(frame(0.1 * k, light_right=value)).food for k, value in enumerate(lux)]
    assert food == [False, False, True, True, True, True, False, False, True]
    reading = core.update(frame(1.0, light_right=math.inf))
    assert reading.food and math.isnan(reading.food_level)


def test_home_from_the_ceiling_light():
    core = VirtualSensors(PARAMS)
    assert [core.update(frame(0.1 * k, light_ceiling=v)).home for k, v in enumerate([99.0, 100.0, 150.0, 20.0])] \
        == [False, True, True, False]
    assert core.update(frame(1.0, light_ceiling=120.0)).home_level == 120.0


def test_distraction_is_the_mean_change_of_the_ir_nearness_over_the_window():
    core = VirtualSensors(PARAMS)
    quiet = np.full(NUM_IR, math.inf)
    assert core.update(frame(0.0, ranges=quiet.copy())).distraction_level == 0.0
    moved = quiet.copy()
    moved[:3] = 0.45                                  # three sensors see something at nearness 0.5
    reading = core.update(frame(0.1, ranges=moved))
    assert reading.distraction_level == pytest.approx(3 * 0.5 / NUM_IR)
    assert reading.distraction                        # 0.0833 > 0.05
    held = [core.update(frame(0.1 * k, ranges=moved.copy())) for k in range(2, 8)]
    assert held[2].distraction                        # t = 0.4: the empty reading of t = 0 is still in the window
    assert held[-1].distraction_level == 0.0          # t = 0.7: only unchanged readings left
    assert not held[-1].distraction


def test_readings_outside_the_reliable_range_count_as_nothing_seen_not_as_distances():
    core = VirtualSensors(PARAMS)
    ranges = np.full(NUM_IR, math.inf)
    core.update(frame(0.0, ranges=ranges))
    bad = np.array([math.nan, -math.inf, 0.02, 5.0] + [math.inf] * (NUM_IR - 4))
    assert core.update(frame(0.1, ranges=bad)).distraction_level == 0.0


def test_change_window_restarts_when_time_goes_back():
    window = ChangeWindow(1.0)
    window.update(5.0, np.zeros(2))
    assert window.update(5.5, np.ones(2)) == 1.0
    assert window.update(0.0, np.ones(2)) == 0.0


def test_hysteresis_refuses_an_off_threshold_above_the_on_threshold():
    with pytest.raises(ValueError):
        Hysteresis(on=10.0, off=20.0)
    with pytest.raises(ValueError, match='food_off_lux'):
        VirtualSensors({**PARAMS, 'food_off_lux': 80.0})


def test_snapshot_order_is_the_sensors_then_their_levels():
    assert SNAPSHOT_NAMES == ('active', 'food', 'home', 'distraction',
                              'active_level', 'food_level', 'home_level', 'distraction_level')
    reading = VirtualSensors(PARAMS).update(frame(0.0, v=0.1, light_right=70.0, light_ceiling=5.0))
    assert reading.snapshot() == [1.0, 1.0, 0.0, 0.0, pytest.approx(0.5), 70.0, 5.0, 0.0]


def test_the_parameter_table_is_complete_and_consistent():
    for entry in PARAMETERS:
        assert entry['min'] <= entry['default'] <= entry['max'] and entry['description']
    assert DEFAULTS['food_off_lux'] <= DEFAULTS['food_on_lux']
    VirtualSensors(DEFAULTS)


def test_tick_cache_keeps_the_last_outputs_only():
    cache = TickCache(size=2)
    cache.put(1.0, 'a')
    cache.put(2.0, 'b')
    assert cache.get(1.0) == 'a'
    cache.put(3.0, 'c')
    assert cache.get(1.0) is None and cache.get(2.0) == 'b' and cache.get(3.0) == 'c'


def test_a_change_stays_in_the_window_for_one_window_length_at_any_rate():
    for rate in (10, 20, 50):
        window = ChangeWindow(1.0)
        levels = [window.update(k / rate, np.array([float(k >= rate)])) for k in range(3 * rate)]
        seen = [k / rate for k, level in enumerate(levels) if level == 1.0]
        # the reading changed between t = 1 - 1/rate and t = 1; the frame before the change leaves
        # the window (t - 1 s, t] at t = 2 - 1/rate
        assert seen[0] == pytest.approx(1.0) and seen[-1] == pytest.approx(2.0 - 2.0 / rate)
        assert len(seen) == rate - 1

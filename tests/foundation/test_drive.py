"""The drive rules shared by the simulator and the hardware driver (emobot_common.drive)."""
import math

import pytest

from emobot_common.drive import CommandGate, track_speeds


def test_a_stale_command_stops_the_robot_and_is_counted_once():
    gate = CommandGate(max_speed=0.2, max_turn_rate=1.7, timeout=0.5)
    assert gate.command(0.0) == (0.0, 0.0)
    assert gate.offer(0.1, 0.2, now=1.0) is None
    assert gate.command(1.5) == (0.1, 0.2)
    assert gate.command(1.51) == (0.0, 0.0)
    assert gate.command(3.0) == (0.0, 0.0)
    assert gate.timeouts == 1


def test_clear_drops_the_held_command():
    gate = CommandGate(max_speed=0.2, max_turn_rate=1.7, timeout=0.5)
    gate.offer(0.1, 0.1, now=4.0)
    gate.clear()
    assert gate.command(4.0) == (0.0, 0.0)


@pytest.mark.parametrize('v, omega', [(math.nan, 0.0), (0.0, math.inf), (2.5, 0.0), (0.0, -20.0)])
def test_non_finite_and_absurd_commands_are_refused_and_the_last_is_held(v, omega):
    gate = CommandGate(max_speed=0.2, max_turn_rate=1.7, timeout=0.5)
    gate.offer(0.15, 0.0, now=0.0)
    assert gate.offer(v, omega, now=0.1) is not None
    assert gate.command(0.2) == (0.15, 0.0)
    assert gate.refused == 1


def test_track_speeds_keep_the_curvature_when_a_track_saturates():
    left, right = track_speeds(0.2, math.radians(96), track_width=0.3, max_track_speed=0.3)
    assert max(abs(left), abs(right)) == pytest.approx(0.3)
    assert (right - left) / 0.3 / ((left + right) / 2) == pytest.approx(math.radians(96) / 0.2)

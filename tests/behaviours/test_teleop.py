"""Teleoperation without DDS: the keys of teleop_keyboard, the override's freshness, and the safety
layer holding a teleoperated command back from a wall (synthetic frames and the simulator's
headless core)."""
import math

import numpy as np
import pytest

from emobot_common.robot_model import load_robot

from beh_scenario import run, world
from emobot_behaviours.bank import BehaviourBank
from emobot_behaviours.override import Override
from emobot_behaviours.twist_keys import HOLONOMIC_KEYS, MOVE_KEYS, TwistKeys, banner
from emobot_sim.clearance import clearance
from test_bank_unit import frame, front_wall

ROBOT = load_robot()
GAINS = BehaviourBank().gains


# --- the keys ---------------------------------------------------------------------------------

def test_the_move_keys_are_teleop_twist_keyboards_without_the_holonomic_ones():
    keys = TwistKeys(speed=0.2, turn=1.0)
    expected = {'i': (0.2, 0.0), 'o': (0.2, -1.0), 'j': (0.0, 1.0), 'l': (0.0, -1.0),
                'u': (0.2, 1.0), ',': (-0.2, 0.0), '.': (-0.2, 1.0), 'm': (-0.2, -1.0)}
    assert set(MOVE_KEYS) == set(expected)
    for key, command in expected.items():
        assert keys.handle(key, 0.0) == (pytest.approx(command), None), key
    for key in ('k', ' ', 'a'):
        keys.handle('i', 0.0)
        assert keys.handle(key, 0.0) == ((0.0, 0.0), None), key
    for key in HOLONOMIC_KEYS:
        command, line = keys.handle(key, 0.0)
        assert command == (0.0, 0.0) and 'holonomic' in line
    assert 'u    i    o' in banner(keys) and 'no holonomic keys' in banner(keys)


def test_the_speed_keys_scale_by_ten_percent():
    keys = TwistKeys(speed=0.2, turn=1.0)
    assert keys.handle('q', 0.0) == (None, 'currently:\tspeed 0.220 m/s\tturn 1.100 rad/s')
    keys.handle('z', 0.0)
    assert (keys.speed, keys.turn) == pytest.approx((0.2 * 1.1 * 0.9, 1.1 * 0.9))
    keys = TwistKeys(speed=0.2, turn=1.0)
    for key, expected in (('w', (0.22, 1.0)), ('x', (0.198, 1.0)), ('e', (0.198, 1.1)),
                          ('c', (0.198, 0.99))):
        keys.handle(key, 0.0)
        assert (keys.speed, keys.turn) == pytest.approx(expected), key
    # the next move key uses the new sizes
    assert keys.handle('u', 0.0)[0] == pytest.approx((0.198, 0.99))


def test_a_key_holds_its_command_for_key_timeout_and_a_repeat_renews_it():
    keys = TwistKeys(speed=0.2, turn=1.0, key_timeout=0.6)
    assert keys.repeat(0.0) is None                                 # no key yet
    keys.handle('i', 10.0)
    assert keys.repeat(10.3) == (0.2, 0.0) and keys.repeat(10.6) == (0.2, 0.0)
    keys.handle('i', 10.5)                                          # the terminal repeats the key
    assert keys.repeat(11.0) == (0.2, 0.0)
    assert keys.repeat(11.2) is None and keys.repeat(11.0) is None  # let go: lapsed, and stays so
    keys.handle('k', 20.0)
    assert keys.repeat(20.5) == (0.0, 0.0)                          # k: standing still is held too
    keys.handle('q', 30.0)
    assert keys.repeat(30.1) is None                                # a speed key does not drive


@pytest.mark.parametrize('bad', [{'speed': 0.0}, {'turn': -1.0}, {'key_timeout': math.nan}])
def test_bad_sizes_are_refused(bad):
    with pytest.raises(ValueError, match=next(iter(bad))):
        TwistKeys(**bad)


# --- the override -----------------------------------------------------------------------------

def test_the_override_is_fresh_for_its_timeout_of_wall_time():
    override = Override(0.5)
    assert override.take(0.0) == (None, None)
    override.offer(0.1, -0.2, 100.0)
    assert override.take(100.2) == ((0.1, -0.2), 'teleop')
    assert override.take(100.5) == ((0.1, -0.2), None)
    assert override.take(100.51) == (None, 'bank')
    assert override.take(101.0) == (None, None)
    with pytest.raises(ValueError, match='teleop_timeout'):
        Override(0.0)


def test_an_override_replaces_the_primitives_and_they_start_afresh_after_it():
    bank = BehaviourBank()
    assert bank.step(frame(stamp=0.0), {'forward': 1.0}).v == pytest.approx(0.2)
    cmd = bank.step(frame(stamp=0.05), {'forward': 1.0}, override=(0.0, 0.8))
    assert (cmd.v, cmd.omega, cmd.status) == (0.0, 0.8, 'teleop')
    assert bank.active == frozenset()                   # the next selection resets its primitive
    cmd = bank.step(frame(stamp=0.10), {'moonwalk': 1.0}, override=(-0.1, 0.0))
    assert (cmd.v, cmd.status) == (-0.1, 'teleop')      # a refused selection does not matter
    assert bank.step(frame(stamp=0.15), {'forward': 1.0}).v == pytest.approx(0.2)
    assert bank.step(frame(stamp=0.2), {}, override=(math.nan, 0.0)).v == 0.0


# --- the safety layer holds a teleoperated command back ------------------------------------------

def test_a_teleop_command_towards_a_near_wall_is_stopped_by_the_safety_layer():
    cmd = BehaviourBank().step(front_wall(GAINS['stop_distance']), {}, override=(0.2, 0.0))
    assert (cmd.v == 0.0 and cmd.status.startswith('teleop [safety:')
            and 'front limit' in cmd.status)
    cmd = BehaviourBank().step(front_wall(0.3), {}, override=(0.2, 0.0))
    assert 0.0 < cmd.v < 0.2 and 'front limit' in cmd.status        # slowed on the way
    cmd = BehaviourBank().step(front_wall(0.3), {}, override=(-0.2, 0.0))
    assert (cmd.v, cmd.status) == (-0.2, 'teleop')                  # away from it: free


@pytest.mark.parametrize('name, start, command', [
    ('straight at the east wall, beyond the robot\'s speed', (2.0, 1.5, 0.0), (0.5, 0.0)),
    ('curving into the north wall', (2.0, 2.0, 60.0), (0.2, 0.1)),
    ('backing into the west wall', (1.0, 1.5, 0.0), (-0.2, 0.0)),
])
def test_a_human_driving_into_a_wall_for_20_s_is_held_back_before_it(name, start, command):
    """The simulator's 4 x 3 m room; the teleop command every tick for 20 simulated seconds, far
    longer than the way to the wall: the robot gets near the wall and stops short of the rangers'
    blind range, with no contact."""
    r = run(world(walls=[], start=start), 'sit_and_rest', 20.0, override=lambda k: command)
    cl = clearance(r.poses, ROBOT, r.sim.walls())
    assert r.contacts == 0, name
    # the safety layer's promise (paper §6.2)
    assert cl.min() > ROBOT.ir_min_range, (name, cl.min())
    assert cl[-1] < 0.2, (name, cl[-1])                             # it did drive up to the wall
    assert all(status.startswith('teleop') for status in r.statuses)
    assert any('safety' in status for status in r.statuses)
    assert np.abs(r.commands[-20:, 0]).max() < 0.01, name           # and stands there

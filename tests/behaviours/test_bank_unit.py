"""The bank, safety layer and primitives on synthetic SensorFrames (no simulator, no ROS)."""
import math

import numpy as np
import pytest

from emobot_common.contract import (
    CANONICAL_BEHAVIOURS,
    NOMINAL_SPEED,
    NOMINAL_TURN_RATE_DEG,
    NUM_IR,
)
from emobot_common.robot_model import load_robot
from emobot_common.sensor_frame import SensorFrame

from emobot_behaviours.bank import CONTROLLERS, BehaviourBank
from emobot_behaviours.gains import DEFAULTS, resolve
from emobot_behaviours.perception import Perception, distances
from emobot_behaviours.primitives import VARIANTS

ROBOT = load_robot()
TURN = math.radians(NOMINAL_TURN_RATE_DEG)
FRONT = ROBOT.sensors_facing(-35, 35)
REAR = (8, 9, 10)


def frame(stamp=0.0, **ranges):
    """A frame seeing nothing except ranges given as r<index>=metres; odometry at the origin."""
    r = np.full(NUM_IR, math.inf)
    for key, value in ranges.items():
        r[int(key[1:])] = value
    return SensorFrame(stamp=stamp, ranges=r)


def front_wall(d, stamp=0.0):
    """A wall across the front, d from the front face (what the front rangers would read)."""
    r = np.full(NUM_IR, math.inf)
    for i in FRONT:
        r[i] = d / math.cos(ROBOT.ir[i].heading)
    return SensorFrame(stamp=stamp, ranges=r)


def drive(bank, weights, seconds, ranges=None, dt=0.05):
    """Ideal kinematics: integrate the bank's commands into the odometry of the next frame."""
    x = y = yaw = 0.0
    statuses = []
    for k in range(int(round(seconds / dt))):
        f = SensorFrame(stamp=k * dt,
                        ranges=np.full(NUM_IR, math.inf) if ranges is None else ranges,
                        x=x, y=y, yaw=yaw)
        cmd = bank.step(f, weights)
        statuses.append(cmd.status)
        x += cmd.v * math.cos(yaw) * dt
        y += cmd.v * math.sin(yaw) * dt
        yaw = math.atan2(math.sin(yaw + cmd.omega * dt), math.cos(yaw + cmd.omega * dt))
    return (x, y, yaw), statuses


# --- the bank's ids and its refusals -------------------------------------------------------

def test_ids_are_the_canonical_ones_first_then_the_variants():
    bank = BehaviourBank()
    assert bank.ids[:len(CANONICAL_BEHAVIOURS)] == CANONICAL_BEHAVIOURS
    assert bank.ids[len(CANONICAL_BEHAVIOURS):] == VARIANTS
    assert len(set(bank.ids)) == len(bank.ids)


@pytest.mark.parametrize('controller', CONTROLLERS)
def test_every_primitive_gives_a_finite_command_in_every_controller(controller):
    bank = BehaviourBank(controller=controller)
    for name in bank.ids:
        cmd = bank.step(frame(r2=0.4, r13=0.3, r9=math.nan, r5=-math.inf), {name: 1.0})
        assert math.isfinite(cmd.v) and math.isfinite(cmd.omega), name
        assert cmd.status.startswith(name + ':') and cmd.error is None


def test_an_unknown_id_is_refused_and_stops_the_robot():
    bank = BehaviourBank()
    assert bank.step(frame(), {'forward': 1.0}).v == pytest.approx(NOMINAL_SPEED)
    cmd = bank.step(frame(), {'moonwalk': 1.0, 'forward': 0.0})
    assert (cmd.v, cmd.omega) == (0.0, 0.0)
    assert 'moonwalk' in cmd.error and 'unknown behaviour' in cmd.status


@pytest.mark.parametrize(
    'weights', [{'forward': math.nan}, {'forward': -1.0}, {'forward': math.inf}, {'forward': '1'}])
def test_bad_weights_are_refused(weights):
    cmd = BehaviourBank(controller='mix').step(frame(), weights)
    assert (cmd.v, cmd.omega) == (0.0, 0.0) and 'forward' in cmd.error


def test_no_selection_stops():
    cmd = BehaviourBank().step(frame(), {'forward': 0.0})
    assert ((cmd.v, cmd.omega) == (0.0, 0.0) and 'no behaviour selected' in cmd.status
            and cmd.error is None)


def test_a_frame_with_non_finite_odometry_is_refused():
    cmd = BehaviourBank().step(SensorFrame(stamp=0.0, x=math.nan), {'forward': 1.0})
    assert (cmd.v, cmd.omega) == (0.0, 0.0) and 'odometry' in cmd.error


def test_sensor_silence_is_detected_after_the_timeout():
    bank = BehaviourBank(sensor_timeout=0.5)
    assert bank.silent(0.0)                            # nothing ever came
    bank.step(frame(stamp=10.0), {'forward': 1.0})
    assert not bank.silent(10.4)
    assert bank.silent(10.6)
    cmd = bank.stop('sensors silent')
    assert (cmd.v, cmd.omega) == (0.0, 0.0)


def test_gains_are_validated():
    assert resolve({'speed': 0.1})['speed'] == 0.1
    with pytest.raises(ValueError, match='unknown gain'):
        resolve({'sped': 0.1})
    with pytest.raises(ValueError, match='speed'):
        resolve({'speed': 5.0})
    with pytest.raises(ValueError, match='slow_distance'):
        resolve({'slow_distance': 0.2, 'stop_distance': 0.3})
    with pytest.raises(ValueError, match='controller'):
        BehaviourBank(controller='fuzzy')


def test_rep117_ranges_become_distances():
    d = distances([math.inf, -math.inf, math.nan] + [0.5] * (NUM_IR - 3), NUM_IR)
    assert d[0] == math.inf and d[1] == 0.0 and math.isnan(d[2]) and d[3] == 0.5
    with pytest.raises(ValueError):
        distances([1.0] * 3, NUM_IR)


# --- the safety layer -----------------------------------------------------------------

@pytest.mark.parametrize('controller', CONTROLLERS)
def test_forward_motion_is_limited_by_the_front_rangers(controller):
    def step(f, name):  # each situation on a bank of its own: the bank remembers what it saw
        return BehaviourBank(controller=controller).step(f, {name: 1.0})
    stop, slow = DEFAULTS['stop_distance'], DEFAULTS['slow_distance']
    assert step(front_wall(0.12), 'forward').v == 0.0
    half = step(front_wall((stop + slow) / 2.0), 'forward')
    assert half.v == pytest.approx(ROBOT.max_speed / 2.0) and 'front limit' in half.status
    assert step(front_wall(0.79), 'forward').v == pytest.approx(NOMINAL_SPEED)
    assert step(frame(r0=-math.inf), 'forward').v == 0.0          # too close to measure
    assert step(frame(r0=-math.inf), 'backward').v == pytest.approx(-NOMINAL_SPEED)


def test_backward_motion_is_limited_by_the_rear_rangers():
    assert BehaviourBank().step(frame(r8=0.11, r9=0.11, r10=0.11), {'backward': 1.0}).v == 0.0
    assert (BehaviourBank().step(front_wall(0.11), {'backward': 1.0}).v
            == pytest.approx(-NOMINAL_SPEED))


def corners_advance(cmd):
    """Whether a front corner moves forward: the x velocity of (L/2, -+W/2) is v +- W/2 omega."""
    return cmd.v + ROBOT.width / 2.0 * abs(cmd.omega) > 1e-9


def test_a_turn_on_the_spot_is_free_with_room_for_its_corners():
    # the corners swing out to 0.24 m
    cmd = BehaviourBank().step(front_wall(0.30), {'turn_left': 1.0})
    assert (cmd.v, cmd.omega) == (0.0, pytest.approx(TURN)) and 'safety' not in cmd.status


@pytest.mark.parametrize('name, sign', [('turn_left', 1), ('turn_right', -1)])
def test_a_turn_that_would_sweep_a_front_corner_into_a_wall_is_made_while_backing(name, sign):
    # On the spot a front corner would swing 6 cm forward, to 5 cm from the wall.
    cmd = BehaviourBank().step(front_wall(0.11), {name: 1.0})
    assert cmd.omega * sign > 0.5 and cmd.v < 0.0 and 'turn backing' in cmd.status
    assert not corners_advance(cmd)


def test_a_turn_blocked_both_ways_is_refused_not_reversed():
    # a wall ahead, one behind
    walls = {f'r{i}': 0.11 / math.cos(ROBOT.ir[i].heading) for i in FRONT}
    walls.update(r8=0.11, r9=0.11, r10=0.11)
    for name in ('turn_left', 'turn_right'):
        cmd = BehaviourBank().step(frame(**walls), {name: 1.0})
        assert (cmd.v, cmd.omega) == (0.0, 0.0) and 'stopped' in cmd.status


def test_only_the_turn_that_sweeps_into_an_obstacle_is_limited():
    # Something just ahead of the front-left corner (the 30° ranger): a right turn swings that
    # corner into it.
    left = BehaviourBank().step(frame(r2=0.12), {'turn_left': 1.0})
    right = BehaviourBank().step(frame(r2=0.12), {'turn_right': 1.0})
    assert (left.v, left.omega) == (0.0, pytest.approx(TURN))
    assert right.omega < 0.0 and 'safety' in right.status
    assert (right.v, right.omega) != (0.0, pytest.approx(-TURN))


def test_blind_rangers_limit_the_speed():
    r = {f'r{i}': math.nan for i in FRONT}
    cmd = BehaviourBank().step(frame(**r), {'forward': 1.0})
    assert cmd.v == pytest.approx(DEFAULTS['blind_speed'])


def test_track_limit_scales_v_and_omega_together():
    bank = BehaviourBank()
    v, omega, note = bank.safety.apply(0.2, TURN, Perception(frame(), bank.sectors))
    assert v + omega * ROBOT.track_width / 2.0 == pytest.approx(ROBOT.max_track_speed)
    assert omega / v == pytest.approx(TURN / 0.2)                    # the curvature is kept
    assert note == ''


def test_a_non_finite_command_becomes_zero():
    bank = BehaviourBank()
    assert (bank.safety.apply(math.nan, 0.3, Perception(frame(), bank.sectors))
            == (0.0, 0.0, 'invalid command'))


# --- the controllers --------------------------------------------------------------------

def test_mix_is_the_weighted_linear_combination():
    bank = BehaviourBank(controller='mix')
    cmd = bank.step(frame(), {'forward': 0.25, 'turn_left': 0.75})
    assert (cmd.v, cmd.omega) == pytest.approx((0.25 * NOMINAL_SPEED, 0.75 * TURN))
    same = BehaviourBank(controller='mix').step(frame(), {'forward': 1.0, 'turn_left': 3.0})
    assert (same.v, same.omega) == pytest.approx((cmd.v, cmd.omega))
    assert 'forward=0.25' in cmd.status and 'turn_left=0.75' in cmd.status


def test_switching_controllers_take_the_highest_weight():
    for controller in ('switch_before', 'switch_after'):
        cmd = BehaviourBank(controller=controller).step(
            frame(), {'forward': 0.25, 'turn_left': 0.75})
        assert (cmd.v, cmd.omega) == pytest.approx((0.0, TURN)), controller


def test_switch_before_computes_only_the_selected_switch_after_all():
    before, after = (BehaviourBank(controller='switch_before'),
                     BehaviourBank(controller='switch_after'))
    before.step(frame(), {'wall_follow_left': 1.0})
    after.step(frame(), {'wall_follow_left': 1.0})
    assert list(before.last_outputs) == ['wall_follow_left']
    assert list(after.last_outputs) == list(after.ids)


def test_random_move_is_seeded():
    def commands(seed):
        bank = BehaviourBank(seed=seed)
        return [(c.v, c.omega) for c in (bank.step(frame(stamp=k * 0.05), {'random_move': 1.0})
                                         for k in range(200))]
    assert commands(3) == commands(3)
    assert commands(3) != commands(4)


# --- the primitives' control laws -----------------------------------------------------------

def test_braitenberg_turns_away_from_obstacles_and_runs_free():
    bank = BehaviourBank()
    free = bank.step(frame(), {'braitenberg_3b': 1.0})
    assert (free.v, free.omega) == pytest.approx((NOMINAL_SPEED, 0.0))
    left = bank.step(frame(r2=0.35), {'braitenberg_3b': 1.0})
    right = bank.step(frame(r16=0.35), {'braitenberg_3b': 1.0})
    assert left.omega < -0.1 and right.omega > 0.1 and left.v < NOMINAL_SPEED
    head_on_bank = BehaviourBank()
    head_on_bank.step(front_wall(0.15), {'braitenberg_3b': 1.0})
    v, omega, phase = head_on_bank.last_outputs['braitenberg_3b']  # the control law, before safety
    assert v == 0.0 and abs(omega) == pytest.approx(TURN) and phase == 'turning away'


@pytest.mark.parametrize('side, name', [(1, 'wall_follow_left'), (-1, 'wall_follow_right')])
def test_wall_following_steers_to_the_set_clearance(side, name):
    sensors = ROBOT.sensors_facing(80, 100) if side > 0 else ROBOT.sensors_facing(-100, -80)
    target = DEFAULTS['wall_distance']

    def omega(d, **extra):
        r = {f'r{i}': d for i in sensors}
        r.update(extra)
        return BehaviourBank().step(frame(**r), {name: 1.0}).omega

    assert omega(target + 0.1) * side > 0          # too far: towards the wall
    assert omega(target - 0.08) * side < 0         # too close: away from it
    assert abs(omega(target)) < 0.05
    assert omega(target, r0=0.2) * side < 0        # a wall ahead: turn away from the side wall


def test_position_at_object_turns_towards_and_stops_at_the_set_distance():
    bank = BehaviourBank()
    d = DEFAULTS['object_distance']
    left = bank.step(frame(r1=0.5, r2=0.45), {'position_at_object': 1.0})
    assert left.omega > 0.0
    at = bank.step(front_wall(d), {'position_at_object': 1.0})
    assert abs(at.v) < 0.01 and abs(at.omega) < 0.01 and 'in position' in at.status
    assert bank.step(front_wall(d + 0.2), {'position_at_object': 1.0}).v > 0.05
    assert bank.step(front_wall(d - 0.1), {'position_at_object': 1.0}).v < -0.05


@pytest.mark.parametrize('name, expected', [
    ('turn_left_20', (0.0, 0.0, 20.0)),
    ('turn_right_20', (0.0, 0.0, -20.0)),
    ('forward_4', (4 * ROBOT.length, 0.0, 0.0)),
    ('step_back', (-3 * ROBOT.length, 0.0, 0.0)),
    ('side_step_right', (0.0, -2 * ROBOT.length, 0.0)),
])
def test_the_finite_moves_of_section_6_2_end_where_they_should(name, expected):
    (x, y, yaw), statuses = drive(BehaviourBank(), {name: 1.0}, 20.0)
    assert statuses[-1] == f'{name}: done'
    assert (x, y) == pytest.approx(expected[:2], abs=0.03)
    assert math.degrees(yaw) == pytest.approx(expected[2], abs=2.5)


def test_search_object_stops_when_something_is_ahead_or_after_ten_lengths():
    (x, _, _), statuses = drive(BehaviourBank(), {'search_object': 1.0}, 30.0)
    assert (x == pytest.approx(10 * ROBOT.length, abs=0.03)
            and statuses[-1] == 'search_object: done')
    _, statuses = drive(BehaviourBank(), {'search_object': 1.0}, 1.0,
                        ranges=front_wall(0.6).ranges)
    assert statuses[-1] == 'search_object: done'


def test_search_exit_turns_right_until_the_front_is_free():
    bank = BehaviourBank()
    blocked = bank.step(front_wall(0.3), {'search_exit': 1.0})
    assert blocked.omega < 0.0 and blocked.v == 0.0
    assert bank.step(frame(), {'search_exit': 1.0}).status == 'search_exit: done'


def test_wander_drives_and_turns_right_before_bumping():
    bank = BehaviourBank()
    assert bank.step(frame(), {'wander': 1.0}).v > 0.0
    near = bank.step(front_wall(0.2, stamp=0.05), {'wander': 1.0})
    assert near.v == 0.0 and near.omega < 0.0
    assert bank.step(frame(stamp=0.1), {'wander': 1.0}).v > 0.0        # free again: drives on


@pytest.mark.parametrize('name, phase', [('forward_4', 'driving'), ('turn_left_20', 'turning')])
def test_a_step_that_makes_no_progress_ends(name, phase):
    """Odometry that does not move while the step commands motion (the safety layer holds it back,
    a wheel against a wall): the step gives up after a second instead of holding the robot
    there."""
    bank = BehaviourBank()
    statuses = [bank.step(frame(stamp=0.05 * k), {name: 1.0}).status for k in range(40)]
    assert statuses[0] == f'{name}: {phase}' and statuses[-1] == f'{name}: done'
    assert statuses.index(f'{name}: done') > 20                      # after a second, not at once


def test_wander_turns_right_at_least_30_degrees_when_its_drive_is_held_back():
    bank = BehaviourBank()
    k, cmd = 0, None
    # the front is free, the robot does not move
    while cmd is None or cmd.status != 'wander: turning':
        cmd = bank.step(frame(stamp=0.05 * k), {'wander': 1.0})
        k += 1
    assert 20 < k < 30
    yaw = 0.0
    while cmd.status == 'wander: turning':                           # now it turns as commanded
        yaw += cmd.omega * 0.05
        k += 1
        cmd = bank.step(SensorFrame(stamp=0.05 * k, ranges=np.full(NUM_IR, math.inf), yaw=yaw),
                        {'wander': 1.0})
    assert math.degrees(yaw) <= -30.0 and cmd.status == 'wander: driving' and cmd.v > 0.0


def test_a_primitive_starts_afresh_when_selected_again():
    bank = BehaviourBank()
    _, statuses = drive(bank, {'turn_left_20': 1.0}, 2.0)
    assert statuses[-1] == 'turn_left_20: done'
    bank.step(frame(), {'forward': 1.0})
    assert bank.step(frame(), {'turn_left_20': 1.0}).status == 'turn_left_20: turning'


def test_ranger_sectors_come_from_the_robot_model():
    s = BehaviourBank().sectors
    assert sorted(s.front) == [0, 1, 2, 16, 17]
    assert s.left == (4, 5, 6) and s.right == (12, 13, 14) and s.rear == (8, 9, 10)
    assert 3 in s.front_left and 15 in s.front_right

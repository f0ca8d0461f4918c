"""The safety layer's obstacle memory and swept-body rule on synthetic frames and exact sensing."""
from dataclasses import replace
import math

import numpy as np
import pytest

from emobot_common.contract import NUM_IR
from emobot_common.robot_model import load_robot
from emobot_common.sensor_frame import SensorFrame

from beh_scenario import run, world
from emobot_behaviours.bank import BehaviourBank
from emobot_behaviours.obstacles import beam_points, surface_ends
from emobot_behaviours.perception import Perception
from emobot_behaviours.safety import body_clearance
from emobot_sim.clearance import clearance
from emobot_sim.generated import free_pose, random_world
from emobot_sim.simulator import Simulator

ROBOT = load_robot()
HL, HW = ROBOT.length / 2.0, ROBOT.width / 2.0


def frame(stamp=0.0, x=0.0, y=0.0, yaw=0.0, **ranges):
    r = np.full(NUM_IR, math.inf)
    for key, value in ranges.items():
        r[int(key[1:])] = value
    return SensorFrame(stamp=stamp, ranges=r, x=x, y=y, yaw=yaw)


def nearest_remembered(bank):
    points = bank.safety.memory.around(2.0)
    return float(body_clearance(points, HL, HW).min()) if len(points) else math.inf


def test_beam_points_hold_where_the_beam_hit_in_generated_worlds():
    """Exact sensing at 300 poses of generated worlds: the points kept for a reading are never
    farther from the body than what the beam really hit (by more than 2 cm), and on surfaces seen
    by several beams they are where it hit (not a phantom in front of a wall seen at a slant)."""
    memory = BehaviourBank().safety.memory
    late, phantom = [], []
    for seed in range(12):
        w = random_world(1000 + seed)
        rng = np.random.default_rng(seed)
        for _ in range(25):
            pose = free_pose(w, rng, 0.12, ROBOT)
            sim = Simulator(replace(w, start=pose), noise=False)
            x, y, yaw = pose
            ir = sim._sensors.ir
            hits = (sim._edges.solve(ir.rays(x, y, yaw))[:ir.fan.size]
                    .reshape(ir.rays_per_beam, NUM_IR))
            d = list(sim.observe().ranges)
            for i, (a, b) in beam_points(memory.rangers, d, ROBOT.ir_max_range).items():
                if d[i] < ROBOT.ir_min_range + 0.01:
                    continue
                sensor, axis, across = memory.rangers[i]
                ray = int(np.argmin(hits[:, i]))
                true = sensor + (ray - 1) * across + hits[ray, i] * axis
                c_true, c_a, c_b = body_clearance(np.array([true, a, b]), HL, HW)
                late.append(min(c_a, c_b) - c_true)
                if a == b:
                    phantom.append(c_true - c_a)
    assert max(late) < 0.03 and np.mean(np.array(late) > 0.01) < 0.005
    assert len(phantom) > 0.7 * len(late) and np.percentile(phantom, 99) < 0.005


def history(bank, turn):
    """A post seen by the 50° ranger 0.215 m off, then passed by 0.16 m: it lies in the gap between
    the 50° and the 90° beams, 0.15 m from the body, where a left turn would swing the front left
    corner into it."""
    bank.step(frame(stamp=0.0, x=-0.158, r3=0.215), {'sit_and_rest': 1.0})
    for k, x in enumerate(np.linspace(-0.12, 0.0, 4)):
        bank.step(frame(stamp=0.05 * (k + 1), x=x), {'sit_and_rest': 1.0})
    return bank.step(frame(stamp=0.25), {turn: 1.0})


def test_a_thin_object_is_remembered_after_it_slips_between_the_beams():
    bank = BehaviourBank()
    left = history(bank, 'turn_left')
    assert 0.13 < nearest_remembered(bank) < 0.16      # it is still known, in the gap
    assert left.omega < 0.5 * bank.gains['turn_rate'] and 'safety' in left.status
    right = history(BehaviourBank(), 'turn_right')     # turning away from it is free
    assert right.omega == pytest.approx(-bank.gains['turn_rate']) and 'safety' not in right.status


def test_the_memory_forgets_after_its_distance_of_travel():
    bank = BehaviourBank()
    bank.step(frame(stamp=0.0, r4=0.2), {'sit_and_rest': 1.0})
    distance = bank.gains['memory_distance']
    for k, x in enumerate(np.linspace(0.0, distance + 0.1, 40)):
        bank.step(frame(stamp=0.05 * (k + 1), x=x), {'sit_and_rest': 1.0})
    assert nearest_remembered(bank) == math.inf


def test_standing_still_forgets_nothing():
    bank = BehaviourBank()
    bank.step(frame(stamp=0.0, r4=0.2), {'sit_and_rest': 1.0})
    for k in range(1, 400):
        bank.step(frame(stamp=0.05 * k), {'sit_and_rest': 1.0})
    assert nearest_remembered(bank) == pytest.approx(0.2, abs=0.01)


def test_too_close_is_an_obstacle_at_the_body():
    bank = BehaviourBank()
    # something within 0.10 m of the left side
    cmd = bank.step(frame(r4=-math.inf), {'turn_left': 1.0})
    assert nearest_remembered(bank) == pytest.approx(0.0, abs=1e-9)
    assert cmd.omega < 0.5 * bank.gains['turn_rate'] or 'safety' in cmd.status


def test_what_a_beam_sees_through_is_forgotten_when_it_holds_a_command_back():
    """A wall close ahead, then taken away: the next frame's beams read free space through it."""
    bank = BehaviourBank()
    ahead = {f'r{i}': 0.12 / math.cos(ROBOT.ir[i].heading) for i in ROBOT.sensors_facing(-35, 35)}
    assert bank.step(frame(stamp=0.0, **ahead), {'forward': 1.0}).v == 0.0
    assert bank.step(frame(stamp=0.05), {'forward': 1.0}).v == pytest.approx(bank.gains['speed'])


def test_an_end_seen_by_one_beam_is_not_forgotten_when_the_beam_then_reads_free():
    """One front beam alone sees something at 0.2 m (an end: the memory keeps both edges of the
    beam there). The next frame that beam reads free: the end may sit between two of its lines
    (a 2 cm wall end met head-on), so both edge points stay; a wall seen by several beams (a
    surface) goes when seen through."""
    bank = BehaviourBank()
    (front,) = ROBOT.sensors_facing(-5, 5)
    bank.step(frame(**{f'r{front}': 0.2}), {'sit_and_rest': 1.0})
    kept = len(bank.safety.memory.around(1.0))
    assert kept == 2
    assert bank.safety.memory.clear_seen_through(np.full(NUM_IR, math.inf), 1.0) == 0
    assert len(bank.safety.memory.around(1.0)) == kept


@pytest.mark.parametrize('controller', ['switch_before', 'switch_after', 'mix'])
def test_a_turn_beside_a_wall_does_not_swing_the_rear_corner_into_it(controller):
    """Beside a wall at 0.15 m a right turn on the spot would swing the rear left corner 11 cm out
    (whatever the forward speed, a right turn moves that corner left): in the simulator the turn is
    held back and the body stays at least stop_distance - 1 cm from the wall."""
    w = world(start=(2.0, 3.0 - 0.01 - HW - 0.15, 0.0), walls=[])
    sim = Simulator(w, seed=1)
    bank = BehaviourBank(controller=controller)
    f, worst, statuses = sim.observe(), math.inf, []
    for _ in range(100):
        cmd = bank.step(f, {'turn_right': 1.0})
        f = sim.step(cmd.v, cmd.omega)
        statuses.append(cmd.status)
        worst = min(worst, clearance([sim.pose], ROBOT, sim.walls())[0])
    assert worst >= bank.gains['stop_distance'] - 0.01 and sim.contacts == 0
    assert sum('safety' in s for s in statuses) > 50 and abs(math.degrees(sim.pose[2])) < 45.0


def test_a_surface_seen_behind_goes_on_into_the_blind_strips_beside_the_rear_beams():
    """Rangers 9 (y = 0) and 8 (y = 0.09 m), both facing back, see a face at 45° (axis points
    (-0.475, 0) and (-0.385, 0.09)); 10 and 7 see nothing. The face may go on into the strips no
    beam sees: behind the rear left corner up to the body's side (y = 0.175 m), and towards the
    right up to ranger 10's near edge (y = -0.055 m). Backing straight would bring the corner
    nearer to that face than stop_distance: it is not allowed."""
    memory = BehaviourBank().safety.memory
    d = [math.inf] * NUM_IR
    d[8], d[9] = 0.16, 0.25
    ends = sorted(surface_ends(memory.rangers, d, 0.8, HW), key=lambda p: p.imag)
    assert len(ends) == 2
    assert (ends[0].real, ends[0].imag) == pytest.approx((-0.530, -0.055), abs=1e-3)
    assert (ends[1].real, ends[1].imag) == pytest.approx((-0.300, HW), abs=1e-3)
    cmd = BehaviourBank().step(frame(r8=0.16, r9=0.25), {'backward': 1.0})
    assert cmd.v == 0.0 and 'safety' in cmd.status


def test_backing_towards_a_slanted_face_keeps_the_rear_corner_clear():
    """random_world(2003), the `clearance` experiment's start of seed 1: backing straight, a
    pillar's face at 45° comes at the rear left corner through the strip beside the rear beams
    (without surface_ends the body came to 0.081 m of it)."""
    w = replace(random_world(2003), start=(0.644, 2.119, 2.304))
    r = run(w, {'backward': 1.0}, 10, seed=1)
    assert clearance(r.poses, ROBOT, r.sim.walls()).min() > ROBOT.ir_min_range and r.contacts == 0
    # it did back up
    assert math.hypot(r.poses[-1][0] - r.poses[0][0], r.poses[-1][1] - r.poses[0][1]) > 0.3


def test_wall_following_past_a_wall_end_beside_its_front_corner_steers_clear_instead_of_creeping():
    """The default world from the `clearance` experiment's start of seed 2: following the wooden
    wall on its left, the robot passes the tip of wall_west 0.14 m beside its front right
    corner. Driving on nearly straight would bring the corner within stop_distance of the tip;
    steering clear of it (left, the way the wall follower turns anyway) keeps it going. Without
    that it crept at 1-2 cm/s for 9 s there and drove 7.9 m in the minute (9.4 m without the
    safety layer)."""
    w = world('default', start=(1.409, 2.068, math.degrees(-1.8538)))
    r = run(w, {'wall_follow_left': 1.0}, 60, seed=2)
    assert any('steering clear' in n for n in r.statuses)
    assert r.path_length > 9.0
    assert clearance(r.poses, ROBOT, r.sim.walls()).min() > ROBOT.ir_min_range and r.contacts == 0


def test_a_blocked_turn_in_an_inner_corner_backs_off_instead_of_creeping_on():
    """The default world, a homeostasis run's pose (seed 2): wall following on the right meets an
    inner corner and turns left while driving on slowly. The turn is blocked there, and driving
    straight on, which the front limit already slows, only crept towards stop_distance with the
    turn still blocked: the robot stood in the corner (1.3 m in the minute, for 250 s of the run).
    Backing off gives the turn room."""
    w = world('default', start=(2.388, 2.428, 109.95))
    r = run(w, {'wall_follow_right': 1.0}, 60, seed=2)
    assert r.path_length > 6.0
    assert clearance(r.poses, ROBOT, r.sim.walls()).min() > ROBOT.ir_min_range and r.contacts == 0


def test_a_curve_held_back_by_a_wall_end_backs_off_and_keeps_clear_of_it():
    """random_world(3005), the `clearance` experiment's start of seed 1: curving left, the 1 cm end
    of a divider comes beside the front left corner and blocks the turn. Going back and forth
    (backing off, then straight on again) the end slipped between the lines of a beam that read
    free, the memory forgot it, and the curve touched it; backing on while the turn is blocked, and
    keeping an end's last edge point, keep it clear."""
    w = replace(random_world(3005), start=(1.694, 0.93, -0.651))
    r = run(w, {'curve_left': 1.0}, 60, seed=1)
    assert clearance(r.poses, ROBOT, r.sim.walls()).min() > ROBOT.ir_min_range and r.contacts == 0


def test_the_sweep_check_uses_the_observation_it_was_given():
    """apply() is a pure function of memory and command: the same call twice gives the same."""
    bank = BehaviourBank()
    f = frame(r2=0.2, r3=0.18)
    percept = Perception(f, bank.sectors)
    bank.step(f, {'turn_right': 1.0})
    assert bank.safety.apply(0.0, -1.5, percept) == bank.safety.apply(0.0, -1.5, percept)


def test_a_straight_run_beside_a_wall_end_steers_clear_instead_of_standing_for_ever():
    """A homeostasis run in an L-shaped room that is not in the repository (seed 1): escape's
    straight run passes the end of a free-standing wall 0.13 m beside its front left corner (here
    in a 4 m x 3 m room). The remembered edge points of the end would come nearer than they are, so
    the sweep stopped the straight move; nothing a beam saw there changed and standing still
    forgets nothing, so the robot stood there for the 28 minutes left of the run, under escape and
    then wall following. Steering clear keeps it going."""
    w = world(walls=[{'id': 'stub', 'points': [[1.2, 0.0], [1.2, 1.0]]}],
              start=(1.766, 0.812, 148.5))
    # escape's end of the turn (a curve to the right), then its straight run
    r = run(w, lambda k: {'curve_right' if k < 20 else 'forward': 1.0}, 10, seed=1)
    assert any('steering clear' in n for n in r.statuses)
    assert r.path_length > 1.0
    assert clearance(r.poses, ROBOT, r.sim.walls()).min() > ROBOT.ir_min_range and r.contacts == 0

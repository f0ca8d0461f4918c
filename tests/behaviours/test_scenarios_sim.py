"""Scenarios: each primitive in closed loop with the headless simulator core (issue 6, Acceptance).

The primitives get only the simulated sensors; every measure here is taken on
the simulator's ground truth (pose, walls, contacts), which they never see.
"""
import math

import numpy as np
import pytest

from emobot_common.robot_model import load_robot

from beh_scenario import run, world
from emobot_behaviours.bank import BehaviourBank
from emobot_behaviours.perception import Perception
from emobot_sensors.parameters import DEFAULTS as SENSOR_DEFAULTS
from emobot_sensors.virtual_sensors import VirtualSensors
from emobot_sim.clearance import clearance
from emobot_sim.simulator import Simulator

ROBOT = load_robot()
HALF_W = ROBOT.width / 2.0
# a 0.8 m gap at x 2.0-2.8
WALL_GAP = [{'id': 'divider_west', 'points': [[0.0, 1.5], [2.0, 1.5]]},
            {'id': 'divider_east', 'points': [[2.8, 1.5], [4.0, 1.5]]}]
# a wall standing in the room
FREE_WALL = [{'id': 'free_wall', 'points': [[1.0, 1.5], [3.0, 1.5]]}]


def clearances(r, walls=None):
    return clearance(r.poses, ROBOT, walls if walls is not None else r.sim.walls())


def unwrapped_yaw(r):
    return np.unwrap(r.poses[:, 2])


# --- the low-level primitives and the finite moves of §6.2, in the open ------------------------

def ramped(rate, track_speed, seconds):
    """What a constant command achieves in `seconds` from rest: each track reaches its speed at the
    robot's max_track_accel, so the first track_speed / accel seconds count half."""
    return rate * (seconds - 0.5 * track_speed / ROBOT.max_track_accel)


def along_and_across(r):
    """A run's ground-truth displacement in the start frame (forward, left) and its turn (rad)."""
    (x0, y0, yaw0), (x1, y1, _) = r.poses[0], r.poses[-1]
    dx, dy = x1 - x0, y1 - y0
    c, s = math.cos(yaw0), math.sin(yaw0)
    return c * dx + s * dy, -s * dx + c * dy, float(unwrapped_yaw(r)[-1] - unwrapped_yaw(r)[0])


@pytest.mark.parametrize('name, start, sign', [('forward', (0.8, 0.8, 0.0), 1),
                                               ('backward', (3.0, 0.8, 0.0), -1)])
def test_forward_and_backward_drive_their_distance_straight(name, start, sign):
    """5 s at 0.2 m/s: 1 m less the ramp (0.987 m) within 2 %, straight within 1 cm and 1°."""
    speed = BehaviourBank().gains['speed']
    r = run(world('open_room', start=start), name, 5.0)
    along, across, turned = along_and_across(r)
    assert sign * along == pytest.approx(ramped(speed, speed, 5.0), rel=0.02)
    assert abs(across) < 0.01 and abs(math.degrees(turned)) < 1.0 and r.contacts == 0


@pytest.mark.parametrize('name, sign', [('turn_left', 1), ('turn_right', -1)])
def test_turns_turn_their_angle_on_the_spot(name, sign):
    """2 s at 96°/s: 192° less the ramp (184°), within 2 %, the centre moving less than 1 cm."""
    rate = BehaviourBank().gains['turn_rate']
    r = run(world('open_room', start=(1.0, 1.0, 0.0)), name, 2.0)
    along, across, turned = along_and_across(r)
    assert sign * turned == pytest.approx(ramped(rate, rate * ROBOT.track_width / 2.0, 2.0),
                                          rel=0.02)
    assert math.hypot(along, across) < 0.01 and r.contacts == 0


@pytest.mark.parametrize('name, start, sign', [('curve_left', (3.0, 0.6, 0.0), 1),
                                               ('curve_right', (3.0, 2.4, 0.0), -1)])
def test_curves_turn_their_angle_on_their_radius(name, start, sign):
    """4 s at 0.2 m/s on curve_radius 0.5 m: 0.4 rad/s, 90° less the ramp, within 2 %; the path's
    radius (path length over the turn, after the ramp) within 5 % of 0.5 m (the simulator's skid
    steer gives 0.48)."""
    g = BehaviourBank().gains
    rate = g['speed'] / g['curve_radius']
    r = run(world('open_room', start=start), name, 4.0)
    _, across, turned = along_and_across(r)
    assert sign * turned == pytest.approx(
        ramped(rate, g['speed'] + rate * ROBOT.track_width / 2.0, 4.0), rel=0.02)
    assert sign * across > 0.3                                      # to the side it curves to
    steps = np.hypot(*np.diff(r.poses[10:, :2], axis=0).T).sum()
    assert (steps / abs(np.diff(unwrapped_yaw(r)[10:]).sum())
            == pytest.approx(g['curve_radius'], rel=0.05))
    assert r.contacts == 0


@pytest.mark.parametrize('name, start, expected', [
    ('forward_4', (0.8, 0.8, 0.0), (4 * ROBOT.length, 0.0, 0.0)),
    ('step_back', (3.0, 0.8, 0.0), (-3 * ROBOT.length, 0.0, 0.0)),
    ('turn_left_20', (1.0, 1.0, 0.0), (0.0, 0.0, 20.0)),
    ('turn_right_20', (1.0, 1.0, 0.0), (0.0, 0.0, -20.0)),
    ('side_step_right', (1.0, 2.3, 0.0), (0.0, -2 * ROBOT.length, 0.0)),
])
def test_the_finite_moves_of_section_6_2_end_where_they_should_in_the_simulator(
        name, start, expected):
    """Measured on odometry by the primitive, on ground truth here: within 4 cm and 4° (the
    odometry's drift and the steps' 1 cm / 2° end tolerance), then done."""
    for seed in (0, 1):
        r = run(world('open_room', start=start), name, 15.0, seed=seed)
        along, across, turned = along_and_across(r)
        assert r.statuses[-1] == f'{name}: done' and r.contacts == 0
        assert (along, across) == pytest.approx(expected[:2], abs=0.04)
        assert math.degrees(turned) == pytest.approx(expected[2], abs=4.0)


# --- wall following ---------------------------------------------------------------------

@pytest.mark.parametrize('name, start, walls, corner', [
    # along the south wall of a room into its south-east corner (inner, +90°) and up the east wall
    ('wall_follow_right', (0.8, 0.45, 0.0), [], 90.0),
    ('wall_follow_left', (0.8, 2.55, 0.0), [], -90.0),
    # along a free-standing wall and round its end (outer, -180°) to its other face
    ('wall_follow_left', (1.2, 1.075, 0.0), FREE_WALL, 180.0),
    ('wall_follow_right', (1.2, 1.925, 0.0), FREE_WALL, -180.0),
])
def test_wall_following_keeps_its_clearance_along_3_m_and_a_corner(name, start, walls, corner):
    r = run(world(start=start, walls=walls), name, 20.0)
    cl = clearances(r)
    assert r.contacts == 0
    assert r.path_length >= 3.0
    assert cl.min() >= 0.15 and cl.max() <= 0.40, (cl.min(), cl.max())
    turned = math.degrees(unwrapped_yaw(r)[-1] - unwrapped_yaw(r)[0])
    assert turned == pytest.approx(corner, abs=25.0)              # it went round the corner
    assert sum('following' in s for s in r.statuses) > 0.55 * len(r.statuses)


# --- Braitenberg 3b ---------------------------------------------------------------------------

def test_braitenberg_3b_drives_ten_minutes_in_the_default_arena_without_contact():
    r = run(world('default'), 'braitenberg_3b', 600.0)
    assert r.contacts == 0
    assert r.path_length > 30.0                         # it drives, it does not stall
    assert clearances(r).min() > ROBOT.ir_min_range     # the safety layer's promise (paper §6.2)


@pytest.mark.parametrize('name', ['random_move', 'wander'])
def test_random_move_and_wander_roam_the_default_arena_without_contact(name):
    r = run(world('default'), name, 300.0, seed=2)
    assert r.contacts == 0
    assert r.path_length > 20.0
    cells = {tuple(c) for c in np.floor(r.poses[:, :2] / 0.5).astype(int)}
    assert len(cells) >= 12  # it gets about, it does not circle on the spot


# --- escape ---------------------------------------------------------------------------------

@pytest.mark.parametrize('start', [(3.4, 1.5, 0.0), (3.4, 0.5, -30.0), (0.6, 0.6, -135.0),
                                   (2.0, 2.6, 90.0)])
def test_escape_turns_about_180_degrees_then_moves_away(start):
    r = run(world(start=start, walls=[]), 'escape', 12.0)
    assert r.contacts == 0
    phases = [s.split(':')[1].split('[')[0].strip() for s in r.statuses]
    # it goes on while selected
    assert 'running' in phases and phases[-1] in ('running', 'following')
    end_turn = phases.index('running')
    yaw = unwrapped_yaw(r)
    assert abs(math.degrees(yaw[end_turn] - yaw[0])) == pytest.approx(180.0, abs=30.0)
    start_xy = r.poses[0, :2]
    assert np.hypot(*(r.poses[end_turn, :2] - start_xy)) < 0.1    # the turn is on the spot
    run_path = np.concatenate([[0.0],
                               np.cumsum(np.hypot(*np.diff(r.poses[end_turn:, :2], axis=0).T))])
    away = end_turn + int(np.argmax(run_path >= 0.8))           # after the run's first 0.8 m
    assert run_path[-1] >= 0.8
    assert np.hypot(*(r.poses[away, :2] - start_xy)) > 0.5        # then away
    room = clearances(r)
    assert room[away] > room[0] + 0.3                              # away from the wall it faced


# --- orbit ----------------------------------------------------------------------------------

def pillar_of(r):
    return next(w for w in r.sim.walls() if w.id == 'pillar')


def laps(r, centre):
    """The angle the robot has gone round `centre` since the start, per pose (rad, >= 0)."""
    angle = np.unwrap(np.arctan2(r.poses[:, 1] - centre[1], r.poses[:, 0] - centre[0]))
    return np.abs(angle - angle[0])


def test_orbit_goes_once_round_a_free_standing_object_at_a_constant_distance():
    r = run(world('open_room', start=(1.7, 0.875, 0.0)), 'orbit', 60.0)
    pillar = pillar_of(r)
    cx, cy = pillar.points.mean(axis=0)
    around = laps(r, (cx, cy))
    assert around.max() >= 2.0 * math.pi
    loop = slice(0, int(np.argmax(around >= 2.0 * math.pi)) + 1)
    radius = np.hypot(r.poses[loop, 0] - cx, r.poses[loop, 1] - cy)
    spread = (radius.max() - radius.min()) / radius.mean()
    assert spread < 0.30, spread
    assert r.contacts == 0
    assert clearances(r, [pillar])[loop].min() > 0.15


@pytest.mark.parametrize('seed', [0, 1, 2])
def test_orbit_circles_the_pillar_at_its_orbit_distance_and_closes_its_path(seed):
    """Started beside open_room's pillar at orbit_distance (0.35 m, not wall following's 0.25 m):
    one lap keeps the body 0.35 +- 0.03 m from the pillar on average (never nearer than 0.25 m),
    the centre 0.76-0.83 m from the pillar's centre (0.2 m half side + 0.35 + 0.175 half width on
    the faces, more round the corners), and comes back within 8 cm of where it started."""
    gains = BehaviourBank().gains
    distance = gains['orbit_distance']
    assert distance >= gains['wall_distance'] + 0.08
    # the pillar on the left, below its south face
    start = (1.7, 1.3 - 0.01 - HALF_W - distance, 0.0)
    r = run(world('open_room', start=start), 'orbit', 45.0, seed=seed)
    pillar = pillar_of(r)
    centre = pillar.points.mean(axis=0)
    around = laps(r, centre)
    assert around.max() >= 2.0 * math.pi
    lap = int(np.argmax(around >= 2.0 * math.pi))
    cl = clearances(r, [pillar])[:lap + 1]
    assert cl.mean() == pytest.approx(distance, abs=0.03) and cl.min() > distance - 0.10
    radius = np.hypot(*(r.poses[:lap + 1, :2] - centre).T)
    assert 0.76 < radius.mean() < 0.83
    assert np.hypot(*(r.poses[lap, :2] - r.poses[0, :2])) < 0.08  # the path closes
    assert r.contacts == 0


# --- search_passage ---------------------------------------------------------------------------

@pytest.mark.parametrize('start', [(0.8, 1.075, 0.0), (0.8, 0.9, 0.0), (1.0, 0.5, 60.0)])
def test_search_passage_finds_the_gap_and_goes_through(start):
    r = run(world(start=start, walls=WALL_GAP), 'search_passage', 60.0,
            until=lambda sim, status: 'done' in status)
    assert r.statuses[-1] == 'search_passage: done'
    assert r.contacts == 0
    x, y, _ = r.poses[-1]
    # the whole body beyond the wall, in the gap's lane
    assert y > 1.5 + ROBOT.length / 2.0 + 0.1 and 2.0 < x < 2.8
    assert clearances(r).min() > 0.05


def test_search_passage_does_not_take_a_gap_narrower_than_passage_width():
    # a 0.45 m gap: the body is 0.35 m wide
    narrow = [{'id': 'divider_west', 'points': [[0.0, 1.5], [2.0, 1.5]]},
              {'id': 'divider_east', 'points': [[2.45, 1.5], [4.0, 1.5]]}]
    r = run(world(start=(0.8, 1.075, 0.0), walls=narrow), 'search_passage', 40.0)
    assert any('measuring gap' in s for s in r.statuses)        # it found the gap ...
    assert r.poses[:, 1].max() < 1.5 - HALF_W                   # ... and did not squeeze into it
    assert r.contacts == 0 and r.statuses[-1] == 'search_passage: following'


# --- position_at_object ---------------------------------------------------------------------

@pytest.mark.parametrize('start', [(1.0, 1.5, 0.0), (1.0, 1.2, 35.0), (2.0, 0.6, 60.0),
                                   (2.9, 1.9, 150.0)])
def test_position_at_object_ends_facing_the_object_at_the_set_distance(start):
    target = BehaviourBank().gains['object_distance']
    r = run(world('open_room', start=start), 'position_at_object', 20.0)
    pillar = [w for w in r.sim.walls() if w.id == 'pillar'][0]
    cx, cy = pillar.points.mean(axis=0)
    x, y, yaw = r.poses[-1]
    assert r.contacts == 0
    assert clearances(r, [pillar])[-1] == pytest.approx(target, abs=0.05)
    bearing = math.atan2(cy - y, cx - x) - yaw
    assert abs(math.degrees(math.atan2(math.sin(bearing), math.cos(bearing)))) < 15.0
    assert np.abs(r.commands[-20:, 0]).max() < 0.02                # it has come to rest there


# --- round_trip -------------------------------------------------------------------------------

@pytest.mark.parametrize('start', [(1.0, 1.0, 0.0), (3.0, 2.0, 90.0), (2.8, 1.5, 180.0),
                                   (1.0, 2.5, -20.0)])
def test_round_trip_returns_to_its_start(start):
    r = run(world('open_room', start=start), 'round_trip', 90.0,
            until=lambda sim, status: 'done' in status)
    assert r.statuses[-1] == 'round_trip: done'
    assert r.contacts == 0
    away = np.hypot(r.poses[:, 0] - start[0], r.poses[:, 1] - start[1])
    assert away.max() > 0.7                                        # it went out ...
    assert away[-1] < 0.5                                          # ... and came back


# --- sit_and_rest ------------------------------------------------------------------------------

def test_sit_and_rest_holds_still_so_active_reads_false():
    sim = Simulator(world('open_room'), seed=1)
    bank, virtual = BehaviourBank(), VirtualSensors(SENSOR_DEFAULTS)
    frame, active = sim.observe(), []
    for k in range(120):
        cmd = bank.step(frame, {'forward' if k < 40 else 'sit_and_rest': 1.0})
        frame = sim.step(cmd.v, cmd.omega)
        active.append(virtual.update(frame).active)
        if k == 59:
            rest_pose = sim.pose
    assert all(active[5:40])                                       # moving reads active ...
    assert not any(active[50:])                                    # ... resting does not
    assert np.allclose(sim.pose, rest_pose, atol=1e-4)
    assert cmd.status == 'sit_and_rest: resting'


# --- the three controllers -----------------------------------------------------------------------

SCHEDULE = [('braitenberg_3b', 4.0), ('escape', 5.0), ('random_move', 6.0),
            ('wall_follow_right', 5.0), ('round_trip', 6.0), ('position_at_object', 3.0),
            ('random_move', 4.0)]


def scheduled(controller, seed=7):
    sim = Simulator(world('default'), seed=seed)
    bank = BehaviourBank(seed=seed, controller=controller)
    frame, commands = sim.observe(), []
    for name, seconds in SCHEDULE:
        for _ in range(int(seconds * sim.sensor_rate)):
            cmd = bank.step(frame, {other: float(other == name) for other in bank.ids})
            frame = sim.step(cmd.v, cmd.omega)
            commands.append((cmd.v, cmd.omega, cmd.status))
    return commands


def test_the_three_controllers_agree_on_a_one_hot_selection():
    before = scheduled('switch_before')
    assert scheduled('switch_after') == before  # bit for bit, a whole closed-loop run
    assert scheduled('mix') == before
    assert len({s for _, _, s in before}) > 5


def test_mix_combines_the_outputs_of_the_primitives_with_their_weights():
    weights = {'braitenberg_3b': 0.7, 'wall_follow_right': 0.3}
    sim = Simulator(world('default'), seed=3)
    mix = BehaviourBank(controller='mix')
    alone = {name: BehaviourBank() for name in weights}  # each primitive in a bank of its own
    frame = sim.observe()
    mixed_any = False
    for _ in range(400):
        cmd = mix.step(frame, weights)
        raw = {}
        for name, bank in alone.items():
            bank.step(frame, {name: 1.0})
            raw[name] = bank.last_outputs[name]
        v = sum(w * raw[n][0] for n, w in weights.items())
        omega = sum(w * raw[n][1] for n, w in weights.items())
        expected = mix.safety.apply(v, omega, Perception(frame, mix.sectors))
        assert (cmd.v, cmd.omega) == pytest.approx(expected[:2], abs=1e-9)
        mixed_any |= abs(raw['braitenberg_3b'][1] - raw['wall_follow_right'][1]) > 0.2
        frame = sim.step(cmd.v, cmd.omega)
    assert mixed_any  # the two really disagreed somewhere
    assert sim.contacts == 0


def test_wall_following_copes_with_a_wall_taken_away_during_the_run():
    """The paper moves walls during a run: the primitives use no map, only what they sense now."""
    w = world(start=(1.2, 1.925, 0.0), walls=[dict(FREE_WALL[0], movable=True)])
    sim, bank = Simulator(w, seed=0), BehaviourBank()
    frame, statuses = sim.observe(), []
    for k in range(int(40.0 * sim.sensor_rate)):
        if k == int(6.0 * sim.sensor_rate):
            assert statuses[-1] == 'wall_follow_right: following'
            sim.remove_wall('free_wall')
        cmd = bank.step(frame, {'wall_follow_right': 1.0})
        frame = sim.step(cmd.v, cmd.omega)
        statuses.append(cmd.status)
    after = statuses[int(6.0 * sim.sensor_rate):]
    lost = next(i for i, s in enumerate(after) if 'following' not in s)
    assert lost < 10                                         # it noticed at once
    assert 'wall_follow_right: following' in after[lost:]    # and found another wall (the room's)
    assert sim.contacts == 0

"""Sensor readings against hand-computed values at known poses; lights; moving walls."""
import math

import numpy as np
import pytest

from emobot_common.contract import NUM_IR
from emobot_common.robot_model import load_robot

from emobot_sim.simulator import Simulator
from emobot_sim.world import load_world
from sim_worlds import one_wall, room

ROBOT = load_robot()
SURFACE = 0.01            # the wall along y = 0 is 2 cm thick


def place(sim, x, y, yaw_deg):
    """Put the robot at a pose and read the sensors there (a zero-command tick from rest)."""
    sim.body.position = (x, y)
    sim.body.angle = math.radians(yaw_deg)
    sim.space.reindex_shapes_for_body(sim.body)
    return sim.step(0.0, 0.0)


def expected_ranges_to_the_wall(x, y, yaw_deg):
    """By hand: each beam's three parallel rays (-3.5, 0, +3.5 cm across) hit the
    plane y = 0.01 at t = (origin_y - 0.01) / -sin(direction); the beam reads the
    nearest, folded below 0.10 m, +inf beyond 0.80 m."""
    yaw = math.radians(yaw_deg)
    out = []
    for pose in ROBOT.ir:
        c, s = math.cos(pose.heading), math.sin(pose.heading)
        best = math.inf
        for lateral in (-ROBOT.ir_beam_width / 2, 0.0, ROBOT.ir_beam_width / 2):
            lx, ly = pose.x - s * lateral, pose.y + c * lateral
            oy = y + math.sin(yaw) * lx + math.cos(yaw) * ly
            down = -math.sin(yaw + pose.heading)
            if down > 1e-9:
                best = min(best, (oy - SURFACE) / down)
        if best < ROBOT.ir_min_range:
            best = ROBOT.ir_min_range ** 2 / best
        out.append(best if best <= ROBOT.ir_max_range else math.inf)
    return np.array(out)


@pytest.mark.parametrize('yaw_deg', [-90.0, -60.0, -125.0, 0.0, 180.0, 90.0, -10.0])
def test_ranges_match_hand_computed_distances_to_a_wall(yaw_deg):
    sim = Simulator(one_wall(), noise=False)
    frame = place(sim, 0.0, 0.5, yaw_deg)
    expected = expected_ranges_to_the_wall(0.0, 0.5, yaw_deg)
    np.testing.assert_allclose(frame.ranges, expected, rtol=0, atol=1e-9)
    if yaw_deg == -90.0:
        assert frame.ranges[0] == pytest.approx(0.5 - 0.225 - SURFACE)
        assert np.isinf(frame.ranges[9])          # the back faces away


def test_front_range_in_the_open_room():
    sim = Simulator(load_world('open_room'), noise=False)
    ranges = sim.observe().ranges
    assert ranges[0] == pytest.approx(1.8 - 0.01 - (1.0 + 0.225))     # the pillar's west face
    assert ranges[9] == pytest.approx((1.0 - 0.225) - 0.01)           # the west wall behind
    assert all(np.isinf(ranges[i]) for i in (4, 5, 6, 12, 13, 14))    # the side walls: 1.3 m away


def test_below_min_range_the_reading_folds_back():
    """A Sharp ranger 5 cm from a wall reads 0.1^2 / 0.05 = 0.2 m; at 1 cm nothing."""
    sim = Simulator(one_wall(), noise=False)
    frame = place(sim, 0.0, 0.225 + SURFACE + 0.05, -90.0)
    assert frame.ranges[0] == pytest.approx(0.2)
    frame = place(sim, 0.0, 0.225 + SURFACE + 0.01, -90.0)
    assert frame.ranges[0] == math.inf
    assert not np.isnan(frame.ranges).any() and not np.isneginf(frame.ranges).any()


def test_a_post_between_two_beams_is_invisible():
    """Beams 4 and 5 (left, 12 cm apart, 7 cm wide) leave a gap; a 2 cm post in it is not seen."""
    def left_ranges(post_x):
        post = {'id': 'post', 'thickness': 0.01,
                'points': [[post_x - 0.005, 3.475], [post_x + 0.005, 3.475]]}
        sim = Simulator(room(start=(3.0, 3.0, 0.0), walls=[post]), noise=False)
        return sim.observe().ranges[[4, 5]]
    assert np.isinf(left_ranges(3.06)).all()
    assert left_ranges(3.12)[0] == pytest.approx(3.475 - 0.005 - 3.175)
    assert left_ranges(3.0)[1] == pytest.approx(3.475 - 0.005 - 3.175)


def test_noise_grows_with_distance_and_is_seeded():
    sim = Simulator(one_wall(start=(0.0, 0.5 + 0.225 + SURFACE, -90.0)), seed=11)
    readings = np.array([sim.step(0.0, 0.0).ranges[0] for _ in range(400)])
    assert readings.mean() == pytest.approx(0.5, abs=0.003)
    assert readings.std() == pytest.approx(ROBOT.ir_noise_std, rel=0.2)
    near = Simulator(one_wall(start=(0.0, 0.2 + 0.225 + SURFACE, -90.0)), seed=11)
    near_readings = np.array([near.step(0.0, 0.0).ranges[0] for _ in range(400)])
    assert near_readings.std() == pytest.approx(ROBOT.ir_noise_std * (0.2 / 0.5) ** 2, rel=0.2)
    assert near_readings.min() >= ROBOT.ir_min_range


def test_the_right_sensor_sees_a_food_light_only_when_facing_it():
    sim = Simulator(load_world('open_room'), noise=False)
    ambient = sim.world.ambient_lux
    # The light at (3, 0) shines north; the right sensor at (3, 0.325) looks south onto it.
    frame = place(sim, 3.0, 0.5, 0.0)
    d = 0.325 - 0.012                      # to the lamp's glass, 2 mm off the wall's surface
    assert frame.light_right == pytest.approx(ambient + 10.0 / d ** 2, rel=1e-6)
    assert sim.food_in_view() == ('food_south',)
    previous = frame.light_right
    for yaw in (15.0, 30.0, 45.0, 60.0):   # turning away: the incidence angle grows, cos^4
        lux = place(sim, 3.0, 0.5, yaw).light_right
        assert ambient < lux < previous
        previous = lux
    # the sensor faces north
    assert place(sim, 3.0, 0.5, 180.0).light_right == pytest.approx(ambient)
    assert sim.food_in_view() == ()
    # the sensor faces east
    assert place(sim, 3.0, 0.5, 90.0).light_right == pytest.approx(ambient)
    # faces it, far away
    assert place(sim, 3.0, 2.5, 0.0).light_right < ambient + sim._light.in_view_lux
    assert sim.food_in_view() == ()


def test_a_wall_between_hides_the_light():
    sim = Simulator(load_world('open_room'), noise=False)
    seen = place(sim, 3.0, 1.0, 0.0).light_right
    assert seen > sim.world.ambient_lux + 10.0
    sim.move_wall('pillar', dx=1.0, dy=-1.0)  # the pillar now stands at y 0.3..0.7, x 2.8..3.2
    assert place(sim, 3.0, 1.0, 0.0).light_right == pytest.approx(sim.world.ambient_lux)
    sim.remove_wall('pillar')
    assert place(sim, 3.0, 1.0, 0.0).light_right == pytest.approx(seen)


def test_the_ceiling_sensor_sees_the_home_spot():
    sim = Simulator(load_world('open_room'), noise=False)
    home = sim.world.home
    ambient = sim.world.ambient_lux
    frame = place(sim, home.x, home.y, 30.0)
    assert frame.light_ceiling == pytest.approx(ambient + home.lux)
    assert sim.at_home()
    rim = place(sim, home.x + home.rx + 0.05, home.y, 0.0).light_ceiling
    assert ambient < rim < ambient + home.lux
    assert not sim.at_home()
    assert place(sim, 3.0, 0.5, 0.0).light_ceiling == pytest.approx(ambient, abs=1e-6)


def test_moving_and_removing_a_wall_changes_what_the_robot_senses_and_hits():
    sim = Simulator(load_world('open_room'), noise=False)
    assert sim.observe().ranges[0] == pytest.approx(0.565)
    sim.move_wall('pillar', dx=0.2)
    assert sim.step(0.0, 0.0).ranges[0] == pytest.approx(0.765)
    sim.remove_wall('pillar')
    assert np.isinf(sim.step(0.0, 0.0).ranges[0])
    assert [w.id for w in sim.walls()] == ['outer']
    for _ in range(80):                       # 4 s at 0.2 m/s through where the pillar stood
        sim.step(0.2, 0.0)
    assert sim.contacts == 0 and sim.pose[0] > 1.7
    sim.move_wall('pillar')                   # back at its place from the world file
    assert [w.id for w in sim.walls()] == ['outer', 'pillar']


def test_only_movable_walls_move():
    sim = Simulator(load_world('default'))
    with pytest.raises(ValueError, match="'outer' of world 'default' is not marked movable"):
        sim.remove_wall('outer')
    with pytest.raises(ValueError, match="no wall 'door'"):
        sim.move_wall('door', dx=1.0)
    with pytest.raises(ValueError, match='dx must be finite'):
        sim.move_wall('wooden_wall', dx=math.nan)
    sim.move_wall('wooden_wall', dyaw=math.pi / 2)    # swung about its root like a door
    moved = {w.id: w for w in sim.walls()}['wooden_wall']
    np.testing.assert_allclose(moved.points, [[2.0, 3.0], [3.2, 3.0]], atol=1e-12)


def test_observe_is_a_stable_copy_of_the_current_tick():
    sim = Simulator(load_world('default'), seed=2)
    first = sim.observe()
    first.ranges[:] = 0.0
    again = sim.observe()
    assert again.stamp == 0.0 and not (again.ranges == 0.0).any()
    frame = sim.step(0.1, 0.0)
    assert frame.stamp == pytest.approx(sim.period) == sim.time
    np.testing.assert_array_equal(sim.observe().ranges, frame.ranges)
    assert len(frame.ranges) == NUM_IR
    for value in (frame.light_right, frame.light_ceiling, frame.x, frame.y, frame.yaw, frame.v,
                  frame.omega):
        assert type(value) is float


@pytest.mark.parametrize('light_index', range(4))
def test_every_food_light_of_the_default_world_can_be_found(light_index):
    """0.3 m in front of each light, turned so the right sensor faces it, the robot
    stands free of the walls and sees that light and no other."""
    sim = Simulator(load_world('default'), noise=False)
    light = sim.world.lights[light_index]
    x = light.x + 0.3 * math.cos(light.facing)
    y = light.y + 0.3 * math.sin(light.facing)
    frame = place(sim, x, y, math.degrees(light.facing) - 90.0)
    assert not sim.in_contact and sim.contacts == 0
    assert sim.food_in_view() == (light.id,)
    assert frame.light_right > sim.world.ambient_lux + sim._light.in_view_lux


def test_the_default_world_start_and_home_are_free():
    sim = Simulator(load_world('default'), noise=False)
    sim.step(0.0, 0.0)
    assert not sim.in_contact and not sim.at_home()
    home = sim.world.home
    place(sim, home.x, home.y, 0.0)
    assert not sim.in_contact and sim.at_home()

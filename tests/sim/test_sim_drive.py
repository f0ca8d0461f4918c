"""The skid-steer drive: speeds and limits, traction, contacts that never let the body through."""
import math

import pytest
import yaml

from emobot_common.robot_model import load_robot

from emobot_sim.simulator import Simulator
from emobot_sim.world import World, load_world
from sim_worlds import room

ROBOT = load_robot()
TURN = math.radians(96.0)


def test_straight_drive_at_nominal_speed_covers_2_m_in_10_s():
    sim = Simulator(room())
    x0, y0, _ = sim.pose
    while sim.time < 10.0 - 1e-9:
        sim.step(0.2, 0.0)
    x, y, yaw = sim.pose
    assert sim.time == pytest.approx(10.0)
    assert math.hypot(x - x0, y - y0) == pytest.approx(2.0, rel=0.05)
    assert abs(y - y0) < 0.01 and abs(yaw) < 0.01
    assert sim.contacts == 0


def test_full_turn_at_96_deg_per_s_takes_3_75_s():
    sim = Simulator(room(start=(6.0, 3.0, 0.0)))
    turned, last = 0.0, sim.pose[2]
    while turned < 2 * math.pi:
        sim.step_physics(0.0, TURN)
        yaw = sim.pose[2]
        turned += math.atan2(math.sin(yaw - last), math.cos(yaw - last))
        last = yaw
        assert sim.time < 10.0
    assert sim.time == pytest.approx(3.75, rel=0.05)
    x, y, _ = sim.pose
    assert math.hypot(x - 6.0, y - 3.0) < 0.01          # turning on the spot


def test_tracks_obey_the_acceleration_limit():
    sim = Simulator(room())
    sim.step_physics(0.2, 0.0)
    step = ROBOT.max_track_accel * sim.dt
    assert sim.track_speeds == pytest.approx((step, step))
    sim.step(0.2, 0.0)
    assert sim.track_speeds == pytest.approx((6 * step, 6 * step))
    for _ in range(20):
        sim.step(0.2, 0.0)
    assert sim.track_speeds == pytest.approx((0.2, 0.2))
    assert sim.twist[0] == pytest.approx(0.2, rel=0.01)


def test_commands_are_clipped_keeping_the_curve():
    sim = Simulator(room())
    assert sim.track_targets(1.0, 0.0) == pytest.approx((ROBOT.max_speed, ROBOT.max_speed))
    left, right = sim.track_targets(0.2, TURN)           # 0.2 +- 0.251: beyond the tracks' 0.30
    assert max(abs(left), abs(right)) == pytest.approx(ROBOT.max_track_speed)
    assert (right + left) / (right - left) == pytest.approx(0.2 / (TURN * ROBOT.track_width / 2))
    assert sim.track_targets(0.0, 10.0) == pytest.approx(sim.track_targets(0.0, TURN))
    for bad in (math.nan, math.inf, -math.inf):
        with pytest.raises(ValueError, match='finite'):
            sim.step(bad, 0.0)
        with pytest.raises(ValueError, match='finite'):
            sim.step_physics(0.0, bad)


def test_traction_is_limited_by_floor_friction():
    """On a slippery floor the tracks spin up at 1.5 m/s^2 but the body follows at mu g only."""
    slippery = Simulator(room(floor_friction=0.05))
    grippy = Simulator(room())
    for _ in range(4):
        slippery.step(0.2, 0.0)
        grippy.step(0.2, 0.0)
    assert grippy.twist[0] == pytest.approx(0.2, rel=0.02)
    mu_g = 0.05 * 9.81
    assert slippery.twist[0] == pytest.approx(mu_g * slippery.time, rel=0.1)


def test_side_slip_when_pushed_sideways():
    """A wall pushing sideways moves the body against the tracks' lateral friction:
    driving along a wall at an angle, the robot slides along it instead of climbing it."""
    sim = Simulator(room(start=(1.0, 0.5, -20.0)))
    slip = 0.0
    for _ in range(160):
        sim.step(0.2, 0.0)
        slip = max(slip, abs(sim.twist[1]))
    assert sim.contacts >= 1
    assert slip > 0.01


def _penetration(sim):
    """Deepest overlap (m, >= 0) of the robot body with any wall now: pymunk's shape
    query lists the overlapping shapes with the deepest points of each inside the other."""
    body_shape = next(iter(sim.body.shapes))
    deepest = 0.0
    for info in sim.space.shape_query(body_shape):
        for point in info.contact_point_set.points:
            deepest = max(deepest, (point.point_b - point.point_a).length)
    return deepest


@pytest.mark.parametrize('start, command', [
    ((1.2, 1.5, 0.0), (0.2, 0.0)),          # head-on into the pillar's face
    ((1.5, 1.0, 45.0), (0.2, 0.0)),         # into its corner, at 45 degrees
    ((0.5, 0.5, -135.0), (0.2, 0.3)),       # into the room's corner, curving
    ((2.5, 1.5, 0.0), (-0.2, 0.0)),         # backing into the pillar
])
def test_no_contact_lets_the_body_overlap_a_wall(start, command):
    world = load_world('open_room')
    world = World.from_dict({**_doc_of(world), 'start': dict(zip(('x', 'y', 'yaw'), start))})
    sim = Simulator(world)
    deepest = 0.0
    for _ in range(500):
        sim.step_physics(*command)
        deepest = max(deepest, _penetration(sim))
    assert sim.contacts >= 1 and sim.in_contact
    assert deepest < 0.002
    x, y, _ = sim.pose
    assert not (1.8 < x < 2.2 and 1.3 < y < 1.7)        # not inside the pillar
    assert 0.0 < x < 4.0 and 0.0 < y < 3.0


def _doc_of(world):
    """The dict form of a shipped world, to restart it elsewhere."""
    with open(world.source) as stream:
        return yaml.safe_load(stream)


def test_the_overlap_measure_sees_an_overlap():
    sim = Simulator(room(start=(1.0, 3.0, 0.0)))
    sim.body.position = (0.2, 3.0)  # the body's back 3.5 cm into the west wall
    sim.space.reindex_shapes_for_body(sim.body)
    assert _penetration(sim) == pytest.approx(0.225 + 0.01 - 0.2, abs=1e-6)


def test_a_start_pose_inside_a_wall_is_refused_naming_the_wall():
    with pytest.raises(ValueError, match=r"<dict>: start: the robot .* at \(0.2, 3, 0 deg\) "
                                         r"overlaps wall '\w+' by 3.5 cm"):
        Simulator(room(start=(0.2, 3.0, 0.0)))
    Simulator(room(start=(0.236, 3.0, 0.0)))             # 1 mm clear of it: fine


def test_contact_events_are_counted_once_per_touch():
    sim = Simulator(room(start=(1.0, 3.0, 180.0)))   # facing the west wall 0.775 m from the front
    for _ in range(100):
        sim.step(0.2, 0.0)
    assert sim.in_contact and sim.contacts == 1
    for _ in range(20):
        sim.step(-0.2, 0.0)
    assert not sim.in_contact and sim.contacts == 1
    for _ in range(40):
        sim.step(0.2, 0.0)
    assert sim.in_contact and sim.contacts == 2


def test_pushing_against_a_wall_spins_the_odometry_not_the_robot():
    sim = Simulator(room(start=(0.5, 3.0, 180.0)), noise=False)
    for _ in range(60):
        frame = sim.step(0.2, 0.0)
    assert sim.in_contact
    x, _, _ = sim.pose
    assert x == pytest.approx(0.235, abs=0.003)          # half the length plus half the wall
    assert (frame.x == pytest.approx(0.2 * sim.time - 0.2**2 / (2 * ROBOT.max_track_accel),
                                     abs=0.01))


def test_odometry_follows_the_tracks_and_drifts_with_noise():
    exact = Simulator(room(), noise=False)
    noisy = Simulator(room(), seed=3)
    for k in range(200):
        command = (0.15, 0.3 * math.sin(k / 20.0))
        a, b = exact.step(*command), noisy.step(*command)
    x, y, yaw = exact.pose
    # odom origin = start (1, 3, 0)
    assert (a.x + 1.0, a.y + 3.0) == pytest.approx((x, y), abs=0.005)
    assert a.yaw == pytest.approx(yaw, abs=0.005)
    drift = math.hypot(b.x - a.x, b.y - a.y)
    assert 0.0005 < drift < 0.15


def test_the_same_seed_gives_the_same_run():
    def run(seed):
        sim = Simulator(load_world('default'), seed=seed)
        out = []
        for k in range(150):
            frame = sim.step(0.2, 0.8 * math.sin(k / 15.0))
            out.append((sim.pose, tuple(frame.ranges), frame.light_right, frame.x, sim.contacts))
        return out
    first, again, other = run(7), run(7), run(8)
    assert first == again
    assert first != other
    assert [p[0] for p in first] == [p[0] for p in other]   # noise never touches the physics


def test_rates_must_fit():
    with pytest.raises(ValueError, match='whole multiple'):
        Simulator(room(), physics_rate=100.0, sensor_rate=30.0)
    with pytest.raises(ValueError, match='physics_rate'):
        Simulator(room(), physics_rate=0.0)
    sim = Simulator(room(), physics_rate=200.0, sensor_rate=50.0)
    assert sim.substeps == 4
    sim.step(0.1, 0.0)
    assert sim.time == pytest.approx(0.02)

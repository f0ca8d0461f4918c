"""The vectorised ray cast against a plain one-ray-one-edge reference, at many poses.

sensors.py casts all rays of a tick (18 beams x 3 rays and the lines of sight to the
food lights) in one matrix product with a division-free hit test, and moves the
ranger fan to a pose through a precomputed linear map. Here every piece is checked
against the obvious computation: rays transformed one by one, each ray intersected
with each edge separately, the nearest kept.
"""
import math

import numpy as np
import pytest

from emobot_common.contract import NUM_IR
from emobot_common.robot_model import load_robot

from emobot_sim.sensors import RAY_TERMS, IrModel, LightModel, Sensors, WallEdges, ray_terms
from emobot_sim.simulator import Simulator
from emobot_sim.world import load_world
from sim_worlds import room

ROBOT = load_robot()


def first_hit(origin, direction, edges):
    """The nearest t >= 0 where o + t d meets an edge (q, q + e), edge by edge; inf if none."""
    (ox, oy), (dx, dy) = origin, direction
    best = math.inf
    for (qx, qy), (px, py) in edges:
        ex, ey = px - qx, py - qy
        denom = dx * ey - dy * ex
        if denom == 0.0:
            continue
        t = ((qx - ox) * ey - (qy - oy) * ex) / denom
        s = ((qx - ox) * dy - (qy - oy) * dx) / denom
        if t >= 0.0 and 0.0 <= s <= 1.0:
            best = min(best, t)
    return best


def beams_at(x, y, yaw):
    """World origin and direction of every ray, ray-major as IrModel orders them."""
    c, s = math.cos(yaw), math.sin(yaw)
    n = ROBOT.ir_rays_per_beam
    rays = []
    for lateral in np.linspace(-ROBOT.ir_beam_width / 2, ROBOT.ir_beam_width / 2, n):
        for pose in ROBOT.ir:
            hc, hs = math.cos(pose.heading), math.sin(pose.heading)
            lx, ly = pose.x - hs * lateral, pose.y + hc * lateral
            rays.append(
                ((x + c * lx - s * ly, y + s * lx + c * ly), (c * hc - s * hs, s * hc + c * hs)))
    return rays


def poses(world, count, seed):
    rng = np.random.default_rng(seed)
    return [(rng.uniform(0.05, world.size[0] - 0.05), rng.uniform(0.05, world.size[1] - 0.05),
             rng.uniform(-math.pi, math.pi)) for _ in range(count)]


@pytest.mark.parametrize('name', ['default', 'open_room'])
def test_the_fan_and_the_solve_match_one_ray_at_a_time(name):
    world = load_world(name)
    edges = WallEdges(world.walls)
    ir = IrModel(ROBOT)
    for x, y, yaw in poses(world, 60, seed=1):
        rays = beams_at(x, y, yaw)
        expected_terms = np.array([ray_terms(ox, oy, dx, dy) for (ox, oy), (dx, dy) in rays]).T
        np.testing.assert_allclose(ir.rays(x, y, yaw), expected_terms, rtol=0, atol=1e-12)
        expected = np.array([first_hit(o, d, edges.edges) for o, d in rays])
        got = edges.solve(ir.rays(x, y, yaw))
        assert np.array_equal(np.isinf(got), np.isinf(expected))
        np.testing.assert_allclose(got[np.isfinite(got)], expected[np.isfinite(expected)],
                                   rtol=0, atol=1e-9)
        beams = ir.true_distances(got)         # each beam: the nearest of its parallel rays
        np.testing.assert_array_equal(beams,
                                      got.reshape(ROBOT.ir_rays_per_beam, NUM_IR).min(axis=0))


def test_rays_along_an_edge_and_parallel_ones_are_not_hits():
    """A ray lying on an edge's line (0 / 0) or parallel to it (x / 0) never reports that edge."""
    walls = room(width=4.0, height=3.0).walls
    edges = WallEdges(walls)
    inner_south = 0.01            # the outer wall is 2 cm thick: its inner surface is at y = 0.01
    rays = np.array([ray_terms(1.0, inner_south, 1.0, 0.0),    # along the inner face, eastwards
                     ray_terms(1.0, 0.5, 1.0, 0.0),  # parallel to the south wall, in the room
                     ray_terms(1.0, 0.5, 0.0, -1.0)]).T        # straight down onto it
    got = edges.solve(rays)
    # the east wall ahead, not the face it runs along
    assert got[0] == pytest.approx(4.0 - 0.01 - 1.0)
    assert got[1] == pytest.approx(4.0 - 0.01 - 1.0)
    assert got[2] == pytest.approx(0.5 - inner_south)


def test_a_world_without_walls_left_sees_nothing():
    rays = np.array([ray_terms(0.0, 0.0, 1.0, 0.0)] * 3).T
    assert rays.shape == (RAY_TERMS, 3)
    assert np.isinf(WallEdges([]).solve(rays)).all()


@pytest.mark.parametrize('name', ['default', 'open_room'])
def test_one_cast_per_tick_reads_what_the_separate_casts_read(name):
    """Sensors.read casts the rangers and the lights' lines of sight together; each part must be
    what it would be alone (the IR from its own cast, the light from LightModel's own cast in
    in_view)."""
    world = load_world(name)
    edges = WallEdges(world.walls)
    sensors = Sensors(ROBOT, world)
    ir, light = IrModel(ROBOT), LightModel(ROBOT, world)
    rng = np.random.default_rng(7)
    seen_a_light = 0
    for x, y, yaw in poses(world, 200, seed=2):
        noise = rng.standard_normal(NUM_IR)
        ranges, right, ceiling = sensors.read(edges, x, y, yaw, noise)
        alone = ir.readings(edges.solve(ir.rays(x, y, yaw)), noise)
        # (one matrix product or two: rounding only)
        assert np.array_equal(np.isinf(ranges), np.isinf(alone))
        np.testing.assert_allclose(ranges[np.isfinite(ranges)], alone[np.isfinite(alone)],
                                   rtol=1e-12, atol=0)
        lux, lit, sight = light.sight_lines(x, y, yaw)
        if sight is not None:
            lux = light.shaded(lux, lit, edges.solve(sight))
        assert right == pytest.approx(world.ambient_lux + sum(lux), rel=1e-12)
        assert ceiling == light.ceiling_lux(x, y, yaw)
        seen_a_light += bool(light.in_view(edges, x, y, yaw, min_lux=0.5))
    assert seen_a_light > 20          # the lines of sight were really exercised


def test_a_run_is_the_same_for_the_same_seed():
    def run(seed):
        sim = Simulator(load_world('default'), seed=seed)
        frames = [sim.step(0.2 * math.sin(k / 30.0), 0.9 * math.cos(k / 23.0)) for k in range(400)]
        return np.array([
            np.concatenate([f.ranges, [f.light_right, f.light_ceiling, f.x, f.y, f.yaw]])
            for f in frames
        ]), sim.contacts
    first, again, other = run(5), run(5), run(6)
    assert np.array_equal(first[0], again[0]) and first[1] == again[1]
    assert not np.array_equal(first[0], other[0])

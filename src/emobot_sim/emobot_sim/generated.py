"""Generated arenas: random rooms with wall stubs, free walls, pillars, posts and narrow passages.

For testing a controller in worlds nobody tuned it on (tests/behaviours and the
`clearance` experiment): `random_world(seed)` is a World of the ordinary schema
(world.py, docs/sim.md), the same for the same seed, with a start pose whose
body is at least `start_clearance` from every wall (emobot_sim.clearance).
`free_pose(world, rng)` draws such a pose in any world.

What a room holds (each count and size drawn from the seed):
- an outer rectangle of 3-5 m x 2.5-4 m;
- 1-3 stubs: walls 0.3-1.5 m long standing into the room from the outer wall,
  square to it or slanted up to 45°, so with 2 cm ends;
- 0-2 free-standing walls, 0.3-1.5 m long at any angle;
- 1-3 pillars, squares or rectangles of 0.1-0.5 m at any angle, and 0-3 posts,
  2-5 cm squares (table legs, which fall between the beams);
- 0-1 divider across the room with a passage 0.5-0.9 m wide (the body is 0.35 m
  wide, so a passage below 0.55 m cannot be passed at 0.10 m from its sides).
"""
import math

import numpy as np

from emobot_common.robot_model import load_robot

from emobot_sim.clearance import clearance
from emobot_sim.world import World

STREAM = 0x14C1
"""Mixed into the seed, so a world's seed draws numbers no other generator of the project draws."""


def _box(rng, cx, cy, sx, sy):
    yaw = rng.uniform(0.0, math.pi / 2.0)
    c, s = math.cos(yaw), math.sin(yaw)
    corners = [(-sx / 2, -sy / 2), (sx / 2, -sy / 2), (sx / 2, sy / 2), (-sx / 2, sy / 2)]
    return [[round(cx + c * u - s * v, 4), round(cy + s * u + c * v, 4)] for u, v in corners]


def _layout(rng):
    width, height = round(rng.uniform(3.0, 5.0), 2), round(rng.uniform(2.5, 4.0), 2)
    walls = [{'id': 'outer', 'closed': True,
              'points': [[0.0, 0.0], [width, 0.0], [width, height], [0.0, height]]}]

    def inside(margin):
        return rng.uniform(margin, width - margin), rng.uniform(margin, height - margin)

    for i in range(int(rng.integers(1, 4))):
        side = int(rng.integers(4))
        length = rng.uniform(0.3, 1.5)
        slant = rng.uniform(-math.pi / 4.0, math.pi / 4.0) if rng.random() < 0.5 else 0.0
        along = rng.uniform(0.3, 0.7)
        base, normal = [((along * width, 0.0), math.pi / 2.0), ((width, along * height), math.pi),
                        ((along * width, height), -math.pi / 2.0),
                        ((0.0, along * height), 0.0)][side]
        heading = normal + slant
        tip = (base[0] + length * math.cos(heading), base[1] + length * math.sin(heading))
        walls.append({'id': f'stub_{i}', 'points': [[round(base[0], 4), round(base[1], 4)],
                                                    [round(tip[0], 4), round(tip[1], 4)]]})
    for i in range(int(rng.integers(0, 3))):
        cx, cy = inside(0.6)
        length, heading = rng.uniform(0.3, 1.5), rng.uniform(0.0, math.pi)
        dx, dy = length / 2.0 * math.cos(heading), length / 2.0 * math.sin(heading)
        walls.append({'id': f'wall_{i}', 'points': [[round(cx - dx, 4), round(cy - dy, 4)],
                                                    [round(cx + dx, 4), round(cy + dy, 4)]]})
    for i in range(int(rng.integers(1, 4))):
        cx, cy = inside(0.5)
        walls.append({'id': f'pillar_{i}', 'closed': True,
                      'points': _box(rng, cx, cy, rng.uniform(0.1, 0.5), rng.uniform(0.1, 0.5))})
    for i in range(int(rng.integers(0, 4))):
        cx, cy = inside(0.4)
        size = rng.uniform(0.02, 0.05)
        walls.append({'id': f'post_{i}', 'closed': True, 'points': _box(rng, cx, cy, size, size)})
    if rng.random() < 0.6:
        gap = rng.uniform(0.5, 0.9)
        if rng.random() < 0.5:  # a divider at x = const, the passage somewhere along it
            x = round(rng.uniform(0.35, 0.65) * width, 4)
            y0 = rng.uniform(0.3, height - 0.3 - gap)
            walls += [{'id': 'divider_a', 'points': [[x, 0.0], [x, round(y0, 4)]]},
                      {'id': 'divider_b', 'points': [[x, round(y0 + gap, 4)], [x, height]]}]
        else:
            y = round(rng.uniform(0.35, 0.65) * height, 4)
            x0 = rng.uniform(0.3, width - 0.3 - gap)
            walls += [{'id': 'divider_a', 'points': [[0.0, y], [round(x0, 4), y]]},
                      {'id': 'divider_b', 'points': [[round(x0 + gap, 4), y], [width, y]]}]
    return width, height, walls


def _enclosed(world, x, y) -> np.ndarray:
    """Whether each point lies inside an odd number of the closed walls:
    in a room, not in a pillar."""
    count = np.zeros(np.shape(x), dtype=int)
    for wall in world.walls:
        if not wall.closed:
            continue
        for x0, y0, x1, y1 in wall.segments():            # even-odd rule, a ray towards +x
            crosses = (y0 > y) != (y1 > y)
            with np.errstate(divide='ignore', invalid='ignore'):
                at = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
            count += crosses & (x < at)
    return count % 2 == 1


def free_pose(world, rng, min_clearance: float = 0.25, robot=None, tries: int = 10000) -> tuple:
    """A pose (x, y, yaw) in the world's room (inside its closed outer wall, outside its pillars)
    whose body is at least min_clearance from every wall."""
    robot = robot or load_robot()
    for _ in range(tries // 100):
        poses = np.column_stack([rng.uniform(0.0, world.size[0], 100),
                                 rng.uniform(0.0, world.size[1], 100),
                                 rng.uniform(-math.pi, math.pi, 100)])
        good = np.flatnonzero((clearance(poses, robot, world.walls) >= min_clearance)
                              & _enclosed(world, poses[:, 0], poses[:, 1]))
        if good.size:
            return tuple(float(v) for v in poses[good[0]])
    raise ValueError(
        f'{world.name}: no pose {min_clearance} m clear of the walls in {tries} tries')


def random_world(seed: int, start_clearance: float = 0.25, robot=None) -> World:
    """A random arena (see the module docstring), the same for the same seed."""
    rng = np.random.default_rng([int(seed), STREAM])
    width, height, walls = _layout(rng)
    doc = {'name': f'generated_{seed}', 'description': f'random_world({seed})',
           'size': [width, height], 'walls': walls, 'lights': [],
           'home': {'x': round(width / 2.0, 2), 'y': round(height / 2.0, 2), 'rx': 0.3, 'ry': 0.2,
                    'lux': 400.0},
           'start': {'x': width / 2.0, 'y': height / 2.0, 'yaw': 0.0}}
    world = World.from_dict(doc, source=f'<random_world({seed})>')
    x, y, yaw = free_pose(world, rng, start_clearance, robot)
    doc['start'] = {'x': x, 'y': y, 'yaw': math.degrees(yaw)}
    return World.from_dict(doc, source=f'<random_world({seed})>')

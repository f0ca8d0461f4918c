"""The default thresholds against the headless simulator's lux scale (docs/sim.md).

The simulator knows the truth (`at_home`, `food_in_view`); the virtual sensors see
only the noisy readings. With the defaults they must tell the same story.
"""
import math
import os

import yaml

from emobot_sensors.parameters import DEFAULTS
from emobot_sensors.virtual_sensors import VirtualSensors
import emobot_sim
from emobot_sim.simulator import Simulator
from emobot_sim.world import World, load_world

DEFAULT_WORLD = os.path.join(os.path.dirname(emobot_sim.__file__), 'worlds', 'default.yaml')


def nearest(ranges, indices):
    seen = [ranges[i] for i in indices if math.isfinite(ranges[i])]
    return min(seen) if seen else 1.0


def wander(frame):
    """Keep a wall on the right, turn from what is ahead: passes the food lights in the walls."""
    front, right = nearest(frame.ranges, (0, 1, 2, 16, 17)), nearest(frame.ranges, (13, 14, 15))
    if front < 0.35:
        return 0.0, 1.5
    if right < 0.25:
        return 0.15, 0.6
    if right < 0.6:
        return 0.2, -2.0 * (right - 0.4)
    return 0.2, -0.3


def test_home_is_seen_over_the_home_spot_and_not_away_from_it():
    with open(DEFAULT_WORLD) as stream:
        doc = yaml.safe_load(stream)
    # on the spot, facing away
    doc['start'] = {'x': doc['home']['x'], 'y': doc['home']['y'], 'yaw': -90}
    sim = Simulator(World.from_dict(doc), seed=0)
    core = VirtualSensors(DEFAULTS)
    assert sim.at_home() and core.update(sim.observe()).home
    # 1 m away
    readings = [(core.update(sim.step(0.2, 0.0)).home, sim.at_home()) for _ in range(100)]
    assert readings[-1] == (False, False)
    assert all(home for home, truth in readings if truth)          # never lost while over the spot
    # let go just past the rim, where the fading light exp(-(d / falloff)^2) falls below
    # home_off_lux
    spot = doc['home']
    past_rim = spot['falloff'] * math.sqrt(
        math.log(spot['lux'] / (DEFAULTS['home_off_lux'] - doc['ambient_lux'])))
    assert sum(home != truth for home, truth in readings) <= past_rim / (0.2 * sim.period) + 2


def test_food_follows_the_lights_in_view_with_one_edge_per_light():
    sim = Simulator(load_world('default'), seed=1)
    core = VirtualSensors(DEFAULTS)
    frame, food, truth = sim.observe(), [], []
    while sim.time < 300.0:
        frame = sim.step(*wander(frame))
        food.append(core.update(frame).food)
        truth.append(bool(sim.food_in_view()))
    edges = lambda xs: sum(b and not a for a, b in zip([False] + xs, xs))  # noqa: E731
    assert edges(truth) >= 5                                       # the wander did pass lights
    assert edges(food) == edges(truth)
    assert sum(f == t for f, t in zip(food, truth)) / len(food) > 0.97


def _parked_at_the_rim(params, seconds=20.0):
    """Home rising edges of a robot standing where the ceiling reads home_on_lux (noise-free)."""
    world = load_world('default')
    home = world.home
    sim = Simulator(world, seed=3)
    lo, hi = 0.0, 3.0 * max(home.rx, home.ry)        # bisect the distance east of the centre
    for _ in range(60):
        mid = (lo + hi) / 2.0
        x = home.x + mid
        lux = sim._light.ceiling_lux(x - sim.robot.light_ceiling.x, home.y, 0.0)
        lo, hi = (mid, hi) if lux >= params['home_on_lux'] else (lo, mid)
    doc = {'x': home.x + lo - sim.robot.light_ceiling.x, 'y': home.y, 'yaw': 0.0}
    sim = Simulator(World.from_dict({**_world_doc(), 'start': doc}), seed=3)
    core = VirtualSensors(params)
    states = [core.update(sim.step(0.0, 0.0)).home for _ in range(int(seconds * sim.sensor_rate))]
    return sum(b and not a for a, b in zip([False] + states, states))


def _world_doc():
    with open(DEFAULT_WORLD) as stream:
        return yaml.safe_load(stream)


def test_a_robot_parked_at_the_edge_of_the_home_spot_gives_one_home_edge():
    assert _parked_at_the_rim(DEFAULTS) == 1
    # the same robot with a single threshold (no hysteresis) flickers: the test can fail
    assert _parked_at_the_rim({**DEFAULTS, 'home_off_lux': DEFAULTS['home_on_lux']}) > 5

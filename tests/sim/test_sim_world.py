"""Worlds: the shipped arenas, their corner counts from the geometry, and validation."""
import copy
import math

import numpy as np
import pytest
import yaml

from emobot_sim.world import World, load_world, world_names
from sim_corners import corner_counts


def test_shipped_worlds_load():
    assert {'default', 'open_room'} <= set(world_names())
    for name in world_names():
        world = load_world(name)
        assert world.name == name
        assert world.walls and world.home.rx > 0


def test_default_world_has_the_corners_of_fig_9():
    """13 x +90, 3 x -180, 1 x -90 as in the paper (plus 4 bevels x -45 to close the loop)."""
    counts, total, holes = corner_counts(load_world('default'))
    assert counts == {90: 13, -180: 3, -90: 1, -45: 4}
    assert holes == 0
    assert total == pytest.approx(360.0)


def test_default_world_is_3_by_4_m_with_four_food_lights_and_one_home():
    world = load_world('default')
    points = np.vstack([w.points for w in world.walls])
    assert (np.ptp(points[:, 0]) == pytest.approx(4.0)
            and np.ptp(points[:, 1]) == pytest.approx(3.0))
    assert len(world.lights) == 4
    assert [w.id for w in world.walls if w.movable] == ['wooden_wall']


def test_open_room_is_a_room_with_one_free_standing_object():
    counts, total, holes = corner_counts(load_world('open_room'))
    assert holes == 1
    assert counts == {90: 4, -90: 4}          # the room's corners and the pillar's
    assert total == pytest.approx(0.0, abs=1e-9)


def test_moved_wall_rotates_about_its_first_point():
    wall = load_world('default').walls_by_id['wooden_wall']
    moved = wall.moved(0.5, 0.0, math.pi / 2)
    np.testing.assert_allclose(moved.points, [[2.5, 3.0], [3.7, 3.0]], atol=1e-12)


MINIMAL = {
    'name': 'box', 'size': [2.0, 2.0],
    'walls': [{'id': 'outer', 'closed': True, 'points': [[0, 0], [2, 0], [2, 2], [0, 2]]}],
    'lights': [{'id': 'lamp', 'x': 1.0, 'y': 0.0, 'facing': 90, 'intensity': 10}],
    'home': {'x': 1.0, 'y': 1.5, 'rx': 0.3, 'ry': 0.2, 'lux': 300},
    'start': {'x': 1.0, 'y': 1.0},
}


def test_from_dict_fills_defaults():
    world = World.from_dict(MINIMAL)
    assert world.source == '<dict>'
    assert world.start == (1.0, 1.0, 0.0)
    assert world.floor_friction == 0.8 and world.walls[0].thickness == 0.02
    assert world.lights[0].facing == pytest.approx(math.pi / 2)


def _broken(path, value):
    doc = copy.deepcopy(MINIMAL)
    *parents, last = path
    target = doc
    for key in parents:
        target = target[key]
    if value is KeyError:
        del target[last]
    else:
        target[last] = value
    return doc


@pytest.mark.parametrize('path, value, message', [
    (('home',), KeyError, 'home: missing'),
    (('home', 'rx'), -1.0, 'home.rx'),
    (('home', 'lux'), 'bright', "home.lux: expected a number, got 'bright'"),
    (('start', 'x'), float('nan'), 'start.x: must be finite'),
    (('walls', 0, 'points'), [[0, 0]], 'walls[0].points'),
    (('walls', 0, 'points', 1), [1, 2, 3], 'walls[0].points[1]'),
    (('walls', 0, 'id'), 'has space', 'walls[0].id'),
    (('walls', 0, 'movable'), 'yes', 'walls[0].movable'),
    (('lights', 0, 'y'), 0.5, "lights[0]: light 'lamp' is 0.490 m from the nearest wall"),
    (('lights', 0, 'colour'), 'red', "lights[0]: unknown field(s) ['colour']"),
    (('size',), [2.0], 'size'),
    (('walls',), [], 'walls: expected a non-empty list'),
    (('start', 'x'), 2.5, 'start: (2.5, 1.0) is off the floor [0, 2.0] x [0, 2.0]'),
    (('home', 'y'), -0.1, 'home: (1.0, -0.1) is off the floor'),
])
def test_bad_fields_are_named(path, value, message):
    with pytest.raises(ValueError) as err:
        World.from_dict(_broken(path, value), source='my.yaml')
    assert str(err.value).startswith('my.yaml: ')
    assert message in str(err.value)


def test_duplicate_wall_ids_are_rejected():
    doc = copy.deepcopy(MINIMAL)
    doc['walls'].append({'id': 'outer', 'points': [[0.5, 0.5], [1.0, 0.5]]})
    with pytest.raises(ValueError, match=r"walls\[1\].id: duplicate id 'outer'"):
        World.from_dict(doc)


def test_files_name_the_file(tmp_path):
    good = tmp_path / 'good.yaml'
    good.write_text(yaml.safe_dump(MINIMAL))
    assert load_world(str(good)).name == 'box'
    bad_yaml = tmp_path / 'bad.yaml'
    bad_yaml.write_text('name: [unclosed\n')
    with pytest.raises(ValueError, match=f'{bad_yaml}: not valid YAML'):
        load_world(str(bad_yaml))
    wrong = tmp_path / 'wrong.yaml'
    wrong.write_text(yaml.safe_dump(_broken(('start', 'yaw'), 'north')))
    with pytest.raises(ValueError, match=f"{wrong}: start.yaw: expected a number"):
        load_world(str(wrong))
    with pytest.raises(ValueError, match='cannot read world file'):
        load_world(str(tmp_path / 'missing.yaml'))
    with pytest.raises(ValueError, match="unknown world 'nowhere'"):
        load_world('nowhere')
    not_a_map = tmp_path / 'list.yaml'
    not_a_map.write_text('- 1\n- 2\n')
    with pytest.raises(ValueError, match='expected a mapping'):
        load_world(str(not_a_map))

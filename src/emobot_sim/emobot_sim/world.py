"""Arenas for the simulator: walls, food lights, the home spot, the start pose.

A world is a YAML file (schema in docs/sim.md) or a dict of the same shape.
Loading validates every field and names the file and the field when something is
wrong, so that a typo stops the simulator at start-up instead of producing an
arena that silently lacks a wall. Coordinates are metres in the `world` frame
(REP 103: x east, y north); angles are degrees in the file and radians here.
"""
from dataclasses import dataclass, field, replace
import math
import os
import re

import numpy as np

from emobot_common.files import read_yaml

WORLDS_DIR = os.path.join(os.path.dirname(__file__), 'worlds')
_ID = re.compile(r'^[A-Za-z][A-Za-z0-9_]*$')
LIGHT_ON_WALL_TOLERANCE = 0.005
"""How far (m) beyond a wall's surface a food light may sit and still count as set into it."""


@dataclass(frozen=True, eq=False)
class Wall:
    """A wall: a polyline (or closed polygon) of thickness `thickness`, centred on its points
    (a read-only array; walls compare by identity)."""
    id: str
    points: np.ndarray          # (N, 2) float, N >= 2
    closed: bool = False
    movable: bool = False
    thickness: float = 0.02

    def segments(self) -> np.ndarray:
        """(M, 4) array of x0, y0, x1, y1, one row per straight piece."""
        pts = self.points
        if self.closed:
            pts = np.vstack([pts, pts[:1]])
        return np.hstack([pts[:-1], pts[1:]])

    def moved(self, dx: float, dy: float, dyaw: float) -> 'Wall':
        """This wall rotated by dyaw (rad) about its first point, then translated by (dx, dy)."""
        c, s = math.cos(dyaw), math.sin(dyaw)
        origin = self.points[0]
        rel = self.points - origin
        points = (np.column_stack([c * rel[:, 0] - s * rel[:, 1], s * rel[:, 0] + c * rel[:, 1]])
                  + origin + (dx, dy))
        points.setflags(write=False)
        return replace(self, points=points)


@dataclass(frozen=True)
class Light:
    """A food light set into a wall, shining along `facing` (rad) into the arena."""
    id: str
    x: float
    y: float
    facing: float
    intensity: float            # cd: lux on axis at 1 m


@dataclass(frozen=True)
class Home:
    """The lit spot on the floor, an ellipse seen by the ceiling sensor."""
    x: float
    y: float
    rx: float                   # semi-axes, m
    ry: float
    angle: float                # rad, of the rx axis
    lux: float                  # what the ceiling sensor reads inside, above ambient
    falloff: float              # m: the light fades outside the rim over about this distance

    def normalised_radius(self, x: float, y: float) -> float:
        """< 1 inside the ellipse, 1 on its rim, growing outwards."""
        c, s = math.cos(self.angle), math.sin(self.angle)
        dx, dy = x - self.x, y - self.y
        u, v = (c * dx + s * dy) / self.rx, (-s * dx + c * dy) / self.ry
        return math.hypot(u, v)


@dataclass(frozen=True)
class World:
    name: str
    source: str                 # file the world came from, or '<dict>'
    size: tuple                 # the floor [0, x] x [0, y] in m: start and home lie on it;
                                # drawn as a marker
    walls: tuple                # Wall
    lights: tuple               # Light
    home: Home
    start: tuple                # (x, y, yaw) in the world frame
    floor_friction: float       # Coulomb coefficient between tracks and floor
    wall_friction: float        # between the body and a wall
    ambient_lux: float          # both light sensors read this with no lamp in view
    description: str = ''
    walls_by_id: dict = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, 'walls_by_id', {w.id: w for w in self.walls})

    @classmethod
    def from_dict(cls, doc, source: str = '<dict>') -> 'World':
        """Build and validate a world; a ValueError names `source` and the offending field."""
        return _parse(doc, source)


def _fail(source, where, problem):
    raise ValueError(f'{source}: {where}: {problem}')


def _number(source, where, value, lo=-math.inf, hi=math.inf, lo_open=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail(source, where, f'expected a number, got {value!r}')
    value = float(value)
    if not math.isfinite(value):
        _fail(source, where, f'must be finite, got {value}')
    if value < lo or value > hi or (lo_open and value == lo):
        bound = f'> {lo}' if lo_open else f'>= {lo}'
        _fail(source, where, f'{value} out of range ({bound}, <= {hi})')
    return value


def _mapping(source, where, value, required, optional=()):
    if not isinstance(value, dict):
        _fail(source, where, f'expected a mapping, got {type(value).__name__}')
    for key in required:
        if key not in value:
            _fail(source, f'{where}.{key}' if where else key, 'missing')
    unknown = set(value) - set(required) - set(optional)
    if unknown:
        _fail(source, where or 'top level', f'unknown field(s) {sorted(unknown)}')
    return value


def _identifier(source, where, value):
    if not isinstance(value, str) or not _ID.match(value):
        _fail(source, where,
              f'{value!r} is not an identifier (letters, digits, _; a letter first)')
    return value


def _parse_wall(source, where, doc, default_thickness):
    _mapping(source, where, doc, ('id', 'points'), ('closed', 'movable', 'thickness'))
    wall_id = _identifier(source, f'{where}.id', doc['id'])
    raw = doc['points']
    if not isinstance(raw, list) or len(raw) < 2:
        _fail(source, f'{where}.points', 'expected a list of at least two [x, y] points')
    pts = []
    for j, p in enumerate(raw):
        if not isinstance(p, (list, tuple)) or len(p) != 2:
            _fail(source, f'{where}.points[{j}]', f'expected [x, y], got {p!r}')
        pts.append([_number(source, f'{where}.points[{j}]', c) for c in p])
    pts = np.array(pts, dtype=float)
    pts.setflags(write=False)
    closed = doc.get('closed', False)
    movable = doc.get('movable', False)
    for key, flag in (('closed', closed), ('movable', movable)):
        if not isinstance(flag, bool):
            _fail(source, f'{where}.{key}', f'expected true or false, got {flag!r}')
    if closed and len(pts) < 3:
        _fail(source, f'{where}.points', 'a closed wall needs at least three points')
    wall = Wall(wall_id, pts, closed, movable,
                _number(source, f'{where}.thickness', doc.get('thickness', default_thickness),
                        0.0, 1.0, True))
    lengths = np.hypot(*(wall.segments()[:, 2:] - wall.segments()[:, :2]).T)
    if np.any(lengths < 1e-6):
        _fail(source, f'{where}.points', 'two consecutive points coincide')
    return wall


def _distance_to_wall(wall, x, y):
    seg = wall.segments()
    a, d = seg[:, :2], seg[:, 2:] - seg[:, :2]
    t = np.clip(((np.array([x, y]) - a) * d).sum(axis=1) / (d * d).sum(axis=1), 0.0, 1.0)
    closest = a + d * t[:, None]
    return float(np.min(np.hypot(closest[:, 0] - x, closest[:, 1] - y)))


def _parse(doc, source):
    _mapping(source, '', doc, ('name', 'size', 'walls', 'lights', 'home', 'start'),
             ('description', 'floor_friction', 'wall_friction', 'ambient_lux', 'wall_thickness'))
    name = doc['name']
    if not isinstance(name, str) or not name:
        _fail(source, 'name', f'expected a non-empty string, got {name!r}')
    size = doc['size']
    if not isinstance(size, list) or len(size) != 2:
        _fail(source, 'size', f'expected [x, y] in metres, got {size!r}')
    size = tuple(_number(source, f'size[{i}]', s, 0.0, 100.0, True) for i, s in enumerate(size))
    thickness = _number(source, 'wall_thickness', doc.get('wall_thickness', 0.02), 0.0, 1.0, True)

    if not isinstance(doc['walls'], list) or not doc['walls']:
        _fail(source, 'walls', 'expected a non-empty list')
    walls = tuple(_parse_wall(source, f'walls[{i}]', w, thickness)
                  for i, w in enumerate(doc['walls']))
    ids = [w.id for w in walls]
    for i, wall_id in enumerate(ids):
        if wall_id in ids[:i]:
            _fail(source, f'walls[{i}].id', f'duplicate id {wall_id!r}')

    if not isinstance(doc['lights'], list):
        _fail(source, 'lights', 'expected a list (may be empty)')
    lights = []
    for i, entry in enumerate(doc['lights']):
        where = f'lights[{i}]'
        _mapping(source, where, entry, ('id', 'x', 'y', 'facing', 'intensity'))
        light = Light(
            _identifier(source, f'{where}.id', entry['id']),
            _number(source, f'{where}.x', entry['x']), _number(source, f'{where}.y', entry['y']),
            math.radians(_number(source, f'{where}.facing', entry['facing'], -360.0, 360.0)),
            _number(source, f'{where}.intensity', entry['intensity'], 0.0, 1e6, True))
        if light.id in [other.id for other in lights]:
            _fail(source, f'{where}.id', f'duplicate id {light.id!r}')
        gap = min(_distance_to_wall(w, light.x, light.y) - w.thickness / 2 for w in walls)
        if gap > LIGHT_ON_WALL_TOLERANCE:
            _fail(source, where,
                  f'light {light.id!r} is {gap:.3f} m from the nearest wall: '
                  'food lights sit in walls')
        lights.append(light)

    home = _mapping(source, 'home', doc['home'], ('x', 'y', 'rx', 'ry', 'lux'),
                    ('angle', 'falloff'))
    home = Home(_number(source, 'home.x', home['x']), _number(source, 'home.y', home['y']),
                _number(source, 'home.rx', home['rx'], 0.0, 10.0, True),
                _number(source, 'home.ry', home['ry'], 0.0, 10.0, True),
                math.radians(_number(source, 'home.angle', home.get('angle', 0.0), -360.0, 360.0)),
                _number(source, 'home.lux', home['lux'], 0.0, 1e6, True),
                _number(source, 'home.falloff', home.get('falloff', 0.15), 0.0, 10.0, True))

    start = _mapping(source, 'start', doc['start'], ('x', 'y'), ('yaw',))
    start = (_number(source, 'start.x', start['x']), _number(source, 'start.y', start['y']),
             math.radians(_number(source, 'start.yaw', start.get('yaw', 0.0), -360.0, 360.0)))
    for where, (x, y) in (('start', start[:2]), ('home', (home.x, home.y))):
        if not (0.0 <= x <= size[0] and 0.0 <= y <= size[1]):
            _fail(source, where,
                  f'({x}, {y}) is off the floor [0, {size[0]}] x [0, {size[1]}] given by size')
    description = doc.get('description', '')
    if not isinstance(description, str):
        _fail(source, 'description', 'expected a string')
    return World(name=name, source=source, size=size, walls=walls, lights=tuple(lights),
                 home=home, start=start,
                 floor_friction=_number(source, 'floor_friction', doc.get('floor_friction', 0.8),
                                        0.0, 5.0, True),
                 wall_friction=_number(source, 'wall_friction', doc.get('wall_friction', 0.3),
                                       0.0, 5.0),
                 ambient_lux=_number(source, 'ambient_lux', doc.get('ambient_lux', 20.0),
                                     0.0, 1e6),
                 description=description)


def world_names() -> tuple:
    """The worlds shipped with the package (file names under worlds/, without .yaml)."""
    return tuple(sorted(f[:-5] for f in os.listdir(WORLDS_DIR) if f.endswith('.yaml')))


def load_world(name_or_path: str = 'default') -> World:
    """Load a shipped world by name ('default', 'open_room') or a world file by path.

    Raises ValueError naming the file (and the field) when the file is missing,
    is not YAML, or does not follow the schema in docs/sim.md.
    """
    if os.sep in name_or_path or name_or_path.endswith(('.yaml', '.yml')):
        path = name_or_path
    else:
        path = os.path.join(WORLDS_DIR, name_or_path + '.yaml')
        if not os.path.exists(path):
            raise ValueError(
                f'unknown world {name_or_path!r}: shipped worlds are {list(world_names())}, '
                'or give a path to a .yaml file')
    return World.from_dict(read_yaml(path, 'world file'), source=path)

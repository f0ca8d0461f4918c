"""The tunable constants of the primitives and of the safety layer, in one table.

The node declares each as a read-only ROS parameter with its range
(emobot_common.param_spec.ParamSpec); the experiments pass
a dict of overrides to BehaviourBank. Units SI, angles in rad.
"""
import math

from emobot_common.contract import NOMINAL_SPEED, NOMINAL_TURN_RATE_DEG
from emobot_common.param_spec import ParamSpec
from emobot_common.schema import resolve as resolve_table


def _gain(name, default, lo, hi, description):
    """A read-only float parameter with a closed range (the node reads it once, at start-up)."""
    return ParamSpec(name, float(default), description, min=lo, max=hi, read_only=True)


GAINS = (
    _gain('speed', NOMINAL_SPEED, 0.01, 0.3,
          'nominal forward speed of the primitives, m/s (paper §6.2: 0.2)'),
    _gain('turn_rate', math.radians(NOMINAL_TURN_RATE_DEG), 0.1, 3.0,
          'nominal turning rate, rad/s (paper §6.2: 96 deg/s)'),
    _gain('curve_radius', 0.5, 0.1, 5.0, 'radius of curve_left/curve_right, m'),
    _gain('wall_distance', 0.25, 0.12, 0.6,
          'wall following: clearance kept between the side of the body and the wall, m'),
    _gain('wall_gain', 3.0, 0.0, 20.0,
          'wall following: turn rate per metre of distance error, rad/s/m'),
    _gain('wall_angle_gain', 1.5, 0.0, 10.0,
          'wall following: turn rate per rad of angle to the wall, 1/s'),
    _gain('front_distance', 0.40, 0.15, 0.8,
          'wall following: an obstacle ahead closer than this turns away from the wall, m'),
    _gain('orbit_distance', 0.35, 0.12, 0.6,
          'orbit: clearance kept from the object it circles, m '
          '(wall following keeps wall_distance)'),
    _gain('object_distance', 0.30, 0.12, 0.7,
          'position_at_object: distance from the front of the body to the object, m'),
    _gain('braitenberg_gain', 1.5, 0.0, 5.0,
          'braitenberg_3b: crossed inhibition of a track by the other side, 1'),
    _gain('braitenberg_range', 0.55, 0.15, 0.8,
          'braitenberg_3b: rangers start to inhibit below this distance, m'),
    _gain('reflex_distance', 0.22, 0.12, 0.6,
          'braitenberg_3b: an obstacle ahead closer than this makes it turn on the spot, m'),
    _gain('random_segment', 2.0, 0.2, 20.0,
          'random_move: mean duration of one random (v, omega) segment, s'),
    _gain('escape_run', 0.8, 0.0, 5.0,
          'escape: distance run after the 180 deg turn, before the walls are followed, m'),
    _gain('round_trip_distance', 1.5, 0.2, 10.0,
          'round_trip: length of the outward leg before heading back, m'),
    _gain('passage_width', 0.60, 0.36, 2.0,
          'search_passage: narrowest gap the robot goes through, m'),
    _gain('stop_distance', 0.13, 0.10, 0.5,
          'safety: forward (backward) motion stops when a front (rear) ranger reads less, m '
          '(paper §6.2: keep > 0.10 m)'),
    _gain('slow_distance', 0.40, 0.15, 0.8,
          'safety: forward (backward) speed is limited linearly below this range, m'),
    _gain('blind_speed', 0.05, 0.0, 0.3,
          'safety: speed limit while every ranger of the direction of motion is invalid, m/s'),
    _gain('safety_horizon', 0.25, 0.1, 2.0,
          'safety: the body is swept along the command for this long; the command is scaled '
          'so that the sweep keeps stop_distance from every remembered obstacle point, s'),
    _gain('memory_reach', 0.8, 0.15, 0.8,
          'safety: readings up to this distance are remembered as obstacle points, m'),
    _gain('memory_distance', 1.0, 0.1, 5.0,
          'safety: a remembered point is forgotten after this much travel '
          '(path + turn x corner radius), m'),
)

DEFAULTS = {g.name: g.default for g in GAINS}


def resolve(overrides=None) -> dict:
    """The defaults with `overrides` applied; a bad name or value raises ValueError naming it."""
    values = resolve_table(GAINS, overrides, kind='gain')
    if values['slow_distance'] <= values['stop_distance']:
        raise ValueError(f'gain slow_distance = {values["slow_distance"]} must exceed '
                         f'stop_distance = {values["stop_distance"]}')
    return values

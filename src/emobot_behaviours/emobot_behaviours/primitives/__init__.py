"""The behaviour primitives: closed-loop controllers on the rangers, lights and odometry.

Every primitive follows one protocol (base.Primitive): ``reset(percept)`` when it
becomes active, then ``step(percept)`` once per tick, returning ``(v, omega,
phase)``; a finite one reports phase DONE when it has finished. A primitive never
sees ground truth or a map (paper §6.2: walls may be moved during a run); the
safety layer (safety.py) sits underneath all of them.

By family:

- motion: fixed commands (forward, backward, turns, curves, sit and rest) and the
  finite moves measured on odometry (Turn, Drive, TurnUntil);
- sequence: primitives one after the other (Sequence), a reactive primitive run
  for a distance (Run); the mid-level-2 primitives and the §6.2 moves are built
  from them;
- reactive: Braitenberg's vehicle 3b and the random moves it keeps off obstacles;
- wall_following: wall following left and right, and orbit;
- passage: search_passage (a wall followed to a gap, and through it);
- approach: position_at_object;
- round_trip: out and back to the start (GoBack, RoundTrip).

build_primitives is the registry: every primitive of the bank by id.
"""
import math

from emobot_common.contract import CANONICAL_BEHAVIOURS, VARIANTS

from emobot_behaviours.primitives.approach import PositionAtObject
from emobot_behaviours.primitives.base import Context
from emobot_behaviours.primitives.motion import Constant, Drive, Turn, TurnUntil
from emobot_behaviours.primitives.passage import SearchPassage
from emobot_behaviours.primitives.reactive import Braitenberg3b, RandomMove
from emobot_behaviours.primitives.round_trip import RoundTrip
from emobot_behaviours.primitives.sequence import Run, Sequence
from emobot_behaviours.primitives.wall_following import WallFollow

NEEDS_SIDES = ('wall_follow_left', 'wall_follow_right', 'search_passage', 'round_trip', 'orbit')
"""The primitives that follow a wall beside the robot (round_trip does on its detours): a robot
without side rangers has none of them."""


def build_primitives(ctx: Context) -> dict:
    """Every primitive of the bank by id: the canonical ones first, then the §6.2 variants.

    For a robot without side rangers (Sectors.has_sides False) the wall followers are left out
    (NEEDS_SIDES), and escape is the paper's "180° turn and run" without the wall following
    after it."""
    gains, length = ctx.gains, ctx.robot.length
    speed, rate = gains['speed'], gains['turn_rate']
    front = ctx.sectors.front

    def front_nearer(distance):
        return lambda percept: percept.nearest(front) < distance

    def front_farther(distance):
        return lambda percept: percept.nearest(front) > distance

    # wander drives until something is near ahead, or until the safety layer holds it back (an
    # obstacle beside a front corner, which the front rangers do not see): then it turns right, by
    # at least 30° in the second case
    wander = Drive(ctx, math.inf, until=front_nearer(gains['reflex_distance'] + 0.05))
    sides = ctx.sectors.has_sides

    def side(make):
        """A primitive that needs side rangers (NEEDS_SIDES), or None for a robot without them."""
        return make() if sides else None

    bank = {
        'forward': Constant(speed, 0.0),
        'backward': Constant(-speed, 0.0),
        'turn_left': Constant(0.0, rate, 'turning'),
        'turn_right': Constant(0.0, -rate, 'turning'),
        'curve_left': Constant(speed, speed / gains['curve_radius']),
        'curve_right': Constant(speed, -speed / gains['curve_radius']),
        'sit_and_rest': Constant(0.0, 0.0, 'resting'),
        'wall_follow_left': side(lambda: WallFollow(ctx, +1)),
        'wall_follow_right': side(lambda: WallFollow(ctx, -1)),
        'braitenberg_3b': Braitenberg3b(ctx),
        'position_at_object': PositionAtObject(ctx),
        'random_move': RandomMove(ctx, Braitenberg3b(ctx)),
        # escape (mid-level 2): turn 180° away and run, then leave the place by the right-hand
        # rule of escaping from a labyrinth (paper §2.3), following walls on the right until
        # deselected
        'escape': (Sequence([Turn(ctx, math.pi, away=True),
                             Run(ctx, Braitenberg3b(ctx), 'escape_run'),
                             Run(ctx, WallFollow(ctx, -1))],
                            ['turning', 'running', 'following'])
                   if sides else
                   Sequence([Turn(ctx, math.pi, away=True),
                             Run(ctx, Braitenberg3b(ctx), 'escape_run')],
                            ['turning', 'running'])),
        'search_passage': side(lambda: SearchPassage(ctx, +1)),
        'round_trip': side(lambda: RoundTrip(ctx)),
        'orbit': side(lambda: WallFollow(ctx, +1, 'orbit_distance', leave_islands=False)),
        # §6.2: 20° turns, forward 4 body lengths, step back 3, side step right
        # (90° right, 2 forward, 90° left), search exit (turn right until free
        # ahead), search object (forward until something ahead, at most 10
        # lengths), wander (forward, turn right just before bumping).
        'turn_left_20': Sequence([Turn(ctx, math.radians(20.0))], ['turning']),
        'turn_right_20': Sequence([Turn(ctx, -math.radians(20.0))], ['turning']),
        'forward_4': Sequence([Drive(ctx, 4.0 * length)], ['driving']),
        'step_back': Sequence([Drive(ctx, -3.0 * length)], ['backing']),
        'side_step_right': Sequence(
            [Turn(ctx, -math.pi / 2.0), Drive(ctx, 2.0 * length), Turn(ctx, math.pi / 2.0)],
            ['turning right', 'stepping', 'turning left']),
        'search_exit': Sequence([TurnUntil(ctx, -1.0, front_farther(0.75 * ctx.max_range))],
                                ['searching']),
        'search_object': Sequence([Drive(ctx, 10.0 * length, until=front_nearer(ctx.max_range))],
                                  ['searching']),
        'wander': Sequence(
            [wander, TurnUntil(ctx, -1.0, front_farther(gains['front_distance']),
                               at_least=lambda: math.radians(30.0) if wander.blocked else 0.0)],
            ['driving', 'turning'], repeat=True),
    }
    assert tuple(bank) == CANONICAL_BEHAVIOURS + VARIANTS
    return {name: primitive for name, primitive in bank.items() if primitive is not None}

"""The bank of behaviour primitives and the three controller variants of paper §5.2.

    bank = BehaviourBank(robot=None, seed=0, controller='switch_before')
    cmd = bank.step(frame, {'wall_follow_right': 1.0})    # -> Command(v, omega, status)

Controllers (paper §5.2):
- ``switch_before`` (σ,α): the switch sits before the bank; only the selected
  primitive (the highest weight) is computed;
- ``switch_after`` (σ,Ω): every primitive is computed, then the selected one is
  switched through (the others' outputs are in ``last_outputs``);
- ``mix`` (μ,Ω): every primitive is computed and the command is the weighted
  linear combination Σ w_i u_i / Σ w_i of their (v, omega), a convex combination
  (the plain linear one when the weights sum to 1, as the selector's do).

A primitive is reset (started afresh) on the tick it becomes active: selected,
for the switches; weight rising from zero, for the mix. Because that reset also
reseeds the random ones, the three controllers give the very same commands for
a one-hot selection, although σ,Ω and μ compute the inactive primitives too.
The safety layer (safety.py) applies to the final command in every variant.
"""
import math

from emobot_common.contract import CANONICAL_BEHAVIOURS, CONTROLLERS
from emobot_common.robot_model import load_robot

from emobot_behaviours import gains as gains_module
from emobot_behaviours.perception import Command, Perception, Sectors
from emobot_behaviours.primitives import (
    Braitenberg3b,
    Constant,
    Context,
    Drive,
    GoBack,
    PositionAtObject,
    RandomMove,
    Run,
    SearchPassage,
    Sequence,
    Turn,
    TurnUntil,
    WallFollow,
)
from emobot_behaviours.safety import Safety

VARIANTS = ('turn_left_20', 'turn_right_20', 'forward_4', 'step_back', 'side_step_right', 'search_exit',
            'search_object', 'wander')
"""The further primitives of the §6.2 list that are not one of the canonical ones
(random walk, escape, sit and rest and Braitenberg 3b are), as parameterised steps."""


def build_primitives(ctx: Context) -> dict:
    """Every primitive of the bank by id: the canonical ones first, then the §6.2 variants."""
    g, length = ctx.gains, ctx.robot.length
    speed, rate = g['speed'], g['turn_rate']
    front = ctx.sectors.front

    def front_nearer(distance):
        return lambda percept: percept.nearest(front) < distance

    def front_farther(distance):
        return lambda percept: percept.nearest(front) > distance

    # wander drives until something is near ahead, or until the safety layer holds it back (an
    # obstacle beside a front corner, which the front rangers do not see): then it turns right, by
    # at least 30° in the second case
    wander = Drive(ctx, math.inf, until=front_nearer(g['reflex_distance'] + 0.05))
    bank = {
        'forward': Constant(speed, 0.0),
        'backward': Constant(-speed, 0.0),
        'turn_left': Constant(0.0, rate, 'turning'),
        'turn_right': Constant(0.0, -rate, 'turning'),
        'curve_left': Constant(speed, speed / g['curve_radius']),
        'curve_right': Constant(speed, -speed / g['curve_radius']),
        'sit_and_rest': Constant(0.0, 0.0, 'resting'),
        'wall_follow_left': WallFollow(ctx, +1),
        'wall_follow_right': WallFollow(ctx, -1),
        'braitenberg_3b': Braitenberg3b(ctx),
        'position_at_object': PositionAtObject(ctx),
        'random_move': RandomMove(ctx, Braitenberg3b(ctx)),
        # escape (mid-level 2): turn 180° away and run, then leave the place by the right-hand rule of
        # escaping from a labyrinth (paper §2.3), following walls on the right until deselected
        'escape': Sequence([Turn(ctx, math.pi, away=True), Run(ctx, Braitenberg3b(ctx), 'escape_run'),
                            Run(ctx, WallFollow(ctx, -1))], ['turning', 'running', 'following']),
        'search_passage': SearchPassage(ctx, +1),
        'round_trip': Sequence([Run(ctx, Braitenberg3b(ctx), 'round_trip_distance'), GoBack(ctx)],
                               ['outward', 'returning']),
        'orbit': WallFollow(ctx, +1, 'orbit_distance', leave_islands=False),
        # §6.2: 20° turns, forward 4 body lengths, step back 3, side step right
        # (90° right, 2 forward, 90° left), search exit (turn right until free
        # ahead), search object (forward until something ahead, at most 10
        # lengths), wander (forward, turn right just before bumping).
        'turn_left_20': Sequence([Turn(ctx, math.radians(20.0))], ['turning']),
        'turn_right_20': Sequence([Turn(ctx, -math.radians(20.0))], ['turning']),
        'forward_4': Sequence([Drive(ctx, 4.0 * length)], ['driving']),
        'step_back': Sequence([Drive(ctx, -3.0 * length)], ['backing']),
        'side_step_right': Sequence([Turn(ctx, -math.pi / 2.0), Drive(ctx, 2.0 * length), Turn(ctx, math.pi / 2.0)],
                                    ['turning right', 'stepping', 'turning left']),
        'search_exit': Sequence([TurnUntil(ctx, -1.0, front_farther(0.75 * ctx.max_range))], ['searching']),
        'search_object': Sequence([Drive(ctx, 10.0 * length, until=front_nearer(ctx.max_range))], ['searching']),
        'wander': Sequence([wander, TurnUntil(ctx, -1.0, front_farther(g['front_distance']),
                                              at_least=lambda: math.radians(30.0) if wander.blocked else 0.0)],
                           ['driving', 'turning'], repeat=True),
    }
    assert tuple(bank)[:len(CANONICAL_BEHAVIOURS)] == CANONICAL_BEHAVIOURS
    assert tuple(bank)[len(CANONICAL_BEHAVIOURS):] == VARIANTS
    return bank


class BehaviourBank:
    def __init__(self, robot=None, seed: int = 0, controller: str = 'switch_before', gains=None,
                 sensor_timeout: float = 0.5):
        if controller not in CONTROLLERS:
            raise ValueError(f'controller {controller!r}: must be one of {list(CONTROLLERS)}')
        if not (math.isfinite(sensor_timeout) and sensor_timeout > 0.0):
            raise ValueError(f'sensor_timeout = {sensor_timeout}: must be a positive number of seconds')
        self.robot = robot if robot is not None else load_robot()
        self.controller = controller
        self.gains = gains_module.resolve(gains)
        self.sensor_timeout = float(sensor_timeout)
        self.sectors = Sectors(self.robot)
        self.safety = Safety(self.robot, self.sectors, self.gains)
        self.primitives = build_primitives(Context(self.robot, self.sectors, self.gains, seed))
        self.ids = tuple(self.primitives)
        self.active = frozenset()
        self.started = set()       # primitives reset at least once (σ,Ω and μ step inactive ones too)
        self.last_outputs = {}
        self.last_stamp = None

    # --- the sensor-silence watchdog -------------------------------------------
    def silent(self, now: float) -> bool:
        """True when no frame came for longer than sensor_timeout (or none ever): command zero."""
        return self.last_stamp is None or now - self.last_stamp > self.sensor_timeout

    def stop(self, reason: str, error: str = None) -> Command:
        """A zero command; the next selection starts its primitives afresh."""
        self.active = frozenset()
        return Command(0.0, 0.0, f'stopped: {reason}', error)

    # --- one tick --------------------------------------------------------------
    def _check(self, weights):
        unknown = sorted(k for k in weights if k not in self.primitives)
        if unknown:
            return f'unknown behaviour id {", ".join(map(repr, unknown))}'
        bad = [k for k, w in weights.items() if not (isinstance(w, (int, float)) and math.isfinite(w) and w >= 0.0)]
        if bad:
            return f'weight of {", ".join(bad)} is not a finite number >= 0'
        return None

    def step(self, frame, weights) -> Command:
        """One tick: the frame's sensors and the selection's weights {id: w} give the command."""
        error = self._check(weights)
        if error:
            return self.stop('refused ' + error, error)
        try:
            percept = Perception(frame, self.sectors)
        except ValueError as exc:
            return self.stop(f'refused frame: {exc}', f'refused frame: {exc}')
        self.last_stamp = percept.stamp
        self.safety.observe(percept)
        positive = {k: float(w) for k, w in weights.items() if w > 0.0}
        if not positive:
            return self.stop('no behaviour selected')
        if self.controller == 'mix':
            active = positive
        else:
            chosen = max(positive, key=lambda k: (positive[k], -self.ids.index(k)))
            active = {chosen: 1.0}
        computed = self.ids if self.controller != 'switch_before' else tuple(active)
        for name in computed:
            if (name in active and name not in self.active) or name not in self.started:
                self.primitives[name].reset(percept)
                self.started.add(name)
        self.active = frozenset(active)
        self.last_outputs = {name: self.primitives[name].step(percept) for name in computed}
        if self.controller == 'mix' and len(active) > 1:
            total = sum(active.values())
            v = sum(w * self.last_outputs[k][0] for k, w in active.items()) / total
            omega = sum(w * self.last_outputs[k][1] for k, w in active.items()) / total
            status = 'mix ' + ' '.join(f'{k}={w / total:.2f}:{self.last_outputs[k][2]}'
                                       for k, w in sorted(active.items(), key=lambda kw: self.ids.index(kw[0])))
        else:
            (chosen,) = active
            v, omega, phase = self.last_outputs[chosen]
            status = f'{chosen}: {phase}'
        v, omega, note = self.safety.apply(v, omega, percept)
        if note:
            status += f' [safety: {note}]'
        return Command(v, omega, status)

"""The keys of teleop_keyboard: teleop_twist_keyboard's, for a robot that is not holonomic.

    u    i    o        i / ,  forward / backward    u o / m .  curves (as teleop_twist_keyboard)
    j    k    l        j / l  turn left / right on the spot
    m    ,    .        k, space (or any other key): stop

q/z raise/lower both speeds by 10 %, w/x the linear speed only, e/c the angular speed only.
The holonomic keys of teleop_twist_keyboard (shift + a key, t, b) are not bound: the robot has
skid-steered tracks and cannot move sideways or up; they stop, like any unbound key.

A terminal sends a held key as a stream of repeats (after a delay of 0.25–0.6 s), and nothing
when it is let go. So a key press holds its command for `key_timeout` seconds (wall time), which
`repeat` gives again and again for the node to republish; a key repeat renews it. Let go, the
command lapses after key_timeout, and the behaviours node returns to the bank after its own
teleop_timeout (docs/behaviours.md, "Teleoperation").
"""
from dataclasses import dataclass, field
import math
from typing import Optional, Tuple

MOVE_KEYS = {
    'i': (1.0, 0.0), 'o': (1.0, -1.0), 'j': (0.0, 1.0), 'l': (0.0, -1.0),
    'u': (1.0, 1.0), ',': (-1.0, 0.0), '.': (-1.0, 1.0), 'm': (-1.0, -1.0),
}
"""key -> (linear, angular) direction: teleop_twist_keyboard's non-holonomic moveBindings."""
SPEED_KEYS = {
    'q': (1.1, 1.1), 'z': (0.9, 0.9),
    'w': (1.1, 1.0), 'x': (0.9, 1.0),
    'e': (1.0, 1.1), 'c': (1.0, 0.9),
}
"""key -> (linear speed factor, angular speed factor): teleop_twist_keyboard's speedBindings."""
HOLONOMIC_KEYS = frozenset('UIOJKLM<>tb')
"""teleop_twist_keyboard's holonomic keys: not bound here (they stop, and say why)."""

Command = Tuple[float, float]


@dataclass
class TwistKeys:
    speed: float = 0.2          # m/s (the robot's nominal speed; teleop_twist_keyboard's is 0.5)
    turn: float = 1.0           # rad/s (teleop_twist_keyboard's)
    key_timeout: float = 0.6    # s a key press holds its command
    direction: Command = field(default=(0.0, 0.0), init=False)
    pressed_at: Optional[float] = field(default=None, init=False)

    def __post_init__(self):
        for name in ('speed', 'turn', 'key_timeout'):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
                raise ValueError(f'{name} must be a positive number, got {value!r}')

    def command(self) -> Command:
        return self.direction[0] * self.speed, self.direction[1] * self.turn

    def handle(self, key: str, now: float):
        """(command to publish, line to show), each or None, for a key press at wall time `now`."""
        if key in SPEED_KEYS:
            linear, angular = SPEED_KEYS[key]
            self.speed *= linear
            self.turn *= angular
            return None, self.sizes()
        self.pressed_at = now
        if key in MOVE_KEYS:
            self.direction = MOVE_KEYS[key]
            return self.command(), None
        self.direction = (0.0, 0.0)
        line = (f'{key!r}: holonomic key, not on this robot: stop'
                if key in HOLONOMIC_KEYS else None)
        return self.command(), line

    def repeat(self, now: float) -> Optional[Command]:
        """The last key's command while younger than key_timeout (to republish), else None."""
        if self.pressed_at is None:
            return None
        if now - self.pressed_at > self.key_timeout:
            self.pressed_at = None
            return None
        return self.command()

    def sizes(self) -> str:
        return f'currently:\tspeed {self.speed:.3f} m/s\tturn {self.turn:.3f} rad/s'


def banner(keys: TwistKeys) -> str:
    return '\n'.join([
        'Drive the robot by hand: teleop/cmd_vel, through the safety layer of the behaviours node',
        '---------------------------',
        'Moving around:',
        '   u    i    o',
        '   j    k    l',
        '   m    ,    .',
        '',
        'k or space : stop (as does any other key)',
        'q/z : increase/decrease both speeds by 10%',
        'w/x : increase/decrease only the linear speed by 10%',
        'e/c : increase/decrease only the angular speed by 10%',
        'no holonomic keys: the robot cannot move sideways',
        f'a key holds for {keys.key_timeout:g} s; let go, the behaviours take over again',
        'Ctrl-C : quit',
        '',
        keys.sizes(),
    ])

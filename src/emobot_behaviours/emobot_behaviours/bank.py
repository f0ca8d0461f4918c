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
The safety layer (safety.py) applies to the final command in every variant, and to a
teleoperated command, which replaces the primitives for a tick (`step`'s `override`).
"""
import math

from emobot_common.contract import CONTROLLERS
from emobot_common.robot_model import load_robot

from emobot_behaviours import gains as gains_module
from emobot_behaviours.perception import Command, Perception, Sectors
from emobot_behaviours.primitives import Context, build_primitives
from emobot_behaviours.safety import Safety


class BehaviourBank:
    def __init__(self, robot=None, seed: int = 0, controller: str = 'switch_before', gains=None,
                 sensor_timeout: float = 0.5):
        if controller not in CONTROLLERS:
            raise ValueError(f'controller {controller!r}: must be one of {list(CONTROLLERS)}')
        if not (math.isfinite(sensor_timeout) and sensor_timeout > 0.0):
            raise ValueError(
                f'sensor_timeout = {sensor_timeout}: must be a positive number of seconds')
        self.robot = robot if robot is not None else load_robot()
        self.controller = controller
        self.gains = gains_module.resolve(gains)
        self.sensor_timeout = float(sensor_timeout)
        self.sectors = Sectors(self.robot)
        self.safety = Safety(self.robot, self.sectors, self.gains)
        self.primitives = build_primitives(Context(self.robot, self.sectors, self.gains, seed))
        self.ids = tuple(self.primitives)
        self.active = frozenset()
        self.started = set()  # primitives reset at least once (σ,Ω and μ step inactive ones too)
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
        bad = [k for k, w in weights.items()
               if not (isinstance(w, (int, float)) and math.isfinite(w) and w >= 0.0)]
        if bad:
            return f'weight of {", ".join(bad)} is not a finite number >= 0'
        return None

    def step(self, frame, weights, override=None) -> Command:
        """One tick: the frame's sensors and the selection's weights {id: w} give the command.

        `override` (v, omega), a teleoperated command, replaces the primitives' output for this
        tick: the weights are not looked at, no primitive is stepped (the next selection starts
        its primitives afresh, as after a stop), and the command goes through the safety layer
        like any."""
        if override is not None:
            return self._override(frame, override)
        error = self._check(weights)
        if error:
            return self.stop('refused ' + error, error)
        percept, refused = self._perceive(frame)
        if refused is not None:
            return refused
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
            status = 'mix ' + ' '.join(
                f'{k}={w / total:.2f}:{self.last_outputs[k][2]}'
                for k, w in sorted(active.items(), key=lambda kw: self.ids.index(kw[0])))
        else:
            (chosen,) = active
            v, omega, phase = self.last_outputs[chosen]
            status = f'{chosen}: {phase}'
        v, omega, note = self.safety.apply(v, omega, percept)
        if note:
            status += f' [safety: {note}]'
        return Command(v, omega, status)

    def _perceive(self, frame):
        """(the frame's Perception, seen by the safety layer, None), or (None, the stop) if bad."""
        try:
            percept = Perception(frame, self.sectors)
        except ValueError as exc:
            return None, self.stop(f'refused frame: {exc}', f'refused frame: {exc}')
        self.last_stamp = percept.stamp
        self.safety.observe(percept)
        return percept, None

    def _override(self, frame, command) -> Command:
        percept, refused = self._perceive(frame)
        if refused is not None:
            return refused
        self.active = frozenset()
        v, omega, note = self.safety.apply(float(command[0]), float(command[1]), percept)
        return Command(v, omega, 'teleop' + (f' [safety: {note}]' if note else ''))

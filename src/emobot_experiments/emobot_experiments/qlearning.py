"""Tabular Q-learning over the selector's boxes: the standard-RL baseline of `emotion_learning`.

The state is the box of the four drives (the same MatrixLayout the selector uses),
the actions are the same behaviours. The reward is homeostatic drive reduction
(Keramati & Gutkin, 2014, eLife 3:e04811): r = D(h_t) − D(h_(t+1)), with
D(h) = (Σ|h_i|^n)^(1/m) the distance of the drives from their set point 0
(n = m = 2 by default: the Euclidean distance). A decision lasts
`decision_period` seconds (the selector's min_dwell plays the same part), which
makes each Q update a semi-Markov step of fixed length. Exploration is ε-greedy.

It offers the selector core's tick interface, `step(t, values, obs) -> behaviour`,
so the closed loop runs it in the selector's place; `matrix()` and `winners()` give
the learned table in the selector's layout.
"""
from dataclasses import dataclass
import math

import numpy as np

from emobot_common.contract import DRIVES


@dataclass
class QConfig:
    alpha: float = 0.1              # learning rate
    gamma: float = 0.9              # discount per decision
    epsilon: float = 0.1            # exploration probability
    decision_period: float = 1.0    # s
    drive_power_n: float = 2.0      # D(h) = (Σ|h|^n)^(1/m)
    drive_root_m: float = 2.0
    reward_scale: float = 10.0      # r is a difference of distances of order 0.01 per second

    def validate(self):
        checks = (('alpha', 0.0 < self.alpha <= 1.0), ('gamma', 0.0 <= self.gamma < 1.0),
                  ('epsilon', 0.0 <= self.epsilon <= 1.0),
                  ('decision_period', self.decision_period > 0.0),
                  ('drive_power_n', self.drive_power_n > 0.0),
                  ('drive_root_m', self.drive_root_m > 0.0),
                  ('reward_scale', math.isfinite(self.reward_scale)))
        for name, ok in checks:
            if not ok:
                raise ValueError(f'{name} = {getattr(self, name)} is out of range')


def drive_distance(values: dict, n: float = 2.0, m: float = 2.0) -> float:
    """D(h) of Keramati & Gutkin: distance of the four drives from the balanced state 0."""
    return float(sum(abs(values[name]) ** n for name in DRIVES) ** (1.0 / m))


class QLearner:
    def __init__(self, layout, config: QConfig = None, seed: int = 0):
        self.layout = layout
        self.config = config or QConfig()
        self.config.validate()
        self.q = np.zeros((layout.n_boxes, len(layout.behaviours)))
        self.rng = np.random.default_rng([int(seed), 3])
        self.updates = 0
        self._last = None           # (stamp, box, action, distance) of the running decision
        self._stamp = None

    def step(self, t: float, values: dict, obs=None) -> str:
        if not math.isfinite(t):
            raise ValueError(f'stamp {t}')
        if self._last is not None and t < self._last[0] + self.config.decision_period - 1e-9:
            return self.layout.behaviours[self._last[2]]
        c = self.config
        box = self.layout.box_of(values)
        distance = drive_distance(values, c.drive_power_n, c.drive_root_m)
        if self._last is not None:
            _, last_box, last_action, last_distance = self._last
            reward = c.reward_scale * (last_distance - distance)
            target = reward + c.gamma * self.q[box].max()
            self.q[last_box, last_action] += c.alpha * (target - self.q[last_box, last_action])
            self.updates += 1
        if self.rng.random() < c.epsilon:
            action = int(self.rng.integers(len(self.layout.behaviours)))
        else:
            row = self.q[box]
            best = np.flatnonzero(row == row.max())
            action = int(best[0] if len(best) == 1 else self.rng.choice(best))
        self._last = (t, box, action, distance)
        return self.layout.behaviours[action]

    def matrix(self) -> np.ndarray:
        return self.q.copy()

    def winners(self) -> list:
        return [self.layout.behaviours[int(i)] for i in self.q.argmax(axis=1)]

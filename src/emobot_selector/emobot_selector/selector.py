"""The selector core: internal values in, one behaviour out, learning from reinforcement.

One object holds the whole of issue 7's logic so that the ROS node, the
experiments' closed loop and the benchmarks call the same code (docs/selector.md):

    sel = Selector(SelectorConfig(), seed=1)
    behaviour = sel.step(t, ivs_values, Observation(food=True, ...))
    sel.reward(t, +1.0)          # the human trainer; applied at the next step

Per step (one control tick, stamp t):
1. the box of the internal values (paper §5.4; optionally with hysteresis);
2. the reinforcements of this tick (§5.5: objective, events, emotion, periodic) and
   the human rewards queued since the last step, each weighted, scaled by the
   reward or punishment step size (§5.6), and credited to the (box, behaviour)
   active `credit_delay` earlier, or to the current pair (the sources in
   `current_credit`, by default the periodic punishment, as in Fig. 11);
3. a new decision, by the selection rule, unless the current one is younger than
   `min_dwell` (so exploration does not switch at 20 Hz);
4. the decision is recorded in the history; a checkpoint is written when due.

A step with the stamp of the last step returns the same decision and learns
nothing (the tick protocol re-sends a tick when an answer was lost). A step with
an older stamp means the clock started again (a new run continuing a saved
matrix, a new episode): the priorities stay, the time-bound state is dropped.
"""
from dataclasses import dataclass, field
import math
import os
from typing import Optional

import numpy as np

from emobot_common.contract import DRIVES, LEVELS

from emobot_selector.credit import History
from emobot_selector.layout import MatrixLayout
from emobot_selector.matrix import DEFAULT_BEHAVIOURS, FIG10_FILE, PriorityMatrix
from emobot_selector.neural import NeuralPolicy
from emobot_selector.persistence import StateFileError
from emobot_selector.reinforcement import (
    SOURCES,
    Observation,
    ReinforcementConfig,
    ReinforcementSources,
)
from emobot_selector.selection import RULES, choose

POLICIES = ('matrix', 'neural')
INITS = ('file', 'random')
DEFAULT_WEIGHTS = {'objective': 0.0, 'human': 1.0, 'events': 1.0, 'emotion': 0.0, 'periodic': 0.0}


@dataclass
class SelectorConfig:
    axes: tuple = DRIVES
    behaviours: tuple = DEFAULT_BEHAVIOURS
    policy: str = 'matrix'
    init: str = 'file'                  # file: matrix_file (Fig. 10 if empty); random: [init_low, init_high]
    matrix_file: str = ''
    assigned_priority: float = 100.0
    unassigned_priority: float = 10.0
    init_low: float = 95.0
    init_high: float = 100.0
    rule: str = 'wta'
    temperature: float = 10.0
    reward_step: float = 1.0
    punish_step: float = 2.0
    priority_min: float = 0.0
    priority_max: float = 1000.0
    credit_delay: float = 1.5
    current_credit: tuple = ('periodic',)
    weights: dict = field(default_factory=lambda: dict(DEFAULT_WEIGHTS))
    reinforcement: ReinforcementConfig = field(default_factory=ReinforcementConfig)
    min_dwell: float = 0.5
    hysteresis: float = 0.15            # 0 = the paper's partition; see MatrixLayout.box_of, docs/regulation.md
    reward_bound: float = 10.0
    hidden: int = 8
    learning_rate: float = 0.05
    discount_tau: float = 0.5
    discount_window: float = 1.0
    checkpoint_path: str = ''
    checkpoint_interval: float = 60.0

    def validate(self):
        for name, value, choices in (('policy', self.policy, POLICIES), ('init', self.init, INITS),
                                     ('rule', self.rule, RULES)):
            if value not in choices:
                raise ValueError(f'{name} {value!r} is not one of {list(choices)}')
        for name in list(self.weights) + list(self.current_credit):
            if name not in SOURCES:
                raise ValueError(f'reinforcement source {name!r} is not one of {list(SOURCES)}')
        for name, value in self.weights.items():
            if not math.isfinite(value):
                raise ValueError(f'weight of {name!r} is {value}')
        checks = (('temperature', self.temperature > 0.0), ('reward_step', self.reward_step >= 0.0),
                  ('punish_step', self.punish_step >= 0.0), ('credit_delay', self.credit_delay >= 0.0),
                  ('min_dwell', self.min_dwell >= 0.0), ('reward_bound', self.reward_bound > 0.0),
                  ('hysteresis', 0.0 <= self.hysteresis <= 0.25),
                  ('checkpoint_interval', self.checkpoint_interval > 0.0),
                  ('priority_max', self.priority_max > self.priority_min),
                  ('init_high', self.init_high >= self.init_low))
        for name, ok in checks:
            if not ok:
                raise ValueError(f'{name} = {getattr(self, name)} is out of range')


@dataclass
class Decision:
    stamp: float
    box: int
    box_label: str
    behaviour: str
    index: int
    priorities: np.ndarray          # of the current box (matrix) or (Y + 1)/2 (neural)
    changed: bool                   # behaviour differs from the previous step's


def _jsonable(key):
    return list(key) if isinstance(key, tuple) else key


def _key(saved):
    """A history key back from JSON: a box number, or the input vector of the neural selector."""
    return tuple(float(v) for v in saved) if isinstance(saved, list) else int(saved)


class _MatrixPolicy:
    """The priority matrix behind the policy interface the Selector uses (the neural one is NeuralPolicy)."""

    def __init__(self, matrix: PriorityMatrix, low: float, high: float):
        self.matrix, self.layout, self.low, self.high = matrix, matrix.layout, low, high

    def key(self, values, box):
        return box

    def priorities(self, key):
        return self.matrix.row(key)

    def reinforce(self, history, t_ref, delta):
        entry = history.at(t_ref)
        if entry is not None:
            self.matrix.adjust(entry[1], entry[2], delta, self.low, self.high)

    def winners(self):
        return self.matrix.winners()

    def box_priorities(self):
        return self.matrix.priorities

    def save(self, path, learner=None):
        self.matrix.save(path, learner)

    def load(self, path):
        self.matrix, learner = PriorityMatrix.load(path, self.layout)
        return learner


class Selector:
    def __init__(self, config: Optional[SelectorConfig] = None, seed: int = 0):
        self.config = config or SelectorConfig()
        self.config.validate()
        self.seed = int(seed)
        self.layout = MatrixLayout(self.config.axes, LEVELS, self.config.behaviours)
        self._labels = {}           # box -> its label, formatted once: the layout never changes
        self.restored_from = None
        self.reset()
        path = self.config.checkpoint_path
        if path and os.path.exists(path):
            self.load(path)
            self.restored_from = path

    # --- set-up ----------------------------------------------------------------------
    def _initial_policy(self):
        c = self.config
        init_rng = np.random.default_rng([self.seed, 1])
        if c.policy == 'neural':
            policy = NeuralPolicy(self.layout, c.hidden, c.learning_rate, c.discount_tau, c.discount_window, init_rng)
            if c.init == 'file' and c.matrix_file:
                policy.load(c.matrix_file)
            return policy
        if c.init == 'random':
            matrix = PriorityMatrix.uniform_random(self.layout, c.init_low, c.init_high, init_rng)
        elif c.matrix_file.endswith('.json'):
            matrix, _ = PriorityMatrix.load(c.matrix_file, self.layout)
        elif not c.matrix_file and self.layout.axes != DRIVES:
            raise ValueError(f'the default matrix (Fig. 10) spans the four drives; for axes {list(c.axes)} '
                             'give a matrix_file or init=random')
        else:
            matrix = PriorityMatrix.from_assignment(self.layout, c.matrix_file or FIG10_FILE,
                                                    c.assigned_priority, c.unassigned_priority)
        return _MatrixPolicy(matrix, c.priority_min, c.priority_max)

    def reset(self):
        """Back to the initial matrix (or network), forgetting history, edges, timers and queued rewards."""
        c = self.config
        self.policy = self._initial_policy()
        self.rng = np.random.default_rng([self.seed, 2])
        self.sources = ReinforcementSources(c.reinforcement)
        horizon = max(c.credit_delay, c.credit_delay + c.discount_window if c.policy == 'neural' else 0.0)
        self.history = History(horizon + 1.0)
        self.decision = None
        self._decided_at = None
        self._pending_rewards = []
        self._last_checkpoint = None
        self.resume_stamp = None
        self.updates = 0
        self.clock_restarts = 0

    # --- the tick --------------------------------------------------------------------
    def step(self, t: float, values: dict, obs: Optional[Observation] = None) -> str:
        """One control tick at stamp t; returns the chosen behaviour id (see the module docstring)."""
        if not math.isfinite(t):
            raise ValueError(f'stamp {t}')
        last = self.decision
        if last is not None and t == last.stamp:
            return last.behaviour
        if last is not None and t < last.stamp:
            self._restart_clock()
            last = None
        box = self.layout.box_of(values, last.box if last is not None else None, self.config.hysteresis)
        key = self.policy.key(values, box)
        dt = t - last.stamp if last is not None else 0.0
        self._learn(t, dt, values, obs)
        priorities = np.array(self.policy.priorities(key))
        c = self.config
        if last is not None and t - self._decided_at < c.min_dwell - 1e-9:
            index = last.index
        else:
            index = choose(priorities, c.rule, c.temperature, self.rng)
            self._decided_at = t
        behaviour = self.layout.behaviours[index]
        self.decision = Decision(t, box, self._label(box), behaviour, index, priorities,
                                 last is None or behaviour != last.behaviour)
        self.history.record(t, key, index)
        self._maybe_checkpoint(t)
        return behaviour

    def _label(self, box: int) -> str:
        label = self._labels.get(box)
        if label is None:
            label = self._labels[box] = self.layout.box_label(box)
        return label

    def _restart_clock(self):
        """Time went back (a new run or episode on a restored matrix, a simulator reset): what was learnt
        stays, everything that refers to earlier stamps (decision, dwell, history, edges, timers, queued
        rewards) starts again."""
        self.decision = None
        self._decided_at = None
        self.history.clear()
        self.sources.reset()
        self._pending_rewards = []
        self._last_checkpoint = None
        self.clock_restarts += 1

    def reward(self, t: float, r: float) -> Optional[float]:
        """Queue a human reinforcement given at time t; returns the value used, None if dropped (NaN/inf).

        A value beyond ±reward_bound is clipped to it.
        """
        r = float(r)
        if not math.isfinite(r) or not math.isfinite(t):
            return None
        r = max(-self.config.reward_bound, min(self.config.reward_bound, r))
        self._pending_rewards.append((float(t), r))
        return r

    def _learn(self, t, dt, values, obs):
        c = self.config
        wanted = {source for source, weight in c.weights.items() if weight != 0.0}   # weight 0: not computed
        reinforcements = self.sources.update(t, dt, values, obs, wanted)
        contributions = [(source, t, value) for source, value in reinforcements.items()]
        contributions += [('human', min(t_r, t), r) for t_r, r in self._pending_rewards]
        self._pending_rewards = []
        for source, t_event, value in contributions:
            delta = c.weights.get(source, 0.0) * value
            if delta == 0.0:
                continue
            step = c.reward_step * delta if delta > 0.0 else c.punish_step * delta
            t_ref = t_event if source in c.current_credit else t_event - c.credit_delay
            self.policy.reinforce(self.history, t_ref, step)
            self.updates += 1

    # --- persistence -----------------------------------------------------------------
    def _learner_state(self) -> dict:
        d = self.decision
        return {'seed': self.seed, 'stamp': d.stamp if d else None, 'updates': self.updates,
                'sources': self.sources.state(), 'rng': self.rng.bit_generator.state,
                'history': [[t, _jsonable(key), b] for t, key, b in self.history.entries()],
                'decision': None if d is None else {
                    'stamp': d.stamp, 'box': d.box, 'index': d.index, 'decided_at': self._decided_at,
                    'priorities': [float(p) for p in d.priorities]}}

    def save(self, path: str):
        """Write the matrix (or network) and the learner's state, atomically."""
        self.policy.save(path, self._learner_state())
        if self.decision is not None:
            self._last_checkpoint = self.decision.stamp

    def load(self, path: str):
        """Continue from a saved state: priorities (or weights), the last decision and its dwell, the
        credit history, timers, edge detectors and random generator, so that a restarted selector
        goes on as the uninterrupted one would have from the checkpoint's stamp."""
        learner = self.policy.load(path)
        try:
            self.sources.restore(learner.get('sources') or {})
            if learner.get('rng') is not None:
                self.rng.bit_generator.state = learner['rng']
            self.history.restore((t, _key(key), b) for t, key, b in learner.get('history') or [])
            d = learner.get('decision')
            if d is not None:
                box, index = int(d['box']), int(d['index'])
                self.decision = Decision(float(d['stamp']), box, self.layout.box_label(box),
                                         self.layout.behaviours[index], index, np.array(d['priorities'], float),
                                         False)
                self._decided_at = float(d['decided_at'])
            self.updates = int(learner.get('updates') or 0)
        except (TypeError, ValueError, KeyError, IndexError) as exc:
            raise StateFileError(f'{path}: field "learner" unusable: {exc!r}') from None
        self._last_checkpoint = learner.get('stamp')
        self.resume_stamp = learner.get('stamp')

    def _maybe_checkpoint(self, t):
        c = self.config
        if not c.checkpoint_path:
            return
        if self._last_checkpoint is None:
            self._last_checkpoint = t
        elif t - self._last_checkpoint >= c.checkpoint_interval - 1e-9:
            self.save(c.checkpoint_path)

    # --- views -----------------------------------------------------------------------
    def winners(self) -> list:
        return self.policy.winners()

    def matrix(self) -> np.ndarray:
        """priorities[box, behaviour] (for the neural selector: its outputs at each box's centre)."""
        return np.array(self.policy.box_priorities())

"""The selector core: internal values in, one behaviour out, learning from reinforcement.

One object holds the whole selection and learning so that the ROS node, the
experiments' closed loop and the benchmarks call the same code (docs/selector.md):

    sel = Selector(SelectorConfig(), seed=1)
    behaviour = sel.step(t, ivs_values, ReinforcementInput(food=True, ...))
    sel.reward(t, +1.0)          # the human trainer; applied at the next step

Per step (one control tick, stamp t):
1. the box of the internal values (paper §5.4; optionally with hysteresis): a box of
   the tiling, or with `partition = som` the winning unit of a self-organising map,
   which then adapts towards the values (§5.7, som.py);
2. the reinforcements of this tick (§5.5: objective, events, emotion, periodic) and
   the human rewards queued since the last step, each weighted, scaled by the
   reward or punishment step size (§5.6), and credited to the (box, behaviour)
   active `credit_delay` earlier, or to the current pair (the sources in
   `current_credit`, by default the periodic punishment, as in Fig. 11), or, for the
   sources in `trace_credit` (the valence change), to every pair by its eligibility
   trace (the share of the last `trace_tau` seconds it was active), or, for the
   sources in `td_credit` (the relief of the emotions or of the drives), by temporal
   difference: the priorities are then action values, and when a decision ends its
   pair moves by `td_rate` towards what the decision earned plus the discounted best
   priority of the box it ended in (Q-learning, Sutton & Barto §6.5); with
   `credit_spread` σ > 0 a matrix credit reaches the same behaviour in the
   neighbouring boxes too, weighted exp(−d²/2σ²) by the distance d in level steps;
3. a new decision, by the selection rule, unless the current one is younger than
   `min_dwell` (so exploration does not switch at 20 Hz);
4. the decision is recorded in the history (every tick's pair for the matrix; for the neural
   selector only the ticks that decided, so that its discounted credit reaches its last
   decisions, not the last ticks); a checkpoint is written when due.

A step with the stamp of the last step returns the same decision and learns
nothing (the tick protocol re-sends a tick when an answer was lost). A step with
an older stamp means the clock started again (a new run continuing a saved
matrix, a new episode): the priorities stay, the time-bound state is dropped.
"""
from dataclasses import dataclass
import math
import os
from typing import Optional

import numpy as np

from emobot_common.contract import (
    CONTROLLERS,
    DRIVES,
    LEVELS,
    NUM_IR,
    SIM62_BEHAVIOURS,
    SIM62_VALUES,
)
from emobot_common.schema import check, setting, setting_map, settings_of

from emobot_selector.credit import History
from emobot_selector.layout import MatrixLayout
from emobot_selector.matrix import DEFAULT_BEHAVIOURS, FIG10_FILE, PriorityMatrix
from emobot_selector.neural import TEACHERS, NeuralPolicy
from emobot_selector.persistence import StateFileError
from emobot_selector.reinforcement import (
    SOURCES,
    ReinforcementConfig,
    ReinforcementInput,
    ReinforcementSources,
)
from emobot_selector.selection import RULES, choose, probabilities, shares
from emobot_selector.som import PARTITIONS, SomLayout

POLICIES = ('matrix', 'neural')
INITS = ('file', 'random')
RELOAD_MODES = ('replace', 'keep')
"""What `Selector.reload` does with the priorities learnt so far
(docs/selector.md, "Loading a matrix at run time")."""
TRACE_FLOOR = 1e-6
"""Eligibility below this is dropped (after about 14 time constants): a trace spans a few boxes."""
DEFAULT_WEIGHTS = {'objective': 0.0, 'human': 1.0, 'events': 1.0, 'emotion': 0.0, 'valence': 0.0,
                   'relief': 0.0, 'drive_relief': 0.0, 'periodic': 0.0}


@dataclass
class SelectorConfig:
    """The selector's configuration and the node's parameters
    (emobot_common.schema; docs/selector.md)."""
    axes: tuple = setting(DRIVES, 'internal values spanning the matrix, outermost first')
    behaviours: tuple = setting(DEFAULT_BEHAVIOURS, 'canonical ids the selector chooses from')
    policy: str = setting('matrix', 'matrix (paper 5.4-5.6) or neural (MLP, paper 5.8)',
                          choices=POLICIES)
    init: str = setting('file', 'file: matrix_file (Fig. 10 if empty); random: uniform in '
                        '[init_low, init_high]', choices=INITS)
    matrix_file: str = setting('', 'assignment CSV or priority JSON to start from ("" = Fig. 10); '
                               'set at run time to load one (reload_mode)', read_only=False)
    assigned_priority: float = setting(
        100.0, 'priority of the behaviour an assignment gives a box')
    unassigned_priority: float = setting(10.0, 'priority of the other behaviours of a box')
    init_low: float = setting(95.0, 'lower end of the random initial priorities (Fig. 11: 95)')
    init_high: float = setting(100.0, 'upper end of the random initial priorities (Fig. 11: 100)')
    rule: str = setting('wta', 'selection rule', choices=RULES)
    controller: str = setting('switch_before', "the behaviours' controller (paper 5.2): with mix, "
                              "`selection` carries each behaviour's share under the selection "
                              "rule instead of one-hot weights (the behaviour node's parameter "
                              "of the same name; `run --controller` sets both)",
                              choices=CONTROLLERS)
    temperature: float = setting(10.0, 'softmax temperature (priority units)', min=1e-6)
    epsilon: float = setting(0.1, 'epsilon rule: probability of a uniformly drawn behaviour',
                             min=0.0, max=1.0)
    reward_step: float = setting(1.0, 'priority increase per unit of weighted reward', min=0.0)
    punish_step: float = setting(2.0, 'priority decrease per unit of weighted punishment', min=0.0)
    priority_min: float = setting(0.0, 'priorities are clamped to [priority_min, priority_max]')
    priority_max: float = setting(1000.0, 'upper clamp of the priorities')
    credit_delay: float = setting(
        1.5, 's: a reinforcement goes to the pair active this long before', min=0.0, max=60.0)
    current_credit: tuple = setting(('periodic',), 'sources credited to the current pair instead')
    trace_credit: tuple = setting(
        ('valence',), 'sources credited to every pair by its eligibility trace')
    td_credit: tuple = setting(
        ('relief', 'drive_relief'), 'sources credited by temporal difference (the priorities '
        'become action values around the middle of the initial range)')
    td_horizon: float = setting(100.0, 's: temporal-difference discount, '
                                'exp(-elapsed/td_horizon) per decision', min=1e-3, max=1e6)
    td_rate: float = setting(0.1, 'temporal-difference step size (the fraction of the error '
                             'applied)', min=1e-6, max=1.0)
    trace_tau: float = setting(6.0, "s: time constant of the eligibility trace (the emotions' "
                               "relaxation time)", min=1e-3, max=3600.0)
    credit_spread: float = setting(0.0, 'level steps: a credit reaches the neighbouring boxes, '
                                   'weighted exp(-d^2/2 sigma^2) (0 = the box alone, the paper)',
                                   min=0.0, max=10.0)
    weights: dict = setting_map(DEFAULT_WEIGHTS, 'weight of the {key} reinforcement source',
                                name='weight_{key}')
    reinforcement: ReinforcementConfig = settings_of(ReinforcementConfig)
    min_dwell: float = setting(0.5, 's a decision is held before the next one', min=0.0, max=60.0)
    hysteresis: float = setting(0.15, 'a level is kept until the value is this far beyond it '
                                '(0 = the paper; docs/regulation.md)', min=0.0, max=0.25)
    partition: str = setting('tiling', 'boxes of the matrix: tiling (4 levels per axis, '
                             'paper 5.4) or som (a self-organising map adapted online from the '
                             'states visited, paper 5.7)', choices=PARTITIONS)
    som_units: int = setting(64, 'som: units (rows of the matrix), on a near-square map '
                             '(64: 8 x 8)', min=2, max=4096)
    som_rate: float = setting(0.2, 'som: learning rate of the first update', min=1e-6, max=1.0)
    som_rate_end: float = setting(0.001, 'som: learning rate from som_decay updates on', min=1e-6,
                                  max=1.0)
    som_width: float = setting(4.0, 'som: neighbourhood width (map steps) of the first update',
                               min=1e-3, max=1000.0)
    som_width_end: float = setting(0.5, 'som: neighbourhood width from som_decay updates on',
                                   min=1e-3, max=1000.0)
    som_decay: int = setting(36000, 'som: updates (one a tick) over which rate and width fall '
                             'exponentially to their end values', min=1, max=1000000000)
    reward_bound: float = setting(10.0, 'human rewards are clipped to +-this', min=1e-6)
    hidden: int = setting(8, 'neural: hidden units (0 = perceptron)', min=0, max=1024)
    learning_rate: float = setting(0.05, 'neural: gradient step size', min=1e-9)
    discount_tau: float = setting(0.5, 'neural: s, time constant of the temporal discount',
                                  min=1e-6)
    discount_window: float = setting(1.0, 'neural: s of decisions a reinforcement reaches',
                                     min=0.0)
    neural_rangers: int = setting(0, "neural: the robot's rangers whose nearness are inputs "
                                  'besides the axes (0 = the internal values alone; 5 for the '
                                  'five-sensor robot)', min=0, max=NUM_IR)
    teacher: str = setting('decision', 'neural: the teacher moves the whole decision vector '
                           '(+1 winner, -1 the others) or only the winner', choices=TEACHERS)
    baseline_tau: float = setting(0.0, 'neural: s, time constant of the running mean a trace '
                                  'reinforcement is taken relative to (0 = none)', min=0.0,
                                  max=3600.0)
    checkpoint_path: str = setting('', 'state file; loaded at start when present ("" = none)')
    checkpoint_interval: float = setting(60.0, 's of stamp time between checkpoints', min=1e-3)

    def validate(self):
        """The schema's ranges and choices, then the rules that tie parameters together."""
        check(self)
        credits = {'current_credit': self.current_credit, 'trace_credit': self.trace_credit,
                   'td_credit': self.td_credit}
        for field, names in credits.items():
            for name in names:
                if name not in SOURCES:
                    raise ValueError(
                        f'{field}: reinforcement source {name!r} is not one of {list(SOURCES)}')
        for first, second in (('current_credit', 'trace_credit'), ('current_credit', 'td_credit'),
                              ('trace_credit', 'td_credit')):
            both = sorted(set(credits[first]) & set(credits[second]))
            if both:
                raise ValueError(f'sources {both} are in both {first} and {second}')
        if self.policy == 'neural' and any(self.weights.get(name, 0.0) for name in self.td_credit):
            raise ValueError('temporal-difference credit (td_credit) needs the matrix policy')
        if self.partition == 'som':
            if self.policy == 'neural':
                raise ValueError(
                    'partition=som partitions the matrix; the neural policy has no boxes '
                    '(policy=matrix)')
            if self.init == 'file' and not self.matrix_file.endswith('.json'):
                what = (f'the assignment {self.matrix_file}'
                        if self.matrix_file else 'Fig. 10 (matrix_file "")')
                raise ValueError(
                    f'partition=som cannot start from {what}: an assignment is defined box by '
                    'box on the 4 x 4 x 4 x 4 tiling, which a SOM does not have; use init=random, '
                    'or a priority JSON saved with partition=som')
        if not self.priority_max > self.priority_min:
            raise ValueError(f'priority_max = {self.priority_max} must exceed '
                             f'priority_min = {self.priority_min}')
        if not self.init_high >= self.init_low:
            raise ValueError(
                f'init_high = {self.init_high} must be at least init_low = {self.init_low}')


SIM62_PRESET = {
    'axes': SIM62_VALUES,
    'behaviours': SIM62_BEHAVIOURS,
    'policy': 'neural',
    'hidden': 8,
    'learning_rate': 0.05,
    'discount_tau': 10.0,
    'discount_window': 20.0,
    'baseline_tau': 30.0,
    'teacher': 'winner',
    'rule': 'softmax',
    'temperature': 0.15,
    'reward_step': 1.0,
    'punish_step': 1.0,
    'min_dwell': 3.0,
    'weight_events': 0.0,
    'weight_valence': 200.0,
}
"""The selector of the real-valued simulation (paper §5.8, §6.2; docs/selector.md): the MLP over
the five §6.2 values choosing among its 12 primitives, trained from the change of the §6.2 valence
(minus the mean of the five values) through the discounted teacher vector, a human trainer's
reward still heard."""
PRESETS = {'emobot': {}, 'sim62': SIM62_PRESET}
"""The selector's parameters (node names, emobot_common.schema) that go with each IVS value set:
`scripts/emobot run --value-set NAME` starts the selector with them, the experiments build theirs
from them."""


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
    """The priority matrix behind the policy interface the Selector uses
    (the neural one is NeuralPolicy).

    `trace[box, behaviour]` is the eligibility of each pair: the exponentially weighted share of
    the last `trace_tau` seconds it was active (it sums to at most 1; shares below TRACE_FLOOR are
    dropped). A trace credit is centred box by box on what the selection rule expected (see
    reinforce_trace).
    """

    def __init__(self, matrix: PriorityMatrix, low: float, high: float, spread: float = 0.0,
                 rule: str = 'wta', temperature: float = 1.0, epsilon: float = 0.1):
        self.matrix, self.layout, self.low, self.high = matrix, matrix.layout, low, high
        self.rule, self.temperature, self.epsilon = rule, temperature, epsilon
        self.kernel = self.layout.spread_kernel(spread) if spread > 0.0 else None
        self.trace = np.zeros_like(matrix.priorities)

    def key(self, values, box, obs=None):
        return box

    def priorities(self, key):
        return self.matrix.row(key)

    def reinforce(self, history, t_ref, delta):
        entry = history.at(t_ref)
        if entry is not None:
            self.matrix.adjust(entry[1], entry[2], delta, self.low, self.high, self.kernel)

    def track(self, dt, entry, tau):
        """The pair `entry` (t, box, behaviour) was active for the last dt seconds."""
        decay = math.exp(-dt / tau)
        self.trace *= decay
        self.trace[self.trace < TRACE_FLOOR] = 0.0
        self.trace[entry[1], entry[2]] += 1.0 - decay

    def reinforce_trace(self, history, t, delta):
        """δ to every pair by its eligibility, centred in each box on the selection rule's
        expectation: box b's share E_b = Σ_a e[b, a] is split as the rule would have split it,
        π_b(a)·E_b, and pair (b, a) gets δ·(e[b, a] − π_b(a)·E_b). A change common to every
        behaviour of a box (the emotions relaxing, whatever the robot does) then moves none of
        them; the behaviour chosen there more than the rule expected gains, the others lose (the
        gradient bandit of Sutton & Barto, §2.8)."""
        priorities = self.matrix.priorities
        boxes = np.flatnonzero(self.trace.any(axis=1))
        share = self.trace[boxes]
        centred = np.zeros_like(self.trace)
        centred[boxes] = (share - probabilities(priorities[boxes], self.rule, self.temperature,
                                                self.epsilon)
                          * share.sum(axis=1, keepdims=True))
        if self.kernel is not None:
            centred = self.kernel @ centred
        np.clip(priorities + delta * centred, self.low, self.high, out=priorities)

    def reinforce_td(self, pair, earned, discount, box, rate, zero):
        """One Q-learning step of `pair` (box, behaviour), a decision that has just ended in `box`:
        its priority moves by `rate` towards zero + earned + discount·(max priority of box − zero).
        `zero` is the priority of an action value 0, so the priorities stay in their usual range
        and clamps."""
        p = self.matrix.priorities
        b0, a0 = pair
        target = zero + earned + discount * (p[box].max() - zero)
        p[b0, a0] = min(self.high, max(self.low, p[b0, a0] + rate * (target - p[b0, a0])))

    def winners(self):
        return self.matrix.winners()

    def box_priorities(self):
        return self.matrix.priorities

    def save(self, path, learner=None):
        boxes, behaviours = np.nonzero(self.trace)
        trace = [[int(b), int(a), float(self.trace[b, a])] for b, a in zip(boxes, behaviours)]
        self.matrix.save(path, dict(learner or {}, trace=trace))

    def load(self, path):
        self.matrix, learner = PriorityMatrix.load(path, self.layout)
        self.trace = np.zeros_like(self.matrix.priorities)
        try:
            for box, behaviour, value in learner.get('trace') or []:
                self.trace[int(box), int(behaviour)] = float(value)
        except (TypeError, ValueError, IndexError) as exc:
            raise StateFileError(f'{path}: field "learner.trace" unusable: {exc!r}') from None
        return learner


class Selector:
    def __init__(self, config: Optional[SelectorConfig] = None, seed: int = 0):
        self.config = config or SelectorConfig()
        self.config.validate()
        self.seed = int(seed)
        c = self.config
        if c.partition == 'som':
            self.layout = SomLayout(c.axes, c.behaviours, c.som_units, self.seed, c.som_rate,
                                    c.som_rate_end, c.som_width, c.som_width_end, c.som_decay)
        else:
            self.layout = MatrixLayout(c.axes, LEVELS, c.behaviours)
        self._labels = {}           # box -> its label, formatted once: the layout never changes
        self.restored_from = None
        self.reloaded_from = None   # the file last loaded at run time (reload), which reset()
                                    # goes back to
        self._reloaded = None       # its priorities (or network weights), as loaded
        self.reset()
        path = self.config.checkpoint_path
        if path and os.path.exists(path):
            self.load(path)
            self.restored_from = path

    # --- set-up ----------------------------------------------------------------------
    def _initial_policy(self):
        c = self.config
        init_rng = np.random.default_rng([self.seed, 1])
        self._baseline = None
        if c.policy == 'neural':
            policy = NeuralPolicy(self.layout, c.hidden, c.learning_rate, c.discount_tau,
                                  c.discount_window, init_rng, c.baseline_tau, c.teacher,
                                  c.neural_rangers)
            if self._reloaded is not None:
                policy.weights = [w.copy() for w in self._reloaded]
            elif c.init == 'file' and c.matrix_file:
                policy.load(c.matrix_file)
            return policy
        if self._reloaded is not None:
            matrix = PriorityMatrix(self.layout, self._reloaded.copy())
        elif c.init == 'file':
            matrix = self._file_matrix(c.matrix_file)
        else:
            matrix = PriorityMatrix.uniform_random(self.layout, c.init_low, c.init_high, init_rng)
        self._baseline = matrix.priorities.copy()
        return _MatrixPolicy(matrix, c.priority_min, c.priority_max, c.credit_spread, c.rule,
                             c.temperature, c.epsilon)

    def _file_matrix(self, path: str) -> PriorityMatrix:
        """The matrix of a priority JSON or an assignment CSV ("" = Fig. 10); StateFileError (a
        ValueError) naming the file for one that does not parse or does not match the layout."""
        c = self.config
        if path.endswith('.json'):
            return PriorityMatrix.load(path, self.layout)[0]
        if not path and self.layout.axes != DRIVES:
            raise ValueError(
                f'the default matrix (Fig. 10) spans the four drives; for axes {list(c.axes)} '
                'give a matrix_file or init=random')
        return PriorityMatrix.from_assignment(self.layout, path or FIG10_FILE, c.assigned_priority,
                                              c.unassigned_priority)

    def learned_boxes(self) -> np.ndarray:
        """The boxes whose priorities learning has changed: those that differ from the matrix the
        selector started from (the initial matrix, or the file last loaded at run time). Matrix
        policy only."""
        return np.flatnonzero((self.policy.matrix.priorities != self._baseline).any(axis=1))

    def reload(self, path: str, mode: str = 'replace') -> str:
        """Load a matrix file while running; returns what was done, in words.

        `path`: an assignment CSV or a priority JSON (its priorities only; a checkpoint's learner
        state is not taken), "" for Fig. 10; for the neural policy a saved network. `mode`:
        - replace: the file's priorities everywhere; what was learnt is dropped;
        - keep: the boxes learning has changed (learned_boxes) keep their priorities, every other
          box takes the file's (matrix policy only).
        The file is read and checked in full first: one that does not parse or does not match the
        axes, levels and behaviours raises ValueError (StateFileError, naming the file and the
        entry) and changes nothing. Decision, dwell, history, eligibility trace and timers go on;
        the next decision uses the new priorities. reset() afterwards goes back to this file."""
        if mode not in RELOAD_MODES:
            raise ValueError(f'reload_mode {mode!r}: must be one of {list(RELOAD_MODES)}')
        if self.config.policy == 'neural':
            if mode != 'replace':
                raise ValueError(
                    'reload_mode keep is defined per box of a matrix; the neural policy can only '
                    'replace its network')
            if not path:
                raise ValueError('the neural policy needs a network file (JSON) to load')
            self.policy.load(path)         # checks the whole file before it replaces the weights
            self._reloaded = [w.copy() for w in self.policy.weights]
            done = f'network replaced from {path}'
        else:
            loaded = self._file_matrix(path).priorities
            current = self.policy.matrix.priorities
            learned = self.learned_boxes() if mode == 'keep' else np.array([], dtype=int)
            priorities = loaded.copy()
            priorities[learned] = current[learned]
            current[...] = priorities
            self._baseline, self._reloaded = loaded, loaded.copy()
            name = path or 'Fig. 10'
            done = (f'{len(learned)} learned boxes kept, '
                    f'{self.layout.n_boxes - len(learned)} taken from {name}'
                    if mode == 'keep' else f'all {self.layout.n_boxes} boxes replaced from {name}')
        self.config.matrix_file = path
        self.reloaded_from = path
        return done

    def reset(self):
        """Back to the initial matrix (or network), forgetting history, edges, timers
        and queued rewards."""
        c = self.config
        if self.layout.adaptive:
            self.layout.initialise()  # the map's start (a priority JSON of init=file replaces it)
        self.policy = self._initial_policy()
        self.rng = np.random.default_rng([self.seed, 2])
        self.sources = ReinforcementSources(c.reinforcement)
        horizon = max(c.credit_delay,
                      c.credit_delay + c.discount_window if c.policy == 'neural' else 0.0)
        self.history = History(horizon + 1.0)
        self.decision = None
        self._decided_at = None
        self._pending_rewards = []
        self._td_pair = None        # (box, behaviour) of the running decision, for
                                    # temporal-difference credit
        self._td_return = 0.0       # what the running decision has earned so far
        self._last_checkpoint = None
        self.resume_stamp = None
        self.updates = 0
        self.clock_restarts = 0

    # --- the tick --------------------------------------------------------------------
    def step(self, t: float, values: dict, obs: Optional[ReinforcementInput] = None) -> str:
        """One control tick at stamp t; returns the chosen behaviour id
        (see the module docstring)."""
        if not math.isfinite(t):
            raise ValueError(f'stamp {t}')
        last = self.decision
        if last is not None and t == last.stamp:
            return last.behaviour
        if last is not None and t < last.stamp:
            self._restart_clock()
            last = None
        previous = last.box if last is not None else None
        if self.layout.adaptive:            # the box, then the map learns from the state (som.py)
            box = self.layout.visit(values, previous, self.config.hysteresis)
        else:
            box = self.layout.box_of(values, previous, self.config.hysteresis)
        key = self.policy.key(values, box, obs)
        dt = t - last.stamp if last is not None else 0.0
        self._learn(t, dt, values, obs)
        c = self.config
        decided = last is None or t - self._decided_at >= c.min_dwell - 1e-9
        if decided and self._td_pair is not None:
            self._td_update(t, box)
        priorities = np.array(self.policy.priorities(key))
        if not decided:
            index = last.index
        else:
            index = choose(priorities, c.rule, c.temperature, self.rng, c.epsilon)
            self._decided_at = t
            if any(c.weights.get(name, 0.0) for name in c.td_credit):
                self._td_pair, self._td_return = (box, index), 0.0
        behaviour = self.layout.behaviours[index]
        self.decision = Decision(t, box, self._label(box), behaviour, index, priorities,
                                 last is None or behaviour != last.behaviour)
        if decided or c.policy != 'neural':
            # the network's credit goes to its decisions (the situations it chose in), the matrix's
            # to the (box, behaviour) pair active at each tick (a box changes within a dwell)
            self.history.record(t, key, index)
        self._maybe_checkpoint(t)
        return behaviour

    def _td_update(self, t, box):
        """The running decision ends at t in `box`: its temporal-difference step
        (Selector docstring)."""
        c = self.config
        discount = math.exp(-(t - self._decided_at) / c.td_horizon)
        self.policy.reinforce_td(self._td_pair, self._td_return, discount, box, c.td_rate,
                                 0.5 * (c.init_low + c.init_high))
        self._td_pair, self._td_return = None, 0.0
        self.updates += 1

    def _label(self, box: int) -> str:
        if self.layout.adaptive:
            return self.layout.box_label(box)       # a unit's prototype moves: its label too
        label = self._labels.get(box)
        if label is None:
            label = self._labels[box] = self.layout.box_label(box)
        return label

    def _restart_clock(self):
        """Time went back (a new run or episode on a restored matrix, a simulator reset): what was
        learnt stays, everything that refers to earlier stamps (decision, dwell, history, edges,
        timers, queued rewards) starts again."""
        self.decision = None
        self._decided_at = None
        self.history.clear()
        self.sources.reset()
        self._pending_rewards = []
        self._td_pair, self._td_return = None, 0.0
        self._last_checkpoint = None
        self.clock_restarts += 1

    def reward(self, t: float, r: float) -> Optional[float]:
        """Queue a human reinforcement given at time t; returns the value used,
        None if dropped (NaN/inf).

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
        # weight 0: not computed
        wanted = {source for source, weight in c.weights.items() if weight != 0.0}
        if dt > 0.0 and wanted & set(c.trace_credit):
            self.policy.track(dt, self.history.at(t), c.trace_tau)
        reinforcements = self.sources.update(t, dt, values, obs, wanted)
        contributions = [(source, t, value) for source, value in reinforcements.items()]
        contributions += [('human', min(t_r, t), r) for t_r, r in self._pending_rewards]
        self._pending_rewards = []
        for source, t_event, value in contributions:
            delta = c.weights.get(source, 0.0) * value
            if delta == 0.0:
                continue
            step = c.reward_step * delta if delta > 0.0 else c.punish_step * delta
            if source in c.td_credit:
                self._td_return += step
                continue
            if source in c.trace_credit:
                self.policy.reinforce_trace(self.history, t, step)
            else:
                t_ref = t_event if source in c.current_credit else t_event - c.credit_delay
                self.policy.reinforce(self.history, t_ref, step)
            self.updates += 1

    # --- persistence -----------------------------------------------------------------
    def _learner_state(self) -> dict:
        d = self.decision
        return {'seed': self.seed, 'stamp': d.stamp if d else None, 'updates': self.updates,
                'sources': self.sources.state(), 'rng': self.rng.bit_generator.state,
                'history': [[t, _jsonable(key), b] for t, key, b in self.history.entries()],
                'td': None if self._td_pair is None else {'pair': list(self._td_pair),
                                                          'earned': self._td_return},
                'decision': None if d is None else {
                    'stamp': d.stamp, 'box': d.box, 'index': d.index,
                    'decided_at': self._decided_at,
                    'priorities': [float(p) for p in d.priorities]}}

    def save(self, path: str):
        """Write the matrix (or network) and the learner's state, atomically."""
        self.policy.save(path, self._learner_state())
        if self.decision is not None:
            self._last_checkpoint = self.decision.stamp

    def load(self, path: str):
        """Continue from a saved state: priorities (or weights), the last decision and its dwell,
        the credit history, timers, edge detectors and random generator, so that a restarted
        selector goes on as the uninterrupted one would have from the checkpoint's stamp."""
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
                                         self.layout.behaviours[index], index,
                                         np.array(d['priorities'], float), False)
                self._decided_at = float(d['decided_at'])
            td = learner.get('td')
            if td is not None:
                self._td_pair = (int(td['pair'][0]), int(td['pair'][1]))
                self._td_return = float(td['earned'])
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
    def weights(self, decision: Optional[Decision] = None) -> np.ndarray:
        """The selection's weights over `behaviours` for a decision (default: the last one):
        one-hot on the chosen behaviour for the switching controllers; for 'mix' the shares of
        the box's priorities under the selection rule (selection.shares), so the bank blends
        the behaviours."""
        d = decision if decision is not None else self.decision
        if self.config.controller == 'mix':
            return shares(d.priorities, self.config.rule, self.config.temperature,
                          self.config.epsilon)
        out = np.zeros(len(self.layout.behaviours))
        out[d.index] = 1.0
        return out

    def winners(self) -> list:
        return self.policy.winners()

    def matrix(self) -> np.ndarray:
        """priorities[box, behaviour] (for the neural selector: its outputs at each
        box's centre)."""
        return np.array(self.policy.box_priorities())

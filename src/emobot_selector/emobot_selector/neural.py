"""The neural selector of paper §5.8: an MLP over the internal values, trained by reinforcement.

The input X is the vector of the selector's axes (internal values in [-1, 1]);
the output Y (tanh, one unit per behaviour) is post-processed by the decision
rule into the decision vector DV: +1 for the winner, −1 for all others (winner-
takes-all, 1 out of n). There is no teacher, so one is made from reinforcement
(as in the real-valued simulation, paper-readings §5): a reinforcement δ at
time t_ref pushes the outputs of the recent decisions toward their DV (δ > 0) or
away from it (δ < 0), discounted in time,

    T_i = clip(Y(X_i) + δ · exp(−(t_ref − t_i)/τ) · DV_i, −1, 1)  for t_ref − window < t_i ≤ t_ref,

and one gradient step on ½‖Y(X_i) − T_i‖² per decision (`teacher = 'decision'`). With `teacher =
'winner'` only the chosen component moves, T_i = Y(X_i) + δ·exp(−(t_ref − t_i)/τ)·e_w (clipped):
with many outputs and a reinforcement every tick, the whole decision vector lifts the n − 1 others
on every punishment, and the outputs drift together into tanh's saturation, where they no longer
differ (the toy task of tests/realvalued/test_sim62_selector.py shows it). `hidden = 0` is the
single-layer perceptron. The selection rules see (Y + 1)/2 as priorities in [0, 1].

With `rangers` = n > 0 the input is the axes' values followed by the nearness of the robot's n
rangers (§5.8: "with respect to the sensor and internal values"): 1 at the rangers' minimum range
(or too close), 0 at the maximum range, nothing seen or an invalid reading.

A reinforcement credited by trace (the valence change, every tick) can be mostly of one sign
whatever the robot does (the §6.2 values rise in time): it would push every output down together.
With `baseline_tau` > 0 such a reinforcement is taken relative to its own running mean
(exponential, time constant baseline_tau seconds, over the ticks that bring one: a tick with no
change teaches nothing and leaves the mean): δ − δ̄, reinforcement comparison (Sutton &
Barto, §2.8), so only what is better or worse than usual teaches.
"""
import math

import numpy as np

from emobot_common.contract import IR_MAX_RANGE, IR_MIN_RANGE
from emobot_common.files import write_json_atomic

from emobot_selector.layout import MatrixLayout
from emobot_selector.persistence import (
    StateFileError,
    field,
    finite_rows,
    layout_of,
    learner_of,
    read_json,
)

MLP_FORMAT = 'emobot_selector.mlp'
TEACHERS = ('decision', 'winner')


def nearness(ranges, count: int) -> tuple:
    """The `count` ranges (m, REP 117) as inputs in [0, 1]: 1 at IR_MIN_RANGE or nearer, 0 at
    IR_MAX_RANGE, beyond it (+inf) or invalid (nan)."""
    if ranges is None or len(ranges) != count:
        raise ValueError(f'the neural selector takes {count} ranges as input, the observation has '
                         f'{"none" if ranges is None else len(ranges)}')
    out = []
    for r in np.asarray(ranges, dtype=float).tolist():
        if r != r or r == math.inf:
            out.append(0.0)
        else:
            out.append(min(1.0, max(0.0, (IR_MAX_RANGE - r) / (IR_MAX_RANGE - IR_MIN_RANGE))))
    return tuple(out)


class NeuralPolicy:
    def __init__(self, layout: MatrixLayout, hidden: int, learning_rate: float, tau: float,
                 window: float, rng, baseline_tau: float = 0.0, teacher: str = 'decision',
                 rangers: int = 0):
        if hidden < 0:
            raise ValueError(f'hidden units must be >= 0, got {hidden}')
        if not (tau > 0.0 and window >= 0.0 and learning_rate > 0.0):
            raise ValueError('neural selector needs tau > 0, window >= 0 and learning_rate > 0')
        self.layout = layout
        self.hidden = hidden
        self.learning_rate = learning_rate
        self.tau = tau
        self.window = window
        if not (math.isfinite(baseline_tau) and baseline_tau >= 0.0):
            raise ValueError(f'baseline_tau must be a finite number >= 0, got {baseline_tau}')
        self.baseline_tau = baseline_tau
        if teacher not in TEACHERS:
            raise ValueError(f'teacher {teacher!r}: must be one of {list(TEACHERS)}')
        self.teacher = teacher
        if rangers < 0:
            raise ValueError(f'rangers must be >= 0, got {rangers}')
        self.rangers = rangers
        self.baseline = 0.0          # running mean of the trace reinforcement (baseline_tau > 0)
        self._dt = 0.0
        n_in, n_out = len(layout.axes) + rangers, len(layout.behaviours)
        sizes = [n_in] + ([hidden] if hidden else []) + [n_out]
        self.weights = [rng.normal(0.0, 1.0 / math.sqrt(a + 1), size=(b, a + 1))
                        for a, b in zip(sizes, sizes[1:])]

    # --- the network -----------------------------------------------------------------
    def _forward(self, x):
        activations = [np.asarray(x, dtype=float)]
        for w in self.weights:
            activations.append(np.tanh(w @ np.append(activations[-1], 1.0)))
        return activations

    def outputs(self, x) -> np.ndarray:
        return self._forward(x)[-1]

    def _train(self, x, target):
        activations = self._forward(x)
        error = (activations[-1] - target) * (1.0 - activations[-1] ** 2)
        for layer in reversed(range(len(self.weights))):
            inputs = np.append(activations[layer], 1.0)
            grad = np.outer(error, inputs)
            if layer:
                error = (self.weights[layer][:, :-1].T @ error) * (1.0 - activations[layer] ** 2)
            self.weights[layer] -= self.learning_rate * grad

    # --- the policy interface of the Selector ----------------------------------------
    def key(self, values: dict, box: int, obs=None):
        x = tuple(float(values[name]) for name in self.layout.axes)
        if self.rangers:
            x += nearness(None if obs is None else obs.ranges, self.rangers)
        return x

    def priorities(self, key) -> np.ndarray:
        return (self.outputs(key) + 1.0) / 2.0

    def reinforce(self, history, t_ref: float, delta: float):
        entries = [entry for entry in history.since(t_ref - self.window) if entry[0] <= t_ref]
        if not entries:
            entry = history.at(t_ref)
            entries = [entry] if entry is not None else []
        for t_i, x, behaviour in entries:
            decision = -np.ones(len(self.layout.behaviours)) if self.teacher == 'decision' \
                else np.zeros(len(self.layout.behaviours))
            decision[behaviour] = 1.0
            gain = delta * math.exp(-(t_ref - t_i) / self.tau)
            self._train(x, np.clip(self.outputs(x) + gain * decision, -1.0, 1.0))

    def track(self, dt: float, entry, tau: float):
        """No trace of its own: the discount over the history above is the network's eligibility.
        The tick's dt is kept for the baseline."""
        self._dt = dt

    def reinforce_trace(self, history, t: float, delta: float):
        if self.baseline_tau > 0.0:
            advantage = delta - self.baseline
            self.baseline += (1.0 - math.exp(-self._dt / self.baseline_tau)) * advantage
            delta = advantage
        self.reinforce(history, t, delta)

    def winners(self) -> list:
        """Winner of each box's centre, for the matrix_dump and selector/matrix views."""
        return [self.layout.behaviours[int(np.argmax(row))] for row in self.box_priorities()]

    def box_priorities(self) -> np.ndarray:
        n = len(self.layout.levels)
        centres = {level: -1.0 + (2 * i + 1) / n for i, level in enumerate(self.layout.levels)}
        nothing = [0.0] * self.rangers          # the rangers seeing nothing
        return np.array([self.priorities([centres[level] for level in levels] + nothing)
                         for levels in self.layout.all_box_levels()])

    def save(self, path: str, learner: dict = None):
        write_json_atomic(path, {
            'format': MLP_FORMAT, 'version': 1, 'axes': list(self.layout.axes),
            'levels': list(self.layout.levels), 'behaviours': list(self.layout.behaviours),
            'hidden': self.hidden, 'rangers': self.rangers,
            'weights': [w.tolist() for w in self.weights],
            'baseline': self.baseline,
            'learner': learner or {}},
            separators=(',', ':'))

    @classmethod
    def from_file(cls, path: str) -> 'NeuralPolicy':
        """A network as saved, whatever its layout (for matrix_dump);
        training settings are defaults."""
        content = read_json(path, MLP_FORMAT)
        hidden = content.get('hidden')
        if isinstance(hidden, bool) or not isinstance(hidden, int):
            raise StateFileError(f'{path}: field "hidden" must be an integer, got {hidden!r}')
        rangers = content.get('rangers', 0)
        if isinstance(rangers, bool) or not isinstance(rangers, int) or rangers < 0:
            raise StateFileError(
                f'{path}: field "rangers" must be an integer >= 0, got {rangers!r}')
        net = cls(layout_of(content, path, MatrixLayout), hidden, 0.05, 1.0, 1.0,
                  np.random.default_rng(0), rangers=rangers)
        net.load(path)
        return net

    def load(self, path: str) -> dict:
        """Replace the weights by a file's; refuse a file of another layout or shape.
        Returns the learner state."""
        content = read_json(path, MLP_FORMAT)
        found = layout_of(content, path, MatrixLayout)
        differences = self.layout.differences(found)
        if content.get('hidden') != self.hidden:
            differences.append(
                f'hidden: configured {self.hidden}, file has {content.get("hidden")!r}')
        if content.get('rangers', 0) != self.rangers:
            differences.append(
                f'rangers: configured {self.rangers}, file has {content.get("rangers")!r}')
        if differences:
            raise StateFileError(f'{path}: does not match the configured selector: '
                                 + '; '.join(differences))
        layers = field(content, 'weights', path)
        if len(layers) != len(self.weights):
            raise StateFileError(
                f'{path}: {len(layers)} weight layers, expected {len(self.weights)}')
        self.weights = [np.array(finite_rows(rows, w.shape[0], w.shape[1], path, f'weights[{i}]'))
                        for i, (rows, w) in enumerate(zip(layers, self.weights))]
        baseline = content.get('baseline', 0.0)
        if (isinstance(baseline, bool) or not isinstance(baseline, (int, float))
                or not math.isfinite(baseline)):
            raise StateFileError(
                f'{path}: field "baseline" must be a finite number, got {baseline!r}')
        self.baseline = float(baseline)
        return learner_of(content, path)

"""Choosing one behaviour from a vector of priorities (paper §5.6).

- 'wta' (winner-takes-all): the highest priority; pure exploitation. Of equal
  priorities the first (in the configured behaviour order) wins, so it is deterministic.
- 'proportional': probability p_i = P_i / sum P (priorities below 0 count as 0;
  all zero → uniform); the paper's exploration rule.
- 'softmax': p_i ∝ exp(P_i / T); the temperature T sets how greedy it is, and
  unlike 'proportional' it depends only on differences of priorities.
- 'epsilon' (ε-greedy, Sutton & Barto §2.2): the highest priority (the first of
  equals, as 'wta'), or with probability ε a behaviour drawn uniformly; the rule of
  the temporal-difference learners, whose priorities are action values.

For the mixing controller (μ, paper §5.2) the selection carries graded weights
instead of one behaviour: `shares` gives each behaviour its probability under
the rule. 'wta' is all-or-nothing by definition, so with it the weights are the
priorities' plain shares, P_i / sum P (what 'proportional' draws from).
"""
import numpy as np

RULES = ('wta', 'proportional', 'softmax', 'epsilon')


def probabilities(priorities, rule: str, temperature: float = 1.0,
                  epsilon: float = 0.1) -> np.ndarray:
    """The rule's probabilities of a priority vector, or of each row of a matrix of them."""
    p = np.asarray(priorities, dtype=float)
    if rule in ('wta', 'epsilon'):
        out = np.zeros(p.shape)
        np.put_along_axis(out, np.argmax(p, axis=-1)[..., None], 1.0, axis=-1)
        if rule == 'epsilon':
            if not 0.0 <= epsilon <= 1.0:
                raise ValueError(f'epsilon must be in [0, 1], got {epsilon}')
            out = (1.0 - epsilon) * out + epsilon / p.shape[-1]
        return out
    if rule == 'proportional':
        w = np.clip(p, 0.0, None)
        total = w.sum(axis=-1, keepdims=True)
        return np.where(total > 0.0, w / np.where(total > 0.0, total, 1.0), 1.0 / p.shape[-1])
    if rule == 'softmax':
        if not temperature > 0.0:
            raise ValueError(f'softmax temperature must be > 0, got {temperature}')
        z = np.exp((p - p.max(axis=-1, keepdims=True)) / temperature)
        return z / z.sum(axis=-1, keepdims=True)
    raise ValueError(f'unknown selection rule {rule!r} (one of {list(RULES)})')


def choose(priorities, rule: str, temperature: float, rng, epsilon: float = 0.1) -> int:
    """Index of the chosen behaviour; `rng` (numpy Generator) is drawn from only by
    the random rules."""
    if rule == 'epsilon' and rng.random() < epsilon:
        return int(rng.integers(len(priorities)))
    if rule in ('wta', 'epsilon'):
        # plain max over ~10 finite priorities beats np.argmax
        values = np.asarray(priorities, dtype=float).tolist()
        return values.index(max(values))                      # the first of equals, as np.argmax
    p = probabilities(priorities, rule, temperature)
    return int(rng.choice(p.size, p=p))


def shares(priorities, rule: str, temperature: float = 1.0, epsilon: float = 0.1) -> np.ndarray:
    """Graded weights over the behaviours for a mixing controller: the rule's probabilities, and
    for 'wta' the priorities' proportional shares (see the module docstring). They sum to 1."""
    return probabilities(priorities, 'proportional' if rule == 'wta' else rule, temperature,
                         epsilon)

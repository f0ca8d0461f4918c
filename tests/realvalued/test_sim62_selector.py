"""The selector over the five §6.2 internal values and the 12 primitives: the MLP of §5.8, its
teacher vector from reinforcement with temporal discounting, and the reinforcement from the §6.2
values."""
import numpy as np
import pytest

from emobot_common.contract import DRIVES, SIM62_BEHAVIOURS, SIM62_VALUES
from emobot_common.schema import from_params

from emobot_selector.credit import History
from emobot_selector.layout import MatrixLayout
from emobot_selector.neural import NeuralPolicy
from emobot_selector.reinforcement import ReinforcementConfig, ReinforcementSources, valence
from emobot_selector.selector import PRESETS, SIM62_PRESET, Selector, SelectorConfig

LAYOUT = MatrixLayout(SIM62_VALUES, behaviours=SIM62_BEHAVIOURS)
DT = 0.05


def values(**given):
    return {name: given.get(name, 0.0) for name in SIM62_VALUES}


def test_the_selector_takes_the_sim62_values_and_the_twelve_primitives():
    assert LAYOUT.n_boxes == 4 ** 5
    assert LAYOUT.box_label(LAYOUT.box_of(values(joy=0.7))).startswith(
        'boredom=H,curiosity=H,home_sweet_home=H,joy=vH')
    with pytest.raises(ValueError, match='not an internal value'):
        MatrixLayout(('happyness',), behaviours=SIM62_BEHAVIOURS)
    # the EMOBOT layout is what it was
    assert MatrixLayout(DRIVES, behaviours=SelectorConfig().behaviours).n_boxes == 256


def test_the_sim62_preset_builds_a_neural_selector_that_chooses_among_the_twelve():
    assert set(PRESETS) == {'emobot', 'sim62'} and PRESETS['emobot'] == {}
    sel = Selector(from_params(SelectorConfig, SIM62_PRESET), seed=4)
    assert sel.config.policy == 'neural' and sel.layout.behaviours == SIM62_BEHAVIOURS
    rng = np.random.default_rng(1)
    chosen = {sel.step(k * DT, values(**{n: rng.uniform(-1, 1) for n in SIM62_VALUES}))
              for k in range(2000)}
    assert chosen <= set(SIM62_BEHAVIOURS) and len(chosen) >= 3
    assert sel.decision.priorities.shape == (12,)


def test_the_sim62_valence_is_minus_the_mean_need_and_the_emobot_one_unchanged():
    assert valence(values(boredom=0.5, tiredness=-1.0, joy=1.0)) == pytest.approx(-0.1)
    emobot = dict(fear=0.2, anger=0.1, boredom=0.3, happiness=0.6, fatigue=0.0, hunger=0.0,
                  homesickness=0.0, curiosity=0.0)
    assert valence(emobot) == pytest.approx((0.6 - 0.6) / 4)
    assert valence({'boredom': 0.1}) is None
    sources = ReinforcementSources(ReinforcementConfig())
    sources.update(0.0, 0.0, values(tiredness=0.5), None)
    out = sources.update(DT, DT, values(tiredness=0.4), None)
    assert out['valence'] == pytest.approx(0.1 / 5)


@pytest.mark.parametrize('hidden', [0, 8])
def test_backpropagation_of_the_5_to_12_network_matches_a_numerical_gradient(hidden):
    net = NeuralPolicy(LAYOUT, hidden, 1e-3, 1.0, 1.0, np.random.default_rng(5))
    x, target = (0.3, -0.6, 0.9, -1.0, 0.1), np.linspace(-0.8, 0.8, 12)

    def loss(weights):
        saved, net.weights = net.weights, weights
        y = net.outputs(x)
        net.weights = saved
        return 0.5 * np.sum((y - target) ** 2)

    before = [w.copy() for w in net.weights]
    net._train(x, target)
    analytic = [(b - a) / net.learning_rate for b, a in zip(before, net.weights)]
    for layer, w in enumerate(before):
        for index in np.ndindex(w.shape):
            plus, minus = [v.copy() for v in before], [v.copy() for v in before]
            plus[layer][index] += 1e-6
            minus[layer][index] -= 1e-6
            assert analytic[layer][index] == pytest.approx((loss(plus) - loss(minus)) / 2e-6,
                                                           abs=1e-6)


def _toy_task(teacher='winner', baseline_tau=30.0, steps=2000, offset=-0.02, seed=0):
    """One situation, 12 outputs: each tick reinforces the recent decisions by `offset` (everything
    gets worse in time, as the §6.2 values do) plus 0.05 while the decision is `wander`. Softmax
    selection, a decision every 0.5 s, credit through the discounted teacher vector over the
    decisions of the last 2 s (the Selector's trace path, as the valence change takes it)."""
    config = from_params(
        SelectorConfig,
        dict(SIM62_PRESET, teacher=teacher, baseline_tau=baseline_tau, min_dwell=0.5,
             discount_window=2.0, discount_tau=1.0, temperature=0.1, weight_valence=1.0))
    sel = Selector(config, seed=seed)
    state = values(boredom=0.5, curiosity=0.5, joy=0.5)
    picks = []
    for k in range(steps):
        behaviour = sel.step(k * DT, state)
        picks.append(behaviour)
        sel.policy.track(DT, None, 1.0)
        sel.policy.reinforce_trace(sel.history, k * DT,
                                   offset + (0.05 if behaviour == 'wander' else 0.0))
    y = sel.policy.outputs(tuple(state[n] for n in SIM62_VALUES))
    return SIM62_BEHAVIOURS[int(np.argmax(y))], picks[-400:].count('wander') / 400, y


def test_the_network_learns_which_one_of_twelve_outputs_must_win():
    """Over six seeds: `wander` wins the network's 1-of-n decision in at least five, and is chosen
    on most of the last 20 s (uniform choice would give 1/12)."""
    runs = [_toy_task(seed=seed, steps=4000) for seed in range(6)]
    assert sum(winner == 'wander' for winner, _, _ in runs) >= 5, [winner for winner, _, _ in runs]
    assert np.mean([share for _, share, _ in runs]) > 0.6


def test_the_whole_decision_vector_as_teacher_saturates_the_twelve_outputs_together():
    """The same task with the teacher moving the whole decision vector: each punishment lifts the
    other eleven outputs, they drift together towards tanh's saturation and `wander` is chosen far
    less."""
    runs = [_toy_task(teacher='decision', seed=seed, steps=4000) for seed in range(3)]
    assert all(np.median(y) > 0.8 for _, _, y in runs)
    assert np.mean([share for _, share, _ in runs]) < 0.3


def test_without_the_baseline_an_offset_of_one_sign_pushes_every_output_down():
    _, _, without = _toy_task(baseline_tau=0.0, offset=-0.2)
    assert np.max(without) < -0.9


def test_the_neural_history_holds_the_decisions_not_every_tick():
    sel = Selector(from_params(SelectorConfig, dict(SIM62_PRESET, min_dwell=1.0)), seed=1)
    for k in range(100):                                   # 5 s, a decision every 1 s
        sel.step(k * DT, values(joy=0.1 * (k % 7)))
    stamps = [round(t, 6) for t, _, _ in sel.history.entries()]
    assert stamps == [0.0, 1.0, 2.0, 3.0, 4.0]


def test_the_baseline_is_saved_and_restored(tmp_path):
    path = str(tmp_path / 'mlp.json')
    net = NeuralPolicy(LAYOUT, 4, 0.05, 1.0, 1.0, np.random.default_rng(0), baseline_tau=10.0)
    history = History(5.0)
    history.record(0.0, tuple(values().values()), 3)
    net.track(1.0, None, 1.0)
    net.reinforce_trace(history, 0.5, -0.3)
    assert net.baseline == pytest.approx(-0.3 * (1 - np.exp(-0.1)))
    net.save(path)
    again = NeuralPolicy(LAYOUT, 4, 0.05, 1.0, 1.0, np.random.default_rng(9), baseline_tau=10.0)
    again.load(path)
    assert again.baseline == net.baseline
    assert all(np.array_equal(a, b) for a, b in zip(again.weights, net.weights))


def test_the_rangers_can_be_inputs_besides_the_values():
    from emobot_selector.neural import nearness
    from emobot_selector.reinforcement import ReinforcementInput
    assert nearness([0.1, 0.45, 0.8, np.inf, np.nan], 5) == (1.0, 0.5, 0.0, 0.0, 0.0)
    assert nearness([-np.inf, 0.05], 2) == (1.0, 1.0)
    net = NeuralPolicy(LAYOUT, 4, 0.05, 1.0, 1.0, np.random.default_rng(0), rangers=5)
    assert net.weights[0].shape == (4, 5 + 5 + 1)
    obs = ReinforcementInput(ranges=np.array([0.45, np.inf, np.inf, np.inf, 0.1]))
    assert net.key(values(joy=0.5), 0, obs)[5:] == (0.5, 0.0, 0.0, 0.0, 1.0)
    with pytest.raises(ValueError, match='takes 5 ranges as input, the observation has none'):
        net.key(values(), 0, None)
    assert net.box_priorities().shape == (LAYOUT.n_boxes, 12)


def test_with_ranger_inputs_the_network_learns_a_sensor_dependent_choice():
    """Reward search_exit while something is near ahead, wander otherwise, the values alike: the
    1-of-n decision follows the front ranger (a human trainer's reward, credited to the current
    decision)."""
    from emobot_selector.reinforcement import ReinforcementInput
    config = from_params(
        SelectorConfig,
        dict(SIM62_PRESET, neural_rangers=5, min_dwell=0.0, credit_delay=0.0, weight_valence=0.0,
             teacher='decision', temperature=0.05, discount_window=0.0, learning_rate=0.1))
    sel = Selector(config, seed=2)
    rng = np.random.default_rng(0)
    state = values(boredom=0.3, tiredness=-0.2)
    for k in range(3000):
        front = rng.uniform(0.1, 1.2)
        obs = ReinforcementInput(ranges=np.array([front if front < 0.8 else np.inf]
                                                 + [np.inf] * 4))
        behaviour = sel.step(k * DT, state, obs)
        good = 'search_exit' if front < 0.5 else 'wander'
        sel.reward(k * DT, 0.5 if behaviour == good else -0.5)
    x = tuple(state[n] for n in SIM62_VALUES)
    near = sel.policy.outputs(x + (1.0, 0, 0, 0, 0))
    far = sel.policy.outputs(x + (0.0, 0, 0, 0, 0))
    assert SIM62_BEHAVIOURS[int(np.argmax(near))] == 'search_exit'
    assert SIM62_BEHAVIOURS[int(np.argmax(far))] == 'wander'

"""§5.8's neural selector: WTA decisions, reinforcement's teacher vector, temporal discounting."""
import numpy as np
import pytest

from emobot_selector.credit import History
from emobot_selector.layout import MatrixLayout
from emobot_selector.neural import NeuralPolicy
from emobot_selector.persistence import StateFileError
from emobot_selector.reinforcement import ReinforcementInput
from emobot_selector.selector import Selector, SelectorConfig

DT = 0.05
LAYOUT = MatrixLayout(('hunger', 'fatigue'),
                      behaviours=('braitenberg_3b', 'wall_follow_right', 'sit_and_rest'))


def policy(hidden=6, seed=0, **kw):
    settings = dict(learning_rate=0.2, tau=1.0, window=3.0)
    settings.update(kw)
    return NeuralPolicy(LAYOUT, hidden, rng=np.random.default_rng(seed), **settings)


def test_outputs_are_bounded_and_priorities_in_unit_interval():
    net = policy()
    for x in ([-1.0, -1.0], [0.3, 0.9], [1.0, 1.0]):
        y = net.outputs(x)
        assert y.shape == (3,) and np.all(np.abs(y) < 1.0)
        assert np.allclose(net.priorities(tuple(x)), (y + 1) / 2)


@pytest.mark.parametrize('hidden', [0, 6])
def test_reward_pulls_toward_the_decision_vector_punishment_away(hidden):
    x = (0.2, -0.4)
    for sign in (+1.0, -1.0):
        net = policy(hidden)
        history = History(5.0)
        history.record(0.0, x, 1)
        before = net.outputs(x)
        net.reinforce(history, 0.0, sign * 0.5)
        change = net.outputs(x) - before
        decision = np.array([-1.0, 1.0, -1.0])
        assert np.sign(change @ decision) == sign


def test_teacher_vectors_are_discounted_in_time():
    """Every decision in (t_ref - window, t_ref] gets
    T = clip(Y + delta exp(-(t_ref - t_i)/tau) DV, -1, 1)."""
    net = policy(hidden=0, tau=1.0, window=1.0)
    trained = []
    net._train = lambda x, target: trained.append((x, target))
    history = History(5.0)
    for k, t in enumerate([0.0, 0.5, 1.2, 1.6, 2.0]):
        history.record(t, (0.1 * k, 0.0), k % 3)
    net.reinforce(history, 2.0, 0.5)
    # t = 1.2, 1.6, 2.0
    assert [x for x, _ in trained] == [(0.2, 0.0), (0.30000000000000004, 0.0), (0.4, 0.0)]
    for (x, target), t_i, winner in zip(trained, (1.2, 1.6, 2.0), (2, 0, 1)):
        decision = -np.ones(3)
        decision[winner] = 1.0
        expected = np.clip(net.outputs(x) + 0.5 * np.exp(-(2.0 - t_i)) * decision, -1, 1)
        assert np.allclose(target, expected)


def test_the_network_learns_a_state_dependent_choice():
    """Reward Brb when hungry (hunger < 0) and WR otherwise: the WTA choice follows the state."""
    config = SelectorConfig(axes=('hunger', 'fatigue'), behaviours=LAYOUT.behaviours,
                            policy='neural', hidden=6, learning_rate=0.1, rule='softmax',
                            temperature=0.05, min_dwell=0.0, credit_delay=0.0, reward_step=1.0,
                            punish_step=1.0, weights={'human': 1.0}, discount_window=0.0)
    sel = Selector(config, seed=3)
    rng = np.random.default_rng(0)
    for k in range(1000):
        values = {'hunger': rng.uniform(-1, 1), 'fatigue': rng.uniform(-1, 1)}
        behaviour = sel.step(k * DT, values)
        good = 'braitenberg_3b' if values['hunger'] < 0 else 'wall_follow_right'
        # applied at the next step, credited (delay 0) to the pair active then: this one
        sel.reward(k * DT, 0.5 if behaviour == good else -0.5)
    grid = [(h, f) for h in np.linspace(-0.9, 0.9, 10) for f in np.linspace(-0.9, 0.9, 5)]
    winners = [LAYOUT.behaviours[int(np.argmax(sel.policy.outputs(x)))] for x in grid]
    hits = sum(w == ('braitenberg_3b' if h < 0 else 'wall_follow_right')
               for w, (h, _) in zip(winners, grid))
    assert hits >= 0.95 * len(grid), f'{hits} of {len(grid)}'


def test_neural_checkpoint_round_trip_and_mismatch(tmp_path):
    path = str(tmp_path / 'mlp.json')
    config = SelectorConfig(axes=LAYOUT.axes, behaviours=LAYOUT.behaviours, policy='neural',
                            checkpoint_path=path, checkpoint_interval=0.5, weights={'events': 1.0},
                            credit_delay=0.2)
    sel = Selector(config, seed=1)
    for k in range(25):
        sel.step(k * DT, {'hunger': np.sin(k / 5), 'fatigue': 0.1},
                 ReinforcementInput(food=k % 7 == 0))
    again = Selector(config, seed=1)
    assert again.restored_from == path
    assert again.resume_stamp == pytest.approx(1.0)
    reference = Selector(SelectorConfig(**{**config.__dict__, 'checkpoint_path': ''}), seed=1)
    for k in range(21):                 # up to the checkpoint's stamp
        reference.step(k * DT, {'hunger': np.sin(k / 5), 'fatigue': 0.1},
                       ReinforcementInput(food=k % 7 == 0))
    for w_again, w_reference in zip(again.policy.weights, reference.policy.weights):
        assert np.array_equal(w_again, w_reference)
    assert reference.updates > 0
    other = SelectorConfig(**{**config.__dict__, 'hidden': 3})
    with pytest.raises(StateFileError, match='hidden: configured 3, file has 8'):
        Selector(other, seed=1)
    matrix_kind = SelectorConfig(axes=LAYOUT.axes, behaviours=LAYOUT.behaviours, init='random',
                                 checkpoint_path=path)
    with pytest.raises(StateFileError, match="expected 'emobot_selector.priorities'"):
        Selector(matrix_kind, seed=1)


def test_winners_per_box_for_the_dump():
    net = policy()
    winners = net.winners()
    assert len(winners) == LAYOUT.n_boxes and set(winners) <= set(LAYOUT.behaviours)
    assert net.box_priorities().shape == (16, 3)


def test_backpropagation_matches_a_numerical_gradient():
    net = policy(hidden=4, seed=7, learning_rate=1e-3)
    x, target = (0.3, -0.6), np.array([0.5, -0.2, 0.1])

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
            plus = [v.copy() for v in before]
            minus = [v.copy() for v in before]
            plus[layer][index] += 1e-6
            minus[layer][index] -= 1e-6
            numeric = (loss(plus) - loss(minus)) / 2e-6
            assert analytic[layer][index] == pytest.approx(numeric, abs=1e-6)

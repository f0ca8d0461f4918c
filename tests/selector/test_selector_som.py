"""The SOM partition (§5.7): winner, Kohonen step, two clusters, hysteresis, files, refusals."""
import json
import math

import numpy as np
import pytest

from emobot_selector.matrix import PriorityMatrix
from emobot_selector.persistence import StateFileError
from emobot_selector.reinforcement import SOURCES
from emobot_selector.selector import Selector, SelectorConfig
from emobot_selector.som import SomLayout, map_shape

AXES = ('fatigue', 'hunger')
BEHAVIOURS = ('braitenberg_3b', 'wall_follow_right')
NO_LEARNING = dict.fromkeys(SOURCES, 0.0)


def three_units(**extra):
    """A 1 x 3 map with the prototypes set by hand."""
    som = SomLayout(AXES, BEHAVIOURS, units=3, **extra)
    som.prototypes = np.array([[-0.5, -0.5], [0.0, 0.5], [0.6, -0.2]])
    return som


def state(fatigue, hunger):
    return {'fatigue': fatigue, 'hunger': hunger, 'curiosity': 0.9}       # extra keys are ignored


def test_map_shapes():
    assert map_shape(64) == (8, 8) and map_shape(256) == (16, 16) and map_shape(32) == (4, 8)
    assert map_shape(3) == (1, 3) and map_shape(7) == (1, 7)


def test_the_box_is_the_nearest_prototype():
    som = three_units()
    assert som.n_boxes == 3
    # distances from (0.1, 0.1): unit 0 sqrt(0.72) = 0.85, unit 1 sqrt(0.17) = 0.41,
    # unit 2 sqrt(0.34) = 0.58
    assert som.box_of(state(0.1, 0.1)) == 1
    assert som.box_of(state(0.5, -0.4)) == 2
    assert som.box_of(state(-0.9, 0.0)) == 0
    assert som.box_label(1) == 'unit 1 (fa=+0.00,hu=+0.50)'
    assert som.box_levels(2) == ('vH', 'L')
    with pytest.raises(ValueError, match="'hunger' missing"):
        som.box_of({'fatigue': 0.0})
    with pytest.raises(ValueError, match="'fatigue' is nan"):
        som.box_of(state(math.nan, 0.0))


def test_hysteresis_keeps_the_previous_unit_until_the_state_is_beyond_their_boundary_by_the_scaled_margin():  # noqa: E501
    som = three_units()
    x = state(0.3, 0.1)           # squared distances: unit 0 1.0, unit 1 0.25, unit 2 0.18
    assert som.box_of(x) == 2
    # units 1 and 2: |p - w|^2 = 0.36 + 0.49 = 0.85; 0.25 - 0.18 = 0.07 <= 4 h 0.85 for h >= 0.0206
    assert som.box_of(x, previous=1, hysteresis=0.025) == 1
    assert som.box_of(x, previous=1, hysteresis=0.015) == 2
    # units 0 and 2: |p - w|^2 = 1.21 + 0.09 = 1.3; 1.0 - 0.18 = 0.82 <= 4 h 1.3 for h >= 0.158
    assert som.box_of(x, previous=0, hysteresis=0.16) == 0
    assert som.box_of(x, previous=0, hysteresis=0.15) == 2
    assert som.box_of(x, previous=1, hysteresis=0.0) == 2


def test_over_a_grid_of_the_tilings_spacing_the_hysteresis_is_the_tilings():
    som = SomLayout(('hunger',), BEHAVIOURS, units=4)
    som.prototypes = np.array([[-0.75], [-0.25], [0.25], [0.75]])  # the centres of vL, L, H, vH
    for value in (0.1, 0.14):
        assert som.box_of({'hunger': value}, previous=1, hysteresis=0.15) == 1
    assert som.box_of({'hunger': 0.16}, previous=1, hysteresis=0.15) == 2   # more than h beyond 0
    assert som.box_of({'hunger': -0.64}, previous=1, hysteresis=0.15) == 1
    assert som.box_of({'hunger': -0.66}, previous=1, hysteresis=0.15) == 0


def test_a_kohonen_step_moves_the_winner_by_the_rate_and_its_neighbours_less():
    som = three_units(rate=0.5, rate_end=0.5, width=1.0, width_end=1.0)
    before = som.prototypes.copy()
    x = np.array([0.2, 0.5])                               # nearest: unit 1, the middle of the map
    assert som.adapt({'fatigue': 0.2, 'hunger': 0.5}) == 1
    assert np.allclose(som.prototypes[1], before[1] + 0.5 * (x - before[1]))
    side = 0.5 * math.exp(-0.5)                            # one map step: exp(-1/2)
    assert np.allclose(som.prototypes[0], before[0] + side * (x - before[0]))
    assert np.allclose(som.prototypes[2], before[2] + side * (x - before[2]))
    assert som.updates == 1


def test_after_the_decay_the_step_uses_the_end_rate_and_width():
    som = three_units(rate=0.5, rate_end=0.1, width=2.0, width_end=0.5, decay=1)
    som.adapt(np.array([0.0, 0.0]))                                   # update 0: rate 0.5, width 2
    before, x = som.prototypes.copy(), np.array([0.7, -0.3])          # nearest: unit 2, a map end
    assert som.adapt(x) == 2
    pulls = 0.1 * np.exp(-np.array([4.0, 1.0, 0.0]) / (2.0 * 0.25))
    assert np.allclose(som.prototypes, before + pulls[:, None] * (x - before))


def test_rate_and_width_fall_exponentially_to_their_end_values():
    som = SomLayout(AXES, BEHAVIOURS, units=4, rate=0.4, rate_end=0.004, width=2.0, width_end=0.5,
                    decay=100)
    assert som.schedule(0) == pytest.approx((0.4, 2.0))
    assert som.schedule(50) == pytest.approx((0.04, 1.0))  # halfway: the geometric means
    assert som.schedule(100) == pytest.approx((0.004, 0.5)) == som.schedule(10 ** 6)


def test_a_map_trained_on_two_clusters_puts_units_in_both_and_none_far_from_them():
    som = SomLayout(AXES, BEHAVIOURS, units=16, seed=5, decay=3000)
    centres = np.array([[-0.6, 0.5], [0.5, -0.4]])
    rng = np.random.default_rng(0)
    for k in range(4000):
        som.adapt(centres[rng.integers(2)] + rng.normal(0.0, 0.05, 2))
    near = np.linalg.norm(som.prototypes[:, None, :] - centres[None, :, :], axis=2)
    owners = np.argmin(near, axis=1)
    # both clusters hold several units
    assert set(owners) == {0, 1} and min(np.bincount(owners)) >= 4
    # the samples' winners: every sample is near its unit (the map quantises both clusters)
    samples = centres[rng.integers(2, size=200)] + rng.normal(0.0, 0.05, (200, 2))
    errors = [np.min(np.linalg.norm(som.prototypes - s, axis=1)) for s in samples]
    assert max(errors) < 0.2


def test_the_start_is_drawn_from_the_seed_over_the_cube():
    a, b = (SomLayout(AXES, BEHAVIOURS, units=64, seed=1),
            SomLayout(AXES, BEHAVIOURS, units=64, seed=1))
    c = SomLayout(AXES, BEHAVIOURS, units=64, seed=2)
    assert (np.array_equal(a.prototypes, b.prototypes)
            and not np.array_equal(a.prototypes, c.prototypes))
    assert (a.prototypes.min() >= -1.0 and a.prototypes.max() <= 1.0
            and a.prototypes.shape == (64, 2))


def som_config(**extra):
    settings = dict(axes=AXES, behaviours=BEHAVIOURS, init='random', partition='som', som_units=9,
                    rule='softmax', weights=dict(NO_LEARNING, events=1.0))
    return SelectorConfig(**dict(settings, **extra))


def drive(sel, ticks):
    for k in ticks:
        sel.step(round(0.05 * k, 9),
                 {'fatigue': 0.8 * math.sin(0.01 * k), 'hunger': 0.6 * math.cos(0.013 * k)})


def test_the_selector_indexes_its_matrix_by_unit_and_adapts_the_map_each_tick():
    sel = Selector(som_config(), seed=3)
    assert sel.matrix().shape == (9, 2)
    start = sel.layout.prototypes.copy()
    drive(sel, range(50))
    assert sel.layout.updates == 50 and not np.array_equal(sel.layout.prototypes, start)
    assert sel.decision.box_label.startswith(f'unit {sel.decision.box} (fa=')
    sel.reset()
    assert sel.layout.updates == 0 and np.array_equal(sel.layout.prototypes, start)


def test_the_prototypes_are_part_of_a_saved_matrix_and_a_checkpoint(tmp_path):
    path = tmp_path / 'cp.json'
    reference = Selector(som_config(), seed=3)
    drive(reference, range(400))
    saved = Selector(som_config(checkpoint_path=str(path), checkpoint_interval=7.0), seed=3)
    drive(saved, range(300))                                  # last checkpoint at 14 s, tick 280
    content = json.loads(path.read_text())
    assert content['partition']['kind'] == 'som' and content['partition']['updates'] == 281
    restarted = Selector(som_config(checkpoint_path=str(path), checkpoint_interval=7.0), seed=3)
    assert restarted.layout.updates == 281
    drive(restarted, range(281, 400))
    assert np.array_equal(restarted.layout.prototypes, reference.layout.prototypes)
    assert np.array_equal(restarted.matrix(), reference.matrix())
    # a priority JSON saved with partition=som starts a new selector with its map and priorities
    started = Selector(som_config(init='file', matrix_file=str(path)), seed=9)
    assert np.array_equal(started.layout.prototypes, np.array(content['partition']['prototypes']))
    assert np.array_equal(started.matrix(), np.array(content['priorities']))


def test_mismatching_files_are_refused(tmp_path):
    som_file, tiling_file = str(tmp_path / 'som.json'), str(tmp_path / 'tiling.json')
    Selector(som_config(), seed=1).save(som_file)
    Selector(som_config(partition='tiling'), seed=1).save(tiling_file)
    with pytest.raises(StateFileError,
                       match='tiling .no "partition".; the configured partition is a SOM of 9'):
        Selector(som_config(init='file', matrix_file=tiling_file))
    with pytest.raises(StateFileError,
                       match="'som' partition .*configured partition is the 4 x 4 x 4 x 4 tiling"):
        Selector(som_config(partition='tiling', init='file', matrix_file=som_file))
    with pytest.raises(StateFileError, match="SOM has 9 units, the configured one 16"):
        Selector(som_config(som_units=16, init='file', matrix_file=som_file))
    with pytest.raises(StateFileError, match='no tiling boxes'):
        PriorityMatrix.load(som_file)
    content = json.loads(open(som_file).read())
    content['partition']['prototypes'][4][1] = 'x'
    open(som_file, 'w').write(json.dumps(content))
    with pytest.raises(StateFileError, match=r'partition.prototypes row 4 \(unit 4\) entry 1'):
        Selector(som_config(init='file', matrix_file=som_file))


def test_fig10_and_the_neural_policy_are_refused_with_a_som():
    with pytest.raises(ValueError, match=r'cannot start from Fig. 10 .*defined box by box '
                                         'on the 4 x 4 x 4 x 4 tiling'):
        Selector(SelectorConfig(partition='som'))
    with pytest.raises(ValueError, match='the assignment m.csv'):
        Selector(SelectorConfig(partition='som', matrix_file='m.csv'))
    with pytest.raises(ValueError, match='neural policy has no boxes'):
        Selector(SelectorConfig(partition='som', policy='neural', init='random'))


def test_credit_spread_over_a_som_follows_the_map():
    som = SomLayout(AXES, BEHAVIOURS, units=9)                  # 3 x 3
    kernel = som.spread_kernel(1.0)
    assert kernel[4, 4] == 1.0 and kernel[4, 1] == pytest.approx(math.exp(-0.5))
    assert kernel[0, 8] == pytest.approx(math.exp(-4.0))       # two steps each way: g^2 = 8
    assert np.array_equal(som.spread_kernel(0.0), np.eye(9))

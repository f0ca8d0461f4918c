"""Levels vL [-1,-0.5), L [-0.5,0), H [0,0.5), vH [0.5,1] (paper-readings §3) and box numbering."""
import math

import pytest

from emobot_common.contract import DRIVES

from emobot_selector.layout import MatrixLayout
from emobot_selector.quantise import level_edges, level_index, level_name

BEHAVIOURS = ('braitenberg_3b', 'wall_follow_right')


@pytest.mark.parametrize('value, level', [
    (-1.0, 'vL'), (-0.75, 'vL'), (math.nextafter(-0.5, -1), 'vL'),
    (-0.5, 'L'), (-0.25, 'L'), (math.nextafter(0.0, -1), 'L'), (-0.0, 'H'),
    (0.0, 'H'), (0.25, 'H'), (math.nextafter(0.5, 0), 'H'),
    (0.5, 'vH'), (0.99, 'vH'), (1.0, 'vH'),
    (-3.0, 'vL'), (7.0, 'vH'),          # beyond the clamp: the end levels
])
def test_half_open_regions(value, level):
    assert level_name(value) == level


def test_nan_is_refused():
    with pytest.raises(ValueError, match='NaN'):
        level_name(math.nan)


def test_edges_for_other_level_counts():
    assert level_edges(4) == (-0.5, 0.0, 0.5)
    assert level_edges(2) == (0.0,)
    assert level_edges(1) == ()
    assert [level_index(v, level_edges(2)) for v in (-1.0, -1e-9, 0.0, 1.0)] == [0, 0, 1, 1]


def test_default_layout_has_256_boxes_row_major():
    layout = MatrixLayout(DRIVES, behaviours=BEHAVIOURS)
    assert layout.n_boxes == 256
    values = {'fatigue': 0.6, 'hunger': -0.9, 'homesickness': -0.2, 'curiosity': 0.1, 'fear': 0.3}
    box = layout.box_of(values)
    assert box == 3 * 64 + 0 * 16 + 1 * 4 + 2
    assert layout.box_levels(box) == ('vH', 'vL', 'L', 'H')
    assert layout.box_label(box) == 'fatigue=vH,hunger=vL,homesickness=L,curiosity=H'
    assert layout.box_index(('vH', 'vL', 'L', 'H')) == box
    assert [layout.box_index(levels) for levels in layout.all_box_levels()] == list(range(256))


def test_one_axis_hunger_matrix():
    layout = MatrixLayout(('hunger',), behaviours=BEHAVIOURS)
    assert layout.n_boxes == 4
    assert [layout.box_of({'hunger': v}) for v in (-0.6, -0.5, 0.0, 0.5)] == [0, 1, 2, 3]
    assert layout.box_label(0) == 'hunger=vL'


def test_bad_inputs_and_layouts():
    layout = MatrixLayout(('hunger',), behaviours=BEHAVIOURS)
    with pytest.raises(ValueError, match="'hunger' missing"):
        layout.box_of({'fatigue': 0.0})
    with pytest.raises(ValueError, match="'hunger' is inf"):
        layout.box_of({'hunger': math.inf})
    with pytest.raises(ValueError, match='not an internal value'):
        MatrixLayout(('hungry',), behaviours=BEHAVIOURS)
    with pytest.raises(ValueError, match='not a behaviour id'):
        MatrixLayout(('hunger',), behaviours=('dance',))
    with pytest.raises(ValueError, match='repeat'):
        MatrixLayout(('hunger', 'hunger'), behaviours=BEHAVIOURS)


def test_hysteresis_keeps_the_previous_level_near_the_boundary():
    layout = MatrixLayout(('fatigue', 'hunger'), behaviours=BEHAVIOURS)
    h_box = layout.box_index(('H', 'vL'))
    near_below = {'fatigue': -0.04, 'hunger': -0.9}
    assert layout.box_of(near_below) == layout.box_index(('L', 'vL'))  # plain partition
    assert layout.box_of(near_below, previous=h_box, hysteresis=0.05) == h_box      # kept
    assert layout.box_of({'fatigue': -0.051, 'hunger': -0.9}, previous=h_box, hysteresis=0.05) == \
        layout.box_index(('L', 'vL'))  # far enough: changes
    assert layout.box_of({'fatigue': 0.549, 'hunger': -0.9}, previous=h_box,
                         hysteresis=0.05) == h_box
    assert layout.box_of({'fatigue': 0.55, 'hunger': -0.9}, previous=h_box, hysteresis=0.05) == \
        layout.box_index(('vH', 'vL'))
    # each axis on its own: hunger moves on while fatigue is held
    assert layout.box_of({'fatigue': -0.04, 'hunger': -0.2}, previous=h_box, hysteresis=0.05) == \
        layout.box_index(('H', 'L'))
    # a jump of several levels is never held back
    assert layout.box_of({'fatigue': -0.9, 'hunger': -0.9}, previous=h_box, hysteresis=0.05) == \
        layout.box_index(('vL', 'vL'))
    # the end levels extend to infinity
    vh_box = layout.box_index(('vH', 'vH'))
    assert layout.box_of({'fatigue': 5.0, 'hunger': 5.0}, previous=vh_box,
                         hysteresis=0.05) == vh_box

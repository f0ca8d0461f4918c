"""Selector.reload: a matrix file loaded while running replaces or keeps the learnt (no DDS)."""
import numpy as np
import pytest

from emobot_selector.matrix import FIG10_FILE, PriorityMatrix
from emobot_selector.selector import Selector, SelectorConfig

CALM = {'fatigue': -0.8, 'hunger': -0.8, 'homesickness': -0.8, 'curiosity': -0.8}
CALM_BOX = 'fatigue=vL,hunger=vL,homesickness=vL,curiosity=vL'


def assignment(path, layout, behaviour, axes=None):
    """A CSV giving `behaviour` to each box of `layout` (header: `axes`, default the layout's)."""
    lines = [','.join(list(axes or layout.axes) + ['behaviour'])]
    lines += [','.join(list(levels) + [behaviour]) for levels in layout.all_box_levels()]
    path.write_text('\n'.join(lines) + '\n')
    return str(path)


def punished():
    """A Fig. 10 selector whose calm box learnt: braitenberg_3b punished there (−2 per press)."""
    sel = Selector(SelectorConfig(credit_delay=0.0, weights={'human': 1.0, 'events': 0.0}), seed=0)
    assert sel.step(0.0, CALM) == 'braitenberg_3b'
    sel.reward(0.0, -1.0)
    sel.step(0.05, CALM)
    box = sel.layout.box_index(('vL',) * 4)
    assert sel.layout.box_label(box) == CALM_BOX
    assert list(sel.learned_boxes()) == [box]
    return sel, box


def test_replace_takes_the_files_priorities_everywhere(tmp_path):
    sel, box = punished()
    path = assignment(tmp_path / 'escape.csv', sel.layout, 'escape')
    done = sel.reload(path, 'replace')
    assert done == f'all 256 boxes replaced from {path}'
    expected = PriorityMatrix.from_assignment(sel.layout, path).priorities
    assert np.array_equal(sel.matrix(), expected)
    assert sel.learned_boxes().size == 0 and sel.config.matrix_file == path
    sel.step(1.0, CALM)
    assert sel.decision.behaviour == 'escape'  # the next decision uses the new priorities


def test_keep_keeps_the_learnt_boxes_and_takes_the_file_for_the_others(tmp_path):
    sel, box = punished()
    learnt = sel.matrix()[box].copy()
    path = assignment(tmp_path / 'escape.csv', sel.layout, 'escape')
    assert sel.reload(path, 'keep') == f'1 learned boxes kept, 255 taken from {path}'
    expected = PriorityMatrix.from_assignment(sel.layout, path).priorities
    after = sel.matrix()
    assert np.array_equal(after[box], learnt)
    others = np.arange(sel.layout.n_boxes) != box
    assert np.array_equal(after[others], expected[others])
    assert list(sel.learned_boxes()) == [box]  # still differs from the file: still learnt


def test_a_priority_json_is_loaded_without_its_learner_state(tmp_path):
    other, _ = punished()
    for k in range(1, 40):                                      # a second selector, further on
        other.reward(k * 0.05, +1.0)
        other.step(k * 0.05 + 0.05, CALM)
    other.save(str(tmp_path / 'other.json'))
    sel = Selector(SelectorConfig(), seed=0)
    sel.step(0.0, CALM)
    sel.reload(str(tmp_path / 'other.json'), 'replace')
    assert np.array_equal(sel.matrix(), other.matrix())
    # the file's decision and counters are not taken
    assert sel.decision.stamp == 0.0 and sel.updates == 0


def test_reset_goes_back_to_the_file_loaded_last(tmp_path):
    sel, box = punished()
    path = assignment(tmp_path / 'escape.csv', sel.layout, 'escape')
    expected = PriorityMatrix.from_assignment(sel.layout, path).priorities
    sel.reload(path, 'keep')
    (tmp_path / 'escape.csv').unlink()  # read once: reset does not need it again
    sel.reset()
    assert np.array_equal(sel.matrix(), expected) and sel.learned_boxes().size == 0


@pytest.mark.parametrize('mode', ['replace', 'keep'])
def test_a_file_that_does_not_fit_is_refused_and_nothing_changes(tmp_path, mode):
    sel, box = punished()
    before = sel.matrix()
    three = tmp_path / 'three_axes.csv'
    three.write_text('fatigue,hunger,homesickness,behaviour\nvL,vL,vL,escape\n')
    cases = {
        str(three): 'axes',
        assignment(tmp_path / 'unknown.csv', sel.layout, 'forward'): "assigns 'forward'",
        str(tmp_path / 'missing.csv'): 'cannot read',
    }
    broken = tmp_path / 'broken.json'
    broken.write_text('{"format": "emobot_selector.priorities", ')
    cases[str(broken)] = 'not valid JSON'
    narrow = Selector(SelectorConfig(behaviours=('escape', 'sit_and_rest'), init='random'), seed=0)
    narrow.save(str(tmp_path / 'narrow.json'))
    cases[str(tmp_path / 'narrow.json')] = 'does not match the configured matrix'
    for path, reason in cases.items():
        with pytest.raises(ValueError, match=reason):
            sel.reload(path, mode)
        assert np.array_equal(sel.matrix(), before) and sel.config.matrix_file == ''
        assert list(sel.learned_boxes()) == [box]
    with pytest.raises(ValueError, match='reload_mode'):
        sel.reload(FIG10_FILE, 'merge')


def test_an_empty_path_is_fig10_and_the_neural_policy_only_replaces(tmp_path):
    sel, box = punished()
    sel.reload('', 'replace')
    assert np.array_equal(sel.matrix(),
                          PriorityMatrix.from_assignment(sel.layout, FIG10_FILE).priorities)
    neural = Selector(SelectorConfig(policy='neural', hidden=4), seed=0)
    with pytest.raises(ValueError, match='neural policy can only replace'):
        neural.reload('', 'keep')
    trained = Selector(SelectorConfig(policy='neural', hidden=4), seed=7)
    trained.save(str(tmp_path / 'net.json'))
    neural.reload(str(tmp_path / 'net.json'), 'replace')
    assert np.allclose(neural.matrix(), trained.matrix())

"""Matrix files: round trip, atomic writes, mismatching or malformed files refused precisely."""
import json
import os

import numpy as np
import pytest

from emobot_common import files
from emobot_common.contract import DRIVES

from emobot_selector import matrix_dump
from emobot_selector.layout import MatrixLayout
from emobot_selector.matrix import DEFAULT_LAYOUT, FIG10_FILE, PriorityMatrix
from emobot_selector.persistence import StateFileError

HUNGER = MatrixLayout(('hunger',), behaviours=('braitenberg_3b', 'wall_follow_right'))


def saved(tmp_path, layout=HUNGER, priorities=None, name='m.json'):
    path = str(tmp_path / name)
    values = priorities if priorities is not None else np.arange(
        layout.n_boxes * len(layout.behaviours), dtype=float).reshape(layout.n_boxes, -1)
    PriorityMatrix(layout, values).save(path, {'stamp': 1.5})
    return path


def edit(path, change):
    with open(path) as src:
        content = json.load(src)
    change(content)
    with open(path, 'w') as out:
        json.dump(content, out)


def test_round_trip(tmp_path):
    path = saved(tmp_path)
    matrix, learner = PriorityMatrix.load(path, HUNGER)
    assert matrix.priorities.tolist() == [[0, 1], [2, 3], [4, 5], [6, 7]]
    assert learner == {'stamp': 1.5}
    content = json.load(open(path))
    assert (content['axes'], content['levels'], content['behaviours']) == \
        (['hunger'], ['vL', 'L', 'H', 'vH'], ['braitenberg_3b', 'wall_follow_right'])


def test_mismatch_says_what_differs(tmp_path):
    path = saved(tmp_path)
    other = MatrixLayout(('fatigue',), behaviours=('braitenberg_3b', 'escape'))
    with pytest.raises(StateFileError) as err:
        PriorityMatrix.load(path, other)
    text = str(err.value)
    assert path in text
    assert "axes: configured ['fatigue'], file has ['hunger']" in text
    assert ("behaviours: configured ['braitenberg_3b', 'escape'], "
            "file has ['braitenberg_3b', 'wall_follow_right']") in text
    assert 'levels' not in text


@pytest.mark.parametrize('change, message', [
    (lambda c: c['behaviours'].__setitem__(1, 'moonwalk'),
     "behaviour 'moonwalk' is not a behaviour id"),
    (lambda c: c['priorities'].pop(), "'priorities' has 3 rows, expected 4"),
    (lambda c: c['priorities'][2].append(1.0),
     r'priorities row 2 \(hunger=H\) has 3 entries, expected 2'),
    (lambda c: c['priorities'][3].__setitem__(0, 'high'),
     r"row 3 \(hunger=vH\) entry 0 is 'high'"),
    (lambda c: c['priorities'][0].__setitem__(1, None), r'row 0 \(hunger=vL\) entry 1 is None'),
    (lambda c: c.__setitem__('format', 'something else'), 'field "format" is \'something else\''),
    (lambda c: c.pop('axes'), "field 'axes' missing"),
])
def test_malformed_priority_file_names_the_entry(tmp_path, change, message):
    path = saved(tmp_path)
    edit(path, change)
    with pytest.raises(StateFileError, match=message):
        PriorityMatrix.load(path, HUNGER)


def test_non_finite_priority_is_refused(tmp_path):
    path = saved(tmp_path)
    text = open(path).read().replace('[6.0,7.0]', '[NaN,7.0]')
    open(path, 'w').write(text)
    with pytest.raises(StateFileError, match=r'row 3 \(hunger=vH\) entry 0 is nan'):
        PriorityMatrix.load(path, HUNGER)


def test_a_priority_beyond_float32_is_refused(tmp_path):
    """selector/matrix is float32: 1e308 was accepted and then published as an infinity."""
    path = saved(tmp_path)
    text = open(path).read().replace('[6.0,7.0]', '[1e308,7.0]')
    open(path, 'w').write(text)
    with pytest.raises(StateFileError,
                       match=r'row 3 \(hunger=vH\) entry 0 is 1e\+308, out of range'):
        PriorityMatrix.load(path, HUNGER)


def test_not_json_and_missing_file(tmp_path):
    path = tmp_path / 'broken.json'
    path.write_text('{"format": "emobot_selector.priorities", "axes": [')
    with pytest.raises(StateFileError, match='broken.json: not valid JSON'):
        PriorityMatrix.load(str(path))
    with pytest.raises(StateFileError, match='nothing.json: cannot read'):
        PriorityMatrix.load(str(tmp_path / 'nothing.json'))


def test_a_failed_write_keeps_the_old_file(tmp_path, monkeypatch):
    path = saved(tmp_path)
    before = open(path).read()

    def crash(*args, **kwargs):
        raise OSError('disk full')
    monkeypatch.setattr(files.os, 'fsync', crash)
    with pytest.raises(OSError, match='disk full'):
        PriorityMatrix(HUNGER, np.zeros((4, 2))).save(path)
    assert open(path).read() == before
    assert os.listdir(tmp_path) == ['m.json']


def test_nan_is_never_written(tmp_path):
    with pytest.raises(ValueError):
        PriorityMatrix(HUNGER, np.full((4, 2), np.nan)).save(str(tmp_path / 'x.json'))
    assert os.listdir(tmp_path) == []


# --- assignment CSV files (the matrix_dump form) -------------------------------------------------
def write_csv(tmp_path, lines, name='a.csv'):
    path = tmp_path / name
    path.write_text('\n'.join(lines) + '\n')
    return str(path)


def test_assignment_csv_with_ids_and_labels(tmp_path):
    path = write_csv(tmp_path,
                     ['hunger,behaviour', 'vL,Brb', 'L,wall_follow_right', 'H,WR', 'vH,WR'])
    matrix = PriorityMatrix.from_assignment(HUNGER, path, assigned=5.0, unassigned=1.0)
    assert matrix.winners() == ['braitenberg_3b', 'wall_follow_right', 'wall_follow_right',
                                'wall_follow_right']
    assert matrix.priorities.tolist() == [[5, 1], [1, 5], [1, 5], [1, 5]]


@pytest.mark.parametrize('lines, message', [
    (['hunger,behaviour', 'vL,Brb', 'L,dance', 'H,WR', 'vH,WR'],
     "line 3: unknown behaviour 'dance'"),
    (['hunger,behaviour', 'vL,Brb', 'L,escape', 'H,WR', 'vH,WR'],
     "box L assigns 'escape', which is not one of the configured behaviours"),
    (['hunger,behaviour', 'vL,Brb', 'X,WR', 'H,WR', 'vH,WR'], "line 3: hunger level 'X'"),
    (['hunger,behaviour', 'vL,Brb', 'vL,WR', 'H,WR', 'vH,WR'], 'line 3: box vL given twice'),
    (['hunger,behaviour', 'vL,Brb', 'L,WR,WR', 'H,WR', 'vH,WR'], 'line 3: 3 fields, expected 2'),
    (['hunger,behaviour', 'vL,Brb', 'H,WR', 'vH,WR'], r"1 boxes missing, e.g. \['L'\]"),
    (['hunger,action', 'vL,Brb'], 'header must be the axes then "behaviour"'),
    (['fatigue,behaviour', 'vL,Brb', 'L,WR', 'H,WR', 'vH,WR'], r"axes \['fatigue'\] differ"),
])
def test_bad_assignment_names_the_entry(tmp_path, lines, message):
    path = write_csv(tmp_path, lines)
    with pytest.raises(StateFileError, match=message):
        PriorityMatrix.from_assignment(HUNGER, path)


# --- matrix_dump of other files ----------------------------------------------------------------
def test_dump_of_a_learned_matrix_prints_winners(tmp_path, capsys):
    priorities = np.zeros((4, 2))
    priorities[:, 1] = 1.0
    priorities[0] = [3.0, 2.0]
    path = saved(tmp_path, priorities=priorities)
    assert matrix_dump.main(['--matrix', path]) == 0
    assert capsys.readouterr().out.splitlines() == [
        'hunger,behaviour', 'vL,braitenberg_3b', 'L,wall_follow_right', 'H,wall_follow_right',
        'vH,wall_follow_right']


def test_dump_round_trips_through_its_own_output(tmp_path, capsys):
    assert matrix_dump.main([]) == 0
    first = capsys.readouterr().out
    path = tmp_path / 'dump.csv'
    path.write_text(first)
    assert matrix_dump.main(['--matrix', str(path)]) == 0
    assert capsys.readouterr().out == first
    again = PriorityMatrix.from_assignment(DEFAULT_LAYOUT, str(path))
    assert again.winners() == PriorityMatrix.from_assignment(DEFAULT_LAYOUT, FIG10_FILE).winners()


def test_dump_of_a_bad_file_is_one_line_and_exit_1(tmp_path, capsys):
    path = write_csv(tmp_path, ['hunger,behaviour', 'vL,Brb', 'L,dance'])
    assert matrix_dump.main(['--matrix', path]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "line 3: unknown behaviour 'dance'" in err[0]


def test_default_layout_is_the_four_drives_and_ten_behaviours():
    assert DEFAULT_LAYOUT.axes == DRIVES
    assert len(DEFAULT_LAYOUT.behaviours) == 10
    assert DEFAULT_LAYOUT.n_boxes * len(DEFAULT_LAYOUT.behaviours) == 2560    # paper: "256 x 10"


def test_dump_of_a_saved_network_prints_the_winner_at_each_box_centre(tmp_path, capsys):
    from emobot_selector.neural import NeuralPolicy
    layout = MatrixLayout(('hunger', 'fatigue'),
                          behaviours=('braitenberg_3b', 'wall_follow_right'))
    net = NeuralPolicy(layout, 3, 0.05, 1.0, 1.0, np.random.default_rng(5))
    path = str(tmp_path / 'net.json')
    net.save(path)
    assert matrix_dump.main(['--matrix', path]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == 'hunger,fatigue,behaviour'
    assert lines[1:] == [f'{h},{f},{w}'
                         for (h, f), w in zip(layout.all_box_levels(), net.winners())]
    assert len(lines) == 17

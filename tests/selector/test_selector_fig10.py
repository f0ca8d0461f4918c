"""matrix_dump of the default matrix reproduces every box of Fig. 10 (issue 7, Acceptance).

The expected table below is a second, independent transcription of Fig. 10 of
../shared/paper/emobot-goerke-2006.txt, in the paper's own grid layout (rows
Fatigue × Hunger, column groups Homesickness, within a group Curiosity vL L H vH;
paper-readings §3), with its own label map. The package's data file is a long
list of boxes read by a CSV reader; this grid is split on '|' and blanks.
"""
import csv
import io
import os
import subprocess

import pytest

from emobot_selector import matrix_dump

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

#      Fa  Hu  | Ho=vL           | Ho=L             | Ho=H             | Ho=vH
GRID = """
       vL  vL  | Brb Brb WR  WR  | Brb Brb WR  WR   | WL  WL  WR  WR   | WL  WL  WL  WR
       vL  L   | Brb Brb WR  WR  | Brb Brb WR  WR   | Rnd Rnd WR  WR   | WL  WL  WL  WR
       vL  H   | Esc Esc WR  WR  | Rnd Rnd WR  WR   | Rnd Rnd WR  WR   | WL  WL  WL  WR
       vL  vH  | Esc Esc Esc WR  | Esc Esc Esc WR   | Esc Esc Esc WR   | WL  WL  WL  WR
       L   vL  | Brb Brb WR  WR  | Brb Brb WR  WR   | WL  WL  WR  WR   | WL  WL  WL  WR
       L   L   | Brb Brb WR  WR  | Brb Brb WR  WR   | Rnd Rnd WR  WR   | WL  WL  WL  WR
       L   H   | Esc Esc WR  WR  | Rnd Rnd WR  WR   | Rnd Rnd WR  WR   | WL  WL  WL  WR
       L   vH  | Esc Esc Esc WR  | Esc Esc Esc WR   | Esc Esc Esc WR   | WL  WL  WL  WR
       H   vL  | R   R   WR  WR  | R   R   Pos WR   | R   R   Pos WR   | WL  WL  WL  WR
       H   L   | R   R   WR  WR  | R   R   Pos WR   | R   R   Pos WR   | WL  WL  WL  WR
       H   H   | R   R   Pos WR  | R   R   Pos WR   | R   R   Pos WR   | WL  WL  WL  WR
       H   vH  | Esc Esc Esc WR  | Esc Esc Esc WR   | Esc Esc Esc WR   | WL  WL  WL  WR
       vH  vL  | R   R   R   WR  | R   R   R   WR   | R   R   R   WR   | R   R   R   WR
       vH  L   | R   R   R   WR  | R   R   R   WR   | R   R   R   WR   | R   R   R   WR
       vH  H   | R   R   R   WR  | R   R   R   WR   | R   R   R   WR   | R   R   R   WR
       vH  vH  | R   R   R   WR  | R   R   R   WR   | R   R   R   WR   | R   R   R   WR
"""
NAMES = {'Brb': 'braitenberg_3b', 'WL': 'wall_follow_left', 'WR': 'wall_follow_right',
         'Pos': 'position_at_object', 'Esc': 'escape', 'Rnd': 'random_move', 'R': 'sit_and_rest'}
CURIOSITY = ['vL', 'L', 'H', 'vH']
HOMESICKNESS = ['vL', 'L', 'H', 'vH']


def expected_boxes():
    boxes = {}
    for line in GRID.strip().splitlines():
        head, *groups = line.split('|')
        fatigue, hunger = head.split()
        assert len(groups) == 4
        for homesickness, group in zip(HOMESICKNESS, groups):
            labels = group.split()
            assert len(labels) == 4
            for curiosity, label in zip(CURIOSITY, labels):
                boxes[(fatigue, hunger, homesickness, curiosity)] = NAMES[label]
    assert len(boxes) == 256
    return boxes


def parse_dump(text):
    rows = list(csv.reader(io.StringIO(text)))
    assert rows[0] == ['fatigue', 'hunger', 'homesickness', 'curiosity', 'behaviour']
    boxes = {}
    for row in rows[1:]:
        key = tuple(row[:4])
        assert key not in boxes, f'box {key} printed twice'
        boxes[key] = row[4]
    return boxes


def test_default_dump_is_fig10(capsys):
    assert matrix_dump.main([]) == 0
    got = parse_dump(capsys.readouterr().out)
    expected = expected_boxes()
    assert set(got) == set(expected)
    wrong = {box: (got[box], expected[box]) for box in expected if got[box] != expected[box]}
    assert not wrong, f'{len(wrong)} boxes differ from Fig. 10, e.g. {list(wrong.items())[:3]}'


PAPER = os.path.join(ROOT, '..', 'shared', 'paper', 'emobot-goerke-2006.txt')


@pytest.mark.skipif(not os.path.exists(PAPER),
                    reason='the paper (../shared/paper beside the checkout) is not here')
def test_grid_transcription_matches_paper_text():
    """The test's grid is checked against the paper text: a typo in either transcription shows."""
    with open(PAPER) as src:
        text = src.read()
    paper_rows = [line.split() for line in text.splitlines()
                  if line.split()[-1:] in (['WR'],) and len(line.split()) in (17, 18)]
    assert len(paper_rows) == 16
    grid_rows = [line.split('|') for line in GRID.strip().splitlines()]
    for paper, grid in zip(paper_rows, grid_rows):
        assert paper[-16:] == ' '.join(grid[1:]).split()


@pytest.mark.skipif(not os.path.exists(os.path.join(ROOT, 'install', 'emobot_selector')),
                    reason='workspace not built')
def test_installed_executable_prints_the_same(capsys):
    exe = os.path.join(ROOT, 'install', 'emobot_selector', 'lib', 'emobot_selector', 'matrix_dump')
    out = subprocess.run([exe], capture_output=True, text=True, timeout=60, check=True).stdout
    assert parse_dump(out) == expected_boxes()

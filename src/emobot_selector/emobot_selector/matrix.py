"""The learnable action-selection matrix: one priority per (box, behaviour) (paper §5.4-5.6).

Two file forms:

- an *assignment* (CSV, the form of Fig. 10 and of `matrix_dump`): one line per box,
  its level on every axis and one behaviour, written as a canonical id or as a
  Fig. 10 label (Brb, WL, ...). It becomes priorities by giving the assigned
  behaviour `assigned` and every other one `unassigned`, so that winner-takes-all
  reproduces the table and the exploration rule still tries the others.
- a *priority file* (JSON, what learning saves): the layout (axes, levels,
  behaviours) and the whole priority array, plus the learner's own state.
"""
import csv
import os

import numpy as np

from emobot_common.contract import CANONICAL_BEHAVIOURS, DRIVES, LEVELS, MID_LEVEL_1, MID_LEVEL_2
from emobot_common.files import write_json_atomic

from emobot_selector.layout import MatrixLayout
from emobot_selector.persistence import (
    StateFileError,
    finite_rows,
    layout_of,
    learner_of,
    read_json,
)

FIG10_LABELS = {
    'Brb': 'braitenberg_3b',
    'WL': 'wall_follow_left',
    'WR': 'wall_follow_right',
    'Pos': 'position_at_object',
    'Esc': 'escape',
    'Rnd': 'random_move',
    'R': 'sit_and_rest',      # paper-readings §3: R fills the high-Fatigue rows, so it rests
}
"""The labels of Fig. 10 → canonical behaviour ids (paper-readings §3)."""

FIG10_FILE = os.path.join(os.path.dirname(__file__), 'data', 'fig10.csv')

DEFAULT_BEHAVIOURS = MID_LEVEL_1 + MID_LEVEL_2 + ('sit_and_rest',)
"""The ten primitives of Fig. 10's caption: the seven the table uses plus Sea, Rou and Or."""

DEFAULT_LAYOUT = MatrixLayout(DRIVES, LEVELS, DEFAULT_BEHAVIOURS)

PRIORITY_FORMAT = 'emobot_selector.priorities'


def behaviour_id(entry: str) -> str:
    """A canonical id or a Fig. 10 label → the canonical id; ValueError for anything else."""
    if entry in CANONICAL_BEHAVIOURS:
        return entry
    if entry in FIG10_LABELS:
        return FIG10_LABELS[entry]
    raise ValueError(f'unknown behaviour {entry!r} (neither a canonical id nor a Fig. 10 label '
                     f'{sorted(FIG10_LABELS)})')


def read_assignment(path: str):
    """Read an assignment CSV; return (axes, {level names: canonical id}).

    Lines starting with '#' are comments. The header is the axes followed by a
    last column 'behaviour' (or 'label', as in the Fig. 10 data file).
    """
    try:
        with open(path, newline='') as src:
            lines = [(n, line) for n, line in enumerate(src, start=1)
                     if line.strip() and not line.startswith('#')]
    except OSError as exc:
        raise StateFileError(f'{path}: cannot read: {exc.strerror}') from None
    if not lines:
        raise StateFileError(f'{path}: empty, expected a header line')
    rows = list(csv.reader(line for _, line in lines))
    header = [cell.strip() for cell in rows[0]]
    if len(header) < 2 or header[-1] not in ('behaviour', 'label'):
        raise StateFileError(
            f'{path}: line {lines[0][0]}: header must be the axes then "behaviour", got {header}')
    axes = tuple(header[:-1])
    table = {}
    for (number, _), row in zip(lines[1:], rows[1:]):
        cells = [cell.strip() for cell in row]
        if len(cells) != len(header):
            raise StateFileError(
                f'{path}: line {number}: {len(cells)} fields, expected {len(header)}')
        levels = tuple(cells[:-1])
        for axis, level in zip(axes, levels):
            if level not in LEVELS:
                raise StateFileError(
                    f'{path}: line {number}: {axis} level {level!r} is not one of {list(LEVELS)}')
        if levels in table:
            raise StateFileError(f'{path}: line {number}: box {",".join(levels)} given twice')
        try:
            table[levels] = behaviour_id(cells[-1])
        except ValueError as exc:
            raise StateFileError(f'{path}: line {number}: {exc}') from None
    return axes, table


class PriorityMatrix:
    """priorities[box, behaviour] over a MatrixLayout."""

    def __init__(self, layout: MatrixLayout, priorities):
        self.layout = layout
        self.priorities = np.array(priorities, dtype=float)
        if self.priorities.shape != (layout.n_boxes, len(layout.behaviours)):
            raise ValueError(f'priorities of shape {self.priorities.shape}, layout needs '
                             f'{(layout.n_boxes, len(layout.behaviours))}')

    # --- construction ----------------------------------------------------------------
    @classmethod
    def from_assignment(cls, layout: MatrixLayout, path: str = FIG10_FILE,
                        assigned: float = 100.0, unassigned: float = 10.0) -> 'PriorityMatrix':
        axes, table = read_assignment(path)
        if axes != layout.axes:
            raise StateFileError(
                f'{path}: axes {list(axes)} differ from the configured axes {list(layout.axes)}')
        priorities = np.full((layout.n_boxes, len(layout.behaviours)), float(unassigned))
        missing = []
        for box, levels in enumerate(layout.all_box_levels()):
            if levels not in table:
                missing.append(','.join(levels))
                continue
            behaviour = table[levels]
            if behaviour not in layout.behaviours:
                raise StateFileError(
                    f'{path}: box {",".join(levels)} assigns {behaviour!r}, which is not one of '
                    f'the configured behaviours {list(layout.behaviours)}')
            priorities[box, layout.behaviours.index(behaviour)] = assigned
        if missing:
            raise StateFileError(f'{path}: {len(missing)} boxes missing, e.g. {missing[:3]}')
        return cls(layout, priorities)

    @classmethod
    def uniform_random(cls, layout: MatrixLayout, low: float, high: float,
                       rng) -> 'PriorityMatrix':
        """Fig. 11's start: every priority uniformly at random in [low, high]
        (paper-readings §4)."""
        return cls(layout, rng.uniform(low, high, size=(layout.n_boxes, len(layout.behaviours))))

    # --- queries ---------------------------------------------------------------------
    def row(self, box: int) -> np.ndarray:
        return self.priorities[box]

    def winners(self) -> list:
        """The winner-takes-all behaviour of every box (first of equals wins)."""
        return [self.layout.behaviours[i] for i in np.argmax(self.priorities, axis=1)]

    def adjust(self, box: int, behaviour: int, delta: float, low: float, high: float, kernel=None):
        """Add delta to one priority, or with a spread `kernel` (MatrixLayout.spread_kernel)
        delta·kernel[box] to the behaviour's priority in every box; clamped to [low, high]."""
        if kernel is None:
            self.priorities[box, behaviour] = min(
                high, max(low, self.priorities[box, behaviour] + delta))
        else:
            column = self.priorities[:, behaviour] + delta * kernel[box]
            self.priorities[:, behaviour] = np.clip(column, low, high)

    # --- files -----------------------------------------------------------------------
    def to_json(self, learner: dict = None) -> dict:
        out = {'format': PRIORITY_FORMAT, 'version': 1, 'axes': list(self.layout.axes),
               'levels': list(self.layout.levels), 'behaviours': list(self.layout.behaviours),
               'priorities': self.priorities.tolist(), 'learner': learner or {}}
        partition = self.layout.partition_state()
        if partition is not None:
            out['partition'] = partition  # an adaptive partition (som.SomLayout): its prototypes
        return out

    def save(self, path: str, learner: dict = None):
        write_json_atomic(path, self.to_json(learner), separators=(',', ':'))

    @classmethod
    def load(cls, path: str, layout: MatrixLayout = None):
        """Load a priority file; with `layout`, refuse one that does not match it (axes, levels,
        behaviours and partition); a SOM `layout` takes the file's prototypes.

        Returns (matrix, learner state dict).
        """
        content = read_json(path, PRIORITY_FORMAT)
        found = layout_of(content, path, MatrixLayout)
        state = content.get('partition')
        if layout is None:
            if state is not None:
                raise StateFileError(
                    f'{path}: a matrix over an adaptive partition (field "partition") has no '
                    'tiling boxes; load it with the partition it was saved with')
            layout = found
        differences = layout.differences(found)
        if differences:
            raise StateFileError(f'{path}: does not match the configured matrix: '
                                 + '; '.join(differences))
        parsed = layout.read_partition(state, path)
        rows = finite_rows(content.get('priorities'), layout.n_boxes, len(layout.behaviours), path,
                           'priorities',
                           layout.box_label if state is None else (lambda u: f'unit {u}'))
        layout.apply_partition(parsed)
        return cls(layout, rows), learner_of(content, path)

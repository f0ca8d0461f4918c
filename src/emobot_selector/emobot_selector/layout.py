"""The boxes of an action-selection matrix: which axes, which levels, which behaviours.

A box is one cell of the quantised state space (paper §5.4): one level per axis.
Boxes are numbered row-major over the axes in their configured order, the first
axis outermost, which is also the order of the rows of `selector/matrix`
(docs/selector.md). The default is the four drives at four levels, 256 boxes;
`MatrixLayout(('hunger',), ...)` is the one-axis matrix of the Fig. 11 experiment.
"""
from dataclasses import dataclass
import itertools
import math
from typing import Optional

import numpy as np

from emobot_common.contract import ALL_INTERNAL_VALUES, BEHAVIOURS, LEVELS

from emobot_selector.persistence import StateFileError
from emobot_selector.quantise import level_edges, level_index


@dataclass(frozen=True)
class MatrixLayout:
    axes: tuple
    levels: tuple = LEVELS
    behaviours: tuple = ()
    # class attributes, not fields: the fixed partition (som.SomLayout adapts)
    partition = 'tiling'
    adaptive = False

    def __post_init__(self):
        object.__setattr__(self, 'axes', tuple(self.axes))
        object.__setattr__(self, 'levels', tuple(self.levels))
        object.__setattr__(self, 'behaviours', tuple(self.behaviours))
        if not self.axes:
            raise ValueError('a matrix needs at least one axis')
        for name in self.axes:
            if name not in ALL_INTERNAL_VALUES:
                raise ValueError(
                    f'axis {name!r} is not an internal value (one of {list(ALL_INTERNAL_VALUES)})')
        if len(set(self.axes)) != len(self.axes):
            raise ValueError(f'axes repeat a value: {list(self.axes)}')
        if len(set(self.levels)) != len(self.levels) or not self.levels:
            raise ValueError(f'levels must be distinct and non-empty: {list(self.levels)}')
        if not self.behaviours:
            raise ValueError('a matrix needs at least one behaviour')
        for name in self.behaviours:
            if name not in BEHAVIOURS:
                raise ValueError(
                    f'behaviour {name!r} is not a behaviour id (one of {list(BEHAVIOURS)})')
        if len(set(self.behaviours)) != len(self.behaviours):
            raise ValueError(f'behaviours repeat an id: {list(self.behaviours)}')
        object.__setattr__(self, '_edges', level_edges(len(self.levels)))

    @property
    def n_boxes(self) -> int:
        return len(self.levels) ** len(self.axes)

    def box_of(self, values: dict, previous: Optional[int] = None, hysteresis: float = 0.0) -> int:
        """The box of a state; `values` maps internal-value names to floats (extra keys ignored).

        With a `previous` box and hysteresis h > 0 an axis keeps its previous level
        until the value is more than h beyond that level's region: a drive that
        hovers on a boundary (Fatigue at 0 under Fig. 10: rest below, move above)
        then switches once per excursion instead of on every tick. h = 0 is the
        paper's plain partition.
        """
        kept = self._digits(previous) if previous is not None and hysteresis > 0.0 else None
        box = 0
        for i, name in enumerate(self.axes):
            try:
                value = float(values[name])
            except KeyError:
                raise ValueError(f'internal value {name!r} missing from the input') from None
            if not math.isfinite(value):
                raise ValueError(f'internal value {name!r} is {value}')
            level = level_index(value, self._edges)
            if kept is not None and level != kept[i] and self._near(value, kept[i], hysteresis):
                level = kept[i]
            box = box * len(self.levels) + level
        return box

    def _near(self, value: float, level: int, margin: float) -> bool:
        low = self._edges[level - 1] if level > 0 else -math.inf
        high = self._edges[level] if level < len(self._edges) else math.inf
        return low - margin <= value < high + margin

    def _digits(self, box: int) -> list:
        if not 0 <= box < self.n_boxes:
            raise ValueError(f'box {box} outside 0..{self.n_boxes - 1}')
        digits = []
        for _ in self.axes:
            box, digit = divmod(box, len(self.levels))
            digits.append(digit)
        return digits[::-1]

    def spread_kernel(self, sigma: float) -> np.ndarray:
        """kernel[b, c] = exp(−d²/2σ²), d the Euclidean distance of boxes b and c in level steps.

        Row b says how much of a reinforcement credited to box b reaches every box
        (credit spread, docs/selector.md); σ = 0 is the identity: the box alone.
        """
        if not (math.isfinite(sigma) and sigma >= 0.0):
            raise ValueError(f'spread sigma must be a finite number >= 0, got {sigma}')
        digits = np.array([self._digits(box) for box in range(self.n_boxes)], dtype=float)
        if sigma == 0.0:
            return np.eye(self.n_boxes)
        squared = ((digits[:, None, :] - digits[None, :, :]) ** 2).sum(axis=2)
        return np.exp(-squared / (2.0 * sigma * sigma))

    def box_index(self, level_names) -> int:
        """The box of one level name per axis, e.g. ('H', 'vL', 'L', 'H')."""
        if len(level_names) != len(self.axes):
            raise ValueError(f'{len(level_names)} levels for {len(self.axes)} axes')
        box = 0
        for name in level_names:
            if name not in self.levels:
                raise ValueError(f'unknown level {name!r} (one of {list(self.levels)})')
            box = box * len(self.levels) + self.levels.index(name)
        return box

    def box_levels(self, box: int) -> tuple:
        """The level names of a box, one per axis (inverse of box_index)."""
        return tuple(self.levels[digit] for digit in self._digits(box))

    def box_label(self, box: int) -> str:
        """'fatigue=H,hunger=vL,homesickness=L,curiosity=H', as on `selector/box`."""
        return ','.join(f'{axis}={level}' for axis, level in zip(self.axes, self.box_levels(box)))

    def all_box_levels(self):
        """Every box's level names, in box order."""
        return itertools.product(self.levels, repeat=len(self.axes))

    def differences(self, other: 'MatrixLayout') -> list:
        """What differs between two layouts, one readable line each (empty when they match)."""
        out = []
        for field in ('axes', 'levels', 'behaviours'):
            mine, theirs = getattr(self, field), getattr(other, field)
            if mine != theirs:
                out.append(f'{field}: configured {list(mine)}, file has {list(theirs)}')
        return out

    # --- the partition in a saved file (the tiling has none; som.SomLayout has its prototypes) ---
    def partition_state(self):
        return None

    def read_partition(self, state, path: str):
        if state is not None:
            kind = state.get('kind') if isinstance(state, dict) else state
            raise StateFileError(
                f'{path}: the file is a matrix over a {kind!r} partition (field "partition"); the '
                'configured partition is the 4 x 4 x 4 x 4 tiling (partition: tiling)')
        return None

    def apply_partition(self, parsed):
        pass

"""An adaptive partition of the selector's state space: a self-organising feature map (paper §5.7).

Paper §5.7 proposes, "as an alternative to the fixed tiling of the state space
into unit size boxes", to learn the partitioning with a neural network, a SOM
among others. `SomLayout` is that partition, in place of MatrixLayout's
4 × 4 × 4 × 4 tiling: N prototype vectors w_u over the selector's axes, arranged
on a near-square 2-D map (64 units: 8 × 8). The box of a state x is the winning
unit, the prototype nearest to x (Euclidean); the priority matrix has one row per
unit. The map adapts online (Kohonen's rule) from the states visited:

    w_u ← w_u + η(k) · exp(−g(u, c)² / 2σ(k)²) · (x − w_u)

with c the winner of x, g the distance of two units on the map (grid steps), and
the rate η and the neighbourhood width σ falling exponentially from their start
to their end values over `decay` updates (then staying there):
η(k) = η₀ (η_end/η₀)^min(k/decay, 1), the same for σ. The prototypes start
uniformly at random over [−1, 1]^n, drawn from the seed, and stay inside the
convex hull of the start and the states seen (every update is a convex step).

Hysteresis, as the tiling's, scaled to the map: with a `previous` unit p and a
margin h > 0 the previous unit is kept until the state is beyond the boundary of p
and the winner w (the plane halfway between them) by more than 2h·|p − w|, i.e.
while d_p² − d_w² ≤ 4h·|p − w|². Over a regular grid of the tiling's spacing (0.5)
that is the tiling's rule, "kept until the value is more than h beyond it"; where
the map is denser the band is narrower in proportion, so a unit is as sticky
relative to its size wherever it lies (an absolute band wider than the spacing of
nearby units would keep a unit for good).

A SomLayout duck-types MatrixLayout where the selector uses it (axes, levels,
behaviours, n_boxes, box_of, box_label, box_levels, spread_kernel, differences,
the partition state of a saved file); unlike the tiling it changes as it learns.
"""
import math
from typing import Optional

import numpy as np

from emobot_common.contract import LEVELS

from emobot_selector.layout import MatrixLayout
from emobot_selector.persistence import StateFileError, finite_rows
from emobot_selector.quantise import level_edges, level_index

PARTITIONS = ('tiling', 'som')


def map_shape(units: int) -> tuple:
    """(rows, cols) of the most nearly square map of `units` units:
    64 → (8, 8), 32 → (4, 8), 7 → (1, 7)."""
    if units < 1:
        raise ValueError(f'a map needs at least one unit, got {units}')
    rows = max(r for r in range(1, math.isqrt(units) + 1) if units % r == 0)
    return rows, units // rows


def _abbreviations(axes) -> list:
    """Two letters per axis ('fa', 'hu', 'ho', 'cu'), or the whole names if two letters repeat."""
    short = [name[:2] for name in axes]
    return short if len(set(short)) == len(short) else list(axes)


class SomLayout:
    """A Kohonen map over `axes`: `units` prototypes, the box of a state its winning unit
    (module docstring)."""
    partition = 'som'
    adaptive = True

    def __init__(self, axes, behaviours, units: int = 64, seed: int = 0, rate: float = 0.2,
                 rate_end: float = 0.001, width: float = 4.0, width_end: float = 0.5,
                 decay: int = 36000, levels=LEVELS):
        # the checks of axes, levels and behaviours
        self.base = MatrixLayout(axes, levels, behaviours)
        self.axes, self.levels, self.behaviours = (self.base.axes, self.base.levels,
                                                   self.base.behaviours)
        for name, value in (('rate', rate), ('rate_end', rate_end), ('width', width),
                            ('width_end', width_end)):
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f'som {name} must be a finite number > 0, got {value}')
        if rate > 1.0 or rate_end > 1.0:
            raise ValueError(f'som rates must be at most 1, got {rate} and {rate_end}')
        if int(decay) < 1:
            raise ValueError(f'som decay must be at least 1 update, got {decay}')
        self.units, self.seed = int(units), int(seed)
        self.shape = map_shape(self.units)
        self.rate0, self.rate_end, self.width0, self.width_end = rate, rate_end, width, width_end
        self.decay = int(decay)
        cols = self.shape[1]
        grid = np.array([divmod(u, cols) for u in range(self.units)], dtype=float)
        self._grid_sq = ((grid[:, None, :] - grid[None, :, :]) ** 2).sum(axis=2)
        self._edges = level_edges(len(self.levels))
        self._short = _abbreviations(self.axes)
        self._final = None
        self.initialise()

    def initialise(self):
        """The prototypes of the start, uniform over [−1, 1]^n from the seed;
        the update count 0."""
        rng = np.random.default_rng([self.seed, 3])
        self.prototypes = rng.uniform(-1.0, 1.0, size=(self.units, len(self.axes)))
        self.updates = 0

    @property
    def n_boxes(self) -> int:
        return self.units

    # --- the box of a state ------------------------------------------------------------
    def vector(self, values: dict) -> np.ndarray:
        """The axes' values of a state as a vector; ValueError for a missing or non-finite one."""
        out = np.empty(len(self.axes))
        for i, name in enumerate(self.axes):
            try:
                out[i] = float(values[name])
            except KeyError:
                raise ValueError(f'internal value {name!r} missing from the input') from None
            if not math.isfinite(out[i]):
                raise ValueError(f'internal value {name!r} is {out[i]}')
        return out

    def box_of(self, values: dict, previous: Optional[int] = None, hysteresis: float = 0.0) -> int:
        """The winning unit of a state (the first of equals), or `previous` while the state is
        less than 2·hysteresis·|p − w| beyond their boundary (module docstring)."""
        diff = self.vector(values) - self.prototypes
        return self._box(np.einsum('ij,ij->i', diff, diff), previous, hysteresis)

    def visit(self, values: dict, previous: Optional[int] = None, hysteresis: float = 0.0) -> int:
        """box_of, then one Kohonen step towards the state (what the selector does each tick)."""
        diff = self.vector(values) - self.prototypes
        squared = np.einsum('ij,ij->i', diff, diff)
        box = self._box(squared, previous, hysteresis)
        self._step(diff, int(squared.argmin()))
        return box

    def _box(self, squared, previous, hysteresis):
        winner = int(squared.argmin())
        if previous is not None and hysteresis > 0.0 and previous != winner:
            if not 0 <= previous < self.units:
                raise ValueError(f'unit {previous} outside 0..{self.units - 1}')
            spacing = ((self.prototypes[previous] - self.prototypes[winner]) ** 2).sum()
            if squared[previous] - squared[winner] <= 4.0 * hysteresis * spacing:
                return int(previous)
        return winner

    # --- learning ----------------------------------------------------------------------
    def schedule(self, k: Optional[int] = None) -> tuple:
        """(η, σ) at update k (default: the next one)."""
        f = min((self.updates if k is None else k) / self.decay, 1.0)
        return (self.rate0 * (self.rate_end / self.rate0) ** f,
                self.width0 * (self.width_end / self.width0) ** f)

    def adapt(self, values) -> int:
        """One Kohonen step towards a state (a dict of values or a vector over the axes);
        returns the winner."""
        x = self.vector(values) if isinstance(values, dict) else np.asarray(values, dtype=float)
        diff = x - self.prototypes
        winner = int(np.einsum('ij,ij->i', diff, diff).argmin())
        self._step(diff, winner)
        return winner

    def _step(self, diff, winner):
        """w_u += η·h(u, winner)·(x − w_u), diff = x − w."""
        # the schedule is over: the pulls of every winner, computed once
        if self.updates >= self.decay:
            if self._final is None:
                self._final = self.rate_end * np.exp(-self._grid_sq / (2.0 * self.width_end ** 2))
            pull = self._final[winner]
        else:
            rate, width = self.schedule()
            pull = rate * np.exp(self._grid_sq[winner] * (-0.5 / (width * width)))
        self.prototypes += pull[:, None] * diff
        self.updates += 1

    # --- views -------------------------------------------------------------------------
    def box_label(self, unit: int) -> str:
        """'unit 17 (fa=+0.31,hu=-0.52,ho=+0.05,cu=-0.10)': the unit and its prototype now."""
        w = self.prototypes[unit].tolist()
        return f'unit {unit} (' + ','.join(f'{a}={v:+.2f}' for a, v in zip(self._short, w)) + ')'

    def box_levels(self, unit: int) -> tuple:
        """The tiling's level names of the unit's prototype, one per axis
        (for `selection`'s box levels)."""
        return tuple(self.levels[level_index(v, self._edges)]
                     for v in self.prototypes[unit].tolist())

    def spread_kernel(self, sigma: float) -> np.ndarray:
        """kernel[u, v] = exp(−g²/2σ²), g the distance of the units on the map in grid steps
        (σ = 0: identity)."""
        if not (math.isfinite(sigma) and sigma >= 0.0):
            raise ValueError(f'spread sigma must be a finite number >= 0, got {sigma}')
        if sigma == 0.0:
            return np.eye(self.units)
        return np.exp(-self._grid_sq / (2.0 * sigma * sigma))

    def differences(self, other) -> list:
        return self.base.differences(other)

    # --- files -------------------------------------------------------------------------
    def partition_state(self) -> dict:
        return {'kind': 'som', 'units': self.units, 'map': list(self.shape),
                'updates': self.updates, 'prototypes': self.prototypes.tolist()}

    def read_partition(self, state, path: str):
        """Check a file's partition against this map; returns (prototypes, updates)
        for apply_partition."""
        if state is None:
            raise StateFileError(
                f'{path}: the file is a matrix over the 4 x 4 x 4 x 4 tiling (no "partition"); '
                f'the configured partition is a SOM of {self.units} units')
        if not isinstance(state, dict) or state.get('kind') != 'som':
            kind = state.get('kind') if isinstance(state, dict) else state
            raise StateFileError(
                f'{path}: field "partition" is {kind!r}, the configured partition is a SOM')
        if state.get('units') != self.units:
            raise StateFileError(
                f'{path}: the file\'s SOM has {state.get("units")!r} units, the configured one '
                f'{self.units} (som_units)')
        rows = finite_rows(state.get('prototypes'), self.units, len(self.axes), path,
                           'partition.prototypes', lambda u: f'unit {u}')
        updates = state.get('updates', 0)
        if isinstance(updates, bool) or not isinstance(updates, int) or updates < 0:
            raise StateFileError(
                f'{path}: field "partition.updates" is {updates!r}, expected a count >= 0')
        return np.array(rows, dtype=float), updates

    def apply_partition(self, parsed):
        self.prototypes, self.updates = np.array(parsed[0], dtype=float), int(parsed[1])

"""Quantisation of an internal value into the levels of the action-selection matrix.

Paper §5.4 splits each drive into very low, low, high and very high. The printed
intervals are open, so their shared ends belong to no region; paper-readings §3
makes them half-open so every value has exactly one level:
vL [-1, -0.5), L [-0.5, 0), H [0, 0.5), vH [0.5, 1]. With n levels the range
[-1, 1] is cut into n equal half-open regions the same way, the last one closed.
Values beyond [-1, 1] (the IVS clamps, but a replay may not) fall into the end levels.
"""
from bisect import bisect_right
import math

from emobot_common.contract import LEVELS


def level_edges(n_levels: int) -> tuple:
    """The inner region boundaries: (-0.5, 0.0, 0.5) for four levels."""
    if n_levels < 1:
        raise ValueError(f'need at least one level, got {n_levels}')
    return tuple(-1.0 + 2.0 * i / n_levels for i in range(1, n_levels))


def level_index(value: float, edges: tuple) -> int:
    """Index of the level of `value`: region i is [edges[i-1], edges[i])."""
    if math.isnan(value):
        raise ValueError('cannot quantise NaN')
    return bisect_right(edges, value)


_EDGES = level_edges(len(LEVELS))


def level_name(value: float) -> str:
    """The contract's level name (vL, L, H, vH) of one internal value."""
    return LEVELS[level_index(value, _EDGES)]

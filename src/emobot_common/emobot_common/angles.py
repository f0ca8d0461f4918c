"""Angles in radians, counter-clockwise about z (REP 103)."""
import math


def wrap_angle(angle: float) -> float:
    """The same direction as `angle`, in [-pi, pi]."""
    return math.atan2(math.sin(angle), math.cos(angle))

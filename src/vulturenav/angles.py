"""Angles: the one wrap to [-π, π) used everywhere (a number gives a float, an array an array)."""

from __future__ import annotations

import math

import numpy as np

TWO_PI = 2.0 * math.pi


def wrap_angle(angle, out: np.ndarray | None = None):
    """Wrap an angle (float -> float) or angles (array -> array, into ``out`` when given) to [-π, π)."""
    if out is not None:  # in place: the same three operations, no temporaries
        np.add(angle, math.pi, out=out)
        np.remainder(out, TWO_PI, out=out)
        return np.subtract(out, math.pi, out=out)
    if isinstance(angle, (int, float)):  # Python's float % and numpy's remainder agree bit for bit
        return (angle + math.pi) % TWO_PI - math.pi
    return (np.asarray(angle) + math.pi) % TWO_PI - math.pi

"""A golden-section search run on many unimodal functions of s in [0, 1] at once (numpy, one array per step)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

#: 1 / phi: each step keeps this share of the bracket.
GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


def golden_section(
    f: Callable[[np.ndarray], np.ndarray], count: int, iterations: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Shrink [0, 1] about the minimum of each of ``count`` unimodal functions, ``f(s)`` (count,) -> (count,).

    Each of the ``iterations`` steps evaluates ``f`` once and keeps GOLDEN of the bracket: [lo, x2] where
    f(x1) < f(x2), else [x1, hi], the kept interior point reused.

    Returns:
        (lo, hi, f1, f2): the final brackets and ``f`` at their two interior points.
    """
    lo, hi = np.zeros(count), np.ones(count)
    x1, x2 = hi - GOLDEN * (hi - lo), lo + GOLDEN * (hi - lo)
    f1, f2 = f(x1), f(x2)
    for _ in range(iterations):
        left = f1 < f2
        hi, lo = np.where(left, x2, hi), np.where(left, lo, x1)
        x2_new = np.where(left, x1, lo + GOLDEN * (hi - lo))
        x1_new = np.where(left, hi - GOLDEN * (hi - lo), x2)
        fresh = np.where(left, x1_new, x2_new)
        f_fresh = f(fresh)
        f1, f2 = np.where(left, f_fresh, f2), np.where(left, f1, f_fresh)
        x1, x2 = x1_new, x2_new
    return lo, hi, f1, f2

"""Segment-versus-obstacle geometry in numpy: the sampling planners' motion checks and the tube's clearances.

Two notions, kept apart:

* :class:`GrownObstacles` answers "does the segment [a, b] enter an obstacle
  grown by e?" exactly for the *conservative* growth used by the sampling
  planners: a box grown by e on every face (square corners, a superset of the
  Euclidean e-neighbourhood) and a cylinder with radius + e and z range ± e.
* :func:`segment_clearance` is the Euclidean distance (m) from each segment to
  the raw obstacles, min over s ∈ [0, 1] of the signed distance at
  a + s (b - a). A signed distance to a convex set is convex along a line, so
  a golden-section search finds the minimum; ``SEARCH_ITERATIONS`` steps shrink
  the bracket to w = 0.618^30 < 6e-7 of the segment, and w ||b - a|| (the most
  the 1-Lipschitz distance can drop inside the bracket) is subtracted, so the
  result never overstates the clearance.
"""

from __future__ import annotations


import numpy as np

from formation_gym.planners.golden_section import golden_section
from formation_gym.planners.problem import Box, Cylinder, Obstacle

SEARCH_ITERATIONS = 30


class GrownObstacles:
    """The obstacles of a problem grown by ``growth`` (m), with fast scalar segment and point tests."""

    def __init__(self, obstacles: tuple[Obstacle, ...], growth: float, dim: int) -> None:
        self.dim = dim
        self.boxes = [
            (tuple(o.lower[:dim] - growth), tuple(o.upper[:dim] + growth)) for o in obstacles if isinstance(o, Box)
        ]
        self.cylinders = [
            (float(o.center[0]), float(o.center[1]), o.radius + growth, o.z_min - growth, o.z_max + growth)
            for o in obstacles
            if isinstance(o, Cylinder)
        ]

    def point_free(self, p: tuple[float, ...]) -> bool:
        """True when ``p`` lies outside every grown obstacle."""
        for lo, hi in self.boxes:
            if all(lo[k] <= p[k] <= hi[k] for k in range(self.dim)):
                return False
        for cx, cy, r, z0, z1 in self.cylinders:
            if (p[0] - cx) ** 2 + (p[1] - cy) ** 2 <= r * r and (self.dim == 2 or z0 <= p[2] <= z1):
                return False
        return True

    def segment_free(self, a: tuple[float, ...], b: tuple[float, ...]) -> bool:
        """True when no point of [a, b] lies in a grown obstacle (slab test for boxes, clipped disc test for cylinders)."""
        d = [b[k] - a[k] for k in range(self.dim)]
        for lo, hi in self.boxes:
            if _slab_interval(a, d, lo, hi, range(self.dim)) is not None:
                return False
        for cx, cy, r, z0, z1 in self.cylinders:
            s0, s1 = 0.0, 1.0
            if self.dim == 3:
                clipped = _slab_interval(a, d, (0.0, 0.0, z0), (0.0, 0.0, z1), (2,))
                if clipped is None:
                    continue
                s0, s1 = clipped
            # Closest approach in xy over s ∈ [s0, s1].
            ex, ey = a[0] - cx, a[1] - cy
            dd = d[0] * d[0] + d[1] * d[1]
            s = min(max(-(ex * d[0] + ey * d[1]) / dd, s0), s1) if dd > 0 else s0
            if (ex + s * d[0]) ** 2 + (ey + s * d[1]) ** 2 <= r * r:
                return False
        return True


def _slab_interval(
    a: tuple[float, ...], d: list[float], lo: tuple[float, ...], hi: tuple[float, ...], axes: range | tuple[int, ...]
) -> tuple[float, float] | None:
    """The part [s0, s1] ⊂ [0, 1] of a + s d inside the slabs lo <= x <= hi on ``axes``, or None (Liang-Barsky)."""
    s0, s1 = 0.0, 1.0
    for k in axes:
        if d[k] == 0.0:
            if not lo[k] <= a[k] <= hi[k]:
                return None
            continue
        t0, t1 = (lo[k] - a[k]) / d[k], (hi[k] - a[k]) / d[k]
        if t0 > t1:
            t0, t1 = t1, t0
        s0, s1 = max(s0, t0), min(s1, t1)
        if s0 > s1:
            return None
    return s0, s1


def segment_clearance(starts: np.ndarray, ends: np.ndarray, obstacles: tuple[Obstacle, ...]) -> np.ndarray:
    """Euclidean signed distance (m) from each segment [starts[k], ends[k]] (n, dim) to the nearest obstacle; inf if none."""
    clearance = np.full(starts.shape[0], np.inf)
    if starts.shape[0] == 0:
        return clearance
    delta = ends - starts
    for obstacle in obstacles:

        def f(s: np.ndarray, obstacle: Obstacle = obstacle) -> np.ndarray:
            return obstacle.signed_distance(starts + s[:, None] * delta)

        lo, hi, f1, f2 = golden_section(f, starts.shape[0], SEARCH_ITERATIONS)
        bracket = (hi - lo) * np.linalg.norm(delta, axis=1)
        best = np.minimum(np.minimum(f(np.zeros_like(lo)), f(np.ones_like(lo))), np.minimum(f1, f2) - bracket)
        clearance = np.minimum(clearance, best)
    return clearance


def point_clearance(points: np.ndarray, obstacles: tuple[Obstacle, ...]) -> np.ndarray:
    """Signed distance (m) from each point (n, dim) to the nearest obstacle; inf without obstacles."""
    if not obstacles:
        return np.full(points.shape[0], np.inf)
    return np.min([o.signed_distance(points) for o in obstacles], axis=0)

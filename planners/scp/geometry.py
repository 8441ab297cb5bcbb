"""Vectorised geometry of the SCP planner: nearest points on obstacles and closest points of step chords.

Frame and units: world ENU, m. A *chord* is the straight segment between two
consecutive samples r_t, r_{t+1} of a double-integrator trajectory; the flown
arc of that step leaves its chord by at most ||u_t|| δt² / 8 (the SCP keep-out
distances add that allowance, see :mod:`.linearise`).

Everything here works on flat arrays of S items at once (vehicle x obstacle x
step, or vehicle pair x step), so one SCP iteration costs a few dozen numpy
operations whatever the formation size.
"""

from __future__ import annotations


import numpy as np

from formation_gym.planners.golden_section import golden_section
from formation_gym.planners.problem import Box, Cylinder, Obstacle

#: Golden-section steps of :meth:`ObstacleArrays.closest`: the bracket shrinks to 0.618^40 < 5e-9 of the chord.
SEARCH_ITERATIONS = 40
#: Below this length (m) a direction is treated as zero and a fallback direction is used.
TINY = 1e-9


def right_of(direction: np.ndarray) -> np.ndarray:
    """Unit horizontal vectors to the right of ``direction`` (S, dim) in ENU (x east, y north), (S, dim).

    Right of (w_x, w_y) is (w_y, -w_x). Where ``direction`` has no horizontal
    part the result is +x, so that the choice is always defined and deterministic.
    """
    right = np.zeros_like(direction)
    right[:, 0], right[:, 1] = direction[:, 1], -direction[:, 0]
    norm = np.linalg.norm(right, axis=1)
    flat = norm < TINY
    right[~flat] /= norm[~flat, None]
    right[flat] = 0.0
    right[flat, 0] = 1.0
    return right


def closest_to_origin(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The point of each segment [a_k, b_k] (S, dim) nearest to the origin, (S, dim); exact."""
    delta = b - a
    length2 = np.einsum("sd,sd->s", delta, delta)
    s = np.clip(-np.einsum("sd,sd->s", a, delta) / np.maximum(length2, TINY * TINY), 0.0, 1.0)
    return a + s[:, None] * delta


class ObstacleArrays:
    """A problem's boxes and cylinders as arrays, for nearest points and support values of many items at once.

    ``which`` arguments index ``obstacles`` in their original order.
    """

    def __init__(self, obstacles: tuple[Obstacle, ...], dim: int) -> None:
        self.dim, self.count = dim, len(obstacles)
        self.is_box = np.array([isinstance(o, Box) for o in obstacles], dtype=bool)
        boxes = [o for o in obstacles if isinstance(o, Box)]
        cylinders = [o for o in obstacles if isinstance(o, Cylinder)]
        self.slot = np.zeros(self.count, dtype=int)
        self.slot[self.is_box] = np.arange(len(boxes))
        self.slot[~self.is_box] = np.arange(len(cylinders))
        self.lower = np.array([o.lower[:dim] for o in boxes]).reshape(-1, dim)
        self.upper = np.array([o.upper[:dim] for o in boxes]).reshape(-1, dim)
        self.center = np.array([o.center for o in cylinders]).reshape(-1, 2)
        self.radius = np.array([o.radius for o in cylinders])
        self.z_range = np.array([(o.z_min, o.z_max) for o in cylinders]).reshape(-1, 2)

    def centre_xy(self, which: np.ndarray) -> np.ndarray:
        """Horizontal centre of each obstacle ``which`` (S,), (S, 2) m."""
        centre = np.zeros((which.shape[0], 2))
        box = self.is_box[which]
        slot = self.slot[which]
        centre[box] = (self.lower[slot[box], :2] + self.upper[slot[box], :2]) / 2.0
        centre[~box] = self.center[slot[~box]]
        return centre

    def nearest(self, points: np.ndarray, which: np.ndarray) -> np.ndarray:
        """The point of obstacle ``which[k]`` nearest to ``points[k]`` (S, dim); the point itself when inside."""
        nearest = points.copy()
        box = self.is_box[which]
        slot = self.slot[which]
        if box.any():
            nearest[box] = np.clip(points[box], self.lower[slot[box]], self.upper[slot[box]])
        cyl = ~box
        if cyl.any():
            offset = points[cyl, :2] - self.center[slot[cyl]]
            norm = np.linalg.norm(offset, axis=1)
            scale = np.minimum(1.0, self.radius[slot[cyl]] / np.maximum(norm, TINY))
            nearest[cyl, :2] = self.center[slot[cyl]] + offset * scale[:, None]
            if self.dim == 3:
                z = self.z_range[slot[cyl]]
                nearest[cyl, 2] = np.clip(points[cyl, 2], z[:, 0], z[:, 1])
        return nearest

    def horizontal_support(self, normals: np.ndarray, which: np.ndarray) -> np.ndarray:
        """max over obstacle ``which[k]`` of normals[k] · y for horizontal unit ``normals`` (S, dim), (S,) m."""
        n = normals[:, :2]
        centre = self.centre_xy(which)
        reach = np.zeros(which.shape[0])
        box = self.is_box[which]
        slot = self.slot[which]
        half = (self.upper[slot[box], :2] - self.lower[slot[box], :2]) / 2.0
        reach[box] = np.einsum("sd,sd->s", np.abs(n[box]), half)
        reach[~box] = self.radius[slot[~box]] * np.linalg.norm(n[~box], axis=1)
        return np.einsum("sd,sd->s", n, centre) + reach

    def closest(self, a: np.ndarray, b: np.ndarray, which: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Closest points of the chords [a_k, b_k] (S, dim) and obstacles ``which`` (S,).

        Returns (p, q, lower): p on the chord, q = the obstacle point nearest to
        p, and a proven lower bound on the chord's distance to the obstacle
        (m; 0 where they meet). The distance to a convex set is convex along
        the chord, so a golden-section search on s ∈ [0, 1] finds its minimum;
        the bound subtracts the most the 1-Lipschitz distance can drop within
        the final bracket.
        """
        delta = b - a

        def distance(s: np.ndarray) -> np.ndarray:
            points = a + s[:, None] * delta
            return np.linalg.norm(points - self.nearest(points, which), axis=1)

        lo, hi, _, _ = golden_section(distance, a.shape[0], SEARCH_ITERATIONS)
        candidates = np.column_stack([np.zeros_like(lo), np.ones_like(lo), (lo + hi) / 2.0])
        values = np.column_stack([distance(candidates[:, k]) for k in range(3)])
        pick = np.argmin(values, axis=1)
        s = candidates[np.arange(a.shape[0]), pick]
        p = a + s[:, None] * delta
        lower = np.minimum(values[:, :2].min(axis=1), values[:, 2] - (hi - lo) * np.linalg.norm(delta, axis=1))
        return p, self.nearest(p, which), np.maximum(lower, 0.0)

"""Keep-out constraints of the SCP planner, linearised about an iterate, and the certificate that an iterate is clear.

Frame and units: world ENU, m. Positions are arrays (M vehicles, N+1 samples, dim).

Distances (per vehicle v, pair (i, j)), with the between-samples allowance
e_v = r̈^v_max δt² / 8 (the most a flown step leaves its chord):

* obstacle keep-out k_v = c_v + e_v, c_v the body radius (plus
  ``obstacle_margin`` where the problem sets one);
* pair distance d_ij = d^plan_ij + e_i + e_j, d^plan_ij the problem's planning
  separation (the thesis d_ij unless ``separation`` is set), as IRRTOPT* uses.

Certificate. Step t of vehicle v is clear of obstacle o when the chord
[r_t, r_{t+1}] keeps c_v + ||u_t|| δt² / 8 from it (a proven lower bound on the
chord distance, :meth:`~.geometry.ObstacleArrays.closest`); step t of pair
(i, j) is clear when the relative chord [r^i_t - r^j_t, r^i_{t+1} - r^j_{t+1}]
keeps d^plan_ij + ||u^i_t - u^j_t|| δt² / 8 from the origin (exact). The flown
arc of a step leaves its chord by at most ||u_t|| δt² / 8, so the flown arcs
keep c_v and d^plan_ij: every certified iterate is collision-free on the
continuous curve. (The rows below must assume the worst case ||u|| = r̈_max
to stay linear; the certificate uses the iterate's own u, which is what lets
an iterate with few, shallow row violations pass.)

Linearisation (the convex restriction of one SCP step). With (p, q) the
closest points of the reference chord and the obstacle, n = (p - q) / ||p - q||:

    n · r_t >= n · q + k_v   and   n · r_{t+1} >= n · q + k_v

q is the projection of p onto the convex obstacle, so the obstacle lies in
n · y <= n · q and both rows together keep the whole new chord k_v away: any
solution of the rows is clear, whatever the reference. For a pair, with c the
point of the reference relative chord nearest to the origin, n = c / ||c||:

    n · (r^i_t - r^j_t) >= d_ij   and   n · (r^i_{t+1} - r^j_{t+1}) >= d_ij

(the first-order expansion of ||r^i - r^j|| at c, a lower bound because the
norm is convex). A reference that keeps the row distances d_ij and k_v
satisfies its own rows (c and p are projections), so from such an iterate the
next program is feasible without slack and the cost cannot rise. Where
the reference chord meets the obstacle (or passes through the origin) there is
no such n; the fallback is the horizontal direction across the chord, on the
side of the chord's midpoint (for a pair: the relative chord's right, so that
both vehicles keep right, the traffic rule that breaks the symmetry of
head-on encounters).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from formation_gym.planners.optimal.tube import between_samples_allowance
from formation_gym.planners.problem import PlanningProblem
from formation_gym.planners.scp.geometry import TINY, ObstacleArrays, closest_to_origin, right_of

#: Slack (m) by which a certificate may fall short of its distance: rounding, far below the verifier's 1e-3 m.
CERTIFICATE_TOLERANCE = 1e-5


@dataclasses.dataclass(frozen=True)
class Measure:
    """Where an iterate stands against every keep-out constraint.

    Attributes:
        pair_closest: Point of each relative chord nearest to the origin, (P, N, dim) m.
        pair_gap: Its norm, (P, N) m.
        obstacle_near: Closest chord point p, (M, O, N, dim) m.
        obstacle_point: Obstacle point q nearest to p, (M, O, N, dim) m.
        obstacle_gap: Proven lower bound on each chord's obstacle distance, (M, O, N) m.
    """

    pair_closest: np.ndarray
    pair_gap: np.ndarray
    obstacle_near: np.ndarray
    obstacle_point: np.ndarray
    obstacle_gap: np.ndarray


@dataclasses.dataclass(frozen=True)
class Rows:
    """Linearised rows n · (r^first_t - r^second_t) >= offset and the same at t + 1, each with its own slack.

    ``second`` is -1 for an obstacle row (n · r^first_t >= offset).

    Attributes:
        first: Vehicle index, (K,).
        second: Other vehicle index or -1, (K,).
        step: Step t of the chord, (K,).
        normal: Unit normals, (K, dim).
        offset: Right-hand sides, (K,) m.
    """

    first: np.ndarray
    second: np.ndarray
    step: np.ndarray
    normal: np.ndarray
    offset: np.ndarray

    @property
    def count(self) -> int:
        return int(self.first.shape[0])


class KeepOut:
    """The obstacle and pairwise keep-out distances of one problem, and how an iterate meets them."""

    def __init__(self, problem: PlanningProblem, steps: int) -> None:
        self.dt = dt = float(problem.dt)
        count = len(problem.vehicles)
        self.steps, self.dim = steps, problem.dim
        allowance = between_samples_allowance([v.max_acceleration for v in problem.vehicles], dt)
        margin = problem.planning_margin if problem.obstacle_margin is not None else problem.required_clearance
        #: c_v, (M,) m.
        self.clearance = np.array([margin(v) for v in range(count)])
        #: k_v, (M,) m.
        self.keep_out = self.clearance + allowance
        self.first, self.second = np.triu_indices(count, 1)
        #: d^plan_ij, (P,) m.
        pairs = zip(self.first, self.second)
        self.separation = np.array([problem.planning_separation(int(i), int(j)) for i, j in pairs]).reshape(-1)
        #: d_ij, (P,) m.
        self.distance = self.separation + allowance[self.first] + allowance[self.second]
        self.obstacles = ObstacleArrays(problem.obstacles, problem.dim)

    @property
    def pairs(self) -> int:
        return int(self.first.shape[0])

    def measure(self, positions: np.ndarray, reach: float) -> Measure:
        """Closest points and gaps of every chord of ``positions`` (M, N+1, dim).

        Obstacle chords provably farther than k_v + ``reach`` (m) from an
        obstacle (midpoint distance minus half the chord) skip the exact search;
        their gap is that bound.
        """
        relative = positions[self.first] - positions[self.second]
        a, b = relative[:, :-1].reshape(-1, self.dim), relative[:, 1:].reshape(-1, self.dim)
        closest = closest_to_origin(a, b).reshape(self.pairs, self.steps, self.dim)
        pair_gap = np.linalg.norm(closest, axis=2)
        count, obstacles = positions.shape[0], self.obstacles.count
        shape = (count, obstacles, self.steps)
        near = np.zeros(shape + (self.dim,))
        point = np.zeros(shape + (self.dim,))
        gap = np.full(shape, np.inf)
        if obstacles:
            starts = np.broadcast_to(positions[:, None, :-1], shape + (self.dim,)).reshape(-1, self.dim)
            ends = np.broadcast_to(positions[:, None, 1:], shape + (self.dim,)).reshape(-1, self.dim)
            which = np.broadcast_to(np.arange(obstacles)[None, :, None], shape).ravel()
            middle = (starts + ends) / 2.0
            bound = np.linalg.norm(middle - self.obstacles.nearest(middle, which), axis=1)
            bound -= np.linalg.norm(ends - starts, axis=1) / 2.0
            far = bound > np.repeat(self.keep_out, obstacles * self.steps) + reach
            flat_gap, flat_near, flat_point = bound.copy(), middle.copy(), self.obstacles.nearest(middle, which)
            close = ~far
            if close.any():
                p, q, lower = self.obstacles.closest(starts[close], ends[close], which[close])
                flat_near[close], flat_point[close], flat_gap[close] = p, q, lower
            gap = flat_gap.reshape(shape)
            near = flat_near.reshape(shape + (self.dim,))
            point = flat_point.reshape(shape + (self.dim,))
        return Measure(closest, pair_gap, near, point, gap)

    def shortfall(self, measure: Measure, accelerations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Masks of the uncertified items of a trajectory with inputs ``accelerations`` u (M, N, dim) m/s²:
        pairs (P, N) and obstacle chords (M, O, N).

        The certificate uses the trajectory's own arc allowance, ||u_t|| δt² / 8 (||u^i_t - u^j_t|| δt² / 8
        for a pair), rather than the worst case r̈_max δt² / 8 that the rows must assume.
        """
        arc = between_samples_allowance(np.linalg.norm(accelerations, axis=2), self.dt)
        relative_input = accelerations[self.first] - accelerations[self.second]
        relative = between_samples_allowance(np.linalg.norm(relative_input, axis=2), self.dt)
        pairs = measure.pair_gap < self.separation[:, None] + relative - CERTIFICATE_TOLERANCE
        obstacles = measure.obstacle_gap < (self.clearance[:, None] + arc)[:, None, :] - CERTIFICATE_TOLERANCE
        return pairs, obstacles

    def within(self, measure: Measure, pair_reach: float, obstacle_reach: float) -> tuple[np.ndarray, np.ndarray]:
        """Masks of the items closer than their distance plus a reach (m): the rows worth imposing."""
        pairs = measure.pair_gap < self.distance[:, None] + pair_reach
        obstacles = measure.obstacle_gap < self.keep_out[:, None, None] + obstacle_reach
        return pairs, obstacles

    def rows(self, positions: np.ndarray, measure: Measure, pairs: np.ndarray, obstacles: np.ndarray) -> Rows:
        """The linearised rows of the active ``pairs`` (P, N) and ``obstacles`` (M, O, N) about ``positions``."""
        pair, pair_step = np.nonzero(pairs)
        closest = measure.pair_closest[pair, pair_step]
        gap = measure.pair_gap[pair, pair_step]
        normal = closest / np.maximum(gap, TINY)[:, None]
        through = gap < TINY
        if through.any():
            relative = positions[self.first[pair[through]]] - positions[self.second[pair[through]]]
            steps = pair_step[through]
            motion = relative[np.arange(steps.shape[0]), steps + 1] - relative[np.arange(steps.shape[0]), steps]
            normal[through] = right_of(motion)
        vehicle, obstacle, step = np.nonzero(obstacles)
        p = measure.obstacle_near[vehicle, obstacle, step]
        q = measure.obstacle_point[vehicle, obstacle, step]
        offset = np.linalg.norm(p - q, axis=1)
        away = (p - q) / np.maximum(offset, TINY)[:, None]
        support = np.einsum("kd,kd->k", away, q)
        inside = offset < TINY
        if inside.any():
            chord = positions[vehicle[inside], step[inside] + 1] - positions[vehicle[inside], step[inside]]
            across = right_of(chord)
            middle = (positions[vehicle[inside], step[inside] + 1] + positions[vehicle[inside], step[inside]]) / 2.0
            side = np.einsum("kd,kd->k", middle[:, :2] - self.obstacles.centre_xy(obstacle[inside]), across[:, :2])
            across *= np.where(side < 0.0, -1.0, 1.0)[:, None]
            away[inside] = across
            support[inside] = self.obstacles.horizontal_support(across, obstacle[inside])
        obstacle_offset = support + self.keep_out[vehicle]
        return Rows(
            first=np.concatenate([self.first[pair], vehicle]),
            second=np.concatenate([self.second[pair], np.full(vehicle.shape[0], -1)]),
            step=np.concatenate([pair_step, step]),
            normal=np.vstack([normal, away]).reshape(-1, self.dim),
            offset=np.concatenate([self.distance[pair], obstacle_offset]),
        )

"""Keep-out constraints of the SCP planner, linearised about an iterate, and the certificate that an iterate is clear.

Frame and units: world ENU, m. Positions are arrays (M vehicles, N+1 samples, dim).

Distances (per vehicle v, pair (i, j)), with the between-samples allowance
e_v = r̈^v_max δt² / 8 (the most a flown step leaves its chord):

* obstacle keep-out k_v = c_v + e_v, c_v the body radius (plus
  ``obstacle_margin`` where the problem sets one);
* worst-case pair distance d_ij = d^plan_ij + e_i + e_j, d^plan_ij the
  problem's planning separation (the thesis d_ij unless ``separation`` is
  set), as IRRTOPT* uses;
* pair row distance, per pair and step t, about a flown reference with inputs ū:
  d^row_ij,t = d^plan_ij + min(||ū^i_t - ū^j_t|| δt² / 8 + m, e_i + e_j), m the
  allowance margin (:meth:`KeepOut.row_distance`). The worst case is rarely
  needed: where the reference's own relative arc allowance plus m still covers
  the new step's, a solution of the rows is certified, and the smaller
  distance keeps the rows (and the coupling of the vehicles) to the pairs that
  really come close.

Certificate. Step t of vehicle v is clear of obstacle o when the chord
[r_t, r_{t+1}] keeps c_v + ||u_t|| δt² / 8 from it (a proven lower bound on the
chord distance, :meth:`~.geometry.ObstacleArrays.closest`); step t of pair
(i, j) is clear when the relative chord [r^i_t - r^j_t, r^i_{t+1} - r^j_{t+1}]
keeps d^plan_ij + ||u^i_t - u^j_t|| δt² / 8 from the origin (exact). The flown
arc of a step leaves its chord by at most ||u_t|| δt² / 8, so the flown arcs
keep c_v and d^plan_ij: every certified iterate is collision-free on the
continuous curve. (The rows must fix their distance before the step is solved;
the certificate uses the iterate's own u, which is what lets an iterate pass
whose rows were linearised with the reference's allowance.)

Linearisation (the convex restriction of one SCP step). With (p, q) the
closest points of the reference chord and the obstacle, n = (p - q) / ||p - q||:

    n · r_t >= n · q + k_v   and   n · r_{t+1} >= n · q + k_v

q is the projection of p onto the convex obstacle, so the obstacle lies in
n · y <= n · q and both rows together keep the whole new chord k_v away: any
solution of the rows is clear, whatever the reference. For a pair, with c the
point of the reference relative chord nearest to the origin, n = c / ||c||:

    n · (r^i_t - r^j_t) >= d^row_ij,t   and   n · (r^i_{t+1} - r^j_{t+1}) >= d^row_ij,t

(the first-order expansion of ||r^i - r^j|| at c, a lower bound because the
norm is convex). A reference that keeps the row distances satisfies its own
rows (c and p are projections), so from such an iterate the next program is
feasible without slack. Where the reference chord meets the obstacle (or
passes through the origin) there is no such n; the fallback is the horizontal
direction across the chord, on the side of the chord's midpoint (for a pair:
the relative chord's right, so that both vehicles keep right, the traffic rule
that breaks the symmetry of head-on encounters). :meth:`KeepOut.rows` can
also apply the rule to pairs that pass within a fraction of d^row of each other,
where the side the reference passes on is an accident (:mod:`.planner`).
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
        #: Worst-case d_ij, (P,) m.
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
        pairs = measure.pair_gap < self.separation[:, None] + self.pair_allowance(accelerations) - CERTIFICATE_TOLERANCE
        obstacles = measure.obstacle_gap < (self.clearance[:, None] + arc)[:, None, :] - CERTIFICATE_TOLERANCE
        return pairs, obstacles

    def pair_allowance(self, accelerations: np.ndarray) -> np.ndarray:
        """||u^i_t - u^j_t|| δt² / 8 (P, N) m for inputs ``accelerations`` u (M, N, dim) m/s²: the most the flown
        relative arc of each pair step leaves its chord."""
        relative = np.linalg.norm(accelerations[self.first] - accelerations[self.second], axis=2)
        return between_samples_allowance(relative, self.dt)

    def row_distance(self, accelerations: np.ndarray, margin: float) -> np.ndarray:
        """d^row_ij,t (P, N) m about a reference with inputs ``accelerations`` ū (M, N, dim) m/s²: d^plan_ij plus
        the reference's own :meth:`pair_allowance` plus ``margin`` (m), at most the worst case d_ij."""
        wanted = self.separation[:, None] + self.pair_allowance(accelerations) + margin
        return np.minimum(wanted, self.distance[:, None])

    def near_pairs(self, measure: Measure, distance: np.ndarray, reach: float) -> np.ndarray:
        """Mask (P, N) of the pair steps closer than their row distance ``distance`` (P, N) plus ``reach`` (m)."""
        return measure.pair_gap < distance + reach

    def near_obstacles(self, measure: Measure, reach: float) -> np.ndarray:
        """Mask (M, O, N) of the obstacle chords closer than k_v plus ``reach`` (m)."""
        return measure.obstacle_gap < self.keep_out[:, None, None] + reach

    def rows(
        self, positions: np.ndarray, measure: Measure, distance: np.ndarray, pairs: np.ndarray, obstacles: np.ndarray,
        *, rule_fraction: float = 0.0,
    ) -> Rows:
        """The linearised rows of the active ``pairs`` (P, N), at the row distances ``distance`` (P, N) m, and
        ``obstacles`` (M, O, N) about ``positions``. A pair step whose reference relative chord passes within
        ``rule_fraction`` d^row of the origin (or through it) takes the traffic rule's normal (module docstring)."""
        pair, pair_step = np.nonzero(pairs)
        closest = measure.pair_closest[pair, pair_step]
        gap = measure.pair_gap[pair, pair_step]
        normal = closest / np.maximum(gap, TINY)[:, None]
        through = gap < np.maximum(rule_fraction * distance[pair, pair_step], TINY)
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
            offset=np.concatenate([distance[pair, pair_step], obstacle_offset]),
        )

"""The IRRTOPT* convex program (thesis ch. 7), assembled as sparse matrices for Clarabel's own API (no cvxpy).

For each planned vehicle, with r_t (t = 0..N, m), ṙ_t (m/s) and u_t = r̈_t (t = 0..N-1, m/s²), world frame:

    min J_k(u)  s.t.  r_{t+1} = r_t + δt ṙ_t + δt²/2 u_t,  ṙ_{t+1} = ṙ_t + δt u_t,  r_0, ṙ_0, r_N, ṙ_N fixed,
                      lower <= r_t <= upper (the arena shrunk: :func:`~.tube.arena_bounds`),
                      ||ṙ_t||_2 <= ṙ_max,  ||u_t||_2 <= r̈_max,
                      ||r_t - p_t||_2 <= ρ_t                          (the tube, :mod:`.tube`)
                      n·(r_t - q_t) >= d,  n·(r_{t+1} - q_{t+1}) >= d   (other vehicles)

J_k = Σ_t ||Δ^k u_t||² / δt^{2k} (:func:`~.orders.objective_value`), the same program as
:mod:`.program` states in cvxpy for OPT*.

The separation rows replace the non-convex ||r^i - r^j|| >= d by a half-plane
with unit normal n per step interval [t, t+1], imposed at *both* ends of the
interval: the relative chord then stays in the half-plane, so its distance is
>= d all along; with d = d_plan + (r̈^i_max + r̈^j_max) δt² / 8 the flown arcs
keep d_plan (the problem's planning separation). Any solution is therefore
conflict-free, whatever normals were chosen; the normals only decide how
conservative the rows are (sequential convex programming re-linearises them).

Clarabel's form is min ½ xᵀPx + qᵀx s.t. Ax + s = b, s ∈ K, with K = zero cone
(dynamics, end states) × non-negative orthant (arena, half-planes) × second-order
cones (speed, acceleration, tube). Everything that does not depend on the task —
P and the rows of A except the half-planes — is built once per shape
(:class:`_Shape`, cached); a solve fills b from the task, tube and limits and
appends the half-plane rows, all with numpy. :class:`TubeQP` is one vehicle
avoiding known trajectories q (prioritised and distributed planning);
:class:`JointTubeQP` is all vehicles with one row pair per vehicle pair
(n·(r^i - r^j) >= d), the centralised SCP.
"""

from __future__ import annotations

import dataclasses
import functools
import time

import numpy as np
import scipy.sparse as sp

from formation_gym.planners.optimal.orders import DerivativeOrder
from formation_gym.planners.optimal.solvers import SolveOutcome
from formation_gym.planners.optimal.tube import arena_bounds
from formation_gym.planners.problem import VehicleTask
from formation_gym.planners.result import PlanStatus

#: Clarabel statuses (their ``str``) -> plan status; a status not listed is a solver error.
_STATUSES = {
    "Solved": PlanStatus.OPTIMAL,
    "AlmostSolved": PlanStatus.FEASIBLE,
    "PrimalInfeasible": PlanStatus.INFEASIBLE,
    "AlmostPrimalInfeasible": PlanStatus.INFEASIBLE,
    "MaxIterations": PlanStatus.TIME_LIMIT,
    "MaxTime": PlanStatus.TIME_LIMIT,
}
SOLVER_LABEL = "CLARABEL"


@dataclasses.dataclass(frozen=True)
class _Shape:
    """The task-independent part of one vehicle's program: variable layout, static rows of A, cone sizes, P.

    Variables x = [r (N+1, dim), ṙ (N+1, dim), u (N, dim)], row-major.
    Rows: ``zero`` (2 N dim dynamics + 4 dim end states), ``box`` (2 (N+1) dim arena),
    ``cones`` (N+1 speed, N acceleration, N+1 tube cones of size dim + 1).
    ``cost``: the upper triangle of P = 2 (Δ^k)ᵀΔ^k / δt^{2k} on u (½ xᵀPx = J_k).
    """

    steps: int
    dim: int
    size: int
    zero: sp.csr_matrix
    box: sp.csr_matrix
    cones: sp.csr_matrix
    cost: sp.csc_matrix

    def position(self, t: np.ndarray) -> np.ndarray:
        """Variable indices (len(t), dim) of r_t."""
        return t[:, None] * self.dim + np.arange(self.dim)


def _matrix(entries: list[tuple[np.ndarray, np.ndarray, np.ndarray | float]], shape: tuple[int, int]) -> sp.csr_matrix:
    """A CSR matrix from (rows, columns, values) triplets (duplicates summed)."""
    rows, columns, values = zip(*((r, c, np.broadcast_to(v, r.shape)) for r, c, v in entries))
    return sp.csr_matrix((np.concatenate(values), (np.concatenate(rows), np.concatenate(columns))), shape=shape)


@functools.lru_cache(maxsize=64)
def _shape(steps: int, dim: int, dt: float, order: DerivativeOrder) -> _Shape:
    n, d = steps, dim
    r0, v0, u0 = 0, (n + 1) * d, 2 * (n + 1) * d
    size = u0 + n * d
    now = np.arange(n * d)  # (t, k) flattened for t < N: index of x_t in its block
    zero = _matrix([
        (now, r0 + d + now, 1.0), (now, r0 + now, -1.0), (now, v0 + now, -dt), (now, u0 + now, -dt * dt / 2.0),
        (n * d + now, v0 + d + now, 1.0), (n * d + now, v0 + now, -1.0), (n * d + now, u0 + now, -dt),
        *((2 * n * d + e * d + np.arange(d), first + np.arange(d), 1.0)
          for e, first in enumerate((r0, v0, r0 + n * d, v0 + n * d))),
    ], (2 * n * d + 4 * d, size))
    every = np.arange((n + 1) * d)
    box = _matrix([(every, r0 + every, -1.0), ((n + 1) * d + every, r0 + every, 1.0)], (2 * (n + 1) * d, size))
    cone_rows, row = [], 0
    for offset, count in ((v0, n + 1), (u0, n), (r0, n + 1)):
        body = (row + np.arange(count)[:, None] * (d + 1) + 1 + np.arange(d)).ravel()
        cone_rows.append((body, offset + np.arange(count * d), -1.0))
        row += count * (d + 1)
    cones = _matrix(cone_rows, (row, size))
    difference = np.eye(n)
    for _ in range(int(order)):
        difference = difference[1:] - difference[:-1]
    gram = np.kron((2.0 / dt ** (2 * int(order))) * difference.T @ difference, np.eye(d))
    upper_rows, upper_columns = np.nonzero(np.triu(gram))
    cost = sp.csc_matrix((gram[upper_rows, upper_columns], (u0 + upper_rows, u0 + upper_columns)), shape=(size, size))
    return _Shape(steps, dim, size, zero, box, cones, cost)


class _VehicleBlock:
    """One vehicle's right-hand sides: end states, arena bounds, limits and tube (set per task)."""

    def __init__(self, shape: _Shape, dt: float, lower: np.ndarray, upper: np.ndarray) -> None:
        self.shape, self.dt, self.arena = shape, dt, (np.asarray(lower, float), np.asarray(upper, float))
        self.zero_rhs = np.zeros(shape.zero.shape[0])
        self.box_rhs = np.zeros(shape.box.shape[0])
        self.cone_rhs = np.zeros(shape.cones.shape[0])

    def set(self, task: VehicleTask, centres: np.ndarray, radii: np.ndarray) -> None:
        """The task's end states and limits, the tube's centres p_t (N+1, dim) m and radii ρ_t (N+1,) m."""
        n, d = self.shape.steps, self.shape.dim
        self.zero_rhs[2 * n * d :] = np.concatenate([task.start, task.start_velocity, task.goal, task.goal_velocity])
        lower, upper = arena_bounds(*self.arena, task.start, task.goal, task.max_acceleration, self.dt)
        self.box_rhs[:] = np.concatenate([-np.tile(lower, n + 1), np.tile(upper, n + 1)])
        cones = self.cone_rhs.reshape(-1, d + 1)
        cones[: n + 1, 0] = task.max_speed
        cones[n + 1 : 2 * n + 1, 0] = task.max_acceleration
        cones[2 * n + 1 :, 0] = radii
        cones[2 * n + 1 :, 1:] = -np.asarray(centres, dtype=float)


def _half_planes(shape: _Shape, normals: np.ndarray, offsets: np.ndarray, signs: np.ndarray, width: int) -> sp.csr_matrix:
    """Rows of n_t·Σ_c sign_c r^c_t >= ... and n_t·Σ_c sign_c r^c_{t+1} >= ... in Clarabel's Ax + s = b form (A = -n).

    ``normals`` (G, N, dim) holds one normal per row group g and step t; group g
    combines the position blocks at variable ``offsets[g, c]`` with ``signs[g, c]``
    (a moving obstacle: the vehicle with +1; a pair i, j: +1 and -1). Row order:
    group, then the t-end (shift 0) and the (t+1)-end rows (shift 1), then t.
    """
    groups, n, d = normals.shape
    g = np.arange(groups)[:, None, None, None, None]
    shift = np.arange(2)[None, :, None, None, None]
    t = np.arange(n)[None, None, None, :, None]
    k = np.arange(d)[None, None, None, None, :]
    full = (groups, 2, offsets.shape[1], n, d)
    rows = np.broadcast_to((2 * g + shift) * n + t, full)
    columns = np.broadcast_to(offsets[:, None, :, None, None] + (t + shift) * d + k, full)
    values = np.broadcast_to(-signs[:, None, :, None, None] * normals[:, None, None, :, :], full)
    return sp.csr_matrix((values.ravel(), (rows.ravel(), columns.ravel())), shape=(2 * groups * n, width))


class _Program:
    """``count`` vehicles of one shape stacked: static rows once, half-plane rows per solve."""

    def __init__(self, count: int, steps: int, dim: int, dt: float, order: DerivativeOrder, lower: np.ndarray, upper: np.ndarray) -> None:
        import clarabel

        self._clarabel = clarabel
        self.shape = _shape(steps, dim, float(dt), DerivativeOrder(order))
        self.blocks = [_VehicleBlock(self.shape, dt, lower, upper) for _ in range(count)]
        def diagonal(block: sp.spmatrix, layout: str) -> sp.spmatrix:
            return block if count == 1 else sp.block_diag([block] * count, format=layout)

        self._zero, self._box, self._cones = (diagonal(m, "csr") for m in (self.shape.zero, self.shape.box, self.shape.cones))
        self._cost = diagonal(self.shape.cost, "csc")
        self._cone_types = [clarabel.SecondOrderConeT(dim + 1)] * (count * (3 * steps + 2))
        self._settings = clarabel.DefaultSettings()
        self._settings.verbose = False
        self.solution: np.ndarray | None = None

    def offset(self, vehicle: int) -> int:
        return vehicle * self.shape.size

    def accelerations_of(self, vehicle: int) -> np.ndarray:
        """u (N, dim) m/s² of ``vehicle`` in the last solution."""
        n, d = self.shape.steps, self.shape.dim
        start = self.offset(vehicle) + 2 * (n + 1) * d
        return self.solution[start : start + n * d].reshape(n, d).copy()

    def _solve(self, half_planes: sp.csr_matrix, half_rhs: np.ndarray) -> SolveOutcome:
        began = time.perf_counter()
        blocks = self.blocks
        a = sp.vstack([self._zero, self._box, half_planes, self._cones], format="csc")
        b = np.concatenate([
            *(blk.zero_rhs for blk in blocks), *(blk.box_rhs for blk in blocks), half_rhs, *(blk.cone_rhs for blk in blocks),
        ])
        clarabel = self._clarabel
        cones = [clarabel.ZeroConeT(self._zero.shape[0]), clarabel.NonnegativeConeT(self._box.shape[0] + half_planes.shape[0]),
                 *self._cone_types]
        solver = clarabel.DefaultSolver(self._cost, np.zeros(a.shape[1]), a, b, cones, self._settings)
        result = solver.solve()
        wall = time.perf_counter() - began
        status = _STATUSES.get(str(result.status), PlanStatus.SOLVER_ERROR)
        if status.ok:
            self.solution = np.asarray(result.x)
            note = "" if status is PlanStatus.OPTIMAL else f"{SOLVER_LABEL} inaccurate solution"
            return SolveOutcome(status, float(result.obj_val), None, note, wall)
        self.solution = None
        word = "infeasible" if status is PlanStatus.INFEASIBLE else f"status {str(result.status)!r}"
        return SolveOutcome(status, None, None, f"{SOLVER_LABEL} reports {word}", wall)


class TubeQP(_Program):
    """One vehicle in its tube, avoiding known trajectories (``block`` holds its task and tube)."""

    def __init__(self, steps: int, dim: int, dt: float, order: DerivativeOrder, lower: np.ndarray, upper: np.ndarray) -> None:
        super().__init__(1, steps, dim, dt, order, lower, upper)
        self.block = self.blocks[0]
        self._moving: list[tuple[np.ndarray, np.ndarray, float]] = []

    def set_moving(self, moving: list[tuple[np.ndarray, np.ndarray, float]]) -> None:
        """Each entry: (normals (N, dim), other positions q (N+1, dim) m, distance d m); rows n·(r - q) >= d."""
        self._moving = list(moving)

    def solve(self) -> SolveOutcome:
        n, d = self.shape.steps, self.shape.dim
        count = len(self._moving)
        normals = np.array([m[0] for m in self._moving]).reshape(count, n, d)
        rows = _half_planes(self.shape, normals, np.zeros((count, 1), int), np.ones((count, 1)), self.shape.size)
        rhs = np.concatenate(
            [-(dist + np.sum(nrm * q[shift : shift + n], axis=1)) for nrm, q, dist in self._moving for shift in (0, 1)]
        ) if self._moving else np.zeros(0)
        return self._solve(rows, rhs)

    @property
    def accelerations(self) -> np.ndarray:
        """u (N, dim) m/s² of the last solution."""
        return self.accelerations_of(0)


class JointTubeQP(_Program):
    """All ``count`` vehicles in their tubes with linearised pairwise separation rows (centralised SCP)."""

    def __init__(self, count: int, steps: int, dim: int, dt: float, order: DerivativeOrder, lower: np.ndarray, upper: np.ndarray) -> None:
        super().__init__(count, steps, dim, dt, order, lower, upper)
        self.pairs = [(i, j) for i in range(count) for j in range(i + 1, count)]
        self._index = {pair: k for k, pair in enumerate(self.pairs)}
        self._normals = np.zeros((len(self.pairs), steps, dim))
        self._distance = np.zeros(len(self.pairs))
        self._offsets = np.array([[self.offset(i), self.offset(j)] for i, j in self.pairs], dtype=int).reshape(-1, 2)
        self._signs = np.tile([1.0, -1.0], (len(self.pairs), 1))

    def set_pair(self, i: int, j: int, normals: np.ndarray, distance: float) -> None:
        """Normals (N, dim) of n·(r^i - r^j) >= distance (m) for the pair i < j."""
        k = self._index[(i, j)]
        self._normals[k], self._distance[k] = normals, distance

    def solve(self) -> SolveOutcome:
        rows = _half_planes(self.shape, self._normals, self._offsets, self._signs, self.offset(len(self.blocks)))
        rhs = -np.repeat(self._distance, 2 * self.shape.steps)
        return self._solve(rows, rhs)

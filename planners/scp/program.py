"""One SCP step as a conic QP in Clarabel's form, assembled from numpy index arrays (no modelling layer).

Variables, per vehicle v (M vehicles, N steps, dim axes), stacked vehicle after vehicle:

    x_v = [r_0 .. r_N | ṙ_0 .. ṙ_N]        (m, m/s; 2 (N + 1) dim entries)

then one slack σ >= 0 (m) per linearised row (:class:`~.linearise.Rows`, two rows per item).
With u held over each step (the thesis ch. 7 double integrator, as OPT*/IRRTOPT*),
u_t = (ṙ_{t+1} - ṙ_t) / δt and r_{t+1} = r_t + δt (ṙ_t + ṙ_{t+1}) / 2 exactly, so the program is

    min  Σ_v Σ_t ||ṙ^v_{t+1} - ṙ^v_t||² / δt²  +  λ Σ σ          (= Σ ||u_t||² + λ Σ σ)
    s.t. r_{t+1} - r_t - δt (ṙ_t + ṙ_{t+1}) / 2 = 0;  r_0, ṙ_0, r_N, ṙ_N fixed     (zero cone)
         n · (r^i_t - r^j_t) + σ >= b, likewise at t + 1 (r^j ≡ 0 for obstacles)  (nonnegative cone)
         lower + e <= r_t <= upper - e and |r_t - r̄_t| <= Δ (the trust region)  (nonnegative cone)
         ||ṙ_t|| <= ṙ_max, ||ṙ_{t+1} - ṙ_t|| <= r̈_max δt                        (second-order cones)

Clarabel's form is min ½ xᵀPx + qᵀx, A x + s = b, s ∈ K (:mod:`.step` solves
it). The dynamics, end states and cost are built once per problem
(:class:`FixedBlocks`); each step appends its rows and the trust-region box
(:meth:`FixedBlocks.assemble`). Every row has its own slack so
that a row touches one time step, and every sample carries its norm cones
(imposing them only where they bind made a smaller program whose AMD ordering
filled in up to 5x more): the KKT factor of a coupled formation then stays sparse.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from formation_gym.planners.optimal.tube import arena_bounds
from formation_gym.planners.problem import PlanningProblem
from formation_gym.planners.scp.linearise import Rows


class Layout:
    """Index arithmetic of the stacked vehicle variables."""

    def __init__(self, vehicles: int, steps: int, dim: int) -> None:
        self.vehicles, self.steps, self.dim = vehicles, steps, dim
        self.per_vehicle = 2 * (steps + 1) * dim
        self.size = vehicles * self.per_vehicle

    def _index(self, block_start: int, vehicle: np.ndarray, step: np.ndarray) -> np.ndarray:
        base = np.asarray(vehicle)[..., None] * self.per_vehicle + block_start + np.asarray(step)[..., None] * self.dim
        return base + np.arange(self.dim)

    def position(self, vehicle: np.ndarray, step: np.ndarray) -> np.ndarray:
        """Column indices of r^v_t, shape (..., dim)."""
        return self._index(0, vehicle, step)

    def velocity(self, vehicle: np.ndarray, step: np.ndarray) -> np.ndarray:
        """Column indices of ṙ^v_t, shape (..., dim)."""
        return self._index((self.steps + 1) * self.dim, vehicle, step)

    def velocities(self, x: np.ndarray) -> np.ndarray:
        """ṙ of every vehicle from a solution vector, (M, N+1, dim) m/s."""
        v, t = np.meshgrid(np.arange(self.vehicles), np.arange(self.steps + 1), indexing="ij")
        return x[self.velocity(v, t)]


@dataclasses.dataclass(frozen=True)
class Triplets:
    """A block of sparse rows: A[row, col] = value (rows local to the block) and its right-hand side b."""

    rows: np.ndarray
    cols: np.ndarray
    values: np.ndarray
    rhs: np.ndarray

    @classmethod
    def of(cls, index: np.ndarray, coefficient: np.ndarray, rhs: np.ndarray) -> Triplets:
        """One row per row of ``index`` (R, E) (column indices) with ``coefficient`` broadcast to (R, E)."""
        index = np.asarray(index)
        rows = np.broadcast_to(np.arange(index.shape[0])[:, None], index.shape)
        values = np.broadcast_to(np.asarray(coefficient, dtype=float), index.shape)
        return cls(rows.ravel(), index.ravel(), values.ravel(), np.asarray(rhs, dtype=float))

    @classmethod
    def concatenate(cls, blocks: list[Triplets]) -> Triplets:
        offsets = np.cumsum([0] + [b.rhs.shape[0] for b in blocks[:-1]])
        return cls(
            np.concatenate([b.rows + o for b, o in zip(blocks, offsets)]),
            np.concatenate([b.cols for b in blocks]),
            np.concatenate([b.values for b in blocks]),
            np.concatenate([b.rhs for b in blocks]),
        )


class FixedBlocks:
    """The linearisation-independent part of the program for one problem: dynamics, ends, cost, limits."""

    def __init__(self, problem: PlanningProblem, steps: int) -> None:
        self.dt = dt = float(problem.dt)
        tasks = problem.vehicles
        count, dim = len(tasks), problem.dim
        self.layout = layout = Layout(count, steps, dim)
        v, t = (a.ravel() for a in np.meshgrid(np.arange(count), np.arange(steps), indexing="ij"))
        columns = [layout.position(v, t + 1), layout.position(v, t), layout.velocity(v, t), layout.velocity(v, t + 1)]
        index = np.stack(columns, axis=-1).reshape(-1, 4)
        trapezoid = Triplets.of(index, np.array([1.0, -1.0, -dt / 2.0, -dt / 2.0]), np.zeros(index.shape[0]))
        vehicle = np.arange(count)
        ends = np.stack([np.concatenate([x.start, x.start_velocity, x.goal, x.goal_velocity]) for x in tasks])
        end_columns = [
            layout.position(vehicle, 0), layout.velocity(vehicle, 0),
            layout.position(vehicle, steps), layout.velocity(vehicle, steps),
        ]
        end_index = np.concatenate(end_columns, axis=1).reshape(-1, 1)
        self.equalities = Triplets.concatenate([trapezoid, Triplets.of(end_index, np.ones(1), ends.ravel())])
        # P = (2 / δt²) Σ_t (e_{t+1} - e_t)(e_{t+1} - e_t)ᵀ per vehicle and axis, upper triangle.
        now, later = layout.velocity(v, t).ravel(), layout.velocity(v, t + 1).ravel()
        scale = 2.0 / (dt * dt)
        rows = np.concatenate([now, later, now])
        cols = np.concatenate([now, later, later])
        values = np.repeat([scale, scale, -scale], now.shape[0])
        self.hessian = (rows, cols, values)
        self.max_speed = np.array([x.max_speed for x in tasks])
        self.max_acceleration = np.array([x.max_acceleration for x in tasks])
        lower, upper = problem.arena_lower, problem.arena_upper
        bounds = [arena_bounds(lower, upper, x.start, x.goal, x.max_acceleration, self.dt) for x in tasks]
        #: Bounds on the samples, (M, dim) m each.
        self.lower = np.stack([b[0] for b in bounds])
        self.upper = np.stack([b[1] for b in bounds])

    def box(self, reference: np.ndarray | None, trust: float) -> tuple[np.ndarray, np.ndarray]:
        """Bounds (M, N+1, dim) m on every sample r_t: the arena (shrunk,
        :func:`~formation_gym.planners.optimal.tube.arena_bounds`), intersected, when ``reference`` is given, with
        the trust region |r_t - r̄_t| <= ``trust`` per axis about the reference clipped into the arena (so the box
        is never empty)."""
        shape = (self.layout.vehicles, self.layout.steps + 1, self.layout.dim)
        low = np.broadcast_to(self.lower[:, None], shape)
        high = np.broadcast_to(self.upper[:, None], shape)
        if reference is None:
            return low, high
        centre = np.clip(reference, low, high)
        return np.maximum(low, centre - trust), np.minimum(high, centre + trust)

    def bound_blocks(self, low: np.ndarray, high: np.ndarray) -> tuple[Triplets, Triplets, int]:
        """Rows of the position box on the interior samples (nonnegative cone; r_0 and r_N are fixed), the speed
        and acceleration cones of every sample and step, and the cone count."""
        layout, dim, steps = self.layout, self.layout.dim, self.layout.steps
        grid = np.meshgrid(np.arange(layout.vehicles), np.arange(1, steps), np.arange(dim), indexing="ij")
        v, t, k = (a.ravel() for a in grid)
        index = layout.position(v, t)[np.arange(v.shape[0]), k][:, None]
        box = Triplets.concatenate(
            [Triplets.of(index, -np.ones(1), -low[v, t, k]), Triplets.of(index, np.ones(1), high[v, t, k])]
        )
        vs, ts = (a.ravel() for a in np.meshgrid(np.arange(layout.vehicles), np.arange(steps + 1), indexing="ij"))
        va, ta = (a.ravel() for a in np.meshgrid(np.arange(layout.vehicles), np.arange(steps), indexing="ij"))
        count = vs.shape[0] + va.shape[0]
        # Cone c occupies rows (dim + 1) c .. (dim + 1) c + dim: s = [limit; w] with w = ṙ_t or ṙ_{t+1} - ṙ_t.
        base = (dim + 1) * np.arange(count)
        speed_rows = (base[: vs.shape[0], None] + 1 + np.arange(dim)).ravel()
        acc_rows = (base[vs.shape[0] :, None] + 1 + np.arange(dim)).ravel()
        rhs = np.zeros(count * (dim + 1))
        rhs[base] = np.concatenate([self.max_speed[vs], self.max_acceleration[va] * self.dt])
        cones = Triplets(
            np.concatenate([speed_rows, acc_rows, acc_rows]),
            np.concatenate([layout.velocity(vs, ts), layout.velocity(va, ta + 1), layout.velocity(va, ta)]).ravel(),
            np.concatenate([-np.ones(speed_rows.shape[0]), -np.ones(acc_rows.shape[0]), np.ones(acc_rows.shape[0])]),
            rhs,
        )
        return box, cones, count


def _row_blocks(layout: Layout, rows: Rows) -> Triplets:
    """-n·r^i_t + n·r^j_t - σ <= -b at t and at t + 1 (``b - A x >= 0``), one slack column per row."""
    count = rows.count
    two = rows.second >= 0
    blocks = []
    for shift in (0, 1):
        slack = layout.size + 2 * np.arange(count) + shift
        own = layout.position(rows.first, rows.step + shift)
        other = layout.position(np.where(two, rows.second, 0), rows.step + shift)
        cols = np.hstack([own, other, slack[:, None]])
        values = np.hstack([-rows.normal, rows.normal * two[:, None], -np.ones((count, 1))])
        present = np.broadcast_to(two[:, None], other.shape)
        used = np.hstack([np.ones(own.shape, bool), present, np.ones((count, 1), bool)])
        local = np.broadcast_to(np.arange(count)[:, None], cols.shape)
        blocks.append(Triplets(local[used], cols[used], values[used], -rows.offset))
    slack = layout.size + np.arange(2 * count)
    blocks.append(Triplets(np.arange(2 * count), slack, -np.ones(2 * count), np.zeros(2 * count)))
    return Triplets.concatenate(blocks)


@dataclasses.dataclass(frozen=True)
class Program:
    """One step's program: A x + s = b with s in [zero cone (``zero`` rows), nonnegative cone (``inequalities``
    rows), ``cones`` second-order cones of dimension dim + 1], cost ½ xᵀPx + qᵀx (P as upper-triangle COO)."""

    matrix: Triplets
    hessian: tuple[np.ndarray, np.ndarray, np.ndarray]
    linear: np.ndarray
    zero: int
    inequalities: int
    cones: int
    size: int


def assemble(fixed: FixedBlocks, rows: Rows, box: tuple[np.ndarray, np.ndarray], penalty: float) -> Program:
    """The program with the linearised ``rows`` (slack price ``penalty`` per m) and the position ``box``
    (low, high (M, N+1, dim) m, from :meth:`FixedBlocks.box`)."""
    layout = fixed.layout
    bounds, cones, cone_count = fixed.bound_blocks(*box)
    nonnegative = Triplets.concatenate([_row_blocks(layout, rows), bounds])
    linear = np.concatenate([np.zeros(layout.size), np.full(2 * rows.count, penalty)])
    return Program(
        Triplets.concatenate([fixed.equalities, nonnegative, cones]), fixed.hessian, linear,
        fixed.equalities.rhs.shape[0], nonnegative.rhs.shape[0], cone_count, layout.size + 2 * rows.count,
    )

"""The thesis double-integrator program shared by OPT* (mixed-integer) and IRRTOPT* (convex), in cvxpy.

Per vehicle i, steps t = 0..N with δt (thesis ch. 7):

    x_{t+1} = A x_t + B u_t,  A = [[I, δt I], [0, I]],  B = [[δt²/2 I], [δt I]],  x = [r; ṙ], u = r̈
    r_0, ṙ_0 and r_N, ṙ_N fixed;  lower + e <= r_t <= upper - e (arena, see :func:`~formation_gym.planners.optimal.tube.arena_bounds`)
    ||ṙ_t||_2 <= ṙ_max (t = 0..N),  ||u_t||_2 <= r̈_max (t = 0..N-1)

Objective of derivative order k (k = 0 OPTACC, 1 OPTDACC, 2 OPTDDACC), with
Δ the forward difference over t:

    J_k = Σ_t ||Δ^k u_t||_2² / δt^{2k}

For k = 0 this is the thesis's Σ ||u_t||² (5.996 at δt = 1 s in the thesis
scenario). Dividing by δt^k makes Δ^k u / δt^k the finite-difference jerk
(k = 1, m/s³) or snap (k = 2, m/s⁴), so J_k is "Σ of squared derivative
samples" in the same sense for every k; it is not multiplied by δt (not an
integral), to keep OPTACC equal to the thesis number.

``NormModel.POLYGONAL`` is the MILP variant: the objective becomes
Σ ||Δ^k u_t||_1 / δt^k and the two 2-norm bounds become inscribed polytopes
(:mod:`.polytopes`), so a MILP solution also meets the 2-norm bounds.
"""

from __future__ import annotations

import dataclasses

import cvxpy as cp
import numpy as np

from formation_gym.planners.optimal.orders import DerivativeOrder, NormModel
from formation_gym.planners.optimal.polytopes import inscribed_norm_polytope


#: Sides of the 2D polygon that replaces a 2-norm bound in the MILP variant (cos(π/16) = 0.981 of the bound kept).
NORM_POLYGON_SIDES = 16


@dataclasses.dataclass(frozen=True)
class VehicleVariables:
    """cvxpy variables of one vehicle: r (N+1, dim) m, ṙ (N+1, dim) m/s, u = r̈ (N, dim) m/s²."""

    position: cp.Variable
    velocity: cp.Variable
    acceleration: cp.Variable

    @classmethod
    def create(cls, steps: int, dim: int) -> VehicleVariables:
        return cls(cp.Variable((steps + 1, dim)), cp.Variable((steps + 1, dim)), cp.Variable((steps, dim)))


def dynamics(x: VehicleVariables, dt: float) -> list[cp.Constraint]:
    """r_{t+1} = r_t + δt ṙ_t + δt²/2 u_t and ṙ_{t+1} = ṙ_t + δt u_t for t = 0..N-1."""
    r, v, u = x.position, x.velocity, x.acceleration
    return [r[1:] == r[:-1] + dt * v[:-1] + (dt * dt / 2.0) * u, v[1:] == v[:-1] + dt * u]


def end_states(
    x: VehicleVariables, start: object, start_velocity: object, goal: object, goal_velocity: object
) -> list[cp.Constraint]:
    """r_0, ṙ_0, r_N, ṙ_N fixed (arrays or cvxpy Parameters of shape (dim,))."""
    r, v = x.position, x.velocity
    return [r[0] == start, v[0] == start_velocity, r[-1] == goal, v[-1] == goal_velocity]


def norm_bound(rows: cp.Expression, bound: object, model: NormModel) -> list[cp.Constraint]:
    """||row||_2 <= bound for every row of ``rows`` (n, dim), exactly (SOC) or by an inscribed polytope."""
    if model is NormModel.SECOND_ORDER_CONE:
        return [cp.norm(rows, 2, axis=1) <= bound]
    directions, scale = inscribed_norm_polytope(rows.shape[1], NORM_POLYGON_SIDES)
    return [rows @ directions.T <= scale * bound]


def limits(
    x: VehicleVariables, max_speed: object, max_acceleration: object, lower: object, upper: object, model: NormModel
) -> list[cp.Constraint]:
    """Arena box on r_t (bounds: (dim,) arrays, or (N+1, dim) Parameters), ||ṙ_t|| <= ṙ_max, ||u_t|| <= r̈_max."""
    r = x.position
    rows = [b if isinstance(b, cp.Expression) else np.broadcast_to(b, r.shape) for b in (lower, upper)]
    return [
        r >= rows[0],
        r <= rows[1],
        *norm_bound(x.velocity, max_speed, model),
        *norm_bound(x.acceleration, max_acceleration, model),
    ]


def differenced(u: cp.Expression, order: DerivativeOrder) -> cp.Expression:
    """Δ^k u over the time axis, (N - k, dim)."""
    for _ in range(int(order)):
        u = u[1:] - u[:-1]
    return u


def objective(x: VehicleVariables, order: DerivativeOrder, dt: float, model: NormModel) -> cp.Expression:
    """J_k = Σ ||Δ^k u_t||² / δt^{2k} (SOC) or Σ ||Δ^k u_t||_1 / δt^k (POLYGONAL)."""
    d = differenced(x.acceleration, order)
    if model is NormModel.SECOND_ORDER_CONE:
        return cp.sum_squares(d) / dt ** (2 * int(order))
    return cp.sum(cp.abs(d)) / dt ** int(order)

"""Solving one SCP program (:mod:`.program`) on Clarabel's own Python API.

The program is handed over in the order it is built (vehicle after vehicle,
then the slacks); Clarabel orders the KKT system (AMD) itself. Only the pairs
that are close now are coupled (:mod:`.planner`), and on such programs the
order as built fills in no more than any shuffled one (within 2 % on the
bench cases), so no other order is tried.
"""

from __future__ import annotations

import dataclasses
import enum

import numpy as np
import scipy.sparse as sp

from formation_gym.planners.scp.program import Layout, Program

#: Clarabel's absolute and relative duality-gap tolerance (its default 1e-8 costs 1-4 more interior-point
#: iterations; the SCP's own convergence tolerance is 1e-2). Feasibility keeps its default 1e-8.
GAP_TOLERANCE = 1e-6


class StepStatus(enum.Enum):
    """How one Clarabel solve ended, as the planner needs to know it."""

    SOLVED = "solved"
    INFEASIBLE = "infeasible"
    TIME_LIMIT = "time_limit"
    FAILED = "failed"


@dataclasses.dataclass(frozen=True)
class StepResult:
    """One SCP step: status, u (M, N, dim) m/s² (None unless solved), Clarabel's status text, its solve time (s)."""

    status: StepStatus
    accelerations: np.ndarray | None
    solver_status: str
    solve_time_s: float


def solve_step(
    layout: Layout, dt: float, program: Program, time_limit_s: float | None, *, refine: bool = False
) -> StepResult:
    """Solve ``program`` (variables laid out by ``layout``, step δt = ``dt`` s) on Clarabel.

    ``refine`` turns on Clarabel's iterative refinement (off by default: it
    costs a third of the solve time and the iterate is certified anyway).
    """
    import clarabel

    cone_list = [clarabel.ZeroConeT(program.zero), clarabel.NonnegativeConeT(program.inequalities)]
    cone_list += [clarabel.SecondOrderConeT(layout.dim + 1)] * program.cones
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.iterative_refinement_enable = refine
    settings.tol_gap_abs = settings.tol_gap_rel = GAP_TOLERANCE
    if time_limit_s is not None:
        settings.time_limit = max(time_limit_s, 1e-3)
    whole, size = program.matrix, program.size
    total = whole.rhs.shape[0]
    a = sp.csc_matrix((whole.values, (whole.rows, whole.cols)), shape=(total, size))
    hessian_rows, hessian_cols, hessian_values = program.hessian
    upper = (np.minimum(hessian_rows, hessian_cols), np.maximum(hessian_rows, hessian_cols))
    p = sp.csc_matrix((hessian_values, upper), shape=(size, size))
    solution = clarabel.DefaultSolver(p, program.linear, a, whole.rhs, cone_list, settings).solve()
    status = solution.status
    text = str(status).split(".")[-1]
    if status in (clarabel.SolverStatus.Solved, clarabel.SolverStatus.AlmostSolved):
        velocities = layout.velocities(np.asarray(solution.x))
        return StepResult(StepStatus.SOLVED, np.diff(velocities, axis=1) / dt, text, solution.solve_time)
    if status in (clarabel.SolverStatus.PrimalInfeasible, clarabel.SolverStatus.AlmostPrimalInfeasible):
        return StepResult(StepStatus.INFEASIBLE, None, text, solution.solve_time)
    if status == clarabel.SolverStatus.MaxTime:
        return StepResult(StepStatus.TIME_LIMIT, None, text, solution.solve_time)
    return StepResult(StepStatus.FAILED, None, text, solution.solve_time)

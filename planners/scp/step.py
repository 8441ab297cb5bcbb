"""Solving one SCP program (:mod:`.program`) on Clarabel's own Python API, with a choice of input order.

Clarabel factors its KKT system after an AMD ordering whose fill depends on the
order the program is given in: on a coupled formation one program's factor is
now and then twice as full (and its solve 5-8x slower) in the order as built as
in almost any shuffled order. So up to ``ORDERINGS`` orders are set up (a
symbolic factorisation each, about a tenth of a solve) and the sparsest is
solved; an order within ``ACCEPT_FILL_GROWTH`` of the fill the planning call has
learnt (:class:`OrderingMemory`) is taken at once, so usually one set-up is made.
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
#: Input orders probed per solve at most.
ORDERINGS = 4
#: Orders probed at the first step, which sets the reference fill.
FIRST_ORDERINGS = 2
#: An order is taken at once when its factor is at most this many times as full (nonzeros of L per nonzero
#: of the KKT matrix) as the reference of :class:`OrderingMemory`.
ACCEPT_FILL_GROWTH = 1.25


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


class OrderingMemory:
    """What the earlier steps of one planning call learnt about input orders.

    Attributes:
        ratio: The reference fill ratio nnz(L) / nnz(KKT): that of the order taken at the last step, unless it
            exceeded ``ACCEPT_FILL_GROWTH`` times the reference before (then that one is kept, so that one
            unlucky step does not make the next accept a poor order). Fill grows slowly as rows accumulate.
        candidate: The order taken at the last step, probed first at the next one.
    """

    def __init__(self) -> None:
        self.ratio: float | None = None
        self.candidate = 0


def _order(candidate: int, columns: int, zero: int, nonnegative: int, rows: int) -> tuple[np.ndarray, np.ndarray]:
    """New index of every variable and row under input order ``candidate`` (0: as built; k: a shuffle seeded
    with k of the variables and of the rows inside the zero and nonnegative cones; cone rows stay in place)."""
    if candidate == 0:
        return np.arange(columns), np.arange(rows)
    rng = np.random.default_rng(candidate)
    inside = [rng.permutation(zero), zero + rng.permutation(nonnegative), np.arange(zero + nonnegative, rows)]
    row_order = np.concatenate(inside)
    return rng.permutation(columns), row_order


def solve_step(
    layout: Layout, dt: float, program: Program, time_limit_s: float | None, memory: OrderingMemory,
    *, refine: bool = False,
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
    hessian_rows, hessian_cols, hessian_values = program.hessian
    chosen = None
    probes = ORDERINGS if memory.ratio is not None else FIRST_ORDERINGS
    for candidate in [memory.candidate] + [k for k in range(ORDERINGS) if k != memory.candidate][: probes - 1]:
        column_index, row_index = _order(candidate, size, program.zero, program.inequalities, total)
        a = sp.csc_matrix((whole.values, (row_index[whole.rows], column_index[whole.cols])), shape=(total, size))
        i, j = column_index[hessian_rows], column_index[hessian_cols]
        p = sp.csc_matrix((hessian_values, (np.minimum(i, j), np.maximum(i, j))), shape=(size, size))
        rhs, cost = np.empty(total), np.empty(size)
        rhs[row_index], cost[column_index] = whole.rhs, program.linear
        solver = clarabel.DefaultSolver(p, cost, a, rhs, cone_list, settings)
        info = solver.get_info().linsolver
        ratio = info.nnzL / max(info.nnzA, 1)
        if chosen is None or ratio < chosen[0]:
            chosen = (ratio, solver, column_index, candidate)
        if memory.ratio is not None and ratio <= ACCEPT_FILL_GROWTH * memory.ratio:
            break
    ratio, solver, column_index, memory.candidate = chosen
    if memory.ratio is None or ratio <= ACCEPT_FILL_GROWTH * memory.ratio:
        memory.ratio = ratio
    solution = solver.solve()
    status = solution.status
    text = str(status).split(".")[-1]
    if status in (clarabel.SolverStatus.Solved, clarabel.SolverStatus.AlmostSolved):
        velocities = layout.velocities(np.asarray(solution.x)[column_index])
        return StepResult(StepStatus.SOLVED, np.diff(velocities, axis=1) / dt, text, solution.solve_time)
    if status in (clarabel.SolverStatus.PrimalInfeasible, clarabel.SolverStatus.AlmostPrimalInfeasible):
        return StepResult(StepStatus.INFEASIBLE, None, text, solution.solve_time)
    if status == clarabel.SolverStatus.MaxTime:
        return StepResult(StepStatus.TIME_LIMIT, None, text, solution.solve_time)
    return StepResult(StepStatus.FAILED, None, text, solution.solve_time)

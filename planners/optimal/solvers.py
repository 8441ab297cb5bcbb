"""Running a cvxpy problem on a named solver and reading back a typed outcome, never a bare solver exception.

``BRANCH_AND_BOUND`` is this package's disjunctive search (:mod:`.branch_and_bound`) with Clarabel on the
node relaxations; :func:`search_outcome` reads its result the same way.

SCIP's statuses come from pyscipopt (``solver_stats.extra_stats``), because
cvxpy maps both "gaplimit" (optimal to the requested gap) and "timelimit" to
``optimal_inaccurate``: here the first is OPTIMAL (with its gap) and the second
FEASIBLE with the incumbent, or TIME_LIMIT without one.
"""

from __future__ import annotations

import dataclasses
import enum
import functools
import importlib.util
import math
import os
import sys
import time
import warnings

from formation_gym.planners.optimal.branch_and_bound import SearchOutcome, SearchStatus
from formation_gym.planners.result import PlanStatus


class Solver(enum.Enum):
    """Solvers the OPT*/IRRTOPT* planners name explicitly, with the pip package that provides each."""

    SCIP = "scip"
    HIGHS = "highs"
    CLARABEL = "clarabel"
    BRANCH_AND_BOUND = "bnb"

    @property
    def cvxpy_name(self) -> str:
        """The cvxpy solver that does the work (Clarabel for the branch-and-bound's nodes)."""
        return "CLARABEL" if self is Solver.BRANCH_AND_BOUND else self.name

    @property
    def label(self) -> str:
        """The name a plan reports (``Plan.solver``)."""
        return "BNB+CLARABEL" if self is Solver.BRANCH_AND_BOUND else self.name

    @property
    def pip_package(self) -> str:
        return {Solver.SCIP: "pyscipopt", Solver.HIGHS: "highspy"}.get(self, "clarabel")


@dataclasses.dataclass(frozen=True)
class SolveOutcome:
    """What one solve gave: status, objective (solver's), relative gap, reason, wall time (s)."""

    status: PlanStatus
    objective: float | None
    gap: float | None
    reason: str
    wall_time_s: float

    @property
    def has_solution(self) -> bool:
        return self.status.ok


def missing(solver: Solver) -> str | None:
    """None when cvxpy and ``solver`` are importable, else the reason naming the pip package."""
    if importlib.util.find_spec("cvxpy") is None:
        return "cvxpy is not installed; pip install cvxpy"
    import cvxpy as cp

    if solver.cvxpy_name not in cp.installed_solvers():
        return f"{solver.cvxpy_name} is not available to cvxpy; pip install {solver.pip_package}"
    return None


@functools.lru_cache(maxsize=None)
def _quiet_highs_banner() -> None:
    """Create the process's first ``highspy.Highs`` with fd 1 silenced.

    HiGHS writes a copyright banner to the C stdout the first time an instance
    is created in a process, whatever its options; that line would break the
    bench's JSON-lines output. Later instances print nothing.
    """
    import highspy

    sys.stdout.flush()
    saved, null = os.dup(1), os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        highspy.Highs()
    finally:
        os.dup2(saved, 1)
        os.close(null)
        os.close(saved)


def solve(
    problem: object, solver: Solver, *, gap: float | None = None, time_limit_s: float | None = None, ignore_dpp: bool = False
) -> SolveOutcome:
    """Solve the cvxpy ``problem`` with ``solver``; ``gap`` is the relative MIP gap, ``time_limit_s`` in s.

    ``ignore_dpp`` canonicalises the problem afresh (Parameters read as constants), for problems whose DPP
    compile costs more than it saves.
    """
    import cvxpy as cp

    options: dict[str, object] = {"ignore_dpp": True} if ignore_dpp else {}
    if solver is Solver.SCIP:
        params: dict[str, float] = {}
        if gap is not None:
            params["limits/gap"] = gap
        if time_limit_s is not None:
            params["limits/time"] = time_limit_s
        options["scip_params"] = params
    elif solver is Solver.HIGHS:
        _quiet_highs_banner()
        if gap is not None:
            options["mip_rel_gap"] = gap
        if time_limit_s is not None:
            options["time_limit"] = time_limit_s
    start = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            problem.solve(solver=solver.cvxpy_name, **options)
    except cp.error.SolverError as exc:
        wall = time.perf_counter() - start
        if time_limit_s is not None and wall >= 0.9 * time_limit_s:
            # cvxpy raises (rather than returning a status) when a limit stops a solver before any incumbent.
            reason = f"{solver.cvxpy_name}: time limit {time_limit_s:.3g} s before any incumbent"
            return SolveOutcome(PlanStatus.TIME_LIMIT, None, None, reason, wall)
        return SolveOutcome(PlanStatus.SOLVER_ERROR, None, None, f"{solver.cvxpy_name}: {exc}", wall)
    wall = time.perf_counter() - start
    if solver is Solver.SCIP:
        return _scip_outcome(problem, wall, time_limit_s)
    return _generic_outcome(problem, solver, wall)


def search_outcome(found: SearchOutcome, wall: float) -> SolveOutcome:
    """The typed outcome of a :func:`~.branch_and_bound.branch_and_bound` search that took ``wall`` s."""
    has_solution = found.x is not None
    if found.status is SearchStatus.OPTIMAL:
        return SolveOutcome(PlanStatus.OPTIMAL, found.objective, found.gap, "", wall)
    if found.status is SearchStatus.INFEASIBLE:
        return SolveOutcome(PlanStatus.INFEASIBLE, None, None, "branch-and-bound: every branch is infeasible", wall)
    if found.status is SearchStatus.TIME_LIMIT:
        if has_solution:
            reason = f"branch-and-bound time limit; incumbent with gap {found.gap:.3g}"
            return SolveOutcome(PlanStatus.FEASIBLE, found.objective, found.gap, reason, wall)
        return SolveOutcome(PlanStatus.TIME_LIMIT, None, None, "branch-and-bound time limit before any incumbent", wall)
    if has_solution:
        return SolveOutcome(PlanStatus.FEASIBLE, found.objective, None, f"branch-and-bound: {found.reason}", wall)
    return SolveOutcome(PlanStatus.SOLVER_ERROR, None, None, f"branch-and-bound: {found.reason}", wall)


def _scip_outcome(problem: object, wall: float, time_limit_s: float | None) -> SolveOutcome:
    stats = problem.solver_stats.extra_stats
    if not isinstance(stats, dict) or "scip_status" not in stats or "model" not in stats:
        return _scip_outcome_from_cvxpy_status(problem, wall, time_limit_s)
    scip_status = stats["scip_status"]
    model = stats["model"]
    has_solution = model.getNSols() > 0 and problem.value is not None and math.isfinite(problem.value)
    gap = float(model.getGap()) if has_solution else None
    if scip_status in ("optimal", "gaplimit") and has_solution:
        return SolveOutcome(PlanStatus.OPTIMAL, float(problem.value), gap, "", wall)
    if scip_status == "infeasible":
        return SolveOutcome(PlanStatus.INFEASIBLE, None, None, "SCIP proved the problem infeasible", wall)
    if scip_status == "timelimit":
        if has_solution:
            return SolveOutcome(
                PlanStatus.FEASIBLE, float(problem.value), gap, f"SCIP time limit; incumbent with gap {gap:.3g}", wall
            )
        return SolveOutcome(PlanStatus.TIME_LIMIT, None, None, "SCIP time limit before any incumbent", wall)
    return SolveOutcome(PlanStatus.SOLVER_ERROR, None, None, f"SCIP status {scip_status!r}", wall)


def _scip_outcome_from_cvxpy_status(problem: object, wall: float, time_limit_s: float | None) -> SolveOutcome:
    """SCIP's outcome from cvxpy's status alone. cvxpy before 1.8 (the newest on Python 3.10) hands out
    neither SCIP's status nor its model and reports both SCIP's gap limit and its time limit as
    ``optimal_inaccurate``; a solve that ended well before its time limit stopped at the gap limit, i.e.
    optimal within the configured relative gap (whose attained value is then unknown)."""
    import cvxpy as cp

    value = problem.value
    stopped_early = time_limit_s is None or wall < 0.9 * time_limit_s
    if problem.status == cp.OPTIMAL_INACCURATE and value is not None and math.isfinite(value) and stopped_early:
        return SolveOutcome(PlanStatus.OPTIMAL, float(value), None, "", wall)
    return _generic_outcome(problem, Solver.SCIP, wall)


def _generic_outcome(problem: object, solver: Solver, wall: float) -> SolveOutcome:
    import cvxpy as cp

    status = problem.status
    value = problem.value
    has_solution = value is not None and math.isfinite(value)
    gap: float | None = None
    if solver is Solver.HIGHS and has_solution:
        mip_gap = getattr(problem.solver_stats.extra_stats, "mip_gap", None)
        gap = float(mip_gap) if mip_gap is not None and math.isfinite(mip_gap) else None
    if status == cp.OPTIMAL:
        return SolveOutcome(PlanStatus.OPTIMAL, float(value), gap, "", wall)
    if status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
        return SolveOutcome(PlanStatus.INFEASIBLE, None, None, f"{solver.cvxpy_name} reports {status}", wall)
    if status in (cp.USER_LIMIT, cp.OPTIMAL_INACCURATE):
        if has_solution:
            note = "time limit" if status == cp.USER_LIMIT else "inaccurate solution"
            return SolveOutcome(PlanStatus.FEASIBLE, float(value), gap, f"{solver.cvxpy_name} {note}", wall)
        return SolveOutcome(PlanStatus.TIME_LIMIT, None, None, f"{solver.cvxpy_name} limit before any solution", wall)
    return SolveOutcome(PlanStatus.SOLVER_ERROR, None, None, f"{solver.cvxpy_name} status {status!r}", wall)

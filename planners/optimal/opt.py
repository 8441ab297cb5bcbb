"""OPTACC, OPTDACC, OPTDDACC: the thesis's mixed-integer planners (thesis ch. 7), 1 or N vehicles.

One builder, parametrised by the derivative order k (:mod:`.program`):

    min Σ_i J_k(u^i)  s.t.  double-integrator dynamics, fixed end states, arena,
                            ||ṙ^i_t|| <= ṙ_max, ||u^i_t|| <= r̈_max,
                            avoidance of every box / polygon inflated by
                            the body radius + d_l, d_l = (ṙ_max δt / 2) sin(π/4),
                            pairwise separation disjunction with d_ij = (ṙ^i_max + ṙ^j_max) δt

(:mod:`.disjunctions`). Solvers, all exact to the relative ``gap`` (default
1e-4, MOSEK's default):

* ``"bnb"`` (default): the disjunctive branch-and-bound of
  :mod:`.branch_and_bound` on the mixed-integer SOCP as written (each node a
  convex QP with cone constraints on Clarabel, branching on which face of an obstacle or pair holds);
* ``"scip"`` (pyscipopt): the same MISOCP as big-M rows with binaries;
* ``"highs"``: the MILP variant (L1 objective, inscribed polygonal norm bounds).

``formulation`` chooses the disjunctions: ``"tight"`` (default; dropped where
the reach sets prove them implied, one M per row) or ``"reference"`` (every
step and face, one global M: the earlier model, kept for comparison); both
have the same feasible set. ``Plan.objective`` is always the squared J_k of the
returned trajectory (for the MILP variant too, so the two are comparable);
``details["solver_objective"]`` is what the solver minimised and ``Plan.gap``
refers to that. OPTIMAL means optimal to ``gap``.

Formations: ``coordination`` CENTRALISED solves one joint problem (the thesis);
PRIORITISED and DISTRIBUTED (:mod:`.coordination`) solve one single-vehicle
problem per vehicle with the others' plans as moving obstacles (cvxpy
Parameters, so a re-solve in a later round only swaps numbers).
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from formation_gym.errors import PlannerOptionError
from formation_gym.planners.base import register
from formation_gym.planners.optimal.coordination import Coordination, VehicleSolution, distributed, prioritised
from formation_gym.planners.optimal.disjunctions import Formulation
from formation_gym.planners.optimal.horizon import reject_waypoints, step_count
from formation_gym.planners.optimal.orders import DerivativeOrder, NormModel
from formation_gym.planners.optimal.solvers import Solver, missing
from formation_gym.planners.problem import PlanningProblem
from formation_gym.planners.result import Plan, PlanStatus
from formation_gym.planners.verify import verified

#: Default relative optimality gap (MOSEK's default).
DEFAULT_GAP = 1e-4


@dataclasses.dataclass(frozen=True)
class OptOptions:
    """Options of an OPT* planner.

    Attributes:
        order: Minimised derivative order k (ACC, DACC, DDACC).
        solver: BRANCH_AND_BOUND or SCIP (MISOCP), or HIGHS (MILP variant).
        gap: Relative optimality gap at which the solver stops.
        formulation: TIGHT (reach-pruned disjunctions, a big-M per row) or REFERENCE (every step, one big-M).
        big_m: One big-M for every row, m (SCIP/HiGHS only); None -> per row (TIGHT) or
            :func:`~.disjunctions.default_big_m` (REFERENCE); the thesis used 1e6 (``THESIS_BIG_M``).
        circle_sides: Edges of the polygon circumscribing each inflated disc.
        coordination: How N vehicles are planned (see :mod:`.coordination`).
        rounds: Round limit of DISTRIBUTED planning.
    """

    order: DerivativeOrder
    solver: Solver = Solver.BRANCH_AND_BOUND
    gap: float = DEFAULT_GAP
    formulation: Formulation = Formulation.TIGHT
    big_m: float | None = None
    circle_sides: int = 8
    coordination: Coordination = Coordination.CENTRALISED
    rounds: int = 3

    def __post_init__(self) -> None:
        object.__setattr__(self, "solver", _enum(Solver, self.solver, "solver"))
        object.__setattr__(self, "coordination", _enum(Coordination, self.coordination, "coordination"))
        object.__setattr__(self, "formulation", _enum(Formulation, self.formulation, "formulation"))
        if self.solver not in (Solver.BRANCH_AND_BOUND, Solver.SCIP, Solver.HIGHS):
            raise PlannerOptionError(
                "solver", self.solver, "OPT* runs on 'bnb' or 'scip' (MISOCP), or 'highs' (MILP variant)"
            )
        if not 0.0 <= self.gap < 1.0:
            raise PlannerOptionError("gap", self.gap, "must be a relative gap in [0, 1)")
        if self.big_m is not None and not self.big_m > 0:
            raise PlannerOptionError("big_m", self.big_m, "must be > 0 (or None for the arena-derived value)")
        if self.circle_sides < 3:
            raise PlannerOptionError("circle_sides", self.circle_sides, "a polygon needs at least 3 sides")
        if self.rounds < 1:
            raise PlannerOptionError("rounds", self.rounds, "must be >= 1")

    @property
    def norm_model(self) -> NormModel:
        return NormModel.POLYGONAL if self.solver is Solver.HIGHS else NormModel.SECOND_ORDER_CONE


def _enum(kind: type, value: object, field: str) -> object:
    if isinstance(value, kind):
        return value
    try:
        return kind(value)
    except ValueError:
        choices = ", ".join(repr(member.value) for member in kind)
        raise PlannerOptionError(field, value, f"must be one of {choices}") from None


class OptPlanner:
    """OPT* for one derivative order; see the module docstring for the maths."""

    def __init__(self, order: DerivativeOrder, **options: object) -> None:
        self.options = OptOptions(order=order, **options)
        self.name = "opt" + "d" * int(order) + "acc"

    def plan(self, problem: PlanningProblem, *, seed: int = 0, time_limit_s: float | None = None) -> Plan:
        """Solve OPT* for ``problem`` (``seed`` unused: the method is deterministic)."""
        start = time.perf_counter()
        reject_waypoints(problem, self.name)
        step_count(problem, self.name)
        absent = missing(self.options.solver)
        if absent is not None:
            return Plan.failure(
                PlanStatus.SOLVER_NOT_INSTALLED, method=self.name, solver=self.options.solver.label,
                solve_time_s=time.perf_counter() - start, reason=absent,
            )
        from formation_gym.planners.optimal.opt_program import OptProgram

        deadline = None if time_limit_s is None else start + time_limit_s
        count = len(problem.vehicles)
        if count == 1 or self.options.coordination is Coordination.CENTRALISED:
            program = OptProgram(problem, tuple(range(count)), (), self.options)
            outcome = program.solve(None if deadline is None else max(0.0, deadline - time.perf_counter()))
            solutions = program.solutions(outcome)
            rounds, failure = 1, None if solutions else outcome
        else:
            cache: dict[tuple[int, tuple[int, ...]], OptProgram] = {}

            def solve_one(vehicle: int, moving: dict[int, np.ndarray], left: float | None) -> VehicleSolution:
                key = (vehicle, tuple(sorted(moving)))
                if key not in cache:
                    cache[key] = OptProgram(problem, (vehicle,), key[1], self.options)
                program = cache[key]
                program.set_moving(moving)
                outcome = program.solve(left)
                found = program.solutions(outcome)
                if found:
                    return found[0]
                return VehicleSolution(outcome.status, None, float("inf"), reason=outcome.reason)

            if self.options.coordination is Coordination.PRIORITISED:
                result = prioritised(count, solve_one, deadline)
            else:
                result = distributed(count, solve_one, deadline, self.options.rounds)
            solutions, rounds = list(result.solutions), result.rounds
            failure = result.failure
            outcome = None
        elapsed = time.perf_counter() - start
        solver = self.options.solver.label
        if not solutions:
            return Plan.failure(failure.status, method=self.name, solver=solver, solve_time_s=elapsed, reason=failure.reason)
        gaps = [s.gap for s in solutions if s.gap is not None]
        proven = all(s.status is PlanStatus.OPTIMAL for s in solutions)
        joint = count == 1 or self.options.coordination is Coordination.CENTRALISED
        status = PlanStatus.OPTIMAL if proven and joint else PlanStatus.FEASIBLE
        reason = "; ".join(sorted({s.reason for s in solutions if s.reason}))
        if proven and not joint:
            reason = f"{self.options.coordination.value}: each vehicle optimal given the others' plans, not the formation"
        details = {"rounds": float(rounds), "vehicles": float(count)}
        if outcome is not None:
            details.update(program.details)
            details["solver_objective"] = outcome.objective if outcome.objective is not None else float("nan")
        plan = Plan(
            status, tuple(s.trajectory for s in solutions), self.name, solver, elapsed,
            objective=float(sum(s.objective for s in solutions)), gap=max(gaps) if gaps else None,
            reason=reason, details=details,
        )
        return verified(problem, plan)


@register("optacc")
def make_optacc(**options: object) -> OptPlanner:
    """OPTACC: min Σ ||u_t||²."""
    return OptPlanner(DerivativeOrder.ACC, **options)


@register("optdacc")
def make_optdacc(**options: object) -> OptPlanner:
    """OPTDACC: min Σ ||Δu_t||² / δt² (jerk)."""
    return OptPlanner(DerivativeOrder.DACC, **options)


@register("optddacc")
def make_optddacc(**options: object) -> OptPlanner:
    """OPTDDACC: min Σ ||Δ²u_t||² / δt⁴ (snap)."""
    return OptPlanner(DerivativeOrder.DDACC, **options)

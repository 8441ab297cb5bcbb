"""``scp``: sequential convex programming for formations (Augugliaro, Schoellig and D'Andrea, IROS 2012), with
the collision rows added incrementally, only where an iterate needs them (Chen, Cutler and How, 2015).

Per iteration, about the reference r̄ (the previous iterate; first: :mod:`.guess` along :mod:`.routes`):

1. measure every obstacle chord and pair chord of r̄ (:class:`~.linearise.KeepOut`);
2. activate the obstacle steps closer than k_v + √dim Δ (they stay active for the rest of the call) and
   the pair steps closer than their row distance d^row + ``pair_reach``, the row distance set by the
   reference's own inputs (:meth:`~.linearise.KeepOut.row_distance`); a pair step farther than
   d^row + ``pair_release`` is released again, so the program couples only the pairs that are close now;
3. solve the convex program of :mod:`.program` (Clarabel, :mod:`.step`) with the active rows linearised
   about r̄, each with a slack priced ``penalty`` per metre, so that a step is always solvable when the
   dynamics, end states and bounds are; each sample moves at most Δ per axis (the trust region), so an
   obstacle without rows cannot be reached in one step;
4. integrate the solver's u_t exactly (``from_accelerations``) and certify the result on every chord,
   active or not (:meth:`~.linearise.KeepOut.shortfall`).

The first step has no pair rows: it plans every vehicle alone around the obstacles, within the trust
region about the first reference, which is no flown trajectory (its lock-step timing puts every crossing
pair at its crossing point at once, where a row has no useful normal). Pair rows are linearised only about
flown iterates, whose inputs give the row distances. In the solo plan the side on which two vehicles pass
is an accident of their common timing (and of small offsets of their starts), so in the first step with
pair rows a pair that comes within ``TRAFFIC_RULE_FRACTION`` d^row passes by the traffic rule (both keep
right, :mod:`.linearise`); later steps keep the side their reference took.

Convergence: two consecutive certified iterates whose costs differ by at most ``tolerance`` (relative).
The run also ends at ``max_iterations`` or the time limit; the cheapest certified iterate is returned,
through :func:`~formation_gym.planners.verify.verified`, as FEASIBLE (a local optimum of the SCP, not a
proven global one). No certified iterate: NO_SOLUTION_FOUND (TIME_LIMIT when the time ran out).

Cost: J = Σ_v Σ_t ||u^v_t||², m²/s⁴ summed over steps: OPTACC's and IRRTOPTACC's J_0, so the three are
comparable on one problem; ``details["energy_integral"]`` is ∫||r̈||² dt = J δt (m²/s³).
"""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import time

import numpy as np

from formation_gym.errors import PlannerOptionError
from formation_gym.planners.base import register
from formation_gym.planners.optimal.horizon import reject_waypoints, step_count
from formation_gym.planners.problem import PlanningProblem
from formation_gym.planners.result import Plan, PlanStatus
from formation_gym.planners.scp.guess import initial_reference
from formation_gym.planners.scp.linearise import KeepOut, Rows
from formation_gym.planners.scp.program import FixedBlocks, assemble
from formation_gym.planners.scp.routes import first_routes
from formation_gym.planners.scp.step import StepResult, StepStatus, solve_step
from formation_gym.planners.trajectory import DiscreteDoubleIntegratorTrajectory
from formation_gym.planners.verify import verified

SOLVER_NAME = "CLARABEL"
#: In the first step with pair rows, a pair that the solo plan brings within this fraction of d^row passes by
#: the traffic rule (module docstring).
TRAFFIC_RULE_FRACTION = 0.5


@dataclasses.dataclass(frozen=True)
class ScpOptions:
    """Options of the SCP planner.

    Attributes:
        max_iterations: Most convex solves.
        tolerance: Relative cost change between two certified iterates at which the run has converged.
        penalty: λ, price of one metre of slack on a linearised row (cost units: Σ||u||², m²/s⁴).
        pair_reach: Pair rows are imposed where a pair's chord comes closer than d^row + ``pair_reach``, m
            (0: only where the reference breaks d^row; more rows couple the vehicles more, and the sparse
            factorisation of the program fills in quickly with coupling).
        pair_release: An active pair row is released where the pair's chord is farther than d^row +
            ``pair_release``, m (>= ``pair_reach``; None: never, every pair row stays for the rest of the call).
        allowance_margin: m, the pair row distance's margin over the reference's own relative arc allowance
            (:meth:`~.linearise.KeepOut.row_distance`; the worst case d_ij caps it).
        trust_region: Δ, m, per axis and step; None -> ṙ_max δt (the longest step).
        bend: Sideways bend of the first reference, m; None -> the largest pair distance d_ij (0 for one vehicle).
    """

    max_iterations: int = 30
    tolerance: float = 1e-2
    penalty: float = 1e3
    pair_reach: float = 0.2
    pair_release: float | None = 0.5
    allowance_margin: float = 0.1
    trust_region: float | None = None
    bend: float | None = None

    def __post_init__(self) -> None:
        if not (isinstance(self.max_iterations, int) and self.max_iterations >= 1):
            raise PlannerOptionError("max_iterations", self.max_iterations, "must be an integer >= 1")
        if not 0.0 < self.tolerance < 1.0:
            raise PlannerOptionError("tolerance", self.tolerance, "must be a relative change in (0, 1)")
        if not self.penalty > 0.0:
            raise PlannerOptionError("penalty", self.penalty, "must be > 0")
        for name in ("pair_reach", "allowance_margin", "trust_region", "bend"):
            value = getattr(self, name)
            if value is not None and not value >= 0.0:
                raise PlannerOptionError(name, value, "must be >= 0 m, or None")
        if self.pair_release is not None and not self.pair_release >= self.pair_reach:
            raise PlannerOptionError("pair_release", self.pair_release, "must be >= pair_reach (m), or None")


@dataclasses.dataclass(frozen=True)
class _Iterate:
    cost: float
    trajectories: tuple[DiscreteDoubleIntegratorTrajectory, ...]
    iteration: int


class ScpPlanner:
    """Sequential convex programming on Clarabel; see the module docstring."""

    name = "scp"

    def __init__(self, **options: object) -> None:
        self.options = ScpOptions(**options)

    def plan(self, problem: PlanningProblem, *, seed: int = 0, time_limit_s: float | None = None) -> Plan:
        """Plan every vehicle of ``problem`` jointly (``seed`` unused: the method is deterministic).

        Raises:
            PlanningProblemError: δt or the horizon is missing, or a vehicle has waypoints.
        """
        began = time.perf_counter()
        reject_waypoints(problem, self.name)
        steps = step_count(problem, self.name)
        if importlib.util.find_spec("clarabel") is None:
            reason = "Clarabel is not installed; pip install clarabel"
            return self._failure(PlanStatus.SOLVER_NOT_INSTALLED, began, reason)
        deadline = None if time_limit_s is None else began + time_limit_s
        keep = KeepOut(problem, steps)
        conflict = _end_conflict(problem, keep)
        if conflict:
            return self._failure(PlanStatus.INFEASIBLE, began, conflict)
        options = self.options
        fixed = FixedBlocks(problem, steps)
        dt = fixed.dt
        longest_step = max(v.max_speed for v in problem.vehicles) * dt
        trust = options.trust_region if options.trust_region is not None else longest_step
        reach = math.sqrt(problem.dim) * trust
        bend = options.bend if options.bend is not None else float(keep.distance.max(initial=0.0))
        reference = initial_reference(first_routes(problem, keep.obstacles, keep.keep_out), steps, bend)
        measure = keep.measure(reference, reach)
        active_pairs = np.zeros(measure.pair_gap.shape, dtype=bool)
        active_obstacles = np.zeros(measure.obstacle_gap.shape, dtype=bool)
        distance = np.broadcast_to(keep.distance[:, None], measure.pair_gap.shape)  # d^row (P, N) m, once flown
        best: _Iterate | None = None
        previous: float | None = None
        solve_time, note, iteration = 0.0, "iteration limit", 0
        for iteration in range(1, options.max_iterations + 1):
            left = None if deadline is None else deadline - time.perf_counter()
            if left is not None and left <= 0.0:
                note = "time limit"
                break
            active_obstacles |= keep.near_obstacles(measure, reach)
            if iteration > 1:  # the first step plans every vehicle alone (module docstring)
                if options.pair_release is not None:
                    active_pairs &= measure.pair_gap <= distance + options.pair_release
                active_pairs |= keep.near_pairs(measure, distance, options.pair_reach)
            rule = TRAFFIC_RULE_FRACTION if iteration == 2 else 0.0
            rows = keep.rows(reference, measure, distance, active_pairs, active_obstacles, rule_fraction=rule)
            step = self._step(fixed, rows, fixed.box(reference if trust else None, trust), left)
            if step.status is StepStatus.INFEASIBLE and trust:
                step = self._step(fixed, rows, fixed.box(None, trust), left)  # the trust region's fault?
            solve_time += step.solve_time_s
            if step.status is StepStatus.INFEASIBLE:
                reason = "the end states cannot be joined in the horizon under the speed, acceleration and arena bounds"
                return self._failure(PlanStatus.INFEASIBLE, began, f"Clarabel: {step.solver_status}; {reason}")
            if step.status is StepStatus.TIME_LIMIT:
                note = "time limit"
                break
            if step.status is StepStatus.FAILED:
                note = f"Clarabel status {step.solver_status} at iteration {iteration}"
                if best is None:
                    return self._failure(PlanStatus.SOLVER_ERROR, began, note)
                break
            trajectories = tuple(
                DiscreteDoubleIntegratorTrajectory.from_accelerations(dt, task.start, task.start_velocity, u)
                for task, u in zip(problem.vehicles, step.accelerations)
            )
            reference = np.stack([t.positions for t in trajectories])
            distance = keep.row_distance(step.accelerations, options.allowance_margin)
            cost = float(np.sum(step.accelerations**2))
            measure = keep.measure(reference, reach)
            short_pairs, short_obstacles = keep.shortfall(measure, step.accelerations)
            if short_pairs.any() or short_obstacles.any():
                previous = None
                continue
            if best is None or cost < best.cost:
                best = _Iterate(cost, trajectories, iteration)
            if previous is not None and abs(previous - cost) <= options.tolerance * cost:
                note = "converged"
                break
            previous = cost
        elapsed = time.perf_counter() - began
        if best is None:
            status = PlanStatus.TIME_LIMIT if note == "time limit" else PlanStatus.NO_SOLUTION_FOUND
            return self._failure(status, began, f"no collision-free iterate in {iteration} SCP iterations ({note})")
        details = {
            "iterations": float(iteration),
            "best_iteration": float(best.iteration),
            "active_pair_steps": float(active_pairs.sum()),
            "active_obstacle_steps": float(active_obstacles.sum()),
            "clarabel_time_s": solve_time,
            "energy_integral": best.cost * dt,
            "vehicles": float(len(problem.vehicles)),
        }
        plan = Plan(
            PlanStatus.FEASIBLE, best.trajectories, self.name, SOLVER_NAME, elapsed, objective=best.cost,
            reason=f"SCP local optimum ({note} after {iteration} iterations)", details=details,
        )
        return verified(problem, plan)

    def _step(
        self, fixed: FixedBlocks, rows: Rows, box: tuple[np.ndarray, np.ndarray], left: float | None
    ) -> StepResult:
        """One convex solve; a numerical failure is retried once with Clarabel's iterative refinement."""
        program = assemble(fixed, rows, box, self.options.penalty)
        step = solve_step(fixed.layout, fixed.dt, program, left)
        if step.status is StepStatus.FAILED:
            step = solve_step(fixed.layout, fixed.dt, program, left, refine=True)
        return step

    def _failure(self, status: PlanStatus, began: float, reason: str) -> Plan:
        elapsed = time.perf_counter() - began
        return Plan.failure(status, method=self.name, solver=SOLVER_NAME, solve_time_s=elapsed, reason=reason)


def _end_conflict(problem: PlanningProblem, keep: KeepOut) -> str:
    """Why a start or goal already breaks a required distance (then no plan exists), or ``""``.

    Obstacles: closer than c_v (the body radius, plus ``obstacle_margin`` where set). Pairs: closer than
    the planning separation d^plan_ij (the thesis d_ij unless ``separation`` is set; OPT* rejects the same).
    """
    tasks = problem.vehicles
    for label, points in (("start", np.stack([t.start for t in tasks])), ("goal", np.stack([t.goal for t in tasks]))):
        if problem.obstacles:
            gap = np.column_stack([o.signed_distance(points) for o in problem.obstacles])
            short = np.argwhere(gap < keep.clearance[:, None])
            if short.size:
                v, o = short[0]
                where = "inside" if gap[v, o] < 0.0 else f"{gap[v, o]:.3g} m from"
                return f"vehicle {v}'s {label} lies {where} obstacle {o}; it must keep {keep.clearance[v]:.3g} m"
        gap = np.linalg.norm(points[keep.first] - points[keep.second], axis=1)
        short = np.flatnonzero(gap < keep.separation)
        if short.size:
            k = short[0]
            return (
                f"vehicles {keep.first[k]} and {keep.second[k]}: {label}s {gap[k]:.3g} m apart, closer than the "
                f"planning separation {keep.separation[k]:.3g} m"
            )
    return ""


@register("scp")
def make_scp(**options: object) -> ScpPlanner:
    """SCP: min Σ||u_t||² over the whole formation, keep-out rows linearised per iteration."""
    return ScpPlanner(**options)

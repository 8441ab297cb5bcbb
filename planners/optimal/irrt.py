"""Path-level planners "rrt", "rrtstar", "irrt" (Informed RRT*), "bitstar": OMPL paths flown at max speed.

Per vehicle: the OMPL path of :mod:`.sampling` (obstacles grown by body
radius + d_l), made into a trajectory by
:func:`formation_gym.planners.path_timing.stop_and_go` (rest-to-rest
trapezoid on each segment: the path is followed exactly, so it keeps its clearance). ``Plan.objective`` is the total path length (m).
Vehicles are planned independently (no coordination in time): a formation
whose paths conflict comes back VERIFICATION_FAILED, as the verifier finds it.
A path-level result is never OPTIMAL: the status is FEASIBLE.
"""

from __future__ import annotations

import time

import numpy as np

from formation_gym.errors import PlannerOptionError
from formation_gym.planners.base import register
from formation_gym.planners.optimal.sampling import SamplingAlgorithm, load_ompl, plan_path
from formation_gym.planners.path_timing import stop_and_go
from formation_gym.planners.problem import PlanningProblem
from formation_gym.planners.result import Plan, PlanStatus
from formation_gym.planners.verify import verified

#: Default iteration budget (termination-condition evaluations, see :mod:`.sampling`).
DEFAULT_ITERATIONS = 1000


class SamplingPlanner:
    """One OMPL algorithm; ``iterations`` (deterministic) and/or the call's ``time_limit_s`` stop it."""

    def __init__(self, algorithm: SamplingAlgorithm, iterations: int | None = DEFAULT_ITERATIONS) -> None:
        if iterations is not None and iterations < 1:
            raise PlannerOptionError("iterations", iterations, "must be >= 1, or None to stop on time only")
        self.algorithm = algorithm
        self.iterations = iterations
        self.name = algorithm.value
        load_ompl()  # when the planner is made, so that its first plan does not pay the import

    def plan(self, problem: PlanningProblem, *, seed: int = 0, time_limit_s: float | None = None) -> Plan:
        """Plan every vehicle's route start -> waypoints -> goal, one OMPL run per leg."""
        if self.iterations is None and time_limit_s is None:
            raise PlannerOptionError("iterations", None, "give an iteration budget or a time limit")
        began = time.perf_counter()
        trajectories = []
        length = 0.0
        used = 0
        for vehicle, task in enumerate(problem.vehicles):
            route = task.route
            legs = route.shape[0] - 1
            points = [route[:1]]
            for leg in range(legs):
                left = None if time_limit_s is None else max(0.0, time_limit_s - (time.perf_counter() - began)) / (legs - leg)
                result = plan_path(
                    problem, vehicle, self.algorithm, seed=seed + 7919 * vehicle + leg, iterations=self.iterations,
                    time_limit_s=left, start=route[leg], goal=route[leg + 1],
                )
                used += result.iterations
                if not result.exact:
                    status = PlanStatus.NO_SOLUTION_FOUND
                    reason = f"vehicle {vehicle} leg {leg}: no exact path after {result.iterations} iterations"
                    return Plan.failure(status, method=self.name, solver="ompl", solve_time_s=time.perf_counter() - began, reason=reason)
                points.append(result.points[1:])
                length += result.length
            trajectories.append(stop_and_go(np.vstack(points), task.max_speed, task.max_acceleration))
        plan = Plan(
            PlanStatus.FEASIBLE, tuple(trajectories), self.name, f"ompl.geometric.{self.algorithm.ompl_class}",
            time.perf_counter() - began, objective=length, reason="path-level sampling plan (not proven optimal)",
            details={"path_length_m": length, "iterations": float(used)},
        )
        return verified(problem, plan)


@register("rrt")
def make_rrt(**options: object) -> SamplingPlanner:
    return SamplingPlanner(SamplingAlgorithm.RRT, **options)


@register("rrtstar")
def make_rrtstar(**options: object) -> SamplingPlanner:
    return SamplingPlanner(SamplingAlgorithm.RRT_STAR, **options)


@register("irrt")
def make_irrt(**options: object) -> SamplingPlanner:
    """Informed RRT* (the thesis's IRRT*)."""
    return SamplingPlanner(SamplingAlgorithm.INFORMED_RRT_STAR, **options)


@register("bitstar")
def make_bitstar(**options: object) -> SamplingPlanner:
    return SamplingPlanner(SamplingAlgorithm.BIT_STAR, **options)

"""Geometric paths from OMPL's sampling planners: RRT, RRT*, Informed RRT* (IRRT*), BIT* (thesis ch. 2 and ch. 7).

The configuration space is the arena (2D or 3D, m). A state is valid, and a
straight motion between two states is valid, when it stays outside every
obstacle grown by the body radius + the planning margin d_l
(:class:`~.geometry.GrownObstacles`, exact segment tests: no interpolation
resolution). The objective is path length (m), which Informed RRT* needs for
its informed (ellipsoidal) sampling.

Reproducibility. OMPL's global seed is set to ``seed + 1`` (OMPL rejects 0)
before the planner is created. A run stopped by an *iteration budget* is
deterministic: the termination condition counts its own evaluations, which is
once per iteration of the main loop of RRT, RRT* and Informed RRT*, and once
per ``iterate()`` (one edge or batch step) of BIT*. A run stopped by time is
not reproducible.
"""

from __future__ import annotations

import dataclasses
import enum
import importlib
import importlib.util
import time

import numpy as np

from formation_gym.planners.optimal.geometry import GrownObstacles
from formation_gym.planners.problem import PlanningProblem


class SamplingAlgorithm(enum.Enum):
    """OMPL planner used for the geometric path."""

    RRT = "rrt"
    RRT_STAR = "rrtstar"
    INFORMED_RRT_STAR = "irrt"
    BIT_STAR = "bitstar"

    @property
    def ompl_class(self) -> str:
        return {
            SamplingAlgorithm.RRT: "RRT",
            SamplingAlgorithm.RRT_STAR: "RRTstar",
            SamplingAlgorithm.INFORMED_RRT_STAR: "InformedRRTstar",
            SamplingAlgorithm.BIT_STAR: "BITstar",
        }[self]


@dataclasses.dataclass(frozen=True)
class PathResult:
    """One vehicle's geometric path.

    Attributes:
        points: Path vertices, (k, dim) m, start first, goal last (collinear vertices dropped); (0, dim) if none.
        length: Path length, m (inf without an exact solution).
        exact: True when the path reaches the goal (OMPL's approximate solutions are discarded).
        iterations: Termination-condition evaluations used.
        wall_time_s: Planning time, s.
    """

    points: np.ndarray
    length: float
    exact: bool
    iterations: int
    wall_time_s: float


def _drop_collinear(points: np.ndarray, tolerance: float = 1e-9) -> np.ndarray:
    """Remove interior vertices that lie on the segment joining their neighbours (the path is unchanged)."""
    kept = [points[0]]
    for k in range(1, points.shape[0] - 1):
        a, b, c = kept[-1], points[k], points[k + 1]
        if np.linalg.norm(b - a) < tolerance:
            continue
        if np.linalg.norm(b - a) + np.linalg.norm(c - b) - np.linalg.norm(c - a) > tolerance:
            kept.append(b)
    kept.append(points[-1])
    return np.array(kept)


def load_ompl() -> bool:
    """Import OMPL's modules now (about 25 ms, once per process) if it is installed; whether it is.

    Planners call this when they are made, so that their first ``plan`` does not pay the import.
    """
    if importlib.util.find_spec("ompl") is None:
        return False
    for module in ("ompl.base", "ompl.geometric", "ompl.util"):
        importlib.import_module(module)
    return True


def plan_path(
    problem: PlanningProblem,
    vehicle: int,
    algorithm: SamplingAlgorithm,
    *,
    seed: int,
    iterations: int | None,
    time_limit_s: float | None,
    start: np.ndarray | None = None,
    goal: np.ndarray | None = None,
) -> PathResult:
    """Plan ``vehicle``'s path from ``start`` to ``goal`` (default: its task's) with ``algorithm``.

    Stops after ``iterations`` termination checks, or ``time_limit_s`` seconds,
    whichever comes first (at least one of them must be given).
    """
    import ompl.base as ob
    import ompl.geometric as og
    import ompl.util as ou

    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    task = problem.vehicles[vehicle]
    start = task.start if start is None else start
    goal = task.goal if goal is None else goal
    dim = problem.dim
    grown = GrownObstacles(problem.obstacles, problem.planning_margin(vehicle), dim)
    began = time.perf_counter()

    space = ob.RealVectorStateSpace(dim)
    bounds = ob.RealVectorBounds(dim)
    for k in range(dim):
        bounds.setLow(k, float(problem.arena_lower[k]))
        bounds.setHigh(k, float(problem.arena_upper[k]))
    space.setBounds(bounds)
    info = ob.SpaceInformation(space)
    coordinates = (lambda s: (s[0], s[1])) if dim == 2 else (lambda s: (s[0], s[1], s[2]))
    info.setStateValidityChecker(lambda s: grown.point_free(coordinates(s)))

    class SegmentValidator(ob.MotionValidator):
        def checkMotion(self, s1: object, s2: object, *last_valid: object) -> bool:  # noqa: N802 (OMPL's name)
            return grown.segment_free(coordinates(s1), coordinates(s2))

    validator = SegmentValidator(info)
    info.setMotionValidator(validator)
    info.setup()
    ou.RNG.setSeed(seed + 1)
    pdef = ob.ProblemDefinition(info)
    a, b = space.allocState(), space.allocState()
    for k in range(dim):
        a[k], b[k] = float(start[k]), float(goal[k])
    pdef.setStartAndGoalStates(a, b)
    pdef.setOptimizationObjective(ob.PathLengthOptimizationObjective(info))
    planner = getattr(og, algorithm.ompl_class)(info)
    planner.setProblemDefinition(pdef)
    planner.setup()

    count = [0]
    deadline = None if time_limit_s is None else began + time_limit_s

    def stop() -> bool:
        count[0] += 1
        if iterations is not None and count[0] > iterations:
            return True
        return deadline is not None and time.perf_counter() >= deadline

    planner.solve(ob.PlannerTerminationCondition(stop))
    used = min(count[0], iterations) if iterations is not None else count[0]
    if not pdef.hasExactSolution():
        return PathResult(np.zeros((0, dim)), float("inf"), False, used, time.perf_counter() - began)
    path = pdef.getSolutionPath()
    points = np.array([[path.getState(i)[k] for k in range(dim)] for i in range(path.getStateCount())])
    points = _drop_collinear(points)
    length = float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())
    return PathResult(points, length, True, used, time.perf_counter() - began)

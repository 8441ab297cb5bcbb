"""Check a plan on the continuous trajectory before any planner returns it.

What is checked, per vehicle i with trajectory r_i(t), t ∈ [0, T_i]:

* flyability: finite samples, ``continuity_defect`` (jump of r or ṙ at a
  breakpoint, or the double-integrator residual) <= ``CONTINUITY_TOLERANCE``;
* the task: r_i(0) = start, ṙ_i(0) = start_velocity, r_i(T_i) = goal,
  ṙ_i(T_i) = goal_velocity, and the waypoints visited in order (a sample within
  ``POSITION_TOLERANCE``);
* bounds: ||ṙ_i|| <= ṙ_max and ||r̈_i|| <= r̈_max (relative ``LIMIT_TOLERANCE``),
  at the samples (every breakpoint plus a step of at most ``SAMPLE_STEP_S``);
* on the continuous curve, proven rather than sampled: the centre stays in the
  arena, the signed distance to every obstacle stays >= the body radius, and
  ||r_i - r_j|| >= the required separation (see
  :meth:`~formation_gym.planners.problem.PlanningProblem.required_separation`).

The proof. Each function g(t) checked (arena margin, obstacle clearance,
separation) is Lipschitz in time with constant V over an interval [a, b],
where V is the trajectory's proven speed bound (``speed_bounds``; V_i + V_j
for a pair): signed distances are 1-Lipschitz in position. Hence on [a, b]
g(t) >= max(g(a) - V (t - a), g(b) - V (b - t)) >= (g(a) + g(b) - V (b - a)) / 2.
Intervals where this bound is below -``POSITION_TOLERANCE`` are bisected, at
most ``MAX_BISECTIONS`` times; one still unproven is reported as a violation.

Cost. All intervals are tested at once (numpy). V is first the trajectory's
bound over the whole piece that holds the interval (one ``speed_bounds`` call
per trajectory on its breakpoints: a bound on a larger interval is a bound on
every part of it); only the intervals this leaves unproven get their own,
tighter bound, and only those still unproven are bisected. Each trajectory is
sampled once on its grid, and those samples serve every check.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Callable

import numpy as np

from formation_gym.planners.problem import PlanningProblem
from formation_gym.planners.result import Plan, PlanStatus
from formation_gym.planners.trajectory import Trajectory, TrajectorySample

#: Allowed shortfall in clearance, separation, arena and endpoint positions, m.
POSITION_TOLERANCE = 1e-3
#: Allowed relative excess over ṙ_max and r̈_max (solver accuracy), and the end-velocity tolerance in m/s.
LIMIT_TOLERANCE = 1e-3
#: Allowed jump of r (m) or ṙ (m/s) at a breakpoint.
CONTINUITY_TOLERANCE = 1e-6
#: Largest step between the samples at which limits are checked and proofs start, s.
SAMPLE_STEP_S = 0.05
#: Bisection depth of the continuous proof (the first step shrinks by 2**MAX_BISECTIONS).
MAX_BISECTIONS = 14


@dataclasses.dataclass(frozen=True)
class VerificationReport:
    """Result of :func:`verify_plan`.

    Attributes:
        ok: No violation.
        max_speed: Largest sampled ||ṙ|| over all vehicles, m/s.
        max_acceleration: Largest sampled ||r̈|| over all vehicles, m/s².
        min_obstacle_clearance: Smallest sampled distance from a vehicle's body
            (centre distance minus radius) to an obstacle, m; inf without obstacles.
        min_pairwise_separation: Smallest sampled centre distance between two vehicles, m; inf for one vehicle.
        violations: One sentence per failed check.
    """

    ok: bool
    max_speed: float
    max_acceleration: float
    min_obstacle_clearance: float
    min_pairwise_separation: float
    violations: tuple[str, ...]


def _grid(*trajectories: Trajectory) -> np.ndarray:
    """Every breakpoint of the trajectories plus a uniform step <= SAMPLE_STEP_S, up to the longest duration."""
    end = max(t.duration for t in trajectories)
    uniform = np.linspace(0.0, end, max(2, math.ceil(end / SAMPLE_STEP_S) + 1))
    return np.unique(np.concatenate([uniform, *(t.breakpoints for t in trajectories)]))


def certified_minimum(
    g: Callable[[np.ndarray], np.ndarray],
    lipschitz: Callable[[np.ndarray, np.ndarray], np.ndarray],
    times: np.ndarray,
    *,
    values: np.ndarray | None = None,
    coarse: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
) -> tuple[float, bool]:
    """Smallest sampled value of g and whether g >= -POSITION_TOLERANCE is proven on [times[0], times[-1]].

    ``lipschitz(a, b)`` bounds |dg/dt| on each interval [a_k, b_k]; ``coarse(a, b)``,
    if given, is a cheaper (looser) bound tried first, so that ``lipschitz`` is
    evaluated only on the intervals ``coarse`` leaves unproven. ``values`` are
    g(times) when the caller has them already.
    """
    values = g(times) if values is None else values
    smallest = float(values.min())
    if smallest < -POSITION_TOLERANCE:
        return smallest, False
    lower, upper, g_lower, g_upper = times[:-1], times[1:], values[:-1], values[1:]
    if coarse is not None:
        open_ = (g_lower + g_upper - coarse(lower, upper) * (upper - lower)) / 2.0 < -POSITION_TOLERANCE
        lower, upper, g_lower, g_upper = lower[open_], upper[open_], g_lower[open_], g_upper[open_]
    for depth in range(MAX_BISECTIONS + 1):
        if smallest < -POSITION_TOLERANCE:
            return smallest, False
        if lower.size == 0:
            return smallest, True
        bound = (g_lower + g_upper - lipschitz(lower, upper) * (upper - lower)) / 2.0
        open_ = bound < -POSITION_TOLERANCE
        if not open_.any():
            return smallest, True
        if depth == MAX_BISECTIONS:
            return smallest, False
        lower, upper, g_lower, g_upper = lower[open_], upper[open_], g_lower[open_], g_upper[open_]
        middle = (lower + upper) / 2.0
        g_middle = g(middle)
        smallest = min(smallest, float(g_middle.min()))
        lower, upper = np.concatenate([lower, middle]), np.concatenate([middle, upper])
        g_lower, g_upper = np.concatenate([g_lower, g_middle]), np.concatenate([g_middle, g_upper])
    return smallest, False


class _SpeedBounds:
    """Proven speed bounds of one trajectory: per piece (cheap, looser) and per interval (tighter).

    ``piece(a, b)`` is the largest bound of the pieces that [a_k, b_k] touches
    (times outside [0, duration] count as the first or last piece), from one
    ``speed_bounds`` call on the breakpoints; ``interval(a, b)`` asks
    ``speed_bounds`` for each interval itself.
    """

    def __init__(self, trajectory: Trajectory) -> None:
        self.trajectory = trajectory
        self.breakpoints = np.asarray(trajectory.breakpoints, dtype=float)
        self.per_piece = np.asarray(trajectory.speed_bounds(self.breakpoints), dtype=float)

    def _pieces(self, t: np.ndarray) -> np.ndarray:
        return np.clip(np.searchsorted(self.breakpoints, t, side="right") - 1, 0, self.per_piece.shape[0] - 1)

    def piece(self, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
        first = self._pieces(lower)
        last = self._pieces(np.maximum(lower, np.nextafter(upper, -np.inf)))
        bounds = np.maximum(self.per_piece[first], self.per_piece[last])
        for i in np.flatnonzero(last > first + 1):
            bounds[i] = self.per_piece[first[i] : last[i] + 1].max()
        return bounds

    def interval(self, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
        """Bounds on disjoint intervals [lower_k, upper_k] (any order), each from the intervals' own chain bounds.

        One ``speed_bounds`` call on the increasing sequence of their ends and of the
        breakpoints between them, so that no interval of that partition spans a piece
        (those would need every piece's bound); an asked-for interval gets the largest
        bound of the partition intervals it covers (one, for a sub-interval of a grid).
        """
        order = np.argsort(lower)
        lo, hi = lower[order], upper[order]
        between = self.breakpoints[(self.breakpoints > lo[0]) & (self.breakpoints < hi[-1])]
        knots = np.unique(np.concatenate([lo, hi, between]))
        partition = np.append(np.asarray(self.trajectory.speed_bounds(knots), dtype=float), 0.0)
        spans = np.column_stack([np.searchsorted(knots, lo), np.searchsorted(knots, hi)]).ravel()
        bounds = np.empty(lower.shape[0])
        bounds[order] = np.maximum.reduceat(partition, spans)[::2]
        return bounds


def _first_visit(positions: np.ndarray, cursor: int, waypoint: np.ndarray) -> int | None:
    """Index of the first sample at or after ``cursor`` within POSITION_TOLERANCE of ``waypoint`` (windows that double)."""
    window = 64
    while cursor < positions.shape[0]:
        chunk = positions[cursor : cursor + window]
        hits = np.flatnonzero(np.linalg.norm(chunk - waypoint, axis=1) <= POSITION_TOLERANCE)
        if hits.size:
            return cursor + int(hits[0])
        cursor += window
        window *= 2
    return None


def _malformed(problem: PlanningProblem, index: int, trajectory: Trajectory) -> tuple[str, TrajectorySample | None]:
    """Why the trajectory cannot be checked further (non-finite, wrong dimension) or ``""``, and its grid samples."""
    if not (math.isfinite(trajectory.duration) and trajectory.duration > 0):
        return f"vehicle {index}: duration {trajectory.duration} is not a finite positive time", None
    sample = trajectory.sample(_grid(trajectory))
    if not all(np.all(np.isfinite(a)) for a in (sample.position, sample.velocity, sample.acceleration)):
        return f"vehicle {index}: trajectory has non-finite samples", None
    if sample.position.shape[1] != problem.dim:
        return f"vehicle {index}: trajectory has dimension {sample.position.shape[1]}, problem has {problem.dim}", None
    return "", sample


def _check_task(problem: PlanningProblem, index: int, trajectory: Trajectory, sample: TrajectorySample) -> list[str]:
    """Continuity, end states, waypoints in order and the limits at the grid ``sample``."""
    task = problem.vehicles[index]
    name = f"vehicle {index}"
    violations = []
    defect = trajectory.continuity_defect()
    if defect > CONTINUITY_TOLERANCE:
        violations.append(f"{name}: position/velocity jumps by {defect:.3g} at a breakpoint (dynamics violated)")
    ends = trajectory.sample(np.array([0.0, trajectory.duration]))
    checks = (
        ("start position", ends.position[0], task.start, POSITION_TOLERANCE),
        ("goal position", ends.position[1], task.goal, POSITION_TOLERANCE),
        ("start velocity", ends.velocity[0], task.start_velocity, LIMIT_TOLERANCE),
        ("goal velocity", ends.velocity[1], task.goal_velocity, LIMIT_TOLERANCE),
    )
    for label, got, want, tolerance in checks:
        error = float(np.linalg.norm(got - want))
        if error > tolerance:
            violations.append(f"{name}: {label} {np.round(got, 4)} misses {want} by {error:.3g}")
    cursor: int | None = 0
    for k, waypoint in enumerate(task.waypoints):
        cursor = _first_visit(sample.position, cursor, waypoint)
        if cursor is None:
            violations.append(f"{name}: waypoint {k} {waypoint} not visited in order")
            break
    speed = float(np.linalg.norm(sample.velocity, axis=1).max())
    acceleration = float(np.linalg.norm(sample.acceleration, axis=1).max())
    if speed > task.max_speed * (1 + LIMIT_TOLERANCE):
        violations.append(f"{name}: speed {speed:.4g} m/s exceeds max_speed {task.max_speed:.4g}")
    if acceleration > task.max_acceleration * (1 + LIMIT_TOLERANCE):
        violations.append(
            f"{name}: acceleration {acceleration:.4g} m/s² exceeds max_acceleration {task.max_acceleration:.4g}"
        )
    return violations


def verify_plan(problem: PlanningProblem, trajectories: tuple[Trajectory, ...]) -> VerificationReport:
    """Check ``trajectories`` (one per vehicle, in order) against ``problem``; see the module docstring."""
    if len(trajectories) != len(problem.vehicles):
        reason = f"{len(trajectories)} trajectories for {len(problem.vehicles)} vehicles"
        return VerificationReport(False, math.nan, math.nan, math.nan, math.nan, (reason,))
    violations: list[str] = []
    max_speed = max_acceleration = 0.0
    clearance = separation = math.inf
    checked = [_malformed(problem, i, t) for i, t in enumerate(trajectories)]
    if any(reason for reason, _ in checked):
        return VerificationReport(False, math.nan, math.nan, math.nan, math.nan, tuple(r for r, _ in checked if r))
    bounds = [_SpeedBounds(t) for t in trajectories]
    for index, (trajectory, (_, sample)) in enumerate(zip(trajectories, checked)):
        times = sample.time
        violations += _check_task(problem, index, trajectory, sample)
        max_speed = max(max_speed, float(np.linalg.norm(sample.velocity, axis=1).max()))
        max_acceleration = max(max_acceleration, float(np.linalg.norm(sample.acceleration, axis=1).max()))
        speed = bounds[index]

        def arena_margin(p: np.ndarray) -> np.ndarray:
            return np.minimum(p - problem.arena_lower, problem.arena_upper - p).min(axis=1)

        def arena(t: np.ndarray, trajectory: Trajectory = trajectory) -> np.ndarray:
            return arena_margin(trajectory.sample(t).position)

        low, proven = certified_minimum(
            arena, speed.interval, times, values=arena_margin(sample.position), coarse=speed.piece
        )
        if not proven:
            violations.append(
                f"vehicle {index}: leaves the arena by {max(-low, 0.0):.3g} m (or cannot be proven inside)"
            )
        if problem.obstacles:
            radius = problem.required_clearance(index)

            def gap_at(p: np.ndarray, radius: float = radius) -> np.ndarray:
                return np.min([o.signed_distance(p) for o in problem.obstacles], axis=0) - radius

            def obstacle_gap(t: np.ndarray, trajectory: Trajectory = trajectory) -> np.ndarray:
                return gap_at(trajectory.sample(t).position)

            low, proven = certified_minimum(
                obstacle_gap, speed.interval, times, values=gap_at(sample.position), coarse=speed.piece
            )
            clearance = min(clearance, low)
            if not proven:
                violations.append(f"vehicle {index}: obstacle clearance {low:.3g} m (negative or not proven >= 0)")
    for i, j in itertools.combinations(range(len(trajectories)), 2):
        first, second = trajectories[i], trajectories[j]
        required = problem.required_separation(i, j)

        def pair_gap(t: np.ndarray, first: Trajectory = first, second: Trajectory = second, required: float = required) -> np.ndarray:
            return np.linalg.norm(first.sample(t).position - second.sample(t).position, axis=1) - required

        def pair_speed(a: np.ndarray, b: np.ndarray, i: int = i, j: int = j) -> np.ndarray:
            return bounds[i].interval(a, b) + bounds[j].interval(a, b)

        def pair_piece_speed(a: np.ndarray, b: np.ndarray, i: int = i, j: int = j) -> np.ndarray:
            return bounds[i].piece(a, b) + bounds[j].piece(a, b)

        low, proven = certified_minimum(pair_gap, pair_speed, _grid(first, second), coarse=pair_piece_speed)
        separation = min(separation, low + required)
        if not proven:
            violations.append(
                f"vehicles {i} and {j}: separation {low + required:.3g} m < required {required:.3g} m (or not proven)"
            )
    return VerificationReport(not violations, max_speed, max_acceleration, clearance, separation, tuple(violations))


def verified(problem: PlanningProblem, plan: Plan) -> Plan:
    """``plan`` with its :class:`VerificationReport`; an ok plan that fails becomes ``VERIFICATION_FAILED``.

    Every planner passes its answer through this before returning it, so a
    colliding or limit-breaking trajectory is never reported as ok.
    """
    if not plan.status.ok:
        return plan
    report = verify_plan(problem, plan.trajectories)
    if report.ok:
        return dataclasses.replace(plan, verification=report)
    reason = "; ".join(report.violations)
    if plan.reason:
        reason = f"{plan.reason}; {reason}"
    return dataclasses.replace(plan, status=PlanStatus.VERIFICATION_FAILED, verification=report, reason=reason)

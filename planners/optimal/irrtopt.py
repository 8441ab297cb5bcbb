"""IRRTOPTACC, IRRTOPTDACC, IRRTOPTDDACC: Informed RRT* path, then the convex tube program (thesis ch. 7).

Per vehicle: an IRRT* path (:mod:`.sampling`; obstacles grown by body radius +
d_l), resampled to the N+1 steps and given radii (:mod:`.tube`), then the QP of
:mod:`.tube_qp` (Clarabel). Formations (``coordination``):

* CENTRALISED: sequential convex programming on the joint QP. Start from each
  vehicle's own tube solution, set every pair's normals from the current
  iterate, n_t ∝ (m^i_t - m^j_t) with m_t the mid-step position, solve the
  joint QP, repeat ``scp_iterations`` times; every iterate is conflict-free
  (the rows are inner approximations), the best one is returned. If the first
  joint QP is infeasible, the prioritised solution is used as the starting
  iterate instead.
* PRIORITISED / DISTRIBUTED: one vehicle QP at a time with the other plans as
  moving obstacles (:mod:`.coordination`, with priority swapping); its normals
  come from its own latest iterate (first: its tube centres), re-linearised up
  to ``scp_iterations`` times. The tube ties position to time, so a vehicle
  that must let another through a shared passage needs a reference that
  waits: start delays (:class:`TubeBook`) are tried, the least conflicting
  first, ``MAX_HOLD_TRIES`` at most.

When the coordination fails, the paths are re-planned once so that no two
vehicles meet head-on in a stretch too narrow to pass (``IrrtOptPlanner._reroute``)
and the coordination is tried again.

``Plan.objective`` is Σ_i J_k (as OPT*). The answer is optimal only within
the tube around a sampled path, so the status is FEASIBLE, never OPTIMAL.
``iterations`` is the IRRT* budget; ``"auto"`` applies the rule of
:mod:`.budget`.
"""

from __future__ import annotations

import dataclasses
import importlib
import importlib.util
import time

import numpy as np

from formation_gym.errors import PlannerOptionError
from formation_gym.planners.base import register
from formation_gym.planners.optimal.budget import iteration_budget
from formation_gym.planners.optimal.coordination import Coordination, VehicleSolution, distributed, prioritised
from formation_gym.planners.optimal.horizon import reject_waypoints, step_count
from formation_gym.planners.optimal.orders import DerivativeOrder, objective_value
from formation_gym.planners.optimal.sampling import PathResult, SamplingAlgorithm, load_ompl, plan_path
from formation_gym.planners.optimal.tube import Tube, between_samples_allowance, build_tube, build_tubes, narrow_stretch_discs, resample
from formation_gym.planners.problem import PlanningProblem
from formation_gym.planners.result import Plan, PlanStatus
from formation_gym.planners.trajectory import DiscreteDoubleIntegratorTrajectory
from formation_gym.planners.verify import verified

#: Default IRRT* iteration budget per vehicle.
DEFAULT_ITERATIONS = 300
SOLVER_NAME = "ompl.InformedRRTstar+CLARABEL"
#: Start delays tried per vehicle QP (best-ranked first, see :meth:`TubeBook.holds`).
MAX_HOLD_TRIES = 4


@dataclasses.dataclass(frozen=True)
class IrrtOptOptions:
    """Options of an IRRTOPT* planner.

    Attributes:
        order: Minimised derivative order k.
        iterations: IRRT* iteration budget per vehicle, or "auto" for :func:`~.budget.iteration_budget`.
        tube_cap: Cap ρ_cap on the tube radius, m; None -> the arena diagonal.
        coordination: CENTRALISED (joint SCP), PRIORITISED or DISTRIBUTED.
        scp_iterations: Convex solves per linearisation loop (>= 1).
        rounds: Round limit of DISTRIBUTED planning.
    """

    order: DerivativeOrder
    iterations: int | str = DEFAULT_ITERATIONS
    tube_cap: float | None = None
    coordination: Coordination = Coordination.CENTRALISED
    scp_iterations: int = 3
    rounds: int = 3

    def __post_init__(self) -> None:
        if not (self.iterations == "auto" or (isinstance(self.iterations, int) and self.iterations >= 1)):
            raise PlannerOptionError("iterations", self.iterations, "must be an integer >= 1 or 'auto'")
        if self.tube_cap is not None and not self.tube_cap > 0:
            raise PlannerOptionError("tube_cap", self.tube_cap, "must be > 0 m, or None")
        if self.scp_iterations < 1 or self.rounds < 1:
            raise PlannerOptionError("scp_iterations/rounds", (self.scp_iterations, self.rounds), "must be >= 1")
        try:
            object.__setattr__(self, "coordination", Coordination(self.coordination))
        except ValueError:
            raise PlannerOptionError("coordination", self.coordination, f"must be one of {[c.value for c in Coordination]}") from None


#: Linearisation variants tried in turn when a QP is infeasible: turn on side l, on side -l, plain offsets.
NORMAL_VARIANTS = (1.0, -1.0, 0.0)


def _unit_normals(own: np.ndarray, other: np.ndarray, distance: float, variant: float = 1.0) -> np.ndarray:
    """Unit normals (N, dim) of the separation rows of ``own`` from ``other`` (positions (N+1, dim) m).

    With o_t = m^own_t - m^other_t the mid-step offsets of the guess, n_t = o_t / ||o_t||
    wherever ||o_t|| >= R = 2d + max_t ||o_{t+1} - o_t|| (d = ``distance``). Where
    the guess comes closer (a conflict window [a, b] around the closest approach),
    o_t alone would push a head-on pair apart along its line of approach (it
    could only retreat), so the horizontal angle of n_t turns linearly in time
    from that of o_{a-1} to that of o_{b+1} through the side l, the horizontal
    direction across the relative motion at the closest approach on the side of
    o there (+ side when o = 0). l flips with the pair's order, so both vehicles
    of a pair agree on the side each passes. ``variant`` -1 turns through -l
    instead, 0 keeps the plain offsets (the pair then resolves the conflict in
    time along its paths, which suits narrow tubes).
    """
    offset = (own[:-1] + own[1:] - other[:-1] - other[1:]) / 2.0
    norm = np.linalg.norm(offset, axis=1)
    normals = offset / np.maximum(norm, 1e-12)[:, None]
    steps = offset.shape[0]
    reach = 2.0 * distance + (float(np.linalg.norm(np.diff(offset, axis=0), axis=1).max()) if steps > 1 else 0.0)
    if norm.min() >= reach or variant == 0.0:
        return normals
    closest = int(np.argmin(norm))
    first, last = closest, closest
    while first > 0 and norm[first - 1] < reach:
        first -= 1
    while last < steps - 1 and norm[last + 1] < reach:
        last += 1
    motion = offset[min(closest + 1, steps - 1)] - offset[max(closest - 1, 0)]
    if np.linalg.norm(motion[:2]) < 1e-9:
        motion = own[-1] - own[0]
    side = np.array([-motion[1], motion[0]])
    if side @ offset[closest, :2] < 0:
        side = -side
    side = variant * side
    heading_in = offset[first - 1, :2] if first > 0 else -motion[:2]
    heading_out = offset[last + 1, :2] if last < steps - 1 else motion[:2]
    angle_in, angle_side, angle_out = (float(np.arctan2(v[1], v[0])) for v in (heading_in, side, heading_out))
    two_pi = 2.0 * np.pi
    ccw = (angle_side - angle_in) % two_pi + (angle_out - angle_side) % two_pi
    cw = (angle_in - angle_side) % two_pi + (angle_side - angle_out) % two_pi
    turn = ccw if ccw <= cw else -cw
    fractions = (np.arange(first, last + 1) - (first - 1)) / (last - first + 2)
    angles = angle_in + turn * fractions
    normals[first : last + 1] = 0.0
    normals[first : last + 1, 0], normals[first : last + 1, 1] = np.cos(angles), np.sin(angles)
    return normals


class TubeBook:
    """Every vehicle's IRRT* path and its tubes, one per start delay, built on demand and cached.

    ``chosen[v]`` is the delay (steps) of the tube vehicle v was last solved in.
    A delay is allowed while the remaining steps still fit the path at full
    speed: (N - hold) δt >= L / ṙ_max + ṙ_max / r̈_max.
    """

    def __init__(self, problem: PlanningProblem, steps: int, paths: list[np.ndarray], cap: float) -> None:
        self.problem, self.steps, self.paths, self.cap = problem, steps, paths, cap
        self.chosen = [0] * len(paths)
        self._tubes: dict[tuple[int, int], Tube] = {}

    def prepare(self) -> None:
        """Build every vehicle's undelayed tube in one batched clearance computation."""
        tasks = self.problem.vehicles
        tubes = build_tubes(
            [resample(path, self.steps) for path in self.paths], self.problem.obstacles,
            body_radii=[t.radius for t in tasks], max_accelerations=[t.max_acceleration for t in tasks],
            dt=float(self.problem.dt), cap=self.cap,
        )
        self._tubes.update({(v, 0): tube for v, tube in enumerate(tubes)})

    def tube(self, vehicle: int, hold: int) -> Tube:
        key = (vehicle, hold)
        if key not in self._tubes:
            task = self.problem.vehicles[vehicle]
            self._tubes[key] = build_tube(
                resample(self.paths[vehicle], self.steps, hold), self.problem.obstacles, body_radius=task.radius,
                max_acceleration=task.max_acceleration, dt=float(self.problem.dt), cap=self.cap,
            )
        return self._tubes[key]

    def holds(self, vehicle: int, moving: dict[int, np.ndarray], distances: dict[int, float]) -> list[int]:
        """Allowed delays, the one whose reference passes farthest (relative to d) from the moving plans first."""
        task = self.problem.vehicles[vehicle]
        length = float(np.linalg.norm(np.diff(self.paths[vehicle], axis=0), axis=1).sum())
        needed = length / task.max_speed + task.max_speed / task.max_acceleration
        allowed = range(max(1, int((self.steps * self.problem.dt - needed) // self.problem.dt) + 1))
        if not moving:
            return [0]

        def worst_gap(hold: int) -> float:
            centres = resample(self.paths[vehicle], self.steps, hold)
            return min(float(np.linalg.norm(centres - q, axis=1).min()) - distances[j] for j, q in moving.items())

        return sorted(allowed, key=lambda hold: (-min(worst_gap(hold), 0.0), hold))[:MAX_HOLD_TRIES]


class IrrtOptPlanner:
    """IRRTOPT* for one derivative order; see the module docstring."""

    def __init__(self, order: DerivativeOrder, **options: object) -> None:
        self.options = IrrtOptOptions(order=order, **options)
        self.name = "irrtopt" + "d" * int(order) + "acc"
        self._programs: dict[tuple, object] = {}
        # Load the libraries when the planner is made, not in its first plan (tube_qp imports Clarabel).
        self._absent = next((f"{name} is not installed; pip install {name}" for name in ("clarabel", "ompl")
                             if importlib.util.find_spec(name) is None), None)
        if self._absent is None:
            load_ompl()
            importlib.import_module("formation_gym.planners.optimal.tube_qp")

    def _program(self, kind: str, problem: PlanningProblem, steps: int, count: int = 1) -> object:
        """The cached TubeQP ("single") or JointTubeQP ("joint", ``count`` vehicles) for this problem's shape."""
        from formation_gym.planners.optimal.tube_qp import JointTubeQP, TubeQP

        key = (kind, count, steps, problem.dim, problem.dt, tuple(problem.arena_lower), tuple(problem.arena_upper))
        if key not in self._programs:
            args = (steps, problem.dim, problem.dt, self.options.order, problem.arena_lower, problem.arena_upper)
            self._programs[key] = TubeQP(*args) if kind == "single" else JointTubeQP(count, *args)
        return self._programs[key]

    def plan(self, problem: PlanningProblem, *, seed: int = 0, time_limit_s: float | None = None) -> Plan:
        """IRRT* per vehicle, tubes, then the convex program(s)."""
        began = time.perf_counter()
        reject_waypoints(problem, self.name)
        steps = step_count(problem, self.name)
        if self._absent is not None:
            return Plan.failure(PlanStatus.SOLVER_NOT_INSTALLED, method=self.name, solver=SOLVER_NAME, solve_time_s=0.0, reason=self._absent)
        deadline = None if time_limit_s is None else began + time_limit_s
        budgets = [
            iteration_budget(problem, v) if self.options.iterations == "auto" else int(self.options.iterations)
            for v in range(len(problem.vehicles))
        ]
        paths: list[np.ndarray] = []
        for vehicle in range(len(problem.vehicles)):
            path = self._path(problem, vehicle, budgets[vehicle], seed, deadline)
            if not path.exact:
                return self._fail(began, f"vehicle {vehicle}: IRRT* found no path in {path.iterations} iterations")
            paths.append(path.points)
        cap = self.options.tube_cap or float(np.linalg.norm(problem.arena_upper - problem.arena_lower))
        book = TubeBook(problem, steps, paths, cap)
        book.prepare()
        for vehicle in range(len(paths)):
            if book.tube(vehicle, 0).empty_steps:
                return self._fail(began, f"vehicle {vehicle}: tube empty at steps {book.tube(vehicle, 0).empty_steps}")
        sampled = time.perf_counter()
        count = len(problem.vehicles)
        solutions, iterations, reason = self._coordinate(problem, steps, book, deadline)
        rerouted: list[int] = []
        if not solutions and count > 1 and (deadline is None or time.perf_counter() < deadline):
            first_reason = reason
            book, rerouted = self._reroute(problem, book, budgets, seed, deadline)
            if rerouted:
                solutions, iterations, reason = self._coordinate(problem, steps, book, deadline)
                reason = f"vehicles {rerouted} re-routed around narrow stretches after: {first_reason}" + (f"; {reason}" if reason else "")
        if not solutions:
            return self._fail(began, reason)
        paths = book.paths
        finished = time.perf_counter()
        tubes = [book.tube(v, book.chosen[v]) for v in range(count)]
        details = {
            "irrt_iterations": float(sum(budgets)),
            "irrt_path_length_m": float(sum(np.linalg.norm(np.diff(p, axis=0), axis=1).sum() for p in paths)),
            "irrt_time_s": sampled - began, "qp_time_s": finished - sampled, "coordination_iterations": float(iterations),
            "min_tube_radius_m": float(min(t.radii.min() for t in tubes)), "max_hold_steps": float(max(book.chosen)),
            "rerouted_vehicles": float(len(rerouted)),
        }
        plan = Plan(
            PlanStatus.FEASIBLE, tuple(s.trajectory for s in solutions), self.name, SOLVER_NAME, finished - began,
            objective=float(sum(s.objective for s in solutions)),
            reason="optimal within the IRRT* tube only" + (f"; {reason}" if reason else ""), details=details,
        )
        return verified(problem, plan)

    def _path(
        self, problem: PlanningProblem, vehicle: int, budget: int, seed: int, deadline: float | None
    ) -> PathResult:
        """IRRT* for ``vehicle`` on ``problem`` (its own seed: ``seed`` + 7919 ``vehicle``), within the deadline."""
        left = None if deadline is None else max(0.0, deadline - time.perf_counter())
        return plan_path(problem, vehicle, SamplingAlgorithm.INFORMED_RRT_STAR, seed=seed + 7919 * vehicle,
                         iterations=budget, time_limit_s=left)

    def _coordinate(
        self, problem: PlanningProblem, steps: int, book: TubeBook, deadline: float | None
    ) -> tuple[list[VehicleSolution], int, str]:
        """The formation's solutions in the option's coordination mode (empty on failure), iterations, a note."""
        count = len(book.paths)
        if count > 1 and self.options.coordination is Coordination.CENTRALISED:
            return self._joint(problem, steps, book, deadline)
        solve_one = self._vehicle_solver(problem, steps, book)
        if self.options.coordination is Coordination.DISTRIBUTED:
            result = distributed(count, solve_one, deadline, self.options.rounds)
        else:
            result = prioritised(count, solve_one, deadline)
        return list(result.solutions), result.rounds, "" if result.failure is None else result.failure.reason

    def _reroute(
        self, problem: PlanningProblem, book: TubeBook, budgets: list[int], seed: int, deadline: float | None
    ) -> tuple[TubeBook, list[int]]:
        """New paths after a failed coordination: each vehicle in index order avoids the others' narrow stretches.

        The IRRT* paths of two vehicles that meet head-on in the same narrow
        stretch (both round the same side of an obstacle) leave them no room to
        pass: one would have to wait until the other has cleared the stretch,
        longer than the horizon allows. Here vehicle v is re-planned with the
        narrow stretches of vehicles 0..v-1 (:func:`~.tube.narrow_stretch_discs`)
        as extra obstacles, so it takes another way round where there is one; a
        vehicle whose re-plan finds no path (or whose new tube is empty) keeps
        its path. Returns the new book and the re-routed vehicles.
        """
        paths, rerouted = list(book.paths), []
        for vehicle in range(1, len(paths)):
            current = TubeBook(problem, book.steps, paths, book.cap)
            discs = tuple(
                disc
                for other in range(vehicle)
                for disc in narrow_stretch_discs(
                    current.tube(other, 0), self._distance(problem, vehicle, other), problem.planning_margin(vehicle)
                )
            )
            if not discs:
                continue
            path = self._path(dataclasses.replace(problem, obstacles=problem.obstacles + discs), vehicle, budgets[vehicle], seed, deadline)
            candidate = [*paths[:vehicle], path.points, *paths[vehicle + 1 :]]
            if path.exact and not TubeBook(problem, book.steps, candidate, book.cap).tube(vehicle, 0).empty_steps:
                paths = candidate
                rerouted.append(vehicle)
        if not rerouted:
            return book, []
        fresh = TubeBook(problem, book.steps, paths, book.cap)
        fresh.prepare()
        return fresh, rerouted

    def _fail(self, began: float, reason: str) -> Plan:
        return Plan.failure(PlanStatus.NO_SOLUTION_FOUND, method=self.name, solver=SOLVER_NAME,
                            solve_time_s=time.perf_counter() - began, reason=reason)

    def _solution(self, problem: PlanningProblem, vehicle: int, accelerations: np.ndarray) -> VehicleSolution:
        task = problem.vehicles[vehicle]
        trajectory = DiscreteDoubleIntegratorTrajectory.from_accelerations(float(problem.dt), task.start, task.start_velocity, accelerations)
        return VehicleSolution(PlanStatus.FEASIBLE, trajectory, objective_value(accelerations, self.options.order, float(problem.dt)))

    def _distance(self, problem: PlanningProblem, i: int, j: int) -> float:
        """Row offset d = planning separation + (r̈^i_max + r̈^j_max) δt² / 8 (see :mod:`.tube_qp`)."""
        a, b = problem.vehicles[i], problem.vehicles[j]
        return problem.planning_separation(i, j) + between_samples_allowance(a.max_acceleration + b.max_acceleration, float(problem.dt))

    def _vehicle_solver(self, problem: PlanningProblem, steps: int, book: TubeBook):
        """solve_one for :mod:`.coordination`.

        Tries start delays 0, 1, ... (:class:`TubeBook`) and, for each, the
        normal variants, until a QP is feasible; then re-linearises about its
        own solution ``scp_iterations`` - 1 more times, keeping the cheapest.
        """
        qp = self._program("single", problem, steps)
        latest: dict[int, np.ndarray] = {}

        def rows(vehicle: int, guess: np.ndarray, moving: dict[int, np.ndarray], variant: float) -> list:
            return [
                (_unit_normals(guess, q, self._distance(problem, vehicle, j), variant), q, self._distance(problem, vehicle, j))
                for j, q in moving.items()
            ]

        def solve_one(vehicle: int, moving: dict[int, np.ndarray], left: float | None) -> VehicleSolution:
            outcome = None
            distances = {j: self._distance(problem, vehicle, j) for j in moving}
            for hold in book.holds(vehicle, moving, distances):
                tube = book.tube(vehicle, hold)
                if tube.empty_steps:
                    continue
                qp.block.set(problem.vehicles[vehicle], tube.centres, tube.radii)
                guess = latest.get(vehicle, tube.centres) if hold == book.chosen[vehicle] else tube.centres
                for variant in NORMAL_VARIANTS if moving else (1.0,):
                    qp.set_moving(rows(vehicle, guess, moving, variant))
                    outcome = qp.solve()
                    if outcome.has_solution:
                        break
                if outcome.has_solution:
                    break
            if outcome is None or not outcome.has_solution:
                reason = outcome.reason if outcome is not None else "every delayed tube is empty"
                return VehicleSolution(PlanStatus.INFEASIBLE, None, float("inf"), reason=f"tube QP: {reason}")
            best = self._solution(problem, vehicle, qp.accelerations)
            for _ in range(self.options.scp_iterations - 1 if moving else 0):
                qp.set_moving(rows(vehicle, best.trajectory.positions, moving, 0.0))
                if not qp.solve().has_solution:
                    break
                candidate = self._solution(problem, vehicle, qp.accelerations)
                if candidate.objective >= best.objective:
                    break
                best = candidate
            book.chosen[vehicle] = hold
            latest[vehicle] = best.trajectory.positions
            return best

        return solve_one

    def _joint(self, problem: PlanningProblem, steps: int, book: TubeBook, deadline: float | None) -> tuple[list[VehicleSolution], int, str]:
        """Centralised SCP (module docstring); returns the best iterate, the joint solves done, a note."""
        count = len(book.paths)
        solo = self._vehicle_solver(problem, steps, book)
        guesses = []
        for vehicle in range(count):
            alone = solo(vehicle, {}, None)
            if alone.trajectory is None:
                return [], 0, f"vehicle {vehicle}: {alone.reason}"
            guesses.append(alone.trajectory.positions)
        joint = self._program("joint", problem, steps, count)

        def set_tubes() -> None:
            for vehicle in range(count):
                tube = book.tube(vehicle, book.chosen[vehicle])
                joint.blocks[vehicle].set(problem.vehicles[vehicle], tube.centres, tube.radii)

        set_tubes()
        best: list[VehicleSolution] = []
        note = ""
        done = 0
        variants = NORMAL_VARIANTS
        for _ in range(self.options.scp_iterations):
            if deadline is not None and time.perf_counter() >= deadline and best:
                break
            for variant in variants:
                for i, j in joint.pairs:
                    distance = self._distance(problem, i, j)
                    joint.set_pair(i, j, _unit_normals(guesses[i], guesses[j], distance, variant), distance)
                outcome = joint.solve()
                done += 1
                if outcome.has_solution:
                    break
            if not outcome.has_solution:
                if best:
                    break
                fallback = prioritised(count, solo, deadline)
                if fallback.failure is not None:
                    return [], done, f"joint QP {outcome.status.value}; prioritised start failed: {fallback.failure.reason}"
                best = list(fallback.solutions)
                guesses = [s.trajectory.positions for s in best]
                set_tubes()
                note = "joint SCP started from the prioritised plan"
                continue
            current = [self._solution(problem, v, joint.accelerations_of(v)) for v in range(count)]
            if best and sum(s.objective for s in current) >= sum(s.objective for s in best) * (1 - 1e-4):
                best = current if sum(s.objective for s in current) < sum(s.objective for s in best) else best
                break
            best = current
            guesses = [s.trajectory.positions for s in current]
            variants = (0.0,)  # a conflict-free iterate: plain offsets are the exact linearisation
        return best, done, note


@register("irrtoptacc")
def make_irrtoptacc(**options: object) -> IrrtOptPlanner:
    return IrrtOptPlanner(DerivativeOrder.ACC, **options)


@register("irrtoptdacc")
def make_irrtoptdacc(**options: object) -> IrrtOptPlanner:
    return IrrtOptPlanner(DerivativeOrder.DACC, **options)


@register("irrtoptddacc")
def make_irrtoptddacc(**options: object) -> IrrtOptPlanner:
    return IrrtOptPlanner(DerivativeOrder.DDACC, **options)

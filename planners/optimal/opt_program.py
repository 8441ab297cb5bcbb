"""The model of OPT* for a set of planned vehicles around fixed obstacles and moving ones (other plans).

One builder, two ways to solve it: big-M rows in cvxpy for SCIP or HiGHS, or
the convex part compiled once for :mod:`.branch_and_bound`, which branches on
the disjunctions' faces directly (see :mod:`.opt` for the maths).
"""

from __future__ import annotations

import time

import cvxpy as cp
import numpy as np
import scipy.sparse as sp

from formation_gym.planners.optimal import program
from formation_gym.planners.optimal.branch_and_bound import ConicProgram, Disjunctions, branch_and_bound
from formation_gym.planners.optimal.coordination import VehicleSolution
from formation_gym.planners.optimal.disjunctions import (
    DisjunctionSet, Formulation, ReachBoxes, big_m_rows, default_big_m, obstacle_set, pair_set,
)
from formation_gym.planners.optimal.horizon import step_count
from formation_gym.planners.optimal.orders import objective_value
from formation_gym.planners.optimal.solvers import Solver, SolveOutcome, search_outcome, solve
from formation_gym.planners.optimal.tube import arena_bounds
from formation_gym.planners.problem import PlanningProblem
from formation_gym.planners.trajectory import DiscreteDoubleIntegratorTrajectory


class OptProgram:
    """OPT* over vehicles ``planned`` (variables) with vehicles ``moving`` as known trajectories.

    Built once; :meth:`set_moving` updates the moving vehicles' positions
    (N+1, dim) m and :meth:`solve` re-solves. ``sets`` are the disjunctions;
    ``cvxpy_problem`` holds their big-M rows for SCIP and HiGHS, and is only the
    convex part for the branch-and-bound.
    """

    def __init__(self, problem: PlanningProblem, planned: tuple[int, ...], moving: tuple[int, ...], options: object) -> None:
        self.problem = problem
        self.planned = planned
        self.options = options
        dt = float(problem.dt)
        steps = step_count(problem, "OPT*")
        model = options.norm_model
        inflations = [problem.planning_margin(i) for i in planned]
        pairs = [(i, j) for n, i in enumerate(planned) for j in planned[n + 1 :]] + [(i, j) for i in planned for j in moving]
        separations = [problem.planning_separation(i, j) for i, j in pairs]
        uniform = options.big_m
        if uniform is None and options.formulation is Formulation.REFERENCE:
            uniform = default_big_m(problem, inflations, separations)
        search = options.solver is Solver.BRANCH_AND_BOUND
        self.variables = {i: program.VehicleVariables.create(steps, problem.dim) for i in planned}
        self.moving = {j: cp.Parameter((steps + 1, problem.dim), name=f"moving_{j}") for j in moving}
        reach = {j: ReachBoxes.arena(problem.arena_lower, problem.arena_upper, steps) for j in moving}
        constraints: list[cp.Constraint] = []  # and the big-M rows, unless the branch-and-bound takes the faces
        sets: list[DisjunctionSet] = []
        cost: cp.Expression = 0
        for i, inflation in zip(planned, inflations):
            x, task = self.variables[i], problem.vehicles[i]
            constraints += program.dynamics(x, dt)
            constraints += program.end_states(x, task.start, task.start_velocity, task.goal, task.goal_velocity)
            lower, upper = arena_bounds(
                problem.arena_lower, problem.arena_upper, task.start, task.goal, task.max_acceleration, dt
            )
            constraints += program.limits(x, task.max_speed, task.max_acceleration, lower, upper, model)
            reach[i] = ReachBoxes.of(task, lower, upper, steps, dt)
            for obstacle in problem.obstacles:
                found = obstacle_set(
                    i, task, obstacle, inflation, reach[i], options.formulation, uniform, options.circle_sides
                )
                if found is not None:
                    sets.append(found)
                    constraints += [] if search else big_m_rows(found, x.position, None)
            cost = cost + program.objective(x, options.order, dt, model)
        for (i, j), distance in zip(pairs, separations):
            found = pair_set(i, j, j in self.moving, distance, reach[i], reach[j], options.formulation, uniform)
            if found is not None:
                sets.append(found)
                constraints += [] if search else big_m_rows(found, self.variables[i].position, self._positions(j))
        self.sets = sets
        self.cvxpy_problem = cp.Problem(cp.Minimize(cost), constraints)
        self._search = _FaceSearch(self.cvxpy_problem, sets, self.variables, steps) if search else None
        self.details = {
            "steps": float(steps),
            "binaries": float(sum(s.binaries for s in sets)),
            "big_m": float(max((s.big_m.max() for s in sets), default=0.0)),
        }

    def _positions(self, j: int) -> cp.Expression:
        return self.variables[j].position if j in self.variables else self.moving[j]

    def set_moving(self, positions: dict[int, np.ndarray]) -> None:
        """Positions (N+1, dim) m of every moving vehicle."""
        for j, parameter in self.moving.items():
            parameter.value = np.asarray(positions[j], dtype=float)

    def solve(self, time_limit_s: float | None) -> SolveOutcome:
        if self._search is None:
            return solve(self.cvxpy_problem, self.options.solver, gap=self.options.gap, time_limit_s=time_limit_s)
        moving = {j: parameter.value for j, parameter in self.moving.items()}
        outcome, nodes = self._search.solve(moving, self.options.gap, time_limit_s)
        self.details["nodes"] = float(nodes)
        return outcome

    def solutions(self, outcome: SolveOutcome) -> list[VehicleSolution]:
        """One solution per planned vehicle, or [] when ``outcome`` holds none."""
        if not outcome.has_solution:
            return []
        found = []
        for i in self.planned:
            task = self.problem.vehicles[i]
            u = self.variables[i].acceleration.value
            trajectory = DiscreteDoubleIntegratorTrajectory.from_accelerations(float(self.problem.dt), task.start, task.start_velocity, u)
            cost = objective_value(u, self.options.order, float(self.problem.dt))
            found.append(VehicleSolution(outcome.status, trajectory, cost, outcome.gap, outcome.reason))
        return found


#: (rows, columns, values) of sparse matrix entries.
_Entries = tuple[np.ndarray, np.ndarray, np.ndarray]


class _FaceSearch:
    """The convex part of an OPT* model as a :class:`ConicProgram` and its disjunctions as face rows G x <= h.

    A face n·(r^i_t - o_t) >= c is the row -n·r^i_t (+ n·r^j_t) <= -c (- n·q_t for a moving vehicle's known q_t).
    """

    def __init__(self, convex: cp.Problem, sets: list[DisjunctionSet], variables: dict, steps: int) -> None:
        self.conic, self.columns = ConicProgram.from_cvxpy(convex)
        self.variables = [var for x in variables.values() for var in (x.position, x.velocity, x.acceleration)]
        self.positions = {i: x.position for i, x in variables.items()}
        self.samples = steps + 1
        triplets: list[_Entries] = []
        offsets, counts, self.moving_rows = [], [], []
        row = 0
        for dset in sets:
            step_index, faces = np.nonzero(dset.possible)
            t = dset.steps[step_index]
            normals = dset.faces.normals[faces]
            index = row + np.arange(t.size)
            triplets += self._entries(index, dset.vehicle, t, -normals)
            if dset.other is not None and not dset.moving:
                triplets += self._entries(index, dset.other, t, normals)
            if dset.moving:
                self.moving_rows.append((index, dset.other, t, normals))
            offsets.append(-dset.faces.offsets[faces])
            counts.append(dset.possible.sum(axis=1))
            row += t.size
        rows, cols, vals = (np.concatenate([e[k] for e in triplets]) if triplets else np.zeros(0) for k in range(3))
        G = sp.csr_matrix((vals, (rows.astype(int), cols.astype(int))), shape=(row, self.conic.size))
        start = np.concatenate([[0], np.cumsum(np.concatenate(counts))]) if counts else np.zeros(1)
        self.disjunctions = Disjunctions(G, np.concatenate(offsets) if offsets else np.zeros(0), start.astype(int))

    def _entries(self, index: np.ndarray, vehicle: int, t: np.ndarray, normals: np.ndarray) -> list[_Entries]:
        """Rows ``index`` get the coefficients ``normals`` (K, dim) on r^vehicle_t (cvxpy stacks r column-major)."""
        first = self.columns[self.positions[vehicle].id]
        return [(index, first + axis * self.samples + t, normals[:, axis]) for axis in range(normals.shape[1])]

    def solve(self, moving: dict[int, np.ndarray], gap: float, time_limit_s: float | None) -> tuple[SolveOutcome, int]:
        """Run the search, write the solution into the cvxpy variables; the outcome and the nodes solved."""
        start = time.perf_counter()
        h = self.disjunctions.h.copy()
        for index, other, t, normals in self.moving_rows:
            h[index] -= np.einsum("kd,kd->k", normals, np.asarray(moving[other], dtype=float)[t])
        deadline = None if time_limit_s is None else start + time_limit_s
        found = branch_and_bound(self.conic, self.disjunctions, h=h, gap=gap, deadline=deadline)
        if found.x is not None:
            for var in self.variables:
                first = self.columns[var.id]
                var.value = found.x[first : first + var.size].reshape(var.shape, order="F")
        return search_outcome(found, time.perf_counter() - start), found.nodes

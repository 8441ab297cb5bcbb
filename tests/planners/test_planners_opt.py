"""OPT* (thesis ch. 7): the thesis scenario, the branch-and-bound against SCIP, the formulations, statuses, formations."""

from __future__ import annotations

import importlib.metadata
import time

import numpy as np
import pytest
import scipy.sparse as sp

from formation_gym.errors import PlannerOptionError, PlanningProblemError
from formation_gym.planners.base import make_planner
from formation_gym.planners.optimal import opt  # noqa: F401  (registers optacc, optdacc, optddacc)
from formation_gym.planners.optimal.branch_and_bound import (
    ConicProgram, Disjunctions, SearchOutcome, SearchStatus, branch_and_bound,
)
from formation_gym.planners.optimal.disjunctions import THESIS_BIG_M, default_big_m, reach_radii
from formation_gym.planners.optimal.opt_program import OptProgram
from formation_gym.planners.optimal.solvers import search_outcome
from formation_gym.planners.problem import Box, Cylinder, PlanningProblem, VehicleTask, swap_problem, thesis_scenario
from formation_gym.planners.result import PlanStatus
from formation_gym.planners.trajectory import DiscreteDoubleIntegratorTrajectory

#: Σ||u_t||² of the thesis scenario (issues #7 and #17, SCIP at gap 1e-4) and the tolerance of that comparison.
THESIS_OBJECTIVE = {1.0: 5.996, 0.5: 10.728, 0.2: 26.225}
RELATIVE_TOLERANCE = 1e-3
#: Two exact solvers agree to this (SCIP's rows hold to its 1e-6 feasibility tolerance, Clarabel's to 1e-8).
SAME_OPTIMUM = 1e-6


#: cvxpy 1.8 and newer return SCIP's model, and with it the attained gap.
SCIP_GAP_REPORTED = tuple(int(part) for part in importlib.metadata.version("cvxpy").split(".")[:2]) >= (1, 8)


@pytest.mark.parametrize("dt", [1.0, 0.5, 0.2])
def test_optacc_reproduces_the_thesis_scenario(dt: float) -> None:
    plan = make_planner("optacc").plan(thesis_scenario(dt))
    assert plan.status is PlanStatus.OPTIMAL, plan.reason
    assert plan.verification is not None and plan.verification.ok
    assert plan.objective == pytest.approx(THESIS_OBJECTIVE[dt], rel=RELATIVE_TOLERANCE)
    assert plan.solver == "BNB+CLARABEL"
    assert plan.gap is not None and plan.gap <= 1e-4


@pytest.mark.parametrize("dt, formulation", [(1.0, "reference"), (0.5, "reference"), (1.0, "tight")])
def test_branch_and_bound_matches_an_independent_scip_solve(dt: float, formulation: str) -> None:
    ours = make_planner("optacc").plan(thesis_scenario(dt))
    scip = make_planner("optacc", solver="scip", formulation=formulation).plan(thesis_scenario(dt))
    assert ours.status is PlanStatus.OPTIMAL and scip.status is PlanStatus.OPTIMAL
    assert scip.solver == "SCIP"
    assert ours.objective == pytest.approx(scip.objective, rel=SAME_OPTIMUM)
    if formulation == "reference":  # every step and face, one M
        assert scip.details["binaries"] > ours.details["binaries"] and scip.details["big_m"] > ours.details["big_m"]
    if SCIP_GAP_REPORTED:
        assert scip.gap is not None and scip.gap <= 1e-4
    else:  # cvxpy < 1.8 (Python 3.10) hands out no SCIP model: the gap is unknown, not made up
        assert scip.gap is None


def test_reach_radius_is_attained_by_full_acceleration_then_cruise() -> None:
    dt, vmax, amax, steps = 0.2, 2.0, 2.0, 20
    speeds = np.minimum(vmax, amax * dt * np.arange(steps + 1))
    u = np.column_stack([np.diff(speeds) / dt, np.zeros(steps)])  # along x, |u| <= amax, speed <= vmax
    flown = DiscreteDoubleIntegratorTrajectory.from_accelerations(dt, np.zeros(2), np.zeros(2), u).positions[:, 0]
    assert np.abs(u).max() <= amax + 1e-12
    assert reach_radii(0.0, vmax, amax, dt, steps) == pytest.approx(flown, abs=1e-12)


def test_tight_big_m_rows_hold_at_the_optimum_and_drop_only_unreachable_steps() -> None:
    from formation_gym.planners.optimal.opt import OptOptions
    from formation_gym.planners.optimal.orders import DerivativeOrder

    problem = thesis_scenario(0.2)
    plan = make_planner("optacc").plan(problem)
    r = plan.trajectories[0].positions
    program = OptProgram(problem, (0,), (), OptOptions(order=DerivativeOrder.ACC))
    (box_set,) = program.sets
    faces = box_set.faces
    rows = faces.offsets - r[box_set.steps] @ faces.normals.T  # (T, F); <= M wherever the row exists
    assert np.all(rows[box_set.possible] <= box_set.big_m[box_set.possible] + 1e-9)
    assert np.all(rows.min(axis=1) <= 1e-6)  # each kept step has a face that holds
    assert box_set.steps.size < r.shape[0] // 2  # most steps cannot reach the box at all
    reference_m = default_big_m(problem, [problem.planning_margin(0)], [])
    assert box_set.big_m.max() < 0.2 * reference_m  # each row's own M, far below the one M of the reference


def _one_dimensional(lower: float, upper: float) -> ConicProgram:
    """min (x - 0.4)² = x² - 0.8 x + 0.16 over lower <= x <= upper."""
    A = sp.csr_matrix(np.array([[1.0], [-1.0]]))
    return ConicProgram(sp.csc_matrix([[2.0]]), np.array([-0.8]), A, np.array([upper, -lower]), 0, 2, (), 0.16)


def test_branch_and_bound_finds_the_global_optimum_of_a_disjunction() -> None:
    # x <= 0 or x >= 1: the relaxed optimum x = 0.4 meets neither face; the child x >= 1 (cost 0.36) must be ruled out.
    either = Disjunctions(sp.csr_matrix(np.array([[1.0], [-1.0]])), np.array([0.0, -1.0]), np.array([0, 2]))
    found = branch_and_bound(_one_dimensional(-10.0, 10.0), either, gap=0.0)
    assert found.status is SearchStatus.OPTIMAL
    assert found.x[0] == pytest.approx(0.0, abs=1e-6)
    assert found.objective == pytest.approx(0.16, rel=1e-6)
    assert found.nodes == 3  # root, then both faces


def test_branch_and_bound_proves_infeasibility_and_keeps_its_deadline() -> None:
    either = Disjunctions(sp.csr_matrix(np.array([[1.0], [-1.0]])), np.array([0.0, -1.0]), np.array([0, 2]))
    assert branch_and_bound(_one_dimensional(0.2, 0.8), either).status is SearchStatus.INFEASIBLE
    late = branch_and_bound(_one_dimensional(-10.0, 10.0), either, deadline=time.perf_counter())
    assert late.status is SearchStatus.TIME_LIMIT and late.x is None and late.nodes == 0


def test_search_outcomes_map_to_plan_statuses() -> None:
    point = np.zeros(1)
    limited = search_outcome(SearchOutcome(SearchStatus.TIME_LIMIT, point, 2.0, 1.0, 0.5, 7, "time limit"), 1.0)
    assert limited.status is PlanStatus.FEASIBLE and limited.gap == 0.5 and "time limit" in limited.reason
    empty = search_outcome(SearchOutcome(SearchStatus.TIME_LIMIT, None, None, 1.0, None, 7, "time limit"), 1.0)
    assert empty.status is PlanStatus.TIME_LIMIT and not empty.has_solution
    shaky = search_outcome(SearchOutcome(SearchStatus.NUMERICAL, point, 2.0, -np.inf, None, 7, "1 failed"), 1.0)
    assert shaky.status is PlanStatus.FEASIBLE and shaky.gap is None  # an incumbent, not a proven optimum
    broken = search_outcome(SearchOutcome(SearchStatus.NUMERICAL, None, None, -np.inf, None, 7, "1 failed"), 1.0)
    assert broken.status is PlanStatus.SOLVER_ERROR


def test_thesis_big_m_gives_the_same_optimum() -> None:
    plan = make_planner("optacc", solver="scip", big_m=THESIS_BIG_M).plan(thesis_scenario(1.0))
    assert plan.status is PlanStatus.OPTIMAL
    assert plan.objective == pytest.approx(THESIS_OBJECTIVE[1.0], rel=RELATIVE_TOLERANCE)


def test_milp_variant_on_highs_is_feasible_and_no_better_than_the_misocp() -> None:
    plan = make_planner("optacc", solver="highs").plan(thesis_scenario(1.0))
    assert plan.status is PlanStatus.OPTIMAL and plan.verification.ok
    # The L1 optimum, scored in Σ||u||², cannot beat the exact Σ||u||² optimum.
    assert plan.objective >= THESIS_OBJECTIVE[1.0] * (1 - RELATIVE_TOLERANCE)
    assert plan.solver == "HIGHS"


@pytest.mark.parametrize("name", ["optdacc", "optddacc"])
def test_higher_orders_are_verified_and_smoother(name: str) -> None:
    acc = make_planner("optacc").plan(thesis_scenario(1.0))
    plan = make_planner(name).plan(thesis_scenario(1.0))
    assert plan.status is PlanStatus.OPTIMAL and plan.verification.ok
    order = 1 if name == "optdacc" else 2
    roughness = lambda u: float(np.sum(np.diff(u, n=order, axis=0) ** 2))  # noqa: E731
    assert roughness(plan.trajectories[0].accelerations) <= roughness(acc.trajectories[0].accelerations) + 1e-6


@pytest.mark.parametrize("solver, limit", [("scip", 0.5), ("bnb", 0.0)])
def test_time_limit_returns_the_incumbent_marked_as_such(solver: str, limit: float) -> None:
    plan = make_planner("optacc", solver=solver, formulation="reference").plan(thesis_scenario(0.2), time_limit_s=limit)
    assert plan.status in (PlanStatus.FEASIBLE, PlanStatus.TIME_LIMIT)
    if plan.status is PlanStatus.FEASIBLE:
        assert "time limit" in plan.reason and plan.gap is not None and plan.verification.ok


@pytest.mark.parametrize("solver", ["bnb", "scip"])
def test_thesis_separation_is_reported_infeasible_when_the_starts_are_closer(solver: str) -> None:
    # d_ij = (2 + 2) · 1 s = 4 m, the starts are 3 m apart: infeasible at t = 0, and the solver proves it.
    plan = make_planner("optacc", solver=solver).plan(swap_problem(2, dt=1.0, circle_radius=1.5))
    assert plan.status is PlanStatus.INFEASIBLE
    assert plan.trajectories == ()


#: A 2-UAV swap, 6 m apart, with the thesis separation d_ij = 2 ṙ_max δt = 2 m at the samples. (A smaller
#: ``separation`` than a step's relative motion lets a pair swap sides between samples, with the same cost as
#: passing beside each other; verification rejects such a plan.)
SWAP = swap_problem(2, dt=0.5)


@pytest.mark.parametrize("mode", ["centralised", "prioritised", "distributed"])
def test_two_uav_swap_is_separated_in_every_mode(mode: str) -> None:
    plan = make_planner("optacc", coordination=mode).plan(SWAP)
    assert plan.status.ok, plan.reason
    gaps = np.abs(plan.trajectories[0].positions - plan.trajectories[1].positions).max(axis=1)
    assert gaps.min() >= SWAP.planning_separation(0, 1) - 1e-6  # L∞ at every sample
    assert plan.verification.min_pairwise_separation >= 1.0  # and far apart on the continuous curve
    if mode == "centralised":
        assert plan.status is PlanStatus.OPTIMAL
    else:
        assert plan.status is PlanStatus.FEASIBLE


def test_formation_optimum_agrees_with_scip() -> None:
    ours = make_planner("optacc").plan(SWAP)
    scip = make_planner("optacc", solver="scip").plan(SWAP)
    assert ours.status is PlanStatus.OPTIMAL and scip.status is PlanStatus.OPTIMAL
    assert ours.objective == pytest.approx(scip.objective, rel=SAME_OPTIMUM)


def test_centralised_is_no_worse_than_prioritised() -> None:
    joint = make_planner("optacc").plan(SWAP)
    ordered = make_planner("optacc", coordination="prioritised").plan(SWAP)
    assert joint.objective <= ordered.objective * (1 + 1e-3)


@pytest.mark.parametrize("solver", ["bnb", "scip"])
def test_circle_obstacle_is_avoided_with_its_polygon(solver: str) -> None:
    vehicle = VehicleTask(start=(0.0, 0.0), goal=(6.0, 0.0), max_speed=2.0, max_acceleration=2.0, radius=0.1)
    problem = PlanningProblem(
        (vehicle,), (Cylinder(center=(3.0, 0.2), radius=1.0),), arena_lower=(-1.0, -3.0), arena_upper=(7.0, 3.0),
        dt=1.0, horizon=7.0,
    )
    plan = make_planner("optacc", solver=solver).plan(problem)
    assert plan.status is PlanStatus.OPTIMAL and plan.verification.ok
    centre_distance = np.linalg.norm(plan.trajectories[0].positions - [3.0, 0.2], axis=1)
    assert centre_distance.min() >= 1.0 + problem.planning_margin(0) - 1e-6  # samples outside the grown disc


def test_3d_box_is_avoided() -> None:
    vehicle = VehicleTask(start=(0.0, 0.0, 1.0), goal=(4.0, 0.0, 1.0), max_speed=2.0, max_acceleration=2.0)
    problem = PlanningProblem(
        (vehicle,), (Box(lower=(1.5, -1.0, 0.0), upper=(2.5, 1.0, 2.0)),), dim=3,
        arena_lower=(-1.0, -3.0, 0.0), arena_upper=(5.0, 3.0, 3.0), dt=1.0, horizon=6.0,
    )
    ours = make_planner("optacc").plan(problem)
    scip = make_planner("optacc", solver="scip", formulation="reference").plan(problem)
    assert ours.status is PlanStatus.OPTIMAL and ours.verification.ok
    assert ours.objective == pytest.approx(scip.objective, rel=SAME_OPTIMUM)


def test_bad_options_and_inputs_raise_typed_errors() -> None:
    with pytest.raises(PlannerOptionError):
        make_planner("optacc", solver="clarabel")
    with pytest.raises(PlannerOptionError):
        make_planner("optacc", gap=2.0)
    with pytest.raises(PlannerOptionError):
        make_planner("optacc", formulation="loose")
    with pytest.raises(PlanningProblemError):
        make_planner("optacc").plan(thesis_scenario(None))


@pytest.mark.parametrize("solver, package", [("scip", "pyscipopt"), ("bnb", "clarabel")])
def test_missing_solver_is_a_status_naming_the_pip_package(monkeypatch: pytest.MonkeyPatch, solver: str, package: str) -> None:
    import cvxpy

    monkeypatch.setattr(cvxpy, "installed_solvers", lambda: ["SCS"])
    plan = make_planner("optacc", solver=solver).plan(thesis_scenario(1.0))
    assert plan.status is PlanStatus.SOLVER_NOT_INSTALLED
    assert f"pip install {package}" in plan.reason

"""The SCP formation planner: verified swaps and fields, its bounds, failure statuses, determinism, its geometry."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import shapely

from formation_gym.errors import PlannerOptionError, PlanningProblemError
from formation_gym.planners import PLANNERS
from formation_gym.planners.base import make_planner
from formation_gym.planners.problem import Box, Cylinder, PlanningProblem, VehicleTask, random_field, swap_problem
from formation_gym.planners.result import PlanStatus
from formation_gym.planners.scp.geometry import ObstacleArrays
from formation_gym.planners.scp.linearise import KeepOut

#: Relative slack allowed when comparing two Σ||u||² optima (solver tolerances, Clarabel gap 1e-6).
COST_TOLERANCE = 1e-3


def small_field() -> PlanningProblem:
    """4 UAVs crossing a 10 m field with 10 obstacles (starts 2 m apart), separation 0.5 m, δt = 1 s."""
    return dataclasses.replace(random_field(10, 4, np.random.default_rng(1), dt=1.0), separation=0.5)


def alone_cost(problem: PlanningProblem) -> float:
    """Σ_v of each vehicle's own optimum with the other vehicles removed: a lower bound on the formation's cost."""
    total = 0.0
    for task in problem.vehicles:
        plan = make_planner("scp").plan(problem.with_vehicles((task,)))
        assert plan.ok, plan.reason
        total += plan.objective
    return total


def test_scp_is_registered() -> None:
    assert "scp" in PLANNERS
    assert make_planner("scp").name == "scp"


@pytest.mark.parametrize("problem", [swap_problem(4), small_field()], ids=["swap4", "field4_obstacles10"])
def test_plans_are_verified_and_conflict_free(problem: PlanningProblem) -> None:
    plan = make_planner("scp").plan(problem)
    assert plan.status is PlanStatus.FEASIBLE, plan.reason
    assert plan.verification is not None and plan.verification.ok
    required = min(problem.required_separation(i, j) for i in range(4) for j in range(i + 1, 4))
    assert plan.verification.min_pairwise_separation >= required - 1e-3
    # The stated objective is the returned trajectories' Σ||u_t||², and the energy integral is J δt.
    cost = sum(float(np.sum(t.accelerations**2)) for t in plan.trajectories)
    assert plan.objective == pytest.approx(cost, rel=1e-12)
    assert plan.details["energy_integral"] == pytest.approx(cost * problem.dt)


def test_a_swap_costs_more_than_flying_alone_and_no_more_than_irrtopt() -> None:
    """The formation optimum lies above the vehicles' separate optima (a relaxation) and, on a 4-UAV swap where
    IRRTOPTACC also finds a plan, SCP's local optimum is not worse than IRRTOPTACC's tube optimum."""
    pytest.importorskip("ompl")
    problem = swap_problem(4)
    plan = make_planner("scp").plan(problem)
    reference = make_planner("irrtoptacc").plan(problem)
    assert plan.ok and reference.ok, (plan.reason, reference.reason)
    assert plan.objective >= alone_cost(problem) * (1 - COST_TOLERANCE)
    assert plan.objective <= reference.objective * (1 + COST_TOLERANCE)


def test_a_lone_vehicle_on_an_open_line_gets_the_unconstrained_optimum() -> None:
    """Straight rest-to-rest flight in N steps: the least Σ||u||² is the closed-form minimum-norm input."""
    task = VehicleTask(start=(0.0, 0.0), goal=(3.0, 0.0), max_speed=5.0, max_acceleration=5.0)
    problem = PlanningProblem((task,), arena_lower=(-1.0, -1.0), arena_upper=(4.0, 1.0), dt=0.5, horizon=4.0)
    plan = make_planner("scp").plan(problem)
    steps, dt = 8, 0.5
    # x_N = Σ_k G_k u_k with G_k the k-th column block of the reachability map; rest-to-rest to 3 m along x.
    g = np.array([[dt * dt * (steps - k - 0.5) for k in range(steps)], [dt for _ in range(steps)]])
    u = g.T @ np.linalg.solve(g @ g.T, np.array([3.0, 0.0]))
    assert plan.ok, plan.reason
    assert plan.objective == pytest.approx(float(u @ u), rel=COST_TOLERANCE)


def test_a_goal_inside_an_obstacle_is_infeasible() -> None:
    task = VehicleTask(start=(0.0, 0.0), goal=(4.0, 0.0), max_speed=2.0, max_acceleration=2.0)
    disc = Cylinder(center=(4.0, 0.0), radius=0.5)
    problem = PlanningProblem((task,), (disc,), arena_lower=(-1.0, -2.0), arena_upper=(6.0, 2.0), dt=0.5, horizon=6.0)
    plan = make_planner("scp").plan(problem)
    assert plan.status is PlanStatus.INFEASIBLE and plan.trajectories == ()
    assert "goal" in plan.reason and "obstacle 0" in plan.reason


def test_starts_closer_than_the_separation_are_infeasible() -> None:
    # Thesis d_ij = (2 + 2) m/s · 0.5 s = 2 m; the two starts are 1.6 m apart.
    plan = make_planner("scp").plan(swap_problem(2, circle_radius=0.8))
    assert plan.status is PlanStatus.INFEASIBLE
    assert "starts 1.6 m apart" in plan.reason


def test_a_horizon_too_short_for_the_bounds_is_infeasible() -> None:
    plan = make_planner("scp").plan(swap_problem(4, horizon=1.5))  # 6 m at ṙ_max = 2 m/s needs > 3 s
    assert plan.status is PlanStatus.INFEASIBLE
    assert "horizon" in plan.reason


def test_ill_posed_input_raises_typed_errors() -> None:
    with pytest.raises(PlanningProblemError, match="δt and the horizon"):
        make_planner("scp").plan(swap_problem(2, dt=None))
    task = VehicleTask(start=(0.0, 0.0), goal=(2.0, 0.0), waypoints=[(1.0, 0.5)], max_speed=2.0, max_acceleration=2.0)
    routed = PlanningProblem((task,), arena_lower=(-1, -1), arena_upper=(3, 1), dt=0.5, horizon=4.0)
    with pytest.raises(PlanningProblemError, match="waypoints"):
        make_planner("scp").plan(routed)
    with pytest.raises(PlannerOptionError, match="tolerance"):
        make_planner("scp", tolerance=0.0)
    with pytest.raises(PlannerOptionError, match="pair_release"):
        make_planner("scp", pair_reach=0.5, pair_release=0.2)


def test_same_input_same_plan_bit_for_bit() -> None:
    problem = small_field()
    first, second = make_planner("scp").plan(problem), make_planner("scp").plan(problem)
    assert first.ok and first.objective == second.objective
    for a, b in zip(first.trajectories, second.trajectories):
        assert np.array_equal(a.accelerations, b.accelerations)


def test_a_time_limit_returns_a_status_not_an_exception() -> None:
    problem = dataclasses.replace(random_field(10, 8, np.random.default_rng(1), size=20.0, dt=1.0), separation=0.5)
    plan = make_planner("scp").plan(problem, time_limit_s=1e-3)
    assert plan.status in (PlanStatus.TIME_LIMIT, PlanStatus.FEASIBLE)
    assert plan.status is PlanStatus.FEASIBLE or "time limit" in plan.reason


def test_three_dimensional_problems_are_planned() -> None:
    a = VehicleTask(start=(0.0, 0.0, 1.0), goal=(4.0, 0.0, 1.0), max_speed=2.0, max_acceleration=2.0)
    b = VehicleTask(start=(4.0, 0.0, 1.0), goal=(0.0, 0.0, 1.0), max_speed=2.0, max_acceleration=2.0)
    problem = PlanningProblem(
        (a, b), (Box(lower=(1.8, -0.3, 0.0), upper=(2.2, 0.3, 3.0)),), dim=3,
        arena_lower=(-1.0, -2.0, 0.0), arena_upper=(5.0, 2.0, 3.0), dt=0.5, horizon=6.0, separation=0.5,
    )
    plan = make_planner("scp").plan(problem)
    assert plan.status is PlanStatus.FEASIBLE and plan.verification.ok, plan.reason


def test_chord_obstacle_distances_are_proven_lower_bounds() -> None:
    """Independent check with shapely: the closest points lie on the chord and the obstacle, and the bound holds."""
    rng = np.random.default_rng(7)
    obstacles = (Box(lower=(1.0, 1.0), upper=(2.0, 3.0)), Cylinder(center=(4.0, 2.0), radius=0.8))
    shapes = [shapely.box(1.0, 1.0, 2.0, 3.0), shapely.Point(4.0, 2.0).buffer(0.8, quad_segs=512)]
    arrays = ObstacleArrays(obstacles, 2)
    a, b = rng.uniform(0.0, 5.0, size=(200, 2)), rng.uniform(0.0, 5.0, size=(200, 2))
    which = np.arange(200) % 2
    p, q, lower = arrays.closest(a, b, which)
    for k in range(200):
        exact = shapely.LineString([a[k], b[k]]).distance(shapes[which[k]])
        assert lower[k] <= exact + 1e-4  # the disc polygon is inside the disc by < 1e-5 m
        assert lower[k] >= exact - 1e-6 * max(1.0, np.linalg.norm(b[k] - a[k]))
        assert shapely.LineString([a[k], b[k]]).distance(shapely.Point(p[k])) < 1e-9
        assert shapes[which[k]].buffer(1e-4).contains(shapely.Point(q[k]))


def test_a_clear_reference_meets_its_own_rows() -> None:
    """The support property behind monotone descent: rows linearised about a certified iterate hold there."""
    problem = swap_problem(4)
    plan = make_planner("scp").plan(problem)
    positions = np.stack([t.positions for t in plan.trajectories])
    keep = KeepOut(problem, positions.shape[1] - 1)
    measure = keep.measure(positions, 0.0)
    every_pair = np.ones(measure.pair_gap.shape, dtype=bool)
    distance = keep.row_distance(np.stack([t.accelerations for t in plan.trajectories]), 0.0)
    rows = keep.rows(positions, measure, distance, every_pair, np.zeros(measure.obstacle_gap.shape, dtype=bool))
    clear = measure.pair_gap.ravel() >= distance.ravel()
    assert clear.any()
    for shift in (0, 1):
        relative = positions[rows.first, rows.step + shift] - positions[rows.second, rows.step + shift]
        residual = np.einsum("kd,kd->k", rows.normal, relative) - rows.offset
        assert residual[clear].min() >= -1e-9


def test_pair_row_distances_follow_the_reference_inputs_up_to_the_worst_case() -> None:
    """d^row = d^plan + ||ū^i - ū^j|| δt² / 8 + margin, capped at the worst-case d_ij = d^plan + e_i + e_j."""
    problem = dataclasses.replace(swap_problem(3), separation=0.5)  # δt = 0.5 s, r̈_max = 2 m/s²
    keep = KeepOut(problem, 4)
    worst = 0.5 + 2 * 2.0 * 0.5**2 / 8.0
    inputs = np.zeros((3, 4, 2))
    inputs[0, 1] = (1.0, 0.0)  # pair (0, 1), step 1: ||ū^0 - ū^1|| = 1 m/s²
    inputs[0, 2], inputs[1, 2] = (2.0, 0.0), (-2.0, 0.0)  # pair (0, 1), step 2: 4 m/s², the most r̈_max allows
    distance = keep.row_distance(inputs, 0.05)
    pair = {(int(i), int(j)): k for k, (i, j) in enumerate(zip(keep.first, keep.second))}
    assert keep.distance == pytest.approx(np.full(3, worst))
    assert distance[pair[(1, 2)], 0] == pytest.approx(0.5 + 0.05)  # equal inputs: no relative arc
    assert distance[pair[(0, 1)], 1] == pytest.approx(0.5 + 1.0 * 0.5**2 / 8.0 + 0.05)
    assert distance[pair[(0, 1)], 2] == pytest.approx(worst)  # 0.5 + 0.125 + 0.05 would exceed d_ij
    assert np.all(distance <= keep.distance[:, None])


def test_a_32_uav_field_couples_only_the_close_pairs() -> None:
    """The 32-UAV bench field plans, verified, and far fewer pair steps are coupled than exist."""
    problem = dataclasses.replace(random_field(10, 32, np.random.default_rng(4), size=40.0, dt=1.0), separation=0.5)
    plan = make_planner("scp").plan(problem)
    assert plan.status is PlanStatus.FEASIBLE and plan.verification.ok, plan.reason
    steps = plan.trajectories[0].accelerations.shape[0]
    assert plan.details["active_pair_steps"] < 0.05 * (32 * 31 / 2) * steps

"""Verification on the continuous trajectory, the problem's validation and the registry."""

from __future__ import annotations

import numpy as np
import pytest

from formation_gym.errors import PlanningProblemError, UnknownPlannerError
from formation_gym.planners import (
    Box,
    Cylinder,
    DiscreteDoubleIntegratorTrajectory,
    Plan,
    PlanningProblem,
    PlanStatus,
    VehicleTask,
    make_planner,
    verified,
    verify_plan,
)
from formation_gym.planners.problem import random_field, swap_problem, thesis_scenario
from formation_gym.planners.trajectory import PiecewisePolynomial
from formation_gym.planners.verify import _grid as verifier_grid


def _bang_bang(start: np.ndarray, goal: np.ndarray, duration: float, dt: float) -> DiscreteDoubleIntegratorTrajectory:
    """Rest-to-rest straight flight: accelerate for half the time, brake for the other half."""
    steps = round(duration / dt)
    direction = goal - start
    acceleration = 4.0 * direction / duration**2
    controls = np.array([acceleration if k < steps // 2 else -acceleration for k in range(steps)])
    return DiscreteDoubleIntegratorTrajectory.from_accelerations(dt, start, np.zeros_like(start), controls)


def _line(start: tuple[float, float], goal: tuple[float, float], duration: float) -> PiecewisePolynomial:
    """Constant-velocity segment (not at rest: only the geometry matters where it is used)."""
    start_, goal_ = np.array(start), np.array(goal)
    coefficients = np.stack([start_, (goal_ - start_) / duration], axis=1)[None]
    return PiecewisePolynomial(np.array([0.0, duration]), coefficients)


def _open_field(*obstacles: Box | Cylinder, max_speed: float = 100.0) -> PlanningProblem:
    vehicle = VehicleTask(start=(0.0, 0.0), goal=(10.0, 0.0), max_speed=max_speed, max_acceleration=100.0)
    return PlanningProblem((vehicle,), obstacles, arena_lower=(-1.0, -5.0), arena_upper=(11.0, 5.0))


def test_a_thin_wall_crossed_between_samples_is_caught() -> None:
    """At 10 m/s a 5 mm wall lasts 0.5 ms, far less than the 50 ms sample step: only the proof can see it."""
    wall = Box(lower=(5.0125, -1.0), upper=(5.0175, 1.0))
    times = np.linspace(0.0, 1.0, 21)
    samples = _line((0.0, 0.0), (10.0, 0.0), 1.0).sample(times).position
    assert np.all(wall.signed_distance(samples) > 0), (
        "the wall must fall between samples for this test to mean anything"
    )
    report = verify_plan(_open_field(wall), (_line((0.0, 0.0), (10.0, 0.0), 1.0),))
    assert not report.ok
    assert report.min_obstacle_clearance < 0
    assert any("obstacle" in v for v in report.violations)


def test_passing_close_to_an_obstacle_is_proven_clear() -> None:
    disc = Cylinder(center=(5.0, 0.05), radius=0.04)
    report = verify_plan(_open_field(disc), (_line((0.0, 0.0), (10.0, 0.0), 1.0),))
    assert not any("obstacle" in v for v in report.violations)
    assert report.min_obstacle_clearance == pytest.approx(0.01, abs=1e-6)


def test_thesis_straight_flight_collides_and_without_the_box_verifies() -> None:
    problem = thesis_scenario(dt=0.5)
    straight = _bang_bang(np.array([0.0, 0.0]), np.array([5.0, 10.0]), 12.0, 0.5)
    report = verify_plan(problem, (straight,))
    assert not report.ok and report.min_obstacle_clearance < 0
    clear = verify_plan(_without_obstacles(problem), (straight,))
    assert clear.ok, clear.violations
    assert clear.max_acceleration == pytest.approx(4 * np.hypot(5, 10) / 144, rel=1e-9)


def _without_obstacles(problem: PlanningProblem) -> PlanningProblem:
    return PlanningProblem(problem.vehicles, (), arena_lower=problem.arena_lower, arena_upper=problem.arena_upper)


def test_speed_and_end_state_violations_are_reported() -> None:
    problem = _open_field(max_speed=1.0)
    report = verify_plan(problem, (_line((0.0, 0.0), (10.0, 0.0), 2.0),))
    text = " ".join(report.violations)
    assert "speed" in text and "goal velocity" in text and "start velocity" in text


def test_an_inconsistent_double_integrator_is_a_dynamics_violation() -> None:
    good = _bang_bang(np.array([0.0, 0.0]), np.array([10.0, 0.0]), 4.0, 0.5)
    positions = good.positions.copy()
    positions[4] += (0.0, 0.3)
    jumped = DiscreteDoubleIntegratorTrajectory(0.5, positions, good.velocities, good.accelerations)
    assert "dynamics" in " ".join(verify_plan(_open_field(), (jumped,)).violations)
    assert verify_plan(_open_field(), (good,)).ok


def test_a_swap_with_required_separation_fails_and_offset_flights_pass() -> None:
    problem = swap_problem(2, dt=0.5, separation=0.5)
    through = tuple(_bang_bang(v.start, v.goal, 6.0, 0.5) for v in problem.vehicles)
    assert any("separation" in v for v in verify_plan(problem, through).violations)
    apart = PlanningProblem(
        (
            VehicleTask(start=(-3.0, 1.0), goal=(3.0, 1.0), max_speed=2.0, max_acceleration=2.0),
            VehicleTask(start=(3.0, -1.0), goal=(-3.0, -1.0), max_speed=2.0, max_acceleration=2.0),
        ),
        arena_lower=(-4.0, -4.0),
        arena_upper=(4.0, 4.0),
        separation=0.5,
    )
    flights = tuple(_bang_bang(v.start, v.goal, 6.0, 0.5) for v in apart.vehicles)
    report = verify_plan(apart, flights)
    assert report.ok, report.violations
    assert report.min_pairwise_separation == pytest.approx(2.0, abs=1e-9)


def test_verified_turns_a_failing_ok_plan_into_verification_failed() -> None:
    problem = thesis_scenario(dt=0.5)
    straight = _bang_bang(np.array([0.0, 0.0]), np.array([5.0, 10.0]), 8.0, 0.5)
    plan = verified(problem, Plan(PlanStatus.OPTIMAL, (straight,), "test", "none", 0.0))
    assert plan.status is PlanStatus.VERIFICATION_FAILED and not plan.ok
    assert "obstacle" in plan.reason


@pytest.mark.parametrize(
    ("build", "field"),
    [
        (
            lambda: VehicleTask(start=(0.0, np.nan), goal=(1.0, 1.0), max_speed=1.0, max_acceleration=1.0),
            "VehicleTask.start",
        ),
        (
            lambda: VehicleTask(start=(0.0, 0.0), goal=(1.0, 1.0), max_speed=-1.0, max_acceleration=1.0),
            "VehicleTask.max_speed",
        ),
        (lambda: Box(lower=(1.0, 1.0), upper=(0.0, 2.0)), "Box.upper"),
        (lambda: Cylinder(center=(0.0, 0.0), radius=0.0), "Cylinder.radius"),
        (
            lambda: PlanningProblem(
                (VehicleTask(start=(0.0, 0.0), goal=(9.0, 0.0), max_speed=1.0, max_acceleration=1.0),),
                arena_lower=(-1.0, -1.0),
                arena_upper=(5.0, 5.0),
            ),
            "PlanningProblem.vehicles[0].goal",
        ),
        (lambda: thesis_scenario(dt=0.0), "PlanningProblem.dt"),
    ],
)
def test_malformed_problems_raise_naming_the_field(build, field: str) -> None:
    with pytest.raises(PlanningProblemError) as error:
        build()
    assert error.value.field == field


def test_unknown_planner_lists_the_known_names() -> None:
    with pytest.raises(UnknownPlannerError, match="min_snap"):
        make_planner("no_such_planner")


def test_random_field_is_seeded_and_keeps_ends_clear() -> None:
    first, second = (random_field(6, 3, np.random.default_rng(7)) for _ in range(2))
    assert [o.signed_distance(np.zeros((1, 2)))[0] for o in first.obstacles] == [
        o.signed_distance(np.zeros((1, 2)))[0] for o in second.obstacles
    ]
    ends = np.vstack([np.vstack([v.start, v.goal]) for v in first.vehicles])
    assert all(np.all(o.signed_distance(ends) > 1.0) for o in first.obstacles)


def test_a_minimum_snap_curve_clipping_a_small_obstacle_between_samples_is_caught() -> None:
    """A 100-waypoint minimum-snap curve and a 1 cm cylinder on it halfway between two grid samples.

    Most intervals are proven by the per-piece speed bound; the clip must still be found.
    """
    steps = np.random.default_rng(100).normal(size=(99, 3))
    route = np.vstack([np.zeros(3), np.cumsum(steps / np.linalg.norm(steps, axis=1, keepdims=True), axis=0)])
    task = VehicleTask(start=route[0], goal=route[-1], waypoints=route[1:-1], max_speed=2.0, max_acceleration=2.0)
    arena = {"dim": 3, "arena_lower": route.min(axis=0) - 1.0, "arena_upper": route.max(axis=0) + 1.0}
    trajectory = make_planner("min_snap").fit_vehicle(task)[0].trajectory
    grid = verifier_grid(trajectory)
    k = grid.shape[0] // 2
    centre = trajectory.sample(np.array([(grid[k] + grid[k + 1]) / 2.0])).position[0]
    pillar = Cylinder(center=centre[:2], radius=0.01, z_min=centre[2] - 0.01, z_max=centre[2] + 0.01)
    assert np.all(pillar.signed_distance(trajectory.sample(grid).position) > 0.0), "the clip must fall between samples"
    assert verify_plan(PlanningProblem((task,), (), **arena), (trajectory,)).ok
    report = verify_plan(PlanningProblem((task,), (pillar,), **arena), (trajectory,))
    assert not report.ok and report.min_obstacle_clearance < 0
    assert any("obstacle" in v for v in report.violations)

"""IRRTOPT* (thesis ch. 7): the tube stays in free space, the thesis scenario, formations in every mode."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from formation_gym.planners.base import make_planner
from formation_gym.planners.optimal import irrtopt  # noqa: F401  (registers irrtoptacc, ...)
from formation_gym.planners.optimal.horizon import step_count
from formation_gym.planners.optimal.sampling import SamplingAlgorithm, plan_path
from formation_gym.planners.optimal.tube import Tube, between_samples_allowance, build_tube, narrow_stretch_discs, resample
from formation_gym.planners.problem import Box, Cylinder, PlanningProblem, VehicleTask, random_field, swap_problem, thesis_scenario
from formation_gym.planners.result import PlanStatus

#: OPTACC's optimum of the thesis scenario (test_planners_opt.py reproduces it).
OPTACC_OBJECTIVE = {1.0: 5.996, 0.5: 10.728}


def shapely_obstacle(obstacle: object) -> shapely.Geometry:
    if isinstance(obstacle, Box):
        return shapely.box(*obstacle.lower[:2], *obstacle.upper[:2])
    return shapely.Point(*obstacle.center)


@pytest.mark.parametrize(
    "problem", [thesis_scenario(1.0), thesis_scenario(0.5), random_field(5, 1, np.random.default_rng(4), dt=0.5)],
    ids=["thesis_dt1", "thesis_dt05", "field5"],
)
def test_tube_stays_in_free_space_between_samples(problem: PlanningProblem) -> None:
    """Independent check with shapely: hull of consecutive tube discs, grown by the between-samples allowance, misses every obstacle."""
    task = problem.vehicles[0]
    steps = step_count(problem, "test")
    path = plan_path(problem, 0, SamplingAlgorithm.INFORMED_RRT_STAR, seed=0, iterations=300, time_limit_s=None)
    tube = build_tube(resample(path.points, steps), problem.obstacles, body_radius=task.radius,
                      max_acceleration=task.max_acceleration, dt=problem.dt, cap=50.0)
    assert not tube.empty_steps
    grow = between_samples_allowance(task.max_acceleration, problem.dt) + task.radius
    for t in range(steps):
        discs = [shapely.Point(*tube.centres[k]).buffer(tube.radii[k], quad_segs=256) for k in (t, t + 1)]
        hull = shapely.convex_hull(shapely.union(*discs))
        for obstacle in problem.obstacles:
            gap = hull.distance(shapely_obstacle(obstacle))
            if not isinstance(obstacle, Box):
                gap -= obstacle.radius
            assert gap >= grow - 1e-4 * max(1.0, tube.radii[t]), (t, obstacle)


@pytest.mark.parametrize("dt", [1.0, 0.5])
def test_irrtoptacc_on_the_thesis_scenario(dt: float) -> None:
    plan = make_planner("irrtoptacc").plan(thesis_scenario(dt))
    assert plan.status is PlanStatus.FEASIBLE and plan.verification.ok, plan.reason
    # The tube only needs the between-samples allowance, not the full d_l: it may beat OPT*'s margin-bound optimum,
    # but not by much, and a poor tube would cost far more.
    assert 0.9 * OPTACC_OBJECTIVE[dt] <= plan.objective <= 1.1 * OPTACC_OBJECTIVE[dt]


@pytest.mark.parametrize("name", ["irrtoptdacc", "irrtoptddacc"])
def test_higher_orders_verify(name: str) -> None:
    plan = make_planner(name).plan(thesis_scenario(0.5))
    assert plan.status is PlanStatus.FEASIBLE and plan.verification.ok


def test_resolve_reuses_the_cached_program() -> None:
    planner = make_planner("irrtoptacc")
    first = planner.plan(thesis_scenario(0.5), seed=1)
    second = planner.plan(thesis_scenario(0.5), seed=1)
    assert len(planner._programs) == 1
    assert first.objective == pytest.approx(second.objective, rel=1e-9)


@pytest.mark.parametrize("mode", ["centralised", "prioritised", "distributed"])
def test_two_uav_swap_is_separated(mode: str) -> None:
    problem = swap_problem(2, dt=0.5)
    plan = make_planner("irrtoptacc", coordination=mode).plan(problem)
    assert plan.status is PlanStatus.FEASIBLE and plan.verification.ok, plan.reason
    assert plan.verification.min_pairwise_separation >= problem.required_separation(0, 1) - 1e-3


def test_centralised_beats_prioritised_on_the_swap() -> None:
    problem = swap_problem(2, dt=0.5)
    joint = make_planner("irrtoptacc").plan(problem)
    ordered = make_planner("irrtoptacc", coordination="prioritised").plan(problem)
    assert joint.objective < ordered.objective


def test_3d_single_vehicle() -> None:
    vehicle = VehicleTask(start=(0.0, 0.0, 1.0), goal=(4.0, 0.0, 1.0), max_speed=2.0, max_acceleration=2.0)
    problem = PlanningProblem(
        (vehicle,), (Box(lower=(1.5, -1.0, 0.0), upper=(2.5, 1.0, 2.0)),), dim=3,
        arena_lower=(-1.0, -3.0, 0.0), arena_upper=(5.0, 3.0, 3.0), dt=0.5, horizon=6.0,
    )
    plan = make_planner("irrtoptacc").plan(problem)
    assert plan.status is PlanStatus.FEASIBLE and plan.verification.ok, plan.reason


def test_budget_rule_option_runs() -> None:
    plan = make_planner("irrtoptacc", iterations="auto").plan(thesis_scenario(1.0))
    assert plan.status is PlanStatus.FEASIBLE and plan.verification.ok
    assert plan.details["irrt_iterations"] > 100


def _pillar_swap() -> PlanningProblem:
    """The leaderboard's 2-UAV pillar case (formation_obstacles_v0, seed 0) as the baseline poses it: δt 0.2 s, T 9.4 s."""
    vehicles = tuple(
        VehicleTask(start=start, goal=goal, max_speed=2.0, max_acceleration=2.0, radius=0.402)
        for start, goal in (((0.0685, -0.1151), (10.0, 0.0)), ((9.7705, -0.2417), (0.0, 0.0)))
    )
    return PlanningProblem(vehicles, (Cylinder(center=(5.0, 0.0), radius=1.0),), arena_lower=(-3.0, -8.0),
                           arena_upper=(13.0, 8.0), dt=0.2, horizon=9.4)


def test_head_on_pillar_swap_reroutes_one_vehicle_round_the_other_side() -> None:
    """Both IRRT* paths round the pillar's south side, where the tube is 0.13 m wide: no joint or prioritised QP is
    feasible in 9.4 s, so vehicle 1 is re-planned around vehicle 0's narrow stretch and passes north."""
    problem = _pillar_swap()
    paths = [plan_path(problem, v, SamplingAlgorithm.INFORMED_RRT_STAR, seed=7919 * v, iterations=300, time_limit_s=None).points
             for v in range(2)]
    sides = [np.sign(p[np.argmin(np.abs(p[:, 0] - 5.0)), 1]) for p in paths]  # y of the vertex nearest the pillar
    assert sides[0] == sides[1], "the test needs both first paths on the same side of the pillar"
    plan = make_planner("irrtoptacc").plan(problem)
    assert plan.status is PlanStatus.FEASIBLE and plan.verification.ok, plan.reason
    assert plan.details["rerouted_vehicles"] == 1.0
    at_pillar = [t.sample(np.array([t.duration / 2])).position[0, 1] for t in plan.trajectories]
    assert np.sign(at_pillar[0]) != np.sign(at_pillar[1])


def test_narrow_stretch_discs_cover_only_the_narrow_chords() -> None:
    centres = np.column_stack([np.linspace(0.0, 4.0, 5), np.zeros(5)])
    tube = Tube(centres, np.array([2.0, 2.0, 0.1, 0.1, 2.0]), ())
    discs = narrow_stretch_discs(tube, distance=0.8, growth=0.5)
    assert discs and all(d.radius == pytest.approx(0.1 + 0.8 - 0.5) for d in discs)
    xs = [float(d.center[0]) for d in discs]
    assert min(xs) == pytest.approx(2.0) and max(xs) == pytest.approx(3.0)  # only the chord p_2 p_3 is narrow
    assert max(np.diff(sorted(set(xs)))) <= (0.1 + 0.8) / 4 + 1e-12


def test_clarabel_assembly_solves_the_cvxpy_statement_of_the_joint_program() -> None:
    """The sparse joint QP handed to Clarabel is the program of :mod:`.program` in cvxpy (same optimum to tolerance)."""
    cp = pytest.importorskip("cvxpy")
    from formation_gym.planners.optimal import program
    from formation_gym.planners.optimal.irrtopt import _unit_normals
    from formation_gym.planners.optimal.orders import DerivativeOrder, NormModel, objective_value
    from formation_gym.planners.optimal.tube import arena_bounds
    from formation_gym.planners.optimal.tube_qp import JointTubeQP

    problem, order, distance = swap_problem(2, dt=0.5), DerivativeOrder.DACC, 0.6
    steps, dt = step_count(problem, "test"), problem.dt
    centres = [resample(np.array([v.start, v.goal]), steps) for v in problem.vehicles]
    radii = np.full(steps + 1, 1.5)
    normals = _unit_normals(centres[0], centres[1], distance)
    joint = JointTubeQP(2, steps, 2, dt, order, problem.arena_lower, problem.arena_upper)
    for block, task, c in zip(joint.blocks, problem.vehicles, centres):
        block.set(task, c, radii)
    joint.set_pair(0, 1, normals, distance)
    assert joint.solve().has_solution
    ours = [joint.accelerations_of(v) for v in range(2)]

    xs, constraints = [program.VehicleVariables.create(steps, 2) for _ in range(2)], []
    for x, task, c in zip(xs, problem.vehicles, centres):
        lower, upper = arena_bounds(problem.arena_lower, problem.arena_upper, task.start, task.goal, task.max_acceleration, dt)
        constraints += [*program.dynamics(x, dt), *program.end_states(x, task.start, task.start_velocity, task.goal, task.goal_velocity),
                        *program.limits(x, task.max_speed, task.max_acceleration, lower, upper, NormModel.SECOND_ORDER_CONE),
                        cp.norm(x.position - c, 2, axis=1) <= radii]
    relative = xs[0].position - xs[1].position
    constraints += [cp.sum(cp.multiply(normals, relative[:-1]), axis=1) >= distance,
                    cp.sum(cp.multiply(normals, relative[1:]), axis=1) >= distance]
    reference = cp.Problem(cp.Minimize(sum(program.objective(x, order, dt, NormModel.SECOND_ORDER_CONE) for x in xs)), constraints)
    reference.solve(solver="CLARABEL")
    assert reference.status == cp.OPTIMAL
    cost = sum(objective_value(u, order, dt) for u in ours)
    assert cost == pytest.approx(reference.value, rel=1e-6)
    for u, x in zip(ours, xs):
        assert np.abs(u - x.acceleration.value).max() < 1e-4

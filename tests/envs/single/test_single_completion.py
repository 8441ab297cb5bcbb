"""Completion resolved to the controller tick, and the step's mean power, in the single-UAV tasks and env."""

from __future__ import annotations

import dataclasses
import math

import gymnasium as gym
import numpy as np
import pytest

import formation_gym  # noqa: F401
from formation_gym.baselines.trajectory_policy import TrajectoryPolicy
from formation_gym.envs.missions import load_mission
from formation_gym.envs.single.task import heading, wrap_angle
from formation_gym.envs.single.tasks.hover import HOLD_RADIUS_M, HOLD_SPEED_M_S, HOLD_TIME_S, HOLD_YAW_RAD, HoverTask
from formation_gym.envs.single.tasks.route import LANDED_SPEED_M_S, RouteTask
from formation_gym.envs.tick_trace import TickTrace
from formation_gym.envs.world import CollisionEvent, CollisionKind
from formation_gym.planners import make_planner
from formation_gym.planners.problem import thesis_scenario

DT = 0.004
TICKS = 10
STEP_S = TICKS * DT


def _trace(positions: np.ndarray, velocities: np.ndarray | None = None, yaw: float = 0.0) -> TickTrace:
    """A one-vehicle trace of len(positions) ticks: those positions (m) and velocities (m/s), heading ``yaw``."""
    trace = TickTrace(num_vehicles=1, dt=DT, capacity=len(positions))
    trace.ticks = len(positions)
    trace.rows[:, 0, 0:3] = positions
    trace.rows[:, 0, 3:6] = 0.0 if velocities is None else velocities
    trace.rows[:, 0, 6:10] = [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]
    trace.energy_j[:, 0] = 100.0 * np.arange(1, len(positions) + 1)
    return trace


def test_a_constant_speed_approach_completes_at_the_tick_it_enters_the_acceptance_radius():
    # Arrange: the chapter-7 goal (acceptance radius 5 cm) approached along x at 1 m/s, the radius crossed
    # inside the agent step
    task = RouteTask(load_mission("thesis_obstacles"))
    task.reset(np.random.default_rng(0))
    goal, radius, speed = task.route[-1], task.radii[-1], 1.0
    start_gap = radius + 0.0137  # m from the goal at the step's start
    gaps = start_gap - speed * DT * np.arange(1, TICKS + 1)
    trace = _trace(goal - np.outer(gaps, [1.0, 0.0, 0.0]), np.tile([speed, 0.0, 0.0], (TICKS, 1)))
    entered = int(np.argmax(gaps <= radius))  # first tick inside the radius
    assert 0 < entered < TICKS - 1
    # Act
    step = task.evaluate(3.0, trace.states(TICKS - 1, 3.0), (), trace)
    # Assert
    assert step.success and step.completion_tick == entered
    assert trace.time_s(entered, 3.0) < 3.0
    without_trace = task.evaluate(3.0, trace.states(TICKS - 1, 3.0), ())
    assert without_trace.completion_tick is None


def test_a_landing_at_home_completes_at_the_first_slow_tick_after_touchdown():
    # Arrange: the last point of wp3 (home, landed) within reach; the vehicle touches the ground at tick 3
    # and slows below the landed speed at tick 6
    task = RouteTask(load_mission("wp3"))
    task.reset(np.random.default_rng(0))
    task.next_index = len(task.route) - 1
    speeds = np.array([0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.25, 0.2, 0.1, 0.05])
    touchdown, slow = 3, int(np.argmax(speeds < LANDED_SPEED_M_S))
    trace = _trace(np.tile(task.route[-1], (TICKS, 1)), np.outer(speeds, [0.0, 0.0, -1.0]))
    ground = CollisionEvent(0, CollisionKind.GROUND, -1, 0.6)
    trace.collisions, trace.collision_ticks = (ground,) * (TICKS - touchdown), tuple(range(touchdown, TICKS))
    # Act
    step = task.evaluate(60.0, trace.states(TICKS - 1, 60.0), trace.collisions, trace)
    # Assert: not at touchdown (still too fast), at the first slow tick
    assert step.success and step.completion_tick == slow > touchdown


def test_hover_completes_one_hold_time_after_the_tick_it_entered_the_tolerance():
    # Arrange: the vehicle reaches the hover target at tick 3 of step 5 and stays; the steps' clock is the env's
    task = HoverTask()
    task.reset(np.random.default_rng(0))
    entry_step, entry_tick = 5, 3
    away = task.goal + [0.0, 0.0, -0.5]
    clock, verdicts = 0.0, []
    for step in range(1, 40):
        clock += STEP_S
        first_at_goal = 0 if step > entry_step else (entry_tick if step == entry_step else TICKS)
        positions = np.array([away if k < first_at_goal else task.goal for k in range(TICKS)])
        trace = _trace(positions, yaw=task.yaw)
        verdicts.append((step, clock, trace, task.evaluate(clock, trace.states(TICKS - 1, clock), (), trace)))
        if verdicts[-1][-1].success:
            break
    step, end_s, trace, verdict = verdicts[-1]
    # Assert: 1 s is 25 whole steps, so the hold ends at the same tick of the step 25 steps later (the step
    # before it would have been accepted when the hold was timed from the start of the entry step)
    steps_held = round(HOLD_TIME_S / STEP_S)
    assert step == entry_step + steps_held
    assert verdict.completion_tick == entry_tick
    entry_s = verdicts[entry_step - 1][2].time_s(entry_tick, verdicts[entry_step - 1][1])
    assert trace.time_s(verdict.completion_tick, end_s) == pytest.approx(entry_s + HOLD_TIME_S, abs=1e-12)


def _holding(task: HoverTask, row: np.ndarray) -> bool:
    """The hover tolerances, from the task's card."""
    return bool(
        np.linalg.norm(row[0:3] - task.goal) < HOLD_RADIUS_M
        and abs(wrap_angle(task.yaw - heading(row[6:10]))) < HOLD_YAW_RAD
        and np.linalg.norm(row[3:6]) < HOLD_SPEED_M_S
    )


def test_a_flown_hover_completes_one_hold_time_after_its_entry_tick_inside_the_final_step():
    # Arrange: position actions at the hover target and heading; every step's trace kept
    env = gym.make("formation_gym/Hover-v0", action_type="position")
    core = env.unwrapped
    target = (core.task.goal - core.codec.arena.centre) / core.codec.arena.half_extent
    action = np.array([*target, core.task.yaw / np.pi], dtype=np.float32)
    env.reset(seed=0)
    steps = []
    # Act
    while True:
        _, _, terminated, truncated, info = env.step(action)
        trace = core.stack.trace
        times = [trace.time_s(k, info["time_s"]) for k in range(trace.ticks)]
        steps.append((info, trace.rows[: trace.ticks, 0].copy(), times))
        if terminated or truncated:
            break
    # Assert: the hold began at the first tick of its first step from which every tick held
    final = steps[-1][0]
    assert final["outcome"] == "success"
    first = max(index for index, (info, rows, _) in enumerate(steps) if not _holding(core.task, rows[-1])) + 1
    _, rows, times = steps[first]
    entry = min(k for k in range(len(rows)) if all(_holding(core.task, row) for row in rows[k:]))
    completion = final["completion"]
    assert completion["time_s"] == pytest.approx(times[entry] + HOLD_TIME_S, abs=1e-9)
    assert steps[-2][0]["time_s"] < completion["time_s"] < final["time_s"]
    assert completion["energy_wh"] < final["energy_wh"]
    tick = steps[-1][2].index(completion["time_s"])
    assert completion["energy_wh"] == core.stack.trace.energy_wh(tick)[0]
    env.close()


def _fly_thesis_obstacles() -> tuple[list[dict], gym.Env]:
    """The chapter-7 scenario flown by the visibility-graph plan; every info, and the env (for its trace)."""
    problem = thesis_scenario(0.2)
    problem = dataclasses.replace(problem, vehicles=(dataclasses.replace(problem.vehicles[0], radius=0.45),))
    plan = make_planner("visibility_graph").plan(problem, seed=0)
    env = gym.make("formation_gym/Obstacles-v0", action_type="trajectory")
    policy = TrajectoryPolicy(plan.trajectories[0], env.unwrapped.codec, altitude_m=2.0)
    _, info = env.reset(seed=0)
    infos = [info]
    while True:
        _, _, terminated, truncated, info = env.step(policy.action(info["time_s"]))
        infos.append(info)
        if terminated or truncated:
            return infos, env


def test_the_chapter_7_flight_reports_the_tick_it_reached_the_goal_and_its_energy_per_step():
    # Act
    infos, env = _fly_thesis_obstacles()
    final = infos[-1]
    trace, task = env.unwrapped.stack.trace, env.unwrapped.task
    # Assert: completion at the first tick of the final step within the goal's radius (here the plan's slow
    # final approach enters it at the step's last tick)
    assert final["outcome"] == "success"
    inside = [np.linalg.norm(trace.rows[k, 0, 0:3] - task.route[-1]) <= task.radii[-1] for k in range(trace.ticks)]
    tick = inside.index(True)
    assert final["completion"] == {"time_s": trace.time_s(tick, final["time_s"]), "energy_wh": trace.energy_wh(tick)[0]}
    assert final["completion"]["time_s"] <= final["time_s"] and final["completion"]["energy_wh"] <= final["energy_wh"]
    assert all(info["completion"] is None for info in infos[:-1])
    # the steps' mean power integrates to the energy; the last tick's power does not
    step_s = env.unwrapped.ticks_per_step * env.unwrapped.stack.dt
    assert infos[0]["mean_power_w"] == 0.0
    assert math.fsum(info["mean_power_w"] * step_s for info in infos) == pytest.approx(final["energy_wh"] * 3600.0, rel=1e-12)
    assert math.fsum(info["power_w"] * step_s for info in infos) != pytest.approx(final["energy_wh"] * 3600.0, rel=1e-6)
    env.close()


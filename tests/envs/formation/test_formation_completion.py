"""Completion resolved to the controller tick, and each agent's mean power per step, in the formation envs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from formation_gym.envs.formation import formation_swap_v0
from formation_gym.envs.formation.formation_keep_v0 import KeepTask
from formation_gym.envs.formation.sensor_sweep_v0 import SweepTask
from formation_gym.envs.tick_trace import TickTrace

DT = 0.004
TICKS = 10


def _trace(positions: np.ndarray) -> TickTrace:
    """A trace of len(positions) ticks of (N, 3) positions, m, at rest, level, heading east."""
    ticks, count = positions.shape[:2]
    trace = TickTrace(num_vehicles=count, dt=DT, capacity=ticks)
    trace.ticks = ticks
    trace.rows[:, :, 0:3] = positions
    trace.rows[:, :, 9] = 1.0  # quaternion w
    trace.energy_j[:] = 50.0 * np.arange(1, ticks + 1)[:, None] * np.arange(1, count + 1)
    return trace


def _fly_swap() -> tuple[list[dict], formation_swap_v0.FormationSwapEnv, list[np.ndarray]]:
    """Two UAVs 3 m apart swap, uav_1 passing 2 m above until over its goal; every step's infos and the env
    (for its trace), with each step's traced positions."""
    env = formation_swap_v0.parallel_env(num_agents=2, radius_m=1.5, action_type="position")
    _, infos = env.reset(seed=0)
    steps, positions = [infos], []
    while env.agents:
        actions = {}
        for i, agent in enumerate(env.agents):
            goal = env.task.goals[i]
            if np.hypot(*(goal - env.stack.states.position[i])[:2]) > 0.3:
                goal = goal + [0.0, 0.0, 2.0 * i]
            command = (goal - env.codec.arena.centre) / env.codec.arena.half_extent
            actions[agent] = np.array([*command, 0.0], dtype=np.float32)
        _, _, _, _, infos = env.step(actions)
        steps.append(infos)
        positions.append(env.stack.trace.rows[: env.stack.trace.ticks, :, 0:3].copy())
    return steps, env, positions


def test_a_flown_swap_completes_at_the_first_tick_all_were_within_the_radius():
    # Act
    steps, env, positions = _fly_swap()
    final, trace = steps[-1], env.stack.trace
    # Assert: the tick found from the traced positions, inside the final step
    assert final["uav_0"]["episode_outcome"] == "success"
    radius = env.task.acceptance_radius_m
    arrived = [bool(np.all(np.linalg.norm(at - env.task.goals, axis=1) < radius)) for at in positions[-1]]
    tick = arrived.index(True)
    assert tick < trace.ticks - 1
    time_s, energy_wh = trace.time_s(tick, final["uav_0"]["time_s"]), trace.energy_wh(tick)
    for i, agent in enumerate(env.possible_agents):
        completion = final[agent]["completion"]
        assert completion == {"time_s": time_s, "energy_wh": energy_wh[i], "team_energy_wh": math.fsum(energy_wh)}
        assert completion["time_s"] < final[agent]["time_s"] and completion["energy_wh"] < final[agent]["energy_wh"]
    assert all(info["completion"] is None for infos in steps[:-1] for info in infos.values())
    # each agent's mean power over the steps integrates to its energy
    step_s = env.ticks_per_step * env.stack.dt
    for agent in env.possible_agents:
        drawn = math.fsum(infos[agent]["mean_power_w"] * step_s for infos in steps)
        assert drawn == pytest.approx(final[agent]["energy_wh"] * 3600.0, rel=1e-12)
    env.close()



def _sweep_final_step(positions: np.ndarray, left_s: float) -> tuple[SweepTask, TickTrace]:
    """A sweep of one sensor under uav_0's pad, uploaded while uav_0 waits there until ``left_s`` s of upload
    remain at the start of a last agent step whose ticks end at ``positions``; the task and that step's trace."""
    end_s = 4.0
    first_s = end_s - TICKS * DT
    task = SweepTask(2, n_sensors=1, upload_time_s=first_s + left_s)
    task.reset(np.random.default_rng(0))
    task.sensors = np.array([[*task.pads[0, :2], 0.0]])
    at_pads = _trace(np.repeat(task.pads[None], TICKS, axis=0)).states(TICKS - 1, first_s)
    task.view(0.0, at_pads)
    task.evaluate(first_s, at_pads, ())
    task.view(first_s, at_pads)
    return task, _trace(positions)


def test_the_sweep_completes_when_the_last_upload_ends_and_everyone_is_home():
    # Arrange: 14 ms of upload left at the final step's start; uav_1 reaches its pad at tick 6
    left_s, arrival, end_s = 0.014, 6, 4.0
    pads = SweepTask(2, n_sensors=1).pads
    late = np.repeat(pads[None], TICKS, axis=0)
    late[:arrival, 1] += [0.0, 0.0, 2.0]
    task, trace = _sweep_final_step(late, left_s)
    # Act
    verdict = task.evaluate(end_s, trace.states(TICKS - 1, end_s), (), trace)
    # Assert: the upload ends within the step (tick 3), the arrival after it, so the arrival
    uploaded = math.ceil(left_s / DT) - 1
    assert verdict.success and uploaded < arrival
    assert verdict.completion_tick == arrival
    # with everyone home all along, the upload's end
    task, trace = _sweep_final_step(np.repeat(pads[None], TICKS, axis=0), left_s)
    assert task.evaluate(end_s, trace.states(TICKS - 1, end_s), (), trace).completion_tick == uploaded


def test_keeping_completes_at_the_tick_the_last_follower_reaches_its_slot():
    # Arrange: the reference has reached the route's end; follower 2 closes on its slot at 1 m/s
    task = KeepTask(3)
    task.reset(np.random.default_rng(0))
    end_s = task.length_m / task.speed_m_s + 1.0
    leader = task.reference(end_s)[0]
    slots = task._targets(end_s, _trace(np.repeat([[leader, leader, leader]], 1, axis=0)).states(0, end_s))[0]
    gaps = task.acceptance_radius_m + 0.021 - 1.0 * DT * np.arange(1, TICKS + 1)
    positions = np.repeat(slots[None], TICKS, axis=0)
    positions[:, 2, 0] += gaps
    trace = _trace(positions)
    # Act
    verdict = task.evaluate(end_s, trace.states(TICKS - 1, end_s), (), trace)
    # Assert
    assert verdict.success and verdict.completion_tick == int(np.argmax(gaps < task.acceptance_radius_m))

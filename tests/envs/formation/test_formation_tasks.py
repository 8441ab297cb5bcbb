"""Task logic on hand-made states: swap layout, formation slots and errors, sensor uploads and return home."""

from __future__ import annotations

import numpy as np
import pytest

from formation_gym.envs.formation.formation_keep_v0 import FormationShape, KeepTask, shape_offsets
from formation_gym.envs.formation.formation_obstacles_v0 import ObstacleSwapTask
from formation_gym.envs.formation.formation_swap_v0 import SwapTask
from formation_gym.envs.formation.sensor_sweep_v0 import SENSOR_BONUS, SweepTask
from formation_gym.envs.missions import footprint_gap
from formation_gym.envs.world import VehicleStates


def _states(position: np.ndarray, velocity: np.ndarray | None = None) -> VehicleStates:
    count = len(position)
    quaternion = np.tile([0.0, 0.0, 0.0, 1.0], (count, 1))
    zeros3, zeros4 = np.zeros((count, 3)), np.zeros((count, 4))
    return VehicleStates.from_fields(
        0.0, position=position, quaternion=quaternion, velocity=zeros3 if velocity is None else velocity,
        body_rates=zeros3, rotor_speeds=zeros4, rotor_thrusts=zeros4, airspeed_body=zeros3,
    )


def test_two_uav_swap_is_the_thesis_pair():
    task = SwapTask(2)
    start = task.reset(np.random.default_rng(0))
    np.testing.assert_allclose(start.positions, [[0, 0, 2], [10, 0, 2]], atol=1e-12)
    np.testing.assert_allclose(task.goals, [[10, 0, 2], [0, 0, 2]], atol=1e-12)


def test_swap_rewards_approach_and_succeeds_when_all_arrive():
    task = SwapTask(4)
    task.reset(np.random.default_rng(0))
    halfway = _states(0.5 * (task.starts + task.goals) + [[0.1, 0, 0], [0, 0.1, 0], [-0.1, 0, 0], [0, -0.1, 0]])
    verdict = task.evaluate(1.0, halfway, ())
    np.testing.assert_allclose(verdict.reward, task.radius_m + 0.1, atol=1e-9)  # each offset points to the goal
    assert not verdict.success
    arrived = task.evaluate(2.0, _states(task.goals + 0.1), ())
    assert arrived.success and arrived.progress == 1.0
    assert np.all(np.asarray(arrived.reward) > 10.0)  # the success bonus


def test_swap_jitter_draws_from_the_seed():
    first, second, other = (SwapTask(3, start_jitter_m=0.3).reset(np.random.default_rng(seed)) for seed in (5, 5, 6))
    np.testing.assert_array_equal(first.positions, second.positions)
    assert not np.allclose(first.positions, other.positions)


def test_random_obstacle_field_is_seeded_spaced_and_clear_of_the_circle():
    task = ObstacleSwapTask(4, radius_m=6.0, layout="random", n_obstacles=5, field_seed=2, clearance_m=0.8)
    again = ObstacleSwapTask(4, radius_m=6.0, layout="random", n_obstacles=5, field_seed=2, clearance_m=0.8)
    other = ObstacleSwapTask(4, radius_m=6.0, layout="random", n_obstacles=5, field_seed=3, clearance_m=0.8)
    assert task.obstacles == again.obstacles != other.obstacles
    obstacles = task.obstacles
    assert all(footprint_gap(a, b) >= 0.8 for i, a in enumerate(obstacles) for b in obstacles[i + 1 :])
    for obstacle in obstacles:  # every footprint corner or rim point inside radius - clearance - 0.5
        if hasattr(obstacle, "lower"):
            corners = np.array([[x, y] for x in (obstacle.lower[0], obstacle.upper[0]) for y in (obstacle.lower[1], obstacle.upper[1])])
            reach = np.linalg.norm(corners - task.centre[:2], axis=1).max()
        else:
            reach = np.linalg.norm(np.asarray(obstacle.center) - task.centre[:2]) + obstacle.radius
        assert reach <= 6.0 - 0.8 - 0.5 + 1e-9


@pytest.mark.parametrize("shape", list(FormationShape))
def test_shape_offsets_have_the_leader_at_zero_and_distinct_slots(shape):
    offsets = shape_offsets(shape, 5, 2.0)
    np.testing.assert_array_equal(offsets[0], 0.0)
    assert len({tuple(row) for row in offsets}) == 5
    gaps = np.linalg.norm(offsets[:, None] - offsets[None], axis=2) + np.eye(5) * 99
    assert gaps.min() >= 2.0 - 1e-9


def test_keep_slots_turn_with_the_route_and_score_the_error():
    task = KeepTask(3, shape="line", spacing_m=2.0, route=((0, 0, 3), (10, 0, 3), (10, 10, 3)), speed_m_s=2.0)
    start = task.reset(np.random.default_rng(0))
    np.testing.assert_allclose(start.positions, [[0, 0, 3], [0, 2, 3], [0, -2, 3]], atol=1e-12)  # abreast, facing east
    position, velocity, heading = task.reference(7.5)  # 15 m along: 5 m up the northbound leg
    np.testing.assert_allclose(position, [10, 5, 3])
    np.testing.assert_allclose(velocity, [0, 2, 0], atol=1e-12)
    leader = np.array([10.0, 5.0, 3.0])
    in_slots = _states(np.array([leader, leader + [-2, 0, 0], leader + [2, 0, 0]]))  # slots turned to face north
    view = task.view(7.5, in_slots)
    np.testing.assert_allclose(view.metrics["formation_error_m"], 0.0, atol=1e-9)
    verdict = task.evaluate(7.5, _states(in_slots.position + [[0, 0, 0], [0, 1, 0], [0, 0, 0]]), ())
    np.testing.assert_allclose(verdict.reward, [1.0, np.exp(-1.0), 1.0])
    assert not verdict.success  # the reference has not reached the end


def test_sweep_layout_comes_from_the_seed():
    task = SweepTask(3, n_sensors=6)
    task.reset(np.random.default_rng(1))
    first = task.sensors.copy()
    task.reset(np.random.default_rng(1))
    np.testing.assert_array_equal(first, task.sensors)
    task.reset(np.random.default_rng(2))
    assert not np.allclose(first, task.sensors)
    assert np.all(first[:, 0] >= 5.0) and np.all(first[:, 2] == 0.0)


def test_sweep_uploads_in_range_then_sends_everyone_home():
    task = SweepTask(2, n_sensors=2, upload_time_s=0.5, radio_range_m=4.0, altitude_m=3.0)
    start = task.reset(np.random.default_rng(0))
    target = task.view(0.0, _states(start.positions)).target_position[0]
    over = lambda j: task.sensors[j] + [0.0, 0.0, 3.0]  # noqa: E731
    # uav_0 hovers over sensor 0, uav_1 stays home: 0.3 s, then 0.3 s more (upload capped at 0.5 s).
    states = _states(np.array([over(0), start.positions[1]]))
    first = task.evaluate(0.3, states, ())
    task.view(0.3, states)
    approach = np.linalg.norm(target - start.positions[0]) - np.linalg.norm(target - over(0))
    assert first.reward[0] == pytest.approx(SENSOR_BONUS * 0.3 / 0.5 + approach)
    assert first.reward[1] == pytest.approx(0.0) and task.uploaded_s[0] == pytest.approx(0.3)
    second = task.evaluate(0.6, states, ())
    view = task.view(0.6, states)
    assert second.reward[0] == pytest.approx(SENSOR_BONUS * 0.2 / 0.5)
    assert task.complete.tolist() == [True, False]
    np.testing.assert_allclose(view.target_position[0], over(1))  # next: the other sensor
    both = _states(np.array([over(1), over(1)]))
    task.evaluate(1.2, both, ())
    view = task.view(1.2, both)
    assert task.complete.all() and view.metrics["data_collected"][0] == 1.0
    np.testing.assert_allclose(view.target_position, task.pads)  # then home
    home = task.evaluate(5.0, _states(task.pads + 0.2), ())
    assert home.success and home.progress == 1.0

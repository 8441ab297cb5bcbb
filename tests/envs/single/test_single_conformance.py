"""Every registered task passes Gymnasium's env checker with every action type; vector envs work."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import formation_gym  # noqa: F401
from formation_gym.envs.actions import ActionType
from formation_gym.registration import SINGLE_UAV_TASKS

TASK_IDS = sorted(SINGLE_UAV_TASKS)


@pytest.mark.parametrize("env_id", TASK_IDS)
@pytest.mark.parametrize("action_type", [item.value for item in ActionType])
def test_gymnasium_env_checker_passes(env_id, action_type):
    env = gym.make(env_id, action_type=action_type)
    try:
        check_env(env.unwrapped, skip_render_check=True)
        assert env.observation_space.dtype == np.float32
    finally:
        env.close()


@pytest.mark.parametrize("env_id", TASK_IDS)
def test_dict_observation_matches_the_vector_layout(env_id):
    vector_env = gym.make(env_id)
    dict_env = gym.make(env_id, dict_observation=True)
    try:
        vector, _ = vector_env.reset(seed=4)
        parts, _ = dict_env.reset(seed=4)
        assert dict_env.observation_space.contains(parts)
        np.testing.assert_array_equal(np.concatenate(list(parts.values())), vector)
    finally:
        vector_env.close()
        dict_env.close()


def test_reset_and_step_return_fresh_info_objects():
    env = gym.make(TASK_IDS[0])
    try:
        _, reset_info = env.reset(seed=0)
        *_, step_info = env.step(env.action_space.sample())
        assert reset_info is not step_info
        for key in ("power_w", "energy_wh", "soc", "voltage_v", "current_a", "collisions", "progress", "tracking_error_m"):
            assert key in reset_info and key in step_info
    finally:
        env.close()


@pytest.mark.parametrize("vector_cls", [gym.vector.SyncVectorEnv, gym.vector.AsyncVectorEnv])
def test_vector_envs_step(vector_cls):
    envs = vector_cls([lambda: gym.make("formation_gym/Hover-v0") for _ in range(2)])
    try:
        observations, infos = envs.reset(seed=[1, 2])
        assert observations.shape == (2, 32)
        for _ in range(3):
            observations, rewards, terminated, truncated, infos = envs.step(envs.action_space.sample())
        assert rewards.shape == (2,) and np.isfinite(rewards).all()
        assert infos["energy_wh"].shape == (2,) and (infos["energy_wh"] > 0).all()
    finally:
        envs.close()


@pytest.mark.parametrize("env_id", TASK_IDS)
@pytest.mark.parametrize("action_type", [item.value for item in ActionType])
def test_stable_baselines3_env_checker_passes(env_id, action_type):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(env_id, action_type=action_type)
    try:
        sb3_check_env(env.unwrapped, warn=True, skip_render_check=True)
    finally:
        env.close()

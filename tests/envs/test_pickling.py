"""Envs pickle by their constructor arguments and generator state (envs/pickling.py), so vector envs that send
envs to worker processes work with them."""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np
import pytest

import formation_gym
from formation_gym.envs.single.env import SingleUAVEnv
from formation_gym.envs.single.tasks.hover import HoverTask
from formation_gym.registration import FORMATION_ENVS, SINGLE_UAV_TASKS

HOLD = np.zeros(4, dtype=np.float32)


def _steps(env, count: int = 3) -> list[np.ndarray]:
    return [env.step(HOLD)[0] for _ in range(count)]


@pytest.mark.parametrize("env_id", sorted(SINGLE_UAV_TASKS))
def test_a_single_uav_env_pickles_by_its_arguments_and_generator(env_id):
    original = gym.make(env_id, action_type="position")
    try:
        original.reset(seed=4)
        copy = pickle.loads(pickle.dumps(original))
        try:
            assert copy.unwrapped.action_type is original.unwrapped.action_type
            assert copy.spec.max_episode_steps == original.spec.max_episode_steps
            # Unseeded resets continue the original's generator; a seeded reset gives the same episode.
            np.testing.assert_array_equal(copy.reset()[0], original.reset()[0])
            np.testing.assert_array_equal(_steps(copy), _steps(original))
            np.testing.assert_array_equal(copy.reset(seed=9)[0], original.reset(seed=9)[0])
        finally:
            copy.close()
    finally:
        original.close()


def test_an_env_made_from_a_task_pickles_and_a_copy_needs_its_own_reset():
    env = SingleUAVEnv(HoverTask(height=1.0), time_limit_s=2.0, dict_observation=True)
    try:
        env.reset(seed=0)
        env.step(HOLD)
        copy = pickle.loads(pickle.dumps(env))
        try:
            with pytest.raises(gym.error.ResetNeeded):
                copy.step(HOLD)
            assert copy.time_limit_s == 2.0 and copy.dict_observation and copy.task.goal[2] == 1.0
        finally:
            copy.close()
    finally:
        env.close()


@pytest.mark.parametrize("env_id", sorted(FORMATION_ENVS))
def test_a_formation_env_pickles_by_its_arguments_and_generator(env_id):
    original = formation_gym.make_parallel(env_id, max_cycles=7, team_weight=0.25)
    try:
        original.reset(seed=2)
        copy = pickle.loads(pickle.dumps(original))
        try:
            assert (copy.max_cycles, copy.team_weight, copy.possible_agents) == (7, 0.25, original.possible_agents)
            first, again = copy.reset()[0], original.reset()[0]
            for agent in original.possible_agents:
                np.testing.assert_array_equal(first[agent], again[agent])
        finally:
            copy.close()
    finally:
        original.close()


def test_gymnasium_async_vector_env_and_sb3_subproc_vec_env_step_the_envs():
    from stable_baselines3.common.vec_env import SubprocVecEnv

    # The env function names formation_gym, so a spawned worker imports it (which registers the ids).
    make = [lambda: gym.make(f"{formation_gym.registration.NAMESPACE}/Hover-v0")] * 2
    vector = gym.vector.AsyncVectorEnv(make)
    try:
        observations, _ = vector.reset(seed=[0, 0])
        np.testing.assert_array_equal(observations[0], observations[1])
        observations, *_ = vector.step(np.zeros((2, 4), dtype=np.float32))
        assert observations.shape == (2, 32)
    finally:
        vector.close()
    subproc = SubprocVecEnv(make)
    try:
        subproc.seed(0)
        assert subproc.reset().shape == (2, 32)
        assert subproc.step(np.zeros((2, 4), dtype=np.float32))[0].shape == (2, 32)
    finally:
        subproc.close()


def test_supersuit_concatenates_formation_envs_into_one_vector_env():
    supersuit = pytest.importorskip("supersuit")
    env = formation_gym.make_parallel("formation_gym/FormationSwap-v0", num_agents=2)
    vector = supersuit.concat_vec_envs_v1(supersuit.pettingzoo_env_to_vec_env_v1(env), 2, num_cpus=0, base_class="gymnasium")
    try:
        observations, _ = vector.reset(seed=0)
        assert observations.shape == (4, env.observation_space("uav_0").shape[0])  # 2 envs x 2 agents
        observations, rewards, terminations, truncations, _ = vector.step(np.zeros((4, 4), dtype=np.float32))
        assert rewards.shape == (4,) and not terminations.any()
    finally:
        vector.close()

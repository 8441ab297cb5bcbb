"""The ``reference`` baseline on the formation envs: every agent flies its task target (the moving formation slots)."""

from __future__ import annotations

import pytest

import formation_gym
from formation_gym.baselines.registry import load_policy


def _fly(env_id: str, **kwargs) -> dict:
    _, policy = load_policy("reference")
    env = formation_gym.make_parallel(env_id, action_type="trajectory", **kwargs)
    try:
        observations, infos = env.reset(seed=0)
        policy.reset(env, observations, infos)
        while env.agents:
            observations, _, _, _, infos = env.step(policy.act(observations, infos))
        return infos
    finally:
        env.close()


def test_the_reference_keeps_a_formation_along_its_route():
    infos = _fly("formation_gym/FormationKeep-v0", num_agents=3, route=((0.0, 0.0, 3.0), (8.0, 0.0, 3.0)), speed_m_s=2.0)
    assert {info["episode_outcome"] for info in infos.values()} == {"success"}
    assert all(info["mean_formation_error_m"] < 1.0 for info in infos.values())  # followers lag their slots by ~0.6 m


def test_the_reference_needs_trajectory_actions():
    _, policy = load_policy("reference")
    env = formation_gym.make_parallel("formation_gym/FormationKeep-v0", num_agents=2)
    try:
        observations, infos = env.reset(seed=0)
        with pytest.raises(formation_gym.errors.ConfigError, match="trajectory"):
            policy.reset(env, observations, infos)
    finally:
        env.close()

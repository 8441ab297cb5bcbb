"""The env registries: single-UAV Gymnasium ids (with their horizons) and the formation ids."""

from __future__ import annotations

import importlib
import pkgutil

import gymnasium as gym
import numpy as np
import pytest
from pettingzoo.test import max_cycles_test

import formation_gym
from formation_gym.envs import formation
from formation_gym.errors import UnknownEnvError
from formation_gym.registration import FORMATION_ENVS, FORMATION_PACKAGE, SINGLE_UAV_TASKS, formation_id


def test_every_formation_module_has_an_id_and_every_id_a_module():
    modules = {info.name for info in pkgutil.iter_modules(formation.__path__) if info.name.endswith("_v0")}
    assert set(FORMATION_ENVS.values()) == modules
    for env_id, module in FORMATION_ENVS.items():
        assert env_id.startswith("formation_gym/") and formation_id(module) == env_id


@pytest.mark.parametrize("env_id", sorted(FORMATION_ENVS))
def test_make_parallel_and_make_aec_build_the_modules_envs(env_id):
    module = importlib.import_module(f"{FORMATION_PACKAGE}.{FORMATION_ENVS[env_id]}")
    by_id = formation_gym.make_parallel(env_id)
    by_module = module.parallel_env()
    aec = formation_gym.make_aec(env_id)
    try:
        assert type(by_id) is type(by_module) is module.raw_env
        first, _ = by_id.reset(seed=3)
        again, _ = by_module.reset(seed=3)
        for agent in by_id.possible_agents:
            np.testing.assert_array_equal(first[agent], again[agent])
        aec.reset(seed=3)
        assert aec.possible_agents == by_id.possible_agents
    finally:
        by_id.close(), by_module.close(), aec.close()


def test_an_unknown_formation_id_is_refused_naming_the_known_ones():
    with pytest.raises(UnknownEnvError, match="FormationSwap-v0"):
        formation_gym.make_parallel("formation_gym/NoSuchEnv-v0")
    with pytest.raises(UnknownEnvError):
        formation_gym.make_aec("os")


@pytest.mark.parametrize("module", sorted(FORMATION_ENVS.values()))
def test_pettingzoo_max_cycles_test_passes(module):
    max_cycles_test(importlib.import_module(f"{FORMATION_PACKAGE}.{module}"))


def test_max_cycles_truncates_every_agent_and_is_checked():
    env = formation_gym.make_parallel("formation_gym/FormationSwap-v0", max_cycles=2)
    try:
        env.reset(seed=0)
        hold = {agent: np.zeros(4, dtype=np.float32) for agent in env.agents}
        _, _, _, truncations, _ = env.step(hold)
        assert not any(truncations.values())
        _, _, terminations, truncations, infos = env.step(hold)
        assert all(truncations.values()) and not any(terminations.values()) and env.agents == []
        assert infos["uav_0"]["episode_outcome"] == "time_limit"
    finally:
        env.close()
    for bad in (0, 2.5, True, "3"):
        with pytest.raises(formation_gym.errors.ConfigError, match="max_cycles"):
            formation_gym.make_parallel("formation_gym/FormationSwap-v0", max_cycles=bad)


@pytest.mark.parametrize(("env_id", "kwargs", "steps"), [
    ("formation_gym/Hover-v0", {}, 250),  # 10 s at 25 Hz
    ("formation_gym/Hover-v0", {"agent_hz": 50}, 500),
    ("formation_gym/Hover-v0", {"time_limit_s": 1.0}, 25),
    ("formation_gym/Track-v0", {}, None),
    ("formation_gym/Waypoints-v0", {}, None),
    ("formation_gym/ReturnToHome-v0", {}, None),
    ("formation_gym/Obstacles-v0", {}, None),
])
def test_the_spec_tells_the_horizon_of_the_env_built(env_id, kwargs, steps):
    env = gym.make(env_id, **kwargs)
    try:
        core = env.unwrapped.core
        expected = steps if steps is not None else round(core.time_limit_s * core.agent_hz)
        assert env.spec.max_episode_steps == core.horizon_steps == expected
        assert gym.registry[env_id].entry_point == SINGLE_UAV_TASKS[env_id]
    finally:
        env.close()


def test_the_spec_horizon_is_where_the_env_truncates_itself():
    env = gym.make("formation_gym/Hover-v0", time_limit_s=0.2)
    try:
        env.reset(seed=0)
        ends = []
        for _ in range(env.spec.max_episode_steps):
            _, _, terminated, truncated, info = env.step(np.zeros(4, dtype=np.float32))
            ends.append((terminated, truncated))
        assert ends[:-1] == [(False, False)] * 4 and ends[-1] == (False, True) and info["outcome"] == "time_limit"
    finally:
        env.close()

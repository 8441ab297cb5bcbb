"""Native vector envs (envs/single/vector.py): each env of a vector env flies bit for bit as the single env with
the same seed, through autoresets, in both autoreset modes; the Gymnasium layout; the SB3 adapter."""

from __future__ import annotations

import itertools
from collections.abc import Callable

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, VectorEnv

import formation_gym  # noqa: F401  (registers the ids)
from formation_gym.envs.world import world as world_module
from formation_gym.errors import ConfigError, NonFiniteInputError

#: Short episodes, so that autoresets happen within the test.
SHORT = {"time_limit_s": 0.6}


def _actions(rng: np.random.Generator, count: int, size: int) -> np.ndarray:
    return (0.4 * rng.uniform(-1.0, 1.0, (count, size))).astype(np.float32)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
@pytest.mark.parametrize(("env_id", "kwargs"), [
    ("formation_gym/Hover-v0", {}),
    ("formation_gym/Hover-v0", {"action_type": "position", "backend": "analytic"}),
    ("formation_gym/Track-v0", {"reference": "spiral"}),
    ("formation_gym/Waypoints-v0", {"action_type": "trajectory"}),
    ("formation_gym/Obstacles-v0", {"field": "thesis_jitter"}),
    ("formation_gym/ReturnToHome-v0", {"backend": "analytic"}),
])
def test_each_env_flies_as_the_single_env_with_its_seed(env_id, kwargs, mode):
    _assert_each_env_flies_as_its_single_env(env_id, kwargs, mode)


@pytest.mark.parametrize(("env_id", "kwargs"), [
    ("formation_gym/Hover-v0", {}), ("formation_gym/Obstacles-v0", {"field": "thesis_jitter"}),
])
def test_envs_spread_over_several_pybullet_clients_fly_as_the_single_envs(env_id, kwargs, monkeypatch):
    monkeypatch.setattr(world_module, "VEHICLES_PER_CLIENT", 2)
    _assert_each_env_flies_as_its_single_env(env_id, kwargs, AutoresetMode.NEXT_STEP, clients=2)


def _assert_each_env_flies_as_its_single_env(
    env_id: str, kwargs: dict, mode: AutoresetMode, clients: int = 1, actions=_actions, steps: int = 40
) -> list[str]:
    """3 envs of ``env_id`` (``SHORT`` episodes unless ``kwargs`` say otherwise) in one vector env (their vehicles
    in ``clients`` pybullet clients on pybullet) step by step against 3 single envs seeded alike, through
    autoresets, for ``steps`` steps of ``actions(rng, count, size)``. Returns the outcomes of the episodes ended."""
    count, seed = 3, 11
    kwargs = {**SHORT, **kwargs}
    vector = gym.make_vec(env_id, num_envs=count, vectorization_mode="vector_entry_point", autoreset_mode=mode, **kwargs)
    singles = [gym.make(env_id, **kwargs) for _ in range(count)]
    try:
        assert isinstance(vector.unwrapped, VectorEnv)
        backend = vector.unwrapped.core.stack.world.backend
        assert len(getattr(backend, "clients", (None,))) == clients
        observations, infos = vector.reset(seed=seed)
        expected = [single.reset(seed=seed + index)[0] for index, single in enumerate(singles)]
        np.testing.assert_array_equal(observations, np.stack(expected))
        rng = np.random.default_rng(3)
        pending = [False] * count
        outcomes = []
        for _ in range(steps):
            action = actions(rng, count, vector.single_action_space.shape[0])
            observations, rewards, terminations, truncations, infos = vector.step(action)
            for index, single in enumerate(singles):
                if pending[index]:  # NEXT_STEP: this step is the env's reset
                    observation, _ = single.reset()
                    np.testing.assert_array_equal(observations[index], observation)
                    assert rewards[index] == 0.0 and not terminations[index] and not truncations[index]
                    pending[index] = False
                    continue
                observation, reward, terminated, truncated, info = single.step(action[index])
                assert (rewards[index], terminations[index], truncations[index]) == (reward, terminated, truncated)
                assert set(info) <= set(infos)
                for key, value in info.items():  # every entry, on_ground and the contacts' collisions included
                    assert infos[key][index] == value, key
                if terminated or truncated:
                    outcomes.append(info["outcome"])
                    if mode is AutoresetMode.NEXT_STEP:
                        np.testing.assert_array_equal(observations[index], observation)
                        pending[index] = True
                    else:
                        np.testing.assert_array_equal(infos["final_obs"][index], observation)
                        np.testing.assert_array_equal(observations[index], single.reset()[0])
                else:
                    np.testing.assert_array_equal(observations[index], observation)
        assert len(outcomes) >= count  # every env went through at least one autoreset
        return outcomes
    finally:
        vector.close()
        for single in singles:
            single.close()


#: A low, unturned hover goal (m, rad) that position setpoints reach within about 1 s (and hold 1 s in 2 s).
LOW_HOVER = {"height": 1.0, "yaw": 0.0, "action_type": "position", "backend": "analytic", "time_limit_s": 4.0}


def _leave_and_return_setpoints() -> Callable[[np.random.Generator, int, int], np.ndarray]:
    """Position setpoints (x, y, z, yaw) a few mm about the goal of ``LOW_HOVER`` (its arena's z spans 0 .. 4 m,
    so z = 1 m is -0.5), a different jitter for each env and step, but 0.25 m above it on steps 35 .. 49: the
    vehicles reach the goal, start holding, leave before the hold is complete, come back and hold again."""
    steps = itertools.count()

    def setpoints(rng: np.random.Generator, count: int, size: int) -> np.ndarray:
        z = -0.375 if 35 <= next(steps) < 50 else -0.5
        return (np.array([0.0, 0.0, z, 0.0]) + 0.001 * rng.uniform(-1.0, 1.0, (count, size))).astype(np.float32)

    return setpoints


def test_each_env_that_leaves_and_regains_the_hover_goal_succeeds_as_the_single_env():
    # The climb and the excursion are judged by the batch, the steps near the goal by each env's own task,
    # handed over by the batch (its hold, success reward and completion read the state the batch left).
    outcomes = _assert_each_env_flies_as_its_single_env(
        "formation_gym/Hover-v0", LOW_HOVER, AutoresetMode.NEXT_STEP, actions=_leave_and_return_setpoints(), steps=90
    )
    assert outcomes == ["success"] * 3


def test_the_vector_env_has_the_gymnasium_layout_and_checks_its_arguments():
    vector = gym.make_vec("formation_gym/Hover-v0", num_envs=4, vectorization_mode="vector_entry_point")
    try:
        assert vector.observation_space.shape == (4, 32) and vector.action_space.shape == (4, 4)
        assert vector.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
        observations, infos = vector.reset(seed=[1, 2, 3, 4])
        assert observations.shape == (4, 32) and observations.dtype == np.float32
        assert infos["energy_wh"].shape == (4,) and infos["_energy_wh"].all()
        with pytest.raises(NonFiniteInputError, match="action"):
            vector.step(np.full((4, 4), np.nan, dtype=np.float32))
        with pytest.raises(ConfigError, match="action"):
            vector.step(np.zeros((3, 4), dtype=np.float32))
        with pytest.raises(ConfigError, match="seed"):
            vector.reset(seed=[1, 2])
    finally:
        vector.close()
    for bad in ({"num_envs": 0}, {"num_envs": 2, "effects": "all"}, {"num_envs": 2, "render_mode": "rgb_array"}):
        with pytest.raises(ConfigError):
            gym.make_vec("formation_gym/Hover-v0", vectorization_mode="vector_entry_point", **bad)


def test_info_entries_nothing_set_are_shared_read_only_and_a_step_that_sets_one_makes_it_anew():
    vector = gym.make_vec("formation_gym/Hover-v0", num_envs=3, vectorization_mode="vector_entry_point")
    try:
        vector.reset(seed=5)
        resting = vector.step(np.zeros((3, 4), dtype=np.float32))[4]  # the arming step: every vehicle on the ground
        assert resting["on_ground"].all() and resting["on_ground"].flags.writeable
        climbing = np.tile(np.array([0.0, 0.0, 1.0, 0.0], dtype=np.float32), (3, 1))
        for _ in range(10):
            quiet = vector.step(climbing)[4]
        assert not quiet["on_ground"].any() and list(quiet["outcome"]) == [None] * 3
        assert list(quiet["collisions"]) == [()] * 3 and list(quiet["completion"]) == [None] * 3
        later = vector.step(climbing)[4]
        for key in ("collisions", "on_ground", "outcome", "completion"):
            assert later[key] is quiet[key] and not quiet[key].flags.writeable
        with pytest.raises(ValueError, match="read-only"):
            quiet["outcome"][0] = "success"
    finally:
        vector.close()


def test_sb3_trains_on_the_native_vector_env_through_the_adapter(tmp_path, monkeypatch):
    from stable_baselines3 import PPO

    from formation_gym.baselines.rl.vector_adapter import SB3VectorEnv

    monkeypatch.setenv("SB3_LOGDIR", str(tmp_path))  # SB3's own logger writes there, not into a new temp folder

    vector = gym.make_vec("formation_gym/Hover-v0", num_envs=4, vectorization_mode="vector_entry_point",
                          autoreset_mode=AutoresetMode.SAME_STEP, time_limit_s=0.4)
    venv = SB3VectorEnv(vector)
    try:
        venv.seed(0)
        observations = venv.reset()
        assert observations.shape == (4, 32)
        ended = False
        for _ in range(12):
            venv.step_async(np.zeros((4, 4), dtype=np.float32))
            observations, rewards, dones, infos = venv.step_wait()
            if dones.any():
                index = int(np.flatnonzero(dones)[0])
                assert infos[index]["TimeLimit.truncated"] and infos[index]["terminal_observation"].shape == (32,)
                ended = True
        assert ended
        model = PPO("MlpPolicy", venv, n_steps=16, batch_size=32, n_epochs=1, seed=0, device="cpu")
        model.learn(64)
        assert model.num_timesteps >= 64
    finally:
        venv.close()

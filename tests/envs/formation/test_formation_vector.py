"""The formation vector env (envs/formation/vector.py): each env flies bit for bit as the formation env made alone
with its seed (observations, rewards, terminations, truncations, infos) through autoresets and collisions; the
agents x envs layout; the argument checks; the SB3 adapter; the info layout of the rows."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, VectorEnv

import formation_gym
from formation_gym.envs.formation.vector import vector_infos
from formation_gym.errors import ConfigError, UnknownEnvError

#: Target offset (world ENU, m) in a formation observation (the own block's, envs/observations.py).
TARGET_OFFSET = slice(13, 16)


def _actions(observations: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Velocity actions straight at each agent's goal (the swaps cross: vehicles and pillar are hit), jittered."""
    offset = observations[:, TARGET_OFFSET].astype(np.float64)
    heading = offset / np.maximum(np.linalg.norm(offset, axis=1, keepdims=True), 1e-6)
    actions = np.zeros((len(observations), 4))
    actions[:, :3] = 0.6 * heading + 0.15 * rng.uniform(-1.0, 1.0, (len(observations), 3))
    return actions.astype(np.float32)


def _assert_same_infos(infos: dict, rows: slice, alone: dict, agents: list[str]) -> None:
    for row, agent in zip(range(rows.start, rows.stop), agents):
        for key, value in alone[agent].items():
            assert infos[f"_{key}"][row], key
            assert infos[key][row] == value, (key, infos[key][row], value)


@pytest.mark.parametrize(("env_id", "kwargs", "mode", "crossing"), [
    ("formation_gym/FormationSwap-v0", {"num_agents": 3, "start_jitter_m": 0.3, "time_limit_s": 2.4},
     AutoresetMode.NEXT_STEP, True),
    ("formation_gym/FormationSwap-v0", {"num_agents": 2, "start_jitter_m": 0.3, "max_cycles": 20},
     AutoresetMode.SAME_STEP, False),  # truncated by max_cycles before the vehicles meet
    ("formation_gym/FormationObstacles-v0", {"num_agents": 2, "time_limit_s": 3.0, "observation_mode": "joint"},
     AutoresetMode.NEXT_STEP, True),
])
def test_each_env_flies_as_the_formation_env_alone_with_its_seed(env_id, kwargs, mode, crossing):
    count, seed, steps = 3, 7, 130
    vector = formation_gym.make_parallel_vec(env_id, num_envs=count, autoreset_mode=mode, **kwargs)
    alone = [formation_gym.make_parallel(env_id, backend="analytic", **kwargs) for _ in range(count)]
    per_env = vector.agents_per_env
    windows = [slice(env * per_env, (env + 1) * per_env) for env in range(count)]
    try:
        assert isinstance(vector, VectorEnv) and vector.num_envs == count * per_env
        observations, infos = vector.reset(seed=seed)
        for env, single in enumerate(alone):
            expected, expected_infos = single.reset(seed=seed + env)
            np.testing.assert_array_equal(observations[windows[env]], np.stack(list(expected.values())))
            _assert_same_infos(infos, windows[env], expected_infos, single.possible_agents)
        rng = np.random.default_rng(3)
        pending, ends, collisions = [False] * count, [0] * count, 0
        for _ in range(steps):
            actions = _actions(observations, rng)
            observations, rewards, terminations, truncations, infos = vector.step(actions)
            for env, single in enumerate(alone):
                rows = windows[env]
                if pending[env]:  # NEXT_STEP: this step is the env's reset
                    expected, expected_infos = single.reset()
                    np.testing.assert_array_equal(observations[rows], np.stack(list(expected.values())))
                    _assert_same_infos(infos, rows, expected_infos, single.possible_agents)
                    assert not rewards[rows].any() and not terminations[rows].any() and not truncations[rows].any()
                    pending[env] = False
                    continue
                agents = list(single.agents)
                expected, reward, terminated, truncated, expected_infos = single.step(dict(zip(agents, actions[rows])))
                assert rewards[rows].tolist() == [reward[agent] for agent in agents]
                assert terminations[rows].tolist() == [terminated[agent] for agent in agents]
                assert truncations[rows].tolist() == [truncated[agent] for agent in agents]
                _assert_same_infos(infos, rows, expected_infos, agents)
                collisions += sum(len(info["collisions"]) for info in expected_infos.values())
                stacked = np.stack(list(expected.values()))
                if single.agents:
                    np.testing.assert_array_equal(observations[rows], stacked)
                    continue
                ends[env] += 1
                if mode is AutoresetMode.NEXT_STEP:
                    np.testing.assert_array_equal(observations[rows], stacked)
                    pending[env] = True
                else:
                    np.testing.assert_array_equal(np.stack(infos["final_obs"][rows]), stacked)
                    restarted, _ = single.reset()
                    np.testing.assert_array_equal(observations[rows], np.stack(list(restarted.values())))
        assert min(ends) >= 1 and sum(ends) >= 2 * count  # every env went through autoresets
        assert (collisions > 0) is crossing  # vehicle-vehicle (swap) and vehicle-pillar (obstacles) contacts
    finally:
        vector.close()
        for single in alone:
            single.close()


def test_the_batch_is_agents_by_envs_and_the_arguments_are_checked():
    vector = formation_gym.make_parallel_vec("formation_swap_v0", num_envs=2, num_agents=3)
    try:
        size = vector.single_observation_space.shape[0]
        assert (vector.num_formations, vector.agents_per_env, vector.num_envs) == (2, 3, 6)
        assert vector.observation_space.shape == (6, size) and vector.action_space.shape == (6, 4)
        observations, infos = vector.reset(seed=[4, 9])
        first, _ = formation_gym.make_parallel("formation_swap_v0", num_agents=3, backend="analytic").reset(seed=9)
        np.testing.assert_array_equal(observations[3:], np.stack(list(first.values())))
        assert infos["energy_wh"].dtype == np.float64 and infos["firmware_status"].dtype == np.int64
        assert infos["outcome"].dtype == object and infos["_outcome"].all()
        by_row, _ = vector.reset(seed=[4, 5, 6, 9, 10, 11])  # one seed per row (SB3): each env takes its first row's
        np.testing.assert_array_equal(by_row, observations)
        with pytest.raises(ConfigError, match="seed"):
            vector.reset(seed=[1, 2, 3])
        with pytest.raises(ConfigError, match="action"):
            vector.step(np.zeros((2, 4), dtype=np.float32))
    finally:
        vector.close()
    for bad, field in (({"num_envs": 0}, "num_envs"), ({"backend": "pybullet"}, "backend"),
                       ({"effects": "all"}, "effects"), ({"render_mode": "rgb_array"}, "render_mode"),
                       ({"autoreset_mode": "Disabled"}, "autoreset_mode"), ({"team_weight": 2.0}, "team_weight")):
        with pytest.raises(ConfigError, match=field):
            formation_gym.make_parallel_vec("formation_gym/FormationSwap-v0", **{"num_envs": 2, **bad})
    with pytest.raises(ConfigError, match="analytic"):
        formation_gym.make_parallel_vec("formation_gym/FormationSwap-v0", num_envs=2, backend="pybullet")
    with pytest.raises(UnknownEnvError):
        formation_gym.make_parallel_vec("formation_gym/NoSuchEnv-v0", num_envs=2)


def test_sb3_steps_the_formation_vector_env_through_the_adapter():
    from formation_gym.baselines.rl.vector_adapter import SB3VectorEnv

    vector = formation_gym.make_parallel_vec("formation_swap_v0", num_envs=2, num_agents=2, max_cycles=3,
                                             autoreset_mode=AutoresetMode.SAME_STEP)
    venv = SB3VectorEnv(vector)
    try:
        venv.seed(0)
        observations = venv.reset()
        assert observations.shape == (4, vector.single_observation_space.shape[0])
        for _ in range(3):
            venv.step_async(np.zeros((4, 4), dtype=np.float32))
            observations, rewards, dones, infos = venv.step_wait()
        assert dones.all() and rewards.shape == (4,)
        assert all(info["TimeLimit.truncated"] for info in infos)
        assert all(info["terminal_observation"].shape == observations[0].shape for info in infos)
    finally:
        venv.close()


def test_vector_infos_lays_rows_out_as_columns_with_masks():
    # Arrange: rows with the same keys (in any order), rows of one key, and rows whose keys differ
    same = [{"x": 1.0, "n": 2, "ok": True, "what": "a"}, {"n": 3, "x": 0.5, "ok": False, "what": None}]
    one = [{"x": 1.0}, {"x": 2.5}]
    ragged = [{"x": 1.0, "only_first": 7}, {"x": 2.0, "only_second": (1, 2)}]
    longer = [{"x": 1.0}, {"x": 2.0, "y": 3.0}]
    # Act
    infos_same, infos_one, infos_ragged = vector_infos(same), vector_infos(one), vector_infos(ragged)
    infos_longer = vector_infos(longer)
    # Assert: typed columns and all-True masks, in the first row's key order
    assert list(infos_same) == ["x", "_x", "n", "_n", "ok", "_ok", "what", "_what"]
    assert infos_same["x"].dtype == np.float64 and infos_same["x"].tolist() == [1.0, 0.5]
    assert infos_same["n"].dtype == np.int64 and infos_same["ok"].dtype == bool
    assert infos_same["what"].dtype == object and infos_same["what"].tolist() == ["a", None]
    assert all(infos_same[f"_{key}"].all() for key in ("x", "n", "ok", "what"))
    assert infos_one["x"].tolist() == [1.0, 2.5] and infos_one["_x"].tolist() == [True, True]
    # Assert: a key some rows lack reads None there, and its mask says which rows carry it
    assert infos_ragged["only_first"].tolist() == [7, None] and infos_ragged["_only_first"].tolist() == [True, False]
    assert infos_ragged["only_second"].tolist() == [None, (1, 2)]
    assert infos_ragged["_only_second"].tolist() == [False, True] and infos_ragged["_x"].all()
    assert infos_longer["y"].tolist() == [None, 3.0] and infos_longer["_y"].tolist() == [False, True]

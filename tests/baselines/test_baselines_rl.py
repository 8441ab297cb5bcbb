"""RL: configs, the ParallelEnv -> VecEnv adapter, and tiny train -> save -> load_policy -> act round trips.

Budget: well under 1e4 env steps in total (on 2-core CI machines RL tests stay within about 1e4).
"""

from __future__ import annotations

import json
import tempfile

import gymnasium as gym
import numpy as np
import pytest
import yaml
from stable_baselines3.common.policies import ActorCriticPolicy

import formation_gym  # noqa: F401
from formation_gym.baselines.registry import load_policy
from formation_gym.baselines.rl.checkpoint import read_sidecar
from formation_gym.baselines.rl.config import load_config
from formation_gym.baselines.rl.parallel_vec_env import ParallelVecEnv
from formation_gym.cli import main as cli_main
from formation_gym.envs.formation import formation_swap_v0
from formation_gym.errors import ConfigError


def write_config(path, **fields):
    path.write_text(yaml.safe_dump(fields))
    return path


def test_shipped_configs_load():
    from pathlib import Path

    import formation_gym.baselines as package

    configs = sorted((Path(package.__file__).parent / "configs").glob("*.yaml"))
    assert {path.stem for path in configs} >= {"ppo_hover", "sac_hover", "ppo_formation_swap"}
    for path in configs:
        config = load_config(path)
        assert config.total_timesteps >= 1 and config.eval.episodes >= 1


def test_bad_config_fields_are_named(tmp_path):
    with pytest.raises(ConfigError) as error:
        load_config(write_config(tmp_path / "a.yaml", env_id="formation_gym/Hover-v0", total_timesteps=10, learning_rat=1))
    assert error.value.field == "learning_rat" and "a.yaml" in str(error.value)
    with pytest.raises(ConfigError) as error:
        load_config(write_config(tmp_path / "b.yaml", env_id="formation_swap_v0", algo="SAC"))
    assert error.value.field == "algo"
    with pytest.raises(ConfigError) as error:
        load_config(write_config(tmp_path / "c.yaml", env_id="formation_gym/Hover-v0", eval={"episodes": 0}))
    assert error.value.field == "eval.episodes"


def test_parallel_vec_env_presents_agents_as_sub_envs_and_resets_the_team():
    vec = ParallelVecEnv(formation_swap_v0.parallel_env(num_agents=3, time_limit_s=0.2), seed=0)
    try:
        observations = vec.reset()
        assert vec.num_envs == 3 and observations.shape == (3, vec.observation_space.shape[0])
        for step in range(5):
            observations, rewards, dones, infos = vec.step(np.zeros((3, 4), dtype=np.float32))
            assert rewards.shape == (3,) and dones.shape == (3,)
        assert dones.all()  # 0.2 s = 5 agent steps: truncated together
        assert all(info["TimeLimit.truncated"] and "terminal_observation" in info for info in infos)
        assert vec.parallel_env.agents  # already reset for the next episode
    finally:
        vec.close()


def test_ppo_hover_round_trip_through_the_cli(tmp_path, monkeypatch):
    scratch = tmp_path / "system_temp"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))  # where SB3's default logger would make a folder
    config = write_config(
        tmp_path / "ppo_tiny.yaml", env_id="formation_gym/Hover-v0", env_kwargs={"action_type": "position", "max_episode_steps": 25}, algo="PPO",
        hyperparameters={"n_steps": 128, "batch_size": 64, "n_epochs": 2}, total_timesteps=256, seed=0,
        eval={"every_steps": 256, "episodes": 1},
    )
    out = tmp_path / "run"
    assert cli_main(["train", str(config), "--out", str(out)]) in (0, 1)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["steps"] == 256 and summary["steps_per_s"] > 0
    assert len((out / "eval.jsonl").read_text().splitlines()) == 1
    assert not list(scratch.glob("SB3-*"))  # no logger folder left in the system temp dir
    spec, policy = load_policy(f"sb3:PPO:{out / 'final.zip'}")
    assert spec.action_type == "position" and spec.env_ids == ("formation_gym/Hover-v0",)
    assert isinstance(policy.model, ActorCriticPolicy)  # rebuilt from the sidecar's record and the tensors, no pickle
    env = gym.make("formation_gym/Hover-v0", action_type="position")
    try:
        assert read_sidecar(out / "final.yaml").record.observation_space.shape == env.observation_space.shape
        observation, info = env.reset(seed=0)
        policy.reset(env, observation, info)
        action = policy.act(observation, info)
        assert env.action_space.contains(np.asarray(action, dtype=np.float32)) and policy.planning_time_s == 0.0
        env.step(action)
    finally:
        env.close()


def test_sac_and_shared_ppo_formation_round_trips(tmp_path):
    from formation_gym.baselines.rl.train import train

    sac = load_config(write_config(
        tmp_path / "sac.yaml", env_id="formation_gym/Hover-v0", algo="SAC", env_kwargs={"action_type": "position", "max_episode_steps": 25},
        hyperparameters={"learning_starts": 32, "batch_size": 32, "gradient_steps": 4, "train_freq": 16}, total_timesteps=64, eval={"every_steps": 64, "episodes": 1},
    ))
    assert train(sac, tmp_path / "sac")["steps"] == 64
    spec, _ = load_policy(f"sb3:SAC:{tmp_path / 'sac' / 'final.zip'}")
    assert spec.name == "sb3_sac"

    shared = load_config(write_config(
        tmp_path / "swap.yaml", env_id="formation_swap_v0", env_kwargs={"num_agents": 2, "time_limit_s": 1.0},
        hyperparameters={"n_steps": 32, "batch_size": 32, "n_epochs": 1}, total_timesteps=64, eval={"every_steps": 64, "episodes": 1},
    ))
    assert train(shared, tmp_path / "swap")["steps"] == 64  # 32 formation steps x 2 agents
    spec, policy = load_policy(f"sb3:PPO:{tmp_path / 'swap' / 'final.zip'}")
    assert spec.action_type == "velocity"
    env = formation_swap_v0.parallel_env(num_agents=2)
    try:
        observations, infos = env.reset(seed=0)
        policy.reset(env, observations, infos)
        actions = policy.act(observations, infos)
        assert set(actions) == {"uav_0", "uav_1"} and all(np.shape(a) == (4,) for a in actions.values())
        env.step(actions)
    finally:
        env.close()


def test_bad_checkpoint_specs_are_config_errors(tmp_path):
    with pytest.raises(ConfigError, match="sb3:<ALGO>"):
        load_policy("sb3:PPO")
    with pytest.raises(ConfigError) as error:
        load_policy(f"sb3:DQN:{tmp_path / 'x.zip'}")
    assert error.value.field == "policy.algo"
    with pytest.raises(ConfigError) as error:
        load_policy(f"sb3:PPO:{tmp_path / 'missing.zip'}")
    assert error.value.field == "policy.path"


def test_ppo_trains_on_the_native_vector_env_and_evaluates_on_another_backend(tmp_path):
    config = write_config(
        tmp_path / "ppo_native.yaml", env_id="formation_gym/Hover-v0",
        env_kwargs={"action_type": "position", "backend": "analytic", "time_limit_s": 0.4}, algo="PPO",
        hyperparameters={"n_steps": 16, "batch_size": 64, "n_epochs": 1}, total_timesteps=256, seed=0, n_envs=8,
        vec_env="native", eval={"every_steps": 256, "episodes": 1, "env_kwargs": {"backend": "pybullet"}},
    )
    out = tmp_path / "run"
    assert cli_main(["train", str(config), "--out", str(out)]) in (0, 1)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["steps"] == 256
    evaluation = json.loads((out / "eval.jsonl").read_text().splitlines()[0])
    assert evaluation["mean_time_s"] == pytest.approx(0.4)  # the evaluation env flew the training env's time limit
    spec, _ = load_policy(f"sb3:PPO:{out / 'final.zip'}")
    assert spec.action_type == "position"

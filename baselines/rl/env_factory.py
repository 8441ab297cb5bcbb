"""The env of a training config, and the observation/action spaces one (shared) policy acts in.

Used by ``formation-gym train`` and by the checkpoint loader, which rebuilds a
policy's spaces from the env it was trained on rather than from the checkpoint.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

import formation_gym  # noqa: F401  (registers the env ids)
from formation_gym.baselines.rl.config import TrainConfig
from formation_gym.errors import ConfigError
from formation_gym.registration import FORMATION_ENVS, SINGLE_UAV_TASKS, make_parallel


def make_env(config: TrainConfig, overrides: dict[str, Any] | None = None) -> Any:
    """One env of the config, made through the registries: a single-UAV Gymnasium env, or a formation ParallelEnv.

    The id is looked up in the project's tables, never imported: ``gym.make("module:Env-v0")`` would import
    ``module``, and a checkpoint's sidecar names the env it is loaded with.

    ``overrides`` replace some of the config's ``env_kwargs`` (the evaluation env's, ``eval.env_kwargs``).

    Raises:
        ConfigError: ``env_id`` is neither a single-UAV id nor a formation id (or module).
    """
    env_kwargs = {**config.env_kwargs, **(overrides or {})}
    if config.is_formation:
        return make_parallel(config.env_id, **env_kwargs)
    if config.env_id not in SINGLE_UAV_TASKS:
        known = sorted([*SINGLE_UAV_TASKS, *FORMATION_ENVS])
        raise ConfigError("env_id", config.env_id, f"not one of the project's env ids: {known}", config.source)
    return gym.make(gym.registry[config.env_id], **env_kwargs)


def make_vector_env(config: TrainConfig) -> gym.vector.VectorEnv:
    """The native vector env of a single-UAV config: ``n_envs`` envs in one flight stack, autoresetting in the same
    step (what SB3's VecEnv contract needs).

    Raises:
        ConfigError: ``env_id`` is not a single-UAV id (and the vector env's own checks).
    """
    if config.env_id not in SINGLE_UAV_TASKS:
        raise ConfigError("env_id", config.env_id, "native vector envs are made for the single-UAV ids", config.source)
    return gym.make_vec(
        config.env_id, num_envs=config.n_envs, vectorization_mode="vector_entry_point",
        autoreset_mode=gym.vector.AutoresetMode.SAME_STEP, **config.env_kwargs,
    )


def policy_spaces(env: Any) -> tuple[gym.Space, gym.Space]:
    """(observation space, action space) of one policy on ``env``: the env's own, or a formation's first agent's.

    Formation policies are parameter-shared, so every agent has these spaces (``ParallelVecEnv`` checks it).
    """
    if hasattr(env, "possible_agents"):
        first = env.possible_agents[0]
        return env.observation_space(first), env.action_space(first)
    return env.observation_space, env.action_space

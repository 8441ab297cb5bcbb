"""A Gymnasium vector env as a stable-baselines3 ``VecEnv``: SB3 trains on the native vector envs directly.

SB3's VecEnv contract: ``reset()`` returns the observations only, ``step_wait()``
returns ``(observations, rewards, dones, infos)`` with one info dict per env, and
an env whose episode ended is reset within the same step, its last observation
in ``infos[i]["terminal_observation"]`` and ``infos[i]["TimeLimit.truncated"]``
set when it was truncated rather than terminated. So the vector env is driven in
Gymnasium's SAME_STEP autoreset mode. Seeds set with :meth:`seed` apply at the
next reset (SB3's convention: env i gets ``seed + i``), as with SB3's own VecEnvs.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvStepReturn

from formation_gym.errors import ConfigError


class SB3VectorEnv(VecEnv):
    """``vector_env`` (a Gymnasium VectorEnv in SAME_STEP autoreset mode) behind SB3's VecEnv API.

    Raises:
        ConfigError: The vector env does not autoreset in the same step.
    """

    def __init__(self, vector_env: VectorEnv) -> None:
        if vector_env.metadata.get("autoreset_mode") is not AutoresetMode.SAME_STEP:
            raise ConfigError("autoreset_mode", vector_env.metadata.get("autoreset_mode"), "SB3 needs SAME_STEP autoreset")
        self.vector_env = vector_env  # before VecEnv's __init__, which reads render_mode through get_attr
        super().__init__(vector_env.num_envs, vector_env.single_observation_space, vector_env.single_action_space)
        self._actions: np.ndarray | None = None

    def reset(self) -> np.ndarray:
        seeds = list(self._seeds)
        observations, infos = self.vector_env.reset(seed=None if all(seed is None for seed in seeds) else seeds)
        self._reset_seeds()
        self.reset_infos = self._split(infos)
        return observations

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, dtype=np.float32)

    def step_wait(self) -> VecEnvStepReturn:
        assert self._actions is not None, "step_async() first"
        observations, rewards, terminations, truncations, infos = self.vector_env.step(self._actions)
        dones = terminations | truncations
        split = self._split(infos)
        final = infos.get("final_obs")
        for env in np.flatnonzero(dones):
            split[env]["terminal_observation"] = final[env]
            split[env]["TimeLimit.truncated"] = bool(truncations[env] and not terminations[env])
        return observations, rewards.astype(np.float32), dones, split

    def close(self) -> None:
        self.vector_env.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return [getattr(self.vector_env, attr_name)] * len(self._get_indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise ConfigError("attr_name", attr_name, "the envs of a native vector env share their attributes; set none")

    def env_method(self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs: Any) -> list[Any]:
        raise ConfigError("method_name", method_name, "a native vector env has no per-env objects to call")

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False] * len(self._get_indices(indices))

    def _split(self, infos: dict[str, Any]) -> list[dict[str, Any]]:
        """The vector-layout ``infos`` as one dict per env (the keys each env carries)."""
        keys = [key for key in infos if not key.startswith("_") and key not in ("final_obs", "final_info")]
        split: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        every_env = range(self.num_envs)
        for key in keys:
            column, mask = _per_env(infos[key]), infos.get(f"_{key}")
            for env in every_env if mask is None else np.flatnonzero(mask).tolist():
                split[env][key] = column[env]
        return split


def _per_env(values: Any) -> list[Any]:
    """``values[env]`` for every env, NumPy scalars as Python scalars: a 1-D numeric array in one ``tolist``
    (the per-step cost of the split), anything else element by element."""
    if isinstance(values, np.ndarray) and values.ndim == 1 and values.dtype != object:
        return values.tolist()
    return [value.item() if isinstance(value, np.generic) else value for value in values]


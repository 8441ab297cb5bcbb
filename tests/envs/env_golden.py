"""Golden episodes of every env id and formation module: what the env core must keep bit for bit.

Each case flies seeded random actions (scaled to 0.3 so that most episodes run a while) for
:data:`STEPS` agent steps, resetting with the next seed when an episode ends, and logs every
step's observations, rewards, end flags and numeric ``info`` entries. The logs were recorded
before the single-UAV and formation envs were rebuilt on one core; the test compares the
envs of today with them.

Regenerate (only when a change of dynamics, reward or spaces is intended, and say so in the commit):

    python tests/envs/env_golden.py
"""

from __future__ import annotations

import importlib
import numbers
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import formation_gym  # noqa: F401  (registers the ids)

GOLDEN_PATH = Path(__file__).with_name("data") / "env_golden_episodes.npz"
STEPS = 120
#: Single-UAV cases fly longer, past Hover-v0's 10 s (250 step) time limit.
SINGLE_STEPS = 300
ACTION_SCALE = 0.3

#: case name -> (kind, id or module, constructor keywords)
CASES: dict[str, tuple[str, str, dict[str, Any]]] = {
    "hover": ("gym", "formation_gym/Hover-v0", {}),
    "hover_position": ("gym", "formation_gym/Hover-v0", {"action_type": "position"}),
    "hover_analytic": ("gym", "formation_gym/Hover-v0", {"backend": "analytic"}),
    "hover_rotor_speeds": ("gym", "formation_gym/Hover-v0", {"action_type": "rotor_speeds", "effects": "none"}),
    "track": ("gym", "formation_gym/Track-v0", {"dict_observation": True}),
    "waypoints": ("gym", "formation_gym/Waypoints-v0", {"action_type": "trajectory"}),
    "return_to_home": ("gym", "formation_gym/ReturnToHome-v0", {}),
    "obstacles": ("gym", "formation_gym/Obstacles-v0", {"field": "thesis_jitter"}),
    "swap_2": ("formation", "formation_swap_v0", {}),
    "swap_4_joint": ("formation", "formation_swap_v0", {"num_agents": 4, "observation_mode": "joint"}),
    "swap_link_loss": ("formation", "formation_swap_v0", {"num_agents": 3, "link_loss_agents": (1,), "link_loss_time_s": 0.5}),
    "obstacles_pillar": ("formation", "formation_obstacles_v0", {"num_agents": 4, "start_jitter_m": 0.2}),
    "keep": ("formation", "formation_keep_v0", {"action_type": "position"}),
    "sweep": ("formation", "sensor_sweep_v0", {}),
    "swap_analytic": ("formation", "formation_swap_v0", {"backend": "analytic", "time_limit_s": 2.0}),
}


def _flat(observation: Any) -> np.ndarray:
    if isinstance(observation, dict):
        return np.concatenate([np.asarray(observation[key], dtype=np.float64).ravel() for key in sorted(observation)])
    return np.asarray(observation, dtype=np.float64).ravel()


def _info_numbers(info: dict[str, Any]) -> tuple[list[str], list[float]]:
    keys, values = [], []
    for key in sorted(info):
        value = info[key]
        if isinstance(value, bool) or value is None:
            keys.append(key)
            values.append(np.nan if value is None else float(value))
        elif isinstance(value, numbers.Real):
            keys.append(key)
            values.append(float(value))
        elif isinstance(value, str):
            keys.append(f"{key}={value}")
            values.append(0.0)
        elif isinstance(value, dict):
            for inner in sorted(value):
                if isinstance(value[inner], numbers.Real):
                    keys.append(f"{key}.{inner}")
                    values.append(float(value[inner]))
        elif isinstance(value, (list, tuple)):
            keys.append(f"{key}#len")
            values.append(float(len(value)))
    return keys, values


class _Log:
    def __init__(self) -> None:
        self.observations: list[np.ndarray] = []
        self.numbers: list[list[float]] = []
        self.keys: list[str] = []

    def add(self, observation: np.ndarray, numbers_: list[float], keys: list[str]) -> None:
        self.observations.append(observation)
        self.numbers.append(numbers_)
        self.keys.append("|".join(keys))

    def arrays(self, name: str) -> dict[str, np.ndarray]:
        width = max(len(row) for row in self.numbers)
        numbers_ = np.full((len(self.numbers), width), np.inf)
        for i, row in enumerate(self.numbers):
            numbers_[i, : len(row)] = row
        return {
            f"{name}/observations": np.stack(self.observations).astype(np.float32),
            f"{name}/numbers": numbers_,
            f"{name}/keys": np.array(self.keys),
        }


def _gym_case(env_id: str, kwargs: dict[str, Any], log: _Log) -> None:
    env = gym.make(env_id, **kwargs)
    rng = np.random.default_rng(7)
    seed = 100
    try:
        observation, info = env.reset(seed=seed)
        size = env.action_space.shape[0]
        for _ in range(SINGLE_STEPS):
            keys, values = _info_numbers(info)
            log.add(_flat(observation), values, keys)
            action = (ACTION_SCALE * rng.uniform(-1.0, 1.0, size)).astype(np.float32)
            observation, reward, terminated, truncated, info = env.step(action)
            info = {**info, "_reward": reward, "_terminated": terminated, "_truncated": truncated}
            if terminated or truncated:
                keys, values = _info_numbers(info)
                log.add(_flat(observation), values, keys)
                seed += 1
                observation, info = env.reset(seed=seed)
    finally:
        env.close()


def _formation_env(module: str, kwargs: dict[str, Any]) -> Any:
    return importlib.import_module(f"formation_gym.envs.formation.{module}").parallel_env(**kwargs)


def _formation_case(module: str, kwargs: dict[str, Any], log: _Log) -> None:
    env = _formation_env(module, kwargs)
    rng = np.random.default_rng(7)
    seed = 100
    try:
        observations, infos = env.reset(seed=seed)
        for _ in range(STEPS):
            agents = list(env.agents)
            actions = {
                agent: (ACTION_SCALE * rng.uniform(-1.0, 1.0, env.action_space(agent).shape[0])).astype(np.float32)
                for agent in agents
            }
            observations, rewards, terminations, truncations, infos = env.step(actions)
            keys, values = [], []
            for agent in agents:
                info = {**infos[agent], "_reward": rewards[agent], "_terminated": terminations[agent], "_truncated": truncations[agent]}
                agent_keys, agent_values = _info_numbers(info)
                keys += [f"{agent}:{key}" for key in agent_keys]
                values += agent_values
            log.add(np.concatenate([_flat(observations[agent]) for agent in agents]), values, keys)
            if not env.agents:
                seed += 1
                observations, infos = env.reset(seed=seed)
    finally:
        env.close()


def record_case(name: str) -> dict[str, np.ndarray]:
    """The logs of one case, as arrays named ``<case>/observations``, ``<case>/numbers``, ``<case>/keys``."""
    kind, target, kwargs = CASES[name]
    log = _Log()
    (_gym_case if kind == "gym" else _formation_case)(target, kwargs, log)
    observations = log.observations
    width = max(len(row) for row in observations)
    log.observations = [np.pad(row, (0, width - len(row)), constant_values=np.inf) for row in observations]
    return log.arrays(name)


def record_all() -> dict[str, np.ndarray]:
    arrays: dict[str, np.ndarray] = {}
    for name in CASES:
        arrays.update(record_case(name))
    return arrays


if __name__ == "__main__":
    np.savez_compressed(GOLDEN_PATH, **record_all())
    print(f"wrote {GOLDEN_PATH}")

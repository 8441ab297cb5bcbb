"""The env registries: Gymnasium ids of the single-UAV tasks and ids of the formation (PettingZoo) envs.

Both are tables of strings, so registering imports nothing heavy (no pybullet).

* Single-UAV ids are registered with Gymnasium: ``gym.make("formation_gym/Hover-v0")``. The env truncates
  itself at its time limit, and its ``spec.max_episode_steps`` is the horizon of the env actually built (its
  time limit at its agent rate), for any arguments (a mission, ``agent_hz``, ``time_limit_s``); the registry
  fixes no count, which would cut a longer mission short, so ``gym.make`` adds no TimeLimit wrapper.
  ``gym.make_vec(id, num_envs=M, vectorization_mode="vector_entry_point")`` gives the native vector env
  (:mod:`formation_gym.envs.single.vector`): M envs stepped as one.
* Formation ids: ``formation_gym.make_parallel("formation_gym/FormationSwap-v0", num_agents=4)``, or
  :func:`make_aec` for PettingZoo's AEC form. PettingZoo's module convention stays beside them
  (``formation_swap_v0.parallel_env()``); :data:`FORMATION_ENVS` names each id's module.
  ``formation_gym.make_parallel_vec(id, num_envs=M, **kwargs)`` gives the formation vector env
  (:mod:`formation_gym.envs.formation.vector`): M envs flown as one batch of agents x envs, for
  parameter-shared training.
"""

from __future__ import annotations

import importlib
from typing import Any

import gymnasium as gym

from formation_gym.errors import UnknownEnvError

#: Namespace of every id.
NAMESPACE = "formation_gym"

#: Single-UAV id -> entry point. Bump the version suffix when dynamics, reward or spaces change.
SINGLE_UAV_TASKS: dict[str, str] = {
    "formation_gym/Hover-v0": "formation_gym.envs.single.tasks.hover:HoverEnv",
    "formation_gym/Track-v0": "formation_gym.envs.single.tasks.track:TrackEnv",
    "formation_gym/Waypoints-v0": "formation_gym.envs.single.tasks.waypoints:WaypointsEnv",
    "formation_gym/ReturnToHome-v0": "formation_gym.envs.single.tasks.waypoints:ReturnToHomeEnv",
    "formation_gym/Obstacles-v0": "formation_gym.envs.single.tasks.obstacles:ObstaclesEnv",
}

#: Single-UAV id -> its ``vector_entry_point`` (:mod:`formation_gym.envs.single.tasks.entry_points`).
SINGLE_UAV_VECTORS: dict[str, str] = {
    "formation_gym/Hover-v0": "formation_gym.envs.single.tasks.entry_points:hover_vector",
    "formation_gym/Track-v0": "formation_gym.envs.single.tasks.entry_points:track_vector",
    "formation_gym/Waypoints-v0": "formation_gym.envs.single.tasks.entry_points:waypoints_vector",
    "formation_gym/ReturnToHome-v0": "formation_gym.envs.single.tasks.entry_points:return_to_home_vector",
    "formation_gym/Obstacles-v0": "formation_gym.envs.single.tasks.entry_points:obstacles_vector",
}

#: Formation id -> its module in ``formation_gym.envs.formation`` (PettingZoo's ``<name>_v<version>``).
FORMATION_ENVS: dict[str, str] = {
    "formation_gym/FormationSwap-v0": "formation_swap_v0",
    "formation_gym/FormationObstacles-v0": "formation_obstacles_v0",
    "formation_gym/FormationKeep-v0": "formation_keep_v0",
    "formation_gym/SensorSweep-v0": "sensor_sweep_v0",
}

#: The package holding the formation modules.
FORMATION_PACKAGE = "formation_gym.envs.formation"
#: The module of the formation vector env (:func:`make_parallel_vec`).
FORMATION_VECTOR_MODULE = f"{FORMATION_PACKAGE}.vector"


def register_envs() -> None:
    """Register every single-UAV id with Gymnasium once (safe to call again)."""
    for env_id, entry_point in SINGLE_UAV_TASKS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry_point, vector_entry_point=SINGLE_UAV_VECTORS[env_id])


def formation_id(name: str) -> str:
    """The formation id of ``name``: an id, or the name of a formation module (e.g. ``formation_swap_v0``).

    Raises:
        UnknownEnvError: Neither, listing the known ids.
    """
    if name in FORMATION_ENVS:
        return name
    for env_id, module in FORMATION_ENVS.items():
        if module == name:
            return env_id
    raise UnknownEnvError("env_id", name, f"not a formation env; known ids: {sorted(FORMATION_ENVS)} (or their modules)")


def _formation_module(env_id: str) -> Any:
    return importlib.import_module(f"{FORMATION_PACKAGE}.{FORMATION_ENVS[formation_id(env_id)]}")


def make_parallel(env_id: str, **kwargs: Any) -> Any:
    """The formation env ``env_id`` (or a formation module's name) in PettingZoo's parallel API.

    Raises:
        UnknownEnvError: ``env_id`` is not registered (the reason lists the ids).
    """
    return _formation_module(env_id).parallel_env(**kwargs)


def make_parallel_vec(env_id: str, num_envs: int = 1, **kwargs: Any) -> Any:
    """M = ``num_envs`` copies of the formation env ``env_id`` (or a formation module's name) flown as one batch of
    agents x envs: a Gymnasium VectorEnv of M n rows
    (:class:`~formation_gym.envs.formation.vector.FormationVectorEnv`; keyword arguments as the env's, plus
    ``autoreset_mode``; analytic backend).

    Raises:
        UnknownEnvError: ``env_id`` is not registered (the reason lists the ids).
        ConfigError: A bad count or argument, or ``backend="pybullet"`` (the vector env's docstring says why).
    """
    module = _formation_module(env_id)
    vector = importlib.import_module(FORMATION_VECTOR_MODULE)  # by name, as the ids' modules: the root imports no env
    return vector.FormationVectorEnv(module.raw_env, num_envs, **kwargs)


def make_aec(env_id: str, **kwargs: Any) -> Any:
    """The formation env ``env_id`` in PettingZoo's AEC API (its parallel env through PettingZoo's converter).

    Raises:
        UnknownEnvError: ``env_id`` is not registered (the reason lists the ids).
    """
    return _formation_module(env_id).env(**kwargs)

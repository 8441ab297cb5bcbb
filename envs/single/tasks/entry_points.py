"""Gymnasium entry points of the single-UAV ids (:data:`formation_gym.registration.SINGLE_UAV_TASKS`).

Each builds its env and wraps it in Gymnasium's ``TimeLimit`` at the env's own horizon
(:attr:`FlightCore.horizon_steps <formation_gym.envs.core.FlightCore.horizon_steps>`), so
``env.spec.max_episode_steps`` is the horizon of the env actually built, and the wrapper truncates at the
step at which the env truncates itself; the ``*_vector`` ones are the ids' ``vector_entry_point``s
(:mod:`~formation_gym.envs.single.vector`). Imported only when an id is made.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from gymnasium.wrappers import TimeLimit

from formation_gym.envs.single.env import SingleUAVEnv
from formation_gym.envs.single.tasks.hover import HoverEnv
from formation_gym.envs.single.tasks.obstacles import ObstaclesEnv
from formation_gym.envs.single.tasks.track import TrackEnv
from formation_gym.envs.single.tasks.waypoints import ReturnToHomeEnv, WaypointsEnv
from formation_gym.envs.single.vector import vector_entry_point


def _time_limited(env_class: type[SingleUAVEnv]) -> Callable[..., TimeLimit]:
    def make(**kwargs: Any) -> TimeLimit:
        env = env_class(**kwargs)
        return TimeLimit(env, env.core.horizon_steps)

    make.__doc__ = f"A {env_class.__name__} (keyword arguments as its env card) in a TimeLimit at its horizon."
    make.metadata = env_class.metadata  # type: ignore[attr-defined]  (gym.make reads the render modes here)
    make.env_class = env_class  # type: ignore[attr-defined]  (the class whose docstring is the id's env card)
    return make


hover = _time_limited(HoverEnv)
track = _time_limited(TrackEnv)
waypoints = _time_limited(WaypointsEnv)
return_to_home = _time_limited(ReturnToHomeEnv)
obstacles = _time_limited(ObstaclesEnv)

hover_vector = vector_entry_point(HoverEnv)
track_vector = vector_entry_point(TrackEnv)
waypoints_vector = vector_entry_point(WaypointsEnv)
return_to_home_vector = vector_entry_point(ReturnToHomeEnv)
obstacles_vector = vector_entry_point(ObstaclesEnv)

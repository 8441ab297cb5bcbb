"""The ``reference`` baseline: fly the task's own reference through TRAJECTORY mode, no planning.

Track-v0: the thesis reference r(t) (line or spiral) with its velocity,
acceleration and yaw (``formation_gym.envs.single.references``), held at its
end. Hover-v0: the hover target itself (a step of the position setpoint; the
firmware's position loop and its tilt and speed limits shape the climb).
Formations: every agent's target and its velocity as the task shows them
(:attr:`FormationEnv.current_view <formation_gym.envs.formation.base.FormationEnv.current_view>`:
for ``formation_keep_v0`` the moving formation slots), each vehicle holding its
heading; other vehicles and obstacles are not avoided.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from formation_gym.baselines.env_problems import unwrap
from formation_gym.baselines.trajectory_policy import require_trajectory_actions
from formation_gym.envs.formation.base import FormationEnv
from formation_gym.envs.single.task import heading
from formation_gym.envs.single.tasks.hover import HoverTask
from formation_gym.envs.single.tasks.track import TrackTask
from formation_gym.errors import ConfigError


class ReferencePolicy:
    """Send the task's reference as the TRAJECTORY setpoint (module docstring)."""

    def __init__(self) -> None:
        self.planning_time_s = 0.0
        self._env: Any = None

    def reset(self, env: Any, observation: Any, info: Any) -> None:
        """Raises ConfigError for a single-UAV task with no reference of its own (of those, only Track-v0 and
        Hover-v0 have one)."""
        inner = unwrap(env)
        require_trajectory_actions(inner.codec)
        if not isinstance(inner, FormationEnv) and not isinstance(inner.task, (TrackTask, HoverTask)):
            raise ConfigError("env.task", type(inner.task).__name__,
                              "the reference baseline flies Track-v0, Hover-v0 and the formation envs only")
        self._env = inner

    def act(self, observation: Any, info: Any) -> np.ndarray | dict[str, np.ndarray]:
        inner = self._env
        if isinstance(inner, FormationEnv):
            view, states = inner.current_view, inner.stack.states
            headings = [heading(row[6:10]) for row in states.rows]
            actions = inner.codec.encode_trajectory(
                view.target_position, view.target_velocity, np.zeros_like(view.target_velocity), np.array(headings)
            )
            return dict(zip(inner.agents, actions))
        time_s = float(info["time_s"])
        task = inner.task
        if isinstance(task, TrackTask):
            point = task.function(min(time_s, task.duration_s))
            position, velocity, acceleration, yaw = point.position, point.velocity, point.acceleration, point.yaw
            if time_s >= task.duration_s:
                velocity, acceleration = np.zeros(3), np.zeros(3)
        else:
            position, velocity, acceleration, yaw = task.goal, np.zeros(3), np.zeros(3), task.yaw
        return inner.codec.encode_trajectory(position, velocity, acceleration, np.array([yaw]))[0]

"""Hover-v0: the thesis take-off (THESIS.md §5, manoeuvre 4.3)."""

from __future__ import annotations

import math

import numpy as np

from formation_gym.envs.single.actions import Arena
from formation_gym.envs.single.env import SingleUAVEnv
from formation_gym.envs.single.tasks.base import Start, Target, Task, TaskStep, heading, tracking_reward, wrap_angle
from formation_gym.envs.world import CollisionEvent, VehicleStates, WorldSpec

HOLD_RADIUS_M = 0.1
HOLD_YAW_RAD = 0.1
HOLD_SPEED_M_S = 0.2
HOLD_TIME_S = 1.0


class HoverTask(Task):
    """Take off from rest on the ground to ``height`` while yawing to ``yaw``, then hold.

    Success: within 0.1 m and 0.1 rad of the target, slower than 0.2 m/s, for 1 s.

    Flown with the thesis "spiral" gain set (Table 4.2): the "line" set's yaw loop
    (K_p 4, K_d 0.1, damping ratio 0.025) keeps swinging about +-0.2 rad after a
    1 rad yaw step and could never hold the target heading.
    """

    time_limit_s = 10.0
    gains = "spiral"

    def __init__(self, height: float = 2.2, yaw: float = 1.0) -> None:
        self.goal = np.array([0.0, 0.0, height])
        self.goal.setflags(write=False)
        self._goal = (0.0, 0.0, float(height))
        self.yaw = yaw
        self._target = Target(position=self.goal, velocity=np.zeros(3), yaw=yaw)
        self._held_s = 0.0
        self._last_time_s = 0.0

    def world_spec(self) -> WorldSpec:
        return WorldSpec()

    def arena(self) -> Arena:
        return Arena((-3.0, -3.0, 0.0), (3.0, 3.0, self.goal[2] + 3.0))

    def reset(self, rng: np.random.Generator) -> Start:
        self._held_s = 0.0
        self._last_time_s = 0.0
        return Start(position=np.zeros(3), yaw=0.0)

    def target(self, time_s: float, states: VehicleStates) -> Target:
        return self._target

    def evaluate(self, time_s: float, states: VehicleStates, collisions: tuple[CollisionEvent, ...]) -> TaskStep:
        row = states.rows[0]
        position = row[0:3]
        error = math.dist(self._goal, position)
        yaw_error = wrap_angle(self.yaw - heading(row[6:10]))
        holding = error < HOLD_RADIUS_M and abs(yaw_error) < HOLD_YAW_RAD and math.hypot(*row[3:6]) < HOLD_SPEED_M_S
        step_s = time_s - self._last_time_s
        self._held_s = self._held_s + step_s if holding else 0.0
        self._last_time_s = time_s
        progress = min(max(position[2] / self._goal[2], 0.0), 1.0)
        success = self._held_s >= HOLD_TIME_S
        reward = tracking_reward(error, yaw_error)
        if success:
            # The episode ends here: pay what the remaining steps could earn at best (1 each), so that
            # succeeding never returns less than hovering near the target until the time limit.
            reward += max(self.time_limit_s - time_s, 0.0) / step_s
        return TaskStep(reward, success, progress, error)


class HoverEnv(SingleUAVEnv):
    """## Description
    The thesis take-off test (THESIS.md §5, manoeuvre 4.3): from rest on the ground, climb to
    2.2 m while yawing to 1 rad, then hold, flown through the C flight controller.

    ## Frames and units
    World ENU, body FLU, SI units; quaternions [x, y, z, w].

    ## Action space
    ``Box(-1, 1, (k,), float32)``; k and scaling per action type (``formation_gym.envs.single.actions``).
    Default ``velocity``: (v_x, v_y, v_z, yaw rate).

    ## Observation space
    ``Box((32,), float32)`` (layout in ``formation_gym.envs.single.observations``); target = (0, 0, 2.2).

    ## Reward
    exp(-||p - p*||) + 0.2 exp(-|psi - psi*|) - 0.2 per step (at most 1); on success, plus the number
    of steps left before the time limit (the most they could earn), so that ending the episode by
    succeeding always pays at least as much as hovering on without meeting the hold condition.

    ## Start, termination, truncation
    Starts at rest on the ground at the origin, yaw 0, armed. Terminates on success (within 0.1 m
    and 0.1 rad, slower than 0.2 m/s, for 1 s), crash, collision, leaving the arena or an empty
    battery; truncates at 10 s.

    ## Energy
    ``info`` carries power_w, energy_wh, soc, voltage_v, current_a every step.

    ## Arguments
    ``height`` (m, default 2.2), ``yaw`` (rad, default 1.0), and the keyword arguments of
    :class:`~formation_gym.envs.single.env.SingleUAVEnv`.

    ## Version history
    v0: initial release.

    Example:
        >>> import gymnasium as gym
        >>> import formation_gym
        >>> env = gym.make("formation_gym/Hover-v0")
        >>> observation, info = env.reset(seed=0)
        >>> observation.shape, round(info["soc"], 3)
        ((32,), 1.0)
        >>> env.close()
    """

    def __init__(self, height: float = 2.2, yaw: float = 1.0, **kwargs) -> None:
        super().__init__(HoverTask(height, yaw), **kwargs)

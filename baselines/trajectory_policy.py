"""Flying planned trajectories through the firmware's TRAJECTORY mode.

At each agent step k (time t_k) a vehicle is sent its trajectory's position,
velocity, acceleration and yaw at t_k, as the thesis updated its reference
every 40 ms (thesis ch. 4). The env must use ``action_type="trajectory"``.
A 2D trajectory is flown at a fixed altitude (z, vertical velocity and
acceleration 0).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from formation_gym.envs.actions import ActionCodec, ActionType
from formation_gym.errors import ConfigError
from formation_gym.planners.trajectory import Trajectory


def require_trajectory_actions(codec: ActionCodec) -> None:
    """Raises ConfigError (field ``action_type``) unless the env was made with ``action_type="trajectory"``."""
    if codec.action_type is not ActionType.TRAJECTORY:
        raise ConfigError("action_type", codec.action_type.value, 'the env must be made with action_type="trajectory"')


def trajectory_actions(
    trajectories: Sequence[Trajectory], codec: ActionCodec, time_s: float, altitudes_m: np.ndarray
) -> np.ndarray:
    """The (N, 10) float32 TRAJECTORY actions of N vehicles at ``time_s`` (s on the trajectories' clock).

    Args:
        trajectories: One per vehicle (3D, or 2D flown at ``altitudes_m``).
        codec: The env's action codec (``env.unwrapped.codec``), for the normalisation.
        time_s: Time on the trajectories' clock, s.
        altitudes_m: (N,) heights of the 2D trajectories, m (ignored for 3D ones).
    """
    rows = []
    for trajectory, altitude in zip(trajectories, altitudes_m):
        sample = trajectory.sample(np.array([time_s]))
        position, velocity, acceleration = sample.position, sample.velocity, sample.acceleration
        if position.shape[1] == 2:
            pad = np.zeros((1, 1))
            position = np.hstack([position, np.full((1, 1), altitude)])
            velocity, acceleration = np.hstack([velocity, pad]), np.hstack([acceleration, pad])
        rows.append(codec.encode_trajectory(position, velocity, acceleration, sample.yaw)[0])
    return np.stack(rows)


#: A 3D trajectory whose end point is at most this high above the ground ends in a landing, m.
LANDING_HEIGHT_M = 0.05


@dataclasses.dataclass(frozen=True)
class Landing:
    """Where and when a trajectory that ends on the ground ends: time s (its clock), position m (ENU), yaw rad."""

    end_s: float
    position: np.ndarray
    yaw: float


def landing_of(trajectory: Trajectory) -> Landing | None:
    """The end of a 3D ``trajectory`` that ends on the ground (at most :data:`LANDING_HEIGHT_M` up), else None."""
    end = trajectory.sample(np.array([trajectory.duration]))
    if end.position.shape[1] != 3 or end.position[0, 2] > LANDING_HEIGHT_M:
        return None
    return Landing(float(trajectory.duration), end.position[0].copy(), float(np.atleast_1d(end.yaw)[0]))


def touchdown_actions(codec: ActionCodec, landing: Landing, time_s: float, descent_speed_mps: float) -> np.ndarray:
    """(1, 10) TRAJECTORY action that carries a finished landing on to touchdown, at ``time_s`` past its end.

    The reference keeps descending from the landing point at ``descent_speed_mps`` (velocity
    -descent_speed_mps along z, world ENU), as an autopilot's land mode descends until it detects the
    ground. Without it, a position loop without integral action settles above the ground once ground
    effect adds thrust near it (the thesis's line gains hold about 0.1-0.2 m up), and the landing never
    completes. The codec clips the reference at the arena's floor.
    """
    position = landing.position.reshape(1, 3).copy()
    position[0, 2] -= descent_speed_mps * max(time_s - landing.end_s, 0.0)
    velocity = np.array([[0.0, 0.0, -descent_speed_mps]])
    return codec.encode_trajectory(position, velocity, np.zeros((1, 3)), np.array([landing.yaw]))


def hold_actions(codec: ActionCodec, positions: np.ndarray) -> np.ndarray:
    """(N, 10) TRAJECTORY actions that hold ``positions`` (N, 3) m at rest, yaw 0: the fallback of a failed plan."""
    zeros = np.zeros_like(positions)
    return codec.encode_trajectory(positions, zeros, zeros, np.zeros(len(positions)))


class TrajectoryPolicy:
    """Normalised TRAJECTORY actions from one planned trajectory (one vehicle).

    Args:
        trajectory: A planner's trajectory (3D; a 2D one is flown at ``altitude_m``).
        codec: The env's action codec (``env.unwrapped.codec``), for the normalisation.
        altitude_m: Height for 2D trajectories, m.
    """

    def __init__(self, trajectory: Trajectory, codec: ActionCodec, altitude_m: float = 2.0) -> None:
        require_trajectory_actions(codec)
        self.trajectory = trajectory
        self.codec = codec
        self.altitude_m = altitude_m
        self.landing = landing_of(trajectory)

    def action(self, time_s: float) -> np.ndarray:
        """The (10,) float32 action for the agent step starting at ``time_s`` (s since reset); past the end of
        a trajectory that lands, the touchdown descent (:func:`touchdown_actions`)."""
        if self.landing is not None and time_s > self.landing.end_s:
            return touchdown_actions(self.codec, self.landing, time_s, self.codec.controller.settings.land_speed)[0]
        return trajectory_actions([self.trajectory], self.codec, time_s, np.array([self.altitude_m]))[0]

"""What a single-UAV task adds to the one Task base: the target the agent sees and a scalar verdict.

A :class:`SingleTask` is a :class:`~formation_gym.envs.task.Task` of one
vehicle; :class:`~formation_gym.envs.single.env.SingleUAVEnv` flies it on the
env core and shows the agent :meth:`SingleTask.target`. Its
:meth:`~formation_gym.envs.task.Task.evaluate` returns a :class:`TaskStep`.
"""

from __future__ import annotations

import abc
import dataclasses
import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from formation_gym.envs.task import Task
from formation_gym.envs.tick_trace import TickTrace
from formation_gym.envs.world import CollisionEvent, VehicleStates


@dataclasses.dataclass(frozen=True)
class Target:
    """Where the vehicle should be now: position m and velocity m/s (world ENU), yaw rad."""

    position: np.ndarray
    velocity: np.ndarray
    yaw: float


class TaskStep(NamedTuple):
    """The task's verdict on one agent step (a tuple: one is made every step).

    Attributes:
        reward: The step's reward.
        success: The task is complete (terminates the episode).
        progress: Fraction of the task done, in [0, 1].
        tracking_error_m: Distance from the target, m.
        completion_tick: On success, the tick of the step's trace (0 .. ticks - 1) at which the completion
            condition first held; None: the step's last tick (also when no trace was given).
    """

    reward: float
    success: bool
    progress: float
    tracking_error_m: float
    completion_tick: int | None = None


def tracking_reward(error_m: float, yaw_error_rad: float) -> float:
    """exp(-||e_p||) + 0.2 exp(-|e_psi|) - 0.2: 1 on target, about -0.2 far away (per agent step)."""
    return math.exp(-error_m) + 0.2 * math.exp(-abs(yaw_error_rad)) - 0.2


def heading(quaternion: Sequence[float]) -> float:
    """Heading of the body x axis projected on the world xy plane, rad, from a body-to-world quaternion
    [x, y, z, w] given as Python floats (a row of ``VehicleStates.rows``)."""
    x, y, z, w = quaternion
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def wrap_angle(angle: float) -> float:
    """Angle wrapped to (-pi, pi], rad."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


def norm(vector: Sequence[float]) -> float:
    """Euclidean norm of a 3-vector: sqrt(x^2 + y^2 + z^2) summed in that order, on every CPU. (It gives the
    bits ``np.linalg.norm`` gives on an AVX2 CPU; that one calls the BLAS dot product, whose kernel, and so
    its last bit, is chosen for the CPU at run time.)"""
    x, y, z = vector[0], vector[1], vector[2]
    return math.sqrt(x * x + y * y + z * z)


def distance(a: Sequence[float], b: Sequence[float]) -> float:
    """Euclidean distance between two 3-vectors, m, as :func:`norm` of a - b."""
    return norm((a[0] - b[0], a[1] - b[1], a[2] - b[2]))


class SingleTask(Task):
    """One mission for one vehicle (N = 1); the time limit defaults to 20 s."""

    @abc.abstractmethod
    def target(self, time_s: float, states: VehicleStates) -> Target:
        """The target at ``time_s`` (seconds since reset) given the current true state."""

    @abc.abstractmethod
    def evaluate(
        self, time_s: float, states: VehicleStates, collisions: tuple[CollisionEvent, ...], trace: TickTrace | None = None
    ) -> TaskStep:
        """Reward, success, progress and tracking error after an agent step (see :meth:`Task.evaluate`)."""

"""The rigid-body backend interface that the world drives, and its enum."""

from __future__ import annotations

import enum
from collections.abc import Sequence
from typing import Protocol

import numpy as np



class Backend(enum.Enum):
    """Which integrator moves the rigid bodies."""

    PYBULLET = "pybullet"
    """Bullet physics with contacts (the default)."""
    ANALYTIC = "analytic"
    """The thesis Newton-Euler equations integrated with RK4 in C; contacts are detected, not resolved (the ground
    is an inelastic floor)."""


#: Column layout of the (N, 22) raw rows the tick loop reads from either backend's bodies. The first ten
#: columns are those of :class:`~formation_gym.envs.world.states.VehicleStates`. Mirrored in fg_boundary.h.
POSITION = slice(0, 3)  # world ENU, m
VELOCITY = slice(3, 6)  # world ENU, m/s
QUATERNION = slice(6, 10)  # [x, y, z, w], body -> world
ANGULAR_VELOCITY = slice(10, 13)  # world frame, rad/s
ROTATION = slice(13, 22)  # body -> world matrix, row-major
STATE_WIDTH = 22


class RigidBodyBackend(Protocol):
    """What the world needs of every backend: placing the bodies and releasing them. Stepping is the C tick loop's
    (:mod:`~formation_gym.envs.world.tick_loop`), on pybullet's bodies or on the analytic model's bodies
    (:class:`~formation_gym.envs.world.analytic_backend.AnalyticBackend`)."""

    def reset(self, positions: np.ndarray, quaternions: np.ndarray) -> None:
        """Place the bodies at (N, 3) positions with (N, 4) [x, y, z, w] attitudes, at rest."""

    def reset_vehicles(self, indices: Sequence[int], positions: np.ndarray, quaternions: np.ndarray) -> None:
        """Place the bodies ``indices`` at (K, 3) positions with (K, 4) attitudes, at rest; the others untouched."""

    def close(self) -> None:
        """Release the backend's resources."""

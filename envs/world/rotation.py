"""Attitude helpers. Quaternions are scalar-last [x, y, z, w], body -> world."""

from __future__ import annotations

import numpy as np


def yaw_to_quaternion(yaw: np.ndarray) -> np.ndarray:
    """Quaternions (N, 4) of pure rotations by ``yaw`` (N,) rad about world z."""
    half = 0.5 * np.asarray(yaw, dtype=float)
    quaternions = np.zeros((*half.shape, 4))
    quaternions[..., 2] = np.sin(half)
    quaternions[..., 3] = np.cos(half)
    return quaternions

"""Camera frames from a pybullet client (the world's view), shared by the single-UAV and formation envs.

An orbit camera (fixed yaw and pitch about a target point, world ENU) rendered by pybullet's
headless TinyRenderer into an (H, W, 3) uint8 RGB array (:func:`camera_frame`), the same camera
for the GUI (:func:`aim_gui_camera`), and a target and distance that frame a group of vehicles
(:func:`framing`), and the check that a GUI can open at all (:func:`require_display`).
"""

from __future__ import annotations

import os
import sys

import numpy as np
import pybullet

from formation_gym.errors import ConfigError

#: Environment variables naming a display server; on Linux the pybullet GUI needs one of them set.
DISPLAY_VARIABLES = ("DISPLAY", "WAYLAND_DISPLAY")

#: Default frame size, pixels (width, height).
RENDER_WIDTH, RENDER_HEIGHT = 480, 360

#: Camera yaw and pitch about the target, degrees (pybullet convention: pitch < 0 looks down).
CAMERA_YAW_DEG, CAMERA_PITCH_DEG = 45.0, -30.0

#: Vertical field of view, degrees, and the near and far clipping planes, m.
FIELD_OF_VIEW_DEG, NEAR_M, FAR_M = 60.0, 0.1, 100.0

#: Space kept around framed vehicles, m, and the closest a framing camera comes, m.
FRAMING_MARGIN_M, MIN_CAMERA_DISTANCE_M = 1.0, 4.0


def camera_frame(
    client: int, target: np.ndarray, distance_m: float, width: int = RENDER_WIDTH, height: int = RENDER_HEIGHT
) -> np.ndarray:
    """An (height, width, 3) uint8 RGB frame of the pybullet ``client``'s world.

    Args:
        client: The pybullet physics client id.
        target: (3,) point the camera looks at, world ENU, m.
        distance_m: Camera distance from ``target``, m.
        width: Frame width, pixels.
        height: Frame height, pixels.
    """
    view = pybullet.computeViewMatrixFromYawPitchRoll(
        np.asarray(target, dtype=float).tolist(), float(distance_m), CAMERA_YAW_DEG, CAMERA_PITCH_DEG, 0.0, 2,
        physicsClientId=client,
    )
    projection = pybullet.computeProjectionMatrixFOV(FIELD_OF_VIEW_DEG, width / height, NEAR_M, FAR_M, physicsClientId=client)
    _, _, rgba, _, _ = pybullet.getCameraImage(
        width, height, view, projection, renderer=pybullet.ER_TINY_RENDERER, physicsClientId=client
    )
    return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3]


def framing(positions: np.ndarray) -> tuple[np.ndarray, float]:
    """Camera target (3,) m and distance m that keep every point of ``positions`` (N, 3) m, world ENU, in view.

    The target is the centre of the points' bounding box; the distance fits a sphere around the box
    (grown by :data:`FRAMING_MARGIN_M`) in the vertical field of view, and is never under
    :data:`MIN_CAMERA_DISTANCE_M`.
    """
    low, high = positions.min(axis=0), positions.max(axis=0)
    radius = 0.5 * float(np.linalg.norm(high - low)) + FRAMING_MARGIN_M
    return 0.5 * (low + high), max(MIN_CAMERA_DISTANCE_M, radius / np.sin(np.radians(0.5 * FIELD_OF_VIEW_DEG)))


def aim_gui_camera(client: int, target: np.ndarray, distance_m: float) -> None:
    """Point the pybullet GUI camera of ``client`` at ``target`` (3,) m, world ENU, from ``distance_m`` m."""
    pybullet.resetDebugVisualizerCamera(
        float(distance_m), CAMERA_YAW_DEG, CAMERA_PITCH_DEG, np.asarray(target, dtype=float).tolist(), physicsClientId=client
    )


def require_display(field: str, value: object) -> None:
    """Refuse a pybullet GUI that cannot open, before pybullet tries: on Linux without a display server
    pybullet prints "cannot connect to X server" and exits the interpreter.

    Args:
        field: The argument that asked for the GUI (``"render_mode"``, ``"gui"``), named in the error.
        value: Its value.

    Raises:
        ConfigError: On Linux, when none of :data:`DISPLAY_VARIABLES` is set.
    """
    if sys.platform.startswith("linux") and not any(os.environ.get(name) for name in DISPLAY_VARIABLES):
        raise ConfigError(
            field, value,
            "the pybullet GUI needs a display and neither DISPLAY nor WAYLAND_DISPLAY is set: use "
            "render_mode='rgb_array' for headless frames (or run under a display server, e.g. xvfb-run)",
        )

"""The observation of one vehicle: a float32 vector with a documented layout (or the same as a dict).

=========  =====  ==========================================================  =========
index      size   quantity                                                    unit
=========  =====  ==========================================================  =========
0:3        3      position relative to the task origin (home), world ENU      m
3:7        4      attitude quaternion [x, y, z, w], body -> world             -
7:10       3      velocity, world ENU                                         m/s
10:13      3      body rates p, q, r, body FLU                                rad/s
13:16      3      target offset: target position - position, world ENU        m
16:19      3      target velocity (reference velocity; 0 for fixed targets)   m/s
19:19+4K   4 K    nearest K obstacles within R: closest surface point -       m
                  position (3) and its distance (1); absent: (0, 0, 0, R)
19+4K      1      battery state of charge                                     1
=========  =====  ==========================================================  =========

Defaults K = 3, R = 5 m. Every component is clipped into the observation
space's bounds, so observations always lie in the space. The vectors are
written in C (:class:`ObservationWriter`), one call per step for all vehicles.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import NamedTuple

import numpy as np
from gymnasium import spaces

from formation_gym.envs.native import _env_step
from formation_gym.envs.world.spec import BoxObstacle, CylinderObstacle, Obstacle, SphereObstacle

POSITION_LIMIT_M = 1000.0
VELOCITY_LIMIT_M_S = 50.0
RATE_LIMIT_RAD_S = 50.0


class ObservationInputs(NamedTuple):
    """What the observations of N vehicles are built from (a tuple: one is made every step), in the order of
    the C writer's arguments.

    Attributes:
        packed_states: (N, >= 13) state rows laid out as ``VehicleStates.packed`` (position, velocity,
            quaternion, body rates first; world ENU, SI).
        target_position: (N, 3) or (3,) target positions, world ENU, m.
        target_velocity: (N, 3) or (3,) target velocities, world ENU, m/s.
        soc: (N,) battery states of charge.
        origin: (3,) task origin, world ENU, m.
    """

    packed_states: np.ndarray
    target_position: np.ndarray
    target_velocity: np.ndarray
    soc: np.ndarray
    origin: np.ndarray


@dataclasses.dataclass(frozen=True)
class ObservationLayout:
    """Sizes and bounds of the observation vector.

    Attributes:
        nearest_obstacles: K, obstacles reported.
        obstacle_radius_m: R, how far obstacles are seen, m.
    """

    nearest_obstacles: int = 3
    obstacle_radius_m: float = 5.0

    @property
    def parts(self) -> dict[str, tuple[int, float, float]]:
        """Name -> (size, low, high) in vector order."""
        radius = self.obstacle_radius_m
        return {
            "position": (3, -POSITION_LIMIT_M, POSITION_LIMIT_M),
            "attitude": (4, -1.0, 1.0),
            "velocity": (3, -VELOCITY_LIMIT_M_S, VELOCITY_LIMIT_M_S),
            "body_rates": (3, -RATE_LIMIT_RAD_S, RATE_LIMIT_RAD_S),
            "target_offset": (3, -POSITION_LIMIT_M, POSITION_LIMIT_M),
            "target_velocity": (3, -VELOCITY_LIMIT_M_S, VELOCITY_LIMIT_M_S),
            "obstacles": (4 * self.nearest_obstacles, -radius, radius),
            "soc": (1, 0.0, 1.0),
        }

    @functools.cached_property
    def size(self) -> int:
        return sum(size for size, _, _ in self.parts.values())

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        low = np.concatenate([np.full(size, lo) for size, lo, _ in self.parts.values()]).astype(np.float32)
        high = np.concatenate([np.full(size, hi) for size, _, hi in self.parts.values()]).astype(np.float32)
        obstacle = slice(19, 19 + 4 * self.nearest_obstacles)
        low[obstacle][3::4] = 0.0  # distances are >= 0
        return low, high

    def box_space(self) -> spaces.Box:
        low, high = self.bounds()
        return spaces.Box(low, high, dtype=np.float32)

    def dict_space(self) -> spaces.Dict:
        low, high = self.bounds()
        result, start = {}, 0
        for name, (size, _, _) in self.parts.items():
            result[name] = spaces.Box(low[start : start + size], high[start : start + size], dtype=np.float32)
            start += size
        return spaces.Dict(result)

    def split(self, vector: np.ndarray) -> dict[str, np.ndarray]:
        """The dict form of a vector observation."""
        result, start = {}, 0
        for name, (size, _, _) in self.parts.items():
            result[name] = vector[start : start + size]
            start += size
        return result

    def writer(self, obstacles: tuple[Obstacle, ...]) -> ObservationWriter:
        """The writer of this layout's observations in a world with ``obstacles``."""
        return ObservationWriter(self, obstacles)


#: Obstacle kind codes of the C writers' obstacle rows (``envs/native/fg_env_observations.c``).
OBSTACLE_KINDS = {BoxObstacle: 0, CylinderObstacle: 1, SphereObstacle: 2}


def obstacle_rows(obstacles: tuple[Obstacle, ...]) -> np.ndarray:
    """(M, 8) float64 rows (kind, parameters, zero padding) describing ``obstacles`` to the C writer: box
    (lower, upper), cylinder (centre x y, radius, z_min, z_max), sphere (centre, radius); m."""
    rows = np.zeros((len(obstacles), 8))
    for row, obstacle in zip(rows, obstacles):
        if isinstance(obstacle, BoxObstacle):
            parameters = [*obstacle.lower, *obstacle.upper]
        elif isinstance(obstacle, CylinderObstacle):
            parameters = [*obstacle.center, obstacle.radius, obstacle.z_min, obstacle.z_max]
        else:
            parameters = [*obstacle.center, obstacle.radius]
        row[0] = OBSTACLE_KINDS[type(obstacle)]
        row[1 : 1 + len(parameters)] = parameters
    return rows


class ObservationWriter:
    """Builds the observations of a layout in one world (its obstacles fixed), in C
    (``envs/native/fg_env_observations.c``).

    The obstacle features are the nearest K points of the obstacles' surfaces (or the vehicle's own
    position, inside one) within R, nearest first (ties by offset); distances are sqrt(x^2 + y^2 + z^2).

    Args:
        layout: The layout.
        obstacles: The world's obstacles.
    """

    def __init__(self, layout: ObservationLayout, obstacles: tuple[Obstacle, ...]) -> None:
        self.layout = layout
        self.obstacles = tuple(obstacles)
        low, high = layout.bounds()
        self._native = _env_step.ObservationWriter(
            layout.nearest_obstacles, layout.obstacle_radius_m, obstacle_rows(self.obstacles), len(self.obstacles),
            low.astype(np.float64), high.astype(np.float64),
        )

    def build(self, inputs: ObservationInputs) -> np.ndarray:
        """(N, size) float32 observations of N vehicles (see the module table), clipped into the bounds."""
        out = np.empty((len(inputs.packed_states), self.layout.size), dtype=np.float32)
        try:
            self._native.write(out, *inputs)
        except TypeError:  # an input in another dtype or layout: convert it and retry
            self._native.write(out, *float64_inputs(inputs))
        return out


def float64_inputs(inputs: ObservationInputs) -> ObservationInputs:
    """``inputs`` as C-contiguous float64 arrays (what the C writers read)."""
    return ObservationInputs(*(np.ascontiguousarray(value, dtype=np.float64) for value in inputs))

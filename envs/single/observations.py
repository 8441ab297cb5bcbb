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
space's bounds, so observations always lie in the space.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import NamedTuple

import numpy as np
from gymnasium import spaces

from formation_gym.envs.world.spec import BoxObstacle, CylinderObstacle, Obstacle

POSITION_LIMIT_M = 1000.0
VELOCITY_LIMIT_M_S = 50.0
RATE_LIMIT_RAD_S = 50.0

#: Columns of a packed state row (``VehicleStates.packed``) in the order of the observation's first 13
#: entries: position, attitude quaternion, velocity, body rates.
STATE_COLUMNS = np.r_[0:3, 6:10, 3:6, 10:13]


class ObservationInputs(NamedTuple):
    """What the observations of N vehicles are built from (a tuple: one is made every step).

    Attributes:
        packed_states: (N, >= 13) state rows laid out as ``VehicleStates.packed`` (position, velocity,
            quaternion, body rates first; world ENU, SI).
        target_position: (N, 3) or (3,) target positions, world ENU, m.
        target_velocity: (N, 3) or (3,) target velocities, world ENU, m/s.
        obstacles: The world's obstacles.
        soc: (N,) battery states of charge.
        origin: (3,) task origin, world ENU, m.
    """

    packed_states: np.ndarray
    target_position: np.ndarray
    target_velocity: np.ndarray
    obstacles: tuple[Obstacle, ...]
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

    @functools.cached_property
    def _clip_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return self.bounds()

    @functools.cached_property
    def _no_obstacle_features(self) -> np.ndarray:
        return self.nearest(np.zeros(3), ())

    def build_many(self, inputs: ObservationInputs) -> np.ndarray:
        """(N, size) float32 observations of N vehicles (see the module table), clipped into the bounds."""
        out = np.empty((len(inputs.packed_states), self.size))
        self.fill(out, inputs)
        low, high = self._clip_bounds
        return clip_to_float32(out, low, high)

    def fill(self, out: np.ndarray, inputs: ObservationInputs) -> None:
        """Write the unclipped float64 observations into ``out`` (N, size): for layouts that hold this one as
        a block (the formation observation)."""
        packed_states, origin = inputs.packed_states, inputs.origin
        out[:, 0:13] = packed_states[:, STATE_COLUMNS]
        out[:, 0:3] -= origin
        np.subtract(inputs.target_position, packed_states[:, 0:3], out=out[:, 13:16])
        out[:, 16:19] = inputs.target_velocity
        features = out[:, 19 : 19 + 4 * self.nearest_obstacles]
        if inputs.obstacles:
            features[:] = [self.nearest(point, inputs.obstacles) for point in packed_states[:, 0:3]]
        else:
            features[:] = self._no_obstacle_features
        out[:, self.size - 1] = inputs.soc

    def nearest(self, position: np.ndarray, obstacles: tuple[Obstacle, ...]) -> np.ndarray:
        """(4 K,) offsets to and distances of the nearest obstacle surface points within R."""
        radius, count = self.obstacle_radius_m, self.nearest_obstacles
        found = sorted(
            (float(np.linalg.norm(offset)), tuple(offset))
            for offset in (closest_point(obstacle, position) - position for obstacle in obstacles)
            if np.linalg.norm(offset) <= radius
        )[:count]
        features = np.tile([0.0, 0.0, 0.0, radius], count)
        for slot, (distance, offset) in enumerate(found):
            features[4 * slot : 4 * slot + 4] = [*offset, distance]
        return features


def clip_to_float32(values: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """``values`` (float64, clipped in place into [low, high]) as float32."""
    # The ufuncs themselves: np.clip's Python dispatch costs more than clipping a few dozen values.
    np.maximum(values, low, out=values)
    return np.minimum(values, high, out=values).astype(np.float32)


def closest_point(obstacle: Obstacle, point: np.ndarray) -> np.ndarray:
    """The point of ``obstacle`` (surface or inside) closest to ``point``, world ENU, m (``point`` itself if inside)."""
    if isinstance(obstacle, BoxObstacle):
        return np.clip(point, obstacle.lower, obstacle.upper)
    if isinstance(obstacle, CylinderObstacle):
        centre = np.asarray(obstacle.center)
        radial = point[:2] - centre
        distance = float(np.linalg.norm(radial))
        xy = point[:2] if distance <= obstacle.radius else centre + radial * (obstacle.radius / distance)
        return np.array([*xy, np.clip(point[2], obstacle.z_min, obstacle.z_max)])
    centre = np.asarray(obstacle.center)
    offset = point - centre
    distance = float(np.linalg.norm(offset))
    return point.copy() if distance <= obstacle.radius else centre + offset * (obstacle.radius / distance)

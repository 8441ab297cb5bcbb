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

import numpy as np
from gymnasium import spaces

from formation_gym.envs.world.spec import BoxObstacle, CylinderObstacle, Obstacle

POSITION_LIMIT_M = 1000.0
VELOCITY_LIMIT_M_S = 50.0
RATE_LIMIT_RAD_S = 50.0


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

    def build(
        self,
        position: np.ndarray,
        quaternion: np.ndarray,
        velocity: np.ndarray,
        body_rates: np.ndarray,
        target_position: np.ndarray,
        target_velocity: np.ndarray,
        obstacles: tuple[Obstacle, ...],
        soc: float,
        origin: np.ndarray,
    ) -> np.ndarray:
        """One vehicle's float32 observation (all inputs world ENU, SI, see the module table)."""
        return self.build_many(
            position[None], quaternion[None], velocity[None], body_rates[None], np.asarray(target_position)[None],
            np.asarray(target_velocity)[None], obstacles, np.array([soc]), origin,
        )[0]

    def build_many(
        self,
        position: np.ndarray,
        quaternion: np.ndarray,
        velocity: np.ndarray,
        body_rates: np.ndarray,
        target_position: np.ndarray,
        target_velocity: np.ndarray,
        obstacles: tuple[Obstacle, ...],
        soc: np.ndarray,
        origin: np.ndarray,
    ) -> np.ndarray:
        """(N, size) float32 observations of N vehicles at once: the arguments of :meth:`build` as (N, k) arrays, soc (N,)."""
        count = len(position)
        out = np.empty((count, self.size))
        np.subtract(position, origin, out=out[:, 0:3])
        out[:, 3:7] = quaternion
        out[:, 7:10] = velocity
        out[:, 10:13] = body_rates
        np.subtract(target_position, position, out=out[:, 13:16])
        out[:, 16:19] = target_velocity
        features = out[:, 19 : 19 + 4 * self.nearest_obstacles]
        if obstacles:
            features[:] = [self.nearest(point, obstacles) for point in position]
        else:
            features[:] = self._no_obstacle_features
        out[:, -1] = soc
        low, high = self._clip_bounds
        # The ufuncs themselves: np.clip's Python dispatch costs more than the clipping of 32 values.
        np.maximum(out, low, out=out)
        return np.minimum(out, high, out=out).astype(np.float32)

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

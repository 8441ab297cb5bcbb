"""The observation of one formation agent: its single-UAV vector, its neighbours, its task features.

Composition, not a copy: the first block is exactly the single-UAV layout
(:class:`~formation_gym.envs.observations.ObservationLayout`, 32 values
with the defaults), the target being the agent's own target in the task.
Then S neighbour slots of 8 values, then the task's features (F values).

===========  ======  ========================================================  ======
index        size    quantity                                                  unit
===========  ======  ========================================================  ======
0:D0         D0      own single-UAV observation (D0 = 32 by default)           SI
D0+8s+0:3    3       neighbour s: relative position p_j - p_i, world ENU       m
D0+8s+3:6    3       neighbour s: relative velocity v_j - v_i, world ENU       m/s
D0+8s+6      1       neighbour s: distance ||p_j - p_i||                       m
D0+8s+7      1       neighbour s: present (1) or an empty slot (0)             1
D0+8S:       F       task features (each task's env card lists them)           SI
===========  ======  ========================================================  ======

Neighbour modes (:class:`NeighbourMode`):

* ``range`` (distributed, the thesis's on-board planning): the S = K nearest
  other vehicles within the communication range R, nearest first; empty
  slots read (0, 0, 0, 0, 0, 0, R, 0).
* ``joint`` (cooperative/centralised): every other vehicle, S = N - 1 slots,
  in agent-index order, whatever their distance: with the own block this is
  the full joint state, seen from agent i.

Every component is clipped into the space's bounds. The rows are written in C
(:class:`FormationWriter`), one call per step for all agents.
"""

from __future__ import annotations

import dataclasses
import enum
import functools
from typing import NamedTuple

import numpy as np
from gymnasium import spaces

from formation_gym.envs.observations import (
    POSITION_LIMIT_M,
    VELOCITY_LIMIT_M_S,
    ObservationInputs,
    ObservationLayout,
    float64_inputs,
    obstacle_rows,
)
from formation_gym.envs.native import _env_step
from formation_gym.envs.world.spec import Obstacle
from formation_gym.errors import ConfigError

#: Values per neighbour slot.
SLOT_SIZE = 8


class NeighbourMode(enum.Enum):
    """Which other vehicles an agent observes (see the module docstring)."""

    RANGE = "range"
    JOINT = "joint"


@dataclasses.dataclass(frozen=True)
class Feature:
    """One named block of task features: ``size`` values in [low, high] (unit in the task's card)."""

    name: str
    size: int
    low: float
    high: float


def row_norms(vectors: np.ndarray) -> np.ndarray:
    """Euclidean norms along the last axis: the bits of ``np.linalg.norm(vectors, axis=-1)``, without its
    Python wrapper (it computes this very sum of squares)."""
    return np.sqrt(np.add.reduce(vectors * vectors, axis=-1))


@dataclasses.dataclass(frozen=True)
class FormationLayout:
    """Sizes, bounds and assembly of the formation observation (module table).

    Attributes:
        num_agents: N.
        mode: Neighbour mode.
        neighbours: K, slots in ``range`` mode (``joint`` always has N - 1).
        comm_range_m: R, communication range of ``range`` mode, m.
        features: The task's feature blocks, in order.
        own: The single-UAV layout of the first block.
    """

    num_agents: int
    mode: NeighbourMode = NeighbourMode.RANGE
    neighbours: int = 3
    comm_range_m: float = 10.0
    features: tuple[Feature, ...] = ()
    own: ObservationLayout = ObservationLayout()

    def __post_init__(self) -> None:
        if isinstance(self.neighbours, bool) or not isinstance(self.neighbours, int) or self.neighbours < 1:
            raise ConfigError("neighbours", self.neighbours, "must be an integer >= 1")
        range_ok = isinstance(self.comm_range_m, (int, float)) and np.isfinite(self.comm_range_m) and self.comm_range_m > 0
        if not range_ok or self.comm_range_m > POSITION_LIMIT_M:
            raise ConfigError("comm_range_m", self.comm_range_m, f"must be a number of metres in (0, {POSITION_LIMIT_M}]")

    @property
    def slots(self) -> int:
        """S, the neighbour slots."""
        return self.neighbours if self.mode is NeighbourMode.RANGE else self.num_agents - 1

    @functools.cached_property
    def size(self) -> int:
        return self.own.size + SLOT_SIZE * self.slots + sum(feature.size for feature in self.features)

    @functools.cached_property
    def _bounds(self) -> tuple[np.ndarray, np.ndarray]:
        reach = self.comm_range_m if self.mode is NeighbourMode.RANGE else POSITION_LIMIT_M
        speed = 2.0 * VELOCITY_LIMIT_M_S
        slot_low = [-reach] * 3 + [-speed] * 3 + [0.0, 0.0]
        slot_high = [reach] * 3 + [speed] * 3 + [reach, 1.0]
        own_low, own_high = self.own.bounds()
        low = [own_low, np.tile(slot_low, self.slots)] + [np.full(item.size, item.low) for item in self.features]
        high = [own_high, np.tile(slot_high, self.slots)] + [np.full(item.size, item.high) for item in self.features]
        return np.concatenate(low).astype(np.float32), np.concatenate(high).astype(np.float32)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) float32 bounds of the observation vector."""
        return self._bounds

    def box_space(self) -> spaces.Box:
        low, high = self.bounds()
        return spaces.Box(low, high, dtype=np.float32)

    def writer(self, obstacles: tuple[Obstacle, ...]) -> FormationWriter:
        """The writer of this layout's observations in a world with ``obstacles``."""
        return FormationWriter(self, obstacles)


class FormationWriter:
    """Builds the formation observations of a layout in one world (its obstacles fixed), in C
    (``envs/native/fg_env_observations.c``): for each agent its single-UAV block, its neighbour slots from the
    centre distances (module table), the task features, clipped into the bounds; and, measured on the way, each
    agent's nearest-neighbour distance and its distance to its target (in the bits of ``np.linalg.norm(axis=-1)``).

    Args:
        layout: The layout.
        obstacles: The world's obstacles.
    """

    def __init__(self, layout: FormationLayout, obstacles: tuple[Obstacle, ...]) -> None:
        self.layout = layout
        self.obstacles = tuple(obstacles)
        own = layout.own
        low, high = layout.bounds()
        self._feature_count = sum(feature.size for feature in layout.features)
        self._native = _env_step.FormationWriter(
            own.nearest_obstacles, own.obstacle_radius_m, obstacle_rows(self.obstacles), len(self.obstacles),
            layout.num_agents, layout.slots, layout.mode is NeighbourMode.JOINT, float(layout.comm_range_m),
            self._feature_count, low.astype(np.float64), high.astype(np.float64),
        )

    def build(self, inputs: ObservationInputs, features: np.ndarray) -> FormationObservations:
        """The observations from ``inputs`` and the task ``features`` (N, F), and the distances measured on the way."""
        count = self.layout.num_agents
        out = np.empty((count, self.layout.size), dtype=np.float32)
        distances = np.empty((2, count))
        features = features if self._feature_count else None
        try:
            self._native.write(out, *inputs, features, distances)
        except TypeError:  # an input in another dtype or layout: convert it and retry
            if features is not None:
                features = np.ascontiguousarray(features, dtype=np.float64)
            self._native.write(out, *float64_inputs(inputs), features, distances)
        nearest, tracking = distances.tolist()
        return FormationObservations(out, nearest, tracking)


class FormationObservations(NamedTuple):
    """What :meth:`FormationWriter.build` returns.

    Attributes:
        matrix: (N, size) float32 observations, agent by agent.
        nearest_neighbour_m: Each agent's distance to its nearest neighbour (centre to centre), m.
        tracking_error_m: Each agent's distance to its target, m.
    """

    matrix: np.ndarray
    nearest_neighbour_m: list[float]
    tracking_error_m: list[float]

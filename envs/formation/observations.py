"""The observation of one formation agent: its single-UAV vector, its neighbours, its task features.

Composition, not a copy: the first block is exactly the single-UAV layout
(:class:`~formation_gym.envs.single.observations.ObservationLayout`, 32 values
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

Every component is clipped into the space's bounds.
"""

from __future__ import annotations

import dataclasses
import enum
import functools

import numpy as np
from gymnasium import spaces

from formation_gym.envs.single.observations import (
    POSITION_LIMIT_M,
    VELOCITY_LIMIT_M_S,
    ObservationInputs,
    ObservationLayout,
    ObservationWriter,
)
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


def pairwise_distances(position: np.ndarray) -> np.ndarray:
    """(N, N) distances between the vehicle centres at ``position`` (N, 3) m; 0 on the diagonal."""
    gaps = position[None, :, :] - position[:, None, :]
    return np.sqrt(np.einsum("ijk,ijk->ij", gaps, gaps))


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

    @property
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

    def box_space(self) -> spaces.Box:
        low, high = self._bounds
        return spaces.Box(low, high, dtype=np.float32)

    @functools.cached_property
    def _others(self) -> np.ndarray:
        """(N, N - 1): for each agent the other agents' indices, in index order."""
        count = self.num_agents
        return np.array([[j for j in range(count) if j != i] for i in range(count)], dtype=int).reshape(count, count - 1)

    def neighbour_features(self, position: np.ndarray, velocity: np.ndarray, distances: np.ndarray) -> np.ndarray:
        """(N, 8 S) neighbour slots from positions (N, 3) m, velocities (N, 3) m/s, world ENU, and their distance matrix."""
        slots = np.empty((len(position), SLOT_SIZE * self.slots))
        self._fill_neighbours(slots, position, velocity, distances)
        return slots

    def _fill_neighbours(self, out: np.ndarray, position: np.ndarray, velocity: np.ndarray, distances: np.ndarray) -> None:
        """Write the (N, 8 S) neighbour slots into ``out``."""
        count = len(position)
        rows = self._rows
        if self.mode is NeighbourMode.JOINT:
            chosen = self._others
            gap = distances[rows, chosen]
        else:
            masked = np.where(distances <= self.comm_range_m, distances, np.inf)
            masked.ravel()[:: count + 1] = np.inf  # the diagonal (np.fill_diagonal's checks cost more)
            chosen = masked.argsort(axis=1, kind="stable")[:, : min(self.slots, count - 1)]
            gap = masked[rows, chosen]
        slots = out.reshape(count, self.slots, SLOT_SIZE)
        slots[:] = self._empty_slot
        block = slots[:, : chosen.shape[1]]
        np.subtract(position[chosen], position[:, None, :], out=block[..., 0:3])
        np.subtract(velocity[chosen], velocity[:, None, :], out=block[..., 3:6])
        block[..., 6] = gap
        block[..., 7] = 1.0
        if self.mode is NeighbourMode.RANGE and not np.isfinite(gap).all():
            block[~np.isfinite(gap)] = self._empty_slot

    @functools.cached_property
    def _rows(self) -> np.ndarray:
        return np.arange(self.num_agents)[:, None]

    @functools.cached_property
    def _empty_slot(self) -> np.ndarray:
        """An unused neighbour slot: no offset, no velocity, the range as distance, not present."""
        return np.array([0.0] * 6 + [self.comm_range_m, 0.0])

    def build(self, own: ObservationWriter, inputs: ObservationInputs, distances: np.ndarray, features: np.ndarray) -> np.ndarray:
        """(N, size) float32 observations: the own blocks written by ``own`` (a writer of :attr:`own`'s layout)
        from ``inputs``, the neighbour slots from the states and their (N, N) ``distances``, and the task
        ``features`` (N, F); written into one array and clipped once."""
        packed_states = inputs.packed_states
        matrix = np.empty((len(packed_states), self.size))
        own_size, slots = self.own.size, SLOT_SIZE * self.slots
        own.fill(matrix[:, :own_size], inputs)
        self._fill_neighbours(matrix[:, own_size : own_size + slots], packed_states[:, 0:3], packed_states[:, 3:6], distances)
        matrix[:, own_size + slots :] = features
        low, high = self._bounds
        return clip_to_float32(matrix, low, high)


def clip_to_float32(values: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """``values`` (float64, clipped in place into [low, high]) as float32."""
    # The ufuncs themselves: np.clip's Python dispatch costs more than clipping a few dozen values.
    np.maximum(values, low, out=values)
    return np.minimum(values, high, out=values).astype(np.float32)

"""Neighbour features: range filtering, nearest-first order, padding, the joint mode and the bounds."""

from __future__ import annotations

import numpy as np
import pytest

from formation_gym.envs.formation.observations import (
    SLOT_SIZE,
    Feature,
    FormationLayout,
    NeighbourMode,
    pairwise_distances,
    row_norms,
)
from formation_gym.envs.single.observations import ObservationInputs
from formation_gym.errors import ConfigError

POSITIONS = np.array([[0.0, 0.0, 2.0], [0.0, 2.0, 2.0], [1.0, 0.0, 2.0], [5.0, 0.0, 2.0]])
VELOCITIES = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]])


def _slots(layout: FormationLayout) -> np.ndarray:
    features = layout.neighbour_features(POSITIONS, VELOCITIES, pairwise_distances(POSITIONS))
    return features.reshape(len(POSITIONS), layout.slots, SLOT_SIZE)


def test_range_mode_keeps_the_nearest_within_range_and_pads():
    slots = _slots(FormationLayout(4, NeighbourMode.RANGE, neighbours=3, comm_range_m=3.0))
    np.testing.assert_allclose(slots[0, 0], [1, 0, 0, -1, 1, 0, 1, 1])  # agent 2, 1 m east
    np.testing.assert_allclose(slots[0, 1], [0, 2, 0, -1, 0, 0, 2, 1])  # agent 1, 2 m north
    np.testing.assert_allclose(slots[0, 2], [0, 0, 0, 0, 0, 0, 3, 0])  # agent 3 is 5 m away: empty slot
    np.testing.assert_allclose(slots[3, :, 7], [0, 0, 0])  # nobody within 3 m of agent 3


def test_joint_mode_sees_every_other_agent_in_index_order():
    layout = FormationLayout(4, NeighbourMode.JOINT, comm_range_m=3.0)
    slots = _slots(layout)
    assert layout.slots == 3
    np.testing.assert_allclose(slots[0, :, 0:3], POSITIONS[[1, 2, 3]] - POSITIONS[0])
    np.testing.assert_allclose(slots[0, :, 6:8], [[2, 1], [1, 1], [5, 1]])
    np.testing.assert_allclose(slots[2, :, 3:6], VELOCITIES[[0, 1, 3]] - VELOCITIES[2])


def test_more_slots_than_neighbours_are_padded():
    layout = FormationLayout(2, NeighbourMode.RANGE, neighbours=4, comm_range_m=10.0)
    two = POSITIONS[:2]
    slots = layout.neighbour_features(two, VELOCITIES[:2], pairwise_distances(two)).reshape(2, 4, SLOT_SIZE)
    assert slots[:, 0, 7].tolist() == [1.0, 1.0]
    np.testing.assert_allclose(slots[:, 1:, 6], 10.0)
    np.testing.assert_allclose(slots[:, 1:, 7], 0.0)


def test_built_observations_lie_in_the_space_and_clip():
    layout = FormationLayout(4, NeighbourMode.RANGE, neighbours=2, comm_range_m=3.0, features=(Feature("f", 2, 0.0, 1.0),))
    packed = np.zeros((4, 24))
    packed[:, 0:3], packed[:, 3:6], packed[:, 9] = POSITIONS, VELOCITIES, 1.0  # level attitude
    packed[0, 10] = 80.0  # a body rate beyond the bounds: clipped to 50 rad/s
    features = np.array([[0.5, 7.0]] * 4)  # 7 is out of bounds: clipped to 1
    inputs = ObservationInputs(packed, POSITIONS, np.zeros((4, 3)), np.ones(4), np.zeros(3))
    own = layout.own.writer(())
    matrix = layout.build(own, inputs, pairwise_distances(POSITIONS), features)
    assert matrix.shape == (4, layout.size) == (4, layout.own.size + 2 * SLOT_SIZE + 2)
    assert matrix.dtype == np.float32
    assert all(layout.box_space().contains(row) for row in matrix)
    np.testing.assert_allclose(matrix[:, -2:], [[0.5, 1.0]] * 4)
    # The own block is the single-UAV observation, the neighbour slots those of neighbour_features.
    np.testing.assert_array_equal(matrix[:, : layout.own.size], own.build(inputs))
    assert matrix[0, 10] == 50.0
    slots = layout.neighbour_features(POSITIONS, VELOCITIES, pairwise_distances(POSITIONS)).astype(np.float32)
    np.testing.assert_array_equal(matrix[:, layout.own.size : layout.own.size + 2 * SLOT_SIZE], slots)


def test_distances_are_symmetric_with_a_zero_diagonal():
    distances = pairwise_distances(POSITIONS)
    np.testing.assert_allclose(distances, distances.T)
    np.testing.assert_allclose(np.diag(distances), 0.0)
    assert distances[0, 3] == pytest.approx(5.0)


@pytest.mark.parametrize(("field", "kwargs"), [("neighbours", {"neighbours": 0}), ("comm_range_m", {"comm_range_m": -1.0}),
                                               ("comm_range_m", {"comm_range_m": float("nan")})])
def test_bad_layout_arguments_name_the_field(field, kwargs):
    with pytest.raises(ConfigError) as error:
        FormationLayout(3, **kwargs)
    assert error.value.field == field


@pytest.mark.parametrize("shape", [(2, 3), (16, 3), (4, 5, 2)])
def test_row_norms_are_the_bits_of_numpys_norm(shape):
    vectors = np.random.default_rng(3).normal(scale=40.0, size=shape)
    np.testing.assert_array_equal(row_norms(vectors), np.linalg.norm(vectors, axis=-1))

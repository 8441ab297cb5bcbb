"""Formation observations: range filtering, nearest-first order, padding, the joint mode, the own block,
the task features, the bounds and the nearest-neighbour distances."""

from __future__ import annotations

import numpy as np
import pytest

from formation_gym.envs.formation.observations import SLOT_SIZE, Feature, FormationLayout, NeighbourMode, row_norms
from formation_gym.envs.observations import ObservationInputs
from formation_gym.envs.world.spec import BoxObstacle
from formation_gym.errors import ConfigError

POSITIONS = np.array([[0.0, 0.0, 2.0], [0.0, 2.0, 2.0], [1.0, 0.0, 2.0], [5.0, 0.0, 2.0]])
VELOCITIES = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]])


def inputs_for(positions, velocities, soc=None):
    count = len(positions)
    packed = np.zeros((count, 24))
    packed[:, 0:3], packed[:, 3:6], packed[:, 9] = positions, velocities, 1.0  # level attitude
    return ObservationInputs(packed, positions, np.zeros((count, 3)), np.ones(count) if soc is None else soc, np.zeros(3))


def build(layout: FormationLayout, positions=POSITIONS, velocities=VELOCITIES, features=None, obstacles=()):
    features = np.zeros((len(positions), 0)) if features is None else features
    return layout.writer(obstacles).build(inputs_for(positions, velocities), features)


def _slots(layout: FormationLayout) -> np.ndarray:
    matrix = build(layout).matrix
    own = layout.own.size
    return matrix[:, own : own + SLOT_SIZE * layout.slots].reshape(len(POSITIONS), layout.slots, SLOT_SIZE)


def reference_slots(layout: FormationLayout, positions: np.ndarray, velocities: np.ndarray) -> np.ndarray:
    """The neighbour slots as the module table defines them, written out with NumPy."""
    count = len(positions)
    distances = np.linalg.norm(positions[None, :, :] - positions[:, None, :], axis=-1)
    slots = np.tile([0.0] * 6 + [layout.comm_range_m, 0.0], (count, layout.slots, 1))
    for i in range(count):
        others = [j for j in range(count) if j != i]
        if layout.mode is NeighbourMode.RANGE:
            others = sorted((j for j in others if distances[i, j] <= layout.comm_range_m), key=lambda j: (distances[i, j], j))
        for slot, j in enumerate(others[: layout.slots]):
            slots[i, slot] = [*(positions[j] - positions[i]), *(velocities[j] - velocities[i]), distances[i, j], 1.0]
    return slots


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
    matrix = build(layout, POSITIONS[:2], VELOCITIES[:2]).matrix
    slots = matrix[:, layout.own.size : layout.own.size + 4 * SLOT_SIZE].reshape(2, 4, SLOT_SIZE)
    assert slots[:, 0, 7].tolist() == [1.0, 1.0]
    np.testing.assert_allclose(slots[:, 1:, 6], 10.0)
    np.testing.assert_allclose(slots[:, 1:, 7], 0.0)


@pytest.mark.parametrize(("mode", "count"), [(NeighbourMode.RANGE, 9), (NeighbourMode.JOINT, 5), (NeighbourMode.RANGE, 16)])
def test_random_fleets_match_the_reference_slots_and_nearest_distances(mode, count):
    rng = np.random.default_rng(count)
    positions, velocities = rng.uniform(-6, 6, (count, 3)), rng.normal(size=(count, 3))
    positions[1] = positions[0] + [1.0, 0.0, 0.0]  # a tie: agents 0 and 2 equally far from 1 in range mode
    positions[2] = positions[1] + [1.0, 0.0, 0.0]
    layout = FormationLayout(count, mode, neighbours=3, comm_range_m=5.0)
    matrix, nearest, tracking = build(layout, positions, velocities)
    own = layout.own.size
    slots = matrix[:, own : own + SLOT_SIZE * layout.slots].reshape(count, layout.slots, SLOT_SIZE)
    expected = np.clip(reference_slots(layout, positions, velocities), *(bound[own : own + SLOT_SIZE * layout.slots].reshape(layout.slots, SLOT_SIZE) for bound in layout.bounds()))
    np.testing.assert_array_equal(slots, expected.astype(np.float32))
    distances = np.linalg.norm(positions[None, :, :] - positions[:, None, :], axis=-1) + np.diag(np.full(count, np.inf))
    np.testing.assert_array_equal(nearest, distances.min(axis=1))
    np.testing.assert_array_equal(tracking, np.zeros(count))  # inputs_for targets the positions themselves


def test_built_observations_lie_in_the_space_and_clip():
    layout = FormationLayout(4, NeighbourMode.RANGE, neighbours=2, comm_range_m=3.0, features=(Feature("f", 2, 0.0, 1.0),))
    inputs = inputs_for(POSITIONS, VELOCITIES)._replace(target_position=np.zeros(3))  # one target for all
    inputs.packed_states[0, 10] = 80.0  # a body rate beyond the bounds: clipped to 50 rad/s
    features = np.array([[0.5, 7.0]] * 4)  # 7 is out of bounds: clipped to 1
    obstacles = (BoxObstacle((2.0, -1.0, 0.0), (3.0, 1.0, 4.0)),)
    matrix, nearest, tracking = layout.writer(obstacles).build(inputs, features)
    assert matrix.shape == (4, layout.size) == (4, layout.own.size + 2 * SLOT_SIZE + 2)
    assert matrix.dtype == np.float32
    assert all(layout.box_space().contains(row) for row in matrix)
    np.testing.assert_allclose(matrix[:, -2:], [[0.5, 1.0]] * 4)
    # The own block is the single-UAV observation (obstacle features included).
    np.testing.assert_array_equal(matrix[:, : layout.own.size], layout.own.writer(obstacles).build(inputs))
    assert matrix[0, 10] == 50.0
    assert nearest == pytest.approx([1.0, 2.0, 1.0, 4.0])
    np.testing.assert_array_equal(tracking, np.linalg.norm(POSITIONS, axis=-1))


def test_features_in_another_dtype_are_converted():
    layout = FormationLayout(4, features=(Feature("f", 1, 0.0, 1.0),))
    exact = build(layout, features=np.full((4, 1), 0.5)).matrix
    other = build(layout, features=np.full((4, 1), 0.5, dtype=np.float32)).matrix
    np.testing.assert_array_equal(other, exact)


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

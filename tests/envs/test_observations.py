"""The observation writer: the documented layout, clipping, and the nearest-obstacle features."""

import math

import numpy as np
import pytest

from formation_gym.envs.observations import ObservationInputs, ObservationLayout
from formation_gym.envs.world.spec import BoxObstacle, CylinderObstacle, SphereObstacle

LAYOUT = ObservationLayout()


def state_rows(positions, velocities=None, quaternions=None, rates=None):
    count = len(positions)
    packed = np.zeros((count, 24))
    packed[:, 0:3] = positions
    packed[:, 3:6] = velocities if velocities is not None else np.zeros((count, 3))
    packed[:, 6:10] = quaternions if quaternions is not None else [0.0, 0.0, 0.0, 1.0]
    packed[:, 10:13] = rates if rates is not None else np.zeros((count, 3))
    return packed


def inputs_for(packed, target=(0.0, 0.0, 2.0), target_velocity=(0.0, 0.0, 0.0), soc=None, origin=(0.0, 0.0, 0.0)):
    count = len(packed)
    return ObservationInputs(
        packed, np.array(target, dtype=float), np.array(target_velocity, dtype=float),
        np.full(count, 0.75) if soc is None else soc, np.array(origin, dtype=float),
    )


def test_the_layout_of_the_module_table():
    packed = state_rows([[1.0, 2.0, 3.0]], [[0.1, 0.2, 0.3]], [[0.0, 0.0, 0.6, 0.8]], [[0.4, 0.5, 0.6]])
    vector = LAYOUT.writer(()).build(inputs_for(packed, target=(4.0, 4.0, 4.0), target_velocity=(1.0, 0.0, 0.0), origin=(1.0, 0.0, 0.0)))[0]
    assert vector.dtype == np.float32 and vector.shape == (LAYOUT.size,) == (32,)
    parts = LAYOUT.split(vector)
    np.testing.assert_allclose(parts["position"], [0.0, 2.0, 3.0])
    np.testing.assert_allclose(parts["attitude"], [0.0, 0.0, 0.6, 0.8], rtol=1e-7)
    np.testing.assert_allclose(parts["velocity"], [0.1, 0.2, 0.3], rtol=1e-7)
    np.testing.assert_allclose(parts["body_rates"], [0.4, 0.5, 0.6], rtol=1e-7)
    np.testing.assert_allclose(parts["target_offset"], [3.0, 2.0, 1.0])
    np.testing.assert_allclose(parts["target_velocity"], [1.0, 0.0, 0.0])
    np.testing.assert_allclose(parts["obstacles"], [0.0, 0.0, 0.0, 5.0] * 3)
    assert parts["soc"][0] == pytest.approx(0.75)


def test_rows_are_clipped_into_the_space_per_vehicle():
    packed = state_rows([[0.0, 0.0, 1.0], [2000.0, 0.0, 1.0]], rates=[[80.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    inputs = inputs_for(packed, target=[[0.0, 0.0, 2.0], [1.0, 1.0, 1.0]], soc=np.array([0.5, 0.25]))
    clipped = LAYOUT.writer(()).build(inputs)
    assert LAYOUT.box_space().contains(clipped[0]) and LAYOUT.box_space().contains(clipped[1])
    assert clipped[0, 10] == 50.0 and clipped[1, 0] == 1000.0
    assert clipped[1, 13:16].tolist() == [-1000.0, 1.0, 0.0]  # each vehicle its own target
    assert clipped[:, -1].tolist() == [0.5, 0.25]


def test_clipping_is_np_clip_with_nan_passing_through_then_float32():
    rng = np.random.default_rng(3)
    count = 64
    packed = state_rows(rng.normal(0.0, 800.0, (count, 3)), velocities=rng.normal(0.0, 30.0, (count, 3)),
                        rates=rng.normal(0.0, 60.0, (count, 3)))
    packed[0, 3:6] = [math.nan, -math.inf, math.inf]
    packed[1, 0:3] = [-0.0, 1000.0, -1000.0]  # a signed zero and both bounds exactly
    low, high = LAYOUT.bounds()
    built = LAYOUT.writer(()).build(inputs_for(packed))
    unclipped = np.concatenate([packed[:, 0:3], packed[:, 6:10], packed[:, 3:6], packed[:, 10:13]], axis=1)
    expected = np.clip(unclipped, low[:13].astype(np.float64), high[:13].astype(np.float64)).astype(np.float32)
    np.testing.assert_array_equal(built[:, :13].view(np.int32), expected.view(np.int32))  # NaN and -0.0 alike
    assert math.isnan(built[0, 7]) and built[0, 8] == low[8] and built[0, 9] == high[9]


def reference_features(position, obstacles, radius=5.0, count=3):
    """The obstacle features from the geometry, written out independently of the C writer."""
    found = []
    for obstacle in obstacles:
        if isinstance(obstacle, BoxObstacle):
            closest = np.clip(position, obstacle.lower, obstacle.upper)
        elif isinstance(obstacle, CylinderObstacle):
            radial = position[:2] - np.array(obstacle.center)
            scale = min(1.0, obstacle.radius / max(np.linalg.norm(radial), 1e-300))
            closest = np.array([*(np.array(obstacle.center) + radial * scale), np.clip(position[2], obstacle.z_min, obstacle.z_max)])
        else:
            offset = position - np.array(obstacle.center)
            scale = min(1.0, obstacle.radius / max(np.linalg.norm(offset), 1e-300))
            closest = np.array(obstacle.center) + offset * scale
        offset = closest - position
        if np.linalg.norm(offset) <= radius:
            found.append((float(np.linalg.norm(offset)), tuple(offset)))
    features = [0.0, 0.0, 0.0, radius] * count
    for slot, (distance, offset) in enumerate(sorted(found)[:count]):
        features[4 * slot : 4 * slot + 4] = [*offset, distance]
    return np.array(features)


def test_nearest_obstacles_within_the_radius_nearest_first():
    obstacles = (
        BoxObstacle((2.0, -1.0, 0.0), (3.0, 1.0, 4.0)),        # 2 m ahead
        CylinderObstacle((0.0, 4.0), 0.5, 0.0, 1.0),           # 3.5 m aside, below: slanted
        SphereObstacle((-1.0, 0.0, 2.0), 0.5),                 # 0.5 m behind
        BoxObstacle((20.0, 20.0, 0.0), (21.0, 21.0, 1.0)),     # out of range
        SphereObstacle((0.0, -3.0, 2.0), 1.0),                 # 2 m to the right
    )
    writer = LAYOUT.writer(obstacles)
    position = np.array([0.0, 0.0, 2.0])
    features = writer.build(inputs_for(state_rows([position])))[0][19:31]
    np.testing.assert_allclose(features, reference_features(position, obstacles), atol=1e-6)
    assert features[3::4].tolist() == pytest.approx([0.5, 2.0, 2.0])  # the cylinder (3.64 m) is the 4th: left out
    assert features[0:3].tolist() == pytest.approx([-0.5, 0.0, 0.0])


def test_inside_an_obstacle_reads_zero_distance_and_every_draw_matches_the_geometry():
    rng = np.random.default_rng(4)
    obstacles = tuple(
        BoxObstacle(tuple(low), tuple(low + rng.uniform(0.2, 2.0, 3))) for low in rng.uniform(-4, 4, (4, 3))
    ) + (CylinderObstacle((1.0, 1.0), 0.7, -1.0, 3.0), SphereObstacle((-2.0, 1.0, 0.0), 1.2))
    writer = LAYOUT.writer(obstacles)
    positions = rng.uniform(-5, 5, (50, 3))
    positions[0] = [1.0, 1.0, 0.0]  # inside the cylinder
    built = writer.build(inputs_for(state_rows(positions), soc=np.ones(50)))
    assert built[0, 19:23].tolist() == [0.0, 0.0, 0.0, 0.0]
    for row, position in zip(built, positions):
        np.testing.assert_allclose(row[19:31], reference_features(position, obstacles), atol=1e-5)
    assert not math.isnan(float(built.sum()))


def test_inputs_in_other_dtypes_are_converted():
    packed = state_rows([[0.5, 0.0, 1.0]])
    writer = LAYOUT.writer(())
    exact = writer.build(inputs_for(packed))
    other = ObservationInputs(packed, np.array([0, 0, 2], dtype=np.int64), [0.0, 0.0, 0.0], np.array([0.75], dtype=np.float32), (0, 0, 0))
    np.testing.assert_array_equal(writer.build(other), exact)

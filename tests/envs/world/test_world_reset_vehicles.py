"""Per-vehicle resets (FlightStack.reset_vehicles: World.reset_vehicles, NoisyEstimator.reset_vehicles and the
firmware's and meter's own) and worlds whose vehicles pass through each other: a vehicle flies as it would alone,
bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from formation_gym.envs.flight import FlightStack, FlightStackConfig
from formation_gym.envs.sensors import SensorSuite
from formation_gym.envs.world import Backend, CollisionKind, World
from formation_gym.errors import ConfigError
from formation_gym.firmware import ArmRequest, Mode

#: Three vehicles hovering far apart (no contact, no downwash in the default world).
FAR = np.array([[0.0, 0.0, 2.0], [30.0, 0.0, 2.0], [60.0, 0.0, 2.0]])
#: Where vehicle 1 is reset to, hovering with heading 0.3 rad, and where it then flies to.
RESET_AT, RESET_YAW, CLIMB_TO = np.array([31.0, 1.0, 1.0]), 0.3, np.array([32.0, 1.5, 1.5])
SEED = 12345


def _stack(count: int, backend: Backend, *, noise: bool = True, vehicle_contacts: bool = True) -> FlightStack:
    return FlightStack(FlightStackConfig(num_vehicles=count, backend=backend, sensors=SensorSuite() if noise else None,
                                         vehicle_contacts=vehicle_contacts))


def _hold(stack: FlightStack, targets: np.ndarray, vehicles=slice(None)) -> None:
    stack.controller.command(Mode.POSITION_HOLD, vehicles=vehicles, arm=ArmRequest.ARM, position=targets, yaw=0.2)


def _fly(stack: FlightStack, ticks: int) -> np.ndarray:
    """``ticks`` ticks in agent steps of 25 (commands refreshed before each); the traced (ticks, N, 24) rows."""
    rows = []
    for _ in range(ticks // 25):
        stack.controller.mark_fresh()
        stack.run(25)
        rows.append(stack.trace.rows[:25].copy())
    return np.concatenate(rows)


@pytest.mark.parametrize("backend", [Backend.PYBULLET, Backend.ANALYTIC])
def test_a_vehicle_reset_alone_flies_as_a_fresh_one_vehicle_world_and_the_others_fly_on(backend):
    # Arrange: three vehicles fly 0.4 s; a twin world flies the same without the reset
    fleet, twin = _stack(3, backend), _stack(3, backend)
    for stack in (fleet, twin):
        stack.reset(FAR, np.zeros(3), np.random.default_rng(1))
        _hold(stack, FAR + [0.5, -0.5, 0.5])
    _fly(fleet, 100), _fly(twin, 100)
    # Act: vehicle 1 starts over elsewhere (world, estimator seeded from the generator, firmware at power-on)
    states = fleet.reset_vehicles([1], RESET_AT[None], np.array([RESET_YAW]), [np.random.default_rng(SEED)])
    _hold(fleet, CLIMB_TO[None], vehicles=[1])
    alone = _stack(1, backend)
    alone.reset(RESET_AT[None], np.array([RESET_YAW]), np.random.default_rng(SEED))
    _hold(alone, CLIMB_TO[None])
    np.testing.assert_array_equal(states.packed[1], alone.states.packed[0])
    assert fleet.meter.energy_j[1] == 0.0 and fleet.meter.energy_j[0] > 0.0
    flown, reference, untouched = _fly(fleet, 400), _fly(alone, 400), _fly(twin, 400)
    # Assert: bit for bit, and the vehicle flew on the noisy estimate (GPS errors of metres) without falling
    np.testing.assert_array_equal(flown[:, 1], reference[:, 0])
    np.testing.assert_array_equal(flown[:, [0, 2]], untouched[:, [0, 2]])
    assert flown[:, 1, 2].min() > 0.3 and np.abs(np.diff(flown[:, 1, 0:3], axis=0)).sum() > 0.5
    for stack in (fleet, twin, alone):
        stack.close()


@pytest.mark.parametrize("backend", [Backend.PYBULLET, Backend.ANALYTIC])
def test_with_vehicle_contacts_off_overlapping_vehicles_fly_as_if_alone(backend):
    # Arrange: three vehicles on the same spot on the ground, each taking off at its own velocity
    start = np.array([[1.0, 2.0, 0.0]])
    velocities = np.array([[0.3, -0.2, 1.0], [-0.5, 0.0, 0.6], [0.0, 0.4, 0.8]])
    crowd = _stack(3, backend, noise=False, vehicle_contacts=False)
    crowd.reset(np.repeat(start, 3, axis=0), np.array([0.0, 1.0, 2.0]), np.random.default_rng(0))
    crowd.controller.command(Mode.VELOCITY, arm=ArmRequest.ARM, velocity=velocities, yaw=0.2)
    alone = _stack(1, backend, noise=False)
    alone.reset(start, np.zeros(1), np.random.default_rng(0))
    alone.controller.command(Mode.VELOCITY, arm=ArmRequest.ARM, velocity=velocities[:1], yaw=0.2)
    # Act
    seen = []
    rows = []
    for _ in range(12):
        crowd.controller.mark_fresh()
        crowd.run(25)
        rows.append(crowd.trace.rows[:25, 0].copy())
        seen += crowd.trace.collisions
    reference = _fly(alone, 300)[:, 0]
    # Assert: vehicle 0 flies bit for bit as alone; only ground contacts were seen; all took off their own ways
    np.testing.assert_array_equal(np.concatenate(rows), reference)
    assert seen and {event.kind for event in seen} == {CollisionKind.GROUND}
    assert np.all(crowd.states.position[:, 2] > 0.2)
    assert np.all(np.einsum("ij,ij->i", crowd.states.position - start, velocities) > 0.2)
    crowd.close(), alone.close()


@pytest.mark.parametrize("backend", [Backend.PYBULLET, Backend.ANALYTIC])
def test_overlapping_vehicles_report_each_other_only_with_vehicle_contacts_on(backend):
    for contacts in (True, False):
        with World(num_vehicles=2, backend=backend, vehicle_contacts=contacts) as world:
            world.reset(np.array([[0.0, 0.0, 2.0], [0.1, 0.0, 2.0]]), hover=True)
            world.step(np.full((2, 4), world.vehicle.hover_rotor_speed), ticks=3)
            kinds = {event.kind for event in world.collisions}
            assert (CollisionKind.VEHICLE in kinds) is contacts


def test_reset_vehicles_refuses_bad_indices_and_poses():
    with World(num_vehicles=2) as world:
        world.reset()
        before = world.states.packed.copy()
        with pytest.raises(ConfigError, match="indices"):
            world.reset_vehicles([2], np.zeros((1, 3)))
        with pytest.raises(ConfigError, match="indices"):
            world.reset_vehicles([0, 0], np.zeros((2, 3)))
        with pytest.raises(ConfigError, match="positions"):
            world.reset_vehicles([0], np.zeros((2, 3)))
        with pytest.raises(ConfigError, match="yaws"):
            world.reset_vehicles([0], np.zeros((1, 3)), np.array([np.nan]))
        np.testing.assert_array_equal(world.states.packed, before)


def test_vehicles_reset_together_draw_their_estimator_seeds_block_by_block():
    # Arrange: vehicles 0 and 2 start over in one call, each block of one seeded from its own generator
    together, apart = _stack(3, Backend.ANALYTIC), _stack(3, Backend.ANALYTIC)
    for stack in (together, apart):
        stack.reset(FAR, np.zeros(3), np.random.default_rng(1))
    starts = FAR[[0, 2]] + [0.5, 0.0, 0.0]
    # Act
    together.reset_vehicles([0, 2], starts, np.array([0.1, 0.2]), [np.random.default_rng(3), np.random.default_rng(4)])
    apart.reset_vehicles([0], starts[:1], np.array([0.1]), [np.random.default_rng(3)])
    apart.reset_vehicles([2], starts[1:], np.array([0.2]), [np.random.default_rng(4)])
    _hold(together, FAR + 0.3), _hold(apart, FAR + 0.3)
    # Assert: the same flight, noise included, bit for bit; a share of generators that does not divide is refused
    np.testing.assert_array_equal(_fly(together, 50), _fly(apart, 50))
    with pytest.raises(ConfigError, match="rngs"):
        together.reset_vehicles([0, 2], starts, np.zeros(2), [np.random.default_rng(3)] * 3)

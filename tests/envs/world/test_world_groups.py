"""Vehicle groups (World's group_size): in one world, each group of vehicles flies bit for bit as a world of that
group alone (contacts, downwash, separations), while the groups overlap in space; the group checks; on pybullet,
groups of one spread over several clients."""

from __future__ import annotations

import numpy as np
import pytest

from formation_gym.envs.flight import FlightStack, FlightStackConfig
from formation_gym.envs.world import Backend, CollisionKind, World, WorldSpec
from formation_gym.envs.world import world as world_module
from formation_gym.envs.world.pybullet_backend import PybulletBackend
from formation_gym.errors import ConfigError, EnvClosedError
from formation_gym.firmware import ArmRequest, Mode

#: Three vehicles of a group: two at 2 m flying at each other (m/s), one above the first (in its wake).
STARTS = np.array([[0.0, 0.0, 2.0], [2.0, 0.0, 2.0], [0.1, 0.1, 2.8]])
VELOCITIES = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.3, 0.1, 0.0]])
#: Each group's offset: the groups overlap (a vehicle of one is within a vehicle's reach of the other's).
OFFSETS = (np.zeros(3), np.array([0.05, -0.05, 0.03]))
SPEC = WorldSpec(effects=frozenset(WorldSpec().effects | {"downwash"}))


def _stack(count: int, group_size: int | None = None) -> FlightStack:
    config = FlightStackConfig(num_vehicles=count, world=SPEC, backend=Backend.ANALYTIC, group_size=group_size)
    return FlightStack(config)


def _fly(stack: FlightStack, starts: np.ndarray, steps: int) -> list[tuple]:
    """Reset at ``starts``, fly :data:`VELOCITIES` (each group's) for ``steps`` agent steps of 10 ticks: per step
    the traced rows, the contacts (vehicle, kind, other, impact speed) and the step's least separation."""
    stack.reset(starts, np.zeros(len(starts)), np.random.default_rng(0))
    velocities = np.tile(VELOCITIES, (len(starts) // 3, 1))
    stack.controller.command(Mode.VELOCITY, arm=ArmRequest.ARM, velocity=velocities, yaw=0.0)
    flown = [(stack.states.packed.copy(), [], stack.world.min_separation_m)]
    for _ in range(steps):
        stack.controller.mark_fresh()
        events = stack.run(10)
        contacts = [(event.vehicle, event.kind, event.other_index, event.impact_speed) for event in events]
        flown.append((stack.trace.rows[:10].copy(), contacts, stack.run_min_separation_m))
    return flown


def _local(contacts: list[tuple], first: int, count: int) -> list[tuple]:
    """The contacts of vehicles first .. first + count - 1, numbered within their group."""
    return [
        (vehicle - first, kind, other - first if kind is CollisionKind.VEHICLE else other, speed)
        for vehicle, kind, other, speed in contacts if first <= vehicle < first + count
    ]


def test_each_group_flies_as_its_own_world_bit_for_bit():
    # Arrange: two groups of three in one world, and each group's world alone
    starts = [STARTS + offset for offset in OFFSETS]
    grouped = _fly(_stack(6, group_size=3), np.concatenate(starts), 40)
    alone = [_fly(_stack(3), start, 40) for start in starts]
    ungrouped = _fly(_stack(6), np.concatenate(starts), 40)
    # Assert: rows, contacts and separations per group; the groups did meet each other's vehicles
    for group, flight in enumerate(alone):
        first = 3 * group
        for (rows, contacts, separation), (own_rows, own_contacts, own_separation) in zip(grouped, flight):
            np.testing.assert_array_equal(rows[..., first : first + 3, :], own_rows)
            assert _local(contacts, first, 3) == own_contacts
            assert separation.shape == (2,) and separation[group] == own_separation
    kinds = [contact[1] for _, contacts, _ in alone[0] for contact in contacts]
    assert CollisionKind.VEHICLE in kinds  # the group's own vehicles touched
    assert float(np.min(ungrouped[0][2])) < 0.1  # in one group the groups' vehicles would meet, and fly otherwise
    assert not np.array_equal(ungrouped[-1][0], grouped[-1][0])


def test_a_grouped_world_measures_each_group_and_resets_a_group_alone():
    world = World(num_vehicles=6, backend="analytic", group_size=2, spec=SPEC)
    positions = np.array([[0, 0, 1.0], [3, 0, 1.0], [0, 0.5, 1.0], [0, 2.5, 1.0], [1, 1, 1.0], [1, 1, 2.0]])
    world.reset(positions, hover=True)
    np.testing.assert_array_equal(world.min_separation_m, [3.0, 2.0, 1.0])
    with pytest.raises(ValueError):
        world.min_separation_m[0] = 0.0  # read-only: shared with whoever read it
    alone = World(num_vehicles=2, backend="analytic", spec=SPEC)
    alone.reset(positions[4:], hover=True)
    world.reset_vehicles([4, 5], positions[4:] + [0.0, 0.0, 0.5], hover=True)
    alone.reset(positions[4:] + [0.0, 0.0, 0.5], hover=True)
    commands = np.full((2, 4), world.vehicle.hover_rotor_speed)
    for _ in range(50):
        states = world.step(np.concatenate([commands] * 3))
        np.testing.assert_array_equal(states.packed[4:], alone.step(commands).packed)
    assert world.min_separation_m[2] == alone.min_separation_m
    world.close(), alone.close()
    singles = World(num_vehicles=3, backend="pybullet", group_size=1)  # groups of one: the vehicles pass through
    try:
        np.testing.assert_array_equal(singles.min_separation_m, [np.inf] * 3)
    finally:
        singles.close()


@pytest.mark.parametrize(("count", "group_size", "backend"), [
    (6, 4, "analytic"), (6, 0, "analytic"), (6, True, "analytic"), (6, 2.0, "analytic"), (6, 3, "pybullet"),
])
def test_bad_groups_are_refused(count, group_size, backend):
    with pytest.raises(ConfigError, match="group_size"):
        World(num_vehicles=count, backend=backend, group_size=group_size)


def test_pybullet_groups_of_one_spread_over_clients(monkeypatch):
    monkeypatch.setattr(world_module, "VEHICLES_PER_CLIENT", 2)
    grouped = World(num_vehicles=5, group_size=1)
    alone = World(num_vehicles=5)  # one group: one client, whatever the vehicles do
    try:
        clients = grouped.backend.clients
        assert len(clients) == 3 and len(alone.backend.clients) == 1
        assert [grouped.backend.client_of(index) for index in range(5)] == [clients[0]] * 2 + [clients[1]] * 2 + [clients[2]]
        assert grouped.backend.bodies[0:2] == grouped.backend.bodies[2:4]  # the same layout in every client
    finally:
        grouped.close()
        alone.close()
    with pytest.raises(EnvClosedError):
        grouped.backend.client_of(4)
    with pytest.raises(ConfigError, match="vehicles_per_client"):
        PybulletBackend(grouped.vehicle, 2, WorldSpec(), 0.004, vehicle_contacts=True, vehicles_per_client=1)

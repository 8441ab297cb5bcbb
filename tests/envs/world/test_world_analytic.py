"""The analytic backend in C flies what its NumPy RK4 model flew (tests/envs/world/numpy_rk4_oracle.py)."""

from __future__ import annotations

import numpy as np
import pytest

from formation_gym.envs.world import AeroEffect, Backend, BoxObstacle, CylinderObstacle, SphereObstacle, World, WindSpec, WorldSpec

from .numpy_rk4_oracle import OracleWorld, collision_events, impact_speed_tolerance

#: Every effect, gusty wind and one obstacle of each shape.
SPEC = WorldSpec(
    obstacles=(BoxObstacle((2.0, -1.0, 0.0), (3.0, 1.0, 2.0)), CylinderObstacle((-2.0, 0.0), 0.4, 0.0, 3.0),
               SphereObstacle((0.0, 2.6, 1.5), 0.5)),
    effects=frozenset(AeroEffect),
    wind=WindSpec(mean=(1.5, 0.5, 0.0), turbulence_intensity=(0.6, 0.6, 0.3)),
)
#: Vehicle 0 on the ground, 1 hovering beside the box, 2 just above 1 (touching it, its downwash on 1), 3 by the
#: sphere, 4 by the cylinder.
STARTS = np.array([[0.0, 0.0, 0.0], [1.3, 0.0, 1.0], [1.35, 0.05, 1.08], [0.0, 1.5, 1.5], [-1.2, 0.0, 1.0]])
TICKS = 250


def _commands(tick: int, hover: float) -> np.ndarray:
    """Rotor commands that take vehicle 0 off, tilt 1 into the box, 3 into the sphere and 4 into the cylinder."""
    commands = np.full((len(STARTS), 4), hover)
    commands[0] *= 0.0 if tick < 50 else 1.3  # rests on the floor, then takes off
    commands[1, 2] += 6.0  # back rotor faster: pitch nose down, toward +x
    commands[3, 3] += 6.0  # right rotor faster: roll left, toward +y
    commands[4, 0] += 6.0  # front rotor faster: pitch nose up, toward -x
    return commands * (1.0 + 0.02 * np.sin(0.05 * tick + np.arange(len(STARTS)))[:, None])


@pytest.mark.parametrize("substeps", [1, 2])
def test_the_c_analytic_world_flies_what_the_numpy_rk4_model_flies(substeps):
    # Arrange: the same world, start and wind generator
    world = World(num_vehicles=len(STARTS), spec=SPEC, backend=Backend.ANALYTIC, substeps=substeps)
    oracle = OracleWorld(world)
    hover = world.vehicle.hover_rotor_speed
    rest = 0.5 * world.vehicle.airframe.collision_height
    starts = np.maximum(STARTS, [-np.inf, -np.inf, rest])
    yaws = np.linspace(-0.4, 0.4, len(STARTS))
    first = world.reset(starts, yaws, rng=np.random.default_rng(7), hover=True)
    np.testing.assert_allclose(first.packed, oracle.reset(starts, yaws, np.random.default_rng(7), hover=True), rtol=0, atol=1e-12)
    largest, seen, expected = 0.0, [], []
    # Act: tick by tick
    for tick in range(TICKS):
        commands = _commands(tick, hover)
        states = world.step(commands)
        rows, contacts = oracle.step(commands, tick)
        largest = max(largest, float(np.max(np.abs(states.packed - rows))))
        seen += [(tick, event) for event in world.collisions]
        expected += collision_events(contacts)
    # Assert: the states within 1e-9 (SI units) all along, the same contacts tick by tick
    assert largest < 1e-9
    assert [(tick, event.vehicle, event.kind, event.other_index) for tick, event in seen] == [
        (tick, event.vehicle, event.kind, event.other_index) for tick, event in expected
    ]
    for (_, event), (_, reference) in zip(seen, expected):
        assert event.impact_speed == pytest.approx(reference.impact_speed, abs=impact_speed_tolerance(reference.impact_speed))
    touched = {(event.vehicle, event.kind.value, event.other_index) for _, event in seen}
    assert {(0, "ground", -1), (1, "obstacle", 0), (1, "vehicle", 2), (3, "obstacle", 2), (4, "obstacle", 1)} <= touched
    world.close()

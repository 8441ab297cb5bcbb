"""The C tick loop (envs/world/loop): held commands, the closed loop and its hooks, contacts, pybullet's two APIs."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from formation_gym.envs.flight import FlightStack, FlightStackConfig
from formation_gym.envs.world import (
    AeroEffect, Backend, BoxObstacle, CollisionEvent, World, WindSpec, WorldSpec, bullet_c_api,
)
from formation_gym.envs.world.tick_loop import KIND_CODES
from formation_gym.errors import ConfigError, NonFiniteInputError
from formation_gym.firmware import ArmRequest, Mode

GUSTY = WorldSpec(effects=frozenset(AeroEffect), wind=WindSpec(mean=(2.0, 0.0, 0.0), turbulence_intensity=(0.5, 0.5, 0.2)))
STARTS = np.array([[0.0, 0.0, 1.0], [0.3, 0.0, 1.6], [2.0, 1.0, 1.2]])


def _commands(count: int) -> np.ndarray:
    return np.linspace(600.0, 660.0, 4 * count).reshape(count, 4)


@pytest.mark.parametrize("backend", [Backend.PYBULLET, Backend.ANALYTIC])
def test_commands_held_over_ticks_fly_as_one_step_per_tick(backend):
    # Arrange: every effect on, gusty wind, same seed
    held, stepped = (World(num_vehicles=3, spec=GUSTY, backend=backend) for _ in range(2))
    for world in (held, stepped):
        world.reset(STARTS, seed=3, hover=True)
    # Act
    together = held.step(_commands(3), ticks=25)
    for _ in range(25):
        alone = stepped.step(_commands(3))
    # Assert: bit for bit
    np.testing.assert_array_equal(together.packed, alone.packed)
    assert together.time == pytest.approx(alone.time)
    held.close(), stepped.close()


def _python_functions(monkeypatch: pytest.MonkeyPatch) -> None:
    """Worlds built from here on have their loop call pybullet's Python functions, not its C API."""
    monkeypatch.setattr(bullet_c_api, "lookup", lambda: bullet_c_api.Lookup(None, "switched off by the test"))


def _stack(backend: Backend = Backend.PYBULLET) -> FlightStack:
    stack = FlightStack(FlightStackConfig(num_vehicles=3, world=GUSTY, backend=backend))
    stack.reset(STARTS, np.zeros(3), np.random.default_rng(5))
    targets = STARTS + np.array([1.0, -0.5, 0.5])
    stack.controller.command(Mode.POSITION_HOLD, arm=ArmRequest.ARM, position=targets, yaw=0.3)
    return stack


@pytest.mark.parametrize("backend", [Backend.PYBULLET, Backend.ANALYTIC])
def test_the_closed_loop_flies_the_same_bits_in_runs_of_any_length(backend):
    # Arrange: firmware, world and energy meter in the C loop, flown tick by tick and ten ticks at a time
    single, grouped = _stack(backend), _stack(backend)
    # Act
    for _ in range(20):
        for _ in range(10):
            single.run(1)
        grouped.run(10)
    # Assert: states, commands, energy agree exactly; the vehicles flew toward their targets
    np.testing.assert_array_equal(single.states.packed, grouped.states.packed)
    np.testing.assert_array_equal(single.controller.rotor_speeds, grouped.controller.rotor_speeds)
    np.testing.assert_array_equal(single.meter.energy_wh, grouped.meter.energy_wh)
    assert single.meter.ticks == grouped.meter.ticks == 200
    assert 0.5 < grouped.run_min_separation_m < 1.0
    targets = STARTS + np.array([1.0, -0.5, 0.5])
    assert np.all(np.linalg.norm(grouped.states.position - targets, axis=1) < np.linalg.norm(STARTS - targets, axis=1) - 0.01)
    single.close(), grouped.close()


def test_the_closed_loop_flies_the_same_bits_through_pybullets_c_api_and_its_python_functions(monkeypatch):
    # Arrange
    through_c = _stack()
    _python_functions(monkeypatch)
    through_python = _stack()
    assert through_c.world.uses_pybullet_c_api and not through_python.world.uses_pybullet_c_api
    # Act
    for _ in range(20):
        through_c.run(10)
        through_python.run(10)
    # Assert
    np.testing.assert_array_equal(through_c.states.packed, through_python.states.packed)
    np.testing.assert_array_equal(through_c.meter.energy_wh, through_python.meter.energy_wh)
    assert through_c.run_min_separation_m == through_python.run_min_separation_m
    through_c.close(), through_python.close()


def test_ground_contacts_in_a_run_are_reported_per_tick():
    # Arrange: a vehicle resting on the ground, motors stopped
    with World() as world:
        world.reset()
        # Act
        world.step(np.zeros((1, 4)), ticks=5)
        # Assert: one ground event per tick of the run
        assert [event.kind.value for event in world.collisions] == ["ground"] * 5


def _crowded_drop(backend: Backend, substeps: int = 1) -> World:
    """Three vehicles dropped side by side next to a box, touching it, each other and the ground."""
    world = World(num_vehicles=3, spec=WorldSpec(obstacles=(BoxObstacle((0.9, -1.0, 0.0), (1.6, 1.0, 2.0)),)),
                  backend=backend, substeps=substeps)
    world.reset(np.array([[0.0, 0.0, 0.2], [0.6, 0.05, 0.3], [-0.6, 0.0, 0.06]]))  # (collision radius 0.352 m)
    return world


@pytest.mark.parametrize("backend", [Backend.PYBULLET, Backend.ANALYTIC])
def test_the_loops_collision_events_are_the_frozen_dataclass_its_class_builds(backend):
    # Arrange: vehicles that touch the ground, a box and each other
    with _crowded_drop(backend) as world:
        events = []
        # Act
        for _ in range(120):
            world.step(np.zeros((3, 4)))
            events += world.collisions
        # Assert: every kind seen, each event a CollisionEvent like one its class builds, and frozen
        assert {event.kind.value for event in events} == {"ground", "obstacle", "vehicle"}
        for event in events:
            rebuilt = CollisionEvent(event.vehicle, event.kind, event.other_index, event.impact_speed)
            assert type(event) is CollisionEvent and event == rebuilt and hash(event) == hash(rebuilt)
            assert repr(event) == repr(rebuilt) and dataclasses.asdict(event) == dataclasses.asdict(rebuilt)
            with pytest.raises(dataclasses.FrozenInstanceError):
                event.impact_speed = 0.0  # type: ignore[misc]


@pytest.mark.parametrize("backend", [Backend.PYBULLET, Backend.ANALYTIC])
def test_a_runs_events_are_its_ticks_events_one_per_contact_in_key_order(backend):
    # Arrange: the same crowded drop twice, four substeps a tick (a contact is seen in several substeps)
    with _crowded_drop(backend, substeps=4) as by_run, _crowded_drop(backend, substeps=4) as by_tick:
        commands = np.zeros((3, 4))
        # Act: 120 ticks as one run of held commands, and tick by tick
        _, _, _, run_events, run_ticks, _ = by_run._loop.run(120, commands, None)
        tick_events: list[tuple[int, CollisionEvent]] = []
        for tick in range(120):
            by_tick.step(commands)
            tick_events += [(tick, event) for event in by_tick.collisions]
        # Assert: the same events with their ticks, each key once, in (tick, vehicle, kind, other) order
        assert list(zip(run_ticks, run_events)) == tick_events and run_events
        keys = [(tick, event.vehicle, KIND_CODES[event.kind], event.other_index) for tick, event in tick_events]
        assert keys == sorted(set(keys))


def test_bad_ticks_and_non_finite_commands_are_refused_before_anything_moves():
    with World() as world:
        before = world.reset(np.array([[0.0, 0.0, 1.0]]), hover=True)
        with pytest.raises(ConfigError):
            world.step(np.zeros((1, 4)), ticks=0)
        bad = np.full((1, 4), 600.0)
        bad[0, 2] = np.nan
        with pytest.raises(NonFiniteInputError):
            world.step(bad, ticks=3)
        np.testing.assert_array_equal(world.states.packed, before.packed)


@pytest.mark.parametrize("backend", [Backend.PYBULLET, Backend.ANALYTIC])
def test_fly_needs_a_controller(backend):
    with World(backend=backend) as world:
        world.reset()
        with pytest.raises(ValueError, match="no controller"):
            world.fly(1)


def _crash_course(world: World) -> list[tuple[int, str, int, float]]:
    """Every event of a scripted course that starts with nothing within reach of the screen: vehicle 1
    drops onto vehicle 0 from 2 m above it, vehicle 2 onto the top of a box from 1.5 m; after 1.2 s
    every motor stops and all fall to the ground."""
    world.reset(np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 3.0], [5.5, 0.0, 4.5]]), hover=True)
    commands = np.full((3, 4), world.vehicle.hover_rotor_speed)
    commands[1:] = 0.0
    seen = []
    for tick in range(700):
        world.step(commands if tick < 300 else np.zeros((3, 4)))
        seen += [(tick, event.kind.value, event.other_index, event.impact_speed) for event in world.collisions]
    return seen


def test_the_contact_screen_never_hides_a_contact(monkeypatch):
    # Arrange: the same course with the screen on and with it reaching everything (pybullet asked every substep);
    # ground pairs are not switched here (their own test follows)
    import formation_gym.envs.world.world as world_module

    monkeypatch.setattr(world_module, "GROUND_PAIR_SWITCH", False)
    spec = WorldSpec(obstacles=(BoxObstacle((5.0, -1.0, 0.0), (6.0, 1.0, 3.0)),))
    with World(num_vehicles=3, spec=spec) as screened:
        expected_kinds = {"vehicle", "obstacle", "ground"}
        events = _crash_course(screened)
    monkeypatch.setattr(world_module, "CONTACT_SCREEN_MARGIN_M", 1e6)
    with World(num_vehicles=3, spec=spec) as asked:
        reference = _crash_course(asked)
    # Assert: identical events, and the course does touch all three kinds of thing
    assert events == reference
    assert {kind for _, kind, _, _ in reference} == expected_kinds


def test_the_crash_course_flies_the_same_through_pybullets_c_api_and_its_python_functions(monkeypatch):
    spec = WorldSpec(obstacles=(BoxObstacle((5.0, -1.0, 0.0), (6.0, 1.0, 3.0)),))
    with World(num_vehicles=3, spec=spec) as through_c:
        events, final = _crash_course(through_c), through_c.states.packed
    _python_functions(monkeypatch)
    with World(num_vehicles=3, spec=spec) as through_python:
        assert _crash_course(through_python) == events
        np.testing.assert_array_equal(through_python.states.packed, final)


def _drop_and_land(world: World) -> np.ndarray:
    """One vehicle hovers at 3 m, cuts its motors, falls, hits the ground and comes to rest: its states."""
    world.reset(np.array([[0.0, 0.0, 3.0]]), hover=True)
    hover = np.full((1, 4), world.vehicle.hover_rotor_speed)
    rows = [world.step(hover if tick < 50 else np.zeros((1, 4))).packed.copy() for tick in range(600)]
    return np.array(rows)


def test_ground_pairs_switch_off_out_of_reach_and_keep_every_contact(monkeypatch):
    import formation_gym.envs.world.world as world_module

    spec = WorldSpec(obstacles=(BoxObstacle((5.0, -1.0, 0.0), (6.0, 1.0, 3.0)),))
    with World() as switched:
        switched.reset(np.array([[0.0, 0.0, 3.0]]), hover=True)
        switched.step(np.full((1, 4), switched.vehicle.hover_rotor_speed))
        assert switched._loop.ground_pairs() == (False,)  # 3 m up, hovering: out of reach
        landing = _drop_and_land(switched)
        assert switched._loop.ground_pairs() == (True,)  # resting on the ground
    with World(num_vehicles=3, spec=spec) as switched:
        events = _crash_course(switched)
    monkeypatch.setattr(world_module, "GROUND_PAIR_SWITCH", False)
    with World() as unswitched:
        assert unswitched._loop.ground_pairs() == (True,)
        reference_landing = _drop_and_land(unswitched)
    with World(num_vehicles=3, spec=spec) as unswitched:
        reference = _crash_course(unswitched)
    # A vehicle's own fall and landing: the bits of the unswitched world.
    np.testing.assert_array_equal(landing, reference_landing)
    assert landing[-1, 0, 2] < 0.1 and np.abs(landing[-1, 0, 3:6]).max() < 1e-2  # at rest on the ground
    # The pile-up: the same contacts tick by tick; impact speeds within 1 mm/s (see GROUND_PAIR_SWITCH).
    assert [event[:3] for event in events] == [event[:3] for event in reference]
    np.testing.assert_allclose([event[3] for event in events], [event[3] for event in reference], rtol=0.0, atol=1e-3)

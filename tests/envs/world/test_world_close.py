"""A world owns its pybullet client: closed, it refuses every call; dropped unclosed, it frees the client."""

from __future__ import annotations

import gc
import re
import sys

import numpy as np
import pybullet
import pytest

from formation_gym.envs.world import Backend, World, bullet_c_api
from formation_gym.envs.world.pybullet_backend import connected_clients
from formation_gym.errors import EnvClosedError

START = np.array([[0.0, 0.0, 1.0]])


def _hover(world: World) -> np.ndarray:
    return np.full((world.num_vehicles, 4), world.vehicle.hover_rotor_speed)


def _pose(world: World) -> tuple:
    client, body = world.backend.client, world.backend.bodies[0]
    return pybullet.getBasePositionAndOrientation(body, physicsClientId=client)


@pytest.mark.parametrize("backend", [Backend.PYBULLET, Backend.ANALYTIC])
def test_a_closed_world_refuses_every_call(backend):
    world = World(backend=backend)
    world.reset(START, hover=True)
    world.close()
    world.close()  # a second close does nothing
    assert world.closed
    calls = {
        "reset()": lambda: world.reset(START),
        "step()": lambda: world.step(_hover(world)),
        "states": lambda: world.states,
        "min_separation_m": lambda: world.min_separation_m,
        "rotation_matrices": lambda: world.rotation_matrices,
        "reset_vehicles()": lambda: world.reset_vehicles([0], START),
        "fly()": lambda: world.fly(1),
        "attach()": lambda: world.attach(None, None),
    }
    for name, call in calls.items():
        with pytest.raises(EnvClosedError, match=re.escape(name)):
            call()


def test_a_closed_world_does_not_drive_the_world_that_got_its_client_id():
    # Arrange: pybullet hands the freed id to the next connection
    first = World()
    first.reset(START, hover=True)
    freed = first.backend.client
    first.close()
    second = World()
    assert second.backend.client == freed
    second.reset(START + 1.0, hover=True)
    before, states = _pose(second), second.states.packed.copy()
    # Act, Assert: every call on the closed world is refused and the other world does not move
    with pytest.raises(EnvClosedError):
        first.step(_hover(first))
    with pytest.raises(EnvClosedError):
        first.backend.client
    assert _pose(second) == before
    np.testing.assert_array_equal(second.states.packed, states)
    # a late close or collection of the closed world leaves the new connection alone
    first.close()
    del first
    gc.collect()
    assert pybullet.isConnected(freed)
    second.step(_hover(second))
    second.close()


@pytest.mark.parametrize("c_api", [True, False], ids=["c_api", "python_functions"])
def test_the_tick_loop_of_a_closed_world_refuses_to_run(c_api):
    world = World()
    world.reset(START, hover=True)
    if not c_api:
        world.use_pybullet_python_functions()
    loop = world._loop
    world.close()
    other = World()  # on the freed client id
    other.reset(START, hover=True)
    before = _pose(other)
    with pytest.raises(RuntimeError, match="closed"):
        loop.run(1, _hover(world), None)
    with pytest.raises(RuntimeError, match="closed"):
        loop.read()
    assert _pose(other) == before
    other.close()


@pytest.mark.skipif(bullet_c_api.lookup().api is None, reason="needs pybullet's client table")
def test_the_tick_loop_refuses_a_client_id_that_now_holds_another_connection():
    # Arrange: the client is disconnected behind the world's back and its id reconnected by another world
    world = World()
    world.reset(START, hover=True)
    assert world.uses_pybullet_c_api
    pybullet.disconnect(world.backend.client)
    other = World()
    assert other.backend.client == world.backend.client
    other.reset(START, hover=True)
    before = _pose(other)
    # Act, Assert: the loop holds the C handle it was built for and does not step the new one
    with pytest.raises(RuntimeError, match="not connected"):
        world.step(_hover(world))
    assert _pose(other) == before
    other.close()


def test_worlds_dropped_unclosed_free_their_clients():
    gc.collect()  # envs of earlier tests
    before = connected_clients()
    for _ in range(30):
        world = World(num_vehicles=2)
        world.reset(np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 1.0]]), hover=True)
        del world
    gc.collect()
    assert connected_clients() == before


def _resident_bytes() -> int:
    with open("/proc/self/statm") as stream:
        return int(stream.read().split()[1]) * 4096


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/statm")
def test_memory_stays_flat_over_many_unclosed_worlds():
    # Each leaked client holds some 34 MB: 300 of them would grow the process by about 10 GB.
    for _ in range(20):  # warm up the allocator and the caches
        World()
    gc.collect()
    start = _resident_bytes()
    for _ in range(300):
        World().reset(START, hover=True)
    gc.collect()
    assert _resident_bytes() - start < 200e6

"""Finding pybullet's b3 C API (the bits flown through it: test_world_loop.py)."""

from __future__ import annotations

import sys

import numpy as np
import pybullet
import pytest

from formation_gym.envs.world import World, bullet_c_api


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the symbol lookup reads ELF libraries")
def test_the_c_api_is_found_in_the_pybullet_wheel():
    found = bullet_c_api.lookup()
    assert found.api is not None, found.reason
    assert len(found.api.functions) == len(bullet_c_api.FUNCTIONS) and all(found.api.functions)
    with World() as world:
        assert world.uses_pybullet_c_api


def test_the_switch_variable_turns_it_off(monkeypatch):
    monkeypatch.setenv(bullet_c_api.SWITCH_VARIABLE, "0")
    assert bullet_c_api.lookup.__wrapped__().reason == f"{bullet_c_api.SWITCH_VARIABLE}=0"


def test_an_unknown_client_id_is_refused():
    api = bullet_c_api.BulletCApi(client_table=4096, table_length=16, functions=(1,) * len(bullet_c_api.FUNCTIONS))
    assert api.loop_arguments(15)[0] == 4096 + 15 * 8
    with pytest.raises(ValueError, match="client id 16"):
        api.loop_arguments(16)


def test_a_world_whose_client_was_disconnected_raises_instead_of_crashing():
    world = World()
    world.reset(np.array([[0.0, 0.0, 1.0]]), hover=True)
    pybullet.disconnect(world.backend.client)
    with pytest.raises((RuntimeError, pybullet.error), match="not connected|Not connected"):
        world.step(np.full((1, 4), world.vehicle.hover_rotor_speed))

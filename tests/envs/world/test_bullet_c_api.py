"""Finding pybullet's b3 C API (the bits flown through it: test_world_loop.py)."""

from __future__ import annotations

import ctypes
import dataclasses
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
        world.use_pybullet_python_functions()
        assert not world.uses_pybullet_c_api


def test_the_switch_variable_turns_it_off(monkeypatch):
    monkeypatch.setenv(bullet_c_api.SWITCH_VARIABLE, "0")
    assert bullet_c_api.lookup.__wrapped__().reason == f"{bullet_c_api.SWITCH_VARIABLE}=0"


def test_an_unknown_client_id_is_refused():
    api = bullet_c_api.BulletCApi(client_table=4096, table_length=16, functions=(1,) * len(bullet_c_api.FUNCTIONS))
    assert api.loop_arguments(15)[0] == 4096 + 15 * 8
    with pytest.raises(ValueError, match="client id 16"):
        api.loop_arguments(16)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the symbol lookup reads ELF libraries")
def test_a_client_table_without_the_client_makes_the_loop_call_the_python_functions(monkeypatch):
    # Arrange: the real functions, but a table whose every slot is empty (as in a second copy of the library)
    real = bullet_c_api.lookup().api
    empty = (ctypes.c_void_p * real.table_length)()
    monkeypatch.setattr(bullet_c_api, "lookup", lambda: bullet_c_api.Lookup(dataclasses.replace(real, client_table=ctypes.addressof(empty))))
    with World() as world:
        # Act
        world.reset(np.array([[0.0, 0.0, 1.0]]), hover=True)
        states = world.step(np.full((1, 4), world.vehicle.hover_rotor_speed), ticks=5)
        # Assert: it flies, through the Python functions
        assert not world.uses_pybullet_c_api
        assert states.position[0, 2] == pytest.approx(1.0, abs=0.01)


def test_a_world_whose_client_was_disconnected_raises_instead_of_crashing():
    world = World()
    world.reset(np.array([[0.0, 0.0, 1.0]]), hover=True)
    pybullet.disconnect(world.backend.client)
    with pytest.raises((RuntimeError, pybullet.error), match="not connected|Not connected"):
        world.step(np.full((1, 4), world.vehicle.hover_rotor_speed))


def test_symbols_missing_from_the_table_or_a_file_that_is_no_elf_give_nothing(tmp_path):
    assert bullet_c_api._symbols(pybullet.__file__, ("no_such_symbol_in_pybullet",)) == {}
    text = tmp_path / "not_a_library.so"
    text.write_text("plain text")
    assert bullet_c_api._symbols(str(text), bullet_c_api.FUNCTIONS) == {}

"""The GUI guard of envs/world/camera.py: a GUI that cannot open is refused before pybullet starts."""

from __future__ import annotations

import sys

import pytest

from formation_gym.envs.world.camera import DISPLAY_VARIABLES, require_display
from formation_gym.envs.world import World
from formation_gym.errors import ConfigError

linux_only = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the display variables are X11/Wayland's")


def _no_display(monkeypatch: pytest.MonkeyPatch) -> None:
    for name in DISPLAY_VARIABLES:
        monkeypatch.delenv(name, raising=False)


@linux_only
def test_no_display_is_a_config_error_naming_the_headless_fix(monkeypatch):
    _no_display(monkeypatch)
    with pytest.raises(ConfigError, match="rgb_array") as raised:
        require_display("render_mode", "human")
    assert raised.value.field == "render_mode"


@linux_only
@pytest.mark.parametrize("name", DISPLAY_VARIABLES)
def test_either_display_variable_lets_the_gui_open(monkeypatch, name):
    _no_display(monkeypatch)
    monkeypatch.setenv(name, ":0")
    require_display("render_mode", "human")


@linux_only
def test_a_gui_world_without_a_display_is_refused(monkeypatch):
    _no_display(monkeypatch)
    with pytest.raises(ConfigError, match="DISPLAY") as raised:
        World(gui=True)
    assert raised.value.field == "gui"

"""The single-UAV env's life cycle: no step after the end, nothing after close, no client left behind."""

from __future__ import annotations

import gc
import sys

import gymnasium as gym
import numpy as np
import pytest

import formation_gym  # noqa: F401
from formation_gym.envs.world.camera import DISPLAY_VARIABLES
from formation_gym.envs.single.env import SingleUAVEnv
from formation_gym.envs.single.tasks.hover import HOLD_RADIUS_M, HoverTask
from formation_gym.envs.world.pybullet_backend import connected_clients
from formation_gym.errors import ConfigError, EnvClosedError
from formation_gym.vehicles import load_vehicle

HOLD = np.zeros(4, dtype=np.float32)


def _landed_hover(**options) -> SingleUAVEnv:
    """A hover target within the hold radius of the vehicle resting on the ground: holding still (zero velocity
    commands) succeeds after the 1 s hold."""
    rest_m = 0.5 * load_vehicle().airframe.collision_height
    return SingleUAVEnv(HoverTask(height=rest_m + 0.5 * HOLD_RADIUS_M, yaw=0.0), **options)


def _step_to_the_end(env) -> tuple[bool, bool, dict]:
    for _ in range(500):
        _, _, terminated, truncated, info = env.step(HOLD)
        if terminated or truncated:
            return terminated, truncated, info
    raise AssertionError("the episode did not end")


def test_a_closed_env_refuses_every_call_and_leaves_the_env_on_its_client_id_alone():
    # Arrange: the closed env's client id goes to the next env (envs earlier tests dropped are freed first)
    gc.collect()
    first = gym.make("formation_gym/Hover-v0")
    first.reset(seed=0)
    freed = first.unwrapped.stack.world.backend.client
    first.close()
    first.close()  # a second close does nothing
    second = gym.make("formation_gym/Obstacles-v0")
    observation, _ = second.reset(seed=0)
    assert second.unwrapped.stack.world.backend.client == freed
    # Act, Assert
    for call in (lambda: first.step(HOLD), lambda: first.reset(seed=0), first.render, lambda: first.unwrapped.current_target):
        with pytest.raises(EnvClosedError):
            call()
    np.testing.assert_array_equal(second.unwrapped._observation(), observation)
    second.close()


@pytest.mark.parametrize("end", ["terminated", "truncated"])
def test_stepping_after_the_end_needs_a_reset(end):
    env = _landed_hover(time_limit_s=3 / 25) if end == "truncated" else _landed_hover()
    try:
        env.reset(seed=0)
        terminated, truncated, info = _step_to_the_end(env)
        assert (terminated, truncated) == (end == "terminated", end == "truncated"), info["outcome"]
        energy = env.stack.meter.energy_wh.copy()
        with pytest.raises(gym.error.ResetNeeded, match="episode has ended"):
            env.step(HOLD)
        np.testing.assert_array_equal(env.stack.meter.energy_wh, energy)  # nothing was flown
        env.reset(seed=0)
        env.step(HOLD)
    finally:
        env.close()


def test_stepping_before_the_first_reset_needs_a_reset():
    env = _landed_hover()
    try:
        with pytest.raises(gym.error.ResetNeeded, match="before step"):
            env.step(HOLD)
    finally:
        env.close()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the display variables are X11/Wayland's")
def test_human_rendering_without_a_display_is_refused_before_pybullet_starts(monkeypatch):
    for name in DISPLAY_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    gc.collect()  # envs of earlier tests
    before = connected_clients()
    with pytest.raises(ConfigError, match="render_mode='rgb_array'"):
        gym.make("formation_gym/Hover-v0", render_mode="human")
    gc.collect()
    assert connected_clients() == before


def test_envs_dropped_unclosed_free_their_clients():
    gc.collect()  # envs of earlier tests
    before = connected_clients()
    for _ in range(30):
        env = gym.make("formation_gym/Hover-v0")
        env.reset(seed=0)
        env.step(HOLD)
        del env
    gc.collect()
    assert connected_clients() == before

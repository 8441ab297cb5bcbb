"""The formation env's life cycle: no step after the end, nothing after close, no client left behind."""

from __future__ import annotations

import gc
import sys

import gymnasium as gym
import numpy as np
import pytest

from formation_gym.envs.formation import formation_keep_v0, formation_swap_v0
from formation_gym.envs.world.camera import DISPLAY_VARIABLES
from formation_gym.envs.world.pybullet_backend import connected_clients
from formation_gym.errors import ConfigError, EnvClosedError

HOLD = np.zeros(4, dtype=np.float32)


def _hold(env) -> dict[str, np.ndarray]:
    return {agent: HOLD for agent in env.agents}


def test_a_closed_env_refuses_every_call_and_leaves_the_env_on_its_client_id_alone():
    gc.collect()  # envs that earlier tests dropped free their clients now, not between the two envs below
    first = formation_swap_v0.parallel_env(num_agents=2, render_mode="rgb_array")
    first.reset(seed=0)
    actions = _hold(first)
    freed = first.stack.world.backend.client
    first.close()
    first.close()  # a second close does nothing
    second = formation_keep_v0.parallel_env(num_agents=3)
    observations, _ = second.reset(seed=0)
    assert second.stack.world.backend.client == freed
    for call in (lambda: first.step(actions), lambda: first.reset(seed=0), first.render):
        with pytest.raises(EnvClosedError):
            call()
    np.testing.assert_array_equal(second._observations(second.stack.states).matrix, np.array(list(observations.values())))
    second.close()


def test_stepping_after_truncation_or_before_reset_needs_a_reset():
    env = formation_swap_v0.parallel_env(num_agents=2, time_limit_s=0.08)  # two agent steps
    try:
        with pytest.raises(gym.error.ResetNeeded, match="before step"):
            env.step({})
        env.reset(seed=0)
        actions = _hold(env)
        _, _, terminations, truncations, _ = env.step(actions)
        assert not any(truncations.values())
        _, _, terminations, truncations, _ = env.step(actions)
        assert all(truncations.values()) and not any(terminations.values()) and env.agents == []
        energy = env.stack.meter.energy_wh.copy()
        with pytest.raises(gym.error.ResetNeeded, match="episode has ended"):
            env.step(actions)
        np.testing.assert_array_equal(env.stack.meter.energy_wh, energy)
        env.reset(seed=0)
        env.step(_hold(env))
    finally:
        env.close()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the display variables are X11/Wayland's")
def test_human_rendering_without_a_display_is_refused_before_pybullet_starts(monkeypatch):
    for name in DISPLAY_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    gc.collect()  # envs of earlier tests
    before = connected_clients()
    with pytest.raises(ConfigError, match="render_mode='rgb_array'"):
        formation_swap_v0.parallel_env(num_agents=2, render_mode="human")
    gc.collect()
    assert connected_clients() == before


def test_envs_dropped_unclosed_free_their_clients():
    gc.collect()  # envs of earlier tests
    before = connected_clients()
    for _ in range(15):
        env = formation_swap_v0.env(num_agents=2)  # the AEC form, wrapping the parallel env
        env.reset(seed=0)
        del env
    gc.collect()
    assert connected_clients() == before

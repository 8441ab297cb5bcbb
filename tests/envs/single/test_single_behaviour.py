"""Flown behaviour of the single-UAV env: success, determinism, bad input, rendering."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import formation_gym  # noqa: F401
from formation_gym.envs.single.references import line_reference
from formation_gym.errors import ConfigError, NonFiniteInputError


def _fly_reference(env, ticks: int = 250):
    """Feed the take-off segment of line(t) as trajectory actions; returns the last step's info."""
    codec = env.unwrapped.codec
    info = {}
    for step in range(ticks):
        point = line_reference(min(0.04 * (step + 1), 4.0))
        action = codec.encode_trajectory(point.position[None], point.velocity[None], point.acceleration[None], np.array([point.yaw]))[0]
        _, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    return info


def test_hover_take_off_succeeds_and_costs_hover_like_power():
    env = gym.make("formation_gym/Hover-v0", action_type="trajectory")
    try:
        env.reset(seed=0)
        info = _fly_reference(env)
        assert info["outcome"] == "success" and info["is_success"]
        assert info["collisions"] == ()
        mean_power = info["energy_wh"] * 3600 / info["time_s"]
        assert 150 < mean_power < 220  # take-off plus hover of a 1.54 kg quad
        assert 0.99 < info["soc"] < 1.0
    finally:
        env.close()


def test_same_seed_same_episode_with_wind_and_sensor_noise():
    def episode(seed):
        env = gym.make(
            "formation_gym/Hover-v0", effects=["all"], sensor_noise=True,
            wind=formation_gym.envs.world.WindSpec(mean=(1.0, 0.0, 0.0), turbulence_intensity=(0.5, 0.5, 0.2)),
        )
        try:
            observation, _ = env.reset(seed=seed)
            rows = [observation]
            action_rng = np.random.default_rng(0)
            for _ in range(30):
                observation, reward, *_ = env.step(action_rng.uniform(-0.2, 0.2, 4).astype(np.float32))
                rows.append(np.append(observation, reward))
            return np.concatenate(rows)
        finally:
            env.close()

    first, second = episode(9), episode(9)
    assert np.array_equal(first, second)
    assert not np.array_equal(first, episode(10))


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_action_raises_and_leaves_the_episode_intact(bad):
    env = gym.make("formation_gym/Hover-v0")
    try:
        env.reset(seed=0)
        env.step(np.zeros(4, dtype=np.float32))
        before = env.unwrapped.stack.states.packed.copy()
        with pytest.raises(NonFiniteInputError):
            env.step(np.array([0.0, bad, 0.0, 0.0], dtype=np.float32))
        assert np.array_equal(env.unwrapped.stack.states.packed, before)
        env.step(np.zeros(4, dtype=np.float32))  # the episode goes on
    finally:
        env.close()


def test_out_of_range_and_misshapen_actions_are_config_errors():
    env = gym.make("formation_gym/Hover-v0")
    try:
        env.reset(seed=0)
        with pytest.raises(ConfigError, match=r"\[-1, 1\]"):
            env.step(np.array([0.0, 3.0, 0.0, 0.0], dtype=np.float32))
        with pytest.raises(ConfigError, match="values"):
            env.step(np.zeros(3, dtype=np.float32))
    finally:
        env.close()


@pytest.mark.parametrize(("kwargs", "field"), [({"action_type": "joystick"}, "action_type"), ({"agent_hz": 7}, "agent_hz"), ({"render_mode": "ascii"}, "render_mode")])
def test_bad_constructor_arguments(kwargs, field):
    with pytest.raises(ConfigError) as error:
        gym.make("formation_gym/Hover-v0", **kwargs)
    assert error.value.field == field


def test_rgb_array_rendering_is_headless():
    env = gym.make("formation_gym/Hover-v0", render_mode="rgb_array")
    try:
        env.reset(seed=0)
        frame = env.render()
        assert frame.shape == (360, 480, 3) and frame.dtype == np.uint8
        assert frame.std() > 5  # not a blank image
    finally:
        env.close()


def test_track_spiral_starts_in_the_air_on_the_reference():
    env = gym.make("formation_gym/Track-v0", reference="spiral", action_type="trajectory")
    try:
        observation, info = env.reset(seed=0)
        assert observation[2] == pytest.approx(1.0, abs=1e-6)
        assert info["tracking_error_m"] == pytest.approx(0.0, abs=1e-9)
        _, _, terminated, _, info = env.step(np.zeros(10, dtype=np.float32))
        assert not terminated
    finally:
        env.close()

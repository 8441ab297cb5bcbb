"""Rendering of the formation envs and the radio-link loss hook (firmware failsafe -> Return To Home)."""

from __future__ import annotations

import numpy as np

from formation_gym.envs.formation import formation_swap_v0
from formation_gym.envs.world.camera import RENDER_HEIGHT, RENDER_WIDTH
from formation_gym.firmware import Mode, Status


def test_rgb_array_frame_is_headless_uint8():
    env = formation_swap_v0.parallel_env(num_agents=2, render_mode="rgb_array")
    try:
        env.reset(seed=0)
        frame = env.render()
    finally:
        env.close()
    assert frame.shape == (RENDER_HEIGHT, RENDER_WIDTH, 3)
    assert frame.dtype == np.uint8
    assert frame.std() > 0  # an image, not a blank buffer


def test_lost_uplink_sends_that_agent_home_after_the_failsafe_timeout():
    env = formation_swap_v0.parallel_env(num_agents=2, link_loss_agents=(1,), link_loss_time_s=0.04)
    hover = np.zeros(env.action_space("uav_0").shape, dtype=np.float32)
    try:
        env.reset(seed=0)
        for _ in range(int(5.6 * env.agent_hz)):  # 5 s failsafe timeout after the loss at 0.04 s
            _, _, terminations, truncations, infos = env.step({agent: hover for agent in env.agents})
            assert not any(terminations.values()) and not any(truncations.values())
        modes = env.stack.controller.outputs["mode"]
    finally:
        env.close()
    assert [Mode(mode) for mode in modes] == [Mode.VELOCITY, Mode.RETURN_TO_HOME]
    assert [bool(infos[agent]["firmware_status"] & Status.FAILSAFE) for agent in ("uav_0", "uav_1")] == [False, True]

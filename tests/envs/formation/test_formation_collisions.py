"""Scripted crossings: vehicle and obstacle collisions are reported per agent, separations are tracked."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from formation_gym.envs.formation import formation_obstacles_v0, formation_swap_v0
from formation_gym.envs.world import AeroEffect

HOLD = np.zeros(4, dtype=np.float32)


def _velocity(vx: float, vy: float = 0.0) -> np.ndarray:
    """A VELOCITY action for (vx, vy) m/s (the default limits: 5 m/s horizontal)."""
    return np.array([vx / 5.0, vy / 5.0, 0.0, 0.0], dtype=np.float32)


def _fly(env, script, steps):
    """Step ``script(step) -> actions`` until the episode ends or ``steps`` pass; every step's infos."""
    history = []
    for step in range(steps):
        result = env.step(script(step))
        history.append(result)
        if not env.agents:
            break
    return history


def test_head_on_crossing_is_a_collision_for_both():
    env = formation_swap_v0.parallel_env(num_agents=2, radius_m=2.0)  # (0, 0, 2) and (4, 0, 2)
    try:
        env.reset(seed=0)
        history = _fly(env, lambda step: {"uav_0": _velocity(2.0), "uav_1": _velocity(-2.0)}, 100)
        _, rewards, terminations, truncations, infos = history[-1]
        assert env.agents == []
        assert all(terminations.values()) and not any(truncations.values())
        for me, other in (("uav_0", 1), ("uav_1", 0)):
            assert infos[me]["outcome"] == "collision" and infos[me]["episode_outcome"] == "collision"
            assert {"kind": "vehicle", "other_index": other} in [
                {"kind": event["kind"], "other_index": event["other_index"]} for event in infos[me]["collisions"]
            ]
            assert rewards[me] < -5.0  # the collision penalty P = 10
        contact = 2.0 * env.stack.vehicle.airframe.collision_radius  # the collision cylinders touch
        assert infos["uav_0"]["min_separation_m"] < contact + 0.05
        assert len(history) < 60  # they met within about 1 s of flight, not at the time limit
        with pytest.raises(gym.error.ResetNeeded):
            env.step({"uav_0": HOLD, "uav_1": HOLD})
    finally:
        env.close()


def test_offset_crossing_is_a_near_miss_with_tracked_separation():
    env = formation_swap_v0.parallel_env(num_agents=2, radius_m=2.0)
    try:
        env.reset(seed=0)

        def script(step):
            if step < 25:  # uav_1 side-steps about 1 m north first
                return {"uav_0": HOLD, "uav_1": _velocity(0.0, 1.0)}
            if step < 50:
                return {"uav_0": HOLD, "uav_1": HOLD}
            return {"uav_0": _velocity(2.0), "uav_1": _velocity(-2.0)}

        history = _fly(env, script, 110)
        infos = history[-1][4]
        assert env.agents == ["uav_0", "uav_1"], infos["uav_0"]["episode_outcome"]
        assert all(not step[4][agent]["collisions"] for step in history for agent in ("uav_0", "uav_1"))
        sampled = min(step[4]["uav_0"]["nearest_neighbour_m"] for step in history)
        per_step = [step[4]["uav_0"]["min_separation_m"] for step in history]
        tracked = infos["uav_0"]["episode_min_separation_m"]
        assert 0.6 < tracked < 1.4  # the lateral offset, not the 4 m start distance
        assert tracked == pytest.approx(min(per_step)) == infos["uav_1"]["episode_min_separation_m"]
        assert tracked <= sampled + 1e-9 and sampled - tracked < 0.2  # tick-level minimum, at most a step's travel below
        assert max(per_step) > 3.5
    finally:
        env.close()


def test_obstacle_hit_ends_the_episode_and_penalises_only_the_culprit():
    env = formation_obstacles_v0.parallel_env(num_agents=2, radius_m=3.0)  # pillar of radius 1 m at (3, 0)
    try:
        env.reset(seed=0)
        history = _fly(env, lambda step: {"uav_0": _velocity(2.0), "uav_1": HOLD}, 100)
        _, rewards, terminations, _, infos = history[-1]
        assert all(terminations.values())
        assert infos["uav_0"]["outcome"] == "collision"
        assert [(event["kind"], event["other_index"]) for event in infos["uav_0"]["collisions"]][0] == ("obstacle", 0)
        assert infos["uav_1"]["outcome"] is None and infos["uav_1"]["episode_outcome"] == "collision"
        assert infos["uav_1"]["collisions"] == ()
        assert rewards["uav_0"] < -5.0 < rewards["uav_1"]
    finally:
        env.close()


def test_downwash_is_on_by_default_and_can_be_switched_off():
    default = formation_swap_v0.parallel_env(num_agents=2)
    bare = formation_swap_v0.parallel_env(num_agents=2, effects=())
    try:
        assert AeroEffect.DOWNWASH in default.stack.world.spec.effects
        assert AeroEffect.DOWNWASH not in bare.stack.world.spec.effects
    finally:
        default.close()
        bare.close()

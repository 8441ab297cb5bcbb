"""The env cards' examples run (a tested card cannot drift), determinism under seeds, and the bench records."""

from __future__ import annotations

import doctest
import json

import numpy as np
import pytest

from formation_gym.envs.formation import (
    bench,
    formation_keep_v0,
    formation_obstacles_v0,
    formation_swap_v0,
    sensor_sweep_v0,
    stacked,
)
from formation_gym.envs.world import WindSpec


@pytest.mark.parametrize("module", [formation_swap_v0, formation_obstacles_v0, formation_keep_v0, sensor_sweep_v0, stacked],
                         ids=lambda module: module.__name__.rsplit(".", 1)[-1])
def test_card_examples(module):
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted >= 1 and result.failed == 0


def _rollout(seed: int) -> list[np.ndarray]:
    """Observations of a windy, jittered 3-UAV swap under seeded random actions."""
    env = formation_swap_v0.parallel_env(
        num_agents=3, start_jitter_m=0.3, effects=("downwash", "wind"),
        wind=WindSpec(mean=(1.0, 0.0, 0.0), turbulence_intensity=(0.5, 0.5, 0.2)),
    )
    try:
        observations, _ = env.reset(seed=seed)
        rng = np.random.default_rng(100)
        trace = [np.stack(list(observations.values()))]
        for _ in range(10):
            actions = {agent: rng.uniform(-0.2, 0.2, 4).astype(np.float32) for agent in env.agents}
            observations, *_ = env.step(actions)
            trace.append(np.stack(list(observations.values())))
        return trace
    finally:
        env.close()


def test_same_seed_same_episode_other_seed_other_episode():
    first, again, other = _rollout(11), _rollout(11), _rollout(12)
    for a, b in zip(first, again):
        np.testing.assert_array_equal(a, b)
    assert not np.allclose(first[-1], other[-1])


def test_bench_records_compare_the_env_with_the_bare_stack():
    limit, stack, env = bench.fleet_records(2, steps=3, repeats=1)
    assert (limit.case, stack.case, env.case, env.reference) == ("limit_1quad_2uav", "stack_2uav", "env_2uav", "stack_2uav")
    record = json.loads(env.to_json())
    assert record["real_time_factor"] > 0 and record["gpd_rtf"] == 85.5 and record["ratio"] > 0
    # gym-pybullet-drones' published figure, scaled by this machine's limit over the published machine's.
    published = bench.GPD_STEPS_PER_S[2] / bench.GPD_AGENT_HZ
    assert record["gpd_rtf_scaled"] == round(published * limit.median / 87_000.0, 1)
    ours = env.median / 25.0  # real-time factor at the 25 Hz agent rate
    assert record["rtf_over_gpd_scaled"] == pytest.approx(ours / (published * limit.median / 87_000.0), abs=1e-3)

"""The env cards' examples run and their tables match the spaces (a tested card cannot drift), and determinism under
seeds."""

from __future__ import annotations

import doctest
import inspect
from pathlib import Path

import numpy as np
import pytest

import formation_gym.envs.formation
from formation_gym.envs.formation import (
    formation_keep_v0,
    formation_obstacles_v0,
    formation_swap_v0,
    sensor_sweep_v0,
    stacked,
)
from formation_gym.envs.formation.observations import SLOT_SIZE
from formation_gym.envs.world import WindSpec


@pytest.mark.parametrize("module", [formation_swap_v0, formation_obstacles_v0, formation_keep_v0, sensor_sweep_v0, stacked],
                         ids=lambda module: module.__name__.rsplit(".", 1)[-1])
def test_card_examples(module):
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted >= 1 and result.failed == 0


README = Path(formation_swap_v0.__file__).parent / "README.md"
CARDS = {
    "formation_swap_v0": formation_swap_v0.FormationSwapEnv, "formation_obstacles_v0": formation_obstacles_v0.FormationObstaclesEnv,
    "formation_keep_v0": formation_keep_v0.FormationKeepEnv, "sensor_sweep_v0": sensor_sweep_v0.SensorSweepEnv,
}


@pytest.mark.parametrize("name", list(CARDS))
def test_card_feature_table_matches_the_observation_space(name, card_table):
    card = CARDS[name]
    text = " ".join(inspect.getdoc(card).split())
    assert 'envs/single/README.md`` (section "Action table")' in text
    assert 'envs/formation/README.md`` (section "Observation table")' in text
    rows = card_table(inspect.getdoc(card), "## Observation space (per agent)")
    env = getattr(formation_gym.envs.formation, name).parallel_env()  # the defaults the table is written for
    try:
        layout, space = env.layout, env.observation_space("uav_0")
    finally:
        env.close()
    low, high = layout.bounds()
    position = layout.own.size + SLOT_SIZE * layout.slots
    sizes: dict[str, int] = {}
    for row in rows:
        start, end = row.span
        assert start == position, row.cells
        position = end
        sizes[row.cells["feature"]] = sizes.get(row.cells["feature"], 0) + end - start
        stated_low, stated_high = row.numbers("bounds")
        np.testing.assert_array_equal(low[start:end], stated_low)
        np.testing.assert_array_equal(high[start:end], stated_high)
    assert space.shape == (position,) == (layout.size,)
    assert list(sizes.items()) == [(feature.name, feature.size) for feature in layout.features]


@pytest.mark.parametrize("mode", ["range", "joint"])
def test_readme_slot_table_matches_the_layout(mode, card_table):
    rows = card_table(README.read_text(), "### Neighbour slot table")
    env = formation_swap_v0.parallel_env(num_agents=3, observation_mode=mode)
    try:
        layout = env.layout
    finally:
        env.close()
    low, high = layout.bounds()
    first = layout.own.size  # slot 0; every slot has the same bounds
    assert [row.span for row in rows][-1][1] == SLOT_SIZE
    position = 0
    for row in rows:
        start, end = row.span
        assert start == position, row.cells
        position = end
        stated_low, stated_high = row.numbers(f"bounds ({mode})")
        np.testing.assert_array_equal(low[first + start : first + end], stated_low)
        np.testing.assert_array_equal(high[first + start : first + end], stated_high)
    assert layout.own.size == 32 and "D0 = 32" in README.read_text()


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

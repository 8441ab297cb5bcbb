"""Bench helpers (formation_gym/apps/bench/timing.py): interleaved timing, the published-figure scaling and the bench worlds."""

import time

import gymnasium as gym
import pytest

import formation_gym  # noqa: F401  (registers the ids)
from formation_gym.apps.bench.timing import PUBLISHED_LIMIT_1QUAD, BenchWorld, interleaved_rates, published_scaled
from formation_gym.envs.world import DEFAULT_EFFECTS


def test_interleaved_rates_alternate_the_cases_repeat_by_repeat():
    calls: list[str] = []
    rates = interleaved_rates({"a": (lambda: calls.append("a"), 10), "b": (lambda: calls.append("b"), 1)}, repeats=3)
    assert calls == ["a", "b"] * 4  # one untimed warm-up round, then three timed ones
    assert [len(samples) for samples in rates.values()] == [3, 3]
    assert all(rate > 0 for samples in rates.values() for rate in samples)


def test_interleaved_rates_size_a_fast_case_to_the_minimum_time():
    calls: list[str] = []

    def slow() -> None:
        calls.append("slow")
        time.sleep(0.02)

    rates = interleaved_rates({"fast": (lambda: calls.append("fast"), 1), "slow": (slow, 1)}, repeats=2, min_seconds=0.01)
    assert calls.count("slow") == 3  # already longer than the minimum: once per round
    assert calls.count("fast") > 3 * 2  # many calls per timed repeat
    assert rates["fast"][0] > rates["slow"][0]


def test_published_figures_scale_with_the_measured_limit():
    assert published_scaled(151.0, PUBLISHED_LIMIT_1QUAD) == pytest.approx(151.0)
    assert published_scaled(151.0, 2 * PUBLISHED_LIMIT_1QUAD) == pytest.approx(302.0)


@pytest.mark.parametrize(("world", "effects"), [(BenchWorld.BARE, frozenset()), (BenchWorld.DEFAULT, DEFAULT_EFFECTS)])
def test_a_bench_world_is_the_bare_model_or_what_a_user_gets(world, effects):
    env = gym.make("formation_gym/Hover-v0", **world.env_kwargs)
    try:
        assert env.unwrapped.stack.world.spec.effects == effects
    finally:
        env.close()
    assert world.case("hover_25hz") == f"hover_25hz_{world.value}"

"""Bench helpers (formation_gym/benchmarking.py): interleaved timing and the published-figure scaling."""

import pytest

from formation_gym.benchmarking import PUBLISHED_LIMIT_1QUAD, interleaved_rates, published_scaled


def test_interleaved_rates_alternate_the_cases_repeat_by_repeat():
    calls: list[str] = []
    rates = interleaved_rates({"a": (lambda: calls.append("a"), 10), "b": (lambda: calls.append("b"), 1)}, repeats=3)
    assert calls == ["a", "b"] * 4  # one untimed warm-up round, then three timed ones
    assert [len(samples) for samples in rates.values()] == [3, 3]
    assert all(rate > 0 for samples in rates.values() for rate in samples)


def test_published_figures_scale_with_the_measured_limit():
    assert published_scaled(151.0, PUBLISHED_LIMIT_1QUAD) == pytest.approx(151.0)
    assert published_scaled(151.0, 2 * PUBLISHED_LIMIT_1QUAD) == pytest.approx(302.0)

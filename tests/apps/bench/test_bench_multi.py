"""``formation-gym bench multi``: the formation bench's cases, its layer ratios and the gym-pybullet-drones comparison."""

from __future__ import annotations

import json

import pytest

from formation_gym.apps.bench import multi as bench
from formation_gym.apps.bench.timing import PUBLISHED_LIMIT_1QUAD, BenchRecord


@pytest.fixture(scope="module")
def fleet() -> list[BenchRecord]:
    """A short bench of 2 UAVs (one run shared by the bench tests here)."""
    return bench.fleet_records(2, steps=3, repeats=1)


def test_bench_records_fly_the_bare_and_the_default_world(fleet):
    rows = {record.case: json.loads(record.to_json()) for record in fleet}
    assert list(rows) == ["limit_1quad_2uav", "stack_2uav_bare", "env_2uav_bare", "env_2uav_bare_layer",
                          "stack_2uav_default", "env_2uav_default", "env_2uav_default_layer"]
    for world in ("bare", "default"):  # env over stack: the flight stack's share of a step
        layer = rows[f"env_2uav_{world}_layer"]
        assert layer["reference"] == f"stack_2uav_{world}" and layer["median"] == rows[f"env_2uav_{world}"]["median"]
        assert layer["ratio"] == round(layer["median"] / rows[f"stack_2uav_{world}"]["median"], 4)
    # The effects' cost: the default world's speed over the bare world's.
    default = rows["env_2uav_default"]
    assert default["reference"] == "env_2uav_bare" and "gpd_rtf" not in default
    assert default["ratio"] == round(default["median"] / rows["env_2uav_bare"]["median"], 4)


def test_bench_compares_gym_pybullet_drones_on_the_bare_world(fleet):
    limit, _, env, *_ = fleet
    record = json.loads(env.to_json())
    assert env.case == "env_2uav_bare" and "reference" not in record
    published = bench.GPD_STEPS_PER_S[2] / bench.GPD_AGENT_HZ
    ours = env.median / 25.0  # real-time factor at the 25 Hz agent rate
    assert record["real_time_factor"] == round(ours, 2) and record["gpd_rtf"] == round(published, 1)
    assert record["rtf_over_gpd"] == pytest.approx(ours / published, abs=1e-3)
    # gym-pybullet-drones' published figure, scaled by this machine's limit over the published machine's.
    scaled = published * limit.median / PUBLISHED_LIMIT_1QUAD
    assert record["gpd_rtf_scaled"] == round(scaled, 1)
    assert record["rtf_over_gpd_scaled"] == pytest.approx(ours / scaled, abs=1e-3)

"""``formation-gym bench env`` prints each case once per world, against the references it names."""

from __future__ import annotations

import argparse
import contextlib
import io
import json

import pytest

from formation_gym.apps.bench.timing import PUBLISHED_LIMIT_1QUAD
from formation_gym.apps.bench import env as bench


@pytest.fixture(scope="module")
def records() -> dict[str, dict]:
    """The quick bench's records by case name (one run shared by the tests here)."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert bench.main(argparse.Namespace(quick=True, repeats=1)) == 0
    return {record["case"]: record for record in map(json.loads, out.getvalue().splitlines())}


def test_every_case_is_flown_in_the_bare_and_the_default_world(records):
    per_world = ("hover_25hz_{}", "hover_25hz_{}_rtf", "hover_50hz_{}", "hover_50hz_{}_rtf", "stack_25hz_{}",
                 "hover_25hz_{}_layer", "reset_{}")
    assert set(records) == {"limit_1quad"} | {case.format(world) for case in per_world for world in ("bare", "default")}


@pytest.mark.parametrize("world", ["bare", "default"])
def test_each_world_has_its_real_time_factors_and_layer_share(records, world):
    for hz in (25, 50):
        assert records[f"hover_{hz}hz_{world}_rtf"]["reference"] == "limit_1quad"
    layer = records[f"hover_25hz_{world}_layer"]
    assert layer["reference"] == f"stack_25hz_{world}" and layer["median"] == records[f"hover_25hz_{world}"]["median"]
    assert 0 < layer["ratio"] == round(layer["median"] / records[f"stack_25hz_{world}"]["median"], 4)


@pytest.mark.parametrize("hz", [25, 50])
def test_gym_pybullet_drones_is_compared_on_the_bare_world_and_the_default_with_the_bare(records, hz):
    bare, default = records[f"hover_{hz}hz_bare_rtf"], records[f"hover_{hz}hz_default_rtf"]
    scaled = bench.GPD_HOVER_RTF * records["limit_1quad"]["median"] / bench.TICK_S / PUBLISHED_LIMIT_1QUAD
    assert bare["gpd_rtf_scaled"] == round(scaled, 1)
    assert bare["rtf_over_gpd_scaled"] == pytest.approx(bare["median"] / scaled, abs=1e-3)
    assert "rtf_over_gpd_scaled" not in default
    cost = records[f"hover_{hz}hz_default"]
    assert cost["reference"] == f"hover_{hz}hz_bare" and "reference" not in records[f"hover_{hz}hz_bare"]
    assert cost["ratio"] == round(cost["median"] / records[f"hover_{hz}hz_bare"]["median"], 4)

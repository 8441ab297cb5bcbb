"""``formation-gym bench env`` prints each case once, against the references it names."""

from __future__ import annotations

import argparse
import json

from formation_gym.envs.single import bench


def test_the_env_bench_prints_the_limit_the_rates_the_stack_and_the_layer_share(capsys):
    assert bench.main(argparse.Namespace(quick=True, repeats=1)) == 0
    records = {record["case"]: record for record in map(json.loads, capsys.readouterr().out.splitlines())}
    assert set(records) == {
        "limit_1quad", "hover_25hz", "hover_25hz_rtf", "hover_50hz", "hover_50hz_rtf", "stack_25hz", "hover_25hz_layer", "reset",
    }
    assert records["hover_25hz_rtf"]["reference"] == "limit_1quad"
    layer = records["hover_25hz_layer"]
    assert layer["reference"] == "stack_25hz" and layer["median"] == records["hover_25hz"]["median"]
    assert 0 < layer["ratio"] == round(layer["median"] / records["stack_25hz"]["median"], 4)
    assert records["hover_25hz_rtf"]["rtf_over_gpd_scaled"] > 0

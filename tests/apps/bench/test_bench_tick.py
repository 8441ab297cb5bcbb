"""``formation-gym bench tick`` records: the loop against the limit and against pybullet's Python functions."""

from __future__ import annotations

import json

from formation_gym.apps.bench import tick as bench_tick


def test_a_fleet_prints_the_limit_the_tick_the_python_functions_and_the_c_api_gain():
    records = {record.case: json.loads(record.to_json()) for record in bench_tick.fleet_records(1, steps=20, repeats=1)}
    assert records["tick_1quad"]["reference"] == "limit_1quad"
    gain = records["tick_1quad_c_api_gain"]
    assert gain["reference"] == "tick_1quad_python_functions"
    assert gain["median"] == records["tick_1quad"]["median"]
    assert gain["ratio"] == round(records["tick_1quad"]["median"] / records["tick_1quad_python_functions"]["median"], 4)
    assert {"firmware_step_1quad", "energy_update_1quad", "world_step_1quad"} <= set(records)

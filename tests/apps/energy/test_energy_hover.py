"""``formation-gym energy hover``: a flown hover with the firmware in position hold, metered every 4 ms."""

import contextlib
import io
import json

import numpy as np
import pytest

from formation_gym import cli
from formation_gym.vehicles import load_vehicle
from formation_gym.envs.energy import Battery
from formation_gym.apps.energy.hover import time_to_cutoff

FLIGHT_S = "2.5"


def run_hover(capsys, *extra):
    assert cli.main(["energy", "hover", "--seconds", FLIGHT_S, *extra]) == 0
    lines = [line for line in capsys.readouterr().out.splitlines() if line.strip()]
    assert len(lines) == 1
    return json.loads(lines[0])


@pytest.fixture(scope="module")
def f450_records():
    """Both models flown once per module (the flights are the expensive part)."""
    records = {}
    for model_id in ("momentum", "bldc"):
        buffer = io.StringIO()
        with contextlib.redirect_stdout(buffer):
            assert cli.main(["energy", "hover", "--seconds", FLIGHT_S, "--model", model_id]) == 0
        records[model_id] = json.loads(buffer.getvalue())
    return records


def test_energy_hover_cli_default_vehicle_meets_the_validation_figures(f450_records):
    record = f450_records["momentum"]
    vehicle = load_vehicle()
    assert 160.0 <= record["power_w"] <= 200.0
    assert 14.5 <= record["power_w"] / 11.1 <= 18.0
    assert 8.0 <= record["endurance_min"] <= 10.5
    assert record["rpm"] == pytest.approx(vehicle.hover_rotor_speed * 60 / (2 * np.pi), rel=0.01)
    assert record["max_position_error_m"] < 0.05
    assert record["energy"]["model"]["id"] == "momentum"
    assert record["current_a"] * record["voltage_v"] == pytest.approx(record["power_w"], rel=0.01)


def test_energy_hover_cli_models_agree_when_flown(f450_records):
    momentum, bldc = f450_records["momentum"]["power_w"], f450_records["bldc"]["power_w"]
    assert abs(bldc - momentum) / momentum < 0.10
    assert f450_records["bldc"]["energy"]["model"]["id"] == "bldc"


def test_energy_hover_cli_crazyflie(capsys):
    record = run_hover(capsys, "--vehicle", "crazyflie2")
    assert record["vehicle"] == "crazyflie2"
    assert 5.0 <= record["power_w"] <= 9.0
    assert 4.0 <= record["endurance_min"] <= 9.0


def test_energy_hover_cli_reports_bad_model_as_error(capsys):
    assert cli.main(["energy", "hover", "--seconds", FLIGHT_S, "--model", "turbine"]) == 2
    assert "known" in capsys.readouterr().err


def test_energy_hover_extrapolation_matches_tick_rate_discharge():
    """The 1 s battery-only extrapolation equals a 4 ms discharge at the same power (from 25 % charge)."""
    params = load_vehicle().battery
    pack = Battery(params, 1)
    pack.reset(0.25)
    ticks = 0
    while not pack.depleted[0]:
        pack.draw(np.array([178.0]), 0.004)
        ticks += 1
    assert time_to_cutoff(params, 0.25, 178.0) == pytest.approx(ticks * 0.004, abs=1.0)

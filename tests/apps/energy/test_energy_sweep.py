"""``formation-gym energy sweep``: level flight through the firmware at constant speeds shows the power bucket."""

import contextlib
import io
import json

import pytest

from formation_gym import cli
from formation_gym.errors import ConfigError
from formation_gym.apps.energy.sweep import fly_sweep, parse_speeds

SPEEDS = (0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 15.0)
KEYS = {"vehicle", "model", "model_version", "speed_mps", "ground_speed_mps", "mean_power_w", "mean_current_a",
        "mean_tilt_rad", "power_ratio"}


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    """One CLI sweep per module (the flight is the expensive part): its JSON lines and plot path."""
    plot = tmp_path_factory.mktemp("sweep") / "sweep.png"
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        speeds = ",".join(str(speed) for speed in SPEEDS)
        assert cli.main(["energy", "sweep", "--speeds", speeds, "--plot", str(plot)]) == 0
    return [json.loads(line) for line in buffer.getvalue().splitlines() if line.strip()], plot


def test_energy_sweep_prints_one_record_per_speed_and_writes_the_plot(sweep):
    records, plot = sweep
    assert [record["speed_mps"] for record in records] == list(SPEEDS)
    assert all(set(record) == KEYS for record in records)
    assert {record["vehicle"] for record in records} == {"thesis_f450"}
    assert {record["model"] for record in records} == {"momentum"}
    assert plot.stat().st_size > 10_000 and plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_energy_sweep_flies_level_at_the_commanded_speeds(sweep):
    records, _ = sweep
    for record in records:
        assert record["ground_speed_mps"] == pytest.approx(record["speed_mps"], abs=0.02)
    assert records[0]["power_ratio"] == 1.0  # the 0 m/s vehicle is the hover reference
    tilts = [record["mean_tilt_rad"] for record in records]
    assert tilts[0] < 1e-3 and tilts == sorted(tilts)  # the disk tilts further against more drag


def test_energy_sweep_shows_the_bucket(sweep):
    """Power falls below hover at cruise and rises past it at 15 m/s (body and rotor drag are on by default)."""
    records, _ = sweep
    powers = [record["mean_power_w"] for record in records]
    best = min(range(len(records)), key=powers.__getitem__)
    assert 2.0 < records[best]["speed_mps"] < 12.0
    assert records[best]["power_ratio"] < 0.97
    assert records[-1]["mean_power_w"] > records[0]["mean_power_w"]


@pytest.mark.parametrize("text", ["", " , ", "a,b", "3,-1", "0,31", "nan"])
def test_energy_sweep_rejects_bad_speed_lists(capsys, text):
    assert cli.main(["energy", "sweep", "--speeds", text]) == 2
    assert "speeds" in capsys.readouterr().err


def test_energy_sweep_rejects_bad_model_and_durations(capsys):
    assert cli.main(["energy", "sweep", "--speeds", "0", "--model", "turbine"]) == 2
    assert "known" in capsys.readouterr().err
    for name in ("settle_s", "average_s"):
        with pytest.raises(ConfigError, match=name):
            fly_sweep("thesis_f450", "momentum", (0.0,), **{name: 0.0})


def test_energy_sweep_parses_speed_lists():
    assert parse_speeds(" 0, 2.5,10 ") == (0.0, 2.5, 10.0)

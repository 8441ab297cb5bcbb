"""envs/MODEL.md against what it documents: its vehicle, gain, settings and sensor tables quote the
parameter files and defaults entry for entry, and its derived figures and comparison tables are what the
code and the subpackage READMEs give.

Each table of MODEL.md that is checked here follows a marker line ``<!-- model-doc: ... -->``. A rounded
number in the page must be the rounding of the exact value to the digits it shows.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Callable
from decimal import Decimal
from importlib import resources
from importlib.util import find_spec
from pathlib import Path

import pytest
import yaml

from formation_gym.envs.sensors import SensorSuite
from formation_gym.envs.world.rotors import MotorBank
from formation_gym.firmware.settings import GainSet, load_settings
from formation_gym.vehicles import VehicleParams, available_vehicles, load_vehicle
from formation_gym.vehicles.quantities import UNIT_CONVERSIONS


def package_dir(module: str) -> Path:
    """The folder of a ``formation_gym`` subpackage (where its README and data files live)."""
    spec = find_spec(module)
    assert spec is not None and spec.submodule_search_locations, module
    return Path(next(iter(spec.submodule_search_locations)))


MODEL_TEXT = (package_dir("formation_gym.envs") / "MODEL.md").read_text(encoding="utf-8")
VEHICLE_SECTIONS = ("airframe", "battery", "powertrain")
#: Written in a cell of the "in SI" column when the file already states the SI unit.
SAME_AS_STATED = "—"


def marker(name: str) -> str:
    return f"<!-- model-doc: {name} -->"


def number(text: str) -> float:
    return float(text.replace("−", "-"))


def numbers(text: str) -> tuple[float, ...]:
    """The number of a cell, or the numbers of a cell written ``[a, b, ...]``."""
    if text.startswith("["):
        return tuple(number(item) for item in text.strip("[]").split(","))
    return (number(text),)


def as_tuple(value: object) -> tuple[float, ...]:
    return tuple(float(item) for item in value) if isinstance(value, list) else (float(value),)


def shows(text: str, exact: float) -> bool:
    """Whether the decimal ``text`` is ``exact`` rounded to the digits ``text`` shows."""
    half_step = 0.5 * 10.0 ** Decimal(text.replace("−", "-")).as_tuple().exponent
    return abs(number(text) - exact) <= half_step * (1 + 1e-9)


def check_in_si(cell: str, stated_unit: str, loaded: float | tuple[float, ...], key: str) -> None:
    """The "in SI" cell: the dash when the stated unit is SI, else the loaded value and its SI unit."""
    si_unit, factor = UNIT_CONVERSIONS[stated_unit]
    if factor == 1.0:
        assert cell == SAME_AS_STATED, f"{key}: stated in SI, so its SI cell should be {SAME_AS_STATED!r}"
        return
    value_text, unit = cell.rsplit(" ", 1)
    assert unit == si_unit, key
    values = loaded if isinstance(loaded, tuple) else (loaded,)
    texts = value_text.strip("[]").split(", ")
    assert len(texts) == len(values) and all(shows(t, v) for t, v in zip(texts, values)), (key, cell, values)


def check_quotes_file(rows: list, section: dict, loaded: object, key_of: Callable[[str], str]) -> None:
    """Rows with key, value, unit, in SI and source cells quote the ``{value, unit, source}`` entries."""
    by_key = {row.cells["key"]: row.cells for row in rows}
    assert list(by_key) == [key_of(field) for field in section], "the table lists the file's entries in its order"
    for field, entry in section.items():
        cells = by_key[key_of(field)]
        assert numbers(cells["value"]) == as_tuple(entry["value"]), field
        assert cells["unit"] == entry["unit"], field
        assert cells["source"] == " ".join(str(entry["source"]).split()), field
        check_in_si(cells["in SI"], entry["unit"], getattr(loaded, field), field)


@pytest.mark.parametrize("name", available_vehicles())
def test_vehicle_table_quotes_the_vehicle_file(card_table, name: str) -> None:
    path = resources.files("formation_gym.vehicles") / "data" / f"{name}.yaml"
    document = yaml.safe_load(path.read_text(encoding="utf-8"))
    rows = card_table(MODEL_TEXT, marker(f"vehicle {name}"))
    vehicle = load_vehicle(name)
    start = 0
    for section in VEHICLE_SECTIONS:
        count = len(document[section])
        check_quotes_file(rows[start : start + count], document[section], getattr(vehicle, section),
                          lambda field, section=section: f"{section}.{field}")
        start += count
    assert start == len(rows), "no rows beyond the file's entries"


DERIVED: dict[str, Callable[[VehicleParams], float]] = {
    "weight": lambda vehicle: vehicle.weight,
    "hover_rotor_speed": lambda vehicle: vehicle.hover_rotor_speed,
    "hover_rotor_speed_rpm": lambda vehicle: vehicle.hover_rotor_speed * 60.0 / (2.0 * math.pi),
    "max_total_thrust": lambda vehicle: vehicle.max_total_thrust,
    "thrust_to_weight": lambda vehicle: vehicle.max_total_thrust / vehicle.weight,
    "rotor_disk_area": lambda vehicle: vehicle.rotor_disk_area,
    "torque_coefficient": lambda vehicle: vehicle.airframe.thrust_coefficient * vehicle.airframe.torque_to_thrust_ratio,
    "motor_lag_gain": lambda vehicle: MotorBank(vehicle, 1, load_settings().dt).lag_gain,
}


def test_derived_figures_are_what_the_code_computes(card_table) -> None:
    vehicle = load_vehicle("thesis_f450")
    rows = card_table(MODEL_TEXT, marker("derived thesis_f450"))
    assert [row.cells["quantity"] for row in rows] == list(DERIVED)
    for row in rows:
        exact = DERIVED[row.cells["quantity"]](vehicle)
        assert shows(row.cells["value"], exact), (row.cells["quantity"], row.cells["value"], exact)


def test_allocation_matrix_is_the_vehicles(card_table) -> None:
    matrix = load_vehicle("thesis_f450").thrust_to_wrench
    rows = card_table(MODEL_TEXT, marker("allocation thesis_f450"))
    assert len(rows) == 4
    for row, expected in zip(rows, matrix):
        cells = [row.cells[f"T_{rotor}"] for rotor in range(1, 5)]
        assert all(shows(cell, value) for cell, value in zip(cells, expected)), (row.cells["row"], cells, expected)


def test_gain_table_quotes_both_gain_files(card_table) -> None:
    rows = {row.cells["key"]: row.cells for row in card_table(MODEL_TEXT, marker("gains"))}
    for gain_set in GainSet:
        path = package_dir("formation_gym.firmware") / "gains" / f"{gain_set.value}.yaml"
        gains = yaml.safe_load(path.read_text(encoding="utf-8"))["gains"]
        assert list(rows) == list(gains), gain_set
        for key, entry in gains.items():
            assert number(rows[key][gain_set.value]) == float(entry["value"]), (gain_set, key)
            assert rows[key]["unit"] == entry["unit"], key


def test_settings_table_quotes_the_settings_file(card_table) -> None:
    path = package_dir("formation_gym.firmware") / "settings" / "default.yaml"
    section = yaml.safe_load(path.read_text(encoding="utf-8"))["settings"]
    rows = card_table(MODEL_TEXT, marker("settings default"))
    check_quotes_file(rows, section, load_settings("default"), lambda field: field)


def test_sensor_table_gives_the_suite_defaults(card_table) -> None:
    suite = SensorSuite()
    rows = card_table(MODEL_TEXT, marker("sensors"))
    assert [row.cells["field"] for row in rows] == [field.name for field in dataclasses.fields(SensorSuite)]
    for row in rows:
        exact = getattr(suite, row.cells["field"])
        assert shows(row.cells["in SI"], exact), (row.cells["field"], row.cells["in SI"], exact)


def table_after_header(card_table, text: str, header_start: str) -> list:
    """The rows of the Markdown table whose header line starts with ``header_start``."""
    lines = [line.strip() for line in text.splitlines()]
    index = next(i for i, line in enumerate(lines) if line.startswith(header_start))
    return card_table("\n".join(lines[index - 1 :]), lines[index - 1])


def test_level_flight_rows_are_the_energy_readmes(card_table) -> None:
    readme = (package_dir("formation_gym.envs") / "energy" / "README.md").read_text(encoding="utf-8")
    published = {row.cells["speed (m/s)"]: row.cells
                 for row in table_after_header(card_table, readme, "| speed (m/s) | ours (W) |")}
    rows = card_table(MODEL_TEXT, marker("level-flight"))
    assert len(rows) >= 3
    for row in rows:
        assert row.cells == published[row.cells["speed (m/s)"]]


TABLE_6_1_CELL = re.compile(r"(?:(?P<power>[\d.]+) W, (?P<energy>[\d.]+) Wh|- \(\w+\)); thesis (?P<thesis>[\d.]+|-)")


def test_table_6_1_summary_is_the_leaderboards(card_table) -> None:
    """The per-r̈_max ranges summarise the comparison table that the leaderboards generate from the committed
    rows; after the rows are re-flown and the leaderboards rebuilt, this names the new ranges."""
    readme = (package_dir("formation_gym.leaderboards") / "README.md").read_text(encoding="utf-8")
    heading = "**Thesis Table 6.1 re-measured: ours (mean power W, energy Wh); thesis (printed as Wh, read as mean W)**"
    grid: dict[str, dict[str, list[float]]] = {}
    for row in card_table(readme, heading):
        columns = grid.setdefault(row.cells["r̈_max m/s²"], {"power": [], "energy": [], "thesis": []})
        for mission in ("WP3", "WP4", "WP6"):
            cell = TABLE_6_1_CELL.fullmatch(row.cells[mission])
            assert cell is not None, row.cells[mission]
            for column in columns:
                if cell[column] not in (None, "-"):
                    columns[column].append(float(cell[column]))
    rows = card_table(MODEL_TEXT, marker("table-6.1"))
    assert [row.cells["r̈_max (m/s²)"] for row in rows] == list(grid)
    for row in rows:
        columns = grid[row.cells["r̈_max (m/s²)"]]
        expected = {
            "thesis: mean power (W)": f"{min(columns['thesis']):.2f}–{max(columns['thesis']):.2f}",
            "thesis: cells completed": str(len(columns["thesis"])),
            "ours: mean power (W)": f"{min(columns['power']):.2f}–{max(columns['power']):.2f}",
            "ours: energy per mission (Wh)": f"{min(columns['energy']):.3f}–{max(columns['energy']):.3f}",
            "ours: cells completed": str(len(columns["power"])),
        }
        assert {key: row.cells[key] for key in expected} == expected, row.cells["r̈_max (m/s²)"]

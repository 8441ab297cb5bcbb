"""The energy entries of a vector env's info in C (envs/native MeterColumns): the meter's own columns, bit for bit,
from one pass over its arrays, which the reader holds from its making on."""

from __future__ import annotations

import numpy as np
import pytest

from formation_gym.envs.energy import EnergyMeter, make_energy_model
from formation_gym.envs.energy.meter import INFO_KEYS
from formation_gym.envs.native._env_step import MeterColumns
from formation_gym.vehicles import load_vehicle

VEHICLE = load_vehicle()
COUNT = 5


def reader(meter: EnergyMeter) -> MeterColumns:
    return MeterColumns(meter.power_w, meter.energy_j, meter.step_start_j, meter.soc, meter.voltage_v, meter.current_a,
                        meter.depleted)


def columns(meter: EnergyMeter, columns_reader: MeterColumns) -> dict[str, np.ndarray]:
    values, depleted = np.empty((6, COUNT)), np.empty(COUNT, dtype=bool)
    columns_reader.write(values, depleted, meter.step_duration_s)
    return dict(zip(INFO_KEYS, (*values, depleted)))


def meter_arrays(meter: EnergyMeter) -> dict[str, np.ndarray]:
    return {key: np.asarray(getattr(meter, key)) for key in INFO_KEYS}


def assert_same_bits(got: dict[str, np.ndarray], expected: dict[str, np.ndarray]) -> None:
    for key in INFO_KEYS:
        assert got[key].dtype == expected[key].dtype, key
        assert got[key].tobytes() == expected[key].tobytes(), key


def test_the_columns_are_the_meters_own_entries_at_a_step_start_and_within_steps():
    meter = EnergyMeter(make_energy_model("momentum", VEHICLE), VEHICLE.battery, COUNT, 0.004)
    rng = np.random.default_rng(3)
    meter.battery.soc[:] = rng.uniform(0.05, 1.0, COUNT)  # packs at different charges, one near empty
    meter.battery.soc[1] = 0.0
    held = reader(meter)  # made once: every later read sees the meter's arrays as they are then
    assert_same_bits(columns(meter, held), meter_arrays(meter))  # before any tick: no duration, mean power 0
    for step in range(3):
        meter.start_step()
        assert meter.step_duration_s == 0.0
        assert_same_bits(columns(meter, held), meter_arrays(meter))
        for _ in range(7):
            thrust = rng.uniform(1.0, 7.0, (COUNT, 4))
            meter.update(thrust, np.sqrt(thrust / VEHICLE.airframe.thrust_coefficient), rng.normal(0.0, 3.0, (COUNT, 3)))
        assert meter.step_duration_s > 0.0
        assert_same_bits(columns(meter, held), meter_arrays(meter))
    assert meter.depleted.any() and not meter.depleted.all()  # both kinds of pack seen


def test_the_columns_refuse_arrays_of_another_layout():
    meter = EnergyMeter(make_energy_model("momentum", VEHICLE), VEHICLE.battery, COUNT, 0.004)
    held = reader(meter)
    with pytest.raises(TypeError, match="values"):
        held.write(np.empty((7, COUNT)), np.empty(COUNT, dtype=bool), 0.1)
    with pytest.raises(TypeError, match="values"):
        held.write(np.empty((6, COUNT + 1)), np.empty(COUNT, dtype=bool), 0.1)
    with pytest.raises(TypeError, match="depleted_out"):
        held.write(np.empty((6, COUNT)), np.empty(COUNT - 1, dtype=bool), 0.1)
    with pytest.raises(TypeError, match="write"):
        held.write(np.empty((6, COUNT)))
    arrays = [meter.power_w, meter.energy_j, meter.step_start_j, meter.soc, meter.voltage_v, meter.current_a,
              meter.depleted]
    with pytest.raises(TypeError, match="soc"):
        MeterColumns(*arrays[:3], meter.soc[:-1], *arrays[4:])
    with pytest.raises(TypeError, match="depleted"):
        MeterColumns(*arrays[:6], meter.depleted.astype(np.float64))
    with pytest.raises(TypeError, match="MeterColumns"):
        MeterColumns(*arrays[:6])
    unready = MeterColumns.__new__(MeterColumns)
    with pytest.raises(RuntimeError, match="not initialised"):
        unready.write(np.empty((6, COUNT)), np.empty(COUNT, dtype=bool), 0.1)
    with pytest.raises(RuntimeError, match="once"):
        held.__init__(*arrays)


def test_the_reader_keeps_the_meter_arrays_alive():
    meter = EnergyMeter(make_energy_model("momentum", VEHICLE), VEHICLE.battery, COUNT, 0.004)
    meter.battery.soc[:] = 0.5
    held, expected = reader(meter), meter_arrays(meter)
    del meter  # the reader's buffer views keep every array it reads
    got = {}
    values, depleted = np.empty((6, COUNT)), np.empty(COUNT, dtype=bool)
    held.write(values, depleted, 0.0)
    got.update(zip(INFO_KEYS, (*values, depleted)))
    assert_same_bits(got, expected)

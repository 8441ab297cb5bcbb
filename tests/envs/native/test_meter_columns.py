"""The energy entries of a vector env's info in C (envs/native meter_columns): the meter's own columns, bit for bit,
from one pass over its arrays."""

from __future__ import annotations

import numpy as np
import pytest

from formation_gym.envs.energy import EnergyMeter, make_energy_model
from formation_gym.envs.energy.meter import INFO_KEYS
from formation_gym.envs.native._env_step import meter_columns
from formation_gym.vehicles import load_vehicle

VEHICLE = load_vehicle()
COUNT = 5


def columns(meter: EnergyMeter) -> dict[str, np.ndarray]:
    values, depleted = np.empty((6, COUNT)), np.empty(COUNT, dtype=bool)
    meter_columns(
        values, depleted, meter.power_w, meter.energy_j, meter.step_start_j, meter.step_duration_s, meter.soc,
        meter.voltage_v, meter.current_a, meter.depleted,
    )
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
    assert_same_bits(columns(meter), meter_arrays(meter))  # before any tick: no duration, mean power 0
    for step in range(3):
        meter.start_step()
        assert meter.step_duration_s == 0.0
        assert_same_bits(columns(meter), meter_arrays(meter))
        for _ in range(7):
            thrust = rng.uniform(1.0, 7.0, (COUNT, 4))
            meter.update(thrust, np.sqrt(thrust / VEHICLE.airframe.thrust_coefficient), rng.normal(0.0, 3.0, (COUNT, 3)))
        assert meter.step_duration_s > 0.0
        assert_same_bits(columns(meter), meter_arrays(meter))
    assert meter.depleted.any() and not meter.depleted.all()  # both kinds of pack seen


def test_the_columns_refuse_arrays_of_another_layout():
    meter = EnergyMeter(make_energy_model("momentum", VEHICLE), VEHICLE.battery, COUNT, 0.004)
    inputs = (meter.power_w, meter.energy_j, meter.step_start_j, 0.1, meter.soc, meter.voltage_v, meter.current_a,
              meter.depleted)
    with pytest.raises(TypeError, match="values"):
        meter_columns(np.empty((7, COUNT)), np.empty(COUNT, dtype=bool), *inputs)
    with pytest.raises(TypeError, match="depleted_out"):
        meter_columns(np.empty((6, COUNT)), np.empty(COUNT - 1, dtype=bool), *inputs)
    with pytest.raises(TypeError, match="soc"):
        meter_columns(np.empty((6, COUNT)), np.empty(COUNT, dtype=bool), *inputs[:4], meter.soc[:-1], *inputs[5:])
    with pytest.raises(TypeError, match="meter_columns"):
        meter_columns(np.empty((6, COUNT)))

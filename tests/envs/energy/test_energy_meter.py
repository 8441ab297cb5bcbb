"""The energy meter: additivity, reset, per-vehicle info, input checks."""

import ctypes
import json

import numpy as np
import pytest

from formation_gym.errors import EnergyModelError, NonFiniteInputError
from formation_gym.vehicles import load_vehicle
from formation_gym.envs.energy import EnergyMeter, make_energy_model
from formation_gym.envs.energy.meter import INFO_KEYS
from formation_gym.envs.world.states import PACKED_WIDTH, STATE_FIELDS

VEHICLE = load_vehicle()
DT = 0.004


def make_meter(count=1, model_id="momentum"):
    return EnergyMeter(make_energy_model(model_id, VEHICLE), VEHICLE.battery, count, DT)


def random_ticks(count, ticks, seed=11):
    rng = np.random.default_rng(seed)
    thrust = rng.uniform(2.0, 6.0, (ticks, count, 4))
    speed = np.sqrt(thrust / VEHICLE.airframe.thrust_coefficient)
    air = rng.normal(0.0, 2.0, (ticks, count, 3))
    return thrust, speed, air


def test_energy_meter_energy_is_the_rectangle_sum_of_power():
    meter = make_meter(2)
    thrust, speed, air = random_ticks(2, 200)
    total = np.zeros(2)
    previous = np.zeros(2)
    for k in range(200):
        meter.update(thrust[k], speed[k], air[k])
        total += meter.power_w * DT
        assert np.all(meter.energy_wh >= previous)
        previous = meter.energy_wh.copy()
    np.testing.assert_allclose(meter.energy_wh, total / 3600.0, rtol=1e-12)
    assert meter.ticks == 200


def test_energy_meter_is_additive_over_episode_parts():
    thrust, speed, air = random_ticks(1, 120)
    whole = make_meter()
    for k in range(120):
        whole.update(thrust[k], speed[k], air[k])
    first, second = make_meter(), make_meter()
    for k in range(60):
        first.update(thrust[k], speed[k], air[k])
    second.reset(soc=float(first.soc[0]))
    for k in range(60, 120):
        second.update(thrust[k], speed[k], air[k])
    assert first.energy_wh[0] + second.energy_wh[0] == pytest.approx(whole.energy_wh[0], rel=1e-12)
    assert second.soc[0] == pytest.approx(whole.soc[0], abs=1e-12)


def test_energy_meter_info_dict_and_reset():
    meter = make_meter(3)
    thrust, speed, air = random_ticks(3, 5)
    for k in range(5):
        meter.update(thrust[k], speed[k], air[k])
    infos = meter.infos()
    keys = {"power_w", "mean_power_w", "energy_wh", "soc", "voltage_v", "current_a", "depleted"}
    assert [set(info) for info in infos] == [keys] * 3
    assert infos[1]["power_w"] == meter.power_w[1] and infos[2]["soc"] < 1.0
    assert infos[0]["voltage_v"] * infos[0]["current_a"] == pytest.approx(infos[0]["power_w"], rel=1e-12)
    # info(i) and infos()[i] hold the same values under the keys of INFO_KEYS, in its order (bit for bit).
    for vehicle, info in enumerate(infos):
        assert tuple(meter.info(vehicle)) == INFO_KEYS == tuple(info)
        assert [repr(value) for value in meter.info(vehicle).values()] == [repr(value) for value in info.values()]
    meter.reset()
    expected = {"power_w": 0.0, "mean_power_w": 0.0, "energy_wh": 0.0, "soc": 1.0, "current_a": 0.0, "depleted": False}
    assert meter.info(0) == {**expected, "voltage_v": pytest.approx(12.6)}


def test_energy_meter_mean_power_is_the_energy_of_the_step_over_its_duration():
    # Arrange: 7 ticks, then a step of 10 ticks started after them
    meter = make_meter(2)
    thrust, speed, air = random_ticks(2, 17, seed=5)
    for k in range(7):
        meter.update(thrust[k], speed[k], air[k])
    assert [info["mean_power_w"] for info in meter.infos()] == meter.mean_power_w.tolist()  # since reset
    before = meter.energy_wh.copy()
    meter.start_step()
    assert meter.info(1)["mean_power_w"] == 0.0  # no tick in the step yet
    # Act
    powers = []
    for k in range(7, 17):
        meter.update(thrust[k], speed[k], air[k])
        powers.append(meter.power_w.copy())
    # Assert: the mean of the ticks' powers, and the step's energy back from it
    infos = meter.infos()
    np.testing.assert_allclose([info["mean_power_w"] for info in infos], np.mean(powers, axis=0), rtol=1e-12)
    assert infos[1]["mean_power_w"] != infos[1]["power_w"]
    for vehicle, info in enumerate(infos):
        assert meter.info(vehicle) == info
        assert info["mean_power_w"] * 10 * DT / 3600.0 == pytest.approx(info["energy_wh"] - before[vehicle], rel=1e-12)


def test_energy_meter_vectorised_equals_separate_meters():
    thrust, speed, air = random_ticks(4, 50)
    together = make_meter(4, "bldc")
    alone = [make_meter(1, "bldc") for _ in range(4)]
    for k in range(50):
        together.update(thrust[k], speed[k], air[k])
        for i, meter in enumerate(alone):
            meter.update(thrust[k, i : i + 1], speed[k, i : i + 1], air[k, i : i + 1])
    np.testing.assert_allclose(together.energy_wh, [meter.energy_wh[0] for meter in alone], rtol=1e-13)
    np.testing.assert_allclose(together.soc, [meter.soc[0] for meter in alone], rtol=1e-13)


def packed_rows(thrust, speed, air):
    """(N, 24) packed state rows holding only the rotor thrusts, rotor speeds and body airspeed."""
    rows = np.zeros((len(thrust), PACKED_WIDTH))
    rows[:, STATE_FIELDS["rotor_thrusts"]] = thrust
    rows[:, STATE_FIELDS["rotor_speeds"]] = speed
    rows[:, STATE_FIELDS["airspeed_body"]] = air
    return rows


def meter_tick(meter, kernel_meter, rows):
    """One C tick of ``kernel_meter`` (a struct of ``meter``) on ``rows``: the index it refused, or -1."""
    return meter._kernel.fge_meter_tick(ctypes.byref(kernel_meter), np.ascontiguousarray(rows).ctypes.data)


def test_energy_meter_groups_are_accounted_as_meters_of_their_own():
    # Arrange: three groups of one; vehicle 1 flies nearly axially (mu below the edgewise threshold), the others
    # edgewise, so a fleet-wide Glauert decision would change vehicle 1's power
    thrust, speed, air = random_ticks(3, 30)
    air[:, 1, :2] = 3e-6
    grouped_meter, fleet = make_meter(3), make_meter(3)
    grouped = grouped_meter.group_kernel_meter(1)
    alone = [make_meter() for _ in range(3)]
    # Act
    for k in range(30):
        rows = packed_rows(thrust[k], speed[k], air[k])
        assert meter_tick(grouped_meter, grouped, rows) == -1
        meter_tick(fleet, fleet.kernel_meter, rows)
        for i, meter in enumerate(alone):
            meter_tick(meter, meter.kernel_meter, rows[i : i + 1])
    # Assert: bit for bit each group's own meter, and not the fleet's
    for values in ("energy_wh", "soc", "power_w"):
        np.testing.assert_array_equal(getattr(grouped_meter, values), [getattr(m, values)[0] for m in alone])
    assert grouped_meter.energy_wh[1] != fleet.energy_wh[1]


@pytest.mark.parametrize("group_size", [1, 2])
def test_energy_meter_runs_of_edgewise_groups_are_accounted_as_meters_of_their_own(group_size):
    # Arrange: eight vehicles, all edgewise but the fourth (nearly axial), so that runs of consecutive edgewise
    # groups (iterated as one range) sit around an axial one
    thrust, speed, air = random_ticks(8, 20)
    air[:, 3, :2] = 3e-6
    meter = make_meter(8)
    grouped = meter.group_kernel_meter(group_size)
    alone = [make_meter(group_size) for _ in range(8 // group_size)]
    # Act
    for k in range(20):
        rows = packed_rows(thrust[k], speed[k], air[k])
        assert meter_tick(meter, grouped, rows) == -1
        for g, own in enumerate(alone):
            meter_tick(own, own.kernel_meter, rows[g * group_size : (g + 1) * group_size])
    # Assert: bit for bit each group's own meter
    for values in ("energy_wh", "soc", "power_w"):
        np.testing.assert_array_equal(getattr(meter, values), np.concatenate([getattr(m, values) for m in alone]))


def test_energy_meter_groups_after_a_refused_vehicle_are_not_accounted():
    thrust, speed, air = random_ticks(4, 1)
    meter = make_meter(4)
    grouped = meter.group_kernel_meter(2)
    thrust[0, 3, 1] = np.nan  # vehicle 3, in the second group
    assert meter_tick(meter, grouped, packed_rows(thrust[0], speed[0], air[0])) == 3
    assert np.all(meter.energy_wh[:2] > 0.0)
    np.testing.assert_array_equal(meter.energy_wh[2:], 0.0)
    np.testing.assert_array_equal(meter.soc[2:], 1.0)


def test_energy_meter_rejects_bad_inputs():
    meter = make_meter(2)
    with pytest.raises(EnergyModelError, match="rotor_speeds"):
        meter.update(np.ones((2, 4)), np.ones((1, 4)), np.zeros((2, 3)))
    air = np.zeros((2, 3))
    air[1, 2] = np.nan
    with pytest.raises(NonFiniteInputError):
        meter.update(np.ones((2, 4)), np.ones((2, 4)), air)
    with pytest.raises(EnergyModelError, match="dt"):
        EnergyMeter(meter.model, VEHICLE.battery, 1, 0.0)
    with pytest.raises(EnergyModelError, match="num_vehicles"):
        EnergyMeter(meter.model, VEHICLE.battery, 0, DT)


def test_energy_meter_describe_is_a_json_recipe():
    record = json.loads(json.dumps(make_meter().describe()))
    assert record["model"]["id"] == "momentum" and record["dt_s"] == DT
    assert record["battery"]["capacity"] == VEHICLE.battery.capacity

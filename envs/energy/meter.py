"""The energy meter: one power model and one battery per vehicle, integrated at the controller rate.

Each control tick (dt = 4 ms in the thesis, thesis ch. 4 and ch. 6, Algorithm 4) the meter
takes the rotor state of N vehicles, asks its power model for the electrical
power P_k (N,) W at the battery terminals, draws it from the batteries and
integrates by the rectangle rule, as the thesis did:

    E_k = E_{k-1} + P_k dt        (J; reported in Wh = J / 3600)

so energy is additive over ticks and never decreases (P_k >= 0). Envs put
:meth:`EnergyMeter.info` into each step's ``info`` and end the episode of a
vehicle whose battery is :attr:`EnergyMeter.depleted`.

An agent step spans several ticks (10 at 25 Hz); :meth:`EnergyMeter.start_step`
marks its start, and ``mean_power_w`` is the mean power over the ticks since,

    P_mean = (E - E_start) / (n dt)        (W; 0 before any tick)

so that the sum of ``mean_power_w`` times each step's duration is the energy to
rounding, where the last tick's ``power_w`` integrated at the agent rate is not.
"""

from __future__ import annotations

import ctypes
from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np

from formation_gym.errors import EnergyModelError, NonFiniteInputError
from formation_gym.vehicles.powertrain import BatteryParams

from formation_gym.envs.energy import kernel
from formation_gym.envs.energy.battery import SECONDS_PER_HOUR, Battery
from formation_gym.envs.energy.models import EnergyModel
from formation_gym.envs.world.states import PACKED_WIDTH, STATE_FIELDS

#: The energy entries of an env's ``info``, per vehicle: W (last tick), W (mean over the agent step), Wh, 1,
#: V, A, bool.
INFO_KEYS = ("power_w", "mean_power_w", "energy_wh", "soc", "voltage_v", "current_a", "depleted")


def info_entries(
    power_w: float, mean_power_w: float, energy_wh: float, soc: float, voltage_v: float, current_a: float,
    depleted: bool,
) -> dict[str, float | bool]:
    """One vehicle's energy ``info`` entries under :data:`INFO_KEYS` (a dict display: the fastest way to make
    one per vehicle and step)."""
    return {
        "power_w": power_w, "mean_power_w": mean_power_w, "energy_wh": energy_wh, "soc": soc, "voltage_v": voltage_v,
        "current_a": current_a, "depleted": depleted,
    }


class RotorStates(Protocol):
    """The fields of the world's ``VehicleStates`` that the meter reads."""

    rotor_thrusts: np.ndarray
    rotor_speeds: np.ndarray
    airspeed_body: np.ndarray


class EnergyMeter:
    """Power, energy, charge, voltage and current of N vehicles, per control tick.

    Args:
        model: A power model (:func:`~formation_gym.envs.energy.registry.make_energy_model`).
        battery: The vehicle file's battery section (one identical pack per vehicle).
        num_vehicles: N >= 1.
        dt: Control period, s (0.004 for the thesis controller).

    Raises:
        EnergyModelError: On N < 1 or dt <= 0.
    """

    def __init__(self, model: EnergyModel, battery: BatteryParams, num_vehicles: int, dt: float) -> None:
        if not (isinstance(num_vehicles, (int, np.integer)) and num_vehicles >= 1):
            raise EnergyModelError("num_vehicles", num_vehicles, "must be an integer >= 1")
        if not (np.isfinite(dt) and dt > 0.0):
            raise EnergyModelError("dt", dt, "must be a finite period > 0 s")
        self.model = model
        self.dt = float(dt)
        self.num_vehicles = int(num_vehicles)
        self.battery = Battery(battery, self.num_vehicles)
        self._rotor_shape = (self.num_vehicles, 4)
        self._air_shape = (self.num_vehicles, 3)
        self._energy_j = np.zeros(self.num_vehicles)
        self._step_start_j = np.zeros(self.num_vehicles)  # energy at the step's start, J
        self._step_start_ticks = 0
        self._power = np.zeros(self.num_vehicles)
        self._new_power = np.zeros(self.num_vehicles)
        # Data addresses for the kernel, made once: these arrays are never replaced.
        self._addresses = tuple(kernel.address(array) for array in (self._new_power, self._power, self._energy_j))
        self._kernel = kernel.load_kernel()
        self._work = np.zeros((kernel.ROWS, 4 * self.num_vehicles))
        self._group_work: list[np.ndarray] = []  # the work rows of group_kernel_meter's meters
        battery_state = (self.battery.soc, self.battery.voltage, self.battery.current, self.battery.depleted)
        self.kernel_meter = kernel.MeterStruct(
            ctypes.addressof(model.power_kernel.params), ctypes.addressof(self.battery.kernel_params),
            self.num_vehicles, self.num_vehicles, self.dt,  # n, and one group of n
            STATE_FIELDS["rotor_thrusts"].start, STATE_FIELDS["rotor_speeds"].start,
            STATE_FIELDS["airspeed_body"].start, PACKED_WIDTH,
            *(array.ctypes.data for array in (self._work, self._new_power, self._power, self._energy_j, *battery_state)),
        )
        """The meter as the kernel sees it (``fge_meter``): the world's C tick loop accounts ticks through it."""
        self._kernel_meter_ref = ctypes.byref(self.kernel_meter)
        self.ticks = 0

    def group_kernel_meter(self, group_size: int) -> kernel.MeterStruct:
        """:attr:`kernel_meter` in vehicle groups of ``group_size`` (which divides N), with its own work rows: the
        tick loop accounts each group as by a meter of the group alone (the envs of a vector env), so whatever the
        power model decides for a whole fleet (the Glauert iteration runs for every rotor once one is edgewise) is
        decided per group, and a refused vehicle stops the accounting at its group. Keep the meter alive while it
        is used."""
        work = np.zeros((kernel.ROWS, 4 * self.num_vehicles))
        self._group_work.append(work)
        meter = kernel.MeterStruct.from_buffer_copy(self.kernel_meter)
        meter.group_size, meter.work = group_size, work.ctypes.data
        return meter

    def reset(self, soc: float = 1.0, vehicles: Sequence[int] | None = None) -> None:
        """Start a new episode: energy 0, power 0 (mean power too), batteries at ``soc``; for every vehicle, or
        only for those of ``vehicles`` (indices: the others' accounts run on, and the tick count with them)."""
        if vehicles is None:
            self._energy_j.fill(0.0)
            self._step_start_j.fill(0.0)
            self._step_start_ticks = 0
            self._power.fill(0.0)
            self.battery.reset(soc)
            self.ticks = 0
            return
        indices = [int(index) for index in vehicles]
        self._energy_j[indices] = 0.0
        self._power[indices] = 0.0
        self._step_start_j[indices] = 0.0
        self.battery.reset(soc, indices)

    def start_step(self) -> None:
        """Start an agent step: ``mean_power_w`` is over the ticks accounted from here on."""
        np.copyto(self._step_start_j, self._energy_j)
        self._step_start_ticks = self.ticks

    def update(self, rotor_thrusts: np.ndarray, rotor_speeds: np.ndarray, airspeed_body: np.ndarray) -> None:
        """Account one control tick of length ``dt``.

        Args:
            rotor_thrusts: (N, 4) N.
            rotor_speeds: (N, 4) rad/s.
            airspeed_body: (N, 3) vehicle velocity relative to the air, body FLU, m/s.

        Raises:
            EnergyModelError: On an array of the wrong shape.
            NonFiniteInputError: When the inputs give a non-finite power.
        """
        rotor_shape = self._rotor_shape
        if rotor_thrusts.shape != rotor_shape or rotor_speeds.shape != rotor_shape or airspeed_body.shape != self._air_shape:
            for name, array, shape in (
                ("rotor_thrusts", rotor_thrusts, rotor_shape),
                ("rotor_speeds", rotor_speeds, rotor_shape),
                ("airspeed_body", airspeed_body, self._air_shape),
            ):
                if array.shape != shape:
                    raise EnergyModelError(name, array.shape, f"must have shape {shape}")
        self._new_power[:] = self.model.electrical_power(rotor_thrusts, rotor_speeds, airspeed_body)
        bad = self._kernel.fge_meter_account(
            self.battery.kernel_params_ref, self.num_vehicles, self._addresses[0], self.dt, *self._addresses[1:],
            *self.battery.state_addresses,
        )
        if bad >= 0:
            raise NonFiniteInputError("rotor state (thrusts, speeds, airspeed)", self._new_power.copy())
        self.ticks += 1

    def update_states(self, states: RotorStates) -> None:
        """:meth:`update` from the world's ``VehicleStates`` (or anything with its rotor fields).

        A ``VehicleStates`` is accounted in one kernel call on its packed rows."""
        packed = getattr(states, "packed", None)
        if packed is None or packed.shape != (self.num_vehicles, PACKED_WIDTH) or not packed.flags.c_contiguous:
            self.update(states.rotor_thrusts, states.rotor_speeds, states.airspeed_body)
            return
        if self._kernel.fge_meter_tick(self._kernel_meter_ref, packed.ctypes.data) >= 0:
            raise NonFiniteInputError("rotor state (thrusts, speeds, airspeed)", self._new_power.copy())
        self.ticks += 1

    def count_ticks(self, ticks: int) -> None:
        """Record ``ticks`` ticks that C code accounted through :attr:`kernel_meter`."""
        self.ticks += ticks

    @property
    def power_w(self) -> np.ndarray:
        """(N,) electrical power at the battery terminals in the last tick, W."""
        return self._power

    @property
    def mean_power_w(self) -> np.ndarray:
        """(N,) mean electrical power over the ticks since :meth:`start_step`, W (energy drawn / their duration;
        0 before any)."""
        duration = self.step_duration_s
        return (self._energy_j - self._step_start_j) / duration if duration > 0.0 else np.zeros(self.num_vehicles)

    @property
    def step_start_j(self) -> np.ndarray:
        """(N,) energy drawn at :meth:`start_step`, J: the meter's own array (read it, do not write it)."""
        return self._step_start_j

    @property
    def step_duration_s(self) -> float:
        """Seconds accounted since :meth:`start_step`."""
        return (self.ticks - self._step_start_ticks) * self.dt

    @property
    def energy_j(self) -> np.ndarray:
        """(N,) electrical energy drawn since reset, J: the meter's own array, updated in place each tick (read
        it, do not write it)."""
        return self._energy_j

    @property
    def energy_wh(self) -> np.ndarray:
        """(N,) electrical energy drawn since reset, Wh."""
        return self._energy_j / SECONDS_PER_HOUR

    @property
    def soc(self) -> np.ndarray:
        """(N,) state of charge, 1 full."""
        return self.battery.soc

    @property
    def voltage_v(self) -> np.ndarray:
        """(N,) battery terminal voltage, V."""
        return self.battery.voltage

    @property
    def current_a(self) -> np.ndarray:
        """(N,) battery current, A."""
        return self.battery.current

    @property
    def depleted(self) -> np.ndarray:
        """(N,) bool: the battery has reached its usable-energy or voltage cut-off (latched)."""
        return self.battery.depleted

    def info(self, vehicle: int) -> dict[str, float | bool]:
        """The ``info`` entries of one vehicle: power_w, mean_power_w, energy_wh, soc, voltage_v, current_a,
        depleted (:data:`INFO_KEYS`, in that order)."""
        battery = self.battery
        energy_j = float(self._energy_j[vehicle])
        duration = self.step_duration_s
        mean_power = (energy_j - float(self._step_start_j[vehicle])) / duration if duration > 0.0 else 0.0
        return info_entries(
            float(self._power[vehicle]), mean_power, energy_j / SECONDS_PER_HOUR, float(battery.soc[vehicle]),
            float(battery.voltage[vehicle]), float(battery.current[vehicle]), bool(battery.depleted[vehicle]),
        )

    def infos(self) -> list[dict[str, float | bool]]:
        """:meth:`info` for every vehicle, in order."""
        battery = self.battery
        duration = self.step_duration_s
        columns = zip(
            self._power.tolist(), self._energy_j.tolist(), self._step_start_j.tolist(), battery.soc.tolist(),
            battery.voltage.tolist(), battery.current.tolist(), battery.depleted.tolist(),
        )
        # One pass, no column lists in between: this runs every step for every vehicle.
        return [
            info_entries(
                power, (joules - start) / duration if duration > 0.0 else 0.0, joules / SECONDS_PER_HOUR, soc, volts,
                amps, depleted,
            )
            for power, joules, start, soc, volts, amps, depleted in columns
        ]

    def describe(self) -> dict[str, Any]:
        """The energy recipe for a result file: model id/version/params, battery params and dt."""
        params = self.battery.params
        return {
            "model": self.model.describe(),
            "battery": {name: getattr(params, name) for name in params.__dataclass_fields__},
            "dt_s": self.dt,
            "integration": "rectangle",
        }

"""``formation-gym energy hover``: fly one vehicle in a hover and report its power, current, rpm and endurance.

The hover is flown, not computed, on the envs' flight stack in their default
world (:mod:`~formation_gym.apps.energy.flights`): the C flight controller
holds the vehicle in its position-hold mode at
:data:`~formation_gym.apps.energy.flights.HOVER_ALTITUDE`, and the
:class:`~formation_gym.envs.energy.meter.EnergyMeter` integrates every tick.
After :data:`SETTLE_S` the figures are averaged over the rest of the flight.

Endurance: by default the flight goes on until the battery reaches its
usable-energy (or voltage) cut-off and the flown time is reported. With
``seconds`` the flight stops early and the same battery model is run on, at
the flown mean power, in :data:`EXTRAPOLATION_STEP_S` steps from the charge
left to the cut-off (the hover is steady, so this matches the flown figure to
about 0.1 %; the current still rises as the voltage falls).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
from typing import Any

import numpy as np

from formation_gym.errors import ConfigError
from formation_gym.firmware import ArmRequest, Mode
from formation_gym.vehicles import VehicleParams
from formation_gym.vehicles.powertrain import BatteryParams

from formation_gym.envs.energy.battery import Battery
from formation_gym.apps.energy.flights import HOVER_ALTITUDE, check_status, energy_stack
from formation_gym.envs.energy.meter import EnergyMeter

#: Flight time before the averaging starts (position-hold transient), s.
SETTLE_S = 1.0

#: A flight to the cut-off that lasts longer than this is reported as an error, s.
MAX_FLIGHT_S = 3600.0

#: Step of the battery-only extrapolation to the cut-off, s.
EXTRAPOLATION_STEP_S = 1.0

#: Uplink silence triggers the firmware failsafe, so a fresh packet is sent at this period, s
#: (the thesis reference update period, ch. 4).
UPLINK_PERIOD_S = 0.04


@dataclasses.dataclass(frozen=True)
class HoverResult:
    """What one hover flight measured (means over the flight after :data:`SETTLE_S`).

    Attributes:
        power_w: Electrical power at the battery terminals, W.
        current_a: Battery current, A.
        voltage_v: Battery terminal voltage, V.
        rpm: Rotor speed, mean of the four rotors, rev/min.
        endurance_min: Hover time from full to the battery cut-off, min.
        endurance_method: ``"flown_to_cutoff"`` or ``"extrapolated"``.
        flown_s: Simulated flight time, s.
        energy_wh: Energy drawn during the flight, Wh.
        max_position_error_m: Largest distance from the hover point after settling, m.
    """

    power_w: float
    current_a: float
    voltage_v: float
    rpm: float
    endurance_min: float
    endurance_method: str
    flown_s: float
    energy_wh: float
    max_position_error_m: float


def time_to_cutoff(battery: BatteryParams, soc: float, power_w: float, step_s: float = EXTRAPOLATION_STEP_S) -> float:
    """Seconds until a pack at ``soc`` reaches its cut-off while delivering a constant ``power_w``.

    Raises:
        ConfigError: When the cut-off is not reached within :data:`MAX_FLIGHT_S`.
    """
    pack = Battery(battery, 1)
    pack.reset(soc)
    power = np.array([power_w])
    elapsed = 0.0
    while not pack.depleted[0]:
        if elapsed > MAX_FLIGHT_S:
            raise ConfigError("power_w", power_w, f"battery not empty after {MAX_FLIGHT_S} s")
        pack.draw(power, step_s)
        elapsed += step_s
    return elapsed


def fly_hover(
    vehicle: str, model_id: str, *, backend: str = "pybullet", seconds: float | None = None
) -> tuple[HoverResult, EnergyMeter, VehicleParams]:
    """Fly a position-hold hover and meter it (module docstring).

    Args:
        vehicle: Vehicle name or YAML path.
        model_id: Energy model id (:class:`~formation_gym.envs.energy.models.EnergyModelId` value).
        backend: Physics backend name.
        seconds: Fly this long and extrapolate the endurance; ``None`` flies to the cut-off.

    Returns:
        The result, the meter it was read from and the vehicle flown.

    Raises:
        ConfigError: On ``seconds`` <= :data:`SETTLE_S`, or a flight that never reaches the cut-off.
        FormationGymError: When the controller reports an error status or a crash.
    """
    if seconds is not None and not seconds > SETTLE_S:
        raise ConfigError("seconds", seconds, f"must exceed the {SETTLE_S} s settling time")
    target = np.array([[0.0, 0.0, HOVER_ALTITUDE]])
    stack = energy_stack(vehicle, model_id, target, backend=backend)
    try:
        meter, dt = stack.meter, stack.dt
        stack.controller.command(Mode.POSITION_HOLD, arm=ArmRequest.ARM)
        settle_ticks = round(SETTLE_S / dt)
        uplink_ticks = max(1, round(UPLINK_PERIOD_S / dt))
        limit_ticks = round((seconds if seconds is not None else MAX_FLIGHT_S) / dt)
        sums = np.zeros(4)  # power, current, voltage, rotor speed
        worst_error = 0.0
        tick = 0
        while tick < limit_ticks and not (seconds is None and meter.depleted[0]):
            if tick and tick % uplink_ticks == 0:
                stack.controller.mark_fresh()
            stack.run(1)
            check_status(stack, tick)
            tick += 1
            if tick > settle_ticks:
                states = stack.states
                sums += (meter.power_w[0], meter.current_a[0], meter.voltage_v[0], states.rotor_speeds[0].mean())
                worst_error = max(worst_error, float(np.linalg.norm(states.position[0] - target[0])))
    finally:
        stack.close()
    flown_s = tick * dt
    flown = stack.vehicle
    if seconds is None and not meter.depleted[0]:
        raise ConfigError("seconds", None, f"hover did not reach the battery cut-off within {MAX_FLIGHT_S} s")
    power, current, voltage, speed = sums / (tick - settle_ticks)
    if seconds is None:
        endurance_s, method = flown_s, "flown_to_cutoff"
    else:
        endurance_s = flown_s + time_to_cutoff(flown.battery, float(meter.soc[0]), float(power))
        method = "extrapolated"
    result = HoverResult(
        power_w=float(power),
        current_a=float(current),
        voltage_v=float(voltage),
        rpm=float(speed * 60.0 / (2.0 * math.pi)),
        endurance_min=float(endurance_s / 60.0),
        endurance_method=method,
        flown_s=float(flown_s),
        energy_wh=float(meter.energy_wh[0]),
        max_position_error_m=worst_error,
    )
    return result, meter, flown


def hover_record(vehicle: VehicleParams, result: HoverResult, meter: EnergyMeter, backend: str) -> dict[str, Any]:
    """The JSON object the CLI prints: the results, the vehicle, the controller and the energy recipe."""
    return {
        "vehicle": vehicle.name,
        **dataclasses.asdict(result),
        "usable_fraction": vehicle.battery.usable_fraction,
        "nominal_energy_wh": vehicle.battery.nominal_energy_wh,
        "backend": backend,
        "controller": "firmware position hold",
        "energy": meter.describe(),
    }


def main(args: argparse.Namespace) -> int:
    """CLI entry: ``args.vehicle``, ``args.model``, ``args.backend``, ``args.seconds``; prints one JSON object."""
    result, meter, vehicle = fly_hover(args.vehicle, args.model, backend=args.backend, seconds=args.seconds)
    print(json.dumps(hover_record(vehicle, result, meter, args.backend)))
    return 0

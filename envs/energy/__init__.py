"""Energy and battery: electrical power, energy, state of charge, voltage and current every control tick.

Data flow: vehicle parameters (``powertrain``, ``battery`` sections) and the
rotor state of N vehicles (thrusts, speeds, body airspeed) -> a power model ->
a battery -> :class:`EnergyMeter`. See README.md beside this file for the
equations, each parameter's source and the models' limits.

Where each part lives:

* the power models: ``models.py`` (the contract every model meets: :class:`EnergyModelId`,
  :class:`EnergyModel`), ``registry.py`` (:func:`make_energy_model`: id -> model), ``momentum.py`` and
  ``bldc.py`` (the two models), ``rotor_power.py`` (their shared shaft-to-electrical arithmetic) and
  ``inflow.py`` (rotor inflow and the air parameters they share);
* the battery: ``battery.py``; the per-tick accounting of N vehicles: ``meter.py``;
* the C library all of them run on, and its ctypes mirrors (``*Struct``): ``kernel.py``.

Example:
    >>> import numpy as np
    >>> from formation_gym.vehicles import load_vehicle
    >>> from formation_gym.envs.energy import EnergyMeter, make_energy_model
    >>> vehicle = load_vehicle()
    >>> meter = EnergyMeter(make_energy_model("momentum", vehicle), vehicle.battery, num_vehicles=1, dt=0.004)
    >>> hover_speed = vehicle.hover_rotor_speed
    >>> thrust = np.full((1, 4), vehicle.weight / 4)
    >>> meter.update(thrust, np.full((1, 4), hover_speed), np.zeros((1, 3)))
    >>> sorted(meter.info(0))
    ['current_a', 'depleted', 'energy_wh', 'mean_power_w', 'power_w', 'soc', 'voltage_v']
"""

from formation_gym.envs.energy.battery import Battery
from formation_gym.envs.energy.bldc import BldcModel, BldcParams, MotorOperatingPoint
from formation_gym.envs.energy.inflow import ISA_AIR_DENSITY, AeroParams, inflow_power_ratio
from formation_gym.envs.energy.meter import EnergyMeter, RotorStates
from formation_gym.envs.energy.models import DEFAULT_ENERGY_MODEL, EnergyModel, EnergyModelId
from formation_gym.envs.energy.momentum import MomentumModel, MomentumParams
from formation_gym.envs.energy.registry import make_energy_model

__all__ = [
    "DEFAULT_ENERGY_MODEL",
    "ISA_AIR_DENSITY",
    "AeroParams",
    "Battery",
    "BldcModel",
    "BldcParams",
    "EnergyMeter",
    "EnergyModel",
    "EnergyModelId",
    "MomentumModel",
    "MomentumParams",
    "MotorOperatingPoint",
    "RotorStates",
    "inflow_power_ratio",
    "make_energy_model",
]

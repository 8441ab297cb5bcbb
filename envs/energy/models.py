"""The power-model contract: rotor state in, electrical power at the battery out (the registry is in ``registry.py``).

A power model turns, for N vehicles at one control tick, the rotor thrusts
(N, 4) N, rotor speeds (N, 4) rad/s and body-frame airspeed (N, 3) m/s (FLU)
into the electrical power each vehicle draws from its battery terminals,
(N,) W. Models take plain arrays, so they do not depend on the physics world.

Every model has an ``id`` and a frozen ``params`` dataclass; ``describe()``
returns both (and the model version) for result files: energy figures from
different models, or from one model with different parameters, are not
comparable.
"""

from __future__ import annotations

import dataclasses
import enum
from typing import TYPE_CHECKING, Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from formation_gym.errors import EnergyModelError
from formation_gym.vehicles import VehicleParams

from formation_gym.envs.energy.inflow import AeroParams

if TYPE_CHECKING:
    from formation_gym.envs.energy.rotor_power import RotorPower


class EnergyModelId(enum.Enum):
    """The shipped power models (also the CLI's ``--model`` choices)."""

    MOMENTUM = "momentum"
    """Momentum theory / figure of merit / fixed motor and ESC efficiencies (default)."""
    BLDC = "bldc"
    """Rotor torque from k_M through a brushless DC motor model (K_v, R, I_0) and an ESC efficiency."""


DEFAULT_ENERGY_MODEL = EnergyModelId.MOMENTUM


@runtime_checkable
class EnergyModel(Protocol):
    """What the :class:`~formation_gym.envs.energy.meter.EnergyMeter` needs from a power model."""

    id: ClassVar[EnergyModelId]
    version: ClassVar[int]
    params: Any

    def electrical_power(
        self, rotor_thrusts: np.ndarray, rotor_speeds: np.ndarray, airspeed_body: np.ndarray
    ) -> np.ndarray:
        """Power each vehicle draws at its battery terminals, (N,) W, >= 0.

        Args:
            rotor_thrusts: (N, 4) N.
            rotor_speeds: (N, 4) rad/s.
            airspeed_body: (N, 3) vehicle velocity relative to the air, body FLU, m/s.
        """
        ...

    def describe(self) -> dict[str, Any]:
        """``{"id", "version", "params"}`` for result files (plain JSON types)."""
        ...

    @property
    def power_kernel(self) -> RotorPower:
        """The model's constants as the energy kernel (``fg_energy.c``) evaluates them."""
        ...


def describe_model(model: EnergyModel) -> dict[str, Any]:
    """The record a result file stores for ``model``: id, version and every parameter."""
    return {"id": model.id.value, "version": model.version, "params": dataclasses.asdict(model.params)}


def aero_params_from_vehicle(
    vehicle: VehicleParams, *, air_density: float, forward_flight: bool, parasite_drag_area: float
) -> AeroParams:
    """The rotor-aerodynamic part of a model's parameters for ``vehicle``.

    Raises:
        EnergyModelError: On a non-positive air density or a negative drag area.
    """
    if not air_density > 0.0:
        raise EnergyModelError("air_density", air_density, "must be > 0 kg/m^3")
    if not parasite_drag_area >= 0.0:
        raise EnergyModelError("parasite_drag_area", parasite_drag_area, "must be >= 0 m^2")
    return AeroParams(
        air_density=float(air_density),
        disk_area=vehicle.rotor_disk_area,
        forward_flight=bool(forward_flight),
        parasite_drag_area=float(parasite_drag_area),
    )

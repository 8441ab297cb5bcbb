"""The default power model, ``"momentum"``: momentum theory, a figure of merit and fixed efficiencies.

Per rotor i of a vehicle (see :mod:`inflow` for the notation), shaft power

    P_shaft,i = T_i v_h,i (Pi_i + 1/FM - 1) + P_parasite / 4

which is P_ideal,hover / FM in hover (Pi = 1) and adds the climb, descent and
edgewise change of ideal power T v_h (Pi - 1) undivided by FM
(:mod:`~formation_gym.envs.energy.rotor_power`). Electrical power at the
battery terminals (THESIS.md §7 estimated energy from the four rotor forces
every 4 ms; this is that estimate with explicit losses):

    P_el = sum_i P_shaft,i / (eta_motor eta_ESC) + P_avionics.
"""

from __future__ import annotations

import dataclasses
from typing import ClassVar

import numpy as np

from formation_gym.vehicles import VehicleParams

from formation_gym.envs.energy import kernel
from formation_gym.envs.energy.inflow import AeroParams
from formation_gym.envs.energy.models import EnergyModelId
from formation_gym.envs.energy.rotor_power import KernelPowerModel


@dataclasses.dataclass(frozen=True)
class MomentumParams:
    """Parameters of the ``"momentum"`` model (recorded with every score).

    Attributes:
        aero: Air density, disk area and forward-flight options.
        figure_of_merit: FM, ideal over actual static shaft power, in (0, 1).
        motor_efficiency: eta_motor, shaft over motor electrical power, in (0, 1].
        esc_efficiency: eta_ESC, motor electrical over ESC input power, in (0, 1].
        avionics_power: P_avionics, constant, W.
    """

    aero: AeroParams
    figure_of_merit: float
    motor_efficiency: float
    esc_efficiency: float
    avionics_power: float


class MomentumModel(KernelPowerModel):
    """``"momentum"`` power model (module docstring); vectorised over N vehicles.

    Args:
        params: The model's parameters.
    """

    id: ClassVar[EnergyModelId] = EnergyModelId.MOMENTUM
    version: ClassVar[int] = 1

    def __init__(self, params: MomentumParams) -> None:
        self.params = params
        super().__init__(
            params.aero,
            kernel.PowerParams(
                model=kernel.MOMENTUM,
                loss_factor=1.0 / params.figure_of_merit - 1.0,
                inv_drive_efficiency=1.0 / (params.motor_efficiency * params.esc_efficiency),
                avionics_power=params.avionics_power,
            ),
        )

    @classmethod
    def from_vehicle(cls, vehicle: VehicleParams, aero: AeroParams) -> MomentumModel:
        """The model with ``vehicle``'s powertrain figures."""
        train = vehicle.powertrain
        return cls(
            MomentumParams(
                aero=aero,
                figure_of_merit=train.figure_of_merit,
                motor_efficiency=train.motor_efficiency,
                esc_efficiency=train.esc_efficiency,
                avionics_power=train.avionics_power,
            )
        )

    def shaft_power(self, rotor_thrusts: np.ndarray, airspeed_body: np.ndarray) -> np.ndarray:
        """P_shaft,i of every rotor, (N, 4) W, >= 0 since Pi >= 0 and FM < 1 (module docstring)."""
        self._rotors.evaluate(rotor_thrusts, rotor_thrusts, airspeed_body)
        return self._rotors.rotor_rows(kernel.SHAFT)[0]

"""The default power model, ``"momentum"``: momentum theory, a figure of merit and fixed efficiencies.

Per rotor i of a vehicle (see :mod:`inflow` for the notation: T thrust, v_h the
hover induced velocity, Pi the inflow power ratio, mu = V_xy / v_h), shaft power

    P_shaft,i = T_i v_h,i (Pi_i + 1/FM - 1 + (1/FM - kappa) k lambda_h^2 mu_i^2) + P_parasite / 4

Hover (Pi = 1, mu = 0) is P_ideal,hover / FM. The figure-of-merit loss
T v_h (1/FM - 1) is split in two (Leishman, *Principles of Helicopter
Aerodynamics*, 2nd ed., ch. 2 and 5): the non-ideal induced loss
T v_h (kappa - 1), with the induced power factor kappa, and the profile power
P_0 = T v_h (1/FM - kappa) of the blade sections' drag. Both are held at their
static value at that thrust, except that profile power rises with the advance
ratio as P_0 (1 + k mu_tip^2) (Leishman ch. 5; Bramwell), with
mu_tip = V cos(alpha) / (Omega R) = V_xy / (Omega R): V_xy is the in-plane
airspeed, so V cos(alpha) for a disk at angle of attack alpha. For a
fixed-pitch rotor T = k_F Omega^2, so v_h / (Omega R) = lambda_h =
sqrt(k_F / (2 rho A R^2)) is one constant per rotor and mu_tip = lambda_h mu.
With ``forward_flight`` off the in-plane airspeed is ignored here too (mu = 0).
The climb, descent and edgewise change of ideal power T v_h (Pi - 1) is not
divided by FM (:mod:`~formation_gym.envs.energy.rotor_power`).

Electrical power at the battery terminals (the thesis, ch. 6, estimated energy from
the four rotor forces every 4 ms; this is that estimate with explicit losses):

    P_el = sum_i P_shaft,i / (eta_motor eta_ESC) + P_avionics.
"""

from __future__ import annotations

import dataclasses
import math
from typing import ClassVar

import numpy as np

from formation_gym.errors import EnergyModelError
from formation_gym.vehicles import VehicleParams

from formation_gym.envs.energy import kernel
from formation_gym.envs.energy.inflow import AeroParams
from formation_gym.envs.energy.models import EnergyModelId
from formation_gym.envs.energy.rotor_power import KernelPowerModel

#: kappa, induced power over ideal induced power in hover: 1.15 is the usual value for a rotor
#: (Leishman, *Principles of Helicopter Aerodynamics*, 2nd ed., ch. 2, modified momentum theory).
INDUCED_POWER_FACTOR = 1.15

#: k in P_0 (1 + k mu_tip^2): 4.65 for a rectangular blade of uniform profile drag coefficient
#: (Leishman ch. 5, forward-flight profile power); Bramwell gives 4.7.
PROFILE_RISE_COEFFICIENT = 4.65


@dataclasses.dataclass(frozen=True)
class MomentumParams:
    """Parameters of the ``"momentum"`` model (recorded with every score).

    Attributes:
        aero: Air density, disk area and forward-flight options.
        figure_of_merit: FM, ideal over actual static shaft power, in (0, 1).
        motor_efficiency: eta_motor, shaft over motor electrical power, in (0, 1].
        esc_efficiency: eta_ESC, motor electrical over ESC input power, in (0, 1].
        avionics_power: P_avionics, constant, W.
        induced_power_factor: kappa in [1, 1/FM): the part of the FM loss that is induced; the rest,
            1/FM - kappa (in units of T v_h), is profile power.
        profile_rise_coefficient: k in P_0 (1 + k mu_tip^2), >= 0 (0 holds profile power static).
        thrust_coefficient: k_F in T = k_F Omega^2, N/(rad/s)^2 (gives the tip speed Omega R from the thrust).
    """

    aero: AeroParams
    figure_of_merit: float
    motor_efficiency: float
    esc_efficiency: float
    avionics_power: float
    induced_power_factor: float
    profile_rise_coefficient: float
    thrust_coefficient: float

    def __post_init__(self) -> None:
        if not 1.0 <= self.induced_power_factor < 1.0 / self.figure_of_merit:
            raise EnergyModelError(
                "induced_power_factor", self.induced_power_factor,
                f"must be in [1, 1/FM = {1.0 / self.figure_of_merit:.4g}) so that profile power is positive",
            )
        if not self.profile_rise_coefficient >= 0.0:
            raise EnergyModelError("profile_rise_coefficient", self.profile_rise_coefficient, "must be >= 0")
        if not self.thrust_coefficient > 0.0:
            raise EnergyModelError("thrust_coefficient", self.thrust_coefficient, "must be > 0 N/(rad/s)^2")

    @property
    def profile_loss(self) -> float:
        """Profile power over T v_h, 1/FM - kappa."""
        return 1.0 / self.figure_of_merit - self.induced_power_factor

    @property
    def hover_tip_inflow_squared(self) -> float:
        """lambda_h^2 = (v_h / (Omega R))^2 = k_F / (2 rho A R^2), with R^2 = A / pi."""
        area = self.aero.disk_area
        return self.thrust_coefficient * math.pi / (2.0 * self.aero.air_density * area * area)


class MomentumModel(KernelPowerModel):
    """``"momentum"`` power model (module docstring); vectorised over N vehicles.

    Args:
        params: The model's parameters.
    """

    id: ClassVar[EnergyModelId] = EnergyModelId.MOMENTUM
    version: ClassVar[int] = 2
    """2: profile power rises with the advance ratio (1: held at its static value)."""

    def __init__(self, params: MomentumParams) -> None:
        self.params = params
        super().__init__(
            params.aero,
            kernel.PowerStruct(
                model=kernel.MOMENTUM,
                loss_factor=1.0 / params.figure_of_merit - 1.0,
                inv_drive_efficiency=1.0 / (params.motor_efficiency * params.esc_efficiency),
                avionics_power=params.avionics_power,
                profile_rise=params.profile_loss * params.profile_rise_coefficient * params.hover_tip_inflow_squared,
            ),
        )

    @classmethod
    def from_vehicle(cls, vehicle: VehicleParams, aero: AeroParams) -> MomentumModel:
        """The model with ``vehicle``'s powertrain figures and rotor thrust coefficient.

        Raises:
            EnergyModelError: The vehicle's FM leaves no profile power (FM >= 1 / :data:`INDUCED_POWER_FACTOR`).
        """
        train = vehicle.powertrain
        return cls(
            MomentumParams(
                aero=aero,
                figure_of_merit=train.figure_of_merit,
                motor_efficiency=train.motor_efficiency,
                esc_efficiency=train.esc_efficiency,
                avionics_power=train.avionics_power,
                induced_power_factor=INDUCED_POWER_FACTOR,
                profile_rise_coefficient=PROFILE_RISE_COEFFICIENT,
                thrust_coefficient=vehicle.airframe.thrust_coefficient,
            )
        )

    def shaft_power(self, rotor_thrusts: np.ndarray, airspeed_body: np.ndarray) -> np.ndarray:
        """P_shaft,i of every rotor, (N, 4) W, >= 0 since Pi >= 0 and FM < 1 (module docstring)."""
        self._rotors.evaluate(rotor_thrusts, rotor_thrusts, airspeed_body)
        return self._rotors.rotor_rows(kernel.SHAFT)[0]

"""The ``"bldc"`` power model: rotor drag torque through a brushless DC motor model.

Per rotor i, with k_M = (k_M / k_F) k_F from the airframe and the motor's
speed constant K_v (rad/s/V, torque constant K_t = 1 / K_v N*m/A), winding
resistance R and no-load current I_0 (the standard first-order DC-motor model,
e.g. Drela, "First-order DC electric motor model", MIT 2007):

    P_shaft,i = max(k_M w_i^3 + T_i v_h,i (Pi_i - 1) + P_parasite / 4, 0)
    Q_i       = P_shaft,i / max(w_i, 1e-6)       shaft torque, N*m (0 for a stopped rotor)
    I_i       = K_v Q_i + I_0                     motor current, A
    U_i       = w_i / K_v + R I_i                 motor terminal voltage, V
    P_el      = sum_i U_i I_i / eta_ESC + P_avionics

k_M w^3 is the static shaft power that the physics world's yaw-torque model
implies; the inflow term is the same as the momentum model's
(:mod:`~formation_gym.envs.energy.rotor_power`). The ESC is a
lossy DC-DC stage: it draws U_i I_i / eta_ESC from the battery whatever the
battery voltage (the current then follows in the battery model).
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
class BldcParams:
    """Parameters of the ``"bldc"`` model (recorded with every score).

    Attributes:
        aero: Air density, disk area and forward-flight options.
        torque_coefficient: k_M in Q = k_M w^2, N*m/(rad/s)^2 (airframe k_F x k_M/k_F).
        motor_kv: K_v, rad/s/V.
        winding_resistance: R, ohm.
        no_load_current: I_0, A.
        esc_efficiency: eta_ESC, in (0, 1].
        avionics_power: P_avionics, W.
    """

    aero: AeroParams
    torque_coefficient: float
    motor_kv: float
    winding_resistance: float
    no_load_current: float
    esc_efficiency: float
    avionics_power: float


@dataclasses.dataclass(frozen=True)
class MotorOperatingPoint:
    """Motor state of every rotor at one tick, each (N, 4).

    Attributes:
        shaft_power: P_shaft, W.
        current: I, A.
        voltage: U, V.
    """

    shaft_power: np.ndarray
    current: np.ndarray
    voltage: np.ndarray

    @property
    def electrical_power(self) -> np.ndarray:
        """U I, (N, 4) W."""
        return self.voltage * self.current

    @property
    def efficiency(self) -> np.ndarray:
        """P_shaft / (U I), (N, 4)."""
        return self.shaft_power / self.electrical_power


class BldcModel(KernelPowerModel):
    """``"bldc"`` power model (module docstring); vectorised over N vehicles.

    Args:
        params: The model's parameters.
    """

    id: ClassVar[EnergyModelId] = EnergyModelId.BLDC
    version: ClassVar[int] = 1

    def __init__(self, params: BldcParams) -> None:
        self.params = params
        super().__init__(
            params.aero,
            kernel.PowerStruct(
                model=kernel.BLDC,
                inv_drive_efficiency=1.0 / params.esc_efficiency,
                torque_coefficient=params.torque_coefficient,
                motor_kv=params.motor_kv,
                winding_resistance=params.winding_resistance,
                no_load_current=params.no_load_current,
                avionics_power=params.avionics_power,
            ),
        )

    @classmethod
    def from_vehicle(cls, vehicle: VehicleParams, aero: AeroParams) -> BldcModel:
        """The model with ``vehicle``'s motor figures and rotor torque coefficient."""
        frame, train = vehicle.airframe, vehicle.powertrain
        return cls(
            BldcParams(
                aero=aero,
                torque_coefficient=frame.thrust_coefficient * frame.torque_to_thrust_ratio,
                motor_kv=train.motor_kv,
                winding_resistance=train.motor_winding_resistance,
                no_load_current=train.motor_no_load_current,
                esc_efficiency=train.esc_efficiency,
                avionics_power=train.avionics_power,
            )
        )

    def operating_point(
        self, rotor_thrusts: np.ndarray, rotor_speeds: np.ndarray, airspeed_body: np.ndarray
    ) -> MotorOperatingPoint:
        """Shaft power, current and voltage of every motor (module docstring); arguments as in
        :meth:`electrical_power`."""
        self._rotors.evaluate(rotor_thrusts, rotor_speeds, airspeed_body)
        shaft, current, voltage = self._rotors.rotor_rows(kernel.SHAFT, kernel.CURRENT, kernel.VOLTAGE)
        return MotorOperatingPoint(shaft_power=shaft, current=current, voltage=voltage)

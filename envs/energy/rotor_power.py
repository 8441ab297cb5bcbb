"""The per-rotor flow, inflow and power that both power models share, evaluated by the energy kernel.

Both power models write shaft power as a static part at the rotor's thrust
plus what the airflow adds or removes:

    P_shaft = P_static(T, w) + T v_h (Pi - 1) + P_profile_rise + P_parasite / 4,

i.e. the non-ideal induced loss is held at its static value for that thrust
and the ideal power follows the inflow (Leishman ch. 2: profile power is
nearly independent of climb rate; the climb and parasite work T v_z and D V
are not divided by a figure of merit). Pi is
:func:`~formation_gym.envs.energy.inflow.inflow_power_ratio`. The
``"momentum"`` model adds the rise of profile power with the advance ratio,
P_profile_rise = P_0 k mu_tip^2 (:mod:`~formation_gym.envs.energy.momentum`);
the ``"bldc"`` model holds its static k_M w^3 as it is (0 rise).
"""

from __future__ import annotations

import ctypes
from typing import Any

import numpy as np

from formation_gym.envs.energy import kernel
from formation_gym.envs.energy.inflow import AeroParams
from formation_gym.envs.energy.models import describe_model


class RotorPower:
    """Shaft and electrical power of N vehicles for one model's :class:`~kernel.PowerStruct`.

    Args:
        aero: Air density, disk area and the forward-flight options.
        params: The model's constants; ``inv_two_rho_area``, ``forward_flight`` and ``parasite_per_rotor``
            are filled from ``aero``.
    """

    def __init__(self, aero: AeroParams, params: kernel.PowerStruct) -> None:
        params.inv_two_rho_area = 1.0 / (2.0 * aero.air_density * aero.disk_area)
        params.forward_flight = int(aero.forward_flight)
        params.parasite_per_rotor = 0.125 * aero.air_density * aero.parasite_drag_area
        self.params = params
        self._params_ref = ctypes.byref(params)
        self._kernel = kernel.load_kernel()
        self._num_vehicles = -1

    def _buffers(self, num_vehicles: int) -> None:
        """(Re)allocate the work rows and the power output for ``num_vehicles``."""
        self._num_vehicles = num_vehicles
        self.work = np.zeros((kernel.ROWS, 4 * num_vehicles))
        self.power = np.zeros(num_vehicles)
        self._work_address = kernel.address(self.work)
        self._power_address = kernel.address(self.power)

    def evaluate(self, rotor_thrusts: np.ndarray, rotor_speeds: np.ndarray, airspeed_body: np.ndarray) -> np.ndarray:
        """Fill :attr:`work` (per-rotor rows, fg_energy.h) and :attr:`power` (N,) W; returns :attr:`power`.

        Args:
            rotor_thrusts: (N, 4) N (negative values are read as 0).
            rotor_speeds: (N, 4) rad/s (read by the bldc model only).
            airspeed_body: (N, 3) vehicle velocity relative to the air, body FLU, m/s.
        """
        count = len(rotor_thrusts)
        if count != self._num_vehicles:
            self._buffers(count)
        thrusts, thrust_stride = kernel.as_rows(rotor_thrusts)
        speeds, speed_stride = kernel.as_rows(rotor_speeds)
        air, air_stride = kernel.as_rows(airspeed_body)
        self._kernel.fge_vehicle_power(
            self._params_ref, count, thrusts.ctypes.data, thrust_stride, speeds.ctypes.data, speed_stride,
            air.ctypes.data, air_stride, self._work_address, self._power_address,
        )
        return self.power

    def rotor_rows(self, *names: int) -> tuple[np.ndarray, ...]:
        """Copies of the per-rotor work rows ``names`` (kernel.SHAFT, ...) of the last :meth:`evaluate`, each (N, 4)."""
        return tuple(self.work[name].reshape(self._num_vehicles, 4).copy() for name in names)


class KernelPowerModel:
    """What both shipped power models share: their constants in the energy kernel and the electrical power
    it evaluates. A model subclass sets ``id``, ``version`` and ``params`` and passes its kernel constants.

    Args:
        aero: Air density, disk area and the forward-flight options.
        params: The model's kernel constants (:class:`~formation_gym.envs.energy.kernel.PowerStruct`).
    """

    def __init__(self, aero: AeroParams, params: kernel.PowerStruct) -> None:
        self._rotors = RotorPower(aero, params)

    @property
    def power_kernel(self) -> RotorPower:
        """The model's constants as the energy kernel evaluates them."""
        return self._rotors

    def electrical_power(
        self, rotor_thrusts: np.ndarray, rotor_speeds: np.ndarray, airspeed_body: np.ndarray
    ) -> np.ndarray:
        """P_el of each vehicle at its battery terminals, (N,) W.

        Args:
            rotor_thrusts: (N, 4) N.
            rotor_speeds: (N, 4) rad/s (the ``"momentum"`` model does not read them).
            airspeed_body: (N, 3) vehicle velocity relative to the air, body FLU, m/s.
        """
        return self._rotors.evaluate(rotor_thrusts, rotor_speeds, airspeed_body).copy()

    def describe(self) -> dict[str, Any]:
        """Id, version and parameters, for result files."""
        return describe_model(self)  # type: ignore[arg-type]

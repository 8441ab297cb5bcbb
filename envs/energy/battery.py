"""A LiPo pack per vehicle: open-circuit voltage, internal resistance, sag, current and charge.

Equivalent circuit (a Thevenin model without the RC branch, the simplest
model with sag; e.g. Chen & Rincon-Mora, IEEE Trans. Energy Conv. 2006, with
the transient branch dropped), per vehicle, pack of n cells in series:

    E(SOC) = n * OCV_cell(SOC)               open-circuit voltage, V (table, linear interpolation)
    R      = n * R_cell                       internal resistance, ohm
    P      = U I = (E - R I) I                the load draws power P at the terminals
    I      = 2 P / (E + sqrt(E^2 - 4 R P))    the root with U > E/2 (the stable form of
                                              (E - sqrt(E^2 - 4 R P)) / (2 R))
    U      = E - R I                          terminal voltage after sag, V
    dSOC/dt = -I / C                          coulomb counting, C = capacity in A*s

Above the pack's maximum power E^2 / (4 R) there is no solution: the current
is held at 2P/E, the voltage collapses below E/2 and the pack reads empty.
A pack is *depleted*, and stays so until reset, once SOC <= 1 -
usable_fraction or U < n * cutoff_cell_voltage. The arithmetic is in the
energy kernel (``src/fg_energy.c``, :mod:`~formation_gym.envs.energy.kernel`).
"""

from __future__ import annotations

import ctypes
from collections.abc import Sequence

import numpy as np

from formation_gym.vehicles.powertrain import BatteryParams

from formation_gym.envs.energy import kernel

SECONDS_PER_HOUR = 3600.0


class Battery:
    """The packs of N identical vehicles, vectorised; state in read-only-by-convention arrays.

    Args:
        params: The vehicle file's battery section.
        num_vehicles: N.

    Attributes:
        soc: (N,) state of charge, 1 full, 0 empty.
        voltage: (N,) terminal voltage at the last draw (E at reset), V.
        current: (N,) current at the last draw, A (positive discharging).
        depleted: (N,) bool, latched.
    """

    def __init__(self, params: BatteryParams, num_vehicles: int) -> None:
        self.params = params
        cells = params.cells
        self._soc_points = np.ascontiguousarray(params.ocv_soc, dtype=np.float64)
        self._pack_ocv_points = cells * np.asarray(params.ocv_cell_voltage, dtype=np.float64)
        self._resistance = cells * params.cell_internal_resistance
        self._empty_soc = 1.0 - params.usable_fraction
        self.kernel_params = kernel.BatteryStruct(
            points=len(self._soc_points),
            soc_points=self._soc_points.ctypes.data,
            pack_ocv_points=self._pack_ocv_points.ctypes.data,
            four_resistance=4.0 * self._resistance,
            minus_resistance=-self._resistance,
            inv_charge=1.0 / (params.capacity * SECONDS_PER_HOUR),
            empty_soc=self._empty_soc,
            cutoff_voltage=cells * params.cutoff_cell_voltage,
        )
        self.kernel_params_ref = ctypes.byref(self.kernel_params)
        self._kernel = kernel.load_kernel()
        self.soc = np.ones(num_vehicles)
        self.voltage = np.empty(num_vehicles)
        self.current = np.zeros(num_vehicles)
        self.depleted = np.zeros(num_vehicles, dtype=bool)
        #: Data addresses of soc, voltage, current, depleted for the kernel (the arrays are never replaced).
        self.state_addresses = tuple(kernel.address(array) for array in (self.soc, self.voltage, self.current, self.depleted))
        self.reset()

    @property
    def internal_resistance(self) -> float:
        """R of the pack, ohm."""
        return self._resistance

    def open_circuit_voltage(self, soc: np.ndarray) -> np.ndarray:
        """E(SOC) of the pack, V, by linear interpolation of the OCV table (SOC clipped to [0, 1])."""
        soc = np.ascontiguousarray(soc, dtype=np.float64)
        emf = np.empty_like(soc)
        self._kernel.fge_open_circuit_voltage(self.kernel_params_ref, soc.size, soc.ctypes.data, emf.ctypes.data)
        return emf

    def reset(self, soc: float = 1.0, vehicles: Sequence[int] | None = None) -> None:
        """Packs at ``soc`` (1 = full), at rest, not depleted: every pack, or those of ``vehicles`` (indices)."""
        if vehicles is None:
            self.soc.fill(soc)
            self.voltage[:] = self.open_circuit_voltage(self.soc)
            self.current.fill(0.0)
            self.depleted[:] = self.soc <= self._empty_soc
            return
        indices = list(vehicles)
        self.soc[indices] = soc
        self.voltage[indices] = self.open_circuit_voltage(self.soc[indices])
        self.current[indices] = 0.0
        self.depleted[indices] = self.soc[indices] <= self._empty_soc

    def draw(self, power: np.ndarray, dt: float) -> None:
        """Deliver ``power`` (N,) W at the terminals for ``dt`` s (module docstring equations).

        Updates ``current``, ``voltage``, ``soc`` (rectangle rule, >= 0) and ``depleted``.
        """
        power = np.ascontiguousarray(power, dtype=np.float64)
        self._kernel.fge_battery_draw(self.kernel_params_ref, len(self.soc), power.ctypes.data, dt, *self.state_addresses)

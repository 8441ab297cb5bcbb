"""Rotor speeds with first-order motor lag, and the thrust they make.

Each rotor's speed follows its command through a first-order lag with the
vehicle's motor time constant tau, integrated exactly over a step dt:
w <- w + (w_cmd - w) (1 - exp(-dt / tau)). Commands are clamped to
[0, max_rotor_speed]: a stopped (disarmed) motor is physically possible;
the armed idle speed ``min_rotor_speed`` is the flight controller's floor. Thrust out of ground effect is
T = k_F w^2 (thesis ch. 3). The arithmetic runs in the world kernel
(:mod:`~formation_gym.envs.world.kernel`, ``src/fg_world.c``), its only implementation.
"""

from __future__ import annotations

import ctypes
import math
from collections.abc import Sequence

import numpy as np

from formation_gym.envs.world.kernel import RotorParams, address, load_kernel
from formation_gym.errors import ConfigError
from formation_gym.vehicles import VehicleParams


class MotorBank:
    """The four motors of each of N identical vehicles, and the thrust they make.

    Args:
        vehicle: Vehicle parameters.
        num_vehicles: N.
        dt: Integration step, s.

    Attributes:
        speeds: (N, 4) rotor speeds, rad/s.
        thrust: (N, 4) rotor thrusts of the last step, N (ground effect included when a factor was given).
    """

    def __init__(self, vehicle: VehicleParams, num_vehicles: int, dt: float) -> None:
        frame = vehicle.airframe
        self.num_vehicles = num_vehicles
        self.thrust_coefficient = frame.thrust_coefficient
        self.max_speed = frame.max_rotor_speed
        self.lag_gain = 1.0 - math.exp(-dt / frame.motor_time_constant)
        self.speeds = np.zeros((num_vehicles, 4))
        self._shape = self.speeds.shape
        self.thrust = np.zeros((num_vehicles, 4))
        self._kernel = load_kernel()
        self._params = ctypes.pointer(RotorParams(self.lag_gain, self.max_speed, self.thrust_coefficient))
        self._speeds_p, self._thrust_p = address(self.speeds), address(self.thrust)

    def reset(self, speeds: np.ndarray | float = 0.0, vehicles: Sequence[int] | None = None) -> None:
        """Set the rotor speeds, rad/s (0 = stopped; e.g. the hover speed for a start in the air), of every vehicle
        or of those of ``vehicles`` (indices)."""
        self.speeds[slice(None) if vehicles is None else list(vehicles)] = speeds

    def check(self, commands: np.ndarray) -> np.ndarray:
        """``commands`` as a C-contiguous float64 (N, 4) array (once per world step).

        Raises:
            ConfigError: If the shape is not (N, 4).
        """
        if type(commands) is np.ndarray and commands.shape == self._shape and commands.dtype == np.float64 and commands.flags.c_contiguous:
            return commands  # the common case, checked once
        if not isinstance(commands, np.ndarray) or commands.dtype != np.float64:
            commands = np.asarray(commands, dtype=float)
        if commands.shape != self.speeds.shape:
            raise ConfigError("rotor_speed_commands", commands.shape, f"must have shape {self.speeds.shape}")
        if not commands.flags.c_contiguous:
            commands = np.ascontiguousarray(commands)
        return commands

    def update_thrust(self, factor: np.ndarray | None = None, vehicles: Sequence[int] | None = None) -> None:
        """:attr:`thrust` from the current speeds (times ``factor`` (N, 4) when given), of every vehicle or only of
        those of ``vehicles`` (indices: the others' thrusts are kept)."""
        factor = None if factor is None else np.ascontiguousarray(factor, dtype=float)  # kept alive for the call
        if vehicles is None:
            self._kernel.fgw_thrusts(
                self._params, self.num_vehicles, self._speeds_p, None if factor is None else address(factor), self._thrust_p
            )
            return
        rows = list(vehicles)
        fresh = np.empty_like(self.thrust)  # every vehicle's, each computed on its own row: the kept rows are discarded
        self._kernel.fgw_thrusts(
            self._params, self.num_vehicles, self._speeds_p, None if factor is None else address(factor), address(fresh)
        )
        self.thrust[rows] = fresh[rows]

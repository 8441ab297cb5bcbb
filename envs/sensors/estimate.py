"""A noisy state estimate built from the true state with the thesis avionics' error levels.

The thesis autopilot flew on an MPU6050 IMU, an HMC5883L magnetometer, a
NEO-M8 GPS and an MS5611 barometer (thesis §5.1). We do not simulate a
filter; we give the controller the *output* of one, with errors of the size
those sensors leave after fusion:

* horizontal position: GPS error as a first-order Gauss-Markov process
  (sigma ``gps_horizontal_sigma_m``, correlation time ``gps_correlation_s``),
  refreshed at the GPS rate and held in between (NEO-M8: 2.5 m CEP
  standalone, about 1.5 m sigma per axis; thesis §5.3 position hold stayed
  "within the GPS datasheet");
* altitude: barometer white noise (MS5611: about 0.1 m at its oversampling)
  plus a slow Gauss-Markov drift;
* velocity: GPS Doppler velocity noise (NEO-M8: 0.05 m/s);
* attitude: AHRS error, a Gauss-Markov process per Euler axis, applied as a
  small rotation;
* body rates: gyro white noise (MPU6050 noise density 0.005 deg/s/sqrt(Hz))
  plus a constant per-episode bias.

A Gauss-Markov process is x <- a x + sigma sqrt(1 - a^2) n per step, a = exp(-step / tau): stationary std
sigma, correlation time tau; each starts an episode drawn from its stationary distribution.

The estimate is made in C (``src/fg_sensors.c``, through :mod:`.kernel`), inside the world's tick loop
(its estimator hook) between the true states and the controller. Each vehicle draws from its own random
stream (xoshiro256**, seeded per vehicle with a 64-bit seed at each reset; ``src/fg_sensors.h`` documents
the generator and the normal sampler); the flight stack draws the seeds from the episode's generator,
so a seeded reset replays the same noise.
"""

from __future__ import annotations

import ctypes
import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from formation_gym.c_libraries import function_address
from formation_gym.envs.sensors import kernel
from formation_gym.envs.world.states import PACKED_WIDTH, VehicleStates
from formation_gym.errors import ConfigError

#: Seeds are 64-bit unsigned integers.
SEED_LIMIT = 2**64


@dataclasses.dataclass(frozen=True)
class SensorSuite:
    """Error levels of the fused estimate (defaults: the thesis avionics, see the module docstring).

    Attributes:
        gps_horizontal_sigma_m: Std of the horizontal position error per axis, m.
        gps_correlation_s: Correlation time of the GPS position error, s.
        gps_rate_hz: GPS update rate, Hz (position and velocity held between updates).
        gps_velocity_sigma_m_s: Std of the GPS velocity error per axis, m/s.
        baro_sigma_m: Std of the barometric altitude white noise, m.
        baro_drift_sigma_m: Std of the slow barometric drift, m.
        baro_drift_correlation_s: Correlation time of that drift, s.
        attitude_sigma_rad: Std of the AHRS attitude error per axis, rad.
        attitude_correlation_s: Correlation time of the attitude error, s.
        gyro_noise_density: Gyro white-noise density, rad/s/sqrt(Hz).
        gyro_bias_sigma_rad_s: Std of the per-episode constant gyro bias, rad/s.
    """

    gps_horizontal_sigma_m: float = 1.5
    gps_correlation_s: float = 60.0
    gps_rate_hz: float = 10.0
    gps_velocity_sigma_m_s: float = 0.05
    baro_sigma_m: float = 0.1
    baro_drift_sigma_m: float = 0.3
    baro_drift_correlation_s: float = 120.0
    attitude_sigma_rad: float = math.radians(0.5)
    attitude_correlation_s: float = 5.0
    gyro_noise_density: float = math.radians(0.005)
    gyro_bias_sigma_rad_s: float = math.radians(0.05)

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ConfigError(f"sensors.{field.name}", value, "must be a finite number >= 0")
        for name in ("gps_correlation_s", "gps_rate_hz", "baro_drift_correlation_s", "attitude_correlation_s"):
            if getattr(self, name) <= 0:
                raise ConfigError(f"sensors.{name}", getattr(self, name), "must be > 0")


class NoisyEstimator:
    """Turns the true states of N vehicles into the estimate the controller flies on, in C.

    The tick loop calls :attr:`hook` before each controller tick (:meth:`World.attach
    <formation_gym.envs.world.World.attach>`); :meth:`estimate` makes one tick's estimate from Python.
    Every vehicle has its own random stream and error state, reset with its own seed (vehicle i's seed is i
    until the first :meth:`reset`).

    Args:
        suite: Error levels.
        num_vehicles: N.
        dt: Controller period, s.
    """

    def __init__(self, suite: SensorSuite, num_vehicles: int, dt: float) -> None:
        self.suite = suite
        self.dt = dt
        self.num_vehicles = num_vehicles
        self._kernel = kernel.load_kernel()
        gps_step = 1.0 / suite.gps_rate_hz
        self.params = kernel.ParamsStruct(
            gps_period_ticks=max(1, round(gps_step / dt)),
            gps_decay=math.exp(-gps_step / suite.gps_correlation_s),
            gps_sigma=suite.gps_horizontal_sigma_m,
            gps_velocity_sigma=suite.gps_velocity_sigma_m_s,
            baro_sigma=suite.baro_sigma_m,
            baro_drift_decay=math.exp(-dt / suite.baro_drift_correlation_s),
            baro_drift_sigma=suite.baro_drift_sigma_m,
            attitude_decay=math.exp(-dt / suite.attitude_correlation_s),
            attitude_sigma=suite.attitude_sigma_rad,
            gyro_sigma=suite.gyro_noise_density * math.sqrt(1.0 / dt),
            gyro_bias_sigma=suite.gyro_bias_sigma_rad_s,
        )
        """The error processes per tick as the kernel reads them (``fgs_params``)."""
        self._vehicles = (kernel.VehicleStruct * num_vehicles)()
        self.bank = kernel.BankStruct(
            num_vehicles, 0, ctypes.pointer(self.params), ctypes.cast(self._vehicles, ctypes.POINTER(kernel.VehicleStruct))
        )
        """The context of the estimator hook (``fgs_bank``)."""
        self.estimates = np.zeros((num_vehicles, PACKED_WIDTH))
        """(N, 24) the last estimate rows: the true rows with position, velocity, quaternion and body rates estimated."""
        self.reset(np.arange(num_vehicles, dtype=np.uint64))

    @property
    def hook(self) -> tuple[int, object, int, np.ndarray]:
        """``(function, context, context address, estimate rows)`` for :meth:`World.attach
        <formation_gym.envs.world.World.attach>`'s ``estimator``; the context is the estimator, which owns the bank
        and every buffer it points into."""
        return function_address(self._kernel, "fgs_estimate"), self, ctypes.addressof(self.bank), self.estimates

    def reset(self, seeds: Sequence[int] | np.ndarray) -> None:
        """New episode for every vehicle: vehicle i's stream seeded with ``seeds[i]`` (N integers in [0, 2**64)), its
        stationary errors and gyro bias drawn from it.

        Raises:
            ConfigError: Not N seeds, or one outside [0, 2**64).
        """
        self.reset_vehicles(range(self.num_vehicles), seeds)

    def reset_vehicles(self, indices: Sequence[int], seeds: Sequence[int] | np.ndarray) -> None:
        """New episode for the vehicles ``indices`` only, vehicle ``indices[k]`` seeded with ``seeds[k]``; the others'
        streams and errors run on.

        Raises:
            ConfigError: An index out of range, not one seed per index, or a seed outside [0, 2**64).
        """
        rows = [int(index) for index in indices]
        values = [int(seed) for seed in np.asarray(seeds).ravel()]
        if len(values) != len(rows) or not all(0 <= seed < SEED_LIMIT for seed in values):
            raise ConfigError("seeds", seeds, f"must be {len(rows)} integers in [0, 2**64), one per vehicle")
        if not all(0 <= index < self.num_vehicles for index in rows):
            raise ConfigError("indices", indices, f"must be vehicle indices in [0, {self.num_vehicles})")
        for index, seed in zip(rows, values):
            self._kernel.fgs_reset(ctypes.byref(self.params), ctypes.byref(self._vehicles[index]), seed)

    def estimate(self, states: VehicleStates) -> VehicleStates:
        """This tick's estimate of ``states`` (advances every vehicle's error processes by one tick), as states whose
        position, velocity, quaternion and body rates are estimated (the rotor and airspeed columns are the true ones).

        Raises:
            ConfigError: ``states`` of another number of vehicles.
        """
        if states.num_vehicles != self.num_vehicles:
            raise ConfigError("states", states.num_vehicles, f"must hold {self.num_vehicles} vehicles")
        rows = np.ascontiguousarray(states.packed, dtype=np.float64)
        self._kernel.fgs_estimate(ctypes.byref(self.bank), rows.ctypes.data, self.estimates.ctypes.data)
        return VehicleStates(states.time, self.estimates.copy())


def draw_seeds(rng: np.random.Generator, count: int) -> np.ndarray:
    """``count`` 64-bit stream seeds (uint64) drawn from ``rng`` (an episode's generator), one per vehicle."""
    return rng.integers(0, SEED_LIMIT, size=count, dtype=np.uint64)

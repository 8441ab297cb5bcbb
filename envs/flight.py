"""The flight stack: world -> (sensors) -> firmware -> world -> energy, one controller tick at a time.

Single-UAV and formation environments both fly on this one class, so there
is one tick loop in the code base. Per tick (dt = 4 ms by default):

1. the estimator turns the true state into what the controller reads (the
   true state itself when sensor noise is off);
2. the firmware of all N vehicles steps in one C call and writes rotor speed
   commands;
3. the world advances one tick under those commands;
4. the energy meter accounts the tick from the new rotor state;
5. the tick's end state and cumulative energy go into the :class:`~formation_gym.envs.tick_trace.TickTrace`
   of the run (:attr:`FlightStack.trace`), where a task finds the tick at which its completion first held.

The whole loop runs in C, on both backends, with or without sensor noise: the world's tick loop
calls the sensor estimator's ``fgs_estimate`` (with noise on), the firmware's ``fg_step_rows`` before
and the meter's ``fge_meter_tick`` after every tick and fills the trace
(:meth:`World.fly <formation_gym.envs.world.World.fly>`), so :meth:`FlightStack.run` crosses into
Python once per call, not once per tick.
"""

from __future__ import annotations

import ctypes
import dataclasses
import math
from collections.abc import Iterable, Mapping, Sequence

import numpy as np

from formation_gym.envs.energy import DEFAULT_ENERGY_MODEL, EnergyMeter, EnergyModelId, make_energy_model
from formation_gym.envs.energy.kernel import load_kernel as load_energy_kernel
from formation_gym.envs.sensors import NoisyEstimator, SensorSuite, draw_seeds
from formation_gym.envs.tick_trace import TickTrace
from formation_gym.envs.world import Backend, CollisionEvent, VehicleStates, WindSpec, World, WorldSpec, parse_effects
from formation_gym.envs.world.spec import wind_spec_from_mapping
from formation_gym.envs.world.states import PACKED_WIDTH
from formation_gym.errors import ConfigError
from formation_gym.firmware import FlightController, FlightSettings, GainSet, Status
from formation_gym.firmware.library import load_library as load_firmware
from formation_gym.c_libraries import function_address
from formation_gym.vehicles import VehicleParams, load_vehicle


@dataclasses.dataclass(frozen=True)
class FlightStackConfig:
    """How a flight stack is built.

    Attributes:
        vehicle: Vehicle name or YAML path.
        num_vehicles: N.
        world: Obstacles, ground, effects and wind.
        backend: Rigid-body backend.
        substeps: Physics substeps per controller tick.
        gains: Controller gain set name or path ("line" or "spiral" for the thesis sets).
        settings: Firmware flight settings, or their name or path.
        energy_model: Power model id.
        sensors: Error levels of the estimate the controller flies on; ``None`` flies on the true state.
        vehicle_contacts: Vehicles collide with each other (off: they pass through each other, see
            :class:`~formation_gym.envs.world.World`).
        group_size: Vehicles per group (None: one group of all): vehicles of different groups neither touch nor
            feel each other's wakes, and each group's separation is measured alone (the envs of a vector env; see
            :class:`~formation_gym.envs.world.World`).
    """

    vehicle: str = "thesis_f450"
    num_vehicles: int = 1
    world: WorldSpec = WorldSpec()
    backend: Backend = Backend.PYBULLET
    substeps: int = 1
    gains: str = GainSet.LINE.value
    settings: FlightSettings | str = "default"
    energy_model: EnergyModelId | str = DEFAULT_ENERGY_MODEL
    sensors: SensorSuite | None = None
    vehicle_contacts: bool = True
    group_size: int | None = None


class FlightStack:
    """N vehicles in one world, each flown by its own firmware instance, with energy accounted.

    Args:
        config: What to build.
        gui: Open the pybullet GUI.
    """

    def __init__(self, config: FlightStackConfig, *, gui: bool = False) -> None:
        self.config = config
        self.vehicle: VehicleParams = load_vehicle(config.vehicle)
        self.controller = FlightController(self.vehicle, config.num_vehicles, gains=config.gains, settings=config.settings)
        self.dt = self.controller.settings.dt
        self.world = World(
            self.vehicle, config.num_vehicles, config.world, config.backend, self.dt, config.substeps, gui=gui,
            vehicle_contacts=config.vehicle_contacts, group_size=config.group_size,
        )
        model = make_energy_model(config.energy_model, self.vehicle, air_density=config.world.air_density)
        self.meter = EnergyMeter(model, self.vehicle.battery, config.num_vehicles, self.dt)
        self.estimator = (
            NoisyEstimator(config.sensors, config.num_vehicles, self.dt) if config.sensors is not None else None
        )
        """The sensor estimator the controller flies on (``None`` without sensor noise)."""
        self.states: VehicleStates = self.world.states
        self.collisions: tuple[CollisionEvent, ...] = ()
        self.run_min_separation_m: float | np.ndarray = (
            math.inf if self.world.num_groups == 1 else np.full(self.world.num_groups, math.inf)
        )
        self.trace = TickTrace(config.num_vehicles, self.dt)
        """The ticks of the last :meth:`run`: end states, cumulative energy and the tick of each collision."""
        batch = self.controller.kernel_batch
        batch.row_stride = PACKED_WIDTH  # the true rows and the estimate rows alike
        meter = self.meter.kernel_meter
        if self.world.num_groups > 1:  # each vehicle group's energy accounted as by a meter of the group alone
            meter = self.meter.group_kernel_meter(self.world.group_size)
        meter_address = ctypes.addressof(meter)
        # Each hook's context is what owns the memory its C struct points into, so the world keeps it alive with
        # the hook (a world kept after its stack is dropped flies on safely).
        self.world.attach(
            (function_address(load_firmware(), "fg_step_rows"), self.controller, ctypes.addressof(batch),
             self.controller.rotor_speeds),
            (function_address(load_energy_kernel(), "fge_meter_tick"), (self.meter, meter), meter_address),
            self._trace_buffers(),
            self.estimator.hook if self.estimator is not None else None,
        )

    def _trace_buffers(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """What the C tick loop fills the trace from and into: rows, the meter's energy (J) and its copies."""
        return self.trace.rows, self.meter.energy_j, self.trace.energy_j

    @property
    def num_vehicles(self) -> int:
        return self.config.num_vehicles

    def reset(self, positions: np.ndarray, yaws: np.ndarray, rng: np.random.Generator) -> VehicleStates:
        """Vehicles at rest at ``positions`` (N, 3) m with headings ``yaws`` (N,) rad; firmware at power-on.

        A start below the resting height (half the collision height) puts a vehicle on the ground
        with its rotors stopped; a start above it hovers there with its rotors at hover speed. With sensor noise,
        each vehicle's estimator stream is seeded from ``rng`` (after the world's draws), so a seeded reset replays
        the same noise.
        """
        positions, airborne = self._starts(positions)
        self.states = self.world.reset(positions, yaws, rng=rng, hover=airborne)
        self.controller.reset()
        self.meter.reset()
        self.trace.clear()
        if self.estimator is not None:
            self.estimator.reset(draw_seeds(rng, self.num_vehicles))
        self.collisions = ()
        return self.states

    def reset_vehicles(
        self, vehicles: Sequence[int], positions: np.ndarray, yaws: np.ndarray, rngs: Sequence[np.random.Generator]
    ) -> VehicleStates:
        """Only the vehicles ``vehicles`` (indices) start over as :meth:`reset` starts them: at rest at ``positions``
        (K, 3) m with headings ``yaws`` (K,) rad (on the ground or hovering by the same rule), firmware at
        power-on, energy accounts zeroed and, with sensor noise, their estimator streams seeded from ``rngs``: the
        K vehicles split in order into len(rngs) blocks of equal size, each block's seeds drawn from its generator
        (the seeds a :meth:`reset` of a stack of that block's vehicles draws). The other vehicles, the wind, the
        clock and the trace of the last run are left as they are; see
        :meth:`World.reset_vehicles <formation_gym.envs.world.World.reset_vehicles>` for when such a vehicle
        flies bit for bit as it would alone.

        Raises:
            ConfigError: An index out of range or repeated, poses of the wrong shape or not finite, or no generators
                or a number of them that does not divide K.
        """
        rows = [int(index) for index in vehicles]
        if not rngs or len(rows) % len(rngs):
            raise ConfigError("rngs", len(rngs), f"must be one generator per block of an equal share of the {len(rows)} vehicles")
        positions, airborne = self._starts(positions)
        self.states = self.world.reset_vehicles(rows, positions, yaws, hover=airborne)
        self.controller.reset(rows)
        self.meter.reset(vehicles=rows)
        if self.estimator is not None:
            block = len(rows) // len(rngs)
            self.estimator.reset_vehicles(rows, np.concatenate([draw_seeds(rng, block) for rng in rngs]))
        return self.states

    def _starts(self, positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The start positions raised to at least the resting height (half the collision height), and which
        starts are above it (those hover; the others rest on the ground, rotors stopped)."""
        rest_height = 0.5 * self.vehicle.airframe.collision_height
        positions = np.array(positions, dtype=float)
        if positions.ndim != 2 or positions.shape[1] != 3:
            raise ConfigError("positions", positions.shape, "must be an array of shape (K, 3)")
        airborne = positions[:, 2] > rest_height + 1e-3
        positions[:, 2] = np.maximum(positions[:, 2], rest_height)
        return positions, airborne

    def tick(self) -> VehicleStates:
        """One controller period; collisions seen in it are in :attr:`collisions`."""
        self.run(1)
        return self.states

    def run(self, ticks: int) -> tuple[CollisionEvent, ...]:
        """``ticks`` controller periods under the current commands; returns every collision seen
        (:attr:`collisions` holds the last tick's; :attr:`run_min_separation_m` the least distance
        between two vehicle centres at the ends of the ticks, m, one per vehicle group with several groups;
        :attr:`trace` every tick's end state and energy; the meter's ``mean_power_w`` is over these ticks)."""
        trace = self.trace
        self.meter.start_step()
        if ticks > trace.capacity and trace.reserve(ticks):
            self.world.attach(None, None, self._trace_buffers())
        flight = self.world.fly(ticks)
        self.meter.count_ticks(flight.ticks)
        self.states, self.collisions = self.world.states, self.world.collisions
        self.run_min_separation_m = flight.min_separation_m
        trace.ticks, trace.collisions, trace.collision_ticks = flight.ticks, flight.collisions, flight.collision_ticks
        return flight.collisions

    @property
    def status(self) -> np.ndarray:
        """(N,) firmware status words of the last tick (bits :class:`~formation_gym.firmware.Status`)."""
        return self.controller.status

    def has_status(self, flag: Status) -> np.ndarray:
        """(N,) bool: ``flag`` set in the last tick's status."""
        return (self.controller.status & int(flag)) != 0

    def close(self) -> None:
        self.world.close()


def build_stack(
    world: WorldSpec,
    *,
    num_vehicles: int,
    effects: Iterable[str],
    wind: WindSpec | Mapping[str, object] | None,
    vehicle: str,
    backend: Backend,
    substeps: int,
    gains: str,
    energy_model: str,
    sensor_noise: bool,
    gui: bool,
    vehicle_contacts: bool = True,
    group_size: int | None = None,
) -> FlightStack:
    """The flight stack of an env: ``world`` with the env's ``effects`` (and ``wind``, if given) switched on,
    the thesis avionics' sensor errors when ``sensor_noise`` is on. Shared by the single-UAV and formation envs.
    ``wind`` may be a mapping of :class:`~formation_gym.envs.world.WindSpec`'s fields (from YAML);
    ``vehicle_contacts=False`` lets the vehicles pass through each other; ``group_size`` splits them into groups that
    do not see each other (the copies of a vector env's task, one group each)."""
    spec = world.with_effects(parse_effects(effects))
    if wind is not None:
        spec = dataclasses.replace(spec, wind=wind if isinstance(wind, WindSpec) else wind_spec_from_mapping(wind))
    config = FlightStackConfig(
        vehicle=vehicle, num_vehicles=num_vehicles, world=spec, backend=backend, substeps=substeps, gains=gains,
        energy_model=energy_model, sensors=SensorSuite() if sensor_noise else None, vehicle_contacts=vehicle_contacts,
        group_size=group_size,
    )
    return FlightStack(config, gui=gui)


def ticks_per_agent_step(stack: FlightStack, agent_hz: int) -> int:
    """Controller ticks per agent decision at ``agent_hz``.

    Raises:
        ConfigError: ``agent_hz`` is not a positive integer dividing the controller rate.
    """
    controller_hz = round(1.0 / stack.dt)
    if isinstance(agent_hz, bool) or not isinstance(agent_hz, int) or agent_hz <= 0 or controller_hz % agent_hz:
        raise ConfigError("agent_hz", agent_hz, f"must be a positive integer dividing the controller rate {controller_hz} Hz")
    return controller_hz // agent_hz

"""The physics world: N quads, rotors, aerodynamic effects and wind over a rigid-body backend.

One :meth:`World.step` is one controller tick (default 0.004 s, 250 Hz),
made of ``substeps`` equal backend steps. Each substep: the motors move
toward their commands (first-order lag), rotor thrusts are scaled by ground
effect, summed into a body wrench through the vehicle's thrust-to-wrench
matrix, the drag forces on the airspeed (wind and downwash included) are
added, and the backend integrates. The arithmetic is the world kernel's
(``src/fg_world.c``, and ``src/fg_rigid.c`` for the analytic backend's rigid bodies); on
both backends every tick runs in the C tick loop (:mod:`~formation_gym.envs.world.tick_loop`),
which can also close the loop through an estimator, a controller and an observer
(:meth:`World.fly`). Collisions seen in any substep are reported, with the minimum pairwise
separation of the vehicle centres. The vehicles may be split into groups
(``group_size``): those of different groups neither touch nor feel each other's
wakes, and each group's separation is measured on its own (the envs of a vector env).

Effect models (constants in ``src/fg_world.c``):

* ground effect: T_IGE / T_OGE = 1 / (1 - (R / (4 z))^2) per rotor hub at height z
  (Cheeseman & Bennett 1955), capped at z = R/2 (4/3);
* body drag: -0.5 rho (C_d A)_k |v_k| v_k per body axis on the airspeed;
* rotor drag (blade flapping): -k_d (sum_i w_i) v_xy in the rotor plane;
* downwash: each wake is a turbulent round jet below its source, of speed
  w_0 = 2 sqrt(T / (2 rho A)), contracted radius R_0 = sqrt(A / pi) / sqrt(2),
  widening as R_0 + 0.1 dz, centreline speed w_0 R_0 / R(dz), Gaussian radial profile;
  it adds to the wind at the vehicles below (source tilt ignored);
* wind: a constant mean plus Dryden turbulence (:mod:`~formation_gym.envs.world.wind`).
"""

from __future__ import annotations

import bisect
import ctypes
import dataclasses
import math
from collections.abc import Sequence
from itertools import combinations
from typing import NamedTuple

import numpy as np

from formation_gym.arrays import read_only
from formation_gym.envs.world.analytic_backend import AnalyticBackend
from formation_gym.envs.world.backend import POSITION, ROTATION, STATE_WIDTH, Backend
from formation_gym.envs.world.kernel import Model, RotorParams, address, load_kernel
from formation_gym.envs.world.pybullet_backend import PybulletBackend
from formation_gym.envs.world.rotation import yaw_to_quaternion
from formation_gym.envs.world.rotors import MotorBank
from formation_gym.envs.world.spec import AeroEffect, WorldSpec
from formation_gym.envs.world.states import PACKED_WIDTH, CollisionEvent, VehicleStates
from formation_gym.envs.world.tick_loop import ContactScreen, TickLoop
from formation_gym.envs.world.wind import WindField
from formation_gym.errors import ConfigError, EnvClosedError, NonFiniteInputError
from formation_gym.vehicles import VehicleParams, load_vehicle

class Flight(NamedTuple):
    """What :meth:`World.fly` flew: every collision event, tick by tick; the ticks flown; the least distance
    between two vehicle centres at the ends of those ticks, m (inf for one vehicle, or with vehicle contacts
    off; in a world of several vehicle groups an (N / g,) array, each group's least distance, inf for a group of
    one); the tick of the run (0-based) at which each collision event was seen."""

    collisions: tuple[CollisionEvent, ...]
    ticks: int
    min_separation_m: float | np.ndarray
    collision_ticks: tuple[int, ...] = ()


#: Slack of the contact screen beyond a vehicle's bounding sphere, m: well above Bullet's contact
#: processing distance (its collision margin, 0.04 m, plus the contact breaking threshold, 0.02 m), so a
#: substep the screen clears has no contact point to report.
CONTACT_SCREEN_MARGIN_M = 0.1

#: Switch each vehicle's ground pair off in pybullet while the vehicle cannot reach the ground within a tick
#: (see :class:`~formation_gym.envs.world.tick_loop.ContactScreen`): Bullet then skips testing it against the
#: infinite plane, about a tenth of a hovering env step. Every contact is still made and reported, and a
#: vehicle's flight alone (take-off, landing, obstacles) keeps the bits of the unswitched world. When a vehicle
#: already touching another body reaches the ground, Bullet solves its contacts in another order than it
#: would have with the pair on all along, and the pile that follows drifts apart from the unswitched world's:
#: in the world tests' pile-up of three vehicles, by at most 0.3 mm/s in impact speed, with the same contacts
#: tick by tick. Runs stay deterministic; set this to False for the unswitched world.
GROUND_PAIR_SWITCH = True

#: Vehicles per pybullet client in a world of several vehicle groups (of one each on pybullet: a vector env's envs;
#: without the GUI): Bullet's broadphase sorts every overlapping pair of bounding boxes before the collision filter drops it,
#: so N vehicles at one spot (a vector env's envs at their task's start) cost O(N^2) per step in one client; in
#: clients of this many, O(N). Each client steps once per substep, which is what bounds it below.
VEHICLES_PER_CLIENT = 8

#: Controller period of the thesis autopilot, s (250 Hz).
DEFAULT_DT = 0.004


class World:
    """N identical quadcopters in a world of obstacles.

    Args:
        vehicle: Vehicle parameters (default: the thesis F450 quad).
        num_vehicles: N >= 1.
        spec: Obstacles, ground, effects and wind.
        backend: ``Backend.PYBULLET`` (default) or ``Backend.ANALYTIC``, or its name.
        dt: Length of one :meth:`step`, s.
        substeps: Backend steps per :meth:`step` (integer >= 1).
        gui: Show the pybullet GUI (pybullet backend only).
        vehicle_contacts: Vehicles collide with (and report contacts with) each other. Off, they pass through each
            other and report none (on pybullet a collision filter keeps Bullet from pairing them), and
            :meth:`fly` does not measure their separation (it reports inf): the vehicles of independent envs can
            share one world so, overlapping in space.
        group_size: g, vehicles per group (g divides N; None: one group of all N). Vehicles i and j touch (with
            ``vehicle_contacts``), feel each other's downwash and are measured for separation only when
            ``i // g == j // g``: the vehicles of the envs of a vector env, each env one group, fly in one world
            as each env's alone would, bit for bit. With g < N, :meth:`fly` and :attr:`min_separation_m` give
            one separation per group (an (N / g,) array). On pybullet, groups of one use a collision filter mask
            (as ``vehicle_contacts=False``) and fly in pybullet clients of :data:`VEHICLES_PER_CLIENT` vehicles
            (the same bits as in one); groups of 1 < g < N are refused (``ConfigError``): Bullet's 32-bit
            collision filter groups cannot keep many groups apart, and a filter per pair of vehicles of different
            groups did not fly each group bit for bit as its own world (the world README, "Vehicle groups").

    Example:
        >>> import numpy as np
        >>> from formation_gym.envs.world import World
        >>> world = World()
        >>> states = world.reset(positions=np.array([[0.0, 0.0, 1.0]]), hover=True)
        >>> states = world.step(np.full((1, 4), world.vehicle.hover_rotor_speed))
        >>> bool(abs(states.position[0, 2] - 1.0) < 1e-3)
        True
        >>> world.close()
    """

    def __init__(
        self,
        vehicle: VehicleParams | None = None,
        num_vehicles: int = 1,
        spec: WorldSpec | None = None,
        backend: Backend | str = Backend.PYBULLET,
        dt: float = DEFAULT_DT,
        substeps: int = 1,
        gui: bool = False,
        *,
        vehicle_contacts: bool = True,
        group_size: int | None = None,
    ) -> None:
        if isinstance(num_vehicles, bool) or not isinstance(num_vehicles, int) or num_vehicles < 1:
            raise ConfigError("num_vehicles", num_vehicles, "must be an integer >= 1")
        group_size = num_vehicles if group_size is None else group_size
        if isinstance(group_size, bool) or not isinstance(group_size, int) or group_size < 1 or num_vehicles % group_size:
            raise ConfigError("group_size", group_size, f"must be None or an integer >= 1 dividing num_vehicles ({num_vehicles})")
        if isinstance(substeps, bool) or not isinstance(substeps, int) or substeps < 1:
            raise ConfigError("substeps", substeps, "must be an integer >= 1")
        if not (isinstance(dt, (int, float)) and np.isfinite(dt) and dt > 0):
            raise ConfigError("dt", dt, "must be a finite number of seconds > 0")
        try:
            self.backend_kind = Backend(backend)
        except ValueError:
            raise ConfigError("backend", backend, f"must be one of {[item.value for item in Backend]}") from None
        self.vehicle = vehicle if vehicle is not None else load_vehicle()
        self.spec = spec if spec is not None else WorldSpec()
        self.num_vehicles = num_vehicles
        self.dt = float(dt)
        self.substeps = substeps
        substep_dt = self.dt / substeps
        self._closed = False
        self.vehicle_contacts = bool(vehicle_contacts)
        self.group_size = group_size
        """g, vehicles per group (:attr:`num_vehicles` for one group)."""
        self.num_groups = num_vehicles // group_size
        grouped = self.num_groups > 1
        if grouped and group_size > 1 and self.backend_kind is Backend.PYBULLET:
            raise ConfigError(
                "group_size", group_size,
                "vehicle groups of more than one vehicle need backend='analytic': Bullet's 32-bit collision filter "
                "groups cannot keep many groups apart, and a filter per pair of vehicles of different groups does not "
                "fly each group bit for bit as its own world",
            )
        pairs_touch = self.vehicle_contacts and group_size > 1  # some pair of vehicles may touch
        self.backend: PybulletBackend | AnalyticBackend
        if self.backend_kind is Backend.PYBULLET:
            self.backend = PybulletBackend(
                self.vehicle, num_vehicles, self.spec, substep_dt, gui=gui, vehicle_contacts=pairs_touch,
                vehicles_per_client=VEHICLES_PER_CLIENT if grouped and not gui else None,
            )
        else:
            self.backend = AnalyticBackend(
                self.vehicle, num_vehicles, self.spec, substep_dt, vehicle_contacts=pairs_touch
            )
        self.motors = MotorBank(self.vehicle, num_vehicles, substep_dt)
        self.wind = WindField(self.spec.wind, substep_dt)
        effects = self.spec.effects
        self._wind_on = AeroEffect.WIND in effects
        self._turbulent = self._wind_on and self.wind.turbulent
        self.model = self._kernel_model(effects)
        """The airframe and switched-on effects as the world kernel sees them (``fgw_model``)."""
        self._moving_air = self._wind_on or bool(self.model.downwash)
        # Effects that read the state inside the tick need it after every substep.
        self._state_every_substep = self._moving_air or any(
            (self.model.ground_effect, self.model.body_drag, self.model.rotor_drag)
        )
        self._separations = np.full(self.num_groups, math.inf) if grouped else None
        """Each group's least separation over the last :meth:`fly` (the tick loop writes it; several groups)."""
        self._pairs = np.array(list(combinations(range(group_size), 2)), dtype=int).reshape(-1, 2)
        """(P, 2) the vehicle pairs of a group, numbered within it (with one group: every pair)."""
        if not grouped:
            # Incidence matrix of the pairs: (P, N) @ positions (N, 3) gives every p_i - p_j exactly (entries +-1, 0).
            self._pair_difference = np.zeros((len(self._pairs), num_vehicles))
            self._pair_difference[np.arange(len(self._pairs)), self._pairs[:, 0]] = 1.0
            self._pair_difference[np.arange(len(self._pairs)), self._pairs[:, 1]] = -1.0
        self._rng = np.random.default_rng()
        self.time = 0.0
        self.collisions: tuple[CollisionEvent, ...] = ()
        # Buffers the kernel writes every substep (their addresses are fixed for the world's life).
        self._raw = np.zeros((num_vehicles, STATE_WIDTH))
        self._rotation = self._raw[:, ROTATION].reshape(-1, 3, 3)
        self._air = np.zeros((num_vehicles, 3))
        self._packed = np.zeros((num_vehicles, PACKED_WIDTH))
        self._force, self._torque = np.zeros((num_vehicles, 3)), np.zeros((num_vehicles, 3))
        self._speed_before = np.zeros(num_vehicles)
        self._kernel = load_kernel()
        self._model_ref = ctypes.byref(self.model)
        self._pointers = {
            name: address(array)
            for name, array in (("raw", self._raw), ("speeds", self.motors.speeds), ("thrust", self.motors.thrust),
                                ("air", self._air), ("packed", self._packed), ("wind", self.wind.velocity))
        }
        self._single_separation: float | np.ndarray | None = float("inf") if num_vehicles == 1 else None
        if grouped and group_size == 1:
            self._single_separation = read_only(np.full(self.num_groups, math.inf))
        buffers = (self._raw, self.motors.speeds, self.motors.thrust, self._air, self._packed, self._force,
                   self._torque, self._speed_before)
        wind = None
        if self._wind_on:
            wind = (ctypes.addressof(self.wind.kernel_wind) if self._turbulent else None, self.wind.state, self.wind.velocity)
        screen = None
        if isinstance(self.backend, PybulletBackend):
            frame = self.vehicle.airframe
            reach = math.hypot(frame.collision_radius, 0.5 * frame.collision_height) + CONTACT_SCREEN_MARGIN_M
            boxes = np.array([obstacle.bounding_box for obstacle in self.spec.obstacles], dtype=float).reshape(-1, 6)
            screen = ContactScreen(reach, self.spec.ground, boxes, switch_ground_pairs=GROUND_PAIR_SWITCH,
                                   vehicle_contacts=pairs_touch)
        self._loop = TickLoop(
            self.backend, ctypes.addressof(self.model), substeps, buffers, moving_air=self._moving_air,
            state_every_substep=self._state_every_substep, wind=wind, tick_dt=self.dt,
            measure_separation=pairs_touch, screen=screen, group_size=group_size, separations=self._separations,
        )
        self._loop.read()
        self._refresh_air_and_rows()
        self._publish()

    def _kernel_model(self, effects: frozenset[AeroEffect]) -> Model:
        frame = self.vehicle.airframe
        model = Model()
        model.rotors = RotorParams(self.motors.lag_gain, self.motors.max_speed, self.motors.thrust_coefficient)
        model.thrust_to_wrench[:] = np.asarray(self.vehicle.thrust_to_wrench, dtype=float).ravel().tolist()
        model.rotor_offsets[:] = np.asarray(self.vehicle.rotor_positions, dtype=float).ravel().tolist()
        model.rotor_radius = frame.rotor_radius
        model.drag_area[:] = [float(value) for value in frame.body_drag_area]
        model.rotor_drag_coefficient = frame.rotor_drag_coefficient
        model.air_density = self.spec.air_density
        model.disk_area_total = 4.0 * self.vehicle.rotor_disk_area
        model.ground_effect = int(AeroEffect.GROUND_EFFECT in effects and self.spec.ground)
        model.body_drag = int(AeroEffect.BODY_DRAG in effects)
        model.rotor_drag = int(AeroEffect.ROTOR_DRAG in effects)
        model.downwash = int(AeroEffect.DOWNWASH in effects and self.group_size > 1)  # a wake reaches its group only
        return model

    # ------------------------------------------------------------------ episode control
    def reset(
        self,
        positions: np.ndarray | None = None,
        yaws: np.ndarray | None = None,
        *,
        seed: int | None = None,
        rng: np.random.Generator | None = None,
        hover: bool | np.ndarray = False,
    ) -> VehicleStates:
        """Put the vehicles at rest at ``positions`` (N, 3) m with headings ``yaws`` (N,) rad.

        Args:
            positions: Start positions, world ENU, m; default a row along x, 1 m apart,
                resting on the ground.
            yaws: Start headings about world z, rad; default 0.
            seed: Seeds a fresh random generator for wind turbulence.
            rng: Or pass the generator to draw from (e.g. an env's ``np_random``).
            hover: Start with the rotors spinning at the hover speed (else stopped); a bool for
                all vehicles or an (N,) bool array.

        Returns:
            The state after the reset.

        Raises:
            EnvClosedError: After :meth:`close`.
        """
        self.require_open("reset()")
        count = self.num_vehicles
        if positions is None:
            rest_height = 0.5 * self.vehicle.airframe.collision_height
            positions = np.column_stack([np.arange(count, dtype=float), np.zeros(count), np.full(count, rest_height)])
        positions, yaws = self._poses(count, positions, yaws)
        if rng is not None:
            self._rng = rng
        elif seed is not None:
            self._rng = np.random.default_rng(seed)
        self.backend.reset(positions, yaw_to_quaternion(yaws))
        hovering = np.broadcast_to(np.asarray(hover, dtype=bool), (count,))
        self.motors.reset(np.where(hovering, self.vehicle.hover_rotor_speed, 0.0)[:, None])
        self.wind.reset(self._rng)
        self.time = 0.0
        self.collisions = ()
        self._settle(None)
        return self._states

    def reset_vehicles(
        self,
        indices: Sequence[int],
        positions: np.ndarray,
        yaws: np.ndarray | None = None,
        *,
        hover: bool | np.ndarray = False,
    ) -> VehicleStates:
        """Put only the vehicles ``indices`` at rest at ``positions`` (K, 3) m with headings ``yaws`` (K,) rad (default
        0), rotors at hover speed where ``hover`` (a bool or a (K,) bool array), else stopped; the other vehicles,
        the wind, the clock and :attr:`collisions` are left as they are.

        A vehicle reset so flies on as vehicle 0 of a fresh one-vehicle world reset at the same pose would, bit for
        bit, as long as nothing couples it to the others (vehicle contacts off or out of reach, no downwash, or the
        others in other vehicle groups; a whole group reset so flies as a fresh world of that group would; on
        pybullet a vehicle resting on the ground while another is reset may drift in its last bits: Bullet's contact
        refresh of the reset runs over every pair). Its speed at the end of the last tick is gone, so its next
        ground-pair switch and contact speeds are those of a vehicle at rest.

        Raises:
            ConfigError: An index out of range or repeated, or poses of the wrong shape or not finite.
            EnvClosedError: After :meth:`close`.
        """
        self.require_open("reset_vehicles()")
        rows = [int(index) for index in np.asarray(indices, dtype=int).ravel()]
        if len(set(rows)) != len(rows) or not all(0 <= index < self.num_vehicles for index in rows):
            raise ConfigError("indices", indices, f"must be distinct vehicle indices in [0, {self.num_vehicles})")
        count = len(rows)
        positions, yaws = self._poses(count, positions, yaws)
        if count == 0:
            return self._states
        self.backend.reset_vehicles(rows, positions, yaw_to_quaternion(yaws))
        hovering = np.asarray(hover, dtype=bool)
        if hovering.shape != (count,):  # (a bool for all: spread it)
            hovering = np.broadcast_to(hovering, (count,))
        self.motors.reset(np.where(hovering, self.vehicle.hover_rotor_speed, 0.0)[:, None], vehicles=rows)
        self._settle(rows)
        return self._states

    @staticmethod
    def _poses(count: int, positions: np.ndarray, yaws: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """``positions`` (count, 3) and ``yaws`` (count,) as finite float arrays (yaws default 0).

        Raises:
            ConfigError: On another shape or a non-finite entry.
        """
        positions = np.asarray(positions, dtype=float)
        yaws = np.zeros(count) if yaws is None else np.asarray(yaws, dtype=float)
        if positions.shape != (count, 3) or not np.isfinite(positions).all():
            raise ConfigError("positions", positions, f"must be a finite array of shape ({count}, 3)")
        if yaws.shape != (count,) or not np.isfinite(yaws).all():
            raise ConfigError("yaws", yaws, f"must be a finite array of shape ({count},)")
        return positions, yaws

    def _settle(self, vehicles: list[int] | None) -> None:
        """After placing the bodies of ``vehicles`` (None: all): read the states, the thrusts of those vehicles' rotors
        at their new heights, the air and the rows, and publish the state."""
        self._loop.read()
        if self.model.ground_effect:
            factor = np.empty((self.num_vehicles, 4))
            self._kernel.fgw_ground_factor(self._model_ref, self.num_vehicles, self._pointers["raw"], address(factor))
            self.motors.update_thrust(factor, vehicles)
        else:
            self.motors.update_thrust(vehicles=vehicles)
        if self._moving_air:
            self._update_air(vehicles)
        self._pack_rows()
        self._publish()

    def step(self, rotor_speed_commands: np.ndarray, ticks: int = 1) -> VehicleStates:
        """Advance ``ticks`` ticks with the rotor speed commands (N, 4) rad/s held over them.

        :attr:`collisions` then holds every collision event of those ticks.

        Raises:
            NonFiniteInputError: If a command is NaN or inf (nothing is advanced).
            ConfigError: If the commands' shape is not (N, 4) or ``ticks`` is not a positive integer.
            EnvClosedError: After :meth:`close`.
        """
        self.require_open("step()")
        commands = self.motors.check(rotor_speed_commands)
        if ticks != 1 and (isinstance(ticks, bool) or not isinstance(ticks, int) or ticks < 1):
            raise ConfigError("ticks", ticks, "must be an integer >= 1")
        _, bad_command, _, events, _, _ = self._loop.run(ticks, commands, self._noise(ticks))
        if bad_command >= 0:
            raise NonFiniteInputError("rotor_speed_commands", commands)
        self.time += ticks * self.dt
        self.collisions = events
        self._publish()
        return self._states

    def use_pybullet_python_functions(self) -> None:
        """Make the C tick loop call pybullet's Python functions instead of its C API from now on: the same
        bits, more slowly (for comparisons, ``formation-gym bench tick``). No effect on the analytic backend."""
        self.require_open("use_pybullet_python_functions()")
        self._loop.use_python_functions()

    @property
    def uses_pybullet_c_api(self) -> bool:
        """Whether the C tick loop submits through pybullet's b3 C API (else through its Python functions;
        the same bits either way, see :mod:`~formation_gym.envs.world.bullet_c_api`). False on the analytic backend."""
        return self._loop.uses_c_api

    def attach(
        self,
        controller: tuple[int, object, int, np.ndarray] | None,
        observer: tuple[int, object, int] | None,
        trace: tuple[np.ndarray, np.ndarray | None, np.ndarray | None] | None = None,
        estimator: tuple[int, object, int, np.ndarray] | None = None,
    ) -> None:
        """Hooks for :meth:`fly`: ``controller = (function, context, context address, commands)`` steps before
        each tick on the packed states (or on the estimate rows) and writes the (N, 4) rotor speed ``commands`` the
        tick flies; ``estimator = (function, context, context address, estimates)`` runs before the controller and
        writes the (N, 24) estimate rows it reads; ``observer = (function, context, context address)`` runs after
        each tick on the packed states (C functions, see :mod:`~formation_gym.envs.world.tick_loop`). Each
        ``context`` is kept alive while its hook is attached: it must own every buffer that the C struct at the
        context address points into (the hook's owner, not only the struct);
        ``trace = (rows, tally, tallies)`` records each tick of a run
        (:meth:`TickLoop.set_trace <formation_gym.envs.world.tick_loop.TickLoop.set_trace>`). None leaves a hook as
        it is.

        Raises:
            EnvClosedError: After :meth:`close`.
        """
        self.require_open("attach()")
        loop = self._loop
        if controller is not None:
            loop.set_controller(*controller)
        if estimator is not None:
            loop.set_estimator(*estimator)
        if observer is not None:
            loop.set_observer(*observer)
        if trace is not None:
            loop.set_trace(*trace)

    def fly(self, ticks: int) -> Flight:
        """Fly ``ticks`` ticks under the attached controller (and estimator and observer) in one C call.

        Returns:
            Every collision event seen, tick by tick, the ticks flown, the least separation over them (one per
            vehicle group with several) and the tick of each event. :attr:`collisions` holds the last tick's events.

        Raises:
            NonFiniteInputError: The observer's input was not finite.
            EnvClosedError: After :meth:`close`.
        """
        self.require_open("fly()")
        flown, bad_command, bad_observer, every, ticks_seen, least = self._loop.run(ticks, None, self._noise(ticks))
        if least is None:  # several vehicle groups: each one's (groups of one vehicle: a shared array of inf)
            least = self._single_separation if self.group_size == 1 else read_only(self._separations.copy())
        self.time += flown * self.dt
        if every:  # the events of the last tick flown (ordered by tick)
            last = flown - 1
            self.collisions = every[bisect.bisect_left(ticks_seen, last):bisect.bisect_right(ticks_seen, last)]
        else:
            self.collisions = every
        self._publish()
        if bad_command >= 0 or bad_observer >= 0:
            what = "rotor command of the controller" if bad_command >= 0 else "rotor state (thrusts, speeds, airspeed) of vehicle"
            raise NonFiniteInputError(what, max(bad_command, bad_observer))
        return Flight(every, flown, least, ticks_seen)

    def _noise(self, ticks: int) -> np.ndarray | None:
        """The wind filter's unit normals for ``ticks`` ticks (None without turbulence)."""
        return self.wind.noise(ticks * self.substeps) if self._turbulent else None

    def close(self) -> None:
        """Disconnect the backend (safe to call again). Every later call that steps, resets or reads the world
        raises :class:`~formation_gym.errors.EnvClosedError`, and the C tick loop refuses to run: pybullet
        hands the freed client id to the next world that connects. A world dropped unclosed disconnects its
        pybullet client when it is garbage-collected."""
        self._loop.close()
        self.backend.close()
        self._closed = True

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` was called."""
        return self._closed

    def require_open(self, what: str) -> None:
        """Refuse ``what`` (the call, named in the error) once the world is closed.

        Raises:
            EnvClosedError: After :meth:`close`.
        """
        if self._closed:
            raise EnvClosedError(what)

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    # ------------------------------------------------------------------ state
    @property
    def states(self) -> VehicleStates:
        """The current state (its arrays are never written again, safe to keep).

        Raises:
            EnvClosedError: After :meth:`close`.
        """
        self.require_open("states")
        return self._states

    @property
    def min_separation_m(self) -> float | np.ndarray:
        """Minimum distance between two vehicle centres at the last state read, m (inf for one vehicle); with
        several vehicle groups an (N / g,) read-only array, each group's (inf for a group of one).

        Each squared distance is summed x, y, z in that order, as the C tick loop sums it (the same bits on
        every CPU).

        Raises:
            EnvClosedError: After :meth:`close`.
        """
        self.require_open("min_separation_m")
        if self._min_separation is None:
            if self.num_groups > 1:
                positions = self._raw[:, POSITION].reshape(self.num_groups, self.group_size, 3)
                gaps = positions[:, self._pairs[:, 0]] - positions[:, self._pairs[:, 1]]
                x, y, z = gaps[..., 0], gaps[..., 1], gaps[..., 2]
                self._min_separation = read_only(np.sqrt(np.min(x * x + y * y + z * z, axis=1)))
            else:
                gaps = self._pair_difference @ self._raw[:, POSITION]
                x, y, z = gaps[:, 0], gaps[:, 1], gaps[:, 2]
                self._min_separation = math.sqrt(float(np.min(x * x + y * y + z * z)))
        return self._min_separation

    @property
    def rotation_matrices(self) -> np.ndarray:
        """Body-to-world rotation matrices of the current state, (N, 3, 3).

        Raises:
            EnvClosedError: After :meth:`close`.
        """
        self.require_open("rotation_matrices")
        return self._rotation.copy()

    def _refresh_air_and_rows(self) -> None:
        if self._moving_air:
            self._update_air(None)
        self._pack_rows()

    def _update_air(self, vehicles: list[int] | None) -> None:
        """The air velocity at each vehicle of the groups of ``vehicles`` (None: all; wind + downwash) from the last
        read and the current thrusts (the kernel's call on each group alone: a wake reaches its group only)."""
        pointers, wind = self._pointers, self._pointers["wind"] if self._wind_on else None
        if self.num_groups == 1:
            self._kernel.fgw_air_velocity(self._model_ref, self.num_vehicles, pointers["raw"], pointers["thrust"], wind,
                                          pointers["air"])
            return
        size = self.group_size
        groups = range(self.num_groups) if vehicles is None else sorted({vehicle // size for vehicle in vehicles})
        for group in groups:
            first = group * size
            self._kernel.fgw_air_velocity(
                self._model_ref, size, address(self._raw[first:]), address(self.motors.thrust[first:]), wind,
                address(self._air[first:]),
            )

    def _pack_rows(self) -> None:
        """The state rows (body-frame rates and airspeed, rotor speeds and thrusts) from the last read."""
        pointers = self._pointers
        self._kernel.fgw_pack_states(
            self.num_vehicles, pointers["raw"], pointers["speeds"], pointers["thrust"],
            pointers["air"] if self._moving_air else None, pointers["packed"],
        )

    def _publish(self) -> None:
        """The current state as a fresh :class:`VehicleStates`."""
        self._min_separation = self._single_separation
        self._states = VehicleStates.adopt(self.time, self._packed.copy())


def describe(world: World) -> dict[str, object]:
    """A JSON-ready description of the world's configuration (for result files)."""
    return {
        "vehicle": world.vehicle.name,
        "num_vehicles": world.num_vehicles,
        "backend": world.backend_kind.value,
        "dt": world.dt,
        "substeps": world.substeps,
        "effects": sorted(effect.value for effect in world.spec.effects),
        "obstacles": [dataclasses.asdict(obstacle) | {"type": type(obstacle).__name__} for obstacle in world.spec.obstacles],
    }

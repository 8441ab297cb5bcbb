"""The controller tick loop of a world, in C (``loop/``, module ``_tick_loop``), over either rigid-body backend.

One :class:`TickLoop` flies whole ticks without returning to the interpreter:
per substep the world kernel's arithmetic (motor lag, ground effect, wrench, drag,
wind, downwash), then the bodies' step, their states and contacts; per tick the packed vehicle
states. The bodies are pybullet's (one force and one torque per body through pybullet's own
functions, ``stepSimulation``, the contact list and the body states) or the analytic
backend's rigid-body model (RK4, ground floor and contacts of ``src/fg_rigid.c``, for all N
vehicles at once). The same binary holds the world kernel (``src/``, compiled once), which
:mod:`.kernel` opens with ctypes and checks. On pybullet, where its b3 C API is found (:mod:`.bullet_c_api`),
the loop submits its forces, steps and state requests through it, else through pybullet's
Python functions; both give the same bits. Three optional C hooks close the loop, each a function
address with its context: an *estimator* called before each tick on the packed states (the sensor
estimator's ``fgs_estimate``), which writes the estimate rows; a *controller* called next on those rows
(or on the true ones without an estimator; the firmware's ``fg_step_rows``) whose rotor commands the tick
then flies; and an *observer* called after each tick (the energy meter's ``fge_meter_tick``). An optional
*trace* records each tick of a run: its packed states and a copy of a tally (the meter's cumulative
energy), so that Python can look inside an agent step after it was flown without running per tick.
The world that owns the loop owns every buffer it writes, and closes the loop with its bodies
(:meth:`TickLoop.close`).

A run returns its contacts as :class:`~.states.CollisionEvent` objects, built in C: each side of each contact
seen after a substep (a vehicle, what it touched, and the vehicle's speed just before that substep) is kept,
then the run gives one event per (tick, vehicle, kind, other index) with the highest such speed, ordered by
that key (tick, vehicle, :data:`KIND_CODES` code, other index), and the tuple of their ticks.
"""

from __future__ import annotations

import numpy as np
import pybullet

from formation_gym.envs.world import _tick_loop, bullet_c_api
from formation_gym.envs.world.analytic_backend import AnalyticBackend
from formation_gym.envs.world.kernel import load_kernel
from formation_gym.envs.world.pybullet_backend import PybulletBackend
from formation_gym.envs.world.states import PACKED_WIDTH, CollisionEvent, CollisionKind

#: Kind codes of the C loop's contact events, in CollisionKind order (FGW_CONTACT_*, src/fg_rigid.h).
KIND_CODES: dict[CollisionKind, int] = {CollisionKind.GROUND: 0, CollisionKind.OBSTACLE: 1, CollisionKind.VEHICLE: 2}
KIND_OF_CODE = {code: kind for kind, code in KIND_CODES.items()}


def _address(array: np.ndarray | None) -> int | None:
    return None if array is None else int(array.ctypes.data)


class ContactScreen:
    """What the pybullet loop knows of the world to skip ``getContactPoints`` and the ground tests it cannot need.

    A substep in which no vehicle's bounding sphere reaches the ground, a box or (with vehicle contacts) another
    sphere of its vehicle group (:class:`TickLoop`'s ``group_size``) skips ``getContactPoints`` (no contact is
    possible); the others ask pybullet. With ``switch_ground_pairs``,
    before each tick a vehicle whose sphere cannot reach the ground within the tick (at its current speed) has its
    ground pair switched off in pybullet's collision filter, so that Bullet skips testing it against the infinite
    plane; it is switched back on before the sphere can reach the ground. Every contact is still seen; see
    :data:`~formation_gym.envs.world.world.GROUND_PAIR_SWITCH` for what changes in the last bits.

    Args:
        reach: Every vehicle's bounding-sphere radius plus a margin, m.
        ground: There is a ground plane at z = 0.
        boxes: The obstacles' axis-aligned bounds (K, 6) ``(x0, y0, z0, x1, y1, z1)``, m.
        switch_ground_pairs: Switch the ground pairs as above.
        vehicle_contacts: Vehicles of a group collide with each other.
    """

    def __init__(self, reach: float, ground: bool, boxes: np.ndarray, *, switch_ground_pairs: bool,
                 vehicle_contacts: bool) -> None:
        self.boxes = np.ascontiguousarray(boxes, dtype=np.float64).reshape(-1, 6)
        self.arguments = (float(reach), bool(ground), _address(self.boxes) if len(self.boxes) else None,
                          len(self.boxes), bool(switch_ground_pairs), bool(vehicle_contacts))


class TickLoop:
    """The C tick loop over ``bodies``, writing the world's buffers.

    Args:
        bodies: The pybullet client and bodies, or the analytic model's bodies.
        model_address: Address of the world's ``fgw_model``.
        substeps: Backend steps per tick.
        buffers: raw (N, 22), speeds (N, 4), thrusts (N, 4), air (N, 3), packed (N, 24), force (N, 3),
            torque (N, 3) and speed_before (N,) float64 C-contiguous arrays, kept alive by the caller.
        moving_air: Wind or downwash is on: the air velocity is updated after every substep.
        state_every_substep: Read the bodies after every substep (effects read the state), not only the last.
        wind: ``(fgw_wind address or None for a constant wind, state, velocity)``, or ``None`` for no wind.
        tick_dt: The controller period, s.
        measure_separation: ``run`` measures the least distance between vehicle centres of a group (off for
            vehicles that do not see each other: O(N^2) per tick for nothing; it reports inf).
        screen: The pybullet contact screen (required on pybullet, unused on the analytic backend).
        group_size: Vehicle groups of g vehicles (g divides N; None: one group of N): vehicles i and j touch, feel
            each other's wakes and are measured for separation only when ``i // g == j // g`` (the vehicles of one
            env of a vector env). On pybullet the bodies' collision filters must already keep vehicles of
            different groups apart (the world sets them); the loop screens and reports contacts group by group.
        separations: With several groups, the (N / g,) float64 array into which ``run`` writes each group's
            least separation, m (required then, unused with one group).
    """

    def __init__(
        self,
        bodies: PybulletBackend | AnalyticBackend,
        model_address: int,
        substeps: int,
        buffers: tuple[np.ndarray, ...],
        *,
        moving_air: bool,
        state_every_substep: bool,
        wind: tuple[int | None, np.ndarray, np.ndarray] | None,
        tick_dt: float,
        measure_separation: bool = True,
        screen: ContactScreen | None = None,
        group_size: int | None = None,
        separations: np.ndarray | None = None,
    ) -> None:
        for array in buffers:
            if array.dtype != np.float64 or not array.flags.c_contiguous:
                raise ValueError("loop buffers must be C-contiguous float64 arrays")
        load_kernel()  # the loop's binary is the world kernel's: a stale build is refused before it flies
        count = buffers[0].shape[0]
        group_size = count if group_size is None else int(group_size)
        if group_size < count and (separations is None or separations.shape != (count // group_size,)
                                   or separations.dtype != np.float64 or not separations.flags.c_contiguous):
            raise ValueError("a tick loop of several vehicle groups needs a C-contiguous float64 array of one "
                             "separation per group")
        groups = {"group_size": group_size, "separations": _address(separations) if group_size < count else None}
        wind_addresses = None if wind is None else (wind[0], _address(wind[1]), _address(wind[2]))
        events = (CollisionEvent, tuple(KIND_OF_CODE[code] for code in range(len(KIND_OF_CODE))))
        common = (count, model_address, substeps, moving_air, state_every_substep,
                  tuple(_address(array) for array in buffers), wind_addresses, float(tick_dt), bool(measure_separation),
                  events)
        self._buffers = (*buffers, bodies, screen, separations)
        self._raw = buffers[0]
        self._hooks: list[object] = []
        self._trace: tuple[np.ndarray | None, ...] = ()
        self.c_api_note = ""
        """Why a pybullet loop calls pybullet's Python functions instead of its C API ("" when it uses the C API
        or flies analytic bodies)."""
        if isinstance(bodies, AnalyticBackend):
            self._loop = _tick_loop.Loop(*common, analytic=bodies.loop_arguments(), **groups)
            self._pybullet: PybulletBackend | None = None
        else:
            if screen is None:
                raise ValueError("a pybullet tick loop needs its contact screen")
            kinds = bodies.body_kinds()
            size = max(kinds) + 1
            codes, indices = [-1] * size, [0] * size
            for body, (kind, index) in kinds.items():
                codes[body], indices[body] = KIND_CODES[kind], index
            self._loop = _tick_loop.Loop(
                *common,
                pybullet=(pybullet, bodies.clients, bodies.vehicles_per_client, tuple(bodies.bodies), tuple(codes),
                          tuple(indices), screen.arguments),
                **groups,
            )
            self._pybullet = bodies
            self._use_c_api_where_found()
        self.run = self._loop.run
        """``run(ticks, commands, noise) -> (ticks flown, bad command, bad observer, events, event ticks, least
        separation)``: fly ``ticks`` ticks holding ``commands`` ((N, 4) rad/s, C-contiguous float64; the hooks stay
        idle), or the closed loop (estimator, controller and observer) when ``None``; ``noise`` holds the wind
        filter's ticks * substeps * 3 unit normals. It returns the whole ticks flown, the flat index of a non-finite
        command or -1, the vehicle whose observer input was not finite or -1, the run's collision events and the
        tick of each (two tuples of one length, module docstring), and the least distance between two vehicle
        centres at the ends of the ticks, m (inf for one vehicle, or unmeasured); with several vehicle groups None,
        each group's least distance (inf for a group of one) then being in ``separations``. The C method itself: a
        step crosses no Python frame here."""

    def _use_c_api_where_found(self) -> None:
        backend = self._pybullet
        found = bullet_c_api.lookup()
        if found.api is None:
            self.c_api_note = found.reason
        else:
            arguments = [found.api.loop_arguments(client) for client in backend.clients]
            self._loop.use_c_api((tuple(slot for slot, *_ in arguments), *arguments[0][1:]))
            if not self._c_api_agrees():
                self._loop.use_c_api(None)
                self.c_api_note = "pybullet's C API did not read the states its Python functions read"

    def use_python_functions(self) -> None:
        """Call pybullet's Python functions from now on instead of its C API (the same bits, more slowly); nothing
        on analytic bodies."""
        if self._pybullet is not None:
            self._loop.use_c_api(None)
            self.c_api_note = self.c_api_note or "switched to pybullet's Python functions"

    @property
    def uses_c_api(self) -> bool:
        """Whether the loop submits through pybullet's b3 C API (False on analytic bodies)."""
        return self._pybullet is not None and not self.c_api_note

    def _c_api_agrees(self) -> bool:
        """The bodies' states read through the C API equal, bit for bit, those of the Python functions (and the
        C API finds the client connected: a second copy of pybullet's library would hold no client)."""
        try:
            self._loop.read()
        except RuntimeError:
            return False
        backend = self._pybullet
        for index, (row, body) in enumerate(zip(self._raw, backend.bodies)):
            client = backend.client_of(index)
            position, quaternion = pybullet.getBasePositionAndOrientation(body, physicsClientId=client)
            velocity, angular = pybullet.getBaseVelocity(body, physicsClientId=client)
            if row[:13].tolist() != [*position, *velocity, *quaternion, *angular]:
                return False
        return True

    def set_controller(self, function: int, context: object, context_address: int, commands: np.ndarray) -> None:
        """Fly the controller ``function(context, rows)`` before each tick; it writes ``commands``
        ((N, 4) rotor speeds, rad/s, rows of adjacent doubles; kept alive with ``context``)."""
        if commands.strides[1] != 8 or commands.strides[0] % 8:
            raise ValueError("controller commands must be rows of adjacent doubles")
        self._hooks += [context, commands]
        self._loop.set_controller(function, context_address, _address(commands), commands.strides[0] // 8)

    def set_estimator(self, function: int | None, context: object, context_address: int | None,
                      estimates: np.ndarray | None) -> None:
        """Call ``function(context, rows, estimates)`` before the controller in each tick and hand the controller
        the (N, 24) ``estimates`` it wrote (C-contiguous float64, kept alive with ``context``); ``function`` None
        removes the estimator (the controller reads the true rows).

        Raises:
            ValueError: On estimate rows of another shape or layout.
        """
        if function is None:
            self._loop.set_estimator(None, None, None)
            return
        shape = (self._raw.shape[0], PACKED_WIDTH)
        if estimates is None or estimates.shape != shape or estimates.dtype != np.float64 or not estimates.flags.c_contiguous:
            raise ValueError(f"estimate rows must be a C-contiguous float64 array of shape {shape}")
        self._hooks += [context, estimates]
        self._loop.set_estimator(function, context_address, _address(estimates))

    def set_observer(self, function: int, context: object, context_address: int) -> None:
        """Call ``function(context, packed_rows)`` after each tick (``context`` is kept alive)."""
        self._hooks.append(context)
        self._loop.set_observer(function, context_address)

    def set_trace(self, rows: np.ndarray, tally: np.ndarray | None, tallies: np.ndarray | None) -> None:
        """Record each tick k of a run, for k < C = len(rows): the packed states into ``rows[k]`` ((C, N, 24))
        and, after the observer, the (N,) ``tally`` into ``tallies[k]`` ((C, N)); ticks beyond C are not
        recorded. The arrays are kept alive here until the next call.

        Raises:
            ValueError: On arrays of another shape or layout (C-contiguous float64 required).
        """
        arrays = (rows, tally, tallies)
        count = self._raw.shape[0]
        shapes = ((len(rows), count, PACKED_WIDTH), (count,), (len(rows), count))
        for array, shape in zip(arrays, shapes):
            if array is not None and (array.shape != shape or array.dtype != np.float64 or not array.flags.c_contiguous):
                raise ValueError(f"trace arrays must be C-contiguous float64 of shapes {shapes}")
        if (tally is None) != (tallies is None) or len(rows) < 1:
            raise ValueError("a trace needs at least one row, and a tally with its copies")
        self._trace = arrays
        self._loop.set_trace(*(_address(array) for array in arrays), len(rows))

    def read(self) -> None:
        """The bodies' states into the raw rows, then the air velocity and the packed rows (after a reset)."""
        self._loop.read()

    def close(self) -> None:
        """Refuse every later :attr:`run` and :meth:`read` (RuntimeError): the world closed its bodies, and a
        pybullet client id may belong to another world now. On the C API the loop also refuses, by itself, a client
        table entry that holds another handle than the one it was built for."""
        self._loop.close()

    def ground_pairs(self) -> tuple[bool, ...]:
        """Whether each vehicle's ground pair is switched on (it may reach the ground within a tick; pybullet)."""
        return self._loop.ground_pairs()


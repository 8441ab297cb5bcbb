"""The per-tick record of one agent step: what each controller tick of the step just flown ended in.

An agent step (1 / agent_hz s) is flown as several controller ticks (dt = 4 ms:
10 at 25 Hz) in one call, in C on the fast path
(:meth:`FlightStack.run <formation_gym.envs.flight.FlightStack.run>`). The
:class:`TickTrace` keeps, for each tick k = 0 .. ticks - 1 of the last call, the
packed vehicle states at the tick's end and the energy each vehicle has drawn
since reset by then, in preallocated buffers that the C tick loop fills (the
Python tick path fills the same ones), plus the tick at which each collision
event was seen. Nothing here runs per tick in Python: a task reads the trace
only on the step on which it has something to refine (the tick at which its
completion condition first held, :func:`first_tick`).

Tick k ends ``ticks - 1 - k`` controller periods before the step does, so with the
env's clock at the step's end ``end_s``, its time is
``end_s - (ticks - 1 - k) dt`` (:meth:`TickTrace.time_s`; the last tick's is
``end_s`` itself, bit for bit).
"""

from __future__ import annotations

import abc
from collections.abc import Callable

import numpy as np

from formation_gym.envs.energy.battery import SECONDS_PER_HOUR
from formation_gym.envs.world import CollisionEvent, CollisionKind, VehicleStates
from formation_gym.envs.world.states import PACKED_WIDTH


class _TickReadings(abc.ABC):
    """What a trace and a window of it read alike from their ``ticks``, ``dt``, ``rows`` and ``energy_wh``."""

    ticks: int
    dt: float
    rows: np.ndarray

    @abc.abstractmethod
    def energy_wh(self, tick: int) -> list[float]:
        """Energy drawn since reset at the end of ``tick``, Wh, per vehicle."""

    def time_s(self, tick: int, end_s: float) -> float:
        """The time at the end of ``tick``, s, on the clock that reads ``end_s`` at the end of the run."""
        return end_s - (self.ticks - 1 - tick) * self.dt

    def states(self, tick: int, end_s: float) -> VehicleStates:
        """The states at the end of ``tick`` (a copy), timed on the clock of :meth:`time_s`."""
        return VehicleStates.adopt(self.time_s(tick, end_s), self.rows[tick].copy())

    def completion(self, tick: int | None, end_s: float) -> tuple[float, list[float]]:
        """When and at what energy a task completed at ``tick`` (None: the last tick): (time s on the clock of
        :meth:`time_s`, (N) energy drawn since reset, Wh)."""
        tick = self.ticks - 1 if tick is None else tick
        return self.time_s(tick, end_s), self.energy_wh(tick)


class TickTrace(_TickReadings):
    """The controller ticks of the last :meth:`FlightStack.run <formation_gym.envs.flight.FlightStack.run>`.

    Args:
        num_vehicles: N.
        dt: Controller period, s.
        capacity: Ticks the buffers hold (:meth:`reserve` grows them).

    Attributes:
        rows: (capacity, N, 24) packed states at the end of each tick (columns of
            :data:`~formation_gym.envs.world.states.STATE_FIELDS`: world ENU m, m/s, quaternion [x, y, z, w], ...);
            rows ``[0, ticks)`` are the last run's.
        energy_j: (capacity, N) electrical energy drawn since reset at the end of each tick, J.
        capacity: Ticks the buffers hold.
        ticks: Ticks recorded of the last run.
        collisions: Every collision event of the last run, in the world's order.
        collision_ticks: The tick of the run at which each of :attr:`collisions` was seen.
    """

    def __init__(self, num_vehicles: int, dt: float, capacity: int = 1) -> None:
        self.num_vehicles = num_vehicles
        self.dt = dt
        self.ticks = 0
        self.collisions: tuple[CollisionEvent, ...] = ()
        self.collision_ticks: tuple[int, ...] = ()
        self._allocate(max(int(capacity), 1))

    def _allocate(self, capacity: int) -> None:
        self.rows = np.zeros((capacity, self.num_vehicles, PACKED_WIDTH))
        self.energy_j = np.zeros((capacity, self.num_vehicles))
        self.capacity = capacity

    def reserve(self, ticks: int) -> bool:
        """Make room for a run of ``ticks`` ticks; True when the buffers were replaced (whoever fills them
        must be given the new ones)."""
        if ticks <= self.capacity:
            return False
        self._allocate(ticks)
        return True

    def clear(self) -> None:
        """No run recorded (after a reset)."""
        self.ticks = 0
        self.collisions = self.collision_ticks = ()

    def row(self, tick: int, vehicle: int) -> list[float]:
        """Vehicle ``vehicle``'s packed state at the end of ``tick``, as Python floats (columns of
        :data:`~formation_gym.envs.world.states.STATE_FIELDS`)."""
        return self.rows[tick, vehicle].tolist()

    def energy_wh(self, tick: int) -> list[float]:
        """(N) energy drawn since reset at the end of ``tick``, Wh (the meter's ``energy_wh`` bits)."""
        return [joules / SECONDS_PER_HOUR for joules in self.energy_j[tick].tolist()]

    def first_contact_tick(self, vehicle: int, kind: CollisionKind) -> int | None:
        """The first tick of the run at which ``vehicle`` touched something of ``kind``, or None."""
        ticks = [
            tick for tick, event in zip(self.collision_ticks, self.collisions) if event.vehicle == vehicle and event.kind is kind
        ]
        return min(ticks) if ticks else None


class TraceWindow(_TickReadings):
    """The trace of ``count`` vehicles from ``first`` on, numbered from 0 (an env's vehicles in a vector env's
    stack): what :class:`TickTrace` offers a task, read through to the trace (no copy).

    Args:
        trace: The stack's trace.
        first: The window's first vehicle in the trace.
        count: Its vehicles.
    """

    def __init__(self, trace: TickTrace, first: int, count: int) -> None:
        self.trace, self.first, self.num_vehicles = trace, first, count
        self.dt = trace.dt

    @property
    def ticks(self) -> int:
        return self.trace.ticks

    @property
    def rows(self) -> np.ndarray:
        """(capacity, count, 24) the window's columns of :attr:`TickTrace.rows` (a view)."""
        return self.trace.rows[:, self.first : self.first + self.num_vehicles]

    def row(self, tick: int, vehicle: int) -> list[float]:
        return self.trace.row(tick, self.first + vehicle)

    def energy_wh(self, tick: int) -> list[float]:
        window = self.trace.energy_j[tick, self.first : self.first + self.num_vehicles]
        return [joules / SECONDS_PER_HOUR for joules in window.tolist()]

    def first_contact_tick(self, vehicle: int, kind: CollisionKind) -> int | None:
        return self.trace.first_contact_tick(self.first + vehicle, kind)


def first_tick(trace: TickTrace, holds: Callable[[int], bool], start: int = 0) -> int:
    """The first tick k >= ``start`` of the run at which ``holds(k)``; the run's last tick if none does.

    A task calls it on the step whose end met its success condition, with the condition evaluated on one
    tick: at the last tick that is the step-end condition itself, so the fallback is that tick.
    """
    for tick in range(start, trace.ticks):
        if holds(tick):
            return tick
    return trace.ticks - 1

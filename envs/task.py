"""The one Task base: what every task, for one vehicle or a formation, gives the env core.

A task is a small object over N vehicles (N = 1 for the single-UAV tasks);
arrays are (N, ...) in vehicle order. The env core
(:class:`~formation_gym.envs.core.FlightCore`) composes it with the flight
stack and the action codec. Call order per episode: :meth:`Task.reset`; per
agent step :meth:`Task.links_lost` (before the actions are sent) and
:meth:`Task.evaluate` (after the step's controller ticks). A task never touches
the world or the firmware: it sees the vehicles' states and the step's trace. What the agents see is the concern of
the two task kinds: :class:`~formation_gym.envs.single.task.SingleTask` gives
one :class:`~formation_gym.envs.single.task.Target`,
:class:`~formation_gym.envs.formation.tasks.FormationTask` a
:class:`~formation_gym.envs.formation.tasks.TaskView` of every agent.

Completion is resolved to the controller tick: :meth:`Task.evaluate` gets the
:class:`~formation_gym.envs.tick_trace.TickTrace` of the agent step just flown
and, on the step it declares success, names the tick of that step at which its
condition first held (``completion_tick`` of its verdict); the env reports the
time and energy at that tick.
"""

from __future__ import annotations

import abc
import dataclasses
from typing import Protocol

import numpy as np

from formation_gym.envs.actions import Arena
from formation_gym.envs.tick_trace import TickTrace
from formation_gym.envs.world import CollisionEvent, VehicleStates, WorldSpec


@dataclasses.dataclass(frozen=True)
class Start:
    """Initial poses: positions (N, 3) m, world ENU, and yaws (N,) rad; every vehicle starts at rest."""

    positions: np.ndarray
    yaws: np.ndarray

    @classmethod
    def single(cls, position: np.ndarray, yaw: float) -> Start:
        """The start of one vehicle at ``position`` (3,) m with heading ``yaw`` rad."""
        return cls(np.asarray(position, dtype=float)[None, :], np.array([float(yaw)]))


class Verdict(Protocol):
    """What the core reads of a task's verdict on an agent step (each task kind adds its rewards and progress).

    Attributes:
        success: The task is complete (terminates the episode).
        completion_tick: On success, the tick of the step's trace (0 .. ticks - 1) at which the completion
            condition first held; None: the step's last tick (also when no trace was given).
    """

    @property
    def success(self) -> bool: ...

    @property
    def completion_tick(self) -> int | None: ...


class Task(abc.ABC):
    """One mission for N vehicles.

    Attributes:
        num_agents: N.
        time_limit_s: Episode truncation time, s (an env may be made with another).
        gains: Controller gain set the task is flown with ("line" or "spiral", thesis Table 4.2).
        origin: Home, the origin of observed positions, world ENU m.
    """

    num_agents: int = 1
    time_limit_s: float = 20.0
    gains: str = "line"
    origin: np.ndarray = np.zeros(3)

    @abc.abstractmethod
    def world_spec(self) -> WorldSpec:
        """Obstacles and wind of the task's world (the env adds the effects it was made with)."""

    @abc.abstractmethod
    def arena(self) -> Arena:
        """The box position actions address; a vehicle leaving it (with a margin) ends the episode."""

    @abc.abstractmethod
    def reset(self, rng: np.random.Generator) -> Start:
        """Start a new episode; draw any randomness from ``rng``."""

    @abc.abstractmethod
    def evaluate(
        self, time_s: float, states: VehicleStates, collisions: tuple[CollisionEvent, ...], trace: TickTrace | None = None
    ) -> Verdict:
        """Rewards, success and progress after an agent step at ``time_s`` (s since reset); ``trace`` holds its
        ticks (``states`` is its last tick's), from which a successful step names its completion tick."""

    def links_lost(self, time_s: float) -> np.ndarray:
        """(N,) bool: whose radio uplink is down at ``time_s`` (s since reset); their actions are then not
        received (default: every link up)."""
        return np.zeros(self.num_agents, dtype=bool)

    def describe(self) -> dict[str, object]:
        """JSON-ready description for result files."""
        return {"task": type(self).__name__, "time_limit_s": self.time_limit_s, "gains": self.gains}

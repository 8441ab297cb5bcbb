"""What a formation task adds to the one Task base: every agent's target, features and reward, and team success.

A :class:`FormationTask` is a :class:`~formation_gym.envs.task.Task` of N >= 2
vehicles; arrays are (N, ...) in agent order ("uav_0" is row 0).
:class:`~formation_gym.envs.formation.base.FormationEnv` flies it on the env
core and shows the agents :meth:`FormationTask.view` (after each reset and each
agent step). Its :meth:`~formation_gym.envs.task.Task.evaluate` returns a
:class:`Verdict`, whose completion tick is the first tick of the step at which
the team's condition held; the env reports the time and every agent's energy there.
"""

from __future__ import annotations

import abc
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from formation_gym.envs.formation.observations import Feature
from formation_gym.envs.task import Task
from formation_gym.envs.tick_trace import TickTrace
from formation_gym.envs.world import CollisionEvent, VehicleStates
from formation_gym.errors import ConfigError
from formation_gym.numbers import is_finite_real

#: Reward every agent receives on the step the team succeeds.
SUCCESS_BONUS = 10.0


def check_num_agents(value: object) -> int:
    """N as given, if it is an integer >= 2.

    Raises:
        ConfigError: Otherwise (field ``num_agents``).
    """
    if isinstance(value, bool) or not isinstance(value, int) or value < 2:
        raise ConfigError("num_agents", value, "a formation needs an integer number of agents >= 2")
    return value


def check_positive(field: str, value: object) -> float:
    """``value`` as a float if it is a finite number > 0, else a ConfigError naming ``field``."""
    if not is_finite_real(value) or value <= 0:
        raise ConfigError(field, value, "must be a finite number > 0")
    return float(value)


def agent_mask(field: str, indices: object, num_agents: int) -> np.ndarray:
    """(N,) bool, True at the agent ``indices`` (a sequence of distinct integers in [0, N)).

    Raises:
        ConfigError: Otherwise, naming ``field``.
    """
    if isinstance(indices, (str, bytes)) or not hasattr(indices, "__iter__"):
        raise ConfigError(field, indices, f"must be a sequence of distinct agent indices in [0, {num_agents})")
    chosen = list(indices)
    if len(set(chosen)) != len(chosen) or not all(
        isinstance(index, (int, np.integer)) and not isinstance(index, bool) and 0 <= index < num_agents for index in chosen
    ):
        raise ConfigError(field, indices, f"must be a sequence of distinct agent indices in [0, {num_agents})")
    mask = np.zeros(num_agents, dtype=bool)
    mask[chosen] = True
    return mask


class TaskView(NamedTuple):
    """What the task shows the agents now (a tuple: one is made every step).

    Attributes:
        target_position: (N, 3) each agent's target, world ENU, m.
        target_velocity: (N, 3) its reference velocity, world ENU, m/s.
        features: (N, F) task features (blocks of :attr:`FormationTask.features`).
        metrics: Per-agent ``info`` entries, name -> N floats (an array or a list).
    """

    target_position: np.ndarray
    target_velocity: np.ndarray
    features: np.ndarray
    metrics: dict[str, np.ndarray | list[float]]


class Verdict(NamedTuple):
    """The task's verdict on one agent step (a tuple: one is made every step).

    Attributes:
        reward: N task rewards, one per agent (before the team mix and penalties; an array or a list).
        success: The team completed the task (terminates the episode).
        progress: Fraction of the task done, in [0, 1].
        completion_tick: On success, the tick of the step's trace (0 .. ticks - 1) at which the team's
            completion condition first held; None: the step's last tick (also when no trace was given).
    """

    reward: np.ndarray | list[float]
    success: bool
    progress: float
    completion_tick: int | None = None


class Approach:
    """Per-agent progress toward targets: how much each distance shrank since the last call, m."""

    def __init__(self) -> None:
        self._last: list[float] = []

    def rebase(self, distance: np.ndarray | Sequence[float]) -> None:
        """Measure from ``distance`` (N,) m on (after a reset or a change of target)."""
        self._last = _floats(distance)

    def step(self, distance: np.ndarray | Sequence[float]) -> list[float]:
        """The N decreases of the distance since the last call, m (negative when moving away)."""
        current = _floats(distance)
        gained = [last - now for last, now in zip(self._last, current)]
        self._last = current
        return gained


def _floats(values: np.ndarray | Sequence[float]) -> list[float]:
    return values.tolist() if isinstance(values, np.ndarray) else list(values)


class FormationTask(Task):
    """One mission for a formation of N >= 2 vehicles; the time limit defaults to 30 s.

    Attributes:
        features: The task's feature blocks (their values come in :attr:`TaskView.features`).
    """

    time_limit_s: float = 30.0
    features: tuple[Feature, ...] = ()

    def __init__(self, num_agents: int) -> None:
        self.num_agents = check_num_agents(num_agents)
        self.origin = np.zeros(3)

    @abc.abstractmethod
    def view(self, time_s: float, states: VehicleStates) -> TaskView:
        """Targets, features and metrics at ``time_s`` (s since reset) for the true ``states``."""

    @abc.abstractmethod
    def evaluate(
        self, time_s: float, states: VehicleStates, collisions: tuple[CollisionEvent, ...], trace: TickTrace | None = None
    ) -> Verdict:
        """Rewards, success and progress after an agent step (see :meth:`Task.evaluate`)."""

    def describe(self) -> dict[str, object]:
        """JSON-ready description for result files."""
        return {"task": type(self).__name__, "num_agents": self.num_agents, "time_limit_s": self.time_limit_s}

"""The env core for M envs at once: M copies of a task, their vehicles in one flight stack, stepped together.

Env e owns vehicles ``e * n .. e * n + n - 1`` (n = the task's vehicles). The
vehicles of different envs do not see each other: their contacts and wakes are
switched off between groups, so each env flies as if alone in its world, bit
for bit like the env made on its own with the same seed (tests). Each env has
its own task object, clock, step count and episode generator, and resets on
its own (:meth:`VectorCore.reset_env`: its vehicles, their firmware instances,
their battery accounts), while one agent step of all M is one action write, one
call into the C tick loop for every vehicle of every env, and one observation
build.

The termination policy is :class:`~formation_gym.envs.core.FlightCore`'s, per env.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from formation_gym.envs.core import (
    CoreSetup, FlightOptions, StepResult, arena_limits, episode_outcome, horizon_steps, vehicle_outcomes,
)
from formation_gym.envs.outcome import CRASHED_BIT, Outcome
from formation_gym.envs.task import Task
from formation_gym.envs.tick_trace import TraceWindow
from formation_gym.envs.world import AeroEffect, CollisionEvent, CollisionKind, VehicleStates
from formation_gym.errors import ConfigError
from formation_gym.firmware import ArmRequest


class VectorCore(CoreSetup):
    """M tasks flown side by side in one flight stack (module docstring).

    Args:
        tasks: The M tasks (alike: the same class and arguments; their vehicles and world are the first's).
        options: How they are flown (the same for every env).
        default_effects: The effects when ``options.effects`` is None.

    Raises:
        ConfigError: An option out of its range, no tasks, tasks of different sizes, or wind (each env would
            need its own wind field; vector envs fly without wind for now).
    """

    def __init__(self, tasks: Sequence[Task], options: FlightOptions, default_effects: Iterable[str | AeroEffect]) -> None:
        if not tasks:
            raise ConfigError("num_envs", 0, "a vector env needs at least one env")
        per_env = tasks[0].num_agents
        if any(task.num_agents != per_env for task in tasks):
            raise ConfigError("tasks", [task.num_agents for task in tasks], "every env must fly the same number of vehicles")
        super().__init__(tasks[0], options, default_effects, copies=len(tasks))
        if AeroEffect.WIND in self.stack.world.spec.effects:
            raise ConfigError("effects", sorted(effect.value for effect in self.stack.world.spec.effects),
                              "vector envs fly without wind (one wind field would be shared by every env)")
        self.tasks = list(tasks)
        self.num_envs = len(tasks)
        self.per_env = per_env
        self.horizon_steps = horizon_steps(self.ticks_per_step * self.stack.dt, self.time_limit_s)
        self.time_s = [0.0] * self.num_envs
        """Seconds since each env's last reset."""
        self._arm_pending = [True] * self.num_envs
        self._low = np.full((self.num_vehicles, 3), -np.inf)  # each vehicle's arena limits (its env's), world ENU m
        self._high = np.full((self.num_vehicles, 3), np.inf)
        self._windows = [TraceWindow(self.stack.trace, e * per_env, per_env) for e in range(self.num_envs)]
        self._lossy = type(tasks[0]).links_lost is not Task.links_lost
        """The task kind can lose radio links (else every env's links are up, unasked)."""

    def vehicles_of(self, env: int) -> range:
        """The vehicle indices of env ``env``."""
        return range(env * self.per_env, (env + 1) * self.per_env)

    def reset_env(self, env: int, rng: np.random.Generator) -> None:
        """A new episode of env ``env`` (its task's start, drawn from ``rng``; its vehicles' firmware at power-on,
        armed by their next action); the other envs fly on untouched."""
        self.require_open("reset()")
        task = self.tasks[env]
        start = task.reset(rng)
        window = slice(env * self.per_env, (env + 1) * self.per_env)
        self._low[window], self._high[window] = arena_limits(task)
        self.stack.reset_vehicles(list(self.vehicles_of(env)), start.positions, start.yaws, rng)
        self._arm_pending[env] = True
        self.time_s[env] = 0.0

    def states_of(self, env: int) -> VehicleStates:
        """Env ``env``'s vehicles' true states (a view; vehicle 0 is the env's first)."""
        first = env * self.per_env
        return VehicleStates.adopt(self.stack.states.time, self.stack.states.packed[first : first + self.per_env])

    def send(self, actions: Any, active: Sequence[bool]) -> None:
        """Check the (M n, k) actions and write one packet per vehicle of each ``active`` env whose uplink is up
        (the first delivered action after a reset arms); the vehicles of other envs receive nothing.

        Raises:
            ConfigError: A misshapen or out-of-range action.
            NonFiniteInputError: A NaN or infinite component.
        """
        per_env = self.per_env
        live = np.repeat(np.asarray(active, dtype=bool), per_env)
        if self._lossy:  # tasks whose links can drop: ask each active env
            for env, task in enumerate(self.tasks):
                if active[env]:
                    live[env * per_env : (env + 1) * per_env] = ~task.links_lost(self.time_s[env])
        arming = np.repeat(np.asarray(self._arm_pending, dtype=bool), per_env)
        if any(self._arm_pending):
            self.codec.command(actions, ArmRequest.ARM, live & arming)
            self.codec.command(actions, ArmRequest.KEEP, live & ~arming)
        else:
            self.codec.command(actions, ArmRequest.KEEP, live)
        delivered = live.reshape(self.num_envs, per_env).any(axis=1).tolist()
        self._arm_pending = [pending and not sent for pending, sent in zip(self._arm_pending, delivered)]

    def advance(self, active: Sequence[bool]) -> list[StepResult | None]:
        """Fly one agent step of controller ticks for every vehicle (one C call); each ``active`` env's verdict
        and outcomes (None for the others, whose vehicles flew on and are reset by their caller)."""
        stack = self.stack
        collisions = stack.run(self.ticks_per_step)
        step_s = self.ticks_per_step * stack.dt
        status_words = stack.status
        status = status_words.tolist()
        depleted = stack.meter.depleted
        positions = stack.states.packed[:, 0:3]
        inside = ((positions >= self._low) & (positions <= self._high)).all(axis=1)
        flagged = (~inside | ((status_words & CRASHED_BIT) != 0) | depleted).reshape(self.num_envs, self.per_env).any(axis=1)
        flagged_envs = flagged.tolist()
        depleted_list = depleted.tolist()
        by_env: list[list[CollisionEvent]] = [[] for _ in range(self.num_envs)]
        for event in collisions:
            by_env[event.vehicle // self.per_env].append(event)
        results: list[StepResult | None] = []
        for env, task in enumerate(self.tasks):
            if not active[env]:
                results.append(None)
                continue
            self.time_s[env] += step_s
            first = env * self.per_env
            states = self.states_of(env)
            events = tuple(_local(event, first) for event in by_env[env])
            verdict = task.evaluate(self.time_s[env], states, events, self._windows[env])
            own_status = status[first : first + self.per_env]
            by_vehicle = None
            if events:
                by_vehicle = [[] for _ in range(self.per_env)]
                for event in events:
                    by_vehicle[event.vehicle].append(event)
            if events or flagged_envs[env]:
                outcomes = vehicle_outcomes(
                    states.rows, by_vehicle, own_status, depleted_list[first : first + self.per_env],
                    self._low[first].tolist(), self._high[first].tolist(),
                )
            else:  # nothing happened to this env's vehicles: what vehicle_outcomes gives, without its work
                outcomes = [None] * self.per_env
            outcome, terminated, truncated = episode_outcome(outcomes, verdict.success, self.time_s[env], self.time_limit_s)
            results.append(StepResult(states, events, by_vehicle, verdict, outcomes, outcome, terminated, truncated, own_status))
        return results

    def completion(self, env: int, result: StepResult) -> tuple[float, list[float]] | None:
        """On env ``env``'s successful step, its time (s since reset) and each of its vehicles' energy (Wh) at
        the completion tick."""
        if result.outcome is not Outcome.SUCCESS:
            return None
        return self._windows[env].completion(result.verdict.completion_tick, self.time_s[env])


def _local(event: CollisionEvent, first: int) -> CollisionEvent:
    """``event`` with its vehicle (and another vehicle it touched) numbered within its env."""
    other = event.other_index - first if event.kind is CollisionKind.VEHICLE else event.other_index
    return CollisionEvent(event.vehicle - first, event.kind, other, event.impact_speed)

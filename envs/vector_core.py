"""The env core for M envs at once: M copies of a task, their vehicles in one flight stack, stepped together.

Env e owns vehicles ``e * n .. e * n + n - 1`` (n = the task's vehicles). The
vehicles of different envs do not see each other: their contacts and wakes are
switched off between groups, so each env flies as if alone in its world, bit
for bit like the env made on its own with the same seed (tests). Each env has
its own task object, clock, step count and episode generator, and resets on
its own (:meth:`VectorCore.reset_envs`: its vehicles, their firmware instances,
their battery accounts; the envs that restart together in one call), while one
agent step of all M is one action write, one call into the C tick loop for
every vehicle of every env, and one observation build. The outcome screen of
every vehicle is one C call (``envs/native`` ``vehicle_flags``); the task
verdicts are the task kind's batch's (:class:`VerdictBatch`), one pass over
arrays for the envs to which nothing happened (no contact event but gentle
ground contacts, no vehicle outcome); only the others, and those the batch
leaves undecided, are judged env by env by their own tasks.

The termination policy is :class:`~formation_gym.envs.core.FlightCore`'s, per env.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any, NamedTuple, Protocol

import numpy as np

from formation_gym.envs.core import (
    TIME_LIMIT_SLACK_S, CoreSetup, FlightOptions, StepResult, arena_limits, episode_outcome, events_by_vehicle,
    horizon_steps, vehicle_outcomes,
)
from formation_gym.envs.native._env_step import step_ends, vehicle_flags
from formation_gym.envs.outcome import CRASHED_BIT, Outcome, is_collision
from formation_gym.envs.task import Task, Verdict
from formation_gym.envs.tick_trace import TraceWindow
from formation_gym.envs.world import AeroEffect, CollisionEvent, CollisionKind, VehicleStates
from formation_gym.errors import ConfigError
from formation_gym.firmware import ArmRequest


class BatchVerdicts(Protocol):
    """What the core reads and writes of a batch's verdicts on one agent step, (M,) arrays over the envs."""

    @property
    def success(self) -> np.ndarray:
        """(M,) bool: the env's task is complete."""

    @property
    def decided(self) -> np.ndarray:
        """(M,) bool: the envs the batch judged."""

    def put(self, env: int, verdict: Any) -> None:
        """Record the verdict of env ``env``, judged by its own task."""


class VerdictBatch(Protocol):
    """How the M tasks are judged at once (for the single-UAV kinds, a
    :class:`~formation_gym.envs.single.task.TaskBatch`)."""

    def evaluate(self, time_s: np.ndarray, packed: np.ndarray, quiet: np.ndarray, grounded: np.ndarray) -> BatchVerdicts:
        """The verdicts of the envs of ``quiet`` ((M,) bool: stepped, no vehicle outcome, no contact event but gentle
        ground contacts) it can decide, at ``time_s`` ((M,) s since each env's reset), from the stack's packed
        vehicle states (M n, 24). ``grounded`` ((M,) bool) marks the quiet envs whose vehicles touched the ground
        this step, gently (touching or resting on it no faster than the crash speed: not a collision); a batch
        whose verdict would read those contacts leaves such an env undecided."""

    def judge(
        self, env: int, time_s: float, states: VehicleStates, collisions: tuple[CollisionEvent, ...], trace: TraceWindow
    ) -> Any:
        """Env ``env``'s verdict on a step the batch did not decide, by its own task's ``evaluate`` (given any task
        state the batch keeps for it)."""

    def restarted(self, envs: Sequence[int]) -> None:
        """The tasks of ``envs`` (indices) were just reset."""

    def links_lost(self, time_s: np.ndarray, envs: np.ndarray) -> np.ndarray:
        """(K, n) bool: whose radio uplinks are down among the vehicles of the (K,) ``envs`` (indices), each at its
        env's time of ``time_s`` ((M,) s since reset), as each task's ``links_lost`` tells."""


class OwnTaskJudging:
    """The :meth:`VerdictBatch.judge` and :meth:`VerdictBatch.restarted` of a batch whose undecided envs are judged
    by their own tasks' ``evaluate``. A batch that keeps task state in arrays of its own hands an env's state to its
    task before it judges itself and keeps it again after, and after a reset (:meth:`_give`, :meth:`_take`; this
    base keeps none).

    Args:
        tasks: The M tasks, env by env.
    """

    def __init__(self, tasks: Sequence[Task]) -> None:
        self.tasks = list(tasks)

    def judge(
        self, env: int, time_s: float, states: VehicleStates, collisions: tuple[CollisionEvent, ...],
        trace: TraceWindow | None,
    ) -> Any:
        """Env ``env``'s verdict on a step the batch did not decide: its own task's ``evaluate``."""
        self._give(env)
        verdict = self.tasks[env].evaluate(time_s, states, collisions, trace)
        self._take(env)
        return verdict

    def restarted(self, envs: Sequence[int]) -> None:
        """The tasks of ``envs`` (indices) were just reset: the batch keeps their state again."""
        for env in envs:
            self._take(env)

    def links_lost(self, time_s: np.ndarray, envs: np.ndarray) -> np.ndarray:
        """(K, n) bool: whose radio uplinks are down among the vehicles of ``envs``: each task's ``links_lost``."""
        times = time_s.tolist()
        lost = [self.tasks[env].links_lost(times[env]) for env in envs.tolist()]
        return np.array(lost, dtype=bool).reshape(len(envs), self.tasks[0].num_agents)

    def _give(self, env: int) -> None:
        """Hand env ``env``'s task the state the batch keeps for it."""

    def _take(self, env: int) -> None:
        """Keep env ``env``'s task's state."""


class VectorStep(NamedTuple):
    """What one agent step of the M envs came to (a tuple: one is made every step); an env that was not stepped
    reads no verdict (0 / False), not ended, outcome None.

    Attributes:
        verdicts: The task verdicts of the stepped envs.
        terminated: (M,) bool: the env's episode ended by an outcome or by success.
        truncated: (M,) bool: it ended at the time limit.
        ended: (M,) bool: terminated or truncated.
        ended_count: How many envs ended.
        outcomes: Each env's episode outcome (None while it runs).
        results: The full result of each env judged on its own (a collision among its contacts, a vehicle outcome,
            or undecided by the batch), by env; the others' are their arrays' entries.
        grounded: The envs the batch decided although their vehicles touched the ground, gently (see
            :meth:`VerdictBatch.evaluate`): they were on the ground this step.
    """

    verdicts: BatchVerdicts
    terminated: np.ndarray
    truncated: np.ndarray
    ended: np.ndarray
    ended_count: int
    outcomes: list[Outcome | None]
    results: dict[int, StepResult]
    grounded: list[int]


class VectorCore(CoreSetup):
    """M tasks flown side by side in one flight stack (module docstring).

    Args:
        tasks: The M tasks (alike: the same class and arguments; their vehicles and world are the first's).
        options: How they are flown (the same for every env).
        default_effects: The effects when ``options.effects`` is None.
        batch: The tasks' verdicts at once, of ``tasks`` (their kind's batch).

    Raises:
        ConfigError: An option out of its range, no tasks, tasks of different sizes, or wind (each env would
            need its own wind field; vector envs fly without wind for now).
    """

    def __init__(
        self, tasks: Sequence[Task], options: FlightOptions, default_effects: Iterable[str | AeroEffect],
        batch: VerdictBatch,
    ) -> None:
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
        self.batch = batch
        self.num_envs = len(tasks)
        self.per_env = per_env
        self.horizon_steps = horizon_steps(self.step_s, self.time_limit_s)
        self.time_s = np.zeros(self.num_envs)
        """(M,) seconds since each env's last reset (summed step by step, as :class:`FlightCore` sums its clock)."""
        self._arm_pending = np.ones(self.num_envs, dtype=bool)
        self._every_env = np.ones(self.num_envs, dtype=bool)  # (the quiet envs of a step on which nothing happened)
        self._every_env.setflags(write=False)
        self._no_env = np.zeros(self.num_envs, dtype=bool)  # (the grounded envs of a step without ground contacts)
        self._no_env.setflags(write=False)
        self._low = np.full((self.num_vehicles, 3), -np.inf)  # each vehicle's arena limits (its env's), world ENU m
        self._high = np.full((self.num_vehicles, 3), np.inf)
        self._windows = [TraceWindow(self.stack.trace, e * per_env, per_env) for e in range(self.num_envs)]
        self._lossy = type(tasks[0]).links_lost is not Task.links_lost
        """The task kind can lose radio links (else every env's links are up, unasked)."""

    def vehicles_of(self, env: int) -> range:
        """The vehicle indices of env ``env``."""
        return range(env * self.per_env, (env + 1) * self.per_env)

    def reset_envs(self, envs: Sequence[int], rngs: Sequence[np.random.Generator]) -> None:
        """New episodes of the envs ``envs`` (indices), each its task's start drawn from its generator of ``rngs``,
        their vehicles' firmware at power-on (armed by their next action), in one reset of all their vehicles; the
        other envs fly on untouched."""
        self.require_open("reset()")
        if not envs:
            return
        per_env = self.per_env
        vehicles: list[int] = []
        positions, yaws, lows, highs = [], [], [], []
        for env, rng in zip(envs, rngs, strict=True):
            task = self.tasks[env]
            start = task.reset(rng)
            low, high = arena_limits(task)
            lows += [low] * per_env
            highs += [high] * per_env
            vehicles.extend(self.vehicles_of(env))
            positions.append(start.positions)
            yaws.append(start.yaws)
        self._low[vehicles], self._high[vehicles] = lows, highs
        self.batch.restarted(envs)
        self.stack.reset_vehicles(vehicles, np.concatenate(positions), np.concatenate(yaws), rngs)
        self._arm_pending[envs] = True
        self.time_s[envs] = 0.0

    def states_of(self, env: int) -> VehicleStates:
        """Env ``env``'s vehicles' true states (a view; vehicle 0 is the env's first)."""
        first = env * self.per_env
        return VehicleStates.adopt(self.stack.states.time, self.stack.states.packed[first : first + self.per_env])

    def send(self, actions: Any, active: np.ndarray) -> None:
        """Check the (M n, k) actions and write one packet per vehicle of each ``active`` ((M,) bool) env whose
        uplink is up (the first delivered action after a reset arms); the vehicles of other envs receive nothing.

        Raises:
            ConfigError: A misshapen or out-of-range action.
            NonFiniteInputError: A NaN or infinite component.
        """
        per_env = self.per_env
        live = np.repeat(active, per_env) if per_env > 1 else active  # (read only, but where links drop)
        if self._lossy:  # tasks whose links can drop: ask their batch about each active env
            live = live.copy()
            envs = active.nonzero()[0]
            live.reshape(self.num_envs, per_env)[envs] = ~self.batch.links_lost(self.time_s, envs)
        pending = self._arm_pending
        if not np.count_nonzero(pending):  # the usual step: no env arms
            self.codec.command(actions, ArmRequest.KEEP, live)
            return
        arming = np.repeat(pending, per_env)
        self.codec.command(actions, ArmRequest.ARM, live & arming)
        self.codec.command(actions, ArmRequest.KEEP, live & ~arming)
        pending &= ~live.reshape(self.num_envs, per_env).any(axis=1)  # a delivered action armed its env

    def advance(self, active: np.ndarray) -> VectorStep:
        """Fly one agent step of controller ticks for every vehicle (one C call); the verdicts and outcomes of the
        ``active`` ((M,) bool) envs (the others' vehicles flew on and are reset by their caller)."""
        stack = self.stack
        collisions = stack.run(self.ticks_per_step)
        count, per_env = self.num_envs, self.per_env
        time_s = self.time_s
        stepped = np.count_nonzero(active)
        every_env = stepped == count
        if every_env:
            time_s += self.step_s
        else:
            np.add(time_s, self.step_s, out=time_s, where=active)
        status_words = stack.status
        depleted = stack.meter.depleted
        packed = stack.states.packed
        flagged = np.empty(count, dtype=bool)  # an env with a vehicle outcome to report (any_flagged's rule, in C)
        flagged_envs = vehicle_flags(packed, self._low, self._high, status_words, depleted, CRASHED_BIT, flagged)
        grounded: list[int] = []
        grounded_mask = self._no_env
        if every_env and not flagged_envs and not collisions:
            quiet = self._every_env
        else:
            quiet = active & ~flagged
            if collisions:  # an env whose only contacts are gentle ground contacts stays quiet, marked grounded
                touched = {event.vehicle // per_env for event in collisions}
                collided = {event.vehicle // per_env for event in filter(is_collision, collisions)}
                grounded = sorted(env for env in touched - collided if quiet[env])
                if collided:
                    quiet[sorted(collided)] = False
                if grounded:
                    grounded_mask = np.zeros(count, dtype=bool)
                    grounded_mask[grounded] = True
        verdicts = self.batch.evaluate(time_s, packed, quiet, grounded_mask)
        # An env with no vehicle outcome: episode_outcome's rule, success else the time limit (one C pass).
        decided = verdicts.decided
        ends = np.empty((3, count), dtype=bool)
        decided_count, terminated_count, truncated_count = step_ends(
            decided, verdicts.success, time_s, self.time_limit_s - TIME_LIMIT_SLACK_S, ends
        )
        terminated, truncated, ended = ends
        outcomes: list[Outcome | None] = [None] * count
        for env in truncated.nonzero()[0].tolist() if truncated_count else ():
            outcomes[env] = Outcome.TIME_LIMIT
        for env in terminated.nonzero()[0].tolist() if terminated_count else ():
            outcomes[env] = Outcome.SUCCESS
        ended_count = terminated_count + truncated_count
        results: dict[int, StepResult] = {}
        if decided_count < stepped:
            context = (status_words.tolist(), depleted.tolist(), time_s.tolist())
            judged = (active & ~decided).nonzero()[0].tolist()
            by_env: dict[int, list[CollisionEvent]] = {env: [] for env in judged}  # their contact events
            for event in collisions:
                events = by_env.get(event.vehicle // per_env)
                if events is not None:
                    events.append(event)
            for env in judged:
                result = results[env] = self._judge(env, by_env[env], bool(flagged[env]), *context)
                verdicts.put(env, result.verdict)
                outcomes[env], terminated[env], truncated[env] = result.outcome, result.terminated, result.truncated
                ended[env] = result.terminated or result.truncated
                ended_count += bool(ended[env])
        grounded = [env for env in grounded if env not in results]  # (an env the batch left judged itself)
        return VectorStep(verdicts, terminated, truncated, ended, ended_count, outcomes, results, grounded)

    def _judge(
        self, env: int, events: Sequence[CollisionEvent], flagged: bool, status: list[int], depleted: list[bool],
        time_s: list[float],
    ) -> StepResult:
        """Env ``env``'s step judged by its own task, as :class:`FlightCore` judges one: its (stack-numbered)
        contact ``events``, whether a vehicle outcome is ``flagged``, and every vehicle's status word, battery
        latch and every env's clock."""
        first, per_env = env * self.per_env, self.per_env
        states = self.states_of(env)
        events = tuple(_local(event, first) for event in events)
        verdict = self.batch.judge(env, time_s[env], states, events, self._windows[env])
        own_status = status[first : first + per_env]
        by_vehicle = events_by_vehicle(events, per_env)
        if events or flagged:
            vehicles = vehicle_outcomes(
                states.rows, by_vehicle, own_status, depleted[first : first + per_env],
                self._low[first].tolist(), self._high[first].tolist(),
            )
        else:  # nothing happened to this env's vehicles: what vehicle_outcomes gives, without its work
            vehicles = [None] * per_env
        outcome, terminated, truncated = episode_outcome(vehicles, verdict.success, time_s[env], self.time_limit_s)
        return StepResult(states, events, by_vehicle, verdict, vehicles, outcome, terminated, truncated, own_status)

    def completion(self, env: int, verdict: Verdict | None) -> tuple[float, list[float]]:
        """On env ``env``'s successful step, its time (s since reset) and each of its vehicles' energy (Wh) at
        the completion tick of its ``verdict`` (None: a verdict of the batch, complete at the step's last tick)."""
        tick = None if verdict is None else verdict.completion_tick
        return self._windows[env].completion(tick, float(self.time_s[env]))


def _local(event: CollisionEvent, first: int) -> CollisionEvent:
    """``event`` with its vehicle (and another vehicle it touched) numbered within its env."""
    other = event.other_index - first if event.kind is CollisionKind.VEHICLE else event.other_index
    return CollisionEvent(event.vehicle - first, event.kind, other, event.impact_speed)

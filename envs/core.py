"""The one stepping core of every env: N vehicles flying a task through one flight stack.

:class:`~formation_gym.envs.single.env.SingleUAVEnv` (Gymnasium) and
:class:`~formation_gym.envs.formation.base.FormationEnv` (PettingZoo) are thin
views of a :class:`FlightCore`: they turn its results into their API's
observations, rewards and ``info``; everything else lives here once.

The keyword arguments every env takes are the fields of :class:`FlightOptions`.
The core checks them, builds the flight stack (world, firmware, energy), and
per agent step (1 / agent_hz s):

1. :meth:`FlightCore.send` checks the N actions and writes them to the firmware
   in one call; the vehicles whose radio uplink the task reports lost
   (:meth:`Task.links_lost <formation_gym.envs.task.Task.links_lost>`) receive
   no packet (their firmware flies on and, after its failsafe timeout, returns home);
2. :meth:`FlightCore.advance` flies the step's controller ticks, asks the task
   for its verdict and decides each vehicle's outcome and the episode's.

Termination policy (one episode for all vehicles): the episode ends when any
vehicle collides (with another vehicle or an obstacle), crashes, leaves the
arena (with :data:`~formation_gym.envs.outcome.ARENA_MARGIN_M`) or empties its
battery, or when the task succeeds; it is truncated at the time limit (and,
if one is set, after ``max_steps`` agent steps).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from formation_gym.envs.actions import ActionCodec, ActionType
from formation_gym.envs.flight import FlightStack, build_stack, ticks_per_agent_step
from formation_gym.envs.outcome import ARENA_MARGIN_M, CRASHED_BIT, Outcome, outcome_of
from formation_gym.envs.task import Task, Verdict
from formation_gym.envs.world import AeroEffect, Backend, CollisionEvent, VehicleStates, WindSpec
from formation_gym.envs.world.camera import require_display
from formation_gym.errors import ConfigError
from formation_gym.firmware import ArmRequest
from formation_gym.firmware.abi import ABI_VERSION
from formation_gym.numbers import is_finite_real

#: Default agent rate, Hz (the thesis updated its reference every 40 ms).
DEFAULT_AGENT_HZ = 25

#: The render modes every env supports.
RENDER_MODES = ("human", "rgb_array")

#: Which vehicle outcome ends the episode for all, first match wins.
TERMINAL_PRECEDENCE = (Outcome.COLLISION, Outcome.CRASH, Outcome.OUT_OF_BOUNDS, Outcome.BATTERY_EMPTY)

#: Slack on the time limit, s: the clock is a sum of controller periods, off by rounding.
TIME_LIMIT_SLACK_S = 1e-9


@dataclasses.dataclass(frozen=True)
class FlightOptions:
    """How an env flies its task: the keyword arguments every env takes.

    Attributes:
        action_type: An :class:`~formation_gym.envs.actions.ActionType` or its name (every vehicle).
        agent_hz: Agent decisions per second; must divide the controller's 250 Hz.
        substeps: Physics substeps per controller tick.
        effects: Aerodynamic effect names, or ``"all"`` / ``"none"``; None: the env kind's default
            (:data:`~formation_gym.envs.world.DEFAULT_EFFECTS`: body drag, rotor drag, ground effect; formations
            add downwash, :data:`~formation_gym.envs.world.DEFAULT_FORMATION_EFFECTS`). ``()``, ``[]`` or
            ``"none"`` flies the bare rigid-body model.
        wind: Wind for the ``wind`` effect, a WindSpec or a mapping of its fields (default: the task's).
        sensor_noise: Fly the controllers on noisy estimates (thesis avionics error levels).
        vehicle: Vehicle name or YAML path (every vehicle flies the same airframe).
        energy_model: Power model id ("momentum" or "bldc").
        backend: "pybullet" or "analytic" (the analytic backend detects vehicle-vehicle contacts without a contact response, and does not render).
        time_limit_s: Truncation time, s (default: the task's).
        render_mode: None, "rgb_array" (headless TinyRenderer) or "human" (pybullet GUI; on Linux it needs a
            display, DISPLAY or WAYLAND_DISPLAY set, else a ConfigError is raised before pybullet starts).
    """

    action_type: ActionType | str = ActionType.VELOCITY
    agent_hz: int = DEFAULT_AGENT_HZ
    substeps: int = 1
    effects: str | Iterable[str | AeroEffect] | None = None
    wind: WindSpec | Mapping[str, Any] | None = None
    sensor_noise: bool = False
    vehicle: str = "thesis_f450"
    energy_model: str = "momentum"
    backend: Backend | str = Backend.PYBULLET
    time_limit_s: float | None = None
    render_mode: str | None = None


def enum_option(kind: type, field: str, value: object):
    """``kind(value)``, or a ConfigError naming ``field`` and the allowed values."""
    try:
        return kind(value)
    except ValueError:
        raise ConfigError(field, value, f"must be one of {[item.value for item in kind]}") from None


def number_in(value: object, low: float, high: float) -> bool:
    """Whether ``value`` is a real number in [low, high] (finite unless high is inf, and never NaN; an integer too
    large for a float is not)."""
    return is_finite_real(value) and low <= value <= high


@dataclasses.dataclass(slots=True)
class StepResult:
    """What one agent step came to (slots: one is made every step, and its fields are read at slot speed).

    Attributes:
        states: The vehicles' true states at the step's end.
        collisions: Every contact event of the step's ticks.
        by_vehicle: The events split by vehicle (N lists), or None when there were none.
        verdict: The task's verdict.
        outcomes: Each vehicle's own terminal outcome (None: it did nothing wrong).
        outcome: The episode's outcome (None while it runs).
        terminated: The episode ended by an outcome or by success.
        truncated: The episode ended at the time limit (or step limit).
        status: The N firmware status words of the step's last tick.
    """

    states: VehicleStates
    collisions: tuple[CollisionEvent, ...]
    by_vehicle: list[list[CollisionEvent]] | None
    verdict: Verdict
    outcomes: list[Outcome | None]
    outcome: Outcome | None
    terminated: bool
    truncated: bool
    status: list[int]


class CoreSetup:
    """The checked options and the flight stack of a core: ``copies`` copies of a task's vehicles in one stack
    (copies > 1: the vehicles of a vector env's envs, which do not see each other; see
    :class:`~formation_gym.envs.vector_core.VectorCore`).

    Raises:
        ConfigError: An option out of its range or of the wrong kind, naming it.
    """

    def __init__(self, task: Task, options: FlightOptions, default_effects: Iterable[str | AeroEffect], copies: int = 1) -> None:
        self.action_type = enum_option(ActionType, "action_type", options.action_type)
        backend = enum_option(Backend, "backend", options.backend)
        render_mode = options.render_mode
        if render_mode not in (None, *RENDER_MODES):
            raise ConfigError("render_mode", render_mode, f"must be None or one of {list(RENDER_MODES)}")
        if render_mode is not None and backend is not Backend.PYBULLET:
            raise ConfigError("render_mode", render_mode, "rendering needs backend='pybullet'")
        if render_mode == "human":
            require_display("render_mode", render_mode)
        time_limit_s = options.time_limit_s
        if time_limit_s is not None and not number_in(time_limit_s, 1e-9, np.inf):
            raise ConfigError("time_limit_s", time_limit_s, "must be a finite number of seconds > 0, or None")
        self.options = options
        self.render_mode = render_mode
        self.time_limit_s = float(task.time_limit_s if time_limit_s is None else time_limit_s)
        self.num_vehicles = task.num_agents * copies
        self.stack: FlightStack = build_stack(
            task.world_spec(), num_vehicles=self.num_vehicles,
            effects=default_effects if options.effects is None else options.effects, wind=options.wind,
            vehicle=options.vehicle, backend=backend, substeps=options.substeps, gains=task.gains,
            energy_model=options.energy_model, sensor_noise=options.sensor_noise, gui=render_mode == "human",
            group_size=task.num_agents,  # each copy one vehicle group: the copies neither touch nor feel each other's wakes
        )
        self.agent_hz = options.agent_hz
        self.ticks_per_step = ticks_per_agent_step(self.stack, options.agent_hz)
        self.step_s = self.ticks_per_step * self.stack.dt
        """An agent step, s (the clocks add it step by step)."""
        self.stack.controller.set_packet_period(self.step_s)  # one packet per agent step
        self.codec = ActionCodec(self.action_type, self.stack.vehicle, self.stack.controller, task.arena())

    def require_open(self, what: str) -> None:
        """Raise :class:`~formation_gym.errors.EnvClosedError` naming ``what`` after :meth:`close`."""
        self.stack.world.require_open(what)

    def close(self) -> None:
        self.stack.close()


class FlightCore(CoreSetup):
    """A task flown by N vehicles in one flight stack, one agent step at a time (module docstring).

    Args:
        task: The task.
        options: How it is flown.
        default_effects: The effects when ``options.effects`` is None.

    Raises:
        ConfigError: An option out of its range or of the wrong kind, naming it.
    """

    def __init__(self, task: Task, options: FlightOptions, default_effects: Iterable[str | AeroEffect]) -> None:
        super().__init__(task, options, default_effects)
        self.task = task
        self._lossy = type(task).links_lost is not Task.links_lost
        """The task can lose radio links (else every link is up, unasked)."""
        self.time_s = 0.0
        """Seconds since the last reset."""
        self.steps = 0
        """Agent steps since the last reset."""
        self.max_steps: int | None = None
        """Truncate after this many agent steps (None: only at the time limit)."""
        self.running = False
        """An episode is under way (reset and not yet ended)."""
        self._started = False
        self._arm_pending = True
        self._arena_low: list[float] = []
        self._arena_high: list[float] = []

    @property
    def horizon_steps(self) -> int:
        """Agent steps of an episode that runs to truncation: the time limit at the agent rate (or ``max_steps``,
        if set and sooner), counted as :meth:`advance` counts time."""
        steps = horizon_steps(self.step_s, self.time_limit_s)
        return steps if self.max_steps is None else min(steps, self.max_steps)

    def reset(self, rng: np.random.Generator) -> VehicleStates:
        """A new episode: the task's start, the firmware at power-on (armed by the first delivered action)."""
        self.require_open("reset()")
        start = self.task.reset(rng)
        self._arena_low, self._arena_high = arena_limits(self.task)
        states = self.stack.reset(start.positions, start.yaws, rng)
        self._arm_pending = True
        self.time_s = 0.0
        self.steps = 0
        self._started = self.running = True
        return states

    def require_running(self) -> None:
        """Raise unless a step may be taken now.

        Raises:
            EnvClosedError: After :meth:`close`.
            gymnasium.error.ResetNeeded: Before the first reset, or after the episode ended.
        """
        self.stack.world.require_open("step()")
        if not self.running:
            if not self._started:
                raise gym.error.ResetNeeded("call reset() before step()")
            raise gym.error.ResetNeeded("the episode has ended (terminated or truncated): call reset() before step()")

    def send(self, action: Any) -> None:
        """Check the N actions (one array, or a list of N rows) and write them as commands; vehicles whose
        uplink is down receive nothing, and the first delivered action arms.

        Raises:
            ConfigError: A misshapen or out-of-range action.
            NonFiniteInputError: A NaN or infinite component.
        """
        lost = self.task.links_lost(self.time_s) if self._lossy else None
        if lost is None or not any(lost.tolist()):  # (ndarray.any() costs ten times as much on N values)
            self.codec.command(action, ArmRequest.ARM if self._arm_pending else ArmRequest.KEEP)
            self._arm_pending = False
            return
        live = ~lost
        self.codec.command(action, ArmRequest.ARM if self._arm_pending else ArmRequest.KEEP, live)
        if live.any():
            self._arm_pending = False

    def advance(self) -> StepResult:
        """Fly one agent step of controller ticks under the commands sent; the task's verdict and the outcomes."""
        stack = self.stack
        collisions = stack.run(self.ticks_per_step)
        self.steps += 1
        self.time_s = time_s = self.time_s + self.step_s
        states = stack.states
        verdict = self.task.evaluate(time_s, states, collisions, stack.trace)
        status = stack.controller.status.tolist()
        depleted = stack.meter.depleted.tolist()
        rows = states.rows
        by_vehicle = events_by_vehicle(collisions, self.num_vehicles)
        if by_vehicle is None and not any_flagged(rows, status, depleted, self._arena_low, self._arena_high):
            outcomes: list[Outcome | None] = [None] * self.num_vehicles  # the usual step: nothing to report
            own = None
        else:
            own = outcomes = vehicle_outcomes(rows, by_vehicle, status, depleted, self._arena_low, self._arena_high)
        out_of_steps = self.max_steps is not None and self.steps >= self.max_steps
        outcome, terminated, truncated = episode_outcome(own, verdict.success, time_s, self.time_limit_s, out_of_steps)
        self.running = not (terminated or truncated)
        return StepResult(states, collisions, by_vehicle, verdict, outcomes, outcome, terminated, truncated, status)

    def close(self) -> None:
        self.running = False  # a closed env is never running: require_running then names the close
        super().close()

    def completion(self, result: StepResult) -> tuple[float, list[float]] | None:
        """On a successful step, the time (s since reset) and each vehicle's energy (Wh) at the completion tick."""
        if result.outcome is not Outcome.SUCCESS:
            return None
        return self.stack.trace.completion(result.verdict.completion_tick, self.time_s)

    def describe(self) -> dict[str, Any]:
        """What is flown, as plain data for result files: the task, the energy recipe and the controller ABI."""
        return {"task": self.task.describe(), "energy": self.stack.meter.describe(), "controller_abi": ABI_VERSION}


class CoreView:
    """Mixin of the env kinds: what each shows of its :class:`FlightCore` (the task, stack, codec and rates as
    attributes, the time limit, ``describe`` and ``close``)."""

    core: FlightCore

    def view_core(self, core: FlightCore) -> None:
        """Fly on ``core`` (called once, in the env's constructor)."""
        self.core = core
        self.task, self.stack, self.codec = core.task, core.stack, core.codec
        self.action_type, self.agent_hz, self.ticks_per_step = core.action_type, core.agent_hz, core.ticks_per_step
        self.render_mode = core.render_mode

    @property
    def time_limit_s(self) -> float:
        """Truncation time, s."""
        return self.core.time_limit_s

    def describe(self) -> dict[str, Any]:
        """What this env flies, as plain data (:meth:`FlightCore.describe`)."""
        return self.core.describe()

    def close(self) -> None:
        self.core.close()


def horizon_steps(step_s: float, time_limit_s: float) -> int:
    """Agent steps of ``step_s`` s until an episode reaches ``time_limit_s`` s, the clock summed step by step as
    the cores sum it (so the count agrees with their truncation to the bit)."""
    time_s, steps = 0.0, 0
    while time_s < time_limit_s - TIME_LIMIT_SLACK_S:
        time_s += step_s
        steps += 1
    return steps


def arena_limits(task: Task) -> tuple[list[float], list[float]]:
    """The box a vehicle of ``task`` must stay in: its arena widened by :data:`~formation_gym.envs.outcome.ARENA_MARGIN_M`,
    (lower, upper) world ENU m."""
    arena = task.arena()
    return [float(value) - ARENA_MARGIN_M for value in arena.lower], [float(value) + ARENA_MARGIN_M for value in arena.upper]


def episode_outcome(
    outcomes: list[Outcome | None] | None, success: bool, time_s: float, time_limit_s: float, out_of_steps: bool = False
) -> tuple[Outcome | None, bool, bool]:
    """The episode's (outcome, terminated, truncated) after a step at ``time_s`` s (module docstring's policy):
    the first of :data:`TERMINAL_PRECEDENCE` among the vehicles' own ``outcomes`` (None: no vehicle has one),
    else success, else the time limit (or the step limit, ``out_of_steps``)."""
    outcome = None
    if outcomes is not None and outcomes.count(None) != len(outcomes):
        outcome = next(candidate for candidate in TERMINAL_PRECEDENCE if candidate in outcomes)
    if outcome is None and success:
        outcome = Outcome.SUCCESS
    terminated = outcome is not None
    truncated = not terminated and (time_s >= time_limit_s - TIME_LIMIT_SLACK_S or out_of_steps)
    if truncated:
        outcome = Outcome.TIME_LIMIT
    return outcome, terminated, truncated


def events_by_vehicle(events: Sequence[CollisionEvent], count: int) -> list[list[CollisionEvent]] | None:
    """The contact ``events`` of one step listed per vehicle (``count`` lists); None for a step without any."""
    if not events:
        return None
    by_vehicle: list[list[CollisionEvent]] = [[] for _ in range(count)]
    for event in events:
        by_vehicle[event.vehicle].append(event)
    return by_vehicle


def inside_arena(row: list[float], arena_low: list[float], arena_high: list[float]) -> bool:
    """Whether the position of a packed state ``row`` lies in the arena box from ``arena_low`` to ``arena_high``
    (with its margin, world ENU m; the vector envs' ``vehicle_flags`` applies the same test in C)."""
    (x_low, y_low, z_low), (x_high, y_high, z_high) = arena_low, arena_high
    return x_low <= row[0] <= x_high and y_low <= row[1] <= y_high and z_low <= row[2] <= z_high


def any_flagged(
    rows: list[list[float]], status: list[int], depleted: list[bool], arena_low: list[float], arena_high: list[float],
) -> bool:
    """Whether any vehicle has crashed (firmware ``status`` word), emptied its battery or left the arena box
    (:func:`inside_arena`) that its packed state ``rows`` must stay in: one pass that stops at the first."""
    for row, word, empty in zip(rows, status, depleted):
        if word & CRASHED_BIT or empty or not inside_arena(row, arena_low, arena_high):
            return True
    return False


def vehicle_outcomes(
    rows: list[list[float]], by_vehicle: list[list[CollisionEvent]] | None, status: list[int], depleted: list[bool],
    arena_low: list[float], arena_high: list[float],
) -> list[Outcome | None]:
    """Each vehicle's terminal outcome this step, if any, from its collisions (``by_vehicle``: None for none),
    its firmware ``status`` word (crash flag), the arena box (with its margin, m) its packed state ``rows`` must
    stay in, and its battery (:func:`any_flagged` tells first, cheaply, whether any vehicle has one)."""
    outside = [not inside_arena(row, arena_low, arena_high) for row in rows]
    crashed = [bool(word & CRASHED_BIT) for word in status]
    events = by_vehicle or [[] for _ in status]
    return [outcome_of(tuple(events[i]), crashed[i], outside[i], depleted[i]) for i in range(len(status))]

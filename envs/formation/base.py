"""The one formation ParallelEnv: N agents flying a task through one flight stack (world, firmware, energy).

Everything that is not the task lives here once: agents "uav_0".."uav_{N-1}",
the action codec of the single-UAV tasks (one (N, k) command per step), the
observation layout, the tick loop, termination, rewards and ``info``. The
AEC form comes from PettingZoo's converter (:func:`module_functions`).

Per agent step (1 / agent_hz s): the N actions are stacked and written to
the firmware in one call (the packets of agents whose radio link the task
reports lost, :meth:`FormationTask.links_lost`, are not delivered: their
firmware flies on and, after its failsafe timeout, returns home); then for each controller tick the flight stack
makes one batched C call for the N firmware instances and one world step;
collisions and the minimum pairwise separation are gathered over the ticks.
``info`` carries each agent's energy entries (``power_w`` of the step's last
tick, ``mean_power_w`` over the step) and ``completion``: None, except on the
step the team succeeds, where it is ``{"time_s", "energy_wh", "team_energy_wh"}``
at the controller tick at which the team's completion condition first held
(:attr:`Verdict.completion_tick <formation_gym.envs.formation.tasks.Verdict.completion_tick>`):
the agent's energy and the team's sum, Wh.

Termination policy (team episode): the episode ends for every agent at once
when any agent collides (with another vehicle or an obstacle), crashes,
leaves the arena or empties its battery, or when the team succeeds; it is
truncated for every agent at the time limit. ``info["outcome"]`` is the
agent's own outcome (None if it did nothing wrong), ``info["episode_outcome"]``
the team's. After the last step :attr:`agents` is empty and ``step`` raises
:class:`gymnasium.error.ResetNeeded` until the next ``reset``. After ``close()``,
every ``step``, ``reset`` and ``render`` raises :class:`~formation_gym.errors.EnvClosedError`.

Reward of agent i per step, with r the task rewards (N,), w = ``team_weight``
and P = ``collision_penalty``::

    R_i = (1 - w) r_i + w mean(r) - P [agent i collided or crashed]
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import AECEnv, ParallelEnv
from pettingzoo.utils.conversions import parallel_to_aec

from formation_gym.envs.flight import build_stack, ticks_per_agent_step
from formation_gym.envs.formation.observations import FormationLayout, FormationObservations, NeighbourMode
from formation_gym.envs.formation.tasks import FormationTask, TaskView
from formation_gym.envs.outcome import ARENA_MARGIN_M, CRASHED_BIT, Outcome, collision_info, is_collision, on_ground, outcome_of
from formation_gym.envs.world.camera import aim_gui_camera, camera_frame, framing, require_display
from formation_gym.envs.single.actions import ActionCodec, ActionType
from formation_gym.envs.single.env import DEFAULT_AGENT_HZ
from formation_gym.envs.single.observations import ObservationInputs
from formation_gym.envs.world import (
    DEFAULT_FORMATION_EFFECTS, AeroEffect, Backend, CollisionEvent, VehicleStates, WindSpec,
)
from formation_gym.errors import ConfigError
from formation_gym.numbers import is_finite_real
from formation_gym.firmware import ArmRequest

#: Which agent outcome ends the episode for the team, first match wins.
TERMINAL_PRECEDENCE = (Outcome.COLLISION, Outcome.CRASH, Outcome.OUT_OF_BOUNDS, Outcome.BATTERY_EMPTY)

#: Own outcomes that cost an agent the collision penalty.
PENALISED = (Outcome.COLLISION, Outcome.CRASH)


class FormationEnv(ParallelEnv):
    """A formation task (see each task module's env card for its targets, reward and success).

    Args:
        task: The task.
        action_type: An :class:`~formation_gym.envs.single.actions.ActionType` or its name (every agent).
        agent_hz: Agent decisions per second; must divide the controller's 250 Hz.
        substeps: Physics substeps per controller tick.
        effects: Aerodynamic effect names, or ``"all"`` / ``"none"``; by default
            :data:`~formation_gym.envs.world.DEFAULT_FORMATION_EFFECTS` (body drag, rotor drag, ground effect,
            downwash). ``()``, ``[]`` or ``"none"`` flies the bare rigid-body model.
        wind: Wind for the ``wind`` effect, a WindSpec or a mapping of its fields (default: the task's).
        sensor_noise: Fly the controllers on noisy estimates (thesis avionics error levels).
        vehicle: Vehicle name or YAML path (every agent flies the same airframe).
        energy_model: Power model id ("momentum" or "bldc").
        backend: "pybullet" or "analytic" (the analytic backend has no vehicle-vehicle contacts).
        observation_mode: "range" (K nearest neighbours within ``comm_range_m``) or "joint" (all others).
        neighbours: K, neighbour slots in "range" mode.
        comm_range_m: Communication range of "range" mode, m.
        team_weight: w in [0, 1], the weight of the team mean in each agent's reward.
        collision_penalty: P >= 0, subtracted from an agent that collides or crashes.
        time_limit_s: Truncation time, s (default: the task's).
        render_mode: None, "rgb_array" (headless TinyRenderer, a camera framing every vehicle) or
            "human" (pybullet GUI, its camera following the team; on Linux it needs a display, DISPLAY or
            WAYLAND_DISPLAY set, else a ConfigError is raised before pybullet starts); both need the pybullet backend.
    """

    metadata = {"name": "formation", "render_modes": ["human", "rgb_array"], "is_parallelizable": True, "render_fps": DEFAULT_AGENT_HZ}

    def __init__(
        self,
        task: FormationTask,
        *,
        action_type: ActionType | str = ActionType.VELOCITY,
        agent_hz: int = DEFAULT_AGENT_HZ,
        substeps: int = 1,
        effects: str | Iterable[str | AeroEffect] = DEFAULT_FORMATION_EFFECTS,
        wind: WindSpec | Mapping[str, Any] | None = None,
        sensor_noise: bool = False,
        vehicle: str = "thesis_f450",
        energy_model: str = "momentum",
        backend: Backend | str = Backend.PYBULLET,
        observation_mode: NeighbourMode | str = NeighbourMode.RANGE,
        neighbours: int = 3,
        comm_range_m: float = 10.0,
        team_weight: float = 0.5,
        collision_penalty: float = 10.0,
        time_limit_s: float | None = None,
        render_mode: str | None = None,
    ) -> None:
        self.action_type = _enum(ActionType, "action_type", action_type)
        mode = _enum(NeighbourMode, "observation_mode", observation_mode)
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ConfigError("render_mode", render_mode, f"must be None or one of {self.metadata['render_modes']}")
        backend = _enum(Backend, "backend", backend)
        if render_mode is not None and backend is not Backend.PYBULLET:
            raise ConfigError("render_mode", render_mode, "rendering needs backend='pybullet'")
        if render_mode == "human":
            require_display("render_mode", render_mode)
        if not _number_in(team_weight, 0.0, 1.0):
            raise ConfigError("team_weight", team_weight, "must be a number in [0, 1]")
        if not _number_in(collision_penalty, 0.0, np.inf):
            raise ConfigError("collision_penalty", collision_penalty, "must be a finite number >= 0")
        if time_limit_s is not None and not _number_in(time_limit_s, 1e-9, np.inf):
            raise ConfigError("time_limit_s", time_limit_s, "must be a finite number of seconds > 0, or None")
        self.task = task
        self.render_mode = render_mode
        self.team_weight = float(team_weight)
        self.collision_penalty = float(collision_penalty)
        self.time_limit_s = float(task.time_limit_s if time_limit_s is None else time_limit_s)
        count = task.num_agents
        self.stack = build_stack(
            task.world_spec(), num_vehicles=count, effects=effects, wind=wind, vehicle=vehicle, backend=backend,
            substeps=substeps, gains=task.gains, energy_model=energy_model, sensor_noise=sensor_noise,
            gui=render_mode == "human",
        )
        self.agent_hz = agent_hz
        self.ticks_per_step = ticks_per_agent_step(self.stack, agent_hz)
        self.stack.controller.set_packet_period(self.ticks_per_step * self.stack.dt)  # one packet per agent step
        self.metadata = {**self.metadata, "name": type(self).__module__.rsplit(".", 1)[-1], "render_fps": agent_hz}
        self.codec = ActionCodec(self.action_type, self.stack.vehicle, self.stack.controller, task.arena())
        self.layout = FormationLayout(count, mode, neighbours, comm_range_m, task.features)
        self.writer = self.layout.writer(self.stack.world.spec.obstacles)
        self.possible_agents = [f"uav_{index}" for index in range(count)]
        self.agents: list[str] = []
        self._live: set[str] = set()
        observation_space, action_space = self.layout.box_space(), self.codec.space
        self.observation_spaces = {agent: observation_space for agent in self.possible_agents}
        self.action_spaces = {agent: action_space for agent in self.possible_agents}
        arena = task.arena()
        self._arena_low = [float(value) - ARENA_MARGIN_M for value in arena.lower]
        self._arena_high = [float(value) + ARENA_MARGIN_M for value in arena.upper]
        self._np_random: np.random.Generator | None = None
        self._time_s = 0.0
        self._episode_min_separation = np.inf
        self._arm_pending = True
        self._view: TaskView | None = None

    # ------------------------------------------------------------------ PettingZoo API
    @property
    def np_random(self) -> np.random.Generator:
        """The episode generator (seeded by ``reset(seed=...)``); starts, layouts and wind draw from it."""
        if self._np_random is None:
            self._np_random, _ = seeding.np_random()
        return self._np_random

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[dict, dict]:
        self.stack.world.require_open("reset()")
        if seed is not None:
            self._np_random, _ = seeding.np_random(seed)
        start = self.task.reset(self.np_random)
        states = self.stack.reset(start.positions, start.yaws, self.np_random)
        self.agents = list(self.possible_agents)
        self._live = set(self.agents)
        self._arm_pending = True
        self._time_s = 0.0
        self._episode_min_separation = self.stack.world.min_separation_m
        self._view = self.task.view(0.0, states)
        count = len(self.agents)
        observed = self._observations(states)
        infos = self._infos(
            observed, [()] * count, [None] * count, None, progress=0.0, success=False,
            task_reward=[0.0] * count, step_min_separation=self._episode_min_separation, status=self.stack.status.tolist(),
        )
        return dict(zip(self.agents, observed.matrix)), infos

    def step(self, actions: dict[str, np.ndarray]) -> tuple[dict, dict, dict, dict, dict]:
        self.stack.world.require_open("step()")
        if self._view is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        if not self.agents:
            raise gym.error.ResetNeeded("the episode has ended (terminated or truncated): call reset() before step()")
        self._deliver(actions, self.task.links_lost(self._time_s))
        collisions, step_min_separation = self._fly()
        self._time_s += self.ticks_per_step * self.stack.dt
        states = self.stack.states
        verdict = self.task.evaluate(self._time_s, states, collisions, self.stack.trace)
        self._view = self.task.view(self._time_s, states)
        count = len(self.agents)
        per_agent: list[list[CollisionEvent]] = [[] for _ in range(count)]
        for event in collisions:
            per_agent[event.vehicle].append(event)
        status = self.stack.status.tolist()
        own = self._outcomes(states, per_agent, status)
        team = None if own.count(None) == count else next((outcome for outcome in TERMINAL_PRECEDENCE if outcome in own), None)
        if team is None and verdict.success:
            team = Outcome.SUCCESS
        terminated = team is not None
        truncated = not terminated and self._time_s >= self.time_limit_s - 1e-9
        if truncated:
            team = Outcome.TIME_LIMIT
        task_rewards = verdict.reward.tolist() if isinstance(verdict.reward, np.ndarray) else [float(value) for value in verdict.reward]
        keep, shared, penalty = 1.0 - self.team_weight, self.team_weight * (sum(task_rewards) / count), self.collision_penalty
        reward = [keep * value + shared - penalty * (outcome in PENALISED) for value, outcome in zip(task_rewards, own)]
        self._episode_min_separation = min(self._episode_min_separation, step_min_separation)
        observed = self._observations(states)
        completion = self.stack.trace.completion(verdict.completion_tick, self._time_s) if team is Outcome.SUCCESS else None
        infos = self._infos(
            observed, per_agent, own, team, progress=verdict.progress, success=verdict.success,
            task_reward=task_rewards, step_min_separation=step_min_separation, status=status, completion=completion,
        )
        agents = self.agents
        observations = dict(zip(agents, observed.matrix))
        rewards = dict(zip(agents, reward))
        terminations = dict.fromkeys(agents, terminated)
        truncations = dict.fromkeys(agents, truncated)
        if terminated or truncated:
            self.agents = []
            self._live = set()
        if self.render_mode == "human":
            self.render()
        return observations, rewards, terminations, truncations, infos

    def render(self) -> np.ndarray | None:
        """``rgb_array``: an (H, W, 3) uint8 frame from a camera framing every vehicle; ``human``: the GUI
        camera is turned to frame them (returns None); None for no render mode."""
        self.stack.world.require_open("render()")
        if self.render_mode is None:
            return None
        client = self.stack.world.backend.client
        target, distance = framing(self.stack.states.position)
        if self.render_mode == "human":
            aim_gui_camera(client, target, distance)
            return None
        return camera_frame(client, target, distance)

    def observation_space(self, agent: str) -> spaces.Box:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Box:
        return self.action_spaces[agent]

    def close(self) -> None:
        self.stack.close()

    # ------------------------------------------------------------------ internals
    def _action_rows(self, actions: dict[str, np.ndarray]) -> list[np.ndarray]:
        """The actions of the live agents in agent order.

        Raises:
            ConfigError: ``actions`` is not a dict with exactly the live agents as keys.
        """
        if not isinstance(actions, dict) or actions.keys() != self._live:
            given = sorted(map(str, actions)) if isinstance(actions, dict) else type(actions).__name__
            raise ConfigError("actions", given, f"must be a dict with one action for each live agent {self.agents}")
        return [actions[agent] for agent in self.agents]

    def _deliver(self, actions: dict[str, np.ndarray], lost: np.ndarray) -> None:
        """Check the agents' actions and write them as commands; agents whose uplink is down (``lost``, (N,)
        bool) receive no packet.

        Raises:
            ConfigError: A misshapen or out-of-range action (the misshapen one is named), or not one per agent.
            NonFiniteInputError: A NaN or infinite component.
        """
        rows = self._action_rows(actions)
        live = ~lost if any(lost.tolist()) else None  # ndarray.any() costs ten times as much on N values
        try:
            self.codec.command(rows, ArmRequest.ARM if self._arm_pending else ArmRequest.KEEP, live)
        except ConfigError:
            size = self.action_type.size
            for agent, row in zip(self.agents, rows):
                try:
                    shape = np.shape(row)
                except ValueError:  # ragged nested lists
                    raise ConfigError(f"actions[{agent}]", row, f"must hold {size} values") from None
                if math.prod(shape) != size:
                    raise ConfigError(f"actions[{agent}]", shape, f"must hold {size} values") from None
            raise
        self._arm_pending = False

    def _fly(self) -> tuple[tuple[CollisionEvent, ...], float]:
        """One agent step of controller ticks: the collisions seen and the least pairwise separation, m."""
        seen = self.stack.run(self.ticks_per_step)
        return seen, self.stack.run_min_separation_m

    def _observations(self, states: VehicleStates) -> FormationObservations:
        """The agents' observations, with their nearest-neighbour and target distances."""
        view = self._view
        assert view is not None
        inputs = ObservationInputs(states.packed, view.target_position, view.target_velocity, self.stack.meter.soc, self.task.origin)
        return self.writer.build(inputs, view.features)

    def _outcomes(self, states: VehicleStates, collisions: list[list[CollisionEvent]], status: list[int]) -> list[Outcome | None]:
        """Each agent's terminal outcome this step, if any, from its collisions, its firmware ``status`` word
        (crash flag), the arena (with its margin) and its battery."""
        depleted = self.stack.meter.depleted.tolist()
        (x_low, y_low, z_low), (x_high, y_high, z_high) = self._arena_low, self._arena_high
        outside = [not (x_low <= row[0] <= x_high and y_low <= row[1] <= y_high and z_low <= row[2] <= z_high) for row in states.rows]
        crashed = [bool(word & CRASHED_BIT) for word in status]
        if not (any(collisions) or any(crashed) or any(outside) or any(depleted)):
            return [None] * len(status)
        return [outcome_of(tuple(events), crashed[i], outside[i], depleted[i]) for i, events in enumerate(collisions)]

    def _infos(
        self,
        observed: FormationObservations,
        collisions: list,
        own: list[Outcome | None],
        team: Outcome | None,
        *,
        progress: float,
        success: bool,
        task_reward: list[float],
        step_min_separation: float,
        status: list[int],
        completion: tuple[float, list[float]] | None = None,
    ) -> dict[str, dict[str, Any]]:
        view = self._view
        assert view is not None
        metrics = [
            (name, values if isinstance(values, list) else np.asarray(values, dtype=float).tolist())
            for name, values in view.metrics.items()
        ]
        episode_outcome = None if team is None else team.value
        episode_min_separation = float(self._episode_min_separation)
        nearest, tracking_errors = observed.nearest_neighbour_m, observed.tracking_error_m
        if completion is not None:
            completed_s, completed_wh = completion
            team_wh = math.fsum(completed_wh)
        infos = {}
        for i, (agent, info) in enumerate(zip(self.agents, self.stack.meter.infos())):
            events = collisions[i]
            outcome = own[i]
            info["time_s"] = self._time_s
            info["collisions"] = [collision_info(event) for event in events if is_collision(event)] if events else []
            info["on_ground"] = on_ground(tuple(events), i) if events else False
            info["min_separation_m"] = step_min_separation
            info["episode_min_separation_m"] = episode_min_separation
            info["nearest_neighbour_m"] = nearest[i]
            info["tracking_error_m"] = tracking_errors[i]
            info["task_reward"] = task_reward[i]
            info["progress"] = progress
            info["is_success"] = success
            info["outcome"] = None if outcome is None else outcome.value
            info["episode_outcome"] = episode_outcome
            info["firmware_status"] = status[i]
            info["completion"] = None if completion is None else {
                "time_s": completed_s, "energy_wh": completed_wh[i], "team_energy_wh": team_wh,
            }
            for name, values in metrics:
                info[name] = values[i]
            infos[agent] = info
        return infos


def _enum(kind: type, field: str, value: object):
    try:
        return kind(value)
    except ValueError:
        raise ConfigError(field, value, f"must be one of {[item.value for item in kind]}") from None


def _number_in(value: object, low: float, high: float) -> bool:
    """Whether ``value`` is a real number in [low, high] (finite unless high is inf, and never NaN; an integer too
    large for a float is not)."""
    return is_finite_real(value) and low <= value <= high


def module_functions(raw_env: type[FormationEnv]) -> tuple[Callable[..., AECEnv], Callable[..., FormationEnv]]:
    """PettingZoo's module convention for a ParallelEnv class: ``env`` (AEC, via the converter) and ``parallel_env``."""

    def parallel_env(**kwargs: Any) -> FormationEnv:
        return raw_env(**kwargs)

    def env(**kwargs: Any) -> AECEnv:
        return parallel_to_aec(parallel_env(**kwargs))

    parallel_env.__doc__ = f"A {raw_env.__name__} (the PettingZoo parallel API); keyword arguments as its env card."
    env.__doc__ = f"A {raw_env.__name__} in the AEC API (PettingZoo's parallel_to_aec converter)."
    return env, parallel_env

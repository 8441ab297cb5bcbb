"""The one formation ParallelEnv: an N-agent view of the env core (:mod:`formation_gym.envs.core`).

The core flies the task (action checks, the flight stack's tick loop, outcomes
and the termination policy: one episode for the whole team); this view adds the
PettingZoo API: agents "uav_0".."uav_{N-1}" (one (N, k) command per step), the
formation observation layout, the team reward mix and ``info``. The AEC form
comes from PettingZoo's converter (:func:`module_functions`).

Collisions and the minimum pairwise separation are gathered over each step's
controller ticks. ``info`` carries each agent's energy entries (``power_w`` of
the step's last tick, ``mean_power_w`` over the step) and ``completion``: None,
except on the step the team succeeds, where it is ``{"time_s", "energy_wh",
"team_energy_wh"}`` at the controller tick at which the team's completion
condition first held (:attr:`Verdict.completion_tick <formation_gym.envs.formation.tasks.Verdict.completion_tick>`):
the agent's energy and the team's sum, Wh.

``info["outcome"]`` is the agent's own outcome (None if it did nothing wrong),
``info["episode_outcome"]`` the team's. After the last step :attr:`agents` is
empty and ``step`` raises :class:`gymnasium.error.ResetNeeded` until the next
``reset``. After ``close()``, every ``step``, ``reset`` and ``render`` raises
:class:`~formation_gym.errors.EnvClosedError`. ``max_cycles`` (PettingZoo's
convention) truncates the episode after that many steps, if the time limit has
not already. The env pickles by its constructor arguments and generator state
(:mod:`~formation_gym.envs.pickling`).

Reward of agent i per step, with r the task rewards (N,), w = ``team_weight``
and P = ``collision_penalty``::

    R_i = (1 - w) r_i + w mean(r) - P [agent i collided or crashed]
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import AECEnv, ParallelEnv
from pettingzoo.utils.conversions import parallel_to_aec

from formation_gym.envs.arguments import bind_task, describe_options, flight_options
from formation_gym.envs.core import DEFAULT_AGENT_HZ, RENDER_MODES, CoreView, FlightCore, StepResult, enum_option, number_in
from formation_gym.envs.formation.observations import FormationLayout, FormationObservations, FormationWriter, NeighbourMode
from formation_gym.envs.formation.tasks import FormationTask, TaskView
from formation_gym.envs.observations import ObservationInputs
from formation_gym.envs.pickling import ConstructorArguments
from formation_gym.envs.outcome import Outcome, collision_info, is_collision, on_ground
from formation_gym.envs.world import DEFAULT_FORMATION_EFFECTS, VehicleStates
from formation_gym.envs.world.camera import aim_gui_camera, camera_frame, framing
from formation_gym.errors import ConfigError

#: Own outcomes that cost an agent the collision penalty.
PENALISED = (Outcome.COLLISION, Outcome.CRASH)


def check_team_options(
    observation_mode: NeighbourMode | str, team_weight: object, collision_penalty: object, max_cycles: object
) -> NeighbourMode:
    """The neighbour mode of :class:`FormationEnv`'s own keywords, once they are checked (its card's ranges).

    Raises:
        ConfigError: An unknown mode, ``team_weight`` outside [0, 1], a negative or infinite ``collision_penalty``
            or ``max_cycles`` neither None nor an integer >= 1, naming it.
    """
    mode = enum_option(NeighbourMode, "observation_mode", observation_mode)
    if not number_in(team_weight, 0.0, 1.0):
        raise ConfigError("team_weight", team_weight, "must be a number in [0, 1]")
    if not number_in(collision_penalty, 0.0, np.inf):
        raise ConfigError("collision_penalty", collision_penalty, "must be a finite number >= 0")
    if max_cycles is not None and (isinstance(max_cycles, bool) or not isinstance(max_cycles, int) or max_cycles < 1):
        raise ConfigError("max_cycles", max_cycles, "must be an integer number of steps >= 1, or None")
    return mode


class FormationEnv(ConstructorArguments, CoreView, ParallelEnv):
    """A formation task (see each task module's env card for its targets, reward and success).

    Args:
        task: The task (a bound env class, e.g. ``FormationSwapEnv``, takes the task's own arguments instead).
        observation_mode: "range" (K nearest neighbours within ``comm_range_m``) or "joint" (all others).
        neighbours: K, neighbour slots in "range" mode.
        comm_range_m: Communication range of "range" mode, m.
        team_weight: w in [0, 1], the weight of the team mean in each agent's reward.
        collision_penalty: P >= 0, subtracted from an agent that collides or crashes.
        max_cycles: Truncate after this many steps (PettingZoo's argument; None: only at the time limit).
        **options: The flight options (:class:`~formation_gym.envs.core.FlightOptions`): ``action_type``,
            ``agent_hz``, ``substeps``, ``effects`` (default
            :data:`~formation_gym.envs.world.DEFAULT_FORMATION_EFFECTS`: body drag, rotor drag, ground effect,
            downwash), ``wind``, ``sensor_noise``, ``vehicle``, ``energy_model``, ``backend``, ``time_limit_s``
            (default: the task's) and ``render_mode`` (None, "rgb_array": a camera framing every vehicle, or
            "human": the pybullet GUI, its camera following the team; both need the pybullet backend).
    """

    metadata = {"name": "formation", "render_modes": list(RENDER_MODES), "is_parallelizable": True, "render_fps": DEFAULT_AGENT_HZ}

    #: The task class a bound env class builds from its arguments (None: the env takes a task).
    task_class: ClassVar[type[FormationTask] | None] = None

    def __init_subclass__(cls, task: type[FormationTask] | None = None, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if task is not None:
            bind_task(cls, task, FormationEnv.__init__)

    def __init__(
        self,
        task: FormationTask,
        *,
        observation_mode: NeighbourMode | str = NeighbourMode.RANGE,
        neighbours: int = 3,
        comm_range_m: float = 10.0,
        team_weight: float = 0.5,
        collision_penalty: float = 10.0,
        max_cycles: int | None = None,
        **options: Any,
    ) -> None:
        self._remember((task,), {
            "observation_mode": observation_mode, "neighbours": neighbours, "comm_range_m": comm_range_m,
            "team_weight": team_weight, "collision_penalty": collision_penalty, "max_cycles": max_cycles, **options,
        })
        mode = check_team_options(observation_mode, team_weight, collision_penalty, max_cycles)
        core = FlightCore(task, flight_options(type(self).__name__, options), DEFAULT_FORMATION_EFFECTS)
        self.view_core(core)
        core.max_steps = max_cycles
        self.max_cycles = max_cycles
        self.team_weight = float(team_weight)
        self.collision_penalty = float(collision_penalty)
        count = task.num_agents
        self.metadata = {**self.metadata, "name": type(self).__module__.rsplit(".", 1)[-1], "render_fps": core.agent_hz}
        self.layout = FormationLayout(count, mode, neighbours, comm_range_m, task.features)
        self.writer = self.layout.writer(self.stack.world.spec.obstacles)
        self.possible_agents = [f"uav_{index}" for index in range(count)]
        self.agents: list[str] = []
        self._live: set[str] = set()
        observation_space, action_space = self.layout.box_space(), self.codec.space
        self.observation_spaces = {agent: observation_space for agent in self.possible_agents}
        self.action_spaces = {agent: action_space for agent in self.possible_agents}
        self._np_random: np.random.Generator | None = None
        self._readout = TeamReadout(task, self.writer, self.team_weight, self.collision_penalty)

    @property
    def current_view(self) -> TaskView:
        """What the task shows the agents for the coming step: every agent's target (position m, velocity m/s,
        world ENU), the task features and metrics.

        Raises:
            EnvClosedError: After :meth:`close`.
            gymnasium.error.ResetNeeded: Before the first reset.
        """
        self.core.require_open("current_view")
        view = self._readout.view
        if view is None:
            raise gym.error.ResetNeeded("call reset() first")
        return view

    # ------------------------------------------------------------------ PettingZoo API
    @property
    def np_random(self) -> np.random.Generator:
        """The episode generator (seeded by ``reset(seed=...)``); starts, layouts and wind draw from it."""
        if self._np_random is None:
            self._np_random, _ = seeding.np_random()
        return self._np_random

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[dict, dict]:
        self.core.require_open("reset()")
        if seed is not None:
            self._np_random, _ = seeding.np_random(seed)
        states = self.core.reset(self.np_random)
        self.agents = list(self.possible_agents)
        self._live = set(self.agents)
        meter = self.stack.meter
        observations, infos = self._readout.start(
            states, meter.soc, meter.infos(), self.stack.world.min_separation_m, self.stack.status.tolist()
        )
        return dict(zip(self.agents, observations)), dict(zip(self.agents, infos))

    def step(self, actions: dict[str, np.ndarray]) -> tuple[dict, dict, dict, dict, dict]:
        core = self.core
        if not core.running:  # (closed, not reset, or ended: require_running names which)
            core.require_running()
        self._deliver(actions)
        result = core.advance()
        meter = self.stack.meter
        matrix, reward, agent_infos = self._readout.advance(
            result, core.time_s, meter.soc, meter.infos(), self.stack.run_min_separation_m, core.completion(result)
        )
        agents = self.agents
        observations = dict(zip(agents, matrix))
        rewards = dict(zip(agents, reward))
        infos = dict(zip(agents, agent_infos))
        terminations = dict.fromkeys(agents, result.terminated)
        truncations = dict.fromkeys(agents, result.truncated)
        if not core.running:
            self.agents = []
            self._live = set()
        if self.render_mode == "human":
            self.render()
        return observations, rewards, terminations, truncations, infos

    def render(self) -> np.ndarray | None:
        """``rgb_array``: an (H, W, 3) uint8 frame from a camera framing every vehicle; ``human``: the GUI
        camera is turned to frame them (returns None); None for no render mode."""
        self.core.require_open("render()")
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

    def _deliver(self, actions: dict[str, np.ndarray]) -> None:
        """Check the agents' actions and send them through the core (agents whose uplink is down receive nothing).

        Raises:
            ConfigError: A misshapen or out-of-range action (the misshapen one is named), or not one per agent.
            NonFiniteInputError: A NaN or infinite component.
        """
        rows = self._action_rows(actions)
        try:
            self.core.send(rows)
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

    def _observations(self, states: VehicleStates) -> FormationObservations:
        """The agents' observations of ``states``, with their nearest-neighbour and target distances."""
        return self._readout.observe(states, self.stack.meter.soc)


describe_options(FormationEnv.__init__)


class TeamReadout:
    """What a formation env shows the agents of one team after each reset and agent step (module docstring): the
    task's view, the observations (with each agent's nearest-neighbour and target distances), the reward mix and
    each agent's ``info``, from the core's results. :class:`FormationEnv` keeps one, the formation vector env
    (:mod:`~formation_gym.envs.formation.vector`) one per env, so both show a team alike, bit for bit.

    Args:
        task: The team's task.
        writer: Its observation writer.
        team_weight: w, the weight of the team mean in each agent's reward.
        collision_penalty: P, subtracted from an agent that collides or crashes.
    """

    def __init__(
        self, task: FormationTask, writer: FormationWriter, team_weight: float, collision_penalty: float
    ) -> None:
        self.task, self.writer = task, writer
        self.team_weight, self.collision_penalty = team_weight, collision_penalty
        self.view: TaskView | None = None
        """What the task shows the agents for the coming step (None before the first reset)."""
        self.episode_min_separation = math.inf
        """Least distance between two of the team's vehicle centres since the reset, m."""

    def start(
        self, states: VehicleStates, soc: np.ndarray, energy: list[dict[str, Any]], min_separation_m: float,
        status: list[int],
    ) -> tuple[np.ndarray, list[dict[str, Any]]]:
        """After a reset to ``states``: the (N, size) observations and the N agents' infos, from the batteries'
        (N,) ``soc``, the meter's N ``energy`` entries (dicts the infos are built in), the least centre distance
        ``min_separation_m`` (m) and the N firmware ``status`` words."""
        self.episode_min_separation = min_separation_m
        self.view = self.task.view(0.0, states)
        count = self.task.num_agents
        observed = self.observe(states, soc)
        infos = self.infos(
            observed, energy, [()] * count, [None] * count, None, time_s=0.0, progress=0.0, success=False,
            task_reward=[0.0] * count, step_min_separation=min_separation_m, status=status,
        )
        return observed.matrix, infos

    def advance(
        self, result: StepResult, time_s: float, soc: np.ndarray, energy: list[dict[str, Any]],
        step_min_separation: float, completion: tuple[float, list[float]] | None,
    ) -> tuple[np.ndarray, list[float], list[dict[str, Any]]]:
        """After the agent step ``result`` ending ``time_s`` s after the reset: the (N, size) observations, the N
        rewards and the N agents' infos, from ``soc`` and ``energy`` as in :meth:`start`, the step's least centre
        distance (m) and the team's ``completion`` (time s, each agent's energy Wh) on success."""
        states, verdict, own = result.states, result.verdict, result.outcomes
        self.view = self.task.view(time_s, states)
        count = self.task.num_agents
        per_agent = result.by_vehicle or [[] for _ in range(count)]
        task_rewards = verdict.reward.tolist() if isinstance(verdict.reward, np.ndarray) else [float(value) for value in verdict.reward]
        keep, shared, penalty = 1.0 - self.team_weight, self.team_weight * (sum(task_rewards) / count), self.collision_penalty
        reward = [keep * value + shared - penalty * (outcome in PENALISED) for value, outcome in zip(task_rewards, own)]
        self.episode_min_separation = min(self.episode_min_separation, step_min_separation)
        observed = self.observe(states, soc)
        infos = self.infos(
            observed, energy, per_agent, own, result.outcome, time_s=time_s, progress=verdict.progress,
            success=verdict.success, task_reward=task_rewards, step_min_separation=step_min_separation,
            status=result.status, completion=completion,
        )
        return observed.matrix, reward, infos

    def observe(self, states: VehicleStates, soc: np.ndarray) -> FormationObservations:
        """The agents' observations of ``states`` (batteries at ``soc``), with their nearest-neighbour and target
        distances."""
        view = self.view
        assert view is not None
        inputs = ObservationInputs(states.packed, view.target_position, view.target_velocity, soc, self.task.origin)
        return self.writer.build(inputs, view.features)

    def infos(
        self,
        observed: FormationObservations,
        energy: list[dict[str, Any]],
        collisions: list,
        own: list[Outcome | None],
        team: Outcome | None,
        *,
        time_s: float,
        progress: float,
        success: bool,
        task_reward: list[float],
        step_min_separation: float,
        status: list[int],
        completion: tuple[float, list[float]] | None = None,
    ) -> list[dict[str, Any]]:
        """The N agents' infos (module docstring), built in the meter's ``energy`` dicts."""
        view = self.view
        assert view is not None
        metrics = [
            (name, values if isinstance(values, list) else np.asarray(values, dtype=float).tolist())
            for name, values in view.metrics.items()
        ]
        episode_outcome = None if team is None else team.value
        episode_min_separation = float(self.episode_min_separation)
        nearest, tracking_errors = observed.nearest_neighbour_m, observed.tracking_error_m
        if completion is not None:
            completed_s, completed_wh = completion
            team_wh = math.fsum(completed_wh)
        for i, info in enumerate(energy):
            events = collisions[i]
            outcome = own[i]
            info["time_s"] = time_s
            info["collisions"] = tuple(collision_info(event) for event in events if is_collision(event)) if events else ()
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
        return energy


def module_functions(raw_env: type[FormationEnv]) -> tuple[Callable[..., AECEnv], Callable[..., FormationEnv]]:
    """PettingZoo's module convention for a ParallelEnv class: ``env`` (AEC, via the converter) and ``parallel_env``."""

    def parallel_env(**kwargs: Any) -> FormationEnv:
        return raw_env(**kwargs)

    def env(**kwargs: Any) -> AECEnv:
        return parallel_to_aec(parallel_env(**kwargs))

    parallel_env.__doc__ = f"A {raw_env.__name__} (the PettingZoo parallel API); keyword arguments as its env card."
    env.__doc__ = f"A {raw_env.__name__} in the AEC API (PettingZoo's parallel_to_aec converter)."
    return env, parallel_env

"""formation_swap_v0: N UAVs exchange positions across a circle (thesis ch. 7, the formation scenario)."""

from __future__ import annotations

import math

import numpy as np

from formation_gym.envs.formation.base import FormationEnv, module_functions
from formation_gym.envs.formation.observations import Feature, row_norms
from formation_gym.envs.task import Start
from formation_gym.envs.formation.tasks import (
    SUCCESS_BONUS,
    Approach,
    FormationTask,
    TaskView,
    Verdict,
    agent_mask,
    check_positive,
)
from formation_gym.envs.actions import Arena
from formation_gym.envs.tick_trace import TickTrace, first_tick
from formation_gym.envs.world import CollisionEvent, VehicleStates, WorldSpec
from formation_gym.errors import ConfigError

#: Free space kept around the circle in the arena, m (horizontal) and above the flight altitude, m.
ARENA_PADDING_M = 3.0
ARENA_HEADROOM_M = 4.0


class SwapTask(FormationTask):
    """N vehicles evenly spaced on a circle, each flying to its antipode; success when all are there at the end
    of an agent step (complete at the first controller tick of that step at which all were).

    Agent i starts at angle pi + 2 pi i / N on the circle of radius R about (R, 0, h):
    for N = 2 that is the thesis pair (0, 0) and (2R, 0) = (10, 0) m with the defaults.
    The agents ``link_loss_agents`` lose their radio uplink from ``link_loss_time_s`` s on.
    """

    features = (Feature("arrived_fraction", 1, 0.0, 1.0),)

    def __init__(
        self,
        num_agents: int = 2,
        radius_m: float = 5.0,
        altitude_m: float = 2.0,
        acceptance_radius_m: float = 0.5,
        start_jitter_m: float = 0.0,
        link_loss_agents: tuple[int, ...] = (),
        link_loss_time_s: float = 1.0,
    ) -> None:
        super().__init__(num_agents)
        self.radius_m = check_positive("radius_m", radius_m)
        self.altitude_m = check_positive("altitude_m", altitude_m)
        self.acceptance_radius_m = check_positive("acceptance_radius_m", acceptance_radius_m)
        if isinstance(start_jitter_m, bool) or not isinstance(start_jitter_m, (int, float)) or not 0 <= start_jitter_m < radius_m:
            raise ConfigError("start_jitter_m", start_jitter_m, "must be a number of metres in [0, radius_m)")
        self.start_jitter_m = float(start_jitter_m)
        self.link_loss = agent_mask("link_loss_agents", link_loss_agents, self.num_agents)
        self.link_loss_time_s = check_positive("link_loss_time_s", link_loss_time_s)
        self._links_up = np.zeros(self.num_agents, dtype=bool)
        self.link_loss.setflags(write=False)
        self._links_up.setflags(write=False)
        self.centre = np.array([self.radius_m, 0.0, self.altitude_m])
        self.origin = np.array([self.radius_m, 0.0, 0.0])
        angles = np.pi + 2.0 * np.pi * np.arange(self.num_agents) / self.num_agents
        ring = self.radius_m * np.column_stack([np.cos(angles), np.sin(angles), np.zeros(self.num_agents)])
        self.starts = self.centre + ring
        self.goals = self.centre - ring
        self._goal_rows = self.goals.tolist()
        self._goal_velocity = np.zeros_like(self.goals)
        self._approach = Approach()
        self._initial_distance = [1.0] * self.num_agents
        self._distance_of: tuple[VehicleStates | None, list[float]] = (None, self._initial_distance)

    def world_spec(self) -> WorldSpec:
        return WorldSpec()

    def arena(self) -> Arena:
        reach = self.radius_m + ARENA_PADDING_M
        x, y, _ = self.centre
        return Arena((x - reach, y - reach, 0.0), (x + reach, y + reach, self.altitude_m + ARENA_HEADROOM_M))

    def reset(self, rng: np.random.Generator) -> Start:
        jitter = rng.uniform(-self.start_jitter_m, self.start_jitter_m, size=(self.num_agents, 2)) if self.start_jitter_m else 0.0
        positions = self.starts.copy()
        positions[:, :2] += jitter
        distance = row_norms(self.goals - positions)
        self._approach.rebase(distance)
        self._initial_distance = np.maximum(distance, self.acceptance_radius_m).tolist()
        return Start(positions=positions, yaws=np.zeros(self.num_agents))

    def links_lost(self, time_s: float) -> np.ndarray:
        if time_s < self.link_loss_time_s - 1e-9:
            return self._links_up
        return self.link_loss

    def _distance(self, states: VehicleStates) -> list[float]:
        """The N distances to the goals, m (computed once per states: view and evaluate share them)."""
        if states is not self._distance_of[0]:
            self._distance_of = (states, self._goal_distances(states.rows))
        return self._distance_of[1]

    def _goal_distances(self, rows: list[list[float]]) -> list[float]:
        """The N distances of packed state rows to the goals, m, in the bits of :func:`row_norms`."""
        distance = []
        for (gx, gy, gz), row in zip(self._goal_rows, rows):
            dx, dy, dz = gx - row[0], gy - row[1], gz - row[2]
            distance.append(math.sqrt(dx * dx + dy * dy + dz * dz))
        return distance

    def _all_arrived(self, trace: TickTrace, tick: int) -> bool:
        return max(self._goal_distances(trace.rows[tick].tolist())) < self.acceptance_radius_m

    def view(self, time_s: float, states: VehicleStates) -> TaskView:
        distance = self._distance(states)
        features = np.empty((self.num_agents, 1))
        features.fill(sum(value < self.acceptance_radius_m for value in distance) / self.num_agents)  # arrived fraction
        return TaskView(self.goals, self._goal_velocity, features, {"distance_to_goal_m": distance})

    def evaluate(
        self, time_s: float, states: VehicleStates, collisions: tuple[CollisionEvent, ...], trace: TickTrace | None = None
    ) -> Verdict:
        distance = self._distance(states)
        success = max(distance) < self.acceptance_radius_m  # every agent within the radius
        bonus = SUCCESS_BONUS if success else 0.0
        reward = [gained + bonus for gained in self._approach.step(distance)]
        progress = sum(_unit_share(1.0 - value / initial) for value, initial in zip(distance, self._initial_distance))
        progress /= self.num_agents
        if not success:
            return Verdict(reward, False, progress)
        tick = None if trace is None else first_tick(trace, lambda k: self._all_arrived(trace, k))
        return Verdict(reward, True, 1.0, tick)

    def describe(self) -> dict[str, object]:
        return {**super().describe(), "radius_m": self.radius_m, "altitude_m": self.altitude_m}


def _unit_share(value: float) -> float:
    """``value`` clipped into [0, 1]."""
    return 0.0 if value < 0.0 else (1.0 if value > 1.0 else value)


class FormationSwapEnv(FormationEnv, task=SwapTask):
    """## Description
    N UAVs evenly spaced on a circle exchange positions: each flies to the antipodal point. For N = 2
    it is the thesis's formation case (thesis ch. 7): UAVs at (0, 0) and (10, 0) m, 2 m up, swap.
    Every straight line crosses the centre, so the agents must deconflict. Flown through the C flight
    controller (one firmware instance per UAV, one batched call per 4 ms tick), downwash on.

    ## Frames and units
    World ENU, body FLU, SI units; quaternions [x, y, z, w]. Observed positions are relative to the
    circle centre on the ground, (R, 0, 0).

    ## Action space (per agent)
    ``Box(-1, 1, (k,), float32)``; k and, per component, its meaning, unit, frame and scaling: the
    single-UAV action table of ``envs/single/README.md`` (section "Action table"). Default ``velocity``.

    ## Observation space (per agent)
    ``Box((32 + 8 S + 1,), float32)``: the single-UAV block (target = own goal), S neighbour slots
    (``formation_gym.envs.formation.observations``; S = K = 3 by default, N - 1 in joint mode), and
    the task feature ``arrived_fraction`` (fraction of agents within the acceptance radius, 1).
    Own block, neighbour slots and their indices, units, frames and bounds: the observation table of
    ``envs/formation/README.md`` (section "Observation table"). With the defaults (``range`` mode,
    S = 3) the task features are:

    | index | feature | meaning | unit | frame | bounds |
    |---|---|---|---|---|---|
    | `56` | `arrived_fraction` | fraction of agents within the acceptance radius of their goals | 1 | - | [0, 1] |

    ## Reward
    r_i = d_i(t - 1) - d_i(t) (m of approach to the goal) + 10 on the step all have arrived;
    R_i = (1 - w) r_i + w mean(r) - P [i collided or crashed] (w = 0.5, P = 10 by default).

    ## Start, termination, truncation
    Starts hovering at rest on the circle, yaw 0, disarmed until its first action (which arms it).
    The whole team terminates on success (every agent within 0.5 m of its goal), on any collision,
    crash, leaving the arena or an empty battery; truncates at 30 s.

    ## Radio-link loss
    ``link_loss_agents`` lose their uplink at ``link_loss_time_s``: from the first agent step at or
    after it their actions are not delivered; each keeps flying its last command until the firmware
    failsafe (no fresh packet for ``failsafe_timeout``, 5 s by default) switches it to Return To Home
    (``Status.FAILSAFE`` set in ``firmware_status``). The link never comes back within the episode.

    ## Info (per agent)
    power_w (last controller tick), mean_power_w (over the step), energy_wh, soc, voltage_v, current_a,
    depleted; collisions (list of dicts), on_ground; min_separation_m (least pairwise centre distance
    over the step's ticks), episode_min_separation_m, nearest_neighbour_m; distance_to_goal_m,
    tracking_error_m, task_reward, progress, is_success, outcome, episode_outcome, time_s,
    firmware_status; completion (None, except on the step the team succeeds: time_s, energy_wh and
    team_energy_wh at the first controller tick at which every agent was within the radius).

    ## Arguments
    ``num_agents`` (N >= 2, default 2), ``radius_m`` (5), ``altitude_m`` (2), ``acceptance_radius_m``
    (0.5), ``start_jitter_m`` (0: seeded uniform horizontal start noise), ``link_loss_agents`` (():
    agent indices whose uplink drops), ``link_loss_time_s`` (1 s, > 0), and the keyword arguments of :class:`~formation_gym.envs.formation.base.FormationEnv`.

    ## Version history
    v0: initial release; radio-link loss options added (off by default: dynamics, reward and spaces unchanged).

    Example:
        >>> from formation_gym.envs.formation import formation_swap_v0
        >>> env = formation_swap_v0.parallel_env(num_agents=2)
        >>> observations, infos = env.reset(seed=0)
        >>> env.agents, observations["uav_0"].shape, infos["uav_1"]["distance_to_goal_m"]
        (['uav_0', 'uav_1'], (57,), 10.0)
        >>> import numpy as np
        >>> for _ in range(3):  # velocity actions: every agent holds still
        ...     actions = {agent: np.zeros(4, dtype=np.float32) for agent in env.agents}
        ...     observations, rewards, terminations, truncations, infos = env.step(actions)
        >>> round(infos["uav_0"]["time_s"], 2), infos["uav_0"]["outcome"], round(infos["uav_0"]["distance_to_goal_m"], 1)
        (0.12, None, 10.0)
        >>> env.close()
    """


raw_env = FormationSwapEnv
env, parallel_env = module_functions(raw_env)

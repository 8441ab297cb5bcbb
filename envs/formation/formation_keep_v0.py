"""formation_keep_v0: fly a waypoint route holding a formation shape (leader-follower offsets)."""

from __future__ import annotations

import enum

import numpy as np

from formation_gym.envs.formation.base import FormationEnv, module_functions
from formation_gym.envs.formation.observations import Feature, row_norms
from formation_gym.envs.task import Start
from formation_gym.envs.formation.tasks import FormationTask, TaskView, Verdict, check_positive
from formation_gym.envs.actions import Arena
from formation_gym.envs.tick_trace import TickTrace, first_tick
from formation_gym.envs.world import CollisionEvent, VehicleStates, WorldSpec
from formation_gym.errors import ConfigError

#: Default route: a 20 m x 12 m rectangle, 3 m up, world ENU m.
DEFAULT_ROUTE = ((0.0, 0.0, 3.0), (20.0, 0.0, 3.0), (20.0, 12.0, 3.0), (0.0, 12.0, 3.0))

#: Free space around the route and the formation in the arena, m.
ARENA_PADDING_M = 3.0

#: Time allowed after the reference reaches the route's end, s.
SETTLE_TIME_S = 10.0


class FormationShape(enum.Enum):
    """Follower slots in the formation frame (x along the route, y to its left, z up), spacing d.

    Follower k >= 1 has rank m = ceil(k / 2) and side +1 (k odd, left) or -1 (k even, right).
    """

    LINE = "line"
    """Abreast: (0, side m d, 0)."""
    WEDGE = "wedge"
    """A V behind the leader: (-m d, side m d, 0)."""
    COLUMN = "column"
    """In trail: (-k d, 0, 0)."""


def shape_offsets(shape: FormationShape, count: int, spacing_m: float) -> np.ndarray:
    """(count, 3) slot offsets from the leader in the formation frame, m; row 0 (the leader) is zero."""
    index = np.arange(count)
    rank = (index + 1) // 2
    side = np.where(index % 2 == 1, 1.0, -1.0)
    zero = np.zeros(count)
    if shape is FormationShape.LINE:
        offsets = np.column_stack([zero, side * rank, zero])
    elif shape is FormationShape.WEDGE:
        offsets = np.column_stack([-rank, side * rank, zero])
    else:
        offsets = np.column_stack([-index, zero, zero])
    return spacing_m * offsets


def _yaw_rotation(heading: float) -> np.ndarray:
    c, s = np.cos(heading), np.sin(heading)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class KeepTask(FormationTask):
    """A virtual reference moves along the route at constant speed; agent 0 (the leader) tracks it,
    every follower holds its slot: the leader's actual position plus its offset, rotated to the
    current segment's heading. Success at the end of an agent step once the reference has reached the
    route's end with every agent within the acceptance radius of its target (complete at the first
    controller tick of that step at which both held).
    """

    features = (Feature("route_progress", 1, 0.0, 1.0), Feature("is_leader", 1, 0.0, 1.0))

    def __init__(
        self,
        num_agents: int = 3,
        shape: FormationShape | str = FormationShape.WEDGE,
        spacing_m: float = 2.0,
        route: tuple[tuple[float, float, float], ...] = DEFAULT_ROUTE,
        speed_m_s: float = 1.5,
        acceptance_radius_m: float = 0.5,
    ) -> None:
        super().__init__(num_agents)
        try:
            self.shape = FormationShape(shape)
        except ValueError:
            raise ConfigError("shape", shape, f"must be one of {[item.value for item in FormationShape]}") from None
        self.spacing_m = check_positive("spacing_m", spacing_m)
        self.speed_m_s = check_positive("speed_m_s", speed_m_s)
        self.acceptance_radius_m = check_positive("acceptance_radius_m", acceptance_radius_m)
        try:
            self.route = np.asarray(route, dtype=float)
        except (TypeError, ValueError):
            raise ConfigError("route", route, "must be a sequence of (x, y, z) waypoints, m") from None
        shaped = self.route.ndim == 2 and self.route.shape[1] == 3 and len(self.route) >= 2
        if not shaped or not np.isfinite(self.route).all() or np.any(self.route[:, 2] <= 0):
            raise ConfigError("route", route, "must be >= 2 waypoints (x, y, z) m, finite, above the ground")
        legs = np.diff(self.route, axis=0)
        self._leg_length = row_norms(legs)
        if np.any(self._leg_length < 1e-6):
            raise ConfigError("route", route, "consecutive waypoints must differ")
        self._leg_unit = legs / self._leg_length[:, None]
        self._leg_start = np.concatenate([[0.0], np.cumsum(self._leg_length)])
        self.length_m = float(self._leg_start[-1])
        headings = np.arctan2(self._leg_unit[:, 1], self._leg_unit[:, 0])
        level = np.hypot(self._leg_unit[:, 0], self._leg_unit[:, 1]) > 1e-6
        for leg in range(len(headings)):  # a vertical leg keeps the heading before it
            if not level[leg]:
                headings[leg] = headings[leg - 1] if leg else 0.0
        self._leg_heading = headings
        self.offsets = shape_offsets(self.shape, self.num_agents, self.spacing_m)
        self.time_limit_s = self.length_m / self.speed_m_s + SETTLE_TIME_S
        self.origin = np.array([*self.route[0, :2], 0.0])
        self._error_sum = np.zeros(self.num_agents)
        self._steps = 0

    def world_spec(self) -> WorldSpec:
        return WorldSpec()

    def arena(self) -> Arena:
        reach = float(np.abs(self.offsets).max()) + ARENA_PADDING_M
        low, high = self.route.min(axis=0), self.route.max(axis=0)
        return Arena((low[0] - reach, low[1] - reach, 0.0), (high[0] + reach, high[1] + reach, high[2] + ARENA_PADDING_M))

    def reference(self, time_s: float) -> tuple[np.ndarray, np.ndarray, float]:
        """The moving reference at ``time_s``: position m, velocity m/s (world ENU), heading rad."""
        travelled = min(self.speed_m_s * time_s, self.length_m)
        leg = min(int(np.searchsorted(self._leg_start, travelled, side="right")) - 1, len(self._leg_length) - 1)
        position = self.route[leg] + (travelled - self._leg_start[leg]) * self._leg_unit[leg]
        velocity = self.speed_m_s * self._leg_unit[leg] if travelled < self.length_m else np.zeros(3)
        return position, velocity, float(self._leg_heading[leg])

    def _targets(self, time_s: float, states: VehicleStates) -> tuple[np.ndarray, np.ndarray]:
        """(N, 3) target positions m and velocities m/s: the reference for the leader, slots for the followers."""
        position, velocity, heading = self.reference(time_s)
        slots = states.position[0] + self.offsets @ _yaw_rotation(heading).T
        slots[0] = position
        speeds = np.tile(states.velocity[0], (self.num_agents, 1))
        speeds[0] = velocity
        return slots, speeds

    def reset(self, rng: np.random.Generator) -> Start:
        self._error_sum = np.zeros(self.num_agents)
        self._steps = 0
        position, _, heading = self.reference(0.0)
        positions = position + self.offsets @ _yaw_rotation(heading).T
        return Start(positions=positions, yaws=np.full(self.num_agents, heading))

    def view(self, time_s: float, states: VehicleStates) -> TaskView:
        targets, velocities = self._targets(time_s, states)
        error = row_norms(targets - states.position)
        progress = min(self.speed_m_s * time_s / self.length_m, 1.0)
        features = np.column_stack([np.full(self.num_agents, progress), (np.arange(self.num_agents) == 0).astype(float)])
        mean_error = self._error_sum / self._steps if self._steps else error
        return TaskView(targets, velocities, features, {"formation_error_m": error, "mean_formation_error_m": mean_error})

    def _complete(self, time_s: float, states: VehicleStates) -> tuple[bool, np.ndarray]:
        """Whether the task is complete in ``states`` at ``time_s``, with the (N,) formation errors, m."""
        targets, _ = self._targets(time_s, states)
        error = row_norms(targets - states.position)
        finished = self.speed_m_s * time_s >= self.length_m
        return bool(finished and np.all(error < self.acceptance_radius_m)), error

    def evaluate(
        self, time_s: float, states: VehicleStates, collisions: tuple[CollisionEvent, ...], trace: TickTrace | None = None
    ) -> Verdict:
        success, error = self._complete(time_s, states)
        self._error_sum += error
        self._steps += 1
        tick = None
        if success and trace is not None:
            tick = first_tick(trace, lambda k: self._complete(trace.time_s(k, time_s), trace.states(k, time_s))[0])
        return Verdict(np.exp(-error), success, min(self.speed_m_s * time_s / self.length_m, 1.0), tick)

    def describe(self) -> dict[str, object]:
        return {**super().describe(), "shape": self.shape.value, "spacing_m": self.spacing_m, "route": self.route.tolist()}


class FormationKeepEnv(FormationEnv, task=KeepTask):
    """## Description
    Fly a waypoint route holding a formation shape (leader-follower). A virtual reference moves along
    the route at ``speed_m_s``; ``uav_0``, the leader, tracks it; follower i holds the slot
    p_leader + R_z(psi) o_i, its offset o_i (``line``, ``wedge`` or ``column``, spacing d) turned to the
    heading psi of the current route leg. Downwash on.

    ## Frames and units
    World ENU, body FLU, SI units; offsets in the formation frame (x along the leg, y left, z up).
    Observed positions are relative to the first waypoint on the ground.

    ## Action space (per agent)
    ``Box(-1, 1, (k,), float32)``; k and, per component, its meaning, unit, frame and scaling: the
    single-UAV action table of ``envs/single/README.md`` (section "Action table"). Default ``velocity``.

    ## Observation space (per agent)
    ``Box((32 + 8 S + 2,), float32)``: the single-UAV block (target = own slot, or the reference for
    the leader, with its velocity), S neighbour slots, and the features ``route_progress`` (1) and
    ``is_leader`` (1).
    Own block, neighbour slots and their indices, units, frames and bounds: the observation table of
    ``envs/formation/README.md`` (section "Observation table"). With the defaults (``range`` mode,
    S = 3) the task features are:

    | index | feature | meaning | unit | frame | bounds |
    |---|---|---|---|---|---|
    | `56` | `route_progress` | share of the route the reference has flown | 1 | - | [0, 1] |
    | `57` | `is_leader` | 1 for the leader ``uav_0``, 0 for a follower | 1 | - | [0, 1] |

    ## Reward
    r_i = exp(-e_i), e_i the formation error (distance to the slot; the leader's to the reference), m;
    R_i = (1 - w) r_i + w mean(r) - P [i collided or crashed]. ``info["formation_error_m"]`` is e_i,
    ``info["mean_formation_error_m"]`` its mean over the episode's steps (the formation score).

    ## Start, termination, truncation
    Starts hovering in formation at the first waypoint, facing the first leg. The team terminates on
    success (the reference has reached the end and every e_i < 0.5 m), any collision, crash, leaving
    the arena or an empty battery; truncates 10 s after the reference reaches the end.

    ## Arguments
    ``num_agents`` (3), ``shape`` ("wedge"), ``spacing_m`` (2), ``route`` (a 20 m x 12 m rectangle at
    3 m), ``speed_m_s`` (1.5), ``acceptance_radius_m`` (0.5), and the keyword arguments of
    :class:`~formation_gym.envs.formation.base.FormationEnv`.

    ## Version history
    v0: initial release.

    Example:
        >>> from formation_gym.envs.formation import formation_keep_v0
        >>> env = formation_keep_v0.parallel_env(num_agents=3, shape="line")
        >>> observations, infos = env.reset(seed=0)
        >>> [round(infos[agent]["formation_error_m"], 6) for agent in env.agents]
        [0.0, 0.0, 0.0]
        >>> import numpy as np
        >>> for _ in range(3):  # velocity actions: every agent holds still
        ...     actions = {agent: np.zeros(4, dtype=np.float32) for agent in env.agents}
        ...     observations, rewards, terminations, truncations, infos = env.step(actions)
        >>> round(infos["uav_1"]["time_s"], 2), infos["uav_1"]["outcome"], infos["uav_1"]["formation_error_m"] < 0.5
        (0.12, None, True)
        >>> env.close()
    """


raw_env = FormationKeepEnv
env, parallel_env = module_functions(raw_env)

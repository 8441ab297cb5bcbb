"""sensor_sweep_v0: the thesis's motivating mission (thesis ch. 1): collect every ground sensor's data, return home."""

from __future__ import annotations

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
    check_positive,
)
from formation_gym.envs.actions import Arena
from formation_gym.envs.observations import POSITION_LIMIT_M
from formation_gym.envs.tick_trace import TickTrace, first_tick
from formation_gym.envs.world import CollisionEvent, VehicleStates, WorldSpec
from formation_gym.errors import ConfigError

#: The field starts this far east of the home pads, m (so no sensor is in range at the start).
FIELD_OFFSET_M = 5.0

#: Reward for uploading one whole sensor's data (split among the agents in range).
SENSOR_BONUS = 5.0

#: Free space around pads and field in the arena, m, and above the flight altitude, m.
ARENA_PADDING_M = 3.0
ARENA_HEADROOM_M = 4.0


class SweepTask(FormationTask):
    """n sensors on the ground of a square field; each uploads while a UAV is within its radio range.

    Home pads lie on x = 0, ``pad_spacing_m`` apart along y, centred on y = 0; the field is the square
    x in [5, 5 + L], y in [-L/2, L/2] m. A sensor's data is complete once UAVs have been within range
    of it (3D distance from the sensor on the ground) for ``upload_time_s`` in all.

    Coverage is checked at the end of each agent step and credits the whole step, so a sensor that needs u s
    more is complete u s into a covered step; the task is complete at the first controller tick of the final
    step at or after the last sensor's completion at which every agent is within the acceptance radius of its pad.
    """

    time_limit_s = 90.0
    features = (Feature("data_collected", 1, 0.0, 1.0), Feature("home_offset", 3, -POSITION_LIMIT_M, POSITION_LIMIT_M))

    def __init__(
        self,
        num_agents: int = 3,
        n_sensors: int = 8,
        field_size_m: float = 30.0,
        radio_range_m: float = 4.0,
        upload_time_s: float = 0.5,
        altitude_m: float = 3.0,
        pad_spacing_m: float = 2.0,
        acceptance_radius_m: float = 1.0,
    ) -> None:
        super().__init__(num_agents)
        if isinstance(n_sensors, bool) or not isinstance(n_sensors, int) or n_sensors < 1:
            raise ConfigError("n_sensors", n_sensors, "must be an integer >= 1")
        self.n_sensors = n_sensors
        self.field_size_m = check_positive("field_size_m", field_size_m)
        self.radio_range_m = check_positive("radio_range_m", radio_range_m)
        self.upload_time_s = check_positive("upload_time_s", upload_time_s)
        self.altitude_m = check_positive("altitude_m", altitude_m)
        self.acceptance_radius_m = check_positive("acceptance_radius_m", acceptance_radius_m)
        if self.radio_range_m >= np.hypot(FIELD_OFFSET_M, self.altitude_m):
            raise ConfigError("radio_range_m", radio_range_m, f"must be below {np.hypot(FIELD_OFFSET_M, self.altitude_m):.2f} m (the pads' distance to the field)")
        spacing = check_positive("pad_spacing_m", pad_spacing_m)
        pad_y = spacing * (np.arange(self.num_agents) - (self.num_agents - 1) / 2.0)
        self.pads = np.column_stack([np.zeros(self.num_agents), pad_y, np.full(self.num_agents, self.altitude_m)])
        self.sensors = np.zeros((n_sensors, 3))
        self.uploaded_s = np.zeros(n_sensors)
        self._targets = self.pads.copy()
        self._approach = Approach()
        self._last_time_s = 0.0

    def world_spec(self) -> WorldSpec:
        return WorldSpec()

    def arena(self) -> Arena:
        half = max(self.field_size_m / 2.0, float(np.abs(self.pads[:, 1]).max())) + ARENA_PADDING_M
        return Arena((-ARENA_PADDING_M, -half, 0.0), (FIELD_OFFSET_M + self.field_size_m + ARENA_PADDING_M, half, self.altitude_m + ARENA_HEADROOM_M))

    def reset(self, rng: np.random.Generator) -> Start:
        size = self.field_size_m
        xy = rng.uniform((FIELD_OFFSET_M, -size / 2.0), (FIELD_OFFSET_M + size, size / 2.0), size=(self.n_sensors, 2))
        self.sensors = np.column_stack([xy, np.zeros(self.n_sensors)])
        self.uploaded_s = np.zeros(self.n_sensors)
        self._last_time_s = 0.0
        return Start(positions=self.pads.copy(), yaws=np.zeros(self.num_agents))

    @property
    def complete(self) -> np.ndarray:
        """(n,) bool: the sensor's data is all uploaded."""
        return self.uploaded_s >= self.upload_time_s - 1e-9

    def _in_range(self, position: np.ndarray) -> np.ndarray:
        """(N, n) bool: agent i within radio range of sensor j."""
        gaps = self.sensors[None, :, :] - position[:, None, :]
        return np.einsum("ijk,ijk->ij", gaps, gaps) <= self.radio_range_m**2

    def view(self, time_s: float, states: VehicleStates) -> TaskView:
        """Targets: the nearest incomplete sensor (at flight altitude) for each agent, its pad once all are done."""
        position = states.position
        waiting = ~self.complete
        if waiting.any():
            overhead = self.sensors[waiting] + np.array([0.0, 0.0, self.altitude_m])
            horizontal = row_norms(overhead[None, :, :2] - position[:, None, :2])
            self._targets = overhead[np.argmin(horizontal, axis=1)]
        else:
            self._targets = self.pads
        self._approach.rebase(row_norms(self._targets - position))
        collected = float(np.mean(np.minimum(self.uploaded_s / self.upload_time_s, 1.0)))
        home = self.pads - position
        features = np.column_stack([np.full(self.num_agents, collected), home])
        metrics = {
            "data_collected": np.full(self.num_agents, collected),
            "sensors_complete": np.full(self.num_agents, float(self.complete.sum())),
            "home_distance_m": row_norms(home),
        }
        return TaskView(self._targets.copy(), np.zeros_like(self._targets), features, metrics)

    def _home(self, position: np.ndarray) -> np.ndarray:
        """(N,) bool: agent i within the acceptance radius of its pad."""
        return row_norms(self.pads - position) < self.acceptance_radius_m

    def _completion_tick(self, trace: TickTrace, time_s: float, elapsed: float, needed_s: float) -> int:
        """The tick of the final step at which the task was complete: at or after the last sensor's completion,
        ``needed_s`` into the step, the first at which every agent was home."""
        start_s = time_s - elapsed
        uploaded = first_tick(trace, lambda k: trace.time_s(k, time_s) - start_s >= needed_s - 1e-9)
        return first_tick(trace, lambda k: bool(self._home(trace.rows[k, :, 0:3]).all()), uploaded)

    def evaluate(
        self, time_s: float, states: VehicleStates, collisions: tuple[CollisionEvent, ...], trace: TickTrace | None = None
    ) -> Verdict:
        elapsed, self._last_time_s = time_s - self._last_time_s, time_s
        waiting = ~self.complete
        in_range = self._in_range(states.position) & waiting[None, :]
        covered = in_range.any(axis=0)
        remaining = self.upload_time_s - self.uploaded_s
        upload = np.where(covered, np.minimum(elapsed, remaining), 0.0)
        self.uploaded_s = self.uploaded_s + upload
        share = in_range / np.maximum(in_range.sum(axis=0, keepdims=True), 1)
        credit = share @ (upload / self.upload_time_s)
        reward = SENSOR_BONUS * credit + self._approach.step(row_norms(self._targets - states.position))
        home = self._home(states.position)
        done = bool(self.complete.all())
        success = done and bool(home.all())
        progress = (float(self.complete.sum()) + (float(home.sum()) if done else 0.0)) / (self.n_sensors + self.num_agents)
        tick = None
        if success and trace is not None:
            tick = self._completion_tick(trace, time_s, elapsed, float(np.max(remaining[waiting], initial=0.0)))
        return Verdict(reward + (SUCCESS_BONUS if success else 0.0), success, progress, tick)

    def describe(self) -> dict[str, object]:
        return {
            **super().describe(), "n_sensors": self.n_sensors, "field_size_m": self.field_size_m,
            "radio_range_m": self.radio_range_m, "upload_time_s": self.upload_time_s,
        }


class SensorSweepEnv(FormationEnv, task=SweepTask):
    """## Description
    The thesis's motivating mission (thesis ch. 1): n ground sensors on farmland, each with a radio
    of limited range. The formation takes off from its home pads, passes within range of every
    sensor long enough to upload its data, and returns home. Sensor positions are drawn from the
    reset seed. Data, energy (per agent in ``info``) and collisions are scored. Downwash on.

    ## Frames and units
    World ENU (home pads on x = 0, the field east of them; observed positions from (0, 0, 0)), body
    FLU, SI units.

    ## Action space (per agent)
    ``Box(-1, 1, (k,), float32)``; k and, per component, its meaning, unit, frame and scaling: the
    single-UAV action table of ``envs/single/README.md`` (section "Action table"). Default ``velocity``.

    ## Observation space (per agent)
    ``Box((32 + 8 S + 4,), float32)``: the single-UAV block (target = the nearest incomplete sensor,
    at flight altitude, or the agent's pad once all are complete), S neighbour slots, and the
    features ``data_collected`` (team fraction, 1) and ``home_offset`` (pad - position, world ENU, m).
    Own block, neighbour slots and their indices, units, frames and bounds: the observation table of
    ``envs/formation/README.md`` (section "Observation table"). With the defaults (``range`` mode,
    S = 3) the task features are:

    | index | feature | meaning | unit | frame | bounds |
    |---|---|---|---|---|---|
    | `56` | `data_collected` | mean over the sensors of the share of their data uploaded (whole team) | 1 | - | [0, 1] |
    | `57:60` | `home_offset` | the agent's home pad - its position | m | world ENU | [-1000, 1000] |

    ## Reward
    r_i = 5 (uploaded sensor fractions credited to i this step, shared among the agents in range)
    + d_i(t - 1) - d_i(t) (m of approach to i's target) + 10 on team success;
    R_i = (1 - w) r_i + w mean(r) - P [i collided or crashed].

    ## Start, termination, truncation
    Starts hovering at rest over the pads, 3 m up, yaw 0. The team terminates on success (every
    sensor complete and every agent within 1 m of its pad), any collision, crash, leaving the arena
    or an empty battery; truncates at 90 s.

    ## Info (per agent)
    The energy keys, collisions and separations of every formation task, plus ``data_collected``
    (fraction), ``sensors_complete`` (count) and ``home_distance_m``.

    ## Arguments
    ``num_agents`` (3), ``n_sensors`` (8), ``field_size_m`` (30), ``radio_range_m`` (4),
    ``upload_time_s`` (0.5), ``altitude_m`` (3), ``pad_spacing_m`` (2), ``acceptance_radius_m`` (1),
    and the keyword arguments of :class:`~formation_gym.envs.formation.base.FormationEnv`.

    ## Version history
    v0: initial release.

    Example:
        >>> from formation_gym.envs.formation import sensor_sweep_v0
        >>> env = sensor_sweep_v0.parallel_env(num_agents=3, n_sensors=5)
        >>> observations, infos = env.reset(seed=0)
        >>> infos["uav_0"]["data_collected"], env.unwrapped.task.sensors.shape
        (0.0, (5, 3))
        >>> import numpy as np
        >>> for _ in range(3):  # velocity actions: every agent holds still
        ...     actions = {agent: np.zeros(4, dtype=np.float32) for agent in env.agents}
        ...     observations, rewards, terminations, truncations, infos = env.step(actions)
        >>> round(infos["uav_0"]["time_s"], 2), infos["uav_0"]["outcome"], infos["uav_0"]["sensors_complete"]
        (0.12, None, 0.0)
        >>> env.close()
    """


raw_env = SensorSweepEnv
env, parallel_env = module_functions(raw_env)

"""Waypoints-v0 and ReturnToHome-v0: the thesis GPS waypoint missions (thesis ch. 5)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from formation_gym.envs.missions import Mission
from formation_gym.envs.single.env import SingleUAVEnv
from formation_gym.envs.single.task import Real, StepBatch, TaskStep
from formation_gym.envs.actions import Arena
from formation_gym.envs.single.tasks.route import ARENA_PADDING_M, SUCCESS_BONUS, RouteBatch, RouteTask
from formation_gym.envs.task import Start
from formation_gym.envs.tick_trace import TickTrace, first_tick
from formation_gym.envs.world import CollisionEvent, CollisionKind, VehicleStates

#: The link is lost once the vehicle has passed a route point drawn uniformly from this share of the route.
LINK_LOSS_WINDOW = (0.3, 0.7)

#: :meth:`LinkLossTask.links_lost` of the one vehicle, before and after the loss (read-only).
LINK_UP, LINK_DOWN = np.zeros(1, dtype=bool), np.ones(1, dtype=bool)
LINK_UP.setflags(write=False)
LINK_DOWN.setflags(write=False)


class WaypointsEnv(SingleUAVEnv, task=RouteTask):
    """## Description
    A GPS waypoint mission of the thesis (§6): ``wp3`` (3 waypoints then Return To Home, the
    flight of Fig. 5.12), ``wp4``, ``wp5`` (4 m altitude), ``wp6`` (a ~180 deg reversal at each
    point), or any mission file (YAML/JSON; import QGroundControl ``.plan`` and KML paths with
    ``formation_gym.envs.missions``). Waypoints are plausible reconstructions around the thesis
    home fix 44.418163 N, 26.086555 E (``envs/missions/README.md``).

    ## Action space
    ``Box(-1, 1, (k,), float32)``; k and, per component, its meaning, unit, frame and scaling: the
    action table of ``envs/single/README.md`` (section "Action table"), shared by every single-UAV card.

    ## Observation space
    ``Box((32,), float32)``, indices, units and frames in the observation table of ``envs/single/README.md`` (section "Observation table"), shared by every
    single-UAV card.
    The target is the next unreached route point, with velocity 0.

    ## Reward
    Distance gained toward the current route point (m) + 1 per point reached + 5 on success.

    ## Start, termination, truncation
    Starts at rest on the ground at home (or the mission's start). Success: every route point
    reached in order (a route ending at home must end landed, per the firmware's landed flag).
    Terminates on success, crash, collision, leaving the arena (route box + 15 m) or an empty
    battery; truncates at the mission's time limit.

    ## Arguments
    ``mission``: a shipped mission name or a file path (default ``"wp3"``), or a ``Mission``;
    plus those of :class:`~formation_gym.envs.single.env.SingleUAVEnv`.

    ## Version history
    v0: initial release.

    Example:
        >>> import gymnasium as gym
        >>> import numpy as np
        >>> import formation_gym
        >>> env = gym.make("formation_gym/Waypoints-v0", mission="wp3")
        >>> observation, info = env.reset(seed=0)
        >>> [round(float(x), 2) for x in observation[13:16]]  # the take-off point, straight up
        [0.0, 0.0, 2.95]
        >>> for _ in range(3):
        ...     observation, reward, terminated, truncated, info = env.step(np.zeros(4, dtype=np.float32))
        >>> round(info["time_s"], 2), info["progress"], info["is_success"], info["collisions"]
        (0.12, 0.0, False, ())
        >>> env.close()
    """


def home_distance(x: Real, y: Real, sqrt: Callable[[Real], Real] = math.sqrt) -> Real:
    """Horizontal distance from home (the ENU origin) of a vehicle at ``x``, ``y`` (m), m; of arrays with
    ``sqrt=np.sqrt``."""
    return sqrt(x * x + y * y)


class LinkLossBatch(RouteBatch):
    """M alike link-loss tasks judged at once: as their routes, then, once a task's link is lost, scored on the way
    home. An env the route batch decides took no route point (so its link did not drop this step) and, once its
    link is lost, has not landed within the home radius (so it did not succeed). The batch keeps whether each
    task's link is lost with its route state."""

    def __init__(self, tasks: Sequence[LinkLossTask]) -> None:
        self._lost = np.zeros(len(tasks), dtype=bool)
        """(M,) each task's link was lost at its last verdict."""
        self._home_radius_m = tasks[0].home_radius_m
        super().__init__(tasks)

    def evaluate(self, time_s: np.ndarray, packed: np.ndarray, quiet: np.ndarray, grounded: np.ndarray) -> StepBatch:
        steps = super().evaluate(time_s, packed, quiet, grounded)
        envs = steps.decided.nonzero()[0]
        lost = self._lost[envs]
        if lost.any():
            envs = envs[lost]
            steps.reward[envs] += 0.0  # as evaluate adds its (absent) success bonus
            steps.tracking_error_m[envs] = home_distance(packed[envs, 0], packed[envs, 1], np.sqrt)
        return steps

    def _decidable(self, envs: np.ndarray, packed: np.ndarray, landed: np.ndarray) -> np.ndarray:
        """Not an env whose link is lost and whose vehicle landed within the home radius: it may have succeeded (its
        own task judges it and times the landing)."""
        home = self._lost[envs] & landed  # then whether within the home radius, for those alone
        if home.any():
            landing = envs[home]
            home[home] = home_distance(packed[landing, 0], packed[landing, 1], np.sqrt) <= self._home_radius_m
        return ~home

    def links_lost(self, time_s: np.ndarray, envs: np.ndarray) -> np.ndarray:
        return self._lost[envs, np.newaxis]  # (each task's links_lost: down once lost)

    def _give(self, env: int) -> None:
        super()._give(env)
        self.tasks[env]._lost = bool(self._lost[env])

    def _take(self, env: int) -> None:
        super()._take(env)
        self._lost[env] = self.tasks[env]._lost


class LinkLossTask(RouteTask):
    """A route task whose radio link drops once the vehicle passes a seeded route point; the
    firmware's failsafe then flies Return To Home on its own. Success: landed within
    ``home_radius_m`` of home after the loss (reaching the route's end does not end the episode);
    complete at the first controller tick of the final step at which the vehicle was landed there."""

    batch_class = LinkLossBatch

    def __init__(self, mission: str | Mission = "wp4", home_radius_m: float = 2.0) -> None:
        super().__init__(mission)
        self.home_radius_m = home_radius_m
        self.loss_after_point = 1
        self._lost = False

    def reset(self, rng: np.random.Generator) -> Start:
        start = super().reset(rng)
        last = len(self.route) - 1
        low, high = (max(1, int(np.ceil(share * last))) for share in LINK_LOSS_WINDOW)
        self.loss_after_point = int(rng.integers(low, max(low, high) + 1))
        self._lost = False
        return start

    def links_lost(self, time_s: float) -> np.ndarray:
        return LINK_DOWN if self._lost else LINK_UP

    def arena(self) -> Arena:
        """The route's arena, raised to hold the firmware's RTH climb (home + the mission's RTH altitude)."""
        base = super().arena()
        upper = (*base.upper[:2], max(base.upper[2], self.mission.rth_altitude_m + ARENA_PADDING_M))
        return Arena(base.lower, upper)

    def _home_distance(self, row: list[float]) -> float:
        """Horizontal distance of a packed state row from home, m."""
        return home_distance(row[0], row[1])

    def evaluate(
        self, time_s: float, states: VehicleStates, collisions: tuple[CollisionEvent, ...], trace: TickTrace | None = None
    ) -> TaskStep:
        step = super().evaluate(time_s, states, collisions)
        was_lost = self._lost
        self._lost = self._lost or self.next_index > self.loss_after_point
        if not was_lost:
            return step._replace(success=False)
        home_distance = self._home_distance(states.rows[0])
        success = self._landed and home_distance <= self.home_radius_m
        tick = None
        if success and trace is not None:
            touched = trace.first_contact_tick(0, CollisionKind.GROUND)
            tick = first_tick(
                trace,
                lambda k: self._landed_at(trace, k, touched) and self._home_distance(trace.row(k, 0)) <= self.home_radius_m,
            )
        return TaskStep(step.reward + (SUCCESS_BONUS if success else 0.0), success, step.progress, home_distance, tick)

    def describe(self) -> dict[str, object]:
        return {**super().describe(), "home_radius_m": self.home_radius_m}


class ReturnToHomeEnv(SingleUAVEnv, task=LinkLossTask):
    """## Description
    The radio link is lost during a mission (thesis §6: Return To Home triggers on link loss):
    the agent flies the mission's route until it passes a seeded route point between 30 % and
    70 % of the route, after which its commands no longer arrive. The firmware's
    failsafe (no fresh command for its timeout) then climbs to home altitude + 20 m, flies home,
    descends and lands on its own. Scored on getting home and landing: energy, time, landing error.

    ## Action space
    ``Box(-1, 1, (k,), float32)``; k and, per component, its meaning, unit, frame and scaling: the
    action table of ``envs/single/README.md`` (section "Action table"), shared by every single-UAV card.
    After the loss the actions are checked but not delivered.

    ## Observation space
    ``Box((32,), float32)``, indices, units and frames in the observation table of ``envs/single/README.md`` (section "Observation table"), shared by every
    single-UAV card.
    The target is the next unreached route point, as in Waypoints-v0.

    ## Reward
    As Waypoints-v0 before the loss; +5 on success.

    ## Termination, truncation
    Success: landed within 2 m of home after the loss. Otherwise as Waypoints-v0.

    ## Arguments
    ``mission`` (default ``"wp4"``), ``home_radius_m`` (default 2.0); plus those of
    :class:`~formation_gym.envs.single.env.SingleUAVEnv`.

    ## Version history
    v0: initial release.

    Example:
        >>> import gymnasium as gym
        >>> import numpy as np
        >>> import formation_gym
        >>> env = gym.make("formation_gym/ReturnToHome-v0")
        >>> observation, info = env.reset(seed=0)
        >>> env.unwrapped.task.loss_after_point  # the link drops once route point 4 (of 0..5) is passed
        4
        >>> for _ in range(3):
        ...     observation, reward, terminated, truncated, info = env.step(np.zeros(4, dtype=np.float32))
        >>> round(info["time_s"], 2), info["outcome"], info["completion"], info["energy_wh"] > 0
        (0.12, None, None, True)
        >>> env.close()
    """

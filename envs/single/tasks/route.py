"""Shared machinery of the route-following tasks: a mission's legs flown waypoint by waypoint.

The route is the mission's :meth:`~formation_gym.envs.missions.Mission.route_enu`
(take-off climb, waypoints, and with Return To Home the climb, the transit and
the landing at home). The target is the next unreached route point; a point
is reached within its acceptance radius (the mission waypoints' own radius,
:data:`ROUTE_RADIUS_M` for the take-off and RTH points). The last point of a
route that ends at home on the ground counts as reached only once the
vehicle has landed there: resting on the ground (a ground contact this step)
slower than :data:`LANDED_SPEED_M_S`.

Points are checked at the end of each agent step. The route is complete at the
controller tick of the final step at which its last point was first reached,
the points reached in that step taken in order (for the landing, a tick with a
ground contact at or before it in the step, slower than the landed speed).

Reward per agent step: the distance gained toward the current target (m),
+1 per route point reached, +5 on success.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from formation_gym.envs.missions import Mission, load_mission
from formation_gym.envs.outcome import on_ground
from formation_gym.envs.actions import Arena
from formation_gym.envs.single.task import SingleTask, StepBatch, Target, TaskBatch, TaskStep, distance, distances, norm
from formation_gym.envs.task import Start
from formation_gym.envs.tick_trace import TickTrace, first_tick
from formation_gym.envs.world import CollisionEvent, CollisionKind, VehicleStates, WorldSpec

#: Acceptance radius of the route points the mission does not list (take-off, RTH), m.
ROUTE_RADIUS_M = 1.0

#: Margin of the arena around the route, m: minimum-snap curves through the thesis missions'
#: 90-degree corners overshoot the route's box by up to about 13 m.
ARENA_PADDING_M = 15.0
#: How far below the ground the arena (and so a POSITION or TRAJECTORY reference) reaches, m: a landing's
#: reference descends past the ground until touchdown, as an autopilot's land mode does (a position loop without
#: integral action otherwise floats in ground effect, about 0.1-0.2 m up with the thesis's line gains).
ARENA_FLOOR_DEPTH_M = 1.0

#: Speed below which a vehicle touching the ground has landed, m/s.
LANDED_SPEED_M_S = 0.3

POINT_BONUS = 1.0
SUCCESS_BONUS = 5.0


class RouteBatch(TaskBatch):
    """M alike route tasks judged at once. An env is decided unless its vehicle is within its next point's
    acceptance radius (its own task then takes the point, and any after it, in order).

    The batch keeps the tasks' route state (next point, distance to it, landed) in arrays: a task gets it when it
    judges itself (:meth:`judge`) and gives it back after, and after a reset (:meth:`restarted`); in between, the
    task objects' own attributes are stale.
    """

    def __init__(self, tasks: Sequence[RouteTask]) -> None:
        super().__init__(tasks)
        first, count = tasks[0], len(tasks)
        self._route, self._radii = first.route, first.radii
        self._last = len(first.route) - 1
        self._lands_at_home = first.lands_at_home
        self._velocities = np.zeros((count, 3))
        self._velocities.setflags(write=False)
        self._next_index = np.ones(count, dtype=np.intp)
        """(M,) each task's next route point."""
        self._distance = np.zeros(count)
        """(M,) each task's distance to its next point at its last verdict, m."""
        self._landed = np.zeros(count, dtype=bool)
        """(M,) each task's vehicle had landed at its last verdict."""
        self.restarted(range(count))

    def evaluate(self, time_s: np.ndarray, packed: np.ndarray, quiet: np.ndarray, grounded: np.ndarray) -> StepBatch:
        steps = StepBatch.undecided(len(self.tasks))
        envs = quiet.nonzero()[0]
        following = self._next_index[envs]
        complete = following > self._last  # (a task stepped on past its success: its own evaluate judges it)
        if complete.any():
            following = np.minimum(following, self._last)
        target_distance = distances(self._route[following], packed[envs, 0:3])
        landed = grounded[envs]  # landed as evaluate tells: on the ground this step (gently: the env is quiet), slow
        if landed.any():
            landed[landed] = norm(packed[envs[landed], 3:6].T, np.sqrt) < LANDED_SPEED_M_S
        landing_point = self._lands_at_home & (following == self._last)
        reached = (target_distance <= self._radii[following]) & ~(landing_point & ~landed)
        moved = ~(reached | complete) & self._decidable(envs, packed, landed)
        envs, following, target_distance = envs[moved], following[moved], target_distance[moved]
        reward = 0.0 + (self._distance[envs] - target_distance)
        steps.decide(envs, reward, (following - 1) / self._last, target_distance)
        self._distance[envs] = target_distance  # what evaluate leaves in a task taking no point
        self._landed[envs] = landed[moved]
        return steps

    def _decidable(self, envs: np.ndarray, packed: np.ndarray, landed: np.ndarray) -> np.ndarray:
        """(K,) bool: which of the (K,) ``envs`` that take no route point the batch may decide (``landed``: their
        vehicles landed this step); every one here."""
        return np.ones(len(envs), dtype=bool)

    def _give(self, env: int) -> None:
        """Hand env ``env``'s task the route state the batch keeps for it."""
        task = self.tasks[env]
        task.next_index = int(self._next_index[env])
        task._distance = float(self._distance[env])
        task._landed = bool(self._landed[env])

    def _take(self, env: int) -> None:
        """Keep env ``env``'s task's route state."""
        task = self.tasks[env]
        self._next_index[env] = task.next_index
        self._distance[env] = task._distance
        self._landed[env] = task._landed

    def targets(self, time_s: np.ndarray, states: VehicleStates) -> tuple[np.ndarray, np.ndarray]:
        return self._route[np.minimum(self._next_index, self._last)], self._velocities


class RouteTask(SingleTask):
    """Fly a mission's route point by point (see the module docstring).

    Args:
        mission: The mission (its world, time limit and route), or a shipped mission's name or a mission file.
    """

    batch_class = RouteBatch

    def __init__(self, mission: str | Mission = "wp3") -> None:
        mission = mission if isinstance(mission, Mission) else load_mission(mission)
        self.mission = mission
        self.route = mission.route_enu()
        self._points = self.route.tolist()
        # route = start, [take-off point], waypoints..., [RTH climb, above home, home]
        start_height = mission.start_enu[2] if mission.start_enu is not None else 0.0
        first_waypoint = 2 if start_height < mission.takeoff_altitude_m else 1
        self.radii = np.full(len(self.route), ROUTE_RADIUS_M)
        self.radii[first_waypoint : first_waypoint + len(mission.waypoints)] = [
            waypoint.acceptance_radius_m for waypoint in mission.waypoints
        ]
        self.lands_at_home = mission.return_to_home
        self.time_limit_s = mission.time_limit_s
        self.next_index = 1
        self._distance = 0.0
        self._landed = False

    def world_spec(self) -> WorldSpec:
        return self.mission.world

    def arena(self) -> Arena:
        lower = self.route.min(axis=0) - ARENA_PADDING_M
        upper = self.route.max(axis=0) + ARENA_PADDING_M
        lower[2] = -ARENA_FLOOR_DEPTH_M
        return Arena(tuple(lower), tuple(upper))

    def reset(self, rng: np.random.Generator) -> Start:
        self.next_index = 1
        self._distance = distance(self._points[1], self._points[0])
        self._landed = False
        return Start.single(self.route[0], 0.0)

    def target(self, time_s: float, states: VehicleStates) -> Target:
        point = self.route[min(self.next_index, len(self.route) - 1)]
        return Target(position=point, velocity=np.zeros(3), yaw=0.0)

    def _reached(self, position: list[float], index: int, landed: bool) -> bool:
        """Whether ``position`` (m) reaches route point ``index``, ``landed`` telling whether the vehicle has
        landed (which the last point of a route ending at home requires)."""
        close = distance(self._points[index], position) <= self.radii[index]
        if self.lands_at_home and index == len(self.route) - 1:
            return bool(close and landed)
        return bool(close)

    def _landed_at(self, trace: TickTrace, tick: int, touched: int | None) -> bool:
        """The landed condition at ``tick`` of the trace: a ground contact at or before it in the step
        (``touched``: the step's first), slower than :data:`LANDED_SPEED_M_S` at its end."""
        return touched is not None and touched <= tick and norm(trace.row(tick, 0)[3:6]) < LANDED_SPEED_M_S

    def _completion_tick(self, trace: TickTrace, first_point: int) -> int:
        """The tick at which the points ``first_point`` .. last, all reached at this step's end, were reached
        in order: each at the first tick, at or after the previous one's, at which it was."""
        touched = trace.first_contact_tick(0, CollisionKind.GROUND)
        tick = 0
        for index in range(first_point, len(self.route)):
            tick = first_tick(
                trace, lambda k: self._reached(trace.row(k, 0)[0:3], index, self._landed_at(trace, k, touched)), tick
            )
        return tick

    def evaluate(
        self, time_s: float, states: VehicleStates, collisions: tuple[CollisionEvent, ...], trace: TickTrace | None = None
    ) -> TaskStep:
        row = states.rows[0]
        position = row[0:3]
        self._landed = on_ground(collisions, 0) and norm(row[3:6]) < LANDED_SPEED_M_S
        reward = 0.0
        first_point = self.next_index
        while self.next_index < len(self.route) and self._reached(position, self.next_index, self._landed):
            self.next_index += 1
            reward += POINT_BONUS
            if self.next_index < len(self.route):
                self._distance = distance(self._points[self.next_index], position)
        success = self.next_index >= len(self.route)
        target_distance = distance(self._points[min(self.next_index, len(self.route) - 1)], position)
        reward += self._distance - target_distance
        self._distance = target_distance
        if success:
            reward += SUCCESS_BONUS
        progress = (self.next_index - 1) / (len(self.route) - 1)
        tick = self._completion_tick(trace, first_point) if success and trace is not None else None
        return TaskStep(reward, success, progress, target_distance, tick)

    def describe(self) -> dict[str, object]:
        return {**super().describe(), "mission": self.mission.name, "mission_hash": self.mission.content_hash()}

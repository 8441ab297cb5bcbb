"""Track-v0: follow the thesis reference line(t) or spiral(t) (thesis ch. 4)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from formation_gym.envs.actions import Arena
from formation_gym.envs.single.env import SingleUAVEnv
from formation_gym.envs.single.references import LINE_SEGMENT_S, LINE_WAYPOINTS, REFERENCES, SPIRAL_PERIOD_S, ReferenceName
from formation_gym.envs.single.task import (
    SingleTask, StepBatch, Target, TaskBatch, TaskStep, distance, heading, tracking_reward, tracking_terms, wrap_angle,
)
from formation_gym.envs.task import Start
from formation_gym.envs.tick_trace import TickTrace, first_tick
from formation_gym.envs.world import CollisionEvent, VehicleStates, WorldSpec
from formation_gym.errors import ConfigError

FINAL_RADIUS_M = 0.1
SPIRAL_TURNS = 2


class TrackBatch(TaskBatch):
    """M alike track tasks judged at once. An env is decided unless the reference has ended and the vehicle is
    within the final radius (its own task then finds the completion tick in the trace).

    The reference is a pure function of the (clipped) time, and every env's clock reads the same sums of the
    step: its points are kept by time, at most one per agent step of the reference's duration, in tables that
    one index per env reads. A track task's verdict does not read its contacts, so gentle ground contacts leave an
    env to the batch.
    """

    def __init__(self, tasks: Sequence[TrackTask]) -> None:
        super().__init__(tasks)
        first = tasks[0]
        self._function, self._duration_s = first.function, first.duration_s
        self._rows: dict[float, int] = {}  # clipped time -> its row of the tables
        self._positions, self._velocities, self._yaws = np.empty((0, 3)), np.empty((0, 3)), np.empty(0)

    def _reference(self, time_s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The reference at each of (K,) times, s since reset: (K, 3) positions m, (K, 3) velocities m/s (world
        ENU), (K,) yaws rad, each C-contiguous."""
        clipped = np.minimum(time_s, self._duration_s).tolist()  # as TrackTask clips it (min(time, duration))
        try:
            index = np.array([self._rows[time] for time in clipped], dtype=np.intp)
        except KeyError:  # times not seen before: their points join the tables
            self._add_points(clipped)
            index = np.array([self._rows[time] for time in clipped], dtype=np.intp)
        return self._positions.take(index, axis=0), self._velocities.take(index, axis=0), self._yaws.take(index)

    def _add_points(self, times: list[float]) -> None:
        """The reference points of the ``times`` not in the tables yet, appended to them."""
        new = [time for time in dict.fromkeys(times) if time not in self._rows]
        points = [self._function(time) for time in new]
        for time in new:
            self._rows[time] = len(self._rows)
        self._positions = np.concatenate([self._positions, [point.position for point in points]])
        self._velocities = np.concatenate([self._velocities, [point.velocity for point in points]])
        self._yaws = np.concatenate([self._yaws, [point.yaw for point in points]])

    def evaluate(self, time_s: np.ndarray, packed: np.ndarray, quiet: np.ndarray, grounded: np.ndarray) -> StepBatch:
        positions, _, yaws = self._reference(time_s)
        error, _, reward = tracking_terms(packed, quiet, positions, yaws)
        decided = quiet & ~((time_s >= self._duration_s) & (error < FINAL_RADIUS_M))  # not complete, as evaluate tells
        progress = time_s / self._duration_s
        progress = np.where(decided, np.where(1.0 < progress, 1.0, progress), 0.0)
        return StepBatch.incomplete(reward, progress, error, decided)

    def targets(self, time_s: np.ndarray, states: VehicleStates) -> tuple[np.ndarray, np.ndarray]:
        positions, velocities, _ = self._reference(time_s)
        return positions, velocities


class TrackTask(SingleTask):
    """Follow a reference; success once the reference has ended and the vehicle is within 0.1 m of its end
    (complete at the first controller tick at which both held).

    The gain set is the thesis's for that reference ("line" or "spiral", Table 4.2).
    """

    batch_class = TrackBatch

    def __init__(self, reference: ReferenceName | str = ReferenceName.LINE) -> None:
        try:
            self.reference = ReferenceName(reference)
        except ValueError:
            raise ConfigError("reference", reference, f"must be one of {[item.value for item in ReferenceName]}") from None
        self.function = REFERENCES[self.reference]
        self.gains = self.reference.value
        if self.reference is ReferenceName.LINE:
            self.duration_s = LINE_SEGMENT_S * (len(LINE_WAYPOINTS) - 1)
        else:
            self.duration_s = SPIRAL_PERIOD_S * SPIRAL_TURNS
        self.time_limit_s = self.duration_s + 3.0

    def world_spec(self) -> WorldSpec:
        return WorldSpec()

    def arena(self) -> Arena:
        return Arena((-3.0, -3.0, 0.0), (3.0, 3.0, 6.0))

    def reset(self, rng: np.random.Generator) -> Start:
        start = self.function(0.0)
        return Start.single(start.position, start.yaw)

    def target(self, time_s: float, states: VehicleStates) -> Target:
        point = self.function(min(time_s, self.duration_s))
        return Target(position=point.position, velocity=point.velocity, yaw=point.yaw)

    def _error(self, time_s: float, row: list[float]) -> tuple[float, float]:
        """Distance (m) and yaw error (rad) of a packed state row from the reference at ``time_s``."""
        point = self.function(min(time_s, self.duration_s))
        return distance(point.position, row), wrap_angle(point.yaw - heading(row[6:10]))

    def _complete(self, time_s: float, row: list[float]) -> bool:
        return time_s >= self.duration_s and self._error(time_s, row)[0] < FINAL_RADIUS_M

    def evaluate(
        self, time_s: float, states: VehicleStates, collisions: tuple[CollisionEvent, ...], trace: TickTrace | None = None
    ) -> TaskStep:
        row = states.rows[0]
        error, yaw_error = self._error(time_s, row)
        success = time_s >= self.duration_s and error < FINAL_RADIUS_M
        tick = None
        if success and trace is not None:
            tick = first_tick(trace, lambda k: self._complete(trace.time_s(k, time_s), trace.row(k, 0)))
        return TaskStep(tracking_reward(error, yaw_error), success, min(time_s / self.duration_s, 1.0), error, tick)

    def describe(self) -> dict[str, object]:
        return {**super().describe(), "reference": self.reference.value}


class TrackEnv(SingleUAVEnv, task=TrackTask):
    """## Description
    Follow the thesis reference line(t) (the take-off and two horizontal manoeuvres joined by
    minimum-jerk segments, 12 s) or spiral(t) (a climbing helix of radius 1 m, 2 turns of 10 s),
    with the thesis gain set for each (``formation_gym.envs.single.references`` defines both).

    ## Action space
    ``Box(-1, 1, (k,), float32)``; k and, per component, its meaning, unit, frame and scaling: the
    action table of ``envs/single/README.md`` (section "Action table"), shared by every single-UAV card.

    ## Observation space
    ``Box((32,), float32)``, indices, units and frames in the observation table of ``envs/single/README.md`` (section "Observation table"), shared by every
    single-UAV card.
    The observed target is the reference r(t) at the current time and its velocity.

    ## Reward
    exp(-||p - r(t)||) + 0.2 exp(-|psi - psi_r(t)|) - 0.2 per step; ``info["tracking_error_m"]``
    is ||p - r(t)||.

    ## Start, termination, truncation
    Starts at rest at r(0) (on the ground for line, hovering for spiral). Terminates on success
    (the reference has ended and the vehicle is within 0.1 m of its end), crash, collision,
    leaving the arena or an empty battery; truncates 3 s after the reference ends.

    ## Arguments
    ``reference``: "line" (default) or "spiral"; plus those of
    :class:`~formation_gym.envs.single.env.SingleUAVEnv`.

    ## Version history
    v0: initial release.

    Example:
        >>> import gymnasium as gym
        >>> import numpy as np
        >>> import formation_gym
        >>> env = gym.make("formation_gym/Track-v0", reference="spiral")
        >>> observation, info = env.reset(seed=0)
        >>> observation.shape, info["tracking_error_m"]
        ((32,), 0.0)
        >>> for _ in range(3):
        ...     observation, reward, terminated, truncated, info = env.step(np.zeros(4, dtype=np.float32))
        >>> round(info["time_s"], 2), round(info["progress"], 3), info["tracking_error_m"] < 0.1, info["outcome"]
        (0.12, 0.006, True, None)
        >>> env.close()
    """

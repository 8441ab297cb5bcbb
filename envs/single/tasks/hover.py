"""Hover-v0: the thesis take-off (thesis ch. 4, manoeuvre (4.3))."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from formation_gym.envs.actions import Arena
from formation_gym.envs.native._env_step import hold_verdicts
from formation_gym.envs.single.env import SingleUAVEnv
from formation_gym.envs.single.task import (
    SingleTask, StepBatch, Target, TaskBatch, TaskStep, distance, heading, tracking_reward, wrap_angle,
)
from formation_gym.envs.task import Start
from formation_gym.envs.tick_trace import TickTrace, first_tick
from formation_gym.envs.world import CollisionEvent, VehicleStates, WorldSpec
from formation_gym.errors import ConfigError
from formation_gym.numbers import is_finite_real

HOLD_RADIUS_M = 0.1
HOLD_YAW_RAD = 0.1
HOLD_SPEED_M_S = 0.2
HOLD_TIME_S = 1.0

#: Slack on the hold time, s: the clock and the entry time are sums of controller periods, off by rounding.
HOLD_SLACK_S = 1e-9

#: Range of the target height, m: above the ground-effect and landing-gear zone at the bottom, within the
#: arena a take-off test flies in (and far below any altitude that would overflow the tracking error) at the top.
HEIGHT_RANGE_M = (0.1, 100.0)

#: Range of the target yaw, rad (ENU, 0 = east, counter-clockwise).
YAW_RANGE_RAD = (-math.pi, math.pi)


def _argument(field: str, value: object, bounds: tuple[float, float], unit: str) -> float:
    """``value`` as a float, checked to be a real number in ``bounds`` (so finite).

    Raises:
        ConfigError: On a non-number (a bool, a string, a complex), NaN, inf or a value outside ``bounds``.
    """
    low, high = bounds
    if not is_finite_real(value) or not low <= value <= high:
        raise ConfigError(field, value, f"must be a finite number in [{low:g}, {high:g}] {unit}")
    return float(value)


class HoverBatch(TaskBatch):
    """M alike hover tasks judged at once. An env is decided unless it is within the hold radius and yaw of the
    goal (it may be holding: its own task checks the speed and times the hold from the trace).

    The batch keeps each task's hold state (the entry time and the time of its last verdict) in two arrays,
    which a decided step updates at once; a task gets its state only when it judges itself (:meth:`judge`).
    A hover task's verdict does not read its contacts, so gentle ground contacts leave an env to the batch.
    """

    def __init__(self, tasks: Sequence[HoverTask]) -> None:
        super().__init__(tasks)
        first, count = tasks[0], len(tasks)
        self._height, self._yaw = first._goal[2], first.yaw
        self._positions = np.tile(first.goal, (count, 1))
        self._velocities = np.zeros((count, 3))
        for array in (self._positions, self._velocities):
            array.setflags(write=False)
        self._entry_s = np.full(count, np.nan)
        """(M,) each task's hold entry time, s since its reset (NaN: not holding, its ``_entry_s`` None)."""
        self._last_time_s = np.zeros(count)
        """(M,) the time of each task's last verdict, s since its reset."""
        self.restarted(range(count))

    def evaluate(self, time_s: np.ndarray, packed: np.ndarray, quiet: np.ndarray, grounded: np.ndarray) -> StepBatch:
        count = len(quiet)
        reward, progress, error, decided = np.empty(count), np.empty(count), np.empty(count), np.empty(count, dtype=bool)
        hold_verdicts(  # one C pass (envs/native): the tracking terms, the hold test, the clipped climb, the hold state
            packed, quiet, self._positions[0], self._yaw, self._height, HOLD_RADIUS_M, HOLD_YAW_RAD,
            time_s, self._entry_s, self._last_time_s, reward, progress, error, decided,
        )
        return StepBatch.incomplete(reward, progress, error, decided)

    def _give(self, env: int) -> None:
        """Hand env ``env``'s task the hold state the batch keeps for it."""
        task = self.tasks[env]
        entry_s = float(self._entry_s[env])
        task._entry_s = None if math.isnan(entry_s) else entry_s
        task._last_time_s = float(self._last_time_s[env])

    def _take(self, env: int) -> None:
        """Keep env ``env``'s task's hold state."""
        task = self.tasks[env]
        self._entry_s[env] = np.nan if task._entry_s is None else task._entry_s
        self._last_time_s[env] = task._last_time_s

    def targets(self, time_s: np.ndarray, states: VehicleStates) -> tuple[np.ndarray, np.ndarray]:
        return self._positions, self._velocities


class HoverTask(SingleTask):
    """Take off from rest on the ground to ``height`` while yawing to ``yaw``, then hold.

    Success: within 0.1 m and 0.1 rad of the target, slower than 0.2 m/s, for 1 s. The hold is checked at
    the end of each agent step and starts at the controller tick from which the vehicle stayed in
    tolerance to the end of the first holding step (that step's start without a trace); the task is
    complete at that entry + 1 s, inside the step that declares success.

    Flown with the thesis "spiral" gain set (Table 4.2): the "line" set's yaw loop
    (K_p 4, K_d 0.1, damping ratio 0.025) keeps swinging about +-0.2 rad after a
    1 rad yaw step and could never hold the target heading.
    """

    time_limit_s = 10.0
    gains = "spiral"
    batch_class = HoverBatch

    def __init__(self, height: float = 2.2, yaw: float = 1.0) -> None:
        height = _argument("height", height, HEIGHT_RANGE_M, "m")
        yaw = _argument("yaw", yaw, YAW_RANGE_RAD, "rad")
        self.goal = np.array([0.0, 0.0, height])
        self.goal.setflags(write=False)
        self._goal = (0.0, 0.0, float(height))
        self.yaw = yaw
        self._target = Target(position=self.goal, velocity=np.zeros(3), yaw=yaw)
        self._entry_s: float | None = None
        self._last_time_s = 0.0

    def world_spec(self) -> WorldSpec:
        return WorldSpec()

    def arena(self) -> Arena:
        return Arena((-3.0, -3.0, 0.0), (3.0, 3.0, self.goal[2] + 3.0))

    def reset(self, rng: np.random.Generator) -> Start:
        self._entry_s = None
        self._last_time_s = 0.0
        return Start.single(np.zeros(3), 0.0)

    def target(self, time_s: float, states: VehicleStates) -> Target:
        return self._target

    def _holding(self, row: list[float]) -> tuple[bool, float, float]:
        """Whether a packed state row is within the hold tolerances, with its distance (m) and yaw error (rad)."""
        error = distance(self._goal, row)
        yaw_error = wrap_angle(self.yaw - heading(row[6:10]))
        holding = (
            error < HOLD_RADIUS_M and abs(yaw_error) < HOLD_YAW_RAD and math.hypot(row[3], row[4], row[5]) < HOLD_SPEED_M_S
        )
        return holding, error, yaw_error

    def _entry_time(self, time_s: float, step_s: float, trace: TickTrace | None) -> float:
        """When the hold that holds at this step's end began, s: the first tick from which every tick of the
        step is within tolerance (the step's start without a trace)."""
        if trace is None or trace.ticks < 1:
            return time_s - step_s
        entry = trace.ticks - 1
        while entry > 0 and self._holding(trace.row(entry - 1, 0))[0]:
            entry -= 1
        return trace.time_s(entry, time_s)

    def evaluate(
        self, time_s: float, states: VehicleStates, collisions: tuple[CollisionEvent, ...], trace: TickTrace | None = None
    ) -> TaskStep:
        row = states.rows[0]
        holding, error, yaw_error = self._holding(row)
        step_s = time_s - self._last_time_s
        if not holding:
            self._entry_s = None
        elif self._entry_s is None:
            self._entry_s = self._entry_time(time_s, step_s, trace)
        self._last_time_s = time_s
        climbed = row[2] / self._goal[2]
        progress = 0.0 if climbed < 0.0 else (1.0 if climbed > 1.0 else climbed)  # clipped without min/max calls
        done_s = None if self._entry_s is None else self._entry_s + HOLD_TIME_S - HOLD_SLACK_S
        success = done_s is not None and time_s >= done_s
        reward = tracking_reward(error, yaw_error)
        if not success:
            return TaskStep(reward, False, progress, error)
        # The episode ends here: pay what the remaining steps could earn at best (1 each), so that
        # succeeding never returns less than hovering near the target until the time limit.
        reward += max(self.time_limit_s - time_s, 0.0) / step_s
        tick = None if trace is None else first_tick(trace, lambda k: trace.time_s(k, time_s) >= done_s)
        return TaskStep(reward, True, progress, error, tick)


class HoverEnv(SingleUAVEnv, task=HoverTask):
    """## Description
    The thesis take-off test (thesis ch. 4, manoeuvre (4.3)): from rest on the ground, climb to
    2.2 m while yawing to 1 rad, then hold, flown through the C flight controller.

    ## Frames and units
    World ENU, body FLU, SI units; quaternions [x, y, z, w].

    ## Action space
    ``Box(-1, 1, (k,), float32)``; k and, per component, its meaning, unit, frame and scaling: the
    action table of ``envs/single/README.md`` (section "Action table"), shared by every single-UAV card.
    Default ``velocity``: (v_x, v_y, v_z, yaw rate).

    ## Observation space
    ``Box((32,), float32)``, indices, units and frames in the observation table of ``envs/single/README.md`` (section "Observation table"), shared by every
    single-UAV card.
    The target is (0, 0, ``height``) with velocity 0.

    ## Reward
    exp(-||p - p*||) + 0.2 exp(-|psi - psi*|) - 0.2 per step (at most 1); on success, plus the number
    of steps left before the time limit (the most they could earn), so that ending the episode by
    succeeding always pays at least as much as hovering on without meeting the hold condition.

    ## Start, termination, truncation
    Starts at rest on the ground at the origin, yaw 0, armed. Terminates on success (within 0.1 m
    and 0.1 rad, slower than 0.2 m/s, for 1 s from the controller tick the vehicle entered the
    tolerance; checked at each step's end), crash, collision, leaving the arena or an empty battery;
    truncates at 10 s.

    ## Energy
    ``info`` carries power_w (last controller tick), mean_power_w (over the step), energy_wh, soc,
    voltage_v, current_a every step; on success ``completion`` holds the time and energy at entry + 1 s.

    ## Arguments
    ``height`` (m, default 2.2, in [0.1, 100]), ``yaw`` (rad, default 1.0, in [-pi, pi]), and the keyword
    arguments of :class:`~formation_gym.envs.single.env.SingleUAVEnv`; a value outside its range, NaN or a
    non-number raises :class:`~formation_gym.errors.ConfigError`.

    ## Version history
    v0: initial release; the hold is timed from the controller tick of entry (it was from the start of
    the first holding agent step, which could declare success up to one step early).

    Example:
        >>> import gymnasium as gym
        >>> import numpy as np
        >>> import formation_gym
        >>> env = gym.make("formation_gym/Hover-v0")
        >>> observation, info = env.reset(seed=0)
        >>> observation.shape, round(info["soc"], 3), [round(float(x), 2) for x in observation[13:16]]
        ((32,), 1.0, [0.0, 0.0, 2.15])
        >>> for _ in range(3):  # velocity actions: hold still (zero velocity and yaw rate)
        ...     observation, reward, terminated, truncated, info = env.step(np.zeros(4, dtype=np.float32))
        >>> round(info["time_s"], 2), info["outcome"], info["completion"], info["energy_wh"] > 0
        (0.12, None, None, True)
        >>> env.close()
    """

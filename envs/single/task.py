"""What a single-UAV task adds to the one Task base: the target the agent sees and a scalar verdict.

A :class:`SingleTask` is a :class:`~formation_gym.envs.task.Task` of one
vehicle; :class:`~formation_gym.envs.single.env.SingleUAVEnv` flies it on the
env core and shows the agent :meth:`SingleTask.target`. Its
:meth:`~formation_gym.envs.task.Task.evaluate` returns a :class:`TaskStep`.

A native vector env (:mod:`formation_gym.envs.single.vector`) judges its M
alike tasks through their kind's :attr:`SingleTask.batch_class`, a
:class:`TaskBatch`: one pass over (M,) arrays for the envs to which nothing
happened, bit for bit what each task's own :meth:`~SingleTask.evaluate` and
:meth:`~SingleTask.target` give (the formulas below take floats or arrays
alike, and :func:`tracking_terms` computes the shared tracking terms of all M
envs in C with the libm functions the math module calls, whose bits NumPy's
vectorised ones need not share). An env the batch cannot decide is judged by
its own task.
"""

from __future__ import annotations

import abc
import dataclasses
import math
from collections.abc import Callable, Sequence
from typing import Any, ClassVar, NamedTuple, TypeVar

import numpy as np

from formation_gym.envs.native._env_step import tracking_terms as native_tracking_terms
from formation_gym.envs.task import Task
from formation_gym.envs.tick_trace import TickTrace
from formation_gym.envs.vector_core import OwnTaskJudging
from formation_gym.envs.world import CollisionEvent, VehicleStates

#: A float, or an array of floats (the formulas of this module take either).
Real = TypeVar("Real", float, np.ndarray)


@dataclasses.dataclass(frozen=True)
class Target:
    """Where the vehicle should be now: position m and velocity m/s (world ENU), yaw rad."""

    position: np.ndarray
    velocity: np.ndarray
    yaw: float


class TaskStep(NamedTuple):
    """The task's verdict on one agent step (a tuple: one is made every step).

    Attributes:
        reward: The step's reward.
        success: The task is complete (terminates the episode).
        progress: Fraction of the task done, in [0, 1].
        tracking_error_m: Distance from the target, m.
        completion_tick: On success, the tick of the step's trace (0 .. ticks - 1) at which the completion
            condition first held; None: the step's last tick (also when no trace was given).
    """

    reward: float
    success: bool
    progress: float
    tracking_error_m: float
    completion_tick: int | None = None


def tracking_reward(error_m: float, yaw_error_rad: float) -> float:
    """exp(-||e_p||) + 0.2 exp(-|e_psi|) - 0.2: 1 on target, about -0.2 far away (per agent step)."""
    return math.exp(-error_m) + 0.2 * math.exp(-abs(yaw_error_rad)) - 0.2


def heading_arguments(x: float, y: float, z: float, w: float) -> tuple[float, float]:
    """The (y, x) arguments of the atan2 that is :func:`heading`, from the components of a body-to-world quaternion."""
    return 2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)


def heading(quaternion: Sequence[float]) -> float:
    """Heading of the body x axis projected on the world xy plane, rad, from a body-to-world quaternion
    [x, y, z, w] given as Python floats (a row of ``VehicleStates.rows``)."""
    return math.atan2(*heading_arguments(*quaternion))


def wrap_angle(angle: Real) -> Real:
    """Angle wrapped to (-pi, pi], rad (NumPy's ``%`` on arrays is Python's on floats, bit for bit)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


def norm(vector: Sequence[Real], sqrt: Callable[[Real], Real] = math.sqrt) -> Real:
    """Euclidean norm of a 3-vector: sqrt(x^2 + y^2 + z^2) summed in that order, on every CPU. (It gives the
    bits ``np.linalg.norm`` gives on an AVX2 CPU; that one calls the BLAS dot product, whose kernel, and so
    its last bit, is chosen for the CPU at run time.) Of three (K,) component arrays with ``sqrt=np.sqrt``
    (correctly rounded, as math.sqrt)."""
    x, y, z = vector[0], vector[1], vector[2]
    return sqrt(x * x + y * y + z * z)


def distance(a: Sequence[Real], b: Sequence[Real], sqrt: Callable[[Real], Real] = math.sqrt) -> Real:
    """Euclidean distance between two 3-vectors, m, as :func:`norm` of a - b."""
    return norm((a[0] - b[0], a[1] - b[1], a[2] - b[2]), sqrt)


def distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(K,) :func:`distance` between the rows of two (K, 3) arrays (or one (3,) row and K rows), m."""
    return distance(a.T, b.T, np.sqrt)


class TrackingTerms(NamedTuple):
    """The terms of M envs' tracking verdicts (:func:`tracking_terms`), (M,) arrays over the envs.

    Attributes:
        error_m: :func:`distance` of the env's vehicle from its target, m.
        yaw_error_rad: :func:`wrap_angle` of its target yaw less its :func:`heading`, rad.
        reward: :func:`tracking_reward` of the two.
    """

    error_m: np.ndarray
    yaw_error_rad: np.ndarray
    reward: np.ndarray


def tracking_terms(packed: np.ndarray, quiet: np.ndarray, positions: np.ndarray, yaws: np.ndarray) -> TrackingTerms:
    """The tracking terms of the envs of ``quiet`` ((M,) bool), 0 for the others, in one C call (``envs/native``):
    bit for bit what :func:`distance`, :func:`heading`, :func:`wrap_angle` and :func:`tracking_reward` give each env.

    Args:
        packed: (M, 24) each env's vehicle state row (as ``VehicleStates.packed``, C-contiguous float64).
        quiet: (M,) bool, the envs to judge.
        positions: (M, 3), or (3,) for every env, target positions, m (world ENU; float64).
        yaws: (M,), or (1,) for every env, target yaws, rad (float64).
    """
    count = len(packed)
    terms = TrackingTerms(np.empty(count), np.empty(count), np.empty(count))
    native_tracking_terms(packed, quiet, positions, yaws, *terms)
    return terms


@dataclasses.dataclass
class StepBatch:
    """The verdicts of M envs' tasks on one agent step: the fields of :class:`TaskStep` as (M,) arrays over the
    envs, and which envs they decide. An env not decided reads False and the terms the batch found for it (0 for
    an env it was not asked to judge) until :meth:`put` records its own task's verdict.

    Attributes:
        reward: Each env's reward.
        success: Its task is complete.
        progress: Fraction of its task done, in [0, 1].
        tracking_error_m: Its distance from its target, m.
        decided: (M,) bool: the envs the batch judged; the others are judged one by one.
    """

    reward: np.ndarray
    success: np.ndarray
    progress: np.ndarray
    tracking_error_m: np.ndarray
    decided: np.ndarray

    @classmethod
    def undecided(cls, count: int) -> StepBatch:
        """No env decided yet."""
        flags = np.zeros(count, dtype=bool)
        return cls(np.zeros(count), flags, np.zeros(count), np.zeros(count), flags.copy())

    @classmethod
    def incomplete(
        cls, reward: np.ndarray, progress: np.ndarray, tracking_error_m: np.ndarray, decided: np.ndarray
    ) -> StepBatch:
        """The verdicts of a step that none of the ``decided`` ((M,) bool) envs completed, from (M,) arrays."""
        return cls(reward, np.zeros(len(decided), dtype=bool), progress, tracking_error_m, decided)

    def decide(self, envs: np.ndarray, reward: np.ndarray, progress: np.ndarray, tracking_error_m: np.ndarray) -> None:
        """Record the verdicts of the (K,) ``envs`` (indices) on a step none of them completed."""
        self.reward[envs] = reward
        self.progress[envs] = progress
        self.tracking_error_m[envs] = tracking_error_m
        self.decided[envs] = True

    def put(self, env: int, verdict: TaskStep) -> None:
        """Record env ``env``'s verdict, judged by its own task."""
        self.reward[env] = verdict.reward
        self.success[env] = verdict.success
        self.progress[env] = verdict.progress
        self.tracking_error_m[env] = verdict.tracking_error_m


class TaskBatch(OwnTaskJudging):
    """M alike tasks of one kind (the same class and arguments; a vector env's), judged and targeted at once.

    This base decides no env (each is judged by its own :meth:`SingleTask.evaluate`) and asks each task for its
    target. A task kind with a batched verdict subclasses it (its :attr:`SingleTask.batch_class`): its
    :meth:`evaluate` decides the envs it can, giving each exactly what the task's own evaluate would, and leaves
    the others (a step that may reach a point or complete the task) to :meth:`judge`. A batch may keep the state
    that its decided steps leave in their tasks in arrays of its own, and hand it to a task only when the task
    judges itself (:meth:`judge`); after a reset it takes the tasks' state again (:meth:`restarted`).

    Args:
        tasks: The M tasks, env by env.
    """

    def evaluate(self, time_s: np.ndarray, packed: np.ndarray, quiet: np.ndarray, grounded: np.ndarray) -> StepBatch:
        """The verdicts of envs of ``quiet`` ((M,) bool: stepped, no vehicle outcome, no contact event but gentle
        ground contacts, marked in ``grounded``, (M,) bool) after an agent step, at ``time_s`` ((M,) s since each
        env's reset), from ``packed`` ((M, 24) each env's vehicle state row at the step's end, as
        ``VehicleStates.packed``); see :meth:`~formation_gym.envs.vector_core.VerdictBatch.evaluate`."""
        return StepBatch.undecided(len(self.tasks))

    def targets(self, time_s: np.ndarray, states: VehicleStates) -> tuple[np.ndarray, np.ndarray]:
        """(M, 3) target positions, m, and velocities, m/s (world ENU): each task's :meth:`SingleTask.target` at its
        env's ``time_s`` given ``states`` (the M envs' vehicles, one row each)."""
        targets = [
            task.target(time, VehicleStates.adopt(states.time, states.packed[env : env + 1]))
            for env, (task, time) in enumerate(zip(self.tasks, time_s.tolist()))
        ]
        return np.array([target.position for target in targets]), np.array([target.velocity for target in targets])


class SingleTask(Task):
    """One mission for one vehicle (N = 1); the time limit defaults to 20 s.

    Attributes:
        batch_class: How a vector env judges M of these at once (:class:`TaskBatch`). A subclass that
            overrides :meth:`evaluate` or :meth:`target` falls back to the base (each env judged on its own)
            unless it names its own.
    """

    batch_class: ClassVar[type[TaskBatch]] = TaskBatch

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if "batch_class" not in cls.__dict__ and ("evaluate" in cls.__dict__ or "target" in cls.__dict__):
            cls.batch_class = TaskBatch

    @abc.abstractmethod
    def target(self, time_s: float, states: VehicleStates) -> Target:
        """The target at ``time_s`` (seconds since reset) given the current true state."""

    @abc.abstractmethod
    def evaluate(
        self, time_s: float, states: VehicleStates, collisions: tuple[CollisionEvent, ...], trace: TickTrace | None = None
    ) -> TaskStep:
        """Reward, success, progress and tracking error after an agent step (see :meth:`Task.evaluate`)."""

"""Fly one run: make the env, load the policy, record the episode, score it, return a result row.

A :class:`Job` is everything a worker process needs (plain data, so it
pickles for process pools and Ray); :func:`run_job` is the only entry point
the backends call. Gymnasium envs and PettingZoo ParallelEnvs are driven by
one loop through a small adapter each.
"""

from __future__ import annotations

import dataclasses
import importlib
import platform
import shlex
import time
from importlib import metadata
from typing import Any

import numpy as np
from formation_gym.leaderboards.metrics import SCORER_VERSION, Episode, score
from formation_gym.leaderboards.results import ResultRow, row_id
from formation_gym.leaderboards.suite import SeedSet, TaskKind, TaskRef, sha256_json

from formation_gym.errors import ConfigError

#: Distributions whose versions every row records.
RECORDED_PACKAGES = ("formation_gym", "numpy", "scipy", "pybullet", "gymnasium", "pettingzoo", "cvxpy", "ompl")


@dataclasses.dataclass(frozen=True)
class Job:
    """One run to fly.

    Attributes:
        suite: Suite name (or path, as given on the command line; used in the recipe command).
        suite_hash: The suite's content hash.
        case: Case name.
        task: The task.
        env_kwargs: Env keyword arguments (vehicle included).
        policy: Policy spec for ``load_policy``.
        seed: ``reset`` seed.
        seed_set: Which seed set the seed belongs to.
    """

    suite: str
    suite_hash: str
    case: str
    task: TaskRef
    env_kwargs: dict[str, Any]
    policy: str
    seed: int
    seed_set: SeedSet

    @classmethod
    def from_row(cls, row: ResultRow) -> Job:
        """The job that produced ``row`` (for ``reproduce``)."""
        return cls(row.suite, row.suite_hash, row.case, row.task, row.env_kwargs, row.policy, row.seed, row.seed_set)

    @property
    def row_id(self) -> str:
        """The id of the row this job gives (see :attr:`ResultRow.row_id`)."""
        return row_id(self.suite_hash, self.case, self.policy, self.seed)

    @property
    def command(self) -> str:
        """The command that flies this job alone."""
        return shlex.join(["formation-gym", "evaluate", self.policy, "--suite", self.suite, "--case", self.case,
                           "--seeds", self.seed_set.value, "--seed", str(self.seed)])


def make_env(task: TaskRef, env_kwargs: dict[str, Any]) -> Any:
    """The env of ``task``: a Gymnasium env (``gym.make``) or a formation ParallelEnv."""
    if task.kind is TaskKind.GYM:
        import gymnasium as gym

        import formation_gym  # noqa: F401  (registers the ids)

        return gym.make(task.name, disable_env_checker=True, **env_kwargs)
    try:
        module = importlib.import_module(f"formation_gym.envs.formation.{task.name}")
    except ModuleNotFoundError:
        raise ConfigError("task.formation", task.name, "no such module in formation_gym.envs.formation") from None
    return module.parallel_env(**env_kwargs)


def describe_env(task: TaskRef, env: Any) -> dict[str, Any]:
    """What was flown, as the env describes it: task (mission hash included), energy model, controller ABI."""
    from formation_gym.firmware.abi import ABI_VERSION

    core = env.unwrapped if task.kind is TaskKind.GYM else env
    described = core.task.describe() if task.kind is TaskKind.GYM else {"module": task.name, "task": type(core.task).__name__}
    return {"task": described, "energy": core.stack.meter.describe(), "controller_abi": ABI_VERSION}


def package_versions() -> dict[str, str]:
    """Versions of :data:`RECORDED_PACKAGES` and of Python."""
    versions = {"python": platform.python_version(), "machine": platform.machine()}
    for name in RECORDED_PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


class _Recorder:
    """Collects the per-step rows of an :class:`Episode` from per-vehicle info dicts and the actions sent."""

    def __init__(self, core: Any) -> None:
        from formation_gym.envs.single.actions import ActionType

        self.stack = core.stack
        self.codec = core.codec
        self.commands = self.codec.action_type in (ActionType.POSITION, ActionType.TRAJECTORY)
        self.rows: list[tuple] = []
        self.errors: list[np.ndarray] = []
        self.collisions: list[dict[str, Any]] = []

    def add(self, infos: list[dict[str, Any]]) -> None:
        """One row: the state after ``reset`` or after a step, with that step's info dicts."""
        step = len(self.rows)
        first = infos[0]
        self.rows.append((
            first["time_s"], self.stack.states.position.copy(), [info["power_w"] for info in infos],
            [info["energy_wh"] for info in infos], first.get("min_separation_m"),
            [info.get("formation_error_m") for info in infos],
        ))
        if step and not self.commands:
            self.errors.append(np.array([info["tracking_error_m"] for info in infos]))
        self.collisions.extend({**event, "step": step} for info in infos for event in info["collisions"])

    def sent(self, action: np.ndarray) -> None:
        """The (N, k) action about to be sent: its commanded position against the current one."""
        if self.commands:
            commanded = self.codec.arena.centre + np.asarray(action, dtype=float)[:, 0:3] * self.codec.arena.half_extent
            self.errors.append(np.linalg.norm(self.stack.states.position - commanded, axis=1))

    def episode(self, outcome: str, energy_model: str, planning_time_s: float, compute_time_s: float) -> Episode:
        time_s, position, power, energy, separation, formation = (list(column) for column in zip(*self.rows))
        return Episode(
            time_s=np.array(time_s), position=np.array(position), power_w=np.array(power), energy_wh=np.array(energy),
            tracking_error_m=np.array(self.errors), tracking_reference="command" if self.commands else "task_target",
            collisions=tuple(self.collisions), outcome=outcome, energy_model=energy_model,
            planning_time_s=planning_time_s, compute_time_s=compute_time_s,
            min_separation_m=None if separation[0] is None else np.array(separation, dtype=float),
            formation_error_m=None if formation[0][0] is None else np.array(formation, dtype=float),
        )


def fly(task: TaskRef, env: Any, policy: Any, seed: int) -> Episode:
    """Fly ``policy`` on ``env`` from ``reset(seed=seed)`` to the end of the episode and record it."""
    parallel = task.kind is TaskKind.FORMATION
    core = env if parallel else env.unwrapped
    recorder = _Recorder(core)
    observation, info = env.reset(seed=seed)
    agents = list(env.possible_agents) if parallel else []
    recorder.add([info[agent] for agent in agents] if parallel else [info])
    started = time.perf_counter()
    policy.reset(env, observation, info)
    compute = time.perf_counter() - started
    while True:
        started = time.perf_counter()
        action = policy.act(observation, info)
        compute += time.perf_counter() - started
        if parallel:
            recorder.sent(np.stack([np.asarray(action[agent]) for agent in env.agents]))
            observation, _, _, _, info = env.step(action)
            done = not env.agents
        else:
            recorder.sent(np.atleast_2d(action))
            observation, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        recorder.add([info[agent] for agent in agents] if parallel else [info])
        if done:
            break
    outcome = info[agents[0]]["episode_outcome"] if parallel else info["outcome"]
    energy_model = core.stack.meter.describe()["model"]["id"]
    return recorder.episode(str(outcome), energy_model, float(policy.planning_time_s), compute)


def run_job(job: Job) -> ResultRow:
    """Fly one job and return its result row (the entry point of every backend)."""
    from formation_gym.baselines.registry import load_policy
    from formation_gym.firmware.abi import ABI_VERSION

    spec, policy = load_policy(job.policy)
    wanted = job.env_kwargs.get("action_type")
    if wanted is not None and spec.action_type != wanted:
        raise ConfigError("env_kwargs.action_type", wanted, f"policy {job.policy} needs action_type={spec.action_type!r}")
    # A suite that leaves the action type open flies each policy with its own (planners: trajectory).
    env_kwargs = {**job.env_kwargs, "action_type": spec.action_type}
    env = make_env(job.task, env_kwargs)
    try:
        description = describe_env(job.task, env)
        metrics = score(fly(job.task, env, policy, job.seed))
    finally:
        env.close()
    return ResultRow(
        row_id=job.row_id, scorer_version=SCORER_VERSION,
        suite=job.suite, suite_hash=job.suite_hash, case=job.case, task=job.task, env_kwargs=env_kwargs,
        task_hash=sha256_json(description), controller_abi=ABI_VERSION, energy_model=description["energy"]["model"],
        policy=job.policy, baseline=spec.name, seed=job.seed, seed_set=job.seed_set, metrics=metrics,
        versions=package_versions(), command=job.command,
    )

"""Fly one run: make the env, load the policy, record the episode, score it, return a result row.

A :class:`Job` is everything a worker process needs (plain data, so it
pickles for process pools and Ray); :func:`run_job` is the only entry point
the backends call. Gymnasium envs and PettingZoo ParallelEnvs are driven by
one loop through a small adapter each.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import platform
import shlex
import time
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
from formation_gym.leaderboards.metrics import SCORER_VERSION, Episode, score
from formation_gym.leaderboards.results import Entry, ResultRow, row_id
from formation_gym.leaderboards.suite import SeedSet, TaskKind, TaskRef, sha256_json

from formation_gym.errors import ConfigError
from formation_gym.registration import FORMATION_ENVS, SINGLE_UAV_TASKS, make_parallel

#: Distributions whose versions every row records.
RECORDED_PACKAGES = ("formation_gym", "numpy", "scipy", "pybullet", "gymnasium", "pettingzoo", "cvxpy", "ompl")


@dataclasses.dataclass(frozen=True)
class Job:
    """One run to fly.

    Attributes:
        suite: Suite name (recorded in the row).
        suite_hash: The suite's content hash.
        case: Case name.
        task: The task.
        env_kwargs: Env keyword arguments (vehicle included).
        policy: Policy spec as the row records it (:func:`recorded_spec`).
        source: Policy spec as ``load_policy`` gets it: ``policy``, but an SB3 checkpoint by its real path.
        seed: ``reset`` seed.
        seed_set: Which seed set the seed belongs to.
        entry: Submission metadata for the row (its checkpoint digest is filled when the job flies).
        suite_source: How the recipe command names the suite when not by ``suite`` (a suite file's path, as
            :func:`recorded_path` records it); ``None`` for a shipped suite.
        trust_pickle: Load an SB3 checkpoint with stable-baselines3's own (un-pickling) load (``--trust-pickle``).
    """

    suite: str
    suite_hash: str
    case: str
    task: TaskRef
    env_kwargs: dict[str, Any]
    policy: str
    source: str
    seed: int
    seed_set: SeedSet
    entry: Entry | None = None
    suite_source: str | None = None
    trust_pickle: bool = False

    @classmethod
    def from_row(cls, row: ResultRow) -> Job:
        """The job that produced ``row`` (for ``reproduce``); a checkpoint path is read relative to the working directory."""
        entry = None if row.entry is None else dataclasses.replace(row.entry, checkpoint_sha256=None)
        return cls(row.suite, row.suite_hash, row.case, row.task, row.env_kwargs, row.policy, row.policy, row.seed,
                   row.seed_set, entry)

    @property
    def row_id(self) -> str:
        """The id of the row this job gives (see :attr:`ResultRow.row_id`)."""
        return row_id(self.suite_hash, self.case, self.policy, self.seed)

    @property
    def command(self) -> str:
        """The command that flies this job alone."""
        return shlex.join(["formation-gym", "evaluate", self.policy, "--suite", self.suite_source or self.suite,
                           "--case", self.case, "--seeds", self.seed_set.value, "--seed", str(self.seed)]
                          + (["--trust-pickle"] if self.trust_pickle else []))


def _sb3_parts(spec: str) -> tuple[str, str, str] | None:
    """(algorithm, checkpoint path, options) of ``sb3:<ALGO>:<path.zip>[?options]``; ``None`` for any other spec."""
    from formation_gym.baselines.registry import SB3_PREFIX

    body, _, query = spec.partition("?")
    if not body.startswith(SB3_PREFIX):
        return None
    algo, _, path = body[len(SB3_PREFIX):].partition(":")
    return (algo, path, query) if path else None


def checkpoint_path(spec: str) -> Path | None:
    """The checkpoint file an SB3 spec loads; ``None`` for any other spec."""
    parts = _sb3_parts(spec)
    return None if parts is None else Path(parts[1])


def recorded_spec(spec: str, cwd: Path) -> tuple[str, str]:
    """(the spec a row records, the spec the job loads) of a policy spec as a submitter gave it.

    An SB3 checkpoint is recorded by its path relative to ``cwd`` when it lies inside, else by its
    file name only, so that no row carries a submitter's absolute path; the job loads the resolved
    path. Any other spec is both.
    """
    from formation_gym.baselines.registry import SB3_PREFIX

    parts = _sb3_parts(spec)
    if parts is None:
        return spec, spec
    algo, path, query = parts
    options = f"?{query}" if query else ""
    real = (cwd / path).resolve()
    return f"{SB3_PREFIX}{algo}:{recorded_path(real, cwd)}{options}", f"{SB3_PREFIX}{algo}:{real}{options}"


def recorded_path(path: Path, cwd: Path) -> str:
    """A submitter's file as a row records it: relative to ``cwd`` when inside it, else its file name only."""
    real = (cwd / path).resolve()
    try:
        return real.relative_to(cwd.resolve()).as_posix()
    except ValueError:
        return real.name


def file_sha256(path: Path) -> str:
    """SHA-256 (hex) of a file's bytes."""
    digest = hashlib.sha256()
    with path.open("rb") as handle:
        for block in iter(lambda: handle.read(2**20), b""):
            digest.update(block)
    return digest.hexdigest()


def gym_tasks() -> frozenset[str]:
    """The project's Gymnasium ids (:data:`~formation_gym.registration.SINGLE_UAV_TASKS`)."""
    return frozenset(SINGLE_UAV_TASKS)


def formation_tasks() -> frozenset[str]:
    """The project's formation envs: their ids and their modules' names (:data:`~formation_gym.registration.FORMATION_ENVS`)."""
    return frozenset(FORMATION_ENVS) | frozenset(FORMATION_ENVS.values())


def check_task(task: TaskRef) -> None:
    """Refuse a task that is not one of the project's (a row or suite naming ``"some_module:Env-v0"`` must import nothing).

    Raises:
        ConfigError: The task is not a registered formation_gym id or formation module.
    """
    known = gym_tasks() if task.kind is TaskKind.GYM else formation_tasks()
    if task.name not in known:
        raise ConfigError(f"task.{task.kind.value}", task.name, f"not one of the project's tasks; known: {sorted(known)}")


def make_env(task: TaskRef, env_kwargs: dict[str, Any]) -> Any:
    """The env of ``task`` (checked by :func:`check_task`), made through the registries: a Gymnasium env or a
    formation ParallelEnv."""
    check_task(task)
    if task.kind is TaskKind.GYM:
        import gymnasium as gym

        import formation_gym  # noqa: F401  (registers the ids)

        return gym.make(gym.registry[task.name], disable_env_checker=True, **env_kwargs)
    return make_parallel(task.name, **env_kwargs)


def describe_env(task: TaskRef, env: Any) -> dict[str, Any]:
    """What was flown, as the env describes it (:meth:`~formation_gym.envs.single.env.SingleUAVEnv.describe`):
    task (mission hash included), energy model, controller ABI."""
    core = env.unwrapped if task.kind is TaskKind.GYM else env
    described = core.describe()
    if task.kind is TaskKind.FORMATION:
        described["task"] = {"module": task.name, "task": described["task"]["task"]}
    return described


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
    """Collects the per-step rows of an :class:`Episode` from per-vehicle info dicts and the actions sent, and
    the completion (time and per-vehicle energy at the completion tick) from the final step's info."""

    def __init__(self, core: Any) -> None:
        from formation_gym.envs.actions import ActionType

        self.stack = core.stack
        self.codec = core.codec
        self.commands = self.codec.action_type in (ActionType.POSITION, ActionType.TRAJECTORY)
        self.rows: list[tuple] = []
        self.errors: list[list[float]] = []
        self.collisions: list[dict[str, Any]] = []
        self.completion: tuple[float, list[float]] | None = None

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
            self.errors.append([info["tracking_error_m"] for info in infos])
        self.collisions.extend({**event, "step": step} for info in infos for event in info["collisions"])
        if first.get("completion") is not None:
            self.completion = (first["completion"]["time_s"], [info["completion"]["energy_wh"] for info in infos])

    def sent(self, action: np.ndarray) -> None:
        """The (N, k) action about to be sent: its commanded position against the current one (each distance
        summed x, y, z in that order, on every CPU)."""
        if self.commands:
            commanded = self.codec.arena.centre + np.asarray(action, dtype=float)[:, 0:3] * self.codec.arena.half_extent
            gaps = (self.stack.states.position - commanded).tolist()
            self.errors.append([math.sqrt(dx * dx + dy * dy + dz * dz) for dx, dy, dz in gaps])

    def episode(self, outcome: str, energy_model: str, planning_time_s: float, compute_time_s: float) -> Episode:
        time_s, position, power, energy, separation, formation = (list(column) for column in zip(*self.rows))
        return Episode(
            time_s=np.array(time_s), position=np.array(position), power_w=np.array(power), energy_wh=np.array(energy),
            tracking_error_m=np.array(self.errors), tracking_reference="command" if self.commands else "task_target",
            collisions=tuple(self.collisions), outcome=outcome, energy_model=energy_model,
            planning_time_s=planning_time_s, compute_time_s=compute_time_s,
            min_separation_m=None if separation[0] is None else np.array(separation, dtype=float),
            formation_error_m=None if formation[0][0] is None else np.array(formation, dtype=float),
            completion_time_s=None if self.completion is None else self.completion[0],
            completion_energy_wh=None if self.completion is None else np.array(self.completion[1]),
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
    energy_model = core.describe()["energy"]["model"]["id"]
    return recorder.episode(str(outcome), energy_model, float(policy.planning_time_s), compute)


def run_job(job: Job) -> ResultRow:
    """Fly one job and return its result row (the entry point of every backend)."""
    from formation_gym.baselines.registry import load_policy
    from formation_gym.firmware.abi import ABI_VERSION

    spec, policy = load_policy(job.source, trust_pickle=job.trust_pickle)
    checkpoint = checkpoint_path(job.source)
    entry = job.entry if checkpoint is None else dataclasses.replace(
        job.entry or Entry(job.policy), checkpoint_sha256=file_sha256(checkpoint))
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
        versions=package_versions(), command=job.command, entry=entry,
    )

"""``formation-gym evaluate``: fly policies on a suite's cases and seeds, in parallel, into a result file.

Backends: ``process`` (a local ``concurrent.futures`` process pool, ``--workers``
processes; 1 runs in this process) and ``ray`` (a Ray cluster, through Ray's
public API: ``ray.init`` joins the cluster named by ``RAY_ADDRESS`` or starts a
local one, one ``ray.remote`` task per run, ``ray.wait`` for progress).

Each row reaches the result file as soon as its job finishes (:mod:`.journal`),
and the file is rewritten in job order at the end, so the final file does not
depend on the backend or the worker count. A job that raises, or whose worker
process dies, becomes a :class:`JobFailure`: it is reported with its policy,
case, seed and error, the other jobs go on, and the exit code is 1.
``--resume`` flies only the jobs whose row id is not in the result file yet.
"""

from __future__ import annotations

import argparse
import ctypes
import dataclasses
import multiprocessing
import os
import signal
import sys
import textwrap
import traceback
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from formation_gym.leaderboards.arguments import ExecutionBackend
from formation_gym.leaderboards.journal import ResultJournal, WriteMode
from formation_gym.leaderboards.metrics import SCORER_VERSION
from formation_gym.leaderboards.results import Entry, ResultRow, Training
from formation_gym.leaderboards.runner import Job, check_task, recorded_path, recorded_spec, run_job
from formation_gym.leaderboards.suite import SeedSet, Suite, load_suite
from tqdm import tqdm

from formation_gym.errors import ConfigError, MissingDependencyError, SuiteFileError


@dataclasses.dataclass(frozen=True)
class JobFailure:
    """A job that raised, or whose worker died, instead of returning its row.

    Attributes:
        job: The job.
        error: ``"<exception type>: <message>"``.
        traceback: The whole traceback as text (a worker's own frames included).
    """

    job: Job
    error: str
    traceback: str

    @classmethod
    def of(cls, job: Job, error: BaseException) -> JobFailure:
        """The failure of ``job`` with ``error``."""
        return cls(job, f"{type(error).__name__}: {error}", "".join(traceback.format_exception(error)))

    @property
    def summary(self) -> str:
        """One line: which run failed, and why."""
        job = self.job
        return f"{job.policy} on case {job.case}, {job.seed_set.value} seed {job.seed} (row {job.row_id}): {self.error}"


#: What a job gives: its row, or how it failed.
Outcome = ResultRow | JobFailure


@dataclasses.dataclass(frozen=True)
class Evaluation:
    """The outcomes of a list of jobs, in job order."""

    outcomes: tuple[Outcome, ...]

    @property
    def rows(self) -> list[ResultRow]:
        return [outcome for outcome in self.outcomes if isinstance(outcome, ResultRow)]

    @property
    def failures(self) -> list[JobFailure]:
        return [outcome for outcome in self.outcomes if isinstance(outcome, JobFailure)]


def check_versions(suite: Suite) -> None:
    """Refuse a suite written for another controller ABI or scorer version."""
    from formation_gym.firmware.abi import ABI_VERSION

    if suite.controller_abi != ABI_VERSION:
        raise SuiteFileError("controller_abi", suite.controller_abi, f"this build's controller ABI is {ABI_VERSION}", suite.source)
    if suite.scorer_version != SCORER_VERSION:
        raise SuiteFileError("scorer_version", suite.scorer_version, f"this scorer is version {SCORER_VERSION}", suite.source)


def plan_jobs(suite: Suite, suite_label: str, policies: Sequence[str], *, seed_set: SeedSet,
              cases: Sequence[str] = (), seeds: Sequence[int] = (), entry: Entry | None = None,
              cwd: Path | None = None, trust_pickle: bool = False) -> list[Job]:
    """Every (policy, case, seed) job, in that nesting order; ``cases``/``seeds`` filter when given.

    A job named twice (a policy, case or seed repeated) is planned once: it has one row id. Each
    case's task must be one of the project's (:func:`~.runner.check_task`). An SB3 checkpoint's path
    is recorded relative to ``cwd`` (default: the working directory; :func:`~.runner.recorded_spec`).
    ``trust_pickle`` lets the jobs load checkpoints with stable-baselines3's own load (``--trust-pickle``).
    """
    chosen_cases = list(cases) or list(suite.cases)
    for case in chosen_cases:
        check_task(suite.case_task(case))  # raises on an unknown case or task
    pairs = [(which, seed) for which, seed in suite.seeds(seed_set) if not seeds or seed in seeds]
    if not pairs:
        raise ConfigError("seed", list(seeds), f"no {seed_set.value} seed of suite {suite.name} matches")
    here = cwd or Path.cwd()
    suite_source = None if Path(suite_label).suffix == "" else recorded_path(Path(suite_label), here)
    jobs: dict[str, Job] = {}
    for given in policies:
        policy, source = recorded_spec(given, here)
        for case in chosen_cases:
            for which, seed in pairs:
                job = Job(suite=suite.name, suite_hash=suite.content_hash, case=case, task=suite.case_task(case),
                          env_kwargs=suite.case_kwargs(case), policy=policy, source=source, seed=seed, seed_set=which,
                          entry=entry, suite_source=suite_source, trust_pickle=trust_pickle)
                jobs.setdefault(job.row_id, job)
    return list(jobs.values())


def entry_of(args: argparse.Namespace) -> Entry | None:
    """The submission metadata ``--entry-name``, ``--authors``, ``--env-steps`` and ``--train-wall-time`` give.

    Raises:
        ConfigError: Only one of the two training figures, a negative one, or authors without an entry name.
    """
    steps, wall = args.env_steps, args.train_wall_time
    if (steps is None) != (wall is None):
        raise ConfigError("--env-steps/--train-wall-time", [steps, wall], "give both training figures or neither")
    if steps is not None and (steps < 0 or not wall >= 0):
        raise ConfigError("--env-steps/--train-wall-time", [steps, wall], "must be non-negative")
    if args.entry_name is None:
        if args.authors or steps is not None:
            raise ConfigError("--entry-name", None, "name the entry that --authors or the training figures describe")
        return None
    if not args.entry_name.strip() or not all(author.strip() for author in args.authors):
        raise ConfigError("--entry-name/--authors", [args.entry_name, *args.authors], "names must not be blank")
    training = None if steps is None else Training(steps, float(wall))
    return Entry(args.entry_name, tuple(args.authors), training)


def attempt(job: Job) -> Outcome:
    """Fly ``job`` (in a worker): its row, or the exception it raised as a :class:`JobFailure`.

    The exception is caught where it is raised and travels as text, so one that cannot be pickled
    (or unpickled in this process) still reaches the report instead of breaking the pool.
    """
    try:
        return run_job(job)
    except Exception as error:  # noqa: BLE001 (any error of one job is that job's failure, reported by main)
        return JobFailure.of(job, error)


#: ``prctl`` option (``<linux/prctl.h>``): the signal the kernel sends this process when its parent exits.
_PR_SET_PDEATHSIG = 1


def die_with_parent(parent_pid: int) -> None:
    """Pool initializer: end this worker when the process ``parent_pid`` that started it ends, however it ends.

    On Linux the kernel sends the worker SIGKILL when its parent exits (``PR_SET_PDEATHSIG``), SIGKILL
    of the parent included; a parent that died before this ran is caught by the parent-pid check.
    Elsewhere it does nothing. The workers hold both ends of the pool's queues, so without it they
    would wait for a next job for ever, and they keep the multiprocessing resource tracker alive with
    them (it exits when the last of them ends and its pipe closes).
    """
    if not sys.platform.startswith("linux"):
        return
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) != 0:
        raise OSError(ctypes.get_errno(), "prctl(PR_SET_PDEATHSIG) failed")
    if os.getppid() != parent_pid:  # the parent ended before the death signal was armed
        os._exit(1)


def init_worker(parent_pid: int) -> None:
    """Pool initializer: :func:`die_with_parent`, and one torch thread per worker (``OMP_NUM_THREADS=1``, read when
    a job first imports torch to fly an RL policy; torch's default, a thread per core, contends with the other
    workers' physics). Ray sets the same for its ``num_cpus=1`` tasks."""
    die_with_parent(parent_pid)
    os.environ["OMP_NUM_THREADS"] = "1"


def _run_processes(jobs: list[Job], workers: int) -> Iterator[tuple[int, Outcome]]:
    if workers == 1:
        yield from enumerate(map(attempt, jobs))
        return
    # spawn: each worker starts clean (no pybullet client or solver state inherited from this process).
    # A worker that dies breaks the pool: every job not finished by then fails with BrokenProcessPool.
    # die_with_parent: the workers end when this process ends, even by SIGKILL (the kernel's death signal
    # follows the thread that spawned them: this one, which holds the pool until every job is done).
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                             initializer=init_worker, initargs=(os.getpid(),)) as pool:
        futures = {pool.submit(attempt, job): index for index, job in enumerate(jobs)}
        for future in as_completed(futures):
            index = futures[future]
            # Read, not re-raised: a broken pool gives every future the same exception object,
            # whose traceback would grow with each raise.
            died = future.exception()
            yield index, future.result() if died is None else JobFailure.of(jobs[index], died)


def _run_ray(jobs: list[Job], workers: int) -> Iterator[tuple[int, Outcome]]:
    try:
        import ray
    except ImportError:
        raise MissingDependencyError("ray", "ray") from None
    ray.init(ignore_reinit_error=True)
    remote = ray.remote(num_cpus=1)(attempt)
    references = [remote.remote(job) for job in jobs]
    index = {reference: position for position, reference in enumerate(references)}
    pending = list(references)
    while pending:
        finished, pending = ray.wait(pending, num_returns=1)
        for reference in finished:
            try:
                outcome = ray.get(reference)
            except Exception as died:  # noqa: BLE001 (the worker died: ray.exceptions.WorkerCrashedError and kin)
                outcome = JobFailure.of(jobs[index[reference]], died)
            yield index[reference], outcome


#: A backend flies jobs on so many workers and yields (job index, outcome) as each job finishes.
Backend = Callable[[list[Job], int], Iterator[tuple[int, Outcome]]]
BACKENDS: dict[ExecutionBackend, Backend] = {
    ExecutionBackend.PROCESS: _run_processes,
    ExecutionBackend.RAY: _run_ray,
}


def run_jobs(jobs: list[Job], *, workers: int = 1, backend: ExecutionBackend = ExecutionBackend.PROCESS,
             progress: bool = True, on_row: Callable[[ResultRow], None] | None = None) -> Evaluation:
    """Fly ``jobs`` on ``backend`` with a tqdm progress bar (failures counted on it).

    ``on_row`` gets each row as soon as its job finishes; the outcomes returned are in job order.
    """
    if workers < 1:
        raise ConfigError("workers", workers, "must be at least 1")
    outcomes: list[Outcome | None] = [None] * len(jobs)
    failed = 0
    with tqdm(total=len(jobs), desc="runs", unit="run", disable=not progress) as bar:
        for index, outcome in BACKENDS[backend](jobs, workers):
            outcomes[index] = outcome
            if isinstance(outcome, JobFailure):
                failed += 1
                bar.set_postfix(failed=failed)
            elif on_row is not None:
                on_row(outcome)
            bar.update(1)
    return Evaluation(tuple(outcome for outcome in outcomes if outcome is not None))


def write_mode(args: argparse.Namespace) -> WriteMode:
    """What ``--append`` / ``--resume`` ask for the rows already in ``--out``."""
    return WriteMode.RESUME if args.resume else WriteMode.APPEND if args.append else WriteMode.OVERWRITE


def report_failure(failure: JobFailure) -> None:
    """The failure, its traceback and the command that flies its job alone, on stderr."""
    print(f"FAILED {failure.summary}\n{textwrap.indent(failure.traceback, '    ')}"
          f"    fly it alone: {failure.job.command}", file=sys.stderr)


def main(args: argparse.Namespace) -> int:
    """Run the verb; prints one line per row flown, each failure, and the result file. Exit code 1 if a job failed."""
    suite = load_suite(args.suite)
    check_versions(suite)
    policies = list(args.policies) or list(suite.entries)
    jobs = plan_jobs(suite, args.suite, policies, seed_set=SeedSet(args.seeds), cases=args.case, seeds=args.seed,
                     entry=entry_of(args), trust_pickle=args.trust_pickle)
    out = args.out or Path(f"{suite.name}.jsonl")
    journal = ResultJournal(out, [job.row_id for job in jobs], write_mode(args))
    todo = [job for job in jobs if journal.missing(job.row_id)]
    if journal.resumed:
        print(f"resuming {out}: {journal.resumed} of {len(jobs)} jobs have their row already, {len(todo)} to fly")
    try:
        evaluation = run_jobs(todo, workers=args.workers, backend=ExecutionBackend(args.backend),
                              progress=not args.no_progress, on_row=journal.add)
    finally:
        journal.finish()
    for row in evaluation.rows:
        metrics = row.metrics
        print(f"{row.row_id} {row.policy} {row.case} seed {row.seed}: {metrics.outcome}, {metrics.energy_wh:.4f} Wh "
              f"({metrics.energy_model}), {metrics.mean_power_w:.2f} W mean, {metrics.collisions} collisions")
    for failure in evaluation.failures:
        report_failure(failure)
    print(f"wrote {len(journal.rows)} rows of {len(jobs)} jobs to {out} ({len(evaluation.rows)} flown now, "
          f"{journal.resumed} resumed, {len(journal.kept)} other rows kept)")
    if evaluation.failures:
        print(f"{len(evaluation.failures)} of {len(todo)} jobs failed (above) and have no row; the same command with "
              f"--resume (in place of --append) flies only the jobs without a row", file=sys.stderr)
        return 1
    return 0

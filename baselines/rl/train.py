"""``formation-gym train CONFIG``: train a stable-baselines3 agent from a YAML config, evaluate, checkpoint.

Single-UAV tasks: PPO or SAC on ``n_envs`` Monitor-wrapped copies of the env
(DummyVecEnv, or SubprocVecEnv with ``vec_env: subproc``), or on the id's native
vector env (``vec_env: native``: every copy in one flight stack, through
:class:`~formation_gym.baselines.rl.vector_adapter.SB3VectorEnv`). Formations:
parameter-shared PPO, each agent of one ParallelEnv a sub-env
(:class:`~formation_gym.baselines.rl.parallel_vec_env.ParallelVecEnv`).
Torch runs :data:`TORCH_THREADS` thread(s) in this process and in every worker.

Every ``eval.every_steps`` training steps the deterministic policy flies
``eval.episodes`` episodes (seeds 1000, 1001, ...) on a separate env; the
success rate (the env's own success: ``info["outcome"] == "success"``, the
team's ``episode_outcome`` for formations; with ``eval.stop_when_unreachable``
the evaluation ends once its failures rule out the threshold; with
``eval.precheck`` it runs only after the policy passes a cheap flight first,
logged to ``<out>/precheck.jsonl``), mean return and mean energy go to
``<out>/eval.jsonl`` and to stdout, and the model is saved as
``<out>/step_<n>.zip`` (and ``best.zip`` at the best success rate so far)
with its config sidecar. The run is *solved* at the first evaluation whose
success rate reaches ``eval.success_threshold``.

SB3's logger writes ``<out>/progress.csv`` and TensorBoard event files into
``<out>`` (``rollout/ep_rew_mean``, ``rollout/ep_len_mean``,
``rollout/success_rate`` of the training episodes, ``train/*`` losses,
``time/fps``); a tqdm bar on stderr counts the steps, its postfix the training
episodes' mean return and success rate and the last evaluation's success rate.
None of it draws random numbers: the same config and seed train the same policy.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import importlib.util
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.logger import configure as configure_sb3_logger
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.utils import safe_mean
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv, VecMonitor
from tqdm import tqdm

from formation_gym.baselines.rl.checkpoint import SB3Policy, save_checkpoint
from formation_gym.baselines.rl.config import TrainConfig, VecEnvKind, load_config
from formation_gym.baselines.rl.env_factory import make_env, make_vector_env
from formation_gym.baselines.rl.parallel_vec_env import ParallelVecEnv
from formation_gym.baselines.rl.policy_record import policy_class, sb3_policy_kwargs
from formation_gym.baselines.rl.vector_adapter import SB3VectorEnv
from formation_gym.errors import MissingDependencyError

#: Torch threads, in the train process and in each SubprocVecEnv worker: the MLPs are small, and torch's default
#: (a thread per core) only contends with the physics (baselines/README.md measures the cost).
TORCH_THREADS = 1

#: SB3 logger outputs, written into the run folder.
LOG_FORMATS = ("csv", "tensorboard")

#: Seed of the first evaluation episode (training episodes use the config's seed and up).
EVAL_SEED = 1000


def algorithm_kwargs(config: TrainConfig) -> dict[str, Any]:
    """The SB3 algorithm's keyword arguments: the hyperparameters, ``policy_kwargs`` activations named (``"tanh"``).

    Raises:
        UnsafeCheckpointError: A ``policy`` or ``policy_kwargs`` whose checkpoints the safe loader could not
            rebuild (a :class:`~formation_gym.errors.ConfigError`, raised before any training).
    """
    policy_class(config.algo, config.policy, str(config.source))
    kwargs = dict(config.hyperparameters)
    if "policy_kwargs" in kwargs:
        kwargs["policy_kwargs"] = sb3_policy_kwargs(kwargs["policy_kwargs"], "hyperparameters.policy_kwargs", str(config.source))
    return kwargs


@dataclasses.dataclass(frozen=True)
class MonitoredEnv:
    """A VecEnv's env factory (picklable, for SubprocVecEnv's workers): one Monitor-wrapped env of ``config``.

    It first sets torch to :data:`TORCH_THREADS` threads in the process it runs in: a SubprocVecEnv worker
    imports torch with SB3, and torch otherwise takes a thread per core.
    """

    config: TrainConfig

    def __call__(self) -> Monitor:
        torch.set_num_threads(TORCH_THREADS)
        return Monitor(make_env(self.config))


def make_vec_env(config: TrainConfig) -> VecEnv:
    """The training VecEnv (module docstring)."""
    if config.is_formation:
        return ParallelVecEnv(make_env(config), seed=config.seed)
    if config.vec_env is VecEnvKind.NATIVE:
        vec: VecEnv = VecMonitor(SB3VectorEnv(make_vector_env(config)))
    else:
        factories = [MonitoredEnv(config)] * config.n_envs
        vec = SubprocVecEnv(factories) if config.vec_env is VecEnvKind.SUBPROC else DummyVecEnv(factories)
    vec.seed(config.seed)
    return vec


@dataclasses.dataclass(frozen=True)
class Evaluation:
    """One evaluation at ``steps`` training steps: the success rate over ``eval.episodes`` (episodes not flown,
    after ``eval.stop_when_unreachable`` ended it, count as failures), and over the ``episodes`` flown the mean
    return (team mean for formations), energy (Wh) and episode time (s); ``wall_s``: how long it took."""

    steps: int
    episodes: int
    success_rate: float
    mean_return: float
    mean_energy_wh: float
    mean_time_s: float
    wall_s: float


def fly(policy: SB3Policy, env: Any, seed: int) -> tuple[bool, float, float, float]:
    """One deterministic episode: (success, return, energy Wh, time s); formations sum energy over agents."""
    observation, info = env.reset(seed=seed)
    policy.reset(env, observation, info)
    total = 0.0
    if isinstance(observation, dict):
        while env.agents:
            observation, rewards, _, _, info = env.step(policy.act(observation, info))
            total += float(np.mean(list(rewards.values())))
        last = next(iter(info.values()))
        return last["episode_outcome"] == "success", total, sum(item["energy_wh"] for item in info.values()), last["time_s"]
    while True:
        observation, reward, terminated, truncated, info = env.step(policy.act(observation, info))
        total += float(reward)
        if terminated or truncated:
            return info["outcome"] == "success", total, info["energy_wh"], info["time_s"]


def out_of_reach(failures: int, episodes: int, threshold: float) -> bool:
    """Whether ``failures`` failed episodes of ``episodes`` rule out a success rate of ``threshold`` (every other
    episode a success)."""
    return (episodes - failures) / episodes < threshold


def evaluate(policy: SB3Policy, env: Any, episodes: int, steps: int, stop_below: float | None = None) -> Evaluation:
    """Fly ``episodes`` deterministic episodes (seeds :data:`EVAL_SEED`, ...), fewer when ``stop_below`` is given
    and the failures rule out a success rate of ``stop_below`` first (the episodes not flown count as failures)."""
    started = time.perf_counter()
    flown: list[tuple[bool, float, float, float]] = []
    for index in range(episodes):
        flown.append(fly(policy, env, EVAL_SEED + index))
        if stop_below is not None and out_of_reach(sum(not result[0] for result in flown), episodes, stop_below):
            break
    results = np.array(flown, dtype=float)
    mean_return, mean_energy_wh, mean_time_s = (float(value) for value in results[:, 1:].mean(axis=0))
    return Evaluation(steps, len(flown), float(results[:, 0].sum() / episodes), mean_return, mean_energy_wh,
                      mean_time_s, time.perf_counter() - started)


class EvalCheckpoint(BaseCallback):
    """Evaluate, log and checkpoint every ``config.eval.every_steps`` steps, each evaluation gated by the
    precheck when there is one; stop once solved (if asked)."""

    def __init__(self, config: TrainConfig, out: Path) -> None:
        super().__init__()
        self.config, self.out = config, out
        self.env = make_env(config, config.eval.env_kwargs)
        precheck = config.eval.precheck
        self.precheck_env = None if precheck is None else make_env(config, precheck.env_kwargs)
        self.best = -1.0
        self.best_at: int | None = None
        self.solved_at: int | None = None
        self.started = time.perf_counter()
        self.history: list[Evaluation] = []
        self._next = config.eval.every_steps

    def _on_step(self) -> bool:
        if self.num_timesteps < self._next:
            return True
        self._next += self.config.eval.every_steps
        return self.run_evaluation() if self.passes_precheck() else True

    def passes_precheck(self) -> bool:
        """Fly the precheck now (logged to ``precheck.jsonl``); whether the evaluation may run (True without one)."""
        precheck = self.config.eval.precheck
        if precheck is None:
            return True
        result = evaluate(SB3Policy(self.model), self.precheck_env, precheck.episodes, self.num_timesteps,
                          stop_below=precheck.success_threshold)
        with (self.out / "precheck.jsonl").open("a") as log:
            log.write(json.dumps(dataclasses.asdict(result)) + "\n")
        return result.success_rate >= precheck.success_threshold

    def run_evaluation(self) -> bool:
        """Evaluate now; False when training should stop."""
        settings = self.config.eval
        result = evaluate(SB3Policy(self.model), self.env, settings.episodes, self.num_timesteps,
                          stop_below=settings.success_threshold if settings.stop_when_unreachable else None)
        self.history.append(result)
        elapsed = time.perf_counter() - self.started
        record = {**dataclasses.asdict(result), "train_wall_s": elapsed, "steps_per_s": self.num_timesteps / elapsed}
        with (self.out / "eval.jsonl").open("a") as log:
            log.write(json.dumps(record) + "\n")
        with tqdm.external_write_mode():  # the line above the progress bar, not through it
            print(json.dumps(record), flush=True)
        extra = {"steps": self.num_timesteps, "success_rate": result.success_rate}
        save_checkpoint(self.model, self.out / f"step_{self.num_timesteps}", self.config, extra)
        if result.success_rate > self.best:
            self.best, self.best_at = result.success_rate, self.num_timesteps
            save_checkpoint(self.model, self.out / "best", self.config, extra)
        if self.solved_at is None and result.success_rate >= self.config.eval.success_threshold:
            self.solved_at = self.num_timesteps
            return not self.config.eval.stop_when_solved
        return True


def progress_postfix(model: Any, history: list[Evaluation]) -> dict[str, str]:
    """The progress bar's postfix: what is known so far of the training episodes and the evaluations.

    ``ep_return``: mean return of SB3's last 100 training episodes (``rollout/ep_rew_mean``; per agent for
    formations); ``ep_success``: their success rate (``rollout/success_rate``: the stochastic policy, exploring);
    ``eval``: the last evaluation's success rate (the deterministic policy, what *solved* is judged on) and its step.
    """
    postfix = {}
    if model.ep_info_buffer:
        postfix["ep_return"] = f"{safe_mean([episode['r'] for episode in model.ep_info_buffer]):.2f}"
    if model.ep_success_buffer:
        postfix["ep_success"] = f"{safe_mean(list(model.ep_success_buffer)):.2f}"
    if history:
        postfix["eval"] = f"{history[-1].success_rate:.2f}@{history[-1].steps}"
    return postfix


class TrainingProgress(BaseCallback):
    """A tqdm bar (stderr) over the run's steps, its postfix :func:`progress_postfix` after every rollout and at the end
    (an evaluation that stops training ends the rollout early)."""

    def __init__(self, config: TrainConfig, evaluations: EvalCheckpoint) -> None:
        super().__init__()
        self.config, self.evaluations = config, evaluations
        self.bar: tqdm | None = None

    def _on_training_start(self) -> None:
        self.bar = tqdm(total=self.config.total_timesteps, desc=self.config.name, unit="step", dynamic_ncols=True)

    def _on_step(self) -> bool:
        self.bar.update(self.num_timesteps - self.bar.n)
        return True

    def _on_rollout_end(self) -> None:
        self.bar.set_postfix(progress_postfix(self.model, self.evaluations.history), refresh=False)

    def _on_training_end(self) -> None:
        self._on_rollout_end()
        self.bar.close()


def make_logger(out: Path) -> Logger:
    """SB3's logger, writing :data:`LOG_FORMATS` into ``out`` (SB3's default would make an SB3-<time> temp folder).

    Raises:
        MissingDependencyError: tensorboard is not installed (it comes with the ``rl`` extra).
    """
    if importlib.util.find_spec("tensorboard") is None:  # SB3's TensorBoard output needs it
        raise MissingDependencyError("tensorboard", "'formation_gym[rl]'")
    return configure_sb3_logger(str(out), list(LOG_FORMATS))


def train(config: TrainConfig, out: Path) -> dict[str, Any]:
    """Run the config; returns the summary also written to ``<out>/summary.json``."""
    algorithm = getattr(importlib.import_module("stable_baselines3"), config.algo.value)
    kwargs = algorithm_kwargs(config)
    torch.set_num_threads(TORCH_THREADS)
    out.mkdir(parents=True, exist_ok=True)
    logger = make_logger(out)
    vec = make_vec_env(config)
    model = algorithm(config.policy, vec, seed=config.seed, device="cpu", verbose=0, **kwargs)
    model.set_logger(logger)
    evaluations = EvalCheckpoint(config, out)
    model.learn(total_timesteps=config.total_timesteps, callback=[TrainingProgress(config, evaluations), evaluations])
    if not evaluations.history or evaluations.history[-1].steps != model.num_timesteps:
        evaluations.run_evaluation()
    wall = time.perf_counter() - evaluations.started
    final = save_checkpoint(model, out / "final", config, {"steps": model.num_timesteps})
    logger.close()
    vec.close()
    evaluations.env.close()
    if evaluations.precheck_env is not None:
        evaluations.precheck_env.close()
    summary = {
        "name": config.name, "env_id": config.env_id, "algo": config.algo.value, "steps": model.num_timesteps,
        "wall_s": wall, "steps_per_s": model.num_timesteps / wall, "solved_at_steps": evaluations.solved_at,
        "best_success_rate": evaluations.best, "best_at_steps": evaluations.best_at, "final_checkpoint": str(final),
        "success_threshold": config.eval.success_threshold, "eval_episodes": config.eval.episodes,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary


def outcome_message(summary: dict[str, Any], out: Path) -> str:
    """What the run reached against its success criterion, and where its logs are (printed on exit)."""
    episodes = summary["eval_episodes"]
    criterion = (f"an evaluation success rate >= {summary['success_threshold']} over {episodes} deterministic "
                 f"episodes (seeds {EVAL_SEED}-{EVAL_SEED + episodes - 1})")
    logs = f"logs: {out / 'eval.jsonl'}, {out / 'progress.csv'}, TensorBoard: tensorboard --logdir {out}"
    if summary["solved_at_steps"] is not None:
        return f"solved at step {summary['solved_at_steps']}: {criterion}; {logs}"
    return (f"not solved in {summary['steps']} steps: the criterion is {criterion}; the best evaluation reached "
            f"{summary['best_success_rate']:.2f} at step {summary['best_at_steps']}; {logs}")


def main(args: argparse.Namespace) -> int:
    """The CLI verb: 0 when the run was solved, 1 when it finished unsolved."""
    config = load_config(args.config)
    overrides = {key: value for key, value in (("total_timesteps", args.total_timesteps), ("seed", args.seed)) if value is not None}
    config = dataclasses.replace(config, **overrides)
    out = args.out if args.out is not None else Path("runs") / config.name
    summary = train(config, out)
    print(json.dumps(summary), flush=True)
    print(outcome_message(summary, out), file=sys.stderr, flush=True)
    return 0 if summary["solved_at_steps"] is not None else 1

"""Training you can watch: SB3's progress.csv and TensorBoard events in the run folder, the progress bar,
the message of an unsolved run, one torch thread per SubprocVecEnv worker, and logging that leaves the
trained policy bit for bit as it was.

Budget: a few hundred env steps per run (Hover-v0 episodes of 5 steps, 0.2 s: too short to succeed, so the
run is never solved).
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import io
import json
import zipfile
from pathlib import Path

import pytest
import torch
import yaml
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from formation_gym.baselines.rl import train as train_module
from formation_gym.baselines.rl.config import VecEnvKind, load_config
from formation_gym.baselines.rl.train import make_vec_env, train
from formation_gym.cli import main as cli_main
from formation_gym.errors import MissingDependencyError

#: Steps per episode of the tiny config (its episodes end by truncation, so every one lasts exactly this long).
EPISODE_STEPS = 5

TINY = {
    "name": "ppo_tiny", "env_id": "formation_gym/Hover-v0", "algo": "PPO", "seed": 0, "n_envs": 2,
    "env_kwargs": {"action_type": "position", "max_episode_steps": EPISODE_STEPS},
    "hyperparameters": {"n_steps": 64, "batch_size": 64, "n_epochs": 1}, "total_timesteps": 256,
    "eval": {"every_steps": 128, "episodes": 1, "success_threshold": 1.0},
}


@dataclasses.dataclass(frozen=True)
class Run:
    """One ``formation-gym train`` of the tiny config: exit code, what it printed, its folder."""

    code: int
    stdout: str
    stderr: str
    out: Path
    config: Path


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory: pytest.TempPathFactory) -> Run:
    folder = tmp_path_factory.mktemp("logging")
    config = folder / "ppo_tiny.yaml"
    config.write_text(yaml.safe_dump(TINY))
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = cli_main(["train", str(config), "--out", str(folder / "run")])
    return Run(code, stdout.getvalue(), stderr.getvalue(), folder / "run", config)


def progress_rows(run: Run) -> list[dict[str, str]]:
    with (run.out / "progress.csv").open() as file:
        return list(csv.DictReader(file))


def policy_tensors(path: Path) -> dict[str, torch.Tensor]:
    with zipfile.ZipFile(path) as archive:
        return torch.load(io.BytesIO(archive.read("policy.pth")), weights_only=True)


def test_progress_csv_has_sb3_columns_and_the_monitored_episodes(tiny_run):
    rows = progress_rows(tiny_run)
    rollout = TINY["hyperparameters"]["n_steps"] * TINY["n_envs"]
    assert [int(row["time/total_timesteps"]) for row in rows] == list(range(rollout, TINY["total_timesteps"] + 1, rollout))
    assert {"rollout/ep_rew_mean", "rollout/ep_len_mean", "rollout/success_rate", "time/fps", "train/value_loss"} <= set(rows[0])
    assert all(float(row["rollout/ep_len_mean"]) == EPISODE_STEPS for row in rows)  # Monitor's episodes reach the logger
    assert all(float(row["rollout/success_rate"]) == 0.0 for row in rows)


def test_tensorboard_events_hold_the_logged_scalars(tiny_run):
    events = list(tiny_run.out.glob("events.out.tfevents.*"))
    assert len(events) == 1 and events[0].stat().st_size > 0
    accumulator = EventAccumulator(str(tiny_run.out))
    accumulator.Reload()
    logged = [event.value for event in accumulator.Scalars("rollout/ep_rew_mean")]
    assert logged == pytest.approx([float(row["rollout/ep_rew_mean"]) for row in progress_rows(tiny_run)], rel=1e-6)


def test_progress_bar_shows_the_mean_return_success_and_last_evaluation(tiny_run):
    last = progress_rows(tiny_run)[-1]
    evaluations = [json.loads(line) for line in (tiny_run.out / "eval.jsonl").read_text().splitlines()]
    final_bar = tiny_run.stderr.split("\r")[-1].splitlines()[0]
    assert final_bar.startswith(f"{TINY['name']}: 100%")
    assert f"ep_return={float(last['rollout/ep_rew_mean']):.2f}" in final_bar
    assert f"ep_success={float(last['rollout/success_rate']):.2f}" in final_bar
    assert f"eval={evaluations[-1]['success_rate']:.2f}@{evaluations[-1]['steps']}" in final_bar


def test_an_unsolved_run_exits_1_and_says_why(tiny_run):
    evaluations = [json.loads(line) for line in (tiny_run.out / "eval.jsonl").read_text().splitlines()]
    best = max(evaluations, key=lambda row: row["success_rate"])  # the first of the best
    assert tiny_run.code == 1
    message = tiny_run.stderr.splitlines()[-1]
    assert message.startswith(f"not solved in {TINY['total_timesteps']} steps")
    assert "success rate >= 1.0 over 1 deterministic episodes" in message
    assert f"best evaluation reached {best['success_rate']:.2f} at step {best['steps']}" in message
    assert str(tiny_run.out / "progress.csv") in message and f"tensorboard --logdir {tiny_run.out}" in message
    assert json.loads(tiny_run.stdout.splitlines()[-1])["best_at_steps"] == best["steps"]


def test_the_same_config_and_seed_train_the_same_policy_in_worker_processes(tiny_run, tmp_path):
    """Logging draws no random numbers, and SubprocVecEnv workers step the same episodes as DummyVecEnv."""
    config = dataclasses.replace(load_config(tiny_run.config), vec_env=VecEnvKind.SUBPROC)
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        train(config, tmp_path / "subproc")
    dummy, subproc = policy_tensors(tiny_run.out / "final.zip"), policy_tensors(tmp_path / "subproc" / "final.zip")
    assert dummy.keys() == subproc.keys()
    assert all(torch.equal(dummy[name], subproc[name]) for name in dummy)


def test_subproc_workers_run_one_torch_thread(tiny_run):
    vec = make_vec_env(dataclasses.replace(load_config(tiny_run.config), vec_env=VecEnvKind.SUBPROC))
    try:
        vec.set_attr("torch_threads", torch.get_num_threads)  # sent to each worker, called there
        assert vec.env_method("torch_threads") == [1] * vec.num_envs
    finally:
        vec.close()


def test_without_tensorboard_training_stops_before_it_starts_and_names_the_extra(tiny_run, tmp_path, monkeypatch):
    find_spec = train_module.importlib.util.find_spec
    monkeypatch.setattr(train_module.importlib.util, "find_spec", lambda name: None if name == "tensorboard" else find_spec(name))
    with pytest.raises(MissingDependencyError, match=r"formation_gym\[rl\]"):
        train(load_config(tiny_run.config), tmp_path / "no_tensorboard")
    assert not list((tmp_path / "no_tensorboard").glob("*"))  # no log, no checkpoint

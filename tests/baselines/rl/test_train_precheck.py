"""``eval.precheck``: a cheap flight gates each evaluation, postpones failing ones, and changes nothing else.

Budget: three runs of a few hundred env steps (Hover-v0 episodes of 5 steps, 0.2 s: too short to succeed, so a
precheck flown for real always fails).
"""

from __future__ import annotations

import contextlib
import io
import json
import zipfile
from pathlib import Path

import pytest
import torch

from formation_gym.baselines.rl import train as train_module
from formation_gym.baselines.rl.config import config_from_dict
from formation_gym.errors import ConfigError

EVERY = 64
TINY = {
    "name": "ppo_tiny", "env_id": "formation_gym/Hover-v0", "algo": "PPO", "seed": 0, "n_envs": 2,
    "env_kwargs": {"action_type": "position", "backend": "analytic", "max_episode_steps": 5},
    "hyperparameters": {"n_steps": 32, "batch_size": 64, "n_epochs": 1}, "total_timesteps": 4 * EVERY,
    "eval": {"every_steps": EVERY, "episodes": 2, "success_threshold": 1.0},
}
#: The precheck env's episodes are 3 steps long, so a stubbed flight can tell it from the evaluation env.
PRECHECK = {"episodes": 2, "success_threshold": 0.75, "env_kwargs": {"max_episode_steps": 3}}


def train(tmp_path: Path, name: str, precheck: dict | None) -> Path:
    data = {**TINY, "eval": {**TINY["eval"], "precheck": precheck}}
    out = tmp_path / name
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        train_module.train(config_from_dict(data, source="test", default_name=name), out)
    return out


def rows(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()] if path.exists() else []


def tensors(path: Path) -> dict[str, torch.Tensor]:
    with zipfile.ZipFile(path) as archive:
        return torch.load(io.BytesIO(archive.read("policy.pth")), weights_only=True)


def test_failing_prechecks_skip_the_evaluations_but_not_the_final_one_nor_change_the_policy(tmp_path):
    gated, plain = train(tmp_path, "gated", PRECHECK), train(tmp_path, "plain", None)
    checked = rows(gated / "precheck.jsonl")
    assert [row["steps"] for row in checked] == [EVERY, 2 * EVERY, 3 * EVERY, 4 * EVERY]
    assert all(row["success_rate"] == 0.0 and row["episodes"] == 1 for row in checked)  # stopped at the first failure
    assert all(row["mean_time_s"] == pytest.approx(3 * 0.04) for row in checked)  # flown on the precheck env
    assert [row["steps"] for row in rows(gated / "eval.jsonl")] == [4 * EVERY]  # the run still ends evaluated
    assert [row["steps"] for row in rows(plain / "eval.jsonl")] == [EVERY, 2 * EVERY, 3 * EVERY, 4 * EVERY]
    assert not (plain / "precheck.jsonl").exists()
    gated_policy, plain_policy = tensors(gated / "final.zip"), tensors(plain / "final.zip")
    assert all(torch.equal(gated_policy[name], plain_policy[name]) for name in plain_policy)


def test_a_passing_precheck_lets_the_evaluation_run(tmp_path, monkeypatch):
    fly = train_module.fly

    def precheck_succeeds(policy, env, seed):
        success, total, energy, time_s = fly(policy, env, seed)
        return env.spec.max_episode_steps == 3 or success, total, energy, time_s

    monkeypatch.setattr(train_module, "fly", precheck_succeeds)
    out = train(tmp_path, "passing", PRECHECK)
    assert [row["success_rate"] for row in rows(out / "precheck.jsonl")] == [1.0] * 4
    evaluations = rows(out / "eval.jsonl")
    assert [row["steps"] for row in evaluations] == [EVERY, 2 * EVERY, 3 * EVERY, 4 * EVERY]
    assert all(row["success_rate"] == 0.0 and row["mean_time_s"] == pytest.approx(5 * 0.04) for row in evaluations)


@pytest.mark.parametrize("precheck, field", [
    ("yes", "eval.precheck"), ({"episodes": 0}, "eval.precheck.episodes"),
    ({"success_threshold": 0.0}, "eval.precheck.success_threshold"), ({"env_kwargs": []}, "eval.precheck.env_kwargs"),
    ({"every_steps": 10}, "eval.precheck.every_steps"),
])
def test_bad_precheck_fields_are_named(precheck, field):
    with pytest.raises(ConfigError) as error:
        config_from_dict({**TINY, "eval": {"precheck": precheck}}, source="test", default_name="x")
    assert error.value.field == field


def test_no_precheck_by_default_and_a_mapping_round_trips_through_the_sidecar_form():
    assert config_from_dict(TINY, source="test", default_name="x").eval.precheck is None
    config = config_from_dict({**TINY, "eval": {"precheck": PRECHECK}}, source="test", default_name="x")
    assert config_from_dict(config.to_dict(), source="test", default_name="x") == config

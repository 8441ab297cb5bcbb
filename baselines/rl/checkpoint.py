"""stable-baselines3 checkpoints as baselines: save with a YAML sidecar, load as a :class:`Policy` without pickle.

A checkpoint is SB3's own ``.zip``; beside it ``<stem>.yaml`` holds the
training config (env id, env kwargs, algorithm, policy, hyperparameters), the
evaluation it was saved at (``steps``, ``success_rate``) and, under
``checkpoint``, the :class:`~formation_gym.baselines.rl.policy_record.PolicyRecord`
(policy class, plain constructor keywords, observation and action spaces).
``load_policy("sb3:PPO:runs/ppo_hover/best.zip")`` needs nothing else.

Loading never un-pickles (:mod:`~formation_gym.baselines.rl.safe_load`): a
checkpoint that only pickle could rebuild raises
:class:`~formation_gym.errors.UnsafeCheckpointError`, unless the caller passes
``trust_pickle=True`` (``--trust-pickle``), which uses SB3's own ``load`` and
warns: that runs any code the file carries.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from formation_gym.baselines.policy import BaselineSpec
from formation_gym.baselines.rl.config import Algorithm, TrainConfig, config_from_dict
from formation_gym.baselines.rl.deterministic import deterministic_actor, to_eval_mode
from formation_gym.baselines.rl.env_factory import make_env, policy_spaces
from formation_gym.baselines.rl.policy_record import PolicyRecord
from formation_gym.baselines.rl.safe_load import rebuild_policy
from formation_gym.errors import CheckpointError, ConfigError, UnsafeCheckpointError

#: The env's default action type when the config does not name one (single-UAV and formation envs alike).
DEFAULT_ACTION_TYPE = "velocity"

#: Sidecar keys beside the training config: the evaluation the checkpoint was saved at.
SIDECAR_EXTRAS = frozenset({"steps", "success_rate"})

#: Sidecar key of the policy record.
RECORD_KEY = "checkpoint"

#: Options of an ``sb3:`` policy spec (``?action_type=...&env_id=...``): they override the sidecar.
SB3_OPTIONS = frozenset({"action_type", "env_id"})


def sidecar_path(checkpoint: Path) -> Path:
    """``runs/x/model.zip`` -> ``runs/x/model.yaml``."""
    return checkpoint.with_suffix(".yaml")


def record_yaml(record: PolicyRecord) -> str:
    """The sidecar's ``checkpoint`` section (leaf lists inline, so the bounds stay one line each)."""
    return yaml.safe_dump({RECORD_KEY: record.to_dict()}, sort_keys=False, default_flow_style=None)


def save_checkpoint(model: Any, path: str | Path, config: TrainConfig, extra: dict[str, Any] | None = None) -> Path:
    """Save ``model`` to ``path`` (``.zip``) and its sidecar (config, ``extra``, policy record); returns the zip path.

    Raises:
        CheckpointError: A policy the safe loader could not rebuild (see ``PolicyRecord.from_policy``).
    """
    path = Path(path).with_suffix(".zip")
    record = PolicyRecord.from_policy(model.policy)
    path.parent.mkdir(parents=True, exist_ok=True)
    model.save(path)
    sidecar = {**config.to_dict(), **(extra or {})}
    sidecar_path(path).write_text(yaml.safe_dump(sidecar, sort_keys=False) + record_yaml(record))
    return path


@dataclasses.dataclass(frozen=True)
class Sidecar:
    """A checkpoint's sidecar: the training config and the policy record (None in sidecars written before records)."""

    config: TrainConfig
    record: PolicyRecord | None


def read_sidecar(path: Path) -> Sidecar:
    """Parse a checkpoint sidecar (safe YAML).

    Raises:
        ConfigError: Bad YAML, a bad config field (named, with the file) or a malformed record.
    """
    source = str(path)
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        raise CheckpointError("sidecar", source, f"not valid YAML: {error}") from None
    if not isinstance(data, dict):
        raise CheckpointError("<document>", type(data).__name__, "a checkpoint sidecar is a mapping", source)
    record = data.get(RECORD_KEY)
    config_data = {key: value for key, value in data.items() if key not in SIDECAR_EXTRAS | {RECORD_KEY}}
    return Sidecar(config_from_dict(config_data, source=source, default_name=path.stem),
                   None if record is None else PolicyRecord.from_dict(record, RECORD_KEY, source))


class SB3Policy:
    """A trained SB3 model or policy as a :class:`~formation_gym.baselines.policy.Policy`: its deterministic action
    (``predict(deterministic=True)``'s, by the actor's forward pass where that is the same: :mod:`.deterministic`).

    On a ParallelEnv the one (parameter-shared) model acts for every live agent.
    """

    def __init__(self, model: Any) -> None:
        self.model = model
        self.planning_time_s = 0.0
        self._agents: list[str] | None = None
        self._actor = deterministic_actor(model)

    def reset(self, env: Any, observation: Any, info: Any) -> None:
        self._agents = list(observation) if isinstance(observation, dict) else None
        to_eval_mode(self.model)  # (training may have switched it back between evaluations)

    def act(self, observation: Any, info: Any) -> Any:
        if isinstance(observation, dict):
            agents = list(observation)
            actions = self._actor(np.stack([observation[agent] for agent in agents]))
            return {agent: actions[index] for index, agent in enumerate(agents)}
        return self._actor(observation)


def _parse_body(body: str) -> tuple[Algorithm, Path]:
    algo_name, sep, path_text = body.partition(":")
    if not sep or not path_text:
        raise ConfigError("policy", f"sb3:{body}", 'an SB3 checkpoint reads "sb3:<ALGO>:<path.zip>"')
    try:
        algo = Algorithm(algo_name.upper())
    except ValueError:
        raise ConfigError("policy.algo", algo_name, f"must be one of {[item.value for item in Algorithm]}") from None
    path = Path(path_text)
    if not path.is_file():
        raise ConfigError("policy.path", str(path), "no such checkpoint file")
    return algo, path


def _overridden(config: TrainConfig, options: Mapping[str, object]) -> TrainConfig:
    """The sidecar's config with the spec's ``env_id`` / ``action_type`` options applied."""
    env_kwargs = dict(config.env_kwargs)
    if "action_type" in options:
        env_kwargs["action_type"] = str(options["action_type"])
    return dataclasses.replace(config, env_id=str(options.get("env_id", config.env_id)), env_kwargs=env_kwargs)


def _load_trusting_pickle(algo: Algorithm, path: Path) -> Any:
    warnings.warn(f"--trust-pickle: {path} is loaded with stable-baselines3's own load, which un-pickles it "
                  "and runs any code it carries", UserWarning, stacklevel=3)
    try:
        return getattr(importlib.import_module("stable_baselines3"), algo.value).load(path, device="cpu")
    except Exception as error:  # noqa: BLE001 (whatever SB3's load raises, the checkpoint is what failed)
        raise CheckpointError("policy.path", str(path), f"stable-baselines3 could not load it: "
                              f"{type(error).__name__}: {error}") from error


def load_sb3(body: str, options: Mapping[str, object] | None = None, *,
             trust_pickle: bool = False) -> tuple[BaselineSpec, SB3Policy]:
    """``"PPO:path/model.zip"`` -> (spec, policy), nothing un-pickled unless ``trust_pickle`` (module docstring).

    Options ``action_type`` and ``env_id`` override the sidecar (and, with ``trust_pickle``, stand in for a missing one).

    Raises:
        ConfigError: A malformed spec, an unknown algorithm or option, a missing checkpoint, an algorithm other
            than the sidecar's.
        CheckpointError: A malformed or oversized zip, or one whose spaces or tensors do not fit its env.
        UnsafeCheckpointError: Without ``trust_pickle``: a checkpoint only pickle could rebuild (no sidecar,
            another policy class, non-tensor content, ...).
    """
    algo, path = _parse_body(body)
    options = dict(options or {})
    unknown = sorted(set(options) - SB3_OPTIONS)
    if unknown:
        raise ConfigError(f"options.{unknown[0]}", options[unknown[0]],
                          f"SB3 checkpoints take only {', '.join(sorted(SB3_OPTIONS))}")
    sidecar_file = sidecar_path(path)
    sidecar = read_sidecar(sidecar_file) if sidecar_file.is_file() else None
    if sidecar is not None and sidecar.config.algo is not algo:
        raise ConfigError("policy.algo", algo.value, f"the checkpoint was trained with {sidecar.config.algo.value}",
                          str(sidecar_file))
    if sidecar is None and not trust_pickle:
        raise UnsafeCheckpointError("sidecar", str(sidecar_file), "missing: without the training config only un-pickling "
                                    "the zip could rebuild the policy (train with formation-gym train, or pass "
                                    "--trust-pickle for a file you trust)")
    config = None if sidecar is None else _overridden(sidecar.config, options)
    if trust_pickle:
        model = _load_trusting_pickle(algo, path)
    else:
        env = make_env(config)
        try:
            spaces = policy_spaces(env)
        finally:
            env.close()
        model = rebuild_policy(path, config, sidecar.record, spaces, str(sidecar_file))
    env_id = str(options.get("env_id", "")) if config is None else config.env_id
    action_type = (options if config is None else config.env_kwargs).get("action_type", DEFAULT_ACTION_TYPE)
    spec = BaselineSpec(
        name=f"sb3_{algo.value.lower()}",
        description=f"stable-baselines3 {algo.value} checkpoint {path}",
        action_type=str(action_type),
        env_ids=(env_id,) if env_id else (),
        factory=functools.partial(SB3Policy, model),
    )
    return spec, SB3Policy(model)

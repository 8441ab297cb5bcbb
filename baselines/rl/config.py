"""A training run as a file: :class:`TrainConfig` loaded from YAML (``baselines/configs/*.yaml``).

Fields (YAML keys)::

    name: ppo_hover                     # run name (default: the file's stem)
    env_id: formation_gym/Hover-v0      # a Gymnasium id, or a formation id, e.g. formation_gym/FormationSwap-v0
    env_kwargs: {action_type: position} # passed to gym.make / parallel_env
    algo: PPO                           # PPO or SAC (formations: PPO, parameter-shared)
    policy: MlpPolicy
    hyperparameters: {n_steps: 1024}    # keyword arguments of the SB3 algorithm
    total_timesteps: 200000             # env steps (formations: agent steps, N per env step)
    seed: 0
    n_envs: 1                           # copies of a single-UAV env in one VecEnv
    vec_env: dummy                      # dummy: the copies step in this process; subproc: one worker process each;
                                        # native: the id's vector env, all copies in one flight stack
    eval: {every_steps: 20000, episodes: 20, success_threshold: 0.8}
                                        # and env_kwargs: the evaluation env's keywords that differ from
                                        # training's, e.g. {backend: pybullet}; stop_when_solved (default
                                        # true); stop_when_unreachable (default false): end an evaluation
                                        # once the threshold is out of reach; precheck: a cheap flight that
                                        # gates each evaluation, e.g. {episodes: 1, env_kwargs: {}}
"""

from __future__ import annotations

import dataclasses
import enum
from pathlib import Path
from typing import Any

import yaml

from formation_gym.errors import ConfigError
from formation_gym.registration import FORMATION_ENVS


class Algorithm(enum.Enum):
    """The stable-baselines3 algorithms ``formation-gym train`` runs."""

    PPO = "PPO"
    SAC = "SAC"


class VecEnvKind(enum.Enum):
    """How the ``n_envs`` copies of a single-UAV env step: SB3's DummyVecEnv or SubprocVecEnv, or the id's native
    vector env (``gym.make_vec(..., vectorization_mode="vector_entry_point")``: all copies in one flight stack)."""

    DUMMY = "dummy"
    SUBPROC = "subproc"
    NATIVE = "native"


def is_formation_env(env_id: str) -> bool:
    """Whether ``env_id`` names a registered formation env (its id or its module)."""
    return env_id in FORMATION_ENVS or env_id in FORMATION_ENVS.values()


@dataclasses.dataclass(frozen=True)
class PrecheckSettings:
    """A cheap flight that gates each evaluation (``eval.precheck``).

    Before each evaluation the deterministic policy flies ``episodes`` episodes (seeds 1000, 1001, ...) on an
    env made with the training env's keywords updated by ``env_kwargs`` (``{}``: the training env itself,
    e.g. the analytic backend); only when their success rate reaches ``success_threshold`` does the
    evaluation run (the precheck itself ends at the failure that rules that out). A precheck decides nothing
    else: the run is solved, checkpointed and stopped by the evaluations alone, so a precheck can only postpone
    an evaluation (to the next ``every_steps``), never pass one. Each precheck is logged to
    ``<out>/precheck.jsonl``.

    Attributes:
        episodes: Deterministic episodes per precheck.
        success_threshold: The success rate over them that lets the evaluation run.
        env_kwargs: Keywords of the precheck env that differ from training's.
    """

    episodes: int = 1
    success_threshold: float = 1.0
    env_kwargs: dict[str, Any] = dataclasses.field(default_factory=dict)


@dataclasses.dataclass(frozen=True)
class EvalSettings:
    """Evaluation during training.

    Attributes:
        every_steps: Evaluate (and checkpoint) every this many training steps.
        episodes: Deterministic episodes per evaluation, seeds 1000, 1001, ...
        success_threshold: The run counts as solved at the first evaluation whose success
            rate reaches this (training stops there when ``stop_when_solved``).
        stop_when_solved: Stop training once solved.
        stop_when_unreachable: End an evaluation as soon as its failures rule out ``success_threshold``
            (the rate it could still reach, every episode left a success, is below it): the run is solved at
            the same evaluation as without it, and an unsolved evaluation costs a few episodes, not
            ``episodes``. Its record then covers the episodes flown, and its success rate counts the
            episodes not flown as failures (a lower bound of the full evaluation's).
        env_kwargs: Keywords of the evaluation env that differ from training's (e.g. ``{backend: pybullet}``
            for a policy trained on the analytic backend); the spaces must stay the same.
        precheck: A cheap flight each evaluation must pass first (:class:`PrecheckSettings`); None: none.
    """

    every_steps: int = 20_000
    episodes: int = 20
    success_threshold: float = 0.8
    stop_when_solved: bool = True
    stop_when_unreachable: bool = False
    env_kwargs: dict[str, Any] = dataclasses.field(default_factory=dict)
    precheck: PrecheckSettings | None = None


@dataclasses.dataclass(frozen=True)
class TrainConfig:
    """One training run (module docstring); ``source`` is the file it came from."""

    name: str
    env_id: str
    algo: Algorithm
    env_kwargs: dict[str, Any] = dataclasses.field(default_factory=dict)
    policy: str = "MlpPolicy"
    hyperparameters: dict[str, Any] = dataclasses.field(default_factory=dict)
    total_timesteps: int = 100_000
    seed: int = 0
    n_envs: int = 1
    vec_env: VecEnvKind = VecEnvKind.DUMMY
    eval: EvalSettings = EvalSettings()
    source: str | None = None

    @property
    def is_formation(self) -> bool:
        """A formation env (an id of :data:`~formation_gym.registration.FORMATION_ENVS` or its module) rather than
        a Gymnasium id."""
        return is_formation_env(self.env_id)

    def to_dict(self) -> dict[str, Any]:
        """The YAML-ready form (what the checkpoint sidecar stores)."""
        data = dataclasses.asdict(self)
        data["algo"] = self.algo.value
        data["vec_env"] = self.vec_env.value
        data.pop("source")
        return data


def _positive_int(field: str, value: Any, source: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ConfigError(field, value, "must be an integer >= 1", source)
    return value


def _fraction(field: str, value: Any, source: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 < value <= 1.0:
        raise ConfigError(field, value, "must be a number in (0, 1]", source)
    return float(value)


def _precheck_settings(data: Any, source: str) -> PrecheckSettings | None:
    """``eval.precheck``: None, or a mapping of :class:`PrecheckSettings` fields."""
    if data is None:
        return None
    if not isinstance(data, dict):
        raise ConfigError("eval.precheck", data, "must be a mapping (episodes, success_threshold, env_kwargs) or null",
                          source)
    fields = {field.name for field in dataclasses.fields(PrecheckSettings)}
    for key in data:
        if key not in fields:
            raise ConfigError(f"eval.precheck.{key}", data[key], f"unknown key; known: {', '.join(sorted(fields))}",
                              source)
    precheck = PrecheckSettings(**data)
    _positive_int("eval.precheck.episodes", precheck.episodes, source)
    _fraction("eval.precheck.success_threshold", precheck.success_threshold, source)
    if not isinstance(precheck.env_kwargs, dict):
        raise ConfigError("eval.precheck.env_kwargs", precheck.env_kwargs, "must be a mapping", source)
    return precheck


def config_from_dict(data: dict[str, Any], *, source: str, default_name: str) -> TrainConfig:
    """Validate a parsed config.

    Raises:
        ConfigError: An unknown key or a bad value (the field is named, with the file).
    """
    if not isinstance(data, dict):
        raise ConfigError("<document>", type(data).__name__, "a training config is a mapping", source)
    known = {field.name for field in dataclasses.fields(TrainConfig)} - {"source"}
    unknown = sorted(set(data) - known)
    if unknown:
        raise ConfigError(unknown[0], data[unknown[0]], f"unknown key; known: {', '.join(sorted(known))}", source)
    if not isinstance(data.get("env_id"), str):
        raise ConfigError("env_id", data.get("env_id"), "a Gymnasium id or a formation id (or module name) is required", source)
    try:
        algo = Algorithm(str(data.get("algo", "PPO")).upper())
    except ValueError:
        raise ConfigError("algo", data.get("algo"), f"must be one of {[item.value for item in Algorithm]}", source) from None
    if is_formation_env(data["env_id"]) and algo is not Algorithm.PPO:
        raise ConfigError("algo", algo.value, "formations train parameter-shared PPO only", source)
    try:
        vec_env = VecEnvKind(str(data.get("vec_env", "dummy")).lower())
    except ValueError:
        raise ConfigError("vec_env", data.get("vec_env"), f"must be one of {[item.value for item in VecEnvKind]}",
                          source) from None
    if is_formation_env(data["env_id"]) and vec_env is not VecEnvKind.DUMMY:
        raise ConfigError("vec_env", vec_env.value, "formations step their agents in one ParallelEnv, in this process",
                          source)
    for field in ("env_kwargs", "hyperparameters", "eval"):
        if not isinstance(data.get(field, {}), dict):
            raise ConfigError(field, data[field], "must be a mapping", source)
    eval_data = dict(data.get("eval", {}))
    eval_fields = {field.name for field in dataclasses.fields(EvalSettings)}
    for key in eval_data:
        if key not in eval_fields:
            raise ConfigError(f"eval.{key}", eval_data[key], f"unknown key; known: {', '.join(sorted(eval_fields))}", source)
    for key in ("every_steps", "episodes"):
        if key in eval_data:
            _positive_int(f"eval.{key}", eval_data[key], source)
    for key in ("stop_when_solved", "stop_when_unreachable"):
        if not isinstance(eval_data.get(key, False), bool):
            raise ConfigError(f"eval.{key}", eval_data[key], "must be true or false", source)
    if not isinstance(eval_data.get("env_kwargs", {}), dict):
        raise ConfigError("eval.env_kwargs", eval_data["env_kwargs"], "must be a mapping", source)
    _fraction("eval.success_threshold", eval_data.get("success_threshold", 0.8), source)
    eval_data["precheck"] = _precheck_settings(eval_data.get("precheck"), source)
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError("seed", seed, "must be an integer >= 0", source)
    return TrainConfig(
        name=str(data.get("name", default_name)),
        env_id=data["env_id"],
        algo=algo,
        env_kwargs=dict(data.get("env_kwargs", {})),
        policy=str(data.get("policy", "MlpPolicy")),
        hyperparameters=dict(data.get("hyperparameters", {})),
        total_timesteps=_positive_int("total_timesteps", data.get("total_timesteps", 100_000), source),
        seed=seed,
        n_envs=_positive_int("n_envs", data.get("n_envs", 1), source),
        vec_env=vec_env,
        eval=EvalSettings(**eval_data),
        source=source,
    )


def load_config(path: str | Path) -> TrainConfig:
    """Read and validate a YAML training config (see the module docstring).

    Raises:
        ConfigError: A missing file, bad YAML or a bad field.
    """
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise ConfigError("config", str(path), "no such file") from None
    except yaml.YAMLError as error:
        raise ConfigError("config", str(path), f"not valid YAML: {error}") from None
    return config_from_dict(data, source=str(path), default_name=path.stem)

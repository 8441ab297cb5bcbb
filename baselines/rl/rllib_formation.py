"""Parameter-shared PPO on a formation env with Ray RLlib, through RLlib's PettingZoo wrapper.

The formation ParallelEnv (``formation_gym.make_parallel(env_id, **env_kwargs)``) is wrapped in
``ray.rllib.env.wrappers.pettingzoo_env.ParallelPettingZooEnv`` and every agent maps to the one RLlib
module :data:`SHARED_MODULE`, so one policy acts for each UAV (as ``formation-gym train`` does with
SB3). RLlib's new API stack runs the sampling on ``num_env_runners`` Ray actors (0: in this process)
and the PPO update in this process. Torch runs :data:`TORCH_THREADS` thread(s) here and in every env
runner: the MLP is small, and torch otherwise takes a thread per core beside the physics.

Seeds: RLlib seeds torch, numpy and ``random`` in each process and the first ``reset`` of each env
runner's env (``seed + worker index``); later resets continue the env's own generator. RLlib also
walks the agents of an episode through Python sets, whose order follows the string-hash seed of each
process, so the same settings sample the same episodes and train the same weights when
``PYTHONHASHSEED`` is fixed (``PYTHONHASHSEED=0 python -m ...``; Ray's workers inherit it), with
remote env runners too; without it, two processes train differently from the same seed.

Needs the ``rllib`` extra (``pip install -e ".[rllib]"``): RLlib ships inside ``ray``, but
``ray[rllib]`` pins ``gymnasium==1.2.2`` (baselines/README.md, "Scale-out on Ray RLlib"), so the extra
lists RLlib's other dependencies itself.

Run: ``python -m formation_gym.baselines.rl.rllib_formation --iterations 5`` prints one JSON line of
:class:`IterationMetrics` per training iteration.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from formation_gym.errors import ConfigError, MissingDependencyError
from formation_gym.registration import make_parallel

try:
    import ray
    from ray.rllib.algorithms.algorithm import Algorithm
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.columns import Columns
    from ray.rllib.core.rl_module.multi_rl_module import MultiRLModuleSpec
    from ray.rllib.core.rl_module.rl_module import RLModule, RLModuleSpec
    from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv
    from ray.rllib.utils.metrics import (
        ENV_RUNNER_RESULTS,
        EPISODE_RETURN_MEAN,
        NUM_ENV_STEPS_SAMPLED,
        NUM_ENV_STEPS_SAMPLED_LIFETIME,
        NUM_EPISODES,
    )
    from ray.rllib.utils.spaces.space_utils import unsquash_action
    from ray.tune.registry import register_env
except ImportError as missing:  # pragma: no cover (the rllib extra is absent)
    raise MissingDependencyError(missing.name or "ray.rllib", "'formation_gym[rllib]'") from missing

#: Torch threads in this process and in each env runner (module docstring).
TORCH_THREADS = 1

#: The one RLlib module every agent maps to.
SHARED_MODULE = "shared"

#: The name the env creator is registered under with Ray's registry (its ``env_config`` names the env).
RLLIB_ENV_NAME = "formation_gym_parallel"


@dataclasses.dataclass(frozen=True)
class RllibSettings:
    """One RLlib PPO run.

    Attributes:
        env_id: A formation id (``"formation_gym/FormationSwap-v0"``) or module name (``"formation_swap_v0"``).
        env_kwargs: Constructor keywords of the formation env (plain values: each env runner rebuilds it).
        iterations: Training iterations (each samples ``train_batch_size`` env steps, then updates).
        train_batch_size: Env steps sampled per iteration (every agent acts once per env step).
        minibatch_size: Agent steps per SGD minibatch.
        num_epochs: Passes over each iteration's batch.
        num_env_runners: Ray actors that sample (0: sample in this process).
        hidden_sizes: Widths of the policy's and value function's hidden layers (tanh).
        learning_rate: Adam step size.
        gamma: Discount per agent step.
        seed: Seed of torch, numpy and the envs' first resets (module docstring).
    """

    env_id: str = "formation_gym/FormationSwap-v0"
    env_kwargs: Mapping[str, Any] = dataclasses.field(
        default_factory=lambda: {"num_agents": 2, "action_type": "velocity"}
    )
    iterations: int = 5
    train_batch_size: int = 2000
    minibatch_size: int = 256
    num_epochs: int = 5
    num_env_runners: int = 0
    hidden_sizes: tuple[int, ...] = (64, 64)
    learning_rate: float = 3e-4
    gamma: float = 0.99
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("iterations", "train_batch_size", "minibatch_size", "num_epochs"):
            if getattr(self, name) < 1:
                raise ConfigError(name, getattr(self, name), "must be at least 1")
        if self.num_env_runners < 0:
            raise ConfigError("num_env_runners", self.num_env_runners, "must be 0 (sample in this process) or more")
        if not self.hidden_sizes or min(self.hidden_sizes) < 1:
            raise ConfigError("hidden_sizes", self.hidden_sizes, "give one or more positive layer widths")
        if not 0.0 < self.gamma <= 1.0:
            raise ConfigError("gamma", self.gamma, "must lie in (0, 1]")
        if self.learning_rate <= 0.0:
            raise ConfigError("learning_rate", self.learning_rate, "must be positive")


@dataclasses.dataclass(frozen=True)
class IterationMetrics:
    """What one training iteration sampled and how long it took.

    Attributes:
        iteration: 1, 2, ...
        env_steps: Env steps sampled in this iteration.
        env_steps_lifetime: Env steps sampled since the run started.
        episodes: Episodes that ended in this iteration.
        episode_return_mean: Mean team return (the agents' returns summed) of the episodes RLlib's window
            holds; NaN before the first episode ends.
        wall_s: Wall time of the iteration (sampling and update), s.
        env_steps_per_s: ``env_steps / wall_s``.
    """

    iteration: int
    env_steps: int
    env_steps_lifetime: int
    episodes: int
    episode_return_mean: float
    wall_s: float
    env_steps_per_s: float


def make_rllib_env(env_config: Mapping[str, Any]) -> ParallelPettingZooEnv:
    """The env creator Ray's registry calls in each env runner: the formation ParallelEnv, wrapped for RLlib.

    Args:
        env_config: ``{"env_id": ..., "env_kwargs": {...}}`` (RLlib's ``EnvContext``, a dict).
    """
    torch.set_num_threads(TORCH_THREADS)
    parallel = make_parallel(env_config["env_id"], **env_config["env_kwargs"])
    wrapped = ParallelPettingZooEnv(parallel)
    # The wrapper lists the agents from a set, whose order follows the process's string-hash seed: the
    # env's own order keeps a seeded run the same in every process.
    wrapped.agents, wrapped.possible_agents = list(parallel.agents), list(parallel.possible_agents)
    return wrapped


def _map_to_shared(agent_id: Any, episode: Any, **kwargs: Any) -> str:
    """Every agent acts with :data:`SHARED_MODULE` (parameter sharing)."""
    return SHARED_MODULE


def ppo_config(settings: RllibSettings) -> PPOConfig:
    """RLlib's PPO config of ``settings``: one shared module, sampling on ``num_env_runners`` actors."""
    runners = settings.num_env_runners
    return (
        PPOConfig()
        .environment(RLLIB_ENV_NAME, env_config={"env_id": settings.env_id, "env_kwargs": dict(settings.env_kwargs)})
        .env_runners(num_env_runners=runners, rollout_fragment_length="auto")
        .learners(num_learners=0)
        .training(
            train_batch_size_per_learner=settings.train_batch_size,
            minibatch_size=settings.minibatch_size,
            num_epochs=settings.num_epochs,
            lr=settings.learning_rate,
            gamma=settings.gamma,
        )
        .multi_agent(policies={SHARED_MODULE}, policy_mapping_fn=_map_to_shared)
        .rl_module(
            rl_module_spec=MultiRLModuleSpec(
                rl_module_specs={
                    SHARED_MODULE: RLModuleSpec(
                        model_config={"fcnet_hiddens": list(settings.hidden_sizes), "fcnet_activation": "tanh"}
                    )
                }
            )
        )
        .debugging(seed=settings.seed, log_level="ERROR")
    )


def build_algorithm(settings: RllibSettings) -> Algorithm:
    """A PPO ``Algorithm`` on the formation env, Ray started first if it is not (one CPU per sampler + this one).

    The caller stops it (``algorithm.stop()``); Ray stays up for the next one (``ray.shutdown()`` ends it).
    """
    torch.set_num_threads(TORCH_THREADS)
    if not ray.is_initialized():
        ray.init(num_cpus=settings.num_env_runners + 1, include_dashboard=False, logging_level="ERROR")
    register_env(RLLIB_ENV_NAME, make_rllib_env)
    return ppo_config(settings).build_algo()


def iteration_metrics(iteration: int, result: Mapping[str, Any], wall_s: float) -> IterationMetrics:
    """The :class:`IterationMetrics` of one ``Algorithm.train()`` result."""
    runners = result[ENV_RUNNER_RESULTS]
    steps = int(runners.get(NUM_ENV_STEPS_SAMPLED, 0))
    return IterationMetrics(
        iteration=iteration,
        env_steps=steps,
        env_steps_lifetime=int(runners.get(NUM_ENV_STEPS_SAMPLED_LIFETIME, 0)),
        episodes=int(runners.get(NUM_EPISODES, 0)),
        episode_return_mean=float(runners.get(EPISODE_RETURN_MEAN, np.nan)),
        wall_s=wall_s,
        env_steps_per_s=steps / wall_s,
    )


def train(algorithm: Algorithm, iterations: int) -> list[IterationMetrics]:
    """Run ``iterations`` training iterations of ``algorithm``; their metrics, in order."""
    metrics = []
    for iteration in range(1, iterations + 1):
        started = time.perf_counter()
        result = algorithm.train()
        metrics.append(iteration_metrics(iteration, result, time.perf_counter() - started))
    return metrics


class RllibSharedPolicy:
    """The trained shared module as a formation :class:`~formation_gym.baselines.policy.Policy`.

    Acts deterministically (the Gaussian's mean) for every agent, mapped into each agent's action space
    as RLlib's env runners map it (``[-1, 1]`` to the Box bounds, clipped).
    """

    planning_time_s: float = 0.0

    def __init__(self, module: RLModule) -> None:
        self.module = module
        self.action_spaces: dict[str, gym.spaces.Box] = {}

    @classmethod
    def of(cls, algorithm: Algorithm) -> RllibSharedPolicy:
        """The policy of ``algorithm``'s shared module."""
        return cls(algorithm.get_module(SHARED_MODULE))

    def reset(self, env: Any, observation: Mapping[str, np.ndarray], info: Any) -> None:
        """Note the action space of each agent of the ParallelEnv ``env``."""
        self.action_spaces = {agent: env.action_space(agent) for agent in env.possible_agents}

    def act(self, observation: Mapping[str, np.ndarray], info: Any) -> dict[str, np.ndarray]:
        """``{agent: action}`` for the agents in ``observation``."""
        agents = list(observation)
        batch = {Columns.OBS: torch.as_tensor(np.stack([observation[agent] for agent in agents]))}
        with torch.no_grad():
            outputs = self.module.forward_inference(batch)
        distribution = self.module.get_inference_action_dist_cls().from_logits(outputs[Columns.ACTION_DIST_INPUTS])
        actions = distribution.to_deterministic().sample().numpy()
        return {
            agent: unsquash_action(action, self.action_spaces[agent]).astype(self.action_spaces[agent].dtype)
            for agent, action in zip(agents, actions, strict=True)
        }


def main(argv: Sequence[str] | None = None) -> int:
    """Train with the settings given on the command line; print one JSON line of metrics per iteration."""
    defaults = RllibSettings()
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n", 1)[0])
    parser.add_argument("--env-id", default=defaults.env_id)
    parser.add_argument("--num-agents", type=int, default=defaults.env_kwargs["num_agents"])
    parser.add_argument("--action-type", default=defaults.env_kwargs["action_type"])
    parser.add_argument("--iterations", type=int, default=defaults.iterations)
    parser.add_argument("--train-batch-size", type=int, default=defaults.train_batch_size)
    parser.add_argument("--minibatch-size", type=int, default=defaults.minibatch_size)
    parser.add_argument("--num-epochs", type=int, default=defaults.num_epochs)
    parser.add_argument("--num-env-runners", type=int, default=defaults.num_env_runners)
    parser.add_argument("--seed", type=int, default=defaults.seed)
    args = parser.parse_args(argv)
    settings = RllibSettings(
        env_id=args.env_id,
        env_kwargs={"num_agents": args.num_agents, "action_type": args.action_type},
        iterations=args.iterations,
        train_batch_size=args.train_batch_size,
        minibatch_size=args.minibatch_size,
        num_epochs=args.num_epochs,
        num_env_runners=args.num_env_runners,
        seed=args.seed,
    )
    algorithm = build_algorithm(settings)
    try:
        for metrics in train(algorithm, settings.iterations):
            print(json.dumps(dataclasses.asdict(metrics)), flush=True)
    finally:
        algorithm.stop()
        ray.shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

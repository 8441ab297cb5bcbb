"""RLlib PPO on a formation env through RLlib's PettingZoo wrapper (baselines/rl/rllib_formation.py).

Skipped when ``ray.rllib`` cannot be imported (the ``rllib`` extra is not installed). The Ray tests train
one tiny run (two iterations of 256 env steps on the 2-UAV swap, sampled in this process) and share it;
its episodes are truncated at 4 s, so every iteration ends episodes whatever the policy does.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

pytest.importorskip("ray.rllib", reason="ray.rllib does not import: install the extra, pip install -e '.[rllib]'")

import ray  # noqa: E402
import torch  # noqa: E402
from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv  # noqa: E402

from formation_gym.baselines.policy import Policy  # noqa: E402
from formation_gym.baselines.rl.rllib_formation import (  # noqa: E402
    SHARED_MODULE,
    IterationMetrics,
    RllibSettings,
    RllibSharedPolicy,
    build_algorithm,
    make_rllib_env,
    train,
)
from formation_gym.envs.core import DEFAULT_AGENT_HZ  # noqa: E402
from formation_gym.errors import ConfigError  # noqa: E402
from formation_gym.registration import make_parallel  # noqa: E402

SWAP = "formation_gym/FormationSwap-v0"
TIME_LIMIT_S = 4.0
#: The longest episode of the tiny run, in env steps (truncation).
MAX_EPISODE_STEPS = round(TIME_LIMIT_S * DEFAULT_AGENT_HZ)
TINY = RllibSettings(
    env_id=SWAP,
    env_kwargs={"num_agents": 2, "action_type": "velocity", "time_limit_s": TIME_LIMIT_S},
    iterations=2,
    train_batch_size=256,
    minibatch_size=128,
    num_epochs=1,
    hidden_sizes=(16, 16),
    seed=3,
)


def test_wrapper_resets_and_steps_the_formation_env_in_process() -> None:
    env = make_rllib_env({"env_id": SWAP, "env_kwargs": {"num_agents": 2}})
    assert isinstance(env, ParallelPettingZooEnv)
    agents = sorted(env.par_env.possible_agents)
    assert sorted(env.observation_space.spaces) == agents == sorted(env.action_space.spaces)
    observations, _ = env.reset(seed=0)
    assert sorted(observations) == agents
    assert all(env.observation_space[agent].contains(observations[agent]) for agent in agents)
    env.action_space.seed(0)
    observations, rewards, terminated, truncated, _ = env.step(env.action_space.sample())
    assert sorted(rewards) == agents and all(np.isfinite(list(rewards.values())))
    assert terminated["__all__"] is False and truncated["__all__"] is False
    assert all(env.observation_space[agent].contains(observations[agent]) for agent in agents)


@pytest.mark.parametrize(
    ("field", "value"),
    [("train_batch_size", 0), ("iterations", 0), ("num_env_runners", -1), ("hidden_sizes", ()), ("gamma", 1.5)],
)
def test_settings_refuse_bad_values(field: str, value: object) -> None:
    with pytest.raises(ConfigError, match=field):
        RllibSettings(**{field: value})


@pytest.fixture(scope="module")
def trained() -> Iterator[tuple[list[IterationMetrics], RllibSharedPolicy, list[np.ndarray], list[np.ndarray]]]:
    """The tiny run: its metrics, its policy, and the shared module's weights before and after training."""
    started_ray = not ray.is_initialized()
    algorithm = build_algorithm(TINY)
    try:
        module = algorithm.get_module(SHARED_MODULE)
        before = [parameter.detach().clone().numpy() for parameter in module.parameters()]
        metrics = train(algorithm, TINY.iterations)
        after = [parameter.detach().clone().numpy() for parameter in module.parameters()]
        yield metrics, RllibSharedPolicy.of(algorithm), before, after
    finally:
        algorithm.stop()
        if started_ray:
            ray.shutdown()


def test_training_samples_env_steps_and_episodes(trained) -> None:
    metrics, _, _, _ = trained
    assert [item.iteration for item in metrics] == [1, 2]
    assert all(item.env_steps >= TINY.train_batch_size for item in metrics)
    assert metrics[-1].env_steps_lifetime == sum(item.env_steps for item in metrics)
    # Each iteration's steps span at least this many whole episodes, each at most MAX_EPISODE_STEPS long.
    assert all(item.episodes >= TINY.train_batch_size // MAX_EPISODE_STEPS for item in metrics)
    assert np.isfinite(metrics[-1].episode_return_mean)
    assert all(item.wall_s > 0 and item.env_steps_per_s == item.env_steps / item.wall_s for item in metrics)


def test_training_updates_the_shared_module(trained) -> None:
    _, _, before, after = trained
    assert len(before) == len(after) > 0
    assert any(not np.array_equal(old, new) for old, new in zip(before, after, strict=True))


def test_trained_policy_acts_in_the_env_action_space(trained) -> None:
    _, policy, _, _ = trained
    assert isinstance(policy, Policy)
    env = make_parallel(SWAP, **TINY.env_kwargs)
    observation, info = env.reset(seed=0)
    policy.reset(env, observation, info)
    for _ in range(5):
        actions = policy.act(observation, info)
        assert sorted(actions) == sorted(env.agents)
        assert all(env.action_space(agent).contains(action) for agent, action in actions.items())
        observation, _, _, _, info = env.step(actions)
    # Deterministic: the same observation gives the same actions.
    again = policy.act(observation, info)
    assert all(np.array_equal(action, policy.act(observation, info)[agent]) for agent, action in again.items())


# RLlib registers its multi-agent env wrapper with Gymnasium again for every algorithm it builds.
@pytest.mark.filterwarnings("ignore:.*Overriding environment rllib-multi-agent-env-v0")
def test_same_settings_train_the_same_run(trained) -> None:
    # In one process (one string-hash seed, see the module's docstring): same samples, same weights.
    metrics, _, _, after = trained
    algorithm = build_algorithm(TINY)
    try:
        again = train(algorithm, TINY.iterations)
        weights = [parameter.detach().numpy() for parameter in algorithm.get_module(SHARED_MODULE).parameters()]
    finally:
        algorithm.stop()
    sampled = [(item.env_steps, item.episodes, item.episode_return_mean) for item in metrics]
    assert [(item.env_steps, item.episodes, item.episode_return_mean) for item in again] == sampled
    assert all(np.array_equal(old, new) for old, new in zip(after, weights, strict=True))


def test_training_keeps_torch_to_one_thread(trained) -> None:
    assert torch.get_num_threads() == 1

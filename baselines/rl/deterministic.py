"""The deterministic action of a trained SB3 policy, without the per-call overhead of ``predict``.

For an evaluation, ``model.predict(obs, deterministic=True)`` of an on-policy
actor-critic (PPO's ``MlpPolicy``: a diagonal Gaussian, no squashing) amounts
to the actor's mean, clipped into the action space. ``predict`` gets there
through a space check, an eval-mode switch, and a ``torch.distributions.Normal``
built and validated per call, about 0.3-0.45 ms a call on this project's 2-core
machine; the actor's forward pass alone takes 0.15 ms. :func:`deterministic_actor`
returns that forward pass, for exactly the policies where it is the same
computation (the same torch modules on the same float32 tensor, so the same
bits: tested against ``predict``), and ``predict`` itself for any other policy.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np


def deterministic_actor(model: Any) -> Callable[[np.ndarray], np.ndarray]:
    """A function of an observation (one, or a batch along axis 0) to ``model``'s deterministic action(s), the
    same array ``model.predict(observation, deterministic=True)[0]`` returns.

    ``model`` is an SB3 algorithm (its ``policy`` is used) or a policy. The fast path needs an
    ``ActorCriticPolicy`` with a diagonal Gaussian over a Box action space and no squashed output; every other
    policy goes through ``predict``. The caller puts the policy in eval mode (:func:`to_eval_mode`) before use.
    """
    from stable_baselines3.common.distributions import DiagGaussianDistribution
    from stable_baselines3.common.policies import ActorCriticPolicy

    policy = getattr(model, "policy", model)
    if not (isinstance(policy, ActorCriticPolicy) and isinstance(policy.action_dist, DiagGaussianDistribution)
            and not policy.squash_output):
        return lambda observation: model.predict(observation, deterministic=True)[0]
    import torch

    low, high = policy.action_space.low, policy.action_space.high
    single_shape = policy.observation_space.shape

    def act(observation: np.ndarray) -> np.ndarray:
        batched = np.shape(observation) != single_shape
        with torch.no_grad():
            inputs = torch.as_tensor(observation if batched else observation[None])
            features = policy.extract_features(inputs, policy.pi_features_extractor)
            mean = policy.action_net(policy.mlp_extractor.forward_actor(features)).numpy()
        actions = np.clip(mean, low, high)
        return actions if batched else actions[0]

    return act


def to_eval_mode(model: Any) -> None:
    """Switch ``model``'s policy (or the policy ``model``) to eval mode, as ``predict`` does on every call."""
    getattr(model, "policy", model).set_training_mode(False)

"""The deterministic actor of an SB3 policy gives predict(deterministic=True)'s actions bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from formation_gym.baselines.catalog import POLICIES_DIR  # noqa: E402
from formation_gym.baselines.rl.checkpoint import load_sb3  # noqa: E402
from formation_gym.baselines.rl.deterministic import deterministic_actor, to_eval_mode  # noqa: E402


#: Shipped policies, and whether the test's observations drive the actor's mean out of the action space (the
#: swap policy's mean stays within it).
POLICIES = [("ppo_hover", True), ("ppo_formation_swap", False)]


@pytest.mark.parametrize(("name", "clips"), POLICIES)
def test_the_actor_gives_predicts_actions_bit_for_bit(name, clips):
    _, policy = load_sb3(f"PPO:{POLICIES_DIR / name}.zip")
    model = policy.model
    to_eval_mode(model)
    actor = deterministic_actor(model)
    space = model.observation_space
    # Far outside the training range too, so that the clip into the action space is exercised where it can be.
    observations = np.random.default_rng(0).normal(scale=50.0, size=(64, *space.shape)).astype(space.dtype)
    clipped = 0
    for observation in observations:
        expected = model.predict(observation, deterministic=True)[0]
        got = actor(observation)
        assert got.dtype == expected.dtype and got.shape == expected.shape
        np.testing.assert_array_equal(got, expected)
        clipped += int(np.any(np.abs(got) == model.action_space.high))
    np.testing.assert_array_equal(actor(observations), model.predict(observations, deterministic=True)[0])
    assert (clipped > 0) == clips


def test_other_policies_go_through_predict():
    class Predicting:
        def predict(self, observation, deterministic=False):
            assert deterministic
            return np.asarray(observation) * 2.0, None

    actor = deterministic_actor(Predicting())
    np.testing.assert_array_equal(actor(np.array([1.0, -3.0])), [2.0, -6.0])

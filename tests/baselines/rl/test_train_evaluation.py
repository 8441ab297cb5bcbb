"""Evaluations during training: ``eval.stop_when_unreachable`` ends one as soon as its failures rule out the
success threshold, and changes no verdict.

The env is scripted (one-step episodes whose outcome the seed picks), so no physics runs.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from formation_gym.baselines.rl.config import config_from_dict
from formation_gym.baselines.rl.train import EVAL_SEED, evaluate
from formation_gym.errors import ConfigError


class ScriptedEnv:
    """One-step episodes: the episode of seed ``EVAL_SEED + i`` succeeds when ``outcomes[i]``, returns ``i``, uses
    ``i / 10`` Wh and lasts ``i + 1`` s."""

    def __init__(self, outcomes: list[bool]) -> None:
        self.outcomes = outcomes
        self.flown: list[int] = []

    def reset(self, seed: int) -> tuple[np.ndarray, dict[str, Any]]:
        self.flown.append(seed - EVAL_SEED)
        return np.zeros(1), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        index = self.flown[-1]
        info = {"outcome": "success" if self.outcomes[index] else "time_limit", "energy_wh": index / 10,
                "time_s": index + 1.0}
        return np.zeros(1), float(index), True, False, info


class ZeroPolicy:
    def reset(self, env: Any, observation: np.ndarray, info: dict[str, Any]) -> None:
        pass

    def act(self, observation: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        return np.zeros(1)


def run(outcomes: list[bool], threshold: float, stop: bool) -> tuple[Any, list[int]]:
    env = ScriptedEnv(outcomes)
    return evaluate(ZeroPolicy(), env, len(outcomes), steps=64, stop_below=threshold if stop else None), env.flown


def test_an_evaluation_stops_at_the_failure_that_rules_out_the_threshold():
    outcomes = [True, False, True, False, False, True, True, True, True, True]  # 10 episodes, 2 failures allowed at 0.8
    result, flown = run(outcomes, 0.8, stop=True)
    assert flown == [0, 1, 2, 3, 4]  # the third failure (episode 4) puts 0.8 out of reach
    assert result.episodes == 5 and result.steps == 64
    assert result.success_rate == pytest.approx(2 / 10)  # episodes not flown count as failures
    assert result.mean_return == pytest.approx(np.mean(flown))  # the means cover the episodes flown
    assert result.mean_time_s == pytest.approx(np.mean(flown) + 1)
    full, _ = run(outcomes, 0.8, stop=False)
    assert full.episodes == 10 and full.success_rate == pytest.approx(0.7)
    assert result.success_rate <= full.success_rate < 0.8  # unsolved either way


@pytest.mark.parametrize("outcomes, threshold", [
    ([False, False] + [True] * 8, 0.8),   # failures up to the allowance: the rate can still reach the threshold
    ([True] * 19 + [False], 0.9),
    ([True] * 20, 1.0),
])
def test_a_reachable_threshold_flies_every_episode_and_keeps_the_record(outcomes, threshold):
    stopped, flown = run(outcomes, threshold, stop=True)
    full, _ = run(outcomes, threshold, stop=False)
    assert flown == list(range(len(outcomes)))
    assert stopped.success_rate >= threshold and full.success_rate == stopped.success_rate
    assert {key: value for key, value in vars(stopped).items() if key != "wall_s"} == \
           {key: value for key, value in vars(full).items() if key != "wall_s"}


def test_a_threshold_of_one_stops_at_the_first_failure():
    result, flown = run([True, True, False, True], 1.0, stop=True)
    assert flown == [0, 1, 2] and result.success_rate == pytest.approx(0.5)


def test_the_option_is_off_by_default_and_must_be_a_boolean():
    base = {"env_id": "formation_gym/Hover-v0", "algo": "PPO"}
    assert config_from_dict(base, source="test", default_name="x").eval.stop_when_unreachable is False
    with pytest.raises(ConfigError) as error:
        config_from_dict({**base, "eval": {"stop_when_unreachable": "yes"}}, source="test", default_name="x")
    assert error.value.field == "eval.stop_when_unreachable"

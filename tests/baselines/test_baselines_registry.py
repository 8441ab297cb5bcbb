"""The baselines registry: names, specs, policy spec strings and typed errors."""

from __future__ import annotations

import gymnasium as gym
import importlib
import numpy as np
import pytest

import formation_gym  # noqa: F401
from formation_gym.baselines.catalog import RL_BASELINES
from formation_gym.baselines.planner_policy import PlannerPolicy
from formation_gym.baselines.registry import BASELINES, baseline_spec, load_policy, make_baseline, parse_options
from formation_gym.errors import ConfigError, PlannerOptionError, UnknownBaselineError
from formation_gym.planners.base import PLANNERS


def test_every_reference_planner_has_a_baseline_with_known_env_ids():
    assert set(PLANNERS) <= set(BASELINES)
    for spec in BASELINES.values():
        assert spec.env_ids
        assert spec.action_type == "trajectory" or spec.name in RL_BASELINES
        for env_id in spec.env_ids:
            if "/" in env_id:
                assert env_id in gym.registry
            else:
                assert hasattr(importlib.import_module(f"formation_gym.envs.formation.{env_id}"), "parallel_env")


def test_obstacle_blind_polynomials_do_not_claim_obstacle_tasks():
    for name in ("min_snap", "min_jerk", "min_acceleration", "min_velocity"):
        assert "formation_gym/Obstacles-v0" not in BASELINES[name].env_ids
        assert "formation_swap_v0" not in BASELINES[name].env_ids
    assert "formation_swap_v0" in BASELINES["irrtoptacc"].env_ids and "formation_swap_v0" in BASELINES["optacc"].env_ids


def test_shipped_rl_policies_load_with_the_action_type_they_were_trained_with():
    # Arrange / Act
    specs = {name: BASELINES[name] for name in RL_BASELINES}
    # Assert: the sidecar's action type and env, and a policy that acts on that env's observation
    assert {name: spec.action_type for name, spec in specs.items()} == {
        "ppo_hover": "position", "ppo_hover_velocity": "velocity", "ppo_formation_swap": "velocity",
    }
    env = gym.make("formation_gym/Hover-v0", action_type="velocity")
    observation, info = env.reset(seed=0)
    policy = make_baseline("ppo_hover_velocity")
    policy.reset(env, observation, info)
    action = policy.act(observation, info)
    assert env.action_space.contains(np.asarray(action, dtype=np.float32))
    env.close()


def test_unknown_baseline_is_a_config_error_listing_the_known_names():
    with pytest.raises(UnknownBaselineError) as error:
        make_baseline("min_snapp")
    assert isinstance(error.value, ConfigError) and error.value.field == "baseline"
    assert "min_snap" in str(error.value) and "irrtoptacc" in str(error.value)
    with pytest.raises(UnknownBaselineError):
        load_policy("nope?dt=0.5")


def test_policy_spec_strings_parse_options():
    assert parse_options("max_acceleration=0.5&iterations=300&coordination=prioritised&accept_unverified=true") == {
        "max_acceleration": 0.5, "iterations": 300, "coordination": "prioritised", "accept_unverified": True,
    }
    spec, policy = load_policy("min_snap?max_acceleration=0.5")
    assert spec is baseline_spec("min_snap") and isinstance(policy, PlannerPolicy)
    assert policy.settings.max_acceleration == 0.5 and policy.planning_time_s == 0.0
    with pytest.raises(ConfigError, match="key=value"):
        load_policy("min_snap?max_acceleration")


def test_bad_options_are_typed_errors_naming_the_field():
    with pytest.raises(ConfigError) as error:
        make_baseline("irrtoptacc", margin_m=-1.0)
    assert error.value.field == "margin_m"
    with pytest.raises(PlannerOptionError):
        make_baseline("irrtoptacc", coordination="anarchy")
    with pytest.raises(ConfigError) as error:
        make_baseline("reference", dt=0.5)
    assert error.value.field == "options"

"""Fuzz: any action, into every single-UAV env and every formation env, under every action type.

Each example resets an env (built once per env and action type) and steps it with a few drawn actions:
a valid action gives a valid step (finite observation inside the space, finite reward), an invalid one
a typed error that leaves the env usable, a step after the episode's end Gymnasium's ResetNeeded, and
nothing raises another exception.
"""

from __future__ import annotations

import types
from collections import OrderedDict
from collections.abc import Callable, Iterator
from typing import Any

import gymnasium as gym
import pytest
from fuzz_support import FUZZ, Verdict, actions, call_typed, check_gym_step, check_parallel_step, check_verdict
from hypothesis import given, settings
from hypothesis import strategies as st

import formation_gym  # noqa: F401 (registers the env ids)
from formation_gym.envs.formation import formation_keep_v0, formation_obstacles_v0, formation_swap_v0, sensor_sweep_v0
from formation_gym.envs.actions import ActionType

SINGLE_ENV_IDS = ("Hover-v0", "Track-v0", "Waypoints-v0", "ReturnToHome-v0", "Obstacles-v0")
FORMATION_MODULES = (formation_swap_v0, formation_obstacles_v0, formation_keep_v0, sensor_sweep_v0)
STEPS_PER_EXAMPLE = st.integers(1, 4)


def cache_of(build: Callable[[str, ActionType], Any]) -> Iterator[Callable[[str, ActionType], Any]]:
    """A builder that makes each (name, action type) env once; every env is closed at the end."""
    built: dict[tuple[str, ActionType], Any] = {}

    def get(name: str, action_type: ActionType) -> Any:
        if (name, action_type) not in built:
            built[name, action_type] = build(name, action_type)
        return built[name, action_type]

    yield get
    for env in built.values():
        env.close()


@pytest.fixture(scope="module")
def single_env() -> Iterator[Callable[[str, ActionType], gym.Env]]:
    yield from cache_of(lambda name, kind: gym.make(f"formation_gym/{name}", action_type=kind.value))


@pytest.fixture(scope="module")
def formation_env() -> Iterator[Callable[[str, ActionType], Any]]:
    modules = {module.__name__: module for module in FORMATION_MODULES}
    yield from cache_of(lambda name, kind: modules[name].parallel_env(action_type=kind.value))


@settings(FUZZ, max_examples=160)
@given(name=st.sampled_from(SINGLE_ENV_IDS), action_type=st.sampled_from(ActionType), data=st.data())
def test_any_action_of_a_single_uav_env_gives_a_valid_step_or_a_typed_error(
    single_env: Callable[[str, ActionType], gym.Env], name: str, action_type: ActionType, data: st.DataObject
) -> None:
    env = single_env(name, action_type)
    env.reset(seed=0)
    for _ in range(data.draw(STEPS_PER_EXAMPLE)):
        action, verdict = data.draw(actions(1, action_type.size), label="action")
        result, error = call_typed(env.step, action)
        check_verdict(verdict, error, action)
        if error is None and check_gym_step(env, result):
            _, after = call_typed(env.step, env.action_space.sample())
            assert isinstance(after, gym.error.ResetNeeded), f"a step after the episode's end gave {after!r}"
            break


def _key_variants(agents: list[str]) -> st.SearchStrategy[Callable[[dict], tuple[object, bool]]]:
    """Ways to break (or keep) the keys of a proper action dict: (new object, whether it is still proper)."""
    other_keys = st.one_of(st.sampled_from([0, 1, None, 1.5, (0, 1), b"uav_0", "uav_99", "", frozenset()]),
                           st.text(max_size=6))

    def drop(dictionary: dict) -> tuple[object, bool]:
        return dict(list(dictionary.items())[1:]), False

    def extra(key: object) -> Callable[[dict], tuple[object, bool]]:
        def apply(dictionary: dict) -> tuple[object, bool]:
            if key in dictionary:  # an agent's own name: nothing changes
                return dictionary, True
            return {**dictionary, key: next(iter(dictionary.values()))}, False
        return apply

    def replace(key: object) -> Callable[[dict], tuple[object, bool]]:
        def apply(dictionary: dict) -> tuple[object, bool]:
            items = list(dictionary.items())
            changed = {key: items[0][1], **dict(items[1:])}
            return changed, set(changed) == set(agents)
        return apply

    return st.one_of(
        st.just(lambda dictionary: (dictionary, True)), st.just(lambda dictionary: (dictionary, True)),
        st.just(lambda dictionary: (OrderedDict(reversed(list(dictionary.items()))), True)),
        st.just(lambda dictionary: (types.MappingProxyType(dictionary), None)),  # a mapping, not a dict
        st.just(lambda dictionary: (list(dictionary.values()), False)),
        st.just(drop), other_keys.map(extra), other_keys.map(replace),
    )


@settings(FUZZ, max_examples=120)
@given(name=st.sampled_from([module.__name__ for module in FORMATION_MODULES]),
       action_type=st.sampled_from(ActionType), data=st.data())
def test_any_action_dict_of_a_formation_env_gives_a_valid_step_or_a_typed_error(
    formation_env: Callable[[str, ActionType], Any], name: str, action_type: ActionType, data: st.DataObject
) -> None:
    env = formation_env(name, action_type)
    env.reset(seed=0)
    for _ in range(data.draw(STEPS_PER_EXAMPLE)):
        agents = list(env.agents)
        drawn = [data.draw(actions(1, action_type.size), label=f"action of {agent}") for agent in agents]
        proper = {agent: action for agent, (action, _) in zip(agents, drawn)}
        given, keys_proper = data.draw(_key_variants(agents), label="keys")(proper)
        verdict = Verdict.combine([verdict for _, verdict in drawn])
        if keys_proper is False:
            verdict = Verdict.INVALID
        elif keys_proper is None and verdict is Verdict.VALID:
            verdict = Verdict.EITHER
        result, error = call_typed(env.step, given)
        check_verdict(verdict, error, given)
        if error is None and check_parallel_step(env, agents, result):
            _, after = call_typed(env.step, {agent: env.action_space(agent).sample() for agent in agents})
            assert isinstance(after, gym.error.ResetNeeded), f"a step after the episode's end gave {after!r}"
            break

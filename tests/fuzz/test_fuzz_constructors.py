"""Fuzz: any keyword arguments (the documented names, any values) to every single-UAV and formation env.

Each example builds an env from drawn arguments (most of them plausible, some odd: a drawn subset, none,
one or any of them odd): a typed error, or an env whose reset, one step of a sampled action and render give
valid results. Unknown argument names are left to Python (a TypeError of the call).
"""

from __future__ import annotations

import dataclasses
import enum
import math
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.registration import load_env_creator
from fuzz_support import FUZZ, call_typed, check_gym_step, check_observation, check_parallel_step
from hypothesis import event, given, settings
from hypothesis import strategies as st

import formation_gym  # noqa: F401 (registers the env ids)
from formation_gym.envs.formation import formation_keep_v0, formation_obstacles_v0, formation_swap_v0, sensor_sweep_v0
from formation_gym.envs.actions import ActionType

#: Values of no documented type.
GARBAGE = st.one_of(
    st.none(), st.booleans(), st.integers(-(2**70), 2**70), st.floats(), st.text(max_size=8), st.binary(max_size=8),
    st.lists(st.floats(), max_size=4), st.dictionaries(st.text(max_size=4), st.floats(), max_size=3),
    st.complex_numbers(), st.just(object()), st.just(()),
)

#: Floats at the edges of what a physical argument may mean.
EDGES = st.sampled_from([0.0, -0.0, -1.0, 5e-324, 1e-300, 1e6, 1e12, 1e308, math.inf, -math.inf, math.nan])


@dataclasses.dataclass(frozen=True)
class Argument:
    """The values of one argument: ``plausible`` (what a user means, edge cases included) and ``odd``."""

    plausible: st.SearchStrategy
    odd: st.SearchStrategy


def number(low: float, high: float) -> Argument:
    """A number in [low, high]; odd: edge values, other ints, garbage."""
    return Argument(st.one_of(st.floats(low, high), st.integers(math.ceil(low), math.floor(high))),
                    st.one_of(EDGES, st.integers(-3, 3), GARBAGE))


def count(low: int, high: int) -> Argument:
    """An integer in [low, high] (the costly end bounded); odd: edge integers, floats, garbage."""
    return Argument(st.integers(low, high),
                    st.one_of(st.sampled_from([-1, 0, 2**31, 2**64, 2**70]), st.floats(low, high), GARBAGE))


def name(*names: str) -> Argument:
    return Argument(st.sampled_from(names), st.one_of(st.text(max_size=12), GARBAGE))


def flag() -> Argument:
    return Argument(st.booleans(), GARBAGE)


def vector(argument: Argument) -> Argument:
    """Three values of ``argument``; odd: of odd values or of another length."""
    return Argument(st.lists(argument.plausible, min_size=3, max_size=3),
                    st.one_of(st.lists(st.one_of(argument.plausible, argument.odd), min_size=3, max_size=3),
                              st.lists(argument.plausible, max_size=5), GARBAGE))


WIND_FIELDS = {"mean": vector(number(-20, 20)), "turbulence_intensity": vector(number(0, 3)),
               "length_scale": vector(number(1, 500))}
WIND = Argument(
    st.one_of(st.none(),
              st.fixed_dictionaries({}, optional={key: value.plausible for key, value in WIND_FIELDS.items()})),
    st.one_of(st.fixed_dictionaries({}, optional={key: value.odd for key, value in WIND_FIELDS.items()}),
              st.dictionaries(st.text(max_size=6), GARBAGE, max_size=2), GARBAGE),
)
EFFECT_NAMES = ("body_drag", "rotor_drag", "ground_effect", "downwash", "wind", "all", "none")
EFFECTS = Argument(
    st.one_of(st.sampled_from(["all", "none", (), []]), st.sampled_from(EFFECT_NAMES),
              st.lists(st.sampled_from(EFFECT_NAMES), max_size=3)),
    st.one_of(st.lists(st.one_of(st.text(max_size=8), GARBAGE), min_size=1, max_size=3), GARBAGE),
)

#: The arguments every env takes (SingleUAVEnv and FormationEnv), agent rates from 1 Hz up.
COMMON = {
    "action_type": name(*(kind.value for kind in ActionType)),
    "agent_hz": Argument(st.sampled_from([1, 5, 10, 25, 50, 125, 250]), count(-5, 300).odd),
    "substeps": Argument(st.integers(1, 3), st.one_of(st.sampled_from([0, -1, 2**64, 2**70, 1.0, True]), GARBAGE)),
    "effects": EFFECTS,
    "wind": WIND,
    "sensor_noise": flag(),
    "vehicle": name("thesis_f450"),
    "energy_model": name("momentum", "bldc"),
    "backend": name("pybullet", "analytic"),
    "render_mode": Argument(st.sampled_from([None, "rgb_array", "human"]), st.one_of(st.text(max_size=8), GARBAGE)),
}

SINGLE = {
    "Hover-v0": {"height": number(0.5, 20), "yaw": number(-4, 4)},
    "Track-v0": {"reference": name("line", "spiral")},
    "Waypoints-v0": {"mission": name("wp3", "wp4", "wp5", "wp6", "thesis_obstacles")},
    "ReturnToHome-v0": {},
    "Obstacles-v0": {"field": name("thesis", "thesis_jitter", "random"), "n_obstacles": count(1, 8),
                     "field_seed": count(0, 1000)},
}

_SWAP = {"num_agents": count(2, 4), "radius_m": number(1, 20), "altitude_m": number(0.5, 10),
         "acceptance_radius_m": number(0.05, 3), "start_jitter_m": number(0, 0.9)}
FORMATION = {
    formation_swap_v0: {
        **_SWAP, "link_loss_time_s": number(0, 10),
        "link_loss_agents": Argument(st.lists(st.integers(0, 1), max_size=2, unique=True),
                                     st.one_of(st.lists(count(0, 3).odd, min_size=1, max_size=3), GARBAGE)),
    },
    formation_obstacles_v0: {**_SWAP, "layout": name("pillar", "random"), "n_obstacles": count(1, 6),
                             "field_seed": count(0, 1000), "clearance_m": number(0, 3)},
    formation_keep_v0: {
        "num_agents": count(2, 4), "shape": name("line", "wedge", "column"), "spacing_m": number(0.5, 5),
        "route": Argument(st.lists(st.tuples(st.floats(-30, 30), st.floats(-30, 30), st.floats(0.5, 10)), min_size=2,
                                   max_size=4),
                          st.one_of(st.lists(vector(number(-30, 30)).odd, max_size=4), GARBAGE)),
        "speed_m_s": number(0.1, 5), "acceptance_radius_m": number(0.05, 3),
    },
    sensor_sweep_v0: {"num_agents": count(2, 4), "n_sensors": count(1, 10), "field_size_m": number(5, 60),
                      "radio_range_m": number(0.5, 3), "upload_time_s": number(0, 5), "altitude_m": number(0.5, 10),
                      "pad_spacing_m": number(0.5, 5), "acceptance_radius_m": number(0.05, 3)},
}
FORMATION_BASE = {
    "observation_mode": name("range", "joint"), "neighbours": count(1, 5), "comm_range_m": number(0.1, 50),
    "team_weight": number(0, 1), "collision_penalty": number(0, 100),
    "time_limit_s": Argument(st.one_of(st.none(), st.floats(0.1, 60)), number(0.1, 60).odd),
}


class Oddness(enum.Enum):
    """How many drawn arguments take an odd value: none, exactly one, or each with even odds."""

    NONE = "none"
    ONE = "one"
    ANY = "any"


@st.composite
def arguments(draw: st.DrawFn, documented: dict[str, Argument]) -> dict[str, Any]:
    """A drawn subset of the documented arguments, each with a drawn value."""
    names = draw(st.lists(st.sampled_from(sorted(documented)), unique=True, max_size=len(documented)))
    oddness = draw(st.sampled_from(Oddness))
    odd_one = draw(st.sampled_from(names)) if names and oddness is Oddness.ONE else None
    kwargs = {}
    for key in names:
        odd = key == odd_one or (oddness is Oddness.ANY and draw(st.booleans()))
        kwargs[key] = draw(documented[key].odd if odd else documented[key].plausible, label=key)
    return kwargs


@pytest.fixture(autouse=True)
def no_display(monkeypatch: pytest.MonkeyPatch) -> None:
    """render_mode="human" is drawn: without a display it must be refused (and no window opens here)."""
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)


def check_render(env: Any) -> None:
    """``rgb_array``: an (H, W, 3) uint8 frame; no render mode: None."""
    frame = env.render()
    if env.render_mode == "rgb_array":
        assert isinstance(frame, np.ndarray) and frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    else:
        assert frame is None


@settings(FUZZ, max_examples=60)
@given(data=st.data(), env_id=st.sampled_from(sorted(SINGLE)))
def test_any_arguments_of_a_single_uav_env_give_a_working_env_or_a_typed_error(
    data: st.DataObject, env_id: str
) -> None:
    kwargs = data.draw(arguments({**COMMON, **SINGLE[env_id]}), label="kwargs")
    full_id = f"formation_gym/{env_id}"
    render_mode = kwargs.get("render_mode")
    # gym.make itself reads render_mode as a string (its own checks fail on other types): those go to the class.
    by_name = render_mode is None or isinstance(render_mode, str)
    make = gym.make if by_name else load_env_creator(gym.spec(full_id).entry_point)
    env, error = call_typed(make, full_id, **kwargs) if make is gym.make else call_typed(make, **kwargs)
    event("built" if error is None else type(error).__name__)
    if error is not None:
        return
    try:
        observation, info = env.reset(seed=0)
        check_observation(env.observation_space, observation)
        env.action_space.seed(0)
        check_gym_step(env, env.step(env.action_space.sample()))
        check_render(env)
    finally:
        env.close()


@settings(FUZZ, max_examples=60)
@given(data=st.data(), module=st.sampled_from(list(FORMATION)))
def test_any_arguments_of_a_formation_env_give_a_working_env_or_a_typed_error(data: st.DataObject, module: Any) -> None:
    kwargs = data.draw(arguments({**COMMON, **FORMATION_BASE, **FORMATION[module]}), label="kwargs")
    env, error = call_typed(module.parallel_env, **kwargs)
    event("built" if error is None else type(error).__name__)
    if error is not None:
        return
    try:
        observations, infos = env.reset(seed=0)
        agents = list(env.agents)
        for agent in agents:
            check_observation(env.observation_space(agent), observations[agent])
            env.action_space(agent).seed(0)
        check_parallel_step(env, agents, env.step({agent: env.action_space(agent).sample() for agent in agents}))
        check_render(env)
    finally:
        env.close()

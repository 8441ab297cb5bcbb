"""The single-UAV env cards: every card's example runs, and the shared action and observation tables of
``envs/single/README.md`` match the action codec and the observation space (so they cannot drift)."""

from __future__ import annotations

import doctest
import importlib
import inspect
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import formation_gym
from formation_gym.envs.single import env as single_env
from formation_gym.envs.actions import ActionType
from formation_gym.envs.observations import ObservationLayout
from formation_gym.registration import SINGLE_UAV_TASKS

README = Path(formation_gym.envs.single.__file__).parent / "README.md"

#: id -> env class (the card), and the shared base class's docstring.
CARDS = {
    env_id: getattr(importlib.import_module(entry.split(":")[0]), entry.split(":")[1])
    for env_id, entry in SINGLE_UAV_TASKS.items()
} | {"SingleUAVEnv": single_env.SingleUAVEnv}


@pytest.mark.parametrize("card", CARDS.values(), ids=list(CARDS))
def test_card_example_runs(card):
    tests = doctest.DocTestFinder(recurse=False).find(card, card.__name__, globs={})
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    for test in tests:
        runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.attempted >= 4 and result.failed == 0
    assert "reset(seed=0)" in card.__doc__ and ".step(" in card.__doc__


@pytest.mark.parametrize("card", CARDS.values(), ids=list(CARDS))
def test_card_points_at_the_shared_tables(card):
    text = " ".join(inspect.getdoc(card).split())
    for table in ("Action table", "Observation table"):
        assert f'envs/single/README.md`` (section "{table}")' in text


def test_action_table_matches_the_codec(card_table):
    rows = card_table(README.read_text(), "### Action table")
    assert {row.cells["type"] for row in rows} == {item.value for item in ActionType}
    for action_type in ActionType:
        typed = [row for row in rows if row.cells["type"] == action_type.value]
        spans = [row.span for row in typed]
        assert spans[0][0] == 0 and spans[-1][1] == action_type.size
        assert all(end == start for (_, end), (start, _) in zip(spans, spans[1:])), spans  # tiles 0..k
        env = gym.make("formation_gym/Hover-v0", action_type=action_type.value)
        try:
            codec = env.unwrapped.codec
            assert env.action_space.shape == (action_type.size,)
            fields, _ = codec._plan()  # the writer's packet fields: what each component becomes
            by_source = {field.source: field for field in fields if field.source >= 0}
        finally:
            env.close()
        for row in typed:
            for component in range(*row.span):
                field = by_source[component]
                if row.cells["at a = -1 / 0 / +1"] == "arena":
                    assert field.name == "position"
                    continue
                stated = row.numbers("at a = -1 / 0 / +1")
                actual = (field.centre - field.low_slope, field.centre, field.centre + field.high_slope)
                assert stated == pytest.approx(actual, rel=1e-4, abs=1e-9), (action_type, component)


def test_observation_table_matches_the_layout(card_table):
    rows = card_table(README.read_text(), "### Observation table")
    layout = ObservationLayout()
    low, high = layout.bounds()
    position = 0
    sizes: dict[str, int] = {}
    for row in rows:
        start, end = row.span
        assert start == position, row.cells
        position = end
        part = row.cells["part"]
        sizes[part] = sizes.get(part, 0) + end - start
        stated_low, stated_high = row.numbers("bounds")
        np.testing.assert_array_equal(low[start:end], stated_low)
        np.testing.assert_array_equal(high[start:end], stated_high)
    assert position == layout.size
    assert sizes == {name: size for name, (size, _, _) in layout.parts.items()}  # names, sizes and order


@pytest.mark.parametrize("env_id", list(SINGLE_UAV_TASKS))
def test_every_card_has_the_tables_observation_space(env_id):
    layout = ObservationLayout()
    env = gym.make(env_id)
    try:
        assert env.observation_space == layout.box_space()
        assert env.action_space.shape == (ActionType.VELOCITY.size,)
    finally:
        env.close()
    dict_env = gym.make(env_id, dict_observation=True)
    try:
        assert dict_env.observation_space == layout.dict_space()  # the table's part names
    finally:
        dict_env.close()

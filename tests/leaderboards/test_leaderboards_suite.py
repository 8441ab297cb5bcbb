"""Suite files: the shipped suites load, their hashes track their content, held-out seeds stay out of the file."""

from __future__ import annotations

import dataclasses

import pytest
import yaml
from formation_gym.firmware.abi import ABI_VERSION
from formation_gym.leaderboards.metrics import SCORER_VERSION
from formation_gym.leaderboards.suite import (
    SUITES_DIR,
    SeedSet,
    TaskKind,
    TaskRef,
    load_suite,
    parse_suite,
    shipped_suites,
)

from formation_gym.errors import SuiteFileError


def test_shipped_suites_match_this_build() -> None:
    suites = shipped_suites()
    assert {suite.name for suite in suites} >= {"thesis_table_6_1", "thesis_chapter_7", "formations"}
    for suite in suites:
        assert suite.controller_abi == ABI_VERSION and suite.scorer_version == SCORER_VERSION
        assert suite.reference in suite.entries


def test_content_hash_is_stable_and_tracks_what_is_flown() -> None:
    suite = load_suite("thesis_chapter_7")
    assert suite.content_hash == load_suite(SUITES_DIR / "thesis_chapter_7.yaml").content_hash
    assert dataclasses.replace(suite, description="reworded").content_hash == suite.content_hash
    assert dataclasses.replace(suite, cases={"thesis": {"field": "random"}}).content_hash != suite.content_hash
    assert dataclasses.replace(suite, held_out_count=3).content_hash != suite.content_hash


def test_held_out_seeds_are_derived_not_written() -> None:
    suite = dataclasses.replace(load_suite("thesis_chapter_7"), held_out_count=5)
    held_out = suite.held_out_seeds()
    assert held_out == suite.held_out_seeds() and len(set(held_out)) == 5
    assert not set(held_out) & set(suite.public_seeds)
    text = (SUITES_DIR / "thesis_chapter_7.yaml").read_text()
    assert not any(str(seed) in text for seed in held_out)
    assert [seed for _, seed in suite.seeds(SeedSet.ALL)] == [*suite.public_seeds, *held_out]


def test_malformed_suites_name_the_field() -> None:
    data = yaml.safe_load((SUITES_DIR / "thesis_chapter_7.yaml").read_text())
    with pytest.raises(SuiteFileError, match="colour"):
        parse_suite({**data, "colour": "red"})
    with pytest.raises(SuiteFileError, match="seeds.public"):
        parse_suite({**data, "seeds": {"public": [-1], "held_out": 0}})
    with pytest.raises(SuiteFileError, match="task"):
        parse_suite({**data, "task": {"docker": "x"}})
    with pytest.raises(SuiteFileError, match="case"):
        parse_suite(data).case_kwargs("nowhere")
    with pytest.raises(SuiteFileError, match="suite"):
        load_suite("no_such_suite")


def test_a_case_may_fly_its_own_task() -> None:
    suite = load_suite("formations")
    swap, obstacles = TaskRef(TaskKind.FORMATION, "formation_swap_v0"), TaskRef(TaskKind.FORMATION, "formation_obstacles_v0")
    assert [suite.case_task(case) for case in suite.cases] == [swap, swap, obstacles, obstacles]
    assert suite.case_kwargs("pillar_4") == {"action_type": "trajectory", "start_jitter_m": 0.25, "num_agents": 4,
                                             "vehicle": "thesis_f450"}
    assert len(suite.held_out_seeds()) == 3
    data = yaml.safe_load((SUITES_DIR / "formations.yaml").read_text())
    moved = {**data, "cases": {**data["cases"], "pillar_2": {"task": {"formation": "formation_keep_v0"}, "num_agents": 2}}}
    assert parse_suite(moved).content_hash != suite.content_hash  # the case's task is hashed with the case
    with pytest.raises(SuiteFileError, match="cases.pillar_2.task"):
        parse_suite({**data, "cases": {"pillar_2": {"task": {"docker": "x"}}}})

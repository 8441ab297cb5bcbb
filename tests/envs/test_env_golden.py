"""Every env id and formation module flies its golden episodes (tests/envs/env_golden.py) as recorded.

On the machine that recorded them the match is exact (bit for bit); on another CPU the floating-point
results may differ in the last bits, so numbers are compared within the leaderboards' tolerance for
deterministic flights (:data:`~formation_gym.leaderboards.metrics.DETERMINISTIC_TOLERANCE`), and the info
keys and outcomes exactly.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from formation_gym.leaderboards.metrics import DETERMINISTIC_TOLERANCE


def _golden_module():
    spec = importlib.util.spec_from_file_location("env_golden", Path(__file__).with_name("env_golden.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


GOLDEN = _golden_module()


@pytest.fixture(scope="module")
def recorded() -> dict[str, np.ndarray]:
    with np.load(GOLDEN.GOLDEN_PATH, allow_pickle=False) as data:
        return {name: data[name] for name in data.files}


@pytest.mark.parametrize("case", sorted(GOLDEN.CASES))
def test_the_env_flies_its_golden_episode(case, recorded):
    flown = GOLDEN.record_case(case)
    np.testing.assert_array_equal(flown[f"{case}/keys"], recorded[f"{case}/keys"])
    for part in ("observations", "numbers"):
        np.testing.assert_allclose(
            flown[f"{case}/{part}"], recorded[f"{case}/{part}"], rtol=DETERMINISTIC_TOLERANCE.relative, atol=DETERMINISTIC_TOLERANCE.absolute, equal_nan=True,
            err_msg=f"{case}: {part} drifted from the golden episode",
        )

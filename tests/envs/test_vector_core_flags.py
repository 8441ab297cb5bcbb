"""The vector core's outcome screen and ends in C (envs/native vehicle_flags, step_ends): each env flagged exactly
when one of its vehicles is by the single core's rule (envs/core.py any_flagged: crashed, battery depleted or outside
its arena box, NaN outside), and each decided env terminated or truncated by episode_outcome's rule."""

from __future__ import annotations

import numpy as np
import pytest

from formation_gym.envs.core import any_flagged
from formation_gym.envs.native._env_step import step_ends, vehicle_flags
from formation_gym.envs.outcome import CRASHED_BIT
from formation_gym.envs.world.states import PACKED_WIDTH

#: Records as the controller's outputs hold the status word: a strided, possibly unaligned uint32 field.
RECORD = np.dtype([("pad", "u1"), ("status", "<u4"), ("other", "<f8")], align=False)


@pytest.mark.parametrize("per_env", [1, 3])
def test_each_env_is_flagged_as_the_single_core_flags_its_vehicles(per_env):
    rng = np.random.default_rng(7)
    count = 40 * per_env
    packed = np.zeros((count, PACKED_WIDTH))
    packed[:, 0:3] = rng.uniform(-1.2, 1.2, (count, 3))
    packed[rng.uniform(size=count) < 0.05, 2] = np.nan
    low, high = np.full((count, 3), -1.0), np.full((count, 3), 1.0)
    records = np.zeros(count, dtype=RECORD)
    records["status"] = np.where(rng.uniform(size=count) < 0.1, CRASHED_BIT | 2, 2)
    depleted = rng.uniform(size=count) < 0.1
    flagged = np.ones(count // per_env, dtype=bool)
    flagged_envs = vehicle_flags(packed, low, high, records["status"], depleted, CRASHED_BIT, flagged)
    for env in range(count // per_env):
        own = slice(env * per_env, (env + 1) * per_env)
        expected = any_flagged(
            packed[own].tolist(), records["status"][own].tolist(), depleted[own].tolist(), low[0].tolist(), high[0].tolist()
        )
        assert flagged[env] == expected, f"env {env}"
    assert 0 < flagged.sum() < len(flagged)  # the draw has both kinds
    assert flagged_envs == flagged.sum()  # it returns how many envs it flagged


def test_the_screen_refuses_arrays_of_another_layout():
    packed, box, depleted = np.zeros((4, PACKED_WIDTH)), np.zeros((4, 3)), np.zeros(4, dtype=bool)
    status = np.zeros(4, dtype=np.uint32)
    with pytest.raises(TypeError, match="status"):
        vehicle_flags(packed, box, box, status.astype(np.int64), depleted, CRASHED_BIT, np.zeros(4, dtype=bool))
    with pytest.raises(TypeError, match="flagged"):
        vehicle_flags(packed, box, box, status, depleted, CRASHED_BIT, np.zeros(3, dtype=bool))
    with pytest.raises(TypeError, match="low"):
        vehicle_flags(packed, box[:3], box, status, depleted, CRASHED_BIT, np.zeros(4, dtype=bool))


def test_the_ends_of_the_decided_envs_follow_the_single_cores_rule():
    rng = np.random.default_rng(11)
    count, limit_s = 200, 9.96
    decided, success = rng.uniform(size=count) < 0.8, rng.uniform(size=count) < 0.2
    time_s = rng.choice([0.5, limit_s - 1e-9, limit_s, 10.0, np.nan], size=count)
    ends = np.ones((3, count), dtype=bool)
    counts = step_ends(decided, success, time_s, limit_s, ends)
    terminated, truncated, ended = ends
    for env in range(count):  # episode_outcome without a vehicle outcome: success first, else the clock
        assert terminated[env] == (decided[env] and success[env]), f"env {env}"
        assert truncated[env] == (decided[env] and not success[env] and time_s[env] >= limit_s), f"env {env}"
        assert ended[env] == (terminated[env] or truncated[env]), f"env {env}"
    assert counts == (decided.sum(), terminated.sum(), truncated.sum())
    assert terminated.any() and truncated.any() and not ended.all()  # the draw has every kind


def test_the_ends_refuse_arrays_of_another_layout():
    flags, time_s = np.zeros(4, dtype=bool), np.zeros(4)
    with pytest.raises(TypeError, match="ends"):
        step_ends(flags, flags, time_s, 1.0, np.zeros((2, 4), dtype=bool))
    with pytest.raises(TypeError, match="success"):
        step_ends(flags, flags[:3], time_s, 1.0, np.zeros((3, 4), dtype=bool))
    with pytest.raises(TypeError, match="time_s"):
        step_ends(flags, flags, time_s.astype(np.float32), 1.0, np.zeros((3, 4), dtype=bool))

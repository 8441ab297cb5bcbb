"""The arguments both native vector envs (single-UAV and formation) take alike: the env count, the autoreset mode
and the per-env seeds, checked once here."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode

from formation_gym.errors import ConfigError


def env_count(num_envs: object) -> int:
    """``num_envs`` checked: an integer >= 1.

    Raises:
        ConfigError: Anything else.
    """
    if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
        raise ConfigError("num_envs", num_envs, "must be an integer >= 1")
    return int(num_envs)


def autoreset_option(value: AutoresetMode | str) -> AutoresetMode:
    """The autoreset mode ``value`` names, NEXT_STEP or SAME_STEP.

    Raises:
        ConfigError: Any other (DISABLED included).
    """
    try:
        mode = AutoresetMode(value)
    except ValueError:
        mode = AutoresetMode.DISABLED
    if mode is AutoresetMode.DISABLED:
        raise ConfigError("autoreset_mode", value, "must be NextStep or SameStep")
    return mode


def env_seeds(seed: int | Sequence[int | None] | None, count: int) -> list[int | None]:
    """Per-env seeds: ``seed + i`` for an int, the list as given, or None for each of the ``count`` envs.

    Raises:
        ConfigError: A list of another length.
    """
    if seed is None:
        return [None] * count
    if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
        return [int(seed) + index for index in range(count)]
    seeds = list(seed)
    if len(seeds) != count:
        raise ConfigError("seed", seed, f"must be an int, None, or a list of {count} seeds")
    return seeds


def reseed(generators: list[np.random.Generator | None], seeds: list[int | None]) -> None:
    """Give env i a new episode generator from ``seeds[i]`` where one is given, or where it has none yet (a
    reset without a seed keeps an env's generator running, as a Gymnasium env does)."""
    for env, seed in enumerate(seeds):
        if seed is not None or generators[env] is None:
            generators[env], _ = seeding.np_random(seed)

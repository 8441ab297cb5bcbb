"""What both native vector envs (single-UAV and formation) share around their :class:`~.vector_core.VectorCore`:
the Gymnasium attributes, each env's episode generator, the NEXT_STEP restarts pending, and reset before step.

A subclass builds its core and its observation layout, calls :meth:`NativeVectorEnv._init_vector`, and
defines :meth:`NativeVectorEnv._reset_envs` (new episodes of some envs, each from its generator).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from formation_gym.envs.vector_core import VectorCore
from formation_gym.envs.vector_options import reseed


class NativeVectorEnv(VectorEnv):
    """The shared part of a native vector env of ``episodes`` envs (module docstring)."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}
    core: VectorCore

    def _init_vector(
        self, core: VectorCore, mode: AutoresetMode, single_observation_space: gym.spaces.Box, rows: int, episodes: int
    ) -> None:
        """Adopt ``core``, flying ``episodes`` envs whose observations and actions are ``rows`` rows (one per env, or
        one per agent of each env), each observation a ``single_observation_space`` and each action the core's."""
        self.core = core
        self.num_envs = rows
        self.metadata = {**self.metadata, "autoreset_mode": mode, "render_fps": core.agent_hz}
        self.autoreset_mode = mode
        self.render_mode = None
        self.single_observation_space = single_observation_space
        self.single_action_space = core.codec.space
        self.observation_space = batch_space(single_observation_space, rows)
        self.action_space = batch_space(self.single_action_space, rows)
        self._generators: list[np.random.Generator | None] = [None] * episodes
        self._pending = np.zeros(episodes, dtype=bool)
        """(episodes,) bool: the env's episode ended last step (NEXT_STEP: it starts again at the next)."""
        self._started = False

    def _reset_envs(self, envs: list[int]) -> None:
        """New episodes of the envs ``envs`` (indices), each from its generator."""
        raise NotImplementedError

    def _reset_every_env(self, seeds: list[int | None]) -> None:
        """Reseed the envs from ``seeds`` (:func:`~.vector_options.reseed`), reset each, none pending."""
        reseed(self._generators, seeds)
        self._reset_envs(list(range(len(self._generators))))
        self._pending = np.zeros(len(self._generators), dtype=bool)
        self._started = True

    def _require_started(self) -> None:
        """Raises EnvClosedError after close and ResetNeeded before the first reset (a step's checks)."""
        self.core.require_open("step()")
        if not self._started:
            raise gym.error.ResetNeeded("call reset() before step()")

    def close_extras(self, **kwargs: Any) -> None:
        self.core.close()

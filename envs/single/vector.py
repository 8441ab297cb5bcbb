"""Native vector envs of the single-UAV tasks: M envs stepped as one (``gym.make_vec(..., vectorization_mode="vector_entry_point")``).

One :class:`~formation_gym.envs.vector_core.VectorCore` holds the M vehicles in
one flight stack; a step is one action write, one call into the C tick loop for
all M vehicles and one observation build for all M rows, then each env's task
verdict (its reward and success) in Python. Each env flies bit for bit as the
single env made with the same arguments and seed.

Gymnasium 1.x semantics: ``reset(seed=s)`` seeds env i with ``s + i`` (a list
seeds each env), observations, rewards, terminations and truncations are
arrays over the envs, and ``info`` is in the vector layout (``info[key]`` an
array over the envs, ``info["_" + key]`` a mask of the envs that carry it).
Autoreset: ``autoreset_mode`` NEXT_STEP (Gymnasium's default: the step after an
env's episode ended returns its reset observation, reward 0, and ignores its
action) or SAME_STEP (the ending step returns the reset observation, the last
one in ``info["final_obs"]`` and its info in ``info["final_info"]``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from formation_gym.envs.arguments import flight_options, split_task_arguments
from formation_gym.envs.core import StepResult
from formation_gym.envs.energy.meter import INFO_KEYS
from formation_gym.envs.observations import ObservationInputs, ObservationLayout
from formation_gym.envs.outcome import collision_info, is_collision, on_ground
from formation_gym.envs.single.env import SingleUAVEnv
from formation_gym.envs.single.task import SingleTask, Target, distance
from formation_gym.envs.vector_core import VectorCore
from formation_gym.envs.world import DEFAULT_EFFECTS
from formation_gym.errors import ConfigError


class SingleUAVVectorEnv(VectorEnv):
    """M copies of a single-UAV env class stepped as one (module docstring).

    Args:
        env_class: A task-bound env class (e.g. :class:`~formation_gym.envs.single.tasks.hover.HoverEnv`).
        num_envs: M >= 1.
        autoreset_mode: NEXT_STEP (default) or SAME_STEP.
        **kwargs: The env class's arguments (its task's and the flight options; ``render_mode`` and
            ``dict_observation`` are not offered), the same for every env.

    Raises:
        ConfigError: On a bad count, mode or argument (and each env's own checks).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self, env_class: type[SingleUAVEnv], num_envs: int, *, autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        **kwargs: Any,
    ) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise ConfigError("num_envs", num_envs, "must be an integer >= 1")
        try:
            mode = AutoresetMode(autoreset_mode)
        except ValueError:
            raise ConfigError("autoreset_mode", autoreset_mode, "must be NextStep or SameStep") from None
        if mode is AutoresetMode.DISABLED:
            raise ConfigError("autoreset_mode", autoreset_mode, "must be NextStep or SameStep")
        for field in ("render_mode", "dict_observation"):
            if kwargs.get(field) not in (None, False):
                raise ConfigError(field, kwargs[field], "is not offered by the vector env (make single envs for it)")
            kwargs.pop(field, None)
        task_class = env_class.task_class
        if task_class is None:
            raise ConfigError("env_class", env_class.__name__, "must be an env class bound to a task class")
        task_kwargs, options = split_task_arguments(task_class, kwargs)
        tasks: list[SingleTask] = [task_class(**task_kwargs) for _ in range(num_envs)]
        self.core = core = VectorCore(tasks, flight_options(env_class.__name__, options), DEFAULT_EFFECTS)
        self.num_envs = num_envs
        self.metadata = {**self.metadata, "autoreset_mode": mode, "render_fps": core.agent_hz}
        self.autoreset_mode = mode
        self.render_mode = None
        self.layout = ObservationLayout()
        self.writer = self.layout.writer(core.stack.world.spec.obstacles)
        self.single_observation_space = self.layout.box_space()
        self.single_action_space = core.codec.space
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._generators: list[np.random.Generator | None] = [None] * num_envs
        self._targets: list[Target | None] = [None] * num_envs
        self._pending = [False] * num_envs
        self._started = False

    # ------------------------------------------------------------------ Gymnasium VectorEnv API
    def reset(
        self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        self.core.require_open("reset()")
        seeds = _seeds(seed, self.num_envs)
        for env in range(self.num_envs):
            if seeds[env] is not None or self._generators[env] is None:
                self._generators[env], _ = seeding.np_random(seeds[env])
            self._reset_env(env)
        self._pending = [False] * self.num_envs
        self._started = True
        count = self.num_envs
        infos = self._infos([None] * count, [self._reset_error(env) for env in range(count)])
        return self._observations(), infos

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        core = self.core
        core.require_open("step()")
        if not self._started:
            raise gym.error.ResetNeeded("call reset() before step()")
        active = [not pending for pending in self._pending]
        core.send(actions, active)
        results = core.advance(active)
        count = self.num_envs
        rewards = np.zeros(count)
        terminations = np.zeros(count, dtype=bool)
        truncations = np.zeros(count, dtype=bool)
        tracking = [0.0] * count
        for env, result in enumerate(results):
            if result is None:  # NEXT_STEP: the episode ended last step; it starts again now
                self._reset_env(env)
                tracking[env] = self._reset_error(env)
                continue
            self._targets[env] = self.core.tasks[env].target(core.time_s[env], result.states)
            rewards[env] = result.verdict.reward
            terminations[env], truncations[env] = result.terminated, result.truncated
            tracking[env] = result.verdict.tracking_error_m
        infos = self._infos(results, tracking)
        ended = [env for env in range(count) if terminations[env] or truncations[env]]
        self._pending = [False] * count
        if self.autoreset_mode is AutoresetMode.NEXT_STEP:
            for env in ended:
                self._pending[env] = True
            return self._observations(), rewards, terminations, truncations, infos
        observations = self._observations()
        if ended:
            final = observations.copy()
            for env in ended:
                self._reset_env(env)
            observations = self._observations()
            infos["final_obs"] = np.empty(count, dtype=object)  # one observation per ended env, None elsewhere
            for env in ended:
                infos["final_obs"][env] = final[env]
            infos["_final_obs"] = np.array([env in ended for env in range(count)])
            infos["final_info"] = {key: value for key, value in infos.items() if not key.startswith(("final", "_final"))}
            infos["_final_info"] = infos["_final_obs"].copy()
        return observations, rewards, terminations, truncations, infos

    def close_extras(self, **kwargs: Any) -> None:
        self.core.close()

    # ------------------------------------------------------------------ internals
    def _reset_env(self, env: int) -> None:
        generator = self._generators[env]
        assert generator is not None
        self.core.reset_env(env, generator)
        self._targets[env] = self.core.tasks[env].target(0.0, self.core.states_of(env))

    def _reset_error(self, env: int) -> float:
        target = self._targets[env]
        assert target is not None
        return distance(target.position, self.core.states_of(env).rows[0])

    def _observations(self) -> np.ndarray:
        core = self.core
        targets = self._targets
        positions = np.array([target.position for target in targets])  # type: ignore[union-attr]
        velocities = np.array([target.velocity for target in targets])  # type: ignore[union-attr]
        inputs = ObservationInputs(core.stack.states.packed, positions, velocities, core.stack.meter.soc, core.tasks[0].origin)
        return self.writer.build(inputs)

    def _infos(self, results: Sequence[StepResult | None], tracking: list[float]) -> dict[str, Any]:
        """The step's (or reset's) ``info`` in the vector layout, the keys of the single env's info."""
        core, count = self.core, self.num_envs
        meter = core.stack.meter
        energy = {"power_w": meter.power_w, "mean_power_w": meter.mean_power_w, "energy_wh": meter.energy_wh,
                  "soc": meter.soc, "voltage_v": meter.voltage_v, "current_a": meter.current_a, "depleted": meter.depleted}
        infos: dict[str, Any] = {key: np.array(energy[key], copy=True) for key in INFO_KEYS}
        collisions = np.empty(count, dtype=object)
        outcome = np.empty(count, dtype=object)
        completion = np.empty(count, dtype=object)
        progress, success, grounded = np.zeros(count), np.zeros(count, dtype=bool), np.zeros(count, dtype=bool)
        status = core.stack.status.astype(np.int64)
        for env, result in enumerate(results):
            collisions[env] = []
            if result is None:
                continue
            events = result.collisions
            collisions[env] = [collision_info(event) for event in events if is_collision(event)] if events else []
            grounded[env] = on_ground(events, 0) if events else False
            progress[env], success[env] = result.verdict.progress, result.verdict.success
            outcome[env] = None if result.outcome is None else result.outcome.value
            done = core.completion(env, result)
            if done is not None:
                completion[env] = {"time_s": done[0], "energy_wh": done[1][0]}
        infos.update(
            time_s=np.array(core.time_s), collisions=collisions, on_ground=grounded, progress=progress,
            tracking_error_m=np.array(tracking), is_success=success, outcome=outcome, firmware_status=status,
            completion=completion,
        )
        mask = np.ones(count, dtype=bool)
        for key in list(infos):
            infos[f"_{key}"] = mask
        return infos


def _seeds(seed: int | Sequence[int | None] | None, count: int) -> list[int | None]:
    """Per-env seeds: ``seed + i`` for an int, the list as given, or None for each."""
    if seed is None:
        return [None] * count
    if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
        return [int(seed) + index for index in range(count)]
    seeds = list(seed)
    if len(seeds) != count:
        raise ConfigError("seed", seed, f"must be an int, None, or a list of {count} seeds")
    return seeds


def vector_entry_point(env_class: type[SingleUAVEnv]):
    """The ``vector_entry_point`` of a single-UAV id: ``make(num_envs=M, **kwargs)`` -> a :class:`SingleUAVVectorEnv`."""

    def make(num_envs: int = 1, **kwargs: Any) -> SingleUAVVectorEnv:
        return SingleUAVVectorEnv(env_class, num_envs, **kwargs)

    make.__doc__ = f"M {env_class.__name__} envs stepped as one (keyword arguments as its env card)."
    return make

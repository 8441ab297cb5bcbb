"""Native vector envs of the single-UAV tasks: M envs stepped as one (``gym.make_vec(..., vectorization_mode="vector_entry_point")``).

One :class:`~formation_gym.envs.vector_core.VectorCore` holds the M vehicles in
one flight stack; a step is one action write, one call into the C tick loop for
all M vehicles, the task verdicts of the envs to which nothing happened in one
pass over arrays (the task kind's :class:`~formation_gym.envs.single.task.TaskBatch`;
the other envs are judged by their own tasks), their targets at once and one
observation build for all M rows. Each env flies bit for bit as the single env
made with the same arguments and seed.

Gymnasium 1.x semantics: ``reset(seed=s)`` seeds env i with ``s + i`` (a list
seeds each env), observations, rewards, terminations and truncations are
arrays over the envs, and ``info`` is in the vector layout (``info[key]`` an
array over the envs, ``info["_" + key]`` a mask of the envs that carry it: every env carries every key, so
the masks are one read-only array of True). The entries that nothing set on a step (no collisions, not on
the ground, no outcome or completion) are likewise shared read-only arrays; a step that sets one makes it anew.
Autoreset: ``autoreset_mode`` NEXT_STEP (Gymnasium's default: the step after an
env's episode ended returns its reset observation, reward 0, and ignores its
action) or SAME_STEP (the ending step returns the reset observation, the last
one in ``info["final_obs"]`` and its info in ``info["final_info"]``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode

from formation_gym.arrays import read_only
from formation_gym.envs.arguments import flight_options, split_task_arguments
from formation_gym.envs.energy.meter import INFO_KEYS
from formation_gym.envs.native._env_step import MeterColumns
from formation_gym.envs.observations import ObservationInputs, ObservationLayout
from formation_gym.envs.outcome import Outcome, collision_info, is_collision, on_ground
from formation_gym.envs.single.env import SingleUAVEnv
from formation_gym.envs.single.task import SingleTask, StepBatch, distances
from formation_gym.envs.vector_core import VectorCore, VectorStep
from formation_gym.envs.vector_env import NativeVectorEnv
from formation_gym.envs.vector_options import autoreset_option, env_count, env_seeds
from formation_gym.envs.world import DEFAULT_EFFECTS
from formation_gym.errors import ConfigError


#: The keys of ``info`` after the energy entries (:data:`~formation_gym.envs.energy.meter.INFO_KEYS`), in order.
STEP_INFO_KEYS = (
    "time_s", "collisions", "on_ground", "progress", "tracking_error_m", "is_success", "outcome", "firmware_status",
    "completion",
)
#: Every ``info`` key that carries an entry, in order.
ENTRY_KEYS = (*INFO_KEYS, *STEP_INFO_KEYS)
#: The mask key ``"_" + key`` of every ``info`` key.
MASK_KEYS = tuple(f"_{key}" for key in ENTRY_KEYS)


class SingleUAVVectorEnv(NativeVectorEnv):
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

    def __init__(
        self, env_class: type[SingleUAVEnv], num_envs: int, *, autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        **kwargs: Any,
    ) -> None:
        num_envs = env_count(num_envs)
        mode = autoreset_option(autoreset_mode)
        for field in ("render_mode", "dict_observation"):
            if kwargs.get(field) not in (None, False):
                raise ConfigError(field, kwargs[field], "is not offered by the vector env (make single envs for it)")
            kwargs.pop(field, None)
        task_class = env_class.task_class
        if task_class is None:
            raise ConfigError("env_class", env_class.__name__, "must be an env class bound to a task class")
        task_kwargs, options = split_task_arguments(task_class, kwargs)
        tasks: list[SingleTask] = [task_class(**task_kwargs) for _ in range(num_envs)]
        self.batch = task_class.batch_class(tasks)
        core = VectorCore(tasks, flight_options(env_class.__name__, options), DEFAULT_EFFECTS, self.batch)
        self.layout = ObservationLayout()
        self.writer = self.layout.writer(core.stack.world.spec.obstacles)
        self._init_vector(core, mode, self.layout.box_space(), rows=num_envs, episodes=num_envs)
        self._target_position = self._target_velocity = np.zeros((num_envs, 3))  # each env's target, world ENU m, m/s
        no_collisions = np.empty(num_envs, dtype=object)
        no_collisions.fill(())  # () for each env (immutable, so shared)
        self._no_collisions = read_only(no_collisions)
        self._none = read_only(np.empty(num_envs, dtype=object))
        """No env's outcome or completion (None each)."""
        self._nowhere = read_only(np.zeros(num_envs, dtype=bool))
        """No env on the ground."""
        meter = core.stack.meter
        self._meter_columns = MeterColumns(
            meter.power_w, meter.energy_j, meter.step_start_j, meter.soc, meter.voltage_v, meter.current_a, meter.depleted
        )
        """The meter's arrays (updated in place, never replaced), held, read into the energy entries of ``info``."""
        every_env = read_only(np.ones(num_envs, dtype=bool))
        self._layout = {**dict.fromkeys(ENTRY_KEYS), **dict.fromkeys(MASK_KEYS, every_env)}
        """An ``info`` with every key in order, its entries None and every key's mask set: every env carries every
        key (one read-only array, shared by every step). A step's ``info`` is a copy with the entries filled in
        (the copy is made at its full size at once)."""

    # ------------------------------------------------------------------ Gymnasium VectorEnv API
    def reset(
        self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        self.core.require_open("reset()")
        self._reset_every_env(env_seeds(seed, self.num_envs))
        self._update_targets()
        infos = self._infos(None, self._reset_errors(np.arange(self.num_envs)))
        return self._observations(), infos

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        self._require_started()
        core = self.core
        starting = self._pending.nonzero()[0]  # NEXT_STEP: their episode ended last step; it starts again now
        active = ~self._pending
        core.send(actions, active)
        step = core.advance(active)
        verdicts = step.verdicts
        if starting.size:
            self._reset_envs(starting.tolist())
        self._update_targets()
        tracking = verdicts.tracking_error_m
        if starting.size:
            tracking[starting] = self._reset_errors(starting)
        infos = self._infos(step, tracking)
        rewards, terminations, truncations, ended = verdicts.reward, step.terminated, step.truncated, step.ended
        if self.autoreset_mode is AutoresetMode.NEXT_STEP:
            self._pending = ended
            return self._observations(), rewards, terminations, truncations, infos
        observations = self._observations()
        if step.ended_count:
            final = observations
            ending = ended.nonzero()[0].tolist()
            self._reset_envs(ending)
            self._update_targets()
            observations = self._observations()
            infos["final_obs"] = np.empty(self.num_envs, dtype=object)  # one observation per ended env, None elsewhere
            for env in ending:
                infos["final_obs"][env] = final[env]
            infos["_final_obs"] = ended
            infos["final_info"] = {key: value for key, value in infos.items() if not key.startswith(("final", "_final"))}
            infos["_final_info"] = ended.copy()
        return observations, rewards, terminations, truncations, infos

    # ------------------------------------------------------------------ internals
    def _reset_envs(self, envs: list[int]) -> None:
        self.core.reset_envs(envs, [self._generators[env] for env in envs])

    def _update_targets(self) -> None:
        """Each env's target now (its task's, at its time)."""
        core = self.core
        self._target_position, self._target_velocity = self.batch.targets(core.time_s, core.stack.states)

    def _reset_errors(self, envs: np.ndarray) -> np.ndarray:
        """(K,) distances of the (K,) ``envs``' vehicles from their targets, m (just after their reset)."""
        return distances(self._target_position[envs], self.core.stack.states.packed[envs, 0:3])

    def _observations(self) -> np.ndarray:
        core = self.core
        stack = core.stack
        inputs = ObservationInputs(
            stack.states.packed, self._target_position, self._target_velocity, stack.meter.soc, core.tasks[0].origin
        )
        return self.writer.build(inputs)

    def _infos(self, step: VectorStep | None, tracking: np.ndarray) -> dict[str, Any]:
        """The step's (or reset's, ``step`` None) ``info`` in the vector layout, the keys of the single env's info;
        ``tracking``: each env's tracking error, m."""
        core, count = self.core, self.num_envs
        # Fresh copies of the meter's entries (it updates its arrays in place), the arithmetic of its properties.
        values, depleted = np.empty((6, count)), np.empty(count, dtype=bool)
        self._meter_columns.write(values, depleted, core.stack.meter.step_duration_s)
        collisions, grounded, outcome, completion = self._no_collisions, self._nowhere, self._none, self._none
        verdicts = StepBatch.undecided(count) if step is None else step.verdicts
        if step is not None:
            if step.results or step.grounded:
                collisions, grounded = self._no_collisions.copy(), np.zeros(count, dtype=bool)
            for env, result in step.results.items():  # the envs judged on their own: any contact events are theirs
                events = result.collisions
                if events:
                    collisions[env] = tuple(collision_info(event) for event in events if is_collision(event))
                    grounded[env] = on_ground(events, 0)
            if step.grounded:  # the envs the batch decided on the ground (no collision among their contacts)
                grounded[step.grounded] = True
            if step.ended_count:
                outcome, completion = np.empty(count, dtype=object), np.empty(count, dtype=object)
            for env in step.ended.nonzero()[0].tolist() if step.ended_count else ():
                ending = step.outcomes[env]
                outcome[env] = ending.value
                if ending is Outcome.SUCCESS:
                    result = step.results.get(env)
                    time_s, energy_wh = core.completion(env, None if result is None else result.verdict)
                    completion[env] = {"time_s": time_s, "energy_wh": energy_wh[0]}
        infos: dict[str, Any] = self._layout.copy()
        infos.update(zip(ENTRY_KEYS, (
            *values, depleted, core.time_s.copy(), collisions, grounded, verdicts.progress, tracking, verdicts.success,
            outcome, core.stack.status.astype(np.int64), completion,
        )))
        return infos


def vector_entry_point(env_class: type[SingleUAVEnv]):
    """The ``vector_entry_point`` of a single-UAV id: ``make(num_envs=M, **kwargs)`` -> a :class:`SingleUAVVectorEnv`."""

    def make(num_envs: int = 1, **kwargs: Any) -> SingleUAVVectorEnv:
        return SingleUAVVectorEnv(env_class, num_envs, **kwargs)

    make.__doc__ = f"M {env_class.__name__} envs stepped as one (keyword arguments as its env card)."
    return make

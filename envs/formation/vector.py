"""The formation vector env: M copies of a formation env flown as one batch, for parameter-shared training.

``formation_gym.make_parallel_vec(id, num_envs=M, **kwargs)`` gives a Gymnasium
:class:`~gymnasium.vector.VectorEnv` whose batch is agents x envs: with n agents
per env, row ``r = e * n + a`` is agent ``a`` ("uav_a") of env ``e`` (env-major),
so one policy acts for every agent of every env. A step takes the (M n, k)
actions and returns the (M n, size) observations and (M n,) rewards,
terminations and truncations; ``info`` is in Gymnasium's vector layout over the
rows (``info[key]`` an array over the M n rows, ``info["_" + key]`` a mask of
the rows that carry it), with the keys of the formation env's per-agent info.
:attr:`FormationVectorEnv.num_envs` is the number of rows (M n, the batch
size); :attr:`FormationVectorEnv.num_formations` is M.

One :class:`~formation_gym.envs.vector_core.VectorCore` flies the M n vehicles
in one flight stack, each env's n vehicles one vehicle group of the world
(:class:`~formation_gym.envs.world.World`'s ``group_size``): the vehicles of an
env touch each other, feel each other's downwash and are measured for
separation, those of different envs never. A step is one action write, one call
into the C tick loop for every vehicle, then each env's verdict by its own task
and its observations, rewards and infos by the formation env's own code
(:class:`~formation_gym.envs.formation.base.TeamReadout`): each env flies bit
for bit as the formation env made alone with the same arguments and seed
(tested through autoresets, with collisions). Episodes are the formation env's
(one episode for the whole team: the n rows of an env end together).

Gymnasium 1.x semantics, per env: ``reset(seed=s)`` seeds env e with ``s + e``
(a list of M seeds seeds each env; a list of M n, one per row as
stable-baselines3 hands them, seeds each env with its first row's).
``autoreset_mode`` NEXT_STEP (default: the step after an env's episode ended
returns its reset observations and infos, reward 0, not ended, and ignores its
actions) or SAME_STEP (the ending step returns the reset observations, the last
ones in ``info["final_obs"]`` (one per row, None elsewhere) and the step's info
in ``info["final_info"]``; ``info`` itself stays the step's).

Backend: the analytic one (the default here). ``backend="pybullet"`` is refused
with a ConfigError: Bullet's 32-bit collision filter groups cannot keep many
envs' vehicles apart while those of each env collide, and a filter per pair of
vehicles of different envs did not fly each env bit for bit as alone (the world
README, "Vehicle groups"). Wind is refused as in every vector env (one wind
field would be shared by every env); ``render_mode`` is not offered.
"""

from __future__ import annotations

import dataclasses
import operator
from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode

from formation_gym.envs.arguments import flight_options, split_task_arguments
from formation_gym.envs.core import StepResult, enum_option
from formation_gym.envs.formation.base import FormationEnv, TeamReadout, check_team_options
from formation_gym.envs.formation.observations import FormationLayout
from formation_gym.envs.formation.tasks import FormationTask, Verdict
from formation_gym.envs.outcome import Outcome
from formation_gym.envs.vector_core import OwnTaskJudging, VectorCore
from formation_gym.envs.vector_env import NativeVectorEnv
from formation_gym.envs.vector_options import autoreset_option, env_count, env_seeds
from formation_gym.envs.world import DEFAULT_FORMATION_EFFECTS, Backend
from formation_gym.errors import ConfigError

#: Why the formation vector env refuses pybullet (its ConfigError's reason).
PYBULLET_REFUSAL = (
    "the formation vector env flies on backend='analytic' only: Bullet's 32-bit collision filter groups cannot keep "
    "many envs' vehicles apart while those of each env collide, and a filter per pair of vehicles of different envs "
    "does not fly each env bit for bit as alone"
)


class TeamVerdicts:
    """The verdicts of one step of M formation envs: none decided by a batch, each env's put by its own task."""

    def __init__(self, count: int) -> None:
        self.success = np.zeros(count, dtype=bool)
        self.decided = np.zeros(count, dtype=bool)
        self.verdicts: list[Verdict | None] = [None] * count

    def put(self, env: int, verdict: Verdict) -> None:
        self.verdicts[env] = verdict
        self.success[env] = bool(verdict.success)


#: FormationEnv's own keywords (observation, reward mix, step limit) with its defaults: declared there once.
#: (The function's own keyword defaults, not its composed signature, which adds the flight options.)
TEAM_KEYWORDS: dict[str, Any] = dict(FormationEnv.__init__.__kwdefaults__)


class TeamBatch(OwnTaskJudging):
    """The :class:`~formation_gym.envs.vector_core.VerdictBatch` of formation tasks: it decides no env, so each
    env is judged by its own task (a team's verdict reads its own step trace, for the completion tick).

    Args:
        tasks: The M tasks, env by env.
    """

    def evaluate(self, time_s: np.ndarray, packed: np.ndarray, quiet: np.ndarray, grounded: np.ndarray) -> TeamVerdicts:
        return TeamVerdicts(len(time_s))


class FormationVectorEnv(NativeVectorEnv):
    """M copies of a formation env class flown as one batch of agents x envs (module docstring).

    Args:
        env_class: A task-bound formation env class (e.g.
            :class:`~formation_gym.envs.formation.formation_swap_v0.FormationSwapEnv`).
        num_envs: M >= 1, the formation envs (the batch has M n rows).
        autoreset_mode: NEXT_STEP (default) or SAME_STEP.
        **kwargs: The env class's arguments, the same for every env: :data:`TEAM_KEYWORDS` (with
            :class:`~formation_gym.envs.formation.base.FormationEnv`'s defaults), the task's arguments and the
            flight options (``backend`` defaults to "analytic" here, the only one offered; ``render_mode`` is not
            offered).

    Raises:
        ConfigError: On a bad count, mode or argument, ``backend="pybullet"``, wind (and each env's own checks).
    """

    def __init__(
        self,
        env_class: type[FormationEnv],
        num_envs: int,
        *,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        **kwargs: Any,
    ) -> None:
        team = {name: kwargs.pop(name, default) for name, default in TEAM_KEYWORDS.items()}
        observation_mode, neighbours, comm_range_m = team["observation_mode"], team["neighbours"], team["comm_range_m"]
        team_weight, collision_penalty, max_cycles = team["team_weight"], team["collision_penalty"], team["max_cycles"]
        num_envs = env_count(num_envs)
        mode = autoreset_option(autoreset_mode)
        if kwargs.get("render_mode") is not None:
            raise ConfigError("render_mode", kwargs["render_mode"], "is not offered by the vector env (make one env for it)")
        kwargs.pop("render_mode", None)
        if enum_option(Backend, "backend", kwargs.setdefault("backend", Backend.ANALYTIC)) is not Backend.ANALYTIC:
            raise ConfigError("backend", kwargs["backend"], PYBULLET_REFUSAL)
        neighbour_mode = check_team_options(observation_mode, team_weight, collision_penalty, max_cycles)
        task_class = env_class.task_class
        if task_class is None:
            raise ConfigError("env_class", env_class.__name__, "must be a formation env class bound to a task class")
        task_kwargs, options = split_task_arguments(task_class, kwargs)
        tasks: list[FormationTask] = [task_class(**task_kwargs) for _ in range(num_envs)]
        flight = flight_options(env_class.__name__, options)
        core = VectorCore(tasks, flight, DEFAULT_FORMATION_EFFECTS, TeamBatch(tasks))
        per_env = core.per_env
        self.num_formations = num_envs
        """M, the formation envs."""
        self.agents_per_env = per_env
        """n, the agents of each env (rows ``e * n .. e * n + n - 1`` are env e's)."""
        self.max_cycles = max_cycles
        self.layout = FormationLayout(per_env, neighbour_mode, neighbours, comm_range_m, tasks[0].features)
        writer = self.layout.writer(core.stack.world.spec.obstacles)
        self.readouts = [TeamReadout(task, writer, float(team_weight), float(collision_penalty)) for task in tasks]
        """Each env's readout (its task's view, observations, rewards and infos, as a formation env's)."""
        self._steps = np.zeros(num_envs, dtype=np.int64)
        """(M,) agent steps since each env's reset (for ``max_cycles``)."""
        self._init_vector(core, mode, self.layout.box_space(), rows=num_envs * per_env, episodes=num_envs)

    # ------------------------------------------------------------------ Gymnasium VectorEnv API
    def reset(
        self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        self.core.require_open("reset()")
        self._reset_every_env(self._env_seeds(seed))
        count = self.num_formations
        energy = self.core.stack.meter.infos()
        blocks, infos = zip(*(self._start(env, energy) for env in range(count)))
        return np.concatenate(blocks), vector_infos([info for block in infos for info in block])

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        self._require_started()
        core = self.core
        starting = self._pending  # NEXT_STEP: their episode ended last step; it starts again now
        active = ~starting
        core.send(actions, active)
        step = core.advance(active)
        self._steps += active
        self._reset_envs(np.flatnonzero(starting).tolist())
        energy = core.stack.meter.infos()
        separations = core.stack.run_min_separation_m
        per_env, count = self.agents_per_env, self.num_formations
        blocks: list[np.ndarray] = []
        rows: list[dict[str, Any]] = []
        rewards = np.zeros((count, per_env))
        ended = np.zeros(count, dtype=bool)
        terminated = np.zeros(count, dtype=bool)
        for env in range(count):
            if starting[env]:
                block, infos = self._start(env, energy)
            else:
                result = self._limited(env, step.results[env])
                terminated[env], ended[env] = result.terminated, result.terminated or result.truncated
                window = slice(env * per_env, (env + 1) * per_env)
                completion = core.completion(env, result.verdict) if result.outcome is Outcome.SUCCESS else None
                block, reward, infos = self.readouts[env].advance(
                    result, float(core.time_s[env]), core.stack.meter.soc[window], energy[window],
                    float(separations[env]), completion,
                )
                rewards[env] = reward
            blocks.append(block)
            rows.extend(infos)
        observations, infos = np.concatenate(blocks), vector_infos(rows)
        terminations = np.repeat(terminated, per_env)
        truncations = np.repeat(ended & ~terminated, per_env)
        if self.autoreset_mode is AutoresetMode.NEXT_STEP:
            self._pending = ended
            return observations, rewards.ravel(), terminations, truncations, infos
        self._pending = np.zeros(count, dtype=bool)
        if ended.any():
            final = observations
            observations = observations.copy()
            restarted = np.flatnonzero(ended).tolist()
            self._reset_envs(restarted)
            energy = core.stack.meter.infos()
            for env in restarted:
                observations[env * per_env : (env + 1) * per_env] = self._start(env, energy)[0]
            ended_rows = np.repeat(ended, per_env)
            infos["final_obs"] = np.empty(self.num_envs, dtype=object)  # one observation per row of an ended env
            for row in np.flatnonzero(ended_rows).tolist():
                infos["final_obs"][row] = final[row]
            infos["_final_obs"] = ended_rows
            step_keys = [key for key in infos if not key.startswith(("final", "_final"))]
            infos["final_info"] = {key: infos[key] for key in step_keys}
            infos["_final_info"] = ended_rows.copy()
        return observations, rewards.ravel(), terminations, truncations, infos

    # ------------------------------------------------------------------ internals
    def _env_seeds(self, seed: int | Sequence[int | None] | None) -> list[int | None]:
        """Each env's seed: ``seed + e`` for an int, a list of M as given, or each env's first row's of a list of
        one per row.

        Raises:
            ConfigError: A list of another length.
        """
        if isinstance(seed, Sequence) and len(seed) == self.num_envs:  # one per row (n >= 2: never one per env)
            seed = list(seed)[:: self.agents_per_env]
        return env_seeds(seed, self.num_formations)

    def _reset_envs(self, envs: list[int]) -> None:
        """New episodes of the envs ``envs`` from their generators (their vehicles, firmware, batteries; their step
        counts)."""
        self.core.reset_envs(envs, [self._generators[env] for env in envs])
        self._steps[envs] = 0

    def _start(self, env: int, energy: list[dict[str, Any]]) -> tuple[np.ndarray, list[dict[str, Any]]]:
        """Env ``env``'s observations and agents' infos just after its reset, from the meter's ``energy`` entries
        of every vehicle (as the formation env's ``reset`` returns them)."""
        core, per_env = self.core, self.agents_per_env
        window = slice(env * per_env, (env + 1) * per_env)
        separation = core.stack.world.min_separation_m[env]
        return self.readouts[env].start(
            core.states_of(env), core.stack.meter.soc[window], energy[window], float(separation),
            core.stack.status[window].tolist(),
        )

    def _limited(self, env: int, result: StepResult) -> StepResult:
        """``result`` truncated at ``max_cycles`` steps, as the formation env truncates (an episode the step did
        not end otherwise ends at the time limit's outcome)."""
        if self.max_cycles is None or result.terminated or result.truncated or self._steps[env] < self.max_cycles:
            return result
        return dataclasses.replace(result, outcome=Outcome.TIME_LIMIT, terminated=False, truncated=True)


def vector_infos(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """One info dict per row in Gymnasium's vector layout: per key an array over the rows (bool, int64 or float64
    where every row's value is one, else an object array; rows without the key read None there) and its mask
    ``"_" + key``."""
    keys = list(rows[0])
    table = _same_keys_table(rows, keys)
    if table is not None:  # the usual case: every row has the same keys; one tuple of values per key
        everywhere = np.ones(len(rows), dtype=bool)
        infos: dict[str, Any] = {}
        for key, values in zip(keys, zip(*table)):
            infos[key] = column(values)
            infos[f"_{key}"] = everywhere
        return infos
    keys = list(dict.fromkeys(key for row in rows for key in row))
    infos = {}
    for key in keys:
        infos[key] = column([row.get(key) for row in rows])
        infos[f"_{key}"] = np.array([key in row for row in rows])
    return infos


def _same_keys_table(rows: list[dict[str, Any]], keys: list[str]) -> list[tuple[Any, ...]] | None:
    """Each row's values of ``keys``, in their order, when every row has exactly those keys (else None): a row with
    each of them and as many entries has no other."""
    if any(len(row) != len(keys) for row in rows):
        return None
    getter = operator.itemgetter(*keys)
    try:
        table = [getter(row) for row in rows]
    except KeyError:
        return None
    return table if len(keys) > 1 else [(value,) for value in table]


def column(values: Sequence[Any]) -> np.ndarray:
    """``values`` as an array: bool, int64 or float64 where every value is of that kind, else an object array."""
    kinds = set(map(type, values))
    if kinds <= {bool, np.bool_}:
        return np.array(values, dtype=bool)
    if kinds <= {int, np.int64}:
        return np.array(values, dtype=np.int64)
    if kinds <= {float, np.float64}:
        return np.array(values, dtype=np.float64)
    return np.fromiter(values, dtype=object, count=len(values))

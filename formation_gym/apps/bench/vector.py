"""``formation-gym bench vector``: env steps/s of the native vector envs against the single pybullet env.

Cases: ``single_pybullet`` (one Hover-v0 env, the reference, measured in the same
run) and ``vector_<backend>_<M>`` for M = 1, 16, 64, 256 envs on the pybullet and
analytic backends (``gym.make_vec(..., vectorization_mode="vector_entry_point")``),
each flying the same slow climb in the default world, all envs reset together at
the task's horizon. A vector env's figure counts env steps (M per call); its
``ratio`` is over the single env's. The formation cases: ``formation_analytic``
(one FormationSwap-v0 env of 4 agents on the analytic backend) and
``formation_vector_analytic_16`` (16 of them as one formation vector env,
``formation_gym.make_parallel_vec``; its ratio is over ``formation_analytic``),
each agent flying the same climb; a formation env step is one team step. Both run on one thread (one process, no worker
pool), so the ratio is per core. The repeats are interleaved, so each case and its
reference see the same machine load, and each repeat of a case lasts at least
:data:`MIN_SECONDS` (a fast case flies its calls again until it does).
"""

from __future__ import annotations

import argparse
import functools

import gymnasium as gym
import numpy as np

import formation_gym  # (registers the ids; the formation envs: make_parallel, make_parallel_vec)
from formation_gym.apps.bench.env import CLIMB_ACTION
from formation_gym.apps.bench.timing import BenchRecord, emit, interleaved_rates

BENCH = "vector"
ENV_ID = "formation_gym/Hover-v0"
FORMATION_ID = "formation_gym/FormationSwap-v0"
FORMATION_AGENTS, FORMATION_COUNT = 4, 16
COUNTS = (1, 16, 64, 256)
#: The least time of one repeat of a case, s (a tenth of it with ``--quick``).
MIN_SECONDS = 0.1
BACKENDS = ("pybullet", "analytic")


def _single_steps(env: gym.Env, count: int) -> None:
    env.reset(seed=0)
    for _ in range(count):
        _, _, terminated, truncated, _ = env.step(CLIMB_ACTION)
        if terminated or truncated:
            env.reset(seed=0)


def _formation_steps(env, count: int) -> None:
    env.reset(seed=0)
    for _ in range(count):
        env.step({agent: CLIMB_ACTION for agent in env.agents})
        if not env.agents:
            env.reset(seed=0)


def _vector_steps(env: gym.vector.VectorEnv, calls: int) -> None:
    """``calls`` steps of every env (reset once, before the timing: each env autoresets at its horizon)."""
    actions = np.repeat(CLIMB_ACTION[None, :], env.num_envs, axis=0)
    for _ in range(calls):
        env.step(actions)


def main(args: argparse.Namespace) -> int:
    """Print the vector bench as JSON lines."""
    steps = 50 if args.quick else 250
    counts = COUNTS[:3] if args.quick else COUNTS
    single = gym.make(ENV_ID)
    vectors = {
        (backend, count): gym.make_vec(ENV_ID, num_envs=count, vectorization_mode="vector_entry_point", backend=backend)
        for backend in BACKENDS for count in counts
    }
    formation = formation_gym.make_parallel(FORMATION_ID, num_agents=FORMATION_AGENTS, backend="analytic")
    formations = formation_gym.make_parallel_vec(FORMATION_ID, num_envs=FORMATION_COUNT, num_agents=FORMATION_AGENTS)
    try:
        formations.reset(seed=0)
        calls = max(10, 4 * steps // FORMATION_COUNT)
        cases = {
            "single_pybullet": (functools.partial(_single_steps, single, steps), steps),
            "formation_analytic": (functools.partial(_formation_steps, formation, steps), steps),
            f"formation_vector_analytic_{FORMATION_COUNT}": (
                functools.partial(_vector_steps, formations, calls), calls * FORMATION_COUNT
            ),
        }
        for (backend, count), env in vectors.items():
            env.reset(seed=0)
            calls = max(10, 4 * steps // count)
            cases[f"vector_{backend}_{count}"] = (functools.partial(_vector_steps, env, calls), calls * count)
        rates = interleaved_rates(cases, repeats=args.repeats, min_seconds=MIN_SECONDS / 10 if args.quick else MIN_SECONDS)
    finally:
        single.close()
        formation.close()
        formations.close()
        for env in vectors.values():
            env.close()
    reference = BenchRecord(BENCH, "single_pybullet", "env_steps/s", rates["single_pybullet"])
    team = BenchRecord(BENCH, "formation_analytic", "env_steps/s", rates["formation_analytic"])
    records = [reference, team] + [
        BenchRecord(BENCH, name, "env_steps/s", samples).compared_to(team if name.startswith("formation") else reference)
        for name, samples in rates.items() if name not in ("single_pybullet", "formation_analytic")
    ]
    emit(records)
    return 0

"""``formation-gym bench vector``: env steps/s of the native vector envs against the single pybullet env.

Cases: ``single_pybullet`` (one Hover-v0 env, the reference, measured in the same
run) and ``vector_<backend>_<M>`` for M = 1, 16, 64, 256 envs on the pybullet and
analytic backends (``gym.make_vec(..., vectorization_mode="vector_entry_point")``),
each flying the same slow climb in the default world, all envs reset together at
the task's horizon. A vector env's figure counts env steps (M per call); its
``ratio`` is over the single env's. Both run on one thread (one process, no worker
pool), so the ratio is per core. The repeats are interleaved, so each case and its
reference see the same machine load.
"""

from __future__ import annotations

import argparse
import functools

import gymnasium as gym
import numpy as np

import formation_gym  # noqa: F401  (registers the ids)
from formation_gym.apps.bench.env import CLIMB_ACTION
from formation_gym.apps.bench.timing import BenchRecord, emit, interleaved_rates

BENCH = "vector"
ENV_ID = "formation_gym/Hover-v0"
COUNTS = (1, 16, 64, 256)
BACKENDS = ("pybullet", "analytic")


def _single_steps(env: gym.Env, count: int) -> None:
    env.reset(seed=0)
    for _ in range(count):
        _, _, terminated, truncated, _ = env.step(CLIMB_ACTION)
        if terminated or truncated:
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
    try:
        cases = {"single_pybullet": (functools.partial(_single_steps, single, steps), steps)}
        for (backend, count), env in vectors.items():
            env.reset(seed=0)
            calls = max(10, 4 * steps // count)
            cases[f"vector_{backend}_{count}"] = (functools.partial(_vector_steps, env, calls), calls * count)
        rates = interleaved_rates(cases, repeats=args.repeats)
    finally:
        single.close()
        for env in vectors.values():
            env.close()
    reference = BenchRecord(BENCH, "single_pybullet", "env_steps/s", rates["single_pybullet"])
    records = [reference] + [
        BenchRecord(BENCH, name, "env_steps/s", samples).compared_to(reference) for name, samples in rates.items() if name != "single_pybullet"
    ]
    emit(records)
    return 0

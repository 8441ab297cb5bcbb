"""``formation-gym bench multi``: formation env steps/s and real-time factor for 2, 4, 8 and 16 UAVs.

Cases, for each N, on ``formation_swap_v0`` (velocity actions, all zero: every UAV holds its
start; downwash on, firmware and energy meter in the loop, 25 Hz agent, 250 Hz controller):

* ``stack_<N>uav``: the bare flight-stack tick loop of the same env (:meth:`FlightStack.run`, the
  held commands marked fresh each step as the env's are, so no failsafe starts), counted in agent
  steps (10 ticks each): the same-run reference.
* ``env_<N>uav``: :meth:`FormationEnv.step` for all N agents; ``ratio`` is env / stack.
  ``real_time_factor`` is simulated over wall time (steps/s / 25 Hz). ``gpd_rtf`` is
  gym-pybullet-drones' MultiHoverAviary on this machine class (REFERENCES.md: 2,566 / 1,343 /
  744 env steps/s at 30 Hz for 2 / 4 / 8 drones; not measured for 16) and ``rtf_over_gpd``
  our real-time factor over it; ``gpd_rtf_scaled`` is that figure scaled to this machine by the
  ratio of the raw pybullet limit for one quad (``limit_1quad_<N>uav``, timed interleaved with the
  fleet's cases) to the published machine's (:func:`~formation_gym.benchmarking.published_scaled`),
  and ``rtf_over_gpd_scaled`` ours over it (the issue's target is >= 2).
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

from formation_gym.benchmarking import BenchRecord, emit, interleaved_rates, published_scaled
from formation_gym.envs.formation import formation_swap_v0
from formation_gym.envs.world.bench import _RawClient
from formation_gym.vehicles import load_vehicle

BENCH = "multi"
FLEET_SIZES = (2, 4, 8, 16)

#: gym-pybullet-drones MultiHoverAviary env steps/s at 30 Hz (REFERENCES.md), by number of drones.
GPD_STEPS_PER_S = {2: 2566.0, 4: 1343.0, 8: 744.0}
GPD_AGENT_HZ = 30.0

#: Simulated time allowed per bench episode, s (long enough that no repeat is truncated).
BENCH_TIME_LIMIT_S = 600.0


def fleet_records(count: int, steps: int, repeats: int) -> list[BenchRecord]:
    """The limit, stack and env cases for a fleet of ``count`` UAVs, their repeats interleaved (shared machines
    drift): ``limit_1quad_<N>uav`` (the raw pybullet limit for one quad, steps/s), ``stack_<N>uav``, ``env_<N>uav``."""
    env = formation_swap_v0.parallel_env(num_agents=count, time_limit_s=BENCH_TIME_LIMIT_S)
    env.reset(seed=0)
    actions = {agent: np.zeros(env.action_space(agent).shape, dtype=np.float32) for agent in env.agents}
    ticks = env.ticks_per_step
    raw = _RawClient(load_vehicle(), 1)

    def stack_steps() -> None:
        for _ in range(steps):
            env.stack.controller.mark_fresh()  # a fresh packet per step, as the env sends: no failsafe
            env.stack.run(ticks)

    def env_steps() -> None:
        for _ in range(steps):
            if not env.agents:
                env.reset()
            env.step(actions)

    env_steps()  # arms every vehicle
    try:
        rates = interleaved_rates(
            {"limit": (lambda: raw.minimal_steps(ticks * steps), ticks * steps), "stack": (stack_steps, steps),
             "env": (env_steps, steps)},
            repeats=repeats,
        )
    finally:
        raw.close()
        env.close()
    hz = env.agent_hz
    limit = BenchRecord(BENCH, f"limit_1quad_{count}uav", "steps/s", rates["limit"])
    stack = BenchRecord(BENCH, f"stack_{count}uav", "steps/s", rates["stack"])
    stack = dataclasses.replace(stack, extra={"real_time_factor": round(stack.median / hz, 2)})
    record = BenchRecord(BENCH, f"env_{count}uav", "steps/s", rates["env"]).compared_to(stack)
    extra: dict[str, float | str] = {"real_time_factor": round(record.median / hz, 2)}
    if count in GPD_STEPS_PER_S:
        gpd_rtf = GPD_STEPS_PER_S[count] / GPD_AGENT_HZ
        gpd_scaled = published_scaled(gpd_rtf, limit.median)
        extra.update(
            gpd_rtf=round(gpd_rtf, 1), rtf_over_gpd=round(record.median / hz / gpd_rtf, 3),
            gpd_rtf_scaled=round(gpd_scaled, 1), rtf_over_gpd_scaled=round(record.median / hz / gpd_scaled, 3),
        )
    return [limit, stack, dataclasses.replace(record, extra=extra)]


def main(args: argparse.Namespace) -> int:
    """Print the multi-UAV bench as JSON lines."""
    steps = 40 if args.quick else 250
    repeats = min(args.repeats, 3) if args.quick else args.repeats
    for count in FLEET_SIZES:
        emit(fleet_records(count, steps, repeats))
    return 0

"""``formation-gym bench multi``: formation env steps/s and real-time factor for 2, 4, 8 and 16 UAVs.

Cases, for each N, on ``formation_swap_v0`` (velocity actions, all zero: every UAV holds its
start; firmware and energy meter in the loop, 25 Hz agent, 250 Hz controller), each flown in two
worlds (:class:`~formation_gym.apps.bench.timing.BenchWorld`), its name suffixed with the world ``<w>``:
``bare`` (``effects=()``, like gym-pybullet-drones' default physics, ``Physics.PYB``: no drag, ground
effect or downwash) and ``default`` (the env as a user gets it: body drag, rotor drag, ground effect
and downwash on):

* ``stack_<N>uav_<w>``: the bare flight-stack tick loop of the same env (:meth:`FlightStack.run`, the
  held commands marked fresh each step as the env's are, so no failsafe starts), counted in agent
  steps (10 ticks each).
* ``env_<N>uav_<w>``: :meth:`FormationEnv.step` for all N agents. ``real_time_factor`` is simulated over
  wall time (steps/s / 25 Hz). The default world's ``ratio`` is its speed over the bare world's (what
  the aerodynamic effects leave of it). The bare world's record carries ``gpd_rtf``, gym-pybullet-drones'
  MultiHoverAviary on this machine class (Panerati et al., IROS 2021;
  timed on the project's 2-core reference machine: 2,566 / 1,343 / 744 env steps/s at 30 Hz for
  2 / 4 / 8 drones; not measured for 16) and ``rtf_over_gpd``, our real-time factor over it;
  ``gpd_rtf_scaled`` is that figure scaled to this machine by the ratio of the raw pybullet limit for one
  quad (``limit_1quad_<N>uav``, timed interleaved with the fleet's cases) to the published machine's
  (:func:`~formation_gym.apps.bench.timing.published_scaled`), and ``rtf_over_gpd_scaled`` ours over it (the
  issue's target is >= 2).
* ``env_<N>uav_<w>_layer``: ``env_<N>uav_<w>`` with ``stack_<N>uav_<w>`` as the reference: its ``ratio``
  (env over stack) is the fraction of an env step spent in the flight stack.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools

import numpy as np

from formation_gym.apps.bench.timing import BenchRecord, BenchWorld, emit, interleaved_rates, published_scaled
from formation_gym.envs.formation import formation_swap_v0
from formation_gym.envs.formation.base import FormationEnv
from formation_gym.apps.bench.physics import _RawClient
from formation_gym.vehicles import load_vehicle

BENCH = "multi"
FLEET_SIZES = (2, 4, 8, 16)

#: gym-pybullet-drones MultiHoverAviary env steps/s at 30 Hz (Panerati et al., IROS 2021; timed on the
#: project's 2-core reference machine), by number of drones.
GPD_STEPS_PER_S = {2: 2566.0, 4: 1343.0, 8: 744.0}
GPD_AGENT_HZ = 30.0

#: Simulated time allowed per bench episode, s (long enough that no repeat is truncated).
BENCH_TIME_LIMIT_S = 600.0


def _stack_steps(env: FormationEnv, steps: int) -> None:
    for _ in range(steps):
        env.stack.controller.mark_fresh()  # a fresh packet per step, as the env sends: no failsafe
        env.stack.run(env.ticks_per_step)


def _env_steps(env: FormationEnv, actions: dict[str, np.ndarray], steps: int) -> None:
    for _ in range(steps):
        if not env.agents:
            env.reset()
        env.step(actions)


def fleet_records(count: int, steps: int, repeats: int) -> list[BenchRecord]:
    """The cases for a fleet of ``count`` UAVs, their repeats interleaved (shared machines drift): the limit
    ``limit_1quad_<N>uav`` (the raw pybullet limit for one quad, steps/s), then per world (bare first) its
    ``stack_<N>uav_<w>``, ``env_<N>uav_<w>`` and ``env_<N>uav_<w>_layer``."""
    envs = {
        world: formation_swap_v0.parallel_env(num_agents=count, time_limit_s=BENCH_TIME_LIMIT_S, **world.env_kwargs)
        for world in BenchWorld
    }
    raw = _RawClient(load_vehicle(), 1)
    try:
        bare = envs[BenchWorld.BARE]
        ticks = bare.ticks_per_step
        cases = {"limit": (lambda: raw.minimal_steps(ticks * steps), ticks * steps)}
        for world, env in envs.items():
            env.reset(seed=0)
            actions = {agent: np.zeros(env.action_space(agent).shape, dtype=np.float32) for agent in env.agents}
            _env_steps(env, actions, steps)  # arms every vehicle
            cases[world.case("stack")] = (functools.partial(_stack_steps, env, steps), steps)
            cases[world.case("env")] = (functools.partial(_env_steps, env, actions, steps), steps)
        rates = interleaved_rates(cases, repeats=repeats)
        hz = bare.agent_hz
    finally:
        raw.close()
        for env in envs.values():
            env.close()
    limit = BenchRecord(BENCH, f"limit_1quad_{count}uav", "steps/s", rates["limit"])
    records = [limit]
    speeds: dict[BenchWorld, BenchRecord] = {}
    for world in BenchWorld:  # the bare world first: the default world's speed is compared with it
        stack = BenchRecord(BENCH, world.case(f"stack_{count}uav"), "steps/s", rates[world.case("stack")])
        stack = dataclasses.replace(stack, extra={"real_time_factor": round(stack.median / hz, 2)})
        speed = BenchRecord(BENCH, world.case(f"env_{count}uav"), "steps/s", rates[world.case("env")])
        rtf = speed.median / hz
        extra: dict[str, float | str] = {"real_time_factor": round(rtf, 2)}
        if world is not BenchWorld.BARE:
            speed = speed.compared_to(speeds[BenchWorld.BARE])
        elif count in GPD_STEPS_PER_S:
            gpd_rtf = GPD_STEPS_PER_S[count] / GPD_AGENT_HZ
            gpd_scaled = published_scaled(gpd_rtf, limit.median)
            extra.update(
                gpd_rtf=round(gpd_rtf, 1), rtf_over_gpd=round(rtf / gpd_rtf, 3),
                gpd_rtf_scaled=round(gpd_scaled, 1), rtf_over_gpd_scaled=round(rtf / gpd_scaled, 3),
            )
        speed = dataclasses.replace(speed, extra=extra)
        speeds[world] = speed
        layer = BenchRecord(BENCH, f"{speed.case}_layer", "steps/s", speed.samples).compared_to(stack)
        records += [stack, speed, layer]
    return records


def main(args: argparse.Namespace) -> int:
    """Print the multi-UAV bench as JSON lines."""
    steps = 40 if args.quick else 250
    repeats = min(args.repeats, 3) if args.quick else args.repeats
    for count in FLEET_SIZES:
        emit(fleet_records(count, steps, repeats))
    return 0

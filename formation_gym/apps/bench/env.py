"""``formation-gym bench env``: Hover-v0 throughput, real-time factor and reset time.

Every env case is flown in two worlds (:class:`~formation_gym.apps.bench.timing.BenchWorld`), its name suffixed
with the world: ``bare`` (``effects=()``, like gym-pybullet-drones' default physics) and
``default`` (the env as a user gets it: body drag, rotor drag and ground effect on). The flight stack,
firmware and energy are always on. For each world ``<w>``:

* ``hover_25hz_<w>`` (the default agent rate) and ``hover_50hz_<w>``: env steps/s of a slow climb with
  the default velocity action (episodes reset at truncation), with the real-time factor
  (simulated s per wall s) in ``real_time_factor``; the default world's ``ratio`` is its speed over the
  bare world's (what the aerodynamic effects leave of it); ``hover_<hz>hz_<w>_rtf`` is the real-time
  factor, its ``ratio`` over the limit's;
* ``stack_25hz_<w>``: the env's bare flight stack flown as the 25 Hz case flies the env
  (:meth:`FlightStack.run` of 10 ticks, the held command marked fresh each step as the env's are),
  steps/s; ``hover_25hz_<w>_layer`` repeats ``hover_25hz_<w>`` with it as the reference: its ``ratio``
  (env over stack) is the fraction of an env step spent in the flight stack, the rest being the env
  layer in Python;
* ``reset_<w>``: ms per ``reset(seed=...)``;

and, once, the reference ``limit_1quad``: the raw pybullet limit (stepSimulation plus the minimal
per-quad calls) at the 250 Hz tick, as a real-time factor. All rate cases are timed interleaved
(repeat by repeat).

``hover_<hz>hz_bare_rtf`` also carries ``gpd_rtf``, gym-pybullet-drones' HoverAviary as published
(Panerati et al., IROS 2021; timed on the project's 2-core reference machine: 4,532 env steps/s at
30 Hz, RTF 151; its default physics, ``Physics.PYB``, has no drag),
``gpd_rtf_scaled``, that figure scaled to this machine by the ratio of the measured limit to the
published machine's (:func:`~formation_gym.apps.bench.timing.published_scaled`), and ``rtf_over_gpd_scaled``,
ours over it (the issue's target is 2).
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
from collections.abc import Mapping

import gymnasium as gym
import numpy as np

import formation_gym  # noqa: F401  (registers the ids)
from formation_gym.apps.bench.timing import (
    BenchRecord,
    BenchWorld,
    Better,
    emit,
    interleaved_rates,
    published_scaled,
    time_repeats,
)
from formation_gym.envs.single.env import SingleUAVEnv
from formation_gym.apps.bench.physics import _RawClient
from formation_gym.vehicles import load_vehicle

BENCH = "env"
TICK_S = 0.004

#: Agent rates measured, Hz: the default and twice it.
AGENT_RATES = (25, 50)

#: Agent rate of the stack and layer cases, Hz (the default).
LAYER_HZ = AGENT_RATES[0]

#: gym-pybullet-drones HoverAviary's real-time factor (Panerati et al., IROS 2021;
#: timed on the project's 2-core reference machine: 4,532 env steps/s at 30 Hz).
GPD_HOVER_RTF = 4532.0 / 30.0


#: A slow climb in the default velocity action (v_z = 0.3 v_z_max): the vehicle flies, as in a task,
#: instead of resting on the ground, where every tick reports a ground contact.
CLIMB_ACTION = np.array([0.0, 0.0, 0.3, 0.0], dtype=np.float32)


def _steps(env: gym.Env, count: int) -> None:
    action = CLIMB_ACTION
    env.reset(seed=0)
    for _ in range(count):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset(seed=0)


def _stack_steps(env: SingleUAVEnv, count: int) -> None:
    """``count`` agent steps of the env's bare flight stack, flown as :func:`_steps` flies the env: the climb,
    from a reset at the start of every episode of the task's length."""
    episode = round(env.task.time_limit_s * env.agent_hz)
    for step in range(count):
        if step % episode == 0:
            env.reset(seed=0)
            env.step(CLIMB_ACTION)  # arms the vehicle and sets the climb
        env.stack.controller.mark_fresh()
        env.stack.run(env.ticks_per_step)


def _world_records(
    world: BenchWorld, rates: Mapping[str, tuple[float, ...]], limit: BenchRecord, earlier: Mapping[str, BenchRecord]
) -> list[BenchRecord]:
    """The rate records of ``world`` from the interleaved ``rates``: speed and real-time factor per agent
    rate, the stack and the layer share. ``earlier`` holds the records made so far by case name, the bare
    world's among them unless ``world`` is bare: the default world's speeds are compared with the bare
    world's, the bare world's real-time factors with gym-pybullet-drones'."""
    records = []
    gpd_scaled = published_scaled(GPD_HOVER_RTF, limit.median / TICK_S)
    for agent_hz in AGENT_RATES:
        case = world.case(f"hover_{agent_hz}hz")
        steps_per_s = rates[case]
        rtf = tuple(rate / agent_hz for rate in steps_per_s)
        speed = BenchRecord(BENCH, case, "steps/s", steps_per_s, extra={"real_time_factor": round(float(np.median(rtf)), 2)})
        factor = BenchRecord(BENCH, f"{case}_rtf", "real_time_factor", rtf).compared_to(limit)
        if world is BenchWorld.BARE:
            factor = dataclasses.replace(factor, extra={
                "gpd_rtf": round(GPD_HOVER_RTF, 1), "gpd_rtf_scaled": round(gpd_scaled, 1),
                "rtf_over_gpd_scaled": round(factor.median / gpd_scaled, 3),
            })
        else:
            speed = speed.compared_to(earlier[BenchWorld.BARE.case(f"hover_{agent_hz}hz")])
        records += [speed, factor]
    hover = world.case(f"hover_{LAYER_HZ}hz")
    stack_case = world.case(f"stack_{LAYER_HZ}hz")
    stack = BenchRecord(BENCH, stack_case, "steps/s", rates[stack_case])
    layer = BenchRecord(BENCH, f"{hover}_layer", "steps/s", rates[hover]).compared_to(stack)
    return records + [stack, layer]


def main(args: argparse.Namespace) -> int:
    """Print the env bench as JSON lines."""
    steps = 100 if args.quick else 1000
    ticks = 10 * steps
    raw = _RawClient(load_vehicle(), 1)
    envs = {
        (world, agent_hz): gym.make("formation_gym/Hover-v0", agent_hz=agent_hz, **world.env_kwargs)
        for world in BenchWorld for agent_hz in AGENT_RATES
    }
    try:
        cases = {"limit_1quad": (lambda: raw.minimal_steps(ticks), ticks)}
        cases |= {world.case(f"hover_{hz}hz"): (functools.partial(_steps, env, steps), steps) for (world, hz), env in envs.items()}
        cases |= {
            world.case(f"stack_{LAYER_HZ}hz"): (functools.partial(_stack_steps, envs[world, LAYER_HZ].unwrapped, steps), steps)
            for world in BenchWorld
        }
        rates = interleaved_rates(cases, repeats=args.repeats)
        limit = BenchRecord(BENCH, "limit_1quad", "real_time_factor", tuple(rate * TICK_S for rate in rates["limit_1quad"]))
        records = [limit]
        for world in BenchWorld:  # the bare world first: the default world's speeds are compared with it
            records += _world_records(world, rates, limit, {record.case: record for record in records})
        for world in BenchWorld:
            reset = functools.partial(envs[world, LAYER_HZ].reset, seed=1)
            resets = tuple(1e3 * s for s in time_repeats(reset, repeats=max(args.repeats, 5)))
            records.append(BenchRecord(BENCH, world.case("reset"), "ms", resets, better=Better.LOWER))
    finally:
        raw.close()
        for env in envs.values():
            env.close()
    emit(records)
    return 0

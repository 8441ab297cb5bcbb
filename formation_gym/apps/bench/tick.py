"""``formation-gym bench tick``: the flight stack's controller tick against the pybullet limit, in one run.

Cases, each for N = 1, 4, 8 and 16 quads hovering 1 m apart in position hold
(default world: ground on, effects off, ``"momentum"`` energy model):

* ``limit_<N>quad``: raw ``stepSimulation()`` plus the minimal per-quad calls
  (the reference of ``bench physics``, :class:`~formation_gym.apps.bench.physics._RawClient`).
* ``tick_<N>quad``: :meth:`FlightStack.run` of 10 ticks (one agent step at 25 Hz: firmware +
  world + energy, in the C tick loop) with the position-hold command refreshed before each run
  as an env does (else the failsafe lands the fleet after 5 s), ticks/s; ``ratio`` is ours / limit,
  ``real_time_factor`` is ticks/s times the tick length.
* ``tick_<N>quad_python_functions``: the same with the tick loop calling pybullet's Python
  functions instead of its C API (:meth:`World.use_pybullet_python_functions`), ticks/s;
  ``tick_<N>quad_c_api_gain`` repeats ``tick_<N>quad`` with it as the reference (``ratio``: the
  C API's gain).
* ``firmware_step_<N>quad``, ``energy_update_<N>quad``, ``world_step_<N>quad``:
  each part of a tick alone, microseconds per call (lower is better); the world
  part runs at hover rotor speed after the other parts, as in ``bench physics``.
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Callable

import numpy as np

from formation_gym.apps.bench.timing import Better, BenchRecord, emit, interleaved_rates, rate_samples
from formation_gym.envs.flight import FlightStack, FlightStackConfig
from formation_gym.apps.bench.physics import _RawClient
from formation_gym.firmware import ArmRequest, Mode
from formation_gym.vehicles import load_vehicle

BENCH = "tick"
FLEET_SIZES = (1, 4, 8, 16)

#: Ticks per timed run: one agent step at the default 25 Hz.
TICKS_PER_RUN = 10


def _hovering_stack(count: int) -> FlightStack:
    """A stack of ``count`` quads hovering in position hold at 1 m, 1 m apart along x."""
    stack = FlightStack(FlightStackConfig(num_vehicles=count))
    positions = np.column_stack([np.arange(count, dtype=float), np.zeros(count), np.ones(count)])
    stack.reset(positions, np.zeros(count), np.random.default_rng(0))
    stack.controller.command(Mode.POSITION_HOLD, arm=ArmRequest.ARM, position=positions, yaw=0.0)
    stack.run(50)
    return stack


def _repeat(action: Callable[[], object], steps: int) -> Callable[[], None]:
    def run() -> None:
        for _ in range(steps):
            action()

    return run


def _microseconds(case: str, action: Callable[[], object], steps: int, repeats: int) -> BenchRecord:
    samples = rate_samples(_repeat(action, steps), count=steps, repeats=repeats)
    return BenchRecord(BENCH, case, "us", tuple(1e6 / rate for rate in samples), better=Better.LOWER)


def fleet_records(count: int, steps: int, repeats: int) -> list[BenchRecord]:
    """All cases for a fleet of ``count`` quads."""
    raw = _RawClient(load_vehicle(), count)
    stack, slow = _hovering_stack(count), _hovering_stack(count)
    slow.world.use_pybullet_python_functions()
    try:
        def agent_steps(flown: FlightStack) -> Callable[[], None]:
            def agent_step() -> None:
                flown.controller.mark_fresh()
                flown.run(TICKS_PER_RUN)

            return _repeat(agent_step, steps // TICKS_PER_RUN)

        ticked = (steps // TICKS_PER_RUN) * TICKS_PER_RUN
        rates = interleaved_rates(
            {"limit": (lambda: raw.minimal_steps(steps), steps), "tick": (agent_steps(stack), ticked),
             "python": (agent_steps(slow), ticked)},
            repeats=repeats,
        )
        limit = BenchRecord(BENCH, f"limit_{count}quad", "steps/s", rates["limit"])
        ticks = rates["tick"]
        tick = BenchRecord(
            BENCH, f"tick_{count}quad", "ticks/s", ticks,
            extra={"real_time_factor": round(float(np.median(ticks)) * stack.dt, 2)},
        ).compared_to(limit)
        python = BenchRecord(BENCH, f"tick_{count}quad_python_functions", "ticks/s", rates["python"])
        gain = dataclasses.replace(tick.compared_to(python), case=f"tick_{count}quad_c_api_gain", extra={})
        states = stack.states
        parts = [
            _microseconds(f"firmware_step_{count}quad", lambda: stack.controller.step_packed(states.packed), steps, repeats),
            _microseconds(f"energy_update_{count}quad", lambda: stack.meter.update_states(states), steps, repeats),
        ]
        hover = np.full((count, 4), stack.vehicle.hover_rotor_speed)  # as in ``bench physics``: no drift, no contacts
        parts.append(_microseconds(f"world_step_{count}quad", lambda: stack.world.step(hover), steps, repeats))
    finally:
        raw.close()
        stack.close()
        slow.close()
    return [limit, tick, python, gain, *parts]


def main(args: argparse.Namespace) -> int:
    """Print the tick bench as JSON lines."""
    steps = 500 if args.quick else 4000
    for count in FLEET_SIZES:
        emit(fleet_records(count, steps, args.repeats))
    return 0

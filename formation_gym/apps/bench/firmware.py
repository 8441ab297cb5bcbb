"""``formation-gym bench firmware``: the cost of a controller tick through ctypes, beside a pybullet step.

Cases (microseconds per control tick, lower is better; ``ratio`` = pybullet
step / case, i.e. how many such ticks fit in one physics step):

* ``pybullet_step_1body``: one ``pybullet.stepSimulation()`` in DIRECT mode
  with a ground plane and one airborne 1.54 kg box (the reference, measured
  directly with pybullet, no world).
* ``pybullet_step_1body_with_io``: the same plus the minimal per-vehicle calls
  a simulator makes each tick (applyExternalForce, applyExternalTorque,
  getBasePositionAndOrientation, getBaseVelocity); controller cases report
  their per-vehicle cost as a fraction of it too.
* ``tick_raw_n{N}``: the bare ``fg_step_batch`` ctypes call for N vehicles.
* ``tick_batched_n{N}``: :meth:`FlightController.step` for N vehicles: copying
  the (N, 3)/(N, 4) state arrays in, plus one C call.
* ``tick_singles_n{N}``: N separate ``fg_step`` ctypes calls, what a
  one-vehicle binding would pay for a formation.
"""

from __future__ import annotations

import argparse
import ctypes
import statistics

import numpy as np

from formation_gym.apps.bench.timing import BenchRecord, Better, emit, time_repeats
from formation_gym.firmware.abi import ArmRequest, Mode
from formation_gym.firmware.controller import FlightController
from formation_gym.vehicles import load_vehicle

BENCH = "firmware"
SIZES = (1, 8, 64)


def _per_tick_us(action, ticks: int, repeats: int) -> tuple[float, ...]:
    def run() -> None:
        for _ in range(ticks):
            action()
    return tuple(seconds / ticks * 1e6 for seconds in time_repeats(run, repeats=repeats))


def _pybullet_references(ticks: int, repeats: int) -> tuple[BenchRecord, BenchRecord]:
    import pybullet

    client = pybullet.connect(pybullet.DIRECT)
    try:
        pybullet.setGravity(0.0, 0.0, -9.80665, physicsClientId=client)
        pybullet.setTimeStep(0.004, physicsClientId=client)
        plane = pybullet.createCollisionShape(pybullet.GEOM_PLANE, physicsClientId=client)
        pybullet.createMultiBody(0.0, plane, physicsClientId=client)
        shape = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[0.2, 0.2, 0.05], physicsClientId=client)
        body = pybullet.createMultiBody(1.54, shape, basePosition=[0.0, 0.0, 1e4], physicsClientId=client)
        bare = _per_tick_us(lambda: pybullet.stepSimulation(physicsClientId=client), ticks, repeats)

        def with_io() -> None:
            pybullet.applyExternalForce(body, -1, [0.0, 0.0, 15.1], [0.0, 0.0, 0.0], pybullet.LINK_FRAME,
                                        physicsClientId=client)
            pybullet.applyExternalTorque(body, -1, [0.0, 0.0, 0.0], pybullet.LINK_FRAME, physicsClientId=client)
            pybullet.stepSimulation(physicsClientId=client)
            pybullet.getBasePositionAndOrientation(body, physicsClientId=client)
            pybullet.getBaseVelocity(body, physicsClientId=client)

        io = _per_tick_us(with_io, ticks, repeats)
    finally:
        pybullet.disconnect(client)
    return (BenchRecord(BENCH, "pybullet_step_1body", "us", bare, Better.LOWER),
            BenchRecord(BENCH, "pybullet_step_1body_with_io", "us", io, Better.LOWER))


def _flying_controller(n: int) -> tuple[FlightController, tuple[np.ndarray, ...]]:
    controller = FlightController(load_vehicle(), num_vehicles=n)
    rng = np.random.default_rng(0)
    position = np.column_stack([rng.uniform(-10, 10, (n, 2)), np.full(n, 2.0)])
    velocity = rng.normal(0.0, 0.1, (n, 3))
    quaternion = np.tile([0.0, 0.0, 0.0, 1.0], (n, 1))
    rates = rng.normal(0.0, 0.01, (n, 3))
    controller.command(Mode.TRAJECTORY, arm=ArmRequest.ARM, position=position + 1.0)
    controller.step(position, velocity, quaternion, rates)
    return controller, (position, velocity, quaternion, rates)


def _controller_cases(n: int, ticks: int, repeats: int, reference: BenchRecord,
                      io_reference: BenchRecord) -> list[BenchRecord]:
    controller, state = _flying_controller(n)
    lib = controller._lib  # the benchmark measures the binding itself
    pointers = controller._pointers
    step_batch = lib.fg_step_batch
    step_one = lib.fg_step
    instance, vehicles, commands, outputs = (pointer.value for pointer in pointers[1:])
    sizes = (controller._instance_size, ctypes.sizeof(ctypes.c_double) * 13,
             controller.commands.itemsize, controller.outputs.itemsize)
    singles = [tuple(ctypes.c_void_p(base + i * size) for base, size in zip((instance, vehicles, commands, outputs),
                                                                           sizes)) for i in range(n)]

    def one_by_one() -> None:
        for args in singles:
            step_one(*args)

    cases = {
        f"tick_raw_n{n}": lambda: step_batch(*pointers),
        f"tick_batched_n{n}": lambda: controller.step(*state),
        f"tick_singles_n{n}": one_by_one,
    }
    records = []
    for case, action in cases.items():
        samples = _per_tick_us(action, max(ticks // n, 200), repeats)
        per_vehicle = statistics.median(samples) / n
        extra = {
            "vehicles": n,
            "per_vehicle_us": round(per_vehicle, 4),
            "per_vehicle_fraction_of_pybullet_step": round(per_vehicle / reference.median, 4),
            "per_vehicle_fraction_of_pybullet_step_with_io": round(per_vehicle / io_reference.median, 4),
        }
        records.append(BenchRecord(BENCH, case, "us", samples, Better.LOWER, extra=extra).compared_to(reference))
    return records


def main(args: argparse.Namespace) -> int:
    ticks = 2_000 if args.quick else 20_000
    reference, io_reference = _pybullet_references(ticks, args.repeats)
    records = [reference, io_reference.compared_to(reference)]
    for n in SIZES:
        records.extend(_controller_cases(n, ticks, args.repeats, reference, io_reference))
    emit(records)
    return 0

"""``formation-gym bench physics``: our world against the attainable pybullet limit, in one run.

Cases, each for 1, 4 and 8 quads:

* ``limit_<N>quad``: raw ``stepSimulation()`` plus the minimal per-quad calls
  (read pose and velocity, apply one force and one torque) on the same bodies
  and ground: what any pybullet env can at best reach.
* ``stepsim_<N>quad``: ``stepSimulation()`` alone.
* ``world_<N>quad_effects_off`` / ``_effects_all``: :meth:`World.step` with
  the rotors at hover speed, one call per step; ``ratio`` is ours / limit (the limit and these
  cases are timed interleaved, repeat by repeat, so a drifting machine affects both alike).
* ``world_<N>quad_effects_off_held10`` / ``_effects_all_held10``: the same with the commands held
  over 10 steps per call (``World.step(commands, ticks=10)``, what an env at 25 Hz does), steps/s.
* ``reset_<N>quad``: :meth:`World.reset`, against ``reset_by_reload_<N>quad``
  (removing and reloading the URDFs, what gym-pybullet-drones does).
"""

from __future__ import annotations

import argparse
import functools

import numpy as np
import pybullet

from formation_gym.apps.bench.timing import Better, BenchRecord, emit, interleaved_rates, rate_samples, time_repeats
from formation_gym.envs.world.spec import ALL_EFFECTS, WorldSpec
from formation_gym.envs.world.urdf import vehicle_urdf_path
from formation_gym.envs.world.world import DEFAULT_DT, World
from formation_gym.vehicles import GRAVITY, VehicleParams, load_vehicle

BENCH = "physics"
FLEET_SIZES = (1, 4, 8)


def _start_positions(count: int) -> np.ndarray:
    return np.column_stack([np.arange(count, dtype=float), np.zeros(count), np.ones(count)])


class _RawClient:
    """A bare pybullet client with a ground plane and ``count`` quads, for the reference cases."""

    def __init__(self, vehicle: VehicleParams, count: int) -> None:
        self.client = pybullet.connect(pybullet.DIRECT)
        pybullet.setGravity(0.0, 0.0, -GRAVITY, physicsClientId=self.client)
        pybullet.setTimeStep(DEFAULT_DT, physicsClientId=self.client)
        plane = pybullet.createCollisionShape(pybullet.GEOM_PLANE, physicsClientId=self.client)
        pybullet.createMultiBody(0.0, plane, physicsClientId=self.client)
        self.urdf = str(vehicle_urdf_path(vehicle))
        self.weight = vehicle.weight
        self.bodies = [self._load(position) for position in _start_positions(count).tolist()]

    def _load(self, position: list[float]) -> int:
        return pybullet.loadURDF(self.urdf, position, flags=pybullet.URDF_USE_INERTIA_FROM_FILE, physicsClientId=self.client)

    def minimal_steps(self, steps: int) -> None:
        cid, force = self.client, (0.0, 0.0, self.weight)
        for _ in range(steps):
            for body in self.bodies:
                pybullet.getBasePositionAndOrientation(body, cid)
                pybullet.getBaseVelocity(body, cid)
                pybullet.applyExternalForce(body, -1, force, (0.0, 0.0, 0.0), pybullet.LINK_FRAME, cid)
                pybullet.applyExternalTorque(body, -1, (0.0, 0.0, 0.0), pybullet.LINK_FRAME, cid)
            pybullet.stepSimulation(cid)

    def bare_steps(self, steps: int) -> None:
        """stepSimulation alone, gravity off so that the quads float where they are (no contacts)."""
        pybullet.setGravity(0.0, 0.0, 0.0, physicsClientId=self.client)
        for _ in range(steps):
            pybullet.stepSimulation(self.client)
        pybullet.setGravity(0.0, 0.0, -GRAVITY, physicsClientId=self.client)

    def reload(self) -> None:
        positions = _start_positions(len(self.bodies)).tolist()
        for body in self.bodies:
            pybullet.removeBody(body, physicsClientId=self.client)
        self.bodies = [self._load(position) for position in positions]

    def close(self) -> None:
        pybullet.disconnect(self.client)


#: Steps per call of the ``_held10`` cases.
HELD_TICKS = 10


def _world_steps(world: World, steps: int, ticks: int) -> None:
    command = np.full((world.num_vehicles, 4), world.vehicle.hover_rotor_speed)
    for _ in range(steps // ticks):
        world.step(command, ticks)


def fleet_records(vehicle: VehicleParams, count: int, steps: int, repeats: int) -> list[BenchRecord]:
    """All cases for a fleet of ``count`` quads; the limit and the world cases are timed interleaved."""
    raw = _RawClient(vehicle, count)
    worlds = {label: World(vehicle, num_vehicles=count, spec=WorldSpec(effects=effects))
              for label, effects in (("effects_off", frozenset()), ("effects_all", ALL_EFFECTS))}
    try:
        for world in worlds.values():
            world.reset(_start_positions(count), hover=True, seed=0)
        cases = {f"limit_{count}quad": (lambda: raw.minimal_steps(steps), steps)}
        for label, world in worlds.items():
            for ticks, suffix in ((1, ""), (HELD_TICKS, f"_held{HELD_TICKS}")):
                cases[f"world_{count}quad_{label}{suffix}"] = (functools.partial(_world_steps, world, steps, ticks), steps)
        rates = interleaved_rates(cases, repeats=repeats)
        limit = BenchRecord(BENCH, f"limit_{count}quad", "steps/s", rates.pop(f"limit_{count}quad"))
        bare = BenchRecord(BENCH, f"stepsim_{count}quad", "steps/s", rate_samples(lambda: raw.bare_steps(steps), count=steps, repeats=repeats))
        records = [limit, bare] + [BenchRecord(BENCH, case, "steps/s", samples).compared_to(limit) for case, samples in rates.items()]
        positions = _start_positions(count)
        world = worlds["effects_off"]
        reset_samples = tuple(1e3 * s for s in time_repeats(lambda: world.reset(positions, hover=True), repeats=repeats))
        reload_samples = tuple(1e3 * s for s in time_repeats(raw.reload, repeats=repeats))
    finally:
        raw.close()
        for world in worlds.values():
            world.close()
    reload = BenchRecord(BENCH, f"reset_by_reload_{count}quad", "ms", reload_samples, better=Better.LOWER)
    reset = BenchRecord(BENCH, f"reset_{count}quad", "ms", reset_samples, better=Better.LOWER)
    return [*records, reset.compared_to(reload), reload]


def main(args: argparse.Namespace) -> int:
    """Print the physics bench as JSON lines."""
    vehicle = load_vehicle()
    steps = 500 if args.quick else 4000
    for count in FLEET_SIZES:
        emit(fleet_records(vehicle, count, steps, args.repeats))
    return 0

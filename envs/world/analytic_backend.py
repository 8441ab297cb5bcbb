"""Analytic backend: the thesis Newton-Euler equations (thesis ch. 3) integrated with RK4, in C.

State per vehicle: position p and velocity v (world ENU), attitude quaternion
q ([x, y, z, w], body to world) and body rates w_b (FLU). With the body force
F_b (rotor thrust along body z plus drag) and body torque tau held over a substep:

    p' = v
    v' = R(q) F_b / m - g e_z
    q' = 1/2 q (x) [w_b, 0]
    w_b' = I^-1 (tau - w_b x I w_b)

with R(q) the unit-quaternion rotation matrix and I the principal inertia. One classical
Runge-Kutta (RK4) step per substep, then q renormalised. The quaternion form is the same
rigid-body model as the thesis's Z-X-Y Euler equations without their singularity.

Ground and contacts (after every substep):

* the ground is an inelastic floor: a centre below the resting height h (half the vehicle's
  collision height) is put back at h and, if it was moving down, its velocity is zeroed (its
  attitude and rates are kept);
* a vehicle touches the ground while its centre is at most h + 1e-9 m up (a vehicle resting on
  the floor reports a ground contact every substep);
* the vehicle is an upright cylinder of the vehicle's collision radius r and height 2h: it touches
  a box when its axis comes within r of the box's footprint and their heights overlap, an upright
  cylinder when the axes are within r + R and the heights overlap, a sphere when the sphere's
  centre is within R of the cylinder; two vehicles touch when their axes are within 2r and their
  centres within 2h in height (unless vehicle contacts are off);
* contacts other than the floor are detected, not resolved: bodies pass through, and the event is
  reported.

The integrator, the floor and the contacts are the world kernel's (``src/fg_rigid.c``); the world's C
tick loop (:mod:`~formation_gym.envs.world.tick_loop`) steps them for all N vehicles at once. This
module holds what the kernel reads: the constants (:class:`~formation_gym.envs.world.kernel.RigidParams`),
the obstacles (:class:`~formation_gym.envs.world.kernel.Obstacle`) and the bodies' storage, which only the
kernel lays out and writes (blocks of bodies transposed for its vector instructions, ``src/fg_rigid.h``).
"""

from __future__ import annotations

import ctypes
from collections.abc import Sequence

import numpy as np

from formation_gym.envs.world.kernel import Obstacle, RigidParams, address, load_kernel
from formation_gym.envs.world.spec import BoxObstacle, CylinderObstacle, SphereObstacle, WorldSpec
from formation_gym.vehicles import GRAVITY, VehicleParams

#: fgw_obstacle shape codes (src/fg_rigid.h).
SHAPE_CODES: dict[type, int] = {BoxObstacle: 0, CylinderObstacle: 1, SphereObstacle: 2}


def _obstacle(obstacle: BoxObstacle | CylinderObstacle | SphereObstacle) -> Obstacle:
    if isinstance(obstacle, BoxObstacle):
        data = (*obstacle.lower, *obstacle.upper)
    elif isinstance(obstacle, CylinderObstacle):
        data = (*obstacle.center, obstacle.radius, obstacle.z_min, obstacle.z_max, 0.0)
    else:
        data = (*obstacle.center, obstacle.radius, 0.0, 0.0)
    return Obstacle(SHAPE_CODES[type(obstacle)], 0, tuple(float(value) for value in data))


class AnalyticBackend:
    """N rigid quads for the kernel's RK4 model: their bodies' storage, constants and the world's obstacles.

    Args:
        vehicle: Parameters of every vehicle.
        num_vehicles: N.
        spec: Ground and obstacles.
        substep_dt: Integration step, s.
        vehicle_contacts: Report contacts between vehicles.
    """

    def __init__(
        self, vehicle: VehicleParams, num_vehicles: int, spec: WorldSpec, substep_dt: float, *, vehicle_contacts: bool = True
    ) -> None:
        frame = vehicle.airframe
        self.params = RigidParams(
            frame.mass, tuple(float(value) for value in frame.inertia), GRAVITY, substep_dt, frame.collision_radius,
            0.5 * frame.collision_height, int(spec.ground), int(vehicle_contacts),
        )
        """The constants as the kernel reads them (``fgw_rigid_params``)."""
        self.obstacles = (Obstacle * max(1, len(spec.obstacles)))(*map(_obstacle, spec.obstacles))
        """The obstacles as the kernel reads them (``fgw_obstacle``; one unused entry when there are none)."""
        self.obstacle_count = len(spec.obstacles)
        self._kernel = load_kernel()
        self.num_vehicles = num_vehicles
        self.bodies = np.zeros(self._kernel.fgw_rigid_bodies_length(num_vehicles))
        """The N bodies' states (position, velocity (world ENU), quaternion [x, y, z, w], body rates (FLU)) as the
        kernel lays them out; written only by the kernel (``fgw_rigid_clear``, ``fgw_rigid_place``, the step)."""
        self._kernel.fgw_rigid_clear(num_vehicles, address(self.bodies))

    def loop_arguments(self) -> tuple[int, int, int, int]:
        """What the tick loop's ``analytic=`` takes: the addresses of the constants, the bodies' storage and the
        obstacles, and the obstacle count."""
        return (ctypes.addressof(self.params), int(self.bodies.ctypes.data), ctypes.addressof(self.obstacles),
                self.obstacle_count)

    def reset(self, positions: np.ndarray, quaternions: np.ndarray) -> None:
        """Every body at rest at (N, 3) positions with (N, 4) [x, y, z, w] attitudes."""
        self.reset_vehicles(range(self.num_vehicles), positions, quaternions)

    def reset_vehicles(self, indices: Sequence[int], positions: np.ndarray, quaternions: np.ndarray) -> None:
        """The bodies ``indices`` at rest at (K, 3) positions with (K, 4) attitudes; the others untouched."""
        rows = np.ascontiguousarray(indices, dtype=np.int64)
        positions = np.ascontiguousarray(positions, dtype=np.float64).reshape(len(rows), 3)
        quaternions = np.ascontiguousarray(quaternions, dtype=np.float64).reshape(len(rows), 4)
        self._kernel.fgw_rigid_place(
            self.num_vehicles, address(self.bodies), len(rows), address(rows), address(positions), address(quaternions)
        )

    def close(self) -> None:
        """Nothing to release."""

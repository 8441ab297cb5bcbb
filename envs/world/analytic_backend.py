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
the obstacles (:class:`~formation_gym.envs.world.kernel.Obstacle`) and the body rows.
"""

from __future__ import annotations

import ctypes
from collections.abc import Sequence

import numpy as np

from formation_gym.envs.world.kernel import BODY_WIDTH, Obstacle, RigidParams
from formation_gym.envs.world.spec import BoxObstacle, CylinderObstacle, SphereObstacle, WorldSpec
from formation_gym.vehicles import GRAVITY, VehicleParams

#: fgw_obstacle shape codes (src/fg_rigid.h).
SHAPE_CODES: dict[type, int] = {BoxObstacle: 0, CylinderObstacle: 1, SphereObstacle: 2}

#: Columns of a body row (BODY_WIDTH doubles).
POSITION, VELOCITY, QUATERNION, RATES = slice(0, 3), slice(3, 6), slice(6, 10), slice(10, 13)


def _obstacle(obstacle: BoxObstacle | CylinderObstacle | SphereObstacle) -> Obstacle:
    if isinstance(obstacle, BoxObstacle):
        data = (*obstacle.lower, *obstacle.upper)
    elif isinstance(obstacle, CylinderObstacle):
        data = (*obstacle.center, obstacle.radius, obstacle.z_min, obstacle.z_max, 0.0)
    else:
        data = (*obstacle.center, obstacle.radius, 0.0, 0.0)
    return Obstacle(SHAPE_CODES[type(obstacle)], 0, tuple(float(value) for value in data))


class AnalyticBackend:
    """N rigid quads for the kernel's RK4 model: their body rows, constants and the world's obstacles.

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
        self.bodies = np.zeros((num_vehicles, BODY_WIDTH))
        """(N, 13) body rows: position, velocity (world ENU), quaternion [x, y, z, w], body rates (FLU)."""
        self.bodies[:, QUATERNION.stop - 1] = 1.0

    def loop_arguments(self) -> tuple[int, int, int, int]:
        """What the tick loop's ``analytic=`` takes: the addresses of the constants, the body rows and the obstacles,
        and the obstacle count."""
        return (ctypes.addressof(self.params), int(self.bodies.ctypes.data), ctypes.addressof(self.obstacles),
                self.obstacle_count)

    def reset(self, positions: np.ndarray, quaternions: np.ndarray) -> None:
        """Every body at rest at (N, 3) positions with (N, 4) [x, y, z, w] attitudes."""
        self.reset_vehicles(range(len(self.bodies)), positions, quaternions)

    def reset_vehicles(self, indices: Sequence[int], positions: np.ndarray, quaternions: np.ndarray) -> None:
        """The bodies ``indices`` at rest at (K, 3) positions with (K, 4) attitudes; the others untouched."""
        rows = np.asarray(indices, dtype=int)
        self.bodies[rows] = 0.0
        self.bodies[rows, POSITION] = positions
        self.bodies[rows, QUATERNION] = quaternions

    def close(self) -> None:
        """Nothing to release."""

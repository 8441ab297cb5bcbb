"""Test oracle only: the analytic backend as it was flown before it moved into the C tick loop.

:class:`NumpyRK4Oracle` is the rigid-body model of ``envs/world/analytic_backend.py`` (same equations,
RK4, ground floor and contact rules) written in NumPy, and :class:`OracleWorld` runs the world's
substeps around it from Python: the world kernel's forces (``fgw_substep_forces`` through ctypes), the
Dryden wind filter, the NumPy integrator, the state read, the air and the contacts. Nothing in the
library uses it; ``test_world_analytic.py`` compares the C analytic world with it.
"""

from __future__ import annotations

import math

import numpy as np

from formation_gym.envs.world import World
from formation_gym.envs.world.backend import ANGULAR_VELOCITY, POSITION, QUATERNION, ROTATION, STATE_WIDTH, VELOCITY
from formation_gym.envs.world.kernel import address, load_kernel
from formation_gym.envs.world.rotation import yaw_to_quaternion
from formation_gym.envs.world.rotors import MotorBank
from formation_gym.envs.world.spec import AeroEffect, BoxObstacle, CylinderObstacle, SphereObstacle, WorldSpec
from formation_gym.envs.world.states import PACKED_WIDTH, CollisionEvent, CollisionKind
from formation_gym.envs.world.tick_loop import KIND_CODES, KIND_OF_CODE
from formation_gym.envs.world.wind import WindField
from formation_gym.vehicles import GRAVITY, VehicleParams

#: One side of a contact seen in a substep, as the oracle lists it: (tick of the run, vehicle, kind code of
#: :data:`KIND_CODES`, other index (-1 for the ground), the vehicle's speed just before that substep, m/s).
Contact = tuple[int, int, int, int, float]


def collision_events(contacts: list[Contact]) -> list[tuple[int, CollisionEvent]]:
    """The C loop's rule (``envs/world/tick_loop.py``), in Python: one (tick, event) per (tick, vehicle, kind,
    other) in that key's order, with the highest speed before a substep in which it was seen."""
    fastest: dict[tuple[int, int, int, int], float] = {}
    for tick, vehicle, code, other, speed in contacts:
        key = (tick, vehicle, code, other)
        if speed >= fastest.get(key, -1.0):
            fastest[key] = speed
    return [
        (tick, CollisionEvent(vehicle, KIND_OF_CODE[code], other, fastest[tick, vehicle, code, other]))
        for tick, vehicle, code, other in sorted(fastest)
    ]


def _quaternion_product_map() -> np.ndarray:
    """(16, 9) matrix M with R.ravel() = I.ravel() + (2 q q^T).ravel() @ M for a unit quaternion q = [x, y, z, w]."""
    x, y, z, w = range(4)
    # Each entry of R minus the identity as signed products 2 q_i q_j (the standard scalar-last formula).
    entries = [
        [(-1, y, y), (-1, z, z)], [(1, x, y), (-1, w, z)], [(1, x, z), (1, w, y)],
        [(1, x, y), (1, w, z)], [(-1, x, x), (-1, z, z)], [(1, y, z), (-1, w, x)],
        [(1, x, z), (-1, w, y)], [(1, y, z), (1, w, x)], [(-1, x, x), (-1, y, y)],
    ]
    product_map = np.zeros((16, 9))
    for column, terms in enumerate(entries):
        for sign, i, j in terms:
            product_map[4 * i + j, column] += sign
    return product_map


_PRODUCT_MAP = _quaternion_product_map()
_IDENTITY_FLAT = np.eye(3).ravel()


def quaternion_to_matrix(quaternion: np.ndarray) -> np.ndarray:
    """Rotation matrices (N, 3, 3) from unit quaternions (N, 4) [x, y, z, w]."""
    products = 2.0 * quaternion[:, :, None] * quaternion[:, None, :]
    flat = products.reshape(-1, 16) @ _PRODUCT_MAP + _IDENTITY_FLAT
    return flat.reshape(-1, 3, 3)


def quaternion_multiply(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """Hamilton products left * right of (N, 4) scalar-last quaternions."""
    x1, y1, z1, w1 = np.moveaxis(left, -1, 0)
    x2, y2, z2, w2 = np.moveaxis(right, -1, 0)
    return np.stack(
        [
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        ],
        axis=-1,
    )


def rotate_to_world(matrices: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """R v for (N, 3, 3) body-to-world matrices and (N, 3) body vectors: (N, 3)."""
    return np.matmul(matrices, vectors[:, :, None])[:, :, 0]


class NumpyRK4Oracle:
    """RK4 integration of N rigid quads in NumPy (the analytic backend's model before it moved to C)."""

    def __init__(self, vehicle: VehicleParams, num_vehicles: int, spec: WorldSpec, substep_dt: float) -> None:
        frame = vehicle.airframe
        self.mass = frame.mass
        self.inertia = np.asarray(frame.inertia)
        self.dt = substep_dt
        self.radius = frame.collision_radius
        self.half_height = 0.5 * frame.collision_height
        self.spec = spec
        self._state = np.zeros((num_vehicles, 13))
        self._state[:, 9] = 1.0
        self._out = np.zeros((num_vehicles, STATE_WIDTH))

    def reset(self, positions: np.ndarray, quaternions: np.ndarray) -> None:
        self._state[:] = 0.0
        self._state[:, 0:3] = positions
        self._state[:, 6:10] = quaternions

    def _derivative(self, state: np.ndarray, force: np.ndarray, torque: np.ndarray) -> np.ndarray:
        quaternion = state[:, 6:10]
        rates = state[:, 10:13]
        rotation = quaternion_to_matrix(quaternion)
        derivative = np.empty_like(state)
        derivative[:, 0:3] = state[:, 3:6]
        derivative[:, 3:6] = rotate_to_world(rotation, force) / self.mass
        derivative[:, 5] -= GRAVITY
        rate_quaternion = np.concatenate([rates, np.zeros((rates.shape[0], 1))], axis=1)
        derivative[:, 6:10] = 0.5 * quaternion_multiply(quaternion, rate_quaternion)
        momentum = self.inertia * rates
        derivative[:, 10:13] = (torque - np.cross(rates, momentum)) / self.inertia
        return derivative

    def step(self, force: np.ndarray, torque: np.ndarray) -> None:
        state, dt = self._state, self.dt
        k1 = self._derivative(state, force, torque)
        k2 = self._derivative(state + 0.5 * dt * k1, force, torque)
        k3 = self._derivative(state + 0.5 * dt * k2, force, torque)
        k4 = self._derivative(state + dt * k3, force, torque)
        state += (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        state[:, 6:10] /= np.linalg.norm(state[:, 6:10], axis=1, keepdims=True)
        if self.spec.ground:
            below = state[:, 2] < self.half_height
            if below.any():
                state[below, 2] = self.half_height
                state[below, 3:6] = np.where(state[below, 5:6] < 0.0, 0.0, state[below, 3:6])

    def read(self) -> np.ndarray:
        state, out = self._state, self._out
        rotation = quaternion_to_matrix(state[:, 6:10])
        out[:, POSITION] = state[:, 0:3]
        out[:, QUATERNION] = state[:, 6:10]
        out[:, VELOCITY] = state[:, 3:6]
        out[:, ANGULAR_VELOCITY] = rotate_to_world(rotation, state[:, 10:13])
        out[:, ROTATION] = rotation.reshape(-1, 9)
        return out

    def contacts(self) -> list[tuple[int, CollisionKind, int]]:
        position = self._state[:, 0:3]
        events: list[tuple[int, CollisionKind, int]] = []
        for vehicle, (x, y, z) in enumerate(position.tolist()):
            if self.spec.ground and z <= self.half_height + 1e-9:
                events.append((vehicle, CollisionKind.GROUND, -1))
            for index, obstacle in enumerate(self.spec.obstacles):
                if self._touches(obstacle, x, y, z):
                    events.append((vehicle, CollisionKind.OBSTACLE, index))
            for other, (x2, y2, z2) in enumerate(position.tolist()):
                if other != vehicle and np.hypot(x - x2, y - y2) <= 2 * self.radius and abs(z - z2) <= 2 * self.half_height:
                    events.append((vehicle, CollisionKind.VEHICLE, other))
        return events

    def _touches(self, obstacle: BoxObstacle | CylinderObstacle | SphereObstacle, x: float, y: float, z: float) -> bool:
        low, high = z - self.half_height, z + self.half_height
        if isinstance(obstacle, BoxObstacle):
            (x0, y0, z0), (x1, y1, z1) = obstacle.lower, obstacle.upper
            horizontal = np.hypot(x - np.clip(x, x0, x1), y - np.clip(y, y0, y1))
            return horizontal <= self.radius and low <= z1 and high >= z0
        if isinstance(obstacle, CylinderObstacle):
            horizontal = np.hypot(x - obstacle.center[0], y - obstacle.center[1])
            return horizontal <= self.radius + obstacle.radius and low <= obstacle.z_max and high >= obstacle.z_min
        cx, cy, cz = obstacle.center
        horizontal = max(np.hypot(x - cx, y - cy) - self.radius, 0.0)
        vertical = max(abs(z - cz) - self.half_height, 0.0)
        return np.hypot(horizontal, vertical) <= obstacle.radius


class OracleWorld:
    """The substeps of ``world`` (an analytic :class:`World`, read for its configuration only) flown from Python
    around :class:`NumpyRK4Oracle`, on arrays of its own."""

    def __init__(self, world: World) -> None:
        count, substep_dt = world.num_vehicles, world.dt / world.substeps
        self.count, self.substeps = count, world.substeps
        self.model = world.model  # read only
        self.kernel = load_kernel()
        self.backend = NumpyRK4Oracle(world.vehicle, count, world.spec, substep_dt)
        self.motors = MotorBank(world.vehicle, count, substep_dt)
        self.wind = WindField(world.spec.wind, substep_dt)
        self.vehicle = world.vehicle
        effects = world.spec.effects
        self.wind_on = AeroEffect.WIND in effects
        self.moving_air = self.wind_on or bool(self.model.downwash)
        self.every_substep = self.moving_air or any((self.model.ground_effect, self.model.body_drag, self.model.rotor_drag))
        self.raw = self.backend.read()
        self.air = np.zeros((count, 3))
        self.packed = np.zeros((count, PACKED_WIDTH))
        self.force, self.torque = np.zeros((count, 3)), np.zeros((count, 3))

    def reset(self, positions: np.ndarray, yaws: np.ndarray, rng: np.random.Generator, hover: bool) -> np.ndarray:
        self.backend.reset(positions, yaw_to_quaternion(yaws))
        self.motors.reset(self.vehicle.hover_rotor_speed if hover else 0.0)
        self.wind.reset(rng)
        self.backend.read()
        if self.model.ground_effect:
            factor = np.empty((self.count, 4))
            self.kernel.fgw_ground_factor(self.model, self.count, address(self.raw), address(factor))
            self.motors.update_thrust(factor)
        else:
            self.motors.update_thrust()
        self._air()
        self._pack()
        return self.packed.copy()

    def _air(self) -> None:
        if self.moving_air:
            self.kernel.fgw_air_velocity(self.model, self.count, address(self.raw), address(self.motors.thrust),
                                         address(self.wind.velocity) if self.wind_on else None, address(self.air))

    def _pack(self) -> None:
        self.kernel.fgw_pack_states(self.count, address(self.raw), address(self.motors.speeds), address(self.motors.thrust),
                                    address(self.air) if self.moving_air else None, address(self.packed))

    def step(self, commands: np.ndarray, tick: int) -> tuple[np.ndarray, list[Contact]]:
        """One tick under the (N, 4) commands: the packed states after it and its contacts."""
        contacts: list[Contact] = []
        commands = np.ascontiguousarray(commands, dtype=float)
        for substep in range(self.substeps):
            speed_before = np.linalg.norm(self.raw[:, VELOCITY], axis=1)
            bad = self.kernel.fgw_substep_forces(
                self.model, self.count, address(self.raw), address(commands), 4,
                address(self.air) if self.moving_air else None, address(self.motors.speeds),
                address(self.motors.thrust), address(self.force), address(self.torque),
            )
            assert bad < 0
            if self.wind.turbulent:
                self.wind.step()
            self.backend.step(self.force, self.torque)
            if self.every_substep or substep == self.substeps - 1:
                self.backend.read()
            self._air()
            contacts += [(tick, vehicle, KIND_CODES[kind], other, float(speed_before[vehicle]))
                         for vehicle, kind, other in self.backend.contacts()]
        self._pack()
        return self.packed.copy(), contacts


def impact_speed_tolerance(speed: float) -> float:
    """Two roundings of a 3-vector's norm (NumPy's and C's) differ by a few ulps."""
    return 8.0 * math.ulp(max(speed, 1.0))

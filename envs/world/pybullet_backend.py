"""Bullet rigid-body backend: N quads, a ground plane and static obstacles in one pybullet client.

Always DIRECT (headless) unless a GUI is asked for, never real-time: the
world steps only when told to. Bodies are loaded once; a reset only moves
them (no URDF reloads). The substeps are flown by the C tick loop
(:mod:`~formation_gym.envs.world.tick_loop`), which costs, per quad and substep,
one state read (position/attitude and velocity) and two wrench calls: the rotor
thrusts summed along body z plus the drag, at the centre of mass, and the body
torque sum_i (r_i x T_i e_z) + reaction torques. For a rigid body this is exactly
the same motion as applying each rotor's thrust at its arm, at two pybullet calls
instead of five.

With ``vehicle_contacts=False`` the vehicles pass through each other: their collision filter mask leaves out the
group they are in (pybullet's default group of a dynamic body), so Bullet never pairs two vehicles, while each
vehicle still collides with the ground and the obstacles (static bodies, in the static group). The vehicles of
independent envs flown in one world overlap in space so. Bullet's broadphase still sorts every overlapping pair of
bounding boxes before its filter drops it, O(N^2) per step for N vehicles at one spot (a vector env's envs all start
at the task's start); such vehicles may be spread over several clients of ``vehicles_per_client`` each (every client
holds the ground and the obstacles too). A vehicle that pairs with no other vehicle flies the same bits in any
client, as it does in a world of its own.

The backend owns its client by identity: pybullet hands a disconnected client's id to the next
connection, so the backend keeps the C handle behind each id (where
:mod:`~formation_gym.envs.world.bullet_c_api` finds the client table) and disconnects only those
connections, once, on :meth:`PybulletBackend.close` or when the backend is garbage-collected unclosed.
After that its :attr:`~PybulletBackend.client` raises :class:`~formation_gym.errors.EnvClosedError`.
"""

from __future__ import annotations

import weakref
from collections.abc import Sequence

import numpy as np
import pybullet

from formation_gym.envs.world.camera import require_display
from formation_gym.envs.world.bullet_c_api import BulletCApi, lookup
from formation_gym.envs.world.spec import BoxObstacle, CylinderObstacle, SphereObstacle, WorldSpec
from formation_gym.envs.world.states import CollisionKind
from formation_gym.envs.world.urdf import vehicle_urdf_path
from formation_gym.errors import ConfigError, EnvClosedError, FormationGymError
from formation_gym.vehicles import GRAVITY, VehicleParams

_OBSTACLE_RGBA = (0.55, 0.55, 0.6, 1.0)

#: Where bodies are parked during a reset, m (far from anything in any world).
_PARKING_M = 1.0e5

#: Bullet's broadphase filter groups (btBroadphaseProxy): a dynamic body is in DefaultFilter, a static one in
#: StaticFilter; AllFilter is every group.
_DEFAULT_FILTER, _ALL_FILTER = 1, -1

#: How many clients pybullet can hold at once (MAX_PHYSICS_CLIENTS in pybullet.c): its client ids are below it.
MAX_PHYSICS_CLIENTS = 1024


def connected_clients() -> int:
    """How many pybullet clients this process holds connected now, whoever connected them (a leak check)."""
    return sum(pybullet.isConnected(client) for client in range(MAX_PHYSICS_CLIENTS))


def _disconnect(client: int, api: BulletCApi | None, handle: int) -> None:
    """Disconnect pybullet client id ``client`` if it is still the connection of C handle ``handle`` (any
    connection of that id when the client table is not known: ``api`` None)."""
    if pybullet.isConnected(client) and (api is None or api.handle(client) == handle):
        pybullet.disconnect(client)


class PybulletBackend:
    """The pybullet clients holding the world: one, or with ``vehicles_per_client`` as many as it takes.

    Args:
        vehicle: Parameters of every vehicle (identical airframes).
        num_vehicles: N.
        spec: Ground and obstacles (effects are the world's business, not Bullet's).
        substep_dt: Bullet's fixed time step, s.
        gui: Open the pybullet GUI instead of the headless DIRECT mode.
        vehicle_contacts: Let vehicles collide with each other (else they pass through each other).
        vehicles_per_client: Spread the vehicles over clients of this many each, vehicle i in client
            i // vehicles_per_client (None: one client; only without vehicle contacts or the GUI).

    Raises:
        ConfigError: ``gui`` without a display (see :func:`~formation_gym.envs.world.camera.require_display`), or
            ``vehicles_per_client`` below 1 or with vehicle contacts or the GUI.
    """

    def __init__(
        self, vehicle: VehicleParams, num_vehicles: int, spec: WorldSpec, substep_dt: float, *, gui: bool = False,
        vehicle_contacts: bool = True, vehicles_per_client: int | None = None,
    ) -> None:
        if gui:
            require_display("gui", gui)
        if vehicles_per_client is not None and (vehicles_per_client < 1 or vehicle_contacts or gui):
            raise ConfigError("vehicles_per_client", vehicles_per_client,
                              "must be None, or >= 1 for vehicles that never touch, without the GUI")
        self.vehicles_per_client = max(num_vehicles, 1) if vehicles_per_client is None else vehicles_per_client
        """Vehicles in each client (the last may hold fewer)."""
        self._clients: list[int] = []
        self._releases: list[weakref.finalize] = []
        self.bodies: list[int] = []
        """Each vehicle's body id in its client (:meth:`client_of`)."""
        for first in range(0, max(num_vehicles, 1), self.vehicles_per_client):
            count = min(self.vehicles_per_client, num_vehicles - first)
            cid = self._connect(gui, substep_dt)
            self._kinds = self._add_statics(cid, spec)
            self.bodies += self._add_vehicles(cid, vehicle, count, vehicle_contacts)
        for index, body in enumerate(self.bodies[: self.vehicles_per_client]):
            self._kinds[body] = (CollisionKind.VEHICLE, index)

    def _connect(self, gui: bool, substep_dt: float) -> int:
        """A new client stepping ``substep_dt`` s under gravity, never in real time (its id)."""
        cid = pybullet.connect(pybullet.GUI if gui else pybullet.DIRECT)
        if cid < 0:
            raise FormationGymError("pybullet could not connect a physics client (too many open: close() unused envs)")
        api = lookup().api
        self._clients.append(cid)
        # Bound to the id and handle, not to self: it runs once, on close() or when the backend is collected.
        self._releases.append(weakref.finalize(self, _disconnect, cid, api, api.handle(cid) if api is not None else 0))
        pybullet.setRealTimeSimulation(0, physicsClientId=cid)
        pybullet.setGravity(0.0, 0.0, -GRAVITY, physicsClientId=cid)
        pybullet.setTimeStep(substep_dt, physicsClientId=cid)
        pybullet.setPhysicsEngineParameter(deterministicOverlappingPairs=1, physicsClientId=cid)
        return cid

    def _add_statics(self, cid: int, spec: WorldSpec) -> dict[int, tuple[CollisionKind, int]]:
        """The ground and the obstacles into client ``cid`` (their body ids, the same in every client)."""
        kinds: dict[int, tuple[CollisionKind, int]] = {}
        if spec.ground:
            plane = pybullet.createCollisionShape(pybullet.GEOM_PLANE, physicsClientId=cid)
            kinds[pybullet.createMultiBody(0.0, plane, physicsClientId=cid)] = (CollisionKind.GROUND, -1)
        for index, obstacle in enumerate(spec.obstacles):
            kinds[self._add_obstacle(cid, obstacle)] = (CollisionKind.OBSTACLE, index)
        return kinds

    @staticmethod
    def _add_vehicles(cid: int, vehicle: VehicleParams, count: int, vehicle_contacts: bool) -> list[int]:
        """``count`` vehicles into client ``cid`` at the origin (their body ids)."""
        urdf = str(vehicle_urdf_path(vehicle))
        bodies = []
        for _ in range(count):
            body = pybullet.loadURDF(urdf, [0.0, 0.0, 0.0], flags=pybullet.URDF_USE_INERTIA_FROM_FILE, physicsClientId=cid)
            # Bullet damps multibodies by default (0.04): a quad in still air has no such damping.
            pybullet.changeDynamics(body, -1, linearDamping=0.0, angularDamping=0.0, physicsClientId=cid)
            if not vehicle_contacts:
                pybullet.setCollisionFilterGroupMask(body, -1, _DEFAULT_FILTER, _ALL_FILTER ^ _DEFAULT_FILTER, physicsClientId=cid)
            bodies.append(body)
        return bodies

    @property
    def clients(self) -> tuple[int, ...]:
        """The pybullet client ids of this world, in vehicle order.

        Raises:
            EnvClosedError: After :meth:`close` (the ids may belong to other worlds by now).
        """
        if not self._releases[0].alive:
            raise EnvClosedError("a pybullet call")
        return tuple(self._clients)

    @property
    def client(self) -> int:
        """The pybullet client id of this world (its first, with several: that of the first vehicles).

        Raises:
            EnvClosedError: After :meth:`close` (the id may belong to another world by now).
        """
        return self.clients[0]

    def client_of(self, index: int) -> int:
        """The client id holding vehicle ``index``."""
        return self.clients[index // self.vehicles_per_client]

    def body_kinds(self) -> dict[int, tuple[CollisionKind, int]]:
        """What each pybullet body id of a client is, alike in every client: the ground, obstacle ``index`` or
        vehicle ``index`` within its client (-1 for the ground)."""
        return dict(self._kinds)

    @staticmethod
    def _add_obstacle(cid: int, obstacle: BoxObstacle | CylinderObstacle | SphereObstacle) -> int:
        if isinstance(obstacle, BoxObstacle):
            lower, upper = np.array(obstacle.lower), np.array(obstacle.upper)
            shape_args = {"shapeType": pybullet.GEOM_BOX, "halfExtents": ((upper - lower) / 2).tolist()}
            center = ((upper + lower) / 2).tolist()
            collision = pybullet.createCollisionShape(**shape_args, physicsClientId=cid)
            visual = pybullet.createVisualShape(**shape_args, rgbaColor=_OBSTACLE_RGBA, physicsClientId=cid)
        elif isinstance(obstacle, CylinderObstacle):
            height = obstacle.z_max - obstacle.z_min
            center = [*obstacle.center, (obstacle.z_max + obstacle.z_min) / 2]
            collision = pybullet.createCollisionShape(
                pybullet.GEOM_CYLINDER, radius=obstacle.radius, height=height, physicsClientId=cid
            )
            visual = pybullet.createVisualShape(
                pybullet.GEOM_CYLINDER, radius=obstacle.radius, length=height, rgbaColor=_OBSTACLE_RGBA,
                physicsClientId=cid,
            )
        else:
            center = list(obstacle.center)
            collision = pybullet.createCollisionShape(pybullet.GEOM_SPHERE, radius=obstacle.radius, physicsClientId=cid)
            visual = pybullet.createVisualShape(
                pybullet.GEOM_SPHERE, radius=obstacle.radius, rgbaColor=_OBSTACLE_RGBA, physicsClientId=cid
            )
        return pybullet.createMultiBody(0.0, collision, visual, center, physicsClientId=cid)

    def reset(self, positions: np.ndarray, quaternions: np.ndarray) -> None:
        """Every body at rest at (N, 3) positions with (N, 4) [x, y, z, w] attitudes."""
        self.reset_vehicles(range(len(self.bodies)), positions, quaternions)

    def reset_vehicles(self, indices: Sequence[int], positions: np.ndarray, quaternions: np.ndarray) -> None:
        """The bodies ``indices`` at rest at (K, 3) positions with (K, 4) attitudes; the others are not moved.

        Bullet keeps contact manifolds (points and cached impulses) across a pose reset, so an episode
        starting where the last one touched the ground would differ from a fresh world. Parking the
        bodies far apart and refreshing the contacts of their clients drops every old point of theirs first.
        """
        clients = [self.client_of(index) for index in indices]
        bodies = [self.bodies[index] for index in indices]
        for index, body, cid in zip(indices, bodies, clients):
            pybullet.resetBasePositionAndOrientation(body, (_PARKING_M + 10.0 * index, 0.0, _PARKING_M), (0.0, 0.0, 0.0, 1.0), cid)
        for cid in dict.fromkeys(clients):
            pybullet.performCollisionDetection(cid)
        for body, cid, position, quaternion in zip(bodies, clients, positions.tolist(), quaternions.tolist()):
            pybullet.resetBasePositionAndOrientation(body, position, quaternion, physicsClientId=cid)
            pybullet.resetBaseVelocity(body, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), physicsClientId=cid)

    def close(self) -> None:
        """Disconnect the clients (once; later calls do nothing)."""
        for release in self._releases:
            release()

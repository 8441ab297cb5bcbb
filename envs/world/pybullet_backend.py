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
independent envs flown in one world overlap in space so.

The backend owns its client by identity: pybullet hands a disconnected client's id to the next
connection, so the backend keeps the C handle behind its id (where
:mod:`~formation_gym.envs.world.bullet_c_api` finds the client table) and disconnects only that
connection, once, on :meth:`PybulletBackend.close` or when the backend is garbage-collected unclosed.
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
from formation_gym.errors import EnvClosedError, FormationGymError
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
    """A pybullet client holding the world.

    Args:
        vehicle: Parameters of every vehicle (identical airframes).
        num_vehicles: N.
        spec: Ground and obstacles (effects are the world's business, not Bullet's).
        substep_dt: Bullet's fixed time step, s.
        gui: Open the pybullet GUI instead of the headless DIRECT mode.
        vehicle_contacts: Let vehicles collide with each other (else they pass through each other).

    Raises:
        ConfigError: ``gui`` without a display (see :func:`~formation_gym.envs.world.camera.require_display`).
    """

    def __init__(
        self, vehicle: VehicleParams, num_vehicles: int, spec: WorldSpec, substep_dt: float, *, gui: bool = False,
        vehicle_contacts: bool = True,
    ) -> None:
        if gui:
            require_display("gui", gui)
        cid = pybullet.connect(pybullet.GUI if gui else pybullet.DIRECT)
        if cid < 0:
            raise FormationGymError("pybullet could not connect a physics client (too many open: close() unused envs)")
        api = lookup().api
        self._client = cid
        # Bound to the id and handle, not to self: it runs once, on close() or when the backend is collected.
        self._release = weakref.finalize(self, _disconnect, cid, api, api.handle(cid) if api is not None else 0)
        pybullet.setRealTimeSimulation(0, physicsClientId=cid)
        pybullet.setGravity(0.0, 0.0, -GRAVITY, physicsClientId=cid)
        pybullet.setTimeStep(substep_dt, physicsClientId=cid)
        pybullet.setPhysicsEngineParameter(deterministicOverlappingPairs=1, physicsClientId=cid)
        self._kinds: dict[int, tuple[CollisionKind, int]] = {}
        if spec.ground:
            plane = pybullet.createCollisionShape(pybullet.GEOM_PLANE, physicsClientId=cid)
            ground = pybullet.createMultiBody(0.0, plane, physicsClientId=cid)
            self._kinds[ground] = (CollisionKind.GROUND, -1)
        for index, obstacle in enumerate(spec.obstacles):
            self._kinds[self._add_obstacle(obstacle)] = (CollisionKind.OBSTACLE, index)
        urdf = str(vehicle_urdf_path(vehicle))
        self.bodies: list[int] = []
        for index in range(num_vehicles):
            body = pybullet.loadURDF(
                urdf, [0.0, 0.0, 0.0], flags=pybullet.URDF_USE_INERTIA_FROM_FILE, physicsClientId=cid
            )
            # Bullet damps multibodies by default (0.04): a quad in still air has no such damping.
            pybullet.changeDynamics(body, -1, linearDamping=0.0, angularDamping=0.0, physicsClientId=cid)
            if not vehicle_contacts:
                pybullet.setCollisionFilterGroupMask(body, -1, _DEFAULT_FILTER, _ALL_FILTER ^ _DEFAULT_FILTER, physicsClientId=cid)
            self.bodies.append(body)
            self._kinds[body] = (CollisionKind.VEHICLE, index)

    @property
    def client(self) -> int:
        """The pybullet client id of this world.

        Raises:
            EnvClosedError: After :meth:`close` (the id may belong to another world by now).
        """
        if not self._release.alive:
            raise EnvClosedError("a pybullet call")
        return self._client

    def body_kinds(self) -> dict[int, tuple[CollisionKind, int]]:
        """What each pybullet body id is: the ground, obstacle ``index`` or vehicle ``index`` (-1 for the ground)."""
        return dict(self._kinds)

    def _add_obstacle(self, obstacle: BoxObstacle | CylinderObstacle | SphereObstacle) -> int:
        cid = self.client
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
        bodies far apart and refreshing the contacts drops every old point of theirs first.
        """
        cid = self.client
        bodies = [self.bodies[index] for index in indices]
        for index, body in zip(indices, bodies):
            pybullet.resetBasePositionAndOrientation(body, (_PARKING_M + 10.0 * index, 0.0, _PARKING_M), (0.0, 0.0, 0.0, 1.0), cid)
        pybullet.performCollisionDetection(cid)
        for body, position, quaternion in zip(bodies, positions.tolist(), quaternions.tolist()):
            pybullet.resetBasePositionAndOrientation(body, position, quaternion, physicsClientId=cid)
            pybullet.resetBaseVelocity(body, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), physicsClientId=cid)

    def close(self) -> None:
        """Disconnect the client (once; later calls do nothing)."""
        self._release()

"""formation_obstacles_v0: the position swap among static obstacles (thesis ch. 7, formation + obstacles)."""

from __future__ import annotations

import enum

import numpy as np

from formation_gym.envs.formation.base import FormationEnv, module_functions
from formation_gym.envs.formation.formation_swap_v0 import SwapTask
from formation_gym.envs.formation.tasks import check_positive
from formation_gym.envs.missions import check_field_seed, footprint_gap
from formation_gym.envs.world import BoxObstacle, CylinderObstacle, WorldSpec
from formation_gym.errors import ConfigError

#: Radius of the central pillar of the fixed layout, m.
PILLAR_RADIUS_M = 1.0

#: Obstacles rise this far above the flight altitude (none can be overflown), m.
OBSTACLE_HEADROOM_M = 2.0

#: Box side lengths and cylinder diameters of a random field are uniform in this range, m.
FIELD_SIZE_RANGE_M = (0.6, 1.6)

#: Draws allowed per obstacle of a random field.
FIELD_MAX_TRIES = 1000


class ObstacleLayout(enum.Enum):
    """Where the obstacles stand."""

    PILLAR = "pillar"
    """One cylinder on the circle centre: it blocks every straight antipodal line."""
    RANDOM = "random"
    """A seeded field of boxes and cylinders inside the circle (``field_seed``)."""


def obstacle_field(
    count: int, rng: np.random.Generator, centre: np.ndarray, reach_m: float, height_m: float, clearance_m: float
) -> tuple[BoxObstacle | CylinderObstacle, ...]:
    """``count`` boxes/cylinders standing on the ground, footprints inside the disc ``reach_m`` about ``centre``.

    Footprints keep at least ``clearance_m`` between each other (horizontal gap, m).

    Raises:
        ConfigError: When they do not fit in :data:`FIELD_MAX_TRIES` draws each.
    """
    placed: list[BoxObstacle | CylinderObstacle] = []
    low, high = FIELD_SIZE_RANGE_M
    for _ in range(count):
        for _ in range(FIELD_MAX_TRIES):
            size = float(rng.uniform(low, high))
            radius = rng.uniform(0.0, reach_m - size / np.sqrt(2.0))
            angle = rng.uniform(0.0, 2.0 * np.pi)
            x, y = centre[:2] + radius * np.array([np.cos(angle), np.sin(angle)])
            candidate: BoxObstacle | CylinderObstacle
            if rng.random() < 0.5:
                half = size / 2.0
                candidate = BoxObstacle((x - half, y - half, 0.0), (x + half, y + half, height_m))
            else:
                candidate = CylinderObstacle((x, y), size / 2.0, 0.0, height_m)
            if all(footprint_gap(candidate, other) >= clearance_m for other in placed):
                placed.append(candidate)
                break
        else:
            raise ConfigError("n_obstacles", count, f"placed only {len(placed)}: lower n_obstacles or clearance_m, or enlarge radius_m")
    return tuple(placed)


class ObstacleSwapTask(SwapTask):
    """The swap of :class:`~formation_gym.envs.formation.formation_swap_v0.SwapTask` among static obstacles.

    A random field is drawn once, from ``field_seed``, when the task is built (obstacles are
    physics bodies; the layout is part of the env's arguments, so a result names it). Every
    footprint lies within radius_m - clearance_m - 0.5 m of the centre, so starts and goals stay free.
    """

    def __init__(
        self,
        num_agents: int = 2,
        radius_m: float = 5.0,
        altitude_m: float = 2.0,
        acceptance_radius_m: float = 0.5,
        start_jitter_m: float = 0.0,
        layout: ObstacleLayout | str = ObstacleLayout.PILLAR,
        n_obstacles: int = 4,
        field_seed: int = 0,
        clearance_m: float = 1.0,
    ) -> None:
        super().__init__(num_agents, radius_m, altitude_m, acceptance_radius_m, start_jitter_m)
        try:
            self.layout = ObstacleLayout(layout)
        except ValueError:
            raise ConfigError("layout", layout, f"must be one of {[item.value for item in ObstacleLayout]}") from None
        clearance_m = check_positive("clearance_m", clearance_m)
        height = self.altitude_m + OBSTACLE_HEADROOM_M
        reach = self.radius_m - clearance_m - 0.5
        if self.layout is ObstacleLayout.PILLAR:
            self.obstacles: tuple = (CylinderObstacle(tuple(self.centre[:2]), PILLAR_RADIUS_M, 0.0, height),)
        else:
            if isinstance(n_obstacles, bool) or not isinstance(n_obstacles, int) or n_obstacles < 1:
                raise ConfigError("n_obstacles", n_obstacles, "must be an integer >= 1")
            if reach < FIELD_SIZE_RANGE_M[1]:
                raise ConfigError("radius_m", radius_m, f"a random field needs radius_m >= {FIELD_SIZE_RANGE_M[1] + clearance_m + 0.5} m")
            field_rng = np.random.default_rng(check_field_seed(field_seed))
            self.obstacles = obstacle_field(n_obstacles, field_rng, self.centre, reach, height, clearance_m)
        self.field_seed = field_seed

    def world_spec(self) -> WorldSpec:
        return WorldSpec(obstacles=self.obstacles)

    def describe(self) -> dict[str, object]:
        return {**super().describe(), "layout": self.layout.value, "obstacles": len(self.obstacles), "field_seed": self.field_seed}


class FormationObstaclesEnv(FormationEnv, task=ObstacleSwapTask):
    """## Description
    The position swap of ``formation_swap_v0`` among static obstacles (thesis ch. 7: formation plus
    static obstacles). Layout ``pillar`` (default): one cylinder of radius 1 m on the circle centre,
    blocking every straight antipodal line. Layout ``random``: ``n_obstacles`` boxes and cylinders
    (sides/diameters 0.6-1.6 m, footprints >= ``clearance_m`` apart) inside the circle, drawn from
    ``field_seed`` when the env is built. Obstacles rise from the ground to 2 m above the flight
    altitude. Downwash on.

    ## Frames and units
    As ``formation_swap_v0``: world ENU, body FLU, SI units; positions from the circle centre on the ground.

    ## Action space (per agent)
    ``Box(-1, 1, (k,), float32)``; k and, per component, its meaning, unit, frame and scaling: the
    single-UAV action table of ``envs/single/README.md`` (section "Action table"). Default ``velocity``.

    ## Observation space (per agent)
    As ``formation_swap_v0``; the single-UAV block's K = 3 obstacle slots (closest surface points
    within 5 m) are filled here.
    Own block, neighbour slots and their indices, units, frames and bounds: the observation table of
    ``envs/formation/README.md`` (section "Observation table"). With the defaults (``range`` mode,
    S = 3) the task features are:

    | index | feature | meaning | unit | frame | bounds |
    |---|---|---|---|---|---|
    | `56` | `arrived_fraction` | fraction of agents within the acceptance radius of their goals | 1 | - | [0, 1] |

    ## Reward
    As ``formation_swap_v0``: approach to the goal (m per step) + 10 on team success, team mix w,
    collision penalty P (a touched obstacle ends the episode).

    ## Start, termination, truncation
    As ``formation_swap_v0``; info ``collisions`` entries of kind ``obstacle`` give the obstacle index.

    ## Arguments
    Those of ``formation_swap_v0`` plus ``layout`` ("pillar" or "random"), ``n_obstacles`` (4),
    ``field_seed`` (0), ``clearance_m`` (1.0).

    ## Version history
    v0: initial release.

    Example:
        >>> from formation_gym.envs.formation import formation_obstacles_v0
        >>> env = formation_obstacles_v0.parallel_env(num_agents=4, layout="random", n_obstacles=3)
        >>> observations, infos = env.reset(seed=0)
        >>> len(env.stack.world.spec.obstacles), observations["uav_3"].shape
        (3, (57,))
        >>> import numpy as np
        >>> for _ in range(3):  # velocity actions: every agent holds still
        ...     actions = {agent: np.zeros(4, dtype=np.float32) for agent in env.agents}
        ...     observations, rewards, terminations, truncations, infos = env.step(actions)
        >>> round(infos["uav_3"]["time_s"], 2), infos["uav_3"]["outcome"], infos["uav_3"]["collisions"]
        (0.12, None, ())
        >>> env.close()
    """


raw_env = FormationObstaclesEnv
env, parallel_env = module_functions(raw_env)

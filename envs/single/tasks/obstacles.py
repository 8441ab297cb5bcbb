"""Obstacles-v0: the thesis chapter-7 scenario and seeded random obstacle fields (thesis ch. 7)."""

from __future__ import annotations

import numpy as np

from formation_gym.envs.missions import Mission, check_field_seed, jittered_thesis_field, load_mission, random_obstacle_field
from formation_gym.envs.single.env import SingleUAVEnv
from formation_gym.envs.single.tasks.route import RouteTask
from formation_gym.errors import ConfigError

#: Extra seconds beyond the scenario's horizon T before truncation.
TIME_SLACK_S = 3.0


def obstacle_mission(field: str, n_obstacles: int, field_seed: int) -> Mission:
    """The thesis scenario (``field="thesis"``), the thesis scenario with its box moved and resized by
    ``field_seed`` (``field="thesis_jitter"``), or a seeded random field (``field="random"``).

    Raises:
        ConfigError: On an unknown ``field`` or a ``field_seed`` that is not an integer >= 0.
    """
    field_seed = check_field_seed(field_seed)
    if field == "thesis":
        return load_mission("thesis_obstacles")
    if field == "thesis_jitter":
        return jittered_thesis_field(np.random.default_rng(field_seed))
    if field == "random":
        return random_obstacle_field(n_obstacles, np.random.default_rng(field_seed))
    raise ConfigError("field", field, 'must be "thesis", "thesis_jitter" or "random"')


class ObstacleFieldTask(RouteTask):
    """The route of an obstacle field's mission (:func:`obstacle_mission`), truncated :data:`TIME_SLACK_S` after
    the scenario's horizon T.

    Args:
        field: "thesis", "thesis_jitter" or "random".
        n_obstacles: Obstacles of a random field.
        field_seed: Seed of the jittered or random field (an integer >= 0).
    """

    def __init__(self, field: str = "thesis", n_obstacles: int = 5, field_seed: int = 0) -> None:
        super().__init__(obstacle_mission(field, n_obstacles, field_seed))
        self.time_limit_s = self.mission.time_limit_s + TIME_SLACK_S


class ObstaclesEnv(SingleUAVEnv, task=ObstacleFieldTask):
    """## Description
    Fly from start to goal at constant altitude around obstacles. ``field="thesis"``: the
    chapter-7 scenario, start (0, 0) hovering at 2 m, goal (5, 10), box x in [2, 3], y in [5, 6],
    horizon T = 7 s (truncation at T + 3 s). ``field="thesis_jitter"``: the same with the box moved by
    up to 0.75 m and its sides drawn in [0.6, 1.4] m from ``field_seed``. ``field="random"``: ``n_obstacles`` seeded boxes and
    cylinders on a 20 m x 20 m field (``field_seed`` fixes the layout for the env's lifetime).

    ## Action space
    ``Box(-1, 1, (k,), float32)``; k and, per component, its meaning, unit, frame and scaling: the
    action table of ``envs/single/README.md`` (section "Action table"), shared by every single-UAV card.

    ## Observation space
    ``Box((32,), float32)``, indices, units and frames in the observation table of ``envs/single/README.md`` (section "Observation table"), shared by every
    single-UAV card.
    The target is the goal (the next unreached route point); the obstacle slots hold the nearest
    obstacles within 5 m.

    ## Reward
    Distance gained toward the goal (m) + 1 on reaching it + 5 on success.

    ## Termination, truncation
    Success: within the goal's acceptance radius. Terminates on success, a collision with an
    obstacle, a crash, leaving the arena or an empty battery; truncates at the horizon + 3 s.

    ## Arguments
    ``field`` ("thesis", "thesis_jitter" or "random"), ``n_obstacles`` (default 5), ``field_seed`` (an integer
    >= 0, default 0); plus those of :class:`~formation_gym.envs.single.env.SingleUAVEnv`.

    ## Version history
    v0: initial release.

    Example:
        >>> import gymnasium as gym
        >>> import numpy as np
        >>> import formation_gym
        >>> env = gym.make("formation_gym/Obstacles-v0")
        >>> observation, info = env.reset(seed=0)
        >>> # goal offset; nearest-obstacle slot: the box is over 5 m away, so the slot reads (0, 0, 0, R)
        >>> [round(float(x), 2) for x in observation[13:16]], [round(float(x), 2) for x in observation[19:23]]
        ([5.0, 10.0, 0.0], [0.0, 0.0, 0.0, 5.0])
        >>> for _ in range(3):
        ...     observation, reward, terminated, truncated, info = env.step(np.zeros(4, dtype=np.float32))
        >>> round(info["time_s"], 2), info["outcome"], round(info["tracking_error_m"], 2)
        (0.12, None, 11.18)
        >>> env.close()
    """

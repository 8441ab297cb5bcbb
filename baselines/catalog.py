"""The registered baselines: one planner-driven policy per reference planner, plus the task's own reference.

Which task each supports (``env_ids``) is decided here and measured in
``tests/baselines`` and ``baselines/README.md``:

* minimum-derivative polynomials: route tasks and Hover-v0 (3D rest-to-rest
  sections); they ignore obstacles, so not Obstacles-v0 nor the formations.
* ``straight_line``: the naive baseline, everywhere a goal exists; it flies its
  lines even through obstacles and other vehicles (``accept_unverified``).
* chapter-2 path methods and IRRT*/RRT/RRT*/BIT*: Obstacles-v0 (2D at the mission
  altitude). Their formations are planned vehicle by vehicle without
  deconfliction, so the crossing swaps are left out.
* OPT* and IRRTOPT*: Obstacles-v0 and the formation swaps (joint planning,
  ``coordination`` option).
* ``reference``: Track-v0, Hover-v0 and the formations (every agent flies its task target: the moving
  slots of formation_keep_v0).
* shipped RL policies (``policies/``, trained by ``formation-gym train`` on the config of the
  same name): ``ppo_hover``, ``ppo_hover_velocity`` (Hover-v0) and ``ppo_formation_swap``
  (formation_swap_v0 with 2 UAVs); they need the ``rl`` extra.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
from pathlib import Path

import yaml

from formation_gym.baselines.env_problems import PlanningSettings, ProblemShape
from formation_gym.baselines.planner_policy import PlannerPolicy
from formation_gym.baselines.policy import BaselineSpec, Policy
from formation_gym.baselines.reference_policy import ReferencePolicy
from formation_gym.errors import ConfigError

HOVER, TRACK = "formation_gym/Hover-v0", "formation_gym/Track-v0"
WAYPOINTS, RETURN_TO_HOME, OBSTACLES = "formation_gym/Waypoints-v0", "formation_gym/ReturnToHome-v0", "formation_gym/Obstacles-v0"
SWAP, FORMATION_OBSTACLES, FORMATION_KEEP = "formation_swap_v0", "formation_obstacles_v0", "formation_keep_v0"

ROUTES = (HOVER, WAYPOINTS, RETURN_TO_HOME)
FORMATIONS = (SWAP, FORMATION_OBSTACLES)

#: Option names that go to :class:`PlanningSettings`; the policy's own; the rest go to the planner.
SETTING_OPTIONS = frozenset(field.name for field in dataclasses.fields(PlanningSettings))
POLICY_OPTIONS = frozenset({"replan_period_s", "accept_unverified", "seed", "time_limit_s"})


@dataclasses.dataclass(frozen=True)
class Family:
    """Planners that pose and fly tasks alike.

    Attributes:
        shape: How a single-UAV task is posed (formations are always PLANAR).
        env_ids: The tasks the family supports.
        settings: Default :class:`PlanningSettings` values.
        policy: Default policy options (e.g. ``accept_unverified``).
        planner: Default planner options.
    """

    shape: ProblemShape
    env_ids: tuple[str, ...]
    settings: dict[str, object] = dataclasses.field(default_factory=dict)
    policy: dict[str, object] = dataclasses.field(default_factory=dict)
    planner: dict[str, object] = dataclasses.field(default_factory=dict)


#: The thesis limits of its obstacle and formation scenarios (thesis ch. 7).
THESIS_LIMITS = {"max_speed": 2.0, "max_acceleration": 2.0}

POLYNOMIAL = Family(ProblemShape.SECTIONS, ROUTES, {"max_acceleration": 1.0})
NAIVE = Family(ProblemShape.SECTIONS, (*ROUTES, OBSTACLES, *FORMATIONS), {"max_acceleration": 1.0}, {"accept_unverified": True})
PATH_2D = Family(ProblemShape.PLANAR, (OBSTACLES,), THESIS_LIMITS)
SAMPLING = Family(ProblemShape.PLANAR, (OBSTACLES,), THESIS_LIMITS)
#: OPT* (its branch-and-bound over Clarabel QPs by default) stops after 60 s and flies the incumbent (FEASIBLE, with
#: its gap), if it ever needs that long.
OPTIMAL = Family(ProblemShape.PLANAR, (OBSTACLES, *FORMATIONS), {**THESIS_LIMITS, "dt": 0.5}, {"time_limit_s": 60.0})
TUBE = Family(ProblemShape.PLANAR, (OBSTACLES, *FORMATIONS), {**THESIS_LIMITS, "dt": 0.2})

#: Baseline (= planner) name -> (family, one-line description).
PLANNER_BASELINES: dict[str, tuple[Family, str]] = {
    "min_velocity": (POLYNOMIAL, "minimum-velocity polynomial through the route (velocity jumps: fails verification, then holds)"),
    "min_acceleration": (POLYNOMIAL, "minimum-acceleration polynomial through the route sections"),
    "min_jerk": (POLYNOMIAL, "minimum-jerk polynomial through the route sections"),
    "min_snap": (POLYNOMIAL, "minimum-snap polynomial through the route sections (thesis ch. 6)"),
    "straight_line": (NAIVE, "naive: straight stop-and-go lines, obstacles and other vehicles ignored"),
    "grid_dijkstra": (PATH_2D, "Dijkstra on a 0.1 m grid, stop-and-go timing"),
    "grid_astar": (PATH_2D, "A* on a 0.1 m grid, stop-and-go timing"),
    "visibility_graph": (PATH_2D, "shortest visibility-graph path, stop-and-go timing"),
    "voronoi_roadmap": (PATH_2D, "Voronoi roadmap path, stop-and-go timing"),
    "potential_field": (PATH_2D, "artificial potential field descent (a local minimum is a failed plan)"),
    "bezier_smoothing": (PATH_2D, "visibility path smoothed by quintic Bezier pieces"),
    "bspline_smoothing": (PATH_2D, "visibility path smoothed by a cubic B-spline"),
    "rrt": (SAMPLING, "OMPL RRT path, stop-and-go timing"),
    "rrtstar": (SAMPLING, "OMPL RRT* path, stop-and-go timing"),
    "irrt": (SAMPLING, "OMPL Informed RRT* path, stop-and-go timing"),
    "bitstar": (SAMPLING, "OMPL BIT* path, stop-and-go timing"),
    "optacc": (OPTIMAL, "OPTACC: mixed-integer minimum-acceleration double integrator (thesis ch. 7)"),
    "optdacc": (OPTIMAL, "OPTDACC: as OPTACC, minimum jerk (finite differences)"),
    "optddacc": (OPTIMAL, "OPTDDACC: as OPTACC, minimum snap (finite differences)"),
    "irrtoptacc": (TUBE, "IRRTOPTACC: convex minimum-acceleration QP in an Informed-RRT* tube (thesis ch. 7)"),
    "irrtoptdacc": (TUBE, "IRRTOPTDACC: as IRRTOPTACC, minimum jerk"),
    "irrtoptddacc": (TUBE, "IRRTOPTDACC: as IRRTOPTACC, minimum snap"),
    "scp": (TUBE, "SCP: sequential convex programming of the whole formation on Clarabel (planners/README.md)"),
}


def planner_policy(planner: str, family: Family, **options: object) -> PlannerPolicy:
    """A :class:`PlannerPolicy` for ``planner`` with the family's defaults overridden by ``options``.

    Options: the fields of :class:`PlanningSettings` (max_speed, max_acceleration, margin_m, dt,
    horizon_s), the policy's (replan_period_s, accept_unverified, seed, time_limit_s), and anything
    else as a planner option (e.g. coordination, iterations, solver).
    """
    merged = {**family.settings, **family.policy, **family.planner, **options}
    settings = PlanningSettings(**{key: value for key, value in merged.items() if key in SETTING_OPTIONS})
    policy = {key: value for key, value in merged.items() if key in POLICY_OPTIONS}
    planner_options = {key: value for key, value in merged.items() if key not in SETTING_OPTIONS | POLICY_OPTIONS}
    return PlannerPolicy(planner, shape=family.shape, settings=settings, **policy, **planner_options)


def reference_policy(**options: object) -> ReferencePolicy:
    """The ``reference`` baseline (takes no options)."""
    if options:
        raise ConfigError("options", sorted(options), "the reference baseline takes no options")
    return ReferencePolicy()


#: Where the shipped RL checkpoints live (SB3 zips with their training-config sidecars).
POLICIES_DIR = Path(__file__).parent / "policies"

#: Shipped RL policies: name -> what it is (the checkpoint is ``policies/<name>.zip``).
RL_BASELINES: dict[str, str] = {
    "ppo_hover": "PPO (stable-baselines3) trained on Hover-v0 with position actions (baselines/configs/ppo_hover.yaml)",
    "ppo_hover_velocity": "PPO trained on Hover-v0 with velocity actions (baselines/configs/ppo_hover_velocity.yaml)",
    "ppo_formation_swap": "parameter-shared PPO trained on the 2-UAV formation_swap_v0 (baselines/configs/ppo_formation_swap.yaml)",
}


def shipped_policy(name: str, **options: object) -> Policy:
    """The shipped checkpoint ``name`` as a policy (loads stable-baselines3; takes no options).

    Raises:
        ConfigError: On options.
        MissingDependencyError: Without the ``rl`` extra.
    """
    if options:
        raise ConfigError("options", sorted(options), f"the shipped policy {name} takes no options")
    checkpoint = importlib.import_module("formation_gym.baselines.rl.checkpoint")
    return checkpoint.load_sb3(f"PPO:{POLICIES_DIR / f'{name}.zip'}")[1]


def _shipped_spec(name: str, description: str) -> BaselineSpec:
    """The spec of a shipped policy, read from its sidecar (no torch needed until it flies)."""
    sidecar = yaml.safe_load((POLICIES_DIR / f"{name}.yaml").read_text())
    return BaselineSpec(
        name, description, sidecar["env_kwargs"]["action_type"], (sidecar["env_id"],),
        functools.partial(shipped_policy, name),
    )


def baseline_specs() -> list[BaselineSpec]:
    """Every registered baseline, in the order of the README table."""
    specs = [
        BaselineSpec(name, description, "trajectory", family.env_ids, functools.partial(planner_policy, name, family))
        for name, (family, description) in PLANNER_BASELINES.items()
    ]
    specs.append(BaselineSpec(
        "reference", "fly the task's own reference r(t) (Track), target (Hover) or every agent's target (formations)",
        "trajectory", (TRACK, HOVER, *FORMATIONS, FORMATION_KEEP), reference_policy,
    ))
    specs += [_shipped_spec(name, description) for name, description in RL_BASELINES.items()]
    return specs

"""Disjunctions of OPT* (thesis ch. 7): stay out of boxes, polygons and other vehicles.

Every avoidance condition is, at a step t, "at least one face f holds":

    n_f · (r^i_t - o_t) >= c_f,

with o_t = 0 for an obstacle, r^j_t for another planned vehicle j, and known
positions q_t for a moving one (another vehicle's plan, in prioritised and
distributed planning). Faces (world ENU, m):

* Box grown by e (body radius + d_l): per finite side, x_t <= x_min - e or
  x_t >= x_max + e (and y, z in 3D). The thesis writes x_t - x_min <= R b1 - d_l;
  identical with e = d_l. A side at infinity has no face.
* Cylinder (a disc in 2D) of radius ρ grown by e: the circumscribed
  ``sides``-gon with apothem ρ + e (:mod:`.polytopes`), n_f·(r_t - c) >= ρ + e,
  plus the finite z faces in 3D.
* Vehicles i < j with planning separation d_ij (thesis ch. 7, 2·dim faces):
  r^i_a - r^j_a >= d_ij or r^j_a - r^i_a >= d_ij on some axis a.

As big-M rows (SCIP, HiGHS), with binaries b_tf (b_tf = 0 forces face f):

    c_f - n_f·(r^i_t - o_t) <= M_tf b_tf,   Σ_f b_tf <= F - 1.

:mod:`.branch_and_bound` branches on the faces themselves and needs no M.

Reach sets. From r_0, ṙ_0, the speed along any unit direction d at step k is
at most w_k = min(ṙ_max, ||ṙ_0|| + k r̈_max δt), and the dynamics give
r_{k+1} - r_k = δt (ṙ_k + ṙ_{k+1}) / 2, so ||r_t - r_0|| <= R_t =
Σ_{k<t} δt (w_k + w_{k+1}) / 2; backwards from r_N, ṙ_N likewise (R'_t). Every
feasible r_t lies in both balls and in the box B_t = (sample arena) ∩
[r_0 ± R_t] ∩ [r_N ± R'_t] (:class:`ReachBoxes`).

Formulations (:class:`Formulation`):

* ``REFERENCE``: every step, every face, one M for every row (the model used
  before the tight one; kept to reproduce it): M = 2 W, with W = D √dim +
  e_max + d_max the largest left-minus-right side of any row, D the largest
  side of the bounding box of the arena and every grown obstacle, e_max the
  largest inflation, d_max the largest separation (:func:`default_big_m`;
  35 m for the thesis scenario). The thesis used M = 1e6 (``THESIS_BIG_M``),
  which gives SCIP's LP numerical trouble.
* ``TIGHT`` (default): at step t a disjunction is dropped when one of its faces
  holds on all of B_t, or when the grown obstacle's bounding box is farther
  than R_t from r_0 or R'_t from r_N; a face that can hold nowhere on B_t
  leaves its disjunction (a disjunction left with one face is a plain row);
  each row's M is its largest value on B_t (pair rows: on B^i_t - B^j_t; a
  moving vehicle is only known to be in the arena). Everything dropped is
  implied by the remaining constraints, so the feasible set and the optimum
  are those of ``REFERENCE``.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from typing import TYPE_CHECKING

import numpy as np

from formation_gym.planners.optimal.polytopes import polygon_normals
from formation_gym.planners.problem import Box, Cylinder, Obstacle, PlanningProblem, VehicleTask

if TYPE_CHECKING:
    import cvxpy as cp

#: The thesis's big-M (thesis ch. 7), selectable with ``big_m=THESIS_BIG_M``.
THESIS_BIG_M = 1e6

#: Edges of the polygon circumscribing an inflated disc: 8 edges overshoot the disc by at most 1/cos(π/8) - 1 = 8.2 %.
CIRCLE_POLYGON_SIDES = 8


class Formulation(enum.Enum):
    """Which disjunctions and big-Ms OPT* writes (module docstring)."""

    TIGHT = "tight"
    REFERENCE = "reference"


@dataclasses.dataclass(frozen=True)
class Faces:
    """Faces n_f·(r - o) >= c_f: unit ``normals`` (F, dim) and ``offsets`` (F,) m."""

    normals: np.ndarray
    offsets: np.ndarray


@dataclasses.dataclass(frozen=True)
class DisjunctionSet:
    """One obstacle or vehicle pair for planned vehicle ``vehicle``: at each of ``steps``, one ``possible`` face holds.

    Attributes:
        vehicle: The planned vehicle i.
        other: None for an obstacle, else the other vehicle j.
        moving: j is a moving obstacle (known positions), not a planned vehicle.
        faces: The faces (:class:`Faces`).
        steps: Steps t (T,) at which the disjunction is needed.
        big_m: A valid M per step and face (T, F), m.
        possible: Faces that can hold at each step (T, F); the others are left out.
    """

    vehicle: int
    other: int | None
    moving: bool
    faces: Faces
    steps: np.ndarray
    big_m: np.ndarray
    possible: np.ndarray

    @property
    def binaries(self) -> int:
        """Binaries the big-M rows need (one per possible face and step)."""
        return int(self.possible.sum())


def default_big_m(problem: PlanningProblem, inflations: list[float], separations: list[float]) -> float:
    """2 (D √dim + e_max + d_max), m: the ``REFERENCE`` big-M, valid for every row of ``problem`` (module docstring)."""
    dim = problem.dim
    e_max = max(inflations, default=0.0)
    lower, upper = problem.arena_lower.copy(), problem.arena_upper.copy()
    for obstacle in problem.obstacles:
        lo, hi = _extent(obstacle, dim)
        finite = np.isfinite(lo) & np.isfinite(hi)
        lower[finite] = np.minimum(lower[finite], lo[finite] - e_max)
        upper[finite] = np.maximum(upper[finite], hi[finite] + e_max)
    span = float(np.max(upper - lower))
    return 2.0 * (span * math.sqrt(dim) + e_max + max(separations, default=0.0))


def _extent(obstacle: Obstacle, dim: int) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(obstacle, Box):
        return obstacle.lower[:dim], obstacle.upper[:dim]
    radius = np.full(2, obstacle.radius)
    lo = np.append(obstacle.center - radius, obstacle.z_min)[:dim]
    hi = np.append(obstacle.center + radius, obstacle.z_max)[:dim]
    return lo, hi


def obstacle_faces(obstacle: Obstacle, inflation: float, dim: int, sides: int = CIRCLE_POLYGON_SIDES) -> Faces:
    """Faces of ``obstacle`` grown by ``inflation`` (m), in the order x-, x+, y-, y+ (boxes) or edges then z-, z+."""
    normals: list[np.ndarray] = []
    offsets: list[float] = []

    def add(normal: np.ndarray, offset: float) -> None:
        normals.append(normal)
        offsets.append(offset)

    def axis_faces(axis: int, lo: float, hi: float) -> None:
        unit = np.eye(dim)[axis]
        if math.isfinite(lo):
            add(-unit, -(lo - inflation))
        if math.isfinite(hi):
            add(unit, hi + inflation)

    if isinstance(obstacle, Box):
        for axis in range(dim):
            axis_faces(axis, obstacle.lower[axis], obstacle.upper[axis])
    elif isinstance(obstacle, Cylinder):
        for normal in polygon_normals(sides):
            planar = np.zeros(dim)
            planar[:2] = normal
            add(planar, obstacle.radius + inflation + float(normal @ obstacle.center))
        if dim == 3:
            axis_faces(2, obstacle.z_min, obstacle.z_max)
    return Faces(np.array(normals, dtype=float).reshape(-1, dim), np.array(offsets, dtype=float))


def pair_faces(distance: float, dim: int) -> Faces:
    """±(r^i_a - r^j_a) >= ``distance`` (m) per axis a: faces in the order +x, -x, +y, -y (, +z, -z)."""
    normals = np.concatenate([[unit, -unit] for unit in np.eye(dim)])
    return Faces(normals, np.full(2 * dim, float(distance)))


def reach_radii(speed0: float, max_speed: float, max_acceleration: float, dt: float, steps: int) -> np.ndarray:
    """R_t (t = 0..N), m: the farthest r_t can be from r_0 starting at speed ``speed0`` (module docstring)."""
    w = np.minimum(max_speed, speed0 + np.arange(steps + 1) * max_acceleration * dt)
    return np.concatenate([[0.0], np.cumsum(dt * (w[:-1] + w[1:]) / 2.0)])


@dataclasses.dataclass(frozen=True)
class ReachBoxes:
    """One vehicle's boxes B_t (``lower``, ``upper``: (N+1, dim), m) and radii R_t, R'_t (``forward``, ``backward``)."""

    lower: np.ndarray
    upper: np.ndarray
    forward: np.ndarray
    backward: np.ndarray

    @classmethod
    def of(cls, task: VehicleTask, lower: np.ndarray, upper: np.ndarray, steps: int, dt: float) -> ReachBoxes:
        """B_t of ``task`` inside the sample arena [``lower``, ``upper``] (module docstring)."""
        limits = (task.max_speed, task.max_acceleration, dt, steps)
        forward = reach_radii(float(np.linalg.norm(task.start_velocity)), *limits)
        backward = reach_radii(float(np.linalg.norm(task.goal_velocity)), *limits)[::-1]
        ahead, behind = forward[:, None], backward[:, None]
        lo = np.maximum(np.maximum(lower, task.start - ahead), task.goal - behind)
        hi = np.minimum(np.minimum(upper, task.start + ahead), task.goal + behind)
        return cls(lo, hi, forward, backward)

    @classmethod
    def arena(cls, lower: np.ndarray, upper: np.ndarray, steps: int) -> ReachBoxes:
        """Only known to stay in [``lower``, ``upper``] (a moving vehicle's positions)."""
        shape = (steps + 1, lower.size)
        unbounded = np.full(steps + 1, np.inf)
        return cls(np.broadcast_to(lower, shape).copy(), np.broadcast_to(upper, shape).copy(), unbounded, unbounded)


def _row_range(faces: Faces, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Min and max (T, F) of the row c_f - n_f·x over the boxes [lo_t, hi_t] (T, dim)."""
    n = faces.normals
    top = np.maximum(lo[:, None, :] * n, hi[:, None, :] * n).sum(axis=2)  # max of n·x
    bottom = np.minimum(lo[:, None, :] * n, hi[:, None, :] * n).sum(axis=2)  # min of n·x
    return faces.offsets - top, faces.offsets - bottom


def _box_distance(points: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> float:
    return float(np.linalg.norm(points - np.clip(points, lo, hi)))


def _bounding_box(obstacle: Obstacle, inflation: float, dim: int, sides: int) -> tuple[np.ndarray, np.ndarray]:
    """A box holding the grown obstacle (for a cylinder: its circumscribed polygon)."""
    lo, hi = _extent(obstacle, dim)
    lo, hi = lo - inflation, hi + inflation
    if isinstance(obstacle, Cylinder):
        reach = (obstacle.radius + inflation) / math.cos(math.pi / sides)
        lo[:2], hi[:2] = obstacle.center - reach, obstacle.center + reach
    return lo, hi


def _tight(
    vehicle: int, other: int | None, moving: bool, faces: Faces, lo: np.ndarray, hi: np.ndarray,
    needed: np.ndarray, big_m: float | None,
) -> DisjunctionSet | None:
    """The ``TIGHT`` set for offsets r^i_t - o_t in the boxes [lo_t, hi_t], at the steps ``needed`` may require."""
    smallest, largest = _row_range(faces, lo, hi)
    needed = needed & ~np.any(largest <= 0.0, axis=1)
    steps = np.flatnonzero(needed)
    if steps.size == 0:
        return None
    possible = smallest[steps] <= 0.0
    possible[~possible.any(axis=1)] = True  # B_t inside the obstacle: infeasible, left for the solver to prove
    m = largest[steps] if big_m is None else np.full(possible.shape, big_m)
    return DisjunctionSet(vehicle, other, moving, faces, steps, m, possible)


def _reference(
    vehicle: int, other: int | None, moving: bool, faces: Faces, steps: int, big_m: float | None
) -> DisjunctionSet:
    if big_m is None:
        raise ValueError("the REFERENCE formulation needs one big-M for every row")
    shape = (steps + 1, faces.offsets.size)
    every = np.ones(shape, dtype=bool)
    return DisjunctionSet(vehicle, other, moving, faces, np.arange(steps + 1), np.full(shape, big_m), every)


def obstacle_set(
    vehicle: int, task: VehicleTask, obstacle: Obstacle, inflation: float, reach: ReachBoxes,
    formulation: Formulation, big_m: float | None, sides: int,
) -> DisjunctionSet | None:
    """Disjunctions keeping ``vehicle`` out of ``obstacle`` grown by ``inflation`` (m); None when none is needed.

    ``big_m``: one M for every row (required by ``REFERENCE``); None: each row's tight M (``TIGHT`` only).
    """
    dim = reach.lower.shape[1]
    faces = obstacle_faces(obstacle, inflation, dim, sides)
    steps = reach.lower.shape[0] - 1
    if formulation is Formulation.REFERENCE:
        return _reference(vehicle, None, False, faces, steps, big_m)
    lo, hi = _bounding_box(obstacle, inflation, dim, sides)
    near_start = np.array([_box_distance(task.start, lo, hi) < radius for radius in reach.forward])
    near_goal = np.array([_box_distance(task.goal, lo, hi) < radius for radius in reach.backward])
    return _tight(vehicle, None, False, faces, reach.lower, reach.upper, near_start & near_goal, big_m)


def pair_set(
    vehicle: int, other: int, moving: bool, distance: float, mine: ReachBoxes, theirs: ReachBoxes,
    formulation: Formulation, big_m: float | None,
) -> DisjunctionSet | None:
    """Disjunctions keeping ``vehicle`` at L∞ distance >= ``distance`` (m) from ``other``; None when none is needed.

    ``big_m`` as in :func:`obstacle_set`.
    """
    dim = mine.lower.shape[1]
    faces = pair_faces(distance, dim)
    steps = mine.lower.shape[0] - 1
    if formulation is Formulation.REFERENCE:
        return _reference(vehicle, other, moving, faces, steps, big_m)
    lo, hi = mine.lower - theirs.upper, mine.upper - theirs.lower
    return _tight(vehicle, other, moving, faces, lo, hi, np.ones(steps + 1, dtype=bool), big_m)


def _project(offset: cp.Expression, normal: np.ndarray) -> cp.Expression:
    """offset @ normal, written as ±offset[:, a] for an axis normal (so the rows match the earlier model)."""
    axes = np.flatnonzero(normal)
    if axes.size == 1 and abs(normal[axes[0]]) == 1.0:
        column = offset[:, int(axes[0])]
        return column if normal[axes[0]] > 0 else -column
    return offset @ normal


def big_m_rows(dset: DisjunctionSet, r: cp.Expression, other: cp.Expression | None) -> list[cp.Constraint]:
    """Big-M rows of ``dset`` for positions r (N+1, dim) and the other's (N+1, dim; None for an obstacle)."""
    import cvxpy as cp  # only the SCIP and HiGHS models need it: importing the planners stays free of it

    offset = r if other is None else r - other
    if dset.steps.size != r.shape[0]:
        offset = offset[dset.steps]
    count, sides = dset.possible.shape
    b = cp.Variable((count, sides), boolean=True)
    uniform = bool(np.all(dset.big_m == dset.big_m.flat[0]))
    constraints: list[cp.Constraint] = []
    for f in range(sides):
        row = dset.faces.offsets[f] - _project(offset, dset.faces.normals[f])
        keep = np.flatnonzero(dset.possible[:, f])
        if keep.size == count:
            bound = dset.big_m.flat[0] * b[:, f] if uniform else cp.multiply(dset.big_m[:, f], b[:, f])
            constraints.append(row <= bound)
        elif keep.size:
            constraints.append(row[keep] <= cp.multiply(dset.big_m[keep, f], b[keep, f]))
    impossible = np.nonzero(~dset.possible)
    if impossible[0].size:
        constraints.append(b[impossible] == 1)
    constraints.append(cp.sum(b, axis=1) <= sides - 1)
    return constraints

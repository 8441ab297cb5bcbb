"""The IRRTOPT* tube: the IRRT* path resampled to the horizon's steps, and a radius per sample.

Resampling. The path (vertices, m) is sampled at N+1 points p_t at equal arc
length, p_0 = start, p_N = goal: the reference positions of the N steps. A
*delayed* reference holds p_t = start for the first ``hold`` steps and spreads
the path over the remaining N - hold: formation planners use it to let a
vehicle wait its turn at a shared narrow passage (the tube ties position to
time, so waiting must be in the reference).

Radius rule. The thesis's d_irrt = r_l + s_l / 2 + ṙ_max δt adds a position to
lengths and cannot be used as written. Here the tube is the largest one the
obstacles allow, with a proof that it is collision-free between samples:

    c_t = clearance(segment p_t p_{t+1}) - a_v - r̈_max δt² / 8     (t = 0..N-1)
    ρ_t = min(c_{t-1}, c_t, ρ_cap)                                  (one-sided at t = 0, N)

clearance is the Euclidean distance to the raw obstacles (:func:`~.geometry.segment_clearance`),
a_v the body radius, ρ_cap a cap (default: the arena diagonal, i.e. no
cap beyond keeping the numbers finite). Why it is safe: if
||r_t - p_t|| <= ρ_t and ||r_{t+1} - p_{t+1}|| <= ρ_{t+1}, the chord
r_t r_{t+1} lies in the convex hull of the two discs, hence within
max(ρ_t, ρ_{t+1}) <= c_t of the segment p_t p_{t+1}; with u held over the step
the flown arc leaves that chord by at most ||u|| δt² / 8 <= r̈_max δt² / 8. So
the continuous trajectory keeps the body radius from every obstacle. The
thesis margin d_l acts one stage earlier: IRRT* keeps the path d_l + a_v away
from the obstacles, which leaves room for the tube where chords cut the path's
corners. A tube with some c_t <= 0 is empty there: the planner reports it.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from formation_gym.planners.optimal.geometry import segment_clearance
from formation_gym.planners.problem import Cylinder, Obstacle


@dataclasses.dataclass(frozen=True)
class Tube:
    """Centres p_t, (N+1, dim) m, and radii ρ_t, (N+1,) m; ``empty_steps`` lists the t with c_t <= 0."""

    centres: np.ndarray
    radii: np.ndarray
    empty_steps: tuple[int, ...]


def resample(points: np.ndarray, steps: int, hold: int = 0) -> np.ndarray:
    """N+1 = ``steps`` + 1 points along the polyline ``points`` (k, dim): ``hold`` at the start, then equal arc length."""
    lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
    cumulative = np.concatenate([[0.0], np.cumsum(lengths)])
    targets = np.concatenate([np.zeros(hold), np.linspace(0.0, cumulative[-1], steps + 1 - hold)])
    return np.column_stack([np.interp(targets, cumulative, points[:, k]) for k in range(points.shape[1])])


def between_samples_allowance(max_acceleration: float | np.ndarray, dt: float) -> float | np.ndarray:
    """Largest distance (m) of the flown arc from the chord of one step (the input held over it): r̈_max δt² / 8,
    elementwise for an array of accelerations, m/s²."""
    if isinstance(max_acceleration, (int, float)):
        return max_acceleration * dt * dt / 8.0
    return np.asarray(max_acceleration) * dt * dt / 8.0


def arena_bounds(
    lower: np.ndarray, upper: np.ndarray, start: np.ndarray, goal: np.ndarray, max_acceleration: float, dt: float
) -> tuple[np.ndarray, np.ndarray]:
    """The arena [lower, upper] (m) shrunk by e = r̈_max δt² / 8 for the samples r_t, so that the flown arcs stay inside.

    The arc of one step leaves its chord by at most ||u|| δt² / 8, and the chord
    lies in the (convex) box of its end samples. The bounds are never tightened
    past the start or goal themselves.
    """
    e = between_samples_allowance(max_acceleration, dt)
    return np.minimum(lower + e, np.minimum(start, goal)), np.maximum(upper - e, np.maximum(start, goal))


def build_tube(
    centres: np.ndarray,
    obstacles: tuple[Obstacle, ...],
    *,
    body_radius: float,
    max_acceleration: float,
    dt: float,
    cap: float,
) -> Tube:
    """The tube of the radius rule in the module docstring around ``centres`` (N+1, dim)."""
    return build_tubes([centres], obstacles, body_radii=[body_radius], max_accelerations=[max_acceleration], dt=dt, cap=cap)[0]


def build_tubes(
    centres: list[np.ndarray],
    obstacles: tuple[Obstacle, ...],
    *,
    body_radii: list[float],
    max_accelerations: list[float],
    dt: float,
    cap: float,
) -> list[Tube]:
    """:func:`build_tube` for several vehicles with one batched clearance computation."""
    starts = np.vstack([c[:-1] for c in centres])
    ends = np.vstack([c[1:] for c in centres])
    clearance = segment_clearance(starts, ends, obstacles)
    tubes = []
    offset = 0
    for c_points, radius, acceleration in zip(centres, body_radii, max_accelerations):
        steps = c_points.shape[0] - 1
        c = clearance[offset : offset + steps] - radius - between_samples_allowance(acceleration, dt)
        offset += steps
        c = np.minimum(c, cap)
        radii = np.minimum(np.concatenate([c[:1], c]), np.concatenate([c, c[-1:]]))
        tubes.append(Tube(c_points, np.maximum(radii, 0.0), tuple(int(t) for t in np.flatnonzero(c <= 0.0))))
    return tubes


def narrow_stretch_discs(tube: Tube, distance: float, growth: float) -> tuple[Cylinder, ...]:
    """Discs (cylinders in 3D) over the stretches of ``tube`` too narrow for another vehicle to pass its owner.

    A chord p_t p_{t+1} is *narrow* when r_t = max(ρ_t, ρ_{t+1}) < ``distance`` (the
    pair's separation-row offset d, m): the owner flies within r_t of the chord,
    and the free space there has no room for a second vehicle beside it. A
    second vehicle whose path keeps r_t + d from the chord can pass the owner at
    any time. The discs are raw obstacles for a sampling planner that grows
    them by ``growth`` (its planning margin, m): radius r_t + d - growth (at
    least 1 mm), centres along the chord at most a quarter of the grown radius
    apart, so their union covers the chord's r_t + d neighbourhood to within 1 %.
    """
    centres, radii = tube.centres, tube.radii
    discs: list[Cylinder] = []
    for t in np.flatnonzero(np.maximum(radii[:-1], radii[1:]) < distance):
        reach = max(radii[t], radii[t + 1]) + distance
        a, b = centres[t], centres[t + 1]
        count = int(np.ceil(4.0 * np.linalg.norm(b - a) / reach)) + 1
        radius = max(reach - growth, 1e-3)
        for point in np.linspace(a, b, count):
            span = () if point.shape[0] == 2 else (point[2] - radius, point[2] + radius)
            discs.append(Cylinder(point[:2], radius, *span))
    return tuple(discs)

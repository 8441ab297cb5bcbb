"""First routes of the SCP planner around the obstacles: shortest paths on a coarse 8-connected grid (2D).

Frame and units: world ENU, m. The linearised keep-out rows only see the
obstacles near the current iterate, so SCP keeps the homotopy class of its
first reference: a reference that threads a gap narrower than two keep-out
distances (obstacles of a random field often nearly touch) can never leave it.
The first reference therefore follows, per vehicle, the straight start-goal
segment where that is clear by the keep-out k_v, else a shortest grid path:

* cells of side c = (longest arena side) / ``GRID_CELLS``; a cell is free when
  its centre clears every obstacle by max_v k_v + c / √2, so every grid edge
  (within c / √2 of one of its end centres) clears the obstacles by max_v k_v;
* start and goal join the nearest free cell; one ``scipy.sparse.csgraph.dijkstra``
  call serves every vehicle (one source per distinct start).

Vehicles are routed independently (mutual conflicts are SCP's job). A 3D
problem, or a vehicle whose start and goal cells are not joined, keeps the
straight segment. The route is only a reference for the linearisation, never
flown as such, so the grid's conservatism costs nothing in the final plan.
"""

from __future__ import annotations

import math

import numpy as np

from formation_gym.planners.problem import PlanningProblem
from formation_gym.planners.scp.geometry import ObstacleArrays

#: Cells along the longest arena side.
GRID_CELLS = 96
#: The 8-neighbourhood as four undirected steps.
_STEPS = ((1, 0), (0, 1), (1, 1), (1, -1))


def _clearance(obstacles: ObstacleArrays, points: np.ndarray) -> np.ndarray:
    """Distance (m) from each point (S, dim) to the nearest obstacle (0 inside)."""
    which = np.tile(np.arange(obstacles.count), points.shape[0])
    repeated = np.repeat(points, obstacles.count, axis=0)
    gaps = np.linalg.norm(repeated - obstacles.nearest(repeated, which), axis=1)
    return gaps.reshape(points.shape[0], obstacles.count).min(axis=1)


def _nearest_cell(centres: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Index of the cell centre (C, 2) nearest to each point (S, 2)."""
    return np.argmin(np.linalg.norm(centres[None] - points[:, None], axis=2), axis=1)


def first_routes(problem: PlanningProblem, obstacles: ObstacleArrays, keep_out: np.ndarray) -> list[np.ndarray]:
    """One polyline (k_v, dim) m per vehicle from its start to its goal (see the module docstring)."""
    tasks = problem.vehicles
    starts = np.stack([t.start for t in tasks])
    goals = np.stack([t.goal for t in tasks])
    routes = [np.stack([s, g]) for s, g in zip(starts, goals)]
    if obstacles.count == 0 or problem.dim != 2:
        return routes
    which = np.repeat(np.arange(obstacles.count), len(tasks))
    _, _, gap = obstacles.closest(np.tile(starts, (obstacles.count, 1)), np.tile(goals, (obstacles.count, 1)), which)
    blocked = np.flatnonzero(gap.reshape(obstacles.count, len(tasks)).min(axis=0) < keep_out)
    if blocked.size == 0:
        return routes
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    lower, upper = problem.arena_lower, problem.arena_upper
    cell = float((upper - lower).max()) / GRID_CELLS
    counts = np.maximum(np.floor((upper - lower) / cell).astype(int), 1)
    ix, iy = np.meshgrid(np.arange(counts[0]), np.arange(counts[1]), indexing="ij")
    centres = lower + (np.stack([ix, iy], axis=-1).reshape(-1, 2) + 0.5) * cell
    free = (_clearance(obstacles, centres) >= keep_out.max() + cell / math.sqrt(2.0)).reshape(counts)
    cells = np.argwhere(free)
    if cells.shape[0] < 2:
        return routes
    node = -np.ones(counts, dtype=int)
    node[free] = np.arange(cells.shape[0])
    tails, heads, weights = [], [], []
    for step in _STEPS:
        neighbour = cells + step
        inside = np.all((neighbour >= 0) & (neighbour < counts), axis=1)
        joined = inside.copy()
        joined[inside] = free[neighbour[inside, 0], neighbour[inside, 1]]
        tails.append(node[cells[joined, 0], cells[joined, 1]])
        heads.append(node[neighbour[joined, 0], neighbour[joined, 1]])
        weights.append(np.full(int(joined.sum()), cell * math.hypot(*step)))
    size = cells.shape[0]
    graph = csr_matrix((np.concatenate(weights), (np.concatenate(tails), np.concatenate(heads))), shape=(size, size))
    free_centres = centres.reshape(*counts, 2)[free]
    sources, targets = (_nearest_cell(free_centres, points[blocked]) for points in (starts, goals))
    unique, source_row = np.unique(sources, return_inverse=True)
    distance, predecessor = dijkstra(graph, directed=False, indices=unique, return_predecessors=True)
    for k, vehicle in enumerate(blocked):
        row, target = source_row[k], targets[k]
        if not np.isfinite(distance[row, target]):
            continue
        path = [target]
        while path[-1] != unique[row]:
            path.append(predecessor[row, path[-1]])
        routes[vehicle] = np.vstack([starts[vehicle], free_centres[path[::-1]], goals[vehicle]])
    return routes

"""The first reference of the SCP planner: each vehicle's route, timed rest to rest, straight ones bent to the right.

Frame and units: world ENU, m, s. Vehicle v follows its route (:mod:`.routes`,
a polyline of length L) at arc length L φ(s), s = t / N, with the
rest-to-rest cubic φ(s) = 3 s² - 2 s³ (the minimum-Σ||u||² timing of a straight
flight). A straight route (start -> goal) is bent by b sin(π s) w_v, w_v the
horizontal unit vector to the right of r_N - r_0 and b the bend (m): vehicles
that meet head-on on straight lines would give the linearisation no side to
pass on; bent to the right they pass right of each other (a roundabout for a
swap across a circle). The reference centres the trust region of the first
step (which plans every vehicle alone, :mod:`.planner`) and sets where its
obstacle rows are linearised; it need not be flyable.
"""

from __future__ import annotations

import numpy as np

from formation_gym.planners.scp.geometry import right_of


def _along(route: np.ndarray, fractions: np.ndarray) -> np.ndarray:
    """Points at the arc-length ``fractions`` (n,) in [0, 1] of the polyline ``route`` (k, dim)."""
    lengths = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(route, axis=0), axis=1))])
    if lengths[-1] <= 0.0:
        return np.repeat(route[:1], fractions.shape[0], axis=0)
    return np.column_stack([np.interp(fractions * lengths[-1], lengths, route[:, k]) for k in range(route.shape[1])])


def initial_reference(routes: list[np.ndarray], steps: int, bend: float) -> np.ndarray:
    """Reference positions (M, N+1, dim) m along ``routes`` (one polyline per vehicle), see the module docstring."""
    s = np.linspace(0.0, 1.0, steps + 1)
    timing = 3.0 * s**2 - 2.0 * s**3
    reference = np.stack([_along(route, timing) for route in routes])
    straight = np.array([route.shape[0] == 2 for route in routes])
    right = right_of(np.stack([route[-1] - route[0] for route in routes]))
    return reference + (bend * straight)[:, None, None] * np.sin(np.pi * s)[None, :, None] * right[:, None, :]

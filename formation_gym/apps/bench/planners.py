"""``formation-gym bench planners``: time and cost per planner per scenario, as bench JSON lines.

Each case function returns the records of one planner family; :func:`main`
runs them in order and prints each family's records as soon as they exist.

Minimum-derivative cases (issue target: <= 5 ms for 100 waypoints, linear
growth). Routes are seeded random walks (unit steps in 3D) of K points, K-1
pieces, fitted with n = 4 (minimum snap). Two timings per K:

* ``min_snap_fit_K`` : the banded solve for the durations of the r̈_max rule,
  against ``min_snap_dense_kkt_K``, the dense KKT solve of the same QP in the
  same run (``ratio`` = dense time / banded time, higher is better);
* ``min_snap_plan_K`` : rule + fit + peak scaling + refit, i.e. the whole
  trajectory generation of the planner without verification;
* ``min_snap_verify_K`` : :func:`~formation_gym.planners.verify.verify_plan` of
  that trajectory (arena: the route's box grown by ``VERIFY_PADDING_M``; the
  continuous-curve proof included), and ``min_snap_plan_verified_K``, the
  planner's ``plan`` (generation + verification) against ``min_snap_plan_K``
  (issue target: <= 10 ms at K = 100).

The dense reference is skipped where its matrix would not fit comfortably in
memory (more than ``DENSE_LIMIT_BYTES``); the record says how much it needed.
"""

from __future__ import annotations

import argparse
import importlib
import statistics
from collections.abc import Callable

import numpy as np

from formation_gym.apps.bench.timing import BenchRecord, Better, emit, time_repeats
from formation_gym.planners.min_derivative import DerivativeOrder, fit
from formation_gym.planners.min_derivative_kkt import dense_kkt_coefficients
from formation_gym.planners.min_derivative_planner import MinimumDerivativePlanner
from formation_gym.planners.problem import PlanningProblem, VehicleTask
from formation_gym.planners.time_allocation import bound_rule
from formation_gym.planners.verify import verify_plan

BENCH = "planners"
#: Largest dense KKT matrix the reference may build, bytes.
DENSE_LIMIT_BYTES = 256 * 2**20
#: Route sizes (points) of the minimum-derivative cases; ``--quick`` drops the last.
WAYPOINT_COUNTS = (5, 10, 50, 100, 1000)
#: Margin between the route's bounding box and the verification arena, m.
VERIFY_PADDING_M = 1.0


def _random_route(points: int, seed: int) -> np.ndarray:
    steps = np.random.default_rng(seed).normal(size=(points - 1, 3))
    return np.vstack([np.zeros(3), np.cumsum(steps / np.linalg.norm(steps, axis=1, keepdims=True), axis=0)])


def _dense_bytes(pieces: int, order: int) -> int:
    unknowns = 2 * order * pieces
    constraints = 2 * order + (pieces - 1) * (order + 1)
    return 8 * (unknowns + constraints) ** 2


def min_derivative_records(repeats: int, quick: bool) -> list[BenchRecord]:
    """Banded vs dense-KKT minimum-snap timings (module docstring)."""
    order = DerivativeOrder.SNAP
    records = []
    for points in WAYPOINT_COUNTS[:-1] if quick else WAYPOINT_COUNTS:
        route = _random_route(points, seed=points)
        durations = bound_rule(route, order, max_speed=2.0, max_acceleration=2.0)
        task = VehicleTask(start=route[0], goal=route[-1], waypoints=route[1:-1], max_speed=2.0, max_acceleration=2.0)
        planner = MinimumDerivativePlanner(order)
        pieces = points - 1
        extra: dict[str, float | str] = {"waypoints": points, "pieces": pieces}
        fit_ms = tuple(1e3 * s for s in time_repeats(lambda: fit(route, durations, order), repeats=repeats))
        plan_ms = tuple(1e3 * s for s in time_repeats(lambda: planner.fit_vehicle(task), repeats=repeats))
        plan = BenchRecord(
            BENCH,
            f"min_snap_plan_{points}",
            "ms",
            plan_ms,
            Better.LOWER,
            extra={**extra, "us_per_piece": round(1e3 * statistics.median(plan_ms) / pieces, 3)},
        )
        dense_bytes = _dense_bytes(pieces, int(order))
        if dense_bytes > DENSE_LIMIT_BYTES:
            skipped = {"dense_reference": f"skipped: needs {dense_bytes / 2**30:.2f} GiB"}
            records += [
                BenchRecord(BENCH, f"min_snap_fit_{points}", "ms", fit_ms, Better.LOWER, extra={**extra, **skipped}),
                plan,
            ]
            continue
        reference_coefficients = dense_kkt_coefficients(route, durations, order)
        agreement = float(np.abs(reference_coefficients - fit(route, durations, order).normalised).max())
        dense_ms = tuple(
            1e3 * s
            for s in time_repeats(lambda: dense_kkt_coefficients(route, durations, order), repeats=max(1, repeats // 2))
        )
        dense = BenchRecord(BENCH, f"min_snap_dense_kkt_{points}", "ms", dense_ms, Better.LOWER, extra=extra)
        banded = BenchRecord(
            BENCH,
            f"min_snap_fit_{points}",
            "ms",
            fit_ms,
            Better.LOWER,
            extra={**extra, "max_coefficient_difference": agreement},
        )
        records += [banded.compared_to(dense), dense, plan]
    return records


def min_snap_verification_records(repeats: int, quick: bool) -> list[BenchRecord]:
    """Verification of the minimum-snap plans, alone and inside ``plan`` (module docstring)."""
    order = DerivativeOrder.SNAP
    records = []
    for points in WAYPOINT_COUNTS[:-1] if quick else WAYPOINT_COUNTS:
        route = _random_route(points, seed=points)
        task = VehicleTask(start=route[0], goal=route[-1], waypoints=route[1:-1], max_speed=2.0, max_acceleration=2.0)
        problem = PlanningProblem(
            (task,), (), dim=3, arena_lower=route.min(axis=0) - VERIFY_PADDING_M, arena_upper=route.max(axis=0) + VERIFY_PADDING_M
        )
        planner = MinimumDerivativePlanner(order)
        trajectory = planner.fit_vehicle(task)[0].trajectory
        report = verify_plan(problem, (trajectory,))
        extra: dict[str, float | str] = {"waypoints": points, "duration_s": round(trajectory.duration, 3), "verified": report.ok}
        ms = {
            name: tuple(1e3 * s for s in time_repeats(action, repeats=repeats))
            for name, action in (
                ("fit", lambda: planner.fit_vehicle(task)),
                ("verify", lambda: verify_plan(problem, (trajectory,))),
                ("plan", lambda: planner.plan(problem)),
            )
        }
        fit_only = BenchRecord(BENCH, f"min_snap_plan_{points}", "ms", ms["fit"], Better.LOWER, extra=extra)
        records += [
            BenchRecord(BENCH, f"min_snap_verify_{points}", "ms", ms["verify"], Better.LOWER, extra=extra),
            BenchRecord(BENCH, f"min_snap_plan_verified_{points}", "ms", ms["plan"], Better.LOWER, extra=extra).compared_to(fit_only),
        ]
    return records


#: The case families, run in this order.
CASES: tuple[Callable[[int, bool], list[BenchRecord]], ...] = (min_derivative_records, min_snap_verification_records)


def main(args: argparse.Namespace) -> int:
    """Run every case family with ``args.repeats`` repeats (fewer cases with ``args.quick``); exit code 0."""
    for cases in CASES:
        emit(cases(args.repeats, args.quick))
    emit(importlib.import_module("formation_gym.apps.bench.planners_optimal").records(args))  # the OPT*, IRRT* and IRRTOPT* cases
    emit(importlib.import_module("formation_gym.apps.bench.planners_scp").records(args))  # the SCP formation cases
    return 0

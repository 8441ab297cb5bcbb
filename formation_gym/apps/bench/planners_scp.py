"""Bench cases of the SCP formation planner (``scp``) for ``formation-gym bench planners``.

Scenarios (2D, separation 0.5 m, as the other formation benches):

* ``scp_swap<n>``: ``swap_problem(n)`` on a circle of radius max(3, n / 4) m (neighbours 1.57-2.3 m
  apart), δt = 0.5 s: every vehicle crosses the centre, the hard case for pairwise separation;
* ``scp_field<n>``: ``random_field(10, n, default_rng(1))`` on a 20 m (n = 8), 30 m (16) or 40 m (32)
  field, δt = 1 s: 10 obstacles and crossing flows.

Per scenario: ``<scenario>/scp/time`` (s, wall time of the whole ``plan`` call, verification included,
median of ``repeats`` calls after a first one; ``cold_s`` is that first call, which also imports Clarabel;
``cpu_s`` the median process time, less sensitive to other load on a shared machine) and
``<scenario>/scp/cost`` (Σ||u_t||², OPTACC's J_0; ``energy_integral`` = ∫||r̈||² dt = J δt). Both carry
the reference measured in the same run where it found a plan: IRRTOPTACC (centralised; prioritised
above 16 vehicles, where the centralised cvxpy compile alone takes minutes), so ``ratio`` =
IRRTOPTACC / SCP (> 1: SCP faster or cheaper); the reference is capped at ``REFERENCE_TIME_LIMIT_S``
and its own records say its status. Without
``--quick`` the 8-vehicle scenarios also run OPTACC on SCIP capped at ``OPT_TIME_LIMIT_S``; its
verification status is part of the record (its sample-based separation need not hold between samples).
``--quick`` keeps the 8- and 16-vehicle scenarios. ``python -m formation_gym.apps.bench.planners_scp
[--repeats N] [--quick]`` runs these cases alone.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time
from collections.abc import Callable

import numpy as np

from formation_gym.apps.bench.timing import BenchRecord, Better
from formation_gym.planners.base import make_planner
from formation_gym.planners.problem import PlanningProblem, random_field, swap_problem
from formation_gym.planners.result import Plan

BENCH = "planners"
#: Minimum centre distance of every scenario, m.
SEPARATION_M = 0.5
#: ``Plan.details`` entries copied into the records.
DETAILS = ("iterations", "clarabel_time_s", "energy_integral", "irrt_time_s", "qp_time_s")
#: Field side per formation size, m.
FIELD_SIZE_M = {8: 20.0, 16: 30.0, 32: 40.0}
#: Wall-time cap of one OPT* solve, s (a capped run reports its incumbent and gap).
OPT_TIME_LIMIT_S = 60.0
#: Above this many vehicles IRRTOPTACC runs prioritised (its centralised joint QP compiles for minutes).
CENTRALISED_LIMIT = 16
#: Wall-time cap of the IRRTOPTACC reference, s (prioritised on 32 vehicles ran 77 s without a plan).
REFERENCE_TIME_LIMIT_S = 60.0


def swap(count: int) -> PlanningProblem:
    """The antipodal swap of ``count`` vehicles (module docstring)."""
    return swap_problem(count, circle_radius=max(3.0, count / 4.0), separation=SEPARATION_M)


def field(count: int) -> PlanningProblem:
    """The seeded field crossing of ``count`` vehicles (module docstring)."""
    problem = random_field(10, count, np.random.default_rng(1), size=FIELD_SIZE_M[count], dt=1.0)
    return dataclasses.replace(problem, separation=SEPARATION_M)


@dataclasses.dataclass(frozen=True)
class _Run:
    """The last plan of a case and its wall and process times (s): the first call, then each repeat."""

    plan: Plan
    cold_s: float
    wall_s: tuple[float, ...]
    cpu_s: tuple[float, ...]


def _timed(action: Callable[[], Plan]) -> tuple[Plan, float, float]:
    wall, cpu = time.perf_counter(), time.process_time()
    plan = action()
    return plan, time.perf_counter() - wall, time.process_time() - cpu


def _run(name: str, options: dict, problem: PlanningProblem, repeats: int, time_limit_s: float | None = None) -> _Run:
    """One cold call, then ``repeats`` more (0: the cold call is the only sample), each timed around ``plan``."""
    planner = make_planner(name, **options)
    plan, cold, cold_cpu = _timed(lambda: planner.plan(problem, time_limit_s=time_limit_s))
    timed = [_timed(lambda: planner.plan(problem, time_limit_s=time_limit_s)) for _ in range(repeats)]
    if not timed:
        return _Run(plan, cold, (cold,), (cold_cpu,))
    return _Run(timed[-1][0], cold, tuple(t[1] for t in timed), tuple(t[2] for t in timed))


def _records(
    scenario: str, label: str, problem: PlanningProblem, run: _Run, reference: tuple[BenchRecord, BenchRecord] | None
) -> tuple[BenchRecord, ...]:
    """The time record and, for an ok plan, the cost record, compared with ``reference`` (time, cost) if any."""
    plan = run.plan
    extra: dict[str, float | str] = {
        "status": plan.status.value,
        "verified": bool(plan.verification and plan.verification.ok),
        "cold_s": round(run.cold_s, 6),
        "cpu_s": round(statistics.median(run.cpu_s), 6),
        "vehicles": len(problem.vehicles),
    }
    extra.update({k: round(v, 6) for k, v in plan.details.items() if k in DETAILS})
    if plan.gap is not None:
        extra["gap"] = plan.gap
    if not plan.ok:
        extra["reason"] = plan.reason[:200]
    timing = BenchRecord(BENCH, f"{scenario}/{label}/time", "s", run.wall_s, Better.LOWER, extra=extra)
    if reference is not None:
        timing = timing.compared_to(reference[0])
    if plan.objective is None or not plan.ok:
        return (timing,)
    cost = BenchRecord(BENCH, f"{scenario}/{label}/cost", "J", (plan.objective,), Better.LOWER, extra=extra)
    return timing, cost.compared_to(reference[1]) if reference is not None else cost


def scenario_records(scenario: str, problem: PlanningProblem, repeats: int, *, with_opt: bool) -> list[BenchRecord]:
    """IRRTOPTACC (the reference), OPTACC where asked, then SCP on one problem."""
    count = len(problem.vehicles)
    mode = "centralised" if count <= CENTRALISED_LIMIT else "prioritised"
    reference_run = _run("irrtoptacc", {"coordination": mode}, problem, 0, REFERENCE_TIME_LIMIT_S)
    out = list(_records(scenario, f"irrtoptacc_{mode}", problem, reference_run, None))
    reference = (out[0], out[1]) if len(out) == 2 else None
    if with_opt:
        out += _records(scenario, "optacc_scip", problem, _run("optacc", {}, problem, 0, OPT_TIME_LIMIT_S), None)
    out += _records(scenario, "scp", problem, _run("scp", {}, problem, repeats), reference)
    return out


def records(args: argparse.Namespace) -> list[BenchRecord]:
    """Swap and field scenarios with 8, 16 and 32 vehicles (``--quick``: 8 and 16)."""
    repeats = max(1, args.repeats)
    out: list[BenchRecord] = []
    for count in (8, 16) if args.quick else (8, 16, 32):
        out += scenario_records(f"scp_swap{count}", swap(count), repeats, with_opt=not args.quick and count == 8)
        out += scenario_records(f"scp_field{count}", field(count), repeats, with_opt=not args.quick and count == 8)
    return out


if __name__ == "__main__":
    from formation_gym.apps.bench.timing import emit

    parser = argparse.ArgumentParser(description="SCP formation bench cases (JSON lines)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--quick", action="store_true")
    emit(records(parser.parse_args()))

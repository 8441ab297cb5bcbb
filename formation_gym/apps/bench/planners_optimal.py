"""Bench cases of the OPT*, IRRT* and IRRTOPT* planners for ``formation-gym bench planners``.

Per scenario and planner two records: ``<scenario>/<planner>/time`` (s, wall
time of ``plan``, median of the repeats) and ``<scenario>/<planner>/cost``
(the planner's ``Plan.objective``: Σ J_k for OPT*/IRRTOPT*, path length in m
for the sampling planners). Cost records carry ``reference`` = the exact
optimum of the same scenario (OPTACC, gap 1e-4) or, for path
lengths, OMPL's best (the shortest path of every OMPL algorithm at
``BEST_ITERATIONS``); ``ratio`` = reference / ours (1 = as good, lower is
worse). Every record says ``status`` and ``verified``; a plan that is not ok
has no cost record. ``cold_s`` is the first call's time (OPT*: cvxpy compiles the
problem; IRRTOPT* builds its sparse QP, see ``irrtopt_cold/*``); the timed repeats come after it. Scenarios: the thesis scenario (1 UAV; δt = 1, 0.5, and
0.2 s without ``--quick``), a 2-UAV swap, 2 UAVs + 5 obstacles, random fields
with 5 and 20 obstacles, 4 and 8 UAVs crossing a 20 m field (16 UAVs: 30 m)
with 10 obstacles (separation 0.5 m), and the IRRT* iteration-budget rule against a
fixed budget of the same total iterations.

OPTACC itself (default: the disjunctive branch-and-bound, tight formulation)
is timed against ``optacc_scip_reference``, the earlier model (every step and
face, one big-M, on SCIP), measured in the same run: on the thesis scenarios
with the repeats interleaved (new, SCIP on the tight model, reference; one
untimed warm-up call of each first), elsewhere one reference call. The time
record's ``ratio`` is reference / ours (the speed-up) and
``fraction_of_reference`` ours / reference.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

from formation_gym.apps.bench.timing import BenchRecord, Better
from formation_gym.planners.base import make_planner
from formation_gym.planners.optimal.budget import iteration_budget
from formation_gym.planners.optimal.sampling import SamplingAlgorithm, plan_path
from formation_gym.planners.problem import PlanningProblem, random_field, swap_problem, thesis_scenario
from formation_gym.planners.result import Plan

BENCH = "planners"
BEST_ITERATIONS = 3000
#: Wall-time cap of one OPT* solve in the bench, s (a capped run reports its incumbent and gap).
OPT_TIME_LIMIT_S = 120.0


def _run(
    planner_name: str, options: dict, problem: PlanningProblem, repeats: int, time_limit: float | None = None
) -> tuple[Plan, tuple[float, ...], float]:
    """The last plan, the times of ``repeats`` calls after a first (cold) call, and that cold call's time (s).

    With ``repeats`` = 1 the single call is both (OPT* and slow cases)."""
    planner = make_planner(planner_name, **options)
    first = planner.plan(problem, seed=0, time_limit_s=time_limit)
    plans = [planner.plan(problem, seed=0, time_limit_s=time_limit) for _ in range(repeats - 1)] or [first]
    return plans[-1], tuple(p.solve_time_s for p in plans), first.solve_time_s


def _records(scenario: str, label: str, run: tuple[Plan, tuple[float, ...], float], reference: BenchRecord | None) -> list[BenchRecord]:
    plan, times, cold = run
    extra: dict[str, float | str] = {
        "status": plan.status.value, "verified": bool(plan.verification and plan.verification.ok), "cold_s": round(cold, 6)
    }
    extra.update({k: round(v, 6) for k, v in plan.details.items() if k in ("irrt_time_s", "qp_time_s", "binaries", "nodes", "max_hold_steps")})
    if plan.gap is not None:
        extra["gap"] = plan.gap
    records = [BenchRecord(BENCH, f"{scenario}/{label}/time", "s", times, Better.LOWER, extra=extra)]
    if plan.ok and plan.objective is not None:
        cost = BenchRecord(BENCH, f"{scenario}/{label}/cost", "J" if "opt" in label else "m", (plan.objective,), Better.LOWER, extra=extra)
        records.append(cost.compared_to(reference) if reference is not None else cost)
    return records


def _ompl_best(problem: PlanningProblem) -> BenchRecord:
    lengths = [plan_path(problem, 0, a, seed=0, iterations=BEST_ITERATIONS, time_limit_s=None).length for a in SamplingAlgorithm]
    return BenchRecord(BENCH, "ompl_best", "m", (min(lengths),), Better.LOWER)


#: OPTACC variants timed against each other: the default, SCIP on the tight model, and the earlier model on SCIP.
OPT_VARIANTS: dict[str, dict[str, str]] = {
    "optacc": {},
    "optacc_scip_tight": {"solver": "scip"},
    "optacc_scip_reference": {"solver": "scip", "formulation": "reference"},
}


def _interleaved(problem: PlanningProblem, labels: tuple[str, ...], repeats: int) -> dict[str, tuple[Plan, tuple[float, ...], float]]:
    """Per OPTACC variant: last plan, ``repeats`` times with the variants interleaved, and an untimed warm-up's time."""
    planners = {label: make_planner("optacc", **OPT_VARIANTS[label]) for label in labels}
    cold = {label: planner.plan(problem, seed=0, time_limit_s=OPT_TIME_LIMIT_S).solve_time_s for label, planner in planners.items()}
    plans: dict[str, list[Plan]] = {label: [] for label in labels}
    for _ in range(repeats):
        for label, planner in planners.items():
            plans[label].append(planner.plan(problem, seed=0, time_limit_s=OPT_TIME_LIMIT_S))
    return {label: (found[-1], tuple(p.solve_time_s for p in found), cold[label]) for label, found in plans.items()}


def _exact_optacc(scenario: str, problem: PlanningProblem, repeats: int, *, interleave: bool) -> tuple[list[BenchRecord], BenchRecord | None]:
    """Centralised OPTACC and the earlier model on SCIP: their records and OPTACC's cost record (the exact reference).

    ``interleave``: time every :data:`OPT_VARIANTS` entry ``repeats`` times, interleaved; else OPTACC ``repeats``
    times and the reference once."""
    if interleave:
        runs = _interleaved(problem, tuple(OPT_VARIANTS), repeats)
    else:
        runs = {
            "optacc": _run("optacc", OPT_VARIANTS["optacc"], problem, repeats, OPT_TIME_LIMIT_S),
            "optacc_scip_reference": _run("optacc", OPT_VARIANTS["optacc_scip_reference"], problem, 1, OPT_TIME_LIMIT_S),
        }
    reference = _records(scenario, "optacc_scip_reference", runs.pop("optacc_scip_reference"), None)
    optimum = reference[1] if len(reference) > 1 else None
    records, exact = list(reference), None
    for label, run in runs.items():
        timed, *cost = _records(scenario, label, run, optimum)
        fraction = {"fraction_of_reference": round(timed.median / reference[0].median, 4)}
        records += [dataclasses.replace(timed.compared_to(reference[0]), extra={**timed.extra, **fraction}), *cost]
        if label == "optacc" and cost:
            exact = cost[0]
    return records, exact


def single_vehicle(scenario: str, problem: PlanningProblem, repeats: int, *, with_opt: bool, interleave: bool = False) -> list[BenchRecord]:
    """OPT* (branch-and-bound, SCIP, HiGHS MILP), IRRTOPT*, and the OMPL path planners on one single-vehicle problem."""
    records, exact = _exact_optacc(scenario, problem, repeats, interleave=interleave) if with_opt else ([], None)
    if with_opt:
        records += _records(scenario, "optacc_highs_milp", _run("optacc", {"solver": "highs"}, problem, 1, OPT_TIME_LIMIT_S), exact)
    for name in ("irrtoptacc", "irrtoptdacc", "irrtoptddacc"):
        records += _records(scenario, name, _run(name, {}, problem, repeats), exact if name == "irrtoptacc" else None)
    best = dataclasses.replace(_ompl_best(problem), case=f"{scenario}/ompl_best_{BEST_ITERATIONS}")
    records.append(best)
    for name in ("rrt", "rrtstar", "irrt", "bitstar"):
        records += _records(scenario, f"{name}_300", _run(name, {"iterations": 300}, problem, repeats), best)
    return records


def formation(scenario: str, problem: PlanningProblem, repeats: int, *, with_opt: bool) -> list[BenchRecord]:
    """IRRTOPTACC in the three coordination modes (and OPT* centralised where asked)."""
    records, exact = _exact_optacc(scenario, problem, repeats, interleave=False) if with_opt else ([], None)
    if with_opt:
        records += _records(scenario, "optacc_distributed", _run("optacc", {"coordination": "distributed"}, problem, 1, OPT_TIME_LIMIT_S), exact)
    for mode in ("centralised", "prioritised", "distributed"):
        records += _records(scenario, f"irrtoptacc_{mode}", _run("irrtoptacc", {"coordination": mode}, problem, repeats), exact)
    return records


def budget_rule(count: int) -> list[BenchRecord]:
    """IRRT* with the budget rule vs fixed budgets, on seeded fields of 0-20 obstacles.

    Two fixed budgets: the same total iterations as the rule, and (scaled by the
    measured time ratio) about the same total time, since iterations in
    cluttered fields cost more than in open ones.
    """
    fields = [random_field(n, 1, np.random.default_rng(100 + s), dt=0.5) for n in (0, 5, 10, 20) for s in range(count)]
    reference = [plan_path(f, 0, SamplingAlgorithm.INFORMED_RRT_STAR, seed=9, iterations=BEST_ITERATIONS, time_limit_s=None).length for f in fields]

    def run(label: str, iterations: list[int]) -> tuple[BenchRecord, float]:
        began = time.perf_counter()
        results = [plan_path(f, 0, SamplingAlgorithm.INFORMED_RRT_STAR, seed=0, iterations=n, time_limit_s=None) for f, n in zip(fields, iterations)]
        total = time.perf_counter() - began
        ratios = [r.length / best for r, best in zip(results, reference)]
        extra = {"fields": len(fields), "total_iterations": int(sum(iterations)), "total_time_s": round(total, 4),
                 "worst_query_time_s": round(max(r.wall_time_s for r in results), 4), "worst_cost_ratio": round(max(ratios), 5)}
        return BenchRecord(BENCH, f"irrt_budget_{label}/mean_cost_ratio", "ratio", (float(np.mean(ratios)),), Better.LOWER, extra=extra), total

    budgets = [iteration_budget(f) for f in fields]
    rule, rule_time = run("rule", budgets)
    same_iterations = round(float(np.mean(budgets)))
    fixed, fixed_time = run(f"fixed_{same_iterations}_same_iterations", [same_iterations] * len(fields))
    same_time = round(same_iterations * rule_time / fixed_time)
    timed, _ = run(f"fixed_{same_time}_same_time", [same_time] * len(fields))
    return [rule.compared_to(fixed), rule.compared_to(timed), fixed, timed]


#: Measured in a fresh interpreter: the first IRRTOPT* plan of a process, a new planner object's plan, warm plans.
_COLD_START_CHILD = """
import json, sys, time
t = time.perf_counter()
from formation_gym.planners import make_planner
from formation_gym.planners.problem import swap_problem, thesis_scenario
imported = time.perf_counter() - t
kind, dt, repeats = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
problem = thesis_scenario(dt) if kind == "thesis" else swap_problem(2, dt=dt)
t = time.perf_counter(); planner = make_planner("irrtoptacc"); made = time.perf_counter() - t
first = planner.plan(problem, seed=0)
fresh = make_planner("irrtoptacc").plan(problem, seed=0)
warm = [planner.plan(problem, seed=0) for _ in range(repeats)]
print(json.dumps({"import_s": imported, "make_planner_s": made, "first_s": first.solve_time_s, "new_object_s": fresh.solve_time_s,
                  "warm_s": [p.solve_time_s for p in warm], "objectives": [first.objective, fresh.objective, warm[-1].objective]}))
"""


def irrtopt_cold_start(repeats: int) -> list[BenchRecord]:
    """IRRTOPTACC's first plan in a fresh process against its warm plans (same process, same problem).

    ``irrtopt_cold/<scenario>/first_plan`` (s) is compared with ``.../warm_plan``
    (issue target: ratio >= 0.5, i.e. the first plan costs at most twice a warm
    one); ``make_planner_s`` is the first planner's construction, which loads
    OMPL and Clarabel, and ``new_object_s`` a second planner object's first plan.
    """
    import json
    import subprocess
    import sys

    out = []
    for label, kind, dt in (("thesis", "thesis", 0.5), ("swap2", "swap", 0.5)):
        child = subprocess.run([sys.executable, "-c", _COLD_START_CHILD, kind, str(dt), str(max(3, repeats))],
                               capture_output=True, text=True, check=True)
        figures = json.loads(child.stdout.strip().splitlines()[-1])
        scenario = f"irrtopt_cold/{label}_dt{dt:g}"
        extra = {key: round(figures[key], 6) for key in ("import_s", "make_planner_s", "new_object_s")}
        extra["objective_spread"] = float(max(figures["objectives"]) - min(figures["objectives"]))
        warm = BenchRecord(BENCH, f"{scenario}/warm_plan", "s", tuple(figures["warm_s"]), Better.LOWER)
        first = BenchRecord(BENCH, f"{scenario}/first_plan", "s", (figures["first_s"],), Better.LOWER, extra=extra)
        out += [first.compared_to(warm), warm]
    return out


def records(args: argparse.Namespace) -> list[BenchRecord]:
    """All cases; ``args.quick`` keeps about a minute's worth."""
    quick, repeats = args.quick, max(1, args.repeats)
    out: list[BenchRecord] = []
    for dt in (1.0,) if quick else (1.0, 0.5, 0.2):
        out += single_vehicle(f"thesis_dt{dt:g}", thesis_scenario(dt), repeats, with_opt=True, interleave=True)
    out += formation("swap2_dt0.5", swap_problem(2, dt=0.5), repeats, with_opt=not quick)
    out += formation("uav2_obstacles5_dt0.5", random_field(5, 2, np.random.default_rng(0), dt=0.5), repeats, with_opt=not quick)
    for n in (5,) if quick else (5, 20):
        out += single_vehicle(f"field{n}_dt0.5", random_field(n, 1, np.random.default_rng(1), dt=0.5), repeats, with_opt=not quick)
    for uavs in (4, 8) if quick else (4, 8, 16):
        size = 20.0 if uavs <= 8 else 30.0
        problem = dataclasses.replace(random_field(10, uavs, np.random.default_rng(1), size=size, dt=1.0), separation=0.5)
        out += formation(f"uav{uavs}_obstacles10_field{size:g}m_dt1", problem, 1 if uavs > 8 else repeats, with_opt=False)
    out += budget_rule(1 if quick else 5)
    out += irrtopt_cold_start(repeats)
    return out

"""Leaderboard tables from result rows: one :class:`Table` model, rendered to Markdown here and to HTML in html.py.

Per suite: the ranking (see :mod:`.aggregate` for the rule) and the policy x
case grid (mean power W / energy Wh over the completed seeds, '-' with the
outcome where none completed). For the thesis suites, the comparison with the
thesis's printed figures and claims (:mod:`.thesis`).
"""

from __future__ import annotations

import dataclasses
import statistics
from collections import defaultdict
from collections.abc import Sequence

from formation_gym.leaderboards import thesis
from formation_gym.leaderboards.aggregate import Interval, SuiteSummary, summarise
from formation_gym.leaderboards.results import ResultRow
from formation_gym.leaderboards.suite import Suite

#: Suite names that get the thesis comparison tables.
TABLE_6_1_SUITE = "thesis_table_6_1"
CHAPTER_7_SUITE = "thesis_chapter_7"


@dataclasses.dataclass(frozen=True)
class Table:
    """A rendered-agnostic table: a title, a header, string cells and a note under it."""

    title: str
    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    note: str = ""


def _fmt(value: float | None, digits: int) -> str:
    return "n/a" if value is None else f"{value:.{digits}f}"


def _interval(interval: Interval | None, digits: int) -> str:
    if interval is None:
        return "n/a"
    return f"{interval.value:.{digits}f} [{interval.low:.{digits}f}, {interval.high:.{digits}f}]"


def by_policy(rows: Sequence[ResultRow]) -> dict[str, list[ResultRow]]:
    """Rows grouped by policy spec, in first-seen order."""
    groups: dict[str, list[ResultRow]] = defaultdict(list)
    for row in rows:
        groups[row.policy].append(row)
    return dict(groups)


def summaries(suite: Suite, rows: Sequence[ResultRow]) -> list[tuple[str, SuiteSummary, list[ResultRow]]]:
    """(policy, summary, its rows), ranked (collision-free rate, success rate, IQM energy)."""
    reference = {(row.case, row.seed): row.metrics.energy_wh for row in rows
                 if row.policy == suite.reference and row.metrics.success}
    ranked = []
    for policy, runs in by_policy(rows).items():
        summary = summarise([run.metrics.success for run in runs], [run.metrics.collisions for run in runs],
                            [run.metrics.energy_wh for run in runs], [reference.get((run.case, run.seed)) for run in runs])
        ranked.append((policy, summary, runs))
    return sorted(ranked, key=lambda item: (item[1].rank_key(), item[0]))


def ranking_table(suite: Suite, rows: Sequence[ResultRow]) -> Table:
    """The suite's ranking, one line per policy."""
    lines = []
    for rank, (policy, summary, runs) in enumerate(summaries(suite, rows), 1):
        successful = [run.metrics for run in runs if run.metrics.success]
        lines.append((
            str(rank), f"`{policy}`", str(summary.runs), f"{summary.success_rate:.2f}", f"{summary.collision_free_rate:.2f}",
            _interval(summary.energy_iqm_wh, 4), _interval(summary.energy_mean_wh, 4), _fmt(summary.normalised_energy, 3),
            _fmt(statistics.fmean(m.mean_power_w for m in successful) if successful else None, 2),
            _fmt(statistics.fmean(m.path_length_m for m in successful) if successful else None, 2),
            _fmt(statistics.fmean(m.tracking_rmse_m for m in successful) if successful else None, 3),
            _fmt(statistics.median(run.metrics.planning_time_s for run in runs), 3),
        ))
    models = sorted({row.metrics.energy_model for row in rows})
    return Table(
        f"{suite.name}: ranking",
        ("rank", "policy", "runs", "success", "collision-free", "energy IQM [95% CI] Wh", "energy mean [95% CI] Wh",
         f"energy / `{suite.reference}`", "mean power W", "path m", "tracking RMSE m", "planning s (median)"),
        tuple(lines),
        f"Energy figures over successful runs only; energy model {', '.join(models)}; suite hash "
        f"`{suite.content_hash[:12]}`. Planning time is wall clock on the machine that flew the rows.",
    )


def grid_table(suite: Suite, rows: Sequence[ResultRow]) -> Table:
    """Policy x case: ``mean power W / energy Wh`` (mean over the completed seeds), or '-' with the outcome.

    A cell where only some seeds completed adds ``(k/n; <other outcomes>)``.
    """
    cases = list(suite.cases)
    lines = []
    partial = False
    for policy, runs in by_policy(rows).items():
        cells = []
        for case in cases:
            flown = [run.metrics for run in runs if run.case == case]
            done = [m for m in flown if m.success]
            failed = ", ".join(sorted({m.outcome for m in flown if not m.success}))
            if not flown:
                cells.append("")
            elif not done:
                cells.append(f"- ({failed})")
            else:
                cell = f"{statistics.fmean(m.mean_power_w for m in done):.2f} W / {statistics.fmean(m.energy_wh for m in done):.4f} Wh"
                partial |= len(done) < len(flown)
                cells.append(cell if len(done) == len(flown) else f"{cell} ({len(done)}/{len(flown)}; {failed})")
        lines.append((f"`{policy}`", *cells))
    note = "'-': not completed, with the outcome."
    if partial:
        note += " (k/n; outcome): k of the n seeds completed, the figures are their mean."
    return Table(f"{suite.name}: mean power / energy per case", ("policy", *cases), tuple(lines), note)


def table_6_1_comparison(rows: Sequence[ResultRow]) -> Table:
    """Thesis Table 6.1 (printed 'Wh', read as W) beside our mean power and energy."""
    cells = thesis.table_6_1_cells(rows)
    lines = []
    for (acceleration, objective), printed in thesis.TABLE_6_1.items():
        line = [f"{acceleration:g}", thesis.OBJECTIVES[objective]]
        for mission, theirs in zip(thesis.MISSIONS, printed):
            row = cells.get((acceleration, objective, mission))
            ours = "not flown" if row is None else (
                f"{row.metrics.mean_power_w:.2f} W, {row.metrics.energy_wh:.3f} Wh" if row.metrics.success else f"- ({row.metrics.outcome})")
            line.append(f"{ours}; thesis {'-' if theirs is None else f'{theirs:.2f}'}")
        lines.append(tuple(line))
    return Table(
        "Thesis Table 6.1 re-measured: ours (mean power W, energy Wh); thesis (printed as Wh, read as mean W)",
        ("r̈_max m/s²", "objective", *thesis.MISSIONS), tuple(lines),
        "Absolute watts depend on the energy model (ours: the row's model id and parameters in the result file; "
        "the thesis: its rotor-force estimate), so compare orderings, not digits.",
    )


def table_6_1_claims(rows: Sequence[ResultRow]) -> Table:
    """The thesis's two Table 6.1 claims, counted on our flights."""
    cells = thesis.table_6_1_cells(rows)
    lines = []
    for metric, label in (("mean_power_w", "mean power"), ("energy_wh", "energy")):
        holding, compared = thesis.derivative_claim(cells, metric)
        lines.append((f"{label} falls as the minimised derivative rises (acc → jerk → snap)", f"{holding}/{compared}"))
        holding, compared = thesis.acceleration_claim(cells, metric)
        lines.append((f"{label} rises with r̈_max", f"{holding}/{compared}"))
    completed = sum(row.metrics.success for row in cells.values())
    lines.append(("flights completed", f"{completed}/{len(cells)}"))
    return Table("Thesis Table 6.1 claims on our flights", ("claim", "adjacent pairs holding / compared"), tuple(lines),
                 "Pairs compare neighbouring grid cells whose flights both completed.")


def chapter_7_comparison(rows: Sequence[ResultRow]) -> Table:
    """OPT* against IRRTOPT*: planning time, path length, energy flown, per entry."""
    lines = []
    for policy, runs in by_policy(rows).items():
        for run in runs:
            m = run.metrics
            family = "OPT*" if run.baseline.startswith("opt") else "IRRTOPT*" if run.baseline.startswith("irrtopt") else "other"
            lines.append((family, f"`{policy}`", m.outcome, f"{m.planning_time_s:.3f}", f"{m.path_length_m:.3f}",
                          f"{m.energy_wh:.4f}", f"{m.mean_power_w:.2f}", f"{m.time_s:.2f}"))
    return Table("Thesis chapter 7: OPT* vs IRRTOPT* on the thesis scenario",
                 ("family", "policy", "outcome", "planning s", "path flown m", "energy Wh", "mean power W", "flight s"),
                 tuple(lines), "Planning time is wall clock (not reproducible bit for bit); the rest is deterministic.")


def suite_tables(suite: Suite, rows: Sequence[ResultRow]) -> list[Table]:
    """Every table of one suite."""
    tables = [ranking_table(suite, rows), grid_table(suite, rows)]
    if suite.name == TABLE_6_1_SUITE:
        tables += [table_6_1_comparison(rows), table_6_1_claims(rows)]
    if suite.name == CHAPTER_7_SUITE:
        tables.append(chapter_7_comparison(rows))
    return tables


def markdown(table: Table) -> str:
    """One table as GitHub Markdown (title in bold, note in italics)."""
    escape = lambda text: text.replace("|", "\\|")
    lines = [f"**{table.title}**", "", "| " + " | ".join(map(escape, table.header)) + " |",
             "|" + "---|" * len(table.header)]
    lines += ["| " + " | ".join(map(escape, row)) + " |" for row in table.rows]
    if table.note:
        lines += ["", f"*{table.note}*"]
    return "\n".join(lines)

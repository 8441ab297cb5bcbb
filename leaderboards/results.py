"""Result files: JSON lines, one :class:`ResultRow` per run (never pickle).

A row is a recipe (STYLE.md item 14): with the task, the env kwargs, the
policy spec and the seed it can be flown again (``formation-gym reproduce``),
and its hashes say whether what would be flown is still what was flown: the
suite content hash, the task hash (the env's own description of its task and
energy model, which carries the mission's content hash) and the controller
ABI version. Package versions say with what it was flown.
"""

from __future__ import annotations

import dataclasses
import json
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from formation_gym.leaderboards.metrics import RunMetrics
from formation_gym.leaderboards.suite import SeedSet, TaskKind, TaskRef, sha256_json

from formation_gym.errors import ResultFileError


@dataclasses.dataclass(frozen=True)
class ResultRow:
    """One run.

    Attributes:
        row_id: First 16 hex digits of SHA-256 over (suite hash, case, policy, seed): stable across re-runs.
        scorer_version: :data:`~formation_gym.leaderboards.metrics.SCORER_VERSION` of the scorer used.
        suite: Suite name.
        suite_hash: The suite's content hash.
        case: Case name within the suite.
        task: The task flown (kind and env id or formation module).
        env_kwargs: The keyword arguments the env was made with (vehicle included).
        task_hash: SHA-256 of the env's description (task, mission hash, energy model, ABI).
        controller_abi: The flight controller's ABI version.
        energy_model: The energy model's id, version and parameters.
        policy: The policy spec given to ``load_policy`` (e.g. ``"min_snap?max_acceleration=0.5"``).
        baseline: The baseline name the spec resolved to.
        seed: The ``reset`` seed.
        seed_set: "public" or "held_out".
        metrics: The run's metrics.
        versions: Package and interpreter versions.
        command: The command that regenerates this row.
    """

    row_id: str
    scorer_version: int
    suite: str
    suite_hash: str
    case: str
    task: TaskRef
    env_kwargs: dict[str, Any]
    task_hash: str
    controller_abi: int
    energy_model: dict[str, Any]
    policy: str
    baseline: str
    seed: int
    seed_set: SeedSet
    metrics: RunMetrics
    versions: dict[str, str]
    command: str

    def to_json(self) -> str:
        """The row as one line of canonical JSON (sorted keys)."""
        data = dataclasses.asdict(self)
        data["task"] = {"kind": self.task.kind.value, "name": self.task.name}
        data["seed_set"] = self.seed_set.value
        return json.dumps(data, sort_keys=True, allow_nan=False)

    @classmethod
    def from_json(cls, line: str, where: str = "") -> ResultRow:
        """Parse one line written by :meth:`to_json`."""
        try:
            data = json.loads(line)
        except json.JSONDecodeError as exc:
            raise ResultFileError(where or "line", line[:60], f"not JSON: {exc}") from None
        names = {field.name for field in dataclasses.fields(cls)}
        if not isinstance(data, dict) or set(data) != names:
            given = set(data) if isinstance(data, dict) else set()
            raise ResultFileError(where or "row", sorted(given ^ names), "keys differ from a result row's")
        try:
            data["task"] = TaskRef(TaskKind(data["task"]["kind"]), data["task"]["name"])
            data["seed_set"] = SeedSet(data["seed_set"])
            data["metrics"] = RunMetrics.from_dict(data["metrics"])
        except (KeyError, TypeError, ValueError) as exc:
            raise ResultFileError(f"{where}.task/seed_set/metrics".lstrip("."), str(exc), "malformed field") from None
        return cls(**data)


def row_id(suite_hash: str, case: str, policy: str, seed: int) -> str:
    """The stable id of a run (see :attr:`ResultRow.row_id`)."""
    return sha256_json([suite_hash, case, policy, seed])[:16]


def write_rows(path: Path, rows: Iterable[ResultRow], *, append: bool = False) -> Path:
    """Write rows as JSON lines; returns ``path``.

    Appending adds the lines at the end of the file. Otherwise the rows go to a temporary file
    beside ``path`` that then replaces it (``os.replace``), so ``path`` holds either its old rows
    or all the new ones, never a part.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    target = path if append else path.with_name(f".{path.name}.partial")
    with target.open("a" if append else "w") as handle:
        for row in rows:
            handle.write(row.to_json() + "\n")
    if not append:
        os.replace(target, path)
    return path


def read_rows(path: Path) -> list[ResultRow]:
    """Every row of a JSON-lines result file (blank lines skipped); errors name the line."""
    if not path.is_file():
        raise ResultFileError("results", str(path), "no such result file")
    lines = path.read_text().splitlines()
    return [ResultRow.from_json(line, f"{path.name}:{number}") for number, line in enumerate(lines, 1) if line.strip()]


def find_row(rows: list[ResultRow], selector: str) -> ResultRow:
    """A row by 0-based index (``"3"``) or by ``row_id``."""
    if selector.isdigit() and int(selector) < len(rows):
        return rows[int(selector)]
    matches = [row for row in rows if row.row_id == selector]
    if not matches:
        raise ResultFileError("row", selector, f"neither a row index below {len(rows)} nor a row_id in the file")
    return matches[0]

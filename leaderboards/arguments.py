"""The arguments of the leaderboard verbs (``formation-gym evaluate | leaderboard | reproduce``).

Kept apart from the verbs' implementations so that building the command line
parser imports neither the envs nor matplotlib.
"""

from __future__ import annotations

import argparse
import enum
from pathlib import Path

from formation_gym.leaderboards.suite import SeedSet

HERE = Path(__file__).parent
#: The committed result files, the generated page and the README holding the generated tables.
RESULTS_DIR = HERE / "results"
SITE_DIR = HERE / "site"
README = HERE / "README.md"


class ExecutionBackend(enum.Enum):
    """Where ``evaluate`` flies the runs."""

    PROCESS = "process"
    RAY = "ray"


def add_evaluate(parser: argparse.ArgumentParser) -> None:
    """The ``evaluate`` verb's arguments."""
    parser.add_argument("policies", nargs="*", help='policy specs ("min_snap", "min_snap?max_acceleration=0.5", '
                        '"sb3:PPO:model.zip"); default: the suite\'s entries')
    parser.add_argument("--suite", required=True, help="shipped suite name or suite YAML path")
    parser.add_argument("--seeds", default=SeedSet.PUBLIC.value, choices=[item.value for item in SeedSet],
                        help="seed set to fly (default public)")
    parser.add_argument("--case", action="append", default=[], help="fly only this case (repeatable)")
    parser.add_argument("--seed", type=int, action="append", default=[], help="fly only this seed of the set (repeatable)")
    parser.add_argument("--workers", type=int, default=1, help="parallel worker processes (default 1)")
    parser.add_argument("--backend", default=ExecutionBackend.PROCESS.value, choices=[item.value for item in ExecutionBackend],
                        help="process (default) or ray (needs: pip install ray)")
    parser.add_argument("--out", type=Path, default=None, help="result file (JSON lines; default <suite>.jsonl)")
    keep = parser.add_mutually_exclusive_group()
    keep.add_argument("--append", action="store_true", help="keep the rows already in --out and add this run's after them")
    keep.add_argument("--resume", action="store_true", help="keep the rows already in --out and fly only the jobs "
                      "whose row (same row id) is not there yet, e.g. after a crash or a failed job")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def add_leaderboard(parser: argparse.ArgumentParser) -> None:
    """The ``leaderboard`` verb's arguments."""
    parser.add_argument("--results", type=Path, default=RESULTS_DIR, help="folder of result files (*.jsonl)")
    parser.add_argument("--readme", type=Path, default=README, help="README holding the table markers")
    parser.add_argument("--site", type=Path, default=SITE_DIR, help="folder of the HTML page and plots")
    parser.add_argument("--check", action="store_true", help="write nothing; exit 1 if the README tables or page are out of date")


def add_reproduce(parser: argparse.ArgumentParser) -> None:
    """The ``reproduce`` verb's arguments."""
    parser.add_argument("results", type=Path, help="a result file (JSON lines)")
    parser.add_argument("--row", required=True, action="append", help="0-based row index or row_id (repeatable)")

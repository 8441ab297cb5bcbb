"""The ``formation-gym`` command line: one verb per job.

Verbs import their implementation lazily, so ``formation-gym --help`` stays fast
and does not load pybullet or the solvers.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from formation_gym.errors import FormationGymError

#: ``formation-gym bench <name>`` -> "module:function" taking the parsed args and returning an exit code.
BENCHES: dict[str, str] = {
    "physics": "formation_gym.apps.bench.physics:main",
    "env": "formation_gym.apps.bench.env:main",
    "firmware": "formation_gym.apps.bench.firmware:main",
    "planners": "formation_gym.apps.bench.planners:main",
    "multi": "formation_gym.apps.bench.multi:main",
    "tick": "formation_gym.apps.bench.tick:main",
    "vector": "formation_gym.apps.bench.vector:main",
}


#: ``formation-gym energy <job>`` -> "module:function" taking the parsed args and returning an exit code.
ENERGY: dict[str, str] = {
    "hover": "formation_gym.apps.energy.hover:main",
    "sweep": "formation_gym.apps.energy.sweep:main",
}


#: Leaderboard verbs: arguments from ``formation_gym.leaderboards.arguments.add_<verb>``, run by ``formation_gym.leaderboards.<verb>:main``.
LEADERBOARD_VERBS: dict[str, str] = {
    "evaluate": "fly policies on a suite's seeds into a JSON-lines result file",
    "leaderboard": "rebuild the leaderboard tables, plots and HTML page from the result files",
    "reproduce": "re-fly result rows from their recipes and compare the metrics",
}


def _load(target: str) -> Callable[[argparse.Namespace], int]:
    module_name, function_name = target.split(":")
    return getattr(importlib.import_module(module_name), function_name)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="formation-gym", description=__doc__)
    verbs = parser.add_subparsers(dest="verb", required=True)

    bench = verbs.add_parser("bench", help="run a benchmark; prints one JSON object per line")
    bench.add_argument("what", choices=sorted(BENCHES))
    bench.add_argument("--repeats", type=int, default=5, help="timed repeats per case (default 5)")
    bench.add_argument("--quick", action="store_true", help="fewer steps per repeat, for a smoke run")
    bench.set_defaults(handler=lambda args: _load(BENCHES[args.what])(args))

    energy = verbs.add_parser("energy", help="fly a vehicle and report its power and endurance; prints JSON")
    energy_jobs = energy.add_subparsers(dest="what", required=True)
    hover = energy_jobs.add_parser("hover", help="position-hold hover: power_w, current_a, rpm, endurance_min")
    hover.add_argument("--vehicle", default="thesis_f450", help="shipped vehicle name or YAML path")
    hover.add_argument("--model", default="momentum", help="energy model id: momentum (default) or bldc")
    hover.add_argument("--backend", default="pybullet", help="physics backend: pybullet (default) or analytic")
    hover.add_argument(
        "--seconds", type=float, default=None, help="fly this long, then extrapolate endurance (default: to cut-off)"
    )
    hover.set_defaults(handler=lambda args: _load(ENERGY[args.what])(args))
    sweep = energy_jobs.add_parser(
        "sweep", help="level flight at constant ground speeds: one JSON line per speed (power ratio to hover), a plot"
    )
    sweep.add_argument("--vehicle", default="thesis_f450", help="shipped vehicle name or YAML path")
    sweep.add_argument("--model", default="momentum", help="energy model id: momentum (default) or bldc")
    sweep.add_argument("--speeds", default=None, help="comma-separated ground speeds, m/s (default 0,1,...,15)")
    sweep.add_argument(
        "--plot", type=Path, default=None, help="where to write the plot (default formation_gym_energy_sweep.png)"
    )
    sweep.set_defaults(handler=lambda args: _load(ENERGY[args.what])(args))

    demo = verbs.add_parser("demo", help="fly the thesis mission WP3 through the firmware and score it")
    demo.add_argument("--mission", default="wp3", help="shipped mission name or mission file (default wp3)")
    demo.add_argument("--planner", default="min_snap", help="minimum-derivative planner (default min_snap)")
    demo.add_argument("--max-acceleration", type=float, default=1.0, help="r_ddot_max of the time allocation, m/s^2 (default 1)")
    demo.add_argument("--vehicle", default="thesis_f450", help="shipped vehicle name or YAML path")
    demo.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    demo.add_argument("--plot", type=Path, default=Path("formation_gym_demo.png"), help="where to write the plot")
    demo.set_defaults(handler=lambda args: _load("formation_gym.apps.demo:main")(args))

    train = verbs.add_parser("train", help="train a stable-baselines3 agent from a YAML config (baselines/configs/)")
    train.add_argument("config", type=Path, help="training config, e.g. baselines/configs/ppo_hover.yaml")
    train.add_argument("--total-timesteps", type=int, default=None, help="override the config's total_timesteps")
    train.add_argument("--seed", type=int, default=None, help="override the config's seed")
    train.add_argument("--out", type=Path, default=None, help="run folder for logs and checkpoints (default runs/<name>)")
    train.set_defaults(handler=lambda args: _load("formation_gym.baselines.rl.train:main")(args))

    for verb, help_text in LEADERBOARD_VERBS.items():
        sub = verbs.add_parser(verb, help=help_text)
        getattr(importlib.import_module("formation_gym.leaderboards.arguments"), f"add_{verb}")(sub)
        sub.set_defaults(handler=lambda args, verb=verb: _load(f"formation_gym.leaderboards.{verb}:main")(args))
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.handler(args))
    except FormationGymError as exc:
        print(f"formation-gym: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())

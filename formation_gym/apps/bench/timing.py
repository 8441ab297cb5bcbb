"""Benchmark records: every ``formation-gym bench <what>`` verb prints one JSON object per line.

Keys of a record: ``bench``, ``case``, ``unit``, ``median``, ``min``, ``max``,
``repeats`` and, where a reference was measured in the same run,
``reference`` (its case name) and ``ratio`` (ours / reference, higher is
better). Speeds are measured as ratios against a reference run in the same
process because the machines are shared and noisy.
"""

from __future__ import annotations

import dataclasses
import json
import math
import statistics
import time
from collections.abc import Callable, Mapping
from enum import Enum


class Better(Enum):
    """Which direction of a unit is better, so that ``ratio`` is always 'higher is better'."""

    HIGHER = "higher"
    LOWER = "lower"


@dataclasses.dataclass(frozen=True)
class BenchRecord:
    """One measured case.

    Attributes:
        bench: The bench verb, e.g. ``"physics"``.
        case: What was measured, e.g. ``"world_1quad_effects_off"``.
        unit: Unit of the figures, e.g. ``"steps/s"`` or ``"ms"``.
        samples: The repeated measurements, in ``unit``.
        better: Whether higher or lower figures are better.
        reference: Case name of the reference measured in the same run, if any.
        reference_median: That reference's median, in ``unit``.
        extra: Further figures worth printing (e.g. ``{"real_time_factor": 95.1}``).
    """

    bench: str
    case: str
    unit: str
    samples: tuple[float, ...]
    better: Better = Better.HIGHER
    reference: str | None = None
    reference_median: float | None = None
    extra: dict[str, float | str] = dataclasses.field(default_factory=dict)

    @property
    def median(self) -> float:
        return statistics.median(self.samples)

    def compared_to(self, reference: BenchRecord) -> BenchRecord:
        """This record with ``reference``'s case and median attached."""
        return dataclasses.replace(self, reference=reference.case, reference_median=reference.median)

    def to_json(self) -> str:
        record: dict[str, object] = {
            "bench": self.bench,
            "case": self.case,
            "unit": self.unit,
            "median": round(self.median, 6),
            "min": round(min(self.samples), 6),
            "max": round(max(self.samples), 6),
            "repeats": len(self.samples),
        }
        if self.reference is not None and self.reference_median is not None:
            ratio = self.median / self.reference_median
            record["reference"] = self.reference
            record["ratio"] = round(ratio if self.better is Better.HIGHER else 1.0 / ratio, 4)
        record.update(self.extra)
        return json.dumps(record)


class BenchWorld(Enum):
    """The worlds that the env benches (``bench env``, ``bench multi``) fly each case in."""

    BARE = "bare"
    """The bare rigid-body model (``effects=()``), as gym-pybullet-drones' default physics
    (``Physics.PYB``): the like-for-like case for the comparison with its published figures."""
    DEFAULT = "default"
    """The env's default world, as a user gets it (its default aerodynamic effects on)."""

    @property
    def env_kwargs(self) -> dict[str, object]:
        """Keywords that make an env fly in this world: none for the default, ``effects=()`` for the bare one."""
        return {"effects": ()} if self is BenchWorld.BARE else {}

    def case(self, name: str) -> str:
        """``name`` suffixed with this world, e.g. ``"hover_25hz_bare"``."""
        return f"{name}_{self.value}"


def time_repeats(action: Callable[[], object], *, repeats: int, warmup: int = 1) -> tuple[float, ...]:
    """Wall time of ``action`` in seconds, ``repeats`` times, after ``warmup`` untimed calls."""
    for _ in range(warmup):
        action()
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        action()
        samples.append(time.perf_counter() - start)
    return tuple(samples)


def rate_samples(action: Callable[[], object], *, count: int, repeats: int) -> tuple[float, ...]:
    """Throughput of ``action`` (which does ``count`` operations), operations per second, per repeat."""
    return tuple(count / seconds for seconds in time_repeats(action, repeats=repeats))


def interleaved_rates(
    actions: Mapping[str, tuple[Callable[[], object], int]], *, repeats: int, min_seconds: float = 0.0
) -> dict[str, tuple[float, ...]]:
    """Throughput of each ``name: (action, count)`` (the action does ``count`` operations), operations per
    second, with the repeats interleaved: repeat r times every action once before repeat r + 1 starts. On
    a shared machine whose speed drifts, a case and its reference are then measured under the same
    conditions. One untimed call of each action first; with ``min_seconds`` > 0 that call also sizes the
    case: a repeat calls the action as many times as make it last at least ``min_seconds`` (by the untimed
    call's time), so that a fast case is not timed over a few milliseconds, where a burst of load on a
    shared machine moves it most."""
    calls: dict[str, int] = {}
    for name, (action, _) in actions.items():
        start = time.perf_counter()
        action()
        calls[name] = max(1, math.ceil(min_seconds / max(time.perf_counter() - start, 1e-9)))
    samples: dict[str, list[float]] = {name: [] for name in actions}
    for _ in range(repeats):
        for name, (action, count) in actions.items():
            start = time.perf_counter()
            for _ in range(calls[name]):
                action()
            samples[name].append(count * calls[name] / (time.perf_counter() - start))
    return {name: tuple(values) for name, values in samples.items()}


def emit(records: list[BenchRecord]) -> None:
    """Print each record as one JSON line."""
    for record in records:
        print(record.to_json(), flush=True)


#: The raw pybullet limit for 1 quad (stepSimulation plus the minimal per-quad calls, steps/s) on the
#: project's 2-core reference machine, where gym-pybullet-drones' env rates were timed.
PUBLISHED_LIMIT_1QUAD = 87_000.0


def published_scaled(published: float, limit_1quad: float) -> float:
    """A figure published for the project's 2-core reference machine, scaled to this one by the ratio of the raw
    pybullet limits (``limit_1quad`` measured now, steps/s): what a pybullet-bound program such as
    gym-pybullet-drones would be expected to reach here. Machines differ most in the interpreter's cost
    per pybullet call, which is what both the limit and gym-pybullet-drones' step spend their time on."""
    return published * limit_1quad / PUBLISHED_LIMIT_1QUAD

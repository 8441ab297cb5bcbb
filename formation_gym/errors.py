"""The one error hierarchy of formation_gym.

Every error raised at a boundary of the package (a file loader, a constructor,
an env ``step``, a planner, the firmware loader) derives from
:class:`FormationGymError`, names what was wrong and, where there is one, how
to fix it. Library code never calls ``print`` + ``exit`` and never returns
``None`` for failure.

A message quotes the offending value through :func:`bounded_repr`, so that it stays
short (at most :data:`MAX_VALUE_CHARS` characters of the value) and quick to build
whatever was passed: a 10 MB string, a YAML alias bomb, a self-referencing list.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.error import ClosedEnvironmentError

#: Most characters of an offending value that an error message shows (see :func:`bounded_repr`).
MAX_VALUE_CHARS = 300

#: Most characters of a field name or source that an error message shows (a file key can be any string).
MAX_NAME_CHARS = 300

#: Most characters of a reason that an error message shows (a reason may quote the input).
MAX_REASON_CHARS = 1000

#: Deepest container nesting that :func:`bounded_repr` writes out; deeper ones show as ``...``.
_MAX_REPR_DEPTH = 8

#: Arrays with more elements than this are summarised (first and last items) in a message.
_ARRAY_SUMMARY_THRESHOLD = 100

_ELLIPSIS = "..."


def clip_text(text: str, limit: int) -> str:
    """``text`` cut to at most ``limit`` characters, ending with ``...`` where it was cut."""
    return text if len(text) <= limit else text[: max(limit - len(_ELLIPSIS), 0)] + _ELLIPSIS


def bounded_repr(value: Any, limit: int = MAX_VALUE_CHARS) -> str:
    """``repr(value)`` for an error message, cut to at most ``limit`` characters (ending with ``...``).

    A small plain value (numbers, strings, lists, tuples, dicts, sets, arrays) reads exactly as its
    ``repr``. The work is bounded by ``limit``, not by the value: strings and bytes are sliced before
    they are quoted, containers are written item by item until ``limit`` characters are out (so a
    structure that shares its parts, like a YAML alias bomb, is never expanded), nesting deeper than
    eight levels shows as ``...``, integers of more than ``4 * limit`` bits are described by their size,
    and arrays of more than 100 elements are summarised.
    """
    writer = _BoundedWriter(limit)
    writer.value(value, 0)
    return clip_text("".join(writer.parts), limit)


class _BoundedWriter:
    """Writes the repr of a value piece by piece and stops once ``limit`` characters are out."""

    def __init__(self, limit: int) -> None:
        self.parts: list[str] = []
        self.left = limit

    def emit(self, text: str) -> None:
        self.parts.append(text)
        self.left -= len(text)

    def value(self, value: Any, depth: int) -> None:
        if self.left < 0:
            return
        if isinstance(value, (str, bytes, bytearray)):
            # One character more than fits, so that a cut string overflows the limit and is marked as cut.
            self.emit(repr(value[: self.left + 1]))
        elif isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 4 * max(self.left, 1):
            self.emit(f"<{type(value).__name__} of {value.bit_length()} bits>")
        elif isinstance(value, (dict, list, tuple, set, frozenset)):
            self.container(value, depth)
        elif isinstance(value, np.ndarray):
            with np.printoptions(threshold=_ARRAY_SUMMARY_THRESHOLD, edgeitems=3):
                self.emit(clip_text(repr(value), self.left + 1))
        else:
            try:
                text = repr(value)
            except Exception:  # a broken __repr__ must not hide the error being reported
                text = f"<{type(value).__name__} object>"
            self.emit(clip_text(text, self.left + 1))

    def container(self, value: dict | list | tuple | set | frozenset, depth: int) -> None:
        kind = next(kind for kind in (dict, list, tuple, set, frozenset) if isinstance(value, kind))
        opening, closing = {dict: "{}", list: "[]", tuple: "()", set: "{}", frozenset: "{}"}[kind]
        prefix = "" if type(value) in (dict, list, tuple, set) else f"{type(value).__name__}("
        if not value and kind in (set, frozenset):
            self.emit(f"{type(value).__name__}()")
            return
        self.emit(prefix + opening)
        if depth >= _MAX_REPR_DEPTH:
            self.emit(_ELLIPSIS)
        else:
            for index, item in enumerate(value.items() if kind is dict else value):
                if self.left < 0:
                    return
                if index:
                    self.emit(", ")
                if kind is dict:
                    self.value(item[0], depth + 1)
                    self.emit(": ")
                    self.value(item[1], depth + 1)
                else:
                    self.value(item, depth + 1)
            if kind is tuple and len(value) == 1:
                self.emit(",")
        self.emit(closing + (")" if prefix else ""))


class FormationGymError(Exception):
    """Base class of every error that formation_gym raises on purpose."""


class ConfigError(FormationGymError, ValueError):
    """A parameter, file field or argument has a bad value.

    Args:
        field: Dotted name of the offending field, e.g. ``"inertia.ixx"``.
        value: The value that was given.
        reason: What is wrong with it and, where possible, the fix.
        source: The file or object the field came from, if any.
    """

    def __init__(self, field: str, value: Any, reason: str, source: str | None = None) -> None:
        self.field = field
        self.value = value
        self.reason = reason
        self.source = source
        where = f" in {clip_text(str(source), MAX_NAME_CHARS)}" if source else ""
        name, why = clip_text(str(field), MAX_NAME_CHARS), clip_text(str(reason), MAX_REASON_CHARS)
        super().__init__(f"{name}={bounded_repr(value)}{where}: {why}")

    def __reduce__(self) -> tuple[type, tuple[Any, ...]]:
        # Rebuilt from the constructor's arguments, so the error crosses process boundaries (pools, pickles).
        return type(self), (self.field, self.value, self.reason, self.source)


class VehicleFileError(ConfigError):
    """A vehicle parameter file is malformed or holds a bad value."""


class WorldSpecError(ConfigError):
    """A world specification (obstacles, effects, wind) is malformed."""


class MissionFileError(ConfigError):
    """A mission (YAML/JSON mission file, QGroundControl ``.plan``, KML path, ``Mission`` in code) is malformed.

    ``field`` is the path inside the document, e.g. ``"waypoints[3].lat"``.
    """


class PlanningProblemError(ConfigError):
    """A planning problem (vehicle task, obstacle, arena, timing) is malformed."""


class UnknownPlannerError(ConfigError):
    """No planner is registered under the requested name; the reason lists the known names."""


class UnknownBaselineError(ConfigError):
    """No baseline is registered under the requested name; the reason lists the known names."""


class UnknownEnvError(ConfigError):
    """No env is registered under the requested id; the reason lists the known ids."""


class TrajectoryError(ConfigError):
    """A trajectory was built from inconsistent arrays (shapes, breakpoints, time step)."""


class EnergyModelError(ConfigError):
    """An energy model id, parameter or input array is unknown, out of range or of the wrong shape."""


class PlannerOptionError(ConfigError):
    """A planner option (solver, gap, big-M, iteration budget, coordination mode) has a bad value."""


class NonFiniteInputError(FormationGymError, ValueError):
    """A command or action holds NaN or inf.

    Args:
        what: Name of the input, e.g. ``"rotor_speed_command"``.
        value: The offending array or number.
    """

    def __init__(self, what: str, value: Any) -> None:
        self.what = what
        self.value = value
        super().__init__(f"{clip_text(str(what), MAX_NAME_CHARS)} must be finite, got {bounded_repr(value)}")

    def __reduce__(self) -> tuple[type, tuple[Any, ...]]:
        return type(self), (self.what, self.value)


class MissingDependencyError(FormationGymError, ImportError):
    """An optional dependency (a solver, an extra) is not installed.

    Args:
        package: The import name that failed.
        extra: The pip extra or package that provides it.
    """

    def __init__(self, package: str, extra: str) -> None:
        self.package = package
        self.extra = extra
        super().__init__(f"{package} is not installed; install it with: pip install {extra}")

    def __reduce__(self) -> tuple[type, tuple[Any, ...]]:
        return type(self), (self.package, self.extra)


class FirmwareError(FormationGymError):
    """The C flight controller is missing, was built from another ABI, or refused a call (the message names the fix)."""


class FirmwareStateError(FirmwareError, ConfigError):
    """A firmware state blob was refused (``FlightController.restore_state``, C ``fg_set_state``): the wrong
    size, another ABI version, or a field no flight of this controller produces. The controller keeps its state.

    ``field`` is the dotted path in ``fg_state``, e.g. ``"mission.index"`` (``"blob"`` for its size).
    """


class CLibraryError(FormationGymError):
    """One of the package's C libraries (the firmware, the world or the energy kernel) cannot be used: its file
    is missing or not loadable, it lacks a function Python declares, or it reports another ABI version, struct
    size or row width than Python's mirrors of it (a stale build, or C and Python edited out of step).

    Args:
        library: Which library, e.g. ``"world kernel"``.
        path: Its file.
        problem: What is wrong, ending with the fix (the rebuild command).
        item: What was checked, e.g. ``"sizeof(fgw_model)"`` (the C query ``fgw_model_size()``), or None.
        expected: What Python declares for ``item``, or None.
        found: What the library reports for ``item``, or None.
    """

    def __init__(self, library: str, path: str, problem: str, item: str | None = None, expected: Any = None,
                 found: Any = None) -> None:
        self.library = library
        self.path = path
        self.problem = problem
        self.item = item
        self.expected = expected
        self.found = found
        super().__init__(f"{library} {path}: {problem}")

    def __reduce__(self) -> tuple[type, tuple[Any, ...]]:
        return type(self), (self.library, self.path, self.problem, self.item, self.expected, self.found)


class FirmwareLibraryError(CLibraryError, FirmwareError):
    """The flight controller's library cannot be used (:class:`CLibraryError`); also a :class:`FirmwareError`."""


class SuiteFileError(ConfigError):
    """A leaderboard suite file is malformed, or was written for another controller ABI or scorer version."""


class ResultFileError(ConfigError):
    """A leaderboard result file (JSON lines) holds a malformed row; ``field`` names the line and key."""


class CheckpointError(ConfigError):
    """An RL checkpoint (zip, tensors, sidecar) is malformed, too large, or does not match its env's spaces."""


class UnsafeCheckpointError(CheckpointError):
    """Only un-pickling could rebuild this checkpoint (an unknown policy class, no sidecar, non-tensor content).

    It is refused unless the user trusts it: ``--trust-pickle`` on ``formation-gym evaluate`` and
    ``reproduce`` (``load_policy(..., trust_pickle=True)``), which runs any code the file carries.
    """


class EnvClosedError(FormationGymError, ClosedEnvironmentError):
    """An env, or the world under it, was used after ``close()`` (which released its pybullet client).

    Also a Gymnasium :class:`~gymnasium.error.ClosedEnvironmentError`.

    Args:
        what: The call that was refused, e.g. ``"step()"``.
    """

    def __init__(self, what: str) -> None:
        self.what = what
        super().__init__(f"{what} on a closed env or world: close() released its physics client; make a new env")

    def __reduce__(self) -> tuple[type, tuple[Any, ...]]:
        return type(self), (self.what,)

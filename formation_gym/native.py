"""Loading the package's own C libraries (firmware, world kernel) with ctypes, declared once.

Both libraries are plain shared objects that ``pip install`` compiles beside
their Python module (setup.py). Declaring every function's argument and
result types once at load time means no per-call type inference on the hot
paths.
"""

from __future__ import annotations

import ctypes
import os
from pathlib import Path

from formation_gym.errors import FormationGymError

#: The fix for a missing or stale library.
REBUILD_HINT = 'rebuild it with: pip install -e ".[test]" (from the repository root)'

#: name -> (result type or None, argument types)
Signatures = dict[str, tuple[type | None, list[type]]]


def library_path(module_file: str, name: str) -> Path:
    """Where setup.py puts ``lib<name>`` beside the module ``module_file``."""
    return Path(module_file).with_name(f"lib{name}.dll" if os.name == "nt" else f"lib{name}.so")


def load_declared(path: Path, signatures: Signatures, error: type[FormationGymError], what: str) -> ctypes.CDLL:
    """Load the library at ``path`` and declare ``signatures``.

    Raises:
        error: The file is missing or not loadable, or a function is missing (a stale build);
            the message names ``what`` and :data:`REBUILD_HINT`.
    """
    if not path.is_file():
        raise error(f"{what} not found at {path}; {REBUILD_HINT}")
    try:
        library = ctypes.CDLL(str(path))
    except OSError as exc:
        raise error(f"cannot load {what} {path} ({exc}); {REBUILD_HINT}") from exc
    for name, (restype, argtypes) in signatures.items():
        try:
            function = getattr(library, name)
        except AttributeError:
            raise error(f"{path} has no function {name}: it is not the {what}, or stale; {REBUILD_HINT}") from None
        function.restype = restype
        function.argtypes = argtypes
    return library


def function_address(library: ctypes.CDLL, name: str) -> int:
    """The address of ``library``'s function ``name``, for C code that calls it through a pointer
    (the world's C tick loop calls the firmware's and the energy meter's hooks so)."""
    return ctypes.cast(getattr(library, name), ctypes.c_void_p).value or 0

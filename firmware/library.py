"""Loading ``libfgfirmware.so`` with ctypes and checking that it matches :mod:`.abi`.

The library is compiled from ``firmware/src/*.c`` by ``pip install`` (setup.py).
:func:`load_library` checks ``fg_abi_version()`` and every mirrored struct size
(:data:`.abi.MIRRORED_STRUCTS`) before any call is made, and declares each
function's argument and result types once, so calls cost no per-call type
inference (through :func:`formation_gym.c_libraries.open_c_library`, as for the
package's other C libraries).
"""

from __future__ import annotations

import ctypes
import functools
from pathlib import Path

from formation_gym.c_libraries import CLibrary, library_path, open_c_library
from formation_gym.errors import FirmwareLibraryError
from formation_gym.firmware import abi

#: Where setup.py puts the library (beside this module).
LIBRARY_PATH = library_path(__file__, "fgfirmware")


_P = ctypes.c_void_p
#: The functions Python calls (the loader declares the ABI version and struct-size queries too).
_SIGNATURES: dict[str, tuple[type | None, list[type]]] = {
    "fg_instance_size": (ctypes.c_size_t, []),
    "fg_state_size": (ctypes.c_size_t, []),
    "fg_params_first_invalid": (ctypes.c_int32, [ctypes.POINTER(abi.Params)]),
    "fg_init": (ctypes.c_int32, [_P, ctypes.POINTER(abi.Params)]),
    "fg_reset": (ctypes.c_int32, [_P]),
    "fg_step": (ctypes.c_uint32, [_P, _P, _P, _P]),
    "fg_step_batch": (ctypes.c_uint32, [ctypes.c_int32, _P, _P, _P, _P]),
    "fg_step_rows": (ctypes.c_uint32, [_P, _P]),
    "fg_get_state": (ctypes.c_int32, [_P, _P, ctypes.c_size_t]),
    "fg_set_state": (ctypes.c_int32, [_P, _P, ctypes.c_size_t]),
    "fg_state_first_invalid": (ctypes.c_int32, [ctypes.POINTER(abi.State), ctypes.POINTER(abi.Params)]),
    "fg_upload_mission": (ctypes.c_int32, [_P, ctypes.POINTER(abi.Waypoint), ctypes.c_int32, ctypes.c_double]),
}


def describe() -> CLibrary:
    """The library as Python declares it, from :mod:`.abi` as it stands now."""
    return CLibrary(
        name="flight controller library",
        prefix="fg",
        mirror=abi.__name__,
        abi_version=abi.ABI_VERSION,
        struct_sizes=abi.MIRRORED_STRUCTS,
        signatures=_SIGNATURES,
        error=FirmwareLibraryError,
    )


def open_library(path: Path) -> ctypes.CDLL:
    """Load the library at ``path``, declare its functions and check its ABI.

    Raises:
        FirmwareLibraryError: (a :class:`~formation_gym.errors.FirmwareError`) The file is missing or not
            loadable, a function is missing, or the ABI version or a struct size differs from :mod:`.abi`.
    """
    return open_c_library(path, describe())


@functools.cache
def load_library() -> ctypes.CDLL:
    """The checked library from :data:`LIBRARY_PATH`, loaded once per process."""
    return open_library(LIBRARY_PATH)


"""Opening the package's own C libraries with ctypes, each checked against what Python declares of it.

Four C libraries are called through ctypes: the flight controller (``libfgfirmware.so``,
:mod:`formation_gym.firmware.library`), the energy kernel (``libfgenergy.so``,
:mod:`formation_gym.envs.energy.kernel`), the sensor estimator (``libfgsensors.so``,
:mod:`formation_gym.envs.sensors.kernel`) and the world kernel, which is compiled into the world's tick-loop
extension ``_tick_loop`` and opened from that file (:mod:`formation_gym.envs.world.kernel`). ``pip install``
builds them beside their Python modules (setup.py).

Each is described once by a :class:`CLibrary`: the signature of every function Python calls (declared at
load, so calls cost no per-call type inference) and the library's layout queries, which C defines beside its
API (``formation_gym/include/fg_boundary.h``): ``<prefix>_abi_version()``, one ``<struct>_size()`` per struct
that a ctypes Structure mirrors, and, in a library that indexes state rows, ``<prefix>_raw_width()`` and
``<prefix>_packed_width()``. :func:`open_c_library` loads the file, declares every function, asks every query
and refuses a library whose answer differs from Python's with a :class:`~formation_gym.errors.CLibraryError`
naming the library, the query, both values and the rebuild command. A drift between C and Python is so an
error when the library is first loaded, not a wrong number later.

The description also names every function the library may export (:attr:`CLibrary.symbols`): the libraries
are compiled with hidden visibility and export only what their headers mark ``FG_API``, and
``tests/test_c_boundaries.py`` compares each library's dynamic symbol table with that set.

Adding a library: the C side is described in ``fg_boundary.h``; on this side write one :class:`CLibrary` for
it, open it once per process with :func:`open_c_library` (under :func:`functools.cache`), and add it to the
libraries of ``tests/test_c_boundaries.py``.
"""

from __future__ import annotations

import ctypes
import dataclasses
import os
import sysconfig
from collections.abc import Mapping
from pathlib import Path

from formation_gym.errors import CLibraryError

#: The fix for a missing or stale library.
REBUILD_HINT = 'rebuild it with: pip install -e ".[test]" (from the repository root)'

#: name -> (result type or None, argument types)
Signatures = dict[str, tuple[type | None, list[type]]]

#: The state-row widths of fg_boundary.h that a library can report: C macro -> the suffix of its query.
ROW_WIDTH_QUERIES: dict[str, str] = {"FG_RAW_WIDTH": "raw_width", "FG_PACKED_WIDTH": "packed_width"}


@dataclasses.dataclass(frozen=True)
class CLibrary:
    """What Python declares of one C library.

    Attributes:
        name: What it is, for messages, e.g. ``"world kernel"``.
        prefix: Its symbols' prefix (``"fgw"``): the queries are ``<prefix>_abi_version()`` and
            ``<prefix>_raw_width()``, ``<prefix>_packed_width()``.
        mirror: The Python module that mirrors its ABI (for messages).
        abi_version: The ABI version the mirrors follow (``<PREFIX>_ABI_VERSION`` in its C header).
        struct_sizes: ctypes mirror -> the library's query for the size of its C struct, e.g.
            ``Model: "fgw_model_size"`` (the C struct is ``fgw_model``).
        signatures: Every function Python calls: name -> (result type or None, argument types).
        row_widths: C macro of :data:`ROW_WIDTH_QUERIES` -> the width Python uses, for a library that indexes
            state rows, e.g. ``{"FG_PACKED_WIDTH": PACKED_WIDTH}``.
        error: The :class:`~formation_gym.errors.CLibraryError` class raised for this library.
    """

    name: str
    prefix: str
    mirror: str
    abi_version: int
    struct_sizes: Mapping[type[ctypes.Structure], str]
    signatures: Signatures
    row_widths: Mapping[str, int] = dataclasses.field(default_factory=dict)
    error: type[CLibraryError] = CLibraryError

    @property
    def abi_version_query(self) -> str:
        return f"{self.prefix}_abi_version"

    def row_width_query(self, macro: str) -> str:
        """The query reporting the row width ``macro`` (a key of :data:`ROW_WIDTH_QUERIES`)."""
        return f"{self.prefix}_{ROW_WIDTH_QUERIES[macro]}"

    @property
    def symbols(self) -> frozenset[str]:
        """Every function the library exports for Python: the declared signatures and the layout queries."""
        queries = {self.abi_version_query, *self.struct_sizes.values(), *map(self.row_width_query, self.row_widths)}
        return frozenset(self.signatures) | queries


def library_path(module_file: str, name: str) -> Path:
    """Where setup.py puts the plain shared library ``lib<name>`` beside the module ``module_file``."""
    return Path(module_file).with_name(f"lib{name}.dll" if os.name == "nt" else f"lib{name}.so")


def extension_path(module_file: str, name: str) -> Path:
    """Where setup.py puts this interpreter's build of the CPython extension ``name`` beside ``module_file``."""
    return Path(module_file).with_name(name + sysconfig.get_config_var("EXT_SUFFIX"))


def open_c_library(path: Path, library: CLibrary) -> ctypes.CDLL:
    """Load ``library`` from ``path``, declare its functions and check its layout queries.

    The ABI version is checked first, then every struct size, then the row widths.

    Raises:
        CLibraryError: (``library.error``) The file is missing or not loadable, a declared function or query
            is missing, or a query answers otherwise than Python declares; the message names the library,
            what differs, both values and :data:`REBUILD_HINT`.
    """
    where = str(path)
    if not path.is_file():
        raise library.error(library.name, where, f"not found; {REBUILD_HINT}")
    try:
        handle = ctypes.CDLL(where)
    except OSError as exc:
        raise library.error(library.name, where, f"cannot be loaded ({exc}); {REBUILD_HINT}") from exc
    size_queries = {query: (ctypes.c_size_t, []) for query in library.struct_sizes.values()}
    width_queries = {library.row_width_query(macro): (ctypes.c_size_t, []) for macro in library.row_widths}
    declarations: Signatures = {library.abi_version_query: (ctypes.c_uint32, []), **size_queries, **width_queries,
                                **library.signatures}
    for name, (restype, argtypes) in declarations.items():
        try:
            function = getattr(handle, name)
        except AttributeError:
            raise library.error(library.name, where, f"has no function {name}: it is not the {library.name}, or a "
                                f"stale build; {REBUILD_HINT}", item=name) from None
        function.restype = restype
        function.argtypes = argtypes
    version_query = library.abi_version_query
    version = getattr(handle, version_query)()
    if version != library.abi_version:
        raise _mismatch(library, where, f"{version_query}()", library.abi_version, version,
                        f"its ABI version ({version_query}()) is {version}, {library.mirror} expects "
                        f"{library.abi_version}")
    for mirror, query in library.struct_sizes.items():
        c_struct, size = query.removesuffix("_size"), getattr(handle, query)()
        if size != ctypes.sizeof(mirror):
            raise _mismatch(library, where, f"sizeof({c_struct})", ctypes.sizeof(mirror), size,
                            f"sizeof({c_struct}) is {size} bytes ({query}()), but sizeof({mirror.__name__}) is "
                            f"{ctypes.sizeof(mirror)} in {mirror.__module__}")
    for macro, width in library.row_widths.items():
        query = library.row_width_query(macro)
        built = getattr(handle, query)()
        if built != width:
            raise _mismatch(library, where, macro, width, built,
                            f"it was built with {macro} = {built} ({query}()), {library.mirror} uses {width}")
    return handle


def _mismatch(library: CLibrary, where: str, item: str, expected: int, found: int, difference: str) -> CLibraryError:
    """The error for a layout query that answered ``found`` where Python declares ``expected``."""
    return library.error(library.name, where, f"{difference}: C and Python are out of step; {REBUILD_HINT}",
                         item=item, expected=expected, found=found)


def function_address(library: ctypes.CDLL, name: str) -> int:
    """The address of ``library``'s function ``name``, for C code that calls it through a pointer
    (the world's C tick loop calls the sensor estimator's, the firmware's and the energy meter's hooks so)."""
    return ctypes.cast(getattr(library, name), ctypes.c_void_p).value or 0

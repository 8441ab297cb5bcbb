"""pybullet's b3 C API for the C tick loop: the functions, and the C handle behind a Python client id.

pybullet's Python functions are thin wrappers around the b3 C API
(``PhysicsClientC_API.h``) that pybullet's own shared library exports. The C tick
loop (``loop/fg_bullet_bodies.c``) can submit the same commands directly, without
their argument parsing and result tuples, and fewer of them: one state request per
body gives its pose and its velocity (``getBasePositionAndOrientation`` and
``getBaseVelocity`` each request the whole state). The results are bit for bit
those of the Python functions (``tests/envs/world/test_world_loop.py``).

What the library does not export is the table from Python client ids to C handles
(``sPhysicsClients1``, a static array in ``pybullet.c``). Its address is found here
in the library's symbol table (read with pyelftools) and checked against the
exported functions' addresses. When anything is missing (a stripped build, another
platform, a table of another shape) or ``FORMATION_GYM_PYBULLET_C_API=0`` is set,
the loop calls pybullet's Python functions instead; :func:`lookup` says why.
"""

from __future__ import annotations

import ctypes
import dataclasses
import functools
import os

import numpy as np
import pybullet

#: The b3 functions the loop calls, in the order ``Loop.use_c_api`` takes them.
FUNCTIONS = (
    "b3CanSubmitCommand",
    "b3ApplyExternalForceCommandInit",
    "b3ApplyExternalForce",
    "b3ApplyExternalTorque",
    "b3SubmitClientCommandAndWaitStatus",
    "b3InitStepSimulationCommand",
    "b3RequestActualStateCommandInit",
    "b3GetStatusActualState",
    "b3CollisionFilterCommandInit",
    "b3SetCollisionFilterPair",
)

#: pybullet.c's table of client handles, indexed by the Python client id.
CLIENT_TABLE = "sPhysicsClients1"

#: Set to "0" to make the loop call pybullet's Python functions.
SWITCH_VARIABLE = "FORMATION_GYM_PYBULLET_C_API"

_POINTER_SIZE = ctypes.sizeof(ctypes.c_void_p)


@dataclasses.dataclass(frozen=True)
class BulletCApi:
    """Addresses in the loaded pybullet library.

    Attributes:
        client_table: Address of the client-handle table.
        table_length: Its number of entries (pybullet's MAX_PHYSICS_CLIENTS).
        functions: Addresses of :data:`FUNCTIONS`, in that order.
    """

    client_table: int
    table_length: int
    functions: tuple[int, ...]

    def loop_arguments(self, client: int) -> tuple[int, ...]:
        """What ``Loop.use_c_api`` takes for Python client id ``client``.

        Raises:
            ValueError: ``client`` is not an index of the table.
        """
        if not 0 <= client < self.table_length:
            raise ValueError(f"pybullet client id {client} is outside the client table (0..{self.table_length - 1})")
        return (self.client_table + _POINTER_SIZE * client, pybullet.LINK_FRAME, *self.functions)

    def handle(self, client: int) -> int:
        """The C handle in the table entry of Python client id ``client`` now (0 when it is not connected).

        pybullet hands a disconnected client's id to the next connection: the handle tells the two apart.

        Raises:
            ValueError: ``client`` is not an index of the table.
        """
        slot = self.loop_arguments(client)[0]
        return ctypes.c_void_p.from_address(slot).value or 0


@dataclasses.dataclass(frozen=True)
class Lookup:
    """The outcome of looking for the C API: ``api`` when found, else why not in ``reason``."""

    api: BulletCApi | None
    reason: str = ""


#: An ELF64 symbol table entry (Elf64_Sym), little-endian.
ELF64_SYMBOL = np.dtype(
    [("st_name", "<u4"), ("st_info", "u1"), ("st_other", "u1"), ("st_shndx", "<u2"), ("st_value", "<u8"), ("st_size", "<u8")]
)


def _symbols(path: str, names: tuple[str, ...]) -> dict[str, tuple[int, int]]:
    """(value, size) of each of ``names`` found in the symbol table of the ELF64 little-endian library ``path``.

    pyelftools reads the section headers; the table itself is matched with NumPy (it has some 10^5 entries,
    too many to walk symbol by symbol in Python at every start).
    """
    from elftools.common.exceptions import ELFError
    from elftools.elf.elffile import ELFFile

    found: dict[str, tuple[int, int]] = {}
    try:
        with open(path, "rb") as stream:
            elf = ELFFile(stream)
            table = elf.get_section_by_name(".symtab")
            if table is None or elf.elfclass != 64 or not elf.little_endian:
                return found
            strings = elf.get_section(table["sh_link"]).data()
            entries = np.frombuffer(table.data(), dtype=ELF64_SYMBOL)
    except (OSError, ELFError, ValueError):
        return found
    for name in names:
        # Every place the name ends a string (names may share the tail of a longer one).
        needle = name.encode() + b"\0"
        offsets, at = [], strings.find(needle)
        while at >= 0:
            offsets.append(at)
            at = strings.find(needle, at + 1)
        matches = np.flatnonzero(np.isin(entries["st_name"], offsets)) if offsets else ()
        if len(matches):
            entry = entries[matches[0]]
            found[name] = (int(entry["st_value"]), int(entry["st_size"]))
    return found


@functools.cache
def lookup() -> Lookup:
    """Find the C API in the loaded pybullet library (once per process)."""
    if os.environ.get(SWITCH_VARIABLE, "1") == "0":
        return Lookup(None, f"{SWITCH_VARIABLE}=0")
    path = pybullet.__file__
    if path is None or not path.endswith(".so"):
        return Lookup(None, f"pybullet is not an ELF shared library here ({path})")
    symbols = _symbols(path, (CLIENT_TABLE, *FUNCTIONS))
    if CLIENT_TABLE not in symbols or any(name not in symbols for name in FUNCTIONS):
        return Lookup(None, f"pybullet's library has no symbol table entry for {CLIENT_TABLE} or a b3 function")
    library = ctypes.CDLL(path)  # the library already loaded by `import pybullet`: the same mapping
    functions = tuple(ctypes.cast(getattr(library, name), ctypes.c_void_p).value or 0 for name in FUNCTIONS)
    bases = {address - symbols[name][0] for name, address in zip(FUNCTIONS, functions)}
    if len(bases) != 1:
        return Lookup(None, "pybullet's exported functions do not sit where its symbol table says")
    table_value, table_size = symbols[CLIENT_TABLE]
    if table_size < _POINTER_SIZE or table_size % _POINTER_SIZE:
        return Lookup(None, f"pybullet's {CLIENT_TABLE} has an unexpected size ({table_size} bytes)")
    return Lookup(BulletCApi(bases.pop() + table_value, table_size // _POINTER_SIZE, functions))

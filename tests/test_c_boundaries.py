"""The C boundaries (formation_gym/c_libraries.py, formation_gym/include/fg_boundary.h): each library exports
exactly what Python declares of it, is checked at load, and refuses a drift with a typed error."""

from __future__ import annotations

import ctypes
import dataclasses
import re
import sys
from pathlib import Path

import pytest

from formation_gym.c_libraries import REBUILD_HINT, CLibrary, open_c_library
from formation_gym.envs.energy import kernel as energy_kernel
from formation_gym.envs.native import _env_step
from formation_gym.envs.sensors import kernel as sensor_kernel
from formation_gym.envs.world import _tick_loop, backend, states
from formation_gym.envs.world import kernel as world_kernel
from formation_gym.errors import CLibraryError, FirmwareError
from formation_gym.firmware import library as firmware_library

ROOT = Path(__file__).resolve().parents[1]
HEADER = ROOT / "formation_gym" / "include" / "fg_boundary.h"
C_FOLDERS = ("firmware/src", "envs/world/src", "envs/world/loop", "envs/sensors/src", "envs/energy/src", "envs/native")

#: id -> (the library as Python declares it, its file, what it exports beyond that: an extension's PyInit_)
LIBRARIES: dict[str, tuple[CLibrary, Path, set[str]]] = {
    "firmware": (firmware_library.describe(), firmware_library.LIBRARY_PATH, set()),
    "world": (world_kernel.LIBRARY, world_kernel.LIBRARY_PATH, {"PyInit__tick_loop"}),
    "energy": (energy_kernel.LIBRARY, energy_kernel.LIBRARY_PATH, set()),
    "sensors": (sensor_kernel.LIBRARY, sensor_kernel.LIBRARY_PATH, set()),
}


def _exported(path: Path) -> set[str]:
    """The functions and objects a shared object defines in its dynamic symbol table (``nm -D --defined-only``)."""
    from elftools.elf.elffile import ELFFile

    with path.open("rb") as stream:
        table = ELFFile(stream).get_section_by_name(".dynsym")
        return {
            symbol.name for symbol in table.iter_symbols()
            if symbol.name and symbol["st_shndx"] != "SHN_UNDEF"
            and symbol["st_info"]["bind"] in ("STB_GLOBAL", "STB_WEAK")
            and symbol["st_info"]["type"] in ("STT_FUNC", "STT_OBJECT")
        }


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads ELF dynamic symbol tables")
@pytest.mark.parametrize("name", LIBRARIES)
def test_c_boundaries_a_library_exports_exactly_what_python_declares(name: str) -> None:
    library, path, extension_symbols = LIBRARIES[name]
    assert _exported(path) == library.symbols | extension_symbols


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads ELF dynamic symbol tables")
def test_c_boundaries_the_env_step_extension_exports_only_its_init() -> None:
    assert _exported(Path(_env_step.__file__)) == {"PyInit__env_step"}


@pytest.mark.parametrize("name", LIBRARIES)
def test_c_boundaries_every_library_passes_its_layout_checks(name: str) -> None:
    library, path, _ = LIBRARIES[name]
    handle = open_c_library(path, library)
    assert getattr(handle, library.abi_version_query)() == library.abi_version
    for mirror, query in library.struct_sizes.items():
        assert getattr(handle, query)() == ctypes.sizeof(mirror)


def test_c_boundaries_the_world_kernel_is_the_tick_loops_binary() -> None:
    """fg_world.c is compiled once: ctypes opens the kernel from the extension module Python imported."""
    assert world_kernel.LIBRARY_PATH == Path(_tick_loop.__file__)
    assert world_kernel.load_kernel()._handle == ctypes.CDLL(_tick_loop.__file__)._handle


def _refusal(name: str, **changes: object) -> CLibraryError:
    library, path, _ = LIBRARIES[name]
    with pytest.raises(CLibraryError) as caught:
        open_c_library(path, dataclasses.replace(library, **changes))
    error = caught.value
    assert error.library == library.name and error.path == str(path)
    assert REBUILD_HINT in str(error) and library.name in str(error)
    return error


@pytest.mark.parametrize("name", LIBRARIES)
def test_c_boundaries_another_abi_version_is_refused(name: str) -> None:
    library = LIBRARIES[name][0]
    error = _refusal(name, abi_version=library.abi_version + 1)
    assert (error.item, error.expected, error.found) == (f"{library.prefix}_abi_version()", library.abi_version + 1,
                                                         library.abi_version)
    assert "ABI version" in str(error)


@pytest.mark.parametrize("name", LIBRARIES)
def test_c_boundaries_a_struct_size_drift_is_refused_naming_the_struct_and_both_sizes(name: str) -> None:
    library = LIBRARIES[name][0]
    mirror, query = next(iter(library.struct_sizes.items()))
    short = type(f"Short{mirror.__name__}", (ctypes.Structure,), {"_fields_": mirror._fields_[:-1]})
    error = _refusal(name, struct_sizes={short: query})
    c_struct = query.removesuffix("_size")
    assert (error.item, error.expected, error.found) == (f"sizeof({c_struct})", ctypes.sizeof(short),
                                                         ctypes.sizeof(mirror))
    assert f"sizeof({c_struct}) is {ctypes.sizeof(mirror)} bytes" in str(error)
    assert f"sizeof({short.__name__}) is {ctypes.sizeof(short)}" in str(error)


@pytest.mark.parametrize("macro", ["FG_RAW_WIDTH", "FG_PACKED_WIDTH"])
def test_c_boundaries_a_row_width_drift_is_refused(macro: str) -> None:
    widths = dict(world_kernel.LIBRARY.row_widths)
    widths[macro] += 1
    error = _refusal("world", row_widths=widths)
    assert (error.item, error.expected, error.found) == (macro, widths[macro], widths[macro] - 1)


def test_c_boundaries_a_missing_function_is_refused_by_name() -> None:
    library = LIBRARIES["energy"][0]
    error = _refusal("energy", signatures={**library.signatures, "fge_not_there": (None, [])})
    assert error.item == "fge_not_there"


def test_c_boundaries_the_firmware_refusal_is_also_a_firmware_error(tmp_path: Path) -> None:
    with pytest.raises(FirmwareError, match="not found"):
        firmware_library.open_library(tmp_path / "libfgfirmware.so")
    with pytest.raises(CLibraryError, match="not found"):
        open_c_library(tmp_path / "libfgworld.so", world_kernel.LIBRARY)


def _defines(text: str) -> dict[str, int]:
    return {name: int(value) for name, value in re.findall(r"^#define (FG_\w+) (\d+)$", text, re.MULTILINE)}


def test_c_boundaries_the_header_row_layout_matches_python() -> None:
    defines = _defines(HEADER.read_text())
    assert defines["FG_RAW_WIDTH"] == backend.STATE_WIDTH
    assert defines["FG_PACKED_WIDTH"] == states.PACKED_WIDTH
    raw_columns = {"POSITION": backend.POSITION, "VELOCITY": backend.VELOCITY, "QUATERNION": backend.QUATERNION,
                   "ANGULAR_VELOCITY": backend.ANGULAR_VELOCITY, "ROTATION": backend.ROTATION}
    assert {name: defines[f"FG_RAW_{name}"] for name in raw_columns} == {n: s.start for n, s in raw_columns.items()}
    assert {name: defines[f"FG_PACKED_{name.upper()}"] for name in states.STATE_FIELDS} == {
        name: columns.start for name, columns in states.STATE_FIELDS.items()
    }


def test_c_boundaries_no_c_file_repeats_the_row_widths_or_the_hook_types() -> None:
    sources = [path for folder in C_FOLDERS for path in sorted((ROOT / folder).glob("*.[ch]"))]
    assert sources
    for path in sources:
        text = path.read_text()
        assert not re.search(r"#define \w*(RAW|PACKED)_WIDTH\b", text), path
        assert not re.search(r"typedef [^;]*\(\s*\*\s*\w*(controller|estimator|observer)\w*\)", text), path

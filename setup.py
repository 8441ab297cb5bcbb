"""Build glue that pyproject.toml cannot express.

1. The root folders ``envs/``, ``planners/``, ``baselines/``, ``firmware/`` and
   ``leaderboards/`` are installed as subpackages of ``formation_gym``.
2. The C flight controller in ``firmware/src`` is compiled into a plain shared
   library (no Python C-API) that :mod:`formation_gym.firmware` loads with ctypes;
   the energy meter's per-tick kernel in ``envs/energy/src`` likewise, for
   :mod:`formation_gym.envs.energy.kernel`, and the sensor estimator in
   ``envs/sensors/src``, for :mod:`formation_gym.envs.sensors.kernel` (the world's
   tick loop calls the meter's and the estimator's hooks).
3. Two CPython extension modules: the world's tick loop over both rigid-body
   backends (``envs/world/loop``) together with the world's kernel
   (``envs/world/src``: per-substep arithmetic and the analytic rigid-body model),
   which :mod:`formation_gym.envs.world.kernel` opens with ctypes from that same
   binary (each C source is compiled once); and the envs' per-step arithmetic
   (``envs/native``: actions into packets, states into observations).

Every C target includes ``formation_gym/include`` (``fg_boundary.h``: the export
marker, the state-row layout, the tick loop's hook types) and is compiled with
hidden visibility, so a library exports only the functions its headers mark
``FG_API`` (and an extension its ``PyInit_`` function).
"""

from __future__ import annotations

import os
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).parent
SUBPACKAGE_FOLDERS = ("envs", "planners", "baselines", "firmware", "leaderboards")


def discover_packages() -> tuple[list[str], dict[str, str]]:
    """Every folder holding an ``__init__.py``, named under ``formation_gym``."""
    packages: list[str] = []
    package_dir: dict[str, str] = {"formation_gym": "formation_gym"}
    roots = [("formation_gym", "formation_gym")] + [(f"formation_gym.{name}", name) for name in SUBPACKAGE_FOLDERS]
    for package, folder in roots:
        package_dir[package] = folder
        for init in sorted((ROOT / folder).rglob("__init__.py")):
            relative = init.parent.relative_to(ROOT / folder)
            packages.append(".".join([package, *relative.parts]) if relative.parts else package)
    return packages, package_dir


class CTypesExtension(Extension):
    """A shared library for ctypes: no ``PyInit_`` symbol and a plain ``lib<name>.so`` file name."""


class BuildCTypes(build_ext):
    def get_export_symbols(self, ext: Extension) -> list[str]:
        if isinstance(ext, CTypesExtension):
            return ext.export_symbols
        return super().get_export_symbols(ext)

    def get_ext_filename(self, fullname: str) -> str:
        ext = self.ext_map[fullname]
        if isinstance(ext, CTypesExtension):
            *package, name = fullname.split(".")
            suffix = ".dll" if os.name == "nt" else ".so"
            return os.path.join(*package, f"lib{name}{suffix}")
        return super().get_ext_filename(fullname)


#: Bit-identical results across builds: no fused multiply-add contraction, no fast-math (so -O3 keeps IEEE
#: semantics: its vectorised loops stay elementwise, and it never reassociates a sum). Two flags that change no
#: value: no errno from the math library (nothing here reads errno; sqrt is then one instruction that a loop can
#: vectorise) and no trapping math (nothing here enables floating-point traps; a comparison may then be evaluated
#: without a branch, so that loops of selects vectorise). Hidden visibility:
#: only what a header marks FG_API (formation_gym/include/fg_boundary.h) is exported. Link-time optimisation (the
#: flags go to the link too) and no semantic interposition (a library's calls to its own exported functions, as
#: fg_step_batch's to fg_step, bind to them): the compiler inlines across a library's source files; neither
#: changes any arithmetic.
C_FLAGS = (
    ["-std=c99", "-O3", "-ffp-contract=off", "-fno-fast-math", "-fno-math-errno", "-fno-trapping-math", "-Wall",
     "-Wextra", "-fvisibility=hidden", "-fno-semantic-interposition", "-flto"]
    if os.name != "nt"
    else []
)
LIBRARIES = ["m"] if os.name != "nt" else []

#: The header every C target shares (fg_boundary.h).
SHARED_INCLUDE = "formation_gym/include"


def files(folder: str, pattern: str) -> list[str]:
    """The files of ``folder`` (relative to the repository root) matching ``pattern``, sorted."""
    return sorted(str(path.relative_to(ROOT)) for path in (ROOT / folder).glob(pattern))


def c_target(kind: type[Extension], name: str, sources: list[str], folders: list[str]) -> Extension:
    """An extension of ``kind`` from ``sources`` that includes ``folders`` and the shared header, and is
    rebuilt when any of their headers changes."""
    include_dirs = [*folders, SHARED_INCLUDE]
    depends = [header for folder in include_dirs for header in files(folder, "*.h")]
    return kind(name, sources=sources, include_dirs=include_dirs, depends=depends, extra_compile_args=C_FLAGS,
                extra_link_args=C_FLAGS, libraries=LIBRARIES)


def ctypes_library(name: str, folder: str) -> Extension:
    """The plain shared library ``name`` built from ``folder/src/*.c``."""
    return c_target(CTypesExtension, name, files(f"{folder}/src", "*.c"), [f"{folder}/src"])


packages, package_dir = discover_packages()
setup(
    packages=packages,
    package_dir=package_dir,
    ext_modules=[
        ctypes_library("formation_gym.firmware.fgfirmware", "firmware"),
        ctypes_library("formation_gym.envs.energy.fgenergy", "envs/energy"),
        ctypes_library("formation_gym.envs.sensors.fgsensors", "envs/sensors"),
        # The world kernel (src/*.c) lives in the loop's binary only; kernel.py opens it with ctypes.
        c_target(Extension, "formation_gym.envs.world._tick_loop",
                 [*files("envs/world/loop", "*.c"), *files("envs/world/src", "*.c")],
                 ["envs/world/loop", "envs/world/src"]),
        c_target(Extension, "formation_gym.envs.native._env_step", files("envs/native", "*.c"), ["envs/native"]),
    ],
    cmdclass={"build_ext": BuildCTypes},
)

"""Build glue that pyproject.toml cannot express.

1. The root folders ``envs/``, ``planners/``, ``baselines/``, ``firmware/`` and
   ``leaderboards/`` are installed as subpackages of ``formation_gym``.
2. The C flight controller in ``firmware/src`` is compiled into a plain shared
   library (no Python C-API) that :mod:`formation_gym.firmware` loads with ctypes;
   the world's per-tick kernel in ``envs/world/src`` and the energy meter's in
   ``envs/energy/src`` likewise, for :mod:`formation_gym.envs.world.kernel` and
   :mod:`formation_gym.envs.energy.kernel`.
3. Two CPython extension modules: the world's tick loop over pybullet
   (``envs/world/loop``) and the envs' per-step arithmetic (``envs/native``: actions
   into packets, states into observations).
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


#: Bit-identical results across builds: no fused multiply-add contraction, no fast-math.
C_FLAGS = ["-std=c99", "-O2", "-ffp-contract=off", "-fno-fast-math", "-Wall", "-Wextra"] if os.name != "nt" else []


def ctypes_library(name: str, folder: str) -> list[Extension]:
    """The plain shared library ``name`` built from ``folder/src/*.c`` (none when there are no sources)."""
    sources = sorted(str(path.relative_to(ROOT)) for path in (ROOT / folder / "src").glob("*.c"))
    if not sources:
        return []
    return [
        CTypesExtension(
            name,
            sources=sources,
            include_dirs=[f"{folder}/src"],
            extra_compile_args=C_FLAGS,
            libraries=["m"] if os.name != "nt" else [],
        )
    ]


packages, package_dir = discover_packages()
setup(
    packages=packages,
    package_dir=package_dir,
    ext_modules=ctypes_library("formation_gym.firmware.fgfirmware", "firmware")
    + ctypes_library("formation_gym.envs.world.fgworld", "envs/world")
    + ctypes_library("formation_gym.envs.energy.fgenergy", "envs/energy")
    + [
        Extension(
            "formation_gym.envs.world._bullet_loop",
            sources=["envs/world/loop/fg_bullet_loop.c", "envs/world/src/fg_world.c"],
            include_dirs=["envs/world/src"],
            extra_compile_args=C_FLAGS,
            libraries=["m"] if os.name != "nt" else [],
        ),
        Extension(
            "formation_gym.envs.native._env_step",
            sources=sorted(str(path.relative_to(ROOT)) for path in (ROOT / "envs/native").glob("*.c")),
            include_dirs=["envs/native"],
            depends=["envs/native/fg_env_step.h"],
            extra_compile_args=C_FLAGS,
            libraries=["m"] if os.name != "nt" else [],
        ),
    ],
    cmdclass={"build_ext": BuildCTypes},
)

"""The C-level tests (firmware/tests/test_fg_firmware.c), compiled with the system cc and run."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SOURCES = sorted((ROOT / "firmware" / "src").glob("*.c"))
FLAGS = ["-std=c99", "-O2", "-ffp-contract=off", "-fno-fast-math", "-Wall", "-Wextra", "-Werror", "-pedantic",
         "-I", str(ROOT / "formation_gym" / "include")]

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler (cc) on PATH")


def test_firmware_sources_compile_without_warnings(tmp_path: Path) -> None:
    for source in SOURCES:
        result = subprocess.run(
            ["cc", *FLAGS, "-c", str(source), "-o", str(tmp_path / f"{source.stem}.o")],
            capture_output=True, text=True,
        )
        assert result.returncode == 0, result.stderr


def test_firmware_c_unit_tests_pass(tmp_path: Path) -> None:
    binary = tmp_path / "test_fg_firmware"
    build = subprocess.run(
        ["cc", *FLAGS, "-I", str(ROOT / "firmware" / "src"), str(ROOT / "firmware" / "tests" / "test_fg_firmware.c"),
         *map(str, SOURCES), "-lm", "-o", str(binary)],
        capture_output=True, text=True,
    )
    assert build.returncode == 0, build.stderr
    run = subprocess.run([str(binary)], capture_output=True, text=True, timeout=30)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "all firmware C checks passed" in run.stdout

"""The Python sources are ruff-clean (complexity included), keep their layer contracts, and stay
small: a module of the package holds one job, under 400 lines."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_ruff_check_is_clean():
    done = subprocess.run(
        [_tool("ruff"), "check", str(ROOT)], capture_output=True, text=True, cwd=ROOT
    )
    assert done.returncode == 0, done.stdout + done.stderr


def _tool(name: str) -> str:
    beside_python = Path(sys.executable).with_name(name)
    path = str(beside_python) if beside_python.exists() else shutil.which(name)
    assert path, f"{name} is a test dependency: pip install -e '.[test]'"
    return path


def test_import_contracts_hold():
    """.importlinter: the layers, no OpenCL in the evaluation and simulator, no cycles."""
    done = subprocess.run(
        [_tool("lint-imports"), "--no-cache"], capture_output=True, text=True, cwd=ROOT
    )
    assert done.returncode == 0, done.stdout + done.stderr


MAX_MODULE_LINES = 400


def test_every_module_of_the_package_is_under_400_lines():
    long = {
        str(path.relative_to(ROOT)): lines
        for path in (ROOT / "host").rglob("*.py")
        if (lines := len(path.read_text().splitlines())) >= MAX_MODULE_LINES
    }
    assert long == {}

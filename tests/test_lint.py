"""The code style CI holds the project to: ruff (lint and format), run from the test suite
so that CI's two README commands cover it. Skips where ruff is not installed."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TREES = [str(ROOT / d) for d in ("src", "tests", "benchmarks")]


def _tool(name: str) -> str:
    found = shutil.which(name, path=str(Path(sys.executable).parent)) or shutil.which(name)
    if found is None:
        pytest.skip(f"{name} is not installed (pip install '.[test]')")
    if not (ROOT / "src").is_dir():
        pytest.skip("no source tree beside the tests")
    return found


def test_ruff_check():
    run = subprocess.run([_tool("ruff"), "check", *TREES], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr


def test_ruff_format():
    run = subprocess.run(
        [_tool("ruff"), "format", "--check", *TREES], capture_output=True, text=True
    )
    assert run.returncode == 0, run.stdout + run.stderr

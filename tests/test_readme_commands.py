"""CI runs what the README tells a new user to run, word for word."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _bash_blocks(text: str) -> list[str]:
    return [b.strip() for b in re.findall(r"```bash\n(.*?)```", text, flags=re.S)]


def test_ci_runs_the_readme_quick_start_commands():
    readme, ci = ROOT / "README.md", ROOT / ".ci" / "run"
    if not ci.is_file():
        pytest.skip("no .ci/run beside the tests (installed package)")
    blocks = _bash_blocks(readme.read_text())
    install, tests = blocks[0], blocks[1]
    commands = [
        line.strip()
        for line in ci.read_text().splitlines()
        if line.strip() and not line.lstrip().startswith("#")
    ]
    assert install in commands, f"README install line {install!r} is not run by .ci/run"
    assert tests in commands, f"README test command {tests!r} is not run by .ci/run"
    pips = [c for c in commands if "pip install" in c]
    assert pips == [install], f".ci/run installs more than the README says: {pips}"

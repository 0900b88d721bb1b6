"""The README's "Layout" tree lists every module of the package, and nothing else; the
README names no module that does not exist."""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "boomplan"


def _layout_tree(readme: str) -> list[str]:
    section = readme.split("## Layout", 1)[1]
    return re.search(r"```\n(.*?)```", section, flags=re.S).group(1).splitlines()


def _listed(lines: list[str]) -> set[str]:
    """Module paths of the tree, relative to src/ (``boomplan/paper/report/data.py``)."""
    lines = [line for line in lines if line.strip() != "src/boomplan/"]
    stack: list[tuple[int, str]] = []
    found = set()
    for line in lines:
        if not line.strip():
            continue
        depth = len(line) - len(line.lstrip())
        name = line.split()[0]
        stack = [(d, n) for d, n in stack if d < depth]
        folder = "boomplan/" + "".join(n for _, n in stack)
        if name.endswith("/"):
            stack.append((depth, name))
        else:
            found.add(folder + name)
    return found


def test_the_layout_lists_every_module():
    if not PACKAGE.is_dir():
        pytest.skip("no source tree beside the tests")
    listed = _listed(_layout_tree((ROOT / "README.md").read_text()))
    modules = {
        p.relative_to(PACKAGE.parent).as_posix()
        for p in PACKAGE.rglob("*.py")
        if p.name not in ("__init__.py", "__main__.py")
    }
    assert not modules - listed, f"missing from the README's Layout: {sorted(modules - listed)}"
    assert not listed - modules, f"in the Layout but not in src/: {sorted(listed - modules)}"


def test_the_readme_names_only_modules_that_exist():
    if not PACKAGE.is_dir():
        pytest.skip("no source tree beside the tests")
    text = (ROOT / "README.md").read_text()
    for path in re.findall(r"src/boomplan/[\w/]+\.py", text):
        assert (ROOT / path).is_file(), f"the README names {path}, which does not exist"
    for dotted in sorted(set(re.findall(r"`(boomplan(?:\.[a-z_]+)+)", text))):
        # boomplan.x.y may be a module or an attribute of one (boomplan.plan, ...).
        target = importlib.import_module("boomplan")
        parts = dotted.split(".")
        for n in range(1, len(parts)):
            if not hasattr(target, parts[n]):
                try:
                    importlib.import_module(".".join(parts[: n + 1]))
                except ModuleNotFoundError:
                    pytest.fail(f"the README names {dotted}: no {parts[n]} in {parts[n - 1]}")
            target = getattr(target, parts[n])

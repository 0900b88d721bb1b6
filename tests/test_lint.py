"""The code style CI holds the project to: ruff (lint and format), run from the test suite
so that CI's two README commands cover it. Skips where ruff is not installed."""

from __future__ import annotations

import ast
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


# ---------------------------------------------------------------- types, size, structure
SRC = ROOT / "src"
PACKAGE = SRC / "boomplan"

#: The standard's bound on a function, in code lines (:func:`_code_lines`).
MAX_FUNCTION_LINES = 60

#: PENDING (issue 9): the planning-core packages, being made type-clean and cut into
#: short functions on another branch. A fault found only in these is reported as an
#: expected failure (xfail, with the faults listed) instead of failing the suite; a
#: fault anywhere else fails. Empty this tuple once the whole tree is clean.
CORE_PENDING = ("methods/", "solvers/", "planning/", "limits/", "weights/", "step/")


def _judge(faults: list[str]) -> None:
    """Fail on faults outside :data:`CORE_PENDING`; xfail on faults only inside it."""
    rest = [f for f in faults if not any(f"boomplan/{p}" in f for p in CORE_PENDING)]
    assert not rest, "\n".join(rest)
    if faults:
        pytest.xfail("PENDING in the planning core (issue 9):\n" + "\n".join(faults))


def _modules() -> dict[str, Path]:
    """Every module of the package by dotted name (``boomplan.paper.report``)."""
    if not PACKAGE.is_dir():
        pytest.skip("no source tree beside the tests")
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        found[".".join(parts)] = path
    return found


def test_mypy():
    """mypy on the whole package, from the suite (CI runs only the README's commands).

    PENDING (issue 9): errors in the planning core alone make this an xfail, listing
    them (:data:`CORE_PENDING`); anywhere else they fail it.
    """
    pytest.importorskip("mypy", reason="mypy is not installed (pip install '.[test]')")
    mypy = _tool("mypy")
    run = subprocess.run(
        [mypy, "--ignore-missing-imports", "--no-error-summary", str(PACKAGE)],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    errors = [line for line in run.stdout.splitlines() if ": error:" in line]
    assert run.returncode == 0 or errors, run.stdout + run.stderr  # mypy itself failed
    _judge(errors)


def _code_lines(function: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    """Code lines of a function: the distinct lines on which a statement or expression of
    its body starts, so blank lines, comments and the docstring do not count, and a
    string or call spread over several lines counts once per line something starts on."""
    body = function.body
    if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
        body = body[1:]  # the docstring
    return len({n.lineno for stmt in body for n in ast.walk(stmt) if hasattr(n, "lineno")})


def test_code_lines_counts_what_it_says():
    source = (
        "def f(x):\n"
        '    """Doc\n\n    string."""\n'
        "\n"
        "    # a comment\n"
        "    y = (x +\n"
        "         1)\n"
        "    return y\n"
    )
    (function,) = ast.parse(source).body
    assert isinstance(function, ast.FunctionDef)
    assert _code_lines(function) == 3  # y = (x +, 1), return y


def test_no_function_over_60_code_lines():
    long = []
    for path in _modules().values():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                n = _code_lines(node)
                if n > MAX_FUNCTION_LINES:
                    where = path.relative_to(SRC).as_posix()
                    long.append(f"{where}:{node.lineno} {node.name}() has {n} code lines")
    _judge(long)


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(module: str, path: Path, known: set[str]) -> set[str]:
    """The boomplan modules ``module`` imports, anywhere in it (inside functions too),
    leaving out ``if TYPE_CHECKING:`` blocks, which never run."""
    is_package = path.name == "__init__.py"
    found: set[str] = set()

    def add(target: str) -> None:
        # "from boomplan.paper import report" imports boomplan.paper.report if that is a module.
        while target and target not in known:
            target = target.rpartition(".")[0]
        if target and target != module:
            found.add(target)

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(alias.name)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = module.split(".")
                anchor = anchor[: len(anchor) - node.level + (1 if is_package else 0)]
                base = ".".join([*anchor, base] if base else anchor)
            for alias in node.names:
                add(f"{base}.{alias.name}")
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(ast.parse(path.read_text()))
    return found


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``graph`` (module → modules it imports), or None."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    stack: list[str] = []

    def walk(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return [*stack[stack.index(nxt) :], nxt]
            if nxt not in state and (found := walk(nxt)):
                return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (found := walk(node)):
            return found
    return None


def test_cycle_finder_finds_cycles():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]


def _package_edge(module: str, target: str) -> bool:
    """An import of a package's ``__init__`` from inside that package (``boomplan.x.y``
    importing ``boomplan`` for ``__version__``) is not a cycle between modules: the
    package is initialised before its modules run."""
    return module.startswith(target + ".")


def test_no_import_cycle_between_modules():
    modules = _modules()
    graph = {
        name: {t for t in _imports(name, path, set(modules)) if not _package_edge(name, t)}
        for name, path in modules.items()
    }
    cycle = _cycle(graph)
    assert cycle is None, " -> ".join(cycle or [])

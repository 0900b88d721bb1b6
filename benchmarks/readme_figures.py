"""The figures of benchmarks/README.md, generated from the committed results files.

    python benchmarks/readme_figures.py          # rewrite the generated blocks
    python benchmarks/readme_figures.py --check  # exit 1 if a block is out of date

Every measured figure in the README sits between ``<!-- figures:NAME -->`` and
``<!-- /figures:NAME -->`` and is produced here from ``results/*.md`` (the
benchmark scripts' own output); ``tests/test_benchmark_readme.py`` fails when a
block differs from what the results files give, so that a rerun of a benchmark
without this script, or a hand edit of a figure, cannot go unnoticed.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
README = HERE / "README.md"

BLOCK = re.compile(
    r"(<!-- figures:(?P<name>[\w-]+) -->\n)(?P<body>.*?)(<!-- /figures:(?P=name) -->)", re.S
)


# ----------------------------------------------------------------------------- parsing
def sections(path: Path) -> dict[str, str]:
    """Text of a results file by section title ("" for the part before the first ##)."""
    out: dict[str, str] = {}
    title = ""
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.startswith("## "):
            title = line[3:].strip()
            continue
        out[title] = out.get(title, "") + line + "\n"
    return out


def tables(text: str) -> list[str]:
    """The markdown tables in ``text``, verbatim."""
    found, current = [], []
    for line in text.splitlines():
        if line.startswith("|"):
            current.append(line)
        elif current:
            found.append("\n".join(current))
            current = []
    if current:
        found.append("\n".join(current))
    return found


def rows(table: str) -> list[dict[str, str]]:
    """A markdown table as dicts keyed by header."""
    lines = table.splitlines()
    cells = [[c.strip() for c in line.strip().strip("|").split("|")] for line in lines]
    header = cells[0]
    return [dict(zip(header, row, strict=True)) for row in cells[2:]]


def setting(path: Path, key: str) -> str:
    """A value of a results file's settings table."""
    for table in tables(sections(path)[""]):
        for row in rows(table):
            if row.get("setting") == key:
                return row["value"]
    raise KeyError(f"{path.name}: no setting {key!r}")


def number(text: str) -> float:
    return float(re.match(r"[-+]?[\d.]+(?:e[-+]?\d+)?", text.strip()).group(0))


def span(values: list[float], digits: int = 0) -> str:
    lo, hi = min(values), max(values)
    return (
        f"{lo:.{digits}f}–{hi:.{digits}f}"
        if f"{lo:.{digits}f}" != f"{hi:.{digits}f}"
        else (f"{lo:.{digits}f}")
    )


# ----------------------------------------------------------------------------- solvers
def solvers_md() -> Path:
    return RESULTS / "solvers.md"


def solver_rows(settings: str) -> list[dict[str, str]]:
    return rows(tables(sections(solvers_md())[f"{settings} settings"])[0])


def block_test_set() -> str:
    text = setting(solvers_md(), "test set")
    m = re.search(
        r"(\d+) problems \((\d+) feasible, (\d+) of them with an active bound at the optimum, "
        r"(\d+) infeasible\)",
        text,
    )
    total, feasible, active, infeasible = m.groups()
    return (
        f"**{total} step problems** ({feasible} feasible, **{active}** of them with a bound "
        f"active at the optimum, **{infeasible}** infeasible)"
    )


def block_solvers_tight() -> str:
    return tables(sections(solvers_md())["Tight settings"])[0]


def block_solvers_default() -> str:
    listed = ", ".join(f"{r['solver']} {r['success %']} %" for r in solver_rows("Default"))
    return f"Success at the solvers' default settings, in the table's order: {listed}."


def block_solvers_findings() -> str:
    by = {r["solver"]: r for r in solver_rows("Tight")}
    native, daqp = by["daqp-native (warm)"], by["daqp (cold)"]
    shm = number(daqp["time shm (best = 1)"]) / number(native["time shm (best = 1)"])
    med = number(daqp["median time (µs)"]) / number(native["median time (µs)"])
    prox = by.get("proxqp-persistent (warm)")
    prox_text = f"; the bare warm ProxQP: {prox['success %']} %" if prox else ""
    return (
        f"daqp-native (warm): {native['median time (µs)']} µs median, success "
        f"{native['success %']} %; {shm:.2f}× faster than daqp (cold) through qpsolvers by "
        f"the shifted geometric mean, {med:.2f}× by the median{prox_text}."
    )


# ----------------------------------------------------------------------------- planning
def planning_md() -> Path:
    return RESULTS / "planning.md"


def planning_floor() -> dict[str, float]:
    table = rows(tables(sections(planning_md())["Floor (measured in this run)"])[0])
    return {r["component"]: number(r["µs"]) for r in table}


def block_planning_floor() -> str:
    floor = planning_floor()
    fk = floor["FK + frame Jacobian (bare Pinocchio)"]
    qp = floor["daqp.solve (bare, arrays prebuilt)"]
    return (
        f"one bare FK + frame Jacobian **{fk:g} µs**, one bare `daqp.solve` on prebuilt "
        f"arrays **{qp:g} µs**; a sub-trajectory of two Newton iterations (three FK + "
        f"Jacobian calls, two step solves) has a floor of {3 * fk + 2 * qp:.1f} µs"
    )


def planning_rows() -> list[dict[str, str]]:
    return rows(tables(sections(planning_md())["Cost per method"])[0])


def block_planning_table() -> str:
    return tables(sections(planning_md())["Cost per method"])[0]


def block_planning_targets() -> str:
    lines = [
        line for line in sections(planning_md())["Targets"].splitlines() if line.startswith("*")
    ]
    return "\n".join(lines)


def block_planning_header() -> str:
    head = tables(sections(planning_md())[""])[0]
    info = {row.split("|")[1].strip(): row.split("|")[2].strip() for row in head.splitlines()[2:]}
    repeats = setting(planning_md(), "repeats")
    return (
        f"Measured {info['Date (UTC)']} UTC on {info['CPU']}, load average at start "
        f"{info['Load average at start']} (a shared machine: compare ratios), {repeats} rounds."
    )


# ----------------------------------------------------------------------------- scaling
def scaling_md() -> Path:
    return RESULTS / "scaling.md"


def block_scaling_fit() -> str:
    return tables(
        sections(scaling_md())["Fitted growth (log-log slopes; 1 = linear, 2 = quadratic)"]
    )[0]


def block_scaling_summary() -> str:
    by_sections = rows(tables(sections(scaling_md())["Cost against the number of sections"])[0])
    by_length = rows(tables(sections(scaling_md())["Cost against the path length"])[0])
    joints = [number(r["joints"]) for r in by_sections]

    def per_iteration(method: str) -> list[float]:
        return [number(r[method].split("/")[1]) for r in by_sections]

    closed = per_iteration("NI closed form") + per_iteration("WNI closed form")
    awni = per_iteration("AWNI-QP")
    longest = by_length[-1]
    methods = ("NI closed form", "WNI closed form", "WNI-QP", "AWNI-QP")
    totals = [number(longest[m]) for m in methods]
    return (
        f"A Newton iteration costs {span(closed)} µs (NI, WNI closed form) and {span(awni)} µs "
        f"(AWNI-QP) from {joints[0]:.0f} to {joints[-1]:.0f} joints; the longest path "
        f"({longest['length (m)']} m, {longest['sub-trajectories']} sub-trajectories) takes "
        f"{span(totals, 1)} ms over the four methods."
    )


# ----------------------------------------------------------------------------- targets
def block_targets() -> str:
    findings = {}
    for line in block_planning_targets().splitlines():
        m = re.match(r"\* (.+?): ([\d.]+) × floor, median of rounds ([\d.]+) ×", line)
        if m:
            findings[m.group(1)] = (m.group(2), m.group(3))
    reproduction = re.search(r"whole reproduction .*?: ([\d.]+) s CPU", block_planning_targets())
    fit = rows(block_scaling_fit())
    methods = [r for r in fit if not r["method"].startswith("floor")]
    length = [number(r["total vs path length"]) for r in methods]
    length10 = [number(r["total vs path length, ≥ 10 m"]) for r in methods]
    joints = [number(r["per sub-trajectory vs joints"]) for r in methods]
    joints += [number(r["per Newton iteration vs joints"]) for r in methods]

    def ratio_row(name: str, label: str, target: float) -> str:
        best, typical = findings[name]
        verdict = "met" if float(best) <= target else "missed"
        return f"| {label} | **{best}×** (median of rounds {typical}×) | {verdict} |"

    lines = [
        "| target | reached | |",
        "| --- | --- | --- |",
        ratio_row(
            "AWNI-QP (default solver)",
            "AWNI-QP, default solver, ≤ 2× floor per sub-trajectory",
            2.0,
        ),
        ratio_row("WNI closed form", "WNI closed form ≤ 1.5× floor per sub-trajectory", 1.5),
    ]
    if reproduction:
        cpu = float(reproduction.group(1))
        lines.append(
            f"| whole reproduction < 5 s of compute | **{cpu:.2f} s** | "
            f"{'met' if cpu < 5 else 'missed'} |"
        )
    linear = all(0.9 <= v <= 1.1 for v in length + length10)
    lines.append(
        f"| cost linear in path length | slope {span(length, 2)} ({span(length10, 2)} over "
        f"≥ 10 m) | {'met' if linear else 'missed'} |"
    )
    lines.append(
        f"| per-step cost no worse than quadratic in joints up to 24 sections | slope "
        f"{span(joints, 2)} | {'met' if max(joints) <= 2 else 'missed'} |"
    )
    return "\n".join(lines)


# ----------------------------------------------------------------------------- breakdown
def breakdown_md() -> Path:
    return RESULTS / "breakdown.md"


def breakdown_table() -> str:
    return next(t for t in tables(breakdown_md().read_text(encoding="utf-8")) if "part" in t)


def block_breakdown_table() -> str:
    return breakdown_table()


def block_breakdown_sum() -> str:
    parts: dict[str, float] = {}
    for r in rows(breakdown_table()):
        if "of which" in r["part"] or "(floor)" in r["part"]:
            continue  # inside another part, or the bare calls tip_kinematics makes
        parts[r["method"]] = parts.get(r["method"], 0.0) + number(r["µs per sub-traj."])
    planned = {r["method"] + " " + r["solver"]: r for r in planning_rows()}
    wni = planned["WNI closed form wln"]["µs / sub-traj. (median)"]
    awni = planned["AWNI QP daqp-native (default)"]["µs / sub-traj. (median)"]
    return (
        f"The parts add up to about {parts['WNI closed form']:.0f} µs of a WNI closed-form "
        f"sub-trajectory and {parts['AWNI QP']:.0f} µs of an AWNI-QP one (planning.md: "
        f"{wni} and {awni} µs per sub-trajectory, best of rounds)"
    )


BLOCKS: dict[str, Callable[[], str]] = {
    "test-set": block_test_set,
    "solvers-tight": block_solvers_tight,
    "solvers-default": block_solvers_default,
    "solvers-findings": block_solvers_findings,
    "planning-header": block_planning_header,
    "planning-floor": block_planning_floor,
    "planning-table": block_planning_table,
    "planning-targets": block_planning_targets,
    "scaling-fit": block_scaling_fit,
    "scaling-summary": block_scaling_summary,
    "targets": block_targets,
    "breakdown-table": block_breakdown_table,
    "breakdown-sum": block_breakdown_sum,
}


def render(text: str) -> str:
    """``text`` with every figures block regenerated."""

    def fill(m: re.Match[str]) -> str:
        name = m.group("name")
        if name not in BLOCKS:
            raise KeyError(f"README block {name!r} has no generator")
        return f"{m.group(1)}{BLOCKS[name]()}\n{m.group(4)}"

    return BLOCK.sub(fill, text)


def block_names(text: str) -> list[str]:
    return [m.group("name") for m in BLOCK.finditer(text)]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only check, exit 1 if stale")
    args = parser.parse_args(argv)
    text = README.read_text(encoding="utf-8")
    rendered = render(text)
    if args.check:
        stale = rendered != text
        print("benchmarks/README.md figures are " + ("out of date" if stale else "up to date"))
        return 1 if stale else 0
    fd, tmp = tempfile.mkstemp(dir=README.parent, prefix=".README.", suffix=".md")
    with os.fdopen(fd, "w", encoding="utf-8") as f:
        f.write(rendered)
    os.replace(tmp, README)
    print(f"wrote {README} ({len(block_names(text))} blocks)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The figures of benchmarks/README.md and README.md, generated from the committed results files.

    python benchmarks/readme_figures.py          # rewrite the generated blocks
    python benchmarks/readme_figures.py --check  # exit 1 if a block is out of date

Every measured figure in the READMEs sits between ``<!-- figures:NAME -->`` and
``<!-- /figures:NAME -->`` and is produced here from ``results/*.md`` (the
benchmark scripts' own output); ``tests/test_benchmark_readme.py`` fails when a
block differs from what the results files give, so that a rerun of a benchmark
without this script, or a hand edit of a figure, cannot go unnoticed.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Callable
from pathlib import Path

from boomplan.io import atomic_write_text

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
README = HERE / "README.md"
#: The READMEs whose figures blocks are generated here (benchmarks' first).
READMES = (README, HERE.parent / "README.md")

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


# ----------------------------------------------------------------------------- speed
def speed_md() -> Path:
    return RESULTS / "speed.md"


def _run_header(path: Path) -> str:
    return (
        f"Run of {setting(path, 'date')} on {setting(path, 'cores available')} cores; load "
        f"average {setting(path, 'load average (1, 5, 15 min) at start')} at the start and "
        f"{setting(path, 'load average (1, 5, 15 min) at end')} at the end (1, 5, 15 min)"
    )


def block_speed_header() -> str:
    path = speed_md()
    return f"{_run_header(path)}; rounds: {setting(path, 'rounds')}."


def block_speed_table() -> str:
    """The medians per path and the ratios, verbatim from speed.md."""
    found = tables(sections(speed_md())["Medians per 10 m path, ms, and ratios"])
    medians = next(t for t in found if t.startswith("| contender"))
    ratio_table = next(t for t in found if t.startswith("| ratio"))
    return f"Median per 10 m path, ms:\n\n{medians}\n\n{ratio_table}"


def block_speed_throughput() -> str:
    """The throughput table and its verdict, verbatim from speed.md."""
    text = sections(speed_md()).get("plan_many: throughput on 2 processes", "").strip()
    return text or "plan_many's throughput was not measured in this run (--no-throughput)."


def block_speed_profile() -> str:
    text = sections(speed_md()).get("Profile", "").strip()
    return text or "No profile in this run (--no-profile)."


def block_throughput_parts() -> str:
    """Where plan_many's throughput goes: the header, the runs and their shares,
    verbatim from throughput_parts.md."""
    path = RESULTS / "throughput_parts.md"
    return (
        f"{_run_header(path)}; {setting(path, 'batch')}; rounds: {setting(path, 'rounds')}."
        f"\n\n{sections(path)['Runs'].strip()}"
    )


def block_machine_steadiness() -> str:
    """The spread of a fixed loop's rate, per wall-clock quarter and per CPU second, and
    its CPU share, from machine_steadiness.md."""
    path = RESULTS / "machine_steadiness.md"
    found = rows(tables(sections(path)["Rates"])[0])
    spreads = [number(row["fastest / slowest"]) for row in found]
    per_cpu = [number(row["per CPU s: fastest / slowest"]) for row in found]
    lowest_share = min(number(row["lowest"]) for row in found)
    slowest = min(number(row["slowest"]) for row in found)
    fastest = max(number(row["fastest"]) for row in found)
    return (
        f"{_run_header(path)}: in each of the {len(found)} processes (one spinning alone, "
        f"then two at once) the loop's fastest wall-clock quarter second was "
        f"{min(spreads):.2f}–{max(spreads):.2f}× its slowest "
        f"({slowest:.2f}–{fastest:.2f} M iterations per 0.25 s); per CPU second of the "
        f"process, {min(per_cpu):.2f}–{max(per_cpu):.2f}×; its lowest CPU share in a "
        f"quarter was {lowest_share:.0f} %."
    )


# ----------------------------------------------------------------------------- timing
def timing_md() -> Path:
    return RESULTS / "timing.md"


def block_timing_summary() -> str:
    path = timing_md()
    summary = sections(path)["Summary"].strip()
    per_plan = rows(tables(sections(path)["Per plan"])[0])
    reversals = {
        f"case {r['case']} {r['method'].upper()}": int(r["extra reversals"])
        for r in per_plan
        if int(r["extra reversals"]) > 0
    }
    over = max(number(r["plain acc. over limit"]) for r in per_plan)
    extra = "; ".join(f"{n} extra sign changes on {w}" for w, n in reversals.items()) or "none"
    return (
        f"{_run_header(path)}; repeats: {setting(path, 'repeats')}.\n\n{summary}\n"
        f"* plain TOPP-RA reverses joints where the plan does not ({extra}, at 1 kHz) and "
        f"exceeds the acceleration limit by up to {round((over - 1.0) * 100):.0f} %"
    )


# ----------------------------------------------------------------------------- README.md
def block_timing_jerk() -> str:
    """The jerk-limited motion's slow-down, from timing.md's summary (README.md)."""
    summary = sections(timing_md())["Summary"]
    m = re.search(
        r"jerk-limited / unlimited duration: median ([\d.]+) \(range ([\d.]+)-([\d.]+)\)", summary
    )
    median, lo, hi = m.groups()
    return (
        f"{lo}–{hi}× slower than the unlimited motion on the paper's cases, median {median}×, "
        "`benchmarks/results/timing.md`"
    )


def _verbatim(path: Path) -> str:
    """The script output a results file quotes between ``` fences."""
    return path.read_text(encoding="utf-8").split("```")[1]


def block_obstacles_cost() -> str:
    """The clearance rows' cost with 10 obstacles, from obstacles.md (README.md)."""
    for line in _verbatim(RESULTS / "obstacles.md").splitlines():
        cells = line.split()
        if cells and cells[0] == "10":
            wall, cpu = float(cells[3]), float(cells[5])
            return (
                f"{cpu:.1f}× (CPU time) to {wall:.1f}× (wall time) the obstacle-free plan per "
                "sub-trajectory with 10 obstacles (`benchmarks/results/obstacles.md`)"
            )
    raise KeyError("obstacles.md: no row for 10 obstacles")


def block_teleop_fallback() -> str:
    """The share of moving cycles that fall back to accel_limited, from teleop.md (README.md)."""
    m = re.search(r"fallback \(accel_limited\): ([\d.]+)% of moving cycles", _verbatim(
        RESULTS / "teleop.md"))  # fmt: skip
    return f"{float(m.group(1)):.0f} % of the moving cycles (`benchmarks/results/teleop.md`)"


def block_teleop_time() -> str:
    """The controller's cycle time beside pink's, with issue 15's verdict, from teleop.md."""
    text = _verbatim(RESULTS / "teleop.md")
    row = r" +\| wall +\| ([\d.]+) +\| ([\d.]+) +\|"
    ours = re.search(r"\| boomplan TipController" + row, text)
    pink = re.search(r"\| pink solve_ik" + row, text)
    replays = re.search(r"fastest of (\d+) replays", text)
    median, p99 = (float(x) for x in ours.groups())
    pink_median = float(pink.group(1))
    met = median <= 0.1 and p99 <= 0.3 and median <= pink_median
    return (
        f"per cycle (fastest of {replays.group(1)} replays, wall clock) a median of "
        f"{median:.3f} ms and a p99 of {p99:.3f} ms, against pink's median of "
        f"{pink_median:.3f} ms ({median / pink_median:.2f}×); issue 15's targets (median "
        f"≤ 0.1 ms, p99 ≤ 0.3 ms, no slower than pink): {'met' if met else 'missed'} "
        "(`benchmarks/results/teleop.md`)"
    )


def block_reproduction_time() -> str:
    """The whole reproduction's planning time, from planning.md's targets (README.md)."""
    m = re.search(
        r"whole reproduction .*?: ([\d.]+) s CPU, ([\d.]+) s wall", block_planning_targets()
    )
    cpu, wall = m.groups()
    return f"{wall} s wall, {cpu} s CPU for the plans alone in `benchmarks/results/planning.md`"


def block_preplan() -> str:
    """The cheap pre-plans' agreement with the full one for AWNI-QP, from preplan.md."""
    path = RESULTS / "preplan.md"
    table = next(t for t in tables(sections(path)[""]) if "same directions" in t)
    agree: dict[str, list[int]] = {}
    for row in rows(table):
        if row["method"] != "AWNI-QP":
            continue
        same, n = (int(v) for v in row["same directions"].split(" / "))
        a = agree.setdefault(row["cheap pre-plan"], [0, 0, 0, 0])
        a[0] += same
        a[1] += n
        a[2] += int(row["Newton iterations, cheap"])
        a[3] += int(row["Newton iterations, full"])
    parts = [
        f"{name}: the same directions in {same} of {n} moves, at "
        f"{cheap / full:.2f}× the full pre-plan's Newton iterations"
        for name, (same, n, cheap, full) in agree.items()
    ]
    return (
        "AWNI-QP, cases 3–6 and unseen moves: "
        + "; ".join(parts)
        + (" (`benchmarks/results/preplan.md`)")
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
    "speed-header": block_speed_header,
    "speed-table": block_speed_table,
    "speed-throughput": block_speed_throughput,
    "speed-profile": block_speed_profile,
    "throughput-parts": block_throughput_parts,
    "machine-steadiness": block_machine_steadiness,
    "timing-summary": block_timing_summary,
    "timing-jerk": block_timing_jerk,
    "obstacles-cost": block_obstacles_cost,
    "teleop-fallback": block_teleop_fallback,
    "teleop-time": block_teleop_time,
    "reproduction-time": block_reproduction_time,
    "preplan": block_preplan,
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
    stale = False
    for readme in READMES:
        text = readme.read_text(encoding="utf-8")
        rendered = render(text)
        shown = readme.relative_to(HERE.parent)
        if args.check:
            stale |= rendered != text
            print(f"{shown} figures are " + ("out of date" if rendered != text else "up to date"))
            continue
        atomic_write_text(readme, rendered)
        print(f"wrote {shown} ({len(block_names(text))} blocks)")
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())

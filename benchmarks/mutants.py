"""Hand-made single-line mutants of the rules the tests must pin, and which test kills each.

    python benchmarks/mutants.py [--only NAME,...] [--timeout 600] [--list]

Each mutant replaces one line of boomplan's source by a wrong one (a reversed
comparison, a dropped term, the other limit). The repository is copied to a
temporary folder, the mutant applied there, and the tests that concern it run
against the copy (``PYTHONPATH`` = the copy's ``src``; ``-x``: stop at the first
failure). A mutant is *killed* when a test fails, and the first failing test is
printed; a *survivor* means the tests cannot tell the rule from its mutant.

Mutants are found by their code text anywhere under ``src/boomplan`` (the file
named is only where the line was when the mutant was written), so that code
moved between modules is still found; a line that is no longer there is
reported as "not found" and one that is there more than once as "ambiguous",
rather than mutated at a guess.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Mutant:
    name: str
    file: str  # where the line was (a hint: the whole package is searched)
    original: str  # the line's code, stripped
    mutated: str  # the replacement, stripped (indentation is kept)
    tests: tuple[str, ...]  # test files (or node ids) to run


#: Test files per rule, the most specific first (a survivor runs them all).
AWNI_TESTS = ("tests/test_awni_rules.py", "tests/test_planner.py")
CLAIM_TESTS = ("tests/test_claim_verdicts.py", "tests/test_reproduce.py")
SOLVER_TESTS = ("tests/test_solver_faults.py", "tests/test_backends.py", "tests/test_step.py")

MUTANTS = (
    # ---------------------------------------------------------------- eq. (18)
    Mutant(
        "eq18 sum: T − S",
        "weights/adaptive.py",
        "return (np.asarray(T, dtype=float) + np.asarray(S, dtype=float)) * factor",
        "return (np.asarray(T, dtype=float) - np.asarray(S, dtype=float)) * factor",
        AWNI_TESTS,
    ),
    Mutant(
        "eq18 sum: S dropped",
        "weights/adaptive.py",
        "return (np.asarray(T, dtype=float) + np.asarray(S, dtype=float)) * factor",
        "return np.asarray(T, dtype=float) * factor",
        AWNI_TESTS,
    ),
    Mutant(
        "eq18 factor inverted",
        "weights/adaptive.py",
        "factor = np.where(away, span / np.where(away, distance, 1.0), np.inf)",
        "factor = np.where(away, distance / span, np.inf)",
        AWNI_TESTS,
    ),
    Mutant(
        "eq18 factor squared",
        "weights/adaptive.py",
        "factor = np.where(away, span / np.where(away, distance, 1.0), np.inf)",
        "factor = np.where(away, (span / np.where(away, distance, 1.0)) ** 2, np.inf)",
        AWNI_TESTS,
    ),
    Mutant(
        "eq18 boundary: limit against the direction",
        "weights/adaptive.py",
        "return np.where(direction > 0, upper, np.where(direction < 0, lower, nearer))",
        "return np.where(direction > 0, lower, np.where(direction < 0, upper, nearer))",
        AWNI_TESTS,
    ),
    Mutant(
        "eq18 boundary: farther limit when free",
        "weights/adaptive.py",
        "nearer = np.where(upper - q <= q - lower, upper, lower)",
        "nearer = np.where(upper - q <= q - lower, lower, upper)",
        AWNI_TESTS,
    ),
    Mutant(
        # The array form's sign is equivalent for eq. (18) (only |θ_b − θ_th| enters); the
        # scalar form decides when a joint is past its threshold.
        "threshold on the outside of the boundary",
        "weights/adaptive.py",
        "return boundary + (-1.0 if boundary == upper else 1.0) * margin",
        "return boundary + (1.0 if boundary == upper else -1.0) * margin",
        AWNI_TESTS,
    ),
    # ---------------------------------------------------------------- E1 / E2
    Mutant(
        "E1 without the absolute value",
        "metrics.py",
        "E1 = float(np.abs(np.diff(kinetic, axis=0, prepend=0.0)).sum() / Z)",
        "E1 = float(np.diff(kinetic, axis=0, prepend=0.0).sum() / Z)",
        ("tests/test_metrics.py",),
    ),
    Mutant(
        "E1 not divided by the path length",
        "metrics.py",
        "E1 = float(np.abs(np.diff(kinetic, axis=0, prepend=0.0)).sum() / Z)",
        "E1 = float(np.abs(np.diff(kinetic, axis=0, prepend=0.0)).sum())",
        ("tests/test_metrics.py",),
    ),
    Mutant(
        "E1 kinetic energy without ½",
        "metrics.py",
        "kinetic = 0.5 * J * omega**2",
        "kinetic = J * omega**2",
        ("tests/test_metrics.py",),
    ),
    Mutant(
        "E2 mean over joints instead of max",
        "metrics.py",
        "E2 = float(mean_jerk.max())",
        "E2 = float(mean_jerk.mean())",
        ("tests/test_metrics.py",),
    ),
    Mutant(
        "E2 without the absolute value",
        "metrics.py",
        "mean_jerk = np.abs(jerk).mean(axis=0)",
        "mean_jerk = jerk.mean(axis=0)",
        ("tests/test_metrics.py",),
    ),
    # ---------------------------------------------------------------- direction bounds
    Mutant(
        "direction bound: forward joints may go back",
        "methods/paper.py",
        "lower[setup.forward_only] = np.minimum(back_to_start[setup.forward_only], 0.0)",
        "lower[setup.forward_only] = np.minimum(lower[setup.forward_only], 0.0)",
        AWNI_TESTS,
    ),
    Mutant(
        "direction bound: backward joints may go forward",
        "methods/paper.py",
        "upper[setup.backward_only] = np.maximum(back_to_start[setup.backward_only], 0.0)",
        "upper[setup.backward_only] = np.maximum(upper[setup.backward_only], 0.0)",
        AWNI_TESTS,
    ),
    Mutant(
        "direction bound: signs swapped",
        "methods/paper.py",
        "forward_only=state.direction > 0,",
        "forward_only=state.direction < 0,",
        AWNI_TESTS,
    ),
    # ---------------------------------------------------------------- saturation
    Mutant(
        "saturation: low joints held at the upper bound",
        "solvers/closed_form.py",
        "values = np.where(too_low, lower, np.where(too_high, upper, values))",
        "values = np.where(too_low, upper, np.where(too_high, lower, values))",
        ("tests/test_step.py", "tests/test_planner.py"),
    ),
    Mutant(
        "saturation: saturated joints stay free",
        "solvers/closed_form.py",
        "free = free & ~outside",
        "free = free",
        ("tests/test_step.py", "tests/test_planner.py"),
    ),
    # ---------------------------------------------------------------- stop rule
    Mutant(
        "stop rule reversed",
        "methods/paper.py",
        "stopped = abs(motion[i]) <= self.settings.stop_fraction * state.crossing_motion[i]",
        "stopped = abs(motion[i]) >= self.settings.stop_fraction * state.crossing_motion[i]",
        AWNI_TESTS,
    ),
    Mutant(
        "stop rule: fraction ignored",
        "methods/paper.py",
        "stopped = abs(motion[i]) <= self.settings.stop_fraction * state.crossing_motion[i]",
        "stopped = abs(motion[i]) <= 0.1 * state.crossing_motion[i]",
        AWNI_TESTS,
    ),
    Mutant(
        "stop rule: never stops by motion",
        "methods/paper.py",
        "stopped = abs(motion[i]) <= self.settings.stop_fraction * state.crossing_motion[i]",
        "stopped = False",
        AWNI_TESTS,
    ),
    # ---------------------------------------------------------------- ramp
    Mutant(
        "ramp one sub-trajectory short",
        "methods/paper.py",
        "ramping = (k - state.activated_at[idx]) <= s.ramp_steps",
        "ramping = (k - state.activated_at[idx]) < s.ramp_steps",
        AWNI_TESTS,
    ),
    Mutant(
        "ramp: S_i also when neither ramping nor decelerating",
        "methods/paper.py",
        "S = np.where(ramping | state.decelerating[idx], self.S[idx], 0.0)",
        "S = self.S[idx]",
        AWNI_TESTS,
    ),
    Mutant(
        "ramp: no S_i while decelerating",
        "methods/paper.py",
        "S = np.where(ramping | state.decelerating[idx], self.S[idx], 0.0)",
        "S = np.where(ramping, self.S[idx], 0.0)",
        AWNI_TESTS,
    ),
    # ---------------------------------------------------------------- claim comparisons
    Mutant(
        "claims: AWNI-below-WNI reversed",
        "paper/claims.py",
        "wni_lt_ni, awni_lt_wni = wni < ni, awni < wni",
        "wni_lt_ni, awni_lt_wni = wni < ni, awni > wni",
        CLAIM_TESTS,
    ),
    Mutant(
        "claims: AWNI-below-WNI not strict",
        "paper/claims.py",
        "wni_lt_ni, awni_lt_wni = wni < ni, awni < wni",
        "wni_lt_ni, awni_lt_wni = wni < ni, awni <= wni",
        CLAIM_TESTS,
    ),
    Mutant(
        "claims: WNI-below-NI reversed",
        "paper/claims.py",
        "wni_lt_ni, awni_lt_wni = wni < ni, awni < wni",
        "wni_lt_ni, awni_lt_wni = wni > ni, awni < wni",
        CLAIM_TESTS,
    ),
    Mutant(
        "claims: trend sign ignored",
        "paper/claims.py",
        "ok = sign * rho >= TREND_MIN_CORRELATION",
        "ok = abs(rho) >= TREND_MIN_CORRELATION",
        CLAIM_TESTS,
    ),
    Mutant(
        "claims: still means used",
        "paper/claims.py",
        "ok = j not in used",
        "ok = j in used",
        CLAIM_TESTS,
    ),
    Mutant(
        "claims: four links strict",
        "paper/claims.py",
        "holds.append(n <= 4)",
        "holds.append(n < 4)",
        CLAIM_TESTS,
    ),
    Mutant(
        "claims: WNI more distal not strict",
        "paper/claims.py",
        "holds.append(six and share_wni > share_ni)",
        "holds.append(six and share_wni >= share_ni)",
        CLAIM_TESTS,
    ),
    Mutant(
        "claims: partly becomes not reproduced",
        "paper/claims.py",
        'return "not reproduced" if not any(holds) else "partly"',
        'return "not reproduced"',
        CLAIM_TESTS,
    ),
    # ---------------------------------------------------------------- cold retry
    Mutant(
        "cold retry never taken",
        "solvers/persistent.py",
        "if warm and solution.status is StepStatus.SOLVER_FAILED:",
        "if warm and solution.status is StepStatus.INFEASIBLE:",
        SOLVER_TESTS,
    ),
    Mutant(
        "cold retry without a fresh workspace",
        "solvers/persistent.py",
        "self.reset()",  # the first reset() in solve(), before the retry
        "pass",
        SOLVER_TESTS,
    ),
    # ---------------------------------------------------------------- target loop
    Mutant(
        "target loop stops one short",
        "planning/planner.py",
        "for k in range(1, path.n_steps + 1):",
        "for k in range(1, path.n_steps):",
        ("tests/test_planner.py", "tests/test_awni_rules.py"),
    ),
    Mutant(
        "target loop: next target is the current one",
        "planning/planner.py",
        "next_target = path.points[k + 1] if k < path.n_steps else None",
        "next_target = path.points[k] if k < path.n_steps else None",
        ("tests/test_planner.py", "tests/test_awni_rules.py", "tests/test_reproduce.py"),
    ),
    Mutant(
        "target loop: weights from the previous sub-trajectory's index",
        "planning/planner.py",
        "policy.begin_target(k, q)",
        "policy.begin_target(k - 1, q)",
        ("tests/test_planner.py", "tests/test_awni_rules.py"),
    ),
    Mutant(
        "target loop: pose not carried forward",
        "planning/planner.py",
        "q = outcome.q",
        "q = q",
        ("tests/test_planner.py", "tests/test_awni_rules.py"),
    ),
)

#: Mutants whose original line occurs more than once: which occurrence (0-based) to take.
OCCURRENCE = {
    "cold retry without a fresh workspace": 0,
    "target loop: weights from the previous sub-trajectory's index": 0,  # not the retry's
}


def locate(src: Path, mutant: Mutant) -> tuple[Path, int] | str:
    """(file, line index) of the mutant's original line under ``src``, or why not."""
    hint = src / "boomplan" / mutant.file
    files = ([hint] if hint.exists() else []) + sorted(
        p for p in (src / "boomplan").rglob("*.py") if p != hint
    )
    for path in files:
        lines = path.read_text(encoding="utf-8").splitlines()
        hits = [i for i, line in enumerate(lines) if line.strip() == mutant.original]
        if not hits:
            continue
        if len(hits) > 1 and mutant.name not in OCCURRENCE:
            return f"ambiguous ({len(hits)} lines in {path.relative_to(src)})"
        return path, hits[OCCURRENCE.get(mutant.name, 0)]
    return "not found"


def copy_repository(to: Path) -> None:
    ignore = shutil.ignore_patterns(".git", "__pycache__", ".venv", "*.egg-info", "results")
    for name in ("src", "tests", "benchmarks", "urdf", "pyproject.toml", "README.md"):
        source = ROOT / name
        if source.is_dir():
            shutil.copytree(source, to / name, ignore=ignore)
        elif source.exists():
            shutil.copy2(source, to / name)


def run_mutant(root: Path, mutant: Mutant, timeout: float) -> tuple[str, str, float]:
    """(outcome, killing test or detail, seconds) of one mutant, applied in ``root``."""
    where = locate(root / "src", mutant)
    if isinstance(where, str):
        return where, "", 0.0
    path, index = where
    original_text = path.read_text(encoding="utf-8")
    lines = original_text.splitlines(keepends=True)
    indent = lines[index][: len(lines[index]) - len(lines[index].lstrip())]
    lines[index] = indent + mutant.mutated + "\n"
    path.write_text("".join(lines), encoding="utf-8")
    env = {**os.environ, "PYTHONPATH": str(root / "src"), "PYTHONDONTWRITEBYTECODE": "1"}
    started = time.perf_counter()
    outcome, detail = "SURVIVED", ""
    try:
        # One test file at a time, the most specific first: most mutants die in the first.
        for tests in mutant.tests:
            outcome, detail = run_tests(root, env, tests, timeout)
            if outcome == "killed":
                break
    finally:
        path.write_text(original_text, encoding="utf-8")
    return outcome, detail, time.perf_counter() - started


def run_tests(root: Path, env: dict[str, str], tests: str, timeout: float) -> tuple[str, str]:
    """("killed", first failing test) or ("SURVIVED", "") for one pytest run."""
    command = [
        sys.executable,
        *("-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "--no-header", "-rf", tests),
    ]
    try:
        run = subprocess.run(
            command, cwd=root, env=env, capture_output=True, text=True, timeout=timeout
        )
    except subprocess.TimeoutExpired:
        return "killed", f"{tests}: timeout after {timeout:g} s"
    if run.returncode == 0:
        return "SURVIVED", ""
    failed = re.findall(
        r"^(?:FAILED|ERROR) (.+?)(?: - .*)?$", run.stdout + run.stderr, flags=re.MULTILINE
    )
    return "killed", failed[0] if failed else f"{tests}: pytest exit {run.returncode}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", help="comma-separated mutant names (substrings)")
    parser.add_argument("--timeout", type=float, default=600.0, help="per mutant, s")
    parser.add_argument("--list", action="store_true", help="list the mutants and exit")
    args = parser.parse_args(argv)
    chosen = list(MUTANTS)
    if args.only:
        wanted = [w.strip() for w in args.only.split(",")]
        chosen = [m for m in chosen if any(w in m.name for w in wanted)]
    if args.list:
        for m in chosen:
            print(f"{m.name}: {m.file}: {m.original!r} -> {m.mutated!r}")
        return 0
    rows = []
    with tempfile.TemporaryDirectory(prefix="boomplan-mutants-") as tmp:
        root = Path(tmp)
        copy_repository(root)
        for m in chosen:
            outcome, detail, seconds = run_mutant(root, m, args.timeout)
            rows.append((m.name, outcome, detail, seconds))
            print(f"{outcome:9s} {m.name}: {detail} ({seconds:.0f} s)", flush=True)
    print()
    print("| mutant | outcome | killed by |")
    print("| --- | --- | --- |")
    for name, outcome, detail, _ in rows:
        print(f"| {name} | {outcome} | {detail} |")
    survivors = [r for r in rows if r[1] == "SURVIVED"]
    missing = [r for r in rows if r[1] not in ("killed", "SURVIVED")]
    print(
        f"\n{len(rows) - len(survivors) - len(missing)} killed, {len(survivors)} survived, "
        f"{len(missing)} not applied"
    )
    return 1 if survivors else 0


if __name__ == "__main__":
    sys.exit(main())

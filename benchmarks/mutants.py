"""Hand-made single-line mutants of the rules the tests must pin, and which test kills each.

    python benchmarks/mutants.py [--only NAME,...] [--timeout 600] [--list] [--out FILE]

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

The tests run on the Python path (``BOOMPLAN_KERNEL=0``): the mutants are lines of
the Python reference, which the compiled kernel (kernel/newton_kernel.cpp) mirrors
and by default bypasses, so under the kernel a wrong Python rule would go unseen by
every test but the kernel's own; tests/test_kernel.py holds the kernel to that
reference (joint trajectories within 1e-10 rad, events equal) on the paper's cases,
random starts and ten option sets. Mutants of the C++ itself would
need a build each (minutes) and are not run here.

The table (mutant, outcome, killing test, seconds) is printed and written to
``results/mutants.md`` (through ``boomplan.io``, with the machine and versions in
its header); ``--only`` runs leave the file alone unless ``--out`` is given.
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

from common import RESULTS, command_line, header, markdown_table

from boomplan.io import atomic_write_text
from boomplan.planning.kernel import KERNEL_ENV

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Mutant:
    name: str
    file: str  # where the line was (a hint: the whole package is searched)
    original: str  # the line's code, stripped
    mutated: str  # the replacement, stripped (indentation is kept)
    tests: tuple[str, ...]  # test files (or node ids) to run
    #: When the line occurs more than once: take the first occurrence after the line
    #: whose code is ``after`` (in the same file).
    after: str | None = None


#: Test files per rule, the most specific first (a survivor runs them all).
AWNI_TESTS = ("tests/test_awni_rules.py", "tests/test_planner.py")
CLAIM_TESTS = ("tests/test_claim_verdicts.py", "tests/test_reproduce.py")
DIRECTION_TESTS = ("tests/test_limits.py", *AWNI_TESTS)
WEIGHT_TESTS = ("tests/test_weights.py", "tests/test_lean_policy.py", "tests/test_metrics.py")
PLANNER_TESTS = ("tests/test_planner.py", "tests/test_awni_rules.py")
SOLVER_TESTS = ("tests/test_solver_faults.py", "tests/test_backends.py", "tests/test_step.py")

MUTANTS = (
    # ---------------------------------------------------------------- eq. (18), the planner's
    # One joint in plain floats (weights.adaptive.adaptive_weight): what AWNI plans with.
    Mutant(
        "eq18 sum: T − S",
        "weights/adaptive.py",
        "return (T + S) * factor",
        "return (T - S) * factor",
        AWNI_TESTS,
    ),
    Mutant(
        "eq18 sum: S dropped",
        "weights/adaptive.py",
        "return (T + S) * factor",
        "return T * factor",
        AWNI_TESTS,
    ),
    Mutant(
        "eq18 factor inverted",
        "weights/adaptive.py",
        "factor = span / distance if distance > ON_BOUNDARY else math.inf",
        "factor = distance / span if distance > ON_BOUNDARY else math.inf",
        AWNI_TESTS,
    ),
    Mutant(
        "eq18 factor squared",
        "weights/adaptive.py",
        "factor = span / distance if distance > ON_BOUNDARY else math.inf",
        "factor = (span / distance) ** 2 if distance > ON_BOUNDARY else math.inf",
        AWNI_TESTS,
    ),
    Mutant(
        "eq18 boundary: lower limit for a joint moving up",
        "weights/adaptive.py",
        "boundary = upper",
        "boundary = lower",
        AWNI_TESTS,
    ),
    Mutant(
        "eq18 boundary: upper limit for a joint moving down",
        "weights/adaptive.py",
        "boundary = lower",
        "boundary = upper",
        AWNI_TESTS,
    ),
    Mutant(
        "eq18 boundary: farther limit when free",
        "weights/adaptive.py",
        "boundary = upper if upper - q_original <= q_original - lower else lower",
        "boundary = lower if upper - q_original <= q_original - lower else upper",
        AWNI_TESTS,
    ),
    Mutant(
        "eq18 boundary rule: nearest read as the locked direction's limit",
        "methods/paper.py",
        "direction = [0] * len(direction)",
        "direction = list(direction)",
        AWNI_TESTS,
    ),
    # (Not a mutant: the threshold's side, ``threshold = boundary ± margin``, is
    # equivalent for the weight, where only span = |θ_boundary − θ_threshold| enters; it
    # matters for switching, below.)
    # ---------------------------------------------------------------- eq. (18), vectorised
    # The array form (weights.adaptive.adaptive_weights): the tip controller's, and the
    # reference the planner's float form must equal.
    Mutant(
        "eq18 (arrays) sum: T − S",
        "weights/adaptive.py",
        "return (np.asarray(T, dtype=float) + np.asarray(S, dtype=float)) * factor",
        "return (np.asarray(T, dtype=float) - np.asarray(S, dtype=float)) * factor",
        WEIGHT_TESTS,
    ),
    Mutant(
        "eq18 (arrays) factor inverted",
        "weights/adaptive.py",
        "factor = np.where(away, span / np.where(away, distance, 1.0), np.inf)",
        "factor = np.where(away, distance / span, np.inf)",
        WEIGHT_TESTS,
    ),
    Mutant(
        "eq18 (arrays) boundary: limit against the direction",
        "weights/adaptive.py",
        "return np.where(direction > 0, upper, np.where(direction < 0, lower, nearer))",
        "return np.where(direction > 0, lower, np.where(direction < 0, upper, nearer))",
        WEIGHT_TESTS,
    ),
    Mutant(
        "eq18 (arrays) boundary: farther limit when free",
        "weights/adaptive.py",
        "nearer = np.where(upper - q <= q - lower, upper, lower)",
        "nearer = np.where(upper - q <= q - lower, lower, upper)",
        WEIGHT_TESTS,
    ),
    Mutant(
        # The scalar form decides when a joint is past its threshold (switching).
        "switching threshold on the outside of the boundary",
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
        "limits/direction.py",
        "self._lower_free = np.where(self.forward_only, 0.0, -np.inf)",
        "self._lower_free = np.where(self.forward_only, -np.inf, -np.inf)",
        DIRECTION_TESTS,
    ),
    Mutant(
        "direction bound: backward joints may go forward",
        "limits/direction.py",
        "self._upper_free = np.where(self.backward_only, 0.0, np.inf)",
        "self._upper_free = np.where(self.backward_only, np.inf, np.inf)",
        DIRECTION_TESTS,
    ),
    Mutant(
        "direction bound: signs swapped",
        "limits/direction.py",
        "self.forward_only = direction > 0",
        "self.forward_only = direction < 0",
        DIRECTION_TESTS,
    ),
    Mutant(
        "direction bound: per Newton iteration instead of the net motion",
        "methods/paper.py",
        "back = np.subtract(setup.q_start, q)  # DirectionLimit",
        "back = np.zeros_like(q)  # DirectionLimit",
        DIRECTION_TESTS,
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
        "return abs(motion) <= self.settings.stop_fraction * crossing_motion",
        "return abs(motion) >= self.settings.stop_fraction * crossing_motion",
        AWNI_TESTS,
    ),
    Mutant(
        "stop rule: fraction ignored",
        "methods/paper.py",
        "return abs(motion) <= self.settings.stop_fraction * crossing_motion",
        "return abs(motion) <= 0.1 * crossing_motion",
        AWNI_TESTS,
    ),
    Mutant(
        "stop rule: never stops by motion",
        "methods/paper.py",
        "return abs(motion) <= self.settings.stop_fraction * crossing_motion",
        "return False",
        AWNI_TESTS,
    ),
    Mutant(
        "stop rule: crossing motion not recorded",
        "methods/paper.py",
        "state.crossing_motion[i] = abs(motion[i])",
        "state.crossing_motion[i] = 0.0",
        AWNI_TESTS,
    ),
    # ---------------------------------------------------------------- ramp
    Mutant(
        "ramp one sub-trajectory short",
        "methods/paper.py",
        "active = k - activated[i] <= s.ramp_steps or crossing[i] > 0.0",
        "active = k - activated[i] < s.ramp_steps or crossing[i] > 0.0",
        AWNI_TESTS,
    ),
    Mutant(
        "ramp: S_i also when neither ramping nor decelerating",
        "methods/paper.py",
        "active = k - activated[i] <= s.ramp_steps or crossing[i] > 0.0",
        "active = True",
        AWNI_TESTS,
    ),
    Mutant(
        "ramp: no S_i while decelerating",
        "methods/paper.py",
        "active = k - activated[i] <= s.ramp_steps or crossing[i] > 0.0",
        "active = k - activated[i] <= s.ramp_steps",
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
        "self.reset()",
        "pass",
        SOLVER_TESTS,
        after="warm = self._warm",  # the reset() in _solve() before the retry
    ),
    # ---------------------------------------------------------------- target loop
    Mutant(
        "target loop stops one short",
        "planning/planner.py",
        "for k in range(1, self.path.n_steps + 1):",
        "for k in range(1, self.path.n_steps):",
        PLANNER_TESTS,
    ),
    Mutant(
        "target loop: aims at the previous target",
        "planning/planner.py",
        "target = self.path.points[k]",
        "target = self.path.points[k - 1]",
        PLANNER_TESTS,
    ),
    Mutant(
        "target loop: next target is the current one",
        "planning/planner.py",
        "next_target = self.path.points[k + 1] if k < self.path.n_steps else None",
        "next_target = self.path.points[k] if k < self.path.n_steps else None",
        PLANNER_TESTS,
    ),
    Mutant(
        "target loop: weights from the previous sub-trajectory's index",
        "planning/planner.py",
        "policy.begin_target(k, q)",
        "policy.begin_target(k - 1, q)",
        PLANNER_TESTS,
        after="events: list[Event] = []",  # plan_target's first call, not the alternatives'
    ),
    Mutant(
        "target loop: pose not carried forward",
        "planning/planner.py",
        "self.q = outcome.q",
        "self.q = self.q",
        PLANNER_TESTS,
    ),
)


def locate(src: Path, mutant: Mutant) -> tuple[Path, int] | str:
    """(file, line index) of the mutant's original line under ``src``, or why not."""
    hint = src / "boomplan" / mutant.file
    files = ([hint] if hint.exists() else []) + sorted(
        p for p in (src / "boomplan").rglob("*.py") if p != hint
    )
    for path in files:
        lines = path.read_text(encoding="utf-8").splitlines()
        hits = [i for i, line in enumerate(lines) if line.strip() == mutant.original]
        if hits and mutant.after is not None:
            anchors = [i for i, line in enumerate(lines) if line.strip() == mutant.after]
            if len(anchors) != 1:
                return f"anchor {mutant.after!r} found {len(anchors)} times in {path.name}"
            hits = [i for i in hits if i > anchors[0]][:1]
        if not hits:
            continue
        if len(hits) > 1:
            return f"ambiguous ({len(hits)} lines in {path.relative_to(src)})"
        return path, hits[0]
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
    env = {
        **os.environ,
        "PYTHONPATH": str(root / "src"),
        "PYTHONDONTWRITEBYTECODE": "1",
        KERNEL_ENV: "0",  # the Python reference: see the module docstring
    }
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
    parser.add_argument("--out", help="results file (default: results/mutants.md, full runs)")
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
    settings = {"mutants": len(chosen), "timeout per mutant (s)": args.timeout}
    # The header at the start: its date and load average are those of the run's start.
    opening = header("Hand-made mutants and the tests that kill them", command_line(
        "mutants", argv), settings)  # fmt: skip
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="boomplan-mutants-") as tmp:
        root = Path(tmp)
        copy_repository(root)
        for m in chosen:
            outcome, detail, seconds = run_mutant(root, m, args.timeout)
            rows.append((m.name, outcome, detail, seconds))
            print(f"{outcome:9s} {m.name}: {detail} ({seconds:.0f} s)", flush=True)
    survivors = [r for r in rows if r[1] == "SURVIVED"]
    missing = [r for r in rows if r[1] not in ("killed", "SURVIVED")]
    summary = (
        f"{len(rows) - len(survivors) - len(missing)} killed, {len(survivors)} survived, "
        f"{len(missing)} not applied, in {time.perf_counter() - started:.0f} s"
    )
    table = markdown_table(
        ["mutant", "file", "outcome", "killed by", "s"],
        [[name, m.file, outcome, detail, round(sec)] for (name, outcome, detail, sec), m in
         zip(rows, chosen, strict=True)],
    )  # fmt: skip
    print()
    print(table)
    print(f"\n{summary}")
    out = args.out or (None if args.only else str(RESULTS / "mutants.md"))
    if out:
        atomic_write_text(Path(out), f"{opening}\n## Mutants\n\n{table}\n\n{summary}.\n")
        print(f"wrote {out}")
    return 1 if survivors else 0


if __name__ == "__main__":
    sys.exit(main())

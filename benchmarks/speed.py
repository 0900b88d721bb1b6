"""Speed against the floors and against pink, side by side in one run (issue 14).

On the paper's four 10 m moves (cases 3–6: 100 targets 0.1 m apart, Newton
tolerance 0.1 mm) it times, interleaved within each round so that machine noise
hits all of them alike:

* boomplan AWNI-QP (the default: DAQP called natively, warm-started; its Newton
  loops in the compiled kernel, :mod:`boomplan.planning.kernel`, when it is built);
* the same with the kernel called once per sub-trajectory (``BOOMPLAN_KERNEL_RUNS=0``:
  the policy between targets in Python, as before the kernel's runs,
  :mod:`boomplan.planning.kernel_run`);
* the same on the pure-Python path (``DAQPBackend(kernel=False)``), the reference;
* boomplan WNI in the closed form (the weighted least-norm step): the default (the
  kernel's closed-form step) and the Python path (``BOOMPLAN_KERNEL=qp``);
* pink (``pin-pink``): ``solve_ik`` with a position-only ``FrameTask`` on the tip
  and DAQP, iterated per target like a Newton loop (at most 10 iterations);
* the floors of ``../shared/bench/bare_loops.py``: the bare Pinocchio + DAQP loop
  and the bare Pinocchio + WLN loop (imported from there, not copied).

It prints the median per path of each, over ``--rounds`` rounds, and the ratios the
issue sets targets for: pink / AWNI-QP (≥ 3×), AWNI-QP / bare QP loop (≤ 2×),
WNI closed form / bare WLN loop (≤ 1.5×), and what the kernel gains (Python path /
kernel, for AWNI-QP and WNI closed form); then plan_many's throughput on 2
processes against serial plans (≥ 1.6×) on sweep batches of 16, 64 and 256 plans, beside
the machine's ceiling for the same work, and a profile of one AWNI-QP path.

Usage (from the repository root):

    python benchmarks/speed.py [--rounds 7] [--bare-loops PATH] [--no-profile] [--output F]
    python benchmarks/speed.py --throughput-only [--rounds 7]   # plan_many only

It writes ``benchmarks/results/speed.md`` (``--output``), with the date and the
machine's load average in its header; benchmarks/readme_figures.py quotes it.

Without the shared floors (``--bare-loops``, ``$BOOMPLAN_BARE_LOOPS``, or a
``shared/bench/bare_loops.py`` beside or above the checkout), it says so and exits.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import cProfile
import importlib.util
import io
import itertools
import os
import pickle
import pstats
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

import numpy as np
import pinocchio as pin
from common import load_now, run_settings_table, utc_now

import boomplan
from boomplan.io import atomic_write_text
from boomplan.paper.cases import CASES
from boomplan.planning.batch import chunk_sizes
from boomplan.planning.kernel import KERNEL_ENV, kernel_available
from boomplan.planning.kernel_run import RUNS_ENV
from boomplan.solvers.persistent import DAQPBackend

ROOT = Path(__file__).resolve().parents[1]
CASE_NUMBERS = (3, 4, 5, 6)

#: Grid sides of the plan_many batches (4·side² plans each) and the batch whose ratio
#: is held against issue 14's target: a 4 × 4 sweep of starts × the four moves, the
#: size of README's ``boomplan sweep`` example (5 × 3 × 2), not a handful of plans.
THROUGHPUT_GRID_SIDES = (2, 4, 8)
THROUGHPUT_HEADLINE_PLANS = 64

#: The results file's section of the throughput figures (readme_figures.py reads it).
THROUGHPUT_SECTION = "plan_many: throughput on 2 processes"

#: Newton iterations per target in the pink loop, as in the bare loops.
PINK_ITERATIONS = 10


def find_bare_loops(given: str | None) -> Path | None:
    """The shared floors' file: the flag, the environment, or a shared/ folder up the tree."""
    candidates = [given, os.environ.get("BOOMPLAN_BARE_LOOPS")]
    candidates += [str(p / "shared" / "bench" / "bare_loops.py") for p in ROOT.parents]
    for candidate in candidates:
        if candidate and Path(candidate).is_file():
            return Path(candidate)
    return None


def import_by_path(path: Path) -> ModuleType:
    spec = importlib.util.spec_from_file_location("bare_loops", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def pink_runner(urdf: Path):
    """A function move -> (final q, targets missed) running pink's solve_ik per target."""
    import pink
    from pink.tasks import FrameTask

    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    task = FrameTask("tip", position_cost=1.0, orientation_cost=0.0)

    def run(q0: np.ndarray, move, step: float = 0.1, tol: float = 1e-4):
        configuration = pink.Configuration(model, data, q0.copy())
        p0 = configuration.get_transform_frame_to_world("tip").translation.copy()
        n = round(float(np.linalg.norm(move)) / step)
        d = np.asarray(move, float) / np.linalg.norm(move)
        missed = 0
        for k in range(1, n + 1):
            target = p0 + step * k * d
            task.set_target(pin.SE3(np.eye(3), target))
            for _ in range(PINK_ITERATIONS):
                e = target - configuration.get_transform_frame_to_world("tip").translation
                if e @ e < tol * tol:
                    break
                velocity = pink.solve_ik(configuration, [task], 1.0, solver="daqp")
                configuration.integrate_inplace(velocity, 1.0)
            else:
                e = target - configuration.get_transform_frame_to_world("tip").translation
                missed += int(e @ e >= tol * tol)
        return configuration.q, missed

    return run


def timed(fn, *args, **kwargs) -> float:
    started = time.perf_counter()
    fn(*args, **kwargs)
    return time.perf_counter() - started


def python_path_plan(boom, q0, path) -> boomplan.PlanResult:
    """AWNI-QP with daqp-native on the pure-Python Newton loop (the kernel off)."""
    return boomplan.plan(boom, q0, path, "awni", step_solver=DAQPBackend(kernel=False))


def with_environment(name: str, value: str, fn, *args):
    """``fn(*args)`` with the environment variable ``name`` set to ``value``."""
    before = os.environ.get(name)
    os.environ[name] = value
    try:
        return fn(*args)
    finally:
        if before is None:
            del os.environ[name]
        else:
            os.environ[name] = before


def closed_form_python_plan(boom, q0, path) -> boomplan.PlanResult:
    """WNI in the closed form on the Python path (BOOMPLAN_KERNEL=qp: the QP kernel only)."""
    return with_environment(
        KERNEL_ENV, "qp", boomplan.plan, boom, q0, path, "wni", "closed-form", "wln"
    )


def per_target_plan(boom, q0, path) -> boomplan.PlanResult:
    """AWNI-QP with the kernel called per sub-trajectory, no runs (BOOMPLAN_KERNEL_RUNS=0)."""
    return with_environment(RUNS_ENV, "0", boomplan.plan, boom, q0, path, "awni")


def per_path_times(bare: ModuleType, rounds: int) -> dict[str, dict[int, float]]:
    """Median wall time per path, s, of every contender on every case, interleaved."""
    boom = boomplan.paper_boom()
    urdf = boomplan.bundled_urdf("pump_boom_6")
    model, data, fid, q_bare = bare._setup(str(urdf))
    pink_run = pink_runner(urdf)
    runs = {}
    for c in CASE_NUMBERS:
        case = CASES[c]
        q0, path, move = case.start(boom), case.path(boom), list(case.move)
        assert np.allclose(q0, q_bare), "bare_loops starts from the paper's pose"
        runs[c] = {
            "AWNI-QP": (boomplan.plan, boom, q0, path, "awni", "qp", "daqp-native"),
            "AWNI-QP, kernel per target": (per_target_plan, boom, q0, path),
            "AWNI-QP Python path": (python_path_plan, boom, q0, path),
            "WNI closed form": (boomplan.plan, boom, q0, path, "wni", "closed-form", "wln"),
            "WNI closed form Python path": (closed_form_python_plan, boom, q0, path),
            "pink": (pink_run, q0, move),
            "bare QP loop": (bare.bare_qp_loop, model, data, fid, q0, move),
            "bare WLN loop": (bare.bare_wln_loop, model, data, fid, q0, move),
        }
        for name, (fn, *args) in runs[c].items():  # warm up, and check each does the job
            outcome = fn(*args)
            if name == "pink" and outcome[1]:
                print(f"note: pink missed {outcome[1]} targets of case {c}")
            if name.startswith(("AWNI", "WNI")) and not outcome.ok:
                print(f"note: {name} case {c}: {outcome.status}")
    samples: dict[str, dict[int, list[float]]] = {}
    for _ in range(rounds):
        for c, contenders in runs.items():
            for name, (fn, *args) in contenders.items():
                samples.setdefault(name, {}).setdefault(c, []).append(timed(fn, *args))
    return {n: {c: statistics.median(t) for c, t in by.items()} for n, by in samples.items()}


#: The issue's targets: (numerator, denominator, target, "high" or "low" is better).
TARGETS = (
    ("pink", "AWNI-QP", 3.0, "high"),
    ("AWNI-QP", "bare QP loop", 2.0, "low"),
    ("WNI closed form", "bare WLN loop", 1.5, "low"),
    # Not issue targets: what the compiled kernel gains over the Python path, and what
    # its runs of sub-trajectories gain over calling it per target.
    ("AWNI-QP Python path", "AWNI-QP", 1.0, "high"),
    ("WNI closed form Python path", "WNI closed form", 1.0, "high"),
    ("AWNI-QP, kernel per target", "AWNI-QP", 1.0, "high"),
)


def ratios(medians: dict[str, dict[int, float]]) -> list[tuple[str, str, float, float, bool]]:
    """(a, b, ratio, target, met): the mean over the cases of the per-case ratio of medians."""
    out = []
    for a, b, target, better in TARGETS:
        value = float(np.mean([medians[a][c] / medians[b][c] for c in CASE_NUMBERS]))
        met = value >= target if better == "high" else value <= target
        out.append((a, b, value, target, met))
    return out


def medians_markdown(medians: dict[str, dict[int, float]]) -> str:
    """The medians per path (ms) and the ratios, as the markdown tables of speed.md."""
    head = " | ".join(f"case {c}" for c in CASE_NUMBERS)
    lines = [f"| contender | {head} | mean |", "| --- |" + " ---: |" * (len(CASE_NUMBERS) + 1)]
    for name, by_case in medians.items():
        values = [by_case[c] * 1e3 for c in CASE_NUMBERS]
        cells = " | ".join(f"{v:.2f}" for v in values)
        lines.append(f"| {name} | {cells} | {np.mean(values):.2f} |")
    lines += ["", "| ratio | value | target | |", "| --- | ---: | --- | --- |"]
    better = {(a, b): side for a, b, _, side in TARGETS}
    for a, b, value, target, met in ratios(medians):
        sign = "≥" if better[a, b] == "high" else "≤"
        verdict = "met" if met else "missed"
        lines.append(f"| {a} / {b} | {value:.2f}× | {sign} {target}× | {verdict} |")
    return "\n".join(lines)


def sweep_batch(boom: boomplan.BoomModel, side: int) -> tuple[list[np.ndarray], list]:
    """A sweep's plans: a side × side grid of starts (boom1 60–80°, boom2 130–150°
    about case 3's start, as README's ``boomplan sweep`` example) × the paper's four
    10 m moves (±X, ±Z): 4·side² plans."""
    base = CASES[3].start(boom)
    starts, paths = [], []
    for boom1, boom2 in itertools.product(
        np.radians(np.linspace(60.0, 80.0, side)), np.radians(np.linspace(130.0, 150.0, side))
    ):
        q0 = base.copy()
        q0[boom.joint_names.index("boom1")] = boom1
        q0[boom.joint_names.index("boom2")] = boom2
        tip = boom.tip_position(q0)
        for move in ((10.0, 0, 0), (-10.0, 0, 0), (0, 0, 10.0), (0, 0, -10.0)):
            starts.append(q0)
            paths.append(boomplan.line(tip, move))
    return starts, paths


def plan_batch_alone(side: int) -> float:
    """In a pool worker: plan the ``side`` sweep batch serially; its wall time, s."""
    boom = _worker_paper_boom()
    starts, paths = sweep_batch(boom, side)
    return timed(plan_serially, boom, starts, paths)


def _worker_paper_boom() -> boomplan.BoomModel:
    global _WORKER_BOOM
    if _WORKER_BOOM is None:
        _WORKER_BOOM = boomplan.paper_boom()
    return _WORKER_BOOM


_WORKER_BOOM: boomplan.BoomModel | None = None


def cpu_units(count: int, seconds: float, result_bytes: int) -> list[bytes]:
    """``count`` units of CPU work of ``seconds`` each (process CPU time, so that a unit
    preempted by another process still does its whole work), each returning
    ``result_bytes`` bytes: a plan's CPU time and pickled size, for the executor floor
    (:func:`throughput`), without a plan's memory traffic or the work of pickling and
    unpickling its objects (zero bytes copy in one go). A fixed CPU time, not a fixed
    amount of work: a core that runs slower while the other is busy does not lengthen
    it, as it lengthens a plan."""
    out = []
    for _ in range(count):
        started = time.process_time()
        while time.process_time() - started < seconds:
            pass
        out.append(bytes(result_bytes))
    return out


def plan_serially(boom: boomplan.BoomModel, starts: list, paths: list) -> list:
    """``plan`` of each start and path, one after the other."""
    return [boomplan.plan(boom, q, p) for q, p in zip(starts, paths, strict=True)]


def cpu_timed(fn: Callable[..., object], *args: object) -> float:
    """This process's CPU time of ``fn(*args)``, s (the measure :func:`cpu_units` spins
    on: wall time would count the moments another job held the core)."""
    started = time.process_time()
    fn(*args)
    return time.process_time() - started


def plan_bytes(boom: boomplan.BoomModel, q0: np.ndarray, path) -> int:
    """Bytes of one plan as it travels back from a worker (pickled, without the boom
    and the path, which the caller puts back)."""
    result = boomplan.plan(boom, q0, path)
    result.boom = result.path = None
    return len(pickle.dumps(result, protocol=pickle.HIGHEST_PROTOCOL))


def batch_runs(
    pool: cf.ProcessPoolExecutor,
    plain: cf.ProcessPoolExecutor,
    boom: boomplan.BoomModel,
    starts: list,
    paths: list,
    side: int,
    unit_seconds: float,
    unit_bytes: int,
) -> dict:
    """The timed runs of one batch, each returning its time, s: serial plans in this
    process (after an untimed serial quarter, so that they never follow a pooled batch:
    right after one the same plans ran ~8-25 % slower here, which would flatter the
    pool), plan_many on the warm pool (``boomplan.process_pool``), on a plain warm
    ``ProcessPoolExecutor`` and with no executor (the default: the caller plans beside
    a pool of one worker it starts and shuts down), and the two parts of the ceiling,
    inside the workers: one worker planning the batch alone, and both planning it at
    once (the slower of the two); and the executor floor: CPU-only units of
    ``unit_seconds`` returning ``unit_bytes`` each, one per plan, serially in this process
    and on the plain pool in plan_many's chunks."""
    n = len(paths)
    chunks = chunk_sizes(n, 2)

    def units_on(executor: cf.Executor) -> float:
        started = time.perf_counter()
        futures = [executor.submit(cpu_units, k, unit_seconds, unit_bytes) for k in chunks]
        [future.result() for future in futures]
        return time.perf_counter() - started

    def serial() -> float:
        plan_serially(boom, starts[::4], paths[::4])  # untimed: see above
        return timed(plan_serially, boom, starts, paths)

    return {
        "serial": serial,
        "warm": lambda: timed(
            boomplan.plan_many, boom, starts, paths, executor=pool, progress=False
        ),
        "plain": lambda: timed(
            boomplan.plan_many, boom, starts, paths, executor=plain, progress=False
        ),
        "cold": lambda: timed(boomplan.plan_many, boom, starts, paths, progress=False),
        "alone": lambda: pool.submit(plan_batch_alone, side).result(),
        "both": lambda: max(pool.map(plan_batch_alone, [side, side])),
        "units serial": lambda: timed(cpu_units, n, unit_seconds, unit_bytes),
        "units pooled": lambda: units_on(plain),
    }


def throughput(rounds: int, sides: tuple[int, ...] = THROUGHPUT_GRID_SIDES) -> str:
    """plan_many on 2 processes (a warm ``boomplan.process_pool(2)``, a plain warm
    ``ProcessPoolExecutor(2)``, and the default: the caller and one worker of its own
    pool) against serial plans, and the machine's ceiling for the same work.

    The ceiling: two pool workers each plan the whole batch on their own, at once (no
    task traffic, no results to send), against one worker planning it alone:
    2 × alone / both is the most two processes give over one on this machine, the
    contention of the two cores alone. On the development VM (2 vCPUs) it measured
    1.4–2.1× in different runs, not 2×: two busy processes each run slower than one
    alone (a pure-Python loop shows the same). plan_many's ratio is quoted beside it,
    with its share of it.

    The executor floor: what a ``ProcessPoolExecutor(2)`` itself costs at this batch's
    grain, with no planner in it: one unit of pure CPU work per plan, as long as a plan's
    mean CPU time in one serial batch (:func:`cpu_timed`) and returning as many bytes as
    a pickled plan, handed out in plan_many's chunks
    (:func:`boomplan.planning.batch.chunk_sizes`). It leaves out what the ceiling has
    (the plans' memory traffic, a core slowed while the other is busy: the units spin
    on CPU time) and the (un)pickling of the plans' objects: its ratio is an upper
    estimate (noise apart) of what a batch of these plans gains on CPython's process
    pool here.

    The kinds of run alternate within each round, and their order reverses between
    rounds, so that the machine's drift weighs on all alike; the medians are quoted."""
    boom = boomplan.paper_boom()
    rows = [
        "| batch | plans | serial, s | warm pool, s | throughput | plain pool, s | "
        "throughput | default: the caller + 1 worker (incl. start-up), s | throughput | "
        "ceiling: 2 × alone / "
        "both (in the workers) | warm pool / ceiling | executor floor: CPU-only units in the "
        "same chunks | warm pool / floor |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | "
        "---: |",
    ]
    found = []
    with boomplan.process_pool(2) as pool, cf.ProcessPoolExecutor(2) as plain:
        for side in sides:
            starts, paths = sweep_batch(boom, side)
            if not all(boomplan.plan(boom, q, p).ok for q, p in zip(starts, paths, strict=True)):
                raise SystemExit(f"speed.py: the {side}×{side} sweep batch has a failed plan")
            unit_seconds = cpu_timed(plan_serially, boom, starts, paths) / len(paths)
            unit_bytes = plan_bytes(boom, starts[0], paths[0])
            runs = batch_runs(pool, plain, boom, starts, paths, side, unit_seconds, unit_bytes)
            runs["warm"]()  # the pools' workers build the boom
            runs["plain"]()
            runs["both"]()
            times: dict[str, list[float]] = {kind: [] for kind in runs}
            for r in range(max(1, rounds)):
                order = list(runs) if r % 2 == 0 else list(reversed(runs))
                for kind in order:
                    times[kind].append(runs[kind]())
            s, w, p, c, alone, both, units, pooled = (statistics.median(times[k]) for k in runs)
            ceiling, floor = 2 * alone / both, units / pooled
            rows.append(
                f"| {side}×{side} starts × 4 moves | {len(paths)} | {s:.3f} | {w:.3f} | "
                f"{s / w:.2f}× | {p:.3f} | {s / p:.2f}× | {c:.3f} | {s / c:.2f}× | "
                f"{ceiling:.2f}× | {(s / w) / ceiling:.0%} | {floor:.2f}× | "
                f"{(s / w) / floor:.0%} |"
            )
            paired = [a / b for a, b in zip(times["serial"], times["warm"], strict=True)]
            found.append((len(paths), s / w, ceiling, floor, paired))
    verdict = ""
    for n, ratio, ceiling, floor, paired in found:
        if n == THROUGHPUT_HEADLINE_PLANS:
            verdict = (
                f"\n\nplan_many on 2 processes, {n} plans (a 4×4 sweep): {ratio:.2f}× serial "
                f"throughput (target ≥ 1.6×: {'met' if ratio >= 1.6 else 'MISSED'}); "
                f"two independent processes on this machine reach {ceiling:.2f}× on the "
                f"same work, and CPython's process pool {floor:.2f}× on CPU-only units of "
                "the plans' length, size and chunks. Round by round (the serial and the "
                "warm-pool batch run one right after the other in every round) the ratio "
                f"was {statistics.median(paired):.2f}× at the median, "
                f"{min(paired):.2f}–{max(paired):.2f}× over the {len(paired)} rounds"
            )
    return (
        f"## {THROUGHPUT_SECTION}\n\nMedians of {max(1, rounds)} rounds, s per batch.\n\n"
        + "\n".join(rows)
        + verdict
    )


def profile_one_path() -> str:
    """cProfile of one AWNI-QP path (case 3): where the time goes (markdown)."""
    boom = boomplan.paper_boom()
    q0, path = CASES[3].start(boom), CASES[3].path(boom)
    boomplan.plan(boom, q0, path)
    profiler = cProfile.Profile()
    profiler.enable()
    result = boomplan.plan(boom, q0, path)
    profiler.disable()
    iterations = int(result.iterations.sum())
    stats = pstats.Stats(profiler, stream=(text := io.StringIO()))
    total = stats.total_tt  # type: ignore[attr-defined]
    stats.sort_stats("tottime").print_stats(18)
    summary = (
        f"One AWNI-QP path (case 3; times under cProfile): {total * 1e3:.1f} ms, "
        f"{path.n_steps} sub-trajectories, {iterations} Newton iterations (with the final "
        f"check: {iterations + path.n_steps} kinematics calls) -> "
        f"{total / path.n_steps * 1e6:.0f} µs per sub-trajectory, "
        f"{total / iterations * 1e6:.0f} µs per Newton iteration."
    )
    lines = text.getvalue().splitlines()
    first = next((i for i, line in enumerate(lines) if "ncalls" in line), 0)
    listing = [line.replace(str(ROOT) + "/", "") for line in lines[first : first + 19]]
    return summary + "\n\n```\n" + "\n".join(listing).strip("\n") + "\n```"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7, help="rounds; medians are quoted")
    parser.add_argument("--bare-loops", help="path of shared/bench/bare_loops.py")
    parser.add_argument("--no-profile", action="store_true")
    parser.add_argument("--no-throughput", action="store_true")
    parser.add_argument(
        "--throughput-only",
        action="store_true",
        help="time only plan_many against serial plans (no per-path table, no profile)",
    )
    parser.add_argument(
        "--output",
        default=None,
        help="results file to write ('' to write none; default benchmarks/results/speed.md, "
        "none with --throughput-only)",
    )
    args = parser.parse_args()
    if args.output is None:
        default = ROOT / "benchmarks" / "results" / "speed.md"
        args.output = "" if args.throughput_only else str(default)
    found = find_bare_loops(args.bare_loops)
    if found is None:
        print(
            "speed.py: the floors shared/bench/bare_loops.py are not here (give --bare-loops "
            "or $BOOMPLAN_BARE_LOOPS); nothing measured."
        )
        return 0
    bare = import_by_path(found)
    started, load_before = utc_now(), load_now()
    header = (
        f"floors from {found}; boomplan {boomplan.__version__}, pin {pin.__version__}, "
        f"{args.rounds} rounds; compiled kernel "
        + ("on" if kernel_available() else "NOT built or off: AWNI-QP is the Python path")
    )
    print(header)
    parts = []
    if not args.throughput_only:
        medians = per_path_times(bare, args.rounds)
        parts.append(medians_markdown(medians))
        print(parts[-1])
    if not args.no_throughput:
        parts.append(throughput(args.rounds))
        print(parts[-1])
    if not args.no_profile and not args.throughput_only:
        parts.append("## Profile\n\n" + profile_one_path())
        print(parts[-1])
    rounds = f" --rounds {args.rounds}" if args.rounds != 7 else ""
    floors = ".../shared/bench/bare_loops.py"
    settings = run_settings_table(
        started,
        load_before,
        [
            ("rounds", f"{args.rounds} (medians per path; contenders interleaved in each round)"),
            ("versions", f"boomplan {boomplan.__version__}, pin {pin.__version__}"),
            ("compiled Newton kernel", "on" if kernel_available() else "not built, or off"),
            ("command", f"`python benchmarks/speed.py{rounds} --bare-loops {floors}`"),
        ],
    )
    text = (
        "# Speed against pink and the shared floors (benchmarks/speed.py)\n\n"
        "Written by benchmarks/speed.py; do not edit. Wall times on a shared machine: "
        "the load average says how shared.\n\n"
        + settings
        + "\n\n## Medians per 10 m path, ms, and ratios\n\n"
        + "\n\n".join(parts)
        + "\n"
    )
    if args.output:
        atomic_write_text(Path(args.output), text)
        print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""``boomplan sweep``: a grid of start poses × moves (× booms), planned with plan_many.

Every combination is one plan (:func:`boomplan.plan_many`, on a process pool or a Dask
cluster); the results go to a table with one row per plan (CSV, and Parquet when
pyarrow is installed): the start pose and its tip, the move, status, E1 (eq. 16), E2
(eq. 17), actuator work and the motion's duration at the tip speed, and a heat map of
completion and energy over the start tips (the plots extra, matplotlib).

Angles are in degrees on the command line and in the table (``*_deg``), moves and
positions in metres. Files are written atomically (a temporary file in the same
folder, then renamed), so an interrupted sweep never leaves half a table.
"""

from __future__ import annotations

import argparse
import csv
import functools
import io
import itertools
import math
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from boomplan.cli.common import EXIT_OK, float_list
from boomplan.errors import InvalidInputError

__all__ = ["register"]

#: The paper's four 10 m moves (cases 3–6), world frame, m.
DEFAULT_MOVES = ("10,0,0", "-10,0,0", "0,0,10", "0,0,-10")

#: Exit code of a sweep interrupted with Ctrl-C (the table holds the finished plans).
EXIT_INTERRUPTED = 130


def register(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser(
        "sweep",
        help="plan a grid of start poses x moves (x booms) and tabulate the results",
        description="Plan every start pose of a grid with every move (and boom), in parallel, "
        "and write a table (CSV, Parquet if pyarrow is installed) and a heat map.",
    )
    p.add_argument(
        "--urdf",
        type=Path,
        action="append",
        default=[],
        help="boom URDF (repeatable: one sweep per boom; default the bundled pump_boom_6)",
    )
    p.add_argument("--tip", default="tip", help="tip frame name (default: tip)")
    p.add_argument("--slew", default="slew", help="slew joint name, or 'none' (default: slew)")
    p.add_argument(
        "--start-deg",
        action="append",
        default=[],
        help="base start pose, degrees in joint order (one per --urdf; default: the paper's "
        "0,75,140,150,150,130,90 on the bundled boom, mid-range elsewhere)",
    )
    p.add_argument(
        "--grid-deg",
        action="append",
        default=[],
        metavar="JOINT=FROM:TO:COUNT",
        help="vary JOINT over COUNT evenly spaced angles from FROM to TO degrees "
        "(repeatable: the grid is their product)",
    )
    p.add_argument(
        "--move",
        action="append",
        default=[],
        metavar="DX,DY,DZ",
        help="straight tip move in metres, world frame (repeatable; default the paper's "
        "four 10 m moves +-X, +-Z)",
    )
    p.add_argument("--method", default="awni", help="planner method (default awni)")
    p.add_argument("--formulation", help="qp or closed-form (default qp)")
    p.add_argument("--solver", help="step-solver backend (default daqp-native / wln)")
    p.add_argument("--step-mm", type=float, default=100.0, help="sub-trajectory length, mm")
    p.add_argument("--tolerance-mm", type=float, default=0.1, help="Newton tolerance, mm")
    p.add_argument("--tip-speed", type=float, default=1.0, help="tip speed for E1/E2, m/s")
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=int,
        help="worker processes (default: this process and one worker per other core)",
    )
    where.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler address")
    p.add_argument("--out", type=Path, default=Path("sweep"), help="output folder")
    p.add_argument("--no-figure", action="store_true", help="do not draw the heat map")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(run=_run_sweep)


def _run_sweep(args: argparse.Namespace) -> int:
    from boomplan.planning.batch import plan_many

    if args.workers is not None and args.workers < 1:
        raise InvalidInputError(f"--workers must be at least 1, got {args.workers}")
    booms, starts, paths, rows = _grid(args)
    options: dict[str, Any] = {
        "method": args.method,
        "formulation": args.formulation,
        "solver": args.solver,
        "tolerance": args.tolerance_mm / 1000.0,
    }
    executor, close = _executor(args)
    try:
        # The figures are worked out where each plan is planned, in parallel (E1, E2
        # and the actuator work cost about half as much as the plan itself).
        results = plan_many(
            booms,
            starts,
            paths,
            executor=executor,
            progress=not args.quiet,
            then=functools.partial(_figures, tip_speed=args.tip_speed),
            **options,
        )
    finally:
        close()
    figures = results.then or []
    rows = [
        _row(rows[k], result, figures_k)
        for k, result, figures_k in zip(results.indices, results, figures, strict=True)
    ]
    written = _write_outputs(args.out, rows, figure=not args.no_figure)
    completed = sum(row["status"] == "completed" for row in rows)
    state = " (interrupted: the table holds the finished plans)" if results.interrupted else ""
    print(f"{len(rows)} of {len(paths)} plans, {completed} completed{state}")
    for path in written:
        print(f"wrote {path}")
    return EXIT_INTERRUPTED if results.interrupted else EXIT_OK


def _executor(args: argparse.Namespace) -> tuple[Any, Callable[[], None]]:
    """The executor the flags ask for and how to release it (None: plan_many's own pool)."""
    if args.scheduler is not None:
        try:
            from distributed import Client
        except ImportError:
            raise InvalidInputError(
                "--scheduler needs Dask's distributed: pip install 'dask[distributed]'"
            ) from None
        try:
            client = Client(args.scheduler, timeout=30)
        except (OSError, TimeoutError, ValueError) as error:
            raise InvalidInputError(
                f"cannot reach the Dask scheduler {args.scheduler}: {error}"
            ) from None
        return client.get_executor(), client.close
    if args.workers is not None:
        import concurrent.futures as cf

        from boomplan.planning.batch import process_pool

        if args.workers == 1:
            pool: Any = cf.ThreadPoolExecutor(1)  # in this process, one plan at a time
        else:  # its workers leave Ctrl-C to this process (no traceback from each)
            pool = process_pool(args.workers)
        return pool, pool.shutdown
    return None, lambda: None


# ---------------------------------------------------------------------------- the grid
def _grid(args: argparse.Namespace):
    """Booms, starts, paths and the identifying columns of every plan, in table order."""
    from boomplan.paths import line

    booms = _booms(args)
    if len(args.start_deg) not in (0, len(booms)):
        raise InvalidInputError(
            f"give one --start-deg per --urdf ({len(booms)}), got {len(args.start_deg)}"
        )
    moves = [np.array(float_list(m, "--move", 3)) for m in (args.move or DEFAULT_MOVES)]
    axes = [_grid_axis(text) for text in args.grid_deg]
    step = args.step_mm / 1000.0
    plans: tuple[list, list, list, list] = ([], [], [], [])
    for b, boom in enumerate(booms):
        base = _base_start(boom, args.start_deg[b] if args.start_deg else None)
        for s, values in enumerate(itertools.product(*[a[1] for a in axes])):
            q0 = base.copy()
            for (joint, _), value in zip(axes, values, strict=True):
                q0[boom.index(joint)] = math.radians(value)
            q0 = boom.check_configuration(q0, f"start {s} of the grid")
            tip = boom.tip_position(q0)
            for move in moves:
                row = {"boom": boom.name, "start": s}
                row.update(_named(boom.joint_names, np.degrees(q0), "_start_deg"))
                row.update(_named(("tip_x", "tip_y", "tip_z"), tip, "_m"))
                row.update(_named(("move_x", "move_y", "move_z"), move, "_m"))
                for store, item in zip(
                    plans, (boom, q0, line(tip, move, step=step), row), strict=True
                ):
                    store.append(item)
    return plans


def _named(names, values, suffix: str) -> dict[str, float]:
    return {f"{n}{suffix}": float(v) for n, v in zip(names, values, strict=True)}


def _booms(args: argparse.Namespace) -> list:
    from boomplan.model.boom import bundled_urdf, load_boom

    slew = None if str(args.slew).lower() == "none" else args.slew
    files = args.urdf or [bundled_urdf("pump_boom_6")]
    return [load_boom(f, tip=args.tip, slew=slew) for f in files]


def _base_start(boom, text: str | None) -> np.ndarray:
    if text is not None:
        return boom.q_from_degrees_vector(float_list(text, "--start-deg"))
    if boom.name == "pump_boom_6" and boom.nq == 7:
        from boomplan.paper.cases import paper_case

        return paper_case(3).start(boom)
    return (boom.lower + boom.upper) / 2.0


def _grid_axis(text: str) -> tuple[str, np.ndarray]:
    joint, sep, span = text.partition("=")
    parts = span.split(":")
    if not sep or not joint or len(parts) != 3:
        raise InvalidInputError(f"--grid-deg: expected JOINT=FROM:TO:COUNT, got {text!r}")
    low, high = float_list(f"{parts[0]},{parts[1]}", f"--grid-deg {joint}", 2)
    try:
        count = int(parts[2])
    except ValueError:
        count = 0
    if count < 1:
        raise InvalidInputError(f"--grid-deg {joint}: COUNT must be a positive integer")
    return joint.strip(), np.linspace(low, high, count)


# --------------------------------------------------------------------------- the table
def _figures(result, tip_speed: float) -> dict[str, float]:
    """A plan's figures of merit (:func:`boomplan.evaluate`), NaN where nothing was
    planned; plan_many runs it where the plan was planned (``then``)."""
    from boomplan.metrics import evaluate

    if result.completed_steps == 0:
        return dict.fromkeys(
            ("E1_J_per_m", "E2_rad_per_s3", "actuator_work_J_per_m", "duration_s"), math.nan
        )
    evaluation = evaluate(result, tip_speed=tip_speed)
    return {
        "E1_J_per_m": evaluation.E1,
        "E2_rad_per_s3": evaluation.E2,
        "actuator_work_J_per_m": evaluation.actuator_work,
        "duration_s": evaluation.duration,
    }


def _row(row: dict[str, Any], result, figures: dict[str, float]) -> dict[str, Any]:
    """The identifying columns of a plan, then its outcome and figures of merit."""
    return {
        **row,
        "status": str(result.status),
        "completed_steps": result.completed_steps,
        "n_targets": result.n_targets,
        "completion": result.completed_steps / result.n_targets,
        **figures,
        "newton_iterations": int(result.iterations.sum()),
        "planning_time_s": result.planning_time,
        "message": result.message,
    }


def _write_outputs(out: Path, rows: list[dict[str, Any]], figure: bool) -> list[Path]:
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise InvalidInputError(f"cannot create the folder {out}: {error.strerror}") from None
    columns = list(dict.fromkeys(key for row in rows for key in row))
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    written = [_atomic_write(out / "sweep.csv", lambda f: f.write(text.getvalue().encode()))]
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        pass
    else:
        table = pa.Table.from_pylist(rows)
        written.append(_atomic_write(out / "sweep.parquet", lambda f: pq.write_table(table, f)))
    if figure and rows:
        try:
            heat_map = _heat_map(rows)
        except ImportError:
            print("no heat map: matplotlib is missing (pip install 'boomplan[plots]')")
        else:
            draw = lambda f: heat_map.savefig(f, format="png", dpi=120)  # noqa: E731
            written.append(_atomic_write(out / "sweep.png", draw))
    return written


def _atomic_write(path: Path, write: Callable[[Any], Any]) -> Path:
    """Write ``path`` through ``write(binary file)``: a temporary file beside it, then rename."""
    try:
        handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
        try:
            with os.fdopen(handle, "wb") as stream:
                write(stream)
            # mkstemp makes the file private; give it an ordinary file's mode.
            os.chmod(temporary, path.stat().st_mode & 0o777 if path.exists() else 0o644)
            os.replace(temporary, path)
        except BaseException:
            os.unlink(temporary)
            raise
    except OSError as error:
        raise InvalidInputError(f"cannot write {path}: {error.strerror}") from None
    return path


# ------------------------------------------------------------------------- the figure
def _heat_map(rows: list[dict[str, Any]]):
    """Completion and E1 over the start tips (x, z), one row of panels per boom.

    Each start is one cell: its colour is the share of the moves completed from
    there, and the mean E1 (eq. 16) of its completed moves.
    """
    from matplotlib.figure import Figure  # object API: no pyplot, no backend switch

    booms = list(dict.fromkeys(row["boom"] for row in rows))
    figure = Figure(figsize=(11, 4.2 * len(booms)), layout="constrained")
    axes = figure.subplots(len(booms), 2, squeeze=False)
    for (left, right), boom in zip(axes, booms, strict=True):
        starts: dict[int, list[dict[str, Any]]] = {}
        for row in rows:
            if row["boom"] == boom:
                starts.setdefault(row["start"], []).append(row)
        x = np.array([group[0]["tip_x_m"] for group in starts.values()])
        z = np.array([group[0]["tip_z_m"] for group in starts.values()])
        done = np.array([np.mean([r["status"] == "completed" for r in g]) for g in starts.values()])
        energy = np.array([_mean_completed(g) for g in starts.values()])
        for ax, values, label, cmap, span in (
            (left, done, "share of moves completed", "RdYlGn", (0.0, 1.0)),
            (right, energy, "mean E1 of completed moves, J/m", "viridis", (None, None)),
        ):
            shown = ax.scatter(
                x, z, c=values, cmap=cmap, vmin=span[0], vmax=span[1], s=120, marker="s"
            )
            if np.isnan(values).any():
                gaps = np.isnan(values)
                ax.scatter(x[gaps], z[gaps], marker="x", color="grey", label="none completed")
                ax.legend(loc="best", fontsize="small")
            figure.colorbar(shown, ax=ax, label=label)
            ax.set_xlabel("start tip x, m")
            ax.set_ylabel("start tip z, m")
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_title(f"{boom}: {label}")
    return figure


def _mean_completed(group: list[dict[str, Any]]) -> float:
    values = [r["E1_J_per_m"] for r in group if r["status"] == "completed"]
    return float(np.mean(values)) if values else math.nan

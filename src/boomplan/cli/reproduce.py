"""``boomplan reproduce``: the paper's experiments, with a report beside the published figures."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from boomplan.cli.common import console, float_list, int_list
from boomplan.errors import InvalidInputError
from boomplan.paper.experiments import SWEEP_THRESHOLDS_DEG, reproduce

__all__ = ["register"]


def register(commands: argparse._SubParsersAction) -> None:
    """Register ``boomplan reproduce`` ."""
    p = commands.add_parser(
        "reproduce",
        help="reproduce the paper's cases 1-6 (Tables 2-3, Figs. 4-8) with a report",
        description="Run the paper's experiments on the bundled pump_boom_6 and write a "
        "report with the published figures beside ours.",
    )
    p.add_argument("--out", type=Path, help="directory for REPORT.md and the PNG figures")
    p.add_argument("--json", type=Path, help="write the figures as JSON")
    p.add_argument("--cases", default="3,4,5,6", help="table cases (default 3,4,5,6)")
    p.add_argument("--sweep-cases", default="1,2", help="threshold-sweep cases (default 1,2)")
    p.add_argument(
        "--thresholds-deg",
        default=",".join(f"{d:g}" for d in SWEEP_THRESHOLDS_DEG),
        help="sweep values of the threshold margin, deg (default 1..9)",
    )
    p.add_argument("--no-figures", action="store_true", help="write the report without PNGs")
    p.set_defaults(run=_run_reproduce)


def _run_reproduce(args: argparse.Namespace) -> int:
    if args.out is None and args.json is None:
        raise InvalidInputError("give --out DIR and/or --json FILE")
    started = time.perf_counter()
    reproduce(
        args.out,
        args.json,
        cases=int_list(args.cases, "--cases"),
        sweep_cases=int_list(args.sweep_cases, "--sweep-cases"),
        thresholds_deg=float_list(args.thresholds_deg, "--thresholds-deg"),
        figures=not args.no_figures,
        progress=console.say,  # a closed stdout (| head -1) never stops the writing
    )
    console.say(f"done in {time.perf_counter() - started:.1f} s")
    return 0

"""E1 / E2 / actuator work of the paper's cases 3–6 for the paper's methods and the baselines.

The baselines (WLN, SNS, MinKE; marked *) are not part of Liu et al. (2023).
Every method plans the same path (10 m in 0.1 m sub-trajectories) on the
bundled boom with the same Newton tolerance (0.1 mm) and is evaluated by
``boomplan.evaluate`` at a tip speed of 1 m/s:

    python benchmarks/baselines_table.py [--travel] [--json out.json]

E1 (eq. 16) and the actuator work Σ|τΔθ|/Z (RNEA, gravity included) are in J/m,
E2 (eq. 17) in rad/s³. ``--travel`` adds what explains the differences: each
joint's travel (deg), its share of the actuator work (J/m), E1 with the
composite inertia M_ii(q), and the kinetic energy ½ωᵀM(q)ω (full CRBA matrix,
at mid-step) integrated over the motion, per metre of path (J·s/m).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

import boomplan
from boomplan.metrics import motion_profile
from boomplan.paper.cases import CASES

#: (label, method, formulation, options); * marks the baselines.
ROWS: list[tuple[str, str, str | None, dict]] = [
    ("NI", "ni", "closed-form", {}),
    ("WNI", "wni", "closed-form", {}),
    ("AWNI", "awni", "closed-form", {}),
    ("WNI-QP", "wni", "qp", {}),
    ("AWNI-QP", "awni", "qp", {}),
    ("WLN*", "wln", "closed-form", {}),
    ("WLN-QP*", "wln", "qp", {}),
    ("WLN-T*", "wln", "closed-form", {"proximal_weights": True}),
    ("SNS*", "sns", "sns", {}),
    ("MinKE*", "minke", "closed-form", {}),
    ("MinKE-QP*", "minke", "qp", {}),
]

NUMBERS = (3, 4, 5, 6)


def _physics(result: boomplan.PlanResult) -> tuple[float, np.ndarray]:
    """(∫½ωᵀM(q)ω dt / Z in J·s/m, Σ_t|τ_i Δθ_i| / Z per joint in J/m), timed as evaluate()."""
    boom, q = result.boom, result.q
    lengths = result.path.step_lengths[: result.completed_steps]
    dt, omega, alpha, _ = motion_profile(q, lengths)
    middle = 0.5 * (q[:-1] + q[1:])
    kinetic = sum(
        0.5 * w @ boom.mass_matrix(m) @ w * t for w, m, t in zip(omega, middle, dt, strict=True)
    )
    work = sum(
        np.abs(boom.joint_torques(m, w, a) * d)
        for m, w, a, d in zip(middle, omega, alpha, np.diff(q, axis=0), strict=True)
    )
    return float(kinetic / lengths.sum()), work / lengths.sum()


def run() -> list[dict]:
    """Plan and evaluate every row on every case; one record per (row, case)."""
    boom = boomplan.paper_boom()
    records = []
    for label, method, formulation, options in ROWS:
        for number in NUMBERS:
            case = CASES[number]
            started = time.perf_counter()
            result = boomplan.plan(
                boom, case.start(boom), case.path(boom), method, formulation, **options
            )
            elapsed = time.perf_counter() - started
            report = boomplan.evaluate(result)
            kinetic, work_by_joint = _physics(result)
            records.append(
                {
                    "label": label,
                    "method": result.method,
                    "formulation": result.formulation,
                    "options": options,
                    "case": number,
                    "status": str(result.status),
                    "completed_steps": result.completed_steps,
                    "E1": report.E1,
                    "E2": report.E2,
                    "actuator_work": report.actuator_work,
                    "E1_composite": report.E1_composite,
                    "travel_deg": report.variation_deg.tolist(),
                    "work_by_joint": work_by_joint.tolist(),
                    "kinetic_energy_integral": kinetic,
                    "saturations": len(result.events_of(boomplan.EventKind.SATURATION)),
                    "task_scalings": len(result.events_of(boomplan.EventKind.TASK_SCALING)),
                    "planning_time_s": elapsed,
                }
            )
    return records


def _table(records: list[dict], key: str, title: str, fmt: str) -> str:
    lines = [title, f"{'method':<11}" + "".join(f"{'case ' + str(n):>12}" for n in NUMBERS)]
    for label, *_ in ROWS:
        cells = []
        for n in NUMBERS:
            rec = next(r for r in records if r["label"] == label and r["case"] == n)
            mark = "" if rec["status"] == "completed" else "!"
            cells.append(f"{format(rec[key], fmt) + mark:>12}")
        lines.append(f"{label:<11}" + "".join(cells))
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--travel", action="store_true", help="add joint travel and E1(M_ii)")
    parser.add_argument("--json", type=Path, help="write every record as JSON")
    args = parser.parse_args()
    records = run()
    print("* baseline, not part of Liu et al. (2023); ! plan did not complete")
    print(_table(records, "E1", "\nE1, J/m (eq. 16)", ".2f"))
    print(_table(records, "E2", "\nE2, rad/s^3 (eq. 17)", ".4f"))
    print(_table(records, "actuator_work", "\nactuator work, J/m (RNEA, gravity)", ".0f"))
    times = np.array([r["planning_time_s"] for r in records]) * 1000
    print(f"\nplanning time per plan: median {np.median(times):.0f} ms, max {times.max():.0f} ms")
    if args.travel:
        print(_table(records, "E1_composite", "\nE1 with M_ii(q), J/m", ".1f"))
        print(_table(records, "kinetic_energy_integral", "\n∫½ωᵀMω dt / Z, J·s/m", ".0f"))
        names = ", ".join(boomplan.paper_boom().joint_names)
        print(f"\njoint travel, deg | actuator work, J/m ({names}) | saturation/scaling events")
        for rec in records:
            travel = " ".join(f"{t:5.2f}" for t in rec["travel_deg"])
            work = " ".join(f"{w:5.0f}" for w in rec["work_by_joint"])
            print(
                f"{rec['label']:<10} case {rec['case']}: {travel} | {work} | "
                f"{rec['saturations']}/{rec['task_scalings']}"
            )
    if args.json is not None:
        args.json.write_text(json.dumps(records, indent=2) + "\n")


if __name__ == "__main__":
    main()

"""Reproduce the experiments of Liu et al. (2023), §5: cases 1–6, Tables 2–3, Figs. 4–8.

* Cases 3–6 (§5.3, Tables 2 and 3): every method of :data:`TABLE_METHODS` on
  the same path (10 m in 0.1 m sub-trajectories), the same timing and the same
  metric code (:func:`boomplan.evaluate`).
* Cases 1 and 2 (§5.2, Figs. 4 and 5): AWNI with Δθ_threshold = 1°…9°, the
  adaptive weight of eq. (18) on the target joint only (boom6 in case 1, boom3
  in case 2) and the other weights constant at T_i. The rest of AWNI (four
  working joints, one direction per joint, switching past a threshold) stays
  on: §5.2 studies the threshold "in the AWNI algorithm" and explains its
  effect by the proximal joint that "will start earlier", i.e. by switching.

Nothing here is tuned: every plan uses the package defaults (T, S, ramp,
threshold, step, ξ, tip speed), the same for every method.

Adding a method to the tables is one line in :data:`TABLE_METHODS`:
``MethodSpec(key, method, formulation, options)``, where ``options`` are any
keyword arguments of :func:`boomplan.plan`.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from boomplan.errors import InvalidInputError
from boomplan.io import atomic_write_text, check_distinct, check_output_path
from boomplan.methods.paper import METHODS, MethodSettings
from boomplan.metrics import DEFAULT_TIP_SPEED, MOTION_EPSILON, Evaluation, evaluate
from boomplan.model.boom import BoomModel, paper_boom
from boomplan.paper.breakdown import Breakdown, breakdown
from boomplan.paper.cases import CASES, PaperCase
from boomplan.paper.claims import check_claims
from boomplan.paper.published import PAPER_START_TIP_MM
from boomplan.paths import DEFAULT_STEP
from boomplan.planning.newton import DEFAULT_TOLERANCE
from boomplan.planning.planner import plan
from boomplan.postures import joint_points
from boomplan.result import EventKind, PlanResult
from boomplan.switches import replacements

__all__ = [
    "SWEEP_METHOD",
    "SWEEP_TARGETS",
    "SWEEP_THRESHOLDS_DEG",
    "TABLE_CASES",
    "TABLE_METHODS",
    "CaseRun",
    "MethodSpec",
    "Reproduction",
    "SweepPoint",
    "joint_points",
    "replacements",
    "reproduce",
    "run_reproduction",
    "write_outputs",
]


@dataclass(frozen=True)
class MethodSpec:
    """One column of the reproduction's tables.

    Attributes:
        key: The name in tables and JSON ("NI", "AWNI-QP", …).
        method: A method of :func:`boomplan.plan` ("ni", "wni", "awni", or settings).
        formulation: "closed-form" or "qp".
        options: More keyword arguments of :func:`boomplan.plan` (solver,
            step_solver, method options such as ``threshold``).
        planner: A planner with the signature of :func:`boomplan.plan`, for a
            method that is not one of ``plan``'s (None: ``plan``).
    """

    key: str
    method: str | MethodSettings
    formulation: str
    options: Mapping[str, Any] = field(default_factory=dict)
    planner: Callable[..., PlanResult] | None = None

    def run(self, boom: BoomModel, case: PaperCase, **extra: Any) -> PlanResult:
        """Plan ``case`` on ``boom`` with this method."""
        return (self.planner or plan)(
            boom,
            case.start(boom),
            case.path(boom),
            method=self.method,
            formulation=self.formulation,
            **{**self.options, **extra},
        )


#: The methods of Tables 2 and 3: the paper's three in its closed form, WNI and
#: AWNI as QPs (the default backend, DAQP called natively, as every plan here takes
#: the package defaults), and the baselines WLN, SNS and MinKE (not in the paper;
#: marked as such in the report). One line per method.
TABLE_METHODS: tuple[MethodSpec, ...] = (
    MethodSpec("NI", "ni", "closed-form"),
    MethodSpec("WNI", "wni", "closed-form"),
    MethodSpec("AWNI", "awni", "closed-form"),
    MethodSpec("WNI-QP", "wni", "qp"),
    MethodSpec("AWNI-QP", "awni", "qp"),
    # Algorithm 2 read literally: a joint is switched off as soon as it passes its threshold.
    MethodSpec("AWNI-switch", "awni", "closed-form", {"threshold_rule": "switch"}),
    # Baselines, not part of the paper (boomplan.methods.baselines):
    MethodSpec("WLN", "wln", "closed-form"),
    MethodSpec("SNS", "sns", "sns"),
    MethodSpec("MinKE", "minke", "closed-form"),
    # Beyond the paper, not a baseline: AWNI with ramped switches (boomplan.methods.smooth).
    MethodSpec("AWNI-smooth", "awni-smooth", "qp"),
)

#: The cases of Tables 2 and 3.
TABLE_CASES: tuple[int, ...] = (3, 4, 5, 6)

#: §5.2: the joint whose weight follows eq. (18) in each threshold-sweep case.
SWEEP_TARGETS: dict[int, str] = {1: "boom6", 2: "boom3"}

#: §5.2: Δθ_threshold = 1°, 2°, …, 9°.
SWEEP_THRESHOLDS_DEG: tuple[float, ...] = tuple(float(d) for d in range(1, 10))

#: The planner of the sweep (the paper's closed form).
SWEEP_METHOD = MethodSpec("AWNI", "awni", "closed-form")

#: Planners with no working-set rules, run on the sweep path to show how far
#: the boom can follow it at all (its reach within the joint limits).
REACH_METHODS: tuple[MethodSpec, ...] = TABLE_METHODS[:2]


@dataclass
class CaseRun:
    """One plan of one case with one method, and its figures."""

    case: int
    key: str
    result: PlanResult
    evaluation: Evaluation
    parts: Breakdown
    tip_speed: float = DEFAULT_TIP_SPEED

    @classmethod
    def of(cls, case: int, key: str, result: PlanResult, tip_speed: float) -> CaseRun:
        return cls(
            case,
            key,
            result,
            evaluate(result, tip_speed),
            breakdown(result, tip_speed),
            tip_speed,
        )

    def _start_speed_deg_s(self) -> float:
        """Fastest joint speed of the first sub-trajectory (the jump from rest), deg/s."""
        r = self.result
        if r.completed_steps == 0:
            return 0.0
        dt = r.path.step_lengths[0] / self.tip_speed
        return float(np.degrees(np.abs(r.q[1] - r.q[0]).max() / dt))

    def as_dict(self) -> dict[str, Any]:
        """The JSON figures of this plan (SI; ``_deg``/``_mm`` where named)."""
        r, ev = self.result, self.evaluation
        boom = r.boom
        idx = list(boom.boom_indices)
        peak_deg_s = np.degrees(ev.peak_speed)
        out: dict[str, Any] = {
            "E1": ev.E1,
            "E2": ev.E2,
            "variation_deg": ev.variation_deg[idx].tolist(),
            "status": str(r.status),
            "switches": ev.switches,
            "actuator_work": ev.actuator_work,
            "E1_composite": ev.E1_composite,
            "peak_joint_speed_deg_s": float(peak_deg_s.max(initial=0.0)),
            "peak_speed_deg_s": peak_deg_s[idx].tolist(),
            "start_speed_deg_s": self._start_speed_deg_s(),
            "message": r.message,
            "method": r.method,
            "baseline": bool(r.settings.get("baseline", False)),
            "beyond_paper": bool(r.settings.get("beyond_paper", False)),
            "formulation": r.formulation,
            "solver": r.solver,
            "completed_steps": r.completed_steps,
            "n_targets": r.n_targets,
            "distance_m": r.distance,
            "max_residual_mm": 1000.0 * float(r.residuals.max(initial=0.0)),
            "max_moving_boom_joints": ev.max_moving_boom_joints,
            "joints_used": list(ev.joints_used),
            "reversals": int(ev.reversals.sum()),
            "replacements": replacements(r, self.tip_speed),
            "planning_time_s": r.planning_time,
            "breakdown": self.parts.as_dict(),
        }
        if r.steps:
            # Working boom joints that did not move: held by their direction or a bound.
            dq = np.abs(np.diff(r.q, axis=0))[:, idx]
            working = np.array(
                [[boom.joint_names[i] in s.working for i in idx] for s in r.steps], dtype=bool
            )
            moving = dq > MOTION_EPSILON
            out["steps_with_held_joint"] = int(np.any(working & ~moving, axis=1).sum())
            out["fewest_moving_boom_joints"] = int(moving.sum(axis=1).min())
            # The weights W_i the step problems used (eq. (18) for AWNI).
            out["weights_first_step"] = r.steps[0].weights[idx].tolist()
            out["weights_last_step"] = r.steps[-1].weights[idx].tolist()
            out["working_first_step"] = [
                n for n in r.steps[0].working if n in boom.boom_joint_names
            ]
        if boom.slew_index is not None:
            out["slew_variation_deg"] = float(ev.variation_deg[boom.slew_index])
        return out


@dataclass
class SweepPoint:
    """One Δθ_threshold of a sweep case: the plan, and its figures over a common prefix."""

    threshold_deg: float
    run: CaseRun
    common: Evaluation | None = None
    common_steps: int = 0

    def as_dict(self) -> dict[str, Any]:
        ev, r = self.run.evaluation, self.run.result
        switch_offs = [e.step for e in r.events if e.kind is EventKind.SWITCH_OFF and e.step > 0]
        return {
            "threshold_deg": self.threshold_deg,
            "E1": ev.E1,
            "E2": ev.E2,
            "status": str(r.status),
            "message": r.message,
            "completed_steps": r.completed_steps,
            "distance_m": r.distance,
            "switches": ev.switches,
            "first_switch_off_step": switch_offs[0] if switch_offs else None,
            "replacements": replacements(r, self.run.tip_speed),
            "peak_joint_speed_deg_s": float(np.degrees(ev.peak_speed).max(initial=0.0)),
            "E1_common": None if self.common is None else self.common.E1,
            "E2_common": None if self.common is None else self.common.E2,
            "peak_joint_speed_common_deg_s": None
            if self.common is None
            else float(np.degrees(self.common.peak_speed).max(initial=0.0)),
            "common_steps": self.common_steps,
        }


@dataclass
class Reproduction:
    """Everything a reproduction ran: plans, figures, settings."""

    boom: BoomModel
    table: dict[int, dict[str, CaseRun]]
    sweep: dict[int, list[SweepPoint]]
    reach: dict[int, dict[str, CaseRun]]
    tip_speed: float
    runtime_s: float = 0.0

    def settings(self) -> dict[str, Any]:
        awni = METHODS["AWNI"]
        return {
            "boom": self.boom.name,
            "step_m": DEFAULT_STEP,
            "tolerance_mm": 1000.0 * DEFAULT_TOLERANCE,
            "tip_speed_m_s": self.tip_speed,
            "step_time_s": DEFAULT_STEP / self.tip_speed,
            "motion_starts_from_rest": True,
            "threshold_deg": float(np.degrees(awni.threshold)),
            "ramp_steps": awni.ramp_steps,
            "max_working": awni.max_working,
            "weights": "T = W = [6, 5, 4, 3, 2, 1] (boom1…boom6); slew weight = boom1's",
            "state_weights": "S_i = T_i during the first ramp_steps after switch-on, else 0",
        }

    def _boom_facts(self) -> dict[str, Any]:
        """The reconstructed Table 1, read back from the model, and the paper's tip check.

        Lengths are the distances between successive joint origins (and the
        tip) at the start pose of cases 3–6; J_i is E1's inertia (each link
        about its own joint), M_ii the composite inertia at that pose, kg·m².
        """
        boom = self.boom
        idx = list(boom.boom_indices)
        case = CASES[TABLE_CASES[0]]
        q0 = case.start(boom)
        points = joint_points(boom, q0)[[*idx, boom.nq]]
        model = boom.pinocchio_model
        tip = boom.tip_position(q0)
        reach_mm = 1000.0 * np.array([np.hypot(tip[0], tip[1]), tip[2]])
        paper_mm = np.array(PAPER_START_TIP_MM[:2])
        return {
            "joints": list(boom.boom_joint_names),
            "length_m": np.linalg.norm(np.diff(points, axis=0), axis=1).tolist(),
            "mass_kg": [float(model.inertias[i + 1].mass) for i in idx],
            "lower_deg": np.degrees(boom.lower[idx]).tolist(),
            "upper_deg": np.degrees(boom.upper[idx]).tolist(),
            "J_i_kg_m2": boom.axis_inertias[idx].tolist(),
            "M_ii_start_kg_m2": np.diag(boom.mass_matrix(q0))[idx].tolist(),
            "start_deg": list(case.start_deg),
            "start_tip_mm": reach_mm.tolist(),
            "paper_start_tip_mm": paper_mm.tolist(),
            "start_tip_error_mm": float(np.linalg.norm(reach_mm - paper_mm)),
        }

    def as_dict(self) -> dict[str, Any]:
        """The JSON document of ``boomplan reproduce --json`` (claims included)."""
        from boomplan.paper.readings import readings_document
        from boomplan.paper.smooth_orderings import smooth_document
        from boomplan.paper.timed import timed_document

        data: dict[str, Any] = {
            "cases": {
                str(c): {key: run.as_dict() for key, run in runs.items()}
                for c, runs in self.table.items()
            },
            "threshold_sweep": {
                str(c): [p.as_dict() for p in points] for c, points in self.sweep.items()
            },
            "threshold_sweep_setup": {
                str(c): {
                    "target_joint": SWEEP_TARGETS[c],
                    "start_deg": list(CASES[c].start_deg),
                    "move_m": list(CASES[c].move),
                    "common_steps": points[0].common_steps if points else 0,
                    "reach": {
                        key: {
                            "status": str(run.result.status),
                            "distance_m": run.result.distance,
                            "message": run.result.message,
                            "end_deg": np.degrees(
                                run.result.q[-1, list(self.boom.boom_indices)]
                            ).tolist(),
                            "at_limit": [
                                self.boom.joint_names[i]
                                for i in self.boom.boom_indices
                                if min(
                                    run.result.q[-1, i] - self.boom.lower[i],
                                    self.boom.upper[i] - run.result.q[-1, i],
                                )
                                < np.radians(0.1)
                            ],
                        }
                        for key, run in self.reach.get(c, {}).items()
                    },
                }
                for c, points in self.sweep.items()
            },
            "settings": self.settings(),
            "boom": self._boom_facts(),
            "units": {
                "E1": "J/m",
                "E1_composite": "J/m",
                "actuator_work": "J/m",
                "E2": "rad/s^3",
                "variation_deg": "deg, boom1..boom6",
                "distance_m": "m",
            },
            "runtime_s": self.runtime_s,
        }
        data["claims"] = check_claims(data)
        data.update(timed_document(self))  # the second reading (boomplan.paper.timed)
        # AWNI-smooth's orderings under both readings (beyond the paper, issue 11).
        data["awni_smooth"] = smooth_document(self, data)
        # AWNI's direction × boundary readings against Table 2 (boomplan.paper.readings).
        data["awni_readings"] = readings_document(self)
        return data


def _truncated(result: PlanResult, steps: int) -> PlanResult:
    """The first ``steps`` sub-trajectories of a plan (for a common-prefix evaluation)."""
    return replace(
        result,
        q=result.q[: steps + 1],
        tip=result.tip[: steps + 1],
        steps=result.steps[:steps],
        events=[e for e in result.events if e.step <= steps],
    )


def _check_selection(values: Iterable[int], allowed: Iterable[int], what: str) -> tuple[int, ...]:
    chosen = tuple(int(v) for v in values)
    bad = [v for v in chosen if v not in set(allowed)]
    if bad:
        raise InvalidInputError(
            f"{what} {bad} not available; choose from {', '.join(map(str, allowed))}"
        )
    return chosen


def run_reproduction(
    cases: Sequence[int] = TABLE_CASES,
    methods: Sequence[MethodSpec] = TABLE_METHODS,
    sweep_cases: Sequence[int] = tuple(SWEEP_TARGETS),
    thresholds_deg: Sequence[float] = SWEEP_THRESHOLDS_DEG,
    tip_speed: float = DEFAULT_TIP_SPEED,
    progress: Callable[[str], None] | None = None,
) -> Reproduction:
    """Run the paper's experiments on the bundled ``pump_boom_6``.

    Args:
        cases: Cases of Tables 2 and 3 (3–6).
        methods: Columns of Tables 2 and 3.
        sweep_cases: Threshold-sweep cases (1, 2).
        thresholds_deg: Δθ_threshold values of the sweep, deg.
        tip_speed: Tip speed of the E1/E2 timing, m/s.
        progress: Called with one line per plan (e.g. ``print``).
    """
    started = time.perf_counter()
    cases = _check_selection(cases, TABLE_CASES, "case(s)")
    sweep_cases = _check_selection(sweep_cases, SWEEP_TARGETS, "sweep case(s)")
    keys = [m.key for m in methods]
    if len(set(keys)) != len(keys):
        raise InvalidInputError(f"method keys must be unique, got {keys}")
    thresholds = [float(d) for d in thresholds_deg]
    if any(not (np.isfinite(d) and d > 0) for d in thresholds):
        raise InvalidInputError(f"thresholds must be positive angles in degrees, got {thresholds}")
    boom = paper_boom()
    total = len(cases) * len(methods) + len(sweep_cases) * (len(thresholds) + len(REACH_METHODS))
    done = 0

    def record(case: int, key: str, result: PlanResult, note: str = "") -> CaseRun:
        nonlocal done
        done += 1
        run = CaseRun.of(case, key, result, tip_speed)
        if progress is not None:
            progress(
                f"[{done:>2}/{total}] case {case} {key:<8}{note} {result.status} "
                f"{result.completed_steps}/{result.n_targets}, E1 {run.evaluation.E1:.4g} J/m, "
                f"E2 {run.evaluation.E2:.4g} rad/s^3 ({1000 * result.planning_time:.0f} ms)"
            )
        return run

    table: dict[int, dict[str, CaseRun]] = {}
    for c in cases:
        table[c] = {m.key: record(c, m.key, m.run(boom, CASES[c])) for m in methods}

    sweep: dict[int, list[SweepPoint]] = {}
    reach: dict[int, dict[str, CaseRun]] = {}
    for c in sweep_cases:
        points = []
        for d in thresholds:
            result = SWEEP_METHOD.run(
                boom, CASES[c], adaptive_joints=(SWEEP_TARGETS[c],), threshold=np.radians(d)
            )
            points.append(SweepPoint(d, record(c, SWEEP_METHOD.key, result, f" {d:g} deg")))
        # Every plan is compared over the same path: the part all thresholds completed.
        common = min((p.run.result.completed_steps for p in points), default=0)
        for p in points:
            p.common_steps = common
            if common > 0:
                p.common = evaluate(_truncated(p.run.result, common), tip_speed)
        sweep[c] = points
        reach[c] = {m.key: record(c, m.key, m.run(boom, CASES[c]), " reach") for m in REACH_METHODS}

    return Reproduction(boom, table, sweep, reach, tip_speed, time.perf_counter() - started)


def reproduce(
    out_dir: str | Path | None = None,
    json_path: str | Path | None = None,
    *,
    cases: Sequence[int] = TABLE_CASES,
    methods: Sequence[MethodSpec] = TABLE_METHODS,
    sweep_cases: Sequence[int] = tuple(SWEEP_TARGETS),
    thresholds_deg: Sequence[float] = SWEEP_THRESHOLDS_DEG,
    tip_speed: float = DEFAULT_TIP_SPEED,
    figures: bool = True,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run the reproduction; write ``out_dir/REPORT.md`` (+ PNGs) and ``json_path``.

    Returns:
        The JSON-ready document: ``{"cases": {"3": {"NI": {...}, ...}, ...},
        "threshold_sweep": {"1": [{"threshold_deg": 1.0, "E1": ..., "E2": ...}, ...]},
        "claims": [...], ...}``.
    """
    _check_destinations(out_dir, json_path)  # before the 10 s of planning, not after
    repro = run_reproduction(cases, methods, sweep_cases, thresholds_deg, tip_speed, progress)
    return write_outputs(repro, out_dir, json_path, figures=figures, progress=progress)


def write_outputs(
    repro: Reproduction,
    out_dir: str | Path | None = None,
    json_path: str | Path | None = None,
    *,
    figures: bool = True,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Write the report (and figures) into ``out_dir`` and the JSON to ``json_path``.

    Without matplotlib (the ``boomplan[plots]`` extra) the report is written
    without figures, and ``progress`` is told so in one line. Every file is
    written atomically.

    Returns:
        The JSON document (:meth:`Reproduction.as_dict`).
    """
    data = repro.as_dict()
    _check_destinations(out_dir, json_path)
    # Figures, then the JSON, then REPORT.md last: interrupted anywhere, the folder
    # never holds a new report beside an old JSON or figures (each file is atomic).
    report_path: Path | None = None
    figure_files: dict[str, list[str]] = {}
    if out_dir is not None:
        out = Path(out_dir)
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise InvalidInputError(f"cannot create {out}: {error.strerror}") from None
        figure_files = _write_figures(repro, out, progress) if figures else {}
    if json_path is not None:
        try:
            text = json.dumps(data, indent=2, allow_nan=False) + "\n"
        except ValueError:
            raise InvalidInputError(f"cannot write {json_path}: a figure is not finite") from None
        written = atomic_write_text(json_path, text)
        if progress is not None:
            progress(f"wrote {written}")
    if out_dir is not None:
        from boomplan.paper.report import write_report

        report_path = write_report(data, out_dir, figure_files)
        if progress is not None:
            progress(f"wrote {report_path}")
    return data


def _write_figures(
    repro: Reproduction, out: Path, progress: Callable[[str], None] | None
) -> dict[str, list[str]]:
    """The figures, or none (said in one line) where matplotlib is not installed."""
    try:
        from boomplan.paper.plots import write_figures
    except ImportError as error:
        if (error.name or "").startswith("boomplan"):
            raise  # our own bug, not a missing extra
        if progress is not None:
            missing = error.name or "matplotlib"
            progress(f"no figures: {missing} is not installed (pip install 'boomplan[plots]')")
        return {}
    if progress is not None:
        progress(f"writing figures to {out}")
    return write_figures(repro, out)


def _check_destinations(out_dir: str | Path | None, json_path: str | Path | None) -> None:
    """Refuse a JSON path that is not a regular file or is the report itself."""
    if out_dir is not None and Path(out_dir).exists() and not Path(out_dir).is_dir():
        raise InvalidInputError(f"--out {out_dir} is not a folder")
    if json_path is not None:
        check_output_path(json_path, "the JSON path")
        if out_dir is not None:
            check_distinct({"REPORT.md": Path(out_dir) / "REPORT.md", "the JSON path": json_path})

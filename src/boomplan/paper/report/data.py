"""The report's input: the reproduction's JSON document read into typed records.

:meth:`ReportData.from_dict` reads the document of
:meth:`boomplan.paper.experiments.Reproduction.as_dict` (or the same document
loaded back from ``report.json``); the sections take these records, not the raw
dicts. Field names are the JSON keys, so a new figure in the JSON becomes a
report figure by adding a field of the same name (with a default, so that older
documents still read). Units as in the JSON: SI, ``_deg``/``_mm`` where named.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any, TypeVar

__all__ = [
    "BoomFacts",
    "Claim",
    "E1Parts",
    "E2Parts",
    "KineticEnergy",
    "Parts",
    "Reach",
    "ReportData",
    "Run",
    "Settings",
    "Swap",
    "SweepPoint",
    "SweepSetup",
]

_T = TypeVar("_T")


def _pick(cls: type[_T], data: Mapping[str, Any], **nested: Any) -> _T:
    """``cls`` from the keys of ``data`` named like its fields (``nested`` overrides);
    a key missing from ``data`` takes the field's default."""
    names = {f.name for f in fields(cls)}  # type: ignore[arg-type]
    values = {k: v for k, v in data.items() if k in names}
    return cls(**{**values, **nested})


@dataclass(frozen=True)
class Swap:
    """A switch after the start: ``off`` out, ``on`` in, at sub-trajectory ``step``."""

    step: int
    distance_m: float
    off: str | None
    on: str | None
    off_speed_deg_s: float | None = None
    off_on_limit: bool = False


@dataclass(frozen=True)
class E1Parts:
    """E1 (J/m) split into the start from rest, switching windows and the rest of the path."""

    start_up: float
    switching: float
    along_path: float
    along_path_net: float
    along_path_exchange: float
    per_joint: dict[str, float]


@dataclass(frozen=True)
class E2Parts:
    """E2 (rad/s³) split as E1; ``joint`` is the joint whose jerk sets it."""

    joint: str
    start_up: float
    switching: float
    along_path: float


@dataclass(frozen=True)
class KineticEnergy:
    """Σ ½ J_i ω_i² (J) in the first and the last sub-trajectory."""

    first_step: float
    last_step: float


@dataclass(frozen=True)
class Parts:
    """Where E1 and E2 accumulate (:mod:`boomplan.paper.breakdown`)."""

    E1: E1Parts
    E2: E2Parts
    kinetic_energy: KineticEnergy

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Parts:
        return cls(
            E1=_pick(E1Parts, data["E1"]),
            E2=_pick(E2Parts, data["E2"]),
            kinetic_energy=_pick(KineticEnergy, data["kinetic_energy_J"]),
        )


@dataclass(frozen=True)
class Run:
    """One method on one case: the figures of Tables 2 and 3 and beside them."""

    key: str
    E1: float
    E2: float
    E1_composite: float
    actuator_work: float
    variation_deg: list[float]
    status: str
    completed_steps: int
    n_targets: int
    switches: int
    reversals: int
    max_moving_boom_joints: int
    max_residual_mm: float
    peak_joint_speed_deg_s: float
    start_speed_deg_s: float
    breakdown: Parts
    replacements: list[Swap] = field(default_factory=list)
    baseline: bool = False
    beyond_paper: bool = False
    steps_with_held_joint: int = 0
    fewest_moving_boom_joints: int = 0
    weights_first_step: list[float] = field(default_factory=list)
    working_first_step: list[str] = field(default_factory=list)

    @classmethod
    def from_dict(cls, key: str, data: Mapping[str, Any]) -> Run:
        return _pick(
            cls,
            data,
            key=key,
            breakdown=Parts.from_dict(data["breakdown"]),
            replacements=[_pick(Swap, s) for s in data.get("replacements", [])],
        )

    @property
    def label(self) -> str:
        """The method's name in the tables; baselines (†) and boomplan's extensions (‡),
        neither in the paper, carry a mark."""
        if self.beyond_paper:
            return f"{self.key} ‡"
        return f"{self.key} †" if self.baseline else self.key


@dataclass(frozen=True)
class SweepPoint:
    """One Δθ_threshold of a sweep case, over the whole plan and the common prefix."""

    threshold_deg: float
    E1: float
    E2: float
    status: str
    distance_m: float
    peak_joint_speed_deg_s: float
    first_switch_off_step: int | None = None
    replacements: list[Swap] = field(default_factory=list)
    E1_common: float | None = None
    E2_common: float | None = None
    peak_joint_speed_common_deg_s: float | None = None

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> SweepPoint:
        return _pick(cls, data, replacements=[_pick(Swap, s) for s in data["replacements"]])


@dataclass(frozen=True)
class Reach:
    """How far a planner without AWNI's rules follows a sweep path."""

    status: str
    distance_m: float
    end_deg: list[float]
    at_limit: list[str]


@dataclass(frozen=True)
class SweepSetup:
    """A sweep case's set-up: target joint, move (m), common prefix, reach."""

    target_joint: str
    move_m: list[float]
    common_steps: int
    reach: dict[str, Reach]

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> SweepSetup:
        reach = {k: _pick(Reach, r) for k, r in data["reach"].items()}
        return _pick(cls, data, reach=reach)


@dataclass(frozen=True)
class Settings:
    """What every plan ran with (step m, tolerance mm, tip speed m/s, AWNI's defaults)."""

    boom: str
    step_m: float
    tolerance_mm: float
    tip_speed_m_s: float
    step_time_s: float
    threshold_deg: float
    ramp_steps: int
    max_working: int
    weights: str
    state_weights: str


@dataclass(frozen=True)
class BoomFacts:
    """The reconstructed Table 1, read back from the bundled boom, and the tip check."""

    joints: list[str]
    length_m: list[float]
    mass_kg: list[float]
    lower_deg: list[float]
    upper_deg: list[float]
    J_i_kg_m2: list[float]
    M_ii_start_kg_m2: list[float]
    start_deg: list[float]
    start_tip_mm: list[float]
    paper_start_tip_mm: list[float]
    start_tip_error_mm: float


@dataclass(frozen=True)
class Claim:
    """A claim of the paper with its computed verdict (:mod:`boomplan.paper.claims`)."""

    id: str
    claim: str
    source: str
    verdict: str
    reason: str


@dataclass(frozen=True)
class ReportData:
    """Everything the report states, read from a reproduction's JSON document.

    ``cases`` is sorted by case number; ``sweep`` keeps the document's order.
    ``figures`` are the PNG names by kind (:func:`boomplan.paper.plots.write_figures`).
    """

    settings: Settings
    boom: BoomFacts
    cases: dict[int, dict[str, Run]]
    sweep: dict[int, list[SweepPoint]]
    sweep_setup: dict[int, SweepSetup]
    claims: list[Claim]
    runtime_s: float
    figures: dict[str, list[str]] = field(default_factory=dict)
    #: The second reading's part of the document (``timed``, ``timed_settings``,
    #: ``timed_claims`` and the tip-speed ``claims`` it is compared with), as
    #: :func:`boomplan.paper.timed.timed_section` reads it; empty if it was not run.
    timed: dict[str, Any] = field(default_factory=dict)
    #: AWNI-smooth's orderings (``awni_smooth``, :mod:`boomplan.paper.smooth_orderings`).
    smooth: dict[str, Any] = field(default_factory=dict)
    #: AWNI's direction × boundary readings (``awni_readings``, :mod:`boomplan.paper.readings`).
    readings: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def from_dict(
        cls, data: Mapping[str, Any], figures: Mapping[str, list[str]] | None = None
    ) -> ReportData:
        cases = {
            int(c): {k: Run.from_dict(k, r) for k, r in runs.items()}
            for c, runs in sorted(data["cases"].items(), key=lambda item: int(item[0]))
        }
        setup = data.get("threshold_sweep_setup", {})
        return cls(
            settings=_pick(Settings, data["settings"]),
            boom=_pick(BoomFacts, data["boom"]),
            cases=cases,
            sweep={
                int(c): [SweepPoint.from_dict(p) for p in points]
                for c, points in data["threshold_sweep"].items()
            },
            sweep_setup={int(c): SweepSetup.from_dict(s) for c, s in setup.items()},
            claims=[_pick(Claim, c) for c in data["claims"]],
            runtime_s=data["runtime_s"],
            figures=dict(figures or {}),
            timed={k: data[k] for k in _TIMED_KEYS if k in data} if data.get("timed") else {},
            smooth=dict(data.get("awni_smooth", {})),
            readings=dict(data.get("awni_readings", {})),
        )

    def paper_cases(self) -> dict[int, dict[str, Run]]:
        """The cases that ran all of the paper's methods (NI, WNI, AWNI)."""
        return {c: runs for c, runs in self.cases.items() if all(k in runs for k in PAPER_KEYS)}

    def claim(self, claim_id: str) -> Claim | None:
        """The claim of that id, if it was judged."""
        return next((c for c in self.claims if c.id == claim_id), None)


#: The keys of the document that the second reading's section reads.
_TIMED_KEYS = ("timed", "timed_settings", "timed_claims", "claims")

#: The paper's three methods (its claims are judged on them only).
PAPER_KEYS = ("NI", "WNI", "AWNI")

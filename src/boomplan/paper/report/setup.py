"""How our set-up differs from the paper's, and how its ambiguous points were read.

Fixed text, except for the reconstructed Table 1 (read back from the bundled
boom) and the figures it quotes from the results.
"""

from __future__ import annotations

from boomplan.paper.published import PAPER_E1_J_PER_M
from boomplan.paper.report.data import ReportData
from boomplan.paper.report.text import table

__all__ = ["differences"]

_TABLE1_COLUMNS = (
    "link",
    "joint",
    "length (m)",
    "mass (kg)",
    "limits (deg)",
    "J_i (kg m²)",
    "M_ii at start (kg m²)",
)

#: The readings of the paper's points that it leaves open (after the timing and E1 items).
_READINGS = [
    '* **Direction of each joint** ("determined as the working path is set"): the sign '
    "of its weighted least-norm step (T weights, working joints) towards the first "
    "target, kept for the whole move, also if the joint is switched off and on again. A "
    "joint whose optimal step would reverse is held still (§4.2: reset to 0 and iterate "
    "again).",
    "* **Threshold switching** (Algorithm 2 with §4.1). Algorithm 2 replaces a joint "
    "once it is past its threshold; §4.1 says that after the threshold eq. (18)'s "
    "weight rises rapidly, “reducing the angular change of the joint until it "
    "stops”, and §5.2 that the deceleration happens within Δθ_threshold. Only the "
    "second reading gives eq. (18) a role past the threshold, so it is the default "
    '(`threshold_rule="decelerate"`): a working joint past θ_boundary − Δθ_threshold '
    "keeps working with S_i = T_i until its motion over a sub-trajectory has fallen "
    "below 10% of what it was at the crossing (or it stands on its limit), then stops "
    "working for the rest of the move and the most distal idle joint with room in its "
    "direction replaces it, so no more than four ever work. The literal reading "
    "(switch off at the crossing) is the row AWNI-switch. When no step reaches a target, "
    "an idle joint is added (below four) or swapped in.",
    "* **The sweep (§5.2)**: eq. (18) on the target joint only, T_i on the others, as the "
    "paper says; ΔΘ_threshold = V(Δθ_threshold) sets the switching threshold of all six "
    "joints; AWNI's other rules stay on. The paper gives the direction (+Y) but no "
    "length; the path length is the project's case definition (see the sweep section).",
    "* **The slew** is not one of the paper's six links; it has boom1's weight, is not "
    "counted in the four working links and does not move in these in-plane cases.",
    "* **The closed form** of eqs. (8)–(15) has a singular A = NᵀWN; boomplan uses the "
    "equivalent weighted least-norm step (the same minimiser), and the QP columns solve "
    "the same problem with DAQP.",
    "",
]


def differences(data: ReportData) -> list[str]:
    """The section: the reconstructed Table 1, then one item per difference or reading."""
    return [
        "## What differs from the paper's set-up, and how its ambiguous points were read",
        "",
        *_table1(data),
        *_timing_and_units(data),
        *_READINGS,
    ]


def _table1(data: ReportData) -> list[str]:
    boom = data.boom
    rows = [
        (
            i + 1,
            name,
            f"{boom.length_m[i]:.2f}",
            f"{boom.mass_kg[i]:.0f}",
            f"{boom.lower_deg[i]:g} … {boom.upper_deg[i]:g}",
            f"{boom.J_i_kg_m2[i]:.4g}",
            f"{boom.M_ii_start_kg_m2[i]:.4g}",
        )
        for i, name in enumerate(boom.joints)
    ]
    tip, paper_tip = boom.start_tip_mm, boom.paper_start_tip_mm
    return [
        "**Table 1 is reconstructed.** The paper's link parameters did not survive; the "
        "bundled boom's, read back from its URDF (lengths between joint origins at "
        f"Θ = {boom.start_deg}°; J_i is E1's inertia of each link about its own joint, "
        "M_ii the inertia the joint moves at that pose):",
        "",
        *table(_TABLE1_COLUMNS, rows),
        f"At Θ = {boom.start_deg}° its tip is at ({tip[0]:.1f}, {tip[1]:.1f}) mm (reach, "
        f"height), the paper's point ({paper_tip[0]:g}, {paper_tip[1]:g}) mm to "
        f"{boom.start_tip_error_mm:.2f} mm; that is the one position the paper gives. The "
        "masses and limits are realistic guesses for a ~60 m boom. The limits decide where "
        "a joint reaches its threshold, which joint switches and how far the case 1/2 path "
        "can be followed, so the joint-level results (Table 2, the switching events) "
        "depend on the reconstruction more than the orderings do.",
        "",
    ]


def _timing_and_units(data: ReportData) -> list[str]:
    s = data.settings
    e1_all = [run.E1 for runs in data.cases.values() for run in runs.values()]
    paper_e1 = [v for per_case in PAPER_E1_J_PER_M.values() for v in per_case.values()]
    e1_text = (
        f"In SI units our E1 spans {min(e1_all):.3g}–{max(e1_all):.3g} J/m over cases 3–6; "
        if e1_all
        else ""
    )
    return [
        f"* **Step timing.** The paper gives no time per sub-trajectory. Ours: the tip moves "
        f"at {s.tip_speed_m_s:g} m/s, Δt = {s.step_time_s:g} s per {s.step_m:g} m, "
        "and the motion starts from rest (ω_0 = 0). ω, α and jerk are the paper's average "
        "speeds and backward differences. Scaling the time scales E1 by 1/Δt² and E2 by "
        "1/Δt³ for every method alike, so orderings and ratios do not depend on it; the "
        "start from rest does (see *Where E1 and E2 accumulate*).",
        "* **E1's units and J_i.** J_i is the moment of inertia of link i alone about its "
        'joint, as eq. (16) says ("the moment of inertia of link i"). '
        + e1_text
        + f'the paper\'s Table 3 spans {min(paper_e1):.3g}–{max(paper_e1):.3g} "J/m", which '
        "no realistic inertia reaches in SI units, so only orderings and ratios are compared.",
        '* **S_i of eq. (18)** ("a predefined positive number during acceleration and '
        f'deceleration"): S_i = T_i during the first {s.ramp_steps} sub-trajectories after '
        "a joint starts working and while it decelerates past its threshold, else 0. For the "
        "initial working set every working boom joint's weight doubles at once, which "
        "leaves the step unchanged (the slew, not doubled, does not move in these cases).",
    ]

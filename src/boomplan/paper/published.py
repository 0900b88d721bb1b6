"""The published figures of Liu et al. (2023), for side-by-side comparison.

These are the comparison column of ``boomplan reproduce``, transcribed from the
paper (Robotica 41 (2023) 3524–3540, §5): they are *not* expected values. The
paper's boom (its Table 1) is lost and ours is a reconstruction, so the
numbers are compared by ordering and ratio, never asserted.
"""

from __future__ import annotations

__all__ = [
    "PAPER_E1_J_PER_M",
    "PAPER_E2_RAD_S3",
    "PAPER_RECOMMENDED_THRESHOLD_DEG",
    "PAPER_START_TIP_MM",
    "PAPER_SWEEP_TREND",
    "PAPER_SWITCHES",
    "PAPER_TABLE_METHODS",
    "PAPER_VARIATION_DEG",
]

#: §5.3: the tip at Θ_initial = [75, 140, 150, 150, 130, 90]° is at (28 048, 3 685, 0) mm
#: in the paper's frame (y up), i.e. horizontal reach 28 048 mm, height 3 685 mm.
PAPER_START_TIP_MM = (28048.0, 3685.0, 0.0)

#: The methods of the paper's Tables 2 and 3, in its column order.
PAPER_TABLE_METHODS = ("NI", "WNI", "AWNI")

#: Table 2 of the paper, "Joints' angle variety results in the simulation
#: experiment": total angle variation of joints #1…#6, degrees, per case and method.
PAPER_VARIATION_DEG: dict[int, dict[str, tuple[float, ...]]] = {
    3: {
        "NI": (16.4, 2.6, 12.6, 16.7, 14.9, 4.8),
        "WNI": (11.1, 0.5, 8.4, 16.4, 22.9, 15.8),
        "AWNI": (0.0, 18.9, 7.9, 22.2, 38.6, 9.1),
    },
    4: {
        "NI": (12.0, 2.6, 12.4, 16.2, 11.8, 1.9),
        "WNI": (7.5, 1.5, 10.4, 18.3, 18.9, 2.3),
        "AWNI": (0.0, 0.0, 7.2, 21.6, 28.9, 5.8),
    },
    5: {
        "NI": (9.3, 7.3, 4.5, 1.8, 1.0, 1.1),
        "WNI": (7.9, 7.3, 5.6, 2.8, 2.8, 5.6),
        "AWNI": (0.0, 0.0, 22.7, 4.6, 27.3, 25.8),
    },
    6: {
        "NI": (14.2, 1.7, 3.0, 4.4, 2.2, 0.9),
        "WNI": (8.0, 7.1, 5.2, 2.3, 2.7, 5.5),
        "AWNI": (0.0, 0.0, 25.4, 14.9, 52.0, 6.9),
    },
}

#: Table 3 of the paper, "E1, E2 in cases 3, 4, 5 and 6": E1 of eq. (16) as
#: printed, "J/m" (magnitudes not reproducible in SI, see boom-parameters.md).
PAPER_E1_J_PER_M: dict[int, dict[str, float]] = {
    3: {"NI": 1.03e6, "WNI": 7.98e5, "AWNI": 1.48e5},
    4: {"NI": 3.93e4, "WNI": 6.11e3, "AWNI": 1.59e3},
    5: {"NI": 1.93e5, "WNI": 1.09e5, "AWNI": 5.94e3},
    6: {"NI": 1.83e5, "WNI": 9.67e4, "AWNI": 7.72e3},
}

#: Table 3 of the paper: E2 of eq. (17), rad/s³.
PAPER_E2_RAD_S3: dict[int, dict[str, float]] = {
    3: {"NI": 2.61e-2, "WNI": 1.31e-2, "AWNI": 7.85e-3},
    4: {"NI": 8.71e-3, "WNI": 8.62e-4, "AWNI": 7.34e-4},
    5: {"NI": 3.85e-2, "WNI": 1.65e-2, "AWNI": 4.24e-3},
    6: {"NI": 7.13e-2, "WNI": 2.62e-2, "AWNI": 5.79e-3},
}

#: §5.3: "in case 3, link/joint #6 is replaced by link/joint #2" (AWNI).
PAPER_SWITCHES: dict[int, tuple[tuple[str, str], ...]] = {3: (("boom6", "boom2"),)}

#: §5.2, Figs. 4 and 5 (only the trend survives in the text): as Δθ_threshold
#: grows from 1° to 9°, E1 rises and E2 falls, in both cases 1 and 2.
PAPER_SWEEP_TREND = {"E1": "rises", "E2": "falls"}

#: §5.2: "the appropriate value of Δθ_threshold is between 4° and 6°".
PAPER_RECOMMENDED_THRESHOLD_DEG = (4.0, 6.0)

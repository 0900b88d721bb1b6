"""The test cases of Liu et al. (2023), §5, on the bundled ``pump_boom_6``.

Moves are in the world frame (z up). The paper's frame has y up, so its "Y
direction" (cases 1, 2, 5, 6) is world +Z / −Z.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from boomplan.errors import InvalidInputError
from boomplan.model.boom import BoomModel
from boomplan.paths import DEFAULT_STEP, TipPath, line

__all__ = ["CASES", "PaperCase", "paper_case"]


@dataclass(frozen=True)
class PaperCase:
    """One of the paper's cases.

    Attributes:
        number: Case number, 1…6.
        start_deg: Θ_initial, boom1…boom6, deg (slew 0).
        move: Tip displacement, world frame, m.
        description: What the paper does with it.
    """

    number: int
    start_deg: tuple[float, ...]
    move: tuple[float, float, float]
    description: str

    def start(self, boom: BoomModel) -> np.ndarray:
        """Start configuration on ``boom``, rad."""
        return boom.q_from_degrees(slew=0.0, boom=self.start_deg)

    def path(self, boom: BoomModel, step: float = DEFAULT_STEP) -> TipPath:
        """The straight tip path from the start pose, cut into ``step`` m pieces."""
        return line(boom.tip_position(self.start(boom)), self.move, step=step)


_SWEEP_START = (70.0, 168.0, 168.0, 208.0, 178.0, 98.0)
_TABLE_START = (75.0, 140.0, 150.0, 150.0, 130.0, 90.0)

#: The six cases, by number.
CASES: dict[int, PaperCase] = {
    1: PaperCase(
        1,
        _SWEEP_START,
        (0.0, 0.0, 10.0),
        "threshold sweep, adaptive weight on joint 6 only (Figs. 4/5)",
    ),
    2: PaperCase(
        2,
        _SWEEP_START,
        (0.0, 0.0, 10.0),
        "threshold sweep, adaptive weight on joint 3 only (Figs. 4/5)",
    ),
    3: PaperCase(3, _TABLE_START, (10.0, 0.0, 0.0), "10 m along +X (Tables 2, 3)"),
    4: PaperCase(4, _TABLE_START, (-10.0, 0.0, 0.0), "10 m along −X (Tables 2, 3)"),
    5: PaperCase(5, _TABLE_START, (0.0, 0.0, 10.0), "10 m up, the paper's +Y (Tables 2, 3)"),
    6: PaperCase(6, _TABLE_START, (0.0, 0.0, -10.0), "10 m down, the paper's −Y (Tables 2, 3)"),
}


def paper_case(number: int) -> PaperCase:
    """The paper's case ``number`` (1…6)."""
    try:
        return CASES[int(number)]
    except (KeyError, ValueError):
        raise InvalidInputError(f"unknown case {number!r}; the paper's cases are 1 to 6") from None

"""The parameters of the bundled booms (``urdf/pump_boom_6.urdf``, ``urdf/pump_boom_5.urdf``).

Both files are written by :func:`boomplan.model.urdf_builder.boom_urdf` from the
sections below; each keeps the header comment it already has (the table of its
parameters and where they come from). Regenerate them with

    python -m boomplan.model.bundled_booms [URDF_FOLDER]

and ``tests/test_obstacles.py`` checks that the files are what the builder writes.
Lengths in m, masses in kg, limits in degrees (the builder stores radians).
"""

from __future__ import annotations

import os
import re
import sys
import tempfile
from pathlib import Path
from typing import Any

from boomplan.model.urdf_builder import Section, boom_urdf

__all__ = ["BUNDLED", "DEFAULT_BUNDLED_RADIUS", "bundled_text", "regenerate"]

#: Radius of every bundled section's collision cylinder, m: a 60 m class boom's
#: box sections are about 0.4–0.6 m across, so 0.3 m covers them (and the pipe).
DEFAULT_BUNDLED_RADIUS = 0.3


def _sections(rows: list[tuple[float, float, float, float]]) -> list[Section]:
    return [
        Section(length, mass, lower, upper, radius=DEFAULT_BUNDLED_RADIUS)
        for length, mass, lower, upper in rows
    ]


#: Builder arguments of each bundled boom, by robot name.
BUNDLED: dict[str, dict[str, Any]] = {
    "pump_boom_6": {
        "sections": _sections(
            [
                (12.0, 4800, 0, 90),
                (10.8, 3240, 0, 180),
                (10.7, 2354, 0, 180),
                (10.0, 1500, 0, 240),
                (9.5, 950, 0, 240),
                (6.3, 410, 0, 110),
            ]
        ),
        "turret_mass": 3000.0,
        "turret_izz": 5000.0,
        "slew_limits_deg": (-270.0, 270.0),
    },
    "pump_boom_5": {
        "sections": _sections(
            [
                (10.0, 3600, -5, 88),
                (9.0, 2300, 0, 185),
                (8.6, 1500, 0, 245),
                (8.2, 900, 0, 245),
                (6.2, 380, 0, 120),
            ]
        ),
        "turret_mass": 2200.0,
        "turret_izz": 3500.0,
        "turret_offset": (0.9, 0.0, 2.1),
        "slew_limits_deg": (-200.0, 200.0),
    },
}

_HEADER = re.compile(r"<!--\n(.*?)\n-->", re.DOTALL)


def bundled_text(name: str, header_comment: str) -> str:
    """URDF text of the bundled boom ``name`` with ``header_comment`` on top."""
    return boom_urdf(name, header_comment=header_comment, **BUNDLED[name])


def regenerate(folder: Path) -> list[Path]:
    """Rewrite the bundled URDFs in ``folder`` from the builder, keeping their headers."""
    written = []
    for name in BUNDLED:
        path = folder / f"{name}.urdf"
        match = _HEADER.search(path.read_text(encoding="utf-8"))
        header = match.group(1) if match else ""
        text = bundled_text(name, header)
        handle, temporary = tempfile.mkstemp(dir=folder, prefix=f".{name}.", suffix=".tmp")
        with os.fdopen(handle, "w", encoding="utf-8") as out:
            out.write(text)
        os.replace(temporary, path)
        written.append(path)
    return written


if __name__ == "__main__":
    default = Path(__file__).resolve().parents[3] / "urdf"
    for written_path in regenerate(Path(sys.argv[1]) if len(sys.argv) > 1 else default):
        print(written_path)

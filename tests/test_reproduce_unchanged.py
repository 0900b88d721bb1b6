"""The restructuring into packages (issue 9) changed no figure of the reproduction.

``data/reproduce_before_restructure.json`` is ``boomplan reproduce --json`` as written
by the flat layout (commit e1c9e18), with the wall-clock fields removed. Any change of
behaviour since then shows here as a difference; a deliberate one replaces the file in
the same commit and says why. Additions (new keys: a new method row, a new reading)
are allowed; every figure that was there must come out the same.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from boomplan.paper.experiments import reproduce

REFERENCE = Path(__file__).parent / "data" / "reproduce_before_restructure.json"

#: Wall-clock fields: they differ on every run.
_TIMINGS = ("planning_time_s", "runtime_s")


def _without_timings(value):
    if isinstance(value, dict):
        return {k: _without_timings(v) for k, v in value.items() if k not in _TIMINGS}
    if isinstance(value, list):
        return [_without_timings(v) for v in value]
    return value


def _differences(new, old, where="", out=None):
    out = [] if out is None else out
    if isinstance(old, dict) and isinstance(new, dict):
        for key in sorted(set(old) | set(new)):
            if key not in new:
                out.append(f"{where}/{key}: missing (in the reference)")
            elif key not in old:
                continue  # an addition (a new method row or figure) changes nothing before it
            else:
                _differences(new[key], old[key], f"{where}/{key}", out)
    elif isinstance(old, list) and isinstance(new, list) and len(old) == len(new):
        for i, (a, b) in enumerate(zip(new, old, strict=True)):
            _differences(a, b, f"{where}[{i}]", out)
    elif isinstance(old, float) and isinstance(new, float):
        # Same code, same numbers: only the last bits of sums may move between BLAS builds.
        if not math.isclose(new, old, rel_tol=1e-9, abs_tol=1e-12):
            out.append(f"{where}: {new!r} != {old!r}")
    elif new != old:
        out.append(f"{where}: {new!r} != {old!r}")
    return out


@pytest.fixture(scope="module")
def document():
    return json.loads(json.dumps(reproduce(figures=False)))


def test_reproduction_matches_the_stored_copy(document):
    reference = json.loads(REFERENCE.read_text())
    differences = _differences(_without_timings(document), reference)
    assert not differences, "\n".join(differences[:20])

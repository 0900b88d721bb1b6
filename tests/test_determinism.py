"""The same inputs give bit-identical plans: in one process, after other plans, across processes."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys

import numpy as np
import pytest
import qpsolvers

import boomplan
from boomplan.paper.cases import CASES

COMBINATIONS = [
    ("ni", "closed-form", "wln"),
    ("ni", "closed-form", "paper"),
    ("wni", "closed-form", "wln"),
    ("awni", "closed-form", "wln"),
    ("awni", "closed-form", "paper"),
    *[
        (method, "qp", solver)
        for method in ("ni", "wni", "awni")
        for solver in ("daqp", "proxqp", "osqp", "quadprog")
        if solver in qpsolvers.available_solvers
    ],
]

#: The same, with the optional qpsolvers backends that are missing shown as skips.
CASES_OR_SKIPS = [
    *COMBINATIONS,
    *[
        pytest.param(
            method,
            "qp",
            solver,
            marks=pytest.mark.skip(reason=f"{solver} is not installed (optional)"),
        )
        for method in ("ni", "wni", "awni")
        for solver in ("daqp", "proxqp", "osqp", "quadprog")
        if solver not in qpsolvers.available_solvers
    ],
]


def fingerprint(boom, method: str, formulation: str, solver: str) -> str:
    """SHA-256 of everything a plan of case 5 (4 m of it) says, bit for bit."""
    case = CASES[5]
    path = case.path(boom).truncated(40)
    result = boomplan.plan(
        boom, case.start(boom), path, method=method, formulation=formulation, solver=solver
    )
    digest = hashlib.sha256()
    for array in (result.q, result.tip, result.residuals, result.iterations):
        digest.update(np.ascontiguousarray(array).tobytes())
    for record in result.steps:
        digest.update(record.weights.tobytes())
        digest.update(repr(record.working).encode())
    digest.update(repr([e.as_dict() for e in result.events]).encode())
    digest.update(f"{result.status}|{result.message}".encode())
    return digest.hexdigest()


@pytest.mark.parametrize(("method", "formulation", "solver"), CASES_OR_SKIPS)
def test_same_inputs_same_plan_in_one_process(boom, method, formulation, solver):
    first = fingerprint(boom, method, formulation, solver)
    # Other plans in between must leave no trace (no state kept between plans).
    fingerprint(boom, "awni", "qp", "daqp")
    fingerprint(boom, "ni", "closed-form", "wln")
    assert fingerprint(boom, method, formulation, solver) == first


_CHILD = """
import json, sys
sys.path.insert(0, sys.argv[1])
import boomplan
from test_determinism import COMBINATIONS, fingerprint
boom = boomplan.paper_boom()
print(json.dumps([fingerprint(boom, *c) for c in COMBINATIONS]))
"""


def test_same_inputs_same_plan_across_processes(boom):
    here = [fingerprint(boom, *combination) for combination in COMBINATIONS]
    folder = os.path.dirname(__file__)
    # A fresh interpreter with a fixed string-hash seed (this one's is random).
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    run = subprocess.run(
        [sys.executable, "-c", _CHILD, folder],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
        check=True,
    )
    assert json.loads(run.stdout) == here

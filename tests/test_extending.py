"""Extending boomplan as the README shows: a toy method and a toy QP backend, each one
class plus one registry line, registered from the test and planned with."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

import boomplan
from boomplan.methods.baselines import AllJointsPolicy
from boomplan.methods.registry import METHOD_SPECS, baseline_entry
from boomplan.solvers.qp import checked_qp_solve
from boomplan.solvers.registry import SOLVERS


# --- a method: settings + policy (one file), then one registry line -------------------
@dataclass(frozen=True)
class TipFirstSettings:
    """Weights 1, 2, 4, … from the tip to the base: the distal sections move first."""

    name: str = "TipFirst"

    def as_dict(self) -> dict:
        return {"name": self.name, "baseline": True, "source": "test_extending"}


class TipFirstPolicy(AllJointsPolicy):
    def begin_target(self, k: int, q: np.ndarray) -> None:
        super().begin_target(k, q)
        self.step_weights = 2.0 ** np.arange(self.boom.nq)[::-1]


# --- a QP backend: one class, then one registry line ---------------------------------
class KKTBackend:
    """Solves the equality-constrained QP by its KKT system (no bounds: boomplan's
    checks refuse a step that leaves them)."""

    name = "toy-kkt"
    formulation = "qp"

    def __init__(self, settings=None) -> None:
        self.settings = dict(settings or {})
        self.calls = 0

    def solve(self, problem):
        return checked_qp_solve(problem, self.name, self._raw_solve)

    def _raw_solve(self, problem):
        self.calls += 1
        n, W, J = problem.n, problem.weight_matrix, problem.jacobian
        kkt = np.block([[W, J.T], [J, np.zeros((3, 3))]])
        x = np.linalg.solve(kkt, np.concatenate([np.zeros(n), problem.error]))
        return True, x[:n]


@pytest.fixture
def registered():
    boomplan.register_method(baseline_entry("TipFirst", TipFirstSettings(), TipFirstPolicy))
    boomplan.register_solver("toy-kkt", "qp", KKTBackend, "the KKT system, no bounds")
    yield
    METHOD_SPECS.pop("TipFirst")
    SOLVERS.pop("toy-kkt")


def test_a_registered_method_and_backend_plan_a_path(registered, boom, q_paper):
    path = boomplan.line(boom.tip_position(q_paper), delta=[0.5, 0, 0], step=0.1)
    result = boomplan.plan(boom, q_paper, path, method="tipfirst", solver="toy-kkt")
    assert result.ok, result.message
    assert (result.method, result.solver) == ("TipFirst", "toy-kkt")
    np.testing.assert_array_equal(result.steps[0].weights, [64, 32, 16, 8, 4, 2, 1])
    # The same weights in the closed form (W⁻¹Jᵀ(JW⁻¹Jᵀ)⁻¹e) give the same motion.
    closed = boomplan.plan(boom, q_paper, path, method="tipfirst", formulation="closed-form")
    np.testing.assert_allclose(result.q, closed.q, atol=1e-8)
    assert np.abs(result.q[-1] - q_paper)[-1] > np.abs(result.q[-1] - q_paper)[1]


def test_the_new_names_show_in_the_errors_and_the_cli_help(registered, capsys):
    from boomplan.cli import main

    with pytest.raises(boomplan.InvalidInputError, match="TipFirst"):
        boomplan.methods.registry.method_spec("nope")
    with pytest.raises(SystemExit):
        main(["plan", "--help"])
    assert "toy-kkt" in capsys.readouterr().out.replace("\n", " ")

"""The baselines WLN, MinKE and SNS in the compiled Newton kernel, against the Python path.

WLN's and SNS's problems are a :class:`~boomplan.methods.paper.KernelBox` (constant weights,
the joint-limit room and the held joints); MinKE's weights are the scaled mass matrix
M(θ)/max M_ii at every Newton iteration, which the kernel evaluates by CRBA; SNS has its
own step (boomplan.solvers.sns), ported to C++, with targets that need a scaled step
(task scale s < 1) deferred to Python. The reference is the Python path
(``BOOMPLAN_KERNEL=0``): the same joint trajectories to 1e-10 rad, statuses, messages,
every event, iteration counts. The tests count the targets the kernel planned, so they never
compare the Python path with itself.
"""

from __future__ import annotations

import os
import re

import numpy as np
import pytest

import boomplan
import boomplan.planning.planner as planner_module
from boomplan.methods import baselines
from boomplan.methods.baselines import AllJointsPolicy, MinKEPolicy, WLNPolicy
from boomplan.paper.cases import CASES
from boomplan.paper.readings import limit_start_moves
from boomplan.planning import kernel as kernel_module
from boomplan.result import EventKind

if not kernel_module.kernel_available(closed_form=True) or not hasattr(
    kernel_module._native, "STEP_SNS"
):
    if os.environ.get("CI"):
        pytest.fail("the compiled kernel boomplan._newton_kernel is not built", pytrace=False)
    pytest.skip("the compiled kernel is not built (or BOOMPLAN_KERNEL)", allow_module_level=True)

#: (method, formulation) of the baselines: the reproduction's, and MinKE's and WLN's QP.
BASELINES = [
    ("wln", "closed-form"),
    ("minke", "closed-form"),
    ("sns", "sns"),
    ("wln", "qp"),
    ("minke", "qp"),
]


@pytest.fixture
def counts(monkeypatch):
    """[kernel-planned, all] targets of the plans with the kernel on (kernel_reach's answers)."""
    tally = [0, 0]
    original = planner_module.kernel_reach

    def counted(boom, policy, *args, **kwargs):
        answer = original(boom, policy, *args, **kwargs)
        if kernel_module.kernel_available(closed_form=True):
            tally[1] += 1
            tally[0] += answer is not None
        return answer

    monkeypatch.setattr(planner_module, "kernel_reach", counted)
    return tally


def _plan(boom, q0, path, method, formulation, kernel, **options):
    with pytest.MonkeyPatch.context() as patch:
        if kernel:
            patch.delenv(kernel_module.KERNEL_ENV, raising=False)
        else:
            patch.setenv(kernel_module.KERNEL_ENV, "0")
        return boomplan.plan(boom, q0, path, method, formulation, **options)


_SINGULAR = re.compile(r"condition number \d(\.\d+)?e\+(1[6-9]|[2-9]\d|\d{3})")


def _noise_free(text: str) -> str:
    """Condition numbers beyond 1/ε (rounding noise of a singular Jacobian) as one word."""
    return _SINGULAR.sub("condition number (singular)", text)


def _same_plan(fast: boomplan.PlanResult, reference: boomplan.PlanResult) -> None:
    assert fast.status == reference.status
    assert _noise_free(fast.message) == _noise_free(reference.message)
    assert fast.q.shape == reference.q.shape
    assert np.abs(fast.q - reference.q).max() <= 1e-10
    assert np.abs(fast.tip - reference.tip).max() <= 1e-10
    assert [(e.step, e.kind, e.joint, _noise_free(e.detail)) for e in fast.events] == [
        (e.step, e.kind, e.joint, _noise_free(e.detail)) for e in reference.events
    ]
    assert [s.iterations for s in fast.steps] == [s.iterations for s in reference.steps]
    assert [s.solver_status for s in fast.steps] == [s.solver_status for s in reference.steps]
    assert (
        np.abs(
            np.array([s.weights for s in fast.steps])
            - np.array([s.weights for s in reference.steps])
        ).max(initial=0.0)
        <= 1e-9
    )


def _compare(boom, q0, path, method, formulation, counts, **options):
    """The kernel plan and its share of kernel-planned targets, checked against the reference."""
    counts[:] = [0, 0]
    fast = _plan(boom, q0, path, method, formulation, True, **options)
    share = counts[0] / max(counts[1], 1)
    reference = _plan(boom, q0, path, method, formulation, False, **options)
    _same_plan(fast, reference)
    return fast, share


@pytest.mark.parametrize("number", [3, 4, 5, 6])
@pytest.mark.parametrize(("method", "formulation"), BASELINES, ids=str)
def test_paper_cases_equal_the_python_path(number, method, formulation, counts):
    boom = boomplan.paper_boom()
    case = CASES[number]
    q0, path = case.start(boom), case.path(boom)
    _, share = _compare(boom, q0, path, method, formulation, counts)
    assert share >= 0.9  # the kernel planned (nearly) every target


@pytest.mark.parametrize(("method", "formulation"), BASELINES[:3], ids=str)
def test_limit_start_moves_equal_the_python_path(method, formulation, counts):
    # Random poses with some joints on a limit, 2 m lines in random directions: saturating
    # steps, held joints (WLN), targets out of reach (their last target is Python's).
    boom = boomplan.paper_boom()
    planned = total = saturating = 0
    for q0, path in limit_start_moves(boom)[:10]:
        fast, _ = _compare(boom, q0, path, method, formulation, counts)
        planned += counts[0]
        total += counts[1]
        saturating += sum(e.kind == EventKind.SATURATION for e in fast.events)
    assert total > 0 and planned >= 0.8 * total
    assert saturating > 0  # the saturation passes (§4.2's rule; SNS's) ran in the kernel


def test_wln_kernel_box_is_the_policys_bounds():
    # The box the kernel computes from kernel_box (lb = max(min(room_lower − q, 0),
    # mask_lower), ...) is AllJointsPolicy.bounds, bit for bit, with and without held joints.
    from boomplan.methods.baselines import WLNSettings

    boom = boomplan.paper_boom()
    rng = np.random.default_rng(4)
    policy = WLNPolicy(boom, WLNSettings())
    held = 0
    for trial in range(20):
        q = rng.uniform(boom.lower, boom.upper)
        if trial % 2:  # some joints on a limit: WLN holds those it pushes further
            on = rng.random(boom.nq) < 0.5
            q[on] = np.where(rng.random(int(on.sum())) < 0.5, boom.lower[on], boom.upper[on])
        policy.growing = rng.random(boom.nq) < 0.5
        policy.begin_target(1, q)
        box = policy.kernel_box()
        assert box is not None and box.held == bool(policy._held.any())
        held += box.held
        for x in (q, rng.uniform(boom.lower, boom.upper)):
            lower = np.minimum(box.room_lower - x, 0.0)
            upper = np.maximum(box.room_upper - x, 0.0)
            if box.held:
                lower, upper = np.maximum(lower, box.mask_lower), np.minimum(upper, box.mask_upper)
            expected = policy.bounds(x)
            assert lower.tobytes() == expected[0].tobytes()
            assert upper.tobytes() == expected[1].tobytes()
        assert np.array_equal(box.weights, policy.step_weights)
    assert 0 < held < 20  # both kinds of box were compared


@pytest.mark.parametrize("formulation", ["closed-form", "qp"])
def test_held_joints_plan_in_the_kernel(formulation, monkeypatch):
    # Starts with joints on the limits WLN's weights push them to: those joints are held
    # (the WorkingMaskLimit part of the box), and the kernel plans such targets too.
    boom = boomplan.paper_boom()
    held = [0, 0]  # [kernel-planned, all] targets with a held joint
    original = planner_module.kernel_reach

    def counted(boom, policy, *args, **kwargs):
        answer = original(boom, policy, *args, **kwargs)
        on = kernel_module.kernel_available()
        if on and isinstance(policy, WLNPolicy) and policy._held.any():
            held[1] += 1
            held[0] += answer is not None
        return answer

    monkeypatch.setattr(planner_module, "kernel_reach", counted)
    tally = [0, 0]
    for q0, path in limit_start_moves(boom)[:10]:
        _compare(boom, q0, path, "wln", formulation, tally)
    assert held[1] > 0 and held[0] >= 0.8 * held[1]


class _SubclassedWLN(WLNPolicy):
    def bounds(self, q):
        return super().bounds(q)


def _wrap(function):
    def wrapped(*args, **kwargs):
        return function(*args, **kwargs)

    return wrapped


@pytest.mark.parametrize(
    ("patch", "method", "formulation"),
    [
        ("subclass", "wln", "closed-form"),
        ("class-bounds", "wln", "closed-form"),
        ("class-bounds", "sns", "sns"),
        ("policy-build", "wln", "qp"),
        ("class-build", "minke", "closed-form"),
        ("mass-matrix", "minke", "qp"),
    ],
)
def test_a_patched_hook_falls_back_to_python(patch, method, formulation, monkeypatch):
    # A hook overridden by a subclass, patched on the class or on the policy, or MinKE's
    # mass matrix replaced: the kernel could not reproduce the problems, so every target
    # is Python's (each patch calls the original: the plan itself is the same).

    boom = boomplan.paper_boom()
    case = CASES[4]
    q0, path = case.start(boom), case.path(boom)
    if patch == "subclass":
        made = _policy_of(planner_module.make_policy, WLNPolicy, _SubclassedWLN)
        monkeypatch.setattr(planner_module, "make_policy", made)
    elif patch == "class-bounds":
        monkeypatch.setattr(AllJointsPolicy, "bounds", _wrap(AllJointsPolicy.bounds))
    elif patch == "policy-build":
        monkeypatch.setattr(
            planner_module, "make_policy", _policy_of(planner_module.make_policy, WLNPolicy, None)
        )
    elif patch == "class-build":
        monkeypatch.setattr(MinKEPolicy, "build_problem", _wrap(MinKEPolicy.build_problem))
    else:
        monkeypatch.setattr(baselines, "scaled_mass_matrix", _wrap(baselines.scaled_mass_matrix))
    python = []
    original = planner_module.reach_target

    def counted(*args, **kwargs):
        python.append(1)
        return original(*args, **kwargs)

    monkeypatch.setattr(planner_module, "reach_target", counted)
    result = boomplan.plan(boom, q0, path, method, formulation)
    assert result.ok and len(python) == path.n_steps
    monkeypatch.undo()
    assert np.abs(result.q - boomplan.plan(boom, q0, path, method, formulation).q).max() <= 1e-10


def _policy_of(make_policy, kind, subclass):
    """make_policy whose ``kind`` policies are ``subclass`` ones (None: the policy with its
    build_problem wrapped on the instance)."""

    def made(*args, **kwargs):
        policy = make_policy(*args, **kwargs)
        if type(policy) is not kind:
            return policy
        if subclass is None:
            policy.build_problem = _wrap(policy.build_problem)
            return policy
        policy.__class__ = subclass
        return policy

    return made


def test_a_plain_policy_offers_its_box():
    boom = boomplan.paper_boom()
    q0 = CASES[3].start(boom)
    for policy in (
        WLNPolicy(boom, baselines.WLNSettings()),
        baselines.SNSPolicy(boom, baselines.SNSSettings()),
    ):
        policy.begin_target(1, q0)
        assert policy.kernel_box() is not None
    minke = MinKEPolicy(boom, baselines.MinKESettings())
    minke.begin_target(1, q0)
    assert minke.kernel_box() is None and minke.kernel_mass() is not None
    # SNS with a step limit: a limit the kernel's box does not have.
    limited = baselines.SNSPolicy(boom, baselines.SNSSettings(step_limit=0.01))
    limited.begin_target(1, q0)
    assert limited.kernel_box() is None


def test_the_kernels_mass_matrix_is_crba():
    # The inertias given to the kernel's model (inertia_parts) are those CRBA reads: one
    # Newton step of the kernel's MinKE mode towards a target 10 µm away equals the minimum
    # kinetic energy step M⁻¹Jᵀ(JM⁻¹Jᵀ)⁻¹e from BoomModel.mass_matrix (Python's CRBA)
    # and numpy's dense solves.
    boom = boomplan.paper_boom()
    native = kernel_module._native
    kernel = kernel_module.new_kernel(boom)
    rng = np.random.default_rng(9)
    free = np.full(boom.nq, np.inf)
    for _ in range(5):
        q = rng.uniform(boom.lower + 0.2, boom.upper - 0.2)
        tip, J = boom.tip_kinematics(q)
        error = rng.normal(size=3)
        error *= 1e-5 / np.linalg.norm(error)
        answer = kernel.reach(
            q, tip + error, np.ones(boom.nq), boom.lower, boom.upper, -free, free, -free, free,
            False, False, boom.lower, boom.upper, 1e-9, 1, 1.0, 1e12,
            native.STEP_WLN | native.WEIGHTS_MASS,
        )  # fmt: skip
        assert answer[0] and answer[2] == 1
        M = boom.mass_matrix(q)
        M_inv_Jt = np.linalg.solve(M, J.T)
        expected = M_inv_Jt @ np.linalg.solve(J @ M_inv_Jt, error)
        assert np.abs((answer[1] - q) - expected).max() <= 1e-14
        # Not the unit-weight step: the mass matrix made a difference.
        assert np.abs(np.linalg.pinv(J) @ error - expected).max() > 1e-7


def test_sns_task_scaling_stays_pythons(counts):
    # Limit-start moves 4 and 14 end out of reach: SNS scales steps (task scale s < 1)
    # there. Those targets are Python's (the kernel defers them), with the task_scaling
    # events and messages of the Python path; the rest of each plan is the kernel's.
    boom = boomplan.paper_boom()
    moves = limit_start_moves(boom)
    for index in (4, 14):
        q0, path = moves[index]
        fast, _ = _compare(boom, q0, path, "sns", "sns", counts)
        scaling = [e for e in fast.events if e.kind == EventKind.TASK_SCALING]
        assert fast.status == "infeasible" and scaling
        assert counts[0] < counts[1]  # the scaled target was deferred
        assert counts[0] >= 1 or len(fast.steps) == 0

"""The compiled Newton kernel: :func:`~boomplan.planning.newton.reach_target` below Python.

For the default QP backend (``"daqp-native"``) and the closed form ``"wln"``, with
the paper's policies, the Newton iterations of one sub-trajectory (eqs. (6)–(7)
with the step of eq. (10)) run in ``boomplan._newton_kernel``, a C++ extension
built with the package (nanobind + scikit-build-core): Pinocchio's C++ forward kinematics and frame
Jacobian, DAQP's C solver (vendored, ``third_party/daqp``) kept alive and
warm-started as :class:`~boomplan.solvers.persistent.DAQPBackend` does, and the
cheap checks of :func:`~boomplan.step.problem.check_solution` (equality residual,
bounds, stationarity with DAQP's multipliers); for the closed form, the weighted
least-norm step W⁻¹Jᵀ(JW⁻¹Jᵀ)⁻¹e of the free joints, with the saturation rule of §4.2
(a joint whose step leaves its bounds is held at the bound and the rest re-solved, as
:meth:`~boomplan.solvers.closed_form.ClosedFormSolver.solve` does; the held joints are
returned, so the plan's saturation events are the Python path's). Python keeps the
policy (weights, bounds, switching), events, diagnostics and callbacks;
:mod:`boomplan.planning.kernel_run` also runs the policy's routine part in the kernel,
planning runs of sub-trajectories with these same Newton loops.

The baselines (:mod:`boomplan.methods.baselines`) are planned per target too: WLN and
SNS from :meth:`~boomplan.methods.baselines.AllJointsPolicy.kernel_box` (a
:class:`~boomplan.methods.paper.KernelBox`), SNS's step (:class:`~boomplan.solvers.sns.
SNSStepSolver`, its passes and critical-joint rule) in C++ where no step needs a task
scale s < 1 (a target that does is deferred: its ``task_scaling`` event and messages stay
Python's); MinKE from :meth:`~boomplan.methods.baselines.MinKEPolicy.kernel_mass`, the
kernel evaluating W = M(θ)/max M_ii by CRBA at every Newton iteration (the bodies'
inertias are given to the kernel's model, :func:`inertia_parts`), with the closed form's
dense-W step or the QP with a dense H.

awni-smooth (:class:`~boomplan.methods.smooth.SmoothPolicy`, QP only) is planned per
target (``NewtonKernel.reach_smooth``) from what
:meth:`~boomplan.methods.smooth.SmoothPolicy.kernel_smooth` gives: AWNI's box, the rate
box and the dense smoothness term; a rate box its quick test (``_fits``) cannot show
feasible is deferred, so the widening LP and its events stay Python's. Its runs of
sub-trajectories: :class:`~boomplan.planning.kernel_run.SmoothKernelRunner`.

:func:`kernel_dynamics` gives :func:`boomplan.metrics.evaluate` (and the timed
evaluation) the CRBA diagonals and RNEA torques of all of a plan's sub-trajectories in
one call, Pinocchio's own to the bit.

The kernel only handles the plain case: whenever anything is doubtful (a
Jacobian that may be singular, DAQP finding nothing, a failed check, a step
above ``max_step``, divergence, the iteration cap) it defers, and the Python path
(:func:`~boomplan.planning.newton.reach_target`, the reference) redoes the
target from its start, with its full checks and messages. So plans are those of
the Python path (the tests compare them), only faster.

Switches: ``BOOMPLAN_KERNEL=0`` in the environment turns it off (or
``DAQPBackend(kernel=False)`` as ``step_solver=``), ``BOOMPLAN_KERNEL=qp`` keeps it
for the QP step only (see :func:`kernel_available`); without the compiled extension
(a source tree on ``PYTHONPATH`` that was never built) the Python path runs.
"""

from __future__ import annotations

import contextlib
import math
import os
import threading
import weakref
from collections.abc import Iterator
from typing import Any

import numpy as np

from boomplan.model.boom import BoomModel
from boomplan.planning.newton import ProblemBuilder, TargetOutcome
from boomplan.solvers.closed_form import ClosedFormSolver
from boomplan.solvers.sns import SNSStepSolver
from boomplan.step.problem import StepSolver, StepStatus

__all__ = [
    "KERNEL_ENV",
    "inertia_parts",
    "kernel_available",
    "kernel_dynamics",
    "kernel_model",
    "kernel_reach",
    "kernel_workspace",
    "model_parts",
    "new_kernel",
]

#: Environment variable that turns the kernel off ("0", "off", "false", "no").
KERNEL_ENV = "BOOMPLAN_KERNEL"

#: Pinocchio joint types the kernel builds (code of ``build_model``).
_JOINT_KINDS = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2}
_UNALIGNED = "JointModelRevoluteUnaligned"

try:  # the extension is built by `pip install .`; a bare source tree has none
    import boomplan._newton_kernel as _native
except ImportError:  # pragma: no cover - depends on the installation
    _native = None

_models: weakref.WeakKeyDictionary[BoomModel, Any] = weakref.WeakKeyDictionary()
_models_lock = threading.Lock()
_UNSUPPORTED = object()
#: The gravity of the kernel's models (Pinocchio's default), m/s²: RNEA's there.
_KERNEL_GRAVITY = np.array([0.0, 0.0, -9.81])
#: This thread's kernel workspaces of the closed form, by boom.
_per_thread = threading.local()


def kernel_available(closed_form: bool = False) -> bool:
    """True when the compiled kernel is importable and :data:`KERNEL_ENV` lets it run.

    ``BOOMPLAN_KERNEL`` unset (or "1", "all"): the QP step (daqp-native) and the
    closed form "wln"; "qp": the QP step only; "0" / "off": neither. The closed
    form's 3 × 3 solve rounds differently from NumPy's BLAS and LAPACK: plans agree
    with the Python path to ~1e-15 rad, and residual figures in their last digits
    (tests/data/PINS.md, 2026-12-16); "qp" gives the Python path's rounding back.
    """
    if _native is None:
        return False
    setting = os.environ.get(KERNEL_ENV, "1").strip().lower()
    if setting in ("0", "off", "false", "no"):
        return False
    return not (closed_form and setting == "qp")


def model_parts(boom: BoomModel) -> tuple | None:
    """The arguments of the kernels' ``build_model`` for ``boom`` (its chain of revolute
    joints: parents, kinds, axes, placements, limits, the tip frame), or None if it has
    other joint types. The compiled control step builds its model from the same parts."""
    model = boom.pinocchio_model
    n = model.njoints - 1
    if model.nq != n or model.nv != n:
        return None
    kinds, axes, placements = [], np.zeros((n, 3)), np.zeros((4 * n, 4))
    for i in range(1, model.njoints):
        joint = model.joints[i]
        name = joint.shortname()
        if name in _JOINT_KINDS:
            kinds.append(_JOINT_KINDS[name])
        elif name == _UNALIGNED:
            kinds.append(3)
            axes[i - 1] = np.asarray(joint.extract().axis, dtype=float)
        else:
            return None
        if joint.idx_q != i - 1 or joint.idx_v != i - 1:
            return None
        placements[4 * (i - 1) : 4 * i] = model.jointPlacements[i].homogeneous
    frame = model.frames[model.getFrameId(boom.tip_frame)]
    return (
        [int(model.parents[i]) for i in range(1, model.njoints)],
        kinds,
        axes,
        placements,
        np.ascontiguousarray(boom.lower),
        np.ascontiguousarray(boom.upper),
        int(frame.parentJoint),
        np.ascontiguousarray(frame.placement.homogeneous),
    )


def inertia_parts(boom: BoomModel) -> tuple:
    """The arguments of the kernel's ``set_inertias`` after the model: per joint the mass of
    its body, kg, (n,), its lever (centre of mass in the joint frame), m, (n, 3), its rotational
    inertia about the centre of mass, kg·m², 3 × 3 per joint stacked (3n, 3), and the
    joints' armature (n,): what CRBA reads (:meth:`BoomModel.mass_matrix`)."""
    model = boom.pinocchio_model
    bodies = [model.inertias[i] for i in range(1, model.njoints)]
    return (
        np.array([body.mass for body in bodies], dtype=float),
        np.array([body.lever for body in bodies], dtype=float).reshape(-1, 3),
        np.ascontiguousarray(np.vstack([body.inertia for body in bodies]), dtype=float),
        np.ascontiguousarray(model.armature, dtype=float),
    )


def _build(boom: BoomModel) -> Any:
    """The kernel's copy of ``boom``'s Pinocchio model, or None if it has other joint types."""
    assert _native is not None
    parts = model_parts(boom)
    if parts is None:
        return None
    model = _native.build_model(*parts)
    if hasattr(_native, "set_inertias"):  # an older extension: MinKE stays Python's
        _native.set_inertias(model, *inertia_parts(boom))
    return model


def kernel_model(boom: BoomModel) -> Any:
    """The kernel's model of ``boom`` (built once per boom, read only, shared), or None."""
    if _native is None:
        return None
    with _models_lock:
        model = _models.get(boom)
        if model is None:
            built = _build(boom)
            model = _models[boom] = _UNSUPPORTED if built is None else built
    return None if model is _UNSUPPORTED else model


def kernel_dynamics(
    boom: BoomModel, q: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray
) -> tuple[np.ndarray, np.ndarray] | None:
    """The diagonal of M(q) by CRBA, kg·m², and the RNEA torques, N·m, at K states,
    (K, nq) each, in one compiled call: what ``boom.mass_matrix_diagonals(q)`` and
    ``boom.joint_torques_many(q, velocity, acceleration)`` give row by row (the tests
    compare them to the bit), in ~0.5 ms for a 100-step plan of the paper's boom against
    ~1.2 ms for the two Pinocchio calls per row from Python (2026-12-17):
    :func:`boomplan.metrics.evaluate` reads both for every plan, and a sweep evaluates
    each of its plans.

    ``q``, ``velocity`` and ``acceleration`` are (K, nq) arrays, rad, rad/s, rad/s², checked
    as those methods check them (InvalidInputError for a non-finite entry or a wrong shape:
    the compiled rows would give NaN for NaN). None where the kernel does not apply: no compiled
    extension (or an older one), ``BOOMPLAN_KERNEL`` off, joints other than revolute, or
    a model whose gravity is not Pinocchio's default that the kernel's models keep.
    """
    if not kernel_available() or not hasattr(_native, "dynamics_rows"):
        return None
    model = kernel_model(boom)
    gravity = boom.pinocchio_model.gravity
    if (
        model is None
        or not np.array_equal(gravity.linear, _KERNEL_GRAVITY)
        or np.any(gravity.angular)
    ):
        return None
    # Finite float copies of one (K, nq) shape, C-contiguous, or the Python rows' error.
    rows = boom._state_rows(("q", q), ("velocity", velocity), ("acceleration", acceleration))
    return _native.dynamics_rows(model, *rows)  # type: ignore[no-any-return]


def new_kernel(boom: BoomModel) -> Any:
    """A kernel workspace for ``boom`` (its own Pinocchio Data and DAQP workspace), or None.

    A workspace serves one plan (one thread) at a time; the model behind it is shared.
    """
    model = kernel_model(boom)
    return None if model is None else _native.NewtonKernel(model)


def kernel_workspace(solver: object, boom: BoomModel) -> tuple[Any, int]:
    """(kernel workspace, step mode) for ``solver`` on ``boom``; (None, 0) where none applies.

    The QP step: :class:`~boomplan.solvers.persistent.DAQPBackend` gives its own
    workspace (DAQP's warm start is per solver, and each plan starts it cold). The
    closed form ``"wln"`` keeps no state between steps, and one solver object may
    serve several threads: its workspace is this thread's.
    """
    kernel_of = getattr(solver, "newton_kernel", None)
    if kernel_of is not None:
        return kernel_of(boom), _native.STEP_QP if _native is not None else 0
    if type(solver) is ClosedFormSolver and solver.name == "wln" and kernel_available(True):
        return _thread_kernel(boom), _native.STEP_WLN  # type: ignore[union-attr]
    if (
        type(solver) is SNSStepSolver
        and hasattr(_native, "STEP_SNS")  # an extension built before it had SNS's step
        and kernel_available(True)
    ):
        return _thread_kernel(boom), _native.STEP_SNS  # type: ignore[union-attr]
    return None, 0


def _thread_kernel(boom: BoomModel) -> Any:
    """This thread's kernel workspace for ``boom`` (for the steps that keep no state)."""
    kernels = getattr(_per_thread, "kernels", None)
    if kernels is None:
        kernels = _per_thread.kernels = weakref.WeakKeyDictionary()
    if boom not in kernels:
        kernels[boom] = new_kernel(boom)
    return kernels[boom]


@contextlib.contextmanager
def claimed(solver: object) -> Iterator[None]:
    """Hold a persistent solver for one kernel call: one plan at a time per solver, as its
    own solve does (SolverInUseError from ``_claim`` otherwise); other solvers: nothing."""
    claim = getattr(solver, "_claim", None)
    if claim is None:
        yield
        return
    claim()
    try:
        yield
    finally:
        solver._in_use.release()  # type: ignore[attr-defined]


def kernel_reach(
    boom: BoomModel,
    policy: object,
    build: ProblemBuilder,
    solver: StepSolver,
    q: np.ndarray,
    target: np.ndarray,
    tolerance: float,
    max_iterations: int,
    max_step: float,
) -> TargetOutcome | None:
    """The Newton iterations of one target in the kernel, or None (run the Python path).

    None when the kernel does not apply (a solver other than daqp-native with
    boomplan's settings or the closed form "wln", another policy or builder, a boom
    of other joint types) or when it deferred. Arguments are
    those of :func:`~boomplan.planning.newton.reach_target`; ``policy`` must be
    the one whose ``build_problem`` is ``build``.
    """
    if build != getattr(policy, "build_problem", None):
        return None
    kernel_smooth = getattr(policy, "kernel_smooth", None)
    if kernel_smooth is not None:
        return _smooth_reach(
            boom, kernel_smooth, solver, q, target, tolerance, max_iterations, max_step
        )
    kernel_box = getattr(policy, "kernel_box", None)
    kernel_mass = getattr(policy, "kernel_mass", None)
    if kernel_box is None and kernel_mass is None:
        return None
    kernel, mode = kernel_workspace(solver, boom)
    if kernel is None:
        return None
    box = kernel_box() if kernel_box is not None else None
    if box is None and kernel_mass is not None:
        # MinKE: W = M(θ) at every iteration (closed form "wln" or QP; not SNS's step).
        if not hasattr(_native, "WEIGHTS_MASS") or mode == getattr(_native, "STEP_SNS", -1):
            return None
        box = kernel_mass()
        mode |= _native.WEIGHTS_MASS  # type: ignore[union-attr]
    if box is None:
        return None
    with claimed(solver):
        answer = kernel.reach(
            q, target, *box, boom.lower, boom.upper, tolerance, max_iterations, max_step,
            float(getattr(solver, "max_condition", math.inf)), mode,
        )  # fmt: skip
    return _outcome(answer)


def _outcome(answer: tuple) -> TargetOutcome | None:
    """The kernel's answer for one target as a TargetOutcome (None: it deferred)."""
    reached, q_new, iterations, residual, tip, solve_time = answer[:6]
    if not reached:
        return None
    # The joints the closed form held at a bound; an extension built before the kernel had
    # the saturation rule answers 7 items (it deferred every saturating step to Python).
    saturated = set(answer[7]) if len(answer) > 7 else set()
    return TargetOutcome(
        True, q_new, iterations, residual, StepStatus.SOLVED, "", solve_time, saturated, [], tip
    )


def _smooth_reach(
    boom: BoomModel,
    kernel_smooth: Any,
    solver: StepSolver,
    q: np.ndarray,
    target: np.ndarray,
    tolerance: float,
    max_iterations: int,
    max_step: float,
) -> TargetOutcome | None:
    """:func:`kernel_reach` for awni-smooth (:meth:`~boomplan.methods.smooth.SmoothPolicy.
    kernel_smooth`): the QP step only (daqp-native with boomplan's settings), AWNI's
    problem at the first sub-trajectory, from the second the rate box and the smoothness term.
    None where the kernel does not apply or deferred (a rate box its quick test cannot
    show feasible among the reasons: Python's widening LP decides)."""
    kernel, mode = kernel_workspace(solver, boom)
    if kernel is None or _native is None or mode != _native.STEP_QP:
        return None
    if not hasattr(kernel, "reach_smooth"):
        return None  # an extension built before the kernel had awni-smooth's step
    smooth = kernel_smooth()
    if smooth is None:
        return None
    box = smooth.box
    with claimed(solver):
        condition = float(getattr(solver, "max_condition", math.inf))
        if not smooth.rated:
            answer = kernel.reach(
                q, target, *box, boom.lower, boom.upper, tolerance, max_iterations, max_step,
                condition, mode,
            )  # fmt: skip
        else:
            inertia = _NO_INERTIA if smooth.inertia is None else smooth.inertia
            answer = kernel.reach_smooth(
                q, target, *box, smooth.previous, smooth.rate, inertia, boom.lower,
                boom.upper, tolerance, max_iterations, max_step, condition,
            )  # fmt: skip
    return _outcome(answer)


#: reach_smooth's ``inertia`` without the smoothness term.
_NO_INERTIA = np.zeros((0, 0))

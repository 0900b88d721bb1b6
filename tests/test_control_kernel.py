"""The compiled control step (boomplan.control.kernel) against the Python path, cycle by cycle.

The Python path is the reference: with ``BOOMPLAN_KERNEL=0`` every cycle runs in
Python; by default the plain cycles run in ``boomplan._control_kernel``. Both
replay the same sessions, and every cycle's q, q̇, acceleration, tip velocity,
scale, status, reason, working set and events must agree (to DAQP's tolerance:
the QPs are strictly convex, so their answers are unique).
"""

from __future__ import annotations

import importlib
import math
import sys
from pathlib import Path

import numpy as np
import pytest

import boomplan
from boomplan.control.kernel import control_kernel_available
from boomplan.planning.kernel import KERNEL_ENV

pytestmark = pytest.mark.skipif(
    not control_kernel_available(), reason="the compiled control step is not built (or is off)"
)

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"

#: Largest difference allowed between the two paths (rad, rad/s, m/s).
AGREE = 1e-10


@pytest.fixture(scope="module")
def bench():
    sys.path.insert(0, str(BENCHMARKS))
    try:
        yield importlib.import_module("teleop")
    finally:
        sys.path.remove(str(BENCHMARKS))


def _replay(make, commands, monkeypatch, compiled: bool):
    with monkeypatch.context() as patch:
        if not compiled:
            patch.setenv(KERNEL_ENV, "0")
        controller = make()
    assert controller.compiled is compiled
    return controller, [controller.step(v) for v in commands]


def _compare(python_steps, compiled_steps) -> None:
    assert len(python_steps) == len(compiled_steps)
    for k, (a, b) in enumerate(zip(python_steps, compiled_steps, strict=True)):
        where = f"cycle {k}"
        assert a.status is b.status, (where, a.status, b.status, a.reason, b.reason)
        assert a.working == b.working, where
        assert a.events == b.events, where
        assert a.reason == b.reason, where
        assert a.move == b.move, where
        for name in ("q", "velocity", "acceleration", "tip_velocity", "target"):
            diff = float(np.abs(getattr(a, name) - getattr(b, name)).max())
            assert diff <= AGREE * (100.0 if name == "acceleration" else 1.0), (where, name, diff)
        assert abs(a.scale - b.scale) <= AGREE, where
        assert abs(a.flow - b.flow) <= AGREE, where
        assert a.time == b.time, where


def test_the_benchmark_session_equals_the_python_path(bench, monkeypatch):
    """The whole 60 s session of benchmarks/teleop.py (wall, pump budget, limits)."""
    boom = boomplan.paper_boom()
    _times, commands = bench.session()
    _, python_steps = _replay(lambda: bench.controller(boom), commands, monkeypatch, False)
    controller, compiled_steps = _replay(
        lambda: bench.controller(boom), commands, monkeypatch, True
    )
    _compare(python_steps, compiled_steps)
    kernel = controller._compiled
    # Most cycles ran compiled (the rest: phase changes, coal refreshes, limited scales).
    assert kernel.cycles > kernel.fallbacks, (kernel.cycles, kernel.fallbacks)


@pytest.mark.parametrize(
    "options",
    [
        {"method": "wni", "tip_speed_cap": "asme", "pump_flow": math.inf},
        {"method": "ni", "singularity": None, "max_working": None},
        {"tip_speed_cap": "asme", "obstacles": (), "ramp_time": 1.0},
    ],
)
def test_other_settings_equal_the_python_path(bench, monkeypatch, options):
    """Other methods, the ASME cap, no budget, no obstacles: 20 s of the session."""
    boom = boomplan.paper_boom()
    _times, commands = bench.session(20.0)
    options = dict(options)
    obstacles = options.pop("obstacles", bench.wall())

    def make():
        return boomplan.TipController(
            boom, bench.start_pose(boom), obstacles=obstacles, clearance=0.5, **options
        )

    _, python_steps = _replay(make, commands, monkeypatch, False)
    controller, compiled_steps = _replay(make, commands, monkeypatch, True)
    _compare(python_steps, compiled_steps)
    assert controller._compiled.cycles > 0


def test_without_the_extension_the_python_path_runs(bench, monkeypatch):
    """A source tree without the build (no boomplan._control_kernel): every cycle in Python."""
    import boomplan.control.kernel as compiled

    monkeypatch.setattr(compiled, "_native", None)
    assert not compiled.control_kernel_available()
    boom = boomplan.paper_boom()
    controller = bench.controller(boom)
    assert not controller.compiled
    _times, commands = bench.session(2.0)
    for v in commands:
        controller.step(v)
    assert controller.cycle_counts == (0, len(commands))


def test_wrong_sizes_are_refused_by_the_kernel(bench):
    """Regression (review 3, F6): the kernel's bind, load_rules, load_rows and cycle read
    their arrays as n long (n joints, 3 for a velocity) unchecked; a wrong size must raise
    ValueError and leave the kernel as it was, not read or write out of bounds."""
    boom = boomplan.paper_boom()
    controller = bench.controller(boom)  # the wall: obstacle rows
    controller.step([0.0, 0.0, 0.2])
    kernel = controller._compiled
    native, n = kernel._native, boom.nq
    short, zero3 = np.zeros(n - 1), np.zeros(3)
    cycle_args = [zero3, controller._q, controller._qd, zero3, zero3]
    for at, bad in ((0, np.zeros(2)), (1, short), (2, np.zeros(n + 1)), (3, short), (4, short)):
        args = list(cycle_args)
        args[at] = bad
        with pytest.raises(ValueError, match="control kernel"):
            native.cycle(*args, 0.0, 0.0, 1.0, 0)
    buffers = [kernel.q, kernel.qd, kernel.acc, kernel.tip, controller._target, controller._J,
               controller._lo, controller._hi, controller.rules.weights, kernel.reason]  # fmt: skip
    for at in range(len(buffers)):
        args = list(buffers)
        args[at] = np.zeros((3, n + 1)) if at == 5 else np.zeros(args[at].shape[0] + 1)
        with pytest.raises(ValueError, match="control kernel"):
            native.bind(*args)
    rules = controller.rules
    with pytest.raises(ValueError, match="working must have length"):
        native.load_rules(
            {**_rules_dict(kernel, controller), "working": rules.working[:-1].astype(float)}
        )
    damper = controller._damper
    assert damper is not None and damper._q_ref is not None
    good_rows = _rows_dict(controller)
    for key, bad in (
        ("q_ref", short),
        ("points_ref", good_rows["points_ref"][:-1]),
        ("distance_ref", np.zeros(good_rows["distance_ref"].size + 1)),
        ("covered", good_rows["covered"][:-1]),
        ("watch", [len(boom.section_frames.joint_ids) + 5]),
    ):
        with pytest.raises(ValueError, match="control kernel"):
            native.load_rows({**good_rows, key: bad})
    # Nothing was changed: the session goes on as the Python path runs it.
    for _ in range(50):
        assert controller.step([0.0, 0.0, 0.2]).status is not None
    assert kernel.cycles > 0


def _rules_dict(kernel, controller) -> dict:
    """The dict CompiledStep._load_rules passes (captured from it)."""
    captured: dict = {}

    class Native:
        def load_rules(self, d):
            captured.update(d)

    real, kernel._native = kernel._native, Native()
    try:
        kernel._load_rules(controller)
    finally:
        kernel._native = real
    return captured


def _rows_dict(controller) -> dict:
    """The dict CompiledStep._load_rows passes (captured from it)."""
    kernel, captured = controller._compiled, {}

    class Native:
        def load_rows(self, d):
            captured.update(d)

    real, kernel._native = kernel._native, Native()
    measured = kernel._measured
    try:
        kernel._load_rows(controller)
    finally:
        kernel._native, kernel._measured = real, measured
    return captured

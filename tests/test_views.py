"""plot_plan and animate (issue 17): images of the right size and frame count, written
atomically, without touching matplotlib's global state; the report without matplotlib."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import boomplan
from boomplan.cli import main
from boomplan.errors import BoomplanError, InvalidInputError
from boomplan.paper.cases import paper_case

matplotlib = pytest.importorskip("matplotlib", reason="matplotlib is not installed")
Image = pytest.importorskip("PIL.Image", reason="Pillow is not installed")


@pytest.fixture(scope="module")
def short_plan(boom):
    """Case 3's start, 1 m along +X: 10 sub-trajectories."""
    case = paper_case(3)
    q0 = case.start(boom)
    path = boomplan.line(boom.tip_position(q0), delta=[1.0, 0, 0], step=0.1)
    return boomplan.plan(boom, q0, path, method="awni", formulation="qp")


@pytest.fixture(scope="module")
def partial_plan(boom):
    """A move far beyond the boom's reach (59 m boom, tip at 28 m, 60 m more): it stops."""
    q0 = paper_case(3).start(boom)
    path = boomplan.line(boom.tip_position(q0), delta=[60.0, 0, 0], step=2.0)
    result = boomplan.plan(boom, q0, path, method="wni", formulation="closed-form")
    assert not result.ok and 0 < result.completed_steps < result.n_targets
    return result


@pytest.fixture
def global_state():
    """matplotlib's backend and pyplot's figures, the same before and after the test."""
    import matplotlib.pyplot as plt

    before = (matplotlib.get_backend(), plt.get_fignums(), dict(matplotlib.rcParams))
    yield
    assert matplotlib.get_backend() == before[0]
    assert plt.get_fignums() == before[1]
    assert dict(matplotlib.rcParams) == before[2]


def _png_size(path) -> tuple[int, int]:
    with Image.open(path) as image:
        assert image.format == "PNG"
        return image.size


def test_plot_plan_writes_a_png_of_the_figure_size(short_plan, tmp_path, global_state):
    from boomplan.views.figure import save_figure

    fig = boomplan.plot_plan(short_plan)
    assert len(fig.axes) == 2  # postures, joint speeds
    save_figure(fig, tmp_path / "plan.png", dpi=50)
    # figsize 12 × 4.8 in at 50 dpi.
    assert _png_size(tmp_path / "plan.png") == (600, 240)
    assert [p.name for p in tmp_path.iterdir()] == ["plan.png"]  # no temp file left


def test_plot_plan_draws_every_metre_and_the_tip_path(short_plan, boom):
    fig = boomplan.plot_plan(short_plan, every=0.5)
    postures = fig.axes[0]
    # 0, 0.5 and 1.0 m: three postures (a line each) and the tip path.
    assert len(postures.lines) == 3 + 1
    tip = postures.lines[-1].get_xydata()
    # The tip line is the planned tip, seen in the boom's vertical plane (slew 0: x, z).
    np.testing.assert_allclose(tip[:, 0], short_plan.tip[:, 0], atol=1e-9)
    np.testing.assert_allclose(tip[:, 1], short_plan.tip[:, 2], atol=1e-9)
    # The posture at 1 m ends at the tip and its sections keep their lengths.
    last = postures.lines[2].get_xydata()
    np.testing.assert_allclose(last[-1], tip[-1], atol=1e-9)
    speeds = fig.axes[1]
    assert len(speeds.lines) >= boom.nq  # one per joint (+ switch markers)


def test_plot_plan_into_the_callers_axes(short_plan):
    from boomplan.views.figure import new_figure

    fig = new_figure()
    left, right = fig.subplots(1, 2)
    assert boomplan.plot_plan(short_plan, ax=(left, right)) is fig
    only = new_figure()
    ax = only.add_subplot()
    assert boomplan.plot_plan(short_plan, ax=ax) is only and len(only.axes) == 1


def test_plot_plan_of_a_partial_plan(partial_plan):
    fig = boomplan.plot_plan(partial_plan)
    tip = fig.axes[0].lines[-1].get_xydata()
    assert len(tip) == partial_plan.completed_steps + 1


def test_plot_plan_rejects_a_bad_spacing(short_plan):
    with pytest.raises(InvalidInputError, match="every"):
        boomplan.plot_plan(short_plan, every=0.0)


def test_animate_writes_one_gif_frame_per_stride(short_plan, tmp_path, global_state):
    path = boomplan.animate(short_plan, tmp_path / "move.gif", stride=3, dpi=40)
    with Image.open(path) as gif:
        assert gif.format == "GIF"
        # Sub-trajectories 0, 3, 6, 9 and the last one, 10.
        assert gif.n_frames == 5
        assert gif.size == (320, 200)  # 8 × 5 in at 40 dpi
    assert [p.name for p in tmp_path.iterdir()] == ["move.gif"]


def test_animate_a_partial_plan(partial_plan, tmp_path):
    m = partial_plan.completed_steps
    path = boomplan.animate(partial_plan, tmp_path / "stop.gif", stride=m, dpi=30)
    with Image.open(path) as gif:
        assert gif.n_frames == 2  # the start and where the plan stopped


def test_animate_refuses_other_suffixes_and_mp4_without_ffmpeg(short_plan, tmp_path, monkeypatch):
    import boomplan.views.animation as film

    with pytest.raises(InvalidInputError, match=r"\.gif or \.mp4"):
        boomplan.animate(short_plan, tmp_path / "move.avi")
    monkeypatch.setattr(film.writers, "is_available", lambda name: False)
    with pytest.raises(BoomplanError, match="ffmpeg"):
        boomplan.animate(short_plan, tmp_path / "move.mp4")
    assert list(tmp_path.iterdir()) == []


def test_import_boomplan_does_not_import_matplotlib():
    code = (
        "import sys, boomplan, boomplan.paper.experiments, boomplan.views; "
        "assert 'matplotlib' not in sys.modules, sorted(m for m in sys.modules if 'matpl' in m)"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_cli_plan_writes_the_plot_and_the_gif(tmp_path, capsys):
    png, gif = tmp_path / "plan.png", tmp_path / "move.gif"
    argv = ["plan", "--case", "3", "--move", "0.2,0,0", "--plot", str(png), "--gif", str(gif)]
    assert main(argv) == 0
    assert _png_size(png) == (1320, 528)  # 12 × 4.8 in at 110 dpi
    with Image.open(gif) as image:
        assert image.n_frames == 3  # the start and 2 sub-trajectories


@pytest.mark.parametrize(
    "flag, name, message",
    [("--plot", "plan.xyz", "suffix must be one of"), ("--gif", "move.avi", r"\.gif or \.mp4")],
)
def test_cli_refuses_a_picture_it_cannot_write_before_planning(
    flag, name, message, tmp_path, capsys
):
    assert main(["plan", "--case", "3", flag, str(tmp_path / name)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""  # refused before planning
    err = captured.err.strip()
    assert err.startswith("boomplan: error:") and "\n" not in err
    assert __import__("re").search(message, err)


def _without_matplotlib(monkeypatch) -> None:
    """Make ``import matplotlib`` fail, as on an install without the plots extra."""
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    for name in ("boomplan.paper.plots", "boomplan.views.figure", "boomplan.views.plot"):
        monkeypatch.delitem(sys.modules, name, raising=False)


def test_reproduce_without_matplotlib_writes_the_report_and_says_so(tmp_path, monkeypatch):
    from boomplan.paper.experiments import TABLE_METHODS, run_reproduction, write_outputs

    repro = run_reproduction((3,), TABLE_METHODS[:2], sweep_cases=(), thresholds_deg=())
    _without_matplotlib(monkeypatch)
    lines: list[str] = []
    write_outputs(repro, tmp_path, figures=True, progress=lines.append)
    notes = [line for line in lines if "matplotlib" in line]
    assert len(notes) == 1 and "no figures" in notes[0] and "boomplan[plots]" in notes[0]
    report = (tmp_path / "REPORT.md").read_text()
    assert "## Table 3" in report and "## Figures" not in report
    assert sorted(p.name for p in tmp_path.iterdir()) == ["REPORT.md"]


def test_views_without_matplotlib_raise_one_clear_error(short_plan, monkeypatch, capsys):
    _without_matplotlib(monkeypatch)
    with pytest.raises(BoomplanError, match=r"boomplan\[plots\]"):
        boomplan.plot_plan(short_plan)
    assert main(["plan", "--case", "3", "--plot", "x.png"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("boomplan: error:") and "boomplan[plots]" in err and "\n" not in err


def test_the_side_view_keeps_the_sections_lengths_on_a_slewed_boom(boom):
    """All of a posture lies in one vertical plane, so seen in it each section keeps its
    3-D length and the tip its height, at any slew angle."""
    from boomplan.postures import joint_points
    from boomplan.views.side_view import side_view

    q0 = boom.q_from_degrees(slew=35, boom=[75, 140, 150, 150, 130, 90])
    path = boomplan.line(boom.tip_position(q0), delta=[-0.3, 0.3, 0.2], step=0.1)
    plan = boomplan.plan(boom, q0, path, method="wni", formulation="closed-form")
    view = side_view(plan)
    for k in range(plan.completed_steps + 1):
        points = joint_points(boom, plan.q[k])
        np.testing.assert_allclose(
            np.linalg.norm(np.diff(view.points[k], axis=0), axis=1),
            np.linalg.norm(np.diff(points, axis=0), axis=1),
            atol=1e-9,
        )
        np.testing.assert_allclose(view.points[k, :, 1], points[:, 2], atol=1e-12)
        # Reach: the horizontal distance of the tip from the slew axis (through the origin).
        assert view.tip[k, 0] == pytest.approx(np.hypot(*points[-1, :2]), abs=1e-9)


def test_an_atomic_write_that_fails_leaves_the_old_file(tmp_path):
    from boomplan.io import atomic_path, atomic_write_text

    target = atomic_write_text(tmp_path / "a.txt", "old")
    with pytest.raises(RuntimeError), atomic_path(target) as temp:
        temp.write_text("half")
        raise RuntimeError("the writer failed")
    assert target.read_text() == "old" and sorted(tmp_path.iterdir()) == [target]
    with pytest.raises(InvalidInputError, match="cannot write"):
        atomic_write_text(tmp_path / "missing" / "b.txt", "x")

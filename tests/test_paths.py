"""Tip paths cut into sub-trajectory targets."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import boomplan


def test_line_is_cut_into_equal_steps():
    path = boomplan.line([28.0, 0.0, 3.7], [10.0, 0.0, 0.0])
    assert path.n_steps == 100
    np.testing.assert_allclose(path.step_lengths, 0.1, atol=1e-12)
    np.testing.assert_allclose(path.points[-1], [38.0, 0.0, 3.7], atol=0)
    assert path.length == pytest.approx(10.0)


def test_last_piece_may_be_shorter():
    path = boomplan.line([0, 0, 0], [0, 0, 1.05], step=0.1)
    assert path.n_steps == 11
    assert path.step_lengths[-1] == pytest.approx(0.05)
    np.testing.assert_allclose(path.step_lengths[:-1], 0.1)


def test_polyline_keeps_its_corners():
    path = boomplan.polyline([[0, 0, 0], [1, 0, 0], [1, 0, 0.55]], step=0.25)
    assert path.corners == (0, 4, 7)
    np.testing.assert_allclose(path.points[4], [1, 0, 0])
    np.testing.assert_allclose(path.points[-1], [1, 0, 0.55])
    assert path.length == pytest.approx(1.55)


@pytest.mark.parametrize(
    ("points", "step"),
    [
        ([[0, 0, 0]], 0.1),
        ([[0, 0, 0], [0, 0, 0]], 0.1),
        ([[0, 0, 0], [1, 0, np.nan]], 0.1),
        ([[0, 0, 0], [1, 0, 0]], 0.0),
        ([[0, 0, 0], [1, 0, 0]], -0.1),
        ([[0, 0], [1, 0]], 0.1),
    ],
)
def test_bad_paths_raise(points, step):
    with pytest.raises(boomplan.InvalidInputError):
        boomplan.polyline(points, step=step)


UP = np.array([0.0, 0.0, 1.0])


@pytest.mark.parametrize("length", [0.0, 1e-13, 1e-12, 5e-12, 1e-11, 3e-10, 9.99e-10])
def test_segments_shorter_than_a_nanometre_are_refused(length):
    # issue 13, defect 5: lengths in [1e-12, 1e-9) m raised IndexError.
    start = np.array([1.0, 2.0, 3.0])
    for build in (
        lambda: boomplan.line(start, [length, 0.0, 0.0]),
        lambda: boomplan.polyline([start, start + UP, start + UP + np.array([0, length, 0])]),
    ):
        with pytest.raises(boomplan.InvalidInputError, match="shortest segment of 1e-09 m"):
            build()


@pytest.mark.parametrize("length", [1e-9, 2e-9, 1e-6])
def test_segments_of_a_nanometre_and_more_end_on_their_vertex(length):
    start = np.array([1.0, 2.0, 3.0])
    end = start + UP + np.array([0.0, length, 0.0])
    path = boomplan.polyline([start, start + UP, end])
    assert np.array_equal(path.points[-1], end)
    assert path.corners[-1] == path.n_steps and path.n_steps == 11


def test_turns_at_every_vertex_of_a_random_polyline():
    """turn_at (computed for the whole path at once) against the angle between the
    segments by atan2(|a × b|, a · b), vertex by vertex; 0 at the two ends."""
    rng = np.random.default_rng(7)
    points = np.cumsum(rng.normal(size=(30, 3)), axis=0)
    path = boomplan.polyline(points, step=10.0)  # long step: each segment one sub-trajectory
    assert path.n_steps == 29
    for c in range(1, path.n_steps):
        a, b = points[c] - points[c - 1], points[c + 1] - points[c]
        expected = np.arctan2(np.linalg.norm(np.cross(a, b)), a @ b)
        assert path.turn_at(c) == pytest.approx(expected, abs=1e-12)
    assert path.turn_at(0) == path.turn_at(path.n_steps) == 0.0
    straight = boomplan.line([0, 0, 0], [5, 0, 0])
    assert all(straight.turn_at(c) == 0.0 for c in range(straight.n_steps + 1))


def test_lengths_and_distances_are_computed_once_and_read_only():
    """A plan reads them after every sub-trajectory: one computation per path, shared,
    so read-only (writing into one would change the path's figures for every reader)."""
    points = np.array([[0.0, 0, 0], [3.0, 4.0, 0], [3.0, 4.0, 12.0]])
    path = boomplan.polyline(points, step=1.0)
    assert path.length == pytest.approx(5.0 + 12.0)
    assert path.distance[-1] == pytest.approx(17.0) and path.distance[0] == 0.0
    np.testing.assert_allclose(np.diff(path.distance), path.step_lengths)
    assert path.distance is path.distance and path.step_lengths is path.step_lengths
    for array in (path.distance, path.step_lengths):
        with pytest.raises(ValueError, match="read-only"):
            array[0] = 1.0


def test_a_pickled_path_stays_read_only_and_sends_no_caches():
    """plan_many sends paths to its workers and plans (with their paths) back: unpickled
    arrays are writeable, so without care a write into an unpickled path's points or
    cached distances changed its length and distances for every later reader (a fresh
    path refuses the write); the cached arrays also doubled the pickle of a 10 m line."""
    import copy
    import pickle

    path = boomplan.line([0.0, 0.0, 0.0], [10.0, 0.0, 0.0])
    bare = len(pickle.dumps(path))
    assert path.length == pytest.approx(10.0) and path.turn_at(3) == 0.0  # caches built
    assert len(pickle.dumps(path)) == bare
    for other in (pickle.loads(pickle.dumps(path)), copy.deepcopy(path), copy.copy(path)):
        for array in (other.points, other.distance, other.step_lengths):
            with pytest.raises(ValueError, match="read-only"):
                array[-1] = 0.0
        assert other.length == pytest.approx(10.0) and other.distance[-1] == pytest.approx(10.0)
        assert np.array_equal(other.points, path.points) and other.corners == path.corners


def test_every_target_is_its_vertex_plus_its_distance_along_the_segment():
    """Row by row, each target is a + d·(b − a)/|b − a| with d = step·k (the segment's
    last: its length), in exactly those floating-point operations: the rows are worked
    out all at once, and must be the numbers the one-row-at-a-time formula gives (the
    paths of the reproduction are pinned bit for bit)."""
    rng = np.random.default_rng(11)
    for _ in range(200):
        vertices = rng.normal(scale=rng.choice([0.3, 5.0, 40.0]), size=(rng.integers(2, 5), 3))
        step = float(rng.choice([0.1, 0.03, rng.uniform(0.01, 1.0)]))
        path = boomplan.polyline(vertices, step=step)
        for i, (a, b) in enumerate(itertools.pairwise(vertices)):
            first, last = path.corners[i], path.corners[i + 1]
            length = float(np.linalg.norm(b - a))
            direction = (b - a) / length
            distances = [step * k for k in range(1, last - first)] + [length]
            expected = np.array([a + d * direction for d in distances])
            assert path.points[first + 1 : last + 1].tobytes() == expected.tobytes()

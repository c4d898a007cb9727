"""Bounded curve algorithms (issue 13): every adaptive loop stops at a documented bound with a
clear error, tolerances below double precision are raised with a warning, overlapping curves come
back as parameter intervals, and SVG path data of any bytes gives lisse's own errors."""
from __future__ import annotations

import numpy as np
import pytest

from lisse import curves as C
from lisse import svg


def test_sample_adaptive_unreachable_tolerance_is_raised_and_bounded():
    c = C.Bezier([[0, 0], [1, 2], [3, 2], [4, 0]])
    with pytest.warns(RuntimeWarning, match="below what double precision resolves"):
        with pytest.raises(ValueError, match="max_samples = 1000000"):
            C.sample_adaptive(c.evaluate, (0, 1), 1e-300)
    with pytest.raises(ValueError, match="max_samples = 500"):
        C.sample_adaptive(c.evaluate, (0, 1), 1e-9, max_samples=500)


def test_sample_adaptive_endless_oscillation_hits_max_depth():
    # sin(1 / (t - 0.3)) oscillates without end near 0.3: no depth is enough there.
    wild = lambda t: np.column_stack([t, np.sin(1 / (t - 0.3))])
    with pytest.raises(ValueError, match="max_depth = 12"):
        C.sample_adaptive(wild, (0, 1), 1e-3, max_depth=12)
    jump = lambda t: np.column_stack([t, (t > 0.3).astype(float)])
    with pytest.raises(ValueError, match="f: expected an"):
        C.sample_adaptive(lambda t: np.zeros((len(t) + 1, 2)), (0, 1), 1e-3)
    with pytest.raises(ValueError, match="tolerance must be > 0"):
        C.sample_adaptive(jump, (0, 1), float("nan"))


def test_flatten_huge_coordinates_does_not_hang():
    path = svg.parse_path("M 0 0 C 1 1e31 2 2 3 3")
    with pytest.warns(RuntimeWarning, match="below what double precision resolves"):
        lines = svg.flatten_path(path, 1e-3)
    assert len(lines) == 1 and len(lines[0]) < C.DEFAULT_MAX_POINTS
    np.testing.assert_array_equal(lines[0][[0, -1]], [[0, 0], [3, 3]])
    wiggle = C.Bezier([[0, 0], [1, 3], [2, -3], [3, 0]])
    with pytest.raises(ValueError, match="max_points = 1000"):
        wiggle.flatten(1e-12, max_points=1000)
    with pytest.raises(ValueError, match="max_points = 1000"):
        svg.flatten_path("M 0 0 C 1 3 2 -3 3 0", 1e-12, max_points=1000)


def test_arc_length_bad_tolerance():
    c = C.nurbs_circle()
    with pytest.raises(ValueError, match="tolerance must be > 0"):
        c.length(0)
    assert abs(c.length(1e-300) - 2 * np.pi) < 1e-13  # raised to the floor, still exact


def test_overlap_of_a_curve_with_itself_is_one_interval():
    for c in (C.Bezier([[0, 0], [1, 3], [2, -3], [3, 0]]), C.nurbs_circle(),
              C.BSpline(np.random.default_rng(1).normal(size=(9, 3)), C.uniform_knots(9, 3), 3)):
        r = C.intersect(c, c)
        s, t, p = r
        assert len(s) == 0 and p.shape == (0, c.dimension)
        lo, hi = c.domain
        np.testing.assert_allclose(r.overlaps, [[lo, hi, lo, hi]], atol=1e-9)


def test_overlaps_the_subdivision_budget_does_not_reveal():
    # Nearly straight stretches turn flat after few halvings, so coincidence there never
    # exhausts the subdivision's budget: two lines on one line (closed form: the shared
    # stretch), and a quadratic whose control points are nearly collinear, so that it runs out
    # and folds back along itself, against itself (the whole domain, no point cloud).
    line = C.Bezier([[0, 0], [1, 1]])
    r = C.intersect(line, line)
    assert len(r.s) == 0
    np.testing.assert_allclose(r.overlaps, [[0, 1, 0, 1]], atol=1e-12)
    long = C.Bezier([[0, 0], [2, 2]])
    np.testing.assert_allclose(C.intersect(long, C.Bezier([[1, 1], [3, 3]])).overlaps,
                               [[0.5, 1, 0, 0.5]], atol=1e-12)
    np.testing.assert_allclose(C.intersect(long, C.Bezier([[3, 3], [1, 1]])).overlaps,
                               [[0.5, 1, 1, 0.5]], atol=1e-12)
    fold = C.Bezier([[0.94489408655420648, 0.066730884626301959],
                     [0.051624437336696853, 0.40540248585901062],
                     [0.28302410500844238, 0.3176588367551178]])
    r = C.intersect(fold, fold)
    assert len(r.s) == 0
    np.testing.assert_allclose(r.overlaps, [[0, 1, 0, 1]], atol=1e-9)


@pytest.mark.parametrize("seed", range(4))
def test_random_curves_overlap_themselves_and_their_pieces(seed):
    # Random B-splines and NURBS (degrees 1-5, up to 5 pieces) in the unit square fold, loop
    # and nearly cusp: each against itself overlaps over its whole domain, and against its
    # middle Bézier piece (to_bezier: knot insertion, the same points) over that piece's knot
    # interval. Isolated points (where the curve crosses itself) lie on both curves.
    rng = np.random.default_rng(300 + seed)
    for _ in range(40):
        p = int(rng.integers(1, 6))
        n = p + 1 + int(rng.integers(0, 5))
        U = np.r_[np.zeros(p + 1), np.sort(rng.random(n - p - 1)), np.ones(p + 1)]
        w = 0.3 + rng.random(n) if rng.random() < 0.4 else None
        c = C.BSpline(rng.random((n, 2)), U, p, w)
        breaks = np.unique(U)
        pieces = c.to_bezier()
        k = len(pieces) // 2
        for other, want in ((c, [0, 1, 0, 1]), (pieces[k], [breaks[k], breaks[k + 1], 0, 1])):
            r = C.intersect(c, other)
            np.testing.assert_allclose(r.overlaps, [want], atol=1e-9)
            if len(r.s):
                np.testing.assert_allclose(c.evaluate(r.s), other.evaluate(r.t), atol=1e-9)


def test_partial_and_reversed_overlaps():
    c = C.Bezier([[0, 0], [1, 3], [2, -3], [3, 0]])
    mid = c.segment(0.2, 0.7)  # de Casteljau: the same points over [0.2, 0.7]
    r = C.intersect(c, mid)
    np.testing.assert_allclose(r.overlaps, [[0.2, 0.7, 0.0, 1.0]], atol=1e-9)
    back = C.Bezier(mid.control_points[::-1])
    r = C.intersect(c, back)
    np.testing.assert_allclose(r.overlaps, [[0.2, 0.7, 1.0, 0.0]], atol=1e-9)
    # Transversal crossings stay isolated points: y(t) = 9 t (1 - t) (1 - 2 t) = 0.3 twice.
    r2 = C.intersect(c, C.Bezier([[-1, 0.3], [4, 0.3]]))
    assert len(r2.overlaps) == 0 and len(r2.s) == 2
    np.testing.assert_allclose(c.evaluate(r2.s)[:, 1], 0.3, atol=1e-12)


@pytest.mark.parametrize("d, pos, what", [
    ("M 0 0 L \u00e9 1", 8, r"U\+00E9"),
    (b"M 0 0 \xff 1", 6, r"U\+00FF|unknown command"),
    ("M 0 0 \ud800 1", 6, r"unknown command"),
    ("M 1e999 0", 2, "out of the range of a double"),
    ("M 0 0\x00 L 1 1", 5, "unknown command"),
])
def test_svg_any_bytes_give_positions(d, pos, what):
    with pytest.raises(ValueError, match=rf"position {pos}: .*({what})"):
        svg.parse_path(d)


def test_svg_lazy_path_round_trip_and_area():
    d = "M0 0 h10 v10 h-10 z M 20 20 L 30 20 L 30 30 Z"
    p = svg.parse_path(d)
    assert len(p) == 2
    assert svg.parse_path(svg.write_path(p))._flat()[1].tolist() == p._flat()[1].tolist()
    assert svg.polygon_area(svg.flatten_path(p, 1e-3)) == pytest.approx(150.0)
    assert [s.degree for s in p.subpaths[0].segments] == [1, 1, 1, 1] and p.subpaths[0].closed


def test_svg_write_refuses_numbers_it_cannot_spell():
    # found by fuzz/fuzz_svg_path.py: the SVG rules scaled the radii of "A 1e300 1e-300 90 1 1 2 2"
    # up to inf; writing "inf" gave path data that parse_path (rightly) refuses. parse_path now
    # refuses that arc itself (test_fuzz_findings4), so here the radius is set by hand
    path = svg.parse_path("M 0 0 A 1 1 0 0 1 2 0")
    path.subpaths[0].segments[0].svg_arc = (float("inf"), 1.0, 0.0, 1.0)
    with pytest.raises(ValueError, match="not finite"):
        svg.write_path(path)

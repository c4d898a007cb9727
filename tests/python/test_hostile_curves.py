"""Curves under hostile coordinates (issue 13): arc length, closest points and intersections of
curves near 1e300, in denormals, far from the origin or with coincident control points are
measured in the curve's own frame (lisse/curves/normalise.hpp) and checked here against mpmath
on the exact double inputs."""
from __future__ import annotations

import time

import mpmath
import warnings

import numpy as np
import pytest
from scipy.spatial import cKDTree

from lisse import curves

mpmath.mp.dps = 40


def _bezier_length_reference(P):
    """Arc length of the Bézier curve with control points P (exact doubles), by mpmath quad."""
    P = [[mpmath.mpf(float(x)) for x in row] for row in P]
    # mpmath's quad stops on an absolute error estimate: integrate in units of the largest
    # coordinate (an exact scaling in mpmath's arbitrary exponents) and scale back
    unit = max(abs(x) for row in P for x in row)
    P = [[x / unit for x in row] for row in P]
    n = len(P) - 1

    def speed(t):
        d = [mpmath.mpf(0)] * len(P[0])
        for i in range(n):
            b = mpmath.binomial(n - 1, i) * t**i * (1 - t) ** (n - 1 - i) * n
            for k in range(len(d)):
                d[k] += b * (P[i + 1][k] - P[i][k])
        return mpmath.sqrt(sum(x * x for x in d))

    return unit * mpmath.quad(speed, [0, 0.5, 1])


def _cpu(call):
    t0 = time.process_time()
    value = call()
    return value, time.process_time() - t0


@pytest.mark.parametrize("P", [
    [[0, 0], [1e300, 1e300], [2e300, 0]],                   # squares overflowed: a 5 s hang
    [[0, 0], [1e-310, 1e-310], [2e-310, 0]],                # squares underflowed: length 0
    [[1e6, 1e6], [1e6 + 1e-6, 1e6], [1e6 + 2e-6, 1e6 + 1e-6]],  # rounding of the position
    [[-1e300, 1e300], [1e300, -1e300], [1e300, 1e300], [-5e299, 0]],
])
def test_length_at_extreme_coordinates_matches_mpmath(P):
    length, seconds = _cpu(lambda: curves.Bezier(P).length())
    ref = _bezier_length_reference(P)
    assert seconds < 1.0
    assert abs(mpmath.mpf(length) - ref) <= 1e-11 * ref, (length, ref)


def test_coincident_control_points_have_length_zero():
    # off the origin, the basis-derivative sums left 1e-16 noise: 5 s, then "max_pieces"
    for P in ([[1, 1]] * 4, [[0.1, 0.3, -7]] * 6, [[1e300, -1e300]] * 3):
        c = curves.Bezier(P)
        (length, seconds) = _cpu(c.length)
        assert length == 0.0 and seconds < 1.0
        assert c.arc_length_parameter([0.0]).shape == (1,)
    b = curves.BSpline([[2, 2]] * 5, [0, 0, 0, 0.3, 0.6, 1, 1, 1], 2)
    assert b.length() == 0.0


def test_closest_point_near_1e300_and_in_denormals():
    # distances were inf (squares overflowed) and residuals NaN
    for s in (1e300, 1e-310):
        c = curves.Bezier([[0, 0], [s, s], [2 * s, 0]])
        r = c.closest_point([[s, 0]])
        # the unit problem: (1, 0) against [[0,0],[1,1],[2,0]] is nearest at t = 1/2, (1, 1/2)
        assert r.t[0] == pytest.approx(0.5, abs=1e-12)
        assert r.distance[0] == pytest.approx(s / 2, rel=1e-12)
        np.testing.assert_allclose(r.point[0], [s, s / 2], rtol=1e-12)
    # a far query keeps a finite distance; one whose square overflows even in the curve's frame
    # is refused in lisse's words
    c = curves.Bezier([[0, 0], [1, 2], [2, 0]])
    r = c.closest_point([[1e100, 0]])
    assert r.t[0] == 1.0 and r.distance[0] == pytest.approx(1e100, rel=1e-15)
    with pytest.raises(ValueError, match=r"points\[0\] is more than 1e150 times"):
        c.closest_point([[1e200, 0]])


@pytest.mark.parametrize("s", [1e300, 1e-310, 1.0])
def test_intersections_near_1e300_and_in_denormals(s):
    # near 1e300 every intersection was lost (an empty answer)
    a = curves.Bezier(np.array([[0, 0], [1, 2], [2, 0]]) * s)
    b = curves.Bezier(np.array([[0, 1], [2, 0.5]]) * s)
    r = curves.intersect(a, b)
    # closed form: a(u) = (2u, 4u(1 - u)), b(t) = (2t, 1 - t/2): t = u and 4u^2 - 4.5u + 1 = 0
    u = sorted((4.5 + k * np.sqrt(4.5**2 - 16)) / 8 for k in (-1, 1))
    assert len(r.s) == 2, r
    np.testing.assert_allclose(r.s, u, rtol=1e-9)
    np.testing.assert_allclose(r.t, u, rtol=1e-9)
    np.testing.assert_allclose(r.points, np.column_stack([2 * np.array(u), 1 - np.array(u) / 2]) * s,
                               rtol=1e-9)


def _scipy_spline(c):
    from scipy.interpolate import BSpline as SciPyBSpline
    return SciPyBSpline(c.knots, c.control_points, c.degree)


def test_knot_refinement_is_linear_and_matches_scipy():
    # inserting one knot at a time copied every control point per knot: 100,000 knots hung
    from scipy.interpolate import insert
    rng = np.random.default_rng(3)
    c = curves.BSpline(rng.normal(size=(9, 2)), curves.uniform_knots(9, 3), 3)
    X = np.sort(np.r_[rng.uniform(0, 1, 6), [0.5, 0.5]])
    r = c.refine(X)
    tck = (c.knots, c.control_points.T.copy(), 3)
    for x in X:                                # scipy's single-knot insertion, knot by knot
        tck = insert(x, tck)
    np.testing.assert_allclose(r.knots, tck[0], atol=1e-15)
    np.testing.assert_allclose(r.control_points, np.array(tck[1]).T[:len(r.knots) - 4], atol=1e-12)
    many, seconds = _cpu(lambda: c.refine(np.linspace(0.001, 0.999, 10**5)))
    assert many.n_control == 9 + 10**5 and seconds < 2.0, seconds
    t = np.linspace(0, 1, 1001)
    np.testing.assert_allclose(many.evaluate(t), _scipy_spline(c)(t), atol=1e-12)
    with pytest.raises(ValueError, match="multiplicity"):
        c.refine([0.25] * 4)
    with pytest.raises(ValueError, match="nan"):
        c.refine([0.25, np.nan, 0.5])


def test_bezier_decomposition_of_a_long_spline_is_linear():
    n = 20000
    rng = np.random.default_rng(4)
    c = curves.BSpline(rng.normal(size=(n, 2)), curves.uniform_knots(n, 3), 3)
    pieces, seconds = _cpu(c.to_bezier)
    assert len(pieces) == n - 3 and seconds < 3.0, seconds
    ref = _scipy_spline(c)
    edges = np.unique(c.knots)
    for i in (0, 1, n // 2, n - 4):
        s = np.linspace(0, 1, 5)
        np.testing.assert_allclose(pieces[i].evaluate(s), ref(edges[i] + s * (edges[i + 1] - edges[i])),
                                   atol=1e-12)


def test_intersecting_long_splines_does_not_list_every_pair_of_pieces():
    # all piecesA x piecesB pairs were listed first: 20,000 x 20,000 pieces asked 10 GB
    n = 20000
    rng = np.random.default_rng(0)
    a = curves.BSpline(rng.normal(size=(n, 2)), curves.uniform_knots(n, 3), 3)
    b = curves.BSpline(rng.normal(size=(n, 2)), curves.uniform_knots(n, 3), 3)
    with pytest.raises(ValueError, match="max_pairs"):
        _cpu(lambda: curves.intersect(a, b))


def test_dense_basis_matrix_is_checked_against_the_memory_limit():
    import lisse
    knots = np.r_[np.zeros(3), np.linspace(0, 1, 100000), np.ones(3)]
    # numpy's own "Unable to allocate 74.5 GiB" before
    with pytest.raises(lisse.MemoryLimitError, match="bspline_basis_matrix"):
        curves.bspline_basis_matrix(knots, 3, np.linspace(0, 1, 100000))


def test_hermite_spline_of_many_points_is_built_at_once():
    n = 200000
    p = np.column_stack([np.arange(n), np.sin(np.arange(n))]).astype(float)
    m = np.column_stack([np.ones(n), np.cos(np.arange(n))])
    segments, seconds = _cpu(lambda: curves.hermite_spline(p, m))
    assert len(segments) == n - 1 and seconds < 3.0, seconds
    k = 1234   # Hermite to Bézier: p0, p0 + m0/3, p1 - m1/3, p1
    np.testing.assert_array_equal(segments[k].control_points,
                                  [p[k], p[k] + m[k] / 3, p[k + 1] - m[k + 1] / 3, p[k + 1]])
    with pytest.raises(ValueError, match="not finite"):
        curves.hermite_spline([[1.5e308, 0], [1, 1]], [[1.5e308, 0], [1, 1]])


def _dense_nearest(c, q, lo=0.0, hi=1.0):
    """The nearest of a dense sampling (uniform, and logarithmic towards both ends, where a
    rational curve's points thin out): no closest point may be farther."""
    s = np.r_[np.linspace(0, 1, 100001), np.logspace(-16, -1, 20001), 1 - np.logspace(-16, -1, 20001)]
    pts = c.evaluate(lo + (hi - lo) * np.clip(s, 0, 1))
    return cKDTree(pts).query(q)[0]


@pytest.mark.parametrize("w", [10.0, 100.0, 1e3, 1e4])
def test_closest_points_on_a_conic_of_large_middle_weight(w):
    """A conic (0,0), (1,1), (2,0) of middle weight w crowds its points about the apex; with 16
    samples a piece, uniform in t, half of 200 queries got a local minimum near the apex (w = 100:
    distance 0.562 where 0.023 is reached near the end)."""
    c = curves.Bezier(np.array([[0.0, 0], [1, 1], [2, 0]]), weights=[1, w, 1])
    q = np.random.default_rng(0).random((200, 2)) * [2, 1.2]
    assert (c.closest_point(q).distance <= _dense_nearest(c, q) + 1e-9).all()


def test_closest_points_on_a_rational_spline_of_scattered_weights():
    rng = np.random.default_rng(3)
    n = 12
    c = curves.BSpline(rng.random((n, 2)) * 4, curves.uniform_knots(n, 3), 3,
                       weights=10.0 ** rng.uniform(-2, 2, n))
    q = rng.random((300, 2)) * 5 - 0.5
    assert (c.closest_point(q).distance <= _dense_nearest(c, q) + 1e-9).all()


def test_closest_points_certified_where_the_weights_outrun_the_sampling():
    """Weights 1e8 apart once outran the sampling (a UserWarning: answers may be local minima);
    the branch and bound certifies them without a warning. Reference: the query (1.5, 0.5) is
    on the polygon's second segment, which the curve hugs to ~1e-4."""
    c = curves.Bezier(np.array([[0.0, 0], [1, 1], [2, 0]]), weights=[1, 1e8, 1])
    q = np.random.default_rng(1).random((100, 2)) * [2, 1.2]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = c.closest_point(np.vstack([[1.5, 0.5], q]))
    assert r.distance[0] < 1e-3
    assert (r.distance[1:] <= _dense_nearest(c, q) + 1e-9).all()

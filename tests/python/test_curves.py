"""Curves: B-splines against scipy, NURBS against geomdl, Bézier against the `bezier` package and
mpmath, geometric operations that must leave the curve unchanged, arc length, flattening,
closest points, intersections, continuity, bad input. Every reference is computed here."""
from __future__ import annotations


import numpy as np
import pytest
from scipy.interpolate import BSpline as SciBSpline
from scipy.interpolate import make_interp_spline

from lisse import curves as C

RNG = np.random.default_rng(7)


def random_knots(rng, n, p, clamped):
    if clamped:
        inner = np.sort(rng.random(n - p - 1))
        return np.r_[np.zeros(p + 1), inner, np.ones(p + 1)]
    return np.sort(rng.random(n + p + 1)) * 3 - 1


def rel_err(a, b):
    return np.abs(a - b).max() / max(np.abs(b).max(), 1e-300)


# ------------------------------------------------------------------------ B-splines vs scipy

@pytest.mark.parametrize("p", [1, 2, 3, 4, 5])
@pytest.mark.parametrize("d", [1, 2, 3, 4])
@pytest.mark.parametrize("clamped", [True, False])
def test_bspline_matches_scipy(p, d, clamped):
    rng = np.random.default_rng(100 * p + 10 * d + clamped)
    n = p + 1 + int(rng.integers(0, 9))
    U = random_knots(rng, n, p, clamped)
    P = rng.normal(size=(n, d))
    ours = C.BSpline(P, U, p)
    ref = SciBSpline(U, P, p)
    lo, hi = ours.domain
    t = np.r_[lo, hi, U[p:n + 1], lo + (hi - lo) * rng.random(500)]
    worst = 0.0
    for order in range(p + 2):
        got = ours.derivative(t, order) if order else ours.evaluate(t)
        want = ref(t, nu=order) if order <= p else np.zeros_like(got)
        scale = max(np.abs(want).max(), np.abs(ref(t)).max())
        err = np.abs(got - want).max() / scale
        worst = max(worst, err)
    assert worst <= 1e-13, worst


def test_bspline_sorted_and_large_batches_match_scipy():
    # Exercises the parallel path (> 32k parameters) and the span lookup with sorted input.
    rng = np.random.default_rng(3)
    n = 60
    U = C.uniform_knots(n, 3)
    P = rng.random((n, 3))
    t = np.sort(rng.random(200_000))
    got = C.BSpline(P, U, 3).evaluate(t)
    assert rel_err(got, SciBSpline(U, P, 3)(t)) <= 1e-14


def test_outside_policies():
    U = C.uniform_knots(6, 3)
    P = RNG.random((6, 2))
    c = C.BSpline(P, U, 3)
    with pytest.raises(ValueError, match=r"t\[1\] = 1.5 is outside the domain"):
        c.evaluate([0.5, 1.5])
    np.testing.assert_array_equal(c.evaluate([1.5, -2.0], outside="clamp"), c.evaluate([1.0, 0.0]))
    ext = SciBSpline(U, P, 3, extrapolate=True)([1.2, -0.3])
    assert rel_err(c.evaluate([1.2, -0.3], outside="extrapolate"), ext) < 1e-13
    with pytest.raises(ValueError, match="NaN"):
        c.evaluate([np.nan], outside="clamp")
    with pytest.raises(ValueError, match="outside: expected one of"):
        c.evaluate(0.5, outside="wrap")
    b = C.Bezier(P[:4])
    with pytest.raises(ValueError, match="outside the domain"):
        b.evaluate(1.0000001)
    np.testing.assert_allclose(b.evaluate(1.3, outside="extrapolate"),
                               b.to_power().T @ 1.3 ** np.arange(4), rtol=1e-13)


@pytest.mark.parametrize("knots, msg", [
    ([0, 0, 0, 0, 0.6, 0.4, 1, 1, 1, 1], "non-decreasing"),
    ([0, 0, 0, 0, 0.5, 1, 1, 1], "expected 10 knots"),
    ([0, 0, 0, 0, 0.5, 0.5, 0.5, 0.5, 0.5, 1], "repeats 5 times"),
    ([0, 0, 0, 0, 0.5, np.inf, 1, 1, 1, 1], "not finite"),
    ([1, 1, 1, 1, 1, 1, 1, 1, 1, 1], "repeats|empty"),
])
def test_bad_knots(knots, msg):
    with pytest.raises(ValueError, match=msg):
        C.BSpline(RNG.random((6, 2)), knots, 3)


def test_bad_inputs():
    U = C.uniform_knots(5, 2)
    with pytest.raises(ValueError, match="weights"):
        C.BSpline(RNG.random((5, 2)), U, 2, weights=[1, 1, 0, 1, 1])
    with pytest.raises(ValueError, match="weights"):
        C.BSpline(RNG.random((5, 2)), U, 2, weights=[1, 1, -2, 1, 1])
    with pytest.raises(ValueError, match=r"weights: expected shape \(5,\)"):
        C.BSpline(RNG.random((5, 2)), U, 2, weights=[1, 1])
    with pytest.raises(ValueError, match="control_points"):
        C.Bezier(np.zeros((2, 2, 2)))
    with pytest.raises(ValueError, match="finite"):
        C.Bezier([[0, 0], [np.nan, 1]])
    with pytest.raises(ValueError, match="control_points"):
        C.BSpline(RNG.random((2, 2)), [0, 0, 0, 1, 1, 1], 2)
    with pytest.raises(ValueError, match="degree"):
        C.BSpline(RNG.random((60, 2)), C.uniform_knots(60, 3), 2.5)
    with pytest.raises(ValueError, match="degree = 49"):
        C.BSpline(RNG.random((60, 2)), C.uniform_knots(60, 49), 49)
    with pytest.raises(ValueError, match=r"t: expected a scalar or a 1-D array"):
        C.Bezier([[0, 0], [1, 1]]).evaluate(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="order"):
        C.Bezier([[0, 0], [1, 1]]).derivative(0.5, order=-1)
    with pytest.raises(ValueError, match="t = 1.0 must be inside"):
        C.Bezier([[0, 0], [1, 1]]).split(1.0)


# ---------------------------------------------------------------------------- NURBS vs geomdl

def geomdl_curve(P, w, U, p):
    from geomdl import NURBS
    c = NURBS.Curve()
    c.degree = p
    c.ctrlpts = P.tolist()
    c.weights = w.tolist()
    c.knotvector = U.tolist()
    return c


@pytest.mark.parametrize("seed", range(6))
def test_nurbs_curve_matches_geomdl(seed):
    rng = np.random.default_rng(seed)
    p = 1 + seed % 4
    d = 2 + seed % 2
    n = p + 1 + int(rng.integers(1, 8))
    U = random_knots(rng, n, p, True)
    P = rng.normal(size=(n, d))
    w = 0.2 + 2 * rng.random(n)
    ref = geomdl_curve(P, w, U, p)
    ours = C.BSpline(P, U, p, weights=w)
    t = np.r_[0.0, 1.0, rng.random(200)]
    want = np.array(ref.evaluate_list(t.tolist()))
    assert rel_err(ours.evaluate(t), want) <= 1e-12
    order = min(p, 3)
    D = [np.array(ref.derivatives(float(x), order)) for x in t[:40]]
    for k in range(1, order + 1):
        want_k = np.array([row[k] for row in D])
        assert rel_err(ours.derivative(t[:40], k), want_k) <= 1e-12, k


def test_nurbs_circle_radius_error():
    t = np.linspace(0, 1, 100_000)
    c = C.nurbs_circle()
    err = np.abs(np.linalg.norm(c.evaluate(t), axis=1) - 1).max()
    assert err <= 1e-15, err
    c3 = C.nurbs_circle([1.0, -2.0, 0.5], 2.0, normal=[1, 1, 1])
    q = c3.evaluate(t) - [1.0, -2.0, 0.5]
    assert np.abs(np.linalg.norm(q, axis=1) - 2).max() <= 4e-15
    assert np.abs(q @ (np.ones(3) / np.sqrt(3))).max() <= 4e-15
    # Arc length: 2 pi r; the inverse arc length maps s to the angle s / r.
    assert abs(c.length() - 2 * np.pi) <= 1e-13
    s = np.linspace(0, 2 * np.pi, 9)[:-1] + 0.1
    pts = c.evaluate(c.arc_length_parameter(s))
    np.testing.assert_allclose(pts, np.column_stack([np.cos(s), np.sin(s)]), atol=1e-12)


def test_conics_are_exact():
    e = C.conic([2, 0], [2, 1], [0, 1], np.sqrt(0.5))  # quarter ellipse x^2/4 + y^2 = 1
    p = e.evaluate(np.linspace(0, 1, 1001))
    assert np.abs(p[:, 0] ** 2 / 4 + p[:, 1] ** 2 - 1).max() <= 1e-15
    par = C.conic([-1, 1], [0, -1], [1, 1], 1.0)  # parabola y = x^2
    p = par.evaluate(np.linspace(0, 1, 101))
    assert np.abs(p[:, 1] - p[:, 0] ** 2).max() <= 1e-15
    arc = C.circular_arc([1.0, 2.0], 3.0, 0.3, 4.0)
    p = arc.evaluate(np.linspace(*arc.domain, 5001))
    assert np.abs(np.linalg.norm(p - [1, 2], axis=1) - 3).max() <= 4e-15
    assert abs(arc.length() - 3 * 3.7) <= 1e-12


# ------------------------------------------------------------------- Bézier vs bezier / mpmath

@pytest.mark.parametrize("n, d", [(1, 2), (2, 3), (3, 2), (3, 3), (5, 3), (8, 4)])
def test_bezier_matches_bezier_package(n, d):
    import bezier
    rng = np.random.default_rng(n * 10 + d)
    P = rng.normal(size=(n + 1, d))
    t = rng.random(1000)
    want = bezier.Curve(np.asfortranarray(P.T), degree=n).evaluate_multi(t).T
    c = C.Bezier(P)
    for method in ("bernstein", "de-casteljau"):
        assert rel_err(c.evaluate(t, method=method), want) <= 1e-14
    # First derivative: the package's hodograph.
    hod = np.column_stack([bezier.Curve(np.asfortranarray(P.T), degree=n).evaluate_hodograph(x)
                           for x in t[:20]]).T
    assert rel_err(c.derivative(t[:20]), hod) <= 1e-13
    assert abs(c.length() - bezier.Curve(np.asfortranarray(P.T), degree=n).length) <= 1e-10 * c.length()


def test_degree_30_de_casteljau_vs_mpmath_and_horner():
    import mpmath
    mpmath.mp.dps = 60
    rng = np.random.default_rng(30)
    n = 30
    P = rng.uniform(-1, 1, size=(n + 1, 2))
    t = np.linspace(0, 1, 201)
    exact = np.array([[float(sum(mpmath.binomial(n, i) * mpmath.mpf(x) ** i
                                 * (1 - mpmath.mpf(x)) ** (n - i) * mpmath.mpf(P[i, c])
                                 for i in range(n + 1))) for c in range(2)] for x in t])
    b = C.Bezier(P)
    e_dc = np.abs(b.evaluate(t, method="de-casteljau") - exact).max()
    e_bern = np.abs(b.evaluate(t, method="bernstein") - exact).max()
    power = b.to_power()
    e_horner = np.abs(C.poly_evaluate(power, t, "horner") - exact).max()
    e_naive = np.abs(C.poly_evaluate(power, t, "naive") - exact).max()
    print(f"degree 30: de Casteljau {e_dc:.2e}, Bernstein {e_bern:.2e}, Horner on the power "
          f"basis {e_horner:.2e}, naive {e_naive:.2e}")
    assert e_dc <= 1e-14
    assert e_bern <= 1e-13
    assert e_horner > 1e4 * e_dc and e_horner > 1e-9


def test_polynomial_methods_and_basis_conversion():
    rng = np.random.default_rng(1)
    a = rng.normal(size=(6, 2))
    t = np.linspace(-1, 2, 301)
    want = np.column_stack([np.polynomial.polynomial.polyval(t, a[:, c]) for c in range(2)])
    for m in ("horner", "incremental", "naive"):
        assert rel_err(C.poly_evaluate(a, t, m), want) <= 1e-14
    b = C.power_to_bernstein(a)
    np.testing.assert_allclose(C.bernstein_to_power(b), a, atol=1e-13)
    tt = np.linspace(0, 1, 50)
    ref = np.column_stack([np.polynomial.polynomial.polyval(tt, a[:, c]) for c in range(2)])
    assert rel_err(C.Bezier(b).evaluate(tt), ref) <= 1e-14
    B = C.bernstein_basis(5, tt)
    np.testing.assert_allclose(B.sum(1), 1, atol=1e-15)
    with pytest.raises(ValueError, match="method"):
        C.poly_evaluate(a, t, "fast")


def test_basis_conversions_match_exact_rationals_and_are_bounded():
    # against the formulas in exact rational arithmetic (math.comb, fractions): degree 60 for
    # power -> Bernstein (well conditioned: every weight <= 1), 20 back (the terms cancel)
    from fractions import Fraction
    from math import comb
    rng = np.random.default_rng(7)
    a = rng.normal(size=61)
    n = 60
    want = [float(sum(Fraction(comb(j, i), comb(n, i)) * Fraction(a[i]) for i in range(j + 1)))
            for j in range(n + 1)]
    assert np.abs(C.power_to_bernstein(a)[:, 0] - want).max() <= 1e-15 * np.abs(a).sum()
    b, n = rng.normal(size=21), 20
    terms = [[comb(n, i) * comb(i, j) * Fraction(b[j]) for j in range(i + 1)] for i in range(n + 1)]
    want = np.array([float(sum(((-1) ** (i - j)) * x for j, x in enumerate(row)))
                     for i, row in enumerate(terms)])
    scale = np.array([float(sum(abs(x) for x in row)) for row in terms])
    assert (np.abs(C.bernstein_to_power(b)[:, 0] - want) <= 1e-15 * scale).all()
    np.testing.assert_allclose(C.bernstein_basis(60, [0.5])[0],
                               [comb(60, k) / 2.0**60 for k in range(61)], rtol=1e-15, atol=0)
    # a degree of 100,000 built a 10^10-entry table in Python (hours); refused at once now,
    # and so is an overflowing conversion back (it returned inf and nan)
    with pytest.raises(ValueError, match="degree 100000 is above 1000"):
        C.power_to_bernstein(np.ones(100001))
    with pytest.raises(ValueError, match="degree 700.*overflow"):
        C.bernstein_to_power(np.ones(701))


def test_rational_bezier_derivatives_match_geomdl():
    rng = np.random.default_rng(5)
    P = rng.normal(size=(5, 3))
    w = 0.3 + rng.random(5)
    ref = geomdl_curve(P, w, np.r_[np.zeros(5), np.ones(5)], 4)
    c = C.Bezier(P, w)
    t = rng.random(30)
    D = [np.array(ref.derivatives(float(x), 3)) for x in t]
    for k in range(4):
        got = c.evaluate(t) if k == 0 else c.derivative(t, k)
        assert rel_err(got, np.array([row[k] for row in D])) <= 1e-12


# ------------------------------------------------------------- shape-preserving operations

def test_operations_leave_the_curve_unchanged():
    rng = np.random.default_rng(11)
    t = np.linspace(0, 1, 997)
    for w in (None, 0.5 + rng.random(8)):
        c = C.BSpline(rng.normal(size=(8, 3)), random_knots(rng, 8, 3, True), 3, w)
        ref = c.evaluate(t)
        ins = c.insert_knot(0.37, 2)
        assert len(ins.knots) == len(c.knots) + 2
        assert np.abs(ins.evaluate(t) - ref).max() <= 1e-14 * 10  # ~ten roundings of O(1) values
        ref_ = c.refine(rng.random(5))
        assert np.abs(ref_.evaluate(t) - ref).max() <= 1e-14 * 10
        pieces = c.to_bezier()
        b = c._breaks()
        for i, pc in enumerate(pieces):
            tt = np.linspace(0, 1, 50)
            assert np.abs(pc.evaluate(tt) - c.evaluate(b[i] + tt * (b[i + 1] - b[i]))).max() <= 1e-14 * 10
        bz = C.Bezier(rng.normal(size=(6, 2)), None if w is None else w[:6])
        bref = bz.evaluate(t)
        assert np.abs(bz.elevate(3).evaluate(t) - bref).max() <= 1e-14 * 10
        l, r = bz.split(0.3)
        left = t[t <= 0.3]
        assert np.abs(l.evaluate(left / 0.3) - bz.evaluate(left)).max() <= 1e-14 * 10
        right = t[t >= 0.3]
        assert np.abs(r.evaluate((right - 0.3) / 0.7) - bz.evaluate(right)).max() <= 1e-14 * 10
        red = bz.elevate(1).reduce_degree()
        assert red.degree == bz.degree
        assert np.abs(red.evaluate(t) - bref).max() <= 1e-12
    # Unclamped knot vectors decompose too.
    c = C.BSpline(rng.normal(size=(7, 2)), C.uniform_knots(7, 3, clamped=False), 3)
    b = c._breaks()
    for i, pc in enumerate(c.to_bezier()):
        tt = np.linspace(0, 1, 20)
        assert np.abs(pc.evaluate(tt) - c.evaluate(b[i] + tt * (b[i + 1] - b[i]))).max() <= 1e-13


def test_periodic_and_knot_classification():
    rng = np.random.default_rng(2)
    c = C.BSpline.periodic(rng.normal(size=(7, 2)), 3)
    for k in range(3):
        np.testing.assert_allclose(c.derivative(0.0, k), c.derivative(1.0, k), atol=1e-12)
    assert C.knot_vector_kind(c.knots, 3) == {"unclamped", "uniform"}
    assert C.knot_vector_kind(C.uniform_knots(9, 2), 2) == {"clamped", "uniform"}
    U = C.uniform_knots(9, 2)
    U[4] += 1e-12  # within KNOT_TOLERANCE of uniform
    assert C.knot_vector_kind(U, 2) == {"clamped", "uniform"}
    U[4] += 1e-3
    assert C.knot_vector_kind(U, 2) == {"clamped", "non-uniform"}
    ref = SciBSpline(c.knots, c.control_points, 3)
    t = rng.random(100)
    assert rel_err(c.evaluate(t), ref(t)) <= 1e-14


def test_interpolation_matches_scipy():
    rng = np.random.default_rng(4)
    Q = np.cumsum(rng.normal(size=(25, 3)), axis=0)
    c, u = C.BSpline.interpolate(Q, 3)
    np.testing.assert_allclose(c.evaluate(u), Q, atol=1e-12 * np.abs(Q).max())
    ref = make_interp_spline(u, Q, k=3, t=c.knots)
    assert rel_err(c.control_points, ref.c) <= 1e-12
    assert C.knot_vector_kind(c.knots, 3) >= {"clamped"}


def test_bspline_basis_partition_of_unity_and_matches_scipy():
    U = random_knots(np.random.default_rng(8), 10, 3, True)
    t = np.linspace(0, 1, 101)
    M = C.bspline_basis_matrix(U, 3, t)
    np.testing.assert_allclose(M.sum(1), 1, atol=1e-14)
    ref = SciBSpline.design_matrix(t, U, 3).toarray()
    assert np.abs(M - ref).max() <= 1e-14


# --------------------------------------------------------------------------- Hermite

def test_hermite_forms():
    p0, m0, p1, m1 = np.array([0, 0.0]), np.array([1, 2.0]), np.array([3, 1.0]), np.array([0, -1.0])
    h = C.hermite(p0, m0, p1, m1)
    np.testing.assert_allclose(h.evaluate([0, 1]), [p0, p1], atol=1e-15)
    np.testing.assert_allclose(h.derivative([0, 1]), [m0, m1], atol=1e-14)
    # Closed form of the Hermite basis at t = 0.3.
    t = 0.3
    H = [2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t, -2 * t**3 + 3 * t**2, t**3 - t**2]
    np.testing.assert_allclose(h.evaluate(t), H[0] * p0 + H[1] * m0 + H[2] * p1 + H[3] * m1, atol=1e-15)
    g = C.geometric_hermite(p0, [1, 0], [1, 1], [0, 1])
    d = g.derivative([0, 1])
    np.testing.assert_allclose(d / np.linalg.norm(d, axis=1, keepdims=True), [[1, 0], [0, 1]], atol=1e-15)
    segs = C.hermite_spline(np.random.default_rng(1).random((5, 2)), np.random.default_rng(2).random((5, 2)))
    assert all(r["C1"] for r in C.continuity_report(segs))


# ------------------------------------------------------------- boxes, flattening, sampling

def test_bounding_box():
    b = C.Bezier([[0, 0], [1, 2], [2, 0]])
    lo, hi = b.bounding_box()
    np.testing.assert_allclose(hi, [2, 1], atol=1e-15)
    np.testing.assert_allclose(lo, [0, 0], atol=1e-15)
    rng = np.random.default_rng(9)
    for w in (None, 0.5 + rng.random(6)):
        c = C.Bezier(rng.normal(size=(6, 3)), w)
        lo, hi = c.bounding_box()
        p = c.evaluate(np.linspace(0, 1, 200001))
        assert np.all(p >= lo - 1e-12) and np.all(p <= hi + 1e-12)
        assert np.abs(p.min(0) - lo).max() < 1e-9 and np.abs(p.max(0) - hi).max() < 1e-9


def uniform_points_needed(curve, tol):
    """Smallest power-of-two-ish count of uniform samples meeting tol (measured)."""
    dense = curve.evaluate(np.linspace(*curve.domain, 20001))
    n = 4
    while True:
        poly = curve.evaluate(np.linspace(*curve.domain, n))
        if C.polyline_distance(dense, poly).max() <= tol:
            return n
        n = int(n * 1.25) + 1


def test_flattening_meets_tolerance_with_fewer_points():
    c = C.Bezier([[0, 0], [0.05, 1], [0.1, -1], [3, 0.2], [6, 0]])  # wiggle near t = 0
    for tol in (1e-2, 1e-3, 1e-4):
        poly = c.flatten(tol)
        dense = c.evaluate(np.linspace(0, 1, 20001))
        dev = C.polyline_distance(dense, poly).max()
        assert dev <= tol, (tol, dev)
        assert len(poly) < uniform_points_needed(c, tol)


def test_adaptive_sampling_of_a_parametric_curve():
    f = lambda t: np.column_stack([t, np.exp(-200 * (t - 0.7) ** 2) + 0.1 * t])
    for tol in (1e-3, 1e-4):
        t, pts = C.sample_adaptive(f, (0, 1), tol, seed=1)
        dense = f(np.linspace(0, 1, 50001))
        assert C.polyline_distance(dense, pts).max() <= tol
        n = 4
        while C.polyline_distance(dense, f(np.linspace(0, 1, n))).max() > tol:
            n = int(n * 1.25) + 1
        assert len(t) < n
    t1, _ = C.sample_adaptive(f, (0, 1), 1e-3, seed=5)
    t2, _ = C.sample_adaptive(f, (0, 1), 1e-3, seed=5)
    np.testing.assert_array_equal(t1, t2)


# ------------------------------------------------------------- closest point, intersection

def test_closest_point_on_circle_and_curve():
    c = C.nurbs_circle([1.0, 2.0], 1.5)
    rng = np.random.default_rng(12)
    q = rng.normal(size=(500, 2)) * 3 + [1, 2]
    res = c.closest_point(q)
    r = q - [1, 2]
    want = [1, 2] + 1.5 * r / np.linalg.norm(r, axis=1, keepdims=True)
    np.testing.assert_allclose(res.point, want, atol=1e-12)
    np.testing.assert_allclose(res.distance, np.abs(np.linalg.norm(r, axis=1) - 1.5), atol=1e-12)
    assert res.residual.max() < 1e-9
    # A cubic: brute force over a fine sampling is the reference (to its resolution).
    b = C.Bezier([[0, 0], [1, 3], [2, -3], [3, 0]])
    q = rng.normal(size=(100, 2)) * 2
    res = b.closest_point(q)
    dense = b.evaluate(np.linspace(0, 1, 200001))
    brute = np.sqrt(((q[:, None] - dense[None]) ** 2).sum(-1)).min(1)
    assert np.all(res.distance <= brute + 1e-12)
    assert np.all(brute - res.distance < 1e-6)


@pytest.mark.parametrize("p, kink", [(2, False), (3, False), (3, True), (5, False)])
def test_closest_point_on_tangled_splines_is_the_global_one(p, kink):
    # A random 60-point spline in the unit cube passes near itself everywhere, so the query's
    # pruning (boxes of runs, bounds on the basins of sampled minima) has many competing pieces;
    # with `kink` an interior knot of full multiplicity makes the curve only C0 there. The
    # reference is brute force over a dense scipy evaluation: ours is never farther.
    rng = np.random.default_rng(40 + p)
    n = 60
    inner = np.sort(rng.random(n - p - 1))
    if kink:
        inner[20:20 + p] = inner[20]
    U = np.r_[np.zeros(p + 1), inner, np.ones(p + 1)]
    P = rng.random((n, 3))
    c = C.BSpline(P, U, p)
    dense = SciBSpline(U, P, p)(np.linspace(0, 1, 400001))
    step = np.linalg.norm(np.diff(dense, axis=0), axis=1).max()
    from scipy.spatial import cKDTree
    q = rng.random((3000, 3)) * 1.4 - 0.2
    brute = cKDTree(dense).query(q)[0]
    res = c.closest_point(q)
    assert np.all(res.distance <= brute + 1e-12)
    assert np.all(brute - res.distance <= step / 2 + 1e-12)
    np.testing.assert_allclose(np.linalg.norm(res.point - q, axis=1), res.distance, atol=1e-13)
    np.testing.assert_allclose(SciBSpline(U, P, p)(res.t), res.point, atol=1e-12)


def test_intersections_with_known_answers():
    line = C.Bezier([[-2, 0.5], [2, 0.5]])
    parab = C.Bezier([[-1, 1], [0, -1], [1, 1]])  # y = x^2 for x in [-1, 1]
    s, t, p = C.intersect(parab, line)
    np.testing.assert_allclose(np.sort(p[:, 0]), [-np.sqrt(0.5), np.sqrt(0.5)], atol=1e-12)
    # Tangency: y = x^2 touches y = 0 at the origin only.
    s, t, p = C.intersect(parab, C.Bezier([[-2, 0], [2, 0]]))
    assert len(s) == 1
    np.testing.assert_allclose(p[0], [0, 0], atol=1e-7)
    # Two circles: (x^2 + y^2 = 1) and ((x-1)^2 + y^2 = 1) meet at (1/2, +-sqrt(3)/2).
    s, t, p = C.intersect(C.nurbs_circle(), C.nurbs_circle([1.0, 0.0]))
    np.testing.assert_allclose(sorted(map(tuple, np.round(p, 12))),
                               [(0.5, -np.sqrt(3) / 2), (0.5, np.sqrt(3) / 2)], atol=1e-12)
    # Externally tangent circles: one point (2, 0).
    s, t, p = C.intersect(C.nurbs_circle(), C.nurbs_circle([3.0, 0.0], 2.0))
    assert len(p) == 1
    np.testing.assert_allclose(p[0], [1, 0], atol=1e-7)
    # A cubic y = x^3 - x crossing y = 0 three times.
    P = np.polynomial.polynomial
    x = np.array([-1.5, 3.0])
    y = P.polysub(P.polypow(x, 3), x)
    cubic = C.Bezier.from_power(np.column_stack([np.r_[x, 0, 0], y]))
    s, t, p = C.intersect(cubic, C.Bezier([[-2, 0], [2, 0]]))
    np.testing.assert_allclose(np.sort(p[:, 0]), [-1, 0, 1], atol=1e-12)


def test_intersections_of_random_cubics_match_bezier():
    # The benchmark's workload (random cubic pairs in the unit square) against bezier's own
    # Curve.intersect: the same number of intersections per pair, the same parameters, and
    # each point on both curves as bezier evaluates them.
    import bezier
    rng = np.random.default_rng(2026)
    total = 0
    for _ in range(300):
        a, b = rng.random((4, 2)), rng.random((4, 2))
        A = bezier.Curve(np.asfortranarray(a.T), degree=3)
        B = bezier.Curve(np.asfortranarray(b.T), degree=3)
        ref = A.intersect(B)
        ref = ref[:, np.argsort(ref[0])]
        r = C.intersect(C.Bezier(a), C.Bezier(b))
        assert len(r.s) == ref.shape[1] and len(r.overlaps) == 0
        np.testing.assert_allclose(r.s, ref[0], atol=1e-10)
        np.testing.assert_allclose(r.t, ref[1], atol=1e-10)
        if len(r.s):
            np.testing.assert_allclose(r.points, A.evaluate_multi(np.ascontiguousarray(r.s)).T, atol=1e-12)
            np.testing.assert_allclose(r.points, B.evaluate_multi(np.ascontiguousarray(r.t)).T, atol=1e-10)
        total += len(r.s)
    assert total > 200  # the pairs do cross (about 0.9 intersections per pair)


def test_intersections_tangent_and_near_tangent():
    # Closed forms. The parabola y = x^2 (x in [-1, 1]) against the lines y = c: tangent at c = 0
    # (one point), two crossings x = +-sqrt(c) for small c > 0, none for c < 0.
    parab = C.Bezier([[-1, 1], [0, -1], [1, 1]])
    for c in (1e-4, 1e-6):
        s, t, p = C.intersect(parab, C.Bezier([[-2, c], [2, c]]))
        np.testing.assert_allclose(p[:, 0], [-np.sqrt(c), np.sqrt(c)], atol=1e-12)
    assert len(C.intersect(parab, C.Bezier([[-2, -1e-3], [2, -1e-3]])).s) == 0
    # Two cubics touching: y = (x - 1/2)^3 + 2 x and y = 2 x meet only where the cubic term
    # vanishes, a triple root at x = 1/2 (crossing, but with the tangents equal there).
    P = np.polynomial.polynomial
    x = np.array([0.0, 1.0])
    y = P.polyadd(P.polypow([-0.5, 1.0], 3), [0, 2])
    cubic = C.Bezier.from_power(np.column_stack([np.r_[x, 0, 0], y]))
    s, t, p = C.intersect(cubic, C.Bezier([[0, 0], [1, 2]]))
    assert len(s) == 1
    np.testing.assert_allclose(p[0], [0.5, 1.0], atol=1e-4)


def test_continuity_report():
    rng = np.random.default_rng(13)
    c = C.BSpline(rng.normal(size=(7, 2)), C.uniform_knots(7, 3), 3)
    assert [r["level"] for r in C.continuity_report(c.to_bezier())] == ["C2"] * 3
    a = C.Bezier([[0, 0], [1, 0], [2, 1]])
    b_g1 = C.Bezier([[2, 1], [4, 3], [5, 3]])   # same direction, twice the speed
    b_c1 = C.Bezier([[2, 1], [3, 2], [5, 3]])
    b_c0 = C.Bezier([[2, 1], [3, 1], [5, 3]])
    assert C.continuity(a, b_g1)["level"] == "G1"
    assert C.continuity(a, b_c1)["level"] == "C1"
    assert C.continuity(a, b_c0)["level"] == "C0"
    assert C.continuity(a, C.Bezier([[9, 9], [10, 10]]))["level"] == "none"

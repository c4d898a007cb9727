"""Certified closest points (issue 13, "zero silent wrong answers"): no answer may be farther
than the nearest point of the curve. References are computed here, independently of the
kernels: the curves evaluated by numpy's Bernstein sums (rational ones under many Möbius
reparametrisations, which leave the curve unchanged but move where its samples crowd), the
nearest sample refined by scipy.optimize.minimize_scalar, closed forms where there are."""
import warnings

import numpy as np
import pytest
from scipy.optimize import minimize_scalar
from scipy.spatial import cKDTree

from lisse import curves

EPS = 1e-12  # the certificate: nearer than distance - 1e-12 (size + distance) nowhere


def _bernstein_points(P, w, u):
    """Points of the rational Bézier (P, w) at u, by numpy (Bernstein sums)."""
    n = len(P) - 1
    i = np.arange(n + 1)
    from math import comb
    B = np.array([comb(n, k) for k in i]) * u[:, None] ** i * (1 - u[:, None]) ** (n - i)
    Bw = B * w
    return (Bw @ P) / Bw.sum(axis=1)[:, None]


def _bezier_reference(P, w, q, samples=4001):
    """The nearest of a dense sampling of the rational Bézier under the reparametrisations
    w_i -> w_i c^i (the same curve), refined by minimize_scalar about each query's nearest
    sample: an upper bound on the true distance, tight to ~1e-15."""
    P, w = np.asarray(P, float), np.asarray(w, float)
    u = np.linspace(0, 1, samples)
    n = len(P) - 1
    pts, params = [], []
    for e in np.linspace(-8, 8, 33):
        c = 10.0 ** e
        wc = w * c ** np.arange(n + 1) / max(1.0, c ** n)
        pts.append(_bernstein_points(P, wc, u))
        params.append((c, u))
    allp = np.vstack(pts)
    dist, idx = cKDTree(allp).query(q)
    out = dist.copy()
    for k, (qk, j) in enumerate(zip(q, idx)):
        c, _ = params[j // samples]
        wc = w * c ** np.arange(n + 1) / max(1.0, c ** n)
        i = j % samples
        lo, hi = u[max(i - 1, 0)], u[min(i + 1, samples - 1)]
        f = lambda s: np.linalg.norm(_bernstein_points(P, wc, np.array([s]))[0] - qk)
        r = minimize_scalar(f, bounds=(lo, hi), method="bounded", options={"xatol": 1e-14})
        out[k] = min(dist[k], r.fun)
    return out


def _spline_reference(c, q, per_piece=200):
    """The nearest of per_piece samples per knot span of a B-spline, refined by
    minimize_scalar between the nearest sample's neighbours."""
    br = np.unique(c.knots[c.degree:c.n_control + 1])
    s = np.linspace(0, 1, per_piece, endpoint=False)
    t = np.r_[(br[:-1, None] + np.diff(br)[:, None] * s).ravel(), br[-1]]
    pts = c.evaluate(t)
    dist, idx = cKDTree(pts).query(q)
    out = dist.copy()
    for k, (qk, i) in enumerate(zip(q, idx)):
        lo, hi = t[max(i - 1, 0)], t[min(i + 1, len(t) - 1)]
        r = minimize_scalar(lambda x: np.linalg.norm(c.evaluate(x) - qk), bounds=(lo, hi),
                            method="bounded", options={"xatol": 1e-14})
        out[k] = min(dist[k], r.fun)
    return out


def _check(c, q, reference, size):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no query may hit the certification's bound
        r = c.closest_point(q)
    # the answer is a point of the curve at the distance reported ...
    np.testing.assert_allclose(c.evaluate(r.t), r.point, atol=1e-12 * size)
    np.testing.assert_allclose(np.linalg.norm(r.point - q, axis=1), r.distance, rtol=1e-12, atol=1e-14 * size)
    # ... and never farther than the reference's nearest point
    # (the answer is a point at a double t: where the curve moves more between neighbouring
    # doubles than rounding, as a conic of middle weight 1e12 does near t = 1, the nearest point
    # of the curve may lie between them; the gap to the neighbours' points is allowed there)
    lo, hi = c.domain
    gap = np.maximum(np.linalg.norm(c.evaluate(np.nextafter(r.t, lo)) - r.point, axis=1),
                     np.linalg.norm(c.evaluate(np.nextafter(r.t, hi)) - r.point, axis=1))
    excess = r.distance - reference
    bad = np.flatnonzero(excess > EPS * (size + reference) + gap)
    assert bad.size == 0, (bad[:10], excess[bad[:10]])
    return r


def _tangle(n_points, seed):
    rng = np.random.default_rng(seed)
    c, _ = curves.BSpline.interpolate(rng.random((n_points, 2)), degree=3)
    return c, rng


def test_tangled_spline_answers_are_the_nearest_points():
    """A cubic through 3,000 random points folds back on itself thousands of times: 200 random
    queries, and 200 queries next to the curve (where the nearest sample of a far stretch can
    beat the stretch the query is next to). Main missed the nearest point for some."""
    c, rng = _tangle(3000, 1)
    q = np.vstack([rng.random((200, 2)), c.evaluate(rng.random(200) * c.domain[1]) + rng.normal(0, 1e-3, (200, 2))])
    _check(c, q, _spline_reference(c, q), 2.0)


@pytest.mark.parametrize("samples,seeds", [(2, 1), (4, 1)])
def test_sparse_sampling_still_certified(samples, seeds):
    """A coarse fast path (2 or 4 samples a piece, one seed) lands in local minima often; the
    branch and bound must find the nearest point anyway."""
    c, rng = _tangle(400, 2)
    q = rng.random((300, 2))
    ref = _spline_reference(c, q)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = c.closest_point(q, samples_per_piece=samples, seeds=seeds)
    excess = r.distance - ref
    assert (excess <= EPS * (2 + ref)).all(), np.sort(excess)[-5:]


@pytest.mark.parametrize("degree", [1, 2, 3, 4, 5])
@pytest.mark.parametrize("spread", [0.0, 6.0, 12.0])
def test_random_rational_beziers(degree, spread):
    """Random Bézier curves of degree 1-5, polynomial (spread 0) or with weights whose ratio
    reaches 10^6 or 10^12 (the points then crowd about the heavy control points)."""
    rng = np.random.default_rng(degree * 100 + int(spread))
    for _ in range(3):
        P = rng.random((degree + 1, 2)) * 2
        w = 10.0 ** rng.uniform(-spread / 2, spread / 2, degree + 1) if spread else None
        c = curves.Bezier(P, weights=w)
        q = np.vstack([rng.random((60, 2)) * 3 - 0.5, P + rng.normal(0, 1e-3, P.shape)])
        ref = _bezier_reference(P, np.ones(degree + 1) if w is None else w, q)
        _check(c, q, ref, 2.0)


@pytest.mark.parametrize("w", [1e6, 1e12])
def test_conic_of_huge_middle_weight(w):
    """The conic (0,0), (1,1), (2,0) of middle weight 10^6 or 10^12 hugs its control polygon;
    main sampled it at most 1,024 times a piece and warned that answers may be local minima
    (10^12: distances 0.3 off). Reference: the polygon's two segments, which the curve
    approaches to ~1/sqrt(w) (the curve is inside the triangle, so its nearest point is no
    nearer than the triangle's) and the Möbius-resampled Bernstein sums."""
    P = np.array([[0.0, 0], [1, 1], [2, 0]])
    c = curves.Bezier(P, weights=[1, w, 1])
    q = np.random.default_rng(0).random((200, 2)) * [2, 1.2]
    _check(c, q, _bezier_reference(P, np.array([1, w, 1]), q), 2.0)


def test_cusp_and_points_on_the_curve():
    """The cubic (0,0), (1,1), (0,1), (1,0) has a cusp at t = 1/2, (0.5, 0.75): queries about
    it, and queries on the curve (distance 0 to rounding)."""
    P = np.array([[0.0, 0], [1, 1], [0, 1], [1, 0]])
    c = curves.Bezier(P)
    rng = np.random.default_rng(5)
    q = np.vstack([[0.5, 0.75], [0.5, 0.8], [0.5, 0.7], [0.5, 0.76],
                   [0.5, 0.75] + rng.normal(0, 1e-2, (50, 2)), c.evaluate(rng.random(50))])
    r = _check(c, q, _bezier_reference(P, np.ones(4), q), 2.0)
    assert r.distance[0] <= 1e-12 and (r.distance[-50:] <= 1e-12).all()


def test_circle_centre_is_equidistant():
    """The centre of a NURBS circle and of a closed cubic through 20,000 points of a circle is
    (nearly) equidistant from the whole curve: the answer is at distance R (to the spline's
    accuracy), certified without reaching the bound (today's symmetric worst case)."""
    circle = curves.nurbs_circle([0.0, 0.0], 2.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = circle.closest_point([[0.0, 0.0]])
    assert abs(r.distance[0] - 2.0) <= 1e-14
    a = np.linspace(0, 2 * np.pi, 20000, endpoint=False)
    ring = curves.BSpline.periodic(np.column_stack([np.cos(a), np.sin(a)]), 3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = ring.closest_point([[0.0, 0.0], [1e-9, 0.0]])
    # the control points are on the unit circle; the curve lies within 1 - (1 - cos h)... of
    # it: a uniform periodic cubic's points are averages of neighbours, at most h^2/6 inside
    h = 2 * np.pi / 20000
    assert 1 - h * h / 6 - 1e-15 <= r.distance[0] <= 1 + 1e-15
    ref = _spline_reference(ring, np.array([[1e-9, 0.0]]), per_piece=8)
    assert r.distance[1] <= ref[0] + EPS * 3


# ------------------------------------------------------------ weights near 1e300 and 1e-300

@pytest.mark.parametrize("scale", [1e300, 1e-300, 2.0 ** 1000, 2.0 ** -1000])
def test_quarter_circle_of_huge_or_tiny_weights(scale):
    """A rational curve is unchanged when all weights are scaled by one factor. The quarter
    circle (1,0), (1,1), (0,1) of weights (1, 2^-1/2, 1) times 1e300 or 1e-300: length pi/2,
    box [0,1]^2, distance 1 from the centre and 2 sqrt 2 - 1 from (2, 2), crossing the diagonal
    at (1, 1) / sqrt 2 (closed forms). Products of such weights overflow or vanish."""
    P = np.array([[1.0, 0], [1, 1], [0, 1]])
    w = np.array([1, 2 ** -0.5, 1]) * scale
    for c in (curves.Bezier(P, weights=w), curves.BSpline(P, [0, 0, 0, 1, 1, 1], 2, weights=w)):
        assert abs(c.length() - np.pi / 2) <= 1e-13
        lo, hi = c.bounding_box()
        np.testing.assert_allclose(np.r_[lo, hi], [0, 0, 1, 1], atol=1e-15)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            r = c.closest_point([[0.0, 0.0], [2.0, 2.0]])
        np.testing.assert_allclose(r.distance, [1, 2 * np.sqrt(2) - 1], rtol=1e-14)
        hits = curves.intersect(c, curves.Bezier([[0.0, 0], [2, 2]]))
        np.testing.assert_allclose(hits.points, [[2 ** -0.5, 2 ** -0.5]], atol=1e-12)


def test_weights_too_far_apart_are_refused():
    """Weights more than 1e150 apart: products of two overflow or vanish; a ValueError names
    `weights` in every geometry call (not an inf or NaN answer)."""
    c = curves.Bezier([[1.0, 0], [1, 1], [0, 1]], weights=[1e-160, 1, 1e-160])
    for call in (c.length, c.bounding_box, lambda: c.closest_point([[0.0, 0.0]]),
                 lambda: curves.intersect(c, curves.Bezier([[0.0, 0], [2, 2]]))):
        with pytest.raises(ValueError, match="weights"):
            call()

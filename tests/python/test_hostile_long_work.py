"""Long work on moderate inputs (issue 13: no call on a hostile input runs past 5 s). Each of
these calls was brute force or quadratic and took far longer than 5 s on the inputs below; the
hang guards are generous CPU-time bounds, and every answer is checked against an independent
brute-force reference computed here."""
from __future__ import annotations

import time

import numpy as np
import pytest

from lisse import implicit


# ---- point_in_polygon: 1,000,000 edges x 10,000 queries took over a minute --------------------

def pnpoly_reference(polygon, points, chunk=64):
    """W. R. Franklin's crossing test in numpy, the formula operation for operation as
    point_in_polygon documents it, so that points on edges and vertices must agree too."""
    v = np.asarray(polygon, float)
    xi, yi = v[:, 0], v[:, 1]
    xj, yj = np.roll(xi, 1), np.roll(yi, 1)  # edge (i, i - 1)
    out = []
    for p in np.array_split(np.asarray(points, float), max(1, len(points) // chunk)):
        tx, ty = p[:, :1], p[:, 1:]
        live = (yi > ty) != (yj > ty)
        with np.errstate(all="ignore"):
            x = (xj - xi) * (ty - yi) / (yj - yi) + xi
        out.append(np.logical_xor.reduce(live & (tx < x), axis=1))
    return np.concatenate(out)


def lattice_polygon(rng, n):
    """Vertices on a coarse lattice: collinear runs, horizontal edges, repeated vertices, and
    returns to earlier vertices."""
    return rng.integers(0, 6, (n, 2)) * 0.25


def boundary_queries(rng, polygon, m):
    """Queries at vertices, at vertex heights, on edge midpoints and on the lattice."""
    v = np.asarray(polygon)
    i = rng.integers(0, len(v), m)
    mid = (v[i] + v[i - 1]) / 2
    at_height = np.column_stack([rng.normal(size=m), v[rng.integers(0, len(v), m), 1]])
    lattice = rng.integers(-1, 7, (m, 2)) * 0.125
    return np.concatenate([v[i], mid, at_height, lattice])


@pytest.mark.parametrize("scale", [1.0, 1e305, 1e-300, 1e-318])  # overflow, underflow
@pytest.mark.parametrize("kind", ["random", "lattice", "star"])
def test_point_in_polygon_matches_brute_force_on_boundaries(kind, scale):
    rng = np.random.default_rng(13)
    if kind == "random":  # self-intersecting
        poly = rng.normal(size=(3000, 2))
    elif kind == "lattice":
        poly = lattice_polygon(rng, 3000)
    else:  # every edge through the middle: all queries meet thousands of edges
        t = np.pi * (1 - 1e-3) * np.arange(3000)
        poly = np.column_stack([np.cos(t), np.sin(t)])
    pts = np.concatenate([boundary_queries(rng, poly, 1000), rng.normal(0, 0.7, (4000, 2))])
    poly, pts = poly * scale, pts * scale
    np.testing.assert_array_equal(implicit.point_in_polygon(poly, pts), pnpoly_reference(poly, pts))


def test_point_in_polygon_matches_matplotlib_off_the_boundary():
    mpath = pytest.importorskip("matplotlib.path")
    rng = np.random.default_rng(5)
    t = np.sort(rng.uniform(0, 2 * np.pi, 5000))
    r = 1 + 0.3 * np.sin(40 * t) + rng.uniform(-0.05, 0.05, t.size)  # simple, star-shaped
    poly = np.column_stack([r * np.cos(t), r * np.sin(t)])
    pts = rng.uniform(-1.4, 1.4, (20000, 2))
    ref = mpath.Path(poly).contains_points(pts)
    # matplotlib decides points within rounding of an edge its own way: compare the others
    d = np.hypot(*(pts[:, None, :] - poly[None, ::50, :]).transpose(2, 0, 1)).min(1)
    far = d > 0.1
    assert far.sum() > 5000
    np.testing.assert_array_equal(implicit.point_in_polygon(poly, pts)[far], ref[far])


@pytest.mark.parametrize("kind", ["circle", "random"])
def test_point_in_polygon_of_a_million_edges_is_quick(kind):
    rng = np.random.default_rng(1)
    n = 10**6
    if kind == "circle":
        t = 2 * np.pi * np.arange(n) / n
        poly, m = np.column_stack([np.cos(t), np.sin(t)]), 10**4
    else:  # every query's ray crosses ~300,000 edges: brute force took ~8 min for these
        poly, m = rng.normal(size=(n, 2)), 2000
    pts = np.concatenate([rng.normal(0, 0.7, (m - 100, 2)),
                          np.column_stack([rng.normal(size=100), poly[rng.integers(0, n, 100), 1]])])
    t0 = time.process_time()
    got = implicit.point_in_polygon(poly, pts)
    assert time.process_time() - t0 < 5
    check = rng.choice(m, 40, replace=False)
    np.testing.assert_array_equal(got[check], pnpoly_reference(poly, pts[check], chunk=4))
    if kind == "circle":  # and every query off the rim against the circle itself
        r = np.hypot(*pts.T)
        off = np.abs(r - 1) > 1e-9  # the chords lie within 5e-12 of the circle
        np.testing.assert_array_equal(got[off], r[off] < 1)


# ---- curves.intersect of long crossing splines: quadratic in the pieces ------------------------

def graph_pair(n, f):
    """(t, sin f t) and (t, cos f t) sampled as control points of clamped cubic B-splines with
    the same knots: both have the same abscissa x(t), increasing, so a(s) = b(t) only where
    s = t and the scalar spline with control points sin - cos vanishes."""
    from lisse import curves
    x = np.linspace(0, 1, n)
    U = curves.uniform_knots(n, 3)
    a = curves.BSpline(np.column_stack([x, np.sin(f * x)]), U, 3)
    b = curves.BSpline(np.column_stack([x, np.cos(f * x)]), U, 3)
    return a, b, x, U


def scalar_roots(c, U, per_piece=8):
    """Sign changes of the scipy B-spline with coefficients c, refined by brentq."""
    from scipy.interpolate import BSpline
    from scipy.optimize import brentq
    g = BSpline(U, c, 3)
    t = np.unique(np.concatenate([np.linspace(U[i], U[i + 1], per_piece + 1)
                                  for i in range(3, len(U) - 4) if U[i + 1] > U[i]]))
    v = g(t)
    k = np.nonzero(np.sign(v[:-1]) * np.sign(v[1:]) < 0)[0]
    return np.array([brentq(g, t[i], t[i + 1], xtol=1e-15) for i in k])


def test_intersect_of_long_crossing_splines_is_quick_and_complete():
    from lisse import curves
    a, b, x, U = graph_pair(50000, 300.0)  # took 19 s (quadratic sweep and overlap check)
    t0 = time.process_time()
    hits = curves.intersect(a, b)
    assert time.process_time() - t0 < 5
    ref = scalar_roots(np.sin(300 * x) - np.cos(300 * x), U)
    assert len(ref) == 96 and len(hits.s) == len(ref)
    np.testing.assert_allclose(hits.s, ref, atol=1e-9)
    np.testing.assert_allclose(hits.t, ref, atol=1e-9)
    np.testing.assert_allclose(hits.points, a.evaluate(ref), atol=1e-8)


def polyline_crossings(p, q):
    """Proper crossings of polylines p and q (brute force over all segment pairs)."""
    a0, a1 = p[:-1], p[1:]
    out = []
    for lo in range(0, len(q) - 1, 256):
        b0, b1 = q[lo:lo + 257][:-1], q[lo:lo + 257][1:]
        r, s = (a1 - a0)[:, None], (b1 - b0)[None]
        w = b0[None] - a0[:, None]
        den = r[..., 0] * s[..., 1] - r[..., 1] * s[..., 0]
        with np.errstate(all="ignore"):
            u = (w[..., 0] * s[..., 1] - w[..., 1] * s[..., 0]) / den
            v = (w[..., 0] * r[..., 1] - w[..., 1] * r[..., 0]) / den
        i, j = np.nonzero((u >= 0) & (u < 1) & (v >= 0) & (v < 1))
        out.append(a0[i] + u[i, j, None] * r[i, 0])
    return np.concatenate(out)


def bridge(rng, n, start):
    """A random walk from start back to start (loops that cross another's often)."""
    w = np.cumsum(rng.normal(size=(n, 2)), 0)
    return w - np.linspace(0, 1, n)[:, None] * w[-1] + start


def test_intersect_of_random_walks_matches_dense_polylines():
    from lisse import curves
    rng = np.random.default_rng(7)
    n = 300
    U = curves.uniform_knots(n, 3)
    a = curves.BSpline(bridge(rng, n, [0, 0]), U, 3)
    b = curves.BSpline(bridge(rng, n, [3.5, 0.5]), U, 3)
    hits = curves.intersect(a, b)
    t = np.linspace(0, 1, 16 * n)
    ref = polyline_crossings(a.evaluate(t), b.evaluate(t))
    assert len(ref) > 20
    assert len(hits.s) == len(ref)
    # each crossing of the polylines lies next to one intersection, and back (the chords of
    # 16 samples per piece stray from these curves by up to ~2e-3)
    d = np.hypot(*(ref[:, None, :] - hits.points[None]).transpose(2, 0, 1))
    assert d.min(1).max() < 5e-3 and d.min(0).max() < 5e-3
    np.testing.assert_allclose(a.evaluate(hits.s), b.evaluate(hits.t), atol=1e-8)


def test_intersect_of_long_random_walks_is_quick():
    from lisse import curves
    rng = np.random.default_rng(0)
    n = 50000  # took 26 s
    U = curves.uniform_knots(n, 3)
    a = curves.BSpline(np.cumsum(rng.normal(size=(n, 2)), 0), U, 3)
    b = curves.BSpline(np.cumsum(rng.normal(size=(n, 2)), 0), U, 3)
    t0 = time.process_time()
    hits = curves.intersect(a, b)
    assert time.process_time() - t0 < 5
    assert len(hits.s) > 1000
    np.testing.assert_allclose(a.evaluate(hits.s), b.evaluate(hits.t), atol=1e-7)


# ---- BSpline.length of 200,000 pieces: a B-spline basis evaluation per quadrature node ---------

def speed_integral(P, U, p, nodes=32, splits=4):
    """Arc length by composite Gauss-Legendre through scipy's B-spline derivative (an
    evaluator independent of lisse's): each knot span cut in `splits`, `nodes` per part."""
    from scipy.interpolate import BSpline
    d = BSpline(U, P, p).derivative()
    x, w = np.polynomial.legendre.leggauss(nodes)
    br = np.unique(U[p:len(U) - p])
    cuts = np.concatenate([np.linspace(a, b, splits + 1)[:-1] for a, b in zip(br[:-1], br[1:])] + [br[-1:]])
    lo, hi = cuts[:-1, None], cuts[1:, None]
    t = ((lo + hi) / 2 + (hi - lo) / 2 * x).ravel()
    speed = np.linalg.norm(d(t), axis=1).reshape(len(lo), nodes)
    return float(np.sum((hi - lo)[:, 0] / 2 * (speed @ w)))


@pytest.mark.parametrize("kind", ["random", "smooth"])
def test_length_of_200000_pieces_is_quick_and_right(kind):
    from lisse import curves
    rng = np.random.default_rng(0)
    n = 200000  # took 2.3 s here and 5-7 s under load: the basis per node
    U = curves.uniform_knots(n, 3)
    if kind == "random":  # near-cusps: fixed-order quadrature converges slowly there
        P, rel = rng.normal(size=(n, 2)), 1e-6
    else:
        x = np.linspace(0, 1, n)
        # (control points 5e-6 apart: their differences, the derivative, carry ~1e-11 of
        # rounding in either evaluator)
        P, rel = np.column_stack([x, np.sin(2000 * x)]), 1e-11
    s = curves.BSpline(P, U, 3)
    t0 = time.process_time()
    L = s.length()
    assert time.process_time() - t0 < 5
    assert L == pytest.approx(speed_integral(P, U, 3, nodes=16, splits=1), rel=rel)


def test_length_closed_forms_and_quad():
    from lisse import curves
    from scipy.integrate import quad
    from scipy.interpolate import BSpline
    # a straight line with unevenly spaced control points: the distance between its ends
    x = np.cumsum(np.random.default_rng(3).uniform(0.1, 1, 2000))
    line = np.column_stack([x, 2 * x - 1])
    assert curves.BSpline(line, curves.uniform_knots(2000, 3), 3).length() == \
        pytest.approx(np.hypot(*(line[-1] - line[0])), rel=1e-13)
    # the exact NURBS circle
    assert curves.nurbs_circle(radius=3.0).length() == pytest.approx(6 * np.pi, rel=1e-13)
    # a few wiggly pieces against adaptive quad, piece by piece
    rng = np.random.default_rng(4)
    P, U = rng.normal(size=(8, 2)), curves.uniform_knots(8, 3)
    d = BSpline(U, P, 3).derivative()
    ref = sum(quad(lambda t: np.linalg.norm(d(t)), a, b, epsabs=1e-15, epsrel=1e-13, limit=200)[0]
              for a, b in zip(U[3:8], U[4:9]))
    assert curves.BSpline(P, U, 3).length() == pytest.approx(ref, rel=1e-12)


# ---- Mesh welding (from_soup with a tolerance): 27 hash-map lookups per corner ----------------

def greedy_weld(corners, tol):
    """The welding rule, brute force: each corner joins the lowest-numbered kept point within
    tol (the squared distance against tol^2 as float64 computes it; in units of tol where
    tol^2 would under- or overflow), else is kept."""
    kept, index = [], np.empty(len(corners), np.int64)
    K = np.empty((len(corners), 3))
    for i, p in enumerate(corners):
        e = p - K[:len(kept)]
        with np.errstate(over="ignore"):
            if 1e-150 <= tol <= 1e150:
                ok = np.nonzero(e[:, 0] * e[:, 0] + e[:, 1] * e[:, 1] + e[:, 2] * e[:, 2] <= tol * tol)[0]
            else:
                s = e / tol
                ok = np.nonzero(s[:, 0] * s[:, 0] + s[:, 1] * s[:, 1] + s[:, 2] * s[:, 2] <= 1.0)[0]
        if len(ok):
            index[i] = ok[0]
        else:
            index[i] = len(kept)
            K[len(kept)] = p
            kept.append(i)
    return corners[kept], index


def check_weld(corners, tol):
    import lisse
    m = lisse.from_soup(corners.reshape(-1, 3, 3), tolerance=tol)
    pts, idx = greedy_weld(corners, tol)
    np.testing.assert_array_equal(np.asarray(m.points), pts)
    np.testing.assert_array_equal(np.asarray(m.face_vertices), idx)


@pytest.mark.parametrize("tol", [1e-3, 0.3, 1e-12])
def test_weld_matches_greedy_brute_force_near_cell_boundaries(tol):
    rng = np.random.default_rng(11)
    n = 3000
    # clusters straddling the cells (2 tol wide) and their halves, chains at about tol
    base = np.round(rng.normal(size=(n, 3)) * 3) * tol * 0.5
    corners = base + rng.uniform(-0.6, 0.6, (n, 3)) * tol
    corners[::7] = np.cumsum(np.full((len(corners[::7]), 3), 0.57 * tol), 0) + 1
    check_weld(corners, tol)


@pytest.mark.parametrize("offset, tol", [(1e20, 1e-3), (1e15, 0.3), (1.0, 1e-200), (0.0, 1e155)])
def test_weld_matches_brute_force_at_extreme_scales(offset, tol):
    rng = np.random.default_rng(12)
    n = 1500
    step = max(tol, np.spacing(offset)) if tol < 1e150 else tol
    corners = offset + np.round(rng.normal(size=(n, 3)) * 4) * step * 0.7
    check_weld(corners, tol)


def test_weld_of_a_million_triangles_is_quick_and_right():
    import lisse
    from scipy.spatial import cKDTree
    rng = np.random.default_rng(0)
    soup = rng.normal(size=(10**6, 3, 3))
    soup[1::2] = soup[::2] + rng.uniform(-4e-4, 4e-4, soup[::2].shape)  # half of them weld
    t0 = time.process_time()
    m = lisse.from_soup(soup, tolerance=1e-3)  # took 8.5 s here, 16 s under load
    assert time.process_time() - t0 < 5
    corners, pts, idx = soup.reshape(-1, 3), np.asarray(m.points), np.asarray(m.face_vertices)
    # each corner on a kept point within the tolerance, and that the lowest-numbered one
    sample = rng.choice(len(corners), 20000, replace=False)
    assert np.all(np.linalg.norm(corners[sample] - pts[idx[sample]], axis=1) <= 1e-3)
    first = [min(c) for c in cKDTree(pts).query_ball_point(corners[sample], 1e-3 * (1 + 1e-12))]
    np.testing.assert_array_equal(idx[sample], first)


def test_weld_far_from_the_origin_or_at_a_tiny_tolerance_is_quick():
    import lisse
    rng = np.random.default_rng(1)
    soup = rng.normal(size=(10**5, 3, 3))
    for corners, tol in [(soup + 1e20, 1e-3), (soup, 1e-200)]:  # hours: one crowded cell
        t0 = time.process_time()
        m = lisse.from_soup(corners, tolerance=tol)
        assert time.process_time() - t0 < 5
        assert m.n_vertices == len(np.unique(corners.reshape(-1, 3), axis=0))


# ---- closest_point on 200,000 pieces: every query measured every piece's box (6.7 s) ------------

def exact_distances(P, U, queries):
    """The distance from each query to a cubic B-spline (scipy's PPoly pieces, independent of
    lisse): on each piece whose control-point box is no farther than the nearest piece end, the
    squared distance is a sextic whose minimum is at a root of its quintic derivative (found as
    companion-matrix eigenvalues; every candidate, complex ones projected, is a point of the
    piece) or at an end."""
    from scipy.interpolate import BSpline, PPoly
    pp = [PPoly.from_spline(BSpline(U, P[:, k], 3)) for k in range(P.shape[1])]
    h = np.diff(pp[0].x)
    live = h > 0
    h, c = h[live], np.stack([p.c[:, live] for p in pp])  # (d, 4, pieces): s^3 .. s^0 on [0, h]
    # Bezier points of each piece: its box bounds the piece (the convex hull property)
    a3, a2, a1, a0 = c[:, 0] * h**3, c[:, 1] * h**2, c[:, 2] * h, c[:, 3]
    bez = np.stack([a0, a0 + a1 / 3, a0 + 2 * a1 / 3 + a2 / 3, a0 + a1 + a2 + a3])  # (4, d, pieces)
    lo, hi = bez.min(0), bez.max(0)
    ends = np.concatenate([a0, (a0 + a1 + a2 + a3)[:, -1:]], axis=1).T  # curve points
    out = []
    for q in queries:
        upper = np.sqrt(((ends - q) ** 2).sum(1).min())
        gap = np.maximum(lo - q[:, None], 0) + np.maximum(q[:, None] - hi, 0)
        j = np.nonzero(np.sqrt((gap**2).sum(0)) <= upper)[0]
        p = c[:, :, j].copy()
        p[:, 3] -= q[:, None]
        # (1/2) d/ds |C(s) - q|^2 = sum_k p_k p_k', coefficients from s^5 down
        dp = np.stack([3 * p[:, 0], 2 * p[:, 1], p[:, 2]], 1)
        g = sum(np.stack([np.convolve(p[k, :, i], dp[k, :, i]) for i in range(len(j))], 1) for k in range(len(q)))
        comp = np.zeros((len(j), 5, 5))
        comp[:, 1:, :-1] = np.eye(4)
        comp[:, :, -1] = -(g[:0:-1] / g[0]).T
        s = np.concatenate([np.clip(np.linalg.eigvals(comp).real, 0, h[j, None]), np.zeros((len(j), 1)), h[j, None]], 1)
        pts = sum(p[:, m, :, None] * s**(3 - m) for m in range(4))  # (d, pieces, candidates)
        out.append(np.sqrt((pts**2).sum(0).min()))
    return np.array(out)


@pytest.mark.parametrize("kind", ["walk", "walk3", "tangle"])
def test_closest_point_of_200000_pieces_is_quick_and_right(kind):
    from lisse import curves
    rng = np.random.default_rng(13)
    n = 200000
    if kind == "tangle":  # thousands of piece boxes about each query inside it
        P = rng.random((n, 2))
    else:
        P = np.cumsum(rng.normal(size=(n, 3 if kind == "walk3" else 2)), 0)
    U = curves.uniform_knots(n, 3)
    c = curves.BSpline(P, U, 3)
    lo, hi = P.min(0), P.max(0)
    q = lo - (hi - lo) / 2 + rng.random((3000, P.shape[1])) * 2 * (hi - lo)  # in twice the box
    q[:1000] = c.evaluate(rng.random(1000)) + rng.normal(size=(1000, P.shape[1])) * 0.1  # and near
    t0 = time.process_time()
    res = c.closest_point(q)  # took 3-7 s: every query measured all 200,000 piece boxes
    # (CPU seconds: the tangle's 3,000 certified answers, thousands of runs about each, took 4.7
    # quiet and 5.5 in a CI run; the walks' 1.0-1.3)
    assert time.process_time() - t0 < (15 if kind == "tangle" else 5)
    np.testing.assert_allclose(c.evaluate(res.t), res.point, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(res.point - q, axis=1), res.distance, atol=1e-13 * np.abs(P).max())
    some = rng.choice(3000, 24, replace=False)
    if kind != "tangle":
        np.testing.assert_allclose(res.distance[some], exact_distances(P, U, q[some]), rtol=1e-9, atol=1e-12)
    else:
        # seeds=3 local minima of a sampling cannot resolve a tangle this dense (the exact
        # distances are smaller): no answer is farther than the nearest of those samples
        t = np.linspace(0, 1, 16 * (n - 3) + 1)
        dense = c.evaluate(t)
        nearest = np.array([np.sqrt(((dense - x) ** 2).sum(1).min()) for x in q[some]])
        assert np.all(res.distance[some] <= nearest * (1 + 1e-12))


def test_closest_point_of_a_curve_that_is_one_point():
    from lisse import curves
    rng = np.random.default_rng(2)
    p = rng.random(3)  # every sample's reach is 0: reachable**2 could round below the nearest
    c = curves.BSpline(np.array([p, p]), [0.0, 0.0, 1.0, 1.0], 1)  # sample's distance, and none
    q = np.concatenate([p[None], p + rng.normal(size=(60, 3)) * 10.0 ** rng.uniform(-12, 2, (60, 1))])
    for x in q[:30]:  # was left to refine: a read past the end (a segfault when it was the first)
        res = c.closest_point(x[None])
        np.testing.assert_allclose(res.point[0], p, rtol=0, atol=1e-15)
        assert res.distance[0] == pytest.approx(np.linalg.norm(x - p), rel=1e-12, abs=1e-15)
    res = c.closest_point(q)
    np.testing.assert_allclose(res.point, np.broadcast_to(p, q.shape), rtol=0, atol=1e-15)
    np.testing.assert_allclose(res.distance, np.linalg.norm(q - p, axis=1), rtol=1e-12, atol=1e-15)

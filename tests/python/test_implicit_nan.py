"""NaN of overflow (issue 13): where an operand overflows, the point evaluator answers NaN
(inf / inf, inf - inf, 0 * inf, sin(inf)). The interval evaluator must flag every box that
holds such a point (flags=True, kUndefined), must contain every other point value, and a box's
min/max choices must not drop an operand that may be NaN there: the shortened tape has the whole
tape's values, NaN included, and so the meshes built on shortened tapes have only the vertices
that the point values support. References: the point evaluator itself at sampled points
(brute force), numpy's float64 arithmetic and mpmath's exact values."""
import numpy as np
import pytest

import mpmath

from lisse import implicit as I

# (expression, sampling region x0, x1, y0, y1, mpmath reference usable: the values stay within
# mpmath's reach; y^x^x^x^x has exponents of thousands of digits)
CASES = [
    ("min(y^x^x^x^x/x^x^y^y, cos(x))", (1.5, 3.0, 2.0, 3.5), False),  # the issue's example
    ("exp(exp(4*x))/exp(exp(4*y))", (1.0, 2.5, 1.0, 2.5), True),      # inf / inf
    ("exp(exp(4*x)) - exp(exp(4*y))", (1.0, 2.5, 1.0, 2.5), True),    # inf - inf
    ("exp(exp(4*x)) + -exp(exp(4*y))", (1.0, 2.5, 1.0, 2.5), True),   # inf + (-inf)
    ("(x - x)*exp(exp(4*y))", (1.0, 2.5, 1.0, 2.5), False),           # 0 * inf
    ("sin(exp(exp(4*x))) + y", (1.0, 2.5, -1.0, 1.0), True),          # sin(inf)
    ("cos(exp(exp(4*x)) + y)", (1.0, 2.5, -1.0, 1.0), True),          # cos(inf)
    ("max(exp(exp(4*x)) - exp(exp(4*y)), -1 - x^2)", (1.0, 2.5, 1.0, 2.5), True),
    ("min(2 + exp(exp(4*x))/exp(exp(4*y)), x^2 + y^2 - 6)", (1.0, 2.5, 1.0, 2.5), True),
]
N_BOXES, N_POINTS = 400, 40


def _boxes(region, seed):
    """Random boxes in the region (a tenth of them points), each with sample points: its
    corners, its centre and random ones."""
    rng = np.random.default_rng(seed)
    x0, x1, y0, y1 = region
    c = np.column_stack([rng.uniform(x0, x1, N_BOXES), rng.uniform(y0, y1, N_BOXES)])
    w = np.column_stack([(x1 - x0), (y1 - y0)]) * 10.0 ** rng.uniform(-4, 0, (N_BOXES, 2))
    w[: N_BOXES // 10] = 0.0
    lo, hi = c - w / 2, c + w / 2
    t = np.concatenate([np.array([[0, 0], [0, 1], [1, 0], [1, 1], [0.5, 0.5]]),
                        rng.random((N_POINTS - 5, 2))])
    pts = lo[:, None, :] + t[None, :, :] * (hi - lo)[:, None, :]
    return lo, hi, np.clip(pts, lo[:, None, :], hi[:, None, :])


@pytest.mark.parametrize("expr,region,exact", CASES)
def test_every_point_value_is_enclosed_or_flagged(expr, region, exact):
    f = I.Function(expr, "xy")
    lo, hi, pts = _boxes(region, 7)
    a, b, flags = f.interval(lo, hi, flags=True)
    v = f(pts.reshape(-1, 2)).reshape(N_BOXES, N_POINTS)
    nan = np.isnan(v)
    assert nan.any() and (~nan).any()  # the region holds both kinds of points
    unflagged = nan.any(axis=1) & (flags == 0)
    assert not unflagged.any(), f"{unflagged.sum()} boxes with NaN point values not flagged"
    inside = np.where(nan, True, (a[:, None] <= v) & (v <= b[:, None]))
    assert inside.all()
    # the interval derivatives' flag (their own pass over the tape) says the same
    und = f.derivative_enclosures(lo, hi)["undefined"]
    assert not (nan.any(axis=1) & ~und).any()
    if exact:  # every real value at the points (finite where the doubles overflow) is enclosed
        fx = _mp_function(expr)
        with mpmath.workdps(30):
            for k in range(0, N_BOXES, 8):
                for p in pts[k, :6]:
                    r = fx(mpmath.mpf(p[0]), mpmath.mpf(p[1]))
                    assert mpmath.mpf(a[k]) <= r <= mpmath.mpf(b[k]), (expr, p, r, a[k], b[k])


def _mp_function(expr):
    code = compile(expr.replace("^", "**"), expr, "eval")
    env = {"exp": mpmath.exp, "sin": mpmath.sin, "cos": mpmath.cos, "min": min, "max": max}
    return lambda x, y: eval(code, dict(env, x=x, y=y))


def test_the_nan_points_are_those_of_float64():
    """numpy's doubles (no lisse) give NaN at the issue's point, and so do lisse's evaluators."""
    x, y = np.float64(2.0), np.float64(3.0)
    with np.errstate(all="ignore"):
        q = y ** (x ** (x ** (x ** x))) / x ** (x ** (y ** y))
        ref = q if np.isnan(q) or np.isnan(np.cos(x)) else min(q, np.cos(x))
    assert np.isnan(ref)
    f = I.Function("min(y^x^x^x^x/x^x^y^y, cos(x))", "xy")
    assert np.isnan(f(np.array([[2.0, 3.0]]))[0])


@pytest.mark.parametrize("expr,region", [(e, r) for e, r, _ in CASES if "min" in e or "max" in e])
def test_shortened_tape_has_the_whole_tapes_values(expr, region):
    f = I.Function(expr, "xy")
    lo, hi, pts = _boxes(region, 11)
    shortened = 0
    for k in range(N_BOXES):
        s = f.shorten(lo[k:k + 1], hi[k:k + 1])
        shortened += s.tape_length < f.tape_length
        v, w = f(pts[k]), s(pts[k])
        same = np.where(np.isnan(v), np.isnan(w), v == w)
        assert same.all(), (expr, lo[k], hi[k], pts[k][~same], v[~same], w[~same])
    assert shortened > 0  # boxes without overflow still drop branches


def test_issue_box_keeps_the_overflowing_operand():
    """The issue's case: the box x = 2, y in [0.5, 3] decides cos(x) < 0 <= the quotient's
    interval [0, inf], but the quotient is NaN at (2, 3): the min stays whole."""
    f = I.Function("min(y^x^x^x^x/x^x^y^y, cos(x))", "xy")
    lo, hi = np.array([[2.0, 0.5]]), np.array([[2.0, 3.0]])
    assert f.interval(lo, hi, flags=True)[2][0] == 1
    s = f.shorten(lo, hi)
    assert np.isnan(s(np.array([[2.0, 3.0]]))[0])
    # where nothing overflows the branch still goes
    lo, hi = np.array([[2.0, 0.5]]), np.array([[2.0, 1.0]])
    assert f.shorten(lo, hi).tape_length < f.tape_length


def _lattice(x0, x1, n):
    """The meshers' lattice (lisse::implicit::lattice): x0 + (x1 - x0) * (i / n), x1 at n."""
    v = x0 + (x1 - x0) * (np.arange(n + 1) / n)
    v[n] = x1
    return v


# a sphere whose part in x, y > 0.55 lies where 2 + exp(exp(12x)) / exp(exp(12y)) is
# inf / inf (NaN); elsewhere the quotient term is >= 2 > the sphere's term (the box decides it)
SPHERE_NAN = "min(2 + exp(exp(12*x))/exp(exp(12*y)), x^2 + y^2 + z^2 - 1)"


@pytest.mark.parametrize("shorten", [True, False])
def test_surface_vertices_are_supported_by_point_values(shorten):
    """Every finite vertex on a lattice edge has, at the edge's ends, finite values of the whole
    tape (brute force) of opposite signs: no vertex comes from a shortened tape's value where
    the whole tape is NaN. (The meshers count NaN as >= 0, so cells with a NaN corner give
    vertices with NaN coordinates, the same with and without shortening; those are not
    checked here.)"""
    res = 32
    m = I.surface(SPHERE_NAN, method="interval", resolution=res, shorten=shorten)
    p = np.asarray(m.points)
    lat = _lattice(-1.0, 1.0, res)
    f = I.Function(SPHERE_NAN, "xyz")
    finite = np.isfinite(p).all(axis=1)
    assert finite.sum() > 1000
    on = np.isin(p, lat)
    edge = finite & (on.sum(axis=1) == 2)  # vertices on a lattice edge (not cell-interior ones)
    assert edge.sum() > 1000
    q = p[edge]
    axis = np.argmin(on[edge], axis=1)
    i = np.clip(np.searchsorted(lat, q[np.arange(len(q)), axis]) - 1, 0, res - 1)
    e0, e1 = q.copy(), q.copy()
    e0[np.arange(len(q)), axis] = lat[i]
    e1[np.arange(len(q)), axis] = lat[i + 1]
    v0, v1 = f(e0), f(e1)
    bad = ~(np.isfinite(v0) & np.isfinite(v1) & ((v0 < 0) != (v1 < 0)))
    assert not bad.any(), f"{bad.sum()} vertices on edges the point values do not cross"

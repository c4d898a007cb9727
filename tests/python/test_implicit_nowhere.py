"""Boxes where f is defined nowhere (Function.interval's NOWHERE flag) and what the meshers do
with them: such a box is pruned (no curve, no surface), counts as outside a region, and is not
subdivided.

The flag must be rigorous: at every point of a box flagged NOWHERE the point evaluator answers
NaN. References: the point evaluator itself and numpy's float64 functions at sample points of
random boxes (corners, midpoints, the special values 0, -0, +-1e-300, integers inside), for
random expressions and for the domain edges by hand (log(0) = -inf, sqrt(-0) = -0, pow of a
negative base with an integer exponent, pow(NaN, 0) = pow(1, NaN) = 1, pow(-inf, 0.5) = inf);
area bounds against closed forms (mpmath)."""
import math

import mpmath
import numpy as np
import pytest

from lisse import implicit as I

SPECIAL = np.array([-3.0, -2.0, -1.0, -0.5, -1e-300, -0.0, 0.0, 1e-300, 0.5, 1.0, 2.0, 3.0])


def quiet(fn, *a):
    with np.errstate(all="ignore"):
        return fn(*a)


# ---- the flag is rigorous ---------------------------------------------------------------------

CONSTS = ["0", "1", "2", "3", "0.5", "(-1)", "(-2)", "(-0.5)"]
UNARY = [("sqrt({})", np.sqrt), ("log({})", np.log), ("exp({})", np.exp), ("abs({})", np.abs),
         ("sin({})", np.sin), ("-({})", np.negative), ("({})^2", np.square),
         ("({})^3", lambda a: a * a * a)]
BINARY = [("({}) + ({})", np.add), ("({}) - ({})", np.subtract), ("({}) * ({})", np.multiply),
          ("({}) / ({})", np.divide), ("min({}, {})", np.minimum), ("max({}, {})", np.maximum),
          ("({}) ^ ({})", np.power)]


def random_expression(rng, depth):
    """(lisse text, numpy function of x, y) of a random tree: leaves x, y and constants, the
    domain-restricted functions frequent (sqrt, log, pow of shifted variables)."""
    if depth == 0 or rng.random() < 0.2:
        r = rng.random()
        if r < 0.3:
            return "x", lambda x, y: x
        if r < 0.6:
            return "y", lambda x, y: y
        c = CONSTS[rng.integers(len(CONSTS))]
        v = float(c.strip("()"))
        return c, lambda x, y, v=v: np.full_like(x, v)
    if rng.random() < 0.5:
        t, f = UNARY[rng.integers(len(UNARY))]
        a, fa = random_expression(rng, depth - 1)
        return t.format(a), lambda x, y: f(fa(x, y))
    t, f = BINARY[rng.integers(len(BINARY))]
    a, fa = random_expression(rng, depth - 1)
    b, fb = random_expression(rng, depth - 1)
    return t.format(a, b), lambda x, y: f(fa(x, y), fb(x, y))


def axis_samples(lo, hi, rng):
    """Sample values of [lo, hi]: its ends, midpoint, a random point and the special values
    inside (0 and -0 both, integers)."""
    s = [lo, hi, 0.5 * lo + 0.5 * hi, rng.uniform(lo, hi)]
    s += [v for v in SPECIAL if lo <= v <= hi]
    return np.array(s)


def random_boxes(rng, n):
    a = rng.choice(SPECIAL, (n, 2, 2))
    wide = rng.random((n, 2)) < 0.3  # some boxes with random (not special) corners
    a[:, :, 1] = np.where(wide, rng.uniform(-3, 3, (n, 2)), a[:, :, 1])
    return np.minimum(a[:, :, 0], a[:, :, 1]), np.maximum(a[:, :, 0], a[:, :, 1])


def check_nowhere_boxes(f, fnum, lo, hi, rng):
    """For every box flagged NOWHERE: flagged UNDEFINED too, and NaN at all its samples by the
    point evaluator and by numpy. Returns the number of such boxes."""
    _, _, fl = f.interval(lo, hi, flags=True)
    assert ((fl & I.NOWHERE == 0) | (fl & I.UNDEFINED != 0)).all()
    boxes = np.flatnonzero(fl & I.NOWHERE)
    for q in boxes:
        gx, gy = np.meshgrid(axis_samples(lo[q, 0], hi[q, 0], rng),
                             axis_samples(lo[q, 1], hi[q, 1], rng))
        p = np.column_stack([gx.ravel(), gy.ravel()])
        v = quiet(f, p)
        ref = quiet(fnum, p[:, 0], p[:, 1])
        bad = ~np.isnan(v) | ~np.isnan(ref)
        assert not bad.any(), (f.expression, lo[q], hi[q], p[bad], v[bad], ref[bad])
    return len(boxes)


def test_nowhere_flag_holds_no_defined_point_random_expressions():
    """300 random expressions on 60 boxes each (corners at 0, -0, +-1e-300, integers, ...):
    no box flagged NOWHERE holds a sample where lisse or numpy gives a number. The flag is
    set often enough to be tested (it is never set without the feature)."""
    rng = np.random.default_rng(7)
    flagged = 0
    for _ in range(300):
        text, fnum = random_expression(rng, 4)
        f = I.Function(text, "xy")
        lo, hi = random_boxes(rng, 60)
        flagged += check_nowhere_boxes(f, fnum, lo, hi, rng)
    assert flagged > 500, flagged


def cell_samples(cells, k=5):
    """k x k points of each cell (x0, x1, y0, y1), corners included: (K * k * k, 2)."""
    t = np.linspace(0, 1, k)
    x = cells[:, :1] + (cells[:, 1:2] - cells[:, :1]) * t
    y = cells[:, 2:3] + (cells[:, 3:4] - cells[:, 2:3]) * t
    return np.stack([np.repeat(x, k, axis=1), np.tile(y, (1, k))], axis=-1).reshape(-1, 2)


@pytest.mark.parametrize("oracle", I.ORACLES)
def test_region_cells_of_random_expressions_are_sound(oracle):
    """region() on 40 random expressions over [-3, 3]^2 (depth 4): at the samples of every
    outside cell (proved f > 0, or NaN throughout by the flags of the oracle's own pass: the
    centred forms' interval jets, the affine oracle's interval pass) numpy's f is NaN or > 0,
    and at those of every inside cell it is a number < 0."""
    rng = np.random.default_rng(11)
    undefined = 0  # outside cells NaN at every sample (375 of 962 to 1260)
    for _ in range(40):
        text, fnum = random_expression(rng, 4)
        r = I.region(text, (-3, 3, -3, 3), depth=4, oracle=oracle)
        p = cell_samples(r.outside)
        v = quiet(fnum, p[:, 0], p[:, 1])
        assert (np.isnan(v) | (v > 0)).all(), (text, p[~(np.isnan(v) | (v > 0))])
        undefined += int(np.isnan(v.reshape(len(r.outside), 25)).all(axis=1).sum())
        p = cell_samples(r.inside)
        v = quiet(fnum, p[:, 0], p[:, 1])
        assert (v < 0).all(), (text, p[~(v < 0)])
    assert undefined > 100, undefined


# (expression, box x0, x1, y0, y1, NOWHERE expected): the domain edges, decided by hand
EDGES = [
    ("log(x)", (-1, -1e-300, 0, 1), True),
    ("log(x)", (-1, 0, 0, 1), False),        # log(0) = -inf
    ("log(x)", (-1, -0.0, 0, 1), False),     # log(-0) = -inf
    ("log(-x)", (1e-300, 2, 0, 1), True),
    ("sqrt(x)", (-1, -1e-300, 0, 1), True),
    ("sqrt(x)", (-1, -0.0, 0, 1), False),    # sqrt(-0) = -0
    ("sqrt(-x)", (0, 1, 0, 1), False),       # -x = -0 at x = 0
    ("sqrt(-1-x^2-y^2)", (-5, 5, -5, 5), True),
    ("x^2+y^2-1 + log(-1-x^2)", (-2, 2, -2, 2), True),
    ("log(x-5)", (-3, 4.9, -1, 1), True),
    ("log(x-5)", (-3, 5, -1, 1), False),
    ("pow(x, 3)", (-2, -1, 0, 1), False),    # an integer exponent: defined
    ("x^y", (-2, -1, 2.9, 3.1), False),      # y = 3 inside
    ("x^y", (-2, -1, 2.1, 2.9), True),
    ("x^2.5", (-2, -1, 0, 1), True),
    ("x^(-0.5)", (-2, -1, 0, 1), True),
    ("log(x)^y", (-2, -1, -1, 1), False),    # pow(NaN, 0) = 1
    ("log(x)^y", (-2, -1, 0.5, 1), True),
    ("y^log(x)", (-2, -1, 0.5, 2), False),   # pow(1, NaN) = 1
    ("y^log(x)", (-2, -1, 2, 3), True),
    ("(-exp(exp(4*y)))^0.5", (0, 1, 1, 2.5), False),  # pow(-inf, 0.5) = inf where it overflows
    ("(-exp(y))^0.5", (0, 1, 1, 2.5), True),
    ("min(log(x), 1)", (-2, -1, 0, 1), True),  # min / max of a NaN are NaN
    ("max(-5, sqrt(x))", (-2, -1, 0, 1), True),
    ("min(y, max(-5, sqrt(x)))", (-2, -1, 0, 1), True),
    ("0*log(x)", (-2, -1, 0, 1), True),
    ("log(x) - log(x)", (-2, -1, 0, 1), True),
    ("exp(log(x)) + abs(sin(sqrt(x)))", (-2, -1, 0, 1), True),
    ("log(log(x))", (0.5, 0.9, 0, 1), True),  # log(x) < 0 there
    ("log(log(x))", (0.5, 1, 0, 1), False),   # log(1) = 0, log(0) = -inf
    ("1/log(x)", (-2, -1, 0, 1), True),
    ("log(x)/0", (-2, -1, 0, 1), True),
]


@pytest.mark.parametrize("expr,box,expected", EDGES)
def test_nowhere_flag_at_domain_edges(expr, box, expected):
    """Hand-decided boxes: the flag where f is NaN throughout (mathematically, and by the point
    evaluator and numpy at the samples), not where some point is defined."""
    f = I.Function(expr, "xy")
    lo = np.array([[box[0], box[2]]])
    hi = np.array([[box[1], box[3]]])
    _, _, fl = f.interval(lo, hi, flags=True)
    assert bool(fl[0] & I.NOWHERE) == expected, fl
    gx, gy = np.meshgrid(axis_samples(box[0], box[1], np.random.default_rng(0)),
                         axis_samples(box[2], box[3], np.random.default_rng(1)))
    v = quiet(f, np.column_stack([gx.ravel(), gy.ravel()]))
    if expected:
        assert np.isnan(v).all()


def test_nowhere_implies_undefined_in_three_variables():
    f = I.Function("sqrt(x-2) + y*z", "xyz")
    lo = np.array([[-1.0, -1, -1], [1.5, -1, -1], [2.0, 0, 0]])
    hi = np.array([[1.9, 1, 1], [2.5, 1, 1], [3.0, 1, 1]])
    _, _, fl = f.interval(lo, hi, flags=True)
    np.testing.assert_array_equal(fl, [I.UNDEFINED | I.NOWHERE, I.UNDEFINED, 0])


def test_classify_nowhere_box_is_outside():
    """A box where f is NaN throughout is not in {f < 0}: +1; one reaching the defined part is
    not (the defined part holds f < 0 there)."""
    f = I.Function("x^2+y^2-1 + 0*log(0.3-x)", "xy")
    c = I.classify(f, np.array([[0.4, -0.1], [0.0, -0.1]]), np.array([[0.6, 0.1], [0.5, 0.1]]))
    np.testing.assert_array_equal(c, [1, 0])


# ---- region: nowhere cells are outside, bounds tighter -----------------------------------------

def disc_cut_area(r2, cut):
    """Area of the disc x^2 + y^2 < r2 with x < cut (closed form)."""
    seg = r2 * math.acos(cut / math.sqrt(r2)) - cut * math.sqrt(r2 - cut * cut)
    return math.pi * r2 - seg


def log_region_area():
    """{log(x - 0.5) + y^2 < 0.25} in [-1, 2] x [-1, 1]: 0.5 < x < 0.5 + exp(0.25 - y^2) (the
    right end stays below 1.79 < 2), area e^0.25 sqrt(pi) erf(1) (mpmath)."""
    return float(mpmath.e ** 0.25 * mpmath.sqrt(mpmath.pi) * mpmath.erf(1))


# (expression, box, closed-form area, bound on upper - area): the undefined parts pruned, the
# upper bound exceeds the area by about the band of boundary cells along the boundary curve
# (depth 7: cells 1/64 wide; length of the boundary at most 6: 6 * 2 / 64 ~ 0.19). Before the
# flag the undefined part stayed boundary: upper - area was 0.78, 0.95 and 3.04 (interval).
REGIONS = [
    ("x^2+y^2-0.8 + 0*log(0.3-x)", (-1, 1, -1, 1), disc_cut_area(0.8, 0.3), 0.2),
    ("x^2+y^2-0.8 + 0*sqrt(0.2-x)", (-1, 1, -1, 1), disc_cut_area(0.8, 0.2), 0.2),
    ("log(x-0.5) + y^2 - 0.25", (-1, 2, -1, 1), log_region_area(), 0.3),
]


@pytest.mark.parametrize("oracle", I.ORACLES)
@pytest.mark.parametrize("expr,box,area,slack", REGIONS)
def test_region_bounds_contain_the_area_and_are_tight(expr, box, area, slack, oracle):
    r = I.region(I.Function(expr, "xy"), box, depth=7, oracle=oracle)
    lo, hi = r.area_bounds
    assert lo <= area <= hi, (lo, area, hi)
    assert hi - area < slack, (lo, area, hi)


def test_region_of_a_nowhere_defined_function_is_one_outside_cell():
    """x^2 + y^2 - 1 + log(-1 - x^2) is NaN everywhere: the root is proved so, nothing is
    refined, the area is exactly 0 (before: 65,536 boundary cells, bounds (0, 16))."""
    r = I.region("x^2+y^2-1 + log(-1-x^2)", (-2, 2, -2, 2), depth=8)
    assert r.area_bounds == (0.0, 0.0)
    assert len(r.outside) == 1 and len(r.inside) == 0 and len(r.boundary) == 0
    assert r.df == "W"


def test_region_cells_in_the_undefined_part_are_outside():
    """Every cell of the region's outside list lies where f > 0 or f is NaN throughout; the
    cells beyond x = 0.3 + one cell are all outside (brute force: numpy on a grid of each)."""
    expr = "x^2+y^2-0.8 + 0*log(0.3-x)"
    r = I.region(expr, (-1, 1, -1, 1), depth=6)
    t = np.linspace(0, 1, 5)
    for c in r.outside:
        x = c[0] + (c[1] - c[0]) * t
        y = c[2] + (c[3] - c[2]) * t
        gx, gy = np.meshgrid(x, y)
        v = quiet(lambda a, b: a**2 + b**2 - 0.8 + 0 * np.log(0.3 - a), gx, gy)
        assert (np.isnan(v) | (v > 0)).all(), c
    beyond = np.concatenate([r.inside, r.boundary])
    assert (beyond[:, 0] < 0.3 + 2 / 64).all()


# ---- meshers: nowhere boxes are not visited ----------------------------------------------------

@pytest.mark.parametrize("method", ["interval", "affine", "hybrid", "pruned", "optimistic"])
def test_curve_of_a_nowhere_function_visits_one_cell(method):
    """f NaN everywhere: the oracle's methods prove the root empty (before: the whole quadtree
    to depth 8, 87,381 nodes for interval)."""
    c = I.curve("x^2+y^2-1 + log(-1-x^2)", (-2, 2, -2, 2), method=method, depth=8, coarse=0)
    assert c.polylines == []
    assert c.stats["nodes"] == 1, c.stats


def test_curve_beside_an_undefined_half_plane_is_unchanged():
    """The circle x^2 + y^2 = 0.8 cut by log(0.3 - x): the oracle methods trace the uniform
    grid's polylines (the pruned cells held no segment) and refine only near the defined arc.
    39% of the circle (angle 2 acos(0.3 / sqrt(0.8))) lies in x > 0.3, where f is NaN: the
    quadtree has about 0.61 of the whole circle's nodes (before the flag: 1.0 for interval and
    hybrid, 9.1 for pruned, 8.8 for affine)."""
    f = I.Function("x^2+y^2-0.8 + 0*log(0.3-x)", "xy")
    u = I.curve(f, (-1, 1, -1, 1), method="uniform", depth=8)
    for method, most in [("interval", 0.75), ("hybrid", 0.75), ("pruned", 0.75), ("affine", 0.9)]:
        c = I.curve(f, (-1, 1, -1, 1), method=method, depth=8)
        assert len(c.polylines) == len(u.polylines)
        for a, b in zip(c.polylines, u.polylines):
            np.testing.assert_array_equal(a, b)
        whole = I.curve("x^2+y^2-0.8", (-1, 1, -1, 1), method=method, depth=8)
        assert c.stats["nodes"] < most * whole.stats["nodes"], (method, c.stats, whole.stats)
        # a finest cell's parent was refined, so not NaN throughout: it reaches x <= 0.3
        finest = c.cells[c.cells[:, 1] - c.cells[:, 0] < 1.5 * 2 / 256]
        assert len(finest) and (finest[:, 0] <= 0.3 + 2 / 256).all(), method


def test_four_eight_does_not_refine_nowhere_triangles():
    f = I.Function("x^2+y^2-1 + log(-1-x^2)", "xy")
    c = I.curve(f, (-2, 2, -2, 2), method="four-eight", depth=7)
    assert c.polylines == []
    # level 4 is always reached (2 * 2^4 leaf triangles), nothing below it (before: 32,768)
    assert len(c.triangles) == 32


def test_surface_interval_of_a_nowhere_function_is_one_box():
    f = I.Function("sqrt(-1-x^2-y^2-z^2)", "xyz")
    m, st = I.surface(f, method="interval", resolution=64, return_stats=True)
    assert len(np.asarray(m.points)) == 0
    assert st["interval_evaluations"] == 1 and st["cells_meshed"] == 0, st


@pytest.mark.parametrize("oracle", ["interval", "affine", "mean-value"])
def test_surface_interval_beside_an_undefined_half_space_equals_uniform(oracle):
    """A sphere of radius sqrt(0.8) cut by log(0.3 - x): the interval octree (nowhere boxes
    dropped) meshes the uniform grid's mesh exactly, and evaluates fewer boxes than on the whole
    sphere: the cap x > 0.3, where f is NaN, is (r - 0.3) / 2r = 33% of its area (measured
    ratio 0.72 to 0.86; before the flag 1.0, or 1.28 for affine)."""
    f = I.Function("x^2+y^2+z^2-0.8 + 0*log(0.3-x)", "xyz")
    mu = I.surface(f, resolution=64)
    mi, st = I.surface(f, method="interval", resolution=64, oracle=oracle, return_stats=True)
    np.testing.assert_array_equal(np.asarray(mi.points), np.asarray(mu.points))
    np.testing.assert_array_equal(np.asarray(mi.face_vertices), np.asarray(mu.face_vertices))
    _, whole = I.surface("x^2+y^2+z^2-0.8", method="interval", resolution=64, oracle=oracle,
                         return_stats=True)
    assert st["interval_evaluations"] < 0.9 * whole["interval_evaluations"], (st, whole)

"""The four range oracles (Moore intervals, affine forms, mean-value and Taylor forms on interval
automatic differentiation) and `oracle=` on every method that consults one.

Rigour: every oracle's enclosure must contain the exact value (mpmath, 60 digits) of the same
expression at the corners, the centre and random points of each box, on the 20 expressions of
test_implicit_enclosure.py and on boxes touching the domain edges of log, sqrt and pow; the same
oracles without outward rounding must fail these checks (mutation test). The derivative
enclosures must contain mpmath's derivatives."""
import mpmath
import numpy as np
import pytest
from mpmath import iv, mpf

from lisse import implicit as I

from test_implicit_enclosure import EXPRESSIONS, _dps60, reference

ORACLES = I.ORACLES


@pytest.fixture(scope="module")
def boxes():
    rng = np.random.default_rng(20240618)
    n = 600
    c = rng.uniform(-2, 2, (n, 2))
    w = 10.0 ** rng.uniform(-7, 0.3, (n, 2))
    w[: n // 6] = 0.0  # point boxes: exactly where unrounded arithmetic is wrong
    return c - w / 2, c + w / 2


def _points(lo, hi, rng, extra=3):
    """The 4 corners, the centre and `extra` random points of each box: (K, P, 2)."""
    corners = np.stack([lo, np.column_stack([hi[:, 0], lo[:, 1]]),
                        np.column_stack([lo[:, 0], hi[:, 1]]), hi, 0.5 * (lo + hi)], axis=1)
    rand = lo[:, None, :] + rng.random((len(lo), extra, 2)) * (hi - lo)[:, None, :]
    return np.concatenate([corners, rand], axis=1)


def _exact(expr, pts):
    """(K, P, 2) -> lower and upper ends (K, P) of mpmath's 60-digit enclosure of each exact
    value; NaN where f is undefined (or infinite) there."""
    ref = reference(expr)
    lo, hi = np.full(pts.shape[:2], np.nan, object), np.full(pts.shape[:2], np.nan, object)
    with _dps60():
        for k in range(pts.shape[0]):
            for p in range(pts.shape[1]):
                try:
                    R = ref(iv.mpf(float(pts[k, p, 0])), iv.mpf(float(pts[k, p, 1])))
                except (ValueError, ZeroDivisionError):
                    continue
                if mpmath.isinf(R.a) or mpmath.isinf(R.b) or mpmath.isnan(R.a):
                    continue
                lo[k, p], hi[k, p] = R.a, R.b
    return lo, hi


def _misses(f, oracle, lo, hi, ref_lo, ref_hi, rounded=True):
    a, b = f.enclose(lo, hi, oracle, rounded=rounded)
    bad = 0
    for k in range(len(lo)):
        for p in range(ref_lo.shape[1]):
            if isinstance(ref_lo[k, p], float):  # undefined there
                continue
            if not (mpf(a[k]) <= ref_lo[k, p] and mpf(b[k]) >= ref_hi[k, p]):
                bad += 1
    return bad


@pytest.mark.parametrize("expr", EXPRESSIONS)
def test_every_oracle_contains_exact_values(expr, boxes):
    lo, hi = boxes
    pts = _points(lo, hi, np.random.default_rng(4))
    ref_lo, ref_hi = _exact(expr, pts)
    f = I.Function(expr, "xy")
    for oracle in ORACLES:
        bad = _misses(f, oracle, lo, hi, ref_lo, ref_hi)
        assert bad == 0, f"{oracle}: {bad} exact values of {expr} outside the enclosure"
    # the intersection is the narrowest, and every oracle at least as narrow as Moore's where
    # the centred forms apply (they are intersected with it)
    widths = {o: np.subtract(*f.enclose(lo, hi, o)[::-1]) for o in ORACLES}
    for o in ORACLES:
        assert (widths["best"] <= widths[o]).all()
    for o in ("mean-value", "taylor"):
        assert (widths[o] <= widths["interval"]).all()


EDGES = ["sqrt(x) - y", "log(x) + y", "pow(x, 1.5) - y", "pow(x, y) - 1", "sqrt(x*y) + x",
         "log(x + y) - x*y", "x/sqrt(x + 1e-300) + y"]


def _edge_boxes():
    """Boxes whose x range starts exactly at 0 (the domain edge) or a few ulps from it, or
    straddles it; y in (0.1, 2)."""
    rng = np.random.default_rng(11)
    n = 300
    w = 10.0 ** rng.uniform(-8, 0, (n, 2))
    x0 = np.where(np.arange(n) % 3 == 0, 0.0, np.where(np.arange(n) % 3 == 1, 5e-324, -w[:, 0] / 4))
    y0 = rng.uniform(0.1, 1.5, n)
    lo = np.column_stack([x0, y0])
    return lo, lo + w


@pytest.mark.parametrize("expr", EDGES)
def test_every_oracle_at_domain_edges(expr):
    lo, hi = _edge_boxes()
    pts = _points(lo, hi, np.random.default_rng(5), extra=4)
    ref_lo, ref_hi = _exact(expr, pts)
    assert sum(not isinstance(v, float) for v in ref_lo.ravel()) > 1000  # enough defined points
    f = I.Function(expr, "xy")
    for oracle in ORACLES:
        assert _misses(f, oracle, lo, hi, ref_lo, ref_hi) == 0, oracle


def test_mutation_unrounded_oracles_fail(boxes):
    """Every oracle with rounding switched off is caught by the same checks."""
    lo, hi = boxes
    pts = _points(lo, hi, np.random.default_rng(4))
    caught = {o: 0 for o in ORACLES}
    for expr in EXPRESSIONS[:6]:
        ref_lo, ref_hi = _exact(expr, pts[:200])
        f = I.Function(expr, "xy")
        for o in ORACLES:
            caught[o] += _misses(f, o, lo[:200], hi[:200], ref_lo, ref_hi, rounded=False)
    assert all(v > 0 for v in caught.values()), caught


def _mp_derivatives(expr, x, y):
    """Gradient and Hessian of the expression at (x, y) by mpmath.diff (60 digits)."""
    import re

    py = re.sub(r"(?<![A-Za-z_])(\d+\.?\d*(?:[eE][-+]?\d+)?)", r"mpf('\1')", expr).replace("^", "**")
    env = {"mpf": mpmath.mpf, "sin": mpmath.sin, "cos": mpmath.cos, "tan": mpmath.tan,
           "exp": mpmath.exp, "log": mpmath.log, "sqrt": mpmath.sqrt,
           "pow": lambda a, b: mpmath.exp(b * mpmath.log(a)), "pi": mpmath.pi, "e": mpmath.e}
    code = compile(py, expr, "eval")
    fn = lambda u, v: eval(code, dict(env, x=u, y=v))  # noqa: E731
    with mpmath.workdps(60):
        X, Y = mpf(float(x)), mpf(float(y))
        g = [mpmath.diff(fn, (X, Y), (1, 0)), mpmath.diff(fn, (X, Y), (0, 1))]
        h = [[mpmath.diff(fn, (X, Y), (2, 0)), mpmath.diff(fn, (X, Y), (1, 1))],
             [mpmath.diff(fn, (X, Y), (1, 1)), mpmath.diff(fn, (X, Y), (0, 2))]]
    return g, h


SMOOTH = ["x^3 - 3*x*y^2 + 0.7", "sin(3*x + y) + cos(x*y)", "exp(-x^2 - y^2) - 0.3",
          "log(1 + x^2 + y^2) - 0.2*x", "(x - y)/(x^2 + 2)", "tan(x/4) + y",
          "pow(x^2 + 1, 0.5) - y*pi/e", "sqrt(x^2 + y^2 + 0.5)*y"]


@pytest.mark.parametrize("expr", SMOOTH)
def test_derivative_enclosures_contain_mpmath_derivatives(expr):
    rng = np.random.default_rng(6)
    c = rng.uniform(-1.5, 1.5, (40, 2))
    w = 10.0 ** rng.uniform(-6, -0.5, (40, 2))
    lo, hi = c - w / 2, c + w / 2
    f = I.Function(expr, "xy")
    d = f.derivative_enclosures(lo, hi, order=2)
    G, H = d["gradient"], d["hessian"]
    eps = mpf("1e-60")  # mpmath.diff's own error at 60 digits (an exact 0 comes out as ~1e-76)
    for k in range(len(lo)):
        for _ in range(3):
            p = lo[k] + rng.random(2) * (hi[k] - lo[k])
            g, h = _mp_derivatives(expr, *p)
            for i in range(2):
                assert mpf(G[k, i, 0]) - eps <= g[i] <= mpf(G[k, i, 1]) + eps, (expr, k, i)
                for j in range(2):
                    assert mpf(H[k, i, j, 0]) - eps <= h[i][j] <= mpf(H[k, i, j, 1]) + eps, \
                        (expr, k, i, j)


def test_centred_forms_converge_quadratically():
    """On boxes shrinking around a point, w(F) / w(f) tends to a constant > 1 for Moore's form and
    to 1 for the centred forms; w(f) by dense sampling."""
    f = I.Function("x^3 - 3*x*y^2 + 0.7", "xy")
    c = np.array([0.6, 0.35])
    ratios = {o: [] for o in ORACLES}
    for h in (1e-1, 1e-2, 1e-3):
        lo, hi = (c - h)[None], (c + h)[None]
        g = np.linspace(-h, h, 201)
        X, Y = np.meshgrid(c[0] + g, c[1] + g)
        v = f(np.column_stack([X.ravel(), Y.ravel()]))
        true = v.max() - v.min()
        for o in ORACLES:
            a, b = f.enclose(lo, hi, o)
            ratios[o].append((b[0] - a[0]) / true)
    assert ratios["interval"][-1] > 1.2  # x*y^2 and x^3 depend on x twice: no convergence to 1
    for o in ("affine", "mean-value", "taylor", "best"):
        assert ratios[o][-1] < 1.01, (o, ratios[o])
        # excess width shrinks at least ~10x per 10x smaller box beyond the first step
        assert ratios[o][2] - 1 < 0.2 * (ratios[o][1] - 1) + 1e-9, (o, ratios[o])


CASSINI = "(x^2 + y^2)^2 - 2*(x^2 - y^2) - 0.5"


@pytest.mark.parametrize("method", ["interval", "hybrid", "optimistic", "pruned"])
def test_every_oracle_draws_the_same_curve(method):
    box = (-1.8, 1.8, -1.8, 1.8)
    ref = I.curve(CASSINI, box, method=method, depth=8)
    for o in ORACLES:
        r = I.curve(CASSINI, box, method=method, depth=8, oracle=o)
        assert len(r.polylines) == len(ref.polylines)
        for p, q in zip(r.polylines, ref.polylines):
            np.testing.assert_array_equal(p, q)
        assert r.stats["oracle_evaluations"] > 0
    leaves = {o: I.curve(CASSINI, box, method="interval", depth=8, oracle=o).stats["leaves"]
              for o in ORACLES}
    assert leaves["best"] <= min(leaves.values())
    assert leaves["mean-value"] < leaves["interval"] and leaves["taylor"] < leaves["interval"]


def test_four_eight_with_oracles():
    box = (-1.8, 1.8, -1.8, 1.8)
    ref = I.curve(CASSINI, box, method="four-eight", depth=6)
    for o in ORACLES:
        r = I.curve(CASSINI, box, method="four-eight", depth=6, oracle=o)
        assert len(r.polylines) == len(ref.polylines)
        assert len(r.triangles) <= len(ref.triangles)


def test_region_area_bounds_for_every_oracle():
    f = I.Function("x^2 + y^2 - 1", "xy")
    widths = {}
    for o in ORACLES:
        r = I.region(f, (-1.5, 1.5, -1.5, 1.5), depth=7, oracle=o)
        lo, hi = r.area_bounds
        assert lo <= np.pi <= hi
        widths[o] = hi - lo
    assert widths["best"] <= min(widths.values())


def test_surface_with_every_oracle_equals_uniform_on_a_torus():
    f = I.Function("(sqrt(x^2 + y^2) - 0.7)^2 + z^2 - 0.09", "xyz")
    box = (-1.1, 1.2, -1.05, 1.0, -0.6, 0.55)
    mu = I.surface(f, box, resolution=40)
    for o in ORACLES:
        mi, st = I.surface(f, box, method="interval", resolution=40, oracle=o, return_stats=True)
        np.testing.assert_array_equal(np.asarray(mi.points), np.asarray(mu.points))
        np.testing.assert_array_equal(np.asarray(mi.face_vertices), np.asarray(mu.face_vertices))
        assert st["interval_evaluations"] > 0


def test_csg_scene_interval_with_tape_shortening_equals_uniform():
    """64 primitives: the shortened octree meshes the uniform mesh vertex for vertex, and its
    deep boxes and leaf corners evaluate a small part of the tape."""
    from implicit_helpers import csg_scene

    node, box, counts = csg_scene()
    assert sum(counts["primitives"].values()) == 64 and len(counts["primitives"]) == 5
    assert len(counts["sites"]) == 5
    f = I.Function(node.expr, "xyz")
    n = 48
    mu = I.surface(f, box, resolution=n)
    assert mu.n_faces > 1000
    for shorten in (True, False):
        mi, st = I.surface(f, box, method="interval", resolution=n, shorten=shorten,
                           return_stats=True)
        np.testing.assert_array_equal(np.asarray(mi.points), np.asarray(mu.points))
        np.testing.assert_array_equal(np.asarray(mi.face_vertices), np.asarray(mu.face_vertices))
        per_box = st["level_clauses_per_box"]
        if shorten:
            assert per_box[0] == f.tape_length
            assert per_box[-1] < 0.1 * f.tape_length
            assert st["leaf_clauses_per_point"] < 0.1 * f.tape_length
        else:
            assert per_box[-1] == f.tape_length
    # the numpy rendering of the same scene agrees with the compiled one (the benchmark anchor)
    p = np.random.default_rng(0).uniform(-1, 1, (2000, 3))
    np.testing.assert_allclose(f(p), node.field(p[:, 0], p[:, 1], p[:, 2]), atol=1e-12)
    q = p[:20]
    np.testing.assert_allclose(f(q), [node.scalar(*r) for r in q], atol=1e-12)


@pytest.mark.parametrize("res", [(1, 1, 1), (2, 3, 1), (5, 6, 7), (63, 5, 4), (65, 17, 33),
                                 (9, 130, 11), (37, 50, 23)])
def test_shortened_octree_equals_uniform_on_any_grid(res):
    # Min/max tapes take the per-box path (shortened tapes, leaf blocks of up to 4^3 cells whose
    # corners are evaluated on their parent's tape): on grids whose halvings leave blocks of 1 to
    # 4 cells per axis, row bitmaps of several words and surfaces cut by the box, the mesh must
    # still be the uniform one, vertex for vertex and triangle for triangle.
    rng = np.random.default_rng(sum(res))
    c = rng.uniform(-0.5, 0.5, (6, 3))
    balls = [f"sqrt((x-{a})^2 + (y-{b})^2 + (z-{d})^2) - 0.3" for a, b, d in c]
    slab = "max(max(abs(x) - 0.7, abs(y) - 0.6), abs(z) - 0.65)"
    expr = f"max(min(min({balls[0]}, {balls[1]}), min({balls[2]}, {balls[3]})), {slab})"
    expr = f"min({expr}, max({balls[4]}, -({balls[5]})))"
    f = I.Function(expr, "xyz")
    assert f._tape.num_choices >= 6
    box = (-0.9, 0.93, -0.8, 0.9, -0.7, 0.75)
    mu, su = I.surface(f, box, resolution=res, return_stats=True)
    mi, st = I.surface(f, box, method="interval", resolution=res, return_stats=True)
    assert mu.n_faces > 0 or min(res) < 3
    np.testing.assert_array_equal(np.asarray(mi.points), np.asarray(mu.points))
    np.testing.assert_array_equal(np.asarray(mi.face_vertices), np.asarray(mu.face_vertices))
    assert st["cells_meshed"] == su["cells_meshed"]
    if min(res) >= 16:  # the octree prunes: fewer points than the grid's
        assert st["point_evaluations"] < 0.7 * np.prod(np.add(res, 1))


def test_bad_oracle():
    f = I.Function("x + y", "xy")
    with pytest.raises(ValueError, match="oracle"):
        f.enclose(np.zeros((1, 2)), np.ones((1, 2)), "moore")
    with pytest.raises(ValueError, match="oracle"):
        I.curve(f, (-1, 1, -1, 1), oracle="bogus")
    with pytest.raises(ValueError, match="oracle"):
        I.surface("x+y+z", method="interval", oracle="bogus")
    with pytest.raises(ValueError, match="order"):
        f.derivative_enclosures(np.zeros((1, 2)), np.ones((1, 2)), order=3)

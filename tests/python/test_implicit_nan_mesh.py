"""Meshing where f is undefined (NaN): "undefined = no surface" (lisse/implicit/enumerate.hpp).

A cell with a NaN corner emits nothing, so no output point is NaN and every output point lies
on a lattice edge whose two ends are defined, of opposite signs. Before the rule the meshers
tested signs as f < 0, so a NaN corner counted as outside and NaN-to-negative edges placed
vertices by interpolating with NaN (issue 13: 593 of 3070 points NaN on a sphere cut by
log(0.3 - x)).

References are brute force in numpy: the functions are g + 0 * u, u undefined somewhere, so
where f is defined it equals g (a sphere or circle in closed form) and the expected vertices are
the linear interpolations of g on the crossing edges of the cells whose corners are all defined.
"""
import numpy as np
import pytest

from lisse import implicit

# (expression, numpy f, numpy g = f without its undefined term, box)
SURFACES = {
    "log": ("x^2+y^2+z^2-0.8 + 0*log(0.3-x)",
            lambda x, y, z: x**2 + y**2 + z**2 - 0.8 + 0 * np.log(0.3 - x),
            lambda x, y, z: x**2 + y**2 + z**2 - 0.8, (-1, 1, -1, 1, -1, 1)),
    "sqrt": ("x^2+y^2+z^2-0.8 + 0*sqrt(y+0.2)",
             lambda x, y, z: x**2 + y**2 + z**2 - 0.8 + 0 * np.sqrt(y + 0.2),
             lambda x, y, z: x**2 + y**2 + z**2 - 0.8, (-1, 1, -1, 1, -1, 1)),
    # 1/0 = inf on the lattice plane x = 0.25, and 0 * inf = NaN there only
    "pole": ("x^2+y^2+z^2-0.8 + 0*(1/(x-0.25))",
             lambda x, y, z: x**2 + y**2 + z**2 - 0.8 + 0 * (1 / (x - 0.25)),
             lambda x, y, z: x**2 + y**2 + z**2 - 0.8, (-1, 1, -1, 1, -1, 1)),
    # inf / inf of overflow (and 0 * inf): NaN over a third of the box, cutting the sphere
    "overflow": ("(x-1.75)^2+(y-1.75)^2+(z-1.75)^2-0.8 + 0*(y^x^x^x^x/x^x^z^z)",
                 lambda x, y, z: (x - 1.75)**2 + (y - 1.75)**2 + (z - 1.75)**2 - 0.8
                 + 0 * (y**(x**(x**(x**x))) / x**(x**(z**z))),
                 lambda x, y, z: (x - 1.75)**2 + (y - 1.75)**2 + (z - 1.75)**2 - 0.8,
                 (0.5, 3, 0.5, 3, 0.5, 3)),
    # min/max: tape shortening in play (a min of NaN is NaN)
    "csg": ("min(x^2+y^2+z^2-0.8, (x-0.5)^2+y^2+z^2-0.3) + 0*log(0.3-x)",
            lambda x, y, z: np.minimum(x**2 + y**2 + z**2 - 0.8, (x - 0.5)**2 + y**2 + z**2 - 0.3)
            + 0 * np.log(0.3 - x),
            lambda x, y, z: np.minimum(x**2 + y**2 + z**2 - 0.8, (x - 0.5)**2 + y**2 + z**2 - 0.3),
            (-1, 1, -1, 1, -1, 1)),
}
CURVES = {
    "log": ("x^2+y^2-0.8 + 0*log(0.3-x)", lambda x, y: x**2 + y**2 - 0.8 + 0 * np.log(0.3 - x),
            lambda x, y: x**2 + y**2 - 0.8, (-1, 1, -1, 1)),
    "sqrt": ("x^2+y^2-0.8 + 0*sqrt(y+0.2)", lambda x, y: x**2 + y**2 - 0.8 + 0 * np.sqrt(y + 0.2),
             lambda x, y: x**2 + y**2 - 0.8, (-1, 1, -1, 1)),
    "pole": ("x^2+y^2-0.8 + 0*(1/(x-0.25))", lambda x, y: x**2 + y**2 - 0.8 + 0 * (1 / (x - 0.25)),
             lambda x, y: x**2 + y**2 - 0.8, (-1, 1, -1, 1)),
    "overflow": ("(x-1.75)^2+(y-1.75)^2-0.8 + 0*(y^x^x^x^x/x^x^y^y)",
                 lambda x, y: (x - 1.75)**2 + (y - 1.75)**2 - 0.8
                 + 0 * (y**(x**(x**(x**x))) / x**(x**(y**y))),
                 lambda x, y: (x - 1.75)**2 + (y - 1.75)**2 - 0.8, (0.5, 3, 0.5, 3)),
    "csg": ("min(x^2+y^2-0.8, (x-0.5)^2+y^2-0.3) + 0*log(0.3-x)",
            lambda x, y: np.minimum(x**2 + y**2 - 0.8, (x - 0.5)**2 + y**2 - 0.3)
            + 0 * np.log(0.3 - x),
            lambda x, y: np.minimum(x**2 + y**2 - 0.8, (x - 0.5)**2 + y**2 - 0.3), (-1, 1, -1, 1)),
}
RES = 24
DEPTH = 6


def lattice(a, b, n):
    """the lattice of lisse/implicit/eval.hpp: a + (b - a) * (i / n), exactly b at i = n"""
    t = a + (b - a) * (np.arange(n + 1) / n)
    t[-1] = b
    return t


def quiet(fn, *a):
    with np.errstate(all="ignore"):
        return fn(*a)


def on_lattice(p, axes):
    """per point and axis: the lattice index if the coordinate is a lattice value, else -1"""
    idx = np.full(p.shape, -1)
    for a, t in enumerate(axes):
        k = np.searchsorted(t, p[:, a])
        k = np.clip(k, 0, len(t) - 1)
        idx[:, a] = np.where(t[k] == p[:, a], k, -1)
    return idx


def check_points_on_crossing_edges(p, fnum, axes):
    """every point on a lattice edge (at most one free coordinate) whose two ends, evaluated in
    numpy, are defined (not NaN) and of opposite signs; with no free coordinate (a vertex at a
    lattice point: a crossing next to an infinite value) one of its edges must be such."""
    assert np.isfinite(p).all(), f"{(~np.isfinite(p)).any(axis=1).sum()} of {len(p)} points not finite"
    idx = on_lattice(p, axes)
    free = (idx < 0).sum(axis=1)
    assert (free <= 1).all(), "a point off the lattice edges"
    dims = len(axes)
    for q in range(len(p)):
        cands = []
        for a in range(dims):
            if idx[q, a] >= 0 and free[q] == 1:
                continue
            lo = idx[q].copy()
            if free[q] == 1:
                lo[a] = np.searchsorted(axes[a], p[q, a]) - 1
                cands.append((lo, a))
            else:
                for s in (-1, 0):
                    l2 = lo.copy()
                    l2[a] += s
                    if 0 <= l2[a] < len(axes[a]) - 1:
                        cands.append((l2, a))
        ok = False
        for lo, a in cands:
            hi = lo.copy()
            hi[a] += 1
            fa = quiet(fnum, *[axes[d][lo[d]] for d in range(dims)])
            fb = quiet(fnum, *[axes[d][hi[d]] for d in range(dims)])
            ok |= bool(not np.isnan(fa) and not np.isnan(fb) and (fa < 0) != (fb < 0))
        assert ok, f"point {p[q]}: no edge with defined ends of opposite signs"


def expected_vertices(fnum, gnum, axes):
    """the linear-interpolation vertices of g on the crossing edges of the cells whose corners
    are all defined (f not NaN), brute force on the lattice"""
    dims = len(axes)
    grids = np.meshgrid(*axes, indexing="ij")
    F = quiet(fnum, *grids)
    G = quiet(gnum, *grids)
    D = ~np.isnan(F)
    assert (F[D] == G[D]).all()  # f = g + 0 where defined
    cell = np.ones(tuple(len(t) - 1 for t in axes), bool)
    for off in np.ndindex(*(2,) * dims):
        cell &= D[tuple(slice(o, o + len(t) - 1) for o, t in zip(off, axes))]
    pts = []
    for a in range(dims):
        sl0 = [slice(None)] * dims
        sl1 = [slice(None)] * dims
        sl0[a], sl1[a] = slice(0, -1), slice(1, None)
        ga, gb = G[tuple(sl0)], G[tuple(sl1)]
        cross = ((ga < 0) != (gb < 0)) & D[tuple(sl0)] & D[tuple(sl1)]
        # an edge along a belongs to the cells at offsets 0 / -1 along each other axis
        used = np.zeros_like(cross)
        others = [d for d in range(dims) if d != a]
        for off in np.ndindex(*(2,) * len(others)):
            c = np.zeros(cross.shape, bool)
            src = [slice(None)] * dims
            dst = [slice(None)] * dims
            for d, o in zip(others, off):
                n = cross.shape[d]
                src[d] = slice(0, n - 1) if o == 0 else slice(0, n - 1)
                dst[d] = slice(0, n - 1) if o == 0 else slice(1, n)
            c[tuple(dst)] = cell[tuple(src)]
            used |= c
        for ind in np.argwhere(cross & used):
            lo = [axes[d][ind[d]] for d in range(dims)]
            hi = list(lo)
            hi[a] = axes[a][ind[a] + 1]
            fa, fb = ga[tuple(ind)], gb[tuple(ind)]
            t = fa / (fa - fb)
            pts.append([lo[d] + t * (hi[d] - lo[d]) for d in range(dims)])
    return np.array(pts).reshape(-1, dims)


def same_point_sets(p, q, tol=1e-12):
    assert len(p) == len(q), f"{len(p)} points, expected {len(q)}"
    a = p[np.lexsort(p.T[::-1])]
    b = q[np.lexsort(q.T[::-1])]
    assert np.abs(a - b).max(initial=0) <= tol


def faces(m):
    return np.asarray(m.face_vertices).reshape(-1, 3)


def check_triangles_in_defined_cubes(p, T, fnum, axes):
    """each triangle's three points lie on the edges of one cube whose 8 corners are all
    defined (numpy): no triangle of a cube with a NaN corner"""
    idx = on_lattice(p, axes)
    lo, hi = idx.copy(), idx.copy()
    for a, t in enumerate(axes):
        free = idx[:, a] < 0
        k = np.searchsorted(t, p[free, a])
        lo[free, a], hi[free, a] = k - 1, k
    grids = np.meshgrid(*axes, indexing="ij")
    D = ~np.isnan(quiet(fnum, *grids))
    n = [len(t) - 1 for t in axes]
    cell = np.ones(n, bool)
    for off in np.ndindex(2, 2, 2):
        cell &= D[tuple(slice(o, o + m) for o, m in zip(off, n))]
    cmax = np.minimum(lo[T].min(axis=1), np.array(n) - 1)  # cube c: hi - 1 <= c <= lo
    cmin = np.maximum(hi[T].max(axis=1) - 1, 0)
    assert (cmin <= cmax).all(), "a triangle spanning more than one cube"
    ok = np.zeros(len(T), bool)
    for off in np.ndindex(2, 2, 2):
        c = np.minimum(cmin + np.array(off), cmax)
        ok |= cell[c[:, 0], c[:, 1], c[:, 2]]
    assert ok.all(), f"{(~ok).sum()} triangles in cubes with a NaN corner"


SURFACE_RUNS = [("uniform", "interval", True)] + [
    ("interval", o, s) for o in implicit.ORACLES for s in (True, False)]


@pytest.mark.parametrize("name", SURFACES)
def test_surface_points_defined_and_on_crossing_edges(name):
    expr, fnum, gnum, box = SURFACES[name]
    f = implicit.Function(expr, "xyz")
    axes = [lattice(box[2 * a], box[2 * a + 1], RES) for a in range(3)]
    ref = expected_vertices(fnum, gnum, axes)
    assert len(ref) > 100
    for method, oracle, shorten in SURFACE_RUNS:
        m = implicit.surface(f, box, method=method, resolution=RES, oracle=oracle, shorten=shorten)
        p = np.asarray(m.points)
        check_points_on_crossing_edges(p, fnum, axes)
        T = faces(m)
        # every point used by a triangle (none left over from an undefined cell)
        assert len(np.unique(T)) == len(p)
        check_triangles_in_defined_cubes(p, T, fnum, axes)
        # the defined part is the closed-form surface's: same vertices, brute force
        same_point_sets(p, ref)


@pytest.mark.parametrize("name", SURFACES)
def test_surface_interval_equals_uniform_and_shorten(name):
    expr, _, _, box = SURFACES[name]
    f = implicit.Function(expr, "xyz")
    u = implicit.surface(f, box, method="uniform", resolution=RES)
    for shorten in (True, False):
        i = implicit.surface(f, box, method="interval", resolution=RES, shorten=shorten)
        assert np.array_equal(np.asarray(u.points), np.asarray(i.points))
        assert np.array_equal(faces(u), faces(i))


@pytest.mark.parametrize("name", CURVES)
def test_curve_points_defined_and_on_crossing_edges(name):
    expr, fnum, gnum, box = CURVES[name]
    f = implicit.Function(expr, "xy")
    n = 1 << DEPTH
    axes = [lattice(box[0], box[1], n), lattice(box[2], box[3], n)]
    ref = expected_vertices(fnum, gnum, axes)
    assert len(ref) > 50
    for method in implicit.CURVE_METHODS:
        for locate in implicit.LOCATE:
            c = implicit.curve(f, box, method=method, depth=DEPTH, locate=locate)
            p = np.concatenate([np.asarray(q) for q in c.polylines] or [np.zeros((0, 2))])
            assert np.isfinite(p).all(), (method, locate)
            if method == "four-eight":  # diagonals too: ends checked below by the triangles
                continue
            if locate == "linear":
                check_points_on_crossing_edges(p, fnum, axes)
                pts = np.unique(p, axis=0)
                if method in ("uniform", "interval", "affine", "pruned", "hybrid"):
                    same_point_sets(pts, ref)  # full coverage of the lattice's sign changes
            else:  # midpoint / bisection: on the same edges (one free coordinate, defined ends)
                check_points_on_crossing_edges(p, fnum, axes)


@pytest.mark.parametrize("name", CURVES)
def test_four_eight_points_on_defined_triangle_edges(name):
    """4-8: each vertex lies on a leaf-triangle edge (axis or diagonal) whose two ends are
    defined, of opposite signs (brute force over the leaf triangles)"""
    expr, fnum, _, box = CURVES[name]
    f = implicit.Function(expr, "xy")
    for locate in implicit.LOCATE:
        c = implicit.curve(f, box, method="four-eight", depth=DEPTH, locate=locate)
        p = np.unique(np.concatenate([np.asarray(q) for q in c.polylines] or [np.zeros((0, 2))]),
                      axis=0)
        assert len(p) > 20 and np.isfinite(p).all()
        tri = np.asarray(c.triangles).reshape(-1, 3, 2)
        ends = []
        for k in range(3):
            a, b = tri[:, k], tri[:, (k + 1) % 3]
            fa, fb = quiet(fnum, a[:, 0], a[:, 1]), quiet(fnum, b[:, 0], b[:, 1])
            good = ~np.isnan(fa) & ~np.isnan(fb) & ((fa < 0) != (fb < 0))
            ends.append((a[good], b[good]))
        A = np.concatenate([e[0] for e in ends])
        B = np.concatenate([e[1] for e in ends])
        for q in p:  # on segment A-B: collinear and within
            d = B - A
            t = np.einsum("ij,ij->i", q - A, d) / np.einsum("ij,ij->i", d, d)
            off = np.abs((q - A)[:, 0] * d[:, 1] - (q - A)[:, 1] * d[:, 0])
            assert ((t >= -1e-12) & (t <= 1 + 1e-12) & (off <= 1e-12)).any(), (locate, q)


def test_issue_13_reproduction():
    """the report's example: no NaN point for any method (was 593 / 192 surface points, 2 / 215
    curve points NaN)"""
    f = implicit.Function("x^2+y^2+z^2-0.8 + 0*log(0.3-x)", "xyz")
    for m in implicit.SURFACE_METHODS:
        assert not np.isnan(np.asarray(implicit.surface(f, method=m, resolution=32).points)).any()
    g = implicit.Function("x^2+y^2-0.8 + 0*log(0.3-x)", "xy")
    for m in implicit.CURVE_METHODS:
        c = implicit.curve(g, (-1, 1, -1, 1), method=m)
        assert c.polylines and not any(np.isnan(np.asarray(q)).any() for q in c.polylines)


def test_bisection_never_steps_into_nan():
    """a bisection sample that is NaN ends the bisection with the linear interpolation of the
    bracket reached (its ends defined, of opposite signs); reference: the documented steps
    replayed in Python. f = x - 0.3 is NaN on the strip |x - 0.3| < 0.01, inside the crossing
    edges x in [0.25, 0.375] of depth 4; the third midpoint, 0.296875, is NaN."""
    fnum = lambda x: x - 0.3 + 0 * np.sqrt(abs(x - 0.3) - 0.01)
    f = implicit.Function("x - 0.3 + 0*sqrt(abs(x-0.3)-0.01)", "xy")
    c = implicit.curve(f, (-1, 1, -1, 1), method="uniform", depth=4, locate="bisection")
    p = np.concatenate([np.asarray(q) for q in c.polylines])
    a, b = 0.25, 0.375
    fa, fb = fnum(a), fnum(b)
    for _ in range(80):
        m = 0.5 * (a + b)
        fm = quiet(fnum, m)
        if np.isnan(fm):
            x = a + fa / (fa - fb) * (b - a)
            break
        if (fm < 0) == (fa < 0):
            a, fa = m, fm
        else:
            b, fb = m, fm
    assert a == 0.28125 and b == 0.3125  # (the NaN sample was reached)
    assert len(np.unique(p, axis=0)) == 17  # one vertex per row of the lattice
    assert np.isfinite(p).all() and (p[:, 0] == x).all(), np.unique(p[:, 0])


@pytest.mark.parametrize("oracle", implicit.ORACLES)
@pytest.mark.parametrize("name,cut", [("log", 0.3), ("sqrt", 0.2)])
def test_region_bounds_exclude_undefined_points(name, cut, oracle):
    """NaN points are not in {f < 0}: a box proved negative but flagged undefined is not counted
    inside. Closed form: the disc of radius sqrt(0.8) less its segment beyond the cut (x > 0.3,
    resp. y < -0.2). Before: [2.484, 2.540] around the whole disc's 2.513, not 1.783."""
    expr = CURVES[name][0]
    r2 = 0.8
    seg = r2 * np.arccos(cut / np.sqrt(r2)) - cut * np.sqrt(r2 - cut * cut)
    area = np.pi * r2 - seg
    lo, hi = implicit.region(implicit.Function(expr, "xy"), (-1, 1, -1, 1), depth=7,
                             oracle=oracle).area_bounds
    assert lo <= area <= hi, (lo, area, hi)
    assert area - lo < 0.1  # (the lower bound is still tight: the defined inside is proved)


def test_bisect_refuses_a_nan_end():
    """bisect: f NaN at an end has no sign (it bracketed as if >= 0: x - 2 + 0*log(0.5 - x) on
    [-1, 0.5] is NaN at 0.5 only and < 0 elsewhere, no root, and 0.5 was returned as one). A
    defined bracket still works; the root of x - 0.1 is 0.1."""
    with pytest.raises(ValueError, match="b: f is NaN"):
        implicit.bisect("x - 2 + 0*log(0.5-x)", -1, 0.5)
    with pytest.raises(ValueError, match="a: f is NaN"):
        implicit.bisect("x - 2 + 0*log(x+0.3)", -1, 3)
    assert abs(implicit.bisect("x - 0.1 + 0*log(0.3-x)", -1, 0.25) - 0.1) <= 1e-12


def test_classify_nan_is_not_inside():
    """implicit.classify: a point or box where f may be NaN is not certified inside (NaN is not
    < 0); brute force: numpy says f is NaN at (0.5, 0) and (0.9, 0.9), -0.8 at the origin."""
    expr, fnum = CURVES["log"][0], CURVES["log"][1]
    f = implicit.Function(expr, "xy")
    p = np.array([[0.5, 0.0], [0.0, 0.0], [0.9, 0.9]])
    v = quiet(fnum, p[:, 0], p[:, 1])
    assert np.isnan(v[0]) and v[1] < 0 and np.isnan(v[2])
    c = implicit.classify(f, p)
    assert c[0] != -1 and c[1] == -1 and c[2] != -1
    # a box reaching into the undefined part: not inside either
    assert implicit.classify(f, np.array([[0.0, 0.0]]), np.array([[0.5, 0.1]]))[0] != -1

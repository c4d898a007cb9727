"""Curves, regions, surfaces, trees, solids and bad input of lisse.implicit. References: closed
forms, scikit-image (find_contours, marching_cubes) and brute force."""
import numpy as np
import pytest

import lisse
from lisse import implicit as I

CIRCLE = I.Function("x^2 + y^2 - 1", "xy")
BOX2 = (-1.5, 1.5, -1.5, 1.5)


def cassini(a, b):
    return I.Function(f"(x^2 + y^2)^2 - 2*{a}^2*(x^2 - y^2) - ({b}^4 - {a}^4)", "xy")


@pytest.mark.parametrize("method", I.CURVE_METHODS)
def test_circle_every_method(method):
    depth = 8
    r = I.curve(CIRCLE, BOX2, method=method, depth=depth)
    h = 3.0 / 2**depth
    assert len(r.polylines) == 1 and r.closed == [True]
    assert abs(r.length - 2 * np.pi) < 2 * np.pi * h  # chords: length converges as O(h^2)
    v = r.polylines[0]
    assert np.abs(np.hypot(v[:, 0], v[:, 1]) - 1).max() <= h  # mesh -> curve within a cell
    t = np.linspace(0, 2 * np.pi, 2000)  # curve -> mesh (to vertices) within the cell size
    circle = np.column_stack([np.cos(t), np.sin(t)])
    d = np.min(np.linalg.norm(circle[:, None, :] - v[None, ::1, :], axis=2), axis=1)
    assert d.max() <= 2 * h
    assert r.stats["point_evaluations"] + r.stats["interval_evaluations"] > 0


def test_adaptive_evaluates_far_less_than_uniform():
    u = I.curve(CIRCLE, BOX2, method="uniform", depth=10).stats
    a = I.curve(CIRCLE, BOX2, method="interval", depth=10).stats
    o = I.curve(CIRCLE, BOX2, method="optimistic", depth=10).stats
    assert a["interval_evaluations"] * 20 < u["point_evaluations"]
    assert o["interval_evaluations"] < a["interval_evaluations"]


@pytest.mark.parametrize("b,components", [(1.05, 1), (0.95, 2)])
@pytest.mark.parametrize("method", ["uniform", "interval", "affine", "optimistic", "four-eight"])
def test_cassini_components(b, components, method):
    r = I.curve(cassini(1.0, b), (-1.8, 1.8, -1.8, 1.8), method=method, depth=9)
    assert len(r.polylines) == components and all(r.closed)


def test_lemniscate_singular_point():
    r = I.curve(cassini(1.0, 1.0), (-1.8, 1.8, -1.8, 1.8), method="interval", depth=9)
    h = 3.6 / 2**9
    pts = np.concatenate(r.polylines)
    assert np.hypot(pts[:, 0], pts[:, 1]).min() <= h  # the curve passes through the node
    assert r.stats["undecided_cells"] + r.stats["boundary_cells"] > 0


def test_devils_curve_against_skimage():
    import skimage.measure as skimage
    f = I.Function("y^2*(y^2 - 0.64) - x^2*(x^2 - 1) + 0.01", "xy")
    box = (-1.6, 1.6, -1.6, 1.6)
    n = 1024
    xs = np.linspace(-1.6, 1.6, n + 1)
    X, Y = np.meshgrid(xs, xs, indexing="ij")
    F = Y**2 * (Y**2 - 0.64) - X**2 * (X**2 - 1) + 0.01
    ref = skimage.find_contours(F, 0.0)
    for method in ("interval", "uniform", "hybrid"):
        r = I.curve(f, box, method=method, depth=10)
        assert len(r.polylines) == len(ref)
        assert all(r.closed) == all(np.allclose(c[0], c[-1]) for c in ref)


def test_bisection_tolerance():
    f = cassini(1.0, 1.05)
    r = I.curve(f, (-1.8, 1.8, -1.8, 1.8), method="interval", depth=6, locate="bisection",
                tolerance=1e-10)
    assert np.abs(f(np.concatenate(r.polylines))).max() <= 1e-10
    lin = I.curve(f, (-1.8, 1.8, -1.8, 1.8), method="interval", depth=6, locate="linear")
    mid = I.curve(f, (-1.8, 1.8, -1.8, 1.8), method="interval", depth=6, locate="midpoint")
    err = lambda q: np.abs(f(np.concatenate(q.polylines))).max()
    assert err(r) < err(lin) < err(mid)


def test_quadtree_classes_are_proven():
    r = I.curve(CIRCLE, BOX2, method="interval", depth=6)
    cells, cls = r.cells, r.cell_class
    lo, hi = CIRCLE.interval(cells[:, [0, 2]], cells[:, [1, 3]])
    assert (lo[cls == 0] > 0).all() and (hi[cls == 1] < 0).all()
    q = I.Quadtree.from_df(r.quadtree.df, 2, BOX2)
    assert q.df == r.quadtree.df


def test_uniform_marks_saddles():
    # a saddle inside one cell: corners alternate in sign, the centre value decides
    f = I.Function("(x - 0.01)*(y - 0.02) - 0.0001", "xy")
    r = I.curve(f, (-1, 1, -1, 1), method="uniform", depth=4)
    assert len(r.ambiguous) == 1
    x0, x1, y0, y1 = r.ambiguous[0]
    assert x0 < 0.01 < x1 and y0 < 0.02 < y1
    assert len(r.polylines) == 2  # centre value > 0: the negative corners stay apart


def test_region_area_bounds():
    r = I.region(CIRCLE, BOX2, depth=8)
    lo, hi = r.area_bounds
    assert lo < np.pi < hi and hi - lo < 0.1
    assert (r.classify(np.array([[0.0, 0.0], [1.4, 1.4]])) == [-1, 1]).all()
    assert (I.classify(CIRCLE, np.array([[0.0, 0.0], [1.4, 1.4], [1.0, 0.0]])) == [-1, 1, 0]).all()


# ---- surfaces --------------------------------------------------------------------------------

def check_closed_manifold(m):
    tri = np.asarray(m.face_vertices).reshape(-1, 3)
    directed = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    und = np.sort(directed, axis=1)
    _, counts = np.unique(und, axis=0, return_counts=True)
    assert (counts == 2).all(), "an edge not in exactly two triangles"
    _, dcounts = np.unique(directed, axis=0, return_counts=True)
    assert (dcounts == 1).all(), "inconsistent orientation"
    assert len(np.unique(np.sort(tri, axis=1), axis=0)) == len(tri), "duplicate faces"
    p = np.asarray(m.points)
    vol = np.einsum("ij,ij->i", p[tri[:, 0]], np.cross(p[tri[:, 1]], p[tri[:, 2]])).sum() / 6
    return vol


def skimage_euler(f, box, n):
    import skimage.measure as measure
    xs = [np.linspace(box[2 * a], box[2 * a + 1], n + 1) for a in range(3)]
    X, Y, Z = np.meshgrid(*xs, indexing="ij")
    vol = f(np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])).reshape(X.shape)
    v, t, _, _ = measure.marching_cubes(vol, 0.0)
    e = np.unique(np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), 1), axis=0)
    return len(v) - len(e) + len(t)


SURFACES = {
    "sphere": ("x^2 + y^2 + z^2 - 1", (-1.21, 1.2, -1.2, 1.19, -1.22, 1.2), 2),
    "torus": ("(sqrt(x^2 + y^2) - 0.7)^2 + z^2 - 0.09", (-1.1, 1.1, -1.1, 1.1, -0.5, 0.5), 0),
    "genus-2": ("min((sqrt((x+0.9)^2 + y^2) - 0.9)^2 + z^2 - 0.09, "
                "(sqrt((x-0.9)^2 + y^2) - 0.9)^2 + z^2 - 0.09)", (-2.3, 2.3, -1.3, 1.3, -0.5, 0.5), -2),
    "tanglecube": ("x^4 - 5*x^2 + y^4 - 5*y^2 + z^4 - 5*z^2 + 11.8", (-3.1, 3.1) * 3, None),
}


@pytest.mark.parametrize("name", list(SURFACES))
def test_surface_topology(name):
    expr, box, chi = SURFACES[name]
    f = I.Function(expr, "xyz")
    n = 64
    m = I.surface(f, box, resolution=n)
    vol = check_closed_manifold(m)
    assert vol > 0  # normals point towards f > 0 (outwards)
    ref = skimage_euler(f, box, n)
    assert m.euler_characteristic == ref
    if chi is not None:
        assert m.euler_characteristic == chi
    mi = I.surface(f, box, method="interval", resolution=n)
    np.testing.assert_array_equal(np.asarray(mi.points), np.asarray(m.points))
    np.testing.assert_array_equal(np.asarray(mi.face_vertices), np.asarray(m.face_vertices))


def test_sphere_and_torus_hausdorff():
    for n in (32, 64):
        box = (-1.2, 1.2) * 3
        h = 2.4 / n
        p = np.asarray(I.surface("x^2 + y^2 + z^2 - 1", box, resolution=n).points)
        assert np.abs(np.linalg.norm(p, axis=1) - 1).max() <= h
        m = I.surface("(sqrt(x^2 + y^2) - 0.7)^2 + z^2 - 0.09", box, resolution=n)
        p = np.asarray(m.points)
        assert np.abs(np.hypot(np.hypot(p[:, 0], p[:, 1]) - 0.7, p[:, 2]) - 0.3).max() <= h
        # surface -> mesh: dense samples of the true sphere lie within h of a vertex
        rng = np.random.default_rng(n)
        s = rng.normal(size=(500, 3))
        s /= np.linalg.norm(s, axis=1, keepdims=True)
        q = np.asarray(I.surface("x^2 + y^2 + z^2 - 1", box, resolution=n).points)
        d = np.min(np.linalg.norm(s[:, None] - q[None], axis=2), axis=1)
        assert d.max() <= 2 * h


def test_same_vertex_set_as_skimage():
    import skimage.measure as measure
    box = (-1.23, 1.19, -1.21, 1.2, -1.2, 1.22)
    n = 40
    f = I.Function("x^2 + 2*y^2 + z^2 - 1 + 0.3*sin(3*x)", "xyz")
    m = I.surface(f, box, resolution=n)
    xs = [np.linspace(box[2 * a], box[2 * a + 1], n + 1) for a in range(3)]
    X, Y, Z = np.meshgrid(*xs, indexing="ij")
    vol = f(np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])).reshape(X.shape)
    v, t, _, _ = measure.marching_cubes(vol, 0.0, method="lewiner")
    sp = np.array([(box[2 * a + 1] - box[2 * a]) / n for a in range(3)])
    v = v * sp + np.array(box[0::2])
    ours = np.asarray(m.points)
    assert len(ours) == len(v)
    a = np.lexsort(np.round(ours / sp * 1e4).T[::-1])
    b = np.lexsort(np.round(v / sp * 1e4).T[::-1])
    np.testing.assert_allclose(ours[a], v[b], atol=1e-5 * sp.max())


def test_interval_surface_equal_on_gyroid_and_fewer_evaluations():
    g = "sin(x)*cos(y) + sin(y)*cos(z) + sin(z)*cos(x)"
    box = (-3.0, 3.1, -3.05, 3.0, -3.0, 3.02)
    mu, su = I.surface(g, box, resolution=48, return_stats=True)
    mi, si = I.surface(g, box, method="interval", resolution=48, return_stats=True)
    np.testing.assert_array_equal(np.asarray(mi.face_vertices), np.asarray(mu.face_vertices))
    np.testing.assert_array_equal(np.asarray(mi.points), np.asarray(mu.points))
    s, ss = I.surface("x^2+y^2+z^2-1", (-1.2, 1.2) * 3, resolution=128, return_stats=True)
    _, si = I.surface("x^2+y^2+z^2-1", (-1.2, 1.2) * 3, method="interval", resolution=128,
                      return_stats=True)
    assert si["point_evaluations"] + si["interval_evaluations"] < 0.2 * ss["point_evaluations"]


def test_random_blobs_closed_and_manifold():
    rng = np.random.default_rng(7)
    for trial in range(12):
        k = rng.integers(2, 6)
        c = rng.uniform(-0.5, 0.5, (k, 3))
        terms = " + ".join(f"exp(-((x-{a})^2 + (y-{b})^2 + (z-{d})^2)/0.05)" for a, b, d in c)
        f = I.Function(f"0.5 - ({terms})", "xyz")
        m = I.surface(f, (-1, 1.01, -1.02, 1, -1, 1), resolution=int(rng.integers(12, 40)))
        if m.n_faces:
            check_closed_manifold(m)


@pytest.mark.parametrize("res", [(1, 1, 1), (2, 3, 1), (63, 5, 4), (64, 9, 3), (65, 17, 33),
                                 (130, 7, 12), (5, 129, 6), (37, 50, 23)])
def test_interval_surface_equals_uniform_on_any_grid(res):
    # Row bitmaps span several 64-bit words, axes of one or two cells, surfaces cut by the box:
    # the pruned mesh must still be the uniform one, vertex for vertex and triangle for triangle.
    rng = np.random.default_rng(sum(res))
    c = rng.uniform(-0.6, 0.6, (4, 3))
    terms = " + ".join(f"exp(-((x-{a})^2 + (y-{b})^2 + (z-{d})^2)/0.08)" for a, b, d in c)
    f = I.Function(f"0.45 - ({terms})", "xyz")
    box = (-0.9, 0.93, -0.8, 0.9, -0.7, 0.75)
    mu = I.surface(f, box, resolution=res)
    mi, st = I.surface(f, box, method="interval", resolution=res, return_stats=True)
    assert mu.n_faces > 0 or min(res) < 3  # coarse grids may miss the blobs
    np.testing.assert_array_equal(np.asarray(mi.points), np.asarray(mu.points))
    np.testing.assert_array_equal(np.asarray(mi.face_vertices), np.asarray(mu.face_vertices))
    assert st["cells_meshed"] == I.surface(f, box, resolution=res, return_stats=True)[1]["cells_meshed"]


@pytest.mark.parametrize("x0", [0.635, 0.645, 1.275, 1.285])
def test_interval_surface_equals_uniform_across_bitmap_words(x0):
    # A wavy sheet through cell 63, 64, 127 or 128 of every row: the corners on both sides of a
    # 64-bit word boundary must be evaluated in every plane.
    f = I.Function(f"x - {x0} - 0.004*sin(5*y + 7*z)", "xyz")
    box = (0.0, 1.3, -1.0, 1.0, -1.0, 1.0)
    mu = I.surface(f, box, resolution=(130, 20, 24))
    mi = I.surface(f, box, method="interval", resolution=(130, 20, 24))
    assert mu.n_faces > 0
    np.testing.assert_array_equal(np.asarray(mi.points), np.asarray(mu.points))
    np.testing.assert_array_equal(np.asarray(mi.face_vertices), np.asarray(mu.face_vertices))


def test_solids_and_csg():
    s = I.sphere((0.1, 0, 0), 0.8)
    m = I.surface(s, (-1, 1) * 3, resolution=48)
    p = np.asarray(m.points)
    assert np.abs(np.linalg.norm(p - [0.1, 0, 0], axis=1) - 0.8).max() < 2 / 48
    d = I.difference(I.box((-0.7,) * 3, (0.7,) * 3), I.sphere(radius=0.85))
    md = I.surface(d, (-1, 1) * 3, resolution=40)
    check_closed_manifold(md)
    u = I.union(I.torus(0.6, 0.2), I.cylinder(0.15, axis="x"))
    assert I.surface(u, (-1.1, 1.1) * 3, resolution=40).n_faces > 0
    for g in (I.cone(0.5), I.plane((0, 0, 1), 0.2)):
        assert len(g(np.zeros((1, 3)))) == 1


def test_csg_of_many_solids():
    """union / intersection of thousands of solids, all at once or one at a time, are the min
    / max of their distances (numpy); building them costs no re-parse per step (a chain of
    1,000 pairwise unions took 4 s), and a chain beyond the parser's nesting limit says how to
    build it instead."""
    import time
    rng = np.random.default_rng(3)
    centres, q = rng.random((3000, 3)) * 10, rng.random((300, 3)) * 10
    spheres = [I.sphere(tuple(c), 0.3) for c in centres]
    dist = np.linalg.norm(q[:, None, :] - centres[None, :, :], axis=2) - 0.3
    t = time.process_time()
    chain = spheres[0]
    for s in spheres[1:1500]:
        chain = I.union(chain, s)
    assert time.process_time() - t < 2.0  # (generous: about 0.02 s here)
    np.testing.assert_array_equal(chain(q), dist[:, :1500].min(axis=1))
    np.testing.assert_array_equal(I.union(*spheres)(q), dist.min(axis=1))
    np.testing.assert_array_equal(I.intersection(*spheres[:777])(q), dist[:, :777].max(axis=1))
    np.testing.assert_array_equal(I.minimum(spheres[0], 0.5, spheres[1])(q),
                                  np.minimum(dist[:, :2].min(axis=1), 0.5))
    for s in spheres[1500:2500]:
        chain = I.union(chain, s)
    with pytest.raises(ValueError, match=r"(?s)nested too deeply.*union\(\*solids\)") as err:
        chain(q)
    # the message shows the text around the column, not the 230 kB of it
    assert len(str(err.value)) < 600 and "\n  ..." in str(err.value)


# ---- trees -----------------------------------------------------------------------------------

def random_image(rng, k, d=2):
    img = np.zeros((2**k,) * d, bool)
    for _ in range(6):  # random blocks so that the tree has structure at several levels
        lv = rng.integers(0, k + 1)
        s = 2 ** (k - lv)
        o = rng.integers(0, 2**lv, d) * s
        img[tuple(slice(a, a + s) for a in o)] = rng.random() < 0.7
    img ^= rng.random(img.shape) < 0.02
    return img


def test_quadtree_against_brute_force():
    rng = np.random.default_rng(11)
    for _ in range(20):
        a, b = random_image(rng, 5), random_image(rng, 5)
        qa, qb = I.Quadtree.from_image(a), I.Quadtree.from_image(b)
        np.testing.assert_array_equal(qa.to_image(5), a)
        assert I.Quadtree.from_df(qa.df).df == qa.df
        assert np.isclose(qa.area(), a.sum() / a.size)
        if a.any():
            ij = np.argwhere(a) + 0.5
            np.testing.assert_allclose(qa.centroid(), ij.mean(0) / 32)
        np.testing.assert_array_equal(qa.union(qb).to_image(5), a | b)
        np.testing.assert_array_equal(qa.intersection(qb).to_image(5), a & b)
        assert qa.union(qb) == I.Quadtree.from_image(a | b)  # condensed
        for p in rng.random((20, 2)):
            sym = qa.locate(p)[0]
            assert (sym == "B") == a[int(p[0] * 32), int(p[1] * 32)]
        leaves = qa.leaves()
        for li in rng.choice(len(leaves), min(5, len(leaves)), replace=False):
            for axis in (0, 1):
                for side in (-1, 1):
                    got = set(qa.neighbours(li, axis, side))
                    _, lo, hi, _ = leaves[li]
                    # brute force: leaves holding a pixel just across the face
                    lo_px, hi_px = (lo * 32).astype(int), (hi * 32).astype(int)
                    idx = lo_px[axis] - 1 if side < 0 else hi_px[axis]
                    want = set()
                    if 0 <= idx < 32:
                        o = 1 - axis
                        for t in range(lo_px[o], hi_px[o]):
                            q = np.zeros(2)
                            q[axis], q[o] = (idx + 0.5) / 32, (t + 0.5) / 32
                            for j, (_, l2, h2, _) in enumerate(leaves):
                                if (q >= l2).all() and (q < h2).all():
                                    want.add(j)
                    assert got == want


def test_bintree_3d_cycles_axes():
    rng = np.random.default_rng(12)
    for _ in range(5):
        a, b = random_image(rng, 3, 3), random_image(rng, 3, 3)
        ta, tb = I.Bintree.from_image(a), I.Bintree.from_image(b)
        np.testing.assert_array_equal(ta.to_image(9), a)
        assert I.Bintree.from_df(ta.df, 3).df == ta.df
        np.testing.assert_array_equal(ta.union(tb).to_image(9), a | b)
        np.testing.assert_array_equal(ta.intersection(tb).to_image(9), a & b)
        assert np.isclose(ta.area(), a.mean())


# ---- small tools -----------------------------------------------------------------------------

def test_point_in_polygon_against_winding_number():
    rng = np.random.default_rng(4)
    t = np.sort(rng.uniform(0, 2 * np.pi, 12))
    r = rng.uniform(0.4, 1.0, 12)
    poly = np.column_stack([r * np.cos(t), r * np.sin(t)])  # star-shaped, simple
    pts = rng.uniform(-1.1, 1.1, (2000, 2))
    d = poly[None] - pts[:, None]
    ang = np.arctan2(d[..., 1], d[..., 0])
    w = np.angle(np.exp(1j * np.diff(np.concatenate([ang, ang[:, :1]], 1), axis=1))).sum(1)
    np.testing.assert_array_equal(I.point_in_polygon(poly, pts), np.abs(w) > np.pi)
    sq = [[0, 0], [1, 0], [1, 1], [0, 1]]
    # documented: a vertex on the ray counts once; these edge points are deterministic
    assert I.point_in_polygon(sq, [[0.5, 0.5]])[0] and not I.point_in_polygon(sq, [[1.5, 0.5]])[0]


def test_bisect():
    assert abs(I.bisect("x^2 - 2", 0.0, 2.0, 1e-14) - np.sqrt(2)) < 1e-13
    assert abs(I.bisect(np.cos, 1.0, 2.0) - np.pi / 2) < 1e-11


def test_cli(tmp_path):
    out = tmp_path / "c.obj"
    assert I.main_implicit(["x^2 + y^2 - 1", "--box", "-2", "2", "-2", "2", "--depth", "5",
                            "-o", str(out)]) == 0
    assert out.read_text().count("\nl ") + out.read_text().startswith("l ") >= 1
    svg = tmp_path / "c.svg"
    assert I.main_implicit(["x^2 + y^2 - 1", "--box", "-2", "2", "-2", "2", "-o", str(svg)]) == 0
    mesh = tmp_path / "s.obj"
    assert I.main_implicit(["x^2+y^2+z^2-1", "--box", "-2", "2", "-2", "2", "-2", "2",
                            "--resolution", "16", "-o", str(mesh)]) == 0
    assert lisse.read(str(mesh)).is_closed


# ---- bad input -------------------------------------------------------------------------------

def test_bad_input():
    with pytest.raises(ValueError, match="column 7"):
        I.Function("x^2 + * y", "xy")
    with pytest.raises(ValueError, match="unknown name 'foo'"):
        I.Function("foo(x) + y", "xy")
    with pytest.raises(ValueError, match="column"):
        I.Function("(x + y", "xy")
    with pytest.raises(ValueError, match="min .* >= max"):
        I.curve(CIRCLE, (1, -1, -1, 1))
    with pytest.raises(ValueError, match="NaN"):
        I.curve(CIRCLE, (np.nan, 1, -1, 1))
    with pytest.raises(ValueError, match="GiB"):
        I.surface("x+y+z", resolution=100000)
    with pytest.raises(ValueError, match="layer need"):  # the interval method's planes too
        I.surface("x+y+z", method="interval", resolution=(60000, 60000, 2))
    with pytest.raises(ValueError, match="method"):
        I.curve(CIRCLE, BOX2, method="magic")
    with pytest.raises(ValueError, match="depth"):
        I.curve(CIRCLE, BOX2, depth=float("nan"))
    with pytest.raises(ValueError, match="finite"):
        I.sphere(radius=float("nan"))
    with pytest.raises(ValueError, match="points"):
        CIRCLE(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="lo > hi"):
        CIRCLE.interval(np.ones((1, 2)), np.zeros((1, 2)))
    with pytest.raises(ValueError, match="variables"):
        I.Function("x", "xyzw")

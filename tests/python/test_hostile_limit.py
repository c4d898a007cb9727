"""The limit surface at vertices of very high valence and on hostile cages: no hang, no blow-up,
no silent wrong answer (issue 13). References: OpenSubdiv's Far (limit points and tangents),
libigl (closest points of a dense tessellation), closed-form bounds."""
import time
import warnings

import numpy as np
import pytest

import lisse


def _fan(n, closed=True, quad=False):
    """A fan of n triangles (or quads) around vertex 0, lifted: the centre and every other rim
    vertex raised (not flat, so tangents and normals mean something)."""
    if quad:
        m = 2 * n
        a = np.arange(m) * 2 * np.pi / m
        r = 1 + 0.3 * (np.arange(m) % 2)
        p = np.vstack([[0, 0, 0], np.c_[r * np.cos(a), r * np.sin(a), np.zeros(m)]])
        k = np.arange(n)
        f = np.c_[np.zeros(n, int), 1 + 2 * k, 2 + 2 * k, 1 + (2 * k + 2) % m]
    else:
        a = np.arange(n) * 2 * np.pi / n
        p = np.vstack([[0, 0, 0], np.c_[np.cos(a), np.sin(a), np.zeros(n)]])
        k = np.arange(n)
        f = np.c_[np.zeros(n, int), 1 + k, 1 + (k + 1) % n]
    if not closed:
        f = f[:-1]
    p[0, 2], p[1::2, 2] = 0.5, 0.1
    return lisse.Mesh(p, f)


def _within(call, seconds):
    """A hang guard (the cases below took 10 to 60 s before their fixes), not a benchmark."""
    t0 = time.perf_counter()
    result = call()
    assert time.perf_counter() - t0 < seconds
    return result


@pytest.mark.parametrize("scheme,closed", [("catmull-clark", True), ("catmull-clark", False),
                                           ("loop", True)])
def test_points_at_a_vertex_of_high_valence_are_its_limit(scheme, closed):
    # (u, v) = (0, 0) of a fan face is the centre: the point is Far's limit point, and du x dv
    # is along Far's limit normal (T1 x T2). These points walked 30 levels down, each level
    # refining the centre's whole ring.
    n = 2000
    s = lisse.SubdivisionSurface(_fan(n, closed), scheme)
    faces = np.arange(0, n - 1, 97)
    ev = _within(lambda: s.evaluate(faces, np.zeros((len(faces), 2)), 1), 10.0)
    # (Far's masks assume quads under Catmull-Clark: its limit of the triangles' level 0 is
    # not the limit; vertex 0 keeps its number at level 1)
    far = s.limit_points(1 if scheme == "catmull-clark" else 0, backend="opensubdiv")
    np.testing.assert_allclose(ev.positions, np.tile(far.positions[0], (len(faces), 1)),
                               atol=1e-12)
    ref = np.cross(far.du[0], far.dv[0])
    ours = np.cross(ev.du, ev.dv)
    cos = np.abs(ours @ ref) / np.linalg.norm(ours, axis=1) / np.linalg.norm(ref)
    assert cos.min() > 1 - 1e-9


def test_low_valence_extraordinary_points_stay_exact():
    # the same limit-mask path at the centres of triangles (valence 3 under Catmull-Clark) and
    # at the pole of a cone of 5: positions equal to Far's limit of the vertices of level 1
    m = _fan(5)
    s = lisse.SubdivisionSurface(m)
    far1 = s.limit_points(1, backend="opensubdiv")
    # level 1: vertices 0..5 the cage's, then 5 face points (one per triangle), then edges
    centres = np.arange(5)
    ev = s.evaluate(centres, np.tile([0.5, 0.5], (5, 1)), 1)
    np.testing.assert_allclose(ev.positions, far1.positions[6 + centres], atol=1e-12)


def test_a_fan_of_many_triangles_tessellates_in_seconds():
    # 8,000 triangles (a 0.2 MB OBJ): the centre's tessellation point sits on 16,000 open
    # sides, matched pairwise (quadratic) before; 20,000 took 55 s in all
    n = 8000
    s = lisse.SubdivisionSurface(_fan(n))
    tess, normals = _within(lambda: s.tessellate(4), 10.0)
    assert tess.n_faces == n * 3 * 4 and np.isfinite(normals).all()
    assert tess.is_manifold
    # the centre's normal is the limit normal (Far's T1 x T2, at level 1: quads)
    far = s.limit_points(1, backend="opensubdiv")
    ref = np.cross(far.du[0], far.dv[0])
    ref /= np.linalg.norm(ref)
    at = np.argmin(np.linalg.norm(np.asarray(tess.points) - far.positions[0], axis=1))
    assert np.linalg.norm(np.asarray(tess.points)[at] - far.positions[0]) < 1e-12
    assert abs(normals[at] @ ref) > 1 - 1e-9


def test_an_open_fan_of_many_triangles_tessellates_in_seconds():
    # the open fan's centre is a boundary (crease) vertex: regularGrid walked its 20,000 edges
    # for each of its faces, at every level (97 s for tessellate(4))
    n = 8000
    s = lisse.SubdivisionSurface(_fan(n, closed=False))
    tess, normals = _within(lambda: s.tessellate(4), 10.0)
    assert tess.n_faces == (n - 1) * 3 * 4 and np.isfinite(normals).all()
    far = s.limit_points(1, backend="opensubdiv")
    at = np.argmin(np.linalg.norm(np.asarray(tess.points) - far.positions[0], axis=1))
    assert np.linalg.norm(np.asarray(tess.points)[at] - far.positions[0]) < 1e-12


def test_an_open_fan_of_many_quads_tessellates_in_seconds():
    # the same walk in the cage's own regular-patch pass (its level had no vertex -> corner
    # index, so regularGrid counted the centre's faces by walking its edges, per face): a
    # 20,000-quad open fan took 4.2 s CPU, quadratic in n; 0.5 s now (Far holds 32,767 faces
    # at a vertex at most)
    n = 30000
    s = lisse.SubdivisionSurface(_fan(n, closed=False, quad=True))
    tess, normals = _within(lambda: s.tessellate(4), 10.0)
    assert tess.n_faces == (n - 1) * 16 and np.isfinite(normals).all()
    far = s.limit_points(0, backend="opensubdiv")
    at = np.argmin(np.linalg.norm(np.asarray(tess.points) - far.positions[0], axis=1))
    assert np.linalg.norm(np.asarray(tess.points)[at] - far.positions[0]) < 1e-12


def _queries_off_a_fan_of_1000():
    """The fan of 1,000 triangles and 20 queries 0.01 off its limit (along the normal, either
    side), near its centre."""
    n = 1000
    s = lisse.SubdivisionSurface(_fan(n))
    rng = np.random.default_rng(5)
    k = 20
    faces = rng.integers(0, n, k)
    uv = rng.random((k, 2)) * 0.02
    ev = s.evaluate(faces, uv, 1)
    normal = np.cross(ev.du, ev.dv)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    return s, ev.positions + 0.01 * normal * rng.choice([-1, 1], (k, 1))


def test_closest_point_near_a_vertex_of_high_valence_finds_the_near_surface():
    # queries 0.01 off the surface (along its normal) close to the centre of a fan of 1,000:
    # a limit point lies at 0.01. Newton's clipped steps ran to the centre itself (0.1 away at
    # valence 4,000); the damped steps only go downhill, and an answer pressing against a
    # neighbouring sector continues there (it stopped up to 6e-6 farther than 0.01).
    s, q = _queries_off_a_fan_of_1000()
    f, cuv, pos, dist = _within(lambda: s.closest_point(q, rate=2), 20.0)
    assert (dist <= 0.01 + 1e-12).all(), dist.max() - 0.01
    np.testing.assert_allclose(s.evaluate(f, cuv).positions, pos, atol=1e-12)


def _nearest_of_a_limit_grid(s, q, m, pieces):
    """The distance from each query to the nearest of m x m limit points (our evaluate) on
    uv in [0, 0.05]^2 of every face, the faces in `pieces` pieces (to bound memory)."""
    cKDTree = pytest.importorskip("scipy.spatial").cKDTree
    g = np.linspace(0, 0.05, m)
    grid = np.c_[np.repeat(g, len(g)), np.tile(g, len(g))]
    ref = np.full(len(q), np.inf)
    for part in np.array_split(np.arange(s.mesh.n_faces), pieces):
        points = s.evaluate(np.repeat(part, len(grid)).astype(np.int32),
                            np.tile(grid, (len(part), 1))).positions
        ref = np.minimum(ref, cKDTree(points).query(q)[0])
    return ref


def test_closest_point_at_valence_1000_no_farther_than_a_dense_limit_grid():
    # the queries of the test above (0.01 off the limit, near the centre of a fan of 1,000),
    # against the nearest of a dense grid of limit points (our evaluate; Bfr refuses this
    # valence) on every sector near the centre: uv in [0, 0.05]^2 of each triangle's sub-face 0
    # (the sub-face at the centre), 101 x 101 each. Newton in (u, v) crawled along the circular
    # valley of the distance about the centre and stopped up to 1.1e-5 farther than the true
    # closest point (9e-6 farther than this grid's); in polar coordinates about the centre it
    # ended within 1.3e-6 of the true one, pressing against a neighbouring sector, where it now
    # continues. Exact now: no farther than the grid, and orthogonal to both tangents.
    pytest.importorskip("scipy.spatial")
    s, q = _queries_off_a_fan_of_1000()
    t0 = time.process_time()
    f, cuv, pos, dist = s.closest_point(q, rate=2)
    assert time.process_time() - t0 < 30.0  # a hang guard (CPU seconds), not a benchmark
    np.testing.assert_allclose(s.evaluate(f, cuv).positions, pos, atol=1e-12)
    ref = _nearest_of_a_limit_grid(s, q, 101, 8)  # (peak memory a quarter of one piece's)
    assert (dist <= ref + 1e-12).all(), (dist - ref).max()
    ev = s.evaluate(f, cuv, 1)
    r = (pos - q) / dist[:, None]
    for d in (ev.du, ev.dv):
        cos = np.abs((r * d).sum(1)) / np.linalg.norm(d, axis=1)
        assert cos.max() < 1e-9, cos.max()


def test_closest_point_no_farther_than_a_dense_tessellation_at_valence_200():
    igl = pytest.importorskip("igl")
    n = 200
    s = lisse.SubdivisionSurface(_fan(n))
    rng = np.random.default_rng(2)
    q = np.c_[rng.uniform(-0.6, 0.6, (40, 2)), rng.uniform(0.2, 0.6, 40)]
    f, uv, pos, dist = s.closest_point(q, rate=2)
    fine, _ = s.tessellate(32)
    V = np.asarray(fine.points)
    fs = np.asarray(fine.face_sizes)
    fo = np.asarray(fine.face_offsets)[:-1]
    fv = np.asarray(fine.face_vertices)
    T = np.vstack([np.c_[fv[fo[fs > j + 2]], fv[fo[fs > j + 2] + j + 1], fv[fo[fs > j + 2] + j + 2]]
                   for j in range(fs.max() - 2)]).astype(np.int64)
    ref = np.sqrt(igl.point_mesh_squared_distance(q, V, T)[0])
    # the rate-32 tessellation's own deviation from the limit: at most its cells' sagitta
    # (cells of 1/64 of a unit-size fan: well below 1e-4)
    assert (dist <= ref + 1e-4).all(), (dist - ref).max()


def test_opensubdiv_backend_bounds_its_work_at_high_valence():
    # Bfr's cost per face grows as the square of the faces at its busiest vertex: a request
    # for every face of a fan of 400 took 33 s; it is refused at once, naming the vertex
    s = lisse.SubdivisionSurface(_fan(400))
    with pytest.raises(lisse.TopologyError, match="vertex 0 is in 400 faces"):
        _within(lambda: s.evaluate(np.arange(400), np.full((400, 2), 0.1), backend="opensubdiv"),
                2.0)
    with pytest.raises(lisse.TopologyError, match="vertex 0 is in 400 faces"):
        _within(lambda: s.tessellate(4, backend="opensubdiv"), 2.0)
    # a single face at a vertex of more than 1,000 faces too (seconds and a quarter GB each)
    big = lisse.SubdivisionSurface(_fan(1001))
    with pytest.raises(lisse.TopologyError, match="vertex 0 is in 1001 faces"):
        big.evaluate([0], [[0.2, 0.2]], backend="opensubdiv")
    # interleaved requests on a few faces build each face's surface once, and agree with ours
    few = np.array([0, 1, 0, 1, 0])
    q = np.tile([[0.2, 0.2]], (5, 1))
    np.testing.assert_allclose(s.evaluate(few, q, backend="opensubdiv").positions,
                               s.evaluate(few, q).positions, atol=1e-9)


def test_opensubdiv_backend_weighs_large_faces_at_high_valence():
    # Bfr's cost per face grows with the points of the fan's faces too: every face of a fan of
    # 290 octagons took 5.9 s (290 triangles 0.9 s); it is refused at once, and a fan of 200
    # octagons (2 s) is still Bfr's to evaluate
    def fan(n, sides):
        m = (sides - 2) * n
        a = np.arange(m) * 2 * np.pi / m
        p = np.vstack([[0, 0, 0.5], np.c_[np.cos(a), np.sin(a), 0.1 * (np.arange(m) % 2)]])
        f = 1 + (sides - 2) * np.arange(n)[:, None] + np.arange(sides - 1)
        f[:, -1] = 1 + (sides - 2) * (np.arange(n) + 1) % m
        return lisse.SubdivisionSurface(lisse.Mesh(p, np.c_[np.zeros(n, int), f]))
    s = fan(290, 8)
    with pytest.raises(lisse.TopologyError, match="vertex 0 is in 290 faces"):
        _within(lambda: s.evaluate(np.arange(290), np.full((290, 2), 0.1), backend="opensubdiv"),
                1.0)
    s = fan(200, 8)
    q = np.full((200, 2), 0.1)
    np.testing.assert_allclose(s.evaluate(np.arange(200), q, backend="opensubdiv").positions,
                               s.evaluate(np.arange(200), q).positions, atol=1e-9)


def test_opensubdiv_backend_bounds_its_work_on_large_polygons_and_non_manifold_vertices():
    # Bfr builds an n-gon's surface in n^3: one point on a 1,000-gon took 18 s and 1 GB, and
    # a 30,000-gon (a 0.8 MB OBJ) 17 s and 4.7 GB before a bare 'vector::_M_default_append'
    # (its stencil matrix's size overflowed); at a non-manifold vertex it sorts all the
    # vertex's faces for each face (all faces of 4,000 triangles at one vertex: 10.5 s; of a
    # book of 10,000 pages on one edge: 39 s). Each is refused at once, naming the element.
    a = np.arange(30000) * 2 * np.pi / 30000
    s = lisse.SubdivisionSurface(lisse.Mesh(np.c_[np.cos(a), np.sin(a), 0 * a],
                                            [np.arange(30000)]))
    with pytest.raises(lisse.TopologyError, match="face 0 has 30000 corners"):
        _within(lambda: s.tessellate(2, backend="opensubdiv"), 2.0)
    rng = np.random.default_rng(0)
    n = 4000
    bowtie = lisse.SubdivisionSurface(lisse.Mesh(
        np.vstack([[0, 0, 0], rng.normal(size=(2 * n, 3))]),
        np.c_[np.zeros(n, int), 1 + 2 * np.arange(n), 2 + 2 * np.arange(n)]))
    with pytest.raises(lisse.TopologyError, match="vertex 0 is non-manifold, in 4000 faces"):
        _within(lambda: bowtie.evaluate(np.arange(n), np.full((n, 2), 0.2),
                                        backend="opensubdiv"), 2.0)
    book = lisse.SubdivisionSurface(lisse.Mesh(
        np.vstack([[0, 0, 0], [1, 0, 0], rng.normal(size=(10000, 3))]),
        np.c_[np.zeros(10000, int), np.ones(10000, int), 2 + np.arange(10000)]))
    with pytest.raises(lisse.TopologyError, match="non-manifold, in 10000 faces"):
        _within(lambda: book.tessellate(2, backend="opensubdiv"), 2.0)
    # a few of those faces are still Bfr's, and agree with ours
    few, q = np.arange(0, 4000, 40), np.full((100, 2), 0.2)
    np.testing.assert_allclose(bowtie.evaluate(few, q, backend="opensubdiv").positions,
                               bowtie.evaluate(few, q).positions, atol=1e-9)


def test_large_polygon_tessellates_as_bfr_does():
    # an n-gon above the high-valence threshold (32) goes down the shared refinement: the same
    # points as OpenSubdiv's Bfr; its test used to walk every corner's faces' corners (O(n^2)
    # per call: a 40,000-gon took minutes, tests/python/test_hostile_files.py times that file)
    for n in (33, 200):
        a = np.linspace(0, 2 * np.pi, n, endpoint=False)
        mesh = lisse.Mesh(np.c_[np.cos(a), np.sin(a), 0.3 * np.sin(3 * a)], [list(range(n))])
        surf = lisse.SubdivisionSurface(mesh)
        ours, theirs = surf.tessellate(4)[0], surf.tessellate(4, backend="opensubdiv")[0]
        assert ours.n_vertices == theirs.n_vertices == 6 * n + 1
        assert np.abs(np.asarray(ours.points) - np.asarray(theirs.points)).max() < 1e-14


@pytest.mark.parametrize("closed", [True, False])
def test_loop_fan_tessellates_as_bfr_does(closed):
    # the Loop fan's sub-faces leave the shared refinement of the centre's region for the
    # per-face walk in chunks (one region each): the same points as OpenSubdiv's Bfr, at the
    # rate-4 points (dyadic: at vertices of some level) and rate 3's (on the rim, walked down
    # to the deepest level)
    s = lisse.SubdivisionSurface(_fan(120, closed), "loop")
    for rate in (3, 4):
        ours, theirs = s.tessellate(rate)[0], s.tessellate(rate, backend="opensubdiv")[0]
        assert ours.n_vertices == theirs.n_vertices
        assert np.abs(np.asarray(ours.points) - np.asarray(theirs.points)).max() < 1e-12
    # first derivatives too, at the points of an 8 x 8 grid of some faces: those at regular
    # corners of sub-faces come from the corner's ring (no one-ring refined for them). (Not at
    # the centre nor on the rim: there both take other, inexact tangents - chords at the
    # deepest level or at the centre's limit - and second derivatives near the centre differ.)
    g = np.array([(i / 8, j / 8) for i in range(9) for j in range(9) if 0 < i + j < 8])
    some = np.arange(13, 118, 13)  # (not the open fan's end faces, whose side is a boundary)
    faces, uv = np.repeat(some, len(g)), np.tile(g, (len(some), 1))
    ours, theirs = s.evaluate(faces, uv, 2), s.evaluate(faces, uv, 2, backend="opensubdiv")
    for name in ("positions", "du", "dv"):
        np.testing.assert_allclose(getattr(ours, name), getattr(theirs, name), atol=1e-9,
                                   err_msg=name)


@pytest.mark.parametrize("closed", [True, False])
def test_loop_fan_of_20000_triangles_tessellates_in_seconds(closed):
    # 15 s (closed) before: every sub-face leaving the shared region took its one-ring straight
    # from the whole level, whose rim and border edges restrictLevel walked each time
    # (quadratic), and the points at regular corners of sub-faces each refined a one-ring; a
    # hang watchdog on CPU time, not a benchmark (1.2 s after, on a loaded machine)
    n = 20000
    s = lisse.SubdivisionSurface(_fan(n, closed), "loop")
    t0 = time.process_time()
    tess, normals = s.tessellate(4)
    assert time.process_time() - t0 < 20.0
    assert tess.n_faces == (n if closed else n - 1) * 16 and np.isfinite(normals).all()


@pytest.mark.parametrize("n", [3, 5, 40])
def test_points_near_an_extraordinary_vertex_are_the_refined_cages_patches(n):
    # A point of a face at the centre of an n-quad fan, 2^-k from the centre, lies in a regular
    # patch of the cage subdivided k times (children of quad f: 4f + quadrant, each quadrant's
    # (u, v) doubled; lisse.subdivide is Far's refinement): a bicubic B-spline patch of 16 points
    # of that mesh, the reference. Our evaluate reaches the point through the fan walk (the
    # centre's ring refined in closed form, one level at a time) from the base cage.
    cage = _fan(n, quad=True)
    surf = lisse.SubdivisionSurface(cage)
    rng = np.random.default_rng(3)
    for k in range(1, 6):
        fine = lisse.SubdivisionSurface(lisse.subdivide(cage, levels=k))
        faces = rng.integers(0, n, 60)
        uv = np.c_[rng.uniform(1, 2, 60), rng.uniform(0, 2, 60)] * 2.0 ** -k  # not at level k's
        swap = rng.random(60) < 0.5                                              # centre faces
        uv[swap] = uv[swap][:, ::-1]
        f, w = faces.copy(), uv.copy()
        for _ in range(k):
            hu, hv = w[:, 0] > 0.5, w[:, 1] > 0.5
            f = 4 * f + np.where(hu, np.where(hv, 2, 1), np.where(hv, 3, 0))
            w = 2 * w - np.c_[hu, hv]
        ours, ref = surf.evaluate(faces, uv, 2), fine.evaluate(f, w, 2)
        s = 2.0 ** k
        for name, scale in (("positions", 1), ("du", s), ("dv", s), ("duu", s * s),
                            ("duv", s * s), ("dvv", s * s)):
            want = getattr(ref, name) * scale
            assert np.abs(getattr(ours, name) - want).max() <= 1e-12 * max(1, np.abs(want).max()), \
                (k, name)


def test_points_very_near_a_vertex_of_high_valence_take_linear_work():
    # 1e-9 from the centre of a 4000-quad fan is 30 levels down: each level refined the
    # centre's whole ring (1.5 us a face) before the fan walk; now its ring in closed form. The
    # points tend to Far's limit point there as the subdominant eigenvalue says: a level shrinks
    # the distance by lambda = (5 + cos(2 pi/n) + cos(pi/n) sqrt(18 + 2 cos(2 pi/n))) / 16
    # (Stam 1998), so it goes as r^log2(1/lambda) at 2^-levels = r.
    n = 4000
    surf = lisse.SubdivisionSurface(_fan(n, quad=True))
    faces = np.arange(0, n, 40)
    r = np.geomspace(1e-3, 1e-9, len(faces))
    ev = _within(lambda: surf.evaluate(faces, np.c_[r, 0.5 * r], 1), 10.0)
    far = surf.limit_points(1, backend="opensubdiv")
    gap = np.linalg.norm(ev.positions - far.positions[0], axis=1)
    t = 2 * np.pi / n
    lam = (5 + np.cos(t) + np.cos(t / 2) * np.sqrt(18 + 2 * np.cos(t))) / 16
    order = np.polyfit(np.log(r), np.log(gap), 1)[0]
    assert abs(order - np.log2(1 / lam)) < 0.02, (order, np.log2(1 / lam))


def _pillow(n):
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return lisse.Mesh(np.c_[np.cos(a), np.sin(a), 0.2 * np.sin(3 * a)],
                      [list(range(n)), list(range(n))[::-1]])


def test_a_pillow_of_two_large_polygons_tessellates_as_bfr_does_in_seconds():
    # Two n-gons glued along their rims: every rim vertex is interior with two faces, where the
    # limit mask is not the limit, so each point there walked to the deepest level, one-ring by
    # one-ring (1 ms a point: 15 s for n = 15,000, a 0.8 MB OBJ); the fan walk takes them.
    # (Bfr at n = 250: it takes n^3, and refuses two 400-gons, 3.5 s, as too long)
    ours = lisse.SubdivisionSurface(_pillow(250)).tessellate(4)[0]
    theirs = lisse.SubdivisionSurface(_pillow(250)).tessellate(4, backend="opensubdiv")[0]
    assert np.abs(np.asarray(ours.points) - np.asarray(theirs.points)).max() < 1e-14
    big = lisse.SubdivisionSurface(_pillow(15000))
    tess, normals = _within(lambda: big.tessellate(4), 10.0)
    assert tess.n_vertices == 8 * 15000 + 2 and np.isfinite(normals).all()


@pytest.mark.parametrize("edge", [(2, 6), (1, 2)])
def test_opensubdiv_backend_refuses_where_bfr_would_crash(edge):
    # Bfr 3.5 segfaults (Vtr::Level::findEdge) on a face at an interior vertex of two faces with
    # a sharp edge there (two hexagons sharing three edges, as catmark_val2_interior's faces 48
    # and 49): refused with lisse's error, in a child process so that a regression cannot take
    # the test run down; our backend evaluates it.
    import subprocess
    import sys
    code = f"""
import numpy as np, lisse
p = [[-.5, 0, -1.75], [0, 0, -1.75], [0, -.5, -1.75], [.5, 0, -1.75], [-.5, 0, -.75], [0, 0, -.75],
     [0, -.5, -.75], [.5, 0, -.75]]
m = lisse.Mesh(np.array(p), [[0, 1, 2, 6, 5, 4], [7, 5, 6, 2, 1, 3]])
m.set_edge_sharpness(np.array([{edge}]), 5.0)
s = lisse.SubdivisionSurface(m)
assert np.isfinite(s.evaluate([0], [[0.2, 0.2]]).positions).all()
try:
    s.evaluate([0], [[0.2, 0.2]], backend="opensubdiv")
except lisse.TopologyError as e:
    print(e)
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr[-500:]
    assert "two faces and a sharp edge" in r.stdout and "backend='lisse'" in r.stdout


def test_a_face_whose_limit_is_a_point_has_a_zero_normal():
    # Beside a cube, a second cube with its eight points equal: every control point of its
    # faces' one-rings is that point, so the limit there is the point and no normal exists: it
    # is zero. (So it was when tessellate still looked again 1e-7 inward for it, at the cost of
    # the deepest walks: 17 s for a random soup of 30,000 coincident triangles, 4 s now; this
    # checks the answer, not that cost.) The first cube's normals stay unit.
    cube = lisse.read(__import__("pathlib").Path(__file__).parents[1] / "data" / "opensubdiv"
                      / "catmark_cube.obj")
    p, f = np.asarray(cube.points), np.asarray(cube.faces)
    mesh = lisse.Mesh(np.vstack([p, np.full_like(p, 0.25)]), np.vstack([f, f + len(p)]))
    tess, normals = lisse.SubdivisionSurface(mesh).tessellate(4)
    pts, length = np.asarray(tess.points), np.linalg.norm(normals, axis=1)
    point = np.all(np.abs(pts - 0.25) < 1e-15, axis=1)
    assert point.sum() == tess.n_vertices // 2
    assert (length[point] == 0).all()
    np.testing.assert_allclose(length[~point], 1, atol=1e-12)


def _soup(triangles, vertices, seed, coincident=False):
    """fuzz/hostile_files.py's random non-manifold triangle soup, as a Mesh."""
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "fuzz"))
    import hostile_files
    lines = hostile_files._soup(triangles, vertices, seed, coincident).decode().split("\n")
    p = np.array([[float(x) for x in l.split()[1:]] for l in lines if l.startswith("v ")])
    f = np.array([[int(x) - 1 for x in l.split()[1:]] for l in lines if l.startswith("f ")])
    return lisse.Mesh(p, f)


@pytest.mark.parametrize("coincident", [False, True])
def test_a_random_triangle_soup_of_one_megabyte_tessellates_in_seconds(coincident):
    # 50,000 triangles on 5,000 random vertices (fuzz/hostile_files.py's soup at 50,000, 0.96
    # MB): every vertex non-manifold, every edge but a few a boundary. Each point near a vertex
    # walked one-ring refinements down to the deepest level: 24 s CPU for tessellate(4), 1.9 to
    # 4.2 s now (the machine's speed varies). (CPU time of the process, all its threads: a hang
    # guard, not a benchmark.)
    s = lisse.SubdivisionSurface(_soup(50000, 5000, 13, coincident))
    t0 = time.process_time()
    tess, normals = s.tessellate(4)
    assert time.process_time() - t0 < 12.0
    assert tess.n_faces == 50000 * 3 * 4 and np.isfinite(normals).all()
    if coincident:
        assert np.abs(np.asarray(tess.points)).max() == 0


def test_points_near_the_vertices_of_a_soup_are_the_refined_cages_patches():
    # A point 2^-k from a soup's vertex (non-manifold: infinitely sharp, with only boundary
    # edges at it) lies in a regular corner patch of the cage subdivided k times (lisse.subdivide
    # is Far's refinement; a triangle's level-1 children are its sub-faces, then 4g + quadrant):
    # Bfr on that mesh is the reference (the face there regular to it). Our evaluate reaches
    # such points on the corner patch two levels down, where it walked to the deepest level.
    rng = np.random.default_rng(5)
    tris, edges = [], set()
    while len(tris) < 60:  # 60 triangles on 30 vertices, no edge shared (each vertex in ~6)
        t = rng.choice(30, 3, replace=False)
        e = {tuple(sorted((int(t[i]), int(t[i - 1])))) for i in range(3)}
        if not e & edges:
            tris.append(t), edges.update(e)
    cage = lisse.Mesh(rng.random((30, 3)), np.array(tris))
    surf = lisse.SubdivisionSurface(cage)
    for k in range(2, 5):
        fine = lisse.SubdivisionSurface(lisse.subdivide(cage, levels=k))
        n = 40
        faces, sub = rng.integers(0, 60, n), rng.integers(0, 3, n)
        local = np.c_[rng.uniform(1, 2, n), rng.uniform(0, 2, n)] * 2.0 ** -(k - 1)
        swap = rng.random(n) < 0.5
        local[swap] = local[swap][:, ::-1]
        uv = local * 0.5 + np.c_[sub % 2, sub // 2]  # sub-face `sub`'s corner at the cage vertex
        f, w = 3 * faces + sub, local.copy()
        for _ in range(k - 1):
            hu, hv = w[:, 0] > 0.5, w[:, 1] > 0.5
            f = 4 * f + np.where(hu, np.where(hv, 2, 1), np.where(hv, 3, 0))
            w = 2 * w - np.c_[hu, hv]
        ours, ref = surf.evaluate(faces, uv, 1), fine.evaluate(f, w, 1, backend="opensubdiv")
        s = 2.0 ** k
        for name, scale in (("positions", 1), ("du", s), ("dv", s)):
            want = getattr(ref, name) * scale
            assert np.abs(getattr(ours, name) - want).max() <= 1e-12 * max(1, np.abs(want).max()), \
                (k, name)
    # 1e-12 .. 1e-10 from a vertex, past the walk's deepest level (2^-30): the same corner
    # patch, where the walk's last-level blend of corner limits was 2e-10 off in du (Bfr takes
    # these corners as regular patches: the reference on the cage itself)
    n = 200
    faces, sub = rng.integers(0, 60, n), rng.integers(0, 3, n)
    uv = rng.random((n, 2)) * np.geomspace(1e-12, 1e-10, n)[:, None] + np.c_[sub % 2, sub // 2]
    ours, ref = surf.evaluate(faces, uv, 1), surf.evaluate(faces, uv, 1, backend="opensubdiv")
    for name in ("positions", "du", "dv"):
        want = getattr(ref, name)
        assert np.abs(getattr(ours, name) - want).max() <= 1e-12 * np.abs(want).max(), name


def _soup_cage():
    """The 1 MB soup, its flat faces (no edge shared: corners at every vertex and boundary edges
    all round, so the limit patch is the triangle itself) and its curved ones."""
    m = _soup(50000, 5000, 13)
    F = np.asarray(m.faces)
    e = np.sort(np.vstack([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    _, inv, cnt = np.unique(e[:, 0] * m.n_vertices + e[:, 1], return_inverse=True,
                            return_counts=True)
    shared = (cnt[inv.ravel()] > 1).reshape(3, -1).any(axis=0)
    return m, shared


def test_closest_point_on_a_one_megabyte_soup_takes_the_faces_near_its_queries():
    # 10 queries on the soup of 50,000 triangles: the whole limit was tessellated at rate 8 for
    # their seeds (10 s CPU); now only faces whose limit may be nearer than an answer found
    # (0.6 s CPU). References: for the flat faces the triangles themselves (libigl's point-mesh
    # distance), for the curved ones Bfr on a 17 x 17 grid of each sub-face.
    igl = pytest.importorskip("igl")
    cKDTree = pytest.importorskip("scipy.spatial").cKDTree
    m, shared = _soup_cage()
    s = lisse.SubdivisionSurface(m)
    rng = np.random.default_rng(0)
    curved = np.flatnonzero(shared)
    # 10 points in [-1, 1]^3 (the cage fills [0, 1]^3), and 10 each 1e-3 off a curved face
    some = rng.choice(curved, 10)
    near = s.evaluate(some, np.c_[rng.uniform(0.05, 0.45, 10), rng.uniform(0.05, 0.45, 10)], 1)
    normal = np.cross(near.du, near.dv)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    g = np.linspace(0, 0.5, 17)
    grid = np.array([(a, b) for a in g for b in g])
    sub = np.vstack([grid, grid + [1, 0], grid + [0, 1]])  # a triangle's three sub-faces
    ref_curved = cKDTree(s.evaluate(np.repeat(curved, len(sub)).astype(np.int32),
                                    np.tile(sub, (len(curved), 1)),
                                    backend="opensubdiv").positions)
    V, flat = np.asarray(m.points), np.asarray(m.faces)[~shared].astype(np.int64)
    for q in (rng.uniform(-1, 1, (10, 3)), near.positions + 1e-3 * normal):
        t0 = time.process_time()
        f, uv, pos, dist = s.closest_point(q)
        assert time.process_time() - t0 < 4.0  # a hang guard (CPU seconds), not a benchmark
        np.testing.assert_allclose(s.evaluate(f, uv).positions, pos, atol=1e-12)
        ref = np.minimum(np.sqrt(igl.point_mesh_squared_distance(q, V, flat)[0]),
                         ref_curved.query(q)[0])
        assert (dist <= ref + 1e-12).all(), (dist - ref).max()
        # interior answers: the residual orthogonal to both tangents
        local = uv - np.floor(uv)
        inside = ((local > 1e-9) & (local < 0.5 - 1e-9)).all(axis=1)
        ev = s.evaluate(f[inside], uv[inside], 1)
        r = (pos[inside] - q[inside]) / dist[inside, None]
        for d in (ev.du, ev.dv):
            assert (np.abs((r * d).sum(1)) / np.linalg.norm(d, axis=1)).max() < 1e-9
    assert dist.max() <= 1e-3 + 1e-12  # the offset points' own faces are that near


def _corpus(name):
    import sys
    from pathlib import Path
    here = Path(__file__).resolve().parent
    sys.path.insert(0, str(here))
    from subdiv_helpers import corpus_options
    m = lisse.read(str(here.parent / "data" / "opensubdiv" / f"{name}.obj"))
    o = corpus_options(name, m)
    return m, lisse.SubdivisionSurface(m, o["scheme"], boundary=o["boundary"],
                                      crease_method=o["crease_method"],
                                      triangle_rule=o["triangle_rule"])


@pytest.mark.parametrize("name", [
    "catmark_bishop", "catmark_helmet", "catmark_single_crease", "catmark_smoothtris1",
    "catmark_val2_interior", "catmark_edgenone", "catmark_nonman_edges", "catmark_pole64",
    "catmark_xord_interior", "catmark_quadstrips", "loop_cubes_infsharp", "loop_icos_semisharp",
    "loop_nonman_edges", "loop_triangle_edgenone", "loop_xord_interior", "loop_chaikin1"])
def test_closest_point_of_few_queries_on_many_faces_as_of_many(name):
    # A few queries on many faces search only the faces whose limit may be nearer than an
    # answer found (bounds by the hull of the points each face depends on: sectors between
    # infinitely sharp edges, crease and corner rules, semi-sharp blends, the smooth-triangle
    # rule, non-manifold and `none` boundaries); many queries tessellate every face. One query
    # a call against all in one call (padded past the switch): the same answers, and none
    # farther than Bfr's rate-16 tessellation points.
    cKDTree = pytest.importorskip("scipy.spatial").cKDTree
    m, s = _corpus(name)
    p = np.asarray(m.points)
    d = float(np.linalg.norm(p.max(0) - p.min(0)))
    rng = np.random.default_rng(7)
    pts = np.asarray(s.tessellate(2)[0].points)
    at = pts[rng.choice(len(pts), 6)]
    q = np.vstack([(p.min(0) + p.max(0)) / 2 + (rng.random((6, 3)) - 0.5) * 2 * (p.max(0) - p.min(0)),
                   at + rng.normal(size=(6, 3)) * 0.01 * d])
    one = [s.closest_point(q[i:i + 1]) for i in range(len(q))]
    dist1 = np.array([r[3][0] for r in one])
    copies = m.n_faces // (32 * len(q)) + 1
    many = s.closest_point(np.tile(q, (copies, 1)))
    assert np.all(dist1 <= many[3][:len(q)] + 1e-12 * d), (dist1 - many[3][:len(q)]).max() / d
    for f, uv, pos, dist in one:
        np.testing.assert_allclose(s.evaluate(f, uv).positions, pos, atol=1e-12 * d)
    try:
        dense = s.tessellate(16, backend="opensubdiv")[0]
    except lisse.TopologyError:  # (catmark_val2_interior, where Bfr 3.5 crashes: ours)
        dense = s.tessellate(16)[0]
    ref = cKDTree(np.asarray(dense.points)).query(q)[0]
    assert np.all(dist1 <= ref + 1e-12 * d), (dist1 - ref).max() / d


def _queries_off_an_open_fan(n, quad, scheme, seed=1):
    """An open fan of n faces and 300 queries 0.01 off its limit (along the normal, either
    side) at uv in [0, 0.05]^2 of random faces: near the centre, a boundary vertex."""
    s = lisse.SubdivisionSurface(_fan(n, closed=False, quad=quad), scheme)
    rng = np.random.default_rng(seed)
    faces = rng.integers(0, n - 1, 300)
    ev = s.evaluate(faces, rng.random((300, 2)) * 0.05, 1)
    normal = np.cross(ev.du, ev.dv)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    return s, ev.positions + 0.01 * normal * rng.choice([-1, 1], (300, 1))


@pytest.mark.parametrize("scheme,quad", [("catmull-clark", True), ("loop", False)])
def test_closest_point_beside_a_boundary_vertex_of_6000_faces(scheme, quad):
    # 300 queries 0.01 off an open fan of 6,000 faces near its centre (a boundary vertex: no
    # fan walk there), rate 8: each of Newton's evaluate() calls refined the centre's whole
    # region at every level (9 s CPU for the quads, 5.8 s for the triangles); the regions are
    # kept for the calls now (2.2 s, 3.1 s on a loaded machine). A hang guard (CPU seconds),
    # and the answers on the limit (our evaluate).
    s, q = _queries_off_an_open_fan(6000, quad, scheme)
    t0 = time.process_time()
    with pytest.warns(UserWarning, match="vertex 0, valence 6000"):  # (not certified there)
        f, uv, pos, dist = s.closest_point(q)
    assert time.process_time() - t0 < 20.0
    np.testing.assert_allclose(s.evaluate(f, uv).positions, pos, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(pos - q, axis=1), dist, atol=1e-14)
    # no answer farther than the point its query was offset from, and those off the domain's
    # sides orthogonal to both tangents: 255 (quads) and 219 (Loop) of 300 were up to 1.4e-3
    # and 6.5e-4 farther before the pole scan; 40 Loop answers were not converged (cosines up
    # to 1e-2) before the larger step budget there
    _assert_exact_off_an_open_fan(s, q, f, uv, pos, dist, quad)


@pytest.mark.parametrize("scheme,quad", [("catmull-clark", True), ("loop", False)])
def test_closest_point_beside_a_boundary_vertex_of_600_faces_is_exact(scheme, quad):
    # each query is 0.01 off a known limit point, so no answer may be farther: 38 of 300 (quads)
    # ended a sector or two away, up to 2.2e-4 farther, and 267 (Loop) short of converging in
    # the distance's almost flat valley across the slivers (up to 4.5e-4); beside such a vertex
    # a query takes four times the candidates and its runs up to 40 times the steps
    s, q = _queries_off_an_open_fan(600, quad, scheme)
    f, uv, pos, dist = s.closest_point(q)
    _assert_exact_off_an_open_fan(s, q, f, uv, pos, dist, quad)


def _assert_exact_off_an_open_fan(s, q, f, uv, pos, dist, quad):
    """No answer farther than 0.01 (each query's offset), and the answers off the sides of
    their domain orthogonal to both tangents within 1e-9 of the cage's diagonal."""
    assert (dist <= 0.01 + 1e-12).all(), (dist - 0.01).max()
    ev = s.evaluate(f, uv, 1)
    r = pos - q
    diag = np.linalg.norm(np.ptp(np.asarray(s.mesh.points), axis=0))
    inside = ((uv > 1e-9) & (uv < 1 - 1e-9)).all(1)  # (interior answers: orthogonal)
    if not quad:
        inside &= uv.sum(1) < 1 - 1e-9  # (Loop's third side)
    for d in (ev.du, ev.dv):
        along = np.abs(np.einsum("ij,ij->i", r, d)) / np.linalg.norm(d, axis=1)
        assert (along[inside] <= 1e-9 * diag).all()


@pytest.mark.parametrize("quad", [False, True])
def test_closest_point_at_valence_6000_no_farther_than_a_dense_limit_grid(quad):
    # 60 queries 0.01 off an open fan of 6,000 faces (along the normal, either side) at uv in
    # [0, 0.02]^2 of random faces, against the nearest of a grid of limit points (our evaluate)
    # on every sector near the centre: uv in [0, 0.05]^2 of each face's (sub-)face at the centre,
    # 41 x 41 each. The limit ripples from sector to sector there, each ripple a local minimum:
    # answers came back up to 1.4e-3 farther than 0.01 (279 of 300 queries so, quads); each
    # query now also runs from the nearest cells of a polar scan of every sector. Not a
    # certificate (hence the warning): of these quads' answers one is 5.9e-8 farther than the
    # point its query was offset from (a local minimum in the next sector, finer than the grid).
    pytest.importorskip("scipy.spatial")
    n = 6000
    s = lisse.SubdivisionSurface(_fan(n, closed=False, quad=quad))
    rng = np.random.default_rng(5)
    k = 60
    ev = s.evaluate(rng.integers(0, n - 1, k), rng.random((k, 2)) * 0.02, 1)
    normal = np.cross(ev.du, ev.dv)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    q = ev.positions + 0.01 * normal * rng.choice([-1, 1], (k, 1))
    t0 = time.process_time()
    with pytest.warns(UserWarning, match=rf"{k} of {k} answers .*\(vertex 0, valence 6000"):
        f, cuv, pos, dist = s.closest_point(q)
    assert time.process_time() - t0 < 30.0  # a hang guard (CPU seconds), not a benchmark
    np.testing.assert_allclose(s.evaluate(f, cuv).positions, pos, atol=1e-12)
    if not quad:
        assert (dist <= 0.01 + 1e-12).all(), (dist - 0.01).max()
    ref = _nearest_of_a_limit_grid(s, q, 41, 12)  # (about 100 MB a piece)
    assert (dist <= ref + 1e-12).all(), (dist - ref).max()
    # orthogonal to both tangents, but on a side of the domain (the open fan's boundary
    # edges among them, where the residual need not be)
    ev = s.evaluate(f, cuv, 1)
    r = (pos - q) / dist[:, None]
    inside = ((cuv > 1e-9) & (cuv < 1 - 1e-9)).all(1)
    assert inside.sum() >= k // 2
    for d in (ev.du, ev.dv):
        cos = np.abs((r * d).sum(1)) / np.linalg.norm(d, axis=1)
        assert cos[inside].max() < 1e-9, cos[inside].max()


def test_closest_point_warns_beside_vertices_beyond_1024_edges_only():
    # answers in faces at a vertex of more than 1,024 edges are not certified: a warning names
    # the vertex and its valence; none at 1,024 edges, none for answers elsewhere
    s = lisse.SubdivisionSurface(_fan(1024))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s.closest_point([[0.1, 0.0, 0.5]], rate=2)
    fan = _fan(1025)  # and a triangle of its own, far from it
    p = np.vstack([np.asarray(fan.points), [[10, 0, 0], [11, 0, 0], [10, 1, 0]]])
    f = np.vstack([np.asarray(fan.face_vertices).reshape(-1, 3), [[1026, 1027, 1028]]])
    big = lisse.SubdivisionSurface(lisse.Mesh(p, f))
    with pytest.warns(UserWarning, match=r"1 of 2 answers .*vertex 0, valence 1025"):
        faces = big.closest_point([[0.01, 0.0, 0.5], [10.3, 0.3, 0.1]], rate=2)[0]
    assert faces[1] == 1025


def test_the_polar_scan_at_crowded_vertices_is_sized_before_it_is_made():
    # each sector a query scans at a vertex of more than 1,024 faces takes a grid of limit
    # points (about 21 KB with its evaluations): a query beside the vertex of 2,000 scans at
    # most 256 of them (the sectors of the faces searched there, its nearest), refused under a
    # 5 MB limit, in lisse's words, and answered under the default
    s = lisse.SubdivisionSurface(_fan(2000))
    q = [[0.01, 0.02, 0.3]]
    try:
        lisse.set_memory_limit(5_000_000)
        with pytest.raises(lisse.MemoryLimitError, match="polar scan of 256 sectors"):
            s.closest_point(q, rate=2)
    finally:
        lisse.set_memory_limit(None)
    with pytest.warns(UserWarning, match="valence 2000"):
        assert np.isfinite(s.closest_point(q, rate=2)[3]).all()

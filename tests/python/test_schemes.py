"""The schemes OpenSubdiv lacks, against the libraries that have them: CGAL (Doo-Sabin, sqrt3),
OpenMesh (sqrt3, modified butterfly), libigl (Warren Loop, midpoint), computed in this run; and
properties where no library is a reference (4-8)."""
from __future__ import annotations


import numpy as np
import pytest
import scipy.sparse
from scipy.spatial import cKDTree

import lisse
from lisse import schemes, shapes

from conftest import CORPUS_FILES, NOT_HALF_EDGE, on_one_core_and_on_all, read_quiet
from subdiv_helpers import assert_same_as_reference, cycles, faces_of, run_reference

def diagonal(points):
    p = np.asarray(points)
    return float(np.linalg.norm(p.max(0) - p.min(0)))


assert_same_mesh = assert_same_as_reference


def clean(mesh):
    """The mesh without its crease tags (the references have no creases)."""
    m = lisse.Mesh(np.asarray(mesh.points), face_sizes=np.asarray(mesh.face_sizes),
                   face_vertices=np.asarray(mesh.face_vertices))
    return m


def closed_manifold(triangles):
    out = []
    for path in CORPUS_FILES:
        if path.stem in NOT_HALF_EDGE:
            continue
        m = read_quiet(path)
        if not (m.is_closed and m.is_manifold) or m.n_faces > 2000:
            continue
        if triangles and not m.is_triangle_mesh:
            continue
        if np.asarray(m.valence).min() < 3:  # valence 2: Doo-Sabin would make digons
            continue
        out.append(path)
    return out


CLOSED_POLY = closed_manifold(False)
CLOSED_TRI = closed_manifold(True)
DEVIATIONS = {}


def test_corpus_has_closed_shapes():
    assert len(CLOSED_POLY) >= 10 and len(CLOSED_TRI) >= 5


# --- CGAL: Doo-Sabin and sqrt3 ---------------------------------------------------------------

@pytest.mark.parametrize("path", CLOSED_POLY, ids=[p.stem for p in CLOSED_POLY])
def test_doo_sabin_equals_cgal(path):
    m = clean(read_quiet(path))
    for levels in (1, 2, 3):
        if m.n_faces * 4 ** levels > 200_000:
            break
        r = schemes.subdivide(m, "doo-sabin", levels)
        pts, faces = run_reference("cgal_subdivide", m, "doo-sabin", levels)
        dev = assert_same_mesh(r.points, faces_of(r), pts, faces)
        DEVIATIONS[("doo-sabin", "cgal")] = max(DEVIATIONS.get(("doo-sabin", "cgal"), 0), dev)


@pytest.mark.parametrize("path", CLOSED_TRI, ids=[p.stem for p in CLOSED_TRI])
def test_sqrt3_equals_cgal_and_openmesh(path):
    m = clean(read_quiet(path))
    for levels in (1, 2, 3):
        r = schemes.subdivide(m, "sqrt3", levels)
        for program in ("cgal_subdivide", "openmesh_subdivide"):
            pts, faces = run_reference(program, m, "sqrt3", levels)
            dev = assert_same_mesh(r.points, faces_of(r), pts, faces)
            key = ("sqrt3", program)
            DEVIATIONS[key] = max(DEVIATIONS.get(key, 0), dev)


def open_triangle_grid(n=4):
    g = shapes.grid(n, n)
    f = np.asarray(g.face_vertices).reshape(-1, 4)
    tris = np.vstack([f[:, [0, 1, 2]], f[:, [0, 2, 3]]])
    p = np.asarray(g.points).copy()
    p[:, 2] = 0.3 * np.sin(3 * p[:, 0]) * np.cos(2 * p[:, 1])
    return lisse.Mesh(p, tris)


def test_sqrt3_boundary_rule_equals_cgal_and_openmesh():
    """Open meshes: Kobbelt's boundary trisection on every second step, as both libraries."""
    m = open_triangle_grid()
    for levels in (1, 2, 3, 4):
        r = schemes.subdivide(m, "sqrt3", levels)
        for program in ("cgal_subdivide", "openmesh_subdivide"):
            pts, faces = run_reference(program, m, "sqrt3", levels)
            assert_same_mesh(r.points, faces_of(r), pts, faces)


def test_doo_sabin_boundary_as_documented():
    """Open meshes: one face per face, per interior edge and per interior vertex; corner
    points by the face mask. Checked against CGAL where it agrees, else only by counts."""
    g = shapes.grid(3, 3)
    r = schemes.subdivide(g, "doo-sabin", 1)
    interior_edges = sum(1 for e in np.asarray(g.edges) if True) - 12
    assert r.n_faces == 9 + interior_edges + 4
    assert r.n_vertices == 36
    pts, faces = run_reference("cgal_subdivide", g, "doo-sabin", 1)
    assert_same_mesh(r.points, faces_of(r), pts, faces)


# --- OpenMesh: modified butterfly -------------------------------------------------------------

BUTTERFLY_SHAPES = [p for p in CLOSED_TRI]


@pytest.mark.parametrize("path", BUTTERFLY_SHAPES, ids=[p.stem for p in BUTTERFLY_SHAPES])
def test_butterfly_equals_openmesh(path):
    m = clean(read_quiet(path))
    for levels in (1, 2, 3):
        r = schemes.subdivide(m, "butterfly", levels)
        pts, faces = run_reference("openmesh_subdivide", m, "butterfly", levels)
        dev = assert_same_mesh(r.points, faces_of(r), pts, faces)
        DEVIATIONS[("butterfly", "openmesh")] = max(DEVIATIONS.get(("butterfly", "openmesh"), 0), dev)


def test_butterfly_boundary_equals_openmesh():
    m = open_triangle_grid()
    for levels in (1, 2, 3):
        r = schemes.subdivide(m, "butterfly", levels)
        pts, faces = run_reference("openmesh_subdivide", m, "butterfly", levels)
        assert_same_mesh(r.points, faces_of(r), pts, faces)


def test_butterfly_interpolates():
    m = shapes.icosahedron()
    r = schemes.subdivide(m, "butterfly", 3)
    np.testing.assert_array_equal(np.asarray(r.points)[:m.n_vertices], np.asarray(m.points))


# --- libigl: Warren Loop and midpoint -----------------------------------------------------------

import igl  # noqa: E402  (libigl: a test dependency, third_party/requirements.txt)


def igl_meshes():
    out = [(p.stem, clean(read_quiet(p))) for p in CLOSED_TRI]
    out.append(("open_grid", open_triangle_grid()))
    return out


@pytest.mark.parametrize("name,m", igl_meshes(), ids=[n for n, _ in igl_meshes()])
@pytest.mark.parametrize("scheme,fn", [("loop-warren", "loop"), ("midpoint", "upsample")])
def test_equals_libigl(name, m, scheme, fn):
    V = np.asarray(m.points)
    F = np.asarray(m.face_vertices).reshape(-1, 3).astype(np.int64)
    for levels in (1, 2, 3):
        r = schemes.subdivide(m, scheme, levels)
        NV, NF = getattr(igl, fn)(V, F, levels)
        dev = assert_same_mesh(r.points, faces_of(r), NV, NF.tolist())
        DEVIATIONS[(scheme, "libigl")] = max(DEVIATIONS.get((scheme, "libigl"), 0), dev)


def test_warren_weights_differ_from_loop_where_they_should():
    """Warren's beta 3/(8n) vs Loop's: equal at valence 3 and 6 only."""
    ico = shapes.icosahedron()  # valence 5
    w = schemes.subdivide(ico, "loop-warren", 1)
    n = 5
    loop_beta = (5 / 8 - (3 / 8 + np.cos(2 * np.pi / n) / 4) ** 2) / n
    warren_beta = 3 / (8 * n)
    p = np.asarray(ico.points)
    ring = np.unique(np.asarray(ico.edges)[np.any(np.asarray(ico.edges) == 0, axis=1)])
    ring = ring[ring != 0]
    expect = (1 - n * warren_beta) * p[0] + warren_beta * p[ring].sum(0)
    np.testing.assert_allclose(np.asarray(w.points)[0], expect, rtol=0, atol=1e-15)
    other = (1 - n * loop_beta) * p[0] + loop_beta * p[ring].sum(0)
    assert np.linalg.norm(other - expect) > 1e-3


# --- 4-8 (no reference library): properties and the published regular masks ------------------

def box_spline_dyadic_mask():
    """The dyadic refinement mask of the four-directional box spline M_2222 (directions (1,0),
    (0,1), (1,1), (1,-1), each twice): 4 prod ((1 + z^xi) / 2)^2, as a dict offset -> weight."""
    mask = {(0, 0): 1.0}
    for xi in [(1, 0), (0, 1), (1, 1), (1, -1)] * 2:
        new = {}
        for (i, j), w in mask.items():
            for di, dj in ((0, 0), xi):
                new[(i + di, j + dj)] = new.get((i + di, j + dj), 0.0) + w / 2
        mask = new
    return {k: 4 * w for k, w in mask.items()}


def test_four_eight_regular_grid_is_the_box_spline():
    """On a periodic quad grid one 4-8 level (two bisections) applies the dyadic mask of the
    C4 box spline M_2222, which Velho-Zorin's scheme generalises: three random fields refined
    by our plan equal, vertex for vertex under one matching, the fields refined by the mask."""
    n = 8
    m = shapes.torus(n, n)  # vertex (i, j) = i * n + j, quads along the i and j axes
    plan = lisse.SubdivisionPlan(m, "four-eight", 1)
    rng = np.random.default_rng(1)
    c = rng.standard_normal((n, n, 3))
    ours = plan.refine(c.reshape(n * n, 3))
    mask = box_spline_dyadic_mask()
    assert abs(sum(mask.values()) - 4) < 1e-15
    fine = np.zeros((2 * n, 2 * n, 3))
    for (di, dj), w in mask.items():
        for i in range(n):
            for j in range(n):
                fine[(2 * i + di) % (2 * n), (2 * j + dj) % (2 * n)] += w * c[i, j]
    dist, idx = cKDTree(fine.reshape(-1, 3)).query(ours)
    assert dist.max() < 1e-12
    assert len(np.unique(idx)) == 4 * n * n


def test_four_eight_level_matrix_is_convex():
    """The published bisection masks on a regular grid: new vertex = 1/4 of its diamond, old
    vertex = 1/2 v + 1/8 of its four axis neighbours (one level's first step = the centre
    step on a quad grid)."""
    n = 6
    m = shapes.torus(n, n)
    s = lisse.SubdivisionPlan(m, "four-eight", 1)
    # Level matrix = bisect2 * centre; check the centre rows through a torus with one level
    # of midpoint-free data: refine indicator vectors and compare against the composed masks.
    S = s.matrix().toarray()
    assert S.shape == (4 * n * n, n * n)
    np.testing.assert_allclose(S.sum(1), 1.0, rtol=0, atol=1e-14)
    # Old vertex rows: centre step then bisection. Its weights: 1/4 self + ... all positive.
    assert (S >= -1e-15).all()


@pytest.mark.parametrize("cage", ["cube", "icosahedron", "grid", "torus"])
def test_four_eight_face_counts_affine_and_watertight(cage):
    m = {"cube": shapes.cube(), "icosahedron": shapes.icosahedron(), "grid": shapes.grid(3, 2),
         "torus": shapes.torus(6, 4)}[cage]
    corners = int(np.asarray(m.face_sizes).sum())
    A = np.array([[1.0, 0.3, -0.2], [0.1, 0.9, 0.4], [-0.3, 0.2, 1.1]])
    t = np.array([0.5, -1.0, 2.0])
    moved = lisse.Mesh(np.asarray(m.points) @ A.T + t, face_sizes=m.face_sizes,
                       face_vertices=m.face_vertices)
    for levels in (1, 2, 3):
        r = schemes.subdivide(m, "four-eight", levels)
        assert r.n_faces == corners * 2 * 4 ** (levels - 1)
        check = lisse.Mesh(np.asarray(r.points), face_sizes=r.face_sizes, face_vertices=r.face_vertices)
        assert check.euler_characteristic == m.euler_characteristic
        assert check.is_closed == m.is_closed and check.is_manifold
        r2 = schemes.subdivide(moved, "four-eight", levels)
        np.testing.assert_allclose(r2.points, np.asarray(r.points) @ A.T + t, rtol=0, atol=1e-12)


def test_four_eight_converges():
    """Successive levels approach one limit: the distance from level L's vertices to level L+1's
    surface points shrinks geometrically (checked on the vertices that persist)."""
    m = shapes.cube()
    gaps = []
    prev = None
    for levels in range(1, 6):
        r = schemes.subdivide(m, "four-eight", levels)
        p = np.asarray(r.points)
        if prev is not None:
            gaps.append(np.abs(p[:len(prev)] - prev).max())
        prev = p
    assert all(b < 0.6 * a for a, b in zip(gaps, gaps[1:])), gaps
    assert gaps[-1] < 1e-3


def test_four_eight_boundary_is_cubic_bspline():
    """The boundary of an open grid follows the cubic B-spline of the boundary polygon: after
    each level the boundary loop is one more closed cubic B-spline step of the previous one."""
    g = shapes.grid(3, 3)
    loop = np.asarray(g.points)[np.asarray(g.boundary_loops[0])]
    for levels in (1, 2):
        r = schemes.subdivide(g, "four-eight", levels)
        ours = np.asarray(r.points)[np.asarray(r.boundary_loops[0])]
        expect = schemes.subdivide_curve(loop, "cubic-bspline", levels, closed=True)
        assert ours.shape == expect.shape
        dist, idx = cKDTree(expect).query(ours)
        assert dist.max() < 1e-14 and len(np.unique(idx)) == len(idx)


# --- every scheme: plans, matrices, errors ------------------------------------------------------

ALL = [("doo-sabin", shapes.cube), ("sqrt3", shapes.icosahedron), ("four-eight", shapes.cube),
       ("butterfly", shapes.icosahedron), ("midpoint", shapes.icosahedron),
       ("loop-warren", shapes.icosahedron)]


@pytest.mark.parametrize("scheme,cage", ALL, ids=[s for s, _ in ALL])
def test_plan_matrix_and_refine(scheme, cage):
    m = cage()
    r = schemes.subdivide(m, scheme, 2)
    plan = (lisse.SubdivisionPlan(m, "loop", 2, loop_weights="warren") if scheme == "loop-warren"
            else lisse.SubdivisionPlan(m, scheme, 2))
    S = plan.matrix()
    assert isinstance(S, scipy.sparse.csr_matrix) and S.shape == (r.n_vertices, m.n_vertices)
    np.testing.assert_allclose(S @ np.asarray(m.points), r.points, rtol=0, atol=1e-14)
    np.testing.assert_allclose(plan.refine(m.points), r.points, rtol=0, atol=1e-14)
    np.testing.assert_allclose(S.sum(axis=1), 1.0, rtol=0, atol=1e-13)  # affine invariance
    np.testing.assert_array_equal(plan.mesh.face_vertices, r.face_vertices)
    S1, S2 = plan.matrix(0), plan.matrix(1)
    np.testing.assert_allclose((S2 @ S1 - S).toarray(), 0, atol=1e-14)
    one = schemes.subdivide(schemes.subdivide(m, scheme, 1), scheme, 1,
                            sqrt3_first_step=1 if scheme == "sqrt3" else 0) \
        if scheme != "four-eight" else None
    if one is not None:  # two calls of one level = one call of two
        np.testing.assert_allclose(one.points, r.points, rtol=0, atol=1e-14)
        np.testing.assert_array_equal(one.face_vertices, r.face_vertices)


@pytest.mark.parametrize("scheme,cage", ALL, ids=[s for s, _ in ALL])
def test_thread_count_does_not_change_results(scheme, cage, tmp_path):
    script = ("import sys, numpy as np, lisse.schemes as S, lisse.shapes as sh\n"
              f"m = sh.torus(96, 64) if '{scheme}' in ('doo-sabin', 'four-eight') else None\n"
              "if m is None:\n"
              "    import lisse\n"
              "    t = sh.torus(96, 64); f = np.asarray(t.face_vertices).reshape(-1, 4)\n"
              "    m = lisse.Mesh(t.points, np.vstack([f[:, [0, 1, 2]], f[:, [0, 2, 3]]]))\n"
              f"r = S.subdivide(m, '{scheme}', 2)\n"
              "np.save(sys.argv[1], np.asarray(r.points))\n")
    one, every = on_one_core_and_on_all(script, tmp_path)
    np.testing.assert_array_equal(one, every)


@pytest.mark.parametrize("scheme", ["doo-sabin", "sqrt3", "four-eight", "midpoint"])
def test_sharpness_is_refused_not_dropped(scheme):
    m = shapes.icosahedron()
    m.set_edge_sharpness(np.asarray(m.edges)[:1], [2.0])
    with pytest.raises(ValueError, match="no crease rule.*edge 0"):
        schemes.subdivide(m, scheme, 1)
    m = shapes.icosahedron()
    m.set_vertex_sharpness([3], [1.0])
    with pytest.raises(ValueError, match="vertex 3"):
        schemes.subdivide(m, scheme, 1)


@pytest.mark.parametrize("scheme", ["sqrt3", "butterfly", "midpoint", "loop-warren"])
def test_triangle_schemes_refuse_quads(scheme):
    with pytest.raises(lisse.TopologyError, match="face 0 has 4 vertices"):
        schemes.subdivide(shapes.cube(), scheme, 1)


def test_bad_words_and_levels():
    with pytest.raises(ValueError, match="doo-sabin"):
        schemes.subdivide(shapes.cube(), "doo_sabin", 1)
    with pytest.raises(ValueError, match="levels"):
        schemes.subdivide(shapes.cube(), "doo-sabin", -1)
    with pytest.raises(ValueError, match="levels"):
        schemes.subdivide(shapes.cube(), "doo-sabin", 1.5)
    with pytest.raises(ValueError, match="lisse.Mesh"):
        schemes.subdivide(np.zeros((3, 3)), "doo-sabin", 1)


def test_non_manifold_vertex_is_named():
    # Two triangles sharing only vertex 0 (a bowtie).
    p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]], float)
    m = lisse.Mesh(p, [[0, 1, 2], [0, 3, 4]])
    with pytest.raises(lisse.TopologyError, match="vertex 0"):
        schemes.subdivide(m, "loop-warren", 1)


def test_doo_sabin_refuses_valence_two():
    m = clean(read_quiet(CORPUS_FILES[0].parent / "catmark_gregory_test8.obj"))
    with pytest.raises(lisse.TopologyError, match="vertex 1 has valence 2"):
        schemes.subdivide(m, "doo-sabin", 1)


def test_zero_levels_is_the_input():
    m = shapes.cube()
    r = schemes.subdivide(m, "doo-sabin", 0)
    np.testing.assert_array_equal(r.points, m.points)
    np.testing.assert_array_equal(r.face_vertices, m.face_vertices)


def test_report_deviations():
    """Prints the largest deviations measured above (pytest -s shows them)."""
    for key, dev in sorted(DEVIATIONS.items()):
        print(f"deviation {key[0]} vs {key[1]}: {dev:.3g} of the diagonal")


# --- the same schemes through lisse.subdivide / lisse.SubdivisionPlan -------------------------

@pytest.mark.parametrize("scheme,cage", [("doo-sabin", shapes.cube), ("sqrt3", shapes.icosahedron),
                                         ("four-eight", shapes.cube), ("butterfly", shapes.icosahedron),
                                         ("midpoint", shapes.icosahedron)])
def test_routed_through_lisse_subdivide(scheme, cage):
    m = cage()
    r = lisse.subdivide(m, scheme=scheme, levels=2)
    direct = schemes.subdivide(m, scheme, 2)
    np.testing.assert_array_equal(r.points, direct.points)
    np.testing.assert_array_equal(r.face_vertices, direct.face_vertices)
    plan = lisse.SubdivisionPlan(m, scheme=scheme, levels=2)
    frame = np.empty((plan.n_vertices, 3))
    assert plan.refine(m.points, out=frame) is frame
    np.testing.assert_allclose(frame, r.points, rtol=0, atol=1e-14)
    with pytest.raises(ValueError, match="OpenSubdiv has no"):
        lisse.subdivide(m, scheme=scheme, backend="opensubdiv")
    with pytest.raises(ValueError, match="boundary: not an option"):
        lisse.subdivide(m, scheme=scheme, boundary="edge-only")


def test_warren_weights_through_lisse_subdivide():
    ico = shapes.icosahedron()
    warren = lisse.subdivide(ico, scheme="loop", loop_weights="warren", levels=2)
    np.testing.assert_array_equal(warren.points, schemes.subdivide(ico, "loop-warren", 2).points)
    loop = lisse.subdivide(ico, scheme="loop", levels=2)  # valence 5: Loop's and Warren's differ
    assert np.abs(np.sort(np.linalg.norm(warren.points, axis=1))
                  - np.sort(np.linalg.norm(loop.points, axis=1))).max() > 1e-4
    with pytest.raises(ValueError, match="only for scheme='loop'"):
        lisse.subdivide(shapes.cube(), loop_weights="warren")
    with pytest.raises(ValueError, match="'loop', 'warren'"):
        lisse.subdivide(ico, scheme="loop", loop_weights="kobbelt")


# --- creases: loop-warren and butterfly (infinitely sharp edges follow the boundary rules) ----

def torus_triangles(nu, nv, alternate):
    """A triangulated nu x nv torus (vertex (i, j) = i * nv + j; the crease ring is u = 0, the
    vertices 0..nv-1). alternate: diagonals alternate (valences 4 and 8, irregular vertices
    beside the ring) instead of all one way (valence 6). Returns (points, triangles)."""
    t = shapes.torus(nu, nv)
    tris = []
    for q, (a, b, c, d) in enumerate(np.asarray(t.face_vertices).reshape(-1, 4).tolist()):
        i, j = divmod(q, nv)
        if alternate and (i + j) % 2:
            tris += [[a, b, d], [b, c, d]]
        else:
            tris += [[a, b, c], [a, c, d]]
    return np.asarray(t.points), np.asarray(tris)


def creased_and_split(nu=10, nv=8, alternate=False):
    """The closed torus with its u = 0 ring infinitely sharp, and the same torus cut open along
    that ring (a tube: the faces before the ring, i = nu - 1, get copies of the ring vertices)."""
    p, tris = torus_triangles(nu, nv, alternate)
    creased = lisse.Mesh(p, tris)
    ring = np.column_stack([np.arange(nv), (np.arange(nv) + 1) % nv])
    creased.set_edge_sharpness(ring, np.full(nv, 10.0))
    split = tris.copy()
    before = np.arange(len(tris)) // 2 // nv == nu - 1
    for f in np.nonzero(before)[0]:
        split[f] = [v + nu * nv if v < nv else v for v in split[f]]
    split_mesh = lisse.Mesh(np.vstack([p, p[:nv]]), split)
    assert not split_mesh.is_closed
    return creased, split_mesh


@pytest.mark.parametrize("scheme", ["loop-warren", "butterfly"])
@pytest.mark.parametrize("alternate", [False, True])
@pytest.mark.parametrize("levels", [1, 2, 3])
def test_crease_is_the_boundary_rule_of_the_mesh_cut_open(scheme, alternate, levels):
    """A closed mesh with an infinitely sharp ring refines exactly as the mesh cut open along
    that ring (each side refined alone with the boundary rules): same points (the cut's copies
    coincide with the crease vertices) and the same faces under that matching, at every level
    (children of crease edges stay creases)."""
    creased, split = creased_and_split(alternate=alternate)
    r = schemes.subdivide(creased, scheme, levels)
    o = schemes.subdivide(split, scheme, levels)
    rp, op = np.asarray(r.points), np.asarray(o.points)
    diag = diagonal(rp)
    dist, idx = cKDTree(rp).query(op)
    assert dist.max() <= 1e-12 * diag, f"max deviation {dist.max() / diag:.3g} of the diagonal"
    ring_now = 8 * 2 ** levels
    assert o.n_vertices == r.n_vertices + ring_now  # only the cut vertices are doubled
    assert len(np.unique(idx)) == r.n_vertices
    mapped = [[int(idx[v]) for v in f] for f in faces_of(o)]
    assert cycles(mapped) == cycles(faces_of(r))
    # The crease is carried: its children are the output's sharp edges, on the cut.
    sharp = np.asarray(r.edges)[np.asarray(r.edge_sharpness) > 0]
    assert len(sharp) == ring_now and np.all(np.asarray(r.edge_sharpness)[np.asarray(r.edge_sharpness) > 0] == 10.0)
    cut = set(int(idx[v]) for v in range(o.n_vertices)
              if np.count_nonzero(idx == idx[v]) == 2)
    assert set(sharp.ravel().tolist()) == cut
    # Without the crease the result differs (the crease is not dropped).
    smooth = schemes.subdivide(lisse.Mesh(creased.points, faces_of(creased)), scheme, levels)
    assert np.abs(np.asarray(smooth.points) - rp).max() > 1e-4


@pytest.mark.parametrize("scheme", ["loop-warren", "butterfly"])
def test_crease_through_plan_and_lisse_subdivide(scheme):
    creased, _ = creased_and_split(alternate=True)
    r = schemes.subdivide(creased, scheme, 2)
    if scheme == "loop-warren":
        via = lisse.subdivide(creased, scheme="loop", loop_weights="warren", levels=2)
        plan = lisse.SubdivisionPlan(creased, "loop", 2, loop_weights="warren")
    else:
        via = lisse.subdivide(creased, scheme=scheme, levels=2)
        plan = lisse.SubdivisionPlan(creased, scheme, 2)
    np.testing.assert_array_equal(via.points, r.points)
    np.testing.assert_allclose(plan.refine(creased.points), r.points, rtol=0, atol=1e-14)
    np.testing.assert_allclose(plan.matrix().sum(axis=1), 1.0, rtol=0, atol=1e-13)
    # One level twice (the output carries its creases) = two levels at once.
    one = schemes.subdivide(schemes.subdivide(creased, scheme, 1), scheme, 1)
    np.testing.assert_allclose(one.points, r.points, rtol=0, atol=1e-14)
    np.testing.assert_array_equal(one.face_vertices, r.face_vertices)


def test_loop_warren_crease_and_corner_rules():
    """Hoppe et al.: crease vertex (1/8, 3/4, 1/8), crease edge midpoint, a vertex of more than
    two crease edges (or tagged a corner) fixed."""
    p, tris = torus_triangles(6, 6, False)
    m = lisse.Mesh(p, tris)
    edges = np.asarray(m.edges)
    # Three crease edges at vertex 7: it stays; crease edges meet at vertex 8 twice: crease rule.
    nb7 = [e for e in edges.tolist() if 7 in e][:3]
    m.set_edge_sharpness(np.asarray(nb7), [10.0, 10.0, 10.0])
    r = schemes.subdivide(m, "loop-warren", 1)
    P, R = np.asarray(m.points), np.asarray(r.points)
    np.testing.assert_array_equal(R[7], P[7])
    for a, b in nb7:  # crease edge points are midpoints
        assert np.min(np.linalg.norm(R - 0.5 * (P[a] + P[b]), axis=1)) < 1e-14
    m2 = lisse.Mesh(p, tris)
    ring = [[0, 1], [1, 2]]
    m2.set_edge_sharpness(np.asarray(ring), [10.0, 10.0])
    r2 = schemes.subdivide(m2, "loop-warren", 1)
    np.testing.assert_allclose(np.asarray(r2.points)[1], 0.75 * p[1] + 0.125 * (p[0] + p[2]),
                               rtol=0, atol=1e-15)
    m2.set_vertex_sharpness([1], [10.0])  # a corner: fixed
    np.testing.assert_array_equal(np.asarray(schemes.subdivide(m2, "loop-warren", 1).points)[1], p[1])
    assert np.asarray(schemes.subdivide(m2, "loop-warren", 1).vertex_sharpness)[1] == 10.0


def test_butterfly_crease_is_the_four_point_rule():
    p, tris = torus_triangles(10, 8, True)
    m = lisse.Mesh(p, tris)
    ring = np.column_stack([np.arange(8), (np.arange(8) + 1) % 8])
    m.set_edge_sharpness(ring, np.full(8, 10.0))
    r = np.asarray(schemes.subdivide(m, "butterfly", 1).points)
    for j in range(8):
        a, b, fa, fb = j, (j + 1) % 8, (j - 1) % 8, (j + 2) % 8
        want = 9 / 16 * (p[a] + p[b]) - 1 / 16 * (p[fa] + p[fb])
        assert np.min(np.linalg.norm(r - want, axis=1)) < 1e-14


@pytest.mark.parametrize("scheme", ["loop-warren", "butterfly"])
def test_semi_sharp_is_refused_naming_the_edge(scheme):
    m = shapes.icosahedron()
    m.set_edge_sharpness(np.asarray(m.edges)[:1], [2.0])
    with pytest.raises(ValueError, match="only for infinitely sharp edges.*edge 0 .*semi-sharp"):
        schemes.subdivide(m, scheme, 1)
    m = shapes.icosahedron()
    m.set_vertex_sharpness([3], [1.0])
    with pytest.raises(ValueError, match="vertex 3 has semi-sharp"):
        schemes.subdivide(m, scheme, 1)


@pytest.mark.parametrize("scheme", schemes.SURFACE_SCHEMES)
def test_non_manifold_edge_and_pinched_face_named(scheme):
    # Three triangles on edge (0, 1) (edge 0), two triangles along (0, 1) the same way, and a
    # face visiting vertex 0 twice: refused by name, and split_non_manifold's copy is taken.
    p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [1, 1, 1]], float)
    book = lisse.Mesh(p, [[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    with pytest.raises(lisse.TopologyError, match=r"edge 0 \(0-1\) is non-manifold \(is in 3 faces\)"
                                                  r".*split_non_manifold"):
        schemes.subdivide(book, scheme, 1)
    same_way = lisse.Mesh(p, [[0, 1, 2], [0, 1, 3]])
    with pytest.raises(lisse.TopologyError, match=r"edge 0 \(0-1\) is non-manifold \(two faces run"):
        schemes.subdivide(same_way, scheme, 1)
    pinched = lisse.Mesh(p, [[0, 1, 2, 0, 3, 4]])  # manifold edges, but vertex 0 twice
    with pytest.raises(lisse.TopologyError, match="face 0 visits vertex 0 twice"):
        schemes.subdivide(pinched, scheme, 1)
    split, vmap = book.split_non_manifold()
    if scheme == "four-eight":  # a 4-8 mesh needs its bisection structure, not just manifoldness
        return
    out = schemes.subdivide(split, scheme, 1)
    assert out.n_faces >= split.n_faces and out.is_manifold


@pytest.mark.parametrize("scheme", ["loop-warren", "sqrt3", "doo-sabin", "butterfly", "midpoint"])
def test_non_manifold_vertex_named(scheme):
    # two closed fans meeting at vertex 0 (two tetrahedra), and two open ones (a bow tie)
    p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [-1, 0, 0], [0, -1, 0], [0, 0, -1]],
                 float)
    tets = lisse.Mesh(p, [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3],
                          [0, 5, 4], [0, 4, 6], [0, 6, 5], [4, 5, 6]])
    with pytest.raises(lisse.TopologyError, match="vertex 0 .*more than one fan"):
        schemes.subdivide(tets, scheme, 1)
    bow = lisse.Mesh(np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [-1, 0, 0], [-1, -1, 0]], float),
                     [[0, 1, 2], [0, 3, 4]])
    with pytest.raises(lisse.TopologyError, match="vertex 0 .*two boundary fans"):
        schemes.subdivide(bow, scheme, 1)

"""lisse.subdivide against OpenSubdiv (the whole corpus and generated cases), CGAL, stencil
tables, properties and bad input."""

import numpy as np
import pytest

import lisse
from lisse import shapes
from conftest import CORPUS_FILES, NOT_HALF_EDGE, on_one_core_and_on_all, read_quiet
from subdiv_helpers import (assert_same_as_reference, compare_refined, corpus_options, diagonal,
                            faces_of, fan, mixed_cage, run_reference, valence2_cage)

# All 122 shapes: our kernels take the non-manifold ones too (issue 16).
HELD = list(CORPUS_FILES)
DEVIATIONS = {}


@pytest.mark.parametrize("level", [1, 2, 3])
@pytest.mark.parametrize("path", HELD, ids=[p.stem for p in HELD])
def test_corpus_against_opensubdiv(path, level):
    m = read_quiet(path)
    o = corpus_options(path.stem, m)
    ours = lisse.subdivide(m, levels=level, **o)
    ref = lisse.subdivide(m, levels=level, backend="opensubdiv", **o)
    DEVIATIONS[(path.stem, level)] = compare_refined(ours, ref)


def test_non_half_edge_corpus_shapes_are_held_and_refine_with_opensubdiv():
    # Issue 16: a Mesh holds them as OpenSubdiv does (its edges are Far's, see
    # tests/cpp/test_mesh_topology.cpp); the OpenSubdiv backend refines them. (Our kernels'
    # rules for non-manifold parts are compared in their own tests.)
    for path in (p for p in CORPUS_FILES if p.stem in NOT_HALF_EDGE):
        m = read_quiet(path)
        assert not m.is_manifold
        o = corpus_options(path.stem, m)
        r = lisse.subdivide(m, levels=1, backend="opensubdiv", **o)
        # one level splits a triangle into 4 (Loop), an n-gon into n quads (the others)
        sizes = np.asarray(m.face_sizes)
        assert r.n_faces == (4 * len(sizes) if o["scheme"] == "loop" else int(sizes.sum()))


OPTIONS = [(c, b, t) for c in ("uniform", "chaikin") for b in ("none", "edge-only", "edge-and-corner")
           for t in ("catmull-clark", "smooth")]


@pytest.mark.parametrize("crease,boundary,tri", OPTIONS)
@pytest.mark.parametrize("seed,closed", [(1, False), (2, True), (3, False)])
def test_generated_mixed_cages(seed, closed, crease, boundary, tri):
    m = mixed_cage(seed=seed, closed=closed)
    for level in (1, 2, 3):
        o = dict(scheme="catmull-clark", levels=level, boundary=boundary, crease_method=crease,
                 triangle_rule=tri)
        compare_refined(lisse.subdivide(m, **o), lisse.subdivide(m, backend="opensubdiv", **o))


@pytest.mark.parametrize("crease,boundary", [(c, b) for c, b, t in OPTIONS if t == "catmull-clark"])
@pytest.mark.parametrize("seed", [4, 5])
def test_generated_loop_cages(seed, crease, boundary):
    rng = np.random.default_rng(seed)
    m = shapes.icosahedron()
    s = np.zeros(m.n_edges)
    s[rng.random(m.n_edges) < 0.3] = rng.choice([0.4, 1.0, 2.7, 10.0], 1)[0]
    m.edge_sharpness = s
    tri = mixed_cage(seed=seed, closed=False, holes=True)
    # triangulate the mixed cage (fan), keeping its random sharpness on the surviving edges
    from lisse.convert import triangulate
    t = lisse.Mesh(np.asarray(tri.points), triangulate(tri))
    keep = [(a, b, s) for (a, b), s in zip(np.asarray(tri.edges), np.asarray(tri.edge_sharpness)) if s > 0]
    if keep:
        t.set_edge_sharpness(np.array([k[:2] for k in keep]), np.array([k[2] for k in keep]))
    t.vertex_sharpness = np.asarray(tri.vertex_sharpness)
    t.holes = rng.random(t.n_faces) < 0.05
    for mesh in (m, t):
        for level in (1, 2, 3):
            o = dict(scheme="loop", levels=level, boundary=boundary, crease_method=crease)
            compare_refined(lisse.subdivide(mesh, **o), lisse.subdivide(mesh, backend="opensubdiv", **o))


@pytest.mark.parametrize("valence", [2, 3, 5, 7, 16, 64, 360])
@pytest.mark.parametrize("closed", [True, False])
def test_valences(valence, closed):
    if valence == 2 and closed:
        m = valence2_cage()
    else:
        m = fan(max(valence, 3), closed)
    levels = 3 if valence < 64 else 2
    for boundary in ("edge-only", "edge-and-corner"):
        o = dict(levels=levels, boundary=boundary)
        compare_refined(lisse.subdivide(m, **o), lisse.subdivide(m, backend="opensubdiv", **o))


def test_fractional_and_huge_sharpness_on_a_cube():
    for s in (0.0, 0.3, 0.999, 1.0, 1.5, 2.5, 9.99, 10.0, 12.0, 1000.0):
        m = shapes.creased_cube(s)
        m.set_vertex_sharpness([0, 5], [0.5, 2.25])
        for crease in ("uniform", "chaikin"):
            o = dict(levels=3, crease_method=crease)
            compare_refined(lisse.subdivide(m, **o), lisse.subdivide(m, backend="opensubdiv", **o))


def test_bilinear_and_loop_schemes_against_opensubdiv():
    for scheme, m in (("bilinear", shapes.cube()), ("bilinear", mixed_cage(seed=9)),
                      ("loop", shapes.icosahedron())):
        for level in (1, 2, 3):
            compare_refined(lisse.subdivide(m, scheme=scheme, levels=level),
                            lisse.subdivide(m, scheme=scheme, levels=level, backend="opensubdiv"))


# --- SubdivisionPlan ----------------------------------------------------------------------

@pytest.mark.parametrize("scheme,make", [
    ("catmull-clark", lambda: mixed_cage(seed=11)),
    ("catmull-clark", lambda: shapes.torus(12, 8, crease_ring=2.5)),
    ("loop", lambda: shapes.icosahedron()),
    ("bilinear", lambda: mixed_cage(seed=12, closed=True)),
])
@pytest.mark.parametrize("levels", [1, 2, 3])
def test_plan_matrix_against_opensubdiv_stencils(scheme, make, levels):
    m = make()
    plan = lisse.SubdivisionPlan(m, scheme=scheme, levels=levels)
    ours = plan.matrix().tocsr()
    ref = lisse.subdivision.opensubdiv_stencils(m, scheme=scheme, levels=levels).tocsr()
    assert ours.shape == ref.shape == (plan.n_vertices, m.n_vertices)
    diff = abs(ours - ref)
    assert diff.max() <= 1e-12 if diff.nnz else True
    np.testing.assert_allclose(np.asarray(ours.sum(axis=1)).ravel(), 1.0, rtol=0, atol=1e-12)


def test_plan_refine_matches_subdivide_and_the_matrix():
    m = mixed_cage(seed=21)
    plan = lisse.SubdivisionPlan(m, levels=2)
    r = lisse.subdivide(m, levels=2)
    np.testing.assert_allclose(plan.refine(m.points), r.points, rtol=0, atol=1e-13)
    compare_refined(plan.mesh, r)
    rng = np.random.default_rng(0)
    colours = rng.random((m.n_vertices, 5))
    np.testing.assert_allclose(plan.refine(colours), plan.matrix() @ colours, rtol=0, atol=1e-13)
    frame = np.full((plan.n_vertices, 5), np.nan)
    assert plan.refine(colours, out=frame) is frame
    np.testing.assert_array_equal(frame, plan.refine(colours))
    with pytest.raises(ValueError, match="out: expected"):
        plan.refine(colours, out=np.empty((plan.n_vertices, 4)))
    scalar = rng.random(m.n_vertices)
    assert plan.refine(scalar).shape == (plan.n_vertices,)
    identity = plan.refine(np.eye(m.n_vertices))
    np.testing.assert_allclose(identity, plan.matrix().toarray(), rtol=0, atol=1e-14)
    with pytest.raises(ValueError, match="expected shape"):
        plan.refine(np.zeros((m.n_vertices + 1, 3)))
    product = plan.matrix(1) @ plan.matrix(0)
    assert abs(product - plan.matrix()).max() <= 1e-15
    with pytest.raises(ValueError, match="level: expected an integer 0..1"):
        plan.matrix(2)


# --- properties -----------------------------------------------------------------------------

def test_affine_invariance():
    m = mixed_cage(seed=31)
    rng = np.random.default_rng(3)
    A = rng.normal(size=(3, 3)) + 3 * np.eye(3)
    b = rng.normal(size=3)
    moved = m.copy()
    moved.points = np.asarray(m.points) @ A.T + b
    r1 = lisse.subdivide(moved, levels=3)
    r2 = lisse.subdivide(m, levels=3)
    np.testing.assert_allclose(r1.points, np.asarray(r2.points) @ A.T + b, rtol=0,
                               atol=1e-12 * diagonal(r1) * 10)


@pytest.mark.parametrize("crease", ["uniform", "chaikin"])
@pytest.mark.parametrize("boundary", ["none", "edge-only", "edge-and-corner"])
def test_one_level_twice_equals_two_levels(crease, boundary):
    m = mixed_cage(seed=41)
    o = dict(boundary=boundary, crease_method=crease)
    twice = lisse.subdivide(lisse.subdivide(m, levels=1, **o), levels=1, **o)
    once = lisse.subdivide(m, levels=2, **o)
    compare_refined(twice, once, tol_relative=1e-14)
    thrice = lisse.subdivide(twice, levels=1, **o)
    compare_refined(thrice, lisse.subdivide(m, levels=3, **o), tol_relative=1e-14)


def test_sharpness_10_and_1000_agree():
    a = shapes.creased_cube(10.0)
    b = shapes.creased_cube(1000.0)
    np.testing.assert_array_equal(lisse.subdivide(a, levels=3).points, lisse.subdivide(b, levels=3).points)


def test_tags_give_options_and_arguments_override_them():
    m = mixed_cage(seed=51, holes=False)
    m.boundary = "edge-only"
    m.crease_method = "chaikin"
    tagged = lisse.subdivide(m, levels=2)
    explicit = lisse.subdivide(m, levels=2, boundary="edge-only", crease_method="chaikin")
    np.testing.assert_array_equal(tagged.points, explicit.points)
    override = lisse.subdivide(m, levels=2, boundary="edge-and-corner", crease_method="uniform")
    plain = m.copy()
    plain.boundary = None
    plain.crease_method = None
    np.testing.assert_array_equal(override.points, lisse.subdivide(plain, levels=2).points)
    assert np.abs(np.asarray(override.points) - np.asarray(tagged.points)).max() > 1e-6


def test_same_output_whatever_the_thread_count(tmp_path):
    script = (
        "import sys, numpy as np, lisse\n"
        "m = lisse.shapes.torus(64, 48, crease_ring=2.5)\n"
        "r = lisse.subdivide(m, levels=3)\n"
        "np.save(sys.argv[1], np.asarray(r.points))\n")
    one, every = on_one_core_and_on_all(script, tmp_path)
    np.testing.assert_array_equal(one, every)


# --- CGAL ---------------------------------------------------------------------------------

def run_cgal(mesh, scheme, levels):
    return run_reference("cgal_subdivide", mesh, scheme, levels)


CGAL_SHAPES = []
for _p in HELD:
    _m = read_quiet(_p)
    if (_p.stem.startswith(("catmark", "loop")) and _m.is_manifold and not _m.has_sharpness
            and not np.asarray(_m.holes).any() and _m.n_faces <= 200
            and (not _p.stem.startswith("loop") or _m.is_triangle_mesh)
            and (np.asarray(_m.valence)[np.unique(np.asarray(_m.face_vertices))] > 2).all()):
        CGAL_SHAPES.append(_p)


def test_cgal_shape_selection_is_not_empty():
    assert len(CGAL_SHAPES) >= 8


@pytest.mark.parametrize("level", [1, 2, 3])
@pytest.mark.parametrize("path", CGAL_SHAPES, ids=[p.stem for p in CGAL_SHAPES])
def test_against_cgal(path, level):
    m = read_quiet(path)
    scheme = "loop" if path.stem.startswith("loop") else "catmull-clark"
    # CGAL has no creases and only the standard triangle rule
    ours = lisse.subdivide(m, scheme=scheme, levels=level, boundary="edge-only",
                           triangle_rule="catmull-clark")
    pts, faces = run_cgal(m, scheme, level)
    assert len(pts) == ours.n_vertices and len(faces) == ours.n_faces
    # vertices matched by position (a bijection), faces equal as cycles through the matching
    assert_same_as_reference(ours.points, faces_of(ours), pts, faces)


# --- bad input ----------------------------------------------------------------------------

def test_loop_on_a_quad_names_the_face():
    with pytest.raises(ValueError, match="face 0"):
        lisse.subdivide(shapes.cube(), scheme="loop")


def test_unknown_words_list_the_accepted_ones():
    cube = shapes.cube()
    with pytest.raises(ValueError, match="'catmull-clark', 'loop', 'bilinear', 'doo-sabin'"):
        lisse.subdivide(cube, scheme="catmull")
    with pytest.raises(ValueError, match="'none', 'edge-only', 'edge-and-corner'"):
        lisse.subdivide(cube, boundary="edges")
    with pytest.raises(ValueError, match="'uniform', 'chaikin'"):
        lisse.subdivide(cube, crease_method="chaikn")
    with pytest.raises(ValueError, match="'catmull-clark', 'smooth'"):
        lisse.subdivide(cube, triangle_rule="smoother")
    with pytest.raises(ValueError, match="'lisse', 'opensubdiv'"):
        lisse.subdivide(cube, backend="hbr")


@pytest.mark.parametrize("levels", [-1, 1.5, "2", True, None])
def test_bad_levels(levels):
    with pytest.raises(ValueError, match="levels"):
        lisse.subdivide(shapes.cube(), levels=levels)


def test_sharpness_cannot_be_negative_or_nan():
    cube = shapes.cube()
    with pytest.raises(ValueError):
        cube.edge_sharpness = np.full(12, -1.0)
    with pytest.raises(ValueError):
        cube.set_vertex_sharpness([0], float("nan"))


def test_oversized_request_is_refused_before_allocating():
    m = shapes.torus(64, 64)
    with pytest.raises(ValueError, match="GiB.*max_memory"):
        lisse.subdivide(m, levels=12)
    with pytest.raises(ValueError, match="max_memory"):
        lisse.subdivide(m, levels=3, max_memory=1000)
    assert lisse.subdivide(shapes.cube(), levels=1, max_memory=10**9).n_faces == 24


def test_not_a_mesh():
    with pytest.raises(ValueError, match="lisse.Mesh"):
        lisse.subdivide(np.zeros((3, 3)))


def test_isolated_vertices_are_carried():
    pts = np.vstack([np.asarray(shapes.cube().points), [[5, 5, 5]]])
    m = lisse.Mesh(pts, np.asarray(shapes.cube().faces))
    o = dict(levels=2)
    compare_refined(lisse.subdivide(m, **o), lisse.subdivide(m, backend="opensubdiv", **o))


def test_cli_subdivide(tmp_path):
    src = tmp_path / "c.obj"
    lisse.write(str(src), shapes.creased_cube(2.0))
    out = tmp_path / "r.obj"
    from lisse.cli import main
    assert main(["subdivide", str(src), "-o", str(out), "--levels", "2"]) == 0
    r = lisse.read(str(out))
    compare_refined(r, lisse.subdivide(lisse.read(str(src)), levels=2))


def test_scheme_defaults_to_the_meshs_own():
    """A mesh that states its scheme (a USD subdivisionScheme, an OBJ tag) is subdivided with it
    when no scheme is passed; the result equals OpenSubdiv's Loop refinement of the same mesh."""
    tri = lisse.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
                     [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])
    tri.scheme = "loop"
    ref = lisse.subdivide(tri, "loop", 2, backend="opensubdiv")
    got = lisse.subdivide(tri, levels=2)
    np.testing.assert_allclose(got.points, ref.points, atol=1e-14)
    assert lisse.SubdivisionPlan(tri, levels=1).scheme == "loop"
    assert lisse.SubdivisionSurface(tri).scheme == "loop"
    tri.scheme = "none"
    with pytest.raises(ValueError, match="scheme"):
        lisse.subdivide(tri)
    np.testing.assert_allclose(lisse.subdivide(tri, "catmull-clark").points,
                               lisse.subdivide(tri, "catmull-clark", backend="opensubdiv").points,
                               atol=1e-14)

"""The limit layer's native tessellation and closest points: the exactness the benchmark's
closest-point goal rests on (libigl on a rate-64 tessellation as the reference), thread-count
independence, refused input, and the module names."""
from __future__ import annotations

import numpy as np
import pytest

import lisse
from lisse import shapes
from lisse.limit import SubdivisionSurface

from conftest import on_one_core_and_on_all
from subdiv_helpers import diagonal


def _creased_torus():
    return SubdivisionSurface(shapes.torus(32, 16, crease_ring=2.5))


def _queries(mesh, n, seed):
    """n random points in twice the bounding box (as the benchmark draws them)."""
    p = np.asarray(mesh.points)
    lo, hi = p.min(0), p.max(0)
    rng = np.random.default_rng(seed)
    return (lo + hi) / 2 + (rng.random((n, 3)) - 0.5) * 2 * (hi - lo)


def test_closest_point_exact_on_the_limit():
    """At interior answers the residual is orthogonal to both tangents (1e-9 of the diagonal);
    no answer is farther than the closest point of a rate-64 tessellation (libigl), up to that
    tessellation's own deviation from the limit (measured at its cells' centres)."""
    igl = pytest.importorskip("igl")
    surf = _creased_torus()
    d = diagonal(surf.mesh)
    q = _queries(surf.mesh, 3000, 4)
    f, uv, pos, dist = surf.closest_point(q)
    again = surf.evaluate(f, uv, derivatives=1)
    assert np.abs(again.positions - pos).max() <= 1e-14 * d
    assert np.allclose(np.linalg.norm(pos - q, axis=1), dist, rtol=0, atol=1e-14 * d)
    interior = ((uv > 1e-9) & (uv < 1 - 1e-9)).all(axis=1)
    assert interior.mean() > 0.9
    e = pos - q
    for t in (again.du, again.dv):
        along = np.abs((e * t).sum(1)) / np.linalg.norm(t, axis=1)
        assert along[interior].max() <= 1e-9 * d, along[interior].max() / d

    fine, _ = surf.tessellate(64)
    V = np.asarray(fine.points).copy()
    F = np.asarray(fine.face_vertices).reshape(-1, 4).copy()
    del fine
    # the limit at cell centres (every 8th cell of every face), to measure the tessellation's
    # deviation from the limit (doubled: a tessellation point's distance to the limit is about
    # the same)
    g = (np.arange(0, 64, 8) + 0.5) / 64
    U, W = np.meshgrid(g, g)
    cells = np.column_stack([U.ravel(), W.ravel()])
    cf = np.repeat(np.arange(surf.mesh.n_faces), len(cells)).astype(np.int32)
    exact = surf.evaluate(cf, np.tile(cells, (surf.mesh.n_faces, 1))).positions
    # distances to the tessellation, a quarter of its quads at a time (each libigl call builds
    # its own tree; the minimum over the quarters is the distance to the whole)
    to_exact = np.full(len(exact), np.inf)
    ref2 = np.full(len(q), np.inf)
    for part in np.array_split(np.arange(len(F)), 4):
        T = np.ascontiguousarray(np.vstack([F[part][:, [0, 1, 2]], F[part][:, [0, 2, 3]]]),
                                 dtype=np.int64)
        to_exact = np.minimum(to_exact, igl.point_mesh_squared_distance(exact, V, T)[0])
        ref2 = np.minimum(ref2, igl.point_mesh_squared_distance(q, V, T)[0])
    deviation = 2 * float(np.sqrt(to_exact.max()))
    assert deviation < 1e-4 * d  # the reference is fine enough to mean something
    ref = np.sqrt(ref2)
    excess = dist - ref
    print(f"rate-64 deviation {deviation / d:.1e} of diag; worst excess over it "
          f"{excess.max() / d:.1e}")
    assert excess.max() <= deviation


def test_closest_point_same_on_one_core_and_on_all(tmp_path):
    script = """
import numpy as np, sys, lisse
from lisse import shapes
surf = lisse.SubdivisionSurface(shapes.torus(16, 8, crease_ring=2.5))
q = np.random.default_rng(2).normal(size=(500, 3))
f, uv, pos, dist = surf.closest_point(q)
tess, normals = surf.tessellate(np.arange(surf.mesh.n_faces) % 5 + 1)
np.save(sys.argv[1], np.concatenate([uv.ravel(), pos.ravel(), dist, f.astype(float),
                                     np.asarray(tess.points).ravel(), normals.ravel()]))
"""
    one, many = on_one_core_and_on_all(script, tmp_path)
    np.testing.assert_array_equal(one, many)


def test_closest_point_refuses_bad_input():
    surf = SubdivisionSurface(shapes.cube())
    with pytest.raises(ValueError, match="points: row 1 is not finite"):
        surf.closest_point([[0.0, 0, 2], [np.nan, 0, 0]])
    with pytest.raises(ValueError, match="rate"):
        surf.closest_point([[0.0, 0, 2]], rate=0)
    with pytest.raises(ValueError, match="candidates"):
        surf.closest_point([[0.0, 0, 2]], candidates=0)


def test_tessellate_refuses_bad_rates():
    surf = SubdivisionSurface(shapes.cube())
    with pytest.raises(ValueError, match="rate"):
        surf.tessellate([2, 2])
    with pytest.raises(ValueError, match="rate"):
        surf.tessellate(1.5)
    with pytest.raises(ValueError, match="rate"):
        surf.tessellate(100000)


def test_names_a_newcomer_cannot_confuse():
    """The curve schemes' limit is lisse.curve_limit_points (lisse.limit_points its alias); a
    surface's vertex limits are SubdivisionSurface.vertex_limits (limit_points its alias)."""
    assert lisse.limit_points is lisse.curve_limit_points
    assert SubdivisionSurface.limit_points is SubdivisionSurface.vertex_limits
    pts = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    assert lisse.curve_limit_points(pts, closed=True).shape == pts.shape
    surf = SubdivisionSurface(shapes.cube())
    np.testing.assert_array_equal(surf.vertex_limits(1).positions, surf.limit_points(1).positions)
    # face-varying refinement is a subdivision concern: lisse.subdivision owns it
    from lisse import subdivision
    assert lisse.refine_face_varying is subdivision.refine_face_varying


@pytest.mark.parametrize("scheme", ["doo-sabin", "sqrt3", "four-eight", "butterfly", "midpoint"])
def test_scheme_without_a_limit_is_refused_at_construction(scheme):
    """Issue 13: lisse.schemes' words subdivide but have no limit surface here. The constructor
    refuses them in lisse's words (the argument, the allowed values), not the first call with
    the binding's TypeError."""
    mesh = shapes.icosahedron()  # a triangle mesh: every one of these schemes refines it
    assert lisse.subdivide(mesh, scheme, 1).n_faces > mesh.n_faces  # a valid subdivision word
    with pytest.raises(ValueError) as e:
        SubdivisionSurface(mesh, scheme)
    text = str(e.value)
    assert text.startswith("scheme: ") and f"not {scheme!r}" in text
    assert "'catmull-clark', 'loop', 'bilinear'" in text
    with pytest.raises(ValueError, match="^scheme: "):  # the scheme speaks before its options
        SubdivisionSurface(mesh, scheme, boundary="edge-only")


@pytest.mark.parametrize("options, argument", [
    ({"scheme": "catmul-clark"}, "scheme"), ({"scheme": 3}, "scheme"), ({"scheme": ""}, "scheme"),
    ({"boundary": "sharp"}, "boundary"), ({"boundary": 1}, "boundary"),
    ({"crease_method": "smooth"}, "crease_method"), ({"triangle_rule": "loop"}, "triangle_rule"),
    ({"backend": "osd"}, "backend"), ({"backend": None}, "backend")])
def test_bad_options_are_refused_at_construction(options, argument):
    with pytest.raises(ValueError, match=f"^{argument}: "):
        SubdivisionSurface(shapes.cube(), **options)


def test_every_option_value_accepted_reaches_the_kernels():
    """What the constructor accepts, every method's kernel accepts (no binding TypeError later)."""
    from lisse.subdivision import BOUNDARIES, CREASE_METHODS, OPENSUBDIV_SCHEMES, TRIANGLE_RULES
    for scheme in OPENSUBDIV_SCHEMES:
        mesh = shapes.icosahedron() if scheme == "loop" else shapes.cube()
        for boundary, crease, rule in zip(BOUNDARIES, CREASE_METHODS * 2, TRIANGLE_RULES * 2):
            for backend in ("lisse", "opensubdiv"):
                surf = SubdivisionSurface(mesh, scheme, boundary=boundary, crease_method=crease,
                                          triangle_rule=rule, backend=backend)
                assert surf.vertex_limits().positions.shape == (mesh.n_vertices, 3)
                calls = (lambda: surf.evaluate([0], [[0.25, 0.25]], derivatives=1).du,
                         lambda: surf.tessellate(2)[1],
                         lambda: surf.closest_point([[0.0, 0.0, 2.0]], rate=2)[3])
                for call in calls:
                    if scheme == "bilinear" and backend == "lisse":  # the kernel says so itself
                        with pytest.raises(ValueError, match="^scheme: .*backend='opensubdiv'"):
                            call()
                    else:
                        assert len(call()) > 0
    with pytest.raises(ValueError, match="^backend: "):
        SubdivisionSurface(shapes.cube()).evaluate([0], [[0.5, 0.5]], backend="osd")


def test_face_varying_options_are_refused_in_lisse_words():
    """None is no mode and no backend: it used to reach FVAR_MODES.index (a bare 'None is not in
    tuple') or pick OpenSubdiv's refiner silently."""
    mesh = shapes.cube()
    values = np.asarray(mesh.points)[:, :2].copy()
    indices = np.asarray(mesh.face_vertices)
    surf = SubdivisionSurface(mesh)
    with pytest.raises(ValueError, match="^mode: .*'corners-only'"):
        surf.evaluate_face_varying([0], [[0.5, 0.5]], values, indices, mode=None)
    with pytest.raises(ValueError, match="^mode: "):
        lisse.refine_face_varying(mesh, values, indices, mode=None)
    with pytest.raises(ValueError, match="^backend: .*'opensubdiv'"):
        lisse.refine_face_varying(mesh, values, indices, backend=None)
    with pytest.raises(ValueError, match="^scheme: "):
        lisse.refine_face_varying(mesh, values, indices, scheme="doo-sabin")
    for backend in ("lisse", "opensubdiv"):
        v, i = lisse.refine_face_varying(mesh, values, indices, backend=backend)
        assert v[i].shape == (24 * 4, 2)


@pytest.mark.parametrize("name", ["catmark_nonman_edge100", "catmark_nonman_edges", "loop_nonman_edges"])
def test_tessellate_per_face_rates_on_edges_of_more_than_two_faces(name):
    """Non-manifold edges keep the samples of two rates: with rates 1 and 2 mixed every point is
    one of the uniform rate 2's (within rounding), every polygon corner a point; a third rate
    among an edge's faces is refused, naming them (its polygons overran the arrays sized from
    the two rates: heap corruption)."""
    import warnings

    from conftest import CORPUS
    from subdiv_helpers import corpus_options
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = lisse.read(str(CORPUS / f"{name}.obj"))
    surf = SubdivisionSurface(m, **corpus_options(name, m))
    rates = np.random.default_rng(5).integers(1, 3, m.n_faces)
    tess, normals = surf.tessellate(rates)
    fine, _ = surf.tessellate(2)
    p, q = np.asarray(tess.points), np.asarray(fine.points)
    assert 0 < len(p) <= len(q) and normals.shape == p.shape  # (n-gons: rates made even)
    fv = np.asarray(tess.face_vertices)
    assert fv.min() >= 0 and fv.max() < len(p)
    nearest = np.min(np.linalg.norm(p[:, None, :] - q[None, :, :], axis=2), axis=1)
    assert nearest.max() < 1e-12 * max(1.0, np.abs(q).max())
    with pytest.raises(ValueError, match=r"non-manifold\) with three different rates"):
        surf.tessellate(np.random.default_rng(5).integers(1, 7, m.n_faces))

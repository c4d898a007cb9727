"""Non-manifold meshes through lisse's own kernels against OpenSubdiv (the installed 3.5), every
reference computed in this run: the ten corpus shapes a half-edge mesh cannot hold and generated
cages (k faces on an edge, solids sharing a vertex, an inner wall, flaps and fans, creases along
and across) through subdivide, SubdivisionPlan, limit points, evaluate and face-varying data;
boundary "none"'s holes against Far's own tags; one core equals all."""
from __future__ import annotations

import numpy as np
import pytest

import lisse
from lisse.limit import SubdivisionSurface, refine_face_varying

from conftest import CORPUS, on_one_core_and_on_all, read_quiet
from subdiv_helpers import compare_refined, corpus_options, diagonal
from test_limit import _random_locations

NON_MANIFOLD = ["catmark_fan", "catmark_nonman_edges", "catmark_nonman_edge100",
                "catmark_nonman_quadpole8", "catmark_nonman_quadpole64",
                "catmark_nonman_quadpole360", "catmark_val2_nonman", "loop_nonman_edges",
                "loop_nonman_edge100", "loop_val2_interior"]
# Far 3.5's PrimvarRefiner::limit overruns its mask buffers on this shape's refined levels (a
# crease vertex with 200 faces, max valence 102): the backend refuses, so positions are compared
# at level 0 only there.
FAR_LIMIT_OVERRUNS = {"catmark_nonman_edge100"}
DEVIATIONS: dict = {}


def _shape(name):
    return read_quiet(CORPUS / f"{name}.obj")


@pytest.mark.parametrize("level", [1, 2, 3])
@pytest.mark.parametrize("name", NON_MANIFOLD)
def test_corpus_shapes_against_opensubdiv(name, level):
    m = _shape(name)
    assert not m.is_manifold
    o = corpus_options(name, m)
    for boundary in {o["boundary"], "none", "edge-and-corner"}:
        oo = dict(o, boundary=boundary)
        ours = lisse.subdivide(m, levels=level, **oo)
        ref = lisse.subdivide(m, levels=level, backend="opensubdiv", **oo)
        DEVIATIONS[(name, level, boundary)] = compare_refined(ours, ref)
        np.testing.assert_array_equal(ours.edges, ref.edges)  # Vtr's edge order too


@pytest.mark.parametrize("name", NON_MANIFOLD)
def test_corpus_shapes_plan_refine_and_matrix(name):
    m = _shape(name)
    o = corpus_options(name, m)
    plan = lisse.SubdivisionPlan(m, levels=2, **o)
    direct = lisse.subdivide(m, levels=2, **o)
    np.testing.assert_array_equal(plan.refine(np.asarray(m.points)), direct.points)
    S = plan.matrix()
    np.testing.assert_allclose(S @ np.asarray(m.points), direct.points, rtol=0,
                               atol=1e-12 * diagonal(m))


@pytest.mark.parametrize("name", NON_MANIFOLD)
def test_corpus_limit_points_match_far(name):
    m = _shape(name)
    o = corpus_options(name, m)
    surf = SubdivisionSurface(m, o["scheme"], boundary=o["boundary"],
                              crease_method=o["crease_method"], triangle_rule=o["triangle_rule"])
    d = diagonal(m)
    for level in (0, 1, 2):
        ours = surf.limit_points(level)
        if name in FAR_LIMIT_OVERRUNS and level > 0:
            with pytest.raises(RuntimeError, match="OpenSubdiv 3.5 cannot compute limit tangents"):
                surf.limit_points(level, backend="opensubdiv")
            continue
        ref = surf.limit_points(level, backend="opensubdiv")
        assert np.abs(ours.positions - ref.positions).max() / d <= 1e-12
        assert np.abs(ours.du - ref.du).max() / d <= 1e-11
        assert np.abs(ours.dv - ref.dv).max() / d <= 1e-11


@pytest.mark.parametrize("name", NON_MANIFOLD)
def test_corpus_evaluate_matches_bfr(name):
    m = _shape(name)
    o = corpus_options(name, m)
    surf = SubdivisionSurface(m, o["scheme"], boundary=o["boundary"],
                              crease_method=o["crease_method"], triangle_rule=o["triangle_rule"])
    faces, uv = _random_locations(surf, m, 400, len(name))
    a = surf.evaluate(faces, uv, derivatives=1)
    b = surf.evaluate(faces, uv, derivatives=1, backend="opensubdiv")
    d = diagonal(m)
    assert np.abs(a.positions - b.positions).max() / d <= 1e-12
    assert max(np.abs(a.du - b.du).max(), np.abs(a.dv - b.dv).max()) / d <= 1e-10


# ---- generated cages -------------------------------------------------------------------------

def fins(k, triangles=False, flip=False):
    """k quads (or triangle pairs) around the edge (0, 1); flip: every other one runs it the
    other way (unflipped, k = 2 is two faces in the same direction)."""
    pts = [[0, 0, 0], [0, 0, 1]]
    faces = []
    for i in range(k):
        t = 2 * np.pi * (i + 0.1 * i * i) / k
        a = len(pts)
        pts += [[np.cos(t), np.sin(t), 0.1 * i], [np.cos(t), np.sin(t), 1 - 0.05 * i]]
        q = [1, 0, a, a + 1] if flip and i % 2 else [0, 1, a + 1, a]
        faces += [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] if triangles else [q]
    return lisse.Mesh(np.array(pts, float), faces)


def box(x0, pts, faces, triangles, shared=None):
    ids = []
    for i in range(8):
        if i == 0 and shared is not None:
            ids.append(shared)
            continue
        ids.append(len(pts))
        pts.append([x0 + (i & 1) + 0.03 * i, (i >> 1) & 1, ((i >> 2) & 1) + 0.02 * (i % 3)])
    for q in ([0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]):
        q = [ids[j] for j in q]
        faces += [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] if triangles else [q]
    return ids


def solids_sharing_a_vertex(triangles=False):
    pts, faces = [], []
    ids = box(0, pts, faces, triangles)
    box(1, pts, faces, triangles, shared=ids[7])
    return lisse.Mesh(np.array(pts, float), faces)


def inner_wall(triangles=False):
    """A closed 2x1x1 box with a wall at x = 1 (its four edges have three faces)."""
    v = lambda i, j, k: i + 3 * j + 6 * k  # noqa: E731
    pts = [[i + 0.05 * j, j + 0.03 * k * i, k] for k in range(2) for j in range(2) for i in range(3)]
    quads = []
    for i in range(2):
        quads += [[v(i, 0, 0), v(i, 1, 0), v(i + 1, 1, 0), v(i + 1, 0, 0)],
                  [v(i, 0, 1), v(i + 1, 0, 1), v(i + 1, 1, 1), v(i, 1, 1)],
                  [v(i, 0, 0), v(i + 1, 0, 0), v(i + 1, 0, 1), v(i, 0, 1)],
                  [v(i, 1, 0), v(i, 1, 1), v(i + 1, 1, 1), v(i + 1, 1, 0)]]
    quads += [[v(0, 0, 0), v(0, 0, 1), v(0, 1, 1), v(0, 1, 0)],
              [v(2, 0, 0), v(2, 1, 0), v(2, 1, 1), v(2, 0, 1)],
              [v(1, 0, 0), v(1, 1, 0), v(1, 1, 1), v(1, 0, 1)]]
    faces = [f for q in quads for f in ([[q[0], q[1], q[2]], [q[0], q[2], q[3]]] if triangles else [q])]
    return lisse.Mesh(np.array(pts, float), faces)


def flap_and_fan(triangles=False):
    """An open 2x2 grid with a flap on its middle edge and a fan of triangles at its corner."""
    pts = [[i, j, 0.05 * i * j] for j in range(3) for i in range(3)]
    faces = []
    for j in range(2):
        for i in range(2):
            a = 3 * j + i
            q = [a, a + 1, a + 4, a + 3]
            faces += [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] if triangles else [q]
    pts += [[1.1, 0, 1], [1.2, 1, 1.1]]
    faces += [[1, 4, 10], [1, 10, 9]] if triangles else [[1, 4, 10, 9]]
    pts += [[2.5, 2.2, 1], [2.1, 2.6, 1.2], [1.7, 2.4, 0.9], [2.3, 1.8, 0.8]]
    faces += [[8, 11 + i, 12 + i] for i in range(3)]
    return lisse.Mesh(np.array(pts, float), faces)


def cages(triangles):
    out = {f"fins{k}": fins(k, triangles) for k in range(3, 7)}
    out["same-direction"] = fins(2, triangles)  # both run (0, 1) the same way
    out["fins4-flipped"] = fins(4, triangles, flip=True)
    out["solids-at-a-vertex"] = solids_sharing_a_vertex(triangles)
    out["inner-wall"] = inner_wall(triangles)
    out["flap-and-fan"] = flap_and_fan(triangles)
    m = fins(3, triangles)
    m.set_edge_sharpness([[0, 1], [0, 2], [1, 3]], [2.5, 1.5, 0.5])  # along and across
    m.set_vertex_sharpness([0], [1.7])
    out["fins3+creases"] = m
    m = inner_wall(triangles)
    m.set_edge_sharpness([[1, 4], [0, 1], [1, 2], [7, 10]], [3.0, 1.5, 1.25, 0.75])
    m.set_vertex_sharpness([4, 7], [2.0, 0.5])
    out["inner-wall+creases"] = m
    m = flap_and_fan(triangles)
    m.set_edge_sharpness([[1, 4], [4, 7], [8, 11]], [1.5, 2.0, 1.0])
    out["flap-and-fan+creases"] = m
    return out


SCHEMES = [("catmull-clark", "catmull-clark"), ("catmull-clark", "smooth"), ("bilinear", "catmull-clark")]


@pytest.mark.parametrize("crease", ["uniform", "chaikin"])
@pytest.mark.parametrize("boundary", ["none", "edge-only", "edge-and-corner"])
@pytest.mark.parametrize("triangles", [False, True])
def test_generated_cages_against_opensubdiv(triangles, boundary, crease):
    schemes = SCHEMES + ([("loop", "catmull-clark")] if triangles else [])
    for name, m in cages(triangles).items():
        assert not m.is_manifold, name
        for scheme, tri in schemes:
            for level in (1, 2, 3):
                o = dict(scheme=scheme, levels=level, boundary=boundary, crease_method=crease,
                         triangle_rule=tri)
                compare_refined(lisse.subdivide(m, **o), lisse.subdivide(m, backend="opensubdiv", **o))


def test_airplane_like_three_face_edge():
    """A triangulated cylinder strip with a third triangle on one of its edges (as VTK's
    airplane.ply has): Loop and Catmull-Clark equal the backend."""
    n = 8
    pts = [[np.cos(2 * np.pi * i / n), np.sin(2 * np.pi * i / n), j + 0.1 * (i % 2)]
           for j in range(2) for i in range(n)] + [[2, 0.2, 0.6]]
    faces = []
    for i in range(n):
        a, b, d, e = i, (i + 1) % n, n + i, n + (i + 1) % n
        faces += [[a, b, e], [a, e, d]]
    faces.append([0, n + 1, 2 * n])
    m = lisse.Mesh(np.array(pts, float), faces)
    assert len(m.non_manifold_edges()) == 1
    for scheme in ("loop", "catmull-clark"):
        for level in (1, 2, 3):
            compare_refined(lisse.subdivide(m, scheme, level),
                            lisse.subdivide(m, scheme, level, backend="opensubdiv"))


def test_generated_cages_limit_points_match_far():
    for triangles in (False, True):
        for name, m in cages(triangles).items():
            for scheme in ("catmull-clark", "loop") if triangles else ("catmull-clark",):
                surf = SubdivisionSurface(m, scheme, boundary="edge-only")
                d = diagonal(m)
                for level in (0, 2):
                    a = surf.limit_points(level)
                    b = surf.limit_points(level, backend="opensubdiv")
                    assert np.abs(a.positions - b.positions).max() / d <= 1e-12, name
                    assert max(np.abs(a.du - b.du).max(), np.abs(a.dv - b.dv).max()) / d <= 1e-11, name


@pytest.mark.parametrize("mode", ["none", "corners-only", "corners-plus1", "corners-plus2",
                                  "boundaries", "all"])
def test_face_varying_on_non_manifold_cages(mode):
    """UVs with a seam through the non-manifold parts: our refined values equal Far's
    InterpolateFaceVarying."""
    rng = np.random.default_rng(3)
    for triangles in (False, True):
        for name, m in cages(triangles).items():
            n = int(np.asarray(m.face_sizes).sum())
            fv = np.asarray(m.face_vertices)
            # one value per vertex, except a seam: corners of the first half of the faces at
            # each non-manifold vertex get their own values
            idx = fv.copy()
            split = np.isin(fv, np.asarray(m.non_manifold_vertices())) & (np.arange(n) < n // 2)
            idx[split] = m.n_vertices + np.arange(split.sum())
            values = rng.random((m.n_vertices + split.sum(), 2))
            for scheme in ("catmull-clark", "loop") if triangles else ("catmull-clark",):
                o = dict(scheme=scheme, boundary="edge-only", mode=mode)
                ours = refine_face_varying(m, values, idx, level=2, **o)
                ref = refine_face_varying(m, values, idx, level=2, backend="opensubdiv", **o)
                a = np.asarray(ours[0])[np.asarray(ours[1])]
                b = np.asarray(ref[0])[np.asarray(ref[1])]
                assert np.abs(a - b).max() <= 1e-12, (name, scheme)


def test_boundary_none_holes_are_fars():
    """The faces Far tags as holes (TopologyLevel::IsFaceHole, through the backend) are the
    refined mesh's holes in both backends, also on non-manifold cages."""
    for triangles in (False, True):
        for name, m in list(cages(triangles).items()) + [("grid", lisse.shapes.grid(3, 3))]:
            for level in (1, 2):
                ours = lisse.subdivide(m, "catmull-clark", level, boundary="none")
                ref = lisse.subdivide(m, "catmull-clark", level, boundary="none", backend="opensubdiv")
                np.testing.assert_array_equal(ours.holes, ref.holes)
            if name == "grid":
                assert np.asarray(ours.holes).sum() == ours.n_faces - 16  # the middle face's children


def test_one_core_equals_all(tmp_path):
    script = (
        "import sys, numpy as np, lisse\n"
        "sys.path.insert(0, %r)\n"
        "from test_subdiv_nonmanifold import cages\n"
        "out = []\n"
        "for name, m in cages(True).items():\n"
        "    for s in ('catmull-clark', 'loop'):\n"
        "        r = lisse.subdivide(m, s, 3, crease_method='chaikin', triangle_rule='smooth')\n"
        "        out.append(np.asarray(r.points).ravel())\n"
        "np.save(sys.argv[1], np.concatenate(out))\n" % str(__import__("pathlib").Path(__file__).parent))
    one, full = on_one_core_and_on_all(script, tmp_path)
    np.testing.assert_array_equal(one, full)


def test_face_varying_all_linear_on_non_quads():
    """mode 'all' under Catmull-Clark is linear at every level, as Far's: on triangles (and
    n-gons) from the second level on too, refined and evaluated (found with the non-manifold
    fans; it held on quads only before)."""
    rng = np.random.default_rng(11)
    for m in (lisse.shapes.icosahedron(), flap_and_fan(True), lisse.Mesh(
            np.array([[0, 0, 0], [1, 0, 0], [1.5, 1, 0], [0.5, 1.6, 0.2], [-0.5, 1, 0]], float),
            [[0, 1, 2, 3, 4]])):
        idx = np.asarray(m.face_vertices).copy()
        values = rng.random((m.n_vertices, 2))
        for level in (1, 2, 3):
            a = refine_face_varying(m, values, idx, level=level, mode="all")
            b = refine_face_varying(m, values, idx, level=level, mode="all", backend="opensubdiv")
            assert np.abs(np.asarray(a[0])[np.asarray(a[1])] - np.asarray(b[0])[np.asarray(b[1])]).max() <= 1e-12
        surf = SubdivisionSurface(m, "catmull-clark", boundary="edge-only")
        faces, uv = _random_locations(surf, m, 300, 5)
        a = surf.evaluate_face_varying(faces, uv, values, idx, mode="all")
        b = surf.evaluate_face_varying(faces, uv, values, idx, mode="all", backend="opensubdiv")
        assert np.abs(np.asarray(a) - np.asarray(b)).max() <= 1e-12

"""Loop's limit on a smooth boundary: points exactly on the edges of triangles whose corners are
all regular (interior with six triangles, or on the boundary with three) against Bfr, whose
patches there are regular box splines, so exact; and closest points beside an open Loop cage,
whose answers sit on its boundary, against a dense tessellation (libigl)."""
import time

import numpy as np
import pytest

import lisse
from lisse.limit import SubdivisionSurface

from conftest import CORPUS, read_quiet
from subdiv_helpers import corpus_options, diagonal



def _regular_faces(m):
    """Faces whose three corners are regular: interior vertices of six triangles, boundary
    vertices of three."""
    f = np.asarray(m.face_vertices).reshape(-1, 3)
    edges = np.sort(np.c_[f, np.roll(f, -1, axis=1)].reshape(-1, 2), axis=1)
    uniq, count = np.unique(edges, axis=0, return_counts=True)
    on_boundary = np.zeros(m.n_vertices, bool)
    on_boundary[uniq[count == 1].ravel()] = True
    faces_at = np.bincount(f.ravel(), minlength=m.n_vertices)
    regular = np.where(on_boundary, faces_at == 3, faces_at == 6)
    return np.flatnonzero(regular[f].all(axis=1))


def _smooth_open(path):
    """An open, manifold Loop cage without sharpness tags, its boundary faces not holes, with
    regular triangles at its boundary."""
    m = read_quiet(path)
    return (not m.is_closed and "nonman" not in path.stem
            and not (np.asarray(m.edge_sharpness) > 0).any()
            and not (np.asarray(m.vertex_sharpness) > 0).any()
            and corpus_options(path.stem, m)["boundary"] != "none"
            and _regular_faces(m).size > 0)


def _wavy_grid(k=6):
    """A k x k grid of squares, each split along a diagonal, lifted by a sine: interior vertices
    of six triangles, boundary vertices of three (the four corners aside)."""
    x, y = np.meshgrid(np.arange(k + 1.0), np.arange(k + 1.0))
    p = np.c_[x.ravel(), y.ravel(), 0.3 * np.sin(x.ravel()) * np.cos(0.7 * y.ravel())]
    at = lambda i, j: i * (k + 1) + j  # noqa: E731
    f = [t for i in range(k) for j in range(k)
         for t in ((at(i, j), at(i, j + 1), at(i + 1, j + 1)), (at(i, j), at(i + 1, j + 1), at(i + 1, j)))]
    return lisse.Mesh(p, np.array(f))


OPEN_LOOP = [p for p in sorted(CORPUS.glob("loop_*.obj")) if _smooth_open(p)]
CASES = [("wavy_grid", None)] + [(p.stem, p) for p in OPEN_LOOP]


@pytest.mark.parametrize("boundary", ["edge-only", "edge-and-corner"])
@pytest.mark.parametrize("name,path", CASES, ids=[c[0] for c in CASES])
def test_points_on_edges_of_regular_triangles_match_bfr(name, path, boundary):
    m = _wavy_grid() if path is None else read_quiet(path)
    surf = SubdivisionSurface(m, "loop", boundary=boundary)
    faces = _regular_faces(m)
    t = np.linspace(0.05, 0.95, 7)
    on_edges = [np.c_[t, 0 * t], np.c_[1 - t, t], np.c_[0 * t, 1 - t],
                [[0, 0], [1, 0], [0, 1], [0, 0.75], [0.5, 0.5], [0.25, 0]]]  # (dyadic points)
    uv = np.tile(np.vstack(on_edges), (faces.size, 1))
    f = np.repeat(faces, len(uv) // faces.size).astype(np.int32)
    a = surf.evaluate(f, uv, derivatives=1)
    b = surf.evaluate(f, uv, derivatives=1, backend="opensubdiv")
    d = diagonal(m)
    assert np.abs(a.positions - b.positions).max() <= 1e-12 * d
    # (the walk to the deepest level left first derivatives 1e-7 off on boundary edges, and
    # the chords at a refined boundary vertex (a dyadic point) 0.1 off)
    assert max(np.abs(a.du - b.du).max(), np.abs(a.dv - b.dv).max()) <= 1e-10 * d


def test_closest_points_beside_an_open_loop_cage():
    igl = pytest.importorskip("igl")
    m = read_quiet(CORPUS / "loop_xord_interior.obj")
    surf = SubdivisionSurface(m, "loop")
    p = np.asarray(m.points)
    lo, hi = p.min(0), p.max(0)
    q = (lo + hi) / 2 + (np.random.default_rng(4).random((2000, 3)) - 0.5) * 1.5 * (hi - lo)
    t0 = time.process_time()
    f, uv, pos, dist = surf.closest_point(q, rate=4)
    # a hang guard (CPU seconds), not a benchmark: each answer on the boundary walked the
    # deepest level, 18 s for these queries
    assert time.process_time() - t0 < 6.0
    np.testing.assert_allclose(surf.evaluate(f, uv).positions, pos, atol=1e-12)
    fine, _ = surf.tessellate(64)
    V = np.asarray(fine.points)
    T = np.asarray(fine.face_vertices).reshape(-1, 3).astype(np.int64)
    ref = np.sqrt(igl.point_mesh_squared_distance(q, V, T)[0])
    # no farther than the rate-64 tessellation's nearest point (which lies within its small
    # deviation from the limit, below 1e-4 of the diagonal here)
    assert (dist <= ref + 1e-4 * diagonal(m)).all(), (dist - ref).max()


def _book(pages):
    """`pages` triangles sharing the edge from vertex 0 to vertex 1 (a non-manifold edge, so
    infinitely sharp), their apexes around it."""
    a = np.arange(pages) * 2 * np.pi / pages
    p = np.vstack([[0, 0, 0], [1, 0, 0], np.c_[0.5 + 0.2 * np.sin(3 * a), np.cos(a), np.sin(a)]])
    return lisse.Mesh(p, np.c_[np.zeros(pages, int), np.ones(pages, int), 2 + np.arange(pages)])


def test_points_on_an_edge_of_many_triangles_match_bfr_in_linear_time():
    # Each page meets the others at the edge's points alone, whose crease rule takes the edge:
    # a triangle at a refined vertex on the edge is a boundary box-spline patch. Without it each
    # point on the edge refined every page level by level (10 points on 10,000 pages: 24 s,
    # 0.7 GB).
    s = SubdivisionSurface(_book(3000), "loop")
    rng = np.random.default_rng(1)
    f = rng.integers(0, 3000, 300).astype(np.int32)
    t = rng.uniform(0.05, 0.95, 300)
    uv = np.c_[t, 0 * t]
    t0 = time.process_time()
    a = s.evaluate(f, uv, derivatives=1)
    assert time.process_time() - t0 < 5.0  # a hang guard (CPU seconds), not a benchmark
    b = s.evaluate(f, uv, derivatives=1, backend="opensubdiv")
    assert np.abs(a.positions - b.positions).max() <= 1e-12
    assert max(np.abs(a.du - b.du).max(), np.abs(a.dv - b.dv).max()) <= 1e-10

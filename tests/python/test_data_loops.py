"""Inputs and objects whose per-element work left Python (issue 11: no Python loop whose trip
count grows with the data): ragged face lists, per-face index lists and lists of polylines are
joined by numpy (rows of one dtype) or walked row by row only to name a bad row, and a Path
built from objects is packed in C++ (_lisse.curves.svg_pack). Each route is checked against
the other one, which the tests before this change already covered."""
from __future__ import annotations

import numpy as np
import pytest

import lisse
from lisse import curves, svg


def _shoelace(p):
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


# ---- ragged faces and per-face index lists ---------------------------------------------------

def _ragged(seed=3, n=200):
    """A grid of triangles and quads as a Python list of lists, and its CSR arrays."""
    rng = np.random.default_rng(seed)
    points = rng.random((n + 4, 3))
    faces = [[i, i + 1, i + 2] if rng.random() < 0.5 else [i, i + 1, i + 2, i + 3]
             for i in range(n)]
    sizes = np.array([len(f) for f in faces], np.int32)
    verts = np.array([v for f in faces for v in f], np.int32)
    return points, faces, sizes, verts


@pytest.mark.parametrize("kind", ["lists", "tuples", "int32 rows", "mixed dtypes", "object array"])
def test_ragged_faces_equal_their_csr(kind):
    points, faces, sizes, verts = _ragged()
    if kind == "tuples":
        faces = tuple(tuple(f) for f in faces)
    elif kind == "int32 rows":
        faces = [np.array(f, np.int32) for f in faces]
    elif kind == "mixed dtypes":  # rows of several dtypes: the row-by-row path
        faces = [np.array(f, np.int32) if i % 2 else f for i, f in enumerate(faces)]
    elif kind == "object array":
        faces = np.array(faces + [[0, 1, 2, 3, 4]], dtype=object)[:-1]
    m = lisse.Mesh(points, faces)
    assert m.face_sizes.tolist() == sizes.tolist()
    assert m.face_vertices.tolist() == verts.tolist()


def test_ragged_faces_from_a_generator():
    points, faces, sizes, verts = _ragged()
    m = lisse.Mesh(points, (f for f in faces))
    assert m.face_vertices.tolist() == verts.tolist()


@pytest.mark.parametrize("bad, where", [([[0, 1], [2, 3]], 2), (5, 1), ([[0, 1, 2]], 0)])
def test_a_bad_row_is_named(bad, where):
    points, faces, _, _ = _ragged()
    faces.insert(where, bad)
    with pytest.raises(ValueError, match=rf"faces\[{where}\]: expected a sequence of vertex"):
        lisse.Mesh(points, faces)


def test_per_face_uv_indices_equal_the_flat_ones():
    m = lisse.shapes.torus(6, 4)
    corners = len(m.face_vertices)
    uv = np.random.default_rng(1).random((corners, 2))
    flat = np.arange(corners)
    per_face = np.split(flat, np.cumsum(m.face_sizes)[:-1])
    a = lisse.refine_face_varying(m, uv, flat, level=1)
    b = lisse.refine_face_varying(m, uv, [f.tolist() for f in per_face], level=1)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


# ---- polygon_area ------------------------------------------------------------------------------

def test_polygon_area_of_many_polylines_is_the_sum_of_theirs():
    rng = np.random.default_rng(7)
    polys = []
    for k in rng.integers(3, 9, 500):
        angles = np.sort(rng.random(k)) * 2 * np.pi
        polys.append(rng.random(2) * 10 + np.c_[np.cos(angles), np.sin(angles)] * rng.random())
    expected = sum(_shoelace(p) for p in polys)
    assert svg.polygon_area(polys) == pytest.approx(expected, rel=1e-12)
    # ints beside floats (two dtypes: the row path), a third column (ignored)
    mixed = [np.array([[0, 0], [2, 0], [2, 2], [0, 2]]), polys[0]]
    assert svg.polygon_area(mixed) == pytest.approx(4 + _shoelace(polys[0]), rel=1e-12)
    wide = [np.c_[p, np.ones(len(p))] for p in polys]
    assert svg.polygon_area(wide) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("bad", [np.zeros(4), np.array([[True, False]] * 3), [["a", "b"]] * 3])
def test_polygon_area_names_the_bad_polyline(bad):
    square = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    with pytest.raises((TypeError, ValueError), match=r"polylines\[1\]"):
        svg.polygon_area([square, bad, square])


# ---- a Path built from objects -----------------------------------------------------------------

D = "M 0 0 L 1 0 Q 2 1 1 2 C 0 3 -1 2 -1 1 A 1 0.5 30 0 1 0 -1 Z M 5 5 L 6 6"


def _built():
    """The path D as objects made one by one (the arc comes from the parser's pieces)."""
    arc = [s for s in svg.parse_path(D).subpaths[0].segments if s.is_rational]
    a = svg.Subpath([0, 0])
    a.segments = [curves.Bezier([[0, 0], [1, 0]]), curves.Bezier([[1, 0], [2, 1], [1, 2]]),
                  curves.Bezier([[1, 2], [0, 3], [-1, 2], [-1, 1]]), *arc]
    end = arc[-1].control_points[-1]
    close = curves.Bezier([end, [0, 0]])
    close.svg_close = True
    a.segments.append(close)
    a.closed = True
    b = svg.Subpath([5, 5])
    b.segments = [curves.Bezier([[5, 5], [6, 6]])]
    return svg.Path([a, b])


def test_a_built_path_packs_like_the_parsed_one():
    built, parsed = _built(), svg.parse_path(D)
    for x, y in zip(built._flat(), parsed._flat()):
        assert x.dtype == y.dtype and x.shape == y.shape
        assert np.allclose(x, y, rtol=0, atol=1e-15)
    assert svg.write_path(built) == svg.write_path(parsed)
    for p, q in zip(svg.flatten_path(built, 1e-4), svg.flatten_path(parsed, 1e-4)):
        assert np.allclose(p, q, rtol=0, atol=1e-12)


def test_an_edited_path_is_written_as_edited():
    p = svg.parse_path(D)
    p.subpaths[1].segments.append(curves.Bezier([[6, 6], [7, 5], [8, 6]]))
    q = svg.parse_path(svg.write_path(p))
    assert q.segments()[-1].control_points.tolist() == [[6, 6], [7, 5], [8, 6]]
    assert len(q.segments()) == len(svg.parse_path(D).segments()) + 1


@pytest.mark.parametrize("segment, message", [
    (curves.Bezier(np.zeros((5, 2))), "SVG has no degree-4 segments"),
    (curves.Bezier(np.zeros((2, 3))), r"path: segment 1 is not a 2-D curve"),
    (curves.Bezier(np.zeros((3, 2)), [1.0, 2.0, 1.0]), "rational segments other than arc pieces"),
])
def test_a_segment_svg_cannot_hold_is_refused(segment, message):
    sp = svg.Subpath([0, 0])
    sp.segments = [curves.Bezier([[0, 0], [1, 0]]), segment]
    with pytest.raises(ValueError, match=message):
        svg.write_path(svg.Path([sp]))


def test_a_subpath_must_start_at_a_2d_point():
    sp = svg.Subpath([0, 0, 0])
    sp.segments = [curves.Bezier([[0, 0], [1, 0]])]
    with pytest.raises(ValueError, match="subpath 0 does not start at a 2-D point"):
        svg.write_path(svg.Path([sp]))

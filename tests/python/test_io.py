"""Mesh files through lisse.read / lisse.write: every corpus shape, each format, bad files."""
import os
import warnings

import numpy as np
import pytest

import lisse
from lisse import shapes
from conftest import CORPUS_FILES, NOT_HALF_EDGE, assert_same_mesh, read_quiet

HELD = [p for p in CORPUS_FILES if p.stem not in NOT_HALF_EDGE]
NOT_HELD = [p for p in CORPUS_FILES if p.stem in NOT_HALF_EDGE]


def test_corpus_split():
    assert len(NOT_HELD) == 10 and len(HELD) == 112


@pytest.mark.parametrize("path", HELD, ids=[p.stem for p in HELD])
def test_corpus_obj_round_trip(path, tmp_path):
    m = read_quiet(path)
    out = tmp_path / "back.obj"
    lisse.write(str(out), m)
    back = read_quiet(out)
    assert_same_mesh(m, back)
    assert (m.boundary, m.crease_method, m.triangle_rule, m.fvar_interpolation) == \
           (back.boundary, back.crease_method, back.triangle_rule, back.fvar_interpolation)
    assert m.unknown_tags == back.unknown_tags
    if m.uv is None:
        assert back.uv is None
    else:
        np.testing.assert_array_equal(m.uv, back.uv)
        np.testing.assert_array_equal(m.uv_indices, back.uv_indices)


def _obj_faces(path):
    """Faces as the file states them (0-based vertex indices), parsed here independently."""
    faces = []
    with open(path) as fh:
        for line in fh:
            w = line.split()
            if w and w[0] == "f":
                faces.append([int(x.split("/")[0]) - 1 for x in w[1:]])
    return faces


@pytest.mark.parametrize("path", HELD, ids=[p.stem for p in HELD])
def test_corpus_faces_are_the_files(path):
    m = read_quiet(path)
    faces = _obj_faces(path)
    assert m.n_faces == len(faces)
    np.testing.assert_array_equal(m.face_vertices, np.concatenate(faces))


@pytest.mark.parametrize("path", NOT_HELD, ids=[p.stem for p in NOT_HELD])
def test_corpus_shapes_a_half_edge_mesh_cannot_hold(path, tmp_path):
    # Read and held as they are (OpenSubdiv takes them); only the half-edge views refuse, when
    # asked, naming the first offending face, edge or vertex.
    m = read_quiet(path)
    faces = _obj_faces(path)
    assert m.n_faces == len(faces)
    np.testing.assert_array_equal(m.face_vertices, np.concatenate(faces))
    assert not m.is_manifold
    assert len(m.non_manifold_edges()) + len(m.non_manifold_vertices()) > 0
    with pytest.raises(lisse.TopologyError, match=r"(edge \(\d+, \d+\) is shared by \d+ faces|"
                                                  r"face \d+ repeats vertex \d+|same direction|"
                                                  r"vertex \d+: its faces form several fans)"):
        m.halfedge_next
    out = tmp_path / "back.obj"
    lisse.write(str(out), m)
    assert_same_mesh(m, read_quiet(out))


def test_corpus_tags_reach_the_mesh():
    by_name = {p.stem: p for p in CORPUS_FILES}
    expected = {}
    for p in CORPUS_FILES:  # the files' own creasemethod lines, read here
        for line in p.read_text().splitlines():
            if line.startswith("t creasemethod"):
                expected[p.stem] = {"normal": "uniform", "chaikin": "chaikin"}[line.split()[-1]]
    assert len(expected) == 5
    for name, method in expected.items():
        assert read_quiet(by_name[name]).crease_method == method
    m = read_quiet(by_name["catmark_chaikin1"])
    assert (np.asarray(m.edge_sharpness) > 0).sum() > 0
    h = read_quiet([p for p in CORPUS_FILES if p.stem == "catmark_hole_test1"][0])
    assert np.asarray(h.holes).sum() > 0
    s = read_quiet([p for p in CORPUS_FILES if p.stem == "catmark_smoothtris1"][0])
    assert s.triangle_rule == "smooth"


@pytest.mark.parametrize("ext,binary", [(".off", False), (".ply", False), (".ply", True)])
def test_polygon_formats_round_trip(tmp_path, ext, binary):
    m = read_quiet([p for p in CORPUS_FILES if p.stem == "catmark_pawn"][0])
    path = tmp_path / f"pawn{ext}"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # these formats drop the tags, and say so
        lisse.write(str(path), m, binary=binary)
    back = lisse.read(str(path))
    np.testing.assert_array_equal(back.points, m.points)
    np.testing.assert_array_equal(back.face_vertices, m.face_vertices)


@pytest.mark.parametrize("binary", [False, True])
def test_stl_is_welded_on_read(tmp_path, binary):
    m = shapes.icosahedron()
    path = tmp_path / "ico.stl"
    lisse.write(str(path), m, binary=binary)
    back = lisse.read(str(path))
    assert back.n_vertices == 12 and back.n_faces == 20 and back.is_closed
    tol = 1e-6 if not binary else 1e-6  # STL stores float32
    corners = np.asarray(m.points)[np.asarray(m.faces)]
    np.testing.assert_allclose(np.asarray(back.points)[np.asarray(back.faces)], corners, atol=tol)


def test_quads_to_stl_are_triangulated_with_a_warning(tmp_path):
    with pytest.warns(UserWarning):
        lisse.write(str(tmp_path / "cube.stl"), shapes.cube())
    back = lisse.read(str(tmp_path / "cube.stl"))
    assert back.n_faces == 12 and back.is_closed


def test_unknown_tags_are_kept_with_one_warning(tmp_path):
    src = tmp_path / "t.obj"
    src.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nt mytag 1/0/0 4\nt mytag 1/0/0 5\n")
    with pytest.warns(UserWarning, match="mytag") as record:
        m = lisse.read(str(src))
    assert len([w for w in record if "mytag" in str(w.message)]) == 1
    assert m.unknown_tags == ["t mytag 1/0/0 4", "t mytag 1/0/0 5"]
    lisse.write(str(tmp_path / "u.obj"), m)
    assert "t mytag 1/0/0 5" in (tmp_path / "u.obj").read_text()


@pytest.mark.parametrize("text,match", [
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", r"bad\.obj:4"),
    ("v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n", r"bad\.obj:2"),
    ("v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n", r"bad\.obj:2"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", r"bad\.obj:4"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", r"bad\.obj:4"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nt crease 2/1/0 0\n", r"bad\.obj:5"),
    ("", r"bad\.obj"),
])
def test_malformed_obj_names_file_and_line(tmp_path, text, match):
    path = tmp_path / "bad.obj"
    path.write_text(text)
    with pytest.raises(OSError, match=match):
        lisse.read(str(path))


def test_crease_on_a_missing_edge_is_named(tmp_path):
    path = tmp_path / "c.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nt crease 2/1/0 0 3 2.0\n")
    with pytest.raises(OSError, match=r"c\.obj:6: tag 'crease': no edge joins vertices 0 and 3"):
        lisse.read(str(path))


def test_truncated_binary_files(tmp_path):
    m = shapes.icosahedron()
    for name in ("a.ply", "a.stl"):
        full = tmp_path / name
        lisse.write(str(full), m, binary=True)
        data = full.read_bytes()
        cut = tmp_path / ("cut_" + name)
        cut.write_bytes(data[: len(data) - 7])
        with pytest.raises(OSError, match="cut_"):
            lisse.read(str(cut))


def test_failed_writes_leave_no_file(tmp_path):
    m = shapes.cube()
    with pytest.raises(OSError):
        lisse.write(str(tmp_path / "missing" / "x.obj"), m)
    assert not (tmp_path / "missing").exists()
    with pytest.raises(OSError, match=r"\.obj"):  # the message lists the accepted extensions
        lisse.write(str(tmp_path / "x.xyz"), m)
    assert os.listdir(tmp_path) == []


def test_existing_file_untouched_by_a_failed_write(tmp_path):
    target = tmp_path / "keep.obj"
    lisse.write(str(target), shapes.cube())
    before = target.read_bytes()
    with pytest.raises(OSError):
        lisse.write(str(target) + "/nested.obj", shapes.cube())  # a file is not a folder
    assert target.read_bytes() == before
    assert sorted(os.listdir(tmp_path)) == ["keep.obj"]


def test_missing_file():
    with pytest.raises(OSError, match="cannot open"):
        lisse.read("/nonexistent/x.obj")

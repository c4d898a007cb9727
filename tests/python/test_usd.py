"""USD in and out (lisse.usd), checked against pxr (usd-core): every corpus shape round-tripped
through .usda, stages authored here with pxr's own calls read as the equivalent OBJ, subdivision
of a USD asset equal to that of the OBJ with the options spelled out, refined meshes opened in pxr."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

import lisse
from conftest import CORPUS_FILES, NOT_HALF_EDGE, read_quiet
from lisse.cli import main

from pxr import Sdf, Usd, UsdGeom, Vt

HALF_EDGE_SHAPES = [p for p in CORPUS_FILES if p.stem not in NOT_HALF_EDGE]
# The scheme of an OpenSubdiv regression shape is in its name (as in its far_regression).
SCHEME_OF_PREFIX = {"catmark": "catmull-clark", "loop": "loop", "bilinear": "bilinear"}
LISSE_DEFAULTS = {"boundary": "edge-and-corner", "fvar_interpolation": "all",
                  "triangle_rule": "catmull-clark", "crease_method": "uniform"}


def effective(mesh, name):
    value = getattr(mesh, name)
    return LISSE_DEFAULTS[name] if value is None else value


def f32(a):
    return np.asarray(a, dtype=np.float32).astype(np.float64)


def scheme_of(path):
    return SCHEME_OF_PREFIX[path.stem.split("_")[0]]


def test_the_corpus_is_what_the_non_manifold_list_says():
    assert len(CORPUS_FILES) == 122 and len(HALF_EDGE_SHAPES) == 112


@pytest.mark.parametrize("path", HALF_EDGE_SHAPES, ids=lambda p: p.stem)
def test_corpus_shape_round_trips_through_usda(path, tmp_path):
    m = read_quiet(path)
    m.scheme = scheme_of(path)
    out = tmp_path / (path.stem + ".usda")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Chaikin shapes warn that USD has no crease method
        lisse.write(str(out), m)
    back = lisse.read(str(out))
    # USD stores points, sharpness and st as float32: the same mesh at that precision.
    np.testing.assert_array_equal(back.points, f32(m.points))
    np.testing.assert_array_equal(back.face_sizes, m.face_sizes)
    np.testing.assert_array_equal(back.face_vertices, m.face_vertices)
    np.testing.assert_array_equal(back.edges, m.edges)
    np.testing.assert_array_equal(back.edge_sharpness, f32(m.edge_sharpness))
    np.testing.assert_array_equal(back.vertex_sharpness, f32(m.vertex_sharpness))
    np.testing.assert_array_equal(back.holes, m.holes)
    assert back.scheme == m.scheme
    for name in LISSE_DEFAULTS:  # USD states every option but the crease method (lisse:...)
        assert effective(back, name) == effective(m, name), name
        if name != "crease_method":
            assert getattr(back, name) is not None, name
    if m.uv is None:
        assert back.uv is None
    else:
        np.testing.assert_array_equal(back.uv, f32(m.uv))
        np.testing.assert_array_equal(back.uv_indices, m.uv_indices)
    # pxr itself sees a valid mesh with every crease and corner.
    stage = Usd.Stage.Open(str(out))  # kept: its prims die with it
    g = UsdGeom.Mesh(stage.GetPrimAtPath("/mesh"))
    ok, why = UsdGeom.Mesh.ValidateTopology(g.GetFaceVertexIndicesAttr().Get(),
                                            g.GetFaceVertexCountsAttr().Get(), m.n_vertices)
    assert ok, why
    lengths = np.asarray(g.GetCreaseLengthsAttr().Get() or [], int)
    assert int((lengths - 1).sum()) == int((np.asarray(m.edge_sharpness) > 0).sum())
    assert len(g.GetCornerIndicesAttr().Get() or []) == int((np.asarray(m.vertex_sharpness) > 0).sum())


# ---- a stage written with pxr's own calls --------------------------------------------------------

CUBE_POINTS = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
# Counter-clockwise seen from outside (right-handed): the OBJ's faces.
CUBE_FACES = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]


def _reverse_keep_first(face):
    return [face[0]] + face[1:][::-1]


def _author_cube(stage, path, *, per_edge, left_handed):
    g = UsdGeom.Mesh.Define(stage, path)
    faces = [_reverse_keep_first(f) for f in CUBE_FACES] if left_handed else CUBE_FACES
    g.CreatePointsAttr(Vt.Vec3fArray([tuple(map(float, p)) for p in CUBE_POINTS]))
    g.CreateFaceVertexCountsAttr(Vt.IntArray([4] * 6))
    g.CreateFaceVertexIndicesAttr(Vt.IntArray([v for f in faces for v in f]))
    if left_handed:
        g.CreateOrientationAttr(UsdGeom.Tokens.leftHanded)
    g.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.catmullClark)
    g.CreateInterpolateBoundaryAttr(UsdGeom.Tokens.edgeOnly)
    g.CreateFaceVaryingLinearInterpolationAttr(UsdGeom.Tokens.boundaries)
    g.CreateTriangleSubdivisionRuleAttr(UsdGeom.Tokens.smooth)
    chains = [[4, 5, 6, 7], [0, 4], [2, 6]]  # three edges round the top, two down the sides
    g.CreateCreaseIndicesAttr(Vt.IntArray([v for c in chains for v in c]))
    g.CreateCreaseLengthsAttr(Vt.IntArray([len(c) for c in chains]))
    sharp = [1.0, 2.0, 3.0, 4.5, 10.0] if per_edge else [2.0, 4.5, 10.0]
    g.CreateCreaseSharpnessesAttr(Vt.FloatArray(sharp))
    g.CreateCornerIndicesAttr(Vt.IntArray([3]))
    g.CreateCornerSharpnessesAttr(Vt.FloatArray([2.5]))
    g.CreateHoleIndicesAttr(Vt.IntArray([1]))
    # st: indexed, face-varying: one uv per (face, corner), shared along seams.
    st = UsdGeom.PrimvarsAPI(g.GetPrim()).CreatePrimvar("st", Sdf.ValueTypeNames.TexCoord2fArray,
                                                        UsdGeom.Tokens.faceVarying)
    st.Set(Vt.Vec2fArray([(0, 0), (1, 0), (1, 1), (0, 1), (0.5, 0.5)]))
    corner_uv = [[0, 1, 2, 3], [0, 1, 2, 4], [3, 2, 1, 0], [0, 4, 2, 3], [1, 2, 3, 0], [4, 1, 2, 3]]
    uv = [_reverse_keep_first(c) for c in corner_uv] if left_handed else corner_uv
    st.SetIndices(Vt.IntArray([i for c in uv for i in c]))
    return g, sharp


def _equivalent_obj(tmp_path, sharp_per_edge, tags=True):
    lines = [f"v {x} {y} {z}" for x, y, z in CUBE_POINTS]
    lines += ["vt 0 0", "vt 1 0", "vt 1 1", "vt 0 1", "vt 0.5 0.5"]
    corner_uv = [[0, 1, 2, 3], [0, 1, 2, 4], [3, 2, 1, 0], [0, 4, 2, 3], [1, 2, 3, 0], [4, 1, 2, 3]]
    for f, uv in zip(CUBE_FACES, corner_uv):
        lines.append("f " + " ".join(f"{v + 1}/{t + 1}" for v, t in zip(f, uv)))
    edges = [(4, 5), (5, 6), (6, 7), (0, 4), (2, 6)]
    for (a, b), s in zip(edges, sharp_per_edge):
        lines.append(f"t crease 2/1/0 {a} {b} {s}")
    lines += ["t corner 1/1/0 3 2.5", "t hole 1/0/0 1"]
    if tags:
        lines += ["t interpolateboundary 1/0/0 2", "t facevaryinginterpolateboundary 1/0/0 4",
                  "t smoothtriangles 0/0/1 smooth"]
    path = tmp_path / ("cube_tags.obj" if tags else "cube_plain.obj")
    path.write_text("\n".join(lines) + "\n")
    return lisse.read(str(path))


def _assert_same(a, b):
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.face_sizes, b.face_sizes)
    np.testing.assert_array_equal(a.face_vertices, b.face_vertices)
    np.testing.assert_array_equal(a.edges, b.edges)
    np.testing.assert_array_equal(a.edge_sharpness, b.edge_sharpness)
    np.testing.assert_array_equal(a.vertex_sharpness, b.vertex_sharpness)
    np.testing.assert_array_equal(a.holes, b.holes)
    np.testing.assert_array_equal(a.uv, b.uv)
    np.testing.assert_array_equal(a.uv_indices, b.uv_indices)
    for name in ("boundary", "fvar_interpolation", "triangle_rule"):
        assert getattr(a, name) == getattr(b, name), name


@pytest.mark.parametrize("per_edge", [False, True], ids=["per-crease", "per-edge"])
@pytest.mark.parametrize("left_handed", [False, True], ids=["right", "left"])
def test_stage_written_with_pxr_reads_as_the_equivalent_obj(tmp_path, per_edge, left_handed):
    stage = Usd.Stage.CreateNew(str(tmp_path / "cube.usda"))
    _, sharp = _author_cube(stage, "/World/Cube", per_edge=per_edge, left_handed=left_handed)
    stage.GetRootLayer().Save()
    per_edge_sharp = sharp if per_edge else [2.0, 2.0, 2.0, 4.5, 10.0]
    obj = _equivalent_obj(tmp_path, per_edge_sharp)
    m = lisse.read(str(tmp_path / "cube.usda"))
    _assert_same(m, obj)
    assert m.scheme == "catmull-clark"


def test_unauthored_attributes_take_usds_defaults(tmp_path):
    stage = Usd.Stage.CreateNew(str(tmp_path / "plain.usda"))
    g = UsdGeom.Mesh.Define(stage, "/m")
    g.CreatePointsAttr(Vt.Vec3fArray([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]))
    g.CreateFaceVertexCountsAttr(Vt.IntArray([4]))
    g.CreateFaceVertexIndicesAttr(Vt.IntArray([0, 1, 2, 3]))
    stage.GetRootLayer().Save()
    # pxr's schema fallbacks, which the reference says differ from OBJ's and Sdc::Options()'s
    assert g.GetInterpolateBoundaryAttr().Get() == "edgeAndCorner"
    assert g.GetFaceVaryingLinearInterpolationAttr().Get() == "cornersPlus1"
    assert g.GetSubdivisionSchemeAttr().Get() == "catmullClark"
    assert g.GetTriangleSubdivisionRuleAttr().Get() == "catmullClark"
    m = lisse.read(str(tmp_path / "plain.usda"))
    assert (m.scheme, m.boundary, m.fvar_interpolation, m.triangle_rule) == \
        ("catmull-clark", "edge-and-corner", "corners-plus1", "catmull-clark")
    assert m.crease_method is None and not m.has_sharpness and m.uv is None


def test_subdividing_usd_equals_subdividing_obj_with_the_options_spelled_out(tmp_path):
    stage = Usd.Stage.CreateNew(str(tmp_path / "cube.usda"))
    _author_cube(stage, "/World/Cube", per_edge=True, left_handed=True)
    stage.GetRootLayer().Save()
    usd_mesh = lisse.read(str(tmp_path / "cube.usda"))
    plain = _equivalent_obj(tmp_path, [1.0, 2.0, 3.0, 4.5, 10.0], tags=False)
    assert plain.boundary is None
    a = lisse.subdivide(usd_mesh, levels=3)
    b = lisse.subdivide(plain, "catmull-clark", levels=3, boundary="edge-only",
                        triangle_rule="smooth", crease_method="uniform")
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.face_vertices, b.face_vertices)
    np.testing.assert_array_equal(a.edge_sharpness, b.edge_sharpness)
    np.testing.assert_array_equal(a.holes, b.holes)
    # and through the command line, USD on both sides against OBJ with the options as flags
    assert main(["subdivide", str(tmp_path / "cube.usda"), "-o", str(tmp_path / "r.usdc"),
                 "--levels", "2"]) == 0
    assert main(["subdivide", str(tmp_path / "cube_plain.obj"), "-o", str(tmp_path / "r.obj"),
                 "--levels", "2", "--boundary", "edge-only", "--triangle-rule", "smooth"]) == 0
    ru, ro = lisse.read(str(tmp_path / "r.usdc")), lisse.read(str(tmp_path / "r.obj"))
    np.testing.assert_array_equal(ru.face_vertices, ro.face_vertices)
    np.testing.assert_allclose(ru.points, ro.points, rtol=0, atol=1e-6)  # float32 vs %.17g text


def _max_deviation_over_corpus(levels=1):
    """max over the corpus of |subdivide(USD-read) - subdivide(OBJ-read)| / bounding diagonal,
    and the bound float32 storage allows (subdivision weights are convex: the deviation of the
    refined points cannot exceed that of the input points)."""
    import tempfile
    from pathlib import Path

    worst = []
    with tempfile.TemporaryDirectory() as d, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for path in HALF_EDGE_SHAPES:
            obj = read_quiet(path)
            obj.scheme = scheme_of(path)
            out = Path(d) / (path.stem + ".usda")
            lisse.write(str(out), obj)
            usd = lisse.read(str(out))
            a = lisse.subdivide(usd, usd.scheme, levels)
            b = lisse.subdivide(obj, usd.scheme, levels, boundary=usd.boundary,
                                crease_method=usd.crease_method, triangle_rule=usd.triangle_rule)
            np.testing.assert_array_equal(a.face_vertices, b.face_vertices)
            np.testing.assert_allclose(a.edge_sharpness, b.edge_sharpness, rtol=0, atol=1e-6)
            p = np.asarray(obj.points)
            diag = float(np.linalg.norm(p.max(0) - p.min(0)))
            dev = float(np.abs(np.asarray(a.points) - np.asarray(b.points)).max())
            bound = float(np.abs(np.asarray(usd.points) - p).max())
            worst.append((dev / diag, dev, bound * (1 + 1e-9) + 1e-15, path.stem))
    return worst


def test_every_corpus_shape_subdivides_the_same_from_usd_and_from_obj():
    rows = _max_deviation_over_corpus(levels=1)
    for rel, dev, bound, name in rows:
        assert dev <= bound, (name, dev, bound)
    rel, _, _, name = max(rows)
    print(f"\nlargest USD-vs-OBJ deviation after 1 level: {rel:.3g} of the diagonal ({name})")
    assert rel < 1e-6


def test_refined_mesh_written_to_usd_opens_in_pxr_with_the_right_counts(tmp_path):
    m = lisse.shapes.creased_cube(2.5)
    holes = np.zeros(m.n_faces, bool)
    holes[0] = True
    m.holes = holes
    r = lisse.subdivide(m, levels=2)
    for name in ("r.usdc", "r.usda", "r.usd"):
        lisse.write(str(tmp_path / name), r)
        stage = Usd.Stage.Open(str(tmp_path / name))
        prims = [p for p in stage.Traverse() if p.IsA(UsdGeom.Mesh)]
        assert len(prims) == 1
        g = UsdGeom.Mesh(prims[0])
        counts = np.asarray(g.GetFaceVertexCountsAttr().Get())
        indices = np.asarray(g.GetFaceVertexIndicesAttr().Get())
        assert len(g.GetPointsAttr().Get()) == r.n_vertices
        assert counts.size == r.n_faces and counts.sum() == indices.size == r.face_vertices.size
        assert len(g.GetHoleIndicesAttr().Get()) == int(np.asarray(r.holes).sum()) > 0
        lengths = np.asarray(g.GetCreaseLengthsAttr().Get())
        assert int((lengths - 1).sum()) == int((np.asarray(r.edge_sharpness) > 0).sum()) > 0
        assert UsdGeom.Mesh.ValidateTopology(Vt.IntArray(indices.tolist()),
                                             Vt.IntArray(counts.tolist()), r.n_vertices)[0]
    assert (tmp_path / "r.usdc").read_bytes()[:8] == b"PXR-USDC"
    assert (tmp_path / "r.usda").read_text().startswith("#usda")


def test_creases_are_written_as_chains(tmp_path):
    ring = lisse.shapes.torus(crease_ring=3.0)  # one closed loop of 16 edges
    lisse.write(str(tmp_path / "t.usda"), ring)
    stage = Usd.Stage.Open(str(tmp_path / "t.usda"))
    g = UsdGeom.Mesh(stage.GetPrimAtPath("/mesh"))
    assert list(g.GetCreaseLengthsAttr().Get()) == [17]
    indices = list(g.GetCreaseIndicesAttr().Get())
    assert indices[0] == indices[-1] and list(g.GetCreaseSharpnessesAttr().Get()) == [3.0]
    m = lisse.shapes.grid(3, 1)
    m.set_edge_sharpness([[1, 5], [5, 6], [6, 7], [7, 3]], [2, 2, 1, 1])  # two chains of two sharpnesses
    indices, lengths, sharpness = m.crease_chains()
    assert lengths.tolist() == [3, 3] and sharpness.tolist() == [2.0, 1.0]
    assert indices.tolist() == [1, 5, 6, 3, 7, 6]  # each from its open end, lowest vertex first
    lisse.write(str(tmp_path / "g.usda"), m)
    back = lisse.read(str(tmp_path / "g.usda"))
    np.testing.assert_array_equal(back.edge_sharpness, m.edge_sharpness)


# ---- several meshes, time, transforms, writing into a stage ---------------------------------------

def _two_meshes(path):
    stage = Usd.Stage.CreateNew(str(path))
    _author_cube(stage, "/World/Body", per_edge=False, left_handed=False)
    xf = UsdGeom.Xform.Define(stage, "/World/Moved")
    xf.AddTranslateOp().Set((10.0, 0.0, 0.0))
    _author_cube(stage, "/World/Moved/Lid", per_edge=False, left_handed=False)
    stage.GetRootLayer().Save()


def test_several_meshes_need_a_prim(tmp_path):
    path = tmp_path / "two.usda"
    _two_meshes(path)
    with pytest.raises(ValueError, match="/World/Body.*/World/Moved/Lid"):
        lisse.read(str(path))
    found = dict(lisse.usd.meshes(str(path)))
    assert list(found) == ["/World/Body", "/World/Moved/Lid"]
    lid = lisse.usd.read(str(path), prim="/World/Moved/Lid")
    np.testing.assert_array_equal(lid.points, found["/World/Moved/Lid"].points)
    world = lisse.usd.read(str(path), prim="/World/Moved/Lid", world_space=True)
    np.testing.assert_array_equal(world.points, np.asarray(lid.points) + [10, 0, 0])
    with pytest.raises(ValueError, match="no UsdGeomMesh at /World/Moved"):
        lisse.usd.read(str(path), prim="/World/Moved")


def test_a_mirroring_transform_reverses_the_faces(tmp_path):
    stage = Usd.Stage.CreateNew(str(tmp_path / "mirror.usda"))
    xf = UsdGeom.Xform.Define(stage, "/M")
    xf.AddScaleOp().Set((-1.0, 1.0, 1.0))
    _author_cube(stage, "/M/cube", per_edge=False, left_handed=False)
    stage.GetRootLayer().Save()
    local = lisse.usd.read(str(tmp_path / "mirror.usda"))
    world = lisse.usd.read(str(tmp_path / "mirror.usda"), world_space=True)
    np.testing.assert_array_equal(world.points, np.asarray(local.points) * [-1, 1, 1])
    expected = [v for f in CUBE_FACES for v in _reverse_keep_first(f)]
    np.testing.assert_array_equal(world.face_vertices, expected)
    # still outward: the signed volume of the mirrored cube is that of the original
    def volume(m):
        p, f = np.asarray(m.points), np.asarray(lisse.triangulate(m))
        return np.einsum("ij,ij->i", p[f[:, 0]], np.cross(p[f[:, 1]], p[f[:, 2]])).sum() / 6
    assert volume(world) == pytest.approx(volume(local)) and volume(local) != 0


def test_time_samples(tmp_path):
    stage = Usd.Stage.CreateNew(str(tmp_path / "anim.usda"))
    g, _ = _author_cube(stage, "/c", per_edge=False, left_handed=False)
    pts = g.GetPointsAttr()
    pts.Set(Vt.Vec3fArray([(x, y, z) for x, y, z in CUBE_POINTS]), 1.0)
    pts.Set(Vt.Vec3fArray([(2 * x, y, z) for x, y, z in CUBE_POINTS]), 2.0)
    stage.GetRootLayer().Save()
    a = lisse.usd.read(str(tmp_path / "anim.usda"), time=1)
    b = lisse.usd.read(str(tmp_path / "anim.usda"), time=2)
    np.testing.assert_array_equal(np.asarray(b.points)[:, 0], 2 * np.asarray(a.points)[:, 0])


def test_write_adds_to_a_stage_and_to_a_file(tmp_path):
    cube, ico = lisse.shapes.cube(), lisse.shapes.icosahedron()
    stage = Usd.Stage.CreateInMemory()
    lisse.usd.write(stage, "/A/cube", cube)
    assert stage.GetPrimAtPath("/A/cube").IsA(UsdGeom.Mesh)
    path = tmp_path / "lib.usdc"
    lisse.usd.write(str(path), "/cube", cube)
    normals = np.asarray(ico.points) / np.linalg.norm(ico.points, axis=1, keepdims=True)
    lisse.usd.write(str(path), "/ico", ico, normals=normals)  # added to the existing file
    found = dict(lisse.usd.meshes(str(path)))
    assert sorted(found) == ["/cube", "/ico"]
    stage = Usd.Stage.Open(str(path))
    g = UsdGeom.Mesh(stage.GetPrimAtPath("/ico"))
    np.testing.assert_allclose(np.asarray(g.GetNormalsAttr().Get()), normals, atol=1e-7)
    assert g.GetNormalsInterpolation() == UsdGeom.Tokens.vertex
    with pytest.raises(ValueError, match="prim_path"):
        lisse.usd.write(str(path), "no slash", cube)
    with pytest.raises(ValueError, match="normals"):
        lisse.usd.write(str(path), "/n", cube, normals=np.zeros((3, 3)))


def test_chaikin_warns_and_reads_back(tmp_path):
    m = lisse.shapes.creased_cube(2.5)
    m.crease_method = "chaikin"
    with pytest.warns(UserWarning, match="no crease method"):
        lisse.write(str(tmp_path / "c.usda"), m)
    assert "lisse:creaseMethod" in (tmp_path / "c.usda").read_text()
    assert lisse.read(str(tmp_path / "c.usda")).crease_method == "chaikin"


def test_convert_accepts_usd_on_either_side(tmp_path):
    src = [p for p in HALF_EDGE_SHAPES if p.stem == "catmark_hole_test1"][0]
    assert main(["convert", str(src), str(tmp_path / "h.usda")]) == 0
    assert main(["convert", str(tmp_path / "h.usda"), str(tmp_path / "h.obj")]) == 0
    a, b = read_quiet(src), lisse.read(str(tmp_path / "h.obj"))
    np.testing.assert_array_equal(b.face_vertices, a.face_vertices)
    np.testing.assert_array_equal(b.holes, a.holes)
    np.testing.assert_allclose(b.points, a.points, rtol=0, atol=1e-6)


# ---- bad USD ---------------------------------------------------------------------------------------

def _bad(tmp_path, edit):
    stage = Usd.Stage.CreateNew(str(tmp_path / "bad.usda"))
    g, _ = _author_cube(stage, "/B", per_edge=False, left_handed=False)
    edit(g)
    stage.GetRootLayer().Save()
    return str(tmp_path / "bad.usda")


@pytest.mark.parametrize("edit, message", [
    (lambda g: g.GetCreaseSharpnessesAttr().Set(Vt.FloatArray([1.0, 2.0])),
     r"bad.usda:/B: creaseSharpnesses has 2 values; expected one per crease \(3\) or one per crease edge \(5\)"),
    (lambda g: g.GetCreaseIndicesAttr().Set(Vt.IntArray([4, 5, 6, 7, 0, 44, 2, 6])),
     r"creaseIndices\[5\] = 44 is outside the 8 points"),
    (lambda g: g.GetCreaseLengthsAttr().Set(Vt.IntArray([4, 2, 1])),
     r"creaseLengths\[2\] = 1: a crease needs at least 2 vertices"),
    (lambda g: g.GetCreaseIndicesAttr().Set(Vt.IntArray([4, 5, 6, 7, 0, 6, 2, 6])),
     r"creaseIndices: vertices 0 and 6 \(crease edge 3\) are not joined by an edge"),
    (lambda g: g.GetCreaseSharpnessesAttr().Set(Vt.FloatArray([1.0, -2.0, 3.0])),
     r"creaseSharpnesses\[1\] = -2.0: a sharpness must be finite"),
    (lambda g: g.GetHoleIndicesAttr().Set(Vt.IntArray([1, 6])),
     r"holeIndices\[1\] = 6 is outside the 6 faces"),
    (lambda g: g.GetCornerIndicesAttr().Set(Vt.IntArray([3, 8])),
     r"cornerIndices\[1\] = 8 is outside the 8 points"),
    (lambda g: g.GetCornerSharpnessesAttr().Set(Vt.FloatArray([])),
     r"cornerSharpnesses has 0 values for 1 cornerIndices"),
    (lambda g: g.GetFaceVertexCountsAttr().Set(Vt.IntArray([4, 4, 4, 4, 4, 3])),
     r"faceVertexCounts sum to 23 but faceVertexIndices has 24 entries"),
    (lambda g: g.GetFaceVertexCountsAttr().Set(Vt.IntArray([4, 4, 4, 4, 4, 2, 2])),
     r"faceVertexCounts\[5\] = 2: a face needs at least 3 vertices"),
    (lambda g: g.GetFaceVertexIndicesAttr().Set(Vt.IntArray([0, 3, 2, 9] + [0] * 20)),
     r"faceVertexIndices\[3\] = 9 is outside the 8 points"),
    (lambda g: g.GetInterpolateBoundaryAttr().Set("everywhere"),
     r"interpolateBoundary: unknown value 'everywhere'"),
    (lambda g: UsdGeom.PrimvarsAPI(g.GetPrim()).GetPrimvar("st").SetIndices(Vt.IntArray([0, 9] + [0] * 22)),
     r"primvars:st:indices\[1\] = 9 is outside the 5 st values"),
])
def test_bad_usd_names_attribute_and_element(tmp_path, edit, message):
    path = _bad(tmp_path, edit)
    with pytest.raises(ValueError, match=message):
        lisse.read(path)


def test_non_numeric_st_is_named(tmp_path):
    def edit(g):
        pv = UsdGeom.PrimvarsAPI(g.GetPrim())
        pv.RemovePrimvar("st")
        pv.CreatePrimvar("st", Sdf.ValueTypeNames.StringArray, UsdGeom.Tokens.constant).Set(["a"])
    with pytest.raises(ValueError, match="primvars:st: expected numeric values"):
        lisse.read(_bad(tmp_path, edit))


def test_unreadable_usd_is_an_os_error(tmp_path):
    (tmp_path / "junk.usda").write_text("#usda 1.0\n def Mesh \"m\" { int[] = \n")
    with pytest.raises(OSError, match="junk.usda"):
        lisse.read(str(tmp_path / "junk.usda"))
    with pytest.raises(FileNotFoundError, match="missing.usdc"):
        lisse.read(str(tmp_path / "missing.usdc"))
    assert main(["info", str(tmp_path / "junk.usda")]) == 1

"""Non-manifold meshes held as OpenSubdiv takes them (issue 16, the Mesh side): generated cages
and the corpus's ten non-manifold shapes; non_manifold_edges/vertices, half-edge views that
refuse by name, split_non_manifold, round trips through every format."""
import warnings

import numpy as np
import pytest

import lisse
from conftest import CORPUS_FILES, NOT_HALF_EDGE, read_quiet


# --- generated cages: each with the non-manifold edges and vertices it has by construction -----
# (edges as vertex pairs, stated here from the construction, not computed by lisse)

def book(k, quads):
    """k pages around the spine (0, 1); pages alternate their orientation."""
    pts = [[0, 0, 0], [0, 0, 1]]
    faces = []
    for i in range(k):
        a = 2 * np.pi * i / k
        d = [np.cos(a), np.sin(a)]
        if quads:
            p0, p1 = len(pts), len(pts) + 1
            pts += [[d[0], d[1], 0], [d[0], d[1], 1]]
            faces.append([0, 1, p1, p0] if i % 2 else [1, 0, p0, p1])
        else:
            p = len(pts)
            pts.append([d[0], d[1], 0.5])
            faces.append([0, 1, p] if i % 2 else [1, 0, p])
    return np.array(pts, float), faces, {(0, 1)}, {0, 1}


def cube_faces(o):
    """A unit cube's outward quads on vertices o..o+7 (x fastest, then y, then z)."""
    v = lambda i, j, k: o + i + 2 * j + 4 * k
    return [[v(0, 0, 0), v(0, 1, 0), v(1, 1, 0), v(1, 0, 0)], [v(0, 0, 1), v(1, 0, 1), v(1, 1, 1), v(0, 1, 1)],
            [v(0, 0, 0), v(1, 0, 0), v(1, 0, 1), v(0, 0, 1)], [v(0, 1, 0), v(0, 1, 1), v(1, 1, 1), v(1, 1, 0)],
            [v(0, 0, 0), v(0, 0, 1), v(0, 1, 1), v(0, 1, 0)], [v(1, 0, 0), v(1, 1, 0), v(1, 1, 1), v(1, 0, 1)]]


def cube_points(offset):
    return [[offset[0] + i, offset[1] + j, offset[2] + k] for k in (0, 1) for j in (0, 1) for i in (0, 1)]


def two_cubes_at_a_vertex():
    """Cube B's vertex 0 is cube A's vertex 7: two solids sharing only a vertex."""
    pts = cube_points((0, 0, 0)) + cube_points((1, 1, 1))[1:]
    remap = [7] + list(range(8, 15))  # B's local vertex i -> global
    faces = cube_faces(0) + [[remap[i] for i in f] for f in cube_faces(0)]
    return np.array(pts, float), faces, set(), {7}


def two_tetrahedra_at_a_vertex():
    p = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [-1, 0, 0], [0, -1, 0], [0, 0, -1]]
    f = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3], [0, 5, 4], [0, 4, 6], [0, 6, 5], [4, 5, 6]]
    return np.array(p, float), f, set(), {0}


def box_with_inner_wall():
    """A 2x1x1 box (closed) with the wall x = 1 inside: the wall's four edges are in 3 faces."""
    idx = lambda i, j, k: i + 3 * j + 6 * k
    pts = [[i, j, k] for k in (0, 1) for j in (0, 1) for i in (0, 1, 2)]
    faces = []
    for i in (0, 1):
        faces += [[idx(i, 0, 0), idx(i, 1, 0), idx(i + 1, 1, 0), idx(i + 1, 0, 0)],  # bottom
                  [idx(i, 0, 1), idx(i + 1, 0, 1), idx(i + 1, 1, 1), idx(i, 1, 1)],  # top
                  [idx(i, 0, 0), idx(i + 1, 0, 0), idx(i + 1, 0, 1), idx(i, 0, 1)],  # front
                  [idx(i, 1, 0), idx(i, 1, 1), idx(i + 1, 1, 1), idx(i + 1, 1, 0)]]  # back
    faces += [[idx(0, 0, 0), idx(0, 0, 1), idx(0, 1, 1), idx(0, 1, 0)],  # x = 0
              [idx(2, 0, 0), idx(2, 1, 0), idx(2, 1, 1), idx(2, 0, 1)],  # x = 2
              [idx(1, 0, 0), idx(1, 1, 0), idx(1, 1, 1), idx(1, 0, 1)]]  # the wall
    wall = [idx(1, 0, 0), idx(1, 1, 0), idx(1, 1, 1), idx(1, 0, 1)]
    edges = {tuple(sorted((wall[i], wall[(i + 1) % 4]))) for i in range(4)}
    return np.array(pts, float), faces, edges, set(wall)


def cube_with_flap():
    """A closed cube with one extra quad hanging off its edge (0, 1)."""
    pts = cube_points((0, 0, 0)) + [[0, -1, -1], [1, -1, -1]]
    faces = cube_faces(0) + [[0, 1, 9, 8]]
    return np.array(pts, float), faces, {(0, 1)}, {0, 1}


def triangle_fans(wings):
    """`wings` triangles meeting only at vertex 0 (a bow tie for 2)."""
    pts = [[0, 0, 0]]
    faces = []
    for i in range(wings):
        a = 2 * np.pi * i / wings
        n = len(pts)
        pts += [[np.cos(a), np.sin(a), 0], [np.cos(a + 0.4), np.sin(a + 0.4), 0]]
        faces.append([0, n, n + 1])
    return np.array(pts, float), faces, set(), {0}


def quad_fans():
    """Two closed-ish fans of quads meeting at vertex 0: two 2x2 grids touching at a corner."""
    pts, faces = [[0, 0, 0]], []
    for s in (1, -1):
        base = len(pts)
        grid = {(0, 0): 0}
        for j in range(3):
            for i in range(3):
                if (i, j) != (0, 0):
                    grid[(i, j)] = len(pts)
                    pts.append([s * i, s * j, 0])
        for j in range(2):
            for i in range(2):
                faces.append([grid[(i, j)], grid[(i + 1, j)], grid[(i + 1, j + 1)], grid[(i, j + 1)]])
    return np.array(pts, float), faces, set(), {0}


CAGES = {f"book{k}_{'quads' if q else 'tris'}": (lambda k=k, q=q: book(k, q))
         for k in (3, 4, 5, 6) for q in (False, True)}
CAGES.update({"two_cubes_at_a_vertex": two_cubes_at_a_vertex,
              "two_tetrahedra_at_a_vertex": two_tetrahedra_at_a_vertex,
              "box_with_inner_wall": box_with_inner_wall, "cube_with_flap": cube_with_flap,
              "bow_tie": lambda: triangle_fans(2), "three_wings": lambda: triangle_fans(3),
              "quad_fans": quad_fans})


def cage(name, creases=True):
    """The cage as a Mesh, with creases across and along its non-manifold parts."""
    pts, faces, nm_edges, nm_verts = CAGES[name]()
    m = lisse.Mesh(pts, face_sizes=[len(f) for f in faces], face_vertices=np.concatenate(faces))
    if creases:
        pairs = sorted(nm_edges)[:1]  # along: a non-manifold edge
        # across: an edge leaving a non-manifold vertex that is not itself non-manifold
        v = min(nm_verts)
        f = next(f for f in faces if v in f)
        i = f.index(v)
        pairs.append((v, f[(i + 1) % len(f)]))
        m.set_edge_sharpness(np.array(pairs), [2.5] * len(pairs))
        m.set_vertex_sharpness([v], [1.5])
    return m, faces, nm_edges, nm_verts


def edge_pairs(m, ids):
    e = np.asarray(m.edges)[np.asarray(ids, int)]
    return {tuple(sorted(map(int, p))) for p in e}


@pytest.mark.parametrize("name", CAGES)
def test_cage_is_held_with_its_non_manifold_parts_named(name):
    m, faces, nm_edges, nm_verts = cage(name)
    assert m.n_faces == len(faces)
    np.testing.assert_array_equal(m.face_vertices, np.concatenate(faces))
    # one edge per unordered vertex pair (none of these cages has Far's duplicate edges)
    pairs = {tuple(sorted((f[i], f[(i + 1) % len(f)]))) for f in faces for i in range(len(f))}
    assert m.n_edges == len(pairs) and edge_pairs(m, range(m.n_edges)) == pairs
    assert edge_pairs(m, m.non_manifold_edges()) == nm_edges
    assert set(m.non_manifold_vertices().tolist()) == nm_verts
    assert not m.is_manifold
    # the sharpness set by vertex pair is on the edge joining them
    for a, b in [tuple(p) for p in np.asarray(m.edges)[np.asarray(m.edge_sharpness) > 0]]:
        assert m.edge_sharpness[m.find_edge(int(b), int(a))] == 2.5


@pytest.mark.parametrize("name", CAGES)
def test_half_edge_views_refuse_by_name_and_the_rest_works(name):
    m, faces, nm_edges, nm_verts = cage(name)
    if nm_edges:
        a, b = sorted(nm_edges)[0]
        pattern = rf"edge \(({a}, {b}|{b}, {a})\) is shared by \d+ faces"
    else:
        pattern = rf"vertex {min(nm_verts)}: its faces form several fans, one of them closed"
    closed_fan = nm_edges or name in ("two_cubes_at_a_vertex", "two_tetrahedra_at_a_vertex")
    if closed_fan:
        for view in ("halfedge_next", "halfedge_face", "boundary_loops", "face_adjacency", "genus"):
            with pytest.raises(lisse.TopologyError, match=pattern):
                getattr(m, view)
    else:  # open fans only (bow tie, wings, quad fans): a half-edge mesh holds these
        assert len(m.halfedge_next) == 2 * m.n_edges
        assert len(m.boundary_loops) == 1  # the fans' boundaries linked through the vertex
    # what does not need half-edges works on any connectivity
    assert m.euler_characteristic == len({v for f in faces for v in f}) - m.n_edges + m.n_faces
    uses = np.bincount(np.asarray(m.face_edges).ravel(), minlength=m.n_edges)
    assert m.is_closed == bool((uses != 1).all())
    assert len(m.valence) == m.n_vertices and m.n_components >= 1


@pytest.mark.parametrize("name", CAGES)
def test_split_non_manifold(name):
    m, faces, nm_edges, nm_verts = cage(name)
    holes = np.zeros(m.n_faces, bool)
    holes[-1] = True
    m.holes = holes
    out, vmap = m.split_non_manifold()
    assert out.is_manifold
    assert len(out.non_manifold_edges()) == 0 and len(out.non_manifold_vertices()) == 0
    assert len(out.halfedge_next) == 2 * out.n_edges  # the half-edge views build
    assert isinstance(out.boundary_loops, list) and isinstance(out.genus, int)
    # the same faces up to the map, points copied
    np.testing.assert_array_equal(out.face_sizes, m.face_sizes)
    np.testing.assert_array_equal(vmap[np.asarray(out.face_vertices)], m.face_vertices)
    np.testing.assert_array_equal(np.asarray(out.points), np.asarray(m.points)[vmap])
    # only the non-manifold vertices were duplicated; each original vertex keeps its index
    np.testing.assert_array_equal(vmap[:m.n_vertices], np.arange(m.n_vertices))
    assert set(vmap[m.n_vertices:].tolist()) <= nm_verts
    # tags carried over: each output edge has its original's sharpness, corners their vertex's
    es_in = np.asarray(m.edge_sharpness)
    for e, (a, b) in enumerate(np.asarray(out.edges)):
        assert out.edge_sharpness[e] == es_in[m.find_edge(int(vmap[a]), int(vmap[b]))]
    np.testing.assert_array_equal(out.vertex_sharpness, np.asarray(m.vertex_sharpness)[vmap])
    np.testing.assert_array_equal(out.holes, m.holes)
    # a manifold mesh comes back unchanged
    same, ident = out.split_non_manifold()
    np.testing.assert_array_equal(same.face_vertices, out.face_vertices)
    np.testing.assert_array_equal(ident, np.arange(out.n_vertices))


@pytest.mark.parametrize("name", sorted(NOT_HALF_EDGE))
def test_split_non_manifold_on_the_corpus_shapes(name):
    m = read_quiet([p for p in CORPUS_FILES if p.stem == name][0])
    out, vmap = m.split_non_manifold()
    assert out.is_manifold and len(out.halfedge_next) == 2 * out.n_edges
    np.testing.assert_array_equal(vmap[np.asarray(out.face_vertices)], m.face_vertices)
    np.testing.assert_array_equal(np.asarray(out.points), np.asarray(m.points)[vmap])


def test_split_handles_what_fans_alone_cannot():
    # A face running along a vertex pair twice, a degenerate corner, and a Moebius band (two
    # faces on one edge the same way, joined around both its ends): corners get own vertices.
    t = 2 * np.pi * np.arange(6) / 6
    p = np.array([[np.cos(a) * (1 + s * np.cos(a / 2)), np.sin(a) * (1 + s * np.cos(a / 2)),
                   s * np.sin(a / 2)] for a in t for s in (-0.3, 0.3)])
    strip = [[2 * i, 2 * i + 1, (2 * i + 3) % 12, (2 * i + 2) % 12] for i in range(5)]
    moebius = lisse.Mesh(p, strip + [[10, 11, 0, 1]])  # the last quad closes it with a twist
    for m in (moebius, lisse.Mesh(p[:4], [[0, 1, 2, 1]]), lisse.Mesh(p[:4], [[0, 1, 1, 2]])):
        assert not m.is_manifold
        out, vmap = m.split_non_manifold()
        assert out.is_manifold and len(out.halfedge_next) == 2 * out.n_edges
        np.testing.assert_array_equal(vmap[np.asarray(out.face_vertices)], m.face_vertices)


def test_far_makes_extra_edges_for_a_face_along_a_pair_twice():
    # Vtr's completeTopologyFromFaceVertices: a face meeting an edge it already uses gets a new
    # instance; a degenerate corner always a new edge.
    m = lisse.Mesh(np.eye(3), [[0, 1, 2, 1]])
    np.testing.assert_array_equal(m.edges, [[0, 1], [1, 2], [2, 1], [1, 0]])
    np.testing.assert_array_equal(m.non_manifold_edges(), [0, 1, 2, 3])
    assert m.find_edge(1, 0) == 0 and m.find_edge(2, 1) == 1  # the first, as Far's findEdge
    d = lisse.Mesh(np.eye(3), [[0, 1, 1, 2]])
    np.testing.assert_array_equal(d.edges, [[0, 1], [1, 1], [1, 2], [2, 0]])
    np.testing.assert_array_equal(d.non_manifold_edges(), [1])


# --- round trips through every format ---------------------------------------------------------

def _all_non_manifold():
    shapes = [(n, lambda n=n: cage(n)[0]) for n in CAGES]
    shapes += [(p.stem, lambda p=p: read_quiet(p)) for p in CORPUS_FILES if p.stem in NOT_HALF_EDGE]
    return shapes


NON_MANIFOLD = _all_non_manifold()


def _same_connectivity(a, b, points_exact=True):
    np.testing.assert_array_equal(b.face_sizes, a.face_sizes)
    np.testing.assert_array_equal(b.face_vertices, a.face_vertices)
    if points_exact:
        np.testing.assert_array_equal(b.points, a.points)
    else:
        np.testing.assert_allclose(b.points, a.points, rtol=0, atol=1e-6 * (1 + np.abs(a.points).max()))
    np.testing.assert_array_equal(b.edges, a.edges)
    np.testing.assert_array_equal(b.non_manifold_edges(), a.non_manifold_edges())
    np.testing.assert_array_equal(b.non_manifold_vertices(), a.non_manifold_vertices())


@pytest.mark.parametrize("name,make", NON_MANIFOLD, ids=[n for n, _ in NON_MANIFOLD])
def test_obj_round_trip_keeps_tags(name, make, tmp_path):
    m = make()
    lisse.write(str(tmp_path / "m.obj"), m)
    back = read_quiet(tmp_path / "m.obj")
    _same_connectivity(m, back)
    np.testing.assert_array_equal(back.edge_sharpness, m.edge_sharpness)
    np.testing.assert_array_equal(back.vertex_sharpness, m.vertex_sharpness)
    np.testing.assert_array_equal(back.holes, m.holes)


@pytest.mark.parametrize("ext,binary", [(".off", False), (".ply", False), (".ply", True)])
@pytest.mark.parametrize("name,make", NON_MANIFOLD, ids=[n for n, _ in NON_MANIFOLD])
def test_polygon_format_round_trip(name, make, ext, binary, tmp_path):
    m = make()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # OFF and PLY cannot store the creases, and say so
        lisse.write(str(tmp_path / f"m{ext}"), m, binary=binary)
    _same_connectivity(m, lisse.read(str(tmp_path / f"m{ext}")))


# STL holds triangles (quads are triangulated: a different mesh), so the triangle shapes.
TRIANGLE_SHAPES = [(n, make) for n, make in NON_MANIFOLD if make().is_triangle_mesh]


@pytest.mark.parametrize("binary", [False, True])
@pytest.mark.parametrize("name,make", TRIANGLE_SHAPES, ids=[n for n, _ in TRIANGLE_SHAPES])
def test_stl_round_trip_welds_back_the_same_triangles(name, make, binary, tmp_path):
    m = make()
    lisse.write(str(tmp_path / "m.stl"), m, binary=binary)
    back = lisse.read(str(tmp_path / "m.stl"))
    # The soup welds back exactly (distinct points stay distinct at float32 here).
    p_in, p_out = np.asarray(m.points, np.float32), np.asarray(back.points)
    used = np.unique(np.asarray(m.face_vertices))
    assert back.n_vertices == len(np.unique(p_in[used], axis=0))
    # Same triangles as point triples, and the same non-manifold parts as point sets.
    tri_in = p_in[np.asarray(m.faces)]
    tri_out = p_out[np.asarray(back.faces)]
    keep = np.array([len({tuple(q) for q in t}) == 3 for t in tri_in])  # STL drops collapsed
    np.testing.assert_allclose(tri_out, tri_in[keep], atol=0)
    key = lambda pts, ids: sorted(tuple(map(float, x))
                                  for x in np.asarray(pts, np.float32)[np.asarray(ids, int)])
    if keep.all():
        assert key(p_out, back.non_manifold_vertices()) == key(p_in, m.non_manifold_vertices())


@pytest.mark.parametrize("name,make", NON_MANIFOLD, ids=[n for n, _ in NON_MANIFOLD])
def test_usd_round_trip(name, make, tmp_path):
    pytest.importorskip("pxr")  # USD is optional: only where usd-core is installed
    m = make()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        lisse.write(str(tmp_path / "m.usda"), m)
    back = lisse.read(str(tmp_path / "m.usda"))
    _same_connectivity(m, back, points_exact=False)
    f32 = lambda a: np.asarray(a, np.float32).astype(np.float64)
    np.testing.assert_array_equal(back.edge_sharpness, f32(m.edge_sharpness))
    np.testing.assert_array_equal(back.vertex_sharpness, f32(m.vertex_sharpness))
    np.testing.assert_array_equal(back.holes, m.holes)


# --- other consumers on non-manifold input ----------------------------------------------------

def test_crease_by_angle_leaves_non_manifold_edges_alone():
    m, faces, nm_edges, _ = cage("cube_with_flap", creases=False)
    edges, corners = m.crease_by_angle(30)
    # the cube's 12 edges are at 90 degrees; (0, 1) also carries the flap (3 faces: no dihedral
    # angle) and the flap's other edges are boundary
    assert edges == 11
    sharp = edge_pairs(m, np.flatnonzero(np.asarray(m.edge_sharpness) > 0))
    cube_edges = {tuple(sorted((f[i], f[(i + 1) % 4]))) for f in cube_faces(0) for i in range(4)}
    assert sharp == cube_edges - nm_edges


def test_crease_chains_cover_sharp_non_manifold_edges_once():
    m, _, nm_edges, _ = cage("box_with_inner_wall", creases=False)
    ids = [m.find_edge(a, b) for a, b in sorted(nm_edges)]
    m.set_edge_sharpness(np.asarray(m.edges)[ids], [3.0] * len(ids))
    indices, lengths, sharpness = m.crease_chains()
    chained = []
    start = 0
    for n in lengths:
        run = indices[start:start + n]
        chained += [tuple(sorted((int(run[i]), int(run[i + 1])))) for i in range(n - 1)]
        start += n
    assert sorted(chained) == sorted(nm_edges) and set(sharpness.tolist()) == {3.0}


def test_welded_soup_keeps_its_non_manifold_edge():
    pts, faces, nm_edges, nm_verts = book(3, quads=False)
    m = lisse.from_soup(pts[np.array(faces)])
    assert m.n_faces == 3 and m.n_vertices == 5
    assert edge_pairs(m, m.non_manifold_edges()) == nm_edges  # the welder keeps first-seen order

"""lisse.Mesh: construction, numpy views, half-edges, topology queries, conversions, bad input."""
import numpy as np
import pytest

import lisse
from lisse import shapes


def check_half_edges(m):
    """The invariants of a half-edge structure, checked on the arrays Python sees."""
    nxt = np.asarray(m.halfedge_next)
    twin = np.asarray(m.halfedge_twin)
    org = np.asarray(m.halfedge_origin)
    face = np.asarray(m.halfedge_face)
    H = 2 * m.n_edges
    assert nxt.shape == twin.shape == org.shape == face.shape == (H,)
    assert np.array_equal(np.sort(nxt), np.arange(H))  # next is a permutation
    assert np.array_equal(twin[twin], np.arange(H))
    assert np.all(twin != np.arange(H))
    assert np.array_equal(org[nxt], org[twin])  # next leaves where h arrives
    inner = face >= 0
    assert np.array_equal(face[nxt][inner], face[inner])
    assert np.all(face[nxt][~inner] < 0)
    # edges: half-edge 2e runs along edges[e]
    e = np.asarray(m.edges)
    assert np.array_equal(org[0::2], e[:, 0]) and np.array_equal(org[1::2], e[:, 1])
    # vertex -> outgoing half-edge, face -> half-edge entering its first vertex
    vh = np.asarray(m.vertex_halfedge)
    used = vh >= 0
    assert np.array_equal(org[vh[used]], np.nonzero(used)[0])
    fh = np.asarray(m.face_halfedge)
    assert np.array_equal(face[fh], np.arange(m.n_faces))
    assert np.array_equal(org[twin[fh]], np.asarray(m.face_vertices)[np.asarray(m.face_offsets)[:-1]])


def test_construction_forms_agree():
    p = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0]], float)
    a = lisse.Mesh(p, [[0, 1, 2, 3], [1, 4, 2]])
    b = lisse.Mesh(p, face_sizes=[4, 3], face_vertices=[0, 1, 2, 3, 1, 4, 2])
    c = lisse.Mesh(p.tolist(), (np.array([0, 1, 2, 3]), (1, 4, 2)))
    for m in (a, b, c):
        assert m.n_vertices == 5 and m.n_faces == 2 and m.n_edges == 6
        assert m.points.dtype == np.float64 and m.face_vertices.dtype == np.int32
        np.testing.assert_array_equal(m.face_sizes, [4, 3])
    tri = lisse.Mesh(p[:3], np.array([[0, 1, 2]], dtype=np.uint8))
    assert tri.faces.shape == (1, 3) and tri.is_triangle_mesh


def test_views_are_read_only_and_points_assignable(cube):
    with pytest.raises(ValueError):
        cube.points[0, 0] = 5.0
    view = cube.points
    cube.points = np.asarray(cube.points) * 2
    assert view[0, 0] == cube.points[0, 0] == -1.0  # the old view sees the new values
    with pytest.raises(ValueError, match="expected 8 vertices"):
        cube.points = np.zeros((7, 3))


@pytest.mark.parametrize("make,chi,genus,closed,loops", [
    (lambda: shapes.cube(), 2, 0, True, 0),
    (lambda: shapes.torus(8, 6), 0, 1, True, 0),
    (lambda: shapes.grid(3, 2), 1, 0, False, 1),
    (lambda: shapes.icosahedron(), 2, 0, True, 0),
])
def test_topology_of_known_shapes(make, chi, genus, closed, loops):
    m = make()
    check_half_edges(m)
    assert m.euler_characteristic == chi
    assert m.genus == genus
    assert m.is_closed == closed
    assert len(m.boundary_loops) == loops
    assert m.is_manifold


def test_boundary_loop_and_valence_of_grid(grid):
    (loop,) = grid.boundary_loops
    assert len(loop) == 12
    on_boundary = set(loop.tolist())
    expected = {v for v in range(16) if v % 4 in (0, 3) or v // 4 in (0, 3)}
    assert on_boundary == expected
    val = np.asarray(grid.valence)
    assert val[0] == 2 and val[1] == 3 and val[5] == 4


def test_face_adjacency_against_brute_force():
    m = shapes.torus(6, 5)
    fv = np.asarray(m.faces)
    adj = np.asarray(m.face_adjacency)
    for f in range(m.n_faces):
        for i in range(4):
            a, b = fv[f, i], fv[f, (i + 1) % 4]
            others = [g for g in range(m.n_faces) if g != f and a in fv[g] and b in fv[g]
                      and any(fv[g, j] == b and fv[g, (j + 1) % 4] == a for j in range(4))]
            assert adj[f, i] == (others[0] if others else -1)


def test_triangle_adjacency_shape():
    m = shapes.icosahedron()
    adj = np.asarray(m.face_adjacency)
    assert adj.shape == (20, 3) and adj.min() >= 0


def test_quad_and_triangle_predicates(cube):
    assert cube.is_quad_mesh and not cube.is_triangle_mesh
    mixed = lisse.Mesh(np.eye(4, 3), [[0, 1, 2], [0, 2, 3]])
    assert mixed.is_triangle_mesh


def test_non_manifold_vertex_is_held():
    p = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [-1, 0, 0], [-1, -1, 0]], float)
    m = lisse.Mesh(p, [[0, 1, 2], [0, 3, 4]])
    assert not m.is_manifold
    check_half_edges(m)
    assert m.find_edge(0, 4) >= 0 and m.find_edge(1, 3) == -1


def test_sharpness_setters(cube):
    cube.set_edge_sharpness([[0, 2], [0, 1]], [1.5, 2.0])
    e = cube.find_edge(0, 2)
    assert cube.edge_sharpness[e] == 1.5
    cube.set_edge_sharpness([1, 3], 4.0)  # a single pair and a scalar
    assert cube.edge_sharpness[cube.find_edge(3, 1)] == 4.0
    cube.set_vertex_sharpness([7], 3.0)
    assert cube.vertex_sharpness[7] == 3.0
    holes = np.zeros(6, bool)
    holes[2] = True
    cube.holes = holes
    assert cube.holes.tolist() == holes.tolist()
    assert cube.has_sharpness
    with pytest.raises(ValueError, match="no edge joins vertices 0 and 7"):
        cube.set_edge_sharpness([[0, 7]], 1.0)
    with pytest.raises(ValueError, match="sharpness must be finite and >= 0"):
        cube.set_edge_sharpness([[0, 1]], -1.0)
    with pytest.raises(ValueError, match="finite"):
        cube.set_vertex_sharpness([0], np.nan)
    with pytest.raises(ValueError, match=r"expected shape \(12,\)"):
        cube.edge_sharpness = np.zeros(11)


def test_tags_are_validated(cube):
    cube.boundary = "edge-only"
    assert cube.boundary == "edge-only"
    with pytest.raises(ValueError, match="accepted: 'none', 'edge-only', 'edge-and-corner'"):
        cube.boundary = "sometimes"
    cube.boundary = None
    assert cube.boundary is None


def test_uv_round_trip(grid):
    uv = np.asarray(grid.points)[:, :2].copy()
    grid.set_uv(uv, grid.faces)
    np.testing.assert_array_equal(grid.uv, uv)
    np.testing.assert_array_equal(grid.uv_indices, grid.faces)
    with pytest.raises(ValueError, match="one per face corner"):
        grid.set_uv(uv, np.zeros(5, int))


def test_soup_round_trip(cube):
    soup, sizes = cube.to_soup()
    assert soup.shape == (6, 4, 3)
    welded = lisse.from_soup(soup)
    assert welded.n_vertices == 8 and welded.n_edges == 12 and welded.is_closed
    np.testing.assert_array_equal(np.asarray(welded.points)[np.asarray(welded.face_vertices)],
                                  soup.reshape(-1, 3))
    noisy = soup + np.random.default_rng(1).normal(scale=1e-9, size=soup.shape)
    assert lisse.from_soup(noisy).n_vertices == 24  # tolerance 0: nothing merges
    assert lisse.from_soup(noisy, tolerance=1e-6).n_vertices == 8


def test_trimesh_conversion(cube):
    import trimesh

    tm = cube.to_trimesh()
    assert isinstance(tm, trimesh.Trimesh)
    assert tm.faces.shape == (12, 3) and tm.is_watertight
    assert abs(tm.volume - 1.0) < 1e-12  # outward faces: positive unit volume
    back = lisse.Mesh.from_trimesh(tm)
    assert back.n_faces == 12 and back.is_closed


def test_pyvista_conversion(cube):
    import pyvista as pv  # a test dependency (third_party/requirements.txt)
    poly = cube.to_pyvista()
    assert isinstance(poly, pv.PolyData) and poly.n_cells == 6
    back = lisse.Mesh.from_pyvista(poly)
    np.testing.assert_array_equal(back.face_vertices, cube.face_vertices)
    # polygons of different sizes, given in VTK's legacy cell layout (size, indices...)
    pts = np.random.default_rng(2).normal(size=(7, 3))
    poly = pv.PolyData(pts, np.array([3, 0, 1, 2, 5, 2, 1, 3, 4, 5, 4, 5, 4, 6, 2]))
    back = lisse.Mesh.from_pyvista(poly)
    np.testing.assert_array_equal(back.face_sizes, [3, 5, 4])
    np.testing.assert_array_equal(back.face_vertices, [0, 1, 2, 2, 1, 3, 4, 5, 5, 4, 6, 2])
    np.testing.assert_array_equal(back.points, pts)


def test_copy_is_deep(cube):
    import copy

    c = copy.deepcopy(cube)
    c.set_edge_sharpness([[0, 1]], 3.0)
    assert cube.edge_sharpness.max() == 0 and c.edge_sharpness.max() == 3.0


# --- bad input: each gets a clear exception naming what is wrong ---------------------------

P4 = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)


@pytest.mark.parametrize("points,faces,exc,match", [
    (np.zeros((4, 2)), [[0, 1, 2]], ValueError, r"points: expected shape \(V, 3\)"),
    ([[0, 0, np.nan], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], ValueError, "vertex 0 has a non-finite"),
    ([[0, 0, np.inf], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], ValueError, "non-finite"),
    (P4, [[0, 1, 4]], ValueError, r"face 0 uses vertex 4, out of range \[0, 4\)"),
    (P4, [[0, -1, 2]], ValueError, "negative index -1"),
    (P4, [[0, 1]], ValueError, "face 0 has 2 vertices; at least 3 needed"),
    (P4, [[0.5, 1, 2]], ValueError, "non-integral"),
    (P4, [["a", "b", "c"]], ValueError, "integer"),
    (P4, np.zeros((2, 3, 1), int), ValueError, r"faces: expected shape \(F, k\)"),
    ([["x", 0, 0]], [[0, 0, 0]], ValueError, "numeric"),
])
def test_bad_input(points, faces, exc, match):
    with pytest.raises(exc, match=match):
        lisse.Mesh(points, faces)


@pytest.mark.parametrize("points,faces,match", [
    (P4, [[0, 1, 1]], "face 0 repeats vertex 1"),
    (P4, [[0, 1, 2], [0, 1, 3]], r"faces 0, 1 both run along edge \(0, 1\) in the same direction"),
    (np.vstack([P4, [[0, 0, 1]]]), [[0, 1, 2], [1, 0, 3], [0, 1, 4]],
     r"edge \(0, 1\) is shared by 3 faces \(0, 1, 2\)"),
])
def test_non_manifold_is_held_and_half_edges_refuse_when_asked(points, faces, match):
    # What a half-edge mesh cannot hold is still a Mesh (OpenSubdiv takes it); the half-edge
    # views raise naming the element, only when asked for.
    m = lisse.Mesh(points, faces)
    assert m.n_faces == len(faces) and not m.is_manifold
    for view in ("halfedge_next", "halfedge_origin", "halfedge_face", "vertex_halfedge",
                 "face_halfedge", "boundary_loops", "face_adjacency", "genus"):
        with pytest.raises(lisse.TopologyError, match=match):
            getattr(m, view)


def test_topology_error_is_a_value_error():
    assert issubclass(lisse.TopologyError, ValueError)


def test_csr_mismatch():
    with pytest.raises(ValueError, match="sum"):
        lisse.Mesh(P4, face_sizes=[3, 3], face_vertices=[0, 1, 2])
    with pytest.raises(ValueError, match="either faces or"):
        lisse.Mesh(P4, [[0, 1, 2]], face_sizes=[3], face_vertices=[0, 1, 2])
    with pytest.raises(ValueError, match="missing"):
        lisse.Mesh(P4)

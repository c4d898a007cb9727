"""Mesh.crease_by_angle: sharp edges from dihedral angles (cube, cylinder rims, torus, noisy
sphere), cross-checked against trimesh's face adjacency angles; and `lisse subdivide
--crease-angle`."""
from __future__ import annotations

import numpy as np
import pytest

import lisse
from lisse import shapes
from lisse.cli import main


def sharp_edges(m):
    e = np.asarray(m.edges)[np.asarray(m.edge_sharpness) > 0]
    return {tuple(sorted(map(int, p))) for p in e}


def test_cube_all_twelve_edges_and_eight_corners():
    m = shapes.cube()
    assert m.crease_by_angle(30) == (12, 8)
    np.testing.assert_array_equal(m.edge_sharpness, np.full(12, 10.0))
    np.testing.assert_array_equal(m.vertex_sharpness, np.full(8, 10.0))
    m2 = shapes.cube()
    assert m2.crease_by_angle(89.9, 3.0, corners=2.0) == (12, 8)
    assert set(np.asarray(m2.edge_sharpness)) == {3.0} and set(np.asarray(m2.vertex_sharpness)) == {2.0}
    assert shapes.cube().crease_by_angle(90.0) == (0, 0)  # strictly above the threshold
    m3 = shapes.cube()
    assert m3.crease_by_angle(30, corners=False) == (12, 0)
    assert not np.asarray(m3.vertex_sharpness).any()


def test_cylinder_rims_only():
    m = shapes.revolution([(0, 0), (1, 0), (1, 0.5), (1, 1), (0, 1)], segments=16)
    edges, corners = m.crease_by_angle(30)
    p = np.asarray(m.points)
    r = np.hypot(p[:, 0], p[:, 1])
    on_rim = np.isclose(r, 1) & (np.isclose(p[:, 2], 0) | np.isclose(p[:, 2], 1))
    e = np.asarray(m.edges)
    rims = {tuple(sorted(map(int, x))) for x in e[on_rim[e[:, 0]] & on_rim[e[:, 1]]
                                                  & np.isclose(p[e[:, 0], 2], p[e[:, 1], 2])]}
    assert len(rims) == 32 and sharp_edges(m) == rims
    assert (edges, corners) == (32, 0)  # closed loops: no crease ends, no junctions


def test_torus_and_noisy_sphere_have_none():
    t = shapes.torus()
    assert t.crease_by_angle(30) == (0, 0) and not t.has_sharpness
    s = lisse.icosphere(3)
    rng = np.random.default_rng(7)
    p = np.asarray(s.points)
    s.points = p * (1 + 0.01 * rng.standard_normal((len(p), 1)))  # a scanned-like sphere
    assert s.crease_by_angle(30) == (0, 0)


def test_angles_match_trimesh_on_a_noisy_sphere():
    import trimesh
    s = lisse.icosphere(2)
    rng = np.random.default_rng(3)
    p = np.asarray(s.points) * (1 + 0.05 * rng.standard_normal((s.n_vertices, 1)))
    s.points = p
    tm = trimesh.Trimesh(p, np.asarray(s.faces), process=False)
    angles = np.degrees(tm.face_adjacency_angles)
    for threshold in (5.0, 15.0, 25.0):
        expected = {tuple(sorted(map(int, e))) for e in tm.face_adjacency_edges[angles > threshold]}
        m = lisse.Mesh(p, np.asarray(s.faces))
        assert m.crease_by_angle(threshold)[0] == len(expected) > 0
        assert sharp_edges(m) == expected


def test_fold_ends_get_corners_and_boundary_is_untouched():
    g = shapes.grid(2, 2, size=2.0)  # 3 x 3 vertices, 4 quads, x and y in [0, 2]
    p = np.asarray(g.points).copy()
    p[:, 2] = np.abs(p[:, 0] - 1.0)  # a V fold along x = 1 (90 degrees between the halves)
    g.points = p
    assert g.crease_by_angle(45) == (2, 2)  # two fold edges; both chain ends on the boundary
    fold = {tuple(sorted(map(int, e))) for e in np.asarray(g.edges)
            if np.isclose(p[e[0], 0], 1) and np.isclose(p[e[1], 0], 1)}
    assert sharp_edges(g) == fold
    ends = np.flatnonzero(np.asarray(g.vertex_sharpness))
    assert set(p[ends, 1]) == {0.0, 2.0}


def test_keep_existing():
    m = shapes.creased_cube(2.5)
    before = np.asarray(m.edge_sharpness).copy()
    m.crease_by_angle(30, 1.0)  # keeps the larger existing values
    np.testing.assert_array_equal(m.edge_sharpness, np.maximum(before, 1.0))
    m2 = shapes.torus(crease_ring=3.0)
    assert m2.has_sharpness
    m2.crease_by_angle(30, keep_existing=False)
    assert not m2.has_sharpness


@pytest.mark.parametrize("kwargs, message", [
    ({"degrees": -1}, "degrees"), ({"degrees": 180}, "degrees"), ({"degrees": float("nan")}, "degrees"),
    ({"degrees": 30, "sharpness": -1}, "sharpness"), ({"degrees": 30, "corners": "yes"}, "corners"),
    ({"degrees": 30, "corners": -2.0}, "corners"),
])
def test_bad_arguments(kwargs, message):
    with pytest.raises(ValueError, match=message):
        shapes.cube().crease_by_angle(**kwargs)


def test_cli_crease_angle(tmp_path):
    lisse.write(str(tmp_path / "cube.obj"), shapes.cube())
    assert main(["subdivide", str(tmp_path / "cube.obj"), "-o", str(tmp_path / "r.obj"),
                 "--levels", "2", "--crease-angle", "30"]) == 0
    m = shapes.cube()
    m.crease_by_angle(30)
    expected = lisse.subdivide(m, levels=2)
    got = lisse.read(str(tmp_path / "r.obj"))
    np.testing.assert_allclose(got.points, expected.points, rtol=0, atol=1e-12)
    # infinitely sharp edges and corners keep the refined cube a cube
    np.testing.assert_allclose(np.abs(np.asarray(got.points)).max(axis=1), 0.5, atol=1e-12)

"""Objects that travel: Mesh, SubdivisionSurface, implicit.Function and the curve and surface
classes pickle and copy (copy.copy, copy.deepcopy) to equal objects, and go through a process
pool with the same results as in this process."""
from __future__ import annotations

import copy
import multiprocessing
import pickle
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

import lisse
from conftest import CORPUS, read_quiet
from lisse import curves, surfaces
from lisse.implicit import Function

COPIES = {"pickle": lambda x: pickle.loads(pickle.dumps(x)), "copy": copy.copy,
          "deepcopy": copy.deepcopy}


def assert_meshes_equal(a, b):
    for name in ("points", "face_sizes", "face_vertices", "edges", "face_edges", "edge_sharpness",
                 "vertex_sharpness", "holes", "halfedge_next", "halfedge_origin", "halfedge_face"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    for name in ("boundary", "crease_method", "triangle_rule", "fvar_interpolation", "scheme",
                 "unknown_tags"):
        assert getattr(a, name) == getattr(b, name), name
    if a.uv is None:
        assert b.uv is None
    else:
        np.testing.assert_array_equal(a.uv, b.uv)
        np.testing.assert_array_equal(a.uv_indices, b.uv_indices)


def _meshes():
    tagged = read_quiet(CORPUS / "catmark_hole_test1.obj")  # holes, creases, tags
    uv = read_quiet(CORPUS / "catmark_fvar_bound0.obj")  # face-varying uvs
    uv.scheme = "catmull-clark"
    refined = lisse.subdivide(lisse.shapes.creased_cube(2.5), levels=2)  # the kernel's edge order
    return {"tagged": tagged, "uv": uv, "refined": refined, "empty": lisse.Mesh(np.zeros((0, 3)), [])}


@pytest.mark.parametrize("how", list(COPIES))
@pytest.mark.parametrize("name", ["tagged", "uv", "refined", "empty"])
def test_mesh_copies_are_equal(name, how):
    m = _meshes()[name]
    c = COPIES[how](m)
    assert c is not m
    assert_meshes_equal(m, c)


def test_refined_mesh_keeps_its_edge_numbering():
    r = _meshes()["refined"]
    plain = lisse.Mesh(r.points, face_sizes=r.face_sizes, face_vertices=r.face_vertices)
    assert not np.array_equal(plain.edges, r.edges)  # so the state has to carry the numbering
    back = pickle.loads(pickle.dumps(r))
    np.testing.assert_array_equal(back.edges, r.edges)
    np.testing.assert_array_equal(lisse.subdivide(back, levels=1).points,
                                  lisse.subdivide(r, levels=1).points)


def test_a_tampered_state_is_refused():
    m = lisse.shapes.cube()
    state = m.__getstate__()
    bad = list(state)
    bad[4] = np.roll(np.asarray(state[4]), 1)  # face edges that do not join their corners
    with pytest.raises(ValueError, match="face_edges: corner"):
        lisse.Mesh.__new__(lisse.Mesh).__setstate__(tuple(bad))
    bad = list(state)
    bad[2] = np.asarray(state[2]) + 100
    with pytest.raises(ValueError):
        lisse.Mesh.__new__(lisse.Mesh).__setstate__(tuple(bad))


def _curves_and_surfaces():
    bs = curves.BSpline([[0, 0], [1, 2], [3, 1], [4, 3]], [0, 0, 0, 0.5, 1, 1, 1], 2)
    nurbs = curves.BSpline([[1, 0], [1, 1], [0, 1]], [0, 0, 0, 1, 1, 1], 2, weights=[1, 2 ** -0.5, 1])
    bez = curves.Bezier([[0, 0, 0], [1, 2, 0], [2, 0, 1]], weights=[1, 3, 1])
    line0 = curves.Bezier([[0, 0, 0], [1, 0, 0]])
    line1 = curves.Bezier([[0, 1, 0], [1, 1, 1]])
    side0 = curves.Bezier([[0, 0, 0], [0, 1, 0]])
    side1 = curves.Bezier([[1, 0, 0], [1, 1, 1]])
    grid = np.stack(np.meshgrid(np.arange(4.0), np.arange(3.0), indexing="ij"), -1)
    patch_cp = np.concatenate([grid, np.sin(grid[..., :1])], -1)
    return {
        "bspline": bs, "nurbs": nurbs, "bezier": bez,
        "bspline_surface": surfaces.BSplineSurface(patch_cp, [0, 0, 0, 0.5, 1, 1, 1], [0, 0, 0, 1, 1, 1], 2, 2),
        "bezier_patch": surfaces.BezierPatch(patch_cp),
        "bezier_triangle": surfaces.BezierTriangle([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 1], [0.5, 0.5, 2], [1, 2, 0]]),
        "coons": surfaces.CoonsPatch(line0, line1, side0, side1),
        "ruled": surfaces.RuledSurface(line0, line1),
        "revolution": surfaces.RevolutionSurface(curves.Bezier([[1, 0], [2, 1], [1, 2]])),
    }


def _values(obj):
    t = np.linspace(0.1, 0.9, 7)
    if isinstance(obj, (curves.Bezier, curves.BSpline)):
        return obj.evaluate(t)
    if isinstance(obj, surfaces.BezierTriangle):
        return obj.evaluate(t * 0.5, t * 0.4)
    return obj.evaluate(t, t[::-1])


@pytest.mark.parametrize("how", list(COPIES))
@pytest.mark.parametrize("name", list(_curves_and_surfaces()))
def test_curves_and_surfaces_copy_to_equal_objects(name, how):
    obj = _curves_and_surfaces()[name]
    c = COPIES[how](obj)
    assert type(c) is type(obj) and c is not obj
    np.testing.assert_array_equal(_values(c), _values(obj))
    for attr in ("control_points", "weights", "knots", "degree", "domain"):
        if getattr(obj, attr, None) is not None:
            np.testing.assert_array_equal(getattr(c, attr), getattr(obj, attr), err_msg=attr)
        elif hasattr(obj, attr):
            assert getattr(c, attr) is None


@pytest.mark.parametrize("how", list(COPIES))
def test_function_and_subdivision_surface_copy(how):
    x, y = lisse.implicit.variables("xy")
    for f in (Function("x^4 - 2*x^2 + y^2", "xy"), x * x + y * y - 1):
        g = COPIES[how](f)
        p = np.random.default_rng(0).uniform(-2, 2, (50, 2))
        np.testing.assert_array_equal(g(p), f(p))
        np.testing.assert_array_equal(g.interval(p - 0.1, p + 0.1)[0], f.interval(p - 0.1, p + 0.1)[0])
        assert g.tape == f.tape
    surf = lisse.SubdivisionSurface(read_quiet(CORPUS / "catmark_hole_test1.obj"), boundary="edge-only")
    s2 = COPIES[how](surf)
    assert s2.options == surf.options and s2.scheme == surf.scheme
    np.testing.assert_array_equal(s2.limit_points(1).positions, surf.limit_points(1).positions)


def _work(item):
    """In a worker: each kind of object used once, results back through pickling too."""
    mesh, surf, f, curve = item
    return (lisse.subdivide(mesh, levels=2), surf.limit_points(0).positions,
            f(np.array([[0.5, 0.25]])), curve.evaluate(np.linspace(0, 1, 5)))


def test_objects_go_through_a_process_pool():
    mesh = read_quiet(CORPUS / "catmark_cube_creases1.obj")
    items = [(mesh, lisse.SubdivisionSurface(mesh), Function("x^2 + y^2 - 1", "xy"),
              _curves_and_surfaces()[name]) for name in ("bspline", "nurbs", "bezier")]
    serial = [_work(i) for i in items]
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        pooled = list(pool.map(_work, items))
    for a, b in zip(serial, pooled):
        assert_meshes_equal(a[0], b[0])
        for x, y in zip(a[1:], b[1:]):
            np.testing.assert_array_equal(x, y)

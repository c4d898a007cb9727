"""Surfaces: Bézier triangles against `bezier`, NURBS surfaces against geomdl, B-spline patches
against scipy's NdBSpline, exact quadrics, Coons / revolution / ruled surfaces, patch
continuity, and tessellations (tolerance met as measured, fewer vertices than uniform grids,
watertight and crack-free)."""
from __future__ import annotations

import numpy as np
import pytest

import lisse
from lisse import curves as C
from lisse import surfaces as S


def rel_err(a, b):
    return np.abs(a - b).max() / max(np.abs(b).max(), 1e-300)


@pytest.mark.parametrize("n", [1, 2, 3, 4, 6])
@pytest.mark.parametrize("d", [2, 3])
def test_bezier_triangle_matches_bezier_package(n, d):
    import bezier
    rng = np.random.default_rng(10 * n + d)
    m = (n + 1) * (n + 2) // 2
    P = rng.normal(size=(m, d))
    st = rng.random((500, 2))
    st = st[st.sum(1) <= 1]
    want = bezier.Triangle(np.asfortranarray(P.T), degree=n).evaluate_cartesian_multi(
        np.asfortranarray(st)).T
    got = S.BezierTriangle(P, n).evaluate(st[:, 0], st[:, 1])
    assert rel_err(got, want) <= 1e-13


def test_bezier_triangle_bad_input():
    with pytest.raises(ValueError, match="not \\(n\\+1\\)\\(n\\+2\\)/2"):
        S.BezierTriangle(np.zeros((5, 3)), 2)
    tri = S.BezierTriangle(np.random.default_rng(0).random((6, 3)))
    with pytest.raises(ValueError, match="outside the triangle"):
        tri.evaluate(0.8, 0.5)
    tri.evaluate(0.8, 0.5, outside="extrapolate")


def geomdl_surface(P, W, ku, kv, pu, pv):
    from geomdl import NURBS
    s = NURBS.Surface()
    s.degree_u, s.degree_v = pu, pv
    Pw = np.concatenate([P * W[..., None], W[..., None]], axis=2).reshape(-1, P.shape[2] + 1)
    s.set_ctrlpts(Pw.tolist(), P.shape[0], P.shape[1])
    s.knotvector_u, s.knotvector_v = ku.tolist(), kv.tolist()
    return s


@pytest.mark.parametrize("seed", range(4))
def test_nurbs_surface_matches_geomdl(seed):
    rng = np.random.default_rng(seed)
    pu, pv = 1 + seed % 3, 2 + seed % 2
    nu, nv = pu + 2 + seed, pv + 3
    ku = np.r_[np.zeros(pu + 1), np.sort(rng.random(nu - pu - 1)), np.ones(pu + 1)]
    kv = np.r_[np.zeros(pv + 1), np.sort(rng.random(nv - pv - 1)), np.ones(pv + 1)]
    P = rng.normal(size=(nu, nv, 3))
    W = 0.3 + 2 * rng.random((nu, nv))
    ours = S.BSplineSurface(P, ku, kv, pu, pv, W)
    ref = geomdl_surface(P, W, ku, kv, pu, pv)
    uv = rng.random((150, 2))
    want = np.array(ref.evaluate_list(uv.tolist()))
    assert rel_err(ours.evaluate(uv[:, 0], uv[:, 1]), want) <= 1e-12
    D = [ref.derivatives(float(a), float(b), 2) for a, b in uv[:30]]
    for du, dv in [(1, 0), (0, 1), (1, 1), (2, 0), (0, 2), (2, 1)]:
        w = np.array([row[du][dv] for row in D])
        assert rel_err(ours.derivative(uv[:30, 0], uv[:30, 1], du, dv), w) <= 1e-12, (du, dv)


def test_bspline_surface_matches_scipy_ndbspline():
    from scipy.interpolate import NdBSpline
    rng = np.random.default_rng(3)
    pu, pv, nu, nv = 3, 2, 7, 5
    ku = C.uniform_knots(nu, pu)
    kv = np.r_[0, 0, 0, np.sort(rng.random(nv - 3)), 1, 1, 1]
    P = rng.normal(size=(nu, nv, 3))
    ref = NdBSpline((ku, kv), P, (pu, pv))
    ours = S.BSplineSurface(P, ku, kv, pu, pv)
    uv = rng.random((400, 2))
    assert rel_err(ours.evaluate(uv[:, 0], uv[:, 1]), ref(uv)) <= 1e-13
    assert rel_err(ours.derivative(uv[:, 0], uv[:, 1], 1, 2), ref(uv, nu=(1, 2))) <= 1e-13
    patch = S.BezierPatch(P[:4, :3])
    ref = NdBSpline((np.r_[[0] * 4, [1] * 4], np.r_[[0] * 3, [1] * 3]), P[:4, :3], (3, 2))
    assert rel_err(patch.evaluate(uv[:, 0], uv[:, 1]), ref(uv)) <= 1e-13


def test_exact_sphere_and_torus():
    u, v = np.meshgrid(np.linspace(0, 1, 301), np.linspace(0, 1, 301))
    s = S.nurbs_sphere([1.0, 2.0, 3.0], 2.0)
    p = s.evaluate(u.ravel(), v.ravel()) - [1, 2, 3]
    assert np.abs(np.linalg.norm(p, axis=1) - 2).max() <= 1e-14
    t = S.nurbs_torus(major=2.0, minor=0.5)
    p = t.evaluate(u.ravel(), v.ravel())
    rho = np.hypot(p[:, 0], p[:, 1])
    assert np.abs(np.hypot(rho - 2, p[:, 2]) - 0.5).max() <= 1e-14


def test_coons_patch_reproduces_its_boundaries():
    rng = np.random.default_rng(5)
    c00, c10, c01, c11 = rng.normal(size=(4, 3))
    bottom = C.Bezier([c00, *rng.normal(size=(2, 3)), c10])
    top = C.Bezier([c01, *rng.normal(size=(3, 3)), c11])
    left = C.BSpline([c00, *rng.normal(size=(4, 3)), c01], C.uniform_knots(6, 3), 3)
    with pytest.raises(ValueError, match="one dimension"):
        S.CoonsPatch(bottom, top, left, C.nurbs_circle())
    right = C.nurbs_circle([0.0, 0.0, 0.0])  # a curve whose ends do not match -> error
    with pytest.raises(ValueError, match="corner mismatch"):
        S.CoonsPatch(bottom, top, left, right)
    right = C.Bezier([c10, rng.normal(size=3), c11], [1, 3, 1])
    patch = S.CoonsPatch(bottom, top, left, right)
    x = np.linspace(0, 1, 101)
    z, o = np.zeros_like(x), np.ones_like(x)
    assert np.abs(patch.evaluate(x, z) - bottom.evaluate(x)).max() <= 1e-14
    assert np.abs(patch.evaluate(x, o) - top.evaluate(x)).max() <= 1e-14
    assert np.abs(patch.evaluate(z, x) - left.evaluate(x)).max() <= 1e-14
    assert np.abs(patch.evaluate(o, x) - right.evaluate(x)).max() <= 1e-14
    # Straight boundaries: the Coons patch is the bilinear patch.
    lines = [C.Bezier([c00, c10]), C.Bezier([c01, c11]), C.Bezier([c00, c01]), C.Bezier([c10, c11])]
    bil = S.CoonsPatch(*lines)
    uu, vv = np.random.default_rng(1).random((2, 50))
    want = ((1 - uu) * (1 - vv))[:, None] * c00 + (uu * (1 - vv))[:, None] * c10 + \
        ((1 - uu) * vv)[:, None] * c01 + (uu * vv)[:, None] * c11
    assert np.abs(bil.evaluate(uu, vv) - want).max() <= 1e-14
    ruled = S.RuledSurface(lines[0], lines[1])
    assert np.abs(ruled.evaluate(uu, vv) - want).max() <= 1e-14


def g(x):
    return -4 / 9 * x ** 6 + 17 / 9 * x ** 4 - 22 / 9 * x ** 2 + 1


def test_revolution_surface_of_g():
    rev = S.RevolutionSurface(g, (-1, 1))
    u = np.linspace(-1, 1, 51)
    v = np.linspace(0, 2 * np.pi, 51)
    p = rev.evaluate(u, v)
    np.testing.assert_allclose(np.hypot(p[:, 0], p[:, 1]), np.abs(g(u)), atol=1e-15)
    np.testing.assert_allclose(p[:, 2], u, atol=0)
    m = S.tessellate(rev, 40, 48)
    assert m.is_closed
    assert m.n_vertices - m.n_edges + m.n_faces == 2
    # Profile given as a curve (an interpolating spline of g) gives the same surface shape.
    z = np.linspace(-1, 1, 41)
    prof, _ = C.BSpline.interpolate(np.column_stack([g(z), z]), 3)
    m2 = S.tessellate(S.RevolutionSurface(prof), 40, 48)
    assert m2.is_closed


@pytest.mark.parametrize("triangles", [False, True])
def test_uniform_tessellation_is_watertight(triangles):
    sphere = S.tessellate(S.nurbs_sphere(), 12, 24, triangles=triangles)
    torus = S.tessellate(S.nurbs_torus(), 24, 12, triangles=triangles)
    assert sphere.is_closed and torus.is_closed
    assert sphere.n_vertices - sphere.n_edges + sphere.n_faces == 2
    assert torus.n_vertices - torus.n_edges + torus.n_faces == 0
    patch = S.tessellate(S.BezierPatch(np.random.default_rng(0).random((3, 4, 3))), 5, 7, triangles)
    assert patch.n_faces == (70 if triangles else 35) and patch.n_vertices == 48


def bumpy_patch():
    """A flat 10 x 10 bicubic B-spline sheet with one raised control point near a corner: the
    detail is local, where adaptivity should pay."""
    n = 10
    U = C.uniform_knots(n, 3)
    g = np.array([U[i + 1:i + 4].mean() for i in range(n)])  # Greville: x(u) = u, y(v) = v
    P = np.zeros((n, n, 3))
    P[..., 0], P[..., 1] = g[:, None], g[None, :]
    P[2, 2, 2] = 0.6
    U = C.uniform_knots(n, 3)
    return S.BSplineSurface(P, U, U, 3, 3)


def uniform_vertices_needed(surface, tol):
    n = 4
    while True:
        m, uv = S.tessellate(surface, n, n, triangles=True, return_uv=True)
        if S.parametric_deviation(surface, m, uv) <= tol:
            return m.n_vertices
        n = int(n * 1.2) + 1


@pytest.mark.parametrize("method", ["quadtree", "48"])
def test_adaptive_tessellations_meet_tolerance_with_fewer_vertices(method):
    surf = bumpy_patch()
    for tol in (1e-2, 1e-3):
        if method == "quadtree":
            m, uv = S.tessellate_quadtree(surf, tol, return_uv=True)
        else:
            m, uv = S.tessellate_48(surf, tol, return_uv=True)
        dev = S.parametric_deviation(surf, m, uv, samples=6)
        assert dev <= tol, (tol, dev)
        assert m.n_vertices < uniform_vertices_needed(surf, tol)


def test_adaptive_tessellations_are_crack_free_and_watertight():
    torus = S.nurbs_torus(major=1.0, minor=0.4)
    for m in (S.tessellate_quadtree(torus, 2e-3), S.tessellate_48(torus, 2e-3)):
        assert m.is_closed
        assert m.n_vertices - m.n_edges + m.n_faces == 0
    rev = S.RevolutionSurface(g, (-1, 1))
    for m in (S.tessellate_quadtree(rev, 2e-3), S.tessellate_48(rev, 2e-3)):
        assert m.is_closed
        assert m.n_vertices - m.n_edges + m.n_faces == 2
    # The non-conforming quadtree leaves have T-junctions: open edges inside the domain.
    loose = S.tessellate_quadtree(torus, 2e-3, conforming=False)
    assert not loose.is_closed
    tri = S.tessellate_triangle(S.BezierTriangle(np.random.default_rng(1).random((10, 3))), 8)
    assert tri.n_faces == 64


# Large enough that the assembly numbers edges on its second thread (>= 2^16 corners) and every
# parallel loop has several blocks; a sphere for poles (collapsed and dropped faces), a torus for
# seams, a Python surface for the callback path.
_ADAPTIVE_SCRIPT = r"""
import sys
import numpy as np
from lisse import surfaces as S
class Py:
    def __init__(self, s):
        self.s, self.domain_u, self.domain_v = s, s.domain_u, s.domain_v
        self.closed_u, self.closed_v = s.closed_u, s.closed_v
    def evaluate(self, u, v):
        return self.s.evaluate(u, v)
torus, sphere = S.nurbs_torus(major=1.0, minor=0.4), S.nurbs_sphere(radius=1.0)
runs = {"q_torus": lambda: S.tessellate_quadtree(torus, 3e-4, max_depth=9, return_uv=True),
        "q_sphere_loose": lambda: S.tessellate_quadtree(sphere, 3e-4, max_depth=9, conforming=False,
                                                        return_uv=True),
        "q_py": lambda: S.tessellate_quadtree(Py(torus), 1e-3, max_depth=8, return_uv=True),
        "48_torus": lambda: S.tessellate_48(torus, 3e-4, max_depth=18, return_uv=True),
        "48_sphere": lambda: S.tessellate_48(sphere, 3e-4, max_depth=18, return_uv=True)}
out = {}
for name, run in runs.items():
    m, uv = run()
    for key, a in (("points", m.points), ("uv", uv), ("offsets", m.face_offsets),
                   ("faces", np.ravel(m.face_vertices)), ("edges", m.edges),
                   ("face_edges", np.ravel(m.face_edges))):
        out[name + "/" + key] = a
np.savez(sys.argv[1], **out)
"""


def test_adaptive_tessellations_same_on_one_core_and_on_all(tmp_path):
    from conftest import on_one_core_and_on_all
    one, every = on_one_core_and_on_all(_ADAPTIVE_SCRIPT, tmp_path, suffix=".npz")
    assert sorted(one.files) == sorted(every.files)
    assert one["48_torus/offsets"].size > 2 ** 15 + 1  # large: the parallel paths ran
    for key in one.files:
        np.testing.assert_array_equal(one[key], every[key], err_msg=key)


def edges_by_first_appearance(offsets, faces):
    """The contract's edge numbering, computed from the faces: edge k joins the two vertices of
    the k-th distinct corner-to-next pair met in corner order, smaller vertex first."""
    seen, edges, face_edges = {}, [], []
    for f in range(offsets.size - 1):
        c = faces[offsets[f]:offsets[f + 1]]
        for a, b in zip(c, np.roll(c, -1)):
            key = (min(a, b), max(a, b))
            if key not in seen:
                seen[key] = len(edges)
                edges.append(key)
            face_edges.append(seen[key])
    return np.array(edges).reshape(-1, 2), np.array(face_edges)


@pytest.mark.parametrize("method", ["quadtree", "quadtree_loose", "48"])
def test_adaptive_tessellation_edges_numbered_by_first_appearance(method):
    sphere = S.nurbs_sphere(radius=1.0)  # poles: faces collapse and vertices are dropped
    if method == "48":
        m = S.tessellate_48(sphere, 1e-3, max_depth=16)
    elif method == "quadtree":
        m = S.tessellate_quadtree(sphere, 1e-3, max_depth=8)
    else:  # a quad per leaf: more leaves for as many corners
        m = S.tessellate_quadtree(sphere, 3e-4, max_depth=9, conforming=False)
    assert m.face_offsets[-1] >= 2 ** 16  # the assembly's two-thread path
    edges, face_edges = edges_by_first_appearance(m.face_offsets, np.ravel(m.face_vertices))
    np.testing.assert_array_equal(m.edges, edges)
    np.testing.assert_array_equal(np.ravel(m.face_edges), face_edges)


def test_patch_continuity():
    rng = np.random.default_rng(2)
    A = rng.normal(size=(4, 4, 3))
    B = np.empty_like(A)
    B[0] = A[3]
    B[1] = 2 * A[3] - A[2]  # C1 across u
    B[2:] = rng.normal(size=(2, 4, 3))
    a, b = S.BezierPatch(A), S.BezierPatch(B)
    assert S.continuity(a, b, "u")["level"] == "C1"
    B[1] = A[3] + 0.5 * (A[3] - A[2])  # parallel cross tangents, different length: G1
    assert S.continuity(a, S.BezierPatch(B), "u")["level"] == "G1"
    B[1] = A[3] + rng.normal(size=(4, 3))
    assert S.continuity(a, S.BezierPatch(B), "u")["level"] == "C0"
    # Two pieces of one bicubic B-spline surface are C2 across their common knot line.
    ku = np.r_[0, 0, 0, 0, 0.5, 1, 1, 1, 1]
    P = rng.normal(size=(5, 4, 3))
    full = S.BSplineSurface(P, ku, np.r_[[0] * 4, [1] * 4], 3, 3)

    class Half:
        def __init__(self, lo, hi):
            self.domain_u, self.domain_v = (lo, hi), (0.0, 1.0)

        def evaluate(self, u, v):
            return full.evaluate(u, v)

        def derivative(self, u, v, du, dv):
            return full.derivative(u, v, du, dv)

        def normal(self, u, v):
            return full.normal(u, v)

    assert S.continuity(Half(0, 0.5), Half(0.5, 1), "u")["level"] == "C2"


def test_surface_bad_input():
    with pytest.raises(ValueError, match="knots_u"):
        S.BSplineSurface(np.zeros((4, 4, 3)), [0, 0, 1, 0.5, 1, 1, 1, 1], C.uniform_knots(4, 3), 3, 3)
    with pytest.raises(ValueError, match="weights"):
        S.BezierPatch(np.zeros((3, 3, 3)), weights=np.ones((3, 2)))
    with pytest.raises(ValueError, match=r"control_points: expected a \(nu, nv, d\)"):
        S.BezierPatch(np.zeros((3, 3)))
    with pytest.raises(ValueError, match=r"v\[0\] = 2"):
        S.BezierPatch(np.zeros((3, 3, 3))).evaluate(0.5, 2.0)
    with pytest.raises(ValueError, match="equal lengths"):
        S.BezierPatch(np.zeros((3, 3, 3))).evaluate([0.1, 0.2], [0.1, 0.2, 0.3])
    assert isinstance(S.tessellate(S.nurbs_sphere(), 4, 8), lisse.Mesh)

"""Derivatives of backend="opensubdiv" (Bfr::Surface<double>, approximation levels 10) against
differences of its own lower derivatives, and against backend="lisse".

OpenSubdiv 3.5.0 (Debian's; 3.6.0 unchanged) scales the second derivatives of a rotated
triangular sub-patch by -4^depth instead of +4^depth (Far::internal::EvaluatePatchBasis), so
Bfr's Loop duu, duv and dvv come out negated on the rotated (middle) triangles of an irregular
face's patch tree: by O(1) against lisse on loop_xord_interior before the backend corrected the
sign. Every reference here is a central difference of the backend's own output or lisse's
values, which test_limit.py checks against differences of Bfr's first derivatives."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import CORPUS
from subdiv_helpers import diagonal
from test_limit import BFR_APPROXIMATE, BFR_SHAPES, _random_locations, _surface

# Irregular (extraordinary, boundary, crease, semi-sharp, inf-sharp, non-manifold) and regular
# faces of both schemes; small enough that a few thousand Bfr evaluations take a second or two.
LOOP = ["loop_xord_interior", "loop_xord_boundary", "loop_icosahedron", "loop_pole8",
        "loop_tetrahedron", "loop_cube_creases1", "loop_icos_semisharp", "loop_cubes_infsharp",
        "loop_nonman_verts", "loop_saddle_edgeonly"]
CATMARK = ["catmark_xord_interior", "catmark_xord_boundary", "catmark_cube", "catmark_pole8",
           "catmark_cube_creases1", "catmark_cubes_semisharp", "catmark_nonquads",
           "catmark_nonman_verts", "catmark_dart_edgeonly", "catmark_torus_creases1"]
SHAPES = [CORPUS / f"{name}.obj" for name in LOOP + CATMARK]
IDS = LOOP + CATMARK
H = 1e-6


def _inside(surf, m, n, seed):
    """n random locations, pulled 2% towards their (sub-)face's centre: room for the steps."""
    faces, uv = _random_locations(surf, m, n, seed)
    sizes = np.asarray(m.face_sizes)[faces]
    if surf.scheme == "loop":
        centre = np.full_like(uv, 1.0 / 3.0)
    else:
        centre = np.where((sizes == 4)[:, None], 0.5, np.floor(uv * 2) / 2 + 0.25)
    return faces, centre + 0.98 * (uv - centre)


def _worst(got, ref, floor):
    """The largest |got - ref| per row relative to max(|ref|, floor)."""
    scale = np.maximum(np.linalg.norm(ref, axis=1), floor)
    return float((np.linalg.norm(got - ref, axis=1) / scale).max())


def _differences(surf, faces, uv, derivatives, backend):
    """Central differences in u and v of evaluate(..., derivatives) on backend."""
    ev = lambda d: surf.evaluate(faces, uv + d, derivatives=derivatives, backend=backend)
    return ev([H, 0]), ev([-H, 0]), ev([0, H]), ev([0, -H])


@pytest.mark.parametrize("path", SHAPES, ids=IDS)
def test_second_derivatives_match_differences_of_first(path):
    """Second derivatives of backend='opensubdiv' against central differences of its own first
    derivatives (right on both schemes: the next test), and against backend='lisse'."""
    m, surf = _surface(path)
    faces, uv = _inside(surf, m, 300, 5)
    a = surf.evaluate(faces, uv, derivatives=2, backend="opensubdiv")
    up, um, vp, vm = _differences(surf, faces, uv, 1, "opensubdiv")
    ref = {"duu": (up.du - um.du) / (2 * H), "duv": (vp.du - vm.du) / (2 * H),
           "dvu": (up.dv - um.dv) / (2 * H), "dvv": (vp.dv - vm.dv) / (2 * H)}
    ours = surf.evaluate(faces, uv, derivatives=2, backend="lisse")
    d = diagonal(m)
    vs_differences = max(_worst(getattr(a, k if k != "dvu" else "duv"), y, d)
                         for k, y in ref.items())
    vs_lisse = max(_worst(getattr(a, k), getattr(ours, k), d) for k in ("duu", "duv", "dvv"))
    print(f"{path.stem}: opensubdiv second derivatives vs differences of its first "
          f"{vs_differences:.1e}, vs lisse {vs_lisse:.1e}")
    assert vs_differences <= 1e-5
    assert vs_lisse <= 1e-5


@pytest.mark.parametrize("path", SHAPES, ids=IDS)
@pytest.mark.parametrize("backend", ["opensubdiv", "lisse"])
def test_first_derivatives_match_differences_of_positions(path, backend):
    """First derivatives of either backend against central differences of its positions."""
    m, surf = _surface(path)
    faces, uv = _inside(surf, m, 300, 6)
    a = surf.evaluate(faces, uv, derivatives=1, backend=backend)
    up, um, vp, vm = _differences(surf, faces, uv, 0, backend)
    d = diagonal(m)
    worst = max(_worst(a.du, (up.positions - um.positions) / (2 * H), d),
                _worst(a.dv, (vp.positions - vm.positions) / (2 * H), d))
    print(f"{path.stem} ({backend}): first derivatives vs differences of positions {worst:.1e}")
    assert worst <= 1e-6


def _loop_grid(m, steps=16):
    """Every face at the (i, j) / steps locations of the triangle, i + j <= steps, but its three
    corners (where the limit's second derivatives need not exist at an extraordinary vertex):
    its edges and the edges of the sub-triangles of the patch trees, middles and corners."""
    ij = np.array([(i, j) for i in range(steps + 1) for j in range(steps + 1 - i)], float)
    corner = (ij == [0, 0]).all(1) | (ij == [steps, 0]).all(1) | (ij == [0, steps]).all(1)
    ij = ij[~corner] / steps
    faces = np.repeat(np.arange(m.n_faces, dtype=np.int32), len(ij))
    return faces, np.tile(ij, (m.n_faces, 1))


@pytest.mark.parametrize("name", ["loop_xord_interior", "loop_xord_boundary",
                                  "loop_icos_semisharp", "loop_pole8"])
def test_loop_second_derivatives_on_sub_triangle_edges(name):
    """On the edges between Bfr's sub-triangles (where a rotated and an unrotated one meet, and
    where one-sided differences are all the backend has to tell Bfr's sign) backend='opensubdiv'
    answers, and agrees with backend='lisse'."""
    m, surf = _surface(CORPUS / f"{name}.obj")
    faces, uv = _loop_grid(m)
    a = surf.evaluate(faces, uv, derivatives=2, backend="opensubdiv")
    ours = surf.evaluate(faces, uv, derivatives=2, backend="lisse")
    worst = max(_worst(getattr(a, k), getattr(ours, k), diagonal(m))
                for k in ("duu", "duv", "dvv"))
    print(f"{name}: {len(faces)} grid locations, opensubdiv vs lisse second derivatives "
          f"{worst:.1e}")
    assert worst <= 1e-6


def test_loop_middle_sub_triangles():
    """Where OpenSubdiv's sign was wrong on every face at an extraordinary vertex (the middle
    sub-triangle, a rotated box-spline leaf of depth 1), the backend's second derivatives match
    differences of its first derivatives and lisse's, and are not small: a wrong sign would be
    off by twice their size, over 2,000 times the tolerance."""
    m, surf = _surface(CORPUS / "loop_xord_interior.obj")
    rng = np.random.default_rng(3)
    n = 300
    faces = rng.choice(m.n_faces, n).astype(np.int32)
    w = rng.dirichlet([1, 1, 1], n)  # barycentric in the triangle (1/2, 0), (0, 1/2), (1/2, 1/2)
    uv = 0.5 * np.column_stack([w[:, 0] + w[:, 2], w[:, 1] + w[:, 2]])
    uv = 1.0 / 3.0 + 0.98 * (uv - 1.0 / 3.0)
    a = surf.evaluate(faces, uv, derivatives=2, backend="opensubdiv")
    up, um, vp, vm = _differences(surf, faces, uv, 1, "opensubdiv")
    ours = surf.evaluate(faces, uv, derivatives=2, backend="lisse")
    d = diagonal(m)
    for k, ref in (("duu", (up.du - um.du) / (2 * H)), ("duv", (vp.du - vm.du) / (2 * H)),
                   ("dvv", (vp.dv - vm.dv) / (2 * H))):
        assert float(np.median(np.linalg.norm(ref, axis=1))) > 1e3 * 1e-5 * d
        assert _worst(getattr(a, k), ref, d) <= 1e-5
        assert _worst(getattr(a, k), getattr(ours, k), d) <= 1e-5


LOOP_BFR = [p for p in BFR_SHAPES if p.stem.startswith("loop") and p.stem not in BFR_APPROXIMATE]


@pytest.mark.parametrize("path", LOOP_BFR, ids=[p.stem for p in LOOP_BFR])
def test_loop_second_derivatives_match_lisse(path):
    """Every Loop shape Bfr evaluates exactly, 1000 random locations over the whole triangles:
    the second derivatives test_limit.py::test_evaluate_matches_bfr compares for Catmull-Clark
    only (relative to their size, as there)."""
    m, surf = _surface(path)
    faces, uv = _random_locations(surf, m, 1000, len(path.stem))
    a = surf.evaluate(faces, uv, derivatives=2, backend="opensubdiv")
    ours = surf.evaluate(faces, uv, derivatives=2, backend="lisse")
    worst = max(_worst(getattr(a, k), getattr(ours, k), diagonal(m))
                for k in ("duu", "duv", "dvv"))
    print(f"{path.stem}: opensubdiv vs lisse second derivatives {worst:.1e}")
    assert worst <= 1e-8

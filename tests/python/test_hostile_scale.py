"""Cages far from unit size (issue 13, "numbers in, numbers checked"): the limit surface and the
refinement scale with the cage, so a cage multiplied by s gives s times the points and
derivatives and the same unit normals. Before the kernels worked in a unit frame (a power of two
taken out of the cage, exactly), a cube of side 1e80 had NaN tessellation normals, tangents at
an extraordinary corner that changed with the scale, evaluate() normals that overflowed, and a
cube near 1e308 subdivided to inf. The references are the same calls at unit size (the
property, scale covariance; the unit-size results are checked against OpenSubdiv elsewhere);
at power-of-two scales the arithmetic is exact, so the results must agree to the bit."""
from __future__ import annotations

import numpy as np
import pytest

import lisse
from lisse import shapes

SCALES = [2.0 ** -1000, 1e-300, 1e-160, 1e-100, 2.0 ** 70, 1e80, 1e160, 1e300, 2.0 ** 1022]
CAGES = {"catmull-clark": shapes.creased_cube(2.0), "loop": shapes.icosahedron()}


def scaled(cage, s):
    m = lisse.Mesh(np.asarray(cage.points) * s, np.asarray(cage.face_vertices).reshape(
        -1, np.asarray(cage.face_sizes)[0]))
    m.edge_sharpness = cage.edge_sharpness
    return m


def exact(s):
    return np.frexp(s)[0] == 0.5  # a power of two


def same_normals(a, b, s):
    # (not to the bit even at powers of two: tangent components below 2^-1022 are denormal)
    assert np.abs(np.asarray(a) - np.asarray(b)).max() <= 1e-14


def close(a, b, s):
    a, b = np.asarray(a), np.asarray(b)
    tol = 0.0 if exact(s) else 1e-12
    assert np.isfinite(a).all()
    # (results below 2^-1022 times the scale are themselves denormal: a few of their bits lost)
    assert np.abs(a / s - b).max() <= tol * max(1.0, np.abs(b).max()) + 4 * 2.0 ** -1074 / s


@pytest.mark.parametrize("scheme", CAGES)
@pytest.mark.parametrize("s", SCALES, ids=[f"{s:.3g}" for s in SCALES])
def test_the_limit_scales_with_its_cage(scheme, s):
    cage = CAGES[scheme]
    big, unit = (lisse.SubdivisionSurface(m, scheme=scheme) for m in (scaled(cage, s), cage))
    faces = np.arange(cage.n_faces)
    edge = [0.5, 0.5] if scheme == "loop" else [1.0, 0.5]  # (a point on the face's side)
    uv = np.tile([[0.3, 0.25], [0.0, 0.0], edge], (cage.n_faces // 3 + 1, 1))[:cage.n_faces]
    a, b = big.evaluate(faces, uv, derivatives=2), unit.evaluate(faces, uv, derivatives=2)
    for k in ("positions", "du", "dv", "duu", "duv", "dvv"):
        close(getattr(a, k), getattr(b, k), s)
    same_normals(a.normals, b.normals, s)
    (ta, na), (tb, nb) = big.tessellate(3), unit.tessellate(3)
    close(ta.points, tb.points, s)
    same_normals(na, nb, s)
    la, lb = big.limit_points(), unit.limit_points()
    close(la.positions, lb.positions, s)
    close(la.du, lb.du, s)
    same_normals(la.normals, lb.normals, s)


@pytest.mark.parametrize("backend", ["lisse", "opensubdiv"])
@pytest.mark.parametrize("scheme", CAGES)
@pytest.mark.parametrize("s", [2.0 ** -1060, 1e-300, 1e300, 1.5e308], ids=str)
def test_subdivision_near_the_ends_of_the_double_range(backend, scheme, s):
    cage = CAGES[scheme]
    a = lisse.subdivide(scaled(cage, s), scheme=scheme, levels=2, backend=backend)
    b = lisse.subdivide(cage, scheme=scheme, levels=2, backend=backend)
    if s < 1e-308:  # denormal cage points: a few bits each, so compare to their resolution
        assert np.isfinite(a.points).all()
        assert np.abs(np.asarray(a.points) - np.asarray(b.points) * s).max() <= 4 * 2.0 ** -1074
    else:
        close(a.points, b.points, s)

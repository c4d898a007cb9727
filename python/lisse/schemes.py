"""The subdivision schemes OpenSubdiv lacks, subdivision curves and the icosphere.

Surfaces (C++ kernels in lisse::schemes; each is linear, so a level is new topology plus a
sparse matrix): ``doo-sabin`` (dual, any polygons; CGAL's DooSabin_subdivision), ``sqrt3``
(Kobbelt, triangles; CGAL's Sqrt3_subdivision and OpenMesh's Sqrt3T, boundary rule on every
second step), ``four-eight`` (Velho-Zorin, two bisection steps per level, any polygons in),
``butterfly`` (modified butterfly, interpolating; OpenMesh's ModifiedButterflyT), ``midpoint``
(linear 1->4 triangle split; libigl's upsample) and ``loop-warren`` (Loop with Warren's weights;
libigl's loop). Creases: ``loop-warren`` and ``butterfly`` treat infinitely sharp edges
(sharpness >= 10) as crease curves with their boundary rules (Loop: Hoppe et al. 1994, crease
edge midpoint, crease vertex 1/8-3/4-1/8, vertices of more than two sharp edges or vertex
sharpness >= 10 fixed; butterfly: the 4-point rule along the curve); children of crease edges
stay creases in the output. Semi-sharp values (0 < s < 10) are refused naming the edge or
vertex; the other schemes have no crease rule and refuse any sharpness.

Curves (C++ kernels in lisse::schemes, lisse/schemes/curves.hpp): ``chaikin``, ``de-rham`` (corner cutting with a ratio), ``lane-riesenfeld``
(uniform B-spline of any degree), ``cubic-bspline``, ``four-point`` (Dyn-Levin-Gregory with
tension); open and closed polylines; tagged corners stay sharp; ``limit_points`` for the
B-spline schemes.

>>> import lisse
>>> r = lisse.schemes.subdivide(lisse.shapes.cube(), "doo-sabin", 2)
>>> lisse.subdivide_curve([[0, 0], [1, 0], [1, 1], [0, 1]], "chaikin", 3, closed=True).shape
(32, 2)
>>> lisse.icosphere(2).n_faces
320
"""
from __future__ import annotations

import math
import numbers

import numpy as np

from . import _lisse
from ._validate import _int_array, converted, flag_argument, real_array, real_number, shown

SURFACE_SCHEMES = ("doo-sabin", "sqrt3", "four-eight", "butterfly", "midpoint", "loop-warren")
CURVE_SCHEMES = ("chaikin", "de-rham", "lane-riesenfeld", "cubic-bspline", "four-point")


def _word(value, name, accepted):
    if not isinstance(value, str) or value not in accepted:
        raise ValueError(f"{name}: expected one of {', '.join(repr(a) for a in accepted)}, "
                         f"got {shown(value)}")
    return value


def _levels(levels, limit=15):
    if isinstance(levels, bool) or not isinstance(levels, numbers.Integral) or not 0 <= levels <= limit:
        raise ValueError(f"levels: expected an integer 0..{limit}, got {shown(levels)}")
    return int(levels)


def _mesh(mesh):
    if not isinstance(mesh, _lisse.mesh.Mesh):
        raise ValueError(f"mesh: expected a lisse.Mesh, got {type(mesh).__name__}")
    return mesh


# ----------------------------------------------------------------------------------------------
# Surfaces


def subdivide(mesh, scheme: str, levels: int = 1, *, sqrt3_first_step: int = 0) -> "_lisse.mesh.Mesh":
    """Subdivides `mesh` `levels` times with one of SURFACE_SCHEMES and returns the new Mesh
    (lisse.subdivide and lisse.SubdivisionPlan call this for these schemes; 'loop-warren' is
    lisse.subdivide(..., scheme='loop', loop_weights='warren')).

    sqrt3_first_step: sqrt3 steps already applied to `mesh` (the boundary rule runs on odd
    steps counted from the start of the whole refinement; 0 for a fresh cage, as CGAL); sqrt3
    only (another scheme refuses any but 0).
    Faces come out in the kernel's order, vertices too (old vertices first where the scheme
    keeps them). UVs are not carried. Errors: ValueError for sharpness the scheme has no rule
for (any on doo-sabin / sqrt3 / four-eight / midpoint, semi-sharp on loop-warren / butterfly),
holes or bad words;
    lisse.TopologyError for non-triangles under a triangle scheme, or for non-manifold input:
    these schemes' rules are for manifold meshes, so the first non-manifold edge (in three or
    more faces, two faces along it the same way, degenerate), face visiting a vertex twice, or
    vertex whose faces form several fans is named. mesh.split_non_manifold() gives a manifold
    copy they take; catmull-clark / loop / bilinear (lisse.subdivide) take any connectivity.

    >>> lisse.schemes.subdivide(lisse.shapes.icosahedron(), "sqrt3", 2).n_faces
    180
    """
    scheme = _word(scheme, "scheme", SURFACE_SCHEMES)
    if isinstance(sqrt3_first_step, bool) or not isinstance(sqrt3_first_step, numbers.Integral) \
            or sqrt3_first_step < 0:
        raise ValueError(f"sqrt3_first_step: expected an integer >= 0, got {shown(sqrt3_first_step)}")
    if sqrt3_first_step and scheme != "sqrt3":  # (it was ignored)
        raise ValueError(f"sqrt3_first_step: only sqrt3 takes it, not {scheme} "
                         f"(got {int(sqrt3_first_step)})")
    # only its parity matters (the boundary rule's odd steps), so any count fits the kernel's int
    return _lisse.schemes.subdivide(_mesh(mesh), scheme=scheme, levels=_levels(levels),
                                    sqrt3_first_step=int(sqrt3_first_step) % 2)


# ----------------------------------------------------------------------------------------------
# Curves


def _curve_points(points):
    p = real_array(points, "points", convert=False)  # the shape before any copy
    if p.ndim != 2 or p.shape[0] < 2 or not 1 <= p.shape[1] <= 4:
        raise ValueError(f"points: expected shape (N, d) with N >= 2 and d in 1..4, got {p.shape}")
    if not np.isfinite(p := converted(p, "points")).all():
        raise ValueError("points: expected finite coordinates")
    return p


def _corner_set(corners, n):
    if corners is None:
        return []
    c = np.unique(_int_array(corners, "corners").ravel().astype(np.int64))
    if c.size and (c.min() < 0 or c.max() >= n):
        raise ValueError(f"corners: indices must be in 0..{n - 1}, got {c.tolist()}")
    return c.tolist()  # Python ints


class _Own:
    """The default of degree, ratio and tension: the scheme's own value. One given to a scheme
    without that parameter (a degree to chaikin other than its 2, a ratio to four-point) is
    refused by the kernel, naming it; it was silently ignored."""

    def __repr__(self):
        return "<the scheme's own>"


_OWN = _Own()


def _degree(degree):
    """None (the scheme's own) or the integer 1..15 given; which schemes take it, the kernel
    says."""
    if degree is _OWN:
        return None
    if isinstance(degree, bool) or not isinstance(degree, numbers.Integral) or not 1 <= degree <= 15:
        raise ValueError(f"degree: expected an integer 1..15, got {shown(degree)}")
    return int(degree)


def _real(value, name):
    return None if value is _OWN else real_number(value, name)


def subdivide_curve(points, scheme: str = "chaikin", levels: int = 1, *, closed: bool = False,
                    corners=None, degree: int = _OWN, ratio: float = _OWN,
                    tension: float = _OWN) -> np.ndarray:
    """Subdivides a polyline `levels` times; returns the refined points (M, d) float64.

    scheme: 'chaikin' (corner cutting 1/4-3/4; limit: uniform quadratic B-spline),
    'de-rham' (corner cutting at `ratio` in (0, 1/2); 1/4 is Chaikin), 'lane-riesenfeld'
    (uniform B-spline of `degree`, 3 when not given: duplicate, then `degree` averagings),
    'cubic-bspline' (degree 3), 'four-point' (Dyn-Levin-Gregory, interpolating; `tension` w,
    new point -w, 1/2 + w, 1/2 + w, -w; 1/16, the cubic-precision value, when not given).
    degree, ratio, tension: only for the schemes that take them (a degree for chaikin or
    cubic-bspline only their own, 2 or 3, and 2 for de-rham at ratio 1/4); ValueError else.
    closed: the last point joins the first. Open curves keep their end points (ghost points:
    doubled ends for degree 2, reflected 2 p0 - p1 for degree 3 and four-point).
    corners: indices of points that stay sharp: the curve is split there into open pieces,
    each subdivided with its ends kept, and joined again.

    >>> lisse.subdivide_curve([[0, 0], [1, 0], [1, 1]], "cubic-bspline", 1)
    array([[0.  , 0.  ], [0.5 , 0.  ], [0.875, 0.125], [1.  , 0.5 ], [1.  , 1.  ]])
    """
    scheme = _word(scheme, "scheme", CURVE_SCHEMES)
    levels = _levels(levels, limit=20)
    p = _curve_points(points)
    d = _degree(degree)
    # real_number: float("x") said "could not convert string to float", float(None) a TypeError
    ratio, tension = _real(ratio, "ratio"), _real(tension, "tension")
    if scheme == "de-rham" and ratio is not None and not (0 < ratio < 0.5):
        raise ValueError(f"ratio: expected a number in (0, 0.5), got {shown(ratio)}")
    if scheme == "four-point" and tension is not None and not (-0.5 < tension < 0.5):
        raise ValueError(f"tension: expected a number in (-0.5, 0.5), got {shown(tension)}")
    closed = flag_argument(closed, "closed")
    if closed and len(p) < 3:
        raise ValueError("points: a closed curve needs at least 3 points")
    cs = _corner_set(corners, len(p))
    out = _lisse.schemes.subdivide_curve(np.ascontiguousarray(p), scheme=scheme, levels=levels,
                                         closed=closed, corners=cs, degree=d,
                                         ratio=ratio, tension=tension)
    return _finite(out, "subdivide_curve")


def _finite(out, what):
    """The refined points, or a ValueError where the rule's sums (2 p0 - p1 ghosts, four-point's
    9/16 (a + b)) overflowed: points near 1e308 came back as inf without a word."""
    if not np.isfinite(out).all():
        raise ValueError(f"points: {what} overflows double precision (coordinates too close to "
                         f"1.8e308); scale the points down")
    return out


def limit_points(points, scheme: str = "cubic-bspline", *, closed: bool = False,
                 degree: int = _OWN, ratio: float = _OWN) -> np.ndarray:
    """Exact points of the limit curve of the B-spline schemes, from a control polygon.

    Odd degree (cubic-bspline: (p[i-1] + 4 p[i] + p[i+1]) / 6): the limit of every control
    point (one per point). Even degree (chaikin: the edge midpoints): the limit curve at its
    knots, one per edge; open curves add their end points. Open curves use the same ghost points
    as subdivide_curve, so the ends are the end points. de-rham is accepted with ratio 1/4
    (= chaikin) only: other ratios have no spline limit. four-point interpolates: its limit
    points are the points themselves. degree and ratio as subdivide_curve's: a degree that is
    not the scheme's own (chaikin 2, cubic-bspline 3; lane-riesenfeld any, 3 when not given)
    is a ValueError, as is any for four-point.
    """
    scheme = _word(scheme, "scheme", CURVE_SCHEMES)
    p = _curve_points(points)
    out = _lisse.schemes.curve_limit_points(np.ascontiguousarray(p), scheme=scheme,
                                            closed=flag_argument(closed, "closed"),
                                            degree=_degree(degree), ratio=_real(ratio, "ratio"))
    return _finite(out, "limit_points")


# ----------------------------------------------------------------------------------------------
# The icosphere


def icosphere(level: int = 0, radius: float = 1.0) -> "_lisse.mesh.Mesh":
    """The icosahedron split `level` times 1 -> 4 at edge midpoints, every new vertex pushed out
    to the sphere after each split: 20 * 4**level triangles, all vertices on the sphere.

    >>> lisse.icosphere(3).n_faces
    1280
    """
    level = _levels(level, limit=10)
    radius = real_number(radius, "radius")
    if not (radius > 0 and math.isfinite(radius)):
        raise ValueError(f"radius: expected a positive number, got {shown(radius)}")
    return _lisse.schemes.icosphere(level, radius=float(radius))


def icosphere_table(levels=range(5), radius: float = 1.0):
    """One row per level: dict(level, triangles, edge_min, edge_mean, edge_max, deviation,
    vertex_deviation). deviation = the largest distance of the flat triangles from the sphere
    over the whole surface (radius minus the closest approach of any triangle to the centre);
    vertex_deviation = the same measured only at vertices (0: they are on the sphere)."""
    levels = _int_array(levels, "levels").ravel().tolist()  # lisse's words for text, objects
    # every level checked before the first sphere is built: [0, ..., 10, 11] built levels 0..10
    # (5 s, 2.2 GB) before refusing 11
    levels = [_levels(level, limit=10) for level in levels]
    return [dict(level=level, **_lisse.schemes.sphere_fit(icosphere(level, radius),
                                                          radius=float(radius)))
            for level in levels]


__all__ = ["SURFACE_SCHEMES", "CURVE_SCHEMES", "subdivide", "subdivide_curve",
           "limit_points", "icosphere", "icosphere_table"]

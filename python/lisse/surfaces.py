"""Parametric surfaces and their discretisation to a `lisse.Mesh`.

Surfaces: tensor-product Bézier patches of any degree, B-spline and NURBS surfaces (exact
sphere and torus, surfaces of revolution of NURBS profiles), Bézier triangles of any degree
(barycentric de Casteljau), Coons patches bilinearly blended from four curves, surfaces of
revolution of a profile curve or a function r = g(z), ruled surfaces. Every surface has
``evaluate(u, v)`` -> ``(N, d)``, ``derivative(u, v, du, dv)``, ``normal(u, v)``.

Discretisation: `tessellate` (uniform grid, quads or triangles, closed directions and poles
welded), `tessellate_quadtree` (adaptive by flatness; non-conforming quads or a crack-free
triangulation), `tessellate_48` (adaptive 4-8 mesh by conforming longest-edge bisection),
`tessellate_triangle` (a Bézier triangle on a uniform triangular grid).

>>> import lisse
>>> s = lisse.surfaces.nurbs_sphere(radius=2.0)
>>> m = lisse.surfaces.tessellate(s, 16, 32)
>>> m.is_closed
True
"""
from __future__ import annotations

import warnings

import numpy as np

from . import _lisse
from ._geometry import unit_normals
from ._pickling import ByConstructorArguments
from ._validate import (check_elements, converted, flag_argument, mesh_argument, real_array,
                        real_number, real_vector, shown)
from .curves import (MAX_DEGREE, MIN_RELATIVE_TOLERANCE, BSpline, _count, _outside,
                     _overflow_checked, _param_view, _params, _point_view, _points, _weights,
                     circular_arc, nurbs_circle)

_k = _lisse.curves


def _uv(u, v):
    nu, nv = (_param_view(x, n).size for x, n in ((u, "u"), (v, "v")))
    if nu != nv and 1 not in (nu, nv):  # (the lengths before any copy)
        raise ValueError(f"u and v: expected equal lengths (or one scalar), got {nu} and {nv}")
    u, su = _params(u, "u")
    v, sv = _params(v, "v")
    if len(u) != len(v):
        if len(u) == 1:
            u = np.full(len(v), u[0])
        elif len(v) == 1:
            v = np.full(len(u), v[0])
        else:
            raise ValueError(f"u and v: expected equal lengths (or one scalar), got {len(u)} and {len(v)}")
    return np.ascontiguousarray(u), np.ascontiguousarray(v), su and sv


class _Surface:
    """Shared: grids, normals, finite-difference derivatives for surfaces without a kernel."""

    domain_u = (0.0, 1.0)
    domain_v = (0.0, 1.0)
    closed_u = False
    closed_v = False

    def __call__(self, u, v):
        return self.evaluate(u, v)

    def grid(self, nu, nv):
        """Points on a uniform (nu+1) x (nv+1) parameter grid -> (nu+1, nv+1, d)."""
        nu, nv = _count(nu, "nu"), _count(nv, "nv")  # not numpy's "Number of samples, -4"
        check_elements((nu + 1) * (nv + 1), f"nu, nv: a {nu} x {nv} grid", 64)
        us = np.linspace(*self.domain_u, nu + 1)
        vs = np.linspace(*self.domain_v, nv + 1)
        U, V = np.meshgrid(us, vs, indexing="ij")
        return self.evaluate(U.ravel(), V.ravel()).reshape(nu + 1, nv + 1, -1)

    def derivative(self, u, v, du=1, dv=0):
        """Partial derivative by central differences (surfaces with a kernel override this)."""
        # integers >= 0: (du, dv) = (-1, 1) or (0.5, 0.5) answered the mixed derivative
        du, dv = _count(du, "du"), _count(dv, "dv")
        u, v, scalar = _uv(u, v)
        if du == 0 and dv == 0:
            out = self.evaluate(u, v)
        elif du + dv > 2:
            raise ValueError("derivative: only orders du + dv <= 2 for this surface")
        else:
            hu = 1e-5 * (self.domain_u[1] - self.domain_u[0])
            hv = 1e-5 * (self.domain_v[1] - self.domain_v[0])
            cu = np.clip(u, self.domain_u[0] + hu, self.domain_u[1] - hu)
            cv = np.clip(v, self.domain_v[0] + hv, self.domain_v[1] - hv)
            f = self.evaluate
            if (du, dv) == (1, 0):
                out = (f(cu + hu, cv) - f(cu - hu, cv)) / (2 * hu)
            elif (du, dv) == (0, 1):
                out = (f(cu, cv + hv) - f(cu, cv - hv)) / (2 * hv)
            elif (du, dv) == (2, 0):
                out = (f(cu + hu, cv) - 2 * f(cu, cv) + f(cu - hu, cv)) / hu ** 2
            elif (du, dv) == (0, 2):
                out = (f(cu, cv + hv) - 2 * f(cu, cv) + f(cu, cv - hv)) / hv ** 2
            else:
                out = (f(cu + hu, cv + hv) - f(cu + hu, cv - hv) - f(cu - hu, cv + hv)
                       + f(cu - hu, cv - hv)) / (4 * hu * hv)
        return out[0] if scalar else out

    def normal(self, u, v):
        """Unit normals Su x Sv (3-D surfaces) -> (N, 3); zero where the surface is singular."""
        return unit_normals(self.derivative(u, v, 1, 0), self.derivative(u, v, 0, 1))


# ------------------------------------------------------------------------- B-spline surfaces

class BSplineSurface(_Surface):
    """Tensor-product B-spline surface; NURBS with weights (nu, nv).

    BSplineSurface(control_points (nu, nv, d), knots_u, knots_v, degree_u, degree_v,
    weights=None). Row i of the net runs along v.
    """

    def __init__(self, control_points, knots_u, knots_v, degree_u, degree_v, weights=None,
                 closed_u=False, closed_v=False):
        self.control_points = _points(control_points, ndim=3)
        nu, nv, _ = self.control_points.shape
        self.degree_u, self.degree_v = _count(degree_u, "degree_u"), _count(degree_v, "degree_v")
        self.knots_u = real_vector(knots_u, "knots_u")
        self.knots_v = real_vector(knots_v, "knots_v")
        _k.validate_knots(self.knots_u, n_control=nu, degree=self.degree_u, name="knots_u")
        _k.validate_knots(self.knots_v, n_control=nv, degree=self.degree_v, name="knots_v")
        self.weights = _weights(weights, (nu, nv))
        self.domain_u = (float(self.knots_u[self.degree_u]), float(self.knots_u[nu]))
        self.domain_v = (float(self.knots_v[self.degree_v]), float(self.knots_v[nv]))
        self.closed_u = flag_argument(closed_u, "closed_u")
        self.closed_v = flag_argument(closed_v, "closed_v")

    dimension = property(lambda self: self.control_points.shape[2])
    is_rational = property(lambda self: self.weights is not None)

    def __reduce__(self):  # pickle / copy: the public constructor's arrays
        return (type(self), (self.control_points, self.knots_u, self.knots_v, self.degree_u,
                             self.degree_v, self.weights, self.closed_u, self.closed_v))

    def evaluate(self, u, v, outside="error"):
        """Points at (u, v) pairs: (N,) each -> (N, d)."""
        return self.derivative(u, v, 0, 0, outside)

    def derivative(self, u, v, du=1, dv=0, outside="error"):
        """The (du, dv) partial derivative at (u, v) -> (N, d), any orders."""
        u, v, scalar = _uv(u, v)
        out = _k.bspline_surface_evaluate(self.control_points, self.weights, self.knots_u,
                                          degree_u=self.degree_u, knots_v=self.knots_v,
                                          degree_v=self.degree_v, u=u, v=v, du=_count(du, "du"),
                                          dv=_count(dv, "dv"), outside=_outside(outside))
        out = _overflow_checked(out, "derivative")
        return out[0] if scalar else out

    def normal(self, u, v):
        """Unit normals Su x Sv -> (N, 3); zero where the surface is singular. Normals do not
        change with the scale of the control points, tangents do: they are taken on the points
        divided by a power of two (exact) when those exceed 2^100 (a sphere of radius 1e308
        had tangents beyond doubles: its normals came back 0)."""
        big = float(np.abs(self.control_points).max())
        if big <= 2.0**100:
            return super().normal(u, v)
        cls, args = self.__reduce__()[:2]
        scaled = cls(np.ldexp(self.control_points, -np.frexp(big)[1]), *args[1:])
        return scaled.normal(u, v)


class BezierPatch(BSplineSurface):
    """Tensor-product Bézier patch of degrees (m, n): control_points (m+1, n+1, d), optional
    weights (m+1, n+1); domain [0, 1]^2."""

    def __init__(self, control_points, weights=None):
        P = _points(control_points, ndim=3)
        m, n = P.shape[0] - 1, P.shape[1] - 1
        ku = np.r_[np.zeros(m + 1), np.ones(m + 1)]
        kv = np.r_[np.zeros(n + 1), np.ones(n + 1)]
        super().__init__(P, ku, kv, m, n, weights)

    def __reduce__(self):
        return (type(self), (self.control_points, self.weights))


def nurbs_revolve(profile, closed_ends=None):
    """Revolves a planar NURBS profile given in (r, z) coordinates (a 2-D BSpline, r >= 0) about
    the z axis: an exact NURBS surface, u along the profile, v around (9-point circle)."""
    if not isinstance(profile, BSpline) or profile.dimension != 2:
        raise ValueError("profile: expected a 2-D lisse.curves.BSpline in (r, z)")
    circle = nurbs_circle()
    cu = circle.control_points
    wc = circle.weights
    P = profile.control_points
    wp = profile.weights if profile.weights is not None else np.ones(len(P))
    net = np.empty((len(P), len(cu), 3))
    net[:, :, 0] = P[:, :1] * cu[None, :, 0]
    net[:, :, 1] = P[:, :1] * cu[None, :, 1]
    net[:, :, 2] = P[:, 1:2]
    W = wp[:, None] * wc[None, :]
    return BSplineSurface(net, profile.knots, circle.knots, profile.degree, 2, W, closed_v=True)


def nurbs_sphere(center=(0.0, 0.0, 0.0), radius=1.0):
    """The exact sphere: a revolved semicircle (u from the south to the north pole, v around)."""
    radius = real_number(radius, "radius")
    if not radius > 0:
        raise ValueError(f"radius must be > 0, got {radius}")
    c = real_vector(center, "center", (3,))
    s = nurbs_revolve(circular_arc((0.0, 0.0), radius, -np.pi / 2, np.pi / 2))
    s.control_points = np.ascontiguousarray(s.control_points + c)
    return s


def nurbs_torus(center=(0.0, 0.0, 0.0), major=1.0, minor=0.25):
    """The exact torus about the z axis: a revolved circle of radius `minor` at distance
    `major`."""
    major, minor = real_number(major, "major"), real_number(minor, "minor")
    if not 0 < minor < major:
        raise ValueError(f"need 0 < minor < major, got minor={minor}, major={major}")
    c = real_vector(center, "center", (3,))
    s = nurbs_revolve(nurbs_circle((major, 0.0), minor))
    s.control_points = np.ascontiguousarray(s.control_points + c)
    s.closed_u = True
    return s


# ------------------------------------------------------------------------------ Bézier triangle

class BezierTriangle:
    """A Bézier triangle of degree n in d dimensions: control_points ((n+1)(n+2)/2, d) ordered
    row by row in t (node (i, j) at (s, t) = (i/n, j/n), index j(n+1) - j(j-1)/2 + i, as in the
    `bezier` package); optional weights. Parameters (s, t) with s, t >= 0, s + t <= 1."""

    def __init__(self, control_points, degree=None, weights=None):
        P = _point_view(control_points)  # the count checked before any copy
        m = len(P)
        if degree is None:
            degree = int(round((np.sqrt(8 * m + 1) - 3) / 2))
        # an integer >= 0: -3 passed (-2)(-1)/2 == 1 point, 1.5 passed 4 points as degree 1
        degree = _count(degree, "degree")
        if (degree + 1) * (degree + 2) // 2 != m:
            raise ValueError(f"control_points: {m} points is not (n+1)(n+2)/2 for degree {degree}")
        if degree > MAX_DEGREE:  # as Bézier patches: de Casteljau costs degree^3 / 6 per point,
            # and one of degree 300 took minutes to tessellate
            raise ValueError(f"degree: expected an integer 0..{MAX_DEGREE}, got {degree}")
        self.control_points, self.degree = _points(P), int(degree)
        self.weights = _weights(weights, (m,))

    dimension = property(lambda self: self.control_points.shape[1])

    def __reduce__(self):  # pickle / copy: the public constructor's arrays
        return (type(self), (self.control_points, self.degree, self.weights))

    @staticmethod
    def index(n, i, j):
        return j * (n + 1) - j * (j - 1) // 2 + i

    def evaluate(self, s, t, outside="error"):
        """Points at (s, t): (N,) each -> (N, d)."""
        s, t, scalar = _uv(s, t)
        st = np.ascontiguousarray(np.column_stack([s, t]))
        out = _k.bezier_triangle_evaluate(self.control_points, degree=self.degree,
                                          weights=self.weights, st=st, outside=_outside(outside))
        return out[0] if scalar else out

    def evaluate_barycentric(self, lam):
        """Points at barycentric coordinates lam (N, 3) summing to 1 (lam[:, 1] = s, lam[:, 2] = t)."""
        lam = real_array(lam, "lam", convert=False)  # the shape before any copy
        if lam.ndim != 2 or lam.shape[1] != 3:
            raise ValueError(f"lam: expected shape (N, 3), got {lam.shape}")
        lam = converted(lam, "lam")
        # lam[:, 0] was never read: (NaN, 1/2, 1/2) and (1/2, 1/2, 1/2) answered the point at
        # (0, 1/2, 1/2) without a word
        bad = ~(np.isfinite(lam).all(axis=1) & (np.abs(lam.sum(axis=1) - 1) <= 1e-12))
        if bad.any():
            i = int(np.argmax(bad))
            raise ValueError(f"lam[{i}] = {lam[i].tolist()}: expected finite barycentric "
                             f"coordinates summing to 1")
        return self.evaluate(lam[:, 1], lam[:, 2])


# ----------------------------------------------------------------- Coons, revolution, ruled

def _curve_on_unit(c):
    """c as a function of [0, 1] (curves are reparametrised affinely from their domain)."""
    if callable(getattr(c, "evaluate", None)):
        a, b = getattr(c, "domain", (0.0, 1.0))
        return lambda x: c.evaluate(a + (b - a) * np.asarray(x, float))
    if callable(c):
        return lambda x: np.asarray(c(np.asarray(x, float)), float)
    raise ValueError("expected a curve (with .evaluate) or a function of t in [0, 1]")


class CoonsPatch(ByConstructorArguments, _Surface):
    """Bilinearly blended Coons patch from four boundary curves, each over [0, 1] (curves are
    reparametrised from their domains): bottom c0(u) = S(u, 0), top c1(u) = S(u, 1),
    left d0(v) = S(0, v), right d1(v) = S(1, v). The corners must agree (ValueError otherwise).
    S = (1-v) c0 + v c1 + (1-u) d0 + u d1 - bilinear(corners)."""

    def __init__(self, bottom, top, left, right, tolerance=1e-9):
        tolerance = real_number(tolerance, "tolerance")
        if not (np.isfinite(tolerance) and tolerance >= 0):  # NaN let any corners through
            raise ValueError(f"tolerance: expected a finite number >= 0, got {tolerance!r}")
        self.c0, self.c1 = _curve_on_unit(bottom), _curve_on_unit(top)
        self.d0, self.d1 = _curve_on_unit(left), _curve_on_unit(right)
        dims = {f([0.0]).shape[-1] for f in (self.c0, self.c1, self.d0, self.d1)}
        if len(dims) != 1:
            raise ValueError(f"CoonsPatch: the four curves must have one dimension, got {sorted(dims)}")
        P00, P10 = self.c0([0.0])[0], self.c0([1.0])[0]
        P01, P11 = self.c1([0.0])[0], self.c1([1.0])[0]
        checks = [("bottom(0) vs left(0)", P00, self.d0([0.0])[0]),
                  ("bottom(1) vs right(0)", P10, self.d1([0.0])[0]),
                  ("top(0) vs left(1)", P01, self.d0([1.0])[0]),
                  ("top(1) vs right(1)", P11, self.d1([1.0])[0])]
        scale = max(np.ptp(np.array([P00, P10, P01, P11]), axis=0).max(), 1.0)
        for name, a, b in checks:
            if np.linalg.norm(a - b) > tolerance * scale:
                raise ValueError(f"CoonsPatch: corner mismatch {name}: {a} != {b}")
        self.corners = (P00, P10, P01, P11)

    def evaluate(self, u, v):
        u, v, scalar = _uv(u, v)
        P00, P10, P01, P11 = self.corners
        uu, vv = u[:, None], v[:, None]
        S = ((1 - vv) * self.c0(u) + vv * self.c1(u) + (1 - uu) * self.d0(v) + uu * self.d1(v)
             - ((1 - uu) * (1 - vv) * P00 + uu * (1 - vv) * P10 + (1 - uu) * vv * P01
                + uu * vv * P11))
        return S[0] if scalar else S


class RevolutionSurface(ByConstructorArguments, _Surface):
    """Surface of revolution about the z axis: u along the profile, v in [0, 2 pi] around.
    profile is a 2-D curve in (r, z) (anything with evaluate/domain), or a function r = g(z)
    with z over `interval`. Example: g(x) = -4/9 x^6 + 17/9 x^4 - 22/9 x^2 + 1 on [-1, 1]
    (a closed, pole-to-pole solid)."""

    closed_v = True

    def __init__(self, profile, interval=None):
        if callable(getattr(profile, "evaluate", None)):
            self._profile = profile.evaluate
            self._dprofile = getattr(profile, "derivative", None)
            self.domain_u = tuple(map(float, getattr(profile, "domain", (0.0, 1.0))))
        elif callable(profile):
            if interval is None:
                raise ValueError("interval: required when the profile is a function g(z)")
            g = profile
            self._profile = lambda z: np.column_stack([np.asarray(g(z), float) * np.ones_like(z), z])
            self._dprofile = None
            lo, hi = real_vector(interval, "interval", (2,))
            if not (np.isfinite([lo, hi]).all() and lo < hi):
                raise ValueError(f"interval: expected finite z0 < z1, got ({lo}, {hi})")
            self.domain_u = (float(lo), float(hi))
        else:
            raise ValueError("profile: expected a 2-D curve or a function g(z)")
        self.domain_v = (0.0, 2 * np.pi)
        # (r, z) pairs: a 3-D profile's third coordinate was dropped, a 1-D one an IndexError
        shape = np.shape(self._profile(np.array([self.domain_u[0]])))
        if shape != (1, 2):
            raise ValueError(f"profile: expected a curve in the (r, z) plane, (N, 2) points, got "
                             f"shape {shape} for one parameter")

    def evaluate(self, u, v):
        u, v, scalar = _uv(u, v)
        rz = self._profile(u)
        r, z = rz[:, 0], rz[:, 1]
        S = np.column_stack([r * np.cos(v), r * np.sin(v), z])
        return S[0] if scalar else S


class RuledSurface(ByConstructorArguments, _Surface):
    """Ruled surface S(u, v) = (1 - v) a(u) + v b(u) between two curves (over [0, 1] each)."""

    def __init__(self, a, b):
        self.a, self.b = _curve_on_unit(a), _curve_on_unit(b)
        da, db = (np.asarray(f([0.0])).shape[-1] for f in (self.a, self.b))
        if da != db:  # else numpy's "operands could not be broadcast" at the first evaluation
            raise ValueError(f"RuledSurface: the two curves must have one dimension, got {da} and "
                             f"{db}")

    def evaluate(self, u, v):
        u, v, scalar = _uv(u, v)
        S = (1 - v[:, None]) * self.a(u) + v[:, None] * self.b(u)
        return S[0] if scalar else S


# -------------------------------------------------------------------------------- continuity

def continuity(a, b, along="u", samples=17, tolerance=1e-9):
    """Continuity across the boundary where patch a ends and patch b begins: along="u" joins
    a(u = end, v) to b(u = start, v); along="v" joins a(u, v = end) to b(u, v = start); the
    other parameter runs over both domains in step. A dict {"C0", "G1", "C1", "C2": bool,
    "level"} (G1: equal tangent planes, i.e. parallel normals)."""
    if along not in ("u", "v"):
        raise ValueError("along: expected 'u' or 'v'")
    for name, x in (("a", a), ("b", b)):  # (AttributeError: 'int' object has no 'domain_v')
        if not all(hasattr(x, k) for k in ("evaluate", "derivative", "normal", "domain_u",
                                           "domain_v")):
            raise TypeError(f"{name}: expected a lisse.surfaces surface, got {type(x).__name__}")
    tolerance = real_number(tolerance, "tolerance")
    if not (np.isfinite(tolerance) and tolerance >= 0):  # NaN made every level "none"
        raise ValueError(f"tolerance: expected a finite number >= 0, got {tolerance!r}")
    samples = _count(samples, "samples", 1)
    check_elements(samples, f"samples: {samples} points on the boundary", 256)
    s = np.linspace(0, 1, samples)
    if along == "u":
        va = a.domain_v[0] + s * (a.domain_v[1] - a.domain_v[0])
        vb = b.domain_v[0] + s * (b.domain_v[1] - b.domain_v[0])
        ua, ub = np.full(samples, a.domain_u[1]), np.full(samples, b.domain_u[0])
        cross = (1, 0)
    else:
        ua = a.domain_u[0] + s * (a.domain_u[1] - a.domain_u[0])
        ub = b.domain_u[0] + s * (b.domain_u[1] - b.domain_u[0])
        va, vb = np.full(samples, a.domain_v[1]), np.full(samples, b.domain_v[0])
        cross = (0, 1)

    def same(x, y):
        scale = max(np.abs(x).max(), np.abs(y).max(), 1.0)
        return bool(np.abs(x - y).max() <= tolerance * scale)

    c0 = same(a.evaluate(ua, va), b.evaluate(ub, vb))
    c1 = c0 and same(a.derivative(ua, va, *cross), b.derivative(ub, vb, *cross))
    second = (2 * cross[0], 2 * cross[1])
    c2 = c1 and same(a.derivative(ua, va, *second), b.derivative(ub, vb, *second))
    g1 = c0 and same(np.abs(np.sum(a.normal(ua, va) * b.normal(ub, vb), axis=1)), np.ones(samples))
    level = "C2" if c2 else "C1" if c1 else "G1" if g1 else "C0" if c0 else "none"
    return {"C0": c0, "G1": bool(g1), "C1": c1, "C2": c2, "level": level}


# ------------------------------------------------------------------------------ tessellation
# The tessellators are lisse::surfaces (C++). A B-spline / NURBS surface is handed over as its
# arrays and evaluated by the kernel; any other surface through its evaluate(u, v), called from
# C++ once per batch (one batch per refinement level of the adaptive tessellators).

_ks = _lisse.surfaces
MAX_CELLS = 1 << 19  # default output budget (leaves / triangles), = kDefaultMaxCells


def _callback_dimension(surface, u, v):
    """The number of coordinates surface.evaluate answers at (u, v); ValueError in lisse's words
    when it is no (1, d) array (a scalar met "tuple index out of range")."""
    shape = np.shape(surface.evaluate(np.array([float(u)]), np.array([float(v)])))
    if len(shape) != 2 or shape[0] != 1:
        raise ValueError(f"surface.evaluate(u, v): expected an (N, d) array for N parameters, "
                         f"got shape {shape} for one")
    return shape[1]


def _kernel(surface):
    """The lisse::surfaces::Surface that evaluates `surface`."""
    if isinstance(surface, BSplineSurface) and type(surface).evaluate is BSplineSurface.evaluate:
        w = surface.weights
        return _ks.BSplineSurface(np.ascontiguousarray(surface.control_points, float),
                                  None if w is None else np.ascontiguousarray(w, float),
                                  surface.knots_u, degree_u=surface.degree_u,
                                  knots_v=surface.knots_v, degree_v=surface.degree_v,
                                  closed_u=bool(surface.closed_u),
                                  closed_v=bool(surface.closed_v))
    if not callable(getattr(surface, "evaluate", None)):
        raise ValueError(f"surface: expected an object with evaluate(u, v), got "
                         f"{type(surface).__name__}")
    try:  # (an AttributeError, or numpy's "could not convert string to float", before)
        (u0, u1), (v0, v1) = ((real_number(x, f"surface.{name}") for x in getattr(surface, name))
                              for name in ("domain_u", "domain_v"))
    except (AttributeError, TypeError, ValueError) as exc:
        raise ValueError(f"surface: expected domain_u and domain_v, two numbers each ({exc})") \
            from None
    dim = _callback_dimension(surface, u0, v0)
    return _ks.CallbackSurface(surface.evaluate, domain_u=(float(u0), float(u1)),
                               domain_v=(float(v0), float(v1)),
                               closed_u=bool(getattr(surface, "closed_u", False)),
                               closed_v=bool(getattr(surface, "closed_v", False)),
                               dimension=int(dim))


def _tolerance(surface, tolerance, what):
    """The tolerance, raised with a RuntimeWarning to 8 ulps of the surface's size (its largest
    coordinate on a 9 x 9 parameter grid) when below: finer cannot be resolved in double
    precision and would only refine every cell down to the budget."""
    tolerance = real_number(tolerance, "tolerance")
    if not tolerance > 0:
        raise ValueError(f"tolerance must be > 0, got {shown(tolerance)}")
    (u0, u1), (v0, v1) = surface.domain_u, surface.domain_v
    u, v = np.meshgrid(np.linspace(float(u0), float(u1), 9), np.linspace(float(v0), float(v1), 9))
    probe = np.asarray(surface.evaluate(u.ravel(), v.ravel()), dtype=float)
    floor = MIN_RELATIVE_TOLERANCE * float(np.abs(probe[np.isfinite(probe)]).max(initial=0.0))
    if tolerance < floor:
        warnings.warn(f"{what}: tolerance {tolerance:g} is below what double precision resolves "
                      f"for this surface; using {floor:g}", RuntimeWarning, stacklevel=3)
        return floor
    return tolerance


def _depth(value, name):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name}: expected an integer, got {shown(value)}")
    return _count(value, name, -2**31)  # full width before the kernel's int; its bounds follow


def tessellate(surface, nu=32, nv=32, triangles=False, return_uv=False):
    """Uniform grid of nu x nv cells -> Mesh of quads (or 2 nu nv triangles). A closed direction
    (surface.closed_u / closed_v, e.g. a revolution's seam) is welded, and a boundary that
    collapses to one point (a pole) becomes one vertex, its quads triangles: a closed surface
    gives a closed mesh. return_uv=True also returns the (V, 2) parameters of the vertices."""
    nu, nv = _count(nu, "nu", 1), _count(nv, "nv", 1)
    check_elements((nu + 1) * (nv + 1), f"tessellate: {nu} x {nv} cells", 128)
    mesh, uv = _ks.tessellate(_kernel(surface), nu=nu, nv=nv,
                              triangles=flag_argument(triangles, "triangles"))
    return (mesh, uv) if return_uv else mesh


def tessellate_quadtree(surface, tolerance, max_depth=8, min_depth=1, conforming=True,
                        return_uv=False, *, max_cells=MAX_CELLS):
    """Adaptive quadtree over the parameter domain: a cell is split while the surface at its
    four edge midpoints and its centre departs by more than half the `tolerance` (a safety
    factor for the points in between) from the cell's flat pieces, the bilinear interpolation of
    its corners and the two triangles of its diagonal. Those five points are the corners the
    split makes, so each evaluation is an output vertex or the certificate of a leaf; where the
    surface is quadratic over a cell the flat pieces are within 2/3 of the tolerance.
    conforming=False returns the leaves as quads (T-junctions, so cracks are possible);
    conforming=True (default) triangulates each leaf as a fan through the corners and every
    neighbour vertex on its edges (plus its centre when it has such hanging vertices), which is
    crack-free and watertight on closed surfaces.
    Bounds: 0 <= min_depth <= max_depth <= 24; at most `max_cells` leaves (ValueError beyond,
    naming the depth reached). A tolerance below 8 ulps of the surface's size is raised to
    that floor with a RuntimeWarning."""
    kernel = _kernel(surface)  # first: it names a surface argument that is none
    tolerance = _tolerance(surface, tolerance, "tessellate_quadtree")
    mesh, uv = _ks.tessellate_quadtree(kernel, tolerance=tolerance,
                                       max_depth=_depth(max_depth, "max_depth"),
                                       min_depth=_depth(min_depth, "min_depth"),
                                       conforming=flag_argument(conforming, "conforming"),
                                       max_cells=_depth(max_cells, "max_cells"))
    return (mesh, uv) if return_uv else mesh


def tessellate_48(surface, tolerance, max_depth=16, min_depth=2, return_uv=False, *,
                  max_cells=MAX_CELLS):
    """Adaptive 4-8 mesh: the domain square is cut along a diagonal and triangles are bisected
    at their hypotenuse while the surface at the midpoint of one of their three edges departs
    from the edge's chord by more than half the `tolerance` (those points are the vertices the
    next two bisections make; where the surface is quadratic over a triangle the flat triangle
    is within 2/3 of the tolerance); a triangle whose hypotenuse neighbour is coarser forces
    that neighbour's split first (diamonds), so the mesh is always conforming. Closed
    directions and poles are welded as in `tessellate`.
    Bounds: 0 <= min_depth <= max_depth <= 40; at most `max_cells` triangles (ValueError
    beyond). A tolerance below 8 ulps of the surface's size is raised to that floor with a
    RuntimeWarning."""
    kernel = _kernel(surface)  # first: it names a surface argument that is none
    tolerance = _tolerance(surface, tolerance, "tessellate_48")
    mesh, uv = _ks.tessellate_48(kernel, tolerance=tolerance,
                                 max_depth=_depth(max_depth, "max_depth"),
                                 min_depth=_depth(min_depth, "min_depth"),
                                 max_cells=_depth(max_cells, "max_cells"))
    return (mesh, uv) if return_uv else mesh


def tessellate_triangle(tri, n=16):
    """A Bézier triangle on a uniform triangular grid of n^2 triangles -> Mesh."""
    n = _count(n, "n", 1)
    check_elements(n * n, f"tessellate_triangle: {n}^2 triangles", 128)
    if not callable(getattr(tri, "evaluate", None)):
        raise TypeError(f"tri: expected a BezierTriangle or an object with evaluate(u, v), got "
                        f"{type(tri).__name__}")
    if isinstance(tri, BezierTriangle) and type(tri).evaluate is BezierTriangle.evaluate:
        w = tri.weights
        k = _ks.BezierTriangleSurface(np.ascontiguousarray(tri.control_points, float),
                                      degree=tri.degree,
                                      weights=None if w is None else np.ascontiguousarray(w, float))
    else:
        k = _ks.CallbackSurface(tri.evaluate, domain_u=(0.0, 1.0), domain_v=(0.0, 1.0),
                                dimension=int(_callback_dimension(tri, 0.0, 0.0)))
    return _ks.tessellate_triangle(k, n=n)[0]


def parametric_deviation(surface, mesh, uv, samples=4):
    """Max distance between the surface and the mesh's flat faces, measured at barycentric
    sample points of every triangle (fan-triangulated faces) mapped through the parameters:
    |S(sum b_i uv_i) - sum b_i P_i|. The measure the adaptive tessellators' tolerance bounds."""
    mesh_argument(mesh)
    a = real_array(uv, "uv", convert=False)  # the shape before any copy (as the kernel words it)
    if a.shape != (mesh.n_vertices, 2):
        raise ValueError(f"uv: expected shape ({mesh.n_vertices}, 2), one row per mesh vertex")
    a = converted(a, "uv")
    kernel = _kernel(surface)
    for k, (lo, hi) in enumerate((kernel.domain_u, kernel.domain_v)):
        # (uv = 5 on the unit square answered a deviation of 2.0, measured off the surface;
        # a tessellator's lo + (hi - lo) * i / n may round an ulp past hi: 1e-9 of the width)
        slack = 1e-9 * (hi - lo)
        out = ~((a[:, k] >= lo - slack) & (a[:, k] <= hi + slack)) & np.isfinite(a[:, k])
        if out.any():
            i = int(np.argmax(out))
            raise ValueError(f"uv[{i}] = {a[i].tolist()}: outside the surface's domain "
                             f"{'uv'[k]} in [{lo}, {hi}]")
    return _ks.parametric_deviation(kernel, mesh, a,
                                    samples=_count(samples, "samples", 1))


__all__ = ["BSplineSurface", "BezierPatch", "BezierTriangle", "CoonsPatch", "RevolutionSurface",
           "RuledSurface", "continuity", "nurbs_revolve", "nurbs_sphere", "nurbs_torus",
           "parametric_deviation", "tessellate", "tessellate_48", "tessellate_quadtree",
           "tessellate_triangle"]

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

import numpy as np

from . import _lisse
from ._pickling import ByConstructorArguments
from .curves import (BSpline, _outside, _params, _points, _weights, circular_arc, nurbs_circle)

_k = _lisse.curves


def _uv(u, v):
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
        us = np.linspace(*self.domain_u, nu + 1)
        vs = np.linspace(*self.domain_v, nv + 1)
        U, V = np.meshgrid(us, vs, indexing="ij")
        return self.evaluate(U.ravel(), V.ravel()).reshape(nu + 1, nv + 1, -1)

    def derivative(self, u, v, du=1, dv=0):
        """Partial derivative by central differences (surfaces with a kernel override this)."""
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
        a, b = self.derivative(u, v, 1, 0), self.derivative(u, v, 0, 1)
        n = np.cross(a, b)
        ln = np.linalg.norm(n, axis=-1, keepdims=True)
        return np.where(ln > 0, n / np.where(ln > 0, ln, 1), 0.0)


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
        self.degree_u, self.degree_v = int(degree_u), int(degree_v)
        self.knots_u = np.ascontiguousarray(np.asarray(knots_u, float))
        self.knots_v = np.ascontiguousarray(np.asarray(knots_v, float))
        if self.knots_u.ndim != 1 or self.knots_v.ndim != 1:
            raise ValueError("knots_u, knots_v: expected 1-D arrays")
        _k.validate_knots(self.knots_u, nu, self.degree_u, "knots_u")
        _k.validate_knots(self.knots_v, nv, self.degree_v, "knots_v")
        self.weights = _weights(weights, (nu, nv))
        self.domain_u = (float(self.knots_u[self.degree_u]), float(self.knots_u[nu]))
        self.domain_v = (float(self.knots_v[self.degree_v]), float(self.knots_v[nv]))
        self.closed_u, self.closed_v = bool(closed_u), bool(closed_v)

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
                                          self.degree_u, self.knots_v, self.degree_v, u, v,
                                          int(du), int(dv), _outside(outside))
        return out[0] if scalar else out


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
    if not radius > 0:
        raise ValueError(f"radius must be > 0, got {radius}")
    s = nurbs_revolve(circular_arc((0.0, 0.0), radius, -np.pi / 2, np.pi / 2))
    s.control_points = np.ascontiguousarray(s.control_points + np.asarray(center, float))
    return s


def nurbs_torus(center=(0.0, 0.0, 0.0), major=1.0, minor=0.25):
    """The exact torus about the z axis: a revolved circle of radius `minor` at distance
    `major`."""
    if not 0 < minor < major:
        raise ValueError(f"need 0 < minor < major, got minor={minor}, major={major}")
    s = nurbs_revolve(nurbs_circle((major, 0.0), minor))
    s.control_points = np.ascontiguousarray(s.control_points + np.asarray(center, float))
    s.closed_u = True
    return s


# ------------------------------------------------------------------------------ Bézier triangle

class BezierTriangle:
    """A Bézier triangle of degree n in d dimensions: control_points ((n+1)(n+2)/2, d) ordered
    row by row in t (node (i, j) at (s, t) = (i/n, j/n), index j(n+1) - j(j-1)/2 + i, as in the
    `bezier` package); optional weights. Parameters (s, t) with s, t >= 0, s + t <= 1."""

    def __init__(self, control_points, degree=None, weights=None):
        P = _points(control_points)
        m = len(P)
        if degree is None:
            degree = int(round((np.sqrt(8 * m + 1) - 3) / 2))
        if (degree + 1) * (degree + 2) // 2 != m:
            raise ValueError(f"control_points: {m} points is not (n+1)(n+2)/2 for degree {degree}")
        self.control_points, self.degree = P, int(degree)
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
        out = _k.bezier_triangle_evaluate(self.control_points, self.degree, self.weights, st,
                                          _outside(outside))
        return out[0] if scalar else out

    def evaluate_barycentric(self, lam):
        """Points at barycentric coordinates lam (N, 3) summing to 1 (lam[:, 1] = s, lam[:, 2] = t)."""
        lam = np.asarray(lam, float)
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
            self.domain_u = tuple(map(float, interval))
        else:
            raise ValueError("profile: expected a 2-D curve or a function g(z)")
        self.domain_v = (0.0, 2 * np.pi)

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

def _mesh(points, faces):
    """Mesh from points (V, 3) and a list of index tuples: repeated vertices inside a face are
    removed (welded seams / poles), faces left with < 3 vertices dropped, unused points dropped."""
    from . import _lisse as L

    clean = []
    for f in faces:
        g = []
        for x in f:
            if not g or g[-1] != x:
                g.append(x)
        while len(g) > 1 and g[0] == g[-1]:
            g.pop()
        if len(set(g)) == len(g) >= 3:
            clean.append(g)
    if not clean:
        raise ValueError("tessellation produced no faces")
    sizes = np.array([len(f) for f in clean], np.int32)
    verts = np.concatenate([np.asarray(f, np.int64) for f in clean])
    used, inverse = np.unique(verts, return_inverse=True)
    P = np.ascontiguousarray(np.asarray(points, float)[used])
    if P.shape[1] == 2:
        P = np.column_stack([P, np.zeros(len(P))])
    return L.Mesh(P, face_sizes=sizes, face_vertices=inverse.astype(np.int32)), used


def _degenerate(surface, side, samples=9):
    """Is the boundary u=lo/u=hi/v=lo/v=hi (side 0..3) a single point (a pole)?"""
    s = np.linspace(0, 1, samples)
    (u0, u1), (v0, v1) = surface.domain_u, surface.domain_v
    if side < 2:
        u = np.full(samples, (u0, u1)[side])
        v = v0 + s * (v1 - v0)
    else:
        v = np.full(samples, (v0, v1)[side - 2])
        u = u0 + s * (u1 - u0)
    p = surface.evaluate(u, v)
    corners = surface.evaluate(np.array([u0, u1, u0, u1]), np.array([v0, v0, v1, v1]))
    scale = max(np.ptp(corners, axis=0).max(), np.ptp(p, axis=0).max(), 1.0)
    return bool(np.ptp(p, axis=0).max() <= 1e-12 * scale)


def tessellate(surface, nu=32, nv=32, triangles=False, return_uv=False):
    """Uniform grid of nu x nv cells -> Mesh of quads (or 2 nu nv triangles). A closed direction
    (surface.closed_u / closed_v, e.g. a revolution's seam) is welded, and a boundary that
    collapses to one point (a pole) becomes one vertex, its quads triangles: a closed surface
    gives a closed mesh. return_uv=True also returns the (V, 2) parameters of the vertices."""
    nu, nv = int(nu), int(nv)
    if nu < 1 or nv < 1:
        raise ValueError(f"nu, nv must be >= 1, got {nu}, {nv}")
    us = np.linspace(*surface.domain_u, nu + 1)
    vs = np.linspace(*surface.domain_v, nv + 1)
    U, V = np.meshgrid(us, vs, indexing="ij")
    P = surface.evaluate(U.ravel(), V.ravel())
    idx = np.arange((nu + 1) * (nv + 1)).reshape(nu + 1, nv + 1)
    if getattr(surface, "closed_u", False):
        idx[nu, :] = idx[0, :]
    if getattr(surface, "closed_v", False):
        idx[:, nv] = idx[:, 0]
    for side in range(4):
        if _degenerate(surface, side):
            if side == 0:
                idx[0, :] = idx[0, 0]
            elif side == 1:
                idx[nu, :] = idx[nu, 0]
            elif side == 2:
                idx[:, 0] = idx[0, 0]
            else:
                idx[:, nv] = idx[0, nv]
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    if triangles:
        faces = list(zip(a, b, c)) + list(zip(a, c, d))
    else:
        faces = list(zip(a, b, c, d))
    mesh, used = _mesh(P, faces)
    if return_uv:
        return mesh, np.column_stack([U.ravel(), V.ravel()])[used]
    return mesh


def _flatness(surface, u0, u1, v0, v1):
    """Max distance between the surface and both the bilinear interpolation of its cell corners
    and the two flat triangles of the cell's diagonal split, on a 5 x 5 grid of each cell."""
    g = np.linspace(0, 1, 5)
    fr, fs = [a.ravel() for a in np.meshgrid(g, g, indexing="ij")]
    n = len(u0)
    cu = np.concatenate([u0, u1, u0, u1])
    cv = np.concatenate([v0, v0, v1, v1])
    C = surface.evaluate(cu, cv).reshape(4, n, -1)
    uu = (u0[:, None] + (u1 - u0)[:, None] * fr).ravel()
    vv = (v0[:, None] + (v1 - v0)[:, None] * fs).ravel()
    S = surface.evaluate(uu, vv).reshape(n, len(fr), -1)
    r, s = fr[None, :, None], fs[None, :, None]
    c00, c10, c01, c11 = (C[i][:, None] for i in range(4))
    B = (1 - r) * (1 - s) * c00 + r * (1 - s) * c10 + (1 - r) * s * c01 + r * s * c11
    # Triangles (00, 10, 11) below the diagonal r >= s and (00, 11, 01) above it.
    T = np.where(r >= s, c00 + r * (c10 - c00) + s * (c11 - c10),
                 c00 + s * (c01 - c00) + r * (c11 - c01))
    return np.maximum(np.linalg.norm(S - B, axis=2), np.linalg.norm(S - T, axis=2)).max(1)


def _quadtree_leaves(surface, tolerance, max_depth, min_depth):
    """Leaves (x, y, size) in integer coordinates on a 2^(max_depth+1) grid."""
    R = 1 << (max_depth + 1)
    (ua, ub), (va, vb) = surface.domain_u, surface.domain_v
    cells = np.array([[0, 0]], np.int64)
    size = R
    leaves = []
    for depth in range(max_depth + 1):
        x, y = cells[:, 0], cells[:, 1]
        u0 = ua + (ub - ua) * x / R
        u1 = ua + (ub - ua) * (x + size) / R
        v0 = va + (vb - va) * y / R
        v1 = va + (vb - va) * (y + size) / R
        if depth < min_depth:
            flat = np.zeros(len(cells), bool)
        elif depth == max_depth:
            flat = np.ones(len(cells), bool)
        else:
            flat = _flatness(surface, u0, u1, v0, v1) <= 0.5 * tolerance
        for cx, cy in cells[flat]:
            leaves.append((int(cx), int(cy), size))
        split = cells[~flat]
        if len(split) == 0:
            break
        h = size // 2
        cells = np.concatenate([split, split + [h, 0], split + [0, h], split + [h, h]])
        size = h
    return leaves, R


def _key_mapper(surface, R, collapse_poles=True):
    """Canonical integer vertex keys: seams of closed directions welded, poles collapsed."""
    cu, cv = getattr(surface, "closed_u", False), getattr(surface, "closed_v", False)
    poles = [collapse_poles and _degenerate(surface, s) for s in range(4)]

    def canon(x, y):
        if cu and x == R:
            x = 0
        if cv and y == R:
            y = 0
        if poles[0] and x == 0:
            return (0, -1)
        if poles[1] and x == R:
            return (R, -1)
        if poles[2] and y == 0:
            return (-1, 0)
        if poles[3] and y == R:
            return (-1, R)
        return (x, y)

    return canon, cu, cv


def _finish(surface, R, faces_xy, return_uv):
    """Faces given by integer (x, y) vertices -> Mesh (+ uv)."""
    canon, _, _ = _key_mapper(surface, R)
    keys, pos = {}, []
    faces = []
    for f in faces_xy:
        g = []
        for (x, y) in f:
            k = canon(x, y)
            if k not in keys:
                keys[k] = len(pos)
                pos.append(k if -1 not in k else (x, y))  # seams: the u = 0 / v = 0 copy
            g.append(keys[k])
        faces.append(g)
    xy = np.array(pos, float)
    (ua, ub), (va, vb) = surface.domain_u, surface.domain_v
    uv = np.column_stack([ua + (ub - ua) * xy[:, 0] / R, va + (vb - va) * xy[:, 1] / R])
    P = surface.evaluate(uv[:, 0], uv[:, 1])
    mesh, used = _mesh(P, faces)
    return (mesh, uv[used]) if return_uv else mesh


def tessellate_quadtree(surface, tolerance, max_depth=8, min_depth=1, conforming=True,
                        return_uv=False):
    """Adaptive quadtree over the parameter domain: a cell is split while the surface departs
    from its corners' bilinear interpolation by more than `tolerance` (measured at 9 interior
    points, against half the tolerance, a safety factor for the
    points in between). conforming=False returns the leaves as quads (T-junctions, so cracks are possible);
    conforming=True (default) triangulates each leaf as a fan through the corners and every
    neighbour vertex on its edges (plus its centre when it has such hanging vertices), which is
    crack-free and watertight on closed surfaces."""
    if not tolerance > 0:
        raise ValueError(f"tolerance must be > 0, got {tolerance}")
    leaves, R = _quadtree_leaves(surface, tolerance, int(max_depth), int(min_depth))
    if not conforming:
        faces = [[(x, y), (x + s, y), (x + s, y + s), (x, y + s)] for x, y, s in leaves]
        return _finish(surface, R, faces, return_uv)
    cu, cv = getattr(surface, "closed_u", False), getattr(surface, "closed_v", False)
    horiz, vert = {}, {}  # y -> xs on that line; x -> ys
    for x, y, s in leaves:
        for (px, py) in ((x, y), (x + s, y), (x + s, y + s), (x, y + s)):
            horiz.setdefault(py, set()).add(px)
            vert.setdefault(px, set()).add(py)
    if cu:  # u = 0 and u = R are the same line
        both = vert.get(0, set()) | vert.get(R, set())
        vert[0], vert[R] = set(both), set(both)
    if cv:
        both = horiz.get(0, set()) | horiz.get(R, set())
        horiz[0], horiz[R] = set(both), set(both)
    horiz = {k: np.array(sorted(v)) for k, v in horiz.items()}
    vert = {k: np.array(sorted(v)) for k, v in vert.items()}

    def inside(arr, a, b):
        i, j = np.searchsorted(arr, a, side="right"), np.searchsorted(arr, b, side="left")
        return arr[i:j]

    faces = []
    for x, y, s in leaves:
        ring = [(x, y)]
        ring += [(int(px), y) for px in inside(horiz[y], x, x + s)]
        ring.append((x + s, y))
        ring += [(x + s, int(py)) for py in inside(vert[x + s], y, y + s)]
        ring.append((x + s, y + s))
        ring += [(int(px), y + s) for px in inside(horiz[y + s], x, x + s)[::-1]]
        ring.append((x, y + s))
        ring += [(x, int(py)) for py in inside(vert[x], y, y + s)[::-1]]
        if len(ring) == 4:
            faces += [[ring[0], ring[1], ring[2]], [ring[0], ring[2], ring[3]]]
        else:
            c = (x + s // 2, y + s // 2)
            faces += [[c, ring[i], ring[(i + 1) % len(ring)]] for i in range(len(ring))]
    return _finish(surface, R, faces, return_uv)


def tessellate_48(surface, tolerance, max_depth=16, min_depth=2, return_uv=False):
    """Adaptive 4-8 mesh: the domain square is cut along a diagonal and triangles are bisected
    at their hypotenuse while the surface at the hypotenuse midpoint or the centroid departs from
    the flat triangle by more than half the `tolerance` (7 test points; the factor covers the
    points in between); a triangle whose hypotenuse neighbour is coarser
    forces that neighbour's split first (diamonds), so the mesh is always conforming. Closed
    directions and poles are welded as in `tessellate`."""
    if not tolerance > 0:
        raise ValueError(f"tolerance must be > 0, got {tolerance}")
    max_depth = int(max_depth)
    K = max_depth // 2 + 2
    R = 1 << K
    # Neighbours are found through seam-welded keys; poles collapse only in the output (an
    # edge along a pole is degenerate and must not pair triangles).
    canon, _, _ = _key_mapper(surface, R, collapse_poles=False)
    (ua, ub), (va, vb) = surface.domain_u, surface.domain_v

    tris = {}  # id -> (apex, b, c, depth), vertices as integer (x, y); hypotenuse b-c
    edges = {}  # canonical edge -> set of triangle ids
    next_id = [0]

    def ekey(p, q):
        a, b = canon(*p), canon(*q)
        return (a, b) if a <= b else (b, a)

    def add(t):
        i = next_id[0]
        next_id[0] += 1
        tris[i] = t
        a, b, c, _ = t
        for e in (ekey(a, b), ekey(b, c), ekey(c, a)):
            edges.setdefault(e, set()).add(i)
        return i

    def remove(i):
        a, b, c, _ = tris.pop(i)
        for e in (ekey(a, b), ekey(b, c), ekey(c, a)):
            edges[e].discard(i)

    def bisect(i):
        a, b, c, d = tris[i]
        m = ((b[0] + c[0]) // 2, (b[1] + c[1]) // 2)
        remove(i)
        return [add((m, a, b, d + 1)), add((m, c, a, d + 1))]

    def split(i):
        """Splits triangle i and its hypotenuse neighbour (forcing coarser neighbours first)."""
        a, b, c, d = tris[i]
        e = ekey(b, c)
        nbrs = [j for j in edges.get(e, ()) if j != i]
        if nbrs:
            j = nbrs[0]
            ja, jb, jc, _ = tris[j]
            if ekey(jb, jc) != e:
                split(j)
                nbrs = [k for k in edges.get(e, ()) if k != i]
                j = nbrs[0]
            return bisect(i) + bisect(j)
        return bisect(i)

    A, B, C, D = (0, 0), (R, 0), (R, R), (0, R)
    pending = [add((B, C, A, 0)), add((D, A, C, 0))]
    while pending:
        live = [i for i in pending if i in tris]
        if not live:
            break
        T = np.array([tris[i][:3] for i in live], float)  # (n, 3, 2)
        depth = np.array([tris[i][3] for i in live])
        # Flat-triangle error at 7 barycentric points (hypotenuse midpoint, centroid, ...).
        bary = np.array([[0, .5, .5], [1 / 3, 1 / 3, 1 / 3], [.5, .5, 0], [.5, 0, .5],
                         [.6, .2, .2], [.2, .6, .2], [.2, .2, .6]])
        q = np.einsum("kj,njc->nkc", bary, T).reshape(-1, 2)
        pts = np.concatenate([T.reshape(-1, 2), q])
        uv = np.column_stack([ua + (ub - ua) * pts[:, 0] / R, va + (vb - va) * pts[:, 1] / R])
        S = surface.evaluate(uv[:, 0], uv[:, 1])
        n = len(live)
        Sv = S[:3 * n].reshape(n, 3, -1)
        Sq = S[3 * n:].reshape(n, len(bary), -1)
        flat = np.einsum("kj,njc->nkc", bary, Sv)
        err = np.linalg.norm(Sq - flat, axis=2).max(1)
        want = ((err > 0.5 * tolerance) | (depth < min_depth)) & (depth < max_depth)
        pending = []
        for i, w in zip(live, want):
            if w and i in tris:
                pending += split(i)
    faces = [[a, b, c] for (a, b, c, _) in tris.values()]
    return _finish(surface, R, faces, return_uv)


def tessellate_triangle(tri, n=16):
    """A Bézier triangle on a uniform triangular grid of n^2 triangles -> Mesh."""
    n = int(n)
    ij = [(i, j) for j in range(n + 1) for i in range(n + 1 - j)]
    index = {p: k for k, p in enumerate(ij)}
    st = np.array(ij, float) / n
    P = tri.evaluate(st[:, 0], st[:, 1])
    faces = []
    for j in range(n):
        for i in range(n - j):
            faces.append((index[(i, j)], index[(i + 1, j)], index[(i, j + 1)]))
            if i + j + 2 <= n:
                faces.append((index[(i + 1, j)], index[(i + 1, j + 1)], index[(i, j + 1)]))
    return _mesh(P, faces)[0]


def parametric_deviation(surface, mesh, uv, samples=4):
    """Max distance between the surface and the mesh's flat faces, measured at barycentric
    sample points of every triangle (fan-triangulated faces) mapped through the parameters:
    |S(sum b_i uv_i) - sum b_i P_i|. The measure the adaptive tessellators' tolerance bounds."""
    P = np.asarray(mesh.points)
    sizes, fv = np.asarray(mesh.face_sizes), np.asarray(mesh.face_vertices)
    off = np.r_[0, np.cumsum(sizes)]
    tri = []
    for f in range(len(sizes)):
        v = fv[off[f]:off[f + 1]]
        tri += [(v[0], v[k], v[k + 1]) for k in range(1, len(v) - 1)]
    tri = np.array(tri)
    bs = [(a / samples, b / samples) for a in range(samples + 1) for b in range(samples + 1 - a)]
    worst = 0.0
    # A welded seam vertex carries u = 0; use the other end in faces that wrap around.
    for (b1, b2) in bs:
        b0 = 1 - b1 - b2
        UV = uv[tri]  # (T, 3, 2)
        for axis, closed, dom in ((0, getattr(surface, "closed_u", False), surface.domain_u),
                                  (1, getattr(surface, "closed_v", False), surface.domain_v)):
            if closed:
                span = dom[1] - dom[0]
                c = UV[:, :, axis]
                wrap = (c.max(1) - c.min(1)) > span / 2
                UV[:, :, axis] = np.where(wrap[:, None] & (c == dom[0]), dom[1], c)
        q = b0 * UV[:, 0] + b1 * UV[:, 1] + b2 * UV[:, 2]
        q = np.column_stack([np.clip(q[:, 0], *surface.domain_u), np.clip(q[:, 1], *surface.domain_v)])
        lin = b0 * P[tri[:, 0]] + b1 * P[tri[:, 1]] + b2 * P[tri[:, 2]]
        S = surface.evaluate(q[:, 0], q[:, 1])
        worst = max(worst, float(np.linalg.norm(S - lin, axis=1).max()))
    return worst


__all__ = ["BSplineSurface", "BezierPatch", "BezierTriangle", "CoonsPatch", "RevolutionSurface",
           "RuledSurface", "continuity", "nurbs_revolve", "nurbs_sphere", "nurbs_torus",
           "parametric_deviation", "tessellate", "tessellate_48", "tessellate_quadtree",
           "tessellate_triangle"]

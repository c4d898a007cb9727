"""Parametric curves: power-basis polynomials (naive / incremental / Horner), Hermite cubics,
Bézier curves of any degree and dimension (rational too), B-splines and NURBS, exact conics, and
their geometry: derivatives, splitting, knot insertion, degree elevation and reduction, bounding
boxes, arc length and its inverse, adaptive flattening and sampling, closest points, curve-curve
intersection (tangencies included) and continuity reports.

Everything is batched: parameters come in as arrays and points leave as ``(N, d)`` float64
arrays, computed in C++ (``lisse._lisse.curves``) without a Python loop per point.

Parameters outside the domain are handled as the caller says with ``outside=``:
``"error"`` (the default: ValueError naming the first offending index), ``"clamp"`` or
``"extrapolate"`` (the end polynomial pieces are continued).

>>> import numpy as np, lisse
>>> c = lisse.curves.Bezier([[0, 0], [1, 2], [3, 2], [4, 0]])
>>> c.evaluate([0.0, 0.5, 1.0])
array([[0. , 0. ],
       [2. , 1.5],
       [4. , 0. ]])
"""
from __future__ import annotations

from collections import namedtuple
from math import comb

import numpy as np

from . import _lisse

_k = _lisse.curves

#: Knots closer than this times the domain length are equal when a knot vector is classified.
KNOT_TOLERANCE = _k.KNOT_TOLERANCE
#: Highest degree the B-spline kernels accept.
MAX_DEGREE = _k.MAX_DEGREE
OUTSIDE = ("error", "clamp", "extrapolate")

ClosestPoint = namedtuple("ClosestPoint", "t point distance residual")
ClosestPoint.__doc__ = """Closest points on a curve: t (K,), point (K, d), distance (K,) and the
residual (K,): |C'(t) . (C(t) - P)| / (|C'(t)| |C(t) - P|), the cosine of the angle left between
the tangent and the connecting line (0 at an exact interior foot point; end points report 0)."""

_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)


# ----------------------------------------------------------------------------- validation helpers

def _points(a, name="control_points", ndim=2, min_rows=1):
    try:
        p = np.asarray(a, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name}: expected an array of numbers ({e})") from None
    if ndim == 2 and p.ndim == 1:
        p = p[:, None]
    if p.ndim != ndim:
        shape = "(n, d)" if ndim == 2 else "(nu, nv, d)"
        raise ValueError(f"{name}: expected a {shape} array, got shape {p.shape}")
    if p.shape[0] < min_rows or p.size == 0:
        raise ValueError(f"{name}: expected at least {min_rows} point(s), got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{name}: values must be finite")
    return np.ascontiguousarray(p)


def _weights(w, shape, name="weights"):
    if w is None:
        return None
    try:
        w = np.asarray(w, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name}: expected numbers ({e})") from None
    if w.shape != tuple(shape):
        raise ValueError(f"{name}: expected shape {tuple(shape)}, got {w.shape}")
    if not np.all(np.isfinite(w)) or np.any(w <= 0):
        i = int(np.argmax(~(np.isfinite(w) & (w > 0))))
        raise ValueError(f"{name}: weights must be finite and > 0 (weights.flat[{i}] = {w.flat[i]})")
    return np.ascontiguousarray(w)


def _params(t, name="t"):
    """-> (contiguous 1-D float64, was_scalar)."""
    try:
        a = np.asarray(t, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name}: expected numbers ({e})") from None
    if a.ndim > 1:
        raise ValueError(f"{name}: expected a scalar or a 1-D array, got shape {a.shape}")
    return np.ascontiguousarray(a.reshape(-1)), a.ndim == 0


def _outside(outside):
    if outside not in OUTSIDE:
        raise ValueError(f"outside: expected one of {OUTSIDE}, got {outside!r}")
    return outside


def _order(order):
    if int(order) != order or order < 0:
        raise ValueError(f"order: expected an integer >= 0, got {order!r}")
    return int(order)


def _homogeneous(p, w):
    return p if w is None else np.column_stack([p * w[:, None], w])


def _project(h, rational):
    return h if not rational else h[:, :-1] / h[:, -1:]


# ------------------------------------------------------------------------------------ polynomials

def poly_evaluate(coeffs, t, method="horner"):
    """Power-basis polynomial sum_i coeffs[i] t^i: coeffs (n+1,) or (n+1, d), t (N,) -> (N, d).
    method: "horner" (fused multiply-add, the default), "incremental" (running power) or "naive"
    (pow each term).

    >>> lisse.curves.poly_evaluate([1, 0, 1], [2.0])   # 1 + t^2
    array([[5.]])
    """
    c = _points(coeffs, "coeffs")
    t, _ = _params(t)
    return _k.poly_evaluate(c, t, method)


def power_to_bernstein(coeffs):
    """Power coefficients a_0..a_n ((n+1,) or (n+1, d)) -> Bernstein coefficients on [0, 1]:
    b_j = sum_{i<=j} C(j,i)/C(n,i) a_i."""
    a = _points(coeffs, "coeffs")
    n = len(a) - 1
    M = np.array([[comb(j, i) / comb(n, i) if i <= j else 0.0 for i in range(n + 1)]
                  for j in range(n + 1)])
    return M @ a


def bernstein_to_power(coeffs):
    """Bernstein coefficients b_0..b_n -> power coefficients:
    a_i = C(n,i) sum_{j<=i} (-1)^(i-j) C(i,j) b_j."""
    b = _points(coeffs, "coeffs")
    n = len(b) - 1
    M = np.array([[comb(n, i) * comb(i, j) * (-1) ** (i - j) if j <= i else 0.0
                   for j in range(n + 1)] for i in range(n + 1)])
    return M @ b


def bernstein_basis(n, t):
    """The n+1 Bernstein polynomials of degree n at t (N,) -> (N, n+1)."""
    t, _ = _params(t)
    i = np.arange(n + 1)
    binom = np.array([comb(n, k) for k in i], float)
    return binom * t[:, None] ** i * (1 - t[:, None]) ** (n - i)


# ------------------------------------------------------------------------------ the curve base

class _Curve:
    """Shared geometry for curves that provide evaluate(t), derivative(t, order) and a domain."""

    domain = (0.0, 1.0)

    def __call__(self, t, **kw):
        return self.evaluate(t, **kw)

    def _breaks(self):
        return np.array(self.domain, float)

    def _speed(self, t):
        return np.linalg.norm(self.derivative(t, 1, outside="clamp"), axis=1)

    # -- arc length ----------------------------------------------------------------------------
    def _pieces(self, tolerance):
        """A partition of the domain fine enough for 16-point Gauss-Legendre to converge to the
        relative tolerance, with the length of each piece."""
        b = self._breaks()
        edges = b
        prev = None
        for _ in range(14):
            a0, a1 = edges[:-1], edges[1:]
            h = (a1 - a0) / 2
            x = (a0 + a1)[:, None] / 2 + h[:, None] * _GL_X
            lengths = (self._speed(x.ravel()).reshape(x.shape) @ _GL_W) * h
            total = lengths.sum()
            if prev is not None and abs(total - prev) <= tolerance * max(total, 1e-300):
                return edges, lengths
            prev = total
            mid = (a0 + a1) / 2
            edges = np.sort(np.concatenate([edges, mid]))
        return edges, lengths

    def length(self, tolerance=1e-13):
        """Arc length over the whole domain (adaptive 16-point Gauss-Legendre, relative
        tolerance)."""
        return float(self._pieces(tolerance)[1].sum())

    def arc_length_parameter(self, s, tolerance=1e-13):
        """Inverse arc length: parameters t (N,) at which the arc length from the domain start is
        s (N,), 0 <= s <= length (ValueError otherwise). Newton on the Gauss-Legendre integral."""
        s, scalar = _params(s, "s")
        edges, lengths = self._pieces(tolerance)
        cum = np.concatenate([[0.0], np.cumsum(lengths)])
        L = cum[-1]
        bad = ~((s >= -1e-12 * L) & (s <= L * (1 + 1e-12)))
        if bad.any():
            i = int(np.argmax(bad))
            raise ValueError(f"s[{i}] = {s[i]} is outside [0, length = {L}]")
        s = np.clip(s, 0, L)
        j = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(lengths) - 1)
        a, b = edges[j], edges[j + 1]
        t = a + (b - a) * np.where(lengths[j] > 0, (s - cum[j]) / np.where(lengths[j] > 0, lengths[j], 1), 0)
        for _ in range(8):
            h = (t - a) / 2
            x = (a + t)[:, None] / 2 + h[:, None] * _GL_X
            partial = (self._speed(x.ravel()).reshape(x.shape) @ _GL_W) * h
            f = cum[j] + partial - s
            sp = self._speed(t)
            step = np.where(sp > 0, f / np.where(sp > 0, sp, 1), 0)
            t = np.clip(t - step, a, b)
            if np.all(np.abs(f) <= 1e-15 * max(L, 1e-300) + 1e-300):
                break
        return t[0] if scalar else t

    # -- sampling ------------------------------------------------------------------------------
    def sample_uniform(self, n):
        """n uniformly spaced parameters and their points: (t (n,), points (n, d))."""
        t = np.linspace(*self.domain, int(n))
        return t, self.evaluate(t)

    def sample_adaptive(self, tolerance, seed=0, initial=4, max_depth=30):
        """Adaptive sampling to a chord tolerance (see `sample_adaptive`): (t, points)."""
        return sample_adaptive(self.evaluate, self.domain, tolerance, seed=seed, initial=initial,
                               max_depth=max_depth)

    def flatten(self, tolerance):
        """A polyline (M, d) within `tolerance` of the curve."""
        return self.sample_adaptive(tolerance)[1]

    # -- closest point ------------------------------------------------------------------------
    def closest_point(self, points, samples_per_piece=16, seeds=3, iterations=30):
        """Closest points on the curve to query points (K, d): multi-seed (the `seeds` nearest of
        a dense sampling) then safeguarded Newton on C'(t).(C(t) - P) = 0, clamped to the domain.
        Returns ClosestPoint(t, point, distance, residual)."""
        q = _points(points, "points")
        d = self.evaluate(self.domain[0]).shape[-1]
        if q.shape[1] != d:
            raise ValueError(f"points: expected (K, {d}) for a {d}-D curve, got {q.shape}")
        b = self._breaks()
        ts = np.unique(np.concatenate([np.linspace(b[i], b[i + 1], samples_per_piece + 1)
                                       for i in range(len(b) - 1)]))
        ps = self.evaluate(ts)
        K = len(q)
        seeds = min(seeds, len(ts))
        cand = np.empty((K, seeds), int)
        for lo in range(0, K, 2048):
            d2 = ((q[lo:lo + 2048, None, :] - ps[None]) ** 2).sum(-1)
            cand[lo:lo + 2048] = np.argpartition(d2, seeds - 1, axis=1)[:, :seeds]
        lo_t, hi_t = self.domain
        qq = np.repeat(q, seeds, axis=0)
        t = ts[cand.ravel()]
        best = ((self.evaluate(t) - qq) ** 2).sum(1)
        for _ in range(iterations):
            c0 = self.evaluate(t)
            c1 = self.derivative(t, 1, outside="clamp")
            c2 = self.derivative(t, 2, outside="clamp")
            r = c0 - qq
            f = (c1 * r).sum(1)
            fp = (c2 * r).sum(1) + (c1 * c1).sum(1)
            step = np.where(fp > 0, f / np.where(fp > 0, fp, 1), np.sign(f) * 1e-3 * (hi_t - lo_t))
            tn = np.clip(t - step, lo_t, hi_t)
            dn = ((self.evaluate(tn) - qq) ** 2).sum(1)
            ok = dn <= best
            # A step that increased the distance is halved and retried next round.
            t = np.where(ok, tn, np.clip(t - step / 4, lo_t, hi_t))
            best = np.where(ok, dn, ((self.evaluate(t) - qq) ** 2).sum(1))
            if np.all(np.abs(step) <= 1e-16 * (hi_t - lo_t) + 1e-300):
                break
        best = best.reshape(K, seeds)
        pick = np.argmin(best, axis=1)
        t = t.reshape(K, seeds)[np.arange(K), pick]
        pt = self.evaluate(t)
        r = pt - q
        dist = np.linalg.norm(r, axis=1)
        c1 = self.derivative(t, 1, outside="clamp")
        denom = np.linalg.norm(c1, axis=1) * dist
        res = np.where(denom > 0, np.abs((c1 * r).sum(1)) / np.where(denom > 0, denom, 1), 0.0)
        at_end = (t <= lo_t) | (t >= hi_t)
        res = np.where(at_end, 0.0, res)
        return ClosestPoint(t, pt, dist, res)

    def bounding_box(self):
        """Exact axis-aligned bounding box (lo (d,), hi (d,)) from the Bézier pieces' extremes."""
        boxes = [p.bounding_box() for p in self.to_bezier()]
        return (np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0))


# -------------------------------------------------------------------------------------- Bézier

class Bezier(_Curve):
    """A Bézier curve of any degree and dimension; rational when `weights` (n+1,) are given.

    Bezier(control_points (n+1, d), weights=None). Domain [0, 1].

    >>> q = lisse.curves.Bezier([[1, 0], [1, 1], [0, 1]], weights=[1, 2 ** -0.5, 1])  # quarter circle
    >>> np.linalg.norm(q.evaluate(np.linspace(0, 1, 5)), axis=1)
    array([1., 1., 1., 1., 1.])
    """

    def __init__(self, control_points, weights=None):
        self.control_points = _points(control_points)
        self.weights = _weights(weights, (len(self.control_points),))
        self._knots = None

    degree = property(lambda self: len(self.control_points) - 1)
    dimension = property(lambda self: self.control_points.shape[1])
    is_rational = property(lambda self: self.weights is not None)

    def __reduce__(self):  # pickle / copy: the public constructor's arrays
        return (type(self), (self.control_points, self.weights))

    def __repr__(self):
        kind = "rational " if self.is_rational else ""
        return f"<lisse.curves.Bezier {kind}degree {self.degree} in {self.dimension}-D>"

    def homogeneous(self):
        """(n+1, d+1) points (w P, w) for rational curves, else the control points."""
        return _homogeneous(self.control_points, self.weights)

    @classmethod
    def _from_h(cls, h, rational):
        return cls(h[:, :-1] / h[:, -1:], h[:, -1]) if rational else cls(h)

    def evaluate(self, t, method="bernstein", outside="error"):
        """Points at t: scalar -> (d,), (N,) -> (N, d). method "bernstein" (fast) or
        "de-casteljau" (most accurate)."""
        t, scalar = _params(t)
        out = _k.bezier_evaluate(self.control_points, self.weights, t, method, _outside(outside))
        return out[0] if scalar else out

    def _as_bspline(self):
        n = self.degree
        knots = np.r_[np.zeros(n + 1), np.ones(n + 1)]
        return BSpline(self.control_points, knots, n, self.weights)

    def derivative(self, t, order=1, outside="error"):
        """order-th derivative at t -> (N, d) (hodographs for polynomial curves; the Leibniz
        quotient rule in homogeneous coordinates for rational ones)."""
        order = _order(order)
        t, scalar = _params(t)
        if order == 0:
            out = self.evaluate(t, outside=outside)
        elif self.is_rational:
            out = self._as_bspline().derivative(t, order, outside=outside)
        elif order > self.degree:
            _k.bezier_evaluate(self.control_points, None, t, "bernstein", _outside(outside))
            out = np.zeros((len(t), self.dimension))
        else:
            out = self.hodograph(order).evaluate(t, outside=outside)
        return out[0] if scalar else out

    def hodograph(self, order=1):
        """The derivative curve (polynomial curves only): degree n - order."""
        if self.is_rational:
            raise ValueError("hodograph: a rational curve's derivative is not a Bézier curve of "
                             "the same kind; use derivative(t, order)")
        p = self.control_points
        for k in range(order):
            if len(p) == 1:
                return Bezier(np.zeros((1, self.dimension)))
            p = (len(p) - 1) * np.diff(p, axis=0)
        return Bezier(p)

    def split(self, t=0.5):
        """De Casteljau split at t in (0, 1): (left, right) Bézier curves of the same degree."""
        t = float(t)
        if not 0 < t < 1:
            raise ValueError(f"t = {t} must be inside (0, 1) to split")
        h = np.ascontiguousarray(self.homogeneous())
        l, r = _k.bezier_split(h, t)
        return Bezier._from_h(l, self.is_rational), Bezier._from_h(r, self.is_rational)

    def segment(self, t0, t1):
        """The piece over [t0, t1] reparametrised to [0, 1] (blossom by two splits)."""
        if not 0 <= t0 < t1 <= 1:
            raise ValueError(f"segment: need 0 <= t0 < t1 <= 1, got ({t0}, {t1})")
        c = self
        if t1 < 1:
            c = c.split(t1)[0]
        if t0 > 0:
            c = c.split(t0 / t1)[1]
        return c

    def elevate(self, times=1):
        """Degree elevation (same curve, degree + times)."""
        h = self.homogeneous()
        for _ in range(int(times)):
            n = len(h) - 1
            a = np.arange(1, n + 1)[:, None] / (n + 1)
            mid = a * h[:-1] + (1 - a) * h[1:]
            h = np.vstack([h[:1], mid, h[-1:]])
        return Bezier._from_h(h, self.is_rational)

    @staticmethod
    def _elevation_matrix(n):
        """(n+2, n+1): degree n control points -> degree n+1."""
        E = np.zeros((n + 2, n + 1))
        for i in range(n + 2):
            if i <= n:
                E[i, i] += 1 - i / (n + 1)
            if i >= 1:
                E[i, i - 1] += i / (n + 1)
        return E

    def reduce_degree(self):
        """Least-squares degree reduction: the degree n-1 curve whose elevation is nearest to
        these control points (exact when the curve was elevated). End points are kept."""
        n = self.degree
        if n < 1:
            raise ValueError("reduce_degree: degree 0 cannot be reduced")
        h = self.homogeneous()
        E = self._elevation_matrix(n - 1)
        if n == 1:
            q = h[:1] * 0 + (h[0] + h[1]) / 2
        else:
            # Interpolate the ends, least squares for the interior.
            A = E[1:-1, 1:-1]
            rhs = h[1:-1] - np.outer(E[1:-1, 0], h[0]) - np.outer(E[1:-1, -1], h[-1])
            inner = np.linalg.lstsq(A, rhs, rcond=None)[0]
            q = np.vstack([h[:1], inner, h[-1:]])
        return Bezier._from_h(q, self.is_rational)

    def to_power(self):
        """Power-basis coefficients (n+1, d) of a polynomial curve."""
        if self.is_rational:
            raise ValueError("to_power: rational curves have no power form")
        return bernstein_to_power(self.control_points)

    @classmethod
    def from_power(cls, coeffs):
        """The Bézier curve of the power-basis polynomial coeffs (n+1, d)."""
        return cls(power_to_bernstein(coeffs))

    def to_bezier(self):
        return [self]

    def bounding_box(self):
        """Exact axis-aligned box (lo (d,), hi (d,)) from the end points and the real roots of
        each coordinate's derivative (numerator, for rational curves) inside (0, 1)."""
        ts = [0.0, 1.0]
        h = self.homogeneous()
        if self.is_rational:
            hp = bernstein_to_power(h)
            w = hp[:, -1]
            wd = np.polynomial.polynomial.polyder(w)
        else:
            hp = bernstein_to_power(self.control_points)
        P = np.polynomial.polynomial
        for c in range(self.dimension):
            a = hp[:, c]
            num = (P.polysub(P.polymul(P.polyder(a), w), P.polymul(a, wd))
                   if self.is_rational else P.polyder(a))
            num = np.trim_zeros(np.asarray(num, float), "b")
            if len(num) > 1:
                r = P.polyroots(num)
                r = r[np.abs(r.imag) < 1e-9].real
                ts.extend(r[(r > 0) & (r < 1)])
        pts = self.evaluate(np.clip(np.array(ts), 0, 1), method="de-casteljau")
        return pts.min(axis=0), pts.max(axis=0)

    def _flat(self, tolerance):
        """Max distance of the control points from the chord <= tolerance (the curve then lies
        within tolerance of the chord: convex hull)."""
        p = self.control_points
        a, b = p[0], p[-1]
        ab = b - a
        L2 = ab @ ab
        v = p[1:-1] - a
        if L2 > 0:
            s = np.clip(v @ ab / L2, 0, 1)
            dist = np.linalg.norm(v - s[:, None] * ab, axis=1)
        else:
            dist = np.linalg.norm(v, axis=1)
        return dist.max(initial=0.0) <= tolerance

    def flatten(self, tolerance, max_depth=40):
        """Adaptive flattening: recursive halving until each piece's control polygon is within
        tolerance of its chord, which bounds the curve-polyline distance. -> (M, d) polyline."""
        if not tolerance > 0:
            raise ValueError(f"tolerance must be > 0, got {tolerance}")
        out = [self.control_points[0]]
        stack = [(self, 0)]
        while stack:
            c, depth = stack.pop()
            if depth >= max_depth or c._flat(tolerance):
                out.append(c.control_points[-1])
                continue
            l, r = c.split(0.5)
            stack.append((r, depth + 1))
            stack.append((l, depth + 1))
        return np.array(out)

    def intersect(self, other, tolerance=1e-10):
        """Intersections with another curve: see `intersect`."""
        return intersect(self, other, tolerance)


def conic(p0, p1, p2, w):
    """The conic arc as a rational quadratic Bézier with middle weight w > 0 (ellipse w < 1,
    parabola w = 1, hyperbola w > 1)."""
    return Bezier(np.array([p0, p1, p2], float), [1.0, float(w), 1.0])


def circular_arc(center, radius, start_angle, end_angle):
    """An exact circular arc in the plane (angles in radians, end > start, sweep <= 2 pi) as a
    quadratic NURBS (one rational piece per quarter turn or less)."""
    c = np.asarray(center, float).reshape(-1)
    if c.shape != (2,):
        raise ValueError("center: circular_arc takes a 2-D center")
    if not radius > 0:
        raise ValueError(f"radius must be > 0, got {radius}")
    sweep = end_angle - start_angle
    if not 0 < sweep <= 2 * np.pi + 1e-15:
        raise ValueError(f"end_angle - start_angle must be in (0, 2 pi], got {sweep}")
    k = int(np.ceil(sweep / (np.pi / 2) - 1e-12))
    d = sweep / k
    ctrl, wts = [], []
    for i in range(k):
        a0 = start_angle + i * d
        am = a0 + d / 2
        if i == 0:
            ctrl.append(c + radius * np.array([np.cos(a0), np.sin(a0)]))
            wts.append(1.0)
        ctrl.append(c + radius / np.cos(d / 2) * np.array([np.cos(am), np.sin(am)]))
        wts.append(np.cos(d / 2))
        ctrl.append(c + radius * np.array([np.cos(a0 + d), np.sin(a0 + d)]))
        wts.append(1.0)
    inner = np.repeat(np.arange(1, k) / k, 2)
    knots = np.r_[0, 0, 0, inner, 1, 1, 1]
    return BSpline(np.array(ctrl), knots, 2, np.array(wts))


def nurbs_circle(center=(0.0, 0.0), radius=1.0, normal=None):
    """The exact circle as the classic 9-point quadratic NURBS (weights 1, sqrt(2)/2),
    parametrised over [0, 1] starting at center + radius e1. A 2-D center gives a plane circle;
    a 3-D center a circle in the plane through it orthogonal to `normal` (default z).

    >>> c = lisse.curves.nurbs_circle()
    >>> float(np.abs(np.linalg.norm(c.evaluate(np.linspace(0, 1, 1001)), axis=1) - 1).max()) < 1e-15
    True
    """
    c = np.asarray(center, float).reshape(-1)
    if c.shape not in ((2,), (3,)):
        raise ValueError(f"center: expected 2 or 3 coordinates, got {c.shape}")
    if not (np.isfinite(radius) and radius > 0):
        raise ValueError(f"radius must be finite and > 0, got {radius}")
    unit = np.array([[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [1, 0]],
                    float)
    h = np.sqrt(0.5)
    w = np.array([1, h, 1, h, 1, h, 1, h, 1])
    knots = np.array([0, 0, 0, .25, .25, .5, .5, .75, .75, 1, 1, 1])
    if c.shape == (2,):
        return BSpline(c + radius * unit, knots, 2, w)
    n = np.array([0, 0, 1.0]) if normal is None else np.asarray(normal, float)
    if n.shape != (3,) or not np.linalg.norm(n) > 0:
        raise ValueError("normal: expected a non-zero 3-vector")
    n = n / np.linalg.norm(n)
    e1 = np.cross(n, [1.0, 0, 0]) if abs(n[0]) < 0.9 else np.cross(n, [0, 1.0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    if normal is None:
        e1, e2 = np.array([1.0, 0, 0]), np.array([0, 1.0, 0])
    pts = c + radius * (unit[:, :1] * e1 + unit[:, 1:] * e2)
    return BSpline(pts, knots, 2, w)


# ------------------------------------------------------------------------------------- Hermite

def hermite_to_bezier(p0, m0, p1, m1):
    """Cubic Hermite data (points and derivatives at t = 0, 1) -> Bézier control points (4, d):
    p0, p0 + m0/3, p1 - m1/3, p1."""
    p0, m0, p1, m1 = (np.asarray(x, float) for x in (p0, m0, p1, m1))
    return np.array([p0, p0 + m0 / 3, p1 - m1 / 3, p1])


def hermite(p0, m0, p1, m1):
    """The Hermite cubic through p0, p1 with derivatives m0, m1, as a Bezier."""
    return Bezier(hermite_to_bezier(p0, m0, p1, m1))


def geometric_hermite(p0, d0, p1, d1, lengths=None):
    """Geometric Hermite cubic: only tangent *directions* d0, d1 are given; their magnitudes are
    `lengths` (two numbers) or, by default, the chord length |p1 - p0| (which reproduces circular
    arcs well for moderate turning angles)."""
    p0, d0, p1, d1 = (np.asarray(x, float) for x in (p0, d0, p1, d1))
    for name, d in (("d0", d0), ("d1", d1)):
        if not np.linalg.norm(d) > 0:
            raise ValueError(f"{name}: tangent direction must be non-zero")
    a, b = (np.linalg.norm(p1 - p0),) * 2 if lengths is None else lengths
    return hermite(p0, a * d0 / np.linalg.norm(d0), p1, b * d1 / np.linalg.norm(d1))


def hermite_spline(points, tangents):
    """A C1 piecewise Hermite curve through points (n, d) with tangents (n, d): a list of n-1
    cubic Bezier segments, segment i over [0, 1]."""
    p = _points(points, "points", min_rows=2)
    m = _points(tangents, "tangents")
    if m.shape != p.shape:
        raise ValueError(f"tangents: expected shape {p.shape}, got {m.shape}")
    return [hermite(p[i], m[i], p[i + 1], m[i + 1]) for i in range(len(p) - 1)]


# ------------------------------------------------------------------------------------- B-splines

def uniform_knots(n_control, degree, clamped=True, domain=(0.0, 1.0)):
    """A knot vector for n_control points: clamped (end knots repeated degree+1 times, uniform
    interior) or uniform unclamped (all knots equally spaced), domain [a, b] in both cases."""
    a, b = map(float, domain)
    if n_control < degree + 1:
        raise ValueError(f"n_control: a degree-{degree} B-spline needs >= {degree + 1} points")
    if clamped:
        inner = np.linspace(a, b, n_control - degree + 1)
        return np.r_[np.full(degree, a), inner, np.full(degree, b)]
    h = (b - a) / (n_control - degree)
    return a + h * np.arange(-degree, n_control + 1)


def knot_vector_kind(knots, degree):
    """Classifies a knot vector with the one documented tolerance (KNOT_TOLERANCE times the
    domain length): returns a set of words among "clamped", "unclamped", "uniform",
    "non-uniform"."""
    U = np.asarray(knots, float)
    p = int(degree)
    n = len(U) - p - 1
    L = U[n] - U[p]
    tol = KNOT_TOLERANCE * L
    clamped = (np.ptp(U[:p + 1]) <= tol) and (np.ptp(U[n:]) <= tol)
    if clamped:
        inner = U[p:n + 1]
    else:
        inner = U
    dif = np.diff(inner)
    uniform = bool(np.all(np.abs(dif - dif.mean()) <= tol))
    return {"clamped" if clamped else "unclamped", "uniform" if uniform else "non-uniform"}


def bspline_basis(knots, degree, t, order=0, outside="error"):
    """Cox-de Boor basis (or order-th derivatives) at t (N,): (values (N, degree+1), spans (N,));
    values[i, j] belongs to basis function spans[i] - degree + j."""
    U = np.ascontiguousarray(np.asarray(knots, float))
    t, _ = _params(t)
    return _k.bspline_basis(U, int(degree), t, _order(order), _outside(outside))


def bspline_basis_matrix(knots, degree, t, order=0, outside="error"):
    """Dense (N, n_control) matrix of all basis functions at t."""
    U = np.asarray(knots, float)
    vals, spans = bspline_basis(U, degree, t, order, outside)
    n = len(U) - degree - 1
    M = np.zeros((len(spans), n))
    cols = spans[:, None] - degree + np.arange(degree + 1)
    np.put_along_axis(M, cols, vals, axis=1)
    return M


class BSpline(_Curve):
    """B-spline curve; a NURBS curve when `weights` are given.

    BSpline(control_points (n, d), knots (n + degree + 1,), degree, weights=None (n,)).
    The domain is [knots[degree], knots[n]]; the knot vector may be clamped, unclamped, uniform
    or not (see knot_vector_kind and BSpline.periodic).

    >>> c = lisse.curves.BSpline([[0, 0], [1, 1], [2, 0], [3, 1]], [0, 0, 0, .5, 1, 1, 1], 2)
    >>> c.evaluate(0.5)
    array([1.5, 0.5])
    """

    def __init__(self, control_points, knots, degree, weights=None):
        self.control_points = _points(control_points)
        if int(degree) != degree:
            raise ValueError(f"degree: expected an integer, got {degree!r}")
        self.degree = int(degree)
        try:
            U = np.asarray(knots, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise ValueError(f"knots: expected numbers ({e})") from None
        if U.ndim != 1:
            raise ValueError(f"knots: expected a 1-D array, got shape {U.shape}")
        self.knots = np.ascontiguousarray(U)
        _k.validate_knots(self.knots, len(self.control_points), self.degree, "knots")
        self.weights = _weights(weights, (len(self.control_points),))
        self.domain = (float(U[self.degree]), float(U[len(self.control_points)]))

    dimension = property(lambda self: self.control_points.shape[1])
    is_rational = property(lambda self: self.weights is not None)
    n_control = property(lambda self: len(self.control_points))

    def __reduce__(self):  # pickle / copy: the public constructor's arrays
        return (type(self), (self.control_points, self.knots, self.degree, self.weights))

    def __repr__(self):
        kind = "NURBS" if self.is_rational else "BSpline"
        return (f"<lisse.curves.{kind} degree {self.degree}, {self.n_control} control points in "
                f"{self.dimension}-D, domain {self.domain}>")

    @classmethod
    def periodic(cls, control_points, degree, weights=None):
        """A closed C^(degree-1) curve on uniform knots: the first `degree` points are wrapped
        onto the end; domain [0, 1]."""
        p = _points(control_points)
        m = len(p)
        if m < degree + 1:
            raise ValueError(f"control_points: a periodic degree-{degree} curve needs > {degree} points")
        P = np.vstack([p, p[:degree]])
        w = None if weights is None else np.r_[np.asarray(weights, float), np.asarray(weights, float)[:degree]]
        n = len(P)
        knots = np.arange(-degree, n + 1, dtype=float) / m
        return cls(P, knots, degree, w)

    @classmethod
    def interpolate(cls, points, degree=3, parametrization="chord"):
        """The B-spline of `degree` through points (n, d): chord-length ("chord"),
        "centripetal" or "uniform" parameters, knots by averaging (Piegl & Tiller 9.8), the
        banded collocation system solved by LAPACK gbsv. The curve passes through point i at
        parameter params[i]; returns (curve, params)."""
        Q = _points(points, "points", min_rows=2)
        n = len(Q)
        p = min(int(degree), n - 1)
        if parametrization not in ("chord", "centripetal", "uniform"):
            raise ValueError("parametrization: expected 'chord', 'centripetal' or 'uniform'")
        seg = np.linalg.norm(np.diff(Q, axis=0), axis=1)
        if parametrization == "centripetal":
            seg = np.sqrt(seg)
        if parametrization == "uniform" or seg.sum() == 0:
            seg = np.ones(n - 1)
        if np.any(seg == 0):
            raise ValueError("points: consecutive points coincide; chord-length parameters need "
                             "distinct neighbours")
        u = np.r_[0, np.cumsum(seg)] / seg.sum()
        inner = np.array([u[j:j + p].mean() for j in range(1, n - p)])
        knots = np.r_[np.zeros(p + 1), inner, np.ones(p + 1)]
        vals, spans = bspline_basis(knots, p, u)
        # Band storage for scipy.linalg.solve_banded: bandwidth p on each side.
        from scipy.linalg import solve_banded
        ab = np.zeros((2 * p + 1, n))
        for j in range(p + 1):
            col = spans - p + j
            ab[p + np.arange(n) - col, col] = vals[:, j]
        P = solve_banded((p, p), ab, Q)
        return cls(P, knots, p), u

    def homogeneous(self):
        return _homogeneous(self.control_points, self.weights)

    def evaluate(self, t, outside="error"):
        """Points at t: scalar -> (d,), (N,) -> (N, d)."""
        t, scalar = _params(t)
        out = _k.bspline_evaluate(self.control_points, self.weights, self.knots, self.degree, t, 0,
                                  _outside(outside))
        return out[0] if scalar else out

    def derivative(self, t, order=1, outside="error"):
        """order-th derivative at t -> (N, d) (any order; zero beyond the degree for B-splines)."""
        t, scalar = _params(t)
        out = _k.bspline_evaluate(self.control_points, self.weights, self.knots, self.degree, t,
                                  _order(order), _outside(outside))
        return out[0] if scalar else out

    def basis(self, t, order=0):
        return bspline_basis_matrix(self.knots, self.degree, t, order)

    def _breaks(self):
        U = self.knots[self.degree:self.n_control + 1]
        return np.unique(U)

    # -- knot insertion ------------------------------------------------------------------------
    def insert_knot(self, u, times=1):
        """Boehm's algorithm: the same curve with knot u (domain[0] <= u < domain[1]) inserted
        `times` times; the multiplicity may not exceed the degree."""
        u = float(u)
        lo, hi = self.domain
        if not lo <= u < hi:
            raise ValueError(f"u = {u} must be in [{lo}, {hi}) to insert a knot")
        U = self.knots
        mult = int(np.sum(U == u))
        if mult + times > self.degree:
            raise ValueError(f"insert_knot: multiplicity {mult} + {times} would exceed the degree "
                             f"{self.degree}")
        h = self.homogeneous()
        p = self.degree
        for _ in range(int(times)):
            k = int(np.searchsorted(U, u, side="right")) - 1
            new = np.empty((len(h) + 1, h.shape[1]))
            new[:k - p + 1] = h[:k - p + 1]
            new[k + 1:] = h[k:]
            for i in range(k - p + 1, k + 1):
                a = (u - U[i]) / (U[i + p] - U[i])
                new[i] = (1 - a) * h[i - 1] + a * h[i]
            h = new
            U = np.insert(U, k + 1, u)
        return BSpline._from_h(h, U, p, self.is_rational)

    @staticmethod
    def _from_h(h, knots, degree, rational):
        if rational:
            return BSpline(h[:, :-1] / h[:, -1:], knots, degree, h[:, -1])
        return BSpline(h, knots, degree)

    def refine(self, new_knots):
        """Knot refinement: inserts every value of new_knots (repeats allowed)."""
        c = self
        for u in np.sort(np.asarray(new_knots, float).reshape(-1)):
            c = c.insert_knot(u)
        return c

    def _clamped(self):
        """An equal curve whose knot vector is clamped (end knots inserted to multiplicity p)."""
        p = self.degree
        lo, hi = self.domain
        c = self
        m = int(np.sum(c.knots[:p + 1] == lo))
        if m < p + 1 and np.sum(c.knots == lo) < p:
            c = c.insert_knot(lo, p - int(np.sum(c.knots == lo)))
        if np.sum(c.knots == hi) < p:
            r = c.reversed()
            r = r.insert_knot(-hi, p - int(np.sum(r.knots == -hi)))
            c = r.reversed()
        return c

    def reversed(self):
        """The same point set traversed backwards on [-hi, -lo]."""
        return BSpline(self.control_points[::-1], -self.knots[::-1], self.degree,
                       None if self.weights is None else self.weights[::-1])

    def to_bezier(self):
        """Decomposition into Bézier pieces: one (rational) Bezier per non-empty knot span, each
        over [0, 1]."""
        p = self.degree
        c = self._clamped()
        lo, hi = self.domain
        for u in np.unique(c.knots[(c.knots > lo) & (c.knots < hi)]):
            m = int(np.sum(c.knots == u))
            if m < p:
                c = c.insert_knot(u, p - m)
        # Now every distinct knot in the domain has multiplicity p: pieces share end points.
        h = c.homogeneous()
        start = int(np.searchsorted(c.knots, lo, side="right")) - 1 - p
        spans = len(np.unique(c.knots[(c.knots >= lo) & (c.knots <= hi)])) - 1
        pieces = []
        for s in range(spans):
            seg = h[start + s * p:start + s * p + p + 1]
            pieces.append(Bezier._from_h(seg, self.is_rational))
        return pieces

    def intersect(self, other, tolerance=1e-10):
        return intersect(self, other, tolerance)


# ------------------------------------------------------------------------- adaptive sampling

def sample_adaptive(f, domain, tolerance, seed=0, initial=4, max_depth=30, probes=3):
    """Adaptive sampling of a parametric curve f(t (N,)) -> (N, d) over domain (a, b): an
    interval is accepted when `probes` random points inside it (one near the middle, where it
    is split otherwise) lie within `tolerance` of its chord; else it is split at that randomised
    middle (45-55 %), so symmetric features cannot hide between probes. Level by level, batched.
    Deterministic for a given seed. -> (t (M,), points (M, d))."""
    if not tolerance > 0:
        raise ValueError(f"tolerance must be > 0, got {tolerance}")
    rng = np.random.default_rng(seed)
    a0, b0 = map(float, domain)
    edges = np.linspace(a0, b0, int(initial) + 1)
    a, b = edges[:-1], edges[1:]
    accepted = [np.array([a0, b0])]
    fa, fb = f(a), f(b)
    for depth in range(max_depth):
        if len(a) == 0:
            break
        h = b - a
        r = rng.random((len(a), probes))
        r[:, 0] = 0.45 + 0.1 * r[:, 0]
        r[:, 1:] = 0.05 + 0.9 * r[:, 1:]
        ts = a[:, None] + h[:, None] * r
        pts = f(ts.ravel()).reshape(len(a), probes, -1)
        ab = fb - fa
        L2 = (ab * ab).sum(1)
        v = pts - fa[:, None, :]
        s = np.clip((v * ab[:, None, :]).sum(2) / np.where(L2 > 0, L2, 1)[:, None], 0, 1)
        dist = np.linalg.norm(v - s[..., None] * ab[:, None, :], axis=2).max(1)
        ok = (dist <= tolerance) | (depth == max_depth - 1)
        accepted.append(b[ok])
        split = ~ok
        m = ts[split, 0]
        fm = pts[split, 0]
        a, b = np.concatenate([a[split], m]), np.concatenate([m, b[split]])
        fa, fb = np.concatenate([fa[split], fm]), np.concatenate([fm, fb[split]])
    t = np.unique(np.concatenate(accepted))
    return t, f(t)


def polyline_distance(points, polyline):
    """Distance of each point (K, d) to a polyline (M, d): (K,). Used to measure flattening."""
    q = np.asarray(points, float)
    P = np.asarray(polyline, float)
    a, b = P[:-1], P[1:]
    ab = b - a
    L2 = np.maximum((ab * ab).sum(1), 1e-300)
    out = np.empty(len(q))
    for lo in range(0, len(q), 512):
        v = q[lo:lo + 512, None, :] - a[None]
        s = np.clip((v * ab[None]).sum(2) / L2, 0, 1)
        out[lo:lo + 512] = np.linalg.norm(v - s[..., None] * ab[None], axis=2).min(1)
    return out


# ------------------------------------------------------------------------------- intersection

def _pieces_of(curve):
    """(Bezier pieces, their parameter intervals in the curve's domain)."""
    if isinstance(curve, Bezier):
        return [curve], [(0.0, 1.0)]
    if isinstance(curve, BSpline):
        b = curve._breaks()
        return curve.to_bezier(), list(zip(b[:-1], b[1:]))
    raise ValueError("intersect: expected lisse.curves.Bezier or BSpline curves")


def intersect(a, b, tolerance=1e-10, max_depth=64):
    """Intersections of two Bézier / B-spline / NURBS curves (same dimension): (s (K,), t (K,),
    points (K, d)) with a(s) = b(t), sorted by s.

    Recursive subdivision prunes piece pairs whose control-point boxes do not overlap (convex
    hull property, also for positive weights) until the pieces are flat within a fraction of the
    tolerance; each surviving pair's chord intersection (or, for nearly parallel chords, its
    closest approach) seeds Gauss-Newton on |a(s) - b(t)|^2, which also converges at tangencies
    where the Jacobian is singular. Candidates closer than sqrt(tolerance) in both parameters
    and whose refined points agree are merged, so a tangency is reported once."""
    pa, ia = _pieces_of(a)
    pb, ib = _pieces_of(b)
    if pa[0].dimension != pb[0].dimension:
        raise ValueError("intersect: curves of different dimensions")
    scale = max(np.ptp(np.vstack([p.control_points for p in pa + pb]), axis=0).max(), 1e-300)
    flat_tol = 1e-3 * np.sqrt(tolerance) * scale
    seeds = []

    def box(c):
        p = c.control_points
        return p.min(0), p.max(0)

    stack = []
    for i, x in enumerate(pa):
        for j, y in enumerate(pb):
            stack.append((x, ia[i][0], ia[i][1], y, ib[j][0], ib[j][1], 0))
    slack = 1e-9 * scale
    while stack:
        x, s0, s1, y, t0, t1, depth = stack.pop()
        (xl, xh), (yl, yh) = box(x), box(y)
        if np.any(xl > yh + slack) or np.any(yl > xh + slack):
            continue
        xf, yf = x._flat(flat_tol), y._flat(flat_tol)
        if (xf and yf) or depth >= max_depth:
            # Chord-chord closest approach as the seed.
            p0, p1 = x.control_points[0], x.control_points[-1]
            q0, q1 = y.control_points[0], y.control_points[-1]
            u, v = p1 - p0, q1 - q0
            A = np.array([[u @ u, -u @ v], [-u @ v, v @ v]])
            r = q0 - p0
            rhs = np.array([u @ r, -v @ r])
            try:
                su, tv = np.linalg.solve(A, rhs)
            except np.linalg.LinAlgError:
                su, tv = 0.5, 0.5
            if not (np.isfinite(su) and np.isfinite(tv)):
                su, tv = 0.5, 0.5
            su, tv = np.clip(su, 0, 1), np.clip(tv, 0, 1)
            seeds.append((s0 + su * (s1 - s0), t0 + tv * (t1 - t0)))
            continue
        xs = x.split(0.5) if not xf else (x,)
        ys = y.split(0.5) if not yf else (y,)
        sm, tm = (s0 + s1) / 2, (t0 + t1) / 2
        xr = [(xs[0], s0, sm), (xs[1], sm, s1)] if len(xs) == 2 else [(x, s0, s1)]
        yr = [(ys[0], t0, tm), (ys[1], tm, t1)] if len(ys) == 2 else [(y, t0, t1)]
        for (cx, a0, a1) in xr:
            for (cy, b0, b1) in yr:
                stack.append((cx, a0, a1, cy, b0, b1, depth + 1))
    if not seeds:
        d = pa[0].dimension
        return np.empty(0), np.empty(0), np.empty((0, d))
    S = np.array(seeds)
    s, t = S[:, 0].copy(), S[:, 1].copy()
    (alo, ahi), (blo, bhi) = a.domain, b.domain
    for _ in range(60):
        r = a.evaluate(s) - b.evaluate(t)
        da = a.derivative(s, 1, outside="clamp")
        db = -b.derivative(t, 1, outside="clamp")
        # Gauss-Newton with a tiny Levenberg term (singular at tangencies).
        g11, g12, g22 = (da * da).sum(1), (da * db).sum(1), (db * db).sum(1)
        lam = 1e-14 * (g11 + g22) + 1e-300
        g11, g22 = g11 + lam, g22 + lam
        r1, r2 = (da * r).sum(1), (db * r).sum(1)
        det = g11 * g22 - g12 * g12
        ds = (g22 * r1 - g12 * r2) / det
        dt = (g11 * r2 - g12 * r1) / det
        s = np.clip(s - ds, alo, ahi)
        t = np.clip(t - dt, blo, bhi)
        if np.all(np.abs(ds) + np.abs(dt) < 1e-15):
            break
    p = a.evaluate(s)
    err = np.linalg.norm(p - b.evaluate(t), axis=1)
    keep = err <= tolerance * max(scale, 1.0)
    s, t, p = s[keep], t[keep], p[keep]
    order = np.argsort(s)
    s, t, p = s[order], t[order], p[order]
    out = []
    merge = np.sqrt(tolerance)
    for i in range(len(s)):
        # Same parameters, or the same point (a closed curve's seam gives two parameters).
        if any((abs(s[i] - s[j]) < merge and abs(t[i] - t[j]) < merge)
               or np.linalg.norm(p[i] - p[j]) < merge * scale for j in out):
            continue
        out.append(i)
    return s[out], t[out], p[out]


# --------------------------------------------------------------------------------- continuity

def continuity(a, b, tolerance=1e-9):
    """Continuity where curve a ends and curve b begins (each parametrised over its own domain):
    a dict {"C0", "G1", "C1", "G2", "C2": bool, "level": the highest of C2 > C1 > G1 > C0 >
    "none" that holds}. Tolerances are relative to the size of the compared vectors."""
    ta, tb = a.domain[1], b.domain[0]

    def same(x, y):
        return np.linalg.norm(x - y) <= tolerance * max(np.linalg.norm(x), np.linalg.norm(y), 1.0)

    A = [a.derivative(ta, k) for k in range(3)]
    B = [b.derivative(tb, k) for k in range(3)]
    c0 = same(A[0], B[0])
    c1 = c0 and same(A[1], B[1])
    na, nb = np.linalg.norm(A[1]), np.linalg.norm(B[1])
    g1 = c0 and na > 0 and nb > 0 and same(A[1] / na, B[1] / nb)
    c2 = c1 and same(A[2], B[2])

    def curvature_vector(d1, d2):
        n2 = d1 @ d1
        return (d2 - (d2 @ d1) / n2 * d1) / n2

    g2 = g1 and same(curvature_vector(A[1], A[2]), curvature_vector(B[1], B[2]))
    level = "C2" if c2 else "C1" if c1 else "G1" if g1 else "C0" if c0 else "none"
    return {"C0": bool(c0), "G1": bool(g1), "C1": bool(c1), "G2": bool(g2), "C2": bool(c2),
            "level": level}


def continuity_report(segments, tolerance=1e-9):
    """Continuity at each joint of consecutive segments: a list of `continuity` dicts."""
    return [continuity(segments[i], segments[i + 1], tolerance) for i in range(len(segments) - 1)]


__all__ = ["Bezier", "BSpline", "ClosestPoint", "KNOT_TOLERANCE", "bernstein_basis",
           "bernstein_to_power", "bspline_basis", "bspline_basis_matrix", "circular_arc", "conic",
           "continuity", "continuity_report", "geometric_hermite", "hermite", "hermite_spline",
           "hermite_to_bezier", "intersect", "knot_vector_kind", "nurbs_circle", "poly_evaluate",
           "polyline_distance", "power_to_bernstein", "sample_adaptive", "uniform_knots"]

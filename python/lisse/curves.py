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

import warnings
from collections import namedtuple

import numpy as np

from . import _lisse
from ._validate import (check_elements, converted, count_argument, real_array, real_number,
                        real_vector, shown)

_k = _lisse.curves
_INT32_MAX = 2**31 - 1  # the kernels take int

#: Knots closer than this times the domain length are equal when a knot vector is classified.
KNOT_TOLERANCE = _k.KNOT_TOLERANCE
#: Highest degree the B-spline kernels accept.
MAX_DEGREE = _k.MAX_DEGREE
OUTSIDE = ("error", "clamp", "extrapolate")

ClosestPoint = namedtuple("ClosestPoint", "t point distance residual")
ClosestPoint.__doc__ = """Closest points on a curve: t (K,), point (K, d), distance (K,) and the
residual (K,): |C'(t) . (C(t) - P)| / (|C'(t)| |C(t) - P|), the cosine of the angle left between
the tangent and the connecting line (0 at an exact interior foot point; end points report 0)."""

#: Tolerances below this times the size of the data cannot be resolved in double precision;
#: adaptive algorithms raise them to that floor with a warning.
MIN_RELATIVE_TOLERANCE = _k.MIN_RELATIVE_TOLERANCE
#: Default bound on the points flatten / sample_adaptive / flatten_path return (ValueError past it).
DEFAULT_MAX_POINTS = _k.DEFAULT_MAX_POINTS


def _warn_clamped(asked, used, what):
    if used > asked:
        warnings.warn(f"{what}: tolerance {asked:g} is below what double precision resolves for "
                      f"this data; using {used:g}", RuntimeWarning, stacklevel=3)


def _tolerance(tolerance):
    if type(tolerance) is float and tolerance > 0:  # the usual case, without the ABC check
        return tolerance
    tolerance = real_number(tolerance, "tolerance")
    if not tolerance > 0:
        raise ValueError(f"tolerance must be > 0, got {tolerance}")
    return tolerance


def _count(value, name, lo=0, hi=_INT32_MAX):
    # checked at full width before the kernels' int (2**32 + 3 is not 3); NaN, inf, 1.5, bools
    # and non-numbers are refused in these words
    if isinstance(value, (float, np.floating)) and value.is_integer():
        value = int(value)
    return count_argument(value, name, lo, hi)


# ----------------------------------------------------------------------------- validation helpers

def _point_view(a, name="control_points", ndim=2, min_rows=1):
    """The points' shape checked on the argument as given, before any copy (a huge zero-stride
    view of the wrong shape, or of a shape that disagrees with another argument, is refused
    without the copy its shape implies)."""
    p = real_array(a, name, convert=False)
    if ndim == 2 and p.ndim == 1:
        p = p[:, None]
    if p.ndim != ndim:
        shape = "(n, d)" if ndim == 2 else "(nu, nv, d)"
        raise ValueError(f"{name}: expected a {shape} array, got shape {p.shape}")
    if p.shape[0] < min_rows or p.size == 0:
        raise ValueError(f"{name}: expected at least {min_rows} point(s), got shape {p.shape}")
    return p


def _points(a, name="control_points", ndim=2, min_rows=1, check=None):
    """Finite float64 points (n, d) (or (nu, nv, d)); check(view): a structural check of the
    shape (a degree cap) before the copy."""
    p = _point_view(a, name, ndim, min_rows)
    if check is not None:
        check(p)
    p = converted(p, name)
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{name}: values must be finite")
    return np.ascontiguousarray(p)


def _same_shape_points(*named):
    """Points given one by one (name, value): 1-D real arrays of one length."""
    out = [real_array(v, n, convert=False) for n, v in named]  # the shapes before any copy
    for (n, _), a in zip(named, out):
        if a.ndim != 1:
            raise ValueError(f"{n}: expected a 1-D array, got shape {a.shape}")
    for (n, _), a in zip(named[1:], out[1:]):
        if a.shape != out[0].shape:
            raise ValueError(f"{n}: expected {out[0].shape[0]} coordinates like {named[0][0]}, "
                             f"got {a.shape[0]}")
    return [converted(a, n) for (n, _), a in zip(named, out)]


def _weights(w, shape, name="weights"):
    if w is None:
        return None
    w = real_array(w, name, convert=False)  # the shape before any copy
    if w.shape != tuple(shape):
        raise ValueError(f"{name}: expected shape {tuple(shape)}, got {w.shape}")
    w = converted(w, name)
    if not np.all(np.isfinite(w)) or np.any(w <= 0):
        i = int(np.argmax(~(np.isfinite(w) & (w > 0))))
        raise ValueError(f"{name}: weights must be finite and > 0 (weights.flat[{i}] = {w.flat[i]})")
    return np.ascontiguousarray(w)


def _param_view(t, name):
    """t as given, a scalar or 1-D (checked before any copy: a huge broadcast view of the wrong
    shape was copied, 2.4 GB, before it was refused)."""
    a = real_array(t, name, convert=False)
    if a.ndim > 1:
        raise ValueError(f"{name}: expected a scalar or a 1-D array, got shape {a.shape}")
    return a


def _params(t, name="t", finite=False):
    """-> (contiguous 1-D float64, was_scalar). finite: NaN and infinities refused (for the
    functions with no domain to check t against, which answered NaN for a NaN t)."""
    a = _param_view(t, name)
    flat = converted(a.reshape(-1), name)  # (a 0-d or 1-D view: reshape makes no copy)
    if finite and not np.isfinite(flat).all():
        i = int(np.argmax(~np.isfinite(flat)))
        raise ValueError(f"{name}[{i}] = {flat[i]} is not finite")
    return flat, a.ndim == 0


def _overflow_checked(out, what):
    """out, or OverflowError naming the first parameter whose derivative exceeds doubles: a
    knot gap of 1e-200 makes the 2nd derivative ~1e400, which came back inf (and 0 * inf NaN)
    without a word."""
    bad = ~np.isfinite(out)
    if bad.any():
        i = int(np.argmax(bad.reshape(len(out), -1).any(axis=1)))
        raise OverflowError(f"{what}: the derivative at parameter {i} exceeds the largest double "
                            f"(knot gaps too small or control points too large for this order)")
    return out


def _outside(outside):
    if outside not in OUTSIDE:
        raise ValueError(f"outside: expected one of {OUTSIDE}, got {outside!r}")
    return outside


def _order(order):
    return _count(order, "order")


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
    t, _ = _params(t, finite=True)
    out = _k.poly_evaluate(c, t, method=method)
    bad = ~np.isfinite(out)
    if bad.any():  # (1 + 2 t + 3 t^2 at t = 1e200 came back inf without a word)
        i = int(np.argmax(bad.reshape(len(out), -1).any(axis=1)))
        raise OverflowError(f"poly_evaluate: the value at t[{i}] = {t[i]!r} exceeds the largest "
                            f"double")
    return out


MAX_BASIS_DEGREE = 1000  # beyond, binomial coefficients overflow double precision
#: Highest degree a Bézier curve is evaluated or split at: both are de Casteljau's degree^2
#: steps (per point; Bernstein sums are used up to degree 64 only, beyond they overflow), and
#: one split or evaluation of degree 200,000 took minutes.
MAX_DE_CASTELJAU_DEGREE = 10_000


def _de_casteljau_degree(curve, what):
    if curve.degree > MAX_DE_CASTELJAU_DEGREE:
        raise ValueError(f"{what}: degree {curve.degree} is above {MAX_DE_CASTELJAU_DEGREE} (de "
                         f"Casteljau's degree^2 steps per point)")


def _binomials(n):
    """C(m, l) for 0 <= m, l <= n as an (n+1, n+1) float table (0 where l > m): the running
    products of (m - t + 1) / t along l, rounded to the integers they are while those are exact
    in double precision."""
    m = np.arange(n + 1, dtype=float)[:, None]
    t = np.arange(1, n + 1, dtype=float)[None, :]
    B = np.hstack([np.ones((n + 1, 1)), np.cumprod((m - t + 1) / t, axis=1)])
    return np.where(B < 2.0**53, np.rint(B), B)


def _basis_degree(a, what):
    n = len(a) - 1
    if n > MAX_BASIS_DEGREE:
        raise ValueError(f"{what}: degree {n} is above {MAX_BASIS_DEGREE} (the binomial "
                         f"coefficients overflow double precision)")
    return n


def power_to_bernstein(coeffs):
    """Power coefficients a_0..a_n ((n+1,) or (n+1, d)) -> Bernstein coefficients on [0, 1]:
    b_j = sum_{i<=j} C(j,i)/C(n,i) a_i; n <= 1000."""
    a = _points(coeffs, "coeffs", check=lambda v: _basis_degree(v, "power_to_bernstein"))
    n = len(a) - 1
    # C(j,i)/C(n,i) = prod_{k<i} (j-k)/(n-k): running products along i, each factor <= 1 (no
    # overflow); the factor k = j is 0, so the entries i > j are 0
    j = np.arange(n + 1, dtype=float)[:, None]
    k = np.arange(n, dtype=float)[None, :]
    M = np.hstack([np.ones((n + 1, 1)), np.cumprod((j - k) / (n - k), axis=1)])
    return M @ a


def bernstein_to_power(coeffs):
    """Bernstein coefficients b_0..b_n -> power coefficients:
    a_i = C(n,i) sum_{j<=i} (-1)^(i-j) C(i,j) b_j. Ill-conditioned as the degree grows (the
    terms reach about 3^n / n and cancel); ValueError where they overflow double precision
    (from about degree 640)."""
    b = _points(coeffs, "coeffs", check=lambda v: _basis_degree(v, "bernstein_to_power"))
    n = len(b) - 1
    B = _binomials(n)
    i = np.arange(n + 1)
    with np.errstate(over="ignore", invalid="ignore"):
        M = B[n][:, None] * B  # B[i, j] = 0 for j > i
        a = (M * np.where((i[:, None] - i[None, :]) % 2, -1.0, 1.0)) @ b
    if not np.isfinite(a).all():  # C(n,i) C(i,j) reaches about 3^n / n
        raise ValueError(f"bernstein_to_power: degree {n}: the sums of C(n,i) C(i,j) b_j "
                         f"overflow double precision")
    return a


def bernstein_basis(n, t):
    """The n+1 Bernstein polynomials of degree n at t (N,) -> (N, n+1); n <= 1000 (beyond,
    the binomial coefficients overflow double precision)."""
    n = _count(n, "n", 0, MAX_BASIS_DEGREE)
    t, _ = _params(t, finite=True)
    check_elements(t.size * (n + 1), "bernstein_basis: (N, n+1) values", 8)
    i = np.arange(n + 1)
    binom = _binomials(n)[n]
    return binom * t[:, None] ** i * (1 - t[:, None]) ** (n - i)


# ------------------------------------------------------------------------------ the curve base

class _Curve:
    """Shared geometry of Bezier and BSpline, computed in C++ (lisse/curves/geometry.hpp) from
    the curve's arrays (`_arrays()`: control points, weights, knots or None, degree)."""

    domain = (0.0, 1.0)

    def __call__(self, t, **kw):
        return self.evaluate(t, **kw)

    def _breaks(self):
        return np.array(self.domain, float)

    # -- arc length ----------------------------------------------------------------------------
    def length(self, tolerance=1e-13):
        """Arc length over the whole domain (adaptive 16-point Gauss-Legendre, relative
        tolerance)."""
        P, w, U, p = self._arrays()
        return _k.length(P, w, U, degree=p, tolerance=_tolerance(tolerance))

    def arc_length_parameter(self, s, tolerance=1e-13):
        """Inverse arc length: parameters t (N,) at which the arc length from the domain start is
        s (N,), 0 <= s <= length (ValueError otherwise). Newton on the Gauss-Legendre integral."""
        s, scalar = _params(s, "s")
        P, w, U, p = self._arrays()
        t = _k.arc_length_parameter(P, w, U, degree=p, s=s, tolerance=_tolerance(tolerance))
        return t[0] if scalar else t

    # -- sampling ------------------------------------------------------------------------------
    def sample_uniform(self, n):
        """n uniformly spaced parameters and their points: (t (n,), points (n, d))."""
        n = _count(n, "n", 0, 2**62)
        check_elements(n * (self.dimension + 2), "sample_uniform: n points", 8)
        t = np.linspace(*self.domain, n)
        return t, self.evaluate(t)

    def sample_adaptive(self, tolerance, seed=0, initial=4, max_depth=30,
                        max_samples=DEFAULT_MAX_POINTS):
        """Adaptive sampling to a chord tolerance (see `sample_adaptive`): (t, points)."""
        return sample_adaptive(self.evaluate, self.domain, tolerance, seed=seed, initial=initial,
                               max_depth=max_depth, max_samples=max_samples)

    def flatten(self, tolerance, max_points=DEFAULT_MAX_POINTS):
        """A polyline (M, d) within `tolerance` of the curve."""
        return self.sample_adaptive(tolerance, max_samples=max_points)[1]

    # -- closest point ------------------------------------------------------------------------
    def closest_point(self, points, samples_per_piece=16, seeds=3, iterations=30):
        """Closest points on the curve to query points (K, d), certified: no point of the curve
        is nearer to a query than the distance returned by more than 1e-12 (size + distance),
        size being the curve's extent (a power of two at most twice its largest coordinate
        difference from the first control point). Returns ClosestPoint(t, point, distance,
        residual).

        A fast path finds the answer first: the `seeds` deepest local minima of a sampling
        (samples_per_piece + 1 samples per Bézier piece, uniform in t), each refined by
        safeguarded Newton on C'(t).(C(t) - P) = 0, clamped to the domain. Then branch and
        bound proves it or finds the nearer point: every stretch of the curve whose control
        points' box is nearer than the nearest sample (the convex hull property, which holds
        for positive weights too) is bounded below by the Bernstein coefficients of its squared
        distance (exact for rational pieces: the numerator's against the denominator's) and
        dropped when they show it is farther; the others are searched by Newton inside them and
        halved. The bound is tight where the distance is nearly constant (the centre of a
        circle), so whatever the weights, tangles or symmetry, the answer is the nearest point
        (among the points at double parameters: where weights 1e12 apart make the curve jump
        between neighbouring doubles t, the nearest of those). Weights more than 1e150 apart
        are refused (ValueError naming `weights`).

        Bounded: at most 2^16 halvings per query and 50 levels below a quarter piece. A query
        that reaches them (none is known) gets the nearest point found so far, a local minimum
        that may not be the nearest, and a UserWarning names it."""
        q = real_array(points, "points", convert=False)  # the shape before any copy
        if q.ndim != 2 or q.shape[1] != self.dimension:
            one = " (one point is [[x, y, ...]])" if q.ndim == 1 else ""
            raise ValueError(f"points: expected (K, {self.dimension}) for a {self.dimension}-D "
                             f"curve, got shape {q.shape}{one}")
        q = _points(q, "points")
        P, w, U, p = self._arrays()
        t, point, distance, residual, uncertified = _k.closest_point(
            P, w, U, degree=p, points=q,
            samples_per_piece=_count(samples_per_piece, "samples_per_piece", 1),
            seeds=_count(seeds, "seeds", 1), iterations=_count(iterations, "iterations"))
        if uncertified:
            shown_ = ", ".join(f"points[{k}]" for k in uncertified[:5])
            more = f" and {len(uncertified) - 5} more" if len(uncertified) > 5 else ""
            warnings.warn(f"closest_point: {shown_}{more} reached the certification's bound "
                          f"(2^16 halvings): the answer there is the nearest point found, which "
                          f"may be a local minimum, not the nearest point", UserWarning,
                          stacklevel=2)
        return ClosestPoint(t, point, distance, residual)

    def bounding_box(self):
        """Exact axis-aligned bounding box (lo (d,), hi (d,)) from the Bézier pieces' extremes."""
        P, w, U, p = self._arrays()
        return _k.bounding_box(P, w, U, degree=p)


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

    @classmethod
    def _trusted(cls, control_points, weights=None):
        """From arrays the C++ core produced (already checked): no validation pass."""
        c = cls.__new__(cls)
        c.control_points, c.weights = control_points, weights
        return c

    def _arrays(self):
        return self.control_points, self.weights, None, self.degree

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
        _de_casteljau_degree(self, "evaluate")
        out = _k.bezier_evaluate(self.control_points, self.weights, t, method=method,
                                 outside=_outside(outside))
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
            _k.bezier_evaluate(self.control_points, None, t, outside=_outside(outside))
            out = np.zeros((len(t), self.dimension))
        else:
            out = self.hodograph(order).evaluate(t, outside=outside)
        return out[0] if scalar else out

    def hodograph(self, order=1):
        """The derivative curve (polynomial curves only): degree n - order."""
        if self.is_rational:
            raise ValueError("hodograph: a rational curve's derivative is not a Bézier curve of "
                             "the same kind; use derivative(t, order)")
        order = _order(order)  # -1 would hand back the curve itself, 1.5 a raw TypeError
        p = self.control_points
        for k in range(order):
            # all zero: so are the higher ones; overflowed: refused below (each step is O(n):
            # order 40,000 of degree 50,000 took 4 s, most of it past the overflow)
            if len(p) == 1 or not p.any():
                return Bezier(np.zeros((max(len(p) - (order - k), 1), self.dimension)))
            if not np.isfinite(p).all():
                break
            with np.errstate(over="ignore", invalid="ignore"):  # (refused just below)
                p = (len(p) - 1) * np.diff(p, axis=0)
        if not np.isfinite(p).all():  # (Bezier(p) said "control_points: values must be finite")
            raise OverflowError(f"hodograph: the order-{order} derivative's control points exceed "
                                f"the largest double (control points too large for this order)")
        return Bezier(p)

    def split(self, t=0.5):
        """De Casteljau split at t in (0, 1): (left, right) Bézier curves of the same degree."""
        t = real_number(t, "t")
        if not 0 < t < 1:
            raise ValueError(f"t = {t} must be inside (0, 1) to split")
        _de_casteljau_degree(self, "split")
        h = np.ascontiguousarray(self.homogeneous())
        l, r = _k.bezier_split(h, t=t)
        return Bezier._from_h(l, self.is_rational), Bezier._from_h(r, self.is_rational)

    def segment(self, t0, t1):
        """The piece over [t0, t1] reparametrised to [0, 1] (blossom by two splits)."""
        t0, t1 = real_number(t0, "t0"), real_number(t1, "t1")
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
        p, w, _ = _k.bezier_elevate(self.control_points, self.weights,
                                   times=_count(times, "times"))
        return Bezier._trusted(p, w)

    def reduce_degree(self):
        """Least-squares degree reduction: the degree n-1 curve whose elevation is nearest to
        these control points (exact when the curve was elevated). End points are kept."""
        p, w, _ = _k.bezier_reduce(self.control_points, self.weights)
        return Bezier._trusted(p, w)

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
        """Exact axis-aligned box (lo (d,), hi (d,)) from the end points and the zeros of each
        coordinate's derivative (numerator, for rational curves) inside (0, 1)."""
        return _k.bounding_box(self.control_points, self.weights, None, degree=self.degree)

    def flatten(self, tolerance, max_depth=40, max_points=DEFAULT_MAX_POINTS):
        """Adaptive flattening: recursive halving until each piece's control polygon is within
        tolerance of its chord, which bounds the curve-polyline distance. -> (M, d) polyline.
        Bounded: ValueError past max_depth halvings or max_points points; a tolerance below
        double precision's resolution of the control points is raised to it with a warning."""
        tol = _tolerance(tolerance)
        floor = MIN_RELATIVE_TOLERANCE * float(np.abs(self.control_points).max())
        _warn_clamped(tol, floor, "flatten")
        pts, used = _k.bezier_flatten(self.control_points, self.weights, tolerance=tol,
                                      max_depth=_count(max_depth, "max_depth"),
                                      max_points=_count(max_points, "max_points", 2))
        return pts

    def intersect(self, other, tolerance=1e-10):
        """Intersections with another curve: see `intersect`."""
        return intersect(self, other, tolerance)


def conic(p0, p1, p2, w):
    """The conic arc as a rational quadratic Bézier with middle weight w > 0 (ellipse w < 1,
    parabola w = 1, hyperbola w > 1)."""
    P = _same_shape_points(("p0", p0), ("p1", p1), ("p2", p2))
    return Bezier(P, [1.0, real_number(w, "w"), 1.0])


def circular_arc(center, radius, start_angle, end_angle):
    """An exact circular arc in the plane (angles in radians, end > start, sweep <= 2 pi) as a
    quadratic NURBS (one rational piece per quarter turn or less)."""
    c = real_array(center, "center", convert=False)  # the size before any copy
    if c.size != 2:
        raise ValueError("center: circular_arc takes a 2-D center")
    c = converted(c, "center").reshape(-1)
    radius, start_angle, end_angle = (real_number(v, n) for v, n in (
        (radius, "radius"), (start_angle, "start_angle"), (end_angle, "end_angle")))
    if not radius > 0:
        raise ValueError(f"radius must be > 0, got {radius}")
    sweep = end_angle - start_angle
    if not 0 < sweep <= 2 * np.pi + 1e-15:
        raise ValueError(f"end_angle - start_angle must be in (0, 2 pi], got {sweep}")
    k = max(1, int(np.ceil(sweep / (np.pi / 2) - 1e-12)))  # a tiny sweep is still one piece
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
    c = real_array(center, "center", convert=False)  # the size before any copy
    if c.size not in (2, 3):
        raise ValueError(f"center: expected 2 or 3 coordinates, got {(c.size,)}")
    c = converted(c, "center").reshape(-1)
    radius = real_number(radius, "radius")
    if not (np.isfinite(radius) and radius > 0):
        raise ValueError(f"radius must be finite and > 0, got {radius}")
    unit = np.array([[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [1, 0]],
                    float)
    h = np.sqrt(0.5)
    w = np.array([1, h, 1, h, 1, h, 1, h, 1])
    knots = np.array([0, 0, 0, .25, .25, .5, .5, .75, .75, 1, 1, 1])
    if c.shape == (2,):
        return BSpline(c + radius * unit, knots, 2, w)
    n = np.array([0, 0, 1.0]) if normal is None else real_array(normal, "normal", convert=False)
    if n.shape != (3,) or not np.linalg.norm(n := converted(n, "normal")) > 0:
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
    p0, m0, p1, m1 = _same_shape_points(("p0", p0), ("m0", m0), ("p1", p1), ("m1", m1))
    return np.array([p0, p0 + m0 / 3, p1 - m1 / 3, p1])


def hermite(p0, m0, p1, m1):
    """The Hermite cubic through p0, p1 with derivatives m0, m1, as a Bezier."""
    return Bezier(hermite_to_bezier(p0, m0, p1, m1))


def geometric_hermite(p0, d0, p1, d1, lengths=None):
    """Geometric Hermite cubic: only tangent *directions* d0, d1 are given; their magnitudes are
    `lengths` (two numbers) or, by default, the chord length |p1 - p0| (which reproduces circular
    arcs well for moderate turning angles)."""
    p0, d0, p1, d1 = _same_shape_points(("p0", p0), ("d0", d0), ("p1", p1), ("d1", d1))
    for name, d in (("d0", d0), ("d1", d1)):
        if not np.linalg.norm(d) > 0:
            raise ValueError(f"{name}: tangent direction must be non-zero")
    a, b = (np.linalg.norm(p1 - p0),) * 2 if lengths is None else real_vector(lengths, "lengths", (2,))
    return hermite(p0, a * d0 / np.linalg.norm(d0), p1, b * d1 / np.linalg.norm(d1))


def hermite_spline(points, tangents):
    """A C1 piecewise Hermite curve through points (n, d) with tangents (n, d): a list of n-1
    cubic Bezier segments, segment i over [0, 1]."""
    p, m = _point_view(points, "points", min_rows=2), _point_view(tangents, "tangents")
    if m.shape != p.shape:  # (on the shapes, before any copy)
        raise ValueError(f"tangents: expected shape {p.shape}, got {m.shape}")
    p, m = _points(p, "points"), _points(m, "tangents")
    # all segments' control points at once; the Bezier objects then need no checks of their own
    # (an overflow is told below in lisse's words, not also as numpy's RuntimeWarning)
    with np.errstate(over="ignore", invalid="ignore"):
        ctrl = np.stack([p[:-1], p[:-1] + m[:-1] / 3, p[1:] - m[1:] / 3, p[1:]], axis=1)
    if not np.isfinite(ctrl).all():
        raise ValueError("points, tangents: the Hermite control points are not finite")
    return [Bezier._trusted(q) for q in ctrl]


# ------------------------------------------------------------------------------------- B-splines

def uniform_knots(n_control, degree, clamped=True, domain=(0.0, 1.0)):
    """A knot vector for n_control points: clamped (end knots repeated degree+1 times, uniform
    interior) or uniform unclamped (all knots equally spaced), domain [a, b] in both cases."""
    a, b = real_vector(domain, "domain", (2,))
    if not (np.isfinite(b - a) and a < b):  # NaN or inverted: knots of no curve
        raise ValueError(f"domain: expected finite a < b, got ({a}, {b})")
    n_control, degree = _count(n_control, "n_control", 1), _count(degree, "degree")
    check_elements(n_control + degree + 1, "uniform_knots: knots", 8)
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
    U = real_vector(knots, "knots")
    p = _count(degree, "degree")
    n = len(U) - p - 1
    if n < p + 1:  # a degree beyond the knots indexed past them (numpy's IndexError)
        raise ValueError(f"degree: a degree-{p} knot vector has at least {2 * p + 2} knots, "
                         f"got {len(U)}")
    # NaN, decreasing or over-repeated knots were classified too
    _k.validate_knots(np.ascontiguousarray(U), n_control=n, degree=p, name="knots")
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
    U = real_vector(knots, "knots")
    t, _ = _params(t)
    return _k.bspline_basis(U, degree=_count(degree, "degree"), t=t, order=_order(order),
                            outside=_outside(outside))


def bspline_basis_matrix(knots, degree, t, order=0, outside="error"):
    """Dense (N, n_control) matrix of all basis functions at t."""
    U = real_vector(knots, "knots")
    n = len(U) - _count(degree, "degree") - 1
    t, _ = _params(t)
    # the dense matrix is sized by the arguments: refused by the memory limit before numpy asks
    check_elements(t.size * max(n, 0), "bspline_basis_matrix: len(t) x n_control entries", 8)
    vals, spans = bspline_basis(U, degree, t, order, outside)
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
        self.degree = _count(degree, "degree")
        U = real_vector(knots, "knots")
        self.knots = np.ascontiguousarray(U)
        _k.validate_knots(self.knots, n_control=len(self.control_points), degree=self.degree,
                          name="knots")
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
        degree = _count(degree, "degree")  # "x" met `degree + 1` as a Python TypeError
        if m < degree + 1:
            raise ValueError(f"control_points: a periodic degree-{degree} curve needs > {degree} points")
        P = np.vstack([p, p[:degree]])
        w = None if weights is None else real_vector(weights, "weights")
        w = None if w is None else np.r_[w, w[:degree]]
        n = len(P)
        knots = np.arange(-degree, n + 1, dtype=float) / m
        return cls(P, knots, degree, w)

    @classmethod
    def interpolate(cls, points, degree=3, parametrization="chord"):
        """The B-spline of `degree` through points (n, d): chord-length ("chord"),
        "centripetal" or "uniform" parameters, knots by averaging (Piegl & Tiller 9.8), the
        banded collocation system solved by LAPACK gbsv. The curve passes through point i at
        parameter params[i]; returns (curve, params). n points take a degree up to n - 1: a
        higher one is lowered to it with a RuntimeWarning."""
        Q = _points(points, "points", min_rows=2)
        if parametrization not in ("chord", "centripetal", "uniform"):
            raise ValueError("parametrization: expected 'chord', 'centripetal' or 'uniform'")
        degree = _count(degree, "degree")
        if degree > len(Q) - 1:  # (the kernel lowered it without a word)
            warnings.warn(f"interpolate: {len(Q)} points take a degree of at most {len(Q) - 1}; "
                          f"using {len(Q) - 1}, not {degree}", RuntimeWarning, stacklevel=2)
        P, knots, p, u = _k.interpolate(Q, degree=degree, parametrization=parametrization)
        return cls._trusted(P, knots, p), u

    @classmethod
    def _trusted(cls, control_points, knots, degree, weights=None):
        """From arrays the C++ core produced (already checked): no validation pass."""
        c = cls.__new__(cls)
        c.control_points, c.knots, c.degree, c.weights = control_points, knots, int(degree), weights
        c.domain = (float(knots[c.degree]), float(knots[len(control_points)]))
        return c

    def _arrays(self):
        return self.control_points, self.weights, self.knots, self.degree

    def homogeneous(self):
        return _homogeneous(self.control_points, self.weights)

    def evaluate(self, t, outside="error"):
        """Points at t: scalar -> (d,), (N,) -> (N, d)."""
        t, scalar = _params(t)
        out = _k.bspline_evaluate(self.control_points, self.weights, self.knots,
                                  degree=self.degree, t=t, outside=_outside(outside))
        return out[0] if scalar else out

    def derivative(self, t, order=1, outside="error"):
        """order-th derivative at t -> (N, d) (any order; zero beyond the degree for B-splines)."""
        t, scalar = _params(t)
        out = _k.bspline_evaluate(self.control_points, self.weights, self.knots,
                                  degree=self.degree, t=t, order=_order(order),
                                  outside=_outside(outside))
        out = _overflow_checked(out, "derivative")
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
        P, w, U = _k.insert_knot(self.control_points, self.weights, self.knots,
                                 degree=self.degree, u=real_number(u, "u"),
                                 times=_count(times, "times"))
        return BSpline._trusted(P, U, self.degree, w)

    def refine(self, new_knots):
        """Knot refinement: inserts every value of new_knots (repeats allowed)."""
        x = real_array(new_knots, "new_knots").reshape(-1)
        P, w, U = _k.refine_knots(self.control_points, self.weights, self.knots,
                                  degree=self.degree, new_knots=x)
        return BSpline._trusted(P, U, self.degree, w)

    def reversed(self):
        """The same point set traversed backwards on [-hi, -lo]."""
        return BSpline(self.control_points[::-1], -self.knots[::-1], self.degree,
                       None if self.weights is None else self.weights[::-1])

    def to_bezier(self):
        """Decomposition into Bézier pieces: one (rational) Bezier per non-empty knot span, each
        over [0, 1]."""
        P, W, _ = _k.to_bezier(self.control_points, self.weights, self.knots, degree=self.degree)
        return _k.bezier_list(Bezier, P, W)

    def intersect(self, other, tolerance=1e-10):
        return intersect(self, other, tolerance)


# ------------------------------------------------------------------------- adaptive sampling

def sample_adaptive(f, domain, tolerance, seed=0, initial=4, max_depth=30, probes=3,
                    max_samples=DEFAULT_MAX_POINTS):
    """Adaptive sampling of a parametric curve f(t (N,)) -> (N, d) over domain (a, b): an
    interval is accepted when `probes` random points inside it (one near the middle, where it
    is split otherwise) lie within `tolerance` of its chord; else it is split at that randomised
    middle (45-55 %), so symmetric features cannot hide between probes. Level by level, batched
    (f is called once per level). Deterministic for a given seed. -> (t (M,), points (M, d)).

    Bounded: ValueError when intervals are still not within tolerance after `max_depth` levels
    or more than `max_samples` samples would be needed; a tolerance below what double precision
    resolves at the scale of the curve is raised to that floor with a RuntimeWarning."""
    tol = _tolerance(tolerance)
    try:
        a0, b0 = map(float, domain)
    except (TypeError, ValueError):
        raise ValueError(f"domain: expected two numbers (a, b), got {shown(domain)}") from None
    if not (np.isfinite(a0) and np.isfinite(b0) and a0 < b0):
        raise ValueError(f"domain: expected finite a < b, got ({a0}, {b0})")
    probe = np.asarray(f(np.array([a0, b0])), dtype=np.float64)
    if probe.ndim not in (1, 2) or len(probe) != 2:
        raise ValueError(f"f: expected an (N, d) array for N parameters, got shape {probe.shape}")
    dim = 1 if probe.ndim == 1 else probe.shape[1]
    seed = _count(seed, "seed", None) % 2 ** 64  # any integer; NaN or "x" named as `seed`
    # Warned before the work, which may end in a bound's error; the core applies the floor.
    floor = MIN_RELATIVE_TOLERANCE * float(np.abs(probe).max(initial=0.0))
    _warn_clamped(tol, floor, "sample_adaptive")
    t, pts, used = _k.sample_adaptive(f, dim=dim, a=a0, b=b0, tolerance=tol, seed=seed,
                                      initial=_count(initial, "initial", 1),
                                      max_depth=_count(max_depth, "max_depth"),
                                      probes=_count(probes, "probes", 1),
                                      max_samples=_count(max_samples, "max_samples", 2))
    if floor < tol:
        _warn_clamped(tol, used, "sample_adaptive")
    return t, pts


def polyline_distance(points, polyline):
    """Distance of each point (K, d) to a polyline (M, d): (K,). Used to measure flattening."""
    q, P = _point_view(points, "points"), _point_view(polyline, "polyline")
    if q.shape[1] != P.shape[1]:  # (on the shapes, before any copy)
        raise ValueError(f"points {q.shape} and polyline {P.shape} differ in dimension")
    return _k.polyline_distance(_points(q, "points"), _points(P, "polyline"))


# ------------------------------------------------------------------------------- intersection

class Intersections(tuple):
    """(s (K,), t (K,), points (K, d)): a(s) = b(t), sorted by s; unpacks as a 3-tuple. The
    attribute `overlaps` (M, 4) holds rows (s0, s1, t0, t1): parameter intervals on which the two
    curves coincide (t1 < t0 when b runs the other way); points inside them are not repeated."""

    def __new__(cls, s, t, points, overlaps):
        return _intersections(cls, s, t, points, overlaps)

    s = property(lambda self: self[0])
    t = property(lambda self: self[1])
    points = property(lambda self: self[2])

    def __reduce__(self):  # tuple's own pickled the 3 items without `overlaps`: loads failed
        return (type(self), (*self, self.overlaps))


def _intersections(cls, s, t, points, overlaps):
    # tuple's own constructor, called directly: `intersect` makes one per call, and the
    # Python-level __new__ with super() costs as much as a small intersection
    self = tuple.__new__(cls, (s, t, points))
    self.overlaps = overlaps
    return self


def intersect(a, b, tolerance=1e-10, max_depth=64, max_pairs=1 << 22):
    """Intersections of two Bézier / B-spline / NURBS curves (same dimension): an
    `Intersections` (s (K,), t (K,), points (K, d)) with a(s) = b(t), sorted by s, and
    `.overlaps` (M, 4): the parameter intervals (s0, s1, t0, t1) on which the curves coincide.

    Recursive subdivision prunes piece pairs whose control-point boxes do not overlap (convex
    hull property, also for positive weights), in the plane also those whose control points lie
    beyond each other's fat line (the band along the chord), until the pieces are flat within a
    fraction of the tolerance or nearly straight and crossing; each surviving pair's chord
    intersection (or, for nearly parallel chords, its closest approach) seeds Gauss-Newton on
    |a(s) - b(t)|^2, which also converges at tangencies where the Jacobian is singular.
    Candidates closer than sqrt(tolerance) in both parameters and whose refined points agree are
    merged, so a tangency is reported once. When far more candidate pairs survive than isolated
    intersections can explain, more distinct points are found than Bézout allows, or flat
    pieces lie alongside each other, the curves are checked for coincidence (piece ends of one
    lying on the other with the curves agreeing between) and the coincident stretches are
    reported as overlaps. Bounded by max_depth halvings and max_pairs live piece pairs
    (ValueError)."""
    if not (isinstance(a, (Bezier, BSpline)) and isinstance(b, (Bezier, BSpline))):
        raise ValueError("intersect: expected lisse.curves.Bezier or BSpline curves")
    if a.control_points.shape[1] != b.control_points.shape[1]:
        raise ValueError("intersect: curves of different dimensions")
    tol = _tolerance(tolerance)
    # (the defaults skip the check; an array is not compared with them: numpy's "truth value
    # of an array is ambiguous")
    if type(max_depth) is not int or type(max_pairs) is not int or max_depth != 64 \
            or max_pairs != 1 << 22:
        max_depth, max_pairs = _count(max_depth, "max_depth"), _count(max_pairs, "max_pairs", 1)
    (P, w, U, p), (Q, v, V, q) = a._arrays(), b._arrays()
    rows, overlaps = _k.intersect(P, Q, a_weights=w, a_knots=U, a_degree=p, b_weights=v,
                                  b_knots=V, b_degree=q, tolerance=tol, max_depth=max_depth,
                                  max_pairs=max_pairs)
    if overlaps is None:  # none found: an empty array made here costs less than an export
        overlaps = np.empty((0, 4))
    return _intersections(Intersections, rows[:, 0], rows[:, 1], rows[:, 2:], overlaps)


# --------------------------------------------------------------------------------- continuity

def continuity(a, b, tolerance=1e-9):
    """Continuity where curve a ends and curve b begins (each parametrised over its own domain):
    a dict {"C0", "G1", "C1", "G2", "C2": bool, "level": the highest of C2 > C1 > G1 > C0 >
    "none" that holds}. Tolerances are relative to the size of the compared vectors."""
    for name, c in (("a", a), ("b", b)):
        if not isinstance(c, _Curve):
            raise TypeError(f"{name}: expected a lisse.curves Bezier or BSpline, "
                            f"got {type(c).__name__}")
    if a.dimension != b.dimension:  # (numpy's "operands could not be broadcast" before)
        raise ValueError(f"a, b: curves of different dimensions ({a.dimension} and "
                         f"{b.dimension})")
    ta, tb = a.domain[1], b.domain[0]
    tolerance = real_number(tolerance, "tolerance")
    if not (np.isfinite(tolerance) and tolerance >= 0):  # NaN made every level "none"
        raise ValueError(f"tolerance: expected a finite number >= 0, got {tolerance!r}")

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
    # any iterable, walked once (a generator had "no len()"; a list() of it copied a huge
    # array's rows before the first was found to be no curve)
    out, before = [], None
    for i, segment in enumerate(segments):
        if i:
            out.append(continuity(before, segment, tolerance))
        before = segment
    return out


__all__ = ["Bezier", "BSpline", "ClosestPoint", "DEFAULT_MAX_POINTS", "Intersections",
           "KNOT_TOLERANCE", "MIN_RELATIVE_TOLERANCE", "bernstein_basis",
           "bernstein_to_power", "bspline_basis", "bspline_basis_matrix", "circular_arc", "conic",
           "continuity", "continuity_report", "geometric_hermite", "hermite", "hermite_spline",
           "hermite_to_bezier", "intersect", "knot_vector_kind", "nurbs_circle", "poly_evaluate",
           "polyline_distance", "power_to_bernstein", "sample_adaptive", "uniform_knots"]

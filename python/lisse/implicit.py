"""Implicit curves f(x, y) = 0, regions f <= 0 and surfaces f(x, y, z) = 0.

Expressions compile to a tape (a straight-line program) that every evaluator walks: batched
points, gradients by automatic differentiation, rigorous intervals (outward rounding of every
operation, transcendental functions included) and rigorous affine forms. Enumeration proves cells
empty with those enclosures; marching squares / cubes draw what remains.

>>> from lisse import implicit
>>> f = implicit.Function("x^2 + y^2 - 1", variables="xy")
>>> r = implicit.curve(f, (-1.5, 1.5, -1.5, 1.5), method="interval", depth=7)
>>> len(r.polylines), r.closed[0]
(1, True)

Convention everywhere: inside <=> f < 0, outside <=> f >= 0. Undefined = no surface: where f is
NaN (log or sqrt of a negative, 0/0, inf/inf of overflow, ...) it is neither inside nor outside;
a cell (square, cube or 4-8 triangle) with a NaN corner emits nothing, so no output point is NaN
and every point lies on a lattice edge whose two ends are defined, of opposite signs
(lisse/implicit/enumerate.hpp).
"""
from __future__ import annotations

import argparse
import functools
import math
import os
import warnings
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from . import _lisse
from ._progress import reporter
from ._validate import as_array, converted, count_argument, real_array, shown

__all__ = [
    "Function", "variables", "curve", "region", "surface", "Quadtree", "Bintree", "CurveResult",
    "RegionResult", "overestimation", "sphere", "box", "cylinder", "cone", "torus", "plane", "union",
    "intersection", "difference", "point_in_polygon", "classify", "bisect", "sqrt", "exp", "log",
    "sin", "cos", "tan", "minimum", "maximum", "CURVE_METHODS", "LOCATE", "ORACLES",
    "main_implicit", "add_implicit_parser", "capsule", "smooth_union", "smooth_intersection",
    "smooth_difference", "UNDEFINED", "NOWHERE",
]

CURVE_METHODS = ("uniform", "semi-adaptive", "pruned", "interval", "affine", "hybrid",
                 "optimistic", "four-eight")
LOCATE = ("midpoint", "linear", "bisection")
SURFACE_METHODS = ("uniform", "interval")
# range oracles: Moore's natural interval extension, affine arithmetic, the mean-value form,
# the second-order Taylor form (both centred forms on interval automatic differentiation), and the
# intersection of all four
ORACLES = ("interval", "affine", "mean-value", "taylor", "best")
# the bits of Function.interval's flags: f may be NaN somewhere in the box / f is NaN throughout it
UNDEFINED, NOWHERE = 1, 2


# ---- expressions ------------------------------------------------------------------------------

# The longest text the Python operators and solids build (about 0.5 s to compile).
MAX_EXPRESSION_LENGTH = 8_000_000


class Function:
    """A compiled expression f of 1-3 variables.

    Function("x^4 - 2*x^2 + y^2", variables="xy"); Python operators build the same tapes:
    ``x, y = variables("xy"); f = x**4 - 2*x**2 + y**2``.

    - ``f(points)``: (N, d) -> (N,) float64
    - ``f.gradient(points)``: (N, d) -> (N, d)
    - ``f.interval(lo, hi)``: box corners (N, d) each -> (lo (N,), hi (N,)) rigorous bounds
    - ``f.affine(lo, hi)``: the same from affine arithmetic
    - ``f.enclose(lo, hi, oracle)``: the same from any of ORACLES
    - ``f.derivative_enclosures(lo, hi, order)``: rigorous gradient (and Hessian) enclosures
    """

    def __init__(self, expression, variables: str = "xy"):
        if isinstance(expression, Function):
            expression = expression.expression
        if not isinstance(expression, str):
            raise ValueError(f"expression: expected a string or Function, got {type(expression).__name__}")
        if not isinstance(variables, str) or not variables.isascii():
            raise ValueError("variables: expected a string of 1-3 letters such as 'xy'")
        try:  # lone surrogates (os.fsdecode of undecodable bytes) cannot reach the parser
            expression.encode("utf-8")
        except UnicodeEncodeError as exc:
            raise ValueError(f"expression: character {expression[exc.start]!r} at column "
                             f"{exc.start + 1} is not valid text") from None
        self.expression = expression
        self.variables = variables
        self._compiled = _lisse.implicit.compile(expression, variables=variables)

    @property
    def _tape(self):
        # Functions combined by operators compile on first use: each combination re-parsed the
        # whole text, so a chain of n unions built one by one cost O(n^2) (1,000 spheres: 4 s).
        # Their text is valid by construction; only a nesting deeper than the parser's limit
        # can still fail, then, with the parser's message.
        if self._compiled is None:
            try:
                self._compiled = _lisse.implicit.compile(self.expression, variables=self.variables)
            except ValueError as exc:
                if "nested too deeply" not in str(exc):
                    raise
                raise ValueError(f"{exc} (a Function combined one operand at a time nests as "
                                 f"deep as the chain is long: pass the operands at once, as "
                                 f"union(*solids), to nest them as a balanced tree)") from None
        return self._compiled

    @classmethod
    def _combined(cls, expression, variables):
        f = cls.__new__(cls)
        f.expression, f.variables, f._compiled = expression, variables, None
        return f

    def __reduce__(self):
        # The compiled tape is a C++ object: travel as the source, compiled again on arrival.
        return (Function, (self.expression, self.variables))

    @classmethod
    def _from_tape(cls, tape):
        f = cls.__new__(cls)
        f.expression, f.variables, f._compiled = tape.source, tape.variables, tape
        return f

    @property
    def dims(self) -> int:
        return len(self.variables)

    @property
    def tape_length(self) -> int:
        """Number of clauses in the compiled tape (shared subexpressions counted once)."""
        return self._tape.size

    @property
    def tape(self) -> str:
        return str(self._tape)

    def __repr__(self):
        return f"Function({self.expression!r}, variables={self.variables!r})"

    def __str__(self):
        return self.expression

    def _points(self, points, name="points"):
        return converted(self._point_view(points, name), name)

    def _point_view(self, points, name):
        """The argument as given (N, d), its shape checked before any copy (a huge zero-stride
        view of the wrong shape was copied, 7.6 GB, before it was refused)."""
        p = real_array(points, name, convert=False)
        if p.ndim == 1 and self.dims > 1 and p.shape[0] == self.dims:
            p = p.reshape(1, -1)
        if p.ndim == 1:
            p = p.reshape(-1, 1)
        if p.ndim != 2 or p.shape[1] != self.dims:
            raise ValueError(f"{name}: expected shape (N, {self.dims}), got {np.shape(points)}")
        return p

    def __call__(self, points):
        """f at points (N, d) -> (N,) float64."""
        return self._tape.evaluate(self._points(points))

    def gradient(self, points):
        """Gradient by forward-mode automatic differentiation: (N, d) -> (N, d)."""
        return self._tape.gradient(self._points(points))[1]

    def interval(self, lo, hi, rounded: bool = True, flags: bool = False):
        """Rigorous enclosures over boxes: lo, hi (N, d) -> (lo (N,), hi (N,)) [, flags (N,)
        uint8: bit 1 (UNDEFINED) where f may be undefined (NaN) somewhere in the box, bit 2
        (NOWHERE, always with bit 1) where it is proved NaN at every point of the box: log or
        sqrt of an argument negative throughout, pow of a negative base with no integer
        exponent, and whatever takes such an operand (pow(NaN, 0) = pow(1, NaN) = 1 excepted);
        such a box has no defined value and its lo, hi mean nothing]. rounded=False is the same
        evaluator without outward rounding (not rigorous; for measurements and the mutation
        test)."""
        a, b = self._boxes(lo, hi)
        l, h, fl = self._tape.interval(a, b, rounded=rounded)
        return (l, h, fl) if flags else (l, h)

    def affine(self, lo, hi, rounded: bool = True):
        """Rigorous affine-arithmetic ranges over boxes: lo, hi (N, d) -> (lo (N,), hi (N,))."""
        a, b = self._boxes(lo, hi)
        return self._tape.affine(a, b, rounded=rounded)

    def _boxes(self, lo, hi):
        """Validated box corners (N, d) each."""
        a, b = self._point_view(lo, "lo"), self._point_view(hi, "hi")
        if a.shape != b.shape:
            raise ValueError(f"hi: shape {b.shape} differs from lo {a.shape}")
        a, b = converted(a, "lo"), converted(b, "hi")
        if np.isnan(a).any() or np.isnan(b).any():
            raise ValueError("lo, hi: NaN in a box corner")
        if (a > b).any():
            raise ValueError("lo, hi: a box has lo > hi")
        return a, b

    def enclose(self, lo, hi, oracle: str = "interval", rounded: bool = True):
        """Rigorous enclosures over boxes by a range oracle: lo, hi (N, d) -> (lo (N,), hi (N,)).

        oracle: interval (Moore's natural extension, = f.interval), affine (= f.affine),
        mean-value (f(c) + G(X).(X - c), G the interval gradient), taylor (f(c) + grad f(c).(X - c)
        + (X - c)^T H(X) (X - c) / 2, H the interval Hessian), best (the intersection of all).
        The centred forms are intersected with the natural extension and fall back to it where f
        may be undefined in the box. rounded=False: not rigorous (the mutation tests)."""
        _choice("oracle", oracle, ORACLES)
        a, b = self._boxes(lo, hi)
        return self._tape.enclose(a, b, oracle=oracle, rounded=rounded)

    def derivative_enclosures(self, lo, hi, order: int = 1, rounded: bool = True):
        """Interval automatic differentiation over boxes lo, hi (N, d): a dict with value (N, 2),
        gradient (N, d, 2) and, for order=2, hessian (N, d, d, 2) enclosures ([..., 0] lower,
        [..., 1] upper bounds), and undefined (N,) bool where f may be undefined in the box."""
        order = _int("order", order, 1, 2)
        a, b = self._boxes(lo, hi)
        v, g, h, fl = self._tape.derivatives(a, b, order=order, rounded=rounded)
        out = {"value": v, "gradient": g, "undefined": fl.astype(bool)}
        if order == 2:
            out["hessian"] = h
        return out

    def shorten(self, lo, hi) -> "Function":
        """The tape specialised to one box: min/max branches that the interval decides inside
        it are dropped (tape_length shrinks for CSG models)."""
        return Function._from_tape(self._tape.shorten(self._points(lo, "lo")[:1],
                                                      self._points(hi, "hi")[:1]))

    # operators build text and re-parse: the same tape as the equivalent string
    def _wrap(self, other):
        if isinstance(other, Function):
            if other.variables != self.variables:
                v = "".join(dict.fromkeys(self.variables + other.variables))
                return other.expression, v
            return other.expression, self.variables
        if isinstance(other, (int, float, np.floating, np.integer)):
            if not math.isfinite(float(other)):
                raise ValueError(f"constant: expected a finite number, got {other}")
            return repr(float(other)), self.variables
        raise ValueError(f"cannot combine a Function with {type(other).__name__}")

    def _bin(self, other, fmt):
        e, v = self._wrap(other)
        if len(v) > 3:
            raise ValueError("variables: more than 3 in total")
        # the text, not the tape (which shares repeated operands), grows with each combination:
        # a smooth blend repeats its operands, so nesting them doubled it each time (18 nested
        # smooth_unions were 93 MB of text and 6.5 s to build, 24 would be 6 GB); refused first
        size = len(fmt) + fmt.count("{a}") * len(self.expression) + fmt.count("{b}") * len(e)
        if size > MAX_EXPRESSION_LENGTH:
            raise ValueError(f"expression: combining these functions makes an expression of "
                             f"{size:,} characters, more than {MAX_EXPRESSION_LENGTH:,} (smooth "
                             f"blends repeat their operands, so nesting them doubles it each "
                             f"time); combine fewer")
        return Function._combined(fmt.format(a=self.expression, b=e), v)

    def __add__(self, o): return self._bin(o, "({a}) + ({b})")
    def __radd__(self, o): return self._bin(o, "({b}) + ({a})")
    def __sub__(self, o): return self._bin(o, "({a}) - ({b})")
    def __rsub__(self, o): return self._bin(o, "({b}) - ({a})")
    def __mul__(self, o): return self._bin(o, "({a}) * ({b})")
    def __rmul__(self, o): return self._bin(o, "({b}) * ({a})")
    def __truediv__(self, o): return self._bin(o, "({a}) / ({b})")
    def __rtruediv__(self, o): return self._bin(o, "({b}) / ({a})")
    def __pow__(self, o): return self._bin(o, "({a}) ^ ({b})")
    def __neg__(self): return Function._combined(f"-({self.expression})", self.variables)
    def __pos__(self): return self
    def __abs__(self): return Function._combined(f"abs({self.expression})", self.variables)

    def union(self, other): return union(self, other)
    def intersection(self, other): return intersection(self, other)
    def difference(self, other): return difference(self, other)


def _as_function(f, variables="xy") -> Function:
    if isinstance(f, Function):
        return f
    if isinstance(f, str):
        return Function(f, variables)
    raise ValueError(f"f: expected a Function or an expression string, got {type(f).__name__}")


def variables(names: str = "xy"):
    """The coordinate functions: ``x, y = variables("xy")``."""
    return tuple(Function(c, names) for c in names)


def _unary(name):
    def fn(f):
        f = _as_function(f)
        return Function(f"{name}({f.expression})", f.variables)
    fn.__name__ = name
    fn.__doc__ = f"{name}(f) as a Function."
    return fn


sqrt, exp, log, sin, cos, tan = (_unary(n) for n in ("sqrt", "exp", "log", "sin", "cos", "tan"))


def _balanced(op, operands):
    """op over all operands as a balanced tree (nesting log2 n deep, not n: a chain of 3,000
    would pass the parser's nesting limit of 2,000)."""
    fs = list(operands)  # (two at least: the callers' signatures ask for a and b)
    while len(fs) > 1:
        pairs = [_pair(op, fs[i], fs[i + 1]) for i in range(0, len(fs) - 1, 2)]
        fs = pairs + fs[len(fs) - len(fs) % 2:]
    return fs[0]


def _pair(op, a, b):
    a = _as_function(a, b.variables if isinstance(b, Function) else "xyz")
    return a._bin(b, op + "({a}, {b})")


def minimum(a, b, *more):
    """min(a, b, ...) (a union of solids); many operands nest as a balanced tree."""
    return _balanced("min", (a, b, *more))


def maximum(a, b, *more):
    """max(a, b, ...) (an intersection of solids); many operands nest as a balanced tree."""
    return _balanced("max", (a, b, *more))


# ---- validation -------------------------------------------------------------------------------

def _box(box, dims):
    b = real_array(box, "box", convert=False)  # the size before any copy
    if b.size != 2 * dims:
        raise ValueError(f"box: expected {2 * dims} numbers (min, max per axis), got {b.size}")
    b = converted(b, "box").ravel()
    if not np.isfinite(b).all():
        raise ValueError(f"box: NaN or infinite bound in {b.tolist()}")
    for a in range(dims):
        if not b[2 * a] < b[2 * a + 1]:
            raise ValueError(f"box: axis {a} has min {b[2 * a]} >= max {b[2 * a + 1]}")
        # a width beyond doubles makes every grid point NaN: surface() over [-1e308, 1e308]
        # returned an empty mesh for a sphere inside
        if not math.isfinite(float(b[2 * a + 1]) - float(b[2 * a])):
            raise ValueError(f"box: the width of axis {a}, {b[2 * a + 1]} - ({b[2 * a]}), "
                             f"overflows a double")
    return np.ascontiguousarray(b)


def _choice(name, value, allowed):
    if value not in allowed:
        raise ValueError(f"{name}: expected one of {', '.join(allowed)}; got {shown(value)}")
    return value


def _int(name, value, lo, hi):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        if isinstance(value, float) and math.isnan(value):
            raise ValueError(f"{name}: NaN")
        raise ValueError(f"{name}: expected an integer in {lo}..{hi}, got {shown(value)}")
    if not lo <= value <= hi:
        raise ValueError(f"{name}: expected {lo}..{hi}, got {value}")
    return int(value)


# ---- trees ------------------------------------------------------------------------------------

class _Tree:
    """A region tree over a box in d dimensions, held as its DF-expression: the preorder string
    of 'G' (grey, internal), 'B' (black: inside / full), 'W' (white: outside / empty) and, for
    enumeration trees, 'X' (boundary) and 'U' (undecided). Quadtrees (and octrees) split every
    axis at each level (child index = sum of bit a for the upper half along axis a); bintrees
    split one axis per level, cycling x, y, z, ... (dims 1-3, at most 40 splits per axis; the
    tree itself is C++, lisse/implicit/region_tree.hpp: locate and neighbours cost O(depth))."""

    split_all = True

    def __init__(self, df: str, dims: int = 2, box=None):
        if not isinstance(df, str):
            raise ValueError(f"df: expected a string of G, B, W, X, U, got {type(df).__name__}")
        dims = _int("dims", dims, 1, 3)
        self.box = _box(box if box is not None else [0.0, 1.0] * dims, dims)
        self._tree = _lisse.implicit.RegionTree(df, bintree=not self.split_all, dims=dims,
                                                box=self.box)

    @classmethod
    def _wrap(cls, tree, box):
        t = cls.__new__(cls)
        t._tree, t.box = tree, box
        return t

    @property
    def dims(self) -> int:
        return self._tree.dims

    @property
    def df(self) -> str:
        return self._tree.df

    @property
    def arity(self):
        return self._tree.arity

    # construction
    @classmethod
    def from_image(cls, image, box=None):
        """From a boolean (or 0/1) array with 2^k cells on every axis; array axis a is
        coordinate a (so a 2-D image indexed [ix, iy]). True = B."""
        img = np.asarray(image)
        if img.ndim < 1 or len(set(img.shape)) != 1 or img.shape[0] & (img.shape[0] - 1):
            raise ValueError(f"image: expected 2^k cells on every axis, got shape {img.shape}")
        if img.ndim > 3:
            raise ValueError(f"image: expected 1-3 axes, got {img.ndim}")
        b = _box(box if box is not None else [0.0, 1.0] * img.ndim, img.ndim)
        tree = _lisse.implicit.RegionTree.from_image(
            np.ascontiguousarray(img.astype(bool), dtype=np.uint8), bintree=not cls.split_all, box=b)
        return cls._wrap(tree, b)

    @classmethod
    def from_df(cls, df, dims=2, box=None):
        """Decodes a DF-expression (inverse of .df)."""
        return cls(df, dims, box)

    # queries
    def leaves(self):
        """[(symbol, lo (d,), hi (d,), level)] in preorder."""
        sym, lo, hi, level = self._tree.leaves()
        return list(zip(sym, lo, hi, level.tolist()))

    def to_image(self, level: int):
        """Rasterises to 2^level cells per axis for a quadtree (2^(level) cells along each axis
        after `level` splits of every axis); for a bintree `level` splits in total must be a
        multiple of dims. Values: 0 W, 1 B, 2 X, 3 U."""
        return self._tree.to_image(_int("level", level, 0, 40 * self.dims))

    def locate(self, point):
        """The leaf holding `point`: (symbol, lo, hi, level), or None outside the box. Points on
        a split plane belong to the upper child."""
        p = np.ascontiguousarray(point, dtype=np.float64).ravel()
        if p.size != self.dims:
            raise ValueError(f"point: expected {self.dims} coordinates, got {np.shape(point)}")
        i = self._tree.locate(p)
        return None if i < 0 else self._tree.leaf(i)

    def neighbours(self, leaf_index: int, axis: int, side: int):
        """Indices (into leaves()) of the leaves sharing a face with leaf `leaf_index` across
        its face on `axis` at side -1 (lower) or +1 (upper)."""
        leaf_index = _int("leaf_index", leaf_index, 0, self._tree.leaf_count - 1)
        axis = _int("axis", axis, 0, self.dims - 1)
        if side not in (-1, 1):
            raise ValueError(f"side: expected -1 or +1, got {side!r}")
        return self._tree.neighbours(leaf_index, axis=axis, side=int(side))

    def area(self) -> float:
        """Measure (area, volume) of the B leaves."""
        return self._tree.measure()

    def centroid(self):
        """Centroid of the B leaves, (d,)."""
        return self._tree.centroid()

    def _combine(self, other, op):
        if type(other) is not type(self) or other.dims != self.dims or not np.array_equal(other.box, self.box):
            raise ValueError("other: trees must be of the same kind, dimension and box")
        return self._wrap(getattr(self._tree, op)(other._tree), self.box)

    def union(self, other):
        """B where either is B (X/U count as not B)."""
        return self._combine(other, "union")

    def intersection(self, other):
        return self._combine(other, "intersection")

    def __eq__(self, other):
        return isinstance(other, _Tree) and self.df == other.df and self.dims == other.dims

    def __reduce__(self):
        return (type(self), (self.df, self.dims, self.box))

    def __repr__(self):
        return f"{type(self).__name__}(df={self.df[:40]!r}{'...' if len(self.df) > 40 else ''}, dims={self.dims})"


class Quadtree(_Tree):
    """Quadtree (octree in 3-D) as a DF-expression; see _Tree."""
    split_all = True


class Bintree(_Tree):
    """Bintree: one axis split per level, cycling the axes (Tamminen)."""
    split_all = False


# ---- curves and regions -----------------------------------------------------------------------

class _LazyQuadtree:
    """.quadtree built from .df and .box on first use (a deep uniform enumeration has millions
    of nodes: not worth parsing unless the tree is asked for)."""

    @functools.cached_property
    def quadtree(self) -> Quadtree | None:
        return None if self.df is None else Quadtree(self.df, 2, self.box)


@dataclass
class CurveResult(_LazyQuadtree):
    """polylines: list of (k, 2) arrays (a closed chain repeats its first point); closed: list
    of bool; quadtree: Quadtree of the enumeration (W empty, B full, X boundary, U undecided),
    built from its DF-expression df on first use (None for four-eight); cells (K, 4) leaf boxes
    x0 x1 y0 y1 with cell_class (K,) 0 W 1 B 2 X 3 U; ambiguous (A, 4) saddle cells; triangles
    (T, 3, 2) for four-eight; stats: evaluation counts; box: the enumerated box."""
    polylines: list
    closed: list
    df: str | None
    cells: np.ndarray
    cell_class: np.ndarray
    ambiguous: np.ndarray
    stats: dict
    triangles: np.ndarray | None = None
    box: tuple | None = None

    @property
    def length(self) -> float:
        if not self.polylines:
            return 0.0
        seg = np.linalg.norm(np.diff(np.concatenate(self.polylines), axis=0), axis=1)
        # the differences across the joins of consecutive polylines are not segments
        joins = np.cumsum(np.fromiter(map(len, self.polylines), np.int64))[:-1] - 1
        return float(seg.sum() - seg[joins].sum())


def _chains(d):
    v, off, cv = d["vertices"], d["chain_offsets"], d["chain_vertices"]
    if len(off) < 2:
        return [], []
    return np.split(v[cv], off[1:-1]), d["closed"].astype(bool).tolist()


_PROVING_METHODS = ("pruned", "interval", "affine", "hybrid", "optimistic")


def curve(f, box, method: str = "interval", depth: int = 8, locate: str = "linear",
          tolerance: float = 1e-12, coarse: int = 3, oracle: str = "interval",
          progress=None) -> CurveResult:
    """Polylines of f(x, y) = 0 in box = (x0, x1, y0, y1) on a 2^depth lattice.

    method: uniform (grid + marching squares; saddles decided by the centre value),
    semi-adaptive (Suffern: refine cells whose corner signs differ, from a 2^coarse grid),
    pruned (semi-adaptive, and an interval test before dropping a same-sign cell), interval
    (quadtree; drop cells whose rigorous enclosure excludes 0), affine (the same with affine
    arithmetic), hybrid (interval test, then corner signs), optimistic (corner signs first,
    intervals only to prove same-sign cells empty), four-eight (adaptive 4-8 triangle mesh,
    crack-free by conforming bisection). locate: midpoint, linear or bisection (until
    |f| <= tolerance). oracle: the range oracle of the methods that consult one (interval,
    pruned, hybrid, optimistic, four-eight), one of ORACLES; method="affine" is interval with
    oracle="affine". Where f is NaN: no curve (a cell with a NaN corner emits no segment; a
    NaN bisection sample ends the bisection with the linear interpolation of the bracket
    reached; the methods with an oracle do not refine a cell where f is proved NaN
    throughout, see Function.interval's NOWHERE). progress: True for a tqdm bar, or a callable(done, total) (see
    lisse._progress); Ctrl-C stops the call with KeyboardInterrupt."""
    f = _as_function(f, "xy")
    if f.dims != 2:
        raise ValueError(f"f: a curve needs 2 variables, got {f.variables!r}")
    b = _box(box, 2)
    _choice("method", method, CURVE_METHODS)
    _choice("locate", locate, LOCATE)
    _choice("oracle", oracle, ORACLES)
    depth = _int("depth", depth, 0, 16)
    coarse = _int("coarse", coarse, 0, 16)
    if not (isinstance(tolerance, (int, float)) and math.isfinite(tolerance) and tolerance >= 0):
        raise ValueError(f"tolerance: expected a finite number >= 0, got {tolerance!r}")
    # memory (lisse's one limit) and Ctrl-C are checked in C++
    with reporter(progress, f"implicit curve ({method})") as report:
        d = _lisse.implicit.curve(f._tape, box=b, method=method, depth=depth, coarse=coarse,
                                  locate=locate, tolerance=float(tolerance), region=False,
                                  oracle=oracle, progress=report)
    polys, closed = _chains(d)
    undecided = d["stats"].get("undecided_cells", 0)
    if not polys and undecided and method in _PROVING_METHODS:
        # Nothing traced, yet some finest cells could not be proven free of the curve: a curve
        # thinner than a cell (a huge box, a too-coarse depth) would look exactly like this.
        # (uniform and semi-adaptive prove nothing; four-eight counts its cells differently)
        warnings.warn(f"implicit.curve: no curve traced, but {undecided} cells of the finest "
                      f"level could not be proven free of it (cell size "
                      f"{(b[1] - b[0]) / 2**depth:.3g} x {(b[3] - b[2]) / 2**depth:.3g}); a "
                      f"larger depth or a smaller box may find it", RuntimeWarning, stacklevel=2)
    return CurveResult(polys, closed, d["df"], d["cells"], d["cell_class"], d["ambiguous"],
                       d["stats"], d.get("triangles"), box=None if method == "four-eight" else b)


@dataclass
class RegionResult(_LazyQuadtree):
    """inside / outside / boundary: (K, 4) cell boxes (x0, x1, y0, y1) proven inside (f < 0),
    proven outside (f > 0, or f NaN throughout the cell: not in {f < 0}) and unresolved at the
    finest level; area_bounds: rigorous
    (lower, upper) bounds on the area of {f < 0} within the box; quadtree: the classification
    tree, built from its DF-expression df on first use."""
    inside: np.ndarray
    outside: np.ndarray
    boundary: np.ndarray
    area_bounds: tuple
    df: str
    stats: dict
    f: Function = field(repr=False, default=None)
    box: tuple | None = None

    def classify(self, points):
        """-1 inside, +1 outside, 0 boundary / undecided for points (N, 2), by the cells."""
        p = real_array(points, "points", convert=False)  # the shape before any copy
        if p.ndim != 2 or p.shape[1] != 2:
            raise ValueError(f"points: expected shape (N, 2), got {np.shape(points)}")
        return self.quadtree._tree.classify(converted(p, "points"))


def _exact(parts, exponent) -> Fraction:
    """An ExactSum from C++ ((positive, negative) little-endian bytes) as a Fraction."""
    pos, neg = (int.from_bytes(b, "little") for b in parts)
    return Fraction(pos - neg, 1 << -exponent)


def _round(q: Fraction, up: bool) -> float:
    try:
        v = float(q)
    except OverflowError:  # beyond doubles (a box 4e200 wide has an area of 1.6e401): inf
        # on the side it is rounded to, the largest double on the other (region raised
        # Python's "integer division result too large for a float")
        big = math.ldexp(1 - 2.0**-53, 1024)
        return (math.inf if up else big) if q > 0 else (-big if up else -math.inf)
    if up and Fraction(v) < q:
        v = math.nextafter(v, math.inf)
    if not up and Fraction(v) > q:
        v = math.nextafter(v, -math.inf)
    return v


def region(f, box, depth: int = 8, oracle: str = "interval", progress=None) -> RegionResult:
    """Cells proven inside f < 0, proven outside and boundary on a quadtree of enclosures by
    `oracle` (one of ORACLES), and rigorous bounds on the area of {f < 0} in the box (cell
    areas summed exactly). A cell where f may be NaN is not inside; one where f is proved NaN
    throughout (Function.interval's NOWHERE) is outside, not refined. progress: True (tqdm bar) or a callable(done, total), as for curve."""
    f = _as_function(f, "xy")
    if f.dims != 2:
        raise ValueError(f"f: a region needs 2 variables, got {f.variables!r}")
    b = _box(box, 2)
    depth = _int("depth", depth, 0, 16)
    _choice("oracle", oracle, ORACLES)
    with reporter(progress, "implicit region") as report:
        d = _lisse.implicit.curve(f._tape, box=b, method="interval", depth=depth, coarse=0,
                                  locate="linear", tolerance=0.0, region=True, oracle=oracle,
                                  progress=report)
    cells, cls = d["cells"], d["cell_class"]
    inside, outside, boundary = cells[cls == 1], cells[cls == 0], cells[cls == 2]
    # the float cells' areas summed exactly in C++ (the cells the oracle proved)
    lo = _exact(d["inside_area"], d["area_exponent"])
    hi = lo + _exact(d["boundary_area"], d["area_exponent"])
    return RegionResult(inside, outside, boundary, (_round(lo, False), _round(hi, True)),
                        d["df"], d["stats"], f, b)


# ---- surfaces ---------------------------------------------------------------------------------

def surface(f, box=(-1.0, 1.0, -1.0, 1.0, -1.0, 1.0), method: str = "uniform", resolution=64,
            return_stats: bool = False, oracle: str = "interval", shorten: bool = True,
            progress=None):
    """Triangle Mesh of f(x, y, z) = 0 by marching cubes on resolution cells per axis (an int
    or three). Ambiguous faces by the asymptotic decider (closed, manifold output for surfaces
    inside the box); normals point towards f > 0; vertices by linear interpolation on grid
    edges. method="interval" prunes with a rigorous interval octree down to blocks of 2x2x2
    cells and meshes only the cells of the surviving blocks: the same mesh as "uniform", far
    fewer evaluations. oracle (method="interval"): the range oracle of the octree, one of
    ORACLES; only "interval" guarantees the uniform mesh exactly (the others enclose exact
    values, not rounded ones). shorten: each octree box drops the min/max branches its
    enclosure proves inactive, for its whole sub-tree, and the leaf blocks' corners are
    evaluated on their shortened tapes (same values, bit for bit). Where f is NaN: no surface
    (a cube with a NaN corner emits no triangle, and the points only such cubes would use are
    dropped), the same for both methods, with or without shorten; the octree drops a box where
    f is proved NaN throughout (Function.interval's NOWHERE).
    return_stats=True -> (mesh, {point_evaluations, interval_evaluations, cells_meshed,
    root_tape_length, level_boxes, level_clauses_per_box (per octree level), leaf_points,
    leaf_clauses_per_point}). progress: True for a tqdm bar, or a callable(done, total) (see
    lisse._progress); Ctrl-C stops the call with KeyboardInterrupt."""
    f = _as_function(f, "xyz")
    if f.dims != 3:
        raise ValueError(f"f: a surface needs 3 variables, got {f.variables!r}")
    b = _box(box, 3)
    _choice("method", method, SURFACE_METHODS)
    _choice("oracle", oracle, ORACLES)
    if not isinstance(shorten, (bool, np.bool_)):
        raise ValueError(f"shorten: expected True or False, got {shorten!r}")
    r = as_array(resolution, "resolution")
    if r.shape not in ((), (1,), (3,)):
        raise ValueError(f"resolution: expected one count or three, got shape {r.shape}")
    r = np.broadcast_to(r, (3,))
    res = [_int("resolution", int(v) if isinstance(v, (np.integer,)) else v.item()
                if hasattr(v, "item") else v, 1, 1 << 20) for v in r]
    # the working planes are checked against lisse's memory limit in C++; Ctrl-C stops it
    with reporter(progress, f"implicit surface ({method})") as report:
        mesh, stats = _lisse.implicit.surface(f._tape, box=b, resolution=np.array(res, np.int32),
                                              interval=method == "interval", oracle=oracle,
                                              shorten=bool(shorten), progress=report)
    return (mesh, dict(stats)) if return_stats else mesh


# ---- solids -----------------------------------------------------------------------------------

def _num(v, name="parameter"):
    """repr of the finite number v, for a solid's expression; ValueError naming `name` (a
    string or None reached float() and raised in Python's words, not naming the argument)."""
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name}: expected a finite number, got {shown(v)}")
    v = float(v)
    if not math.isfinite(v):
        raise ValueError(f"{name}: expected a finite number, got {v}")
    return repr(v)


def _size(v, name):
    """_num of a size that must be > 0: a negative radius (or slope, or torus radius) made an
    empty solid whose function is no signed distance, silently."""
    text = _num(v, name)
    if not float(text) > 0:
        raise ValueError(f"{name}: expected a number > 0, got {text}")
    return text


def _frame(size):
    """2^e near `size` when it lies outside [2^-64, 2^64], else None: a solid far from unit size
    is written in units of 2^e (exact scalings), since its squares overflowed (a sphere of
    radius 1e200 was inf at every point of its box but the centre: its surface was 8 triangles
    at the centre) or vanished in the denormals (radius 1e-300: an empty surface)."""
    e = math.frexp(float(size))[1]
    return None if abs(e) <= 64 else repr(math.ldexp(1.0, e))


def _offsets(names, centre, size):
    """(x-c0), (y-c1), ...: the coordinates from the centre, in units of _frame(size)."""
    s = _frame(size)
    return [f"({v}-{c})" if s is None else f"(({v}-{c})/{s})" for v, c in zip(names, centre)]


def _over(value, size):
    """value (text) in units of _frame(size)."""
    s = _frame(size)
    return value if s is None else repr(float(value) / float(s))


def _scaled(expression, size):
    """The Function of `expression` (a length) written in units of _frame(size), multiplied
    back into the caller's."""
    s = _frame(size)
    return Function(expression if s is None else f"{s}*({expression})", "xyz")


def _vec(v, n=3, name="center"):
    a = real_array(v, name, convert=False)
    if a.size != n or not np.isfinite(a := converted(a, name).ravel()).all():
        raise ValueError(f"{name}: expected {n} finite numbers, got {v!r}")
    return [_num(c) for c in a]


def sphere(center=(0, 0, 0), radius=1.0) -> Function:
    """Signed distance to a sphere (negative inside)."""
    c, r = _vec(center), _size(radius, "radius")
    d = _offsets("xyz", c, r)
    return _scaled(f"sqrt({d[0]}^2 + {d[1]}^2 + {d[2]}^2) - {_over(r, r)}", r)


def box(lo=(-1, -1, -1), hi=(1, 1, 1)) -> Function:
    """Axis-aligned box lo..hi: max over the slabs (negative inside)."""
    l, h = _vec(lo, name="lo"), _vec(hi, name="hi")
    for a in range(3):  # lo > hi was an empty box, silently
        if not float(l[a]) < float(h[a]):
            raise ValueError(f"lo, hi: axis {a} has lo {l[a]} >= hi {h[a]}")
    terms = [f"max({l[a]} - {v}, {v} - {h[a]})" for a, v in enumerate("xyz")]
    return Function(f"max(max({terms[0]}, {terms[1]}), {terms[2]})", "xyz")


def cylinder(radius=1.0, center=(0, 0), axis="z") -> Function:
    """Infinite cylinder around an axis-parallel line."""
    _choice("axis", axis, ("x", "y", "z"))
    u, v = [c for c in "xyz" if c != axis]
    c, r = _vec(center, 2), _size(radius, "radius")
    d = _offsets(u + v, c, r)
    return _scaled(f"sqrt({d[0]}^2 + {d[1]}^2) - {_over(r, r)}", r)


def cone(slope=1.0, apex=(0, 0, 0), axis="z") -> Function:
    """Infinite double cone: radius = slope * distance along the axis from the apex."""
    _choice("axis", axis, ("x", "y", "z"))
    a = _vec(apex)
    i = "xyz".index(axis)
    u, v = [k for k in range(3) if k != i]
    n = "xyz"
    return Function(f"sqrt(({n[u]}-{a[u]})^2 + ({n[v]}-{a[v]})^2) - {_size(slope, 'slope')}*abs({n[i]}-{a[i]})",
                    "xyz")


def torus(major=1.0, minor=0.3, center=(0, 0, 0)) -> Function:
    """Torus around the z axis."""
    c = _vec(center)
    R, r = _size(major, "major"), _size(minor, "minor")
    for name, v in (("major", R), ("minor", r)):
        # its implicit form is quadratic in lengths: beyond, every value near the torus over-
        # or underflows (a torus of radii 1e-300 was an empty surface, of 1e200 one of inf)
        if not 1e-150 <= float(v) <= 1e150:
            raise ValueError(f"{name}: expected a size in [1e-150, 1e150] (the torus's function "
                             f"is quadratic in lengths), got {v}; scale the torus and the box")
    return Function(f"(sqrt((x-{c[0]})^2 + (y-{c[1]})^2) - {R})^2 + (z-{c[2]})^2 - {r}^2", "xyz")


def capsule(a=(0, 0, -1), b=(0, 0, 1), radius=0.5) -> Function:
    """Signed distance to the segment a-b minus radius (a capsule, negative inside); a != b."""
    pa = _vec(a, name="a")  # (its size before any copy)
    B = real_array(b, "b", convert=False)
    if B.size != 3:
        raise ValueError(f"a, b: expected two distinct finite points, got {a!r}, {b!r}")
    d = converted(B, "b").ravel() - converted(real_array(a, "a"), "a").ravel()
    if not np.isfinite(d).all() or not (d @ d) > 0:
        raise ValueError(f"a, b: expected two distinct finite points, got {a!r}, {b!r}")
    dd = [_num(v) for v in d]
    # t = clamp(((p - a) . d) / (d . d), 0, 1); distance |p - a - t d|
    t = (f"min(max(((x-{pa[0]})*{dd[0]} + (y-{pa[1]})*{dd[1]} + (z-{pa[2]})*{dd[2]})"
         f"/{_num(d @ d)}, 0), 1)")
    return Function(f"sqrt((x-{pa[0]}-{t}*{dd[0]})^2 + (y-{pa[1]}-{t}*{dd[1]})^2 + "
                    f"(z-{pa[2]}-{t}*{dd[2]})^2) - {_size(radius, 'radius')}", "xyz")


def _smooth(a, b, k, sign):
    if isinstance(k, (bool, np.bool_)) or not isinstance(k, (int, float, np.integer, np.floating)):
        raise ValueError(f"k: expected a blend radius > 0, got {shown(k)}")
    k = float(k)
    if not (math.isfinite(k) and k > 0):
        raise ValueError(f"k: expected a blend radius > 0, got {k!r}")
    a = _as_function(a, "xyz")
    # polynomial smooth min (Quilez): min(a, b) - max(k - |a - b|, 0)^2 / (4 k); max likewise
    op, s = ("min", "-") if sign < 0 else ("max", "+")
    return a._bin(b, f"{op}({{a}}, {{b}}) {s} max({_num(k)} - abs(({{a}}) - ({{b}})), 0)^2/"
                     f"{_num(4 * k)}")


def smooth_union(a, b, k=0.1) -> Function:
    """Union with a fillet of radius about k (polynomial smooth minimum)."""
    return _smooth(a, b, k, -1)


def smooth_intersection(a, b, k=0.1) -> Function:
    """Intersection with a blend of radius about k (polynomial smooth maximum)."""
    return _smooth(a, b, k, +1)


def smooth_difference(a, b, k=0.1) -> Function:
    """a minus b with a blend of radius about k."""
    return _smooth(a, -_as_function(b, "xyz"), k, +1)


def plane(normal=(0, 0, 1), offset=0.0) -> Function:
    """Half-space n . p <= offset."""
    n = _vec(normal, name="normal")
    if not any(float(c) != 0 for c in n):  # 0 . p - offset is a constant, no half-space
        raise ValueError(f"normal: expected a non-zero vector, got {normal!r}")
    return Function(f"{n[0]}*x + {n[1]}*y + {n[2]}*z - {_num(offset, 'offset')}", "xyz")


def union(a, b, *more) -> Function:
    """CSG union: min(a, b, ...). Pass many solids at once (``union(*spheres)``): they nest as
    a balanced tree, where a loop of pairwise unions nests as deep as it is long."""
    return minimum(a, b, *more)


def intersection(a, b, *more) -> Function:
    """CSG intersection: max(a, b, ...), many operands as a balanced tree (see union)."""
    return maximum(a, b, *more)


def difference(a, b) -> Function:
    """CSG difference a minus b: max(a, -b)."""
    a = _as_function(a, "xyz")
    return a._bin(b, "max({a}, -({b}))")


# ---- small tools ------------------------------------------------------------------------------

def point_in_polygon(polygon, points):
    """W. Randolph Franklin's crossing test (PNPOLY): polygon (n, 2) vertices, points (m, 2)
    (or one point (2,)) -> (m,) bool. Even-odd rule; the half-open test (yi > ty) != (yj > ty)
    counts a vertex on the ray once; points exactly on an edge get an unspecified (but
    deterministic) answer. Several loops (holes) can be concatenated with returns to each
    loop's start."""
    v = real_array(polygon, "polygon", convert=False)  # the shapes before any copy
    p = real_array(points, "points", convert=False)
    if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3:
        raise ValueError(f"polygon: expected (n >= 3, 2), got shape {v.shape}")
    # only (2,) is one point: any other even size was reshaped to (m, 2), so that a (3, 4) or
    # (8,) array was read as points without a word
    if p.shape == (2,):
        p = p.reshape(1, 2)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"points: expected shape (m, 2) or (2,), got {p.shape}")
    v, p = converted(v, "polygon"), converted(p, "points")
    if not (np.isfinite(v).all() and np.isfinite(p).all()):
        raise ValueError("polygon, points: NaN or infinite coordinate")
    return _lisse.implicit.point_in_polygon(np.ascontiguousarray(v), np.ascontiguousarray(p)).view(bool)


def classify(f, lo, hi=None, rounded=True):
    """Certified classification against the region f < 0: -1 inside, +1 outside, 0 undecided.
    points (N, d), or boxes lo, hi (N, d) each. Where f may be NaN (flagged undefined) nothing
    is inside ("undefined = no surface": NaN is not < 0), so such a box is never -1; a box
    where f is proved NaN throughout (flagged nowhere) is +1, as region() counts it."""
    f = _as_function(f)
    hi = lo if hi is None else hi
    # (the enclosure holds the defined values only: a NaN point of log(0.3 - x) enclosed in
    # [-0.55, -0.55] was classified inside)
    l, h, fl = f.interval(lo, hi, rounded=rounded, flags=True)
    out = np.where((h < 0) & (fl & UNDEFINED == 0), -1, np.where(l > 0, 1, 0))
    return np.where(fl & NOWHERE, 1, out).astype(np.int8)


def overestimation(f, point, sizes, oracles=ORACLES, samples: int = 401):
    """Quality of the range oracles on boxes shrinking around `point`: for each half-width h in
    `sizes`, the box point +- h and the ratio w(F(X)) / w(f(X)) of each oracle's enclosure width
    to the true range width, the latter from a samples^d grid of point values (an
    underestimate of the range by O(h^2 / samples^2), so the ratios are slightly high).
    Returns {"sizes": (S,), "true": (S,), "ratio": {oracle: (S,)}, "order": {oracle: float}}
    where order is the least-squares slope of log(w(F) - w(f)) against log(h) (1 for Moore's
    form, 2 for the centred forms in theory)."""
    f = _as_function(f)
    c = real_array(point, "point", convert=False)
    if c.size != f.dims or not np.isfinite(c := converted(c, "point").ravel()).all():
        raise ValueError(f"point: expected {f.dims} finite coordinates, got {point!r}")
    hs = real_array(sizes, "sizes").ravel()
    if not (hs.size >= 2 and np.isfinite(hs).all() and (hs > 0).all()):
        raise ValueError("sizes: expected at least two positive half-widths")
    samples = _int("samples", samples, 3, 4001 if f.dims <= 2 else 201)
    for o in oracles:
        _choice("oracle", o, ORACLES)
    true = _lisse.implicit.sampled_ranges(f._tape, centre=np.ascontiguousarray(c),
                                          half_widths=np.ascontiguousarray(hs), samples=samples)
    lo, hi = c - hs[:, None], c + hs[:, None]
    widths = {}
    for o in oracles:
        a, b = f.enclose(lo, hi, o)
        widths[o] = b - a
    ratio = {o: widths[o] / true for o in oracles}
    order = {}
    for o in oracles:
        excess = widths[o] - true
        ok = excess > 0
        order[o] = (float(np.polyfit(np.log(hs[ok]), np.log(excess[ok]), 1)[0])
                    if ok.sum() >= 2 else float("nan"))
    return {"sizes": hs, "true": true, "ratio": ratio, "order": order}


def bisect(f, a: float, b: float, tolerance: float = 1e-12, max_iterations: int = 200) -> float:
    """A root of a one-variable f in [a, b] with f(a), f(b) of opposite signs, by bisection
    until the bracket is shorter than tolerance (or a zero is hit); ValueError when f is NaN
    at an end or inside the bracket or max_iterations halvings do not get there."""
    if isinstance(f, str):
        f = Function(f, "x")
    if isinstance(f, Function):
        g = lambda t: float(f(np.array([[t]]))[0])  # noqa: E731
    else:
        def g(t):
            v = f(t)
            try:
                return float(v)
            except (TypeError, ValueError):
                raise TypeError(f"f: expected one number from f({t!r}), got {shown(v)}") from None
    for name, v in (("a", a), ("b", b), ("tolerance", tolerance)):
        if not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"{name}: expected a finite number, got {shown(v)}")
    if not a < b:
        raise ValueError(f"a, b: expected a < b, got {a} >= {b}")
    max_iterations = count_argument(max_iterations, "max_iterations")
    fa, fb = g(a), g(b)
    for name, x, v in (("a", a, fa), ("b", b, fb)):
        if math.isnan(v):  # no sign: f(a) = NaN < 0 is False, so it bracketed as if >= 0
            raise ValueError(f"{name}: f is NaN at {name} = {x!r} (undefined there)")
    if fa == 0:
        return a
    if fb == 0:
        return b
    if (fa < 0) == (fb < 0):
        raise ValueError(f"a, b: f has the same sign at both ends ({fa}, {fb})")
    for _ in range(max_iterations):
        m = 0.5 * (a + b)
        if b - a <= tolerance or m in (a, b):
            return m
        fm = g(m)
        if fm == 0:
            return m
        if math.isnan(fm):  # neither side: the bracket would follow a meaningless sign
            raise ValueError(f"f: NaN at x = {m!r} inside the bracket [{a!r}, {b!r}]")
        if (fm < 0) == (fa < 0):
            a, fa = m, fm
        else:
            b = m
    # not a root: [-1e308, 1e308] needs about 1100 halvings, and the midpoint after 200 was
    # returned as the root of x - 0.3 (6.2e247)
    raise ValueError(f"bisect: the bracket [{a!r}, {b!r}] is still wider than tolerance "
                     f"{tolerance!r} after max_iterations = {max_iterations} halvings")


# ---- command line -----------------------------------------------------------------------------

def add_implicit_parser(sub):
    """Adds `implicit` to an argparse subparsers object (lisse.cli)."""
    s = sub.add_parser("implicit", help="mesh f(x,y,z)=0 or trace f(x,y)=0",
                       description="A curve (4 box numbers) writes SVG or a polyline OBJ; a "
                                   "surface (6 numbers) writes a mesh (.obj/.off/.ply/.stl).")
    s.add_argument("expression")
    s.add_argument("--box", nargs="+", type=float, required=True, metavar="V")
    s.add_argument("--method", default=None)
    s.add_argument("--depth", type=int, default=None,
                   help="curve: 2^depth cells per axis (default 8)")
    s.add_argument("--resolution", type=int, default=None,
                   help="surface: cells per axis (default 64)")
    s.add_argument("--locate", default="linear", choices=LOCATE)
    s.add_argument("--oracle", default="interval", choices=ORACLES,
                   help="range oracle of the methods that prune")
    s.add_argument("-o", "--output", required=True)
    s.set_defaults(run=_run_cli)
    return s


def _run_cli(args) -> int:
    from . import _lisse as L

    # The option of the other kind and the output's extension are refused before the work:
    # --depth 3 on a surface was ignored (64 cells per axis), and `-o c.ply` for a curve
    # failed only after the curve was traced.
    kind, own, other = (("curve", "--depth", "resolution") if len(args.box) == 4 else
                        ("surface", "--resolution", "depth"))
    if len(args.box) in (4, 6) and getattr(args, other) is not None:
        raise ValueError(f"--{other}: applies to a {'surface' if kind == 'curve' else 'curve'} "
                         f"({10 - len(args.box)} box numbers); a {kind} takes {own}")
    if len(args.box) == 4:
        if not args.output.endswith((".svg", ".obj")):
            raise ValueError("output: a curve is written as .svg or .obj")
        r = curve(Function(args.expression, "xy"), args.box, method=args.method or "interval",
                  depth=8 if args.depth is None else args.depth, locate=args.locate,
                  oracle=args.oracle)
        if args.output.endswith(".svg"):
            _write_svg(args.output, r, args.box)
        elif args.output.endswith(".obj"):
            from .files import write_text_atomically
            pts = _joined(r)
            write_text_atomically(args.output, "".join(map(
                "v {!r} {!r} 0\n".format, pts[:, 0].tolist(), pts[:, 1].tolist()))
                + _records(r, map(str, range(1, len(pts) + 1)), "l ", " ", "\n"))
        print(f"{len(r.polylines)} polylines ({sum(r.closed)} closed), {r.stats} -> {args.output}")
    elif len(args.box) == 6:
        if not args.output.lower().endswith((".obj", ".off", ".ply", ".stl")):
            raise ValueError(f"output: a surface is written as .obj, .off, .ply or .stl, got "
                             f"{shown(args.output)}")
        m = surface(Function(args.expression, "xyz"), args.box, method=args.method or "uniform",
                    resolution=64 if args.resolution is None else args.resolution,
                    oracle=args.oracle)
        L.io.write(args.output, m)
        print(f"{m.n_vertices} vertices, {m.n_faces} triangles -> {args.output}")
    else:
        raise ValueError("box: expected 4 numbers (curve) or 6 (surface)")
    return 0


def _joined(r):
    """All polylines' points, (sum k, 2)."""
    return np.concatenate(r.polylines) if r.polylines else np.zeros((0, 2))


def _records(r, tokens, start, sep, end):
    """One text record per polyline: start, its points' tokens joined by sep, end (formatted by
    map over the tokens, no Python loop per point)."""
    lens = np.fromiter(map(len, r.polylines), np.int64, len(r.polylines))
    total = int(lens.sum())
    if not total:
        return ""
    last = np.cumsum(lens) - 1
    pre = np.full(total, "", object)
    pre[last - lens + 1] = start
    post = np.full(total, sep, object)
    post[last] = end
    return "".join(map("{}{}{}".format, pre.tolist(), tokens, post.tolist()))


def _write_svg(path, r, b):
    w, h = b[1] - b[0], b[3] - b[2]
    s = 800 / max(w, h)
    p = _joined(r)
    xy = map("{:.3f},{:.3f}".format, ((p[:, 0] - b[0]) * s).tolist(), ((b[3] - p[:, 1]) * s).tolist())
    paths = _records(r, xy, '<polyline points="', " ",
                     '" fill="none" stroke="black" stroke-width="1"/>')
    from .files import write_text_atomically
    write_text_atomically(path, f'<svg xmlns="http://www.w3.org/2000/svg" width="{w * s:.0f}" '
                                f'height="{h * s:.0f}">' + paths + "</svg>\n")


def main_implicit(argv=None) -> int:
    """`lisse implicit ...` as a standalone entry point."""
    p = argparse.ArgumentParser(prog="lisse")
    sub = p.add_subparsers(dest="command", required=True)
    add_implicit_parser(sub)
    args = p.parse_args(["implicit", *(argv or [])])
    try:
        return args.run(args)
    except ValueError as e:
        print(f"lisse implicit: error: {e}")
        return 2

"""SVG path data (the ``d`` attribute) <-> Bézier splines.

`parse_path` reads the commands M L H V Q T C S A Z, absolute and relative, with implicit
repetition, compact numbers ("1.5.5", "1e-3") and compact arc flags, into a `Path` of subpaths of
`lisse.curves.Bezier` segments: lines are degree 1, Q/T degree 2, C/S degree 3, and elliptical
arcs are split into pieces of at most 90 degrees, each an *exact* rational quadratic (weight
cos(sweep/2)). `write_path` writes a Path back as path data, `flatten_path` turns it into
polylines within a tolerance. Malformed data raises ValueError with the position in the string.

>>> p = lisse.svg.parse_path("M0 0 h10 v10 h-10 z")
>>> [s.degree for s in p.subpaths[0].segments], p.subpaths[0].closed
([1, 1, 1, 1], True)
"""
from __future__ import annotations

import math

import numpy as np

from . import _lisse
from ._validate import _ragged_rows, check_elements, real_array
from .curves import DEFAULT_MAX_POINTS, Bezier, _count, _tolerance, _warn_clamped


def _path(path):
    if not isinstance(path, Path):
        raise TypeError(f"path: expected a lisse.svg.Path (from parse_path) or path data, "
                        f"got {type(path).__name__}")
    return path

_k = _lisse.curves
# The flat arrays a parsed path is kept in (lisse/curves/svg.hpp): per segment kind (1 line,
# 2 quadratic, 3 cubic, 4 arc piece), points (S, 4, 2), weight, arc (rx, ry, phi, sweep),
# closing, source (S, 4: the A command of an arc piece, rx ry large piece-number); per subpath
# offsets (P+1,), starts (P, 2), closed. (dtypes: int8, float64, float64, float64, uint8,
# float64; int64, float64, uint8)
_FIELDS = ("kind", "points", "weight", "arc", "closing", "source", "offsets", "starts", "closed")


class Subpath:
    """segments: list of Bezier (2-D); closed: whether it ended with Z."""

    def __init__(self, start):
        # (the parser's rows pass as they are; other values are checked: "ab" met numpy's
        # "could not convert string to float")
        fast = isinstance(start, np.ndarray) and start.dtype == np.float64
        self.start = start if fast else real_array(start, "start")  # (its shape: write_path)
        self.segments = []
        self.closed = False

    def __repr__(self):
        return f"<Subpath {len(self.segments)} segments{' closed' if self.closed else ''}>"


class Path:
    """A parsed path: a list of Subpath. A path from `parse_path` keeps the parser's flat arrays
    and builds its Subpath / Bezier objects only when `subpaths` or `segments()` is first used;
    write_path and flatten_path work on the arrays directly until then."""

    def __init__(self, subpaths=None):
        self._subpaths = list(subpaths or [])
        self._arrays = None

    @classmethod
    def _from_arrays(cls, arrays):
        p = cls()
        p._subpaths, p._arrays = None, arrays
        return p

    @property
    def subpaths(self):
        if self._subpaths is None:
            # Segments are Bezier objects over views of the flat arrays; arc pieces carry
            # svg_arc (rx, ry, phi, sweep) and svg_source (the A command's rx, ry as written,
            # large-arc flag, and the piece's number in it), the line a Z adds svg_close = True.
            out = _k.svg_subpaths(Bezier, Subpath, self._arrays)
            # The objects may now be edited: they, not the arrays, are the path from here on.
            self._subpaths, self._arrays = out, None
        return self._subpaths

    @subpaths.setter
    def subpaths(self, value):
        self._subpaths, self._arrays = list(value), None

    def segments(self):
        return _k.svg_segments(self.subpaths)

    def __len__(self):
        return len(self._arrays["closed"]) if self._arrays is not None else len(self._subpaths)

    def __repr__(self):
        n = len(self._arrays["kind"]) if self._arrays is not None else len(self.segments())
        return f"<lisse.svg.Path {len(self)} subpaths, {n} segments>"

    def _flat(self):
        """The path as the flat arrays (packed from the objects when they were built)."""
        if self._arrays is not None:
            return [self._arrays[f] for f in _FIELDS]
        # walked in C++ (bind_curves_objects.cpp): no Python loop per segment
        return list(_k.svg_pack(self._subpaths, Bezier))


def parse_path(d):
    """SVG path data -> Path. ValueError names the position (in characters) of the first
    malformed token; any character is safe (non-ASCII ones are shown as U+XXXX)."""
    if isinstance(d, (bytes, bytearray)):
        data = bytes(d)
    elif isinstance(d, str):
        data = d.encode("utf-8", "surrogatepass")
    else:
        raise ValueError("d: expected a string of SVG path data")
    return Path._from_arrays(_k.svg_parse(data))


def write_path(path):
    """Path -> SVG path data (absolute commands M L Q C A Z, shortest round-trip numbers).

    parse_path(write_path(p)) of a parsed path has the same segments bit for bit: the pieces of
    one A command (svg_source) are written as that command with its own numbers. An arc piece
    without svg_source, or edited since (it no longer parses from its command), is written as
    an arc of its svg_arc radii when that reads back within 1e-12 of the path's size, else as
    cubics within that distance. ValueError for a segment SVG cannot express (a number that is
    not finite, a gap between segments, a rational segment that is no elliptic arc)."""
    if isinstance(path, (str, bytes, bytearray)):
        path = parse_path(path)
    return _k.svg_write(**dict(zip(_FIELDS, _path(path)._flat())))


def flatten_path(path, tolerance, max_points=DEFAULT_MAX_POINTS):
    """Path -> list of polylines (M, 2), one per subpath, each within `tolerance` of the curves
    (adaptive flattening of every segment); closed subpaths end at their start point.
    Bounded: ValueError past max_points points in all; a tolerance below double precision's
    resolution of a segment is raised to it with a RuntimeWarning."""
    if isinstance(path, (str, bytes, bytearray)):
        path = parse_path(path)
    tol = _tolerance(tolerance)
    max_points = _count(max_points, "max_points", 1, 2**62)
    arrays = dict(zip(_FIELDS, _path(path)._flat()))
    pts, offsets, used = _k.svg_flatten(**arrays, tolerance=tol, max_points=max_points)
    _warn_clamped(tol, used, "flatten_path")
    return np.split(pts, offsets[1:-1])


def polygon_area(polylines):
    """Signed area enclosed by closed polylines (shoelace; counter-clockwise positive)."""
    if isinstance(polylines, np.ndarray) and polylines.ndim == 2:
        polylines = [polylines]  # one (k, 2) polyline
    if not isinstance(polylines, (list, tuple, np.ndarray)) or \
            isinstance(polylines, np.ndarray) and polylines.ndim == 0:
        raise TypeError(f"polylines: expected a list of (k, 2) arrays, got {type(polylines).__name__}")
    if isinstance(polylines, np.ndarray) and polylines.ndim != 3:  # rows that are not (k, 2)
        raise ValueError(f"polylines: expected (k, 2) arrays, got an array of shape "
                         f"{polylines.shape}")
    if len(polylines) == 0:
        return 0.0
    # the polylines are joined in one float64 copy: refused by the memory limit before it is made
    check_elements(sum(x.size for x in polylines if isinstance(x, np.ndarray)),
                   "polylines: a copy of their points", 8)
    joined = _ragged_rows(polylines, ndim=2)
    if joined is not None and joined[1].dtype.kind in "iuf" and joined[1].shape[1] >= 2:
        sizes, p = joined[0], joined[1].astype(np.float64)
    else:  # row by row, to name the first polyline that is not a (k, 2) array of numbers
        polylines = [real_array(x, f"polylines[{i}]") for i, x in enumerate(polylines)]
        for i, x in enumerate(polylines):
            if x.ndim != 2 or x.shape[1] < 2:
                raise ValueError(f"polylines[{i}]: expected shape (k, 2), got {x.shape}")
        p = np.vstack(polylines)
        sizes = np.array([len(x) for x in polylines])
    nxt = np.arange(len(p)) + 1
    ends = np.cumsum(sizes) - 1
    nxt[ends[sizes > 0]] = (ends - sizes + 1)[sizes > 0]
    # relative to each polyline's first point (the area does not move with it): far from the
    # origin the products x*y of the absolute coordinates cancelled every digit (a unit square
    # at 1e8 had area 0)
    p = p[:, :2]
    if not np.isfinite(p).all():  # (NaN or inf made a NaN area)
        raise ValueError(f"polylines: point {int(np.flatnonzero(~np.isfinite(p).all(axis=1))[0])}"
                         f" (counting through the polylines) is not finite")
    # each axis divided by the power of two of its largest coordinate (exact; the area scales
    # by their product): differences of coordinates near 1e308 overflowed (an area of NaN), and
    # products of denormal ones vanished
    e = np.frexp(np.abs(p).max(axis=0) if p.size else np.zeros(2))[1]
    p = np.ldexp(p, -e)
    p = p - np.repeat(p[(ends - sizes + 1)[sizes > 0]], sizes[sizes > 0], axis=0)
    x, y = p[:, 0], p[:, 1]
    area = 0.5 * float(np.sum(x * y[nxt] - x[nxt] * y))
    try:
        return math.ldexp(area, int(e.sum()))
    except OverflowError:
        raise ValueError(f"polylines: the area, {area:.6g} * 2^{int(e.sum())}, exceeds double "
                         f"precision; scale the polylines down") from None


__all__ = ["Path", "Subpath", "flatten_path", "parse_path", "polygon_area", "write_path"]

"""The limit surface of a subdivision cage: limit points, exact evaluation at (face, u, v),
tessellation, closest points and face-varying (UV) data, from our own kernels or, for
cross-validation, through OpenSubdiv's Far and Bfr (``backend="opensubdiv"``).

Parameterisation (Bfr's): quads on [0,1]^2 (corner k of the face at (0,0), (1,0), (1,1), (0,1));
triangles (Loop) on u, v >= 0, u + v <= 1; n-gons (Catmull-Clark) as n quad sub-faces, sub-face i
on [c, c + 1/2] x [r, r + 1/2] with c = i % d, r = i // d, d = ceil(sqrt(n)).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import _lisse
from ._geometry import unit_normals
from ._progress import reporter
from ._validate import as_array, converted, option_word, real_array, shown
from .memory import check_memory
from .subdivision import (BACKENDS, FVAR_MODES, MAX_LEVELS, OPENSUBDIV_SCHEMES, OTHER_SCHEMES,
                          _fvar_data, _fvar_mode, _required_word, _resolve, refine_face_varying,
                          scheme_of)

__all__ = ["SubdivisionSurface", "LimitPoints", "SurfacePoints", "FVAR_MODES",
           "refine_face_varying"]  # refine_face_varying lives in lisse.subdivision


@dataclass
class LimitPoints:
    """Limit positions, tangents (unnormalised, as OpenSubdiv's) and unit normals, each (N,3)."""
    positions: np.ndarray
    du: np.ndarray
    dv: np.ndarray
    _normals: np.ndarray | None = field(default=None, repr=False, compare=False)

    @property
    def normals(self) -> np.ndarray:
        return unit_normals(self.du, self.dv) if self._normals is None else self._normals


@dataclass
class SurfacePoints:
    """Evaluation results, each (N,3); derivatives are None unless asked for."""
    positions: np.ndarray
    du: np.ndarray | None = None
    dv: np.ndarray | None = None
    duu: np.ndarray | None = None
    duv: np.ndarray | None = None
    dvv: np.ndarray | None = None
    _normals: np.ndarray | None = field(default=None, repr=False, compare=False)

    @property
    def normals(self) -> np.ndarray:
        if self.du is None:
            raise ValueError("normals: evaluate with derivatives=1 or 2")
        return unit_normals(self.du, self.dv) if self._normals is None else self._normals


def _limit_scheme(mesh, scheme):
    """ValueError naming `scheme` unless it (or the mesh's own scheme) has a limit surface here:
    the lisse.schemes words subdivide but have no limit evaluation, and the kernels would refuse
    them only at the first call, in the binding's words."""
    if not isinstance(mesh, _lisse.mesh.Mesh):
        return  # _resolve names the mesh argument
    word = scheme_of(mesh, scheme)
    if isinstance(word, str) and word in OPENSUBDIV_SCHEMES:
        return
    own = " (the mesh's own scheme; pass scheme=)" if scheme is None else ""
    hint = (f"; lisse.subdivide(mesh, {word!r}, levels) refines with it"
            if isinstance(word, str) and word in OTHER_SCHEMES else "")
    accepted = ", ".join(repr(s) for s in OPENSUBDIV_SCHEMES)
    raise ValueError(f"scheme: SubdivisionSurface has the limit surface of {accepted}, not "
                     f"{shown(word)}{own}{hint}")


class SubdivisionSurface:
    """The limit surface of `mesh` under a subdivision scheme (not given: the mesh's own
    ``mesh.scheme``, else 'catmull-clark').

    >>> surf = lisse.SubdivisionSurface(lisse.shapes.cube())
    >>> surf.evaluate([0, 1], [[0.5, 0.5], [0.0, 0.0]], derivatives=1).normals.shape
    (2, 3)
    """

    def __init__(self, mesh, scheme: str | None = None, *, boundary: str | None = None,
                 crease_method: str | None = None, triangle_rule: str | None = None,
                 backend: str = "lisse"):
        _limit_scheme(mesh, scheme)
        scheme, _, o = _resolve(mesh, scheme, 0, boundary, crease_method, triangle_rule, None)
        self.mesh, self.scheme, self.options = mesh, scheme, dict(o)
        self.backend = _required_word(backend, "backend", BACKENDS)

    def _options(self):
        """The kernels' keyword arguments: scheme, boundary, crease_method, triangle_rule."""
        return dict(self.options, scheme=self.scheme)

    def _backend(self, backend):
        return self.backend if backend is None else option_word(backend, "backend", BACKENDS)

    def vertex_limits(self, level: int = 0, *, backend: str | None = None) -> LimitPoints:
        """Limit position, tangents and unit normal of every vertex of the mesh refined `level`
        times, in the vertex order of ``lisse.subdivide(mesh, levels=level)``. Exact once all
        semi-sharp values have decayed at that level (OpenSubdiv's Limit has the same rule).
        Also available as ``limit_points`` (its former name; not ``lisse.curve_limit_points``,
        the limit of the curve schemes)."""
        if isinstance(level, bool) or not isinstance(level, (int, np.integer)) or not \
                0 <= level <= MAX_LEVELS:
            raise ValueError(f"level: expected an integer 0..{MAX_LEVELS}, got {shown(level)}")
        # the kernel's normals: made in its unit frame, finite and unit where the tangents of a
        # cage near 1e308 overflow
        p, du, dv, normals = _lisse.limit.limit_points(
            self.mesh, level=int(level), backend=self._backend(backend), **self._options())
        return LimitPoints(p, du, dv, normals)

    limit_points = vertex_limits  # the former name, kept as an alias

    def _locations(self, faces, uv):
        f = as_array(faces, "faces")
        if f.ndim != 1 or not (np.issubdtype(f.dtype, np.integer) or f.size == 0):
            raise ValueError(f"faces: expected a 1-D integer array, got shape {f.shape} dtype {f.dtype}")
        a = real_array(uv, "uv", convert=False)  # the shape before any copy
        if a.ndim != 2 or a.shape != (f.shape[0], 2):
            raise ValueError(f"uv: expected shape ({f.shape[0]}, 2), got {a.shape}")
        a = converted(a, "uv")
        # range-checked at full width (int64 / uint64) before the int32 the kernel takes
        outside = (f < 0) | (f >= self.mesh.n_faces)
        if outside.any():
            bad = int(np.argmax(outside))
            raise ValueError(f"faces: face {f[bad]} at position {bad} is out of range "
                             f"(the mesh has {self.mesh.n_faces} faces)")
        return np.ascontiguousarray(f, dtype=np.int32), np.ascontiguousarray(a)

    def evaluate(self, faces, uv, derivatives: int = 0, *, backend: str | None = None,
                 approx_level: int = 10) -> SurfacePoints:
        """Positions (and derivatives) of the limit at points of base faces.

        faces (N,) ints, uv (N,2); derivatives 0, 1 (du, dv) or 2 (also duu, duv, dvv).
        (u,v) outside a face's domain, a face out of range or a hole raise ValueError.
        approx_level: Bfr's approximation levels (backend='opensubdiv' only)."""
        if isinstance(derivatives, bool) or not isinstance(derivatives, (int, np.integer)) \
                or derivatives not in (0, 1, 2):
            raise ValueError(f"derivatives: expected 0, 1 or 2, got {shown(derivatives)}")
        if isinstance(approx_level, bool) or not isinstance(approx_level, (int, np.integer)) \
                or not 1 <= approx_level <= 10:
            raise ValueError(f"approx_level: expected an integer 1..10 (Bfr's range), "
                             f"got {shown(approx_level)}")
        f, a = self._locations(faces, uv)

        r = _lisse.limit.evaluate(self.mesh, f, a, derivatives=int(derivatives),
                                  backend=self._backend(backend),
                                  approx_smooth=int(approx_level),
                                  approx_sharp=int(approx_level), **self._options())
        # positions, du, dv, duu, duv, dvv, and the kernel's normals (as vertex_limits')
        keep = [True] + [derivatives >= 1] * 2 + [derivatives >= 2] * 3 + [derivatives >= 1]
        r = [x if k else None for x, k in zip(r, keep)]
        return SurfacePoints(*r[:6], _normals=r[6])

    def tessellate(self, rate=4, *, backend: str | None = None, progress=None):
        """A Mesh on the limit surface and its unit normals (V,3): rate x rate quads per quad
        face, (rate/2)^2 per quad sub-face of an n-gon (rates are then made even), rate^2
        triangles per Loop triangle. rate: an int, or one per face.

        Watertight: the points on an edge or vertex shared by faces are evaluated once and shared.
        With per-face rates, a cell along an edge whose neighbour samples it more finely takes
        the neighbour's points too (it becomes a polygon), so no T-junction is left. Holes are
        skipped. Returns (mesh, normals). (C++: ``lisse::limit::tessellate``.)
        progress: True (tqdm bar) or a callable(done, total) counting points evaluated; Ctrl-C
        stops the call with KeyboardInterrupt.

        >>> tess, normals = lisse.SubdivisionSurface(lisse.shapes.cube()).tessellate(8)"""
        nf = self.mesh.n_faces
        if isinstance(rate, (int, np.integer)) and not isinstance(rate, bool) \
                and abs(int(rate)) < 1 << 62:
            # one rate for every face: the checks below without their per-face arrays (a few
            # microseconds each, which a small tessellation notices); huge ints go the general
            # way, which tells them as it always has
            r = int(rate)
            if r < 1:
                raise ValueError("rate: expected integers >= 1")
            samples = (float(r) + 1) ** 2 * float(self.mesh.face_vertices.shape[0])
            check_memory(samples * 400, f"tessellate at rate {r}", "; use a lower rate")
            if r > 1 << 14:
                raise ValueError(f"rate: expected integers 1..{1 << 14}")
            with reporter(progress, "tessellate") as report:
                return _lisse.limit.tessellate(self.mesh, np.full(nf, r, dtype=np.int32),
                                               backend=self._backend(backend), progress=report,
                                               **self._options())
        r = as_array(rate, "rate")
        if r.dtype == object or not (np.issubdtype(r.dtype, np.integer) or r.size == 0) \
                or r.ndim > 1 or (r.ndim == 1 and r.shape[0] != nf):
            raise ValueError(f"rate: expected an integer or one per face ({nf}), got {rate!r}")
        if (r < 1).any():
            raise ValueError("rate: expected integers >= 1")
        rates = np.broadcast_to(r, (nf,)).astype(np.float64)
        # the samples and the output mesh: about 400 bytes per sample point (the memory limit
        # speaks first, so a huge rate is told what it would cost)
        samples = ((rates + 1) ** 2 * np.asarray(self.mesh.face_sizes)).sum()
        # (an empty rate array has no max: numpy's "zero-size array to reduction" leaked out)
        top = int(rates.max()) if rates.size else 0
        check_memory(samples * 400, f"tessellate at rate {top}", "; use a lower rate")
        if (rates > 1 << 14).any():
            raise ValueError(f"rate: expected integers 1..{1 << 14}")
        rates = np.ascontiguousarray(rates, dtype=np.int32)
        with reporter(progress, "tessellate") as report:
            return _lisse.limit.tessellate(self.mesh, rates, backend=self._backend(backend),
                                           progress=report, **self._options())

    def closest_point(self, points, *, rate: int = 8, iterations: int = 20,
                      candidates: int = 4, backend: str | None = None, progress=None):
        """Nearest points of the limit surface to `points` (P,3), finite.

        The limit is tessellated at `rate` (its deviation from the limit measured) and held in a
        bounding-volume hierarchy; Newton's method on the squared distance runs, inside the
        (sub-)face domain of each cell that may hold the answer (at most `candidates` per point,
        nearest first), from that cell's nearest point; the nearest result is kept. An answer
        pressing against a side of its domain (or at a corner) continues in the domain across
        it, the face beyond a cage edge or the next sub-face of an n-gon, so it need not lie in
        a candidate cell's face. (C++: ``lisse::limit::closestPoints``.)

        progress: True (tqdm bar) or a callable(done, total); Ctrl-C stops the call with
        KeyboardInterrupt.

        Exact (orthogonal to both tangents, no farther than a dense grid of limit points) beside
        vertices of up to 1,024 edges. Beyond (MAX_CERTIFIED_VALENCE) the limit ripples from
        sector to sector and each ripple holds a local minimum of the distance: the sectors
        there near each point are scanned too (those whose tessellated cells come within its
        answer plus the tessellation's measured deviation, at most 1,024 a point, nearest
        first), but an answer in a face at such a vertex is the nearest found,
        not certified (on fans of 6,000 faces, of 300 queries 0.01 off the limit near the
        centre, up to 4 end up to 3.3e-8 farther than the point they were offset from; without
        the scan up to 279, up to 1.4e-3, 9.6e-3 under Loop), and the call warns
        (UserWarning) naming the vertex, its valence and how many answers lie in its faces.
        With few points on many faces, the faces at such vertices that are searched are each
        point's nearest 256 sectors there by limit points sampled on a tree of the sectors (not
        every face: one point beside an open fan of 10,000 triangles took 4.9 s, now 1.5 s).

        Returns (faces (P,), uv (P,2), positions (P,3), distances (P,))."""
        q = real_array(points, "points", convert=False)  # the shape before any copy
        if q.ndim != 2 or q.shape[1] != 3:
            raise ValueError(f"points: expected shape (P, 3), got {q.shape}")
        q = converted(q, "points")
        if not np.isfinite(q).all():
            bad = int(np.flatnonzero(~np.isfinite(q).all(axis=1))[0])
            raise ValueError(f"points: row {bad} is not finite (NaN or infinite coordinate)")
        for name, value, lo, hi in (("rate", rate, 1, 256), ("iterations", iterations, 0, 1000),
                                    ("candidates", candidates, 1, 64)):
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) \
                    or not lo <= value <= hi:
                raise ValueError(f"{name}: expected an integer {lo}..{hi}, got {shown(value)}")
        with reporter(progress, "closest points") as report:
            found = _lisse.limit.closest_point(self.mesh, np.ascontiguousarray(q), rate=int(rate),
                                               iterations=int(iterations),
                                               candidates=int(candidates),
                                               backend=self._backend(backend), progress=report,
                                               **self._options())
        _warn_beside_crowded_vertices(self.mesh, found[0])
        return found

    def evaluate_face_varying(self, faces, uv, values=None, indices=None, mode="all", *,
                              backend: str | None = None) -> np.ndarray:
        """Face-varying limit (e.g. UVs) at (face, u, v): (N,d).

        values (T,d), indices one per base corner (default: the mesh's OBJ ``vt`` data); mode:
        one of FVAR_MODES (OpenSubdiv's linear-interpolation modes). Ours evaluates the
        face-varying channel as a cage of its own (C++ ``lisse::limit::evaluateFaceVarying``);
        backend="opensubdiv" uses Bfr's InitFaceVaryingSurface."""
        values, indices = _fvar_data(self.mesh, values, indices)
        f, a = self._locations(faces, uv)
        return _lisse.limit.evaluate_face_varying(self.mesh, f, a, values=values, indices=indices,
                                                  mode=_fvar_mode(mode),
                                                  backend=self._backend(backend),
                                                  **self._options())


# Valence up to which closest_point's answers beside a vertex are exact (C++
# limit::kMaxCertifiedValence).
MAX_CERTIFIED_VALENCE = _lisse.limit.MAX_CERTIFIED_VALENCE


def _warn_beside_crowded_vertices(mesh, faces) -> None:
    """Warns when answers lie in faces at a vertex of more than MAX_CERTIFIED_VALENCE edges
    (closest_point's answers there are not certified)."""
    valence = np.asarray(mesh.valence)
    if faces.size == 0 or valence.size == 0 or valence.max() <= MAX_CERTIFIED_VALENCE:
        return
    sizes = np.asarray(mesh.face_sizes)
    corners = np.asarray(mesh.face_vertices)
    crowded = valence[corners] > MAX_CERTIFIED_VALENCE
    at = np.repeat(np.arange(sizes.size), sizes)
    # per answer, the first crowded corner of its face (faces with none: -1)
    first = np.full(sizes.size, -1, dtype=np.int64)
    hit = np.flatnonzero(crowded)[::-1]
    first[at[hit]] = corners[hit]
    vertex = first[faces]
    near = vertex >= 0
    if not near.any():
        return
    v = int(vertex[near][0])
    import warnings
    warnings.warn(f"closest_point: {int(near.sum())} of {faces.size} answers lie in faces at "
                  f"vertices of more than {MAX_CERTIFIED_VALENCE} edges (vertex {v}, valence "
                  f"{int(valence[v])}, the first): there the limit ripples from sector to sector "
                  f"and the search may stop in a local minimum of the distance, so those answers "
                  f"are the nearest found, not certified", stacklevel=3)


def add_limit_command(sub) -> None:
    """Adds `lisse limit IN -o OUT --rate N` to the CLI's subparsers."""
    from .batch import add_batch_arguments

    s = sub.add_parser("limit", help="write the tessellated limit surface")
    s.add_argument("input", nargs="+", help="one file, or several with -o FOLDER")
    s.add_argument("-o", "--output", required=True, help="output file, or a folder for a batch")
    s.add_argument("--to", help="batch: extension of the outputs (default: the input's)")
    add_batch_arguments(s)
    s.add_argument("--rate", type=int, default=4)
    s.add_argument("--scheme", default="catmull-clark", choices=["catmull-clark", "loop"])
    s.add_argument("--boundary", choices=["none", "edge-only", "edge-and-corner"])
    s.add_argument("--crease-method", choices=["uniform", "chaikin"])
    s.add_argument("--triangle-rule", choices=["catmull-clark", "smooth"])
    s.add_argument("--backend", default="lisse", choices=["lisse", "opensubdiv"])
    from .batch import _batch_or_one
    s.set_defaults(run=_batch_or_one, run_one=_limit_command)


def _limit_command(args) -> int:
    from .files import read, write
    mesh = read(args.input)
    surf = SubdivisionSurface(mesh, args.scheme, boundary=args.boundary,
                              crease_method=args.crease_method, triangle_rule=args.triangle_rule,
                              backend=args.backend)
    tess, _ = surf.tessellate(args.rate)
    write(args.output, tess)
    print(f"{args.output}: {tess.n_vertices} vertices, {tess.n_faces} faces")
    return 0

"""Uniform subdivision. Catmull-Clark, Loop and bilinear with OpenSubdiv 3.5's semantics
(semi-sharp creases, corners, holes, boundary modes, Chaikin creasing, smooth triangles), from
our own kernels or, for cross-validation, through OpenSubdiv itself; and the schemes OpenSubdiv
lacks (lisse.schemes: Doo-Sabin, sqrt3, 4-8, modified butterfly, midpoint, Warren-weighted
Loop) through the same calls."""
from __future__ import annotations

import numbers

import numpy as np

from . import _lisse
from ._pickling import ByConstructorArguments, _rebuild
from ._progress import reporter
from ._validate import (_int_array, _ragged_rows, as_array, check_elements, converted, option_word,
                        real_array, shown)
from .memory import check_memory

OPENSUBDIV_SCHEMES = ("catmull-clark", "loop", "bilinear")
OTHER_SCHEMES = ("doo-sabin", "sqrt3", "four-eight", "butterfly", "midpoint")
SCHEMES = OPENSUBDIV_SCHEMES + OTHER_SCHEMES
LOOP_WEIGHTS = ("loop", "warren")
BOUNDARIES = ("none", "edge-only", "edge-and-corner")
CREASE_METHODS = ("uniform", "chaikin")
TRIANGLE_RULES = ("catmull-clark", "smooth")
BACKENDS = ("lisse", "opensubdiv")
FVAR_MODES = ("none", "corners-only", "corners-plus1", "corners-plus2", "boundaries", "all")
DEFAULTS = {"boundary": "edge-and-corner", "crease_method": "uniform", "triangle_rule": "catmull-clark"}


MAX_LEVELS = 64  # beyond any mesh's reach (one quad has 4^levels faces); see kMaxRefineLevels



def _report_done(report):
    """The one report of a call whose kernel does not tick (the other schemes): done == total."""
    if report is not None:
        report(1, 1)

def _required_word(value, name, accepted):
    if value is None:
        raise ValueError(f"{name}: expected one of " + ", ".join(repr(a) for a in accepted)
                         + ", got None")
    return option_word(value, name, accepted)


def scheme_of(mesh, scheme):
    """`scheme` when given, else the mesh's own (a file's tag, USD's subdivisionScheme), else
    Catmull-Clark. A mesh whose file says 'none' (plain polygons) needs an explicit scheme."""
    if scheme is not None:
        return scheme
    if mesh.scheme == "none":
        raise ValueError("scheme: the mesh's own subdivision scheme is 'none' (plain polygons); "
                         "pass scheme= to subdivide it anyway")
    return mesh.scheme or "catmull-clark"


def _resolve(mesh, scheme, levels, boundary, crease_method, triangle_rule, max_memory,
             loop_weights="loop", footprint="parent"):
    """Arguments override the mesh's tags, which override the defaults; every word checked.
    footprint: what the call holds at its peak, for the memory check ('output': subdivide;
    'opensubdiv': its OpenSubdiv backend; 'levels': a plan; 'parent': the last parent level
    beside the output).
    Returns (kernel word, levels, options): the kernel word is one of OPENSUBDIV_SCHEMES, or a
    lisse.schemes word ('loop-warren' for Loop with Warren's weights)."""
    if not isinstance(mesh, _lisse.mesh.Mesh):
        raise ValueError(f"mesh: expected a lisse.Mesh, got {type(mesh).__name__}")
    scheme = _required_word(scheme_of(mesh, scheme), "scheme", SCHEMES)
    loop_weights = _required_word(loop_weights, "loop_weights", LOOP_WEIGHTS)
    if loop_weights == "warren" and scheme != "loop":
        raise ValueError(f"loop_weights: only for scheme='loop', not {scheme!r}")
    if isinstance(levels, bool) or not isinstance(levels, numbers.Integral):
        raise ValueError(f"levels: expected a non-negative integer, got {shown(levels)}")
    if levels < 0:
        raise ValueError(f"levels: expected a non-negative integer, got {levels}")
    if levels > MAX_LEVELS:
        raise ValueError(f"levels: {levels} is more than {MAX_LEVELS}; no mesh can be refined "
                         "that far (one quad would have 4^levels faces)")
    if max_memory is not None and (isinstance(max_memory, bool)
                                   or not isinstance(max_memory, numbers.Integral)
                                   or max_memory <= 0):
        raise ValueError(f"max_memory: expected a positive number of bytes, got {shown(max_memory)}")
    kernel = "loop-warren" if loop_weights == "warren" else scheme
    if kernel in OPENSUBDIV_SCHEMES:
        chosen = {
            "boundary": option_word(boundary, "boundary", BOUNDARIES) or mesh.boundary,
            "crease_method": option_word(crease_method, "crease_method", CREASE_METHODS) or mesh.crease_method,
            "triangle_rule": option_word(triangle_rule, "triangle_rule", TRIANGLE_RULES) or mesh.triangle_rule,
        }
        for key, value in chosen.items():
            chosen[key] = value or DEFAULTS[key]
        need = _lisse.subdiv.estimate_bytes(mesh, scheme=scheme, levels=int(levels),
                                            footprint=footprint)
    else:  # these schemes have no such options: refuse them rather than ignore them
        given = [k for k, v in (("boundary", boundary), ("crease_method", crease_method),
                                ("triangle_rule", triangle_rule)) if v is not None]
        if given:
            raise ValueError(f"{', '.join(given)}: not an option of the {kernel!r} scheme (only of "
                             f"{', '.join(repr(s) for s in OPENSUBDIV_SCHEMES)})")
        chosen = {}
        # (subdivide builds no matrices: a Doo-Sabin n-gon's n^2 entries are a plan's only)
        need = _lisse.schemes.estimate_bytes(mesh, scheme=kernel, levels=int(levels),
                                             matrices=footprint == "levels")
    check_memory(need, f"subdividing {mesh.n_faces} faces {levels} levels ({scheme})",
                 "; pass max_memory= (bytes) or raise lisse.set_memory_limit to allow it",
                 max_memory)
    return kernel, int(levels), chosen


def subdivide(mesh, scheme: str | None = None, levels: int = 1, *, boundary: str | None = None,
              crease_method: str | None = None, triangle_rule: str | None = None,
              backend: str = "lisse", loop_weights: str = "loop",
              max_memory: int | None = None, progress=None) -> "_lisse.mesh.Mesh":
    """Uniformly subdivides `mesh` `levels` times and returns the refined Mesh.

    scheme: 'catmull-clark' (any polygons), 'loop' (triangles only), 'bilinear' -- with
    OpenSubdiv's semantics -- or one of lisse.schemes': 'doo-sabin', 'sqrt3', 'four-eight',
    'butterfly', 'midpoint' (these take no boundary/crease options and refuse sharpness).
    Not given: the mesh's own scheme (``mesh.scheme``, e.g. USD's subdivisionScheme), else
    'catmull-clark'.
    loop_weights: 'loop' (Loop's, as OpenSubdiv) or 'warren' (Warren's, as libigl's igl.loop).
    boundary: 'none' | 'edge-only' | 'edge-and-corner'; crease_method: 'uniform' | 'chaikin';
    triangle_rule: 'catmull-clark' | 'smooth'. An option not given comes from the mesh's file
    tags, else the default ('edge-and-corner', 'uniform', 'catmull-clark').
    backend: 'lisse' (our kernels) or 'opensubdiv' (the same request through OpenSubdiv's Far,
    for cross-validation). Vertices come in OpenSubdiv's order (children of vertices, then of
    faces, then of edges), so the two backends agree index by index.
    The result carries the children's edge and vertex sharpness and holes: subdividing it again
    by one level equals subdividing the input by one more level.
    Non-manifold input (edges in one, three or more faces or in two faces running the same way,
    vertices with several fans of faces) is refined with OpenSubdiv 3.5's rules and order: such
    edges and vertices are infinitely sharp, except the vertices of an interior non-manifold
    crease (a "fin"). With boundary='none' the faces OpenSubdiv excludes from the limit surface
    (at boundary vertices whose boundary edges are not infinitely sharp) are the result's holes.
    max_memory: bytes; a request estimated above it (default: lisse.get_memory_limit()) is
    refused before anything is allocated with lisse.MemoryLimitError.
    progress: True for a tqdm bar, or a callable(done, total) (see lisse._progress); Ctrl-C
    stops the call with KeyboardInterrupt.

    >>> cube = lisse.shapes.creased_cube(2.5)
    >>> lisse.subdivide(cube, levels=2).n_faces
    96
    """
    backend = _required_word(backend, "backend", BACKENDS)
    kernel, levels, o = _resolve(mesh, scheme, levels, boundary, crease_method, triangle_rule,
                                 max_memory, loop_weights,
                                 "output" if backend == "lisse" else "opensubdiv")
    max_bytes = min(max_memory or 0, 2**63 - 1)  # the kernel's int64
    if kernel not in OPENSUBDIV_SCHEMES:
        if backend == "opensubdiv":
            raise ValueError(f"backend: OpenSubdiv has no {kernel!r} scheme; use backend='lisse'")
        from . import schemes
        with reporter(progress, "subdivide") as report:
            out = _lisse.schemes.subdivide(mesh, scheme=kernel, levels=levels, max_bytes=max_bytes)
            _report_done(report)
        return out
    with reporter(progress, "subdivide") as report:
        return _lisse.subdiv.subdivide(mesh, scheme=kernel, levels=levels, **o, backend=backend,
                                       max_bytes=max_bytes, progress=report)


class SubdivisionPlan(ByConstructorArguments):
    """Topology refined once; then any per-vertex data refined many times (the animation case).
    Pickled and copied as the plan built again from its arguments (progress left out); its
    kernel plan alone cannot be pickled.

    >>> plan = lisse.SubdivisionPlan(cage, scheme="catmull-clark", levels=2)
    >>> plan.refine(new_points)      # (V0, k) -> (VL, k): positions, colours, any vertex data
    >>> plan.matrix()                # scipy.sparse CSR (VL, V0): refine applied to the identity
    >>> plan.mesh                    # the refined Mesh (points = the cage's refined points)
    """

    def __init__(self, mesh, scheme: str | None = None, levels: int = 1, *,
                 boundary: str | None = None, crease_method: str | None = None,
                 triangle_rule: str | None = None, loop_weights: str = "loop",
                 max_memory: int | None = None, progress=None):
        kernel, levels, o = _resolve(mesh, scheme, levels, boundary, crease_method, triangle_rule,
                                     max_memory, loop_weights, "levels")
        max_bytes = min(max_memory or 0, 2**63 - 1)  # the kernel's int64
        self.scheme, self.levels, self.options = scheme_of(mesh, scheme), levels, dict(o)
        self._cage = mesh
        with reporter(progress, "subdivision plan") as report:
            if kernel in OPENSUBDIV_SCHEMES:
                self._plan = _lisse.subdiv.Plan(mesh, scheme=kernel, levels=levels, **o,
                                                max_bytes=max_bytes, progress=report)
            else:
                self._plan = _lisse.schemes.Plan(mesh, scheme=kernel, levels=levels,
                                                 max_bytes=max_bytes)
                _report_done(report)
        self._mesh = None

    def __reduce__(self):
        # copy.deepcopy, pickle: "cannot pickle 'Plan' object" before
        args, kwargs = self._constructor_arguments
        return (_rebuild, (type(self), args, {k: v for k, v in kwargs.items() if k != "progress"}))

    @property
    def mesh(self) -> "_lisse.mesh.Mesh":
        if self._mesh is None:
            self._mesh = self._plan.mesh
        return self._mesh

    @property
    def n_base_vertices(self) -> int:
        return self._plan.n_base_vertices

    @property
    def n_vertices(self) -> int:
        return self._plan.n_vertices

    def refine(self, values, out: np.ndarray | None = None, *, progress=None) -> np.ndarray:
        """values (V0,) or (V0, k) float -> (VL,) or (VL, k) float64.

        out: an optional C-contiguous float64 array of the result's shape to write into (no
        allocation: reuse it frame after frame); it is returned.
        progress: True (tqdm bar) or a callable(done, total), as for lisse.subdivide."""
        a = real_array(values, "values", convert=False)
        flat = a.ndim == 1
        if a.ndim not in (1, 2) or a.shape[0] != self.n_base_vertices:
            raise ValueError(f"values: expected shape ({self.n_base_vertices},) or "
                             f"({self.n_base_vertices}, k), got {a.shape}")
        # the result's size comes from the caller's width: checked before anything is allocated
        check_memory(8 * self.n_vertices * (a.shape[1] if a.ndim == 2 else 1) * (1 if out is not None else 2),
                     f"refine: {self.n_vertices} rows of {a.shape[1] if a.ndim == 2 else 1} values",
                     "; refine fewer columns at a time")
        a = np.ascontiguousarray(a, dtype=np.float64)
        if out is not None:
            shape = (self.n_vertices,) if flat else (self.n_vertices, a.shape[1])
            if (not isinstance(out, np.ndarray) or out.shape != shape or out.dtype != np.float64
                    or not out.flags.c_contiguous or not out.flags.writeable):
                raise ValueError(f"out: expected a writeable C-contiguous float64 array of shape {shape}")
            with reporter(progress, "refine") as report:
                if isinstance(self._plan, _lisse.subdiv.Plan):
                    self._plan.refine(a.reshape(a.shape[0], -1),
                                      out=out.reshape(self.n_vertices, -1), progress=report)
                else:
                    out.reshape(self.n_vertices, -1)[...] = self._plan.refine(a.reshape(a.shape[0], -1))
                    _report_done(report)
            return out
        with reporter(progress, "refine") as report:
            if isinstance(self._plan, _lisse.subdiv.Plan):
                result = self._plan.refine(a.reshape(a.shape[0], -1), progress=report)
            else:
                result = self._plan.refine(a.reshape(a.shape[0], -1))
                _report_done(report)
        return result[:, 0] if flat else result

    def refine_face_varying(self, values=None, indices=None, mode="all", *,
                            backend: str = "lisse"):
        """Face-varying data (UVs) refined with this plan's levels and options: values (T,d) and
        indices one per base corner (default: the cage's OBJ ``vt``) -> (values (T',d), indices
        one per corner of ``plan.mesh``'s faces). mode: one of OpenSubdiv's six
        linear-interpolation modes ("none", "corners-only", "corners-plus1", "corners-plus2",
        "boundaries", "all"); backend="opensubdiv" runs Far's InterpolateFaceVarying."""
        if not isinstance(self._plan, _lisse.subdiv.Plan):
            raise ValueError(f"refine_face_varying: for {', '.join(OPENSUBDIV_SCHEMES)} "
                             f"(OpenSubdiv's weights), not this plan's {self.scheme!r}")
        o = self.options
        return refine_face_varying(self._cage, values, indices, level=self.levels, mode=mode,
                                   scheme=self.scheme, boundary=o["boundary"],
                                   crease_method=o["crease_method"],
                                   triangle_rule=o["triangle_rule"], backend=backend)

    def matrix(self, level: int | None = None, *, progress=None):
        """The refinement as a scipy.sparse.csr_matrix of shape (VL, V0); with `level`, that
        level's own matrix (vertices of level+1 by vertices of level), so that
        matrix() == matrix(L-1) @ ... @ matrix(0)."""
        import scipy.sparse

        if level is None:
            with reporter(progress, "matrix") as report:
                if isinstance(self._plan, _lisse.subdiv.Plan):
                    parts = self._plan.matrix(progress=report)
                else:
                    parts = self._plan.matrix()
                    _report_done(report)
        else:
            if self.levels == 0:  # ("expected an integer 0..-1" before)
                raise ValueError(f"level: a plan of 0 levels has no level matrices, got "
                                 f"{shown(level)}")
            if isinstance(level, bool) or not isinstance(level, numbers.Integral) or not 0 <= level < self.levels:
                raise ValueError(f"level: expected an integer 0..{self.levels - 1}, got {shown(level)}")
            parts = self._plan.level_matrix(int(level))
        indptr, indices, data, shape = parts
        return scipy.sparse.csr_matrix((data, indices, indptr), shape=shape)


def opensubdiv_stencils(mesh, scheme: str = "catmull-clark", levels: int = 1, *, boundary=None,
                        crease_method=None, triangle_rule=None):
    """OpenSubdiv's StencilTableReal<double> for the same refinement, as scipy.sparse CSR
    (VL, V0): the reference for SubdivisionPlan.matrix()."""
    import scipy.sparse

    scheme, levels, o = _resolve(mesh, scheme, levels, boundary, crease_method, triangle_rule, None)
    if scheme not in OPENSUBDIV_SCHEMES:
        raise ValueError(f"scheme: OpenSubdiv has no {scheme!r} scheme")
    indptr, indices, data, shape = _lisse.subdiv.opensubdiv_stencils(
        mesh, scheme=scheme, levels=levels, **o)
    return scipy.sparse.csr_matrix((data, indices, indptr), shape=shape)


def _fvar_mode(mode) -> int:
    """One of FVAR_MODES (or its index 0..5) -> its index."""
    if isinstance(mode, (int, np.integer)) and not isinstance(mode, bool) and 0 <= mode < 6:
        return int(mode)
    return FVAR_MODES.index(_required_word(mode, "mode", FVAR_MODES))


def _fvar_data(mesh, values, indices):
    """(values (T,d) float64, indices (corners,) int32): the arguments, or the mesh's OBJ vt."""
    if values is None:
        values, indices = mesh.uv, mesh.uv_indices
        if values is None:
            raise ValueError("values: the mesh has no face-varying data (OBJ vt)")
    v = real_array(values, "values", convert=False)  # the shape before any copy
    if v.ndim == 1:
        v = v[:, None]
    if v.ndim != 2 or v.shape[1] < 1:
        raise ValueError(f"values: expected shape (T, d), got {v.shape}")
    v = converted(v, "values")
    if not np.isfinite(v).all():  # (Mesh.set_uv refuses them; here they came back as NaN)
        bad = int(np.flatnonzero(~np.isfinite(v).all(axis=1))[0])
        raise ValueError(f"values: row {bad} is not finite ({v[bad].tolist()})")
    idx = indices
    if isinstance(idx, (list, tuple)) and idx and not np.isscalar(idx[0]):  # one row per face
        joined = _ragged_rows(idx)
        idx = joined[1] if joined is not None else \
            np.concatenate([as_array(x, "indices").ravel() for x in idx])
    idx = as_array(idx, "indices")
    # (ravel copies a non-contiguous view, then the int32 copy: both refused by the limit first)
    check_elements(idx.size, f"indices: a copy of {idx.size} indices", idx.dtype.itemsize + 4,
                   "; pass fewer indices (or raise the limit: lisse.set_memory_limit)")
    idx = idx.ravel()
    if idx.size and not np.issubdtype(idx.dtype, np.integer):
        _int_array(idx, "indices")  # lisse's words for text, objects, booleans, fractions
        raise ValueError(f"indices: expected integers, got dtype {idx.dtype}")
    if idx.size and (idx.min() < 0 or idx.max() >= len(v)):
        raise ValueError(f"indices: values out of range 0..{len(v) - 1}")
    return v, np.ascontiguousarray(idx, dtype=np.int32)


def refine_face_varying(mesh, values=None, indices=None, *, level: int = 1, mode="all",
                        scheme: str = "catmull-clark", boundary=None, crease_method=None,
                        triangle_rule=None, backend: str = "lisse"):
    """Face-varying data (e.g. UVs) refined `level` times: returns (values (T',d), indices (one
    per corner of the refined faces, in the face order of ``lisse.subdivide``)).

    values (T,d) and indices (one per base corner) default to the mesh's OBJ ``vt`` data.
    mode: one of FVAR_MODES (OpenSubdiv's linear-interpolation modes). Our kernel refines the
    channel as a cage of its own (C++ ``lisse::subdiv::refineFaceVarying``); backend="opensubdiv"
    runs Far's PrimvarRefiner::InterpolateFaceVarying instead. Values are numbered differently
    by the two backends; ``values[indices]`` (per corner) agree.

    >>> uv, idx = lisse.refine_face_varying(mesh, level=2, mode="corners-only")
    """
    scheme, level, o = _resolve(mesh, scheme, level, boundary, crease_method, triangle_rule, None)
    if scheme not in OPENSUBDIV_SCHEMES:
        raise ValueError(f"scheme: face-varying refinement is for {', '.join(OPENSUBDIV_SCHEMES)}, "
                         f"not {scheme!r}")
    backend = _required_word(backend, "backend", BACKENDS)
    v, idx = _fvar_data(mesh, values, indices)
    m = _fvar_mode(mode)
    if scheme == "bilinear":
        m = FVAR_MODES.index("all")
    fn = _lisse.subdiv.refine_face_varying if backend == "lisse" \
        else _lisse.limit.refine_face_varying_opensubdiv
    return fn(mesh, values=v, indices=idx, scheme=scheme, level=level, **o, mode=m)

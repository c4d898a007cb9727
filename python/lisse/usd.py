"""USD in and out (needs usd-core: ``pip install lisse[usd]``): a UsdGeomMesh with every
subdivision attribute maps onto a lisse.Mesh and back.

USD's own defaults apply to what a prim does not author (they differ from OBJ's and from
OpenSubdiv's Sdc::Options): subdivisionScheme catmullClark, interpolateBoundary edgeAndCorner,
faceVaryingLinearInterpolation cornersPlus1, triangleSubdivisionRule catmullClark. Creases are
chains (crease i lists creaseLengths[i] vertices, so creaseLengths[i] - 1 edges) with one
sharpness per crease or one per edge; leftHanded prims have their faces (and face-varying
indices) reversed keeping each face's first corner; primvars:st (with :indices) are the UVs.
USD has no crease method: Chaikin is kept in the custom attribute ``lisse:creaseMethod``.
Points and UVs are float32 in USD, so they round-trip at float32 precision.

>>> m = lisse.usd.read("asset.usda", prim="/World/Body")
>>> for path, mesh in lisse.usd.meshes("asset.usda"): ...
>>> lisse.usd.write("out.usda", "/World/Refined", lisse.subdivide(m, levels=2))
"""
from __future__ import annotations

import contextlib
import glob
import io
import os
import re
import warnings

import numpy as np

from . import _lisse

EXTENSIONS = (".usd", ".usda", ".usdc")
CREASE_METHOD_ATTRIBUTE = "lisse:creaseMethod"

# USD token <-> lisse word, each table with USD's default first.
SCHEMES = {"catmullClark": "catmull-clark", "loop": "loop", "bilinear": "bilinear", "none": "none"}
BOUNDARIES = {"edgeAndCorner": "edge-and-corner", "edgeOnly": "edge-only", "none": "none"}
FVAR_LINEAR = {"cornersPlus1": "corners-plus1", "none": "none", "cornersOnly": "corners-only",
               "cornersPlus2": "corners-plus2", "boundaries": "boundaries", "all": "all"}
TRIANGLE_RULES = {"catmullClark": "catmull-clark", "smooth": "smooth"}
ORIENTATIONS = {"rightHanded": False, "leftHanded": True}  # -> whether the faces are reversed
# What lisse assumes when a mesh (say from OBJ) states nothing: written out explicitly, since
# USD's defaults would otherwise change the meaning (face-varying 'all' is not USD's default).
LISSE_DEFAULTS = {"scheme": "catmull-clark", "boundary": "edge-and-corner",
                  "fvar_interpolation": "all", "triangle_rule": "catmull-clark"}


def is_usd_path(path) -> bool:
    # bytes too, as the other formats take them (b"scene.usda" was "unknown extension '.usda'")
    return isinstance(path, (str, bytes, os.PathLike)) and \
        os.fsdecode(path).lower().endswith(EXTENSIONS)


def _pxr():
    try:
        from pxr import Sdf, Usd, UsdGeom, Vt
    except ImportError:
        raise ImportError("USD files need usd-core: pip install 'lisse[usd]' (or usd-core)") from None
    return Sdf, Usd, UsdGeom, Vt


def _error_text(exc) -> str:
    """pxr's message, or (when it quotes bytes of the file that are not UTF-8, so that turning
    it into text fails) a message that says so; never a UnicodeDecodeError in its place."""
    try:
        return str(exc).strip()
    except UnicodeError:
        return "the file holds bytes that are not UTF-8 where USD expects text"


MAX_LAYERS = 10_000  # layers one stage may pull in (sublayers, references, payloads)


def _open(path):
    _, Usd, _, _ = _pxr()
    from ._validate import regular_file
    name = os.fsdecode(path)
    if not os.path.exists(name):
        raise FileNotFoundError(f"{name}: no such file")
    if os.path.isdir(name):
        raise IsADirectoryError(f"cannot read '{name}': a directory, not a USD file")
    regular_file(name)
    try:
        held = _check_layers(name)  # kept open: the stage finds them parsed already
        stage = Usd.Stage.Open(name)
        del held
    except OSError:
        raise
    except Exception as exc:  # pxr.Tf.ErrorException: a parse error with USD's own location
        raise OSError(f"{name}: cannot be read as USD ({_error_text(exc)})") from None
    if stage is None:
        raise OSError(f"{name}: cannot be read as USD")
    # A sublayer, reference or payload that cannot be opened (missing, a folder, not USD, a
    # cycle) is only a warning to USD, which composes the stage without it: the mesh read
    # would silently lack what that layer says (its points, its creases, the mesh itself).
    errors = stage.GetCompositionErrors()
    if errors:
        more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
        raise OSError(f"{name}: cannot compose the stage: {_error_text(errors[0])}{more}")
    return stage


def _check_layers(name):
    """Every layer the stage will open (sublayers, references, payloads, recursively) must be a
    regular file: Usd.Stage.Open waited forever on a reference to a FIFO. Each layer is opened
    alone (Sdf) before the stage is; missing ones are left to the composition errors. Returns
    the layers opened."""
    Sdf, _, _, _ = _pxr()
    from ._validate import regular_file
    seen, todo, layers = set(), [os.path.abspath(name)], []
    while todo:
        layer_path = todo.pop()
        if layer_path in seen:
            continue
        seen.add(layer_path)
        if len(seen) > MAX_LAYERS:
            raise OSError(f"{name}: the stage pulls in more than {MAX_LAYERS} layers")
        layer = Sdf.Layer.FindOrOpen(layer_path)
        if layer is None:
            continue
        layers.append(layer)
        for asset in [*layer.GetCompositionAssetDependencies(), *_clip_assets(layer)]:
            target = layer.ComputeAbsolutePath(asset)
            # a clip template (clip.###.usda) stands for the files it matches
            targets = sorted(glob.glob(re.sub(r"#+", "*", glob.escape(target))))[:MAX_LAYERS] \
                if "#" in asset else [target]
            for target in targets:
                if not target or not os.path.exists(target) or os.path.isdir(target):
                    continue  # USD reports it as a composition error, refused after opening
                try:
                    regular_file(target)
                except OSError as exc:
                    raise OSError(f"{name}: layer {layer.identifier} refers to @{asset}@: "
                                  f"{exc}") from None
                todo.append(target)
    return layers


def _clip_assets(layer):
    """The layers a layer's value clips name (clip sets and the older clip* fields): USD opens
    them while composing the stage, so a FIFO among them hung Usd.Stage.Open too."""
    found = []

    def visit(path):
        spec = layer.GetPrimAtPath(path) if path.IsPrimPath() or path.IsPrimVariantSelectionPath() \
            else None
        if not spec:
            return
        sets = list(spec.GetInfo("clips").values()) if spec.HasInfo("clips") else []
        legacy = {k[4].lower() + k[5:]: spec.GetInfo(k) for k in (
            "clipAssetPaths", "clipManifestAssetPath", "clipTemplateAssetPath") if spec.HasInfo(k)}
        for clip_set in sets + [legacy]:
            found.extend(a.path for a in clip_set.get("assetPaths", []))
            manifest = clip_set.get("manifestAssetPath")
            if manifest and manifest.path:
                found.append(manifest.path)
            if clip_set.get("templateAssetPath"):
                found.append(str(clip_set["templateAssetPath"]))

    Sdf, _, _, _ = _pxr()
    layer.Traverse(Sdf.Path.absoluteRootPath, visit)
    return found


def _mesh_prims(stage):
    _, Usd, UsdGeom, _ = _pxr()
    # Instance proxies too: a mesh under an instanceable prim is a mesh of the stage (plain
    # Traverse() skips it, and such a file "held no UsdGeomMesh")
    return [p for p in stage.Traverse(Usd.TraverseInstanceProxies()) if p.IsA(UsdGeom.Mesh)]


def _time(time):
    _, Usd, _, _ = _pxr()
    return Usd.TimeCode.Default() if time is None else Usd.TimeCode(float(time))


# ---- reading ------------------------------------------------------------------------------------

def _get_quietly(attr, t):
    """attr.Get(t), and what pxr printed meanwhile. Text that is not UTF-8 (a token "\xff")
    cannot become a Python str: pxr prints the UnicodeDecodeError on sys.stderr itself (as
    PyErr_Print does; it leaked past lisse's error onto the caller's stderr) and returns None.
    (sys.stderr is swapped for the call: another thread's writes to it then land here too.)"""
    with contextlib.redirect_stderr(io.StringIO()) as printed:
        value = attr.Get(t)
    return value, printed.getvalue().strip()


def _value(attr, t, where, name):
    """An attribute's value at t; None when it has none (not authored, no fallback). An
    authored value USD cannot hand over is an error, not "not authored": one at time samples
    only, read at the default time, and text that is not UTF-8 (pxr's UnicodeDecodeError, kept
    off stderr, is quoted in the error)."""
    value, printed = _get_quietly(attr, t) if attr else (None, "")
    if value is None and attr and attr.HasAuthoredValue():
        samples = attr.GetTimeSamples()
        if samples and t.IsDefault():
            raise ValueError(f"{where}: {name} has no default value, only time samples "
                             f"({samples[0]:g} .. {samples[-1]:g}); pass time=")
        said = f": {printed.splitlines()[-1]}" if printed else "?"
        raise ValueError(f"{where}: {name}: its value cannot be read (text that is not "
                         f"UTF-8{said})")
    return value


# what each kind of array attribute must hold: numpy kinds, dimensions, words for messages
_KINDS = {"int": ("iu", 1, "an array of integers (int[])"),
          "real": ("iuf", 1, "an array of numbers (float[])"),
          "vec3": ("iuf", 2, "an array of 3-vectors (point3f[])")}


def _get(attr, t, dtype, where, name, kind="int"):
    """An attribute's value as a numpy array (empty when not authored), of the kind its schema
    says: a float faceVertexCounts or holeIndices was truncated to integers, a float[] points
    reshaped into triples, without a word."""
    value = _value(attr, t, where, name)
    kinds, ndim, words = _KINDS[kind]
    if value is None:
        return np.zeros((0, 3) if ndim == 2 else (0,), dtype)
    try:
        a = np.asarray(value)
    except Exception:  # noqa: BLE001 - whatever pxr hands over, the message says what it is
        a = np.zeros((1, 1, 1), object)
    if a.dtype.kind not in kinds or a.ndim != ndim or (ndim == 2 and a.shape[1] != 3):
        raise ValueError(f"{where}: {name}: expected {words}, got {_authored_type(attr)}")
    return a.astype(dtype)


def _authored_type(attr):
    """The type the file gives an attribute (attr.GetTypeName() is the schema's, int[] for a
    float[] faceVertexCounts)."""
    stack = attr.GetPropertyStack()
    return str(stack[0].typeName) if stack else str(attr.GetTypeName())


def _token(attr, t, table, where, name):
    value = _value(attr, t, where, name)
    if value is None:  # not authored and no fallback: USD's default, the table's first entry
        return next(iter(table.values()))
    if value not in table:
        raise ValueError(f"{where}: {name}: unknown value {str(value)!r}; accepted: "
                         + ", ".join(repr(k) for k in table))
    return table[value]


def _first_bad(mask):
    return int(np.argmax(mask))


def _check_indices(values, count, where, name, what):
    bad = (values < 0) | (values >= count)
    if bad.any():
        i = _first_bad(bad)
        raise ValueError(f"{where}: {name}[{i}] = {int(values[i])} is outside the {count} {what}")


def _check_sharpness(values, where, name):
    bad = ~np.isfinite(values) | (values < 0)
    if bad.any():
        i = _first_bad(bad)
        raise ValueError(f"{where}: {name}[{i}] = {values[i]}: a sharpness must be finite and >= 0")


def _check_runs(lengths, indices, n_points, where, names, minimum, what):
    """CSR runs (faces, crease chains): every length >= minimum, lengths summing to the number
    of indices, every index one of the points. names: (lengths attribute, indices attribute)."""
    if lengths.size and lengths.min() < minimum:
        i = _first_bad(lengths < minimum)
        raise ValueError(f"{where}: {names[0]}[{i}] = {int(lengths[i])}: {what} needs at least "
                         f"{minimum} vertices")
    if int(lengths.sum()) != indices.size:
        raise ValueError(f"{where}: {names[0]} sum to {int(lengths.sum())} but {names[1]} has "
                         f"{indices.size} entries")
    _check_indices(indices, n_points, where, names[1], "points")


def _reversal(counts):
    """Per corner, the corner it takes its value from when every face is reversed keeping its
    first corner (how OpenUSD hands a leftHanded mesh to OpenSubdiv)."""
    offsets = np.concatenate([[0], np.cumsum(counts)])
    face = np.repeat(np.arange(counts.size), counts)
    local = np.arange(offsets[-1]) - offsets[face]
    return offsets[face] + (counts[face] - local) % counts[face]


def _crease_edges(indices, lengths, sharpness, n_points, where):
    """Crease chains -> (edge vertex pairs (K, 2), sharpness (K,))."""
    _check_runs(lengths, indices, n_points, where, ("creaseLengths", "creaseIndices"), 2, "a crease")
    n_edges = int((lengths - 1).sum())
    if sharpness.size == lengths.size:
        per_edge = np.repeat(sharpness, lengths - 1)
    elif sharpness.size == n_edges:
        per_edge = sharpness
    else:
        raise ValueError(f"{where}: creaseSharpnesses has {sharpness.size} values; expected one per "
                         f"crease ({lengths.size}) or one per crease edge ({n_edges})")
    _check_sharpness(sharpness, where, "creaseSharpnesses")
    last = np.cumsum(lengths) - 1
    starts = np.setdiff1d(np.arange(indices.size), last, assume_unique=True)
    return np.stack([indices[starts], indices[starts + 1]], axis=1), per_edge


def _uv(prim, t, counts, face_vertices, n_points, where):
    """primvars:st -> (values (T, d), one index per corner) or None."""
    _, _, UsdGeom, _ = _pxr()
    pv = UsdGeom.PrimvarsAPI(prim).GetPrimvar("st")
    if not pv or not pv.HasValue():
        return None
    raw = _value(pv.GetAttr(), t, where, "primvars:st")
    try:
        values = np.asarray(raw, dtype=np.float64)
    except (TypeError, ValueError):
        values = None
    if values is not None and values.ndim == 1:
        values = values.reshape(-1, 1)
    if values is None or values.ndim != 2:  # text; a scalar st (len() of unsized object)
        raise ValueError(f"{where}: primvars:st: expected numeric values, got "
                         f"{_authored_type(pv.GetAttr())}")
    indexed = pv.IsIndexed()
    indices = (_get(pv.GetIndicesAttr(), t, np.int64, where, "primvars:st:indices") if indexed
               else np.arange(len(values)))
    name = "primvars:st:indices" if indexed else "primvars:st"
    if indexed:
        _check_indices(indices, len(values), where, name, "st values")
    interpolation = pv.GetInterpolation()
    n_corners = face_vertices.size
    expected = {"faceVarying": n_corners, "vertex": n_points, "varying": n_points,
                "uniform": counts.size, "constant": 1}
    if interpolation not in expected:
        raise ValueError(f"{where}: primvars:st: interpolation {interpolation!r} is not supported")
    if indices.size != expected[interpolation]:
        raise ValueError(f"{where}: {name} has {indices.size} entries; {interpolation} "
                         f"interpolation needs {expected[interpolation]}")
    if interpolation in ("vertex", "varying"):
        indices = indices[face_vertices]
    elif interpolation == "uniform":
        indices = np.repeat(indices, counts)
    elif interpolation == "constant":
        indices = np.zeros(n_corners, np.int64)
    return values, indices


def _mesh_of(prim, time, world_space, where):
    _, _, UsdGeom, _ = _pxr()
    t = _time(time)
    g = UsdGeom.Mesh(prim)
    points = _get(g.GetPointsAttr(), t, np.float64, where, "points", "vec3")
    counts = _get(g.GetFaceVertexCountsAttr(), t, np.int64, where, "faceVertexCounts")
    face_vertices = _get(g.GetFaceVertexIndicesAttr(), t, np.int64, where, "faceVertexIndices")
    _check_runs(counts, face_vertices, len(points), where,
                ("faceVertexCounts", "faceVertexIndices"), 3, "a face")

    mirrored = False
    if world_space:
        m = np.array(UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(t), dtype=np.float64)
        points = points @ m[:3, :3] + m[3, :3]  # USD's row-vector convention
        mirrored = np.linalg.det(m[:3, :3]) < 0
    left_handed = _token(g.GetOrientationAttr(), t, ORIENTATIONS, where, "orientation")
    uv = _uv(prim, t, counts, face_vertices, len(points), where)
    if left_handed != mirrored:  # a mirroring transform flips the handedness once more
        order = _reversal(counts)
        face_vertices = face_vertices[order]
        if uv is not None:
            uv = (uv[0], uv[1][order])

    pairs, edge_sharpness = _crease_edges(
        _get(g.GetCreaseIndicesAttr(), t, np.int64, where, "creaseIndices"),
        _get(g.GetCreaseLengthsAttr(), t, np.int64, where, "creaseLengths"),
        _get(g.GetCreaseSharpnessesAttr(), t, np.float64, where, "creaseSharpnesses", "real"),
        len(points), where)
    corners = _get(g.GetCornerIndicesAttr(), t, np.int64, where, "cornerIndices")
    corner_sharpness = _get(g.GetCornerSharpnessesAttr(), t, np.float64, where,
                            "cornerSharpnesses", "real")
    _check_indices(corners, len(points), where, "cornerIndices", "points")
    if corner_sharpness.size != corners.size:
        raise ValueError(f"{where}: cornerSharpnesses has {corner_sharpness.size} values for "
                         f"{corners.size} cornerIndices")
    _check_sharpness(corner_sharpness, where, "cornerSharpnesses")
    holes = _get(g.GetHoleIndicesAttr(), t, np.int64, where, "holeIndices")
    _check_indices(holes, counts.size, where, "holeIndices", "faces")

    try:
        mesh = _lisse.mesh.Mesh(points, face_sizes=counts, face_vertices=face_vertices)
    except (ValueError, _lisse.TopologyError) as exc:
        raise type(exc)(f"{where}: {exc}") from None
    _set_creases(mesh, pairs, edge_sharpness, where)
    if corners.size:
        mesh.set_vertex_sharpness(corners, corner_sharpness)
    if holes.size:
        flags = np.zeros(mesh.n_faces, bool)
        flags[holes] = True
        mesh.holes = flags
    mesh.scheme = _token(g.GetSubdivisionSchemeAttr(), t, SCHEMES, where, "subdivisionScheme")
    mesh.boundary = _token(g.GetInterpolateBoundaryAttr(), t, BOUNDARIES, where, "interpolateBoundary")
    mesh.fvar_interpolation = _token(g.GetFaceVaryingLinearInterpolationAttr(), t, FVAR_LINEAR,
                                     where, "faceVaryingLinearInterpolation")
    mesh.triangle_rule = _token(g.GetTriangleSubdivisionRuleAttr(), t, TRIANGLE_RULES, where,
                                "triangleSubdivisionRule")
    method = prim.GetAttribute(CREASE_METHOD_ATTRIBUTE)
    if method and method.HasValue():
        try:
            mesh.crease_method = str(_value(method, t, where, CREASE_METHOD_ATTRIBUTE))
        except ValueError as exc:
            raise ValueError(f"{where}: {CREASE_METHOD_ATTRIBUTE}: {exc}") from None
    if uv is not None:
        try:
            mesh.set_uv(uv[0], uv[1])
        except ValueError as exc:
            raise ValueError(f"{where}: primvars:st: {exc}") from None
    return mesh


def _set_creases(mesh, pairs, sharpness, where):
    if not len(pairs):
        return
    # Every crease edge must be an edge of the mesh: checked here at once, to name it.
    nv = np.int64(mesh.n_vertices)
    edges = np.asarray(mesh.edges, dtype=np.int64)
    keys = np.sort(edges, axis=1) @ np.array([nv, 1])
    wanted = np.sort(pairs, axis=1) @ np.array([nv, 1])
    missing = ~np.isin(wanted, keys)
    if missing.any():
        i = _first_bad(missing)
        raise ValueError(f"{where}: creaseIndices: vertices {int(pairs[i, 0])} and "
                         f"{int(pairs[i, 1])} (crease edge {i}) are not joined by an edge")
    mesh.set_edge_sharpness(pairs, sharpness)


def meshes(path, time=None, world_space: bool = False):
    """Yields (prim path, Mesh) for every UsdGeomMesh on the stage at `path`, in traversal order.
    time: a time code (None: the default time); world_space: apply each prim's world transform."""
    stage = _open(path)
    for prim in _mesh_prims(stage):
        where = f"{os.fsdecode(path)}:{prim.GetPath()}"
        yield str(prim.GetPath()), _mesh_of(prim, time, world_space, where)


def read(path, prim: str | None = None, time=None, world_space: bool = False):
    """The Mesh of one UsdGeomMesh. prim: its path; None when the stage holds exactly one (with
    several, the ValueError lists their paths). time: a time code (None: the default time).
    world_space: apply the prim's local-to-world transform (a mirroring one reverses the faces).
    Bad data raises ValueError naming the file, the prim, the attribute and the element."""
    stage = _open(path)
    name = os.fsdecode(path)
    if prim is None:
        found = _mesh_prims(stage)
        if not found:
            raise ValueError(f"{name}: the stage holds no UsdGeomMesh")
        if len(found) > 1:
            raise ValueError(f"{name}: the stage holds {len(found)} meshes; pick one with "
                             f"lisse.usd.read(path, prim=...): "
                             + ", ".join(str(p.GetPath()) for p in found))
        target = found[0]
    else:
        Sdf, _, UsdGeom, _ = _pxr()
        if not isinstance(prim, str) or not Sdf.Path.IsValidPathString(prim):
            raise ValueError(f"prim: {prim!r} is not a USD prim path such as '/World/Body'")
        target = stage.GetPrimAtPath(prim)
        if not target or not target.IsA(UsdGeom.Mesh):
            raise ValueError(f"{name}: no UsdGeomMesh at {prim}; meshes: "
                             + (", ".join(str(p.GetPath()) for p in _mesh_prims(stage)) or "none"))
    return _mesh_of(target, time, world_space, f"{name}:{target.GetPath()}")


# ---- writing ------------------------------------------------------------------------------------

def _effective(mesh, name):
    value = getattr(mesh, name)
    return LISSE_DEFAULTS[name] if value is None else value


def _token_of(table, word):
    return next(k for k, v in table.items() if v == word)


def define(stage, prim_path: str, mesh, normals=None):
    """Defines (or overwrites) the UsdGeomMesh at prim_path on an open stage from `mesh`."""
    Sdf, _, UsdGeom, Vt = _pxr()
    if not isinstance(mesh, _lisse.mesh.Mesh):
        raise ValueError(f"mesh: expected a lisse.Mesh, got {type(mesh).__name__}")
    if not isinstance(prim_path, str) or not Sdf.Path.IsValidPathString(prim_path) \
            or not Sdf.Path(prim_path).IsAbsolutePath():
        raise ValueError(f"prim_path: {prim_path!r} is not an absolute prim path such as '/World/Body'")
    g = UsdGeom.Mesh.Define(stage, prim_path)
    points = np.asarray(mesh.points, dtype=np.float32)
    g.CreatePointsAttr(Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(points)))
    g.CreateFaceVertexCountsAttr(Vt.IntArray.FromNumpy(np.array(mesh.face_sizes, np.int32)))
    g.CreateFaceVertexIndicesAttr(Vt.IntArray.FromNumpy(np.array(mesh.face_vertices, np.int32)))
    lo, hi = (points.min(axis=0), points.max(axis=0)) if len(points) else (np.zeros(3), np.zeros(3))
    g.CreateExtentAttr(Vt.Vec3fArray.FromNumpy(np.array([lo, hi], np.float32)))

    g.CreateSubdivisionSchemeAttr(_token_of(SCHEMES, _effective(mesh, "scheme")))
    g.CreateInterpolateBoundaryAttr(_token_of(BOUNDARIES, _effective(mesh, "boundary")))
    g.CreateFaceVaryingLinearInterpolationAttr(
        _token_of(FVAR_LINEAR, _effective(mesh, "fvar_interpolation")))
    g.CreateTriangleSubdivisionRuleAttr(_token_of(TRIANGLE_RULES, _effective(mesh, "triangle_rule")))

    # Creases: maximal chains of equal sharpness, so one sharpness per crease is exact.
    indices, lengths, sharpness = mesh.crease_chains()
    if lengths.size:
        g.CreateCreaseIndicesAttr(Vt.IntArray.FromNumpy(indices))
        g.CreateCreaseLengthsAttr(Vt.IntArray.FromNumpy(lengths))
        g.CreateCreaseSharpnessesAttr(Vt.FloatArray.FromNumpy(sharpness.astype(np.float32)))
    vs = np.asarray(mesh.vertex_sharpness)
    corners = np.flatnonzero(vs > 0)
    if corners.size:
        g.CreateCornerIndicesAttr(Vt.IntArray.FromNumpy(corners.astype(np.int32)))
        g.CreateCornerSharpnessesAttr(Vt.FloatArray.FromNumpy(vs[corners].astype(np.float32)))
    holes = np.flatnonzero(np.asarray(mesh.holes))
    if holes.size:
        g.CreateHoleIndicesAttr(Vt.IntArray.FromNumpy(holes.astype(np.int32)))
    if mesh.crease_method == "chaikin":
        warnings.warn(f"{prim_path}: USD has no crease method; Chaikin creasing is kept in the "
                      f"custom attribute {CREASE_METHOD_ATTRIBUTE}, which only lisse reads",
                      UserWarning, stacklevel=3)
        g.GetPrim().CreateAttribute(CREASE_METHOD_ATTRIBUTE, Sdf.ValueTypeNames.Token,
                                    custom=True).Set("chaikin")

    if mesh.uv is not None:
        uv = np.asarray(mesh.uv)
        types = {2: Sdf.ValueTypeNames.TexCoord2fArray, 3: Sdf.ValueTypeNames.TexCoord3fArray}
        if uv.shape[1] not in types:
            raise ValueError(f"mesh.uv: USD's st holds 2 or 3 values per entry, not {uv.shape[1]}")
        pv = UsdGeom.PrimvarsAPI(g.GetPrim()).CreatePrimvar("st", types[uv.shape[1]],
                                                           UsdGeom.Tokens.faceVarying)
        array = Vt.Vec2fArray if uv.shape[1] == 2 else Vt.Vec3fArray
        pv.Set(array.FromNumpy(np.ascontiguousarray(uv, np.float32)))
        pv.SetIndices(Vt.IntArray.FromNumpy(np.ascontiguousarray(
            np.asarray(mesh.uv_indices).reshape(-1), np.int32)))
    if normals is not None:
        n = np.asarray(normals, dtype=np.float32)
        counts = {mesh.n_vertices: UsdGeom.Tokens.vertex, mesh.face_vertices.size: UsdGeom.Tokens.faceVarying}
        if n.ndim != 2 or n.shape[1] != 3 or n.shape[0] not in counts or not np.isfinite(n).all():
            raise ValueError(f"normals: expected finite ({mesh.n_vertices}, 3) per vertex or "
                             f"({mesh.face_vertices.size}, 3) per corner, got {n.shape}")
        g.CreateNormalsAttr(Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(n)))
        g.SetNormalsInterpolation(counts[n.shape[0]])
    return g


def write(stage_or_path, prim_path: str, mesh, normals=None):
    """Adds `mesh` as a UsdGeomMesh at prim_path. stage_or_path: an open Usd.Stage (left to the
    caller to save) or a file path (.usda text, .usdc / .usd binary): an existing file gets the
    prim added, a new one is created; the file is written through a temporary file renamed at the
    end. normals: optional (V, 3) per-vertex or per-corner normals."""
    _, Usd, UsdGeom, _ = _pxr()
    if isinstance(stage_or_path, Usd.Stage):
        define(stage_or_path, prim_path, mesh, normals)
        return
    if not is_usd_path(stage_or_path):
        raise ValueError(f"stage_or_path: expected a Usd.Stage or a .usd/.usda/.usdc path, "
                         f"got {stage_or_path!r}")
    name = os.fsdecode(stage_or_path)
    stage = _open(name) if os.path.exists(name) else _new_stage()
    define(stage, prim_path, mesh, normals)
    _save(stage, name)


def _new_stage():
    _, Usd, UsdGeom, _ = _pxr()
    stage = Usd.Stage.CreateInMemory()
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.y)
    return stage


def _save(stage, name):
    from ._validate import temporary_beside
    fd, tmp = temporary_beside(name, os.path.splitext(name)[1])  # same extension: same format
    os.close(fd)
    try:
        if not stage.GetRootLayer().Export(tmp):
            raise OSError(f"{name}: USD could not write the file")
        os.replace(tmp, name)
    except Exception as exc:
        if os.path.exists(tmp):
            os.remove(tmp)
        if isinstance(exc, OSError) and name in str(exc):
            raise
        raise OSError(f"{name}: cannot write ({str(exc).strip()})") from None


def write_file(path, mesh, prim_path: str = "/mesh", normals=None):
    """lisse.write for USD paths: a new stage holding `mesh` at prim_path (its default prim)."""
    stage = _new_stage()
    define(stage, prim_path, mesh, normals)
    stage.SetDefaultPrim(stage.GetPrimAtPath(prim_path))
    _save(stage, os.fsdecode(path))

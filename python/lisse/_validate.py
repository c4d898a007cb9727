"""Argument normalisation for the bindings: every array that crosses into C++ passes here once,
so shapes, dtypes and values are checked with messages that name the argument."""
from __future__ import annotations

import numbers

import numpy as np

_INT32_MAX = np.iinfo(np.int32).max


def _float_array(value, name):
    try:
        a = np.asarray(value)
    except Exception as exc:  # ragged nested lists, objects numpy cannot hold
        raise ValueError(f"{name}: cannot be read as a numeric array ({exc})") from None
    if a.dtype == object or not (np.issubdtype(a.dtype, np.number) or a.dtype == bool):
        raise ValueError(f"{name}: expected a numeric array, got dtype {a.dtype}")
    if np.issubdtype(a.dtype, np.complexfloating):
        raise ValueError(f"{name}: complex values are not accepted")
    return np.ascontiguousarray(a, dtype=np.float64)


def _int_array(value, name):
    try:
        a = np.asarray(value)
    except Exception as exc:
        raise ValueError(f"{name}: cannot be read as an integer array ({exc})") from None
    if a.size == 0:
        return np.zeros(a.shape, dtype=np.int32)
    if np.issubdtype(a.dtype, np.floating):
        if not np.all(np.isfinite(a)) or np.any(a != np.round(a)):
            raise ValueError(f"{name}: expected integer indices, got non-integral values")
    elif not np.issubdtype(a.dtype, np.integer):
        raise ValueError(f"{name}: expected integer indices, got dtype {a.dtype}")
    if a.min() < 0:
        bad = int(np.argmax(a.reshape(-1) < 0))
        raise ValueError(f"{name}: negative index {a.reshape(-1)[bad]} at position {bad}")
    if a.max() > _INT32_MAX:
        raise ValueError(f"{name}: index {a.max()} exceeds the int32 range")
    return np.ascontiguousarray(a, dtype=np.int32)


def points_array(points, expected=None):
    p = _float_array(points, "points")
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points: expected shape (V, 3), got {p.shape}")
    if expected is not None and p.shape[0] != expected:
        raise ValueError(f"points: expected {expected} vertices, got {p.shape[0]}")
    bad = ~np.isfinite(p)
    if bad.any():
        v = int(np.argmax(bad.any(axis=1)))
        raise ValueError(f"points: vertex {v} has a non-finite coordinate {p[v].tolist()}")
    return p


def mesh_arrays(points, faces, face_sizes, face_vertices):
    """-> (points (V,3) float64, face_sizes (F,) int32, face_vertices (sum,) int32)."""
    p = points_array(points)
    if faces is not None and (face_sizes is not None or face_vertices is not None):
        raise ValueError("give either faces or face_sizes + face_vertices, not both")
    if faces is None:
        if face_sizes is None or face_vertices is None:
            raise ValueError("faces: missing (give faces, or face_sizes and face_vertices)")
        sizes = _int_array(face_sizes, "face_sizes").reshape(-1)
        verts = _int_array(face_vertices, "face_vertices").reshape(-1)
        if np.asarray(face_sizes).ndim != 1 or np.asarray(face_vertices).ndim != 1:
            raise ValueError("face_sizes and face_vertices: expected 1-D arrays")
        if int(sizes.sum()) != verts.size:
            raise ValueError(f"face_vertices: expected sum(face_sizes) = {int(sizes.sum())} "
                             f"indices, got {verts.size}")
        return p, sizes, verts
    if isinstance(faces, np.ndarray) and faces.dtype != object:
        if faces.ndim != 2:
            raise ValueError(f"faces: expected shape (F, k) or a sequence of index sequences, "
                             f"got an array of shape {faces.shape}")
        f = _int_array(faces, "faces")
        return p, np.full(f.shape[0], f.shape[1], dtype=np.int32), f.reshape(-1)
    try:
        rows = [np.asarray(row) for row in faces]
    except TypeError:
        raise ValueError("faces: expected an (F, k) array or a sequence of index sequences") from None
    sizes = np.empty(len(rows), dtype=np.int32)
    for i, row in enumerate(rows):
        if row.ndim != 1:
            raise ValueError(f"faces[{i}]: expected a sequence of vertex indices, got shape {row.shape}")
        sizes[i] = row.size
    verts = _int_array(np.concatenate(rows) if rows else np.zeros(0, np.int32), "faces")
    return p, sizes, verts.reshape(-1)


def float_vector(value, count, name):
    a = _float_array(value, name)
    if a.ndim == 0:
        a = np.full(count, float(a))
    if a.shape != (count,):
        raise ValueError(f"{name}: expected shape ({count},), got {a.shape}")
    return a.tolist()


def bool_vector(value, count, name):
    a = np.asarray(value)
    if a.shape != (count,):
        raise ValueError(f"{name}: expected shape ({count},), got {a.shape}")
    return a.astype(bool).astype(np.uint8).tolist()


def _values_for(values, count, name):
    if isinstance(values, numbers.Real):
        return np.full(count, float(values))
    v = _float_array(values, name)  # None, strings and objects: ValueError naming `name`
    v = v.reshape(-1) if v.ndim else np.full(count, float(v))
    if v.shape != (count,):
        raise ValueError(f"{name}: expected {count} values, got {v.shape[0]}")
    return v


def edge_values(edges, values):
    e = _int_array(edges, "edges")
    if e.ndim == 1 and e.size == 2:
        e = e.reshape(1, 2)
    if e.ndim != 2 or e.shape[1] != 2:
        raise ValueError(f"edges: expected shape (K, 2) vertex pairs, got {e.shape}")
    return np.ascontiguousarray(e), np.ascontiguousarray(_values_for(values, e.shape[0], "values"))


def index_values(indices, values, name):
    i = _int_array(indices, name).reshape(-1)
    return i, np.ascontiguousarray(_values_for(values, i.size, "values"))


def uv_arrays(values, indices):
    v = _float_array(values, "uv")
    if v.ndim != 2:
        raise ValueError(f"uv: expected shape (T, d), got {v.shape}")
    if indices is None:
        raise ValueError("uv indices: missing (one index per face corner)")
    return v, _int_array(indices, "uv indices").reshape(-1)


def option_word(value, name, accepted):
    if value is None:
        return None
    if not isinstance(value, str) or value not in accepted:
        raise ValueError(f"{name}: unknown value {shown(value)}; accepted: "
                         + ", ".join(repr(a) for a in accepted))
    return value


def mesh_argument(mesh, name="mesh"):
    """The argument itself when it is a lisse.Mesh; TypeError naming it otherwise (before any
    attribute access or binding call could fail in other words)."""
    from . import _lisse
    if not isinstance(mesh, _lisse.mesh.Mesh):
        raise TypeError(f"{name}: expected a lisse.Mesh, got {type(mesh).__name__}")
    return mesh


def path_argument(path, name="path"):
    """str, bytes or os.PathLike; TypeError naming the argument otherwise."""
    import os
    if not isinstance(path, (str, bytes, os.PathLike)):
        raise TypeError(f"{name}: expected str, bytes or os.PathLike, got {type(path).__name__}")
    return path


def shown(value, limit=80):
    """repr for messages, bounded in length and nesting (a deeply nested input cannot make the
    message itself fail with RecursionError)."""
    import reprlib
    r = reprlib.Repr()
    r.maxlevel, r.maxstring, r.maxother = 4, limit, limit
    try:
        return r.repr(value)
    except Exception:  # a hostile __repr__
        return f"<{type(value).__name__}>"


def count_argument(value, name, lo=0, hi=None, what="an integer"):
    """An integer count/index/degree argument as a Python int, checked at full width (2**32 + 3
    is not 3, 1.5 is not 1, True is not 1); ValueError in lisse's words otherwise."""
    ok = isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))
    if not ok or value < lo or (hi is not None and value > hi):
        span = f"{lo}..{hi}" if hi is not None else f">= {lo}"
        raise ValueError(f"{name}: expected {what} {span}, got {shown(value)}")
    return int(value)


def check_elements(n, name, bytes_per_element=64):
    """Refuses, before any allocation, a request for n elements the memory limit cannot hold
    (lisse.MemoryLimitError naming `name`)."""
    from .memory import check_memory
    check_memory(int(n) * bytes_per_element, name, f"; use a smaller {name.split(':')[0]}")

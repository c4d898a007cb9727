"""Argument normalisation for the bindings: every array that crosses into C++ passes here once,
so shapes, dtypes and values are checked with messages that name the argument."""
from __future__ import annotations

import numbers

import numpy as np

_INT32_MAX = np.iinfo(np.int32).max


class ArrayTypeError(TypeError, ValueError):
    """An argument that should hold numbers holds text, bytes, Python objects, complex numbers,
    booleans, records or dates. A TypeError, and a ValueError as these checks raised before."""


# numpy dtype kinds that are not real numbers, as a message names them
_NOT_NUMBERS = {"U": "text", "S": "bytes", "O": "Python objects", "c": "complex numbers",
                "b": "booleans", "V": "records (a structured dtype)", "M": "dates",
                "m": "time spans"}


def as_array(value, name):
    """np.asarray(value) with lisse's words for what numpy cannot hold as one array: a ragged
    nesting, more than 64 levels, a text or bytes scalar (never a character array)."""
    if isinstance(value, (str, bytes, bytearray)):
        what = "text" if isinstance(value, str) else "bytes"
        raise ArrayTypeError(f"{name}: expected a numeric array, got {what} "
                             f"{shown(str(value) if what == 'text' else bytes(value), 40)}")
    try:
        return np.asarray(value)
    except RecursionError:
        raise ValueError(f"{name}: expected an array of numbers, got a nesting too deep to "
                         f"read") from None
    except (ValueError, TypeError) as exc:
        text = str(exc)
        why = ("rows of different lengths (a ragged nesting)" if "inhomogeneous" in text
               else "a nesting deeper than 64 levels" if "dimension" in text
               else f"a {type(value).__name__} that is not an array")
        raise ValueError(f"{name}: expected an array of numbers, got {why}") from None


def _refuse_kind(a, name, expected="a numeric array"):
    what = _NOT_NUMBERS.get(a.dtype.kind, f"dtype {a.dtype}")
    flat = a.reshape(-1)
    if a.dtype.kind == "O":  # the first element that is not a number (error path only)
        odd = (x for x in flat if not isinstance(x, numbers.Real) or isinstance(x, bool))
        first = f" such as {shown(next(odd, flat[0] if a.size else None), 40)}"
    else:
        first = f" such as {shown(flat[:1].tolist()[0], 40)}" if a.size and a.dtype.kind in "USc" else ""
    raise ArrayTypeError(f"{name}: expected {expected}, got {what}{first} (dtype {a.dtype})")


def real_array(value, name, dtype=np.float64, convert=True):
    """value as a C-contiguous array of real numbers (float64 unless told), any shape (the
    caller checks it); ArrayTypeError naming `name` for text, bytes, objects, complex numbers,
    booleans, records and dates, ValueError for ragged nestings, in lisse's words, never
    numpy's (a string array of digits is refused, not parsed). convert=False: the kind is
    checked but the array returned as it is (a huge zero-stride view is not copied before the
    caller has checked what its copy would cost)."""
    a = as_array(value, name)
    if a.dtype.kind not in "iuf":
        _refuse_kind(a, name)
    if not convert:
        return a
    return converted(a, name, dtype)


def converted(a, name, dtype=np.float64):
    """a (a real array whose shape the caller has checked) as a C-contiguous `dtype` array (a
    0-d array stays 0-d). A copy, when one is made, is refused by the memory limit before it is
    made (MemoryLimitError naming `name`): a huge zero-stride view (np.broadcast_to) holds a few
    bytes, its copy as many as its shape says, and the checks that read every value (finiteness,
    sorted knots) then run on that copy."""
    dtype = np.dtype(dtype)
    if a.dtype != dtype or not a.flags.c_contiguous:
        # the copy and one bool per value (np.isfinite's answer) beside it
        check_elements(a.size, f"{name}: a copy of {a.size} numbers", dtype.itemsize + 1,
                       "; pass fewer values (or raise the limit: lisse.set_memory_limit)")
    return a.astype(dtype, order="C", copy=False)


def real_vector(value, name, sizes=None):
    """A 1-D float64 array (a point, a center, a knot vector); `sizes`: the lengths accepted
    (checked on the shape, before any copy)."""
    a = real_array(value, name, convert=False)  # the shape before any copy
    if a.ndim != 1 or (sizes is not None and a.shape[0] not in sizes):
        want = "a 1-D array" if sizes is None else " or ".join(map(str, sizes)) + " numbers"
        raise ValueError(f"{name}: expected {want}, got shape {a.shape}")
    return converted(a, name)


def real_number(value, name):
    """One real number as a Python float (a 0-d or one-element real array too); ArrayTypeError
    naming `name` for text, None, booleans, complex numbers and other objects."""
    if isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_)):
        return float(value)
    if isinstance(value, np.ndarray) and value.size == 1 and value.dtype.kind in "iuf":
        return float(value.reshape(-1)[0])
    raise ArrayTypeError(f"{name}: expected a real number, got {type(value).__name__} "
                         f"{shown(value, 40)}")


def _int_array(value, name):
    a = as_array(value, name)
    if a.size == 0 and a.dtype.kind in "iufO":  # [] is float64, [[]] too: no indices at all
        return np.zeros(a.shape, dtype=np.int32)
    if a.dtype.kind in "iuf" and (a.dtype != np.int32 or not a.flags.c_contiguous):
        # the int32 copy, and the float checks' bool and rounded arrays, before any is made
        check_elements(a.size, f"{name}: a copy of {a.size} indices",
                       4 + (9 if a.dtype.kind == "f" else 0),
                       "; pass fewer indices (or raise the limit: lisse.set_memory_limit)")
    if a.dtype.kind == "f":
        if not np.all(np.isfinite(a)) or np.any(a != np.round(a)):
            raise ValueError(f"{name}: expected integer indices, got non-integral values")
    elif a.dtype.kind not in "iu":
        _refuse_kind(a, name, "integer indices")
    if a.min() < 0:
        bad = int(np.argmax(a.reshape(-1) < 0))
        raise ValueError(f"{name}: negative index {a.reshape(-1)[bad]} at position {bad}")
    if a.max() > _INT32_MAX:
        raise ValueError(f"{name}: index {a.max()} exceeds the int32 range")
    return np.ascontiguousarray(a, dtype=np.int32)


def points_array(points, expected=None):
    p = real_array(points, "points", convert=False)  # the shape before any copy
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points: expected shape (V, 3), got {p.shape}")
    if expected is not None and p.shape[0] != expected:
        raise ValueError(f"points: expected {expected} vertices, got {p.shape[0]}")
    p = converted(p, "points")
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
    joined = _ragged_rows(faces)
    if joined is not None and joined[0].max() <= _INT32_MAX:
        return p, joined[0].astype(np.int32), _int_array(joined[1], "faces").reshape(-1)
    try:
        rows = [as_array(row, "faces") for row in faces]
    except TypeError:
        raise ValueError("faces: expected an (F, k) array or a sequence of index sequences") from None
    sizes = np.empty(len(rows), dtype=np.int32)
    for i, row in enumerate(rows):
        if row.ndim != 1:
            raise ValueError(f"faces[{i}]: expected a sequence of vertex indices, got shape {row.shape}")
        sizes[i] = row.size
    verts = _int_array(np.concatenate(rows) if rows else np.zeros(0, np.int32), "faces")
    return p, sizes, verts.reshape(-1)


def _ragged_rows(rows, ndim=1):
    """(sizes (F,) int64, the rows end to end) of a list or tuple (or array) of rows of `ndim`
    dimensions and one dtype, with no Python loop per row (numpy converts and joins them, len is
    mapped in C); None when the rows are anything else (an iterator, rows of several dtypes or
    shapes, scalars, text), which the caller then goes through row by row to name the first bad
    one. The rows joined here are the concatenation the row-by-row path makes: one answer."""
    sequence = isinstance(rows, (list, tuple)) or isinstance(rows, np.ndarray) and rows.ndim > 0
    if not sequence or not len(rows):
        return None
    try:
        sizes = np.fromiter(map(len, rows), np.int64, len(rows))
        # casting="no": rows of different dtypes (a bool row beside int ones) take the row path
        flat = np.concatenate(rows, casting="no")
    except Exception:  # noqa: BLE001 - any failure is diagnosed row by row
        return None
    if flat.ndim != ndim or len(flat) != sizes.sum():
        return None
    return sizes, flat


def float_vector(value, count, name):
    a = real_array(value, name, convert=False)  # the shape before any copy
    if a.ndim == 0:
        a = np.full(count, float(a))
    if a.shape != (count,):
        raise ValueError(f"{name}: expected shape ({count},), got {a.shape}")
    return converted(a, name).tolist()


def bool_vector(value, count, name):
    """Booleans, or numbers 0 / 1 (never text: "no" is not True)."""
    a = as_array(value, name)
    if a.shape != (count,):
        raise ValueError(f"{name}: expected shape ({count},), got {a.shape}")
    if a.dtype.kind != "b":
        if a.dtype.kind not in "iuf":
            _refuse_kind(a, name, "booleans")
        if a.size and not np.isin(a, (0, 1)).all():
            bad = int(np.argmax(~np.isin(a, (0, 1))))
            raise ValueError(f"{name}: expected booleans (or 0 / 1), got {a[bad]!r} at position "
                             f"{bad}")
    return a.astype(bool).astype(np.uint8).tolist()


def _values_for(values, count, name):
    if isinstance(values, numbers.Real):
        return np.full(count, float(values))
    # None, strings and objects: ValueError naming `name`; the size before any copy
    v = real_array(values, name, convert=False)
    if v.ndim and v.size != count:  # (before a copy: a huge broadcast view was copied first)
        raise ValueError(f"{name}: expected {count} values, got {v.size}")
    v = v.reshape(-1) if v.ndim else np.full(count, float(v))
    return converted(v, name)


def edge_values(edges, values):
    e = as_array(edges, "edges")  # the shape before _int_array's copy
    if e.ndim == 1 and e.size == 2:
        e = e.reshape(1, 2)
    if e.ndim != 2 or e.shape[1] != 2:
        raise ValueError(f"edges: expected shape (K, 2) vertex pairs, got {e.shape}")
    e = _int_array(e, "edges")
    return np.ascontiguousarray(e), np.ascontiguousarray(_values_for(values, e.shape[0], "values"))


def index_values(indices, values, name):
    i = _int_array(indices, name).reshape(-1)
    return i, np.ascontiguousarray(_values_for(values, i.size, "values"))


def uv_arrays(values, indices):
    v = real_array(values, "uv", convert=False)  # the shape before any copy
    if v.ndim != 2:
        raise ValueError(f"uv: expected shape (T, d), got {v.shape}")
    if indices is None:
        raise ValueError("uv indices: missing (one index per face corner)")
    return converted(v, "uv"), _int_array(indices, "uv indices").reshape(-1)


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


def regular_file(path):
    """Refuses, before any reader sees it, a path to a device, socket or FIFO: /dev/zero and
    /dev/urandom never end (a reader would fill memory or never return), a FIFO may block
    forever. A path that cannot be examined is left to the reader, whose message names it."""
    import os
    kind = special_kind(path)
    if kind is None:
        return path
    raise OSError(f"cannot read '{os.fsdecode(path)}': {kind}, not a regular file")


def special_kind(path):
    """'a FIFO', 'a character device', ... for a path that exists and is neither a regular file
    nor a folder; None otherwise (also when it cannot be examined)."""
    import os
    import stat
    try:
        mode = os.stat(path).st_mode
    except (OSError, ValueError):
        return None
    if stat.S_ISREG(mode) or stat.S_ISDIR(mode):
        return None
    return ("a character device" if stat.S_ISCHR(mode) else "a block device" if stat.S_ISBLK(mode)
            else "a FIFO" if stat.S_ISFIFO(mode) else "a socket" if stat.S_ISSOCK(mode)
            else "not a regular file")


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
    if not ok or (lo is not None and value < lo) or (hi is not None and value > hi):
        span = (f" {lo}..{hi}" if hi is not None else f" >= {lo}") if lo is not None else ""
        raise ValueError(f"{name}: expected {what}{span}, got {shown(value)}")
    return int(value)


def flag_argument(value, name):
    """A yes/no argument as a Python bool: True, False (numpy's too) or the integers 0 / 1;
    ValueError naming it otherwise (bool() made NaN, 1.5, 2**40 and "no" silently True)."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, numbers.Integral) and value in (0, 1):
        return bool(value)
    raise ValueError(f"{name}: expected True or False, got {shown(value)}")


def check_elements(n, name, bytes_per_element=64, hint=None):
    """Refuses, before any allocation, a request for n elements the memory limit cannot hold
    (lisse.MemoryLimitError naming `name`)."""
    from . import _lisse  # lisse.memory.check_memory's call (memory imports this module)
    _lisse.core.check_memory(min(int(n) * bytes_per_element, 2**63 - 1), what=name,
                             hint=f"; use a smaller {name.split(':')[0]}" if hint is None else hint,
                             limit=0)


def temporary_beside(path, suffix: str = ".tmp"):
    """-> (fd, name) of a new file in path's folder, `.lisse-XXXXXXXX<suffix>`, made as open()
    would make it (0666 less the umask; mkstemp's is 0600). A unique name: two threads writing
    one path do not share it, and it is short (`<name>.<pid>.tmp` went past NAME_MAX for a
    long valid name). OSError naming path (not the temporary file) when it cannot be made."""
    import os
    import tempfile
    folder = os.path.dirname(os.path.abspath(os.fsdecode(path)))
    kind = special_kind(path)
    if kind is not None:  # the rename would replace the device or FIFO itself
        raise OSError(f"cannot write '{os.fsdecode(path)}': {kind}, not a regular file")
    try:
        if os.path.isdir(path):
            raise IsADirectoryError(21, "Is a directory", path)
        fd, tmp = tempfile.mkstemp(prefix=".lisse-", suffix=suffix, dir=folder)
    except OSError as exc:
        raise OSError(f"cannot open '{os.fsdecode(path)}' for writing: "
                      f"{exc.strerror or exc}") from None
    umask = os.umask(0)
    os.umask(umask)
    os.fchmod(fd, 0o666 & ~umask)
    return fd, tmp

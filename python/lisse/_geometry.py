"""Small vector helpers shared by the modules (private)."""
from __future__ import annotations

import numpy as np


def unit_normals(du, dv):
    """du x dv made unit along the last axis (0 where it is 0). Each row of du and dv is first
    divided by the power of two that brings its largest entry near 1: exact, so the direction
    keeps every bit, while the cross product of tangents near 1e160 overflowed to inf (NaN
    normals) and of tangents near 1e-160 vanished (zero normals)."""
    a, b = (np.ldexp(x, -np.frexp(np.abs(x).max(axis=-1, keepdims=True))[1])
            for x in (np.asarray(du, dtype=float), np.asarray(dv, dtype=float)))
    n = np.cross(a, b)
    length = np.linalg.norm(n, axis=-1, keepdims=True)
    return np.divide(n, length, out=np.zeros_like(n), where=length > 0)

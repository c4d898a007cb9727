"""Argument checks in front of the Mesh methods whose binding takes C++ scalars (so that None,
2**32 + 3, NaN or a string get lisse's words, not nanobind's "incompatible function
arguments"). Installed on lisse.Mesh by lisse/__init__.py."""
from __future__ import annotations

import math
import numbers

from . import _lisse
from ._validate import count_argument, shown

_find_edge = _lisse.mesh.Mesh.find_edge
_crease_by_angle = _lisse.mesh.Mesh.crease_by_angle


def _number(value, name):
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        raise ValueError(f"{name}: expected a finite number, got {shown(value)}")
    return float(value)


def find_edge(self, a, b):
    """The edge joining vertices a and b, or -1."""
    return _find_edge(self, count_argument(a, "a", -2**31, 2**31 - 1),
                      count_argument(b, "b", -2**31, 2**31 - 1))


def crease_by_angle(self, degrees, sharpness=10.0, *, keep_existing=True, corners=True):
    if not isinstance(keep_existing, bool):
        raise TypeError(f"keep_existing: expected True or False, got {shown(keep_existing)}")
    if not isinstance(corners, bool):
        corners = _number(corners, "corners")
    return _crease_by_angle(self, _number(degrees, "degrees"), _number(sharpness, "sharpness"),
                            keep_existing=keep_existing, corners=corners)


crease_by_angle.__doc__ = _crease_by_angle.__doc__


def install():
    _lisse.mesh.Mesh.find_edge = find_edge
    _lisse.mesh.Mesh.crease_by_angle = crease_by_angle

"""Hostile-argument sweep of the public Python API (issue 13): every public entry point, each of its
arguments in turn replaced by each hostile value (huge, negative, wrapping and fractional
counts, NaN/inf, bools, None, wrong types, non-UTF-8 text, wrong/empty/non-contiguous arrays;
since pass 5 also float16, big-endian, negative-stride, read-only, subclassed and huge zero-stride
(np.broadcast_to) arrays, denormals and numpy scalars: --values zero-stride,np. picks those;
since pass 6 surfaces and functions that answer NaN or a scalar, a B-spline where a Bézier
segment goes, and a Mesh of non-finite points returned is a finding).

A case passes when it returns or raises one of lisse's exceptions (TypeError, ValueError,
IndexError, OverflowError, OSError, lisse.MemoryLimitError, lisse.TopologyError) in lisse's
words. It fails on a crash (signal), a hang over 5 s, a peak RSS over 1 GB, nanobind's raw
"incompatible function arguments", numpy's own wording for arrays of text, objects or records
("could not convert string to float", "inhomogeneous shape", UFuncTypeError), or any other
exception type (AttributeError, ZeroDivisionError, RuntimeError, ...).
Each case runs in a worker process that is restarted after a crash or hang. The worker sets
lisse's memory limit to the 1 GB RSS bound (a legitimate request above it must be refused in
lisse's words, MemoryLimitError) and caps its address space at what it holds + 2 GB: an
allocation no check guarded (numpy's "Unable to allocate", std::bad_alloc) fails there as a plain
MemoryError, reported as unguarded-allocation, instead of taking 8 GB of the machine.

    .venv/bin/python fuzz/api_sweep.py [--filter SUBSTRING] [--values A,B] [--accepted]

--accepted also lists the hostile values a call accepted silently (to review by hand)."""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time

TIMEOUT = 5.0
RSS_LIMIT_MB = 1024


def hostile_values():
    import numpy as np
    nan, inf = math.nan, math.inf
    a = np.arange(12, dtype=float).reshape(4, 3)
    return {
        "None": None, "-1": -1, "0": 0, "2**32+3": 2**32 + 3, "2**31": 2**31, "2**63": 2**63,
        "-2**63": -2**63, "2**64+1": 2**64 + 1, "1.5": 1.5, "nan": nan, "inf": inf, "-inf": -inf,
        "1e308": 1e308, "1e-300": 1e-300, "True": True, "10**7": 10**7, "str": "x",
        "bytes-ff": b"\xff", "surrogate": "\udcff", "empty-list": [], "nested-empty": [[]],
        "ragged": [[1, 2], [3]], "object": object(), "empty-3": np.zeros((0, 3)),
        "nan-array": np.full((4, 3), nan), "3d-array": np.ones((2, 2, 2)),
        "str-array": np.array(["a", "b"]), "complex-array": np.ones((4, 3), complex),
        "noncontig": a[::2], "int8-array": np.ones((4, 3), np.int8),
        "huge-array-value": np.full((4, 3), 1e308), "deep-list": _deep(5000),
        # arrays of the wrong kind where numbers are expected (lisse's words, naming the argument)
        "digit-str-array": np.array([["1", "2", "3"]] * 4), "bytes-array": np.array([[b"1"] * 3] * 4),
        "object-array": np.array([[1, None, 3]] * 4, dtype=object),
        "bool-array": np.ones((4, 3), bool), "0d-array": np.array(1.0),
        "structured-array": np.zeros(4, dtype=[("x", float), ("y", float), ("z", float)]),
        "datetime-array": np.zeros((4, 3), "datetime64[s]"), "ragged-3": [[1.0, 2, 3], [4.0, 5]],
        # pass 5: dtypes, layouts and scalar types the earlier values did not reach
        "float16-array": np.ones((4, 3), np.float16), "big-endian-array": a.astype(">f8"),
        "negative-strides": a[::-1, ::-1], "read-only": _read_only(a),
        "zero-stride-huge": np.broadcast_to(np.ones(3), (10**8, 3)),
        "zero-stride-huge-1d": np.broadcast_to(np.ones(1), (10**9,)),
        "ndarray-subclass": a.view(_sub_class()), "matrix": np.asmatrix(a),
        "denormal-array": np.full((4, 3), 5e-324), "np.float32-nan": np.float32("nan"),
        "np.int64-2**40": np.int64(2**40), "np.uint64-max": np.uint64(2**64 - 1),
        "np.bool_": np.bool_(True), "np.float64-1.5": np.float64(1.5), "5e-324": 5e-324,
        "uint64-array-huge": np.full((4, 3), 2**64 - 1, np.uint64),
        "int64-array-2**32+3": np.full((4, 3), 2**32 + 3, np.int64),
        # pass 6: callbacks and curves that answer badly where a function or a surface is taken
        "nan-surface": _NanSurface(), "scalar-surface": _ScalarSurface(),
        "nan-function": lambda *a: np.full((len(np.atleast_1d(a[0])), 2), nan),
        "bspline-curve": _bspline(),
    }


class _NanSurface:
    """A surface (domain, evaluate) whose values are NaN past u = 0.5."""
    domain_u = domain_v = (0.0, 1.0)

    def evaluate(self, u, v):
        import numpy as np
        return np.c_[u, v, np.where(np.asarray(u) > 0.5, np.nan, 0.0)]


class _ScalarSurface(_NanSurface):
    def evaluate(self, u, v):
        return 1.0


def _bspline():
    from lisse import curves
    return curves.BSpline([[0, 0], [1, 1], [2, 0], [1, 1]], [0, 0, 0, .5, 1, 1, 1], 2)


def _read_only(a):
    b = a.copy()
    b.flags.writeable = False
    return b


def _sub_class():
    import numpy as np

    class Sub(np.ndarray):
        """an ndarray subclass whose __array_finalize__ does nothing special"""
    return Sub


# numpy's (and Python's conversion) wording: a sign that an array reached numpy unchecked
NUMPY_WORDING = ("could not convert", "ufunc", "Cannot cast", "only length-1", "only 0-dimensional",
                 "setting an array element", "inhomogeneous", "invalid literal", "np.str_",
                 "did not contain a loop", "unsupported operand", "not supported between",
                 "truth value of an array",  # (an array compared where a number was expected)
                 "operands could not be broadcast", "negative dimensions are not allowed",
                 "tuple index out of range", "can't multiply sequence", "can only concatenate")


def _deep(n):
    x = [1.0]
    for _ in range(n):
        x = [x]
    return x


def cases():
    """name -> (function, args, kwargs): a valid call whose arguments the sweep replaces."""
    import functools
    import numpy as np
    import lisse
    from lisse import curves, implicit, schemes, shapes, surfaces, svg
    cube = shapes.cube()
    tri = shapes.icosahedron()
    surf = lisse.SubdivisionSurface(cube)
    plan = lisse.SubdivisionPlan(cube, levels=1)
    bez = curves.Bezier([[0, 0], [1, 2], [2, 0]])
    bsp = curves.BSpline([[0, 0], [1, 2], [2, 0], [3, 1]], [0, 0, 0, 0.5, 1, 1, 1], 2)
    patch = surfaces.BezierPatch([[[i, j, (i * j) % 2] for j in range(3)] for i in range(3)])
    bss = surfaces.nurbs_sphere()
    f2 = implicit.Function("x^2 + y^2 - 1", "xy")
    f3 = implicit.Function("x^2 + y^2 + z^2 - 1", "xyz")
    path = svg.parse_path("M 0 0 C 1 1 2 1 3 0 Z")
    coons = (curves.Bezier([[0, 0, 0], [1, 0, 0]]), curves.Bezier([[0, 1, 0], [1, 1, 1]]),
             curves.Bezier([[0, 0, 0], [0, 1, 0]]), curves.Bezier([[1, 0, 0], [1, 1, 1]]))
    tri_patch = surfaces.BezierTriangle([[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    pts = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    c = {
        "subdivide": (lisse.subdivide, (cube,), {"scheme": "catmull-clark", "levels": 1,
                                                 "boundary": "none", "max_memory": 10**9}),
        "subdivide-loop": (lisse.subdivide, (tri, "loop", 1), {}),
        "subdivide-scheme": (lisse.subdivide, (cube, "doo-sabin", 1), {}),
        "SubdivisionPlan": (lisse.SubdivisionPlan, (cube,), {"levels": 1}),
        "plan.refine": (plan.refine, (np.asarray(cube.points),), {}),
        "plan.matrix": (plan.matrix, (), {"level": 0}),
        "schemes.subdivide": (schemes.subdivide, (tri, "sqrt3", 1), {"sqrt3_first_step": 0}),
        "subdivide_curve": (lisse.subdivide_curve, (pts, "chaikin", 1), {"closed": False}),
        "curve_limit_points": (lisse.curve_limit_points, (pts,), {"degree": 3}),
        "icosphere": (lisse.icosphere, (1,), {"radius": 1.0}),
        "icosphere_table": (lisse.icosphere_table, (range(0, 2),), {}),
        "Mesh": (lisse.Mesh, (pts, [[0, 1, 2, 3]]), {}),
        "from_soup": (lisse.from_soup, (pts[:3].reshape(1, 3, 3),), {"tolerance": 0.0}),
        "triangulate": (lisse.triangulate, (cube,), {}),
        "read": (lisse.read, ("/nonexistent.obj",), {}),
        "write": (lisse.write, ("/tmp/lisse-sweep-out.obj", cube), {"binary": False}),
        "set_memory_limit": (_restoring_limit, (10**9,), {}),
        "mesh.set_edge_sharpness": (cube.copy().set_edge_sharpness, ([[0, 1]], [1.0]), {}),
        "mesh.set_vertex_sharpness": (cube.copy().set_vertex_sharpness, ([0], [1.0]), {}),
        "mesh.find_edge": (cube.find_edge, (0, 1), {}),
        "mesh.crease_by_angle": (cube.copy().crease_by_angle, (30.0,), {}),
        "mesh.set_uv": (cube.copy().set_uv, (np.zeros((24, 2)), np.arange(24)), {}),
        "surface": (lisse.SubdivisionSurface, (cube,), {"scheme": "catmull-clark"}),
        "surface.evaluate": (surf.evaluate, ([0, 1], [[0.3, 0.6], [0.5, 0.5]]), {"derivatives": 1}),
        "surface.tessellate": (surf.tessellate, (4,), {}),
        "surface.closest_point": (surf.closest_point, ([[2.0, 0, 0]],), {"rate": 8, "iterations": 20,
                                                                       "candidates": 4}),
        "surface.limit_points": (surf.limit_points, (), {}),
        "surface.vertex_limits": (surf.vertex_limits, (), {}),
        "refine_face_varying": (lisse.refine_face_varying, (cube, np.zeros((8, 2)),
                                                            np.asarray(cube.face_vertices)),
                                {"level": 1}),
        "Bezier": (curves.Bezier, ([[0, 0], [1, 2], [2, 0]],), {"weights": None}),
        "BSpline": (curves.BSpline, ([[0, 0], [1, 2], [2, 0], [3, 1]], [0, 0, 0, .5, 1, 1, 1], 2), {}),
        "bez.evaluate": (bez.evaluate, ([0.0, 0.5, 1.0],), {}),
        "bez.derivative": (bez.derivative, (1,), {}),
        "bez.split": (bez.split, (0.5,), {}),
        "bez.elevate": (bez.elevate, (1,), {}),
        "bez.segment": (bez.segment, (0.2, 0.8), {}),
        "bez.length": (bez.length, (), {}),
        "bez.closest_point": (bez.closest_point, ([[1.0, 1.0]],), {}),
        "bez.flatten": (bez.flatten, (1e-3,), {}),
        "bez.sample_uniform": (bez.sample_uniform, (10,), {}),
        "bez.sample_adaptive": (bez.sample_adaptive, (1e-3,), {}),
        "bez.arc_length_parameter": (bez.arc_length_parameter, ([0.5],), {}),
        "bez.intersect": (bez.intersect, (bsp,), {}),
        "bez.intersect-self": (bez.intersect, (bez,), {}),
        "bsp.evaluate": (bsp.evaluate, ([0.0, 0.5, 1.0],), {}),
        "bsp.to_bezier": (bsp.to_bezier, (), {}),
        "bsp.closest_point": (bsp.closest_point, ([[1.0, 1.0]],), {}),
        "curves.intersect": (curves.intersect, (bez, bsp), {"tolerance": 1e-10, "max_depth": 64,
                                                           "max_pairs": 10000}),
        "curves.sample_adaptive": (curves.sample_adaptive, (bez.evaluate, (0, 1), 1e-3), {}),
        "bernstein_basis": (curves.bernstein_basis, (3, [0.5]), {}),
        "bspline_basis": (curves.bspline_basis, ([0, 0, 0, 1, 1, 1], 2, [0.5]), {"order": 0}),
        "bspline_basis_matrix": (curves.bspline_basis_matrix, ([0, 0, 0, 1, 1, 1], 2, [0.5]), {}),
        "uniform_knots": (curves.uniform_knots, (5, 3), {}),
        "circular_arc": (curves.circular_arc, ((0, 0), 1.0, 0.0, 1.0), {}),
        "conic": (curves.conic, ((0, 0), (1, 1), (2, 0), 0.5), {}),
        "hermite": (curves.hermite, ((0, 0), (1, 0), (1, 1), (0, 1)), {}),
        "hermite_spline": (curves.hermite_spline, ([[0, 0], [1, 1]], [[1, 0], [0, 1]]), {}),
        "nurbs_circle": (curves.nurbs_circle, (), {"radius": 1.0}),
        "polyline_distance": (curves.polyline_distance, ([[0.5, 1]], [[0, 0], [1, 0]]), {}),
        "poly_evaluate": (curves.poly_evaluate, ([1, 2, 3], [0.5]), {}),
        "power_to_bernstein": (curves.power_to_bernstein, ([1, 2, 3],), {}),
        "continuity": (curves.continuity, (bez, bez.split(0.5)[1]), {}),
        "BezierPatch": (surfaces.BezierPatch, ([[[i, j, 0] for j in range(3)] for i in range(3)],), {}),
        "patch.evaluate": (patch.evaluate, ([0.5], [0.5]), {}),
        "patch.derivative": (patch.derivative, (1, 0), {}),
        "patch.normal": (patch.normal, ([0.5], [0.5]), {}),
        "BSplineSurface": (surfaces.BSplineSurface, (np.zeros((3, 3, 3)), [0, 0, 0, 1, 1, 1],
                                                     [0, 0, 0, 1, 1, 1], 2, 2), {}),
        "BezierTriangle": (surfaces.BezierTriangle, ([[0, 0, 0], [1, 0, 0], [0, 1, 0]],), {}),
        "surfaces.tessellate": (surfaces.tessellate, (bss,), {"nu": 8, "nv": 8}),
        "tessellate_48": (surfaces.tessellate_48, (bss, 1e-2), {"max_depth": 8, "min_depth": 2}),
        "tessellate_quadtree": (surfaces.tessellate_quadtree, (bss, 1e-2), {"max_depth": 6}),
        "tessellate_triangle": (surfaces.tessellate_triangle,
                                (surfaces.BezierTriangle([[0, 0, 0], [1, 0, 0], [0, 1, 0]]),),
                                {"n": 4}),
        "nurbs_revolve": (surfaces.nurbs_revolve, (bsp,), {}),
        "nurbs_torus": (surfaces.nurbs_torus, (), {"major": 1.0, "minor": 0.25}),
        "parametric_deviation": (surfaces.parametric_deviation,
                                 (bss, *surfaces.tessellate(bss, 4, 4, return_uv=True)),
                                 {"samples": 2}),
        "svg.parse_path": (svg.parse_path, ("M 0 0 L 1 1",), {}),
        "svg.flatten_path": (svg.flatten_path, (path, 1e-3), {"max_points": 10000}),
        "svg.write_path": (svg.write_path, (path,), {}),
        "svg.polygon_area": (svg.polygon_area, ([[[0, 0], [1, 0], [1, 1]]],), {}),
        "Function": (implicit.Function, ("x^2 + y^2 - 1",), {"variables": "xy"}),
        "f.call": (f2, ([[0.5, 0.5]],), {}),
        "f.interval": (f2.interval, ([-1, -1], [1, 1]), {}),
        "f.gradient": (f2.gradient, ([[0.5, 0.5]],), {}),
        "implicit.curve": (implicit.curve, (f2, (-2, 2, -2, 2)), {"depth": 6}),
        "implicit.region": (implicit.region, (f2, (-2, 2, -2, 2)), {"depth": 6}),
        "implicit.surface": (implicit.surface, (f3,), {"resolution": 16}),
        "implicit.classify": (implicit.classify, (f2, [-1, -1], [1, 1]), {}),
        "implicit.bisect": (implicit.bisect, (lambda x: x - 0.3, 0.0, 1.0), {"max_iterations": 200}),
        "point_in_polygon": (implicit.point_in_polygon, ([[0, 0], [1, 0], [1, 1]], [[0.5, 0.2]]), {}),
        "shapes.torus": (shapes.torus, (8, 8), {}),
        "shapes.grid": (shapes.grid, (3, 3), {}),
        "shapes.revolution": (shapes.revolution, ([[1, 0], [1, 1]],), {"segments": 8}),
        "shapes.creased_cube": (shapes.creased_cube, (2.0,), {}),
        # pass 6: entry points the sweep did not call
        "bez.hodograph": (bez.hodograph, (1,), {}),
        "bsp.insert_knot": (bsp.insert_knot, (0.25,), {"times": 1}),
        "bsp.refine": (bsp.refine, ([0.25],), {}),
        "BSpline.periodic": (curves.BSpline.periodic, ([[0, 0], [1, 0], [1, 1], [0, 1]], 2), {}),
        "BSpline.interpolate": (curves.BSpline.interpolate, ([[0, 0], [1, 0], [1, 1]],),
                                {"degree": 2}),
        "knot_vector_kind": (curves.knot_vector_kind, ([0, 0, 0, 1, 1, 1], 2), {}),
        "geometric_hermite": (curves.geometric_hermite, ((0, 0), (1, 0), (1, 1), (0, 1)), {}),
        "continuity_report": (curves.continuity_report, ([bez, bez.split(0.5)[1]],),
                              {"tolerance": 1e-9}),
        "CoonsPatch": (surfaces.CoonsPatch, coons, {"tolerance": 1e-9}),
        "coons.derivative": (surfaces.CoonsPatch(*coons).derivative, (0.5, 0.5, 1, 0), {}),
        "RevolutionSurface": (surfaces.RevolutionSurface, (curves.Bezier([[1, 0], [1, 1]]),), {}),
        "surfaces.continuity": (surfaces.continuity, (bss, bss), {"samples": 5,
                                                                  "tolerance": 1e-9}),
        "patch.grid": (patch.grid, (4, 4), {}),
        "tri.evaluate_barycentric": (tri_patch.evaluate_barycentric, ([[0.2, 0.3, 0.5]],), {}),
        "svg.Subpath": (svg.Subpath, ((0, 0),), {}),
        "svg.write_path-edited": (_write_edited, (bez,), {}),
        "from_trimesh": (lisse.from_trimesh, (_TrimeshLike(),), {}),
        "to_soup": (lisse.to_soup, (cube,), {}),
        "mesh.boundary=": (functools.partial(setattr, cube.copy(), "boundary"), ("none",), {}),
        "mesh.scheme=": (functools.partial(setattr, cube.copy(), "scheme"), ("loop",), {}),
        "mesh.holes=": (functools.partial(setattr, cube.copy(), "holes"), (np.zeros(6, bool),),
                        {}),
        "mesh.edge_sharpness=": (functools.partial(setattr, cube.copy(), "edge_sharpness"),
                                 (np.zeros(12),), {}),
        "mesh.points=": (functools.partial(setattr, cube.copy(), "points"),
                         (np.asarray(cube.points),), {}),
        "shapes.torus-crease": (shapes.torus, (8, 8), {"crease_ring": 1.0}),
        "shapes.revolution-rings": (shapes.revolution, ([[1, 0], [1, 1]],),
                                    {"ring_sharpness": [1.0, 0.0]}),
        "plan.refine_face_varying": (plan.refine_face_varying, (np.zeros((8, 2)),
                                                                np.asarray(cube.face_vertices)),
                                     {}),
        "surface.evaluate_face_varying": (surf.evaluate_face_varying,
                                          ([0], [[0.5, 0.5]], np.zeros((8, 2)),
                                           np.asarray(cube.face_vertices)), {}),
        "opensubdiv_stencils": (lisse.subdivision.opensubdiv_stencils, (cube,), {"levels": 1}),
    }
    return c


def _write_edited(segment):
    """write_path of a parsed path whose first segment was replaced by `segment`."""
    from lisse import svg
    p = svg.parse_path("M 0 0 L 2 0")
    p.subpaths[0].segments[0] = segment
    return svg.write_path(p)


class _TrimeshLike:
    vertices = [[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]
    faces = [[0, 1, 2]]


def _restoring_limit(n):
    import lisse
    try:
        lisse.set_memory_limit(n)
    finally:
        lisse.set_memory_limit(RSS_LIMIT_MB << 20)  # the worker's limit


ACCEPTED = ("TypeError", "ValueError", "IndexError", "OverflowError", "OSError",
            "FileNotFoundError", "IsADirectoryError", "PermissionError", "MemoryError",
            "MemoryLimitError", "TopologyError", "ArrayTypeError", "UnicodeEncodeError_never")
SUSPICIOUS_ACCEPT = {"2**32+3", "2**63", "2**64+1", "-2**63", "nan", "inf", "-inf", "1.5",
                     "np.float32-nan", "np.int64-2**40", "np.uint64-max", "np.float64-1.5",
                     "int64-array-2**32+3", "uint64-array-huge", "zero-stride-huge",
                     "zero-stride-huge-1d"}


def plan(filter_text, value_filter=""):
    """(case, argument slot, value name) for every substitution."""
    out = []
    wanted = value_filter.split(",")
    values = [v for v in hostile_values() if any(w in v for w in wanted)]
    for name, (fn, args, kwargs) in cases().items():
        if filter_text and filter_text not in name:
            continue
        out.append((name, None, None))
        for i in range(len(args)):
            out += [(name, i, v) for v in values]
        for k in kwargs:
            out += [(name, k, v) for v in values]
    return out


def worker():
    import re
    import resource
    import warnings
    import numpy as np
    import lisse
    warnings.simplefilter("ignore")
    table = cases()
    values = hostile_values()
    # lisse's limit at the sweep's RSS bound: a legitimate request above it is refused in lisse's
    # words (MemoryLimitError); and an address space of what the worker holds plus 2 GB, so that an
    # unguarded copy of a huge zero-stride view fails (numpy's MemoryError, a finding) instead of
    # taking 8 GB of the shared machine
    lisse.set_memory_limit(RSS_LIMIT_MB << 20)
    held = int(re.search(r"VmSize:\s+(\d+)", open("/proc/self/status").read()).group(1))
    resource.setrlimit(resource.RLIMIT_AS, (held * 1024 + (2 << 30), resource.RLIM_INFINITY))
    for line in sys.stdin:
        name, slot, vname = json.loads(line)
        fn, args, kwargs = table[name]
        args, kwargs = list(args), dict(kwargs)
        if isinstance(slot, int):
            args[slot] = values[vname]
        elif slot is not None:
            kwargs[slot] = values[vname]
        t0 = time.perf_counter()
        try:
            result = fn(*args, **kwargs)
            kind, msg = "ok", ""
            # lisse never hands out a Mesh of non-finite points (the Mesh constructor refuses
            # them): a callback's NaN came back as one before pass 6
            for m in result if isinstance(result, tuple) else (result,):
                if isinstance(m, lisse.Mesh) and not np.isfinite(m.points).all():
                    kind, msg = "nonfinite-mesh", "a Mesh of non-finite points"
        except BaseException as e:  # noqa: BLE001 - the sweep classifies every outcome
            kind, msg = type(e).__name__, str(e)[:300]
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print(json.dumps([kind, msg, time.perf_counter() - t0, rss]), flush=True)


def judge(case, kind, msg):
    name, slot, vname = case
    if kind in ("crash", "hang", "rss", "nonfinite-mesh"):
        return kind
    if "incompatible function arguments" in msg:
        return "raw-binding-error"
    if kind == "ok":
        return "accepted" if slot is not None and vname in SUSPICIOUS_ACCEPT else None
    if kind not in ACCEPTED:
        return "foreign-exception"
    if kind == "MemoryError":  # numpy's "Unable to allocate", or std::bad_alloc: an unguarded copy
        return "unguarded-allocation"
    if any(w in msg for w in NUMPY_WORDING):
        return "numpy-wording"
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--filter", default="")
    ap.add_argument("--values", default="", help="only the hostile values whose name has one of these comma-separated texts")
    ap.add_argument("--accepted", action="store_true")
    ap.add_argument("--worker", action="store_true")
    a = ap.parse_args()
    if a.worker:
        return worker()
    todo = plan(a.filter, a.values)
    findings = []
    proc = None
    import select
    for case in todo:
        if proc is None:
            proc = subprocess.Popen([sys.executable, __file__, "--worker"], stdin=subprocess.PIPE,
                                    stdout=subprocess.PIPE, text=True, bufsize=1)
        proc.stdin.write(json.dumps(case) + "\n")
        proc.stdin.flush()
        ready, _, _ = select.select([proc.stdout], [], [], TIMEOUT + 5)
        line = proc.stdout.readline() if ready else ""
        if not line:
            kind = "hang" if not ready else "crash"
            code = proc.poll()
            proc.kill()
            proc.wait()
            proc = None
            findings.append((case, kind, f"exit {code}", 0, 0))
            print("FINDING", kind, case, flush=True)
            continue
        kind, msg, seconds, rss = json.loads(line)
        if seconds > TIMEOUT:
            kind = "hang"
        if rss > RSS_LIMIT_MB:
            kind = "rss"
        verdict = judge(case, kind, msg)
        if rss > RSS_LIMIT_MB / 2:  # a fresh worker, so each case's peak is its own
            proc.stdin.close()
            proc.kill()
            proc.wait()
            proc = None
        if verdict and (verdict != "accepted" or a.accepted):
            findings.append((case, verdict, msg, seconds, rss))
            print("FINDING", verdict, case, kind, msg[:200], f"{seconds:.1f}s {rss:.0f}MB",
                  flush=True)
    if proc:
        proc.stdin.close()
        proc.wait()
    bad = [f for f in findings if f[1] != "accepted"]
    print(f"{len(todo)} cases, {len(bad)} findings")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())

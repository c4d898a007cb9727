"""Huge zero-stride views (np.broadcast_to) as array arguments (issue 13, fuzz/api_sweep.py
--values zero-stride). Such a view holds a few bytes but its float64 copy as many as its shape
says: 10**9 ones are 8 bytes held and 7.45 GiB copied. The validation helpers copied every array
to float64 before the caller looked at its shape, so a view of the wrong shape took 2.3-7.6 GB
before "expected shape (N, 2)". Now the shape, the sizes that must agree and the degree caps are
checked on the argument as given; a view of a legitimate shape is refused by lisse's memory limit
(MemoryLimitError naming the argument) before its copy is made.

Each call runs in a child whose address space is what it holds after importing lisse plus 1 GB
(as test_hostile_redteam5_files.py): an unguarded copy fails there with numpy's MemoryError
instead of taking the machine's memory."""
import subprocess
import sys
import textwrap

import pytest

H2 = "np.broadcast_to(np.ones(3), (10**8, 3))"  # 24 bytes held; float64 copy 2.24 GiB
H1 = "np.broadcast_to(np.ones(1), (10**9,))"  # 8 bytes held; float64 copy 7.45 GiB
F2 = "implicit.Function('x^2 + y^2 - 1', 'xy')"


def _outcome(call, memory_limit=None):
    """'<exception type> <message>' of `call` in a child capped at its size + 1 GB."""
    code = textwrap.dedent(f"""
        import re, resource
        import numpy as np, lisse
        from lisse import curves, implicit, shapes, surfaces, svg
        if {memory_limit!r} is not None:
            lisse.set_memory_limit({memory_limit!r})
        held = int(re.search(r"VmSize:\\s+(\\d+)", open("/proc/self/status").read()).group(1))
        resource.setrlimit(resource.RLIMIT_AS, (held * 1024 + (1 << 30), resource.RLIM_INFINITY))
        try:
            {call}
            print("returned")
        except BaseException as e:
            print(type(e).__name__, e)
    """)
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-500:]
    return run.stdout.strip()


# (call, the start of the expected "<type> <message>"): refused on the shape, no copy made
WRONG_SHAPES = [
    (f"lisse.SubdivisionSurface(shapes.cube()).evaluate([0], {H2})",
     "ValueError uv: expected shape (1, 2), got (100000000, 3)"),
    (f"lisse.SubdivisionSurface(shapes.cube()).closest_point({H1})",
     "ValueError points: expected shape (P, 3), got (1000000000,)"),
    (f"implicit.classify({F2}, {H1}, [1, 1])",
     "ValueError lo: expected shape (N, 2), got (1000000000,)"),
    (f"implicit.point_in_polygon({H1}, [[0.5, 0.2]])", "ValueError polygon: expected (n >= 3, 2)"),
    (f"shapes.revolution({H1})",
     "ValueError profile: expected finite (radius, z) pairs, got shape (1000000000,)"),
    (f"shapes.creased_cube({H1})",
     "ValueError sharpness: expected a number or 12 values (one per edge), got shape (1000000000,)"),
    (f"curves.circular_arc({H2}, 1.0, 0.0, 1.0)", "ValueError center: circular_arc takes a 2-D center"),
    (f"curves.polyline_distance({H2}, [[0, 0], [1, 0]])",
     "ValueError points (100000000, 3) and polyline (2, 2) differ in dimension"),
    (f"curves.power_to_bernstein({H1})",
     "ValueError power_to_bernstein: degree 999999999 is above 1000"),
    (f"surfaces.BezierTriangle({H2})",
     "ValueError control_points: 100000000 points is not (n+1)(n+2)/2"),
    (f"curves.conic({H1}, (1, 1), (2, 0), 0.5)",
     "ValueError p1: expected 1000000000 coordinates like p0, got 2"),
    (f"curves.hermite((0, 0), (1, 0), {H1}, (0, 1))",
     "ValueError p1: expected 2 coordinates like p0, got 1000000000"),
    (f"curves.hermite_spline([[0, 0], [1, 1]], {H2})",
     "ValueError tangents: expected shape (2, 2), got (100000000, 3)"),
    (f"curves.Bezier([[0, 0], [1, 2], [2, 0]], weights={H1})",
     "ValueError weights: expected shape (3,), got (1000000000,)"),
    (f"{F2}({H1})", "ValueError points: expected shape (N, 2), got (1000000000,)"),
    (f"{F2}.gradient({H2})", "ValueError points: expected shape (N, 2), got (100000000, 3)"),
    (f"{F2}.interval([-1, -1], {H2})", "ValueError hi: expected shape (N, 2), got (100000000, 3)"),
    (f"implicit.region({F2}, {H1})",
     "ValueError box: expected 4 numbers (min, max per axis), got 1000000000"),
    (f"lisse.from_soup({H1})",
     "ValueError corners: expected (F, k, 3), or (C, 3) with face_sizes; got (1000000000,)"),
    (f"m = shapes.cube(); m.edge_sharpness = {H1}",
     "ValueError edge_sharpness: expected shape (12,), got (1000000000,)"),
    (f"shapes.cube().set_uv({H1}, np.arange(24))",
     "ValueError uv: expected shape (T, d), got (1000000000,)"),
    (f"lisse.subdivide_curve({H1}, 'chaikin', 1)",
     "ValueError points: expected shape (N, d) with N >= 2 and d in 1..4, got (1000000000,)"),
    (f"surfaces.BezierPatch([[[i, j, 0] for j in range(3)] for i in range(3)]).evaluate({H1}, [.5, .5])",
     "ValueError u and v: expected equal lengths (or one scalar), got 1000000000 and 2"),
    (f"svg.polygon_area({H1})",
     "ValueError polylines: expected (k, 2) arrays, got an array of shape (1000000000,)"),
]


@pytest.mark.parametrize("call, expected", WRONG_SHAPES, ids=[c[:40] for c, _ in WRONG_SHAPES])
def test_a_huge_view_of_the_wrong_shape_is_refused_before_its_copy(call, expected):
    assert _outcome(call).startswith(expected)


# legitimate shapes: the copy is what the call needs; above the limit it is refused before numpy
# allocates it (MemoryLimitError names the argument and the copy's size)
OVER_THE_LIMIT = [
    (f"curves.bspline_basis({H1}, 2, [0.5])", "knots", 10**9),
    (f"curves.bernstein_basis(3, {H1})", "t", 10**9),
    (f"curves.BSpline([[0, 0], [1, 2], [2, 0], [3, 1]], {H1}, 2)", "knots", 10**9),
    (f"curves.Bezier({H2})", "control_points", 3 * 10**8),
    (f"lisse.Mesh({H2}, [[0, 1, 2]])", "points", 3 * 10**8),
    # ((N, 2) points: a (10**8, 3) view was read as 1.5e8 points until point_in_polygon
    # refused shapes other than (m, 2) and (2,))
    ("implicit.point_in_polygon([[0, 0], [1, 0], [1, 1]], np.broadcast_to(np.ones(2), "
     "(15 * 10**7, 2)))", "points", 3 * 10**8),
    (f"lisse.refine_face_varying(shapes.cube(), {H1}, np.arange(24))", "values", 10**9),
]


@pytest.mark.parametrize("call, name, n", OVER_THE_LIMIT, ids=[c[:40] for c, _, _ in OVER_THE_LIMIT])
def test_a_huge_view_of_a_valid_shape_is_refused_by_the_memory_limit_before_its_copy(call, name, n):
    out = _outcome(call, memory_limit=1 << 30)
    assert out.startswith(f"MemoryLimitError {name}: a copy of {n} numbers needs about "), out
    assert "more than the memory limit of 1.00 GiB" in out, out


def test_huge_integer_views_are_refused_by_the_memory_limit_before_their_int32_copy():
    out = _outcome(f"shapes.cube().set_vertex_sharpness({H1}, 1.0)", memory_limit=1 << 30)
    assert out.startswith(f"MemoryLimitError vertices: a copy of {10**9} indices needs about "), out


def test_an_array_where_a_count_is_expected_is_refused_in_lisse_words():
    # intersect's fast path compared max_depth with its default: numpy's "The truth value of an
    # array with more than one element is ambiguous" (fuzz/api_sweep.py now counts that wording)
    import numpy as np
    from lisse import curves
    a = curves.Bezier([[0, 0], [1, 2], [2, 0]])
    b = curves.Bezier([[0, 1], [2, 1]])
    for name in ("max_depth", "max_pairs"):
        with pytest.raises(ValueError, match=f"^{name}: expected an integer"):
            curves.intersect(a, b, **{name: np.ones((4, 3))})


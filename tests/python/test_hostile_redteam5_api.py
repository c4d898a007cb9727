"""Red-team pass 5 over the in-memory API (issue 13): hostile inputs the earlier passes
(test_hostile*.py, test_pickle.py, test_validate_types.py, fuzz/api_sweep.py) did not reach.
Each test failed before its fix; inputs that crashed run in a subprocess. References are closed
forms or brute force computed here."""
from __future__ import annotations

import json
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import lisse
from lisse import curves, surfaces


def run_isolated(code, timeout=60):
    """Runs code in a fresh interpreter (address space capped at 4 GB): a crash is a failed
    test, not a dead test run. -> the CompletedProcess."""
    wrapped = f"import resource\nresource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))\n" \
              f"{textwrap.dedent(code)}"
    out = subprocess.run([sys.executable, "-c", wrapped], capture_output=True, text=True,
                         timeout=timeout)
    assert out.returncode == 0, f"exit {out.returncode}: {out.stderr[-2000:]}"
    return out


# --- B-spline knots of denormal gaps -----------------------------------------------------------

def test_a_denormal_knot_domain_is_refused_not_a_crash():
    # knots [0, 0, 0, d, d, d] with d = 5e-324: the span finder's buckets / (hi - lo) was inf,
    # 0 * inf = NaN cast to int indexed far outside its table (SIGSEGV); with d = 1e-310 the
    # basis divided by the gap and every point came back NaN without a word
    out = run_isolated("""
        from lisse import curves, surfaces
        import numpy as np
        for d in (5e-324, 1e-310, 1e-308):
            try:
                b = curves.BSpline([[0, 0], [1, 2], [2, 0]], [0, 0, 0, d, d, d], 2)
                print("accepted", d, b.evaluate([0.0, d]).tolist())
            except ValueError as e:
                print("refused", e)
            try:
                surfaces.BSplineSurface(np.zeros((3, 3, 3)), [0, 0, 0, d, d, d],
                                        [0, 0, 0, 1, 1, 1], 2, 2)
                print("accepted surface", d)
            except ValueError as e:
                print("refused", e)
    """)
    lines = out.stdout.splitlines()
    assert len(lines) == 6 and all(line.startswith("refused knots") for line in lines), out.stdout
    assert "2.2e-308" in lines[0]


def test_the_smallest_normal_knot_gap_still_evaluates():
    # the refusal is of denormal gaps only: a gap of 1e-307 is a Bezier curve on [0, 1e-307],
    # whose midpoint is (P0 + 2 P1 + P2) / 4 (closed form)
    h = 1e-307
    b = curves.BSpline([[0, 0], [1, 2], [2, 0]], [0, 0, 0, h, h, h], 2)
    np.testing.assert_allclose(b.evaluate([0.5 * h]), [[1.0, 1.0]], rtol=1e-15)


def test_a_derivative_beyond_doubles_is_an_overflow_error():
    # knots [0, 0, 0, h, h, h]: the quadratic Bezier curve on [0, h]; C'(0) = 2 (P1 - P0) / h,
    # C'' = 2 (P0 - 2 P1 + P2) / h^2 = -8e400 in y for h = 1e-200: it came back inf (x: 0 * inf,
    # NaN) silently
    h = 1e-200
    b = curves.BSpline([[0, 0], [1, 2], [2, 0]], [0, 0, 0, h, h, h], 2)
    np.testing.assert_allclose(b.derivative([0.0]), [[2 / h, 4 / h]], rtol=1e-14)
    with pytest.raises(OverflowError, match="derivative: the derivative at parameter 0"):
        b.derivative([0.0, 0.5 * h], order=2)
    s = surfaces.BSplineSurface(np.random.default_rng(0).random((3, 3, 3)), [0, 0, 0, h, h, h],
                                [0, 0, 0, 1, 1, 1], 2, 2)
    with pytest.raises(OverflowError, match="derivative"):
        s.derivative([0.0], [0.5], 2, 0)


# --- closest points far from the surface -------------------------------------------------------

def test_closest_point_of_a_query_near_2_to_the_64_does_not_crash():
    # the candidate search kept triangles within (sqrt(d2) + slack)^2, which rounds below d2
    # itself this far away: no candidate at all, then SIGSEGV (2^64, 3e19, 2^70; 1e20 happened
    # to round up). Any answer lies on the limit surface, inside the cage's box [-1/2, 1/2]^3:
    # its distance is |q| within sqrt(3)/2
    out = run_isolated("""
        import json
        import numpy as np, lisse
        surf = lisse.SubdivisionSurface(lisse.shapes.cube())
        q = np.array([[2.0**64] * 3, [3e19] * 3, [2.0**70] * 3, [2.0**64, -2.0**64, 1.0]])
        print(json.dumps([a.tolist() for a in surf.closest_point(q)]))
    """)
    faces, uv, points, d = (np.array(a) for a in json.loads(out.stdout))
    q = np.array([[2.0**64] * 3, [3e19] * 3, [2.0**70] * 3, [2.0**64, -2.0**64, 1.0]])
    assert ((faces >= 0) & (faces < 6)).all()
    assert ((uv >= 0) & (uv <= 1)).all()
    assert (np.abs(points) <= 0.5).all()
    np.testing.assert_allclose(d, np.linalg.norm(q, axis=1), rtol=1e-15, atol=np.sqrt(3) / 2)


# --- checks before work ---------------------------------------------------------------------

def test_icosphere_table_checks_every_level_before_building_any():
    # levels [0, ..., 11]: levels 0..10 were built (5.5 s, 2.2 GB) before 11 was refused
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="levels: expected an integer 0..10, got 11"):
        lisse.icosphere_table(np.arange(12))
    assert time.perf_counter() - t0 < 2.0


@pytest.mark.parametrize("call", [lambda t: curves.poly_evaluate([1.0, 2.0], t),
                                  lambda t: curves.bernstein_basis(3, t)],
                         ids=["poly_evaluate", "bernstein_basis"])
@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_polynomial_bases_refuse_a_non_finite_parameter(call, bad):
    # they answered [[nan]] for t = NaN (no domain check, as the curves' evaluate has)
    with pytest.raises(ValueError, match=r"t\[1\] = (nan|inf) is not finite"):
        call([0.5, bad])
    # and still answer the closed forms: 1 + 2 t, C(3, i) t^i (1 - t)^(3 - i)
    np.testing.assert_allclose(curves.poly_evaluate([1.0, 2.0], [0.25]), [[1.5]], rtol=1e-15)
    np.testing.assert_allclose(curves.bernstein_basis(3, [0.25]),
                               [[27 / 64, 27 / 64, 9 / 64, 1 / 64]], rtol=1e-15)


def test_running_out_of_memory_says_what_to_do():
    # a request the memory limit allows but the process cannot hold (its address space capped
    # at 1.5 GB): 11 levels of the cube, 25 million faces. It raised MemoryError('std::bad_alloc'),
    # C++'s words with nothing to act on. Still a MemoryError, not a MemoryLimitError (that one
    # refuses a request before it starts; fuzz/hostile_battery.py tells the two apart)
    out = run_isolated("""
        import resource
        resource.setrlimit(resource.RLIMIT_AS, (1500 << 20, 1500 << 20))
        import lisse
        lisse.set_memory_limit(1 << 62)
        try:
            lisse.subdivide(lisse.shapes.cube(), levels=11)
            print("no error")
        except MemoryError as e:
            print(type(e).__name__, isinstance(e, lisse.MemoryLimitError), e)
    """)
    assert out.stdout.startswith("MemoryError False std::bad_alloc: out of memory"), out.stdout
    assert "lisse.set_memory_limit" in out.stdout


# --- huge broadcast views refused by shape before they are copied -------------------------------

HUGE = np.broadcast_to(np.ones(3), (10**8, 3))  # 24 bytes held, 2.4 GB once copied


@pytest.mark.parametrize("call,match", [
    (lambda: curves.Bezier([[0, 0], [1, 2], [2, 0]]).evaluate(HUGE), "t: expected a scalar"),
    (lambda: curves.BSpline([[0, 0], [1, 2], [2, 0]], HUGE, 2), "knots: expected a 1-D"),
    (lambda: surfaces.BezierPatch(HUGE), r"control_points: expected a \(nu, nv, d\)"),
    (lambda: curves.conic(HUGE, (1, 1), (2, 0), 0.5), "p0: expected a 1-D array"),
    (lambda: lisse.shapes.cube().copy().set_edge_sharpness(HUGE, 1.0), r"edges: expected shape \(K, 2\)"),
    (lambda: lisse.shapes.cube().copy().set_vertex_sharpness([0], HUGE), "values: expected 1 values"),
    (lambda: curves.Bezier([[0, 0], [1, 2]]).closest_point(HUGE), r"got shape \(100000000, 3\)"),
], ids=["t", "knots", "patch", "conic", "edges", "values", "closest_point"])
def test_a_huge_broadcast_view_of_the_wrong_shape_is_refused_before_a_copy(call, match):
    # each was copied whole (2.3 to 2.6 GB peak, 1 to 6 s) before its shape was refused
    # (fuzz/api_sweep.py --values zero-stride); the peak is measured in a fresh process below
    with pytest.raises(ValueError, match=match):
        call()


def test_the_broadcast_view_refusals_hold_no_copy():
    out = run_isolated("""
        import resource
        import numpy as np, lisse
        from lisse import curves
        huge = np.broadcast_to(np.ones(3), (10**8, 3))
        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        for call in (lambda: curves.Bezier([[0, 0], [1, 2]]).evaluate(huge),
                     lambda: curves.BSpline([[0, 0], [1, 2], [2, 0]], huge, 2),
                     lambda: lisse.shapes.cube().copy().set_edge_sharpness(huge, 1.0),
                     lambda: curves.Bezier([[0, 0], [1, 2]]).closest_point(huge)):
            try:
                call()
            except ValueError:
                pass
        print((resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) // 1024)
    """)
    assert int(out.stdout) < 200, f"{out.stdout} MB more at the peak"


# --- surfaces --------------------------------------------------------------------------------

@pytest.mark.parametrize("radius", [1.0, 1e300, 1e308])
def test_normals_of_a_sphere_near_the_largest_double_are_its_radial_directions(radius):
    # a sphere's normal is +-p/|p| (closed form); at radius 1e308 the tangents exceed doubles
    # and the normals came back (0, 0, 0) without a word
    s = surfaces.nurbs_sphere(radius=radius)
    u, v = np.array([0.3, 0.7, 0.55]), np.array([0.3, 0.1, 0.8])
    p = s.evaluate(u, v) / radius
    radial = p / np.linalg.norm(p, axis=1, keepdims=True)
    n = s.normal(u, v)
    np.testing.assert_allclose(np.abs(np.einsum("ij,ij->i", n, radial)), 1.0, rtol=0, atol=1e-12)


@pytest.mark.parametrize("lam", [[[np.nan, 0.5, 0.5]], [[0.5, 0.5, 0.5]], [[0.2, 0.3, 0.5], [1.0, 0.0, 0.5]]])
def test_barycentric_coordinates_must_be_finite_and_sum_to_1(lam):
    # lam[:, 0] was never read: these answered the point at (s, t) = (lam1, lam2) silently
    tri = surfaces.BezierTriangle([[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    with pytest.raises(ValueError, match=r"lam\[\d\] = .*summing to 1"):
        tri.evaluate_barycentric(lam)
    # the linear triangle's point is lam . corners (closed form)
    np.testing.assert_allclose(tri.evaluate_barycentric([[0.2, 0.3, 0.5]]), [[0.3, 0.5, 0.0]],
                               atol=1e-15)


# --- yes/no arguments --------------------------------------------------------------------------

SQUARE = [[0.0, 0], [1, 0], [1, 1], [0, 1]]


@pytest.mark.parametrize("bad", [float("nan"), np.float32("nan"), 1.5, 2**40, "no", None])
@pytest.mark.parametrize("call", [
    lambda c: lisse.subdivide_curve(SQUARE, "chaikin", 1, closed=c),
    lambda c: lisse.curve_limit_points(SQUARE, closed=c),
    lambda c: surfaces.BSplineSurface(np.zeros((3, 3, 3)), [0, 0, 0, 1, 1, 1], [0, 0, 0, 1, 1, 1],
                                      2, 2, closed_u=c),
    lambda c: surfaces.tessellate(surfaces.nurbs_sphere(), 4, 4, triangles=c),
    lambda c: surfaces.tessellate_quadtree(surfaces.nurbs_sphere(), 1e-2, max_depth=4,
                                           conforming=c),
], ids=["subdivide_curve", "curve_limit_points", "BSplineSurface", "tessellate", "quadtree"])
def test_yes_no_arguments_refuse_what_is_not_true_or_false(call, bad):
    # bool(x) made NaN, 1.5, 2**40 and even "no" silently True (a closed curve: another answer)
    with pytest.raises(ValueError, match=r"(closed|closed_u|triangles|conforming): expected True or False"):
        call(bad)


def test_yes_no_arguments_take_numpy_booleans_and_0_1():
    # closed Chaikin of the unit square, one step: the 1/4, 3/4 points of each edge (closed form)
    expected = [[0.25, 0], [0.75, 0], [1, 0.25], [1, 0.75], [0.75, 1], [0.25, 1], [0, 0.75], [0, 0.25]]
    for yes in (True, np.bool_(True), 1):
        out = lisse.subdivide_curve(SQUARE, "chaikin", 1, closed=yes)
        np.testing.assert_allclose(np.roll(out, -int(np.argmin(np.abs(out - [0.25, 0]).sum(1))), 0),
                                   expected, atol=1e-15)


def test_one_point_for_a_curve_closest_point_is_named_as_such():
    # [x, y] read as two 1-D points: "expected (K, 2) for a 2-D curve, got (2, 1)", a shape the
    # caller never gave
    with pytest.raises(ValueError, match=r"got shape \(2,\) \(one point is \[\[x, y, \.\.\.\]\]\)"):
        curves.Bezier([[0, 0], [1, 2], [2, 0]]).closest_point([1.0, 1.0])
    # and [[x, y]] is answered: (1, 1) is the curve's point at t = 1/2 (P0/4 + P1/2 + P2/4)
    res = curves.Bezier([[0, 0], [1, 2], [2, 0]]).closest_point([[1.0, 1.0]])
    np.testing.assert_allclose(res.distance, [0.0], atol=1e-15)


def test_a_bezier_derivative_beyond_doubles_is_an_overflow_error():
    # C'(t) = P1 - P0 = 2e308 for the segment from -1e308 to 1e308: the hodograph's control
    # point overflowed and the refusal named control_points, which the caller's are not
    seg = curves.Bezier([[-1e308, 0.0], [1e308, 0.0]])
    with pytest.raises(OverflowError, match="hodograph: the order-1 derivative"):
        seg.derivative([0.5])
    np.testing.assert_allclose(curves.Bezier([[-1e307, 0.0], [1e307, 0.0]]).derivative([0.5]),
                               [[2e307, 0.0]], rtol=1e-15)


@pytest.mark.parametrize("value", [np.array([1, 2]), np.array(1), 1.0, "1", None, True])
def test_evaluate_derivatives_takes_an_integer_0_1_or_2(value):
    # an array raised numpy's "truth value of an array ... is ambiguous"; 1.0 passed as 1
    surf = lisse.SubdivisionSurface(lisse.shapes.cube())
    with pytest.raises(ValueError, match=r"^derivatives: expected 0, 1 or 2, got "):
        surf.evaluate([0], [[0.5, 0.5]], value)
    assert surf.evaluate([0], [[0.5, 0.5]], np.int64(1)).du.shape == (1, 3)

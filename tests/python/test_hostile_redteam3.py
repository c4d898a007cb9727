"""Issue 13, third red-team pass: hostile arguments the earlier passes and the sweeps
(fuzz/api_sweep.py replaces one argument at a time) did not reach. Each test gives the input that
crashed, hung, blew up, answered wrongly or raised in a foreign wording before, and asserts
lisse's own error (or the right answer, from a closed form computed here). The hang and
allocation cases run in a worker process with a 1 GB address-space margin and a timeout, so
that a regression fails instead of stopping the suite."""
from __future__ import annotations

import pickle
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import lisse
from lisse import curves, implicit, surfaces

WORKER = """
import resource, sys
import numpy as np, lisse
from lisse import curves, surfaces
def vm():
    for line in open("/proc/self/status"):
        if line.startswith("VmSize"):
            return int(line.split()[1]) * 1024
limit = vm() + (1 << 30)
resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
try:
{body}
    print("RESULT ok")
except BaseException as e:
    print("RESULT", type(e).__name__, str(e))
"""


def in_worker(body, timeout=30):
    """(exception type name or 'ok', message) of `body` run in a fresh interpreter, 1 GB
    above its imports; a crash or a hang fails the test."""
    code = WORKER.format(body=textwrap.indent(textwrap.dedent(body), "    "))
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=timeout)
    lines = [l for l in p.stdout.splitlines() if l.startswith("RESULT")]
    assert p.returncode == 0 and lines, (p.returncode, p.stderr[-2000:])
    kind, _, msg = lines[-1][len("RESULT "):].partition(" ")
    return kind, msg


BSP = ([[0, 0], [1, 2], [2, 0], [3, 1]], [0, 0, 0, 0.5, 1, 1, 1], 2)


# ---- hangs and blow-ups ----------------------------------------------------------------------

def test_insert_knot_times_near_2_31_is_refused_not_looped():
    """multiplicity + times wrapped past INT_MAX, the check passed and 2^31 insertions ran
    (a hang, then memory); now the multiplicity check refuses it."""
    kind, msg = in_worker("""
        c = curves.BSpline(*%r)
        c.insert_knot(0.5, 2**31 - 1)
    """ % (BSP,))
    assert kind == "ValueError" and "would exceed the degree 2" in msg, (kind, msg)


def test_elevate_times_near_2_31_is_refused_not_looped():
    """degree + times wrapped past INT_MAX, the check passed and 2^31 elevations ran (past 10 s);
    now refused by the degree bound, which still admits degree 48."""
    kind, msg = in_worker("""
        assert curves.Bezier([[0, 0], [1, 1]]).elevate(47).degree == 48
        curves.Bezier([[0, 0], [1, 1]]).elevate(2**31 - 1)
    """)
    assert kind == "ValueError" and msg == "elevate: the degree would exceed 48", (kind, msg)


@pytest.mark.parametrize("call, word", [
    ("curves.BSpline([[0, 0], [1, 1], [2, 0]], [0, 0, 0, 1, 1, 1], 2, [1, 2, 1])"
     ".derivative([0.5], order=10**6)", "order = 1000000"),
    ("surfaces.BSplineSurface(np.zeros((3, 3, 3)), [0, 0, 0, 1, 1, 1], [0, 0, 0, 1, 1, 1], 2, 2,"
     " weights=np.ones((3, 3))).derivative([0.5], [0.5], du=1000, dv=1000)", "du = 1000"),
])
def test_rational_derivative_orders_are_bounded(call, word):
    """A rational curve's order-10^6 derivative was a bare std::bad_alloc after 2 s; a NURBS
    surface's (1000, 1000) partial ran past 10 s (O(du^2 dv^2) per point)."""
    kind, msg = in_worker(call)
    assert kind == "ValueError" and word in msg and "up to order 48" in msg, (kind, msg)


@pytest.mark.parametrize("order", [3, 2**31 - 1])
def test_polynomial_derivatives_beyond_the_degree_are_zero(order):
    """order 2**31 - 1 raised "cannot create std::vector larger than max_size()" (curve),
    std::bad_alloc (surface, basis); past the degree every derivative is 0."""
    kind, msg = in_worker(f"""
        c = curves.BSpline(*{BSP!r})
        assert (c.derivative([0.1, 0.5, 0.9], order={order}) == 0).all()
        s = surfaces.BSplineSurface(np.ones((3, 3, 3)), [0, 0, 0, 1, 1, 1], [0, 0, 0, 1, 1, 1], 2, 2)
        assert (s.derivative([0.5], [0.5], du={order}) == 0).all()
        v, spans = curves.bspline_basis([0, 0, 0, 1, 1, 1], 2, [0.5], order={order})
        assert (v == 0).all() and spans.tolist() == [2]
    """)
    assert kind == "ok", (kind, msg)


# ---- silent wrong answers --------------------------------------------------------------------

@pytest.mark.parametrize("n", [100, 2000])
def test_high_degree_bezier_evaluates_without_overflow(n):
    """The Bernstein sum met C(n, i) = inf times an underflowed power beyond degree ~1030:
    NaN at every t. Reference: P_i = (i/n, (i/n)^2) gives (t, t^2 + t (1 - t) / n)."""
    i = np.arange(n + 1) / n
    c = curves.Bezier(np.c_[i, i * i])
    t = np.array([0.0, 0.3, 0.5, 0.97, 1.0])
    expected = np.c_[t, t * t + t * (1 - t) / n]
    for method in ("bernstein", "de-casteljau"):
        np.testing.assert_allclose(c.evaluate(t, method=method), expected, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("make", [
    lambda w: curves.Bezier([[0, 0], [1, 1]], weights=w),
    lambda w: curves.BSpline([[0, 0], [1, 1]], [0, 0, 1, 1], 1, weights=w),
])
def test_tiny_equal_weights_are_the_polynomial_curve(make):
    """Weights 1e-320 (positive, finite, accepted) were projected as x * (1 / w), and 1 / w
    overflows: NaN. Equal weights give the polynomial curve, here the line (t, t)."""
    t = np.array([0.0, 0.25, 0.5, 1.0])
    np.testing.assert_allclose(make([1e-320, 1e-320]).evaluate(t), np.c_[t, t], atol=1e-15)


@pytest.mark.parametrize("knots, word", [
    ([0, 0, 0, 5e-324, 1, 1, 1], "differ by 4.94"),
    ([-1e308, -1e308, -1e308, 0, 1e308, 1e308, 1e308], "overflows a double"),
])
def test_knots_beyond_double_precision_are_refused(knots, word):
    """A denormal knot gap (1 / gap = inf) evaluated to NaN at t = 0; a knot range beyond
    doubles was accepted. Both are refused naming the knots."""
    with pytest.raises(ValueError, match="^knots") as e:
        curves.BSpline(BSP[0], knots, 2)
    assert word in str(e.value)


def test_surface_domain_whose_width_overflows_is_refused():
    """A 4 x 4 grid over u in [-1e308, 1e308] (u1 - u0 = inf) came back as 10 vertices and 12
    faces of NaN parameters instead of 25 and 16."""
    class Plane:
        domain_u, domain_v = (-1e308, 1e308), (0.0, 1.0)

        def evaluate(self, u, v):
            return np.c_[u, v, 0 * u]

    for tess in (lambda s: surfaces.tessellate(s, 4, 4),
                 lambda s: surfaces.tessellate_48(s, 1e-3)):
        with pytest.raises(ValueError, match="^domain_u: .*width"):
            tess(Plane())


def test_implicit_surface_box_whose_width_overflows_is_refused():
    """The unit sphere in [-1e308, 1e308] x [-1, 1]^2 came back as an empty mesh (every grid
    point NaN); implicit.curve already refused such a box, surface now does too."""
    f = implicit.Function("x^2 + y^2 + z^2 - 1", "xyz")
    with pytest.raises(ValueError, match="^box: the width of axis 0"):
        implicit.surface(f, (-1e308, 1e308, -1, 1, -1, 1), resolution=8)


def test_bisect_that_does_not_converge_says_so():
    """200 halvings of [-1e308, 1e308] leave a bracket 1e248 wide, whose midpoint was returned
    as the root of x - 0.3 (6.2e247). Now a ValueError; with enough halvings, the root."""
    with pytest.raises(ValueError, match="^bisect: the bracket .* max_iterations = 200"):
        implicit.bisect(lambda x: x - 0.3, -1e308, 1e308)
    assert abs(implicit.bisect(lambda x: x - 0.3, -1e308, 1e308, max_iterations=2000) - 0.3) < 1e-11
    with pytest.raises(ValueError, match="^f: NaN at x = 0.5"):
        implicit.bisect(lambda x: np.nan if 0.1 < x < 0.9 else x - 0.5, 0.0, 1.0)
    with pytest.raises(ValueError, match="^max_iterations: expected an integer"):
        implicit.bisect(lambda x: x - 0.3, 0.0, 1.0, max_iterations="x")


def test_hodograph_order_is_checked():
    """hodograph(-1) returned the curve itself as its derivative; 1.5 raised Python's "'float'
    object cannot be interpreted as an integer"."""
    c = curves.Bezier([[0, 0], [1, 2], [2, 0]])
    for bad in (-1, 1.5, "x"):
        with pytest.raises(ValueError, match="^order: expected an integer"):
            c.hodograph(bad)


# ---- lisse's words, not Python's or numpy's --------------------------------------------------

def test_scalar_arguments_of_curves_and_surfaces_are_named():
    c = curves.BSpline(*BSP)
    for bad in ("x", None, np.array([0.5, 0.6])):  # were "could not convert string to float"
        with pytest.raises(ValueError, match="^u: expected a real number"):
            c.insert_knot(bad)
    for bad in (np.nan, "x"):  # were "cannot convert float NaN to integer", "invalid literal"
        with pytest.raises(ValueError, match="^seed: expected an integer"):
            c.sample_adaptive(1e-3, seed=bad)
    with pytest.raises(ValueError, match="^radius: expected a real number"):
        surfaces.nurbs_sphere(radius="x")  # was "'>' not supported between 'str' and 'int'"
    for bad in (-3, 1.5, "x"):  # -3 was accepted for 1 point ((-2)(-1)/2 = 1), 1.5 for 4
        with pytest.raises(ValueError, match="^degree: expected an integer"):
            surfaces.BezierTriangle([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 1]], degree=bad)
    with pytest.raises(ValueError, match="^domain: expected finite a < b"):
        curves.uniform_knots(5, 3, domain=(1, 0))  # was a knot vector running backwards
    with pytest.raises(ValueError, match="^domain: expected a numeric array"):
        curves.uniform_knots(5, 3, domain=("a", 0))


def test_surface_helpers_name_their_arguments():
    s = surfaces.nurbs_sphere()
    with pytest.raises(ValueError, match="^nu: expected an integer"):
        s.grid(-5, 3)  # was numpy's "Number of samples, -4, must be non-negative."
    with pytest.raises(MemoryError, match="^nu, nv: a 1000000 x 1000000 grid"):
        s.grid(10**6, 10**6)  # was numpy's "Unable to allocate 7.28 TiB"
    with pytest.raises(MemoryError, match="^samples: "):
        surfaces.continuity(s, s, samples=10**9)
    with pytest.raises(ValueError, match="^samples: expected an integer"):
        surfaces.continuity(s, s, samples=-1)
    line3 = curves.Bezier([[0, 0, 0], [1, 0, 0]])
    line2 = curves.Bezier([[0, 1], [1, 1]])
    with pytest.raises(ValueError, match="^RuledSurface: .* got 3 and 2"):
        surfaces.RuledSurface(line3, line2)  # was "operands could not be broadcast" later
    with pytest.raises(ValueError, match="^interval: expected a numeric array"):
        surfaces.RevolutionSurface(lambda z: 1 + 0 * z, interval=("a", 1))
    with pytest.raises(ValueError, match="^interval: expected finite z0 < z1"):
        surfaces.RevolutionSurface(lambda z: 1 + 0 * z, interval=(np.nan, 1))


# ---- objects that travel ---------------------------------------------------------------------

def test_intersections_unpickle_with_their_overlaps():
    """pickle.dumps of an Intersections worked but loads raised "__new__() missing 3 required
    positional arguments" (tuple's own reduce passed the 3 items, not the overlaps)."""
    a = curves.Bezier([[0, 0], [2, 2]])
    b = curves.Bezier([[1, 1], [3, 3]])  # overlaps a on s in [0.5, 1], t in [0, 0.5]
    x = curves.intersect(a, b)
    y = pickle.loads(pickle.dumps(x))
    assert type(y) is curves.Intersections and len(x.overlaps) == 1
    np.testing.assert_allclose(x.overlaps, [[0.5, 1.0, 0.0, 0.5]], atol=1e-9)
    np.testing.assert_array_equal(y.overlaps, x.overlaps)
    for u, v in zip(x, y):
        np.testing.assert_array_equal(u, v)


def test_python_dash_m_lisse_is_the_command():
    """`python -m lisse` said "No module named lisse.__main__"."""
    p = subprocess.run([sys.executable, "-m", "lisse", "--version"], capture_output=True,
                       text=True, timeout=60)
    assert p.returncode == 0 and p.stdout.strip() == f"lisse {lisse.__version__}"


def test_curve_schemes_refuse_overflow_and_name_their_numbers():
    """four-point's 9/16 (a + b) of points near 1e308 came back as inf without a word;
    ratio="x" said "could not convert string to float", tension=None a TypeError."""
    p = np.full((4, 2), 1e308) * [[1], [-1], [1], [-1]]
    with pytest.raises(ValueError, match="^points: subdivide_curve overflows"):
        lisse.subdivide_curve(p, "four-point", 2)
    with pytest.raises(ValueError, match="^points: limit_points overflows"):
        lisse.curve_limit_points(np.full((4, 2), 1e308) * [[1], [-1], [1], [-1]])
    q = np.random.default_rng(1).random((4, 2))
    with pytest.raises(ValueError, match="^ratio: expected a real number"):
        lisse.subdivide_curve(q, "de-rham", 2, ratio="x")
    with pytest.raises(ValueError, match="^tension: expected a real number"):
        lisse.subdivide_curve(q, "four-point", 2, tension=None)
    # the check costs nothing on ordinary points: Chaikin's first step, by hand
    r = lisse.subdivide_curve([[0.0, 0], [4, 0], [4, 4]], "chaikin", 1)
    np.testing.assert_allclose(r, [[0, 0], [1, 0], [3, 0], [4, 1], [4, 3], [4, 4]])


def test_more_curve_arguments_are_named():
    """Each raised Python's or numpy's words before (shown beside it), or classified NaN knots."""
    c = curves.BSpline(*BSP)
    with pytest.raises(ValueError, match="^degree: expected an integer"):
        curves.BSpline.periodic([[0, 0], [1, 0], [1, 1], [0, 1]], "x")  # "can only concatenate"
    with pytest.raises(ValueError, match="^lengths: expected 2 numbers"):
        curves.geometric_hermite([0, 0], [1, 0], [1, 1], [0, 1], lengths=(1,))  # "not enough values"
    with pytest.raises(ValueError, match="^lengths: expected a numeric array"):
        curves.geometric_hermite([0, 0], [1, 0], [1, 1], [0, 1], lengths="ab")  # UFuncTypeError
    with pytest.raises(ValueError, match="^tolerance: expected a real number"):
        curves.continuity(c, c, tolerance="x")  # "can't multiply sequence by non-int"
    with pytest.raises(ValueError, match="^degree: a degree-10 knot vector has at least 22"):
        curves.knot_vector_kind([0, 0, 0, 1, 1, 1], 10)  # "index 10 is out of bounds"
    with pytest.raises(ValueError, match=r"^knots\[3\] = nan is not finite"):
        curves.knot_vector_kind([0, 0, 0, np.nan, 1, 1, 1], 2)  # was {'clamped', 'non-uniform'}
    assert curves.knot_vector_kind([0, 0, 0, 0.5, 1, 1, 1], 2) == {"clamped", "uniform"}


@pytest.mark.parametrize("swap", [False, True])
def test_a_curve_folding_back_along_a_line_is_two_overlaps(swap):
    """a(s) = 2 s (1 - s) (1, 1) runs up the line b(t) = t (1, 1) to b(0.5) and back. Before:
    a against b gave one overlap (0, 1, 0, 0), as if all of a lay at b(0); b against a one
    intersection point (s = 0.43). Closed form: s in [0, 1/2] is t = 2 s (1 - s) in [0, 1/2],
    s in [1/2, 1] runs back from 1/2 to 0."""
    fold = curves.Bezier([[0, 0], [1, 1], [0, 0]])
    line = curves.Bezier([[0, 0], [1, 1]])
    x = curves.intersect(line, fold) if swap else curves.intersect(fold, line)
    rows = x.overlaps[:, [2, 3, 0, 1]] if swap else x.overlaps  # (fold's s, line's t)
    rows = np.array(sorted(rows.tolist(), key=lambda r: (r[0] + r[1], r[2] + r[3])))
    expected = [[0, 0.5, 0, 0.5], [0.5, 1, 0.5, 0]]
    if swap:  # each line stretch, with the fold running up or back along it
        expected = [[0, 0.5, 0, 0.5], [1, 0.5, 0, 0.5]]
    np.testing.assert_allclose(rows, expected, atol=1e-6)
    assert len(x.s) == 0  # the points inside the overlaps are not repeated


@pytest.mark.parametrize("argv, words", [
    # an option of the other kind was ignored: a 64^3 surface for --depth 3
    (["x^2+y^2+z^2-1", "--box", "-1", "1", "-1", "1", "-1", "1", "--depth", "3"],
     "--depth: applies to a curve (4 box numbers); a surface takes --resolution"),
    (["x^2+y^2-1", "--box", "-1", "1", "-1", "1", "--resolution", "5"],
     "--resolution: applies to a surface (6 box numbers); a curve takes --depth"),
    # the wrong extension was found only after the work (the curve traced, then refused)
    (["x^2+y^2-1", "--box", "-1", "1", "-1", "1", "--depth", "16", "--method", "uniform"],
     "output: a curve is written as .svg or .obj"),
    (["x^2+y^2+z^2-1", "--box", "-1", "1", "-1", "1", "-1", "1", "--resolution", "100000"],
     "output: a surface is written as .obj, .off, .ply or .stl, got "),
])
def test_implicit_command_refuses_before_the_work(tmp_path, capsys, argv, words):
    from lisse.cli import main
    out = tmp_path / ("c.ply" if words.startswith("output: a curve") else
                      "c.svg" if words.startswith("output: a surface") else "c.obj")
    assert main(["implicit", *argv, "-o", str(out)]) == 1
    err = [l for l in capsys.readouterr().err.splitlines() if l.strip()]
    assert err == [f"lisse implicit: error: {words}" + (repr(str(out)) if words.endswith("got ")
                                                        else "")], err
    assert not out.exists()


@pytest.mark.parametrize("w", [1e4, 3e7, 1e8, 1e12, 1e50, 1e100])
def test_a_heavy_middle_weight_keeps_both_crossings(w):
    """The conic (0, 0), (1, 1), (2, 0) with middle weight w meets y = 1/2 twice. From w = 3e7
    one crossing was dropped (one ulp of s moved the point by more than the tolerance), from
    1e8 both (the flat piece's chord seed sat at t = 1/2 where the crossing is at t ~ 1/w).
    Closed form: y(s) = 1/2 where s (1 - s) = 1 / (2 w + 2)."""
    c = curves.Bezier([[0, 0], [1, 1], [2, 0]], weights=[1, w, 1])
    x = curves.intersect(c, curves.Bezier([[0, 0.5], [2, 0.5]]))
    u = 1 / (2 * w + 2)
    s0 = 2 * u / (1 + np.sqrt(1 - 4 * u))  # (1 - sqrt(1 - 4u)) / 2 without the cancellation
    np.testing.assert_allclose(x.s, [s0, 1 - s0], rtol=1e-6)
    np.testing.assert_allclose(c.evaluate(x.s), x.points, atol=1e-9)
    # y = 1/2 to within what one ulp of s moves the point where the curve runs at speed ~w
    # (near s = 1 an ulp is 1.1e-16); near s = 0 the parameters resolve it fully
    assert abs(x.points[0, 1] - 0.5) < 1e-9
    assert abs(x.points[1, 1] - 0.5) < max(1e-9, 8 * 2.2e-16 * w)


def test_shape_sizes_are_checked():
    """cube(0) was 8 vertices at the origin, cube(-1) inside out, grid(size=inf) a NaN error
    naming a vertex, torus(major="x") numpy's words; creased_cube([1, 2, 3]) repeated the three
    values over the 12 edges (np.resize)."""
    from lisse import shapes
    for call, name in [(lambda v: shapes.cube(v), "size"), (lambda v: shapes.grid(2, 2, v), "size"),
                       (lambda v: shapes.icosahedron(v), "radius"),
                       (lambda v: shapes.torus(8, 8, major=v), "major"),
                       (lambda v: shapes.torus(8, 8, minor=v), "minor")]:
        for bad in (0.0, -1.0, np.inf, np.nan):
            with pytest.raises(ValueError, match=f"^{name}: expected a finite number > 0"):
                call(bad)
        with pytest.raises(ValueError, match=f"^{name}: expected a real number"):
            call("x")
    with pytest.raises(ValueError, match=r"^sharpness: expected a number or 12 values"):
        shapes.creased_cube([1.0, 2.0, 3.0])
    s = np.arange(12.0)
    np.testing.assert_array_equal(shapes.creased_cube(s).edge_sharpness, s)
    np.testing.assert_allclose(np.ptp(np.asarray(shapes.cube(2.0).points), axis=0), [2, 2, 2])


PLY_HEAD = ("ply\nformat ascii 1.0\nelement vertex 3\n{vertex}element face 1\n"
            "property list uchar {index} vertex_indices\nend_header\n")
XYZ = "property float x\nproperty float y\nproperty float z\n"


@pytest.mark.parametrize("vertex, index, body, words", [
    # a vertex line of 6 numbers and a missing line read as a valid mesh of other vertices
    (XYZ, "int", "0 0 0\n1 0 0 0 1 0\n3 0 1 2\n",
     ":11: 3 value(s) left over on the line (one element per line) (vertex 1 of 3)"),
    # 300 for a `char` was read as 300 (the binary encoding cannot hold it)
    ("property char x\nproperty float y\nproperty float z\n", "int", "300 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
     ":10: integer '300' out of the range of its type char (vertex 0 of 3)"),
    # a repeated property: the last x silently won
    ("property float x\nproperty float x\nproperty float y\nproperty float z\n", "int",
     "0 5 0 0\n1 5 0 0\n0 5 1 0\n3 0 1 2\n", ":5: property 'x' repeated in element 'vertex'"),
    # a fractional index was "out of range"
    (XYZ, "float", "0 0 0\n1 0 0\n0 1 0\n3 0 1 2.5\n",
     ":13: vertex index 2.5 is not an integer (face 0 of 1)"),
])
def test_ascii_ply_elements_are_read_as_written(tmp_path, vertex, index, body, words):
    path = tmp_path / "m.ply"
    path.write_text(PLY_HEAD.format(vertex=vertex, index=index) + body)
    with pytest.raises(OSError) as e:
        lisse.read(str(path))
    assert str(e.value) == str(path) + words


def test_ascii_ply_still_reads_what_it_wrote(tmp_path):
    m = lisse.shapes.cube(2.0)
    lisse.write(str(tmp_path / "c.ply"), m)
    r = lisse.read(str(tmp_path / "c.ply"))
    np.testing.assert_array_equal(r.points, m.points)
    np.testing.assert_array_equal(r.face_vertices, m.face_vertices)


@pytest.mark.parametrize("tag", ["crease 2/1/0 1 2 -5", "corner 1/1/0 0 -1"])
def test_negative_obj_tag_sharpness_names_its_line(tmp_path, tag):
    """was "m.obj: crease 0: edge (1, 2): sharpness must be ..." (a ValueError, no line)"""
    path = tmp_path / "m.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\nt " + tag + "\n")
    with pytest.raises(OSError, match=r"m\.obj:7: tag '(crease|corner)': sharpness -[15] must be >= 0$"):
        lisse.read(str(path))


@pytest.mark.parametrize("backend", ["lisse", "opensubdiv"])
def test_closest_point_on_a_cage_far_from_unit_size(backend):
    """A cube of side 1e100 (or 1e308) queried at its centre crashed (SIGSEGV in
    limit::closestPoints: squared sizes beyond doubles); one of side 1e-300 answered distance
    0. The limit surface scales with its cage, so each distance / s is the unit cube's
    (computed here at s = 1)."""
    kind, msg = in_worker(f"""
        cube = lisse.shapes.cube()
        P, F = np.asarray(cube.points), np.asarray(cube.faces)
        d1 = lisse.SubdivisionSurface(cube, backend={backend!r}).closest_point([[0, 0, 0]])[3][0]
        for s in (1e20, 1e100, 1e200, 1e308, 1e-150, 1e-300):
            r = lisse.SubdivisionSurface(lisse.Mesh(P * s, F), backend={backend!r}).closest_point([[0, 0, 0]])
            assert abs(r[3][0] / s - d1) < 1e-12 * d1, (s, r[3][0] / s, d1)
            assert abs(np.linalg.norm(r[2][0] / s) - r[3][0] / s) <= 1e-12 * d1, (s, r)
    """, timeout=120)
    assert kind == "ok", (kind, msg)


def test_expression_literals_that_underflow_are_refused():
    """'1e-600' was read as 0 (x^2 + y^2 - 1e-600 traced the point 0, not a circle); literals
    that are 0 and denormal ones still read as written."""
    with pytest.raises(ValueError, match="number '1e-600' underflows to 0 in double precision"):
        implicit.Function("x^2 + y^2 - 1e-600", "xy")
    f = implicit.Function("x + 0e-999 + 0.000e5 + 1e-310", "xy")
    assert f([[1.0, 0.0]])[0] == 1.0 + 1e-310


def test_parametric_deviation_of_a_huge_sphere_is_its_scaled_deviation():
    """The deviation of a radius-1e300 sphere's tessellation was inf (glm::distance squared
    its 1e300 components); the surface and the mesh scale together, so it is 1e300 times the
    unit sphere's (computed here)."""
    def deviation(r):
        s = surfaces.nurbs_sphere(radius=r)
        return surfaces.parametric_deviation(s, *surfaces.tessellate(s, 8, 8, return_uv=True))
    unit = deviation(1.0)
    assert 0 < unit < 1
    assert deviation(1e300) / 1e300 == pytest.approx(unit, rel=1e-12)


@pytest.mark.parametrize("d, at, cmd", [("m 1e308 0 l 1e308 0", 11, "l"),
                                         ("M 1.5e308 0 h 1e308", 13, "h"),
                                         ("M 0 0 C 1e308 0 -1.5e308 0 1.5e308 0 S 1e308 0 1e308 0",
                                          38, "S")])
def test_svg_points_that_add_up_past_doubles_are_refused_where_made(d, at, cmd):
    """Relative coordinates and reflected controls summed to inf were parsed into a path
    through inf, refused later as "control_points: values must be finite" with no position."""
    from lisse import svg
    with pytest.raises(ValueError, match=f"at position {at}: a point of '{cmd}' lies beyond"):
        svg.parse_path(d)
    p = svg.parse_path("m 1 2 l 3 4 h 5 v 6")  # relative data as before: (1,2) (4,6) (9,6) (9,12)
    pts = np.vstack([s.control_points[-1:] for sp in p.subpaths for s in sp.segments])
    np.testing.assert_array_equal(pts, [[4, 6], [9, 6], [9, 12]])


def test_interpolate_says_when_it_lowers_the_degree():
    """degree=10 through 5 points silently gave a degree-4 curve; now a RuntimeWarning says so
    (and the curve still passes through the points)."""
    Q = np.array([[0.0, 0], [1, 2], [2, 1], [3, 3], [4, 0]])
    with pytest.warns(RuntimeWarning, match="5 points take a degree of at most 4; using 4, not 10"):
        c, u = curves.BSpline.interpolate(Q, degree=10)
    assert c.degree == 4
    np.testing.assert_allclose(c.evaluate(u), Q, atol=1e-12)

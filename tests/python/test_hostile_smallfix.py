"""Five defects of the last hostile-input review, each failing here before its fix: Ctrl-C
stopped a lisse call in a program that ignores SIGINT; pxr's UnicodeDecodeError leaked onto
stderr beside lisse's own error; point_in_polygon read any even-sized array as points; the curve
schemes ignored a degree (ratio, tension) they do not take; the limit normals of a cage near
1e308 were recovered only in Python (the kernels had none)."""
from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import lisse
from lisse import _lisse, implicit, schemes

try:
    import pxr  # noqa: F401
    HAVE_USD = True
except ImportError:
    HAVE_USD = False
needs_usd = pytest.mark.skipif(not HAVE_USD, reason="usd-core (pxr) is not installed")


# ---- 1. SIGINT ignored stays ignored -----------------------------------------------------------

# The child sends itself SIGINT from inside a long call (its first progress report before the
# end: the call is surely running, with lisse's scope in place), first with SIGINT ignored,
# then, to show the signal does reach such a call, with Python's default handler.
_IGNORED = textwrap.dedent(r"""
    import json, os, signal, time
    import numpy as np
    import lisse
    surface = lisse.SubdivisionSurface(lisse.shapes.torus(32, 32))
    # (closest points: about 1 s and a report every 0.1 s; a tessellation of 0.1 s, its base
    # kept from the first call, ended before its first report on a quiet machine)
    queries = np.random.default_rng(0).uniform(-2, 2, (100000, 3))
    expected = surface.closest_point(queries)
    def run():
        sent = []
        def report(done, total):
            if done < total and not sent:
                sent.append(done)
                os.kill(os.getpid(), signal.SIGINT)
        try:
            answer = surface.closest_point(queries, progress=report)
            time.sleep(0.2)                     # (a late Ctrl-C would be raised by now)
            same = all(np.array_equal(a, b) for a, b in zip(answer, expected))
            return {"sent": bool(sent), "same": bool(same)}
        except KeyboardInterrupt:
            return {"sent": bool(sent), "interrupted": True}
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    ignored = run()
    signal.signal(signal.SIGINT, signal.default_int_handler)
    print(json.dumps({"ignored": ignored, "default": run()}))
""")


def test_ctrl_c_is_ignored_by_a_program_that_ignores_it():
    out = subprocess.run([sys.executable, "-c", _IGNORED], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    r = json.loads(out.stdout.strip().splitlines()[-1])
    # SIG_IGN: the call ran to its end with the answer of an undisturbed call
    assert r["ignored"] == {"sent": True, "same": True}, r
    # the same signal at the same point with a handler: KeyboardInterrupt (the test can fail)
    assert r["default"] == {"sent": True, "interrupted": True}, r


# ---- 2. pxr's own UnicodeDecodeError kept off stderr -------------------------------------------

_CUBE = ('    int[] faceVertexCounts = [4, 4, 4, 4, 4, 4]\n'
         '    int[] faceVertexIndices = [0, 2, 3, 1, 4, 5, 7, 6, 0, 1, 5, 4, 2, 6, 7, 3, 0, 4, 6, 2, '
         '1, 3, 7, 5]\n'
         '    point3f[] points = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0), (0, 0, 1), (1, 0, 1), '
         '(0, 1, 1), (1, 1, 1)]\n')


@needs_usd
@pytest.mark.parametrize("line, name", [
    ('token interpolateBoundary = "\\xff"', "interpolateBoundary"),
    ('uniform token orientation = "a\\xfeb"', "orientation"),
    ('uniform token subdivisionScheme = "\\xc3"', "subdivisionScheme"),
])
def test_usd_text_that_is_not_utf8_is_one_error_and_nothing_on_stderr(tmp_path, capfd, line, name):
    path = tmp_path / "bad.usda"
    # (the usda escape \xff makes the token's byte 0xff, which is not UTF-8)
    path.write_text(f'#usda 1.0\n\ndef Mesh "mesh" {{\n{_CUBE}    {line}\n}}\n')
    capfd.readouterr()
    with pytest.raises(ValueError) as e:
        lisse.read(str(path))
    out, err = capfd.readouterr()
    assert err == "" and out == ""
    message = str(e.value)
    assert message.startswith(f"{path}:/mesh: {name}: its value cannot be read"), message
    assert "not UTF-8" in message and "UnicodeDecodeError" in message, message
    with pytest.raises(ValueError, match=name):
        list(lisse.usd.meshes(str(path)))
    assert capfd.readouterr() == ("", "")


# ---- 3. point_in_polygon takes (2,) or (m, 2) points only --------------------------------------

SQUARE = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]


@pytest.mark.parametrize("shape", [(3, 4), (8,), (4,), (2, 2, 2), (4, 1), (1, 4), (2, 3)])
def test_point_in_polygon_refuses_points_of_any_other_shape(shape):
    # (3, 4) was read as 6 points, (8,) as 4, without a word
    pts = np.full(shape, 0.5)
    with pytest.raises(ValueError, match=rf"^points: expected shape \(m, 2\) or \(2,\), got "
                                         rf"{__import__('re').escape(str(shape))}$"):
        implicit.point_in_polygon(SQUARE, pts)


@pytest.mark.parametrize("shape", [(8,), (4, 3), (2, 4, 2), (2, 2)])
def test_point_in_polygon_refuses_a_polygon_of_another_shape(shape):
    with pytest.raises(ValueError, match=rf"^polygon: expected \(n >= 3, 2\), got shape "
                                         rf"{__import__('re').escape(str(shape))}$"):
        implicit.point_in_polygon(np.zeros(shape), [[0.5, 0.5]])


def test_point_in_polygon_takes_one_point_or_rows_of_points():
    # the unit square: inside iff 0 < x < 1 and 0 < y < 1 (closed form, off the boundary)
    rng = np.random.default_rng(3)
    pts = rng.uniform(-0.5, 1.5, size=(200, 2))
    pts = pts[np.abs(pts - np.round(pts)).min(axis=1) > 1e-6]
    inside = ((pts > 0) & (pts < 1)).all(axis=1)
    np.testing.assert_array_equal(implicit.point_in_polygon(SQUARE, pts), inside)
    for p, want in zip(pts[:10], inside[:10]):
        got = implicit.point_in_polygon(SQUARE, p)           # (2,): one point
        assert got.shape == (1,) and bool(got[0]) == want
    assert implicit.point_in_polygon(SQUARE, np.zeros((0, 2))).shape == (0,)


# ---- 4. the curve schemes refuse a degree (ratio, tension) they do not take --------------------

POLY = np.array([[0.0, 0.0], [2.0, -0.5], [3.0, 1.0], [2.2, 2.4], [1.0, 1.6], [-0.4, 2.2]])


@pytest.mark.parametrize("scheme, degree, words", [
    ("chaikin", 3, "chaikin is of degree 2, got 3"),
    ("chaikin", 5, "chaikin is of degree 2, got 5"),
    ("cubic-bspline", 2, "cubic-bspline is of degree 3, got 2"),
    ("cubic-bspline", 4, "cubic-bspline is of degree 3, got 4"),
    ("four-point", 3, "four-point has no degree"),
    ("de-rham", 3, "de-rham is of degree 2, got 3"),       # (at its ratio 1/4: chaikin)
])
@pytest.mark.parametrize("call", ["subdivide_curve", "curve_limit_points"])
def test_a_degree_the_scheme_is_not_of_is_refused(scheme, degree, words, call):
    with pytest.raises(ValueError, match=rf"^degree: {words}"):
        if call == "subdivide_curve":
            lisse.subdivide_curve(POLY, scheme, 1, closed=True, degree=degree)
        else:
            lisse.curve_limit_points(POLY, scheme, closed=True, degree=degree)


def test_de_rham_away_from_a_quarter_has_no_degree():
    with pytest.raises(ValueError, match=r"^degree: de-rham has no degree"):
        lisse.subdivide_curve(POLY, "de-rham", 1, closed=True, ratio=0.1, degree=2)


@pytest.mark.parametrize("scheme, kwargs, words", [
    ("chaikin", {"ratio": 0.3}, "ratio: only de-rham takes a ratio, not chaikin"),
    ("four-point", {"ratio": 0.25}, "ratio: only de-rham takes a ratio, not four-point"),
    ("cubic-bspline", {"tension": 0.1}, "tension: only four-point takes a tension, not cubic-bspline"),
    ("de-rham", {"tension": 1 / 16}, "tension: only four-point takes a tension, not de-rham"),
])
def test_a_ratio_or_tension_the_scheme_does_not_take_is_refused(scheme, kwargs, words):
    with pytest.raises(ValueError, match=rf"^{words}"):
        lisse.subdivide_curve(POLY, scheme, 1, closed=True, **kwargs)
    if "ratio" in kwargs:
        with pytest.raises(ValueError, match=rf"^{words}"):
            lisse.curve_limit_points(POLY, scheme, closed=True, **kwargs)


def test_the_schemes_own_degree_is_accepted_and_means_the_scheme():
    p, n = POLY, len(POLY)
    nxt, prv = np.roll(p, -1, axis=0), np.roll(p, 1, axis=0)
    # closed forms: one Chaikin step cuts each edge at 1/4 and 3/4; the closed quadratic
    # B-spline's limit points are the edge midpoints, the cubic's (p[i-1] + 4 p[i] + p[i+1]) / 6
    chaikin = np.empty((2 * n, 2))
    chaikin[0::2], chaikin[1::2] = 0.75 * p + 0.25 * nxt, 0.25 * p + 0.75 * nxt
    for degree in ({}, {"degree": 2}):
        np.testing.assert_allclose(lisse.subdivide_curve(p, "chaikin", 1, closed=True, **degree),
                                   chaikin, rtol=0, atol=1e-15)
        np.testing.assert_allclose(lisse.curve_limit_points(p, "chaikin", closed=True, **degree),
                                   0.5 * (p + nxt), rtol=0, atol=1e-15)
        np.testing.assert_allclose(lisse.curve_limit_points(p, "de-rham", closed=True, **degree),
                                   0.5 * (p + nxt), rtol=0, atol=1e-15)
    for degree in ({}, {"degree": 3}):
        np.testing.assert_allclose(lisse.curve_limit_points(p, "cubic-bspline", closed=True, **degree),
                                   (prv + 4 * p + nxt) / 6, rtol=0, atol=1e-15)
    # lane-riesenfeld takes any degree: 1 is the midpoint insertion
    lin = lisse.subdivide_curve(p, "lane-riesenfeld", 1, closed=True, degree=1)
    np.testing.assert_allclose(lin[1::2], 0.5 * (p + nxt), rtol=0, atol=1e-15)
    # four-point interpolates: its limit points are the points
    np.testing.assert_array_equal(lisse.curve_limit_points(p, "four-point", closed=True), p)


def test_the_schemes_defaults_show_in_the_signature():
    import inspect
    for f in (schemes.subdivide_curve, schemes.limit_points):
        params = inspect.signature(f).parameters
        assert repr(params["degree"].default) == "<the scheme's own>", params
        assert repr(params["ratio"].default) == "<the scheme's own>", params


def test_sqrt3_first_step_is_for_sqrt3_only():
    ico = lisse.shapes.icosahedron()
    with pytest.raises(ValueError, match=r"^sqrt3_first_step: only sqrt3 takes it, not loop-warren"):
        schemes.subdivide(ico, "loop-warren", 1, sqrt3_first_step=1)
    # 0 (its default) is accepted by every scheme; sqrt3 takes any step: 20 -> 60 triangles
    assert schemes.subdivide(ico, "loop-warren", 1, sqrt3_first_step=0).n_faces == 80
    assert schemes.subdivide(ico, "sqrt3", 1, sqrt3_first_step=1).n_faces == 60


# ---- 5. the limit normals of a cage near 1e308, from the kernels -------------------------------

def _scaled(cage, largest=None, exponent=None):
    """cage with its largest coordinate `largest`, or multiplied by 2^exponent (exact)."""
    m = cage.copy()
    p = np.asarray(cage.points)
    m.points = np.ldexp(p, exponent) if exponent is not None else p / np.abs(p).max() * largest
    return m


def _unit(du, dv, exponent=-900):
    # numpy's cross product of the reference tangents, brought near 1 first (an exact power of
    # two: the cage / 2^64 still has tangents near 1e289, whose cross product overflows)
    n = np.cross(np.ldexp(du, exponent), np.ldexp(dv, exponent))
    return n / np.linalg.norm(n, axis=1, keepdims=True)


@pytest.mark.parametrize("backend", ["lisse", "opensubdiv"])
@pytest.mark.parametrize("size", [1e308, 1.5e308])
def test_limit_normals_of_a_cage_near_the_largest_double(backend, size):
    cube = lisse.shapes.creased_cube(1.5)
    huge = _scaled(cube, size)
    small = _scaled(huge, exponent=-64)   # exact: the normals are the same surface's
    faces = np.array([0, 1, 2, 3, 4, 5, 0], dtype=np.int32)
    uv = np.array([[0.5, 0.5], [0.1, 0.2], [0.0, 0.0], [1.0, 0.3], [0.7, 0.9], [0.25, 0.0],
                   [1.0, 1.0]])
    surf = lisse.SubdivisionSurface(huge, backend=backend)
    ref_surf = lisse.SubdivisionSurface(small, backend=backend)
    opts = surf._options()
    # the kernels' own normals (the C++ contract: they had none, and the tangents are inf);
    # level 2: the creases (1.5) have decayed, so both backends' limits are exact
    p, du, dv, normals = _lisse.limit.limit_points(huge, level=2, backend=backend, **opts)
    assert not np.isfinite(du).all()            # the premise: tangents beyond doubles
    # the reference: OpenSubdiv's tangents of the cage / 2^64, crossed in numpy
    ref = _unit(*_lisse.limit.limit_points(small, level=2, backend="opensubdiv", **opts)[1:3])
    np.testing.assert_allclose(normals, ref, rtol=0, atol=1e-12)
    e = _lisse.limit.evaluate(huge, faces, uv, derivatives=1, backend=backend, **opts)
    assert not np.isfinite(e[1]).all()
    ref_e = _unit(*_lisse.limit.evaluate(small, faces, uv, derivatives=1, backend="opensubdiv",
                                         **opts)[1:3])
    # (Bfr approximates the limit at extraordinary corners, (0, 0) and (1, 1) here: 1e-11 off)
    np.testing.assert_allclose(e[6], ref_e, rtol=0, atol=1e-10)
    # and through the public API (vertex_limits, evaluate, tessellate): finite, unit, and the
    # normals of the cage / 2^64
    v = surf.vertex_limits(2).normals
    np.testing.assert_allclose(v, ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(v, ref_surf.vertex_limits(2).normals, rtol=0, atol=1e-12)
    n = surf.evaluate(faces, uv, derivatives=1).normals
    np.testing.assert_allclose(n, ref_e, rtol=0, atol=1e-10)
    np.testing.assert_allclose(n, ref_surf.evaluate(faces, uv, derivatives=1).normals,
                               rtol=0, atol=1e-12)
    (_, nt), (_, nts) = surf.tessellate(4), ref_surf.tessellate(4)
    assert np.isfinite(nt).all()
    np.testing.assert_allclose(np.linalg.norm(nt, axis=1), 1.0, rtol=0, atol=1e-14)
    np.testing.assert_allclose(nt, nts, rtol=0, atol=1e-12)


@pytest.mark.parametrize("backend", ["lisse", "opensubdiv"])
def test_limit_normals_of_a_unit_cage_are_numpys_cross_product(backend):
    cube = lisse.shapes.creased_cube(1.5)
    faces, uv = np.array([0, 1, 2, 3]), np.array([[0.5, 0.5], [0.1, 0.2], [0.0, 0.0], [1.0, 0.3]])
    surf = lisse.SubdivisionSurface(cube, backend=backend)
    r = surf.evaluate(faces, uv, derivatives=1)
    np.testing.assert_allclose(r.normals, _unit(r.du, r.dv, 0),
                               rtol=0, atol=1e-15)
    v = surf.vertex_limits(1)
    np.testing.assert_allclose(v.normals, _unit(v.du, v.dv, 0),
                               rtol=0, atol=1e-15)

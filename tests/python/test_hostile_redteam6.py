"""Red-team pass 6 (issue 13): hostile inputs the earlier passes (test_hostile*.py,
fuzz/api_sweep.py, fuzz/cli_sweep.py, fuzz/hostile_battery.py) did not reach. Each test failed
before its fix. References are closed forms or brute force computed here; the wall-clock bounds
are the hostile tests' generous "< 5 s" (the inputs took minutes before)."""
from __future__ import annotations

import time

import numpy as np
import pytest

import lisse
from lisse import curves, surfaces, svg
from test_hostile_redteam5_api import run_isolated  # a fresh interpreter capped at 4 GB


def ngon(n, wave=0.1):
    """One n-gon around the unit circle, lifted by wave * sin(3 a) (not flat)."""
    a = np.arange(n) * 2 * np.pi / n
    pts = np.c_[np.cos(a), np.sin(a), wave * np.sin(3 * a)]
    return lisse.Mesh(pts, [np.arange(n)]), pts


# --- one face of many sides (a file under 1 MB holds a 100,000-gon) ----------------------------

def test_four_eight_of_a_100000_gon_is_linear_and_its_closed_form():
    # The twin search scanned every outgoing corner of a corner's far vertex: the centre of the
    # n-gon's fan (valence n) made it n^2, minutes for this face. One level of 4-8 on an n-gon,
    # by the scheme's rules: a centre at the centroid (relaxed by its n neighbours, which
    # average to it), boundary vertices by the cubic B-spline rule 3/4 v + 1/8 (neighbours),
    # boundary midpoints; 2n triangles.
    n = 100_000
    m, p = ngon(n)
    t = time.perf_counter()
    r = lisse.subdivide(m, "four-eight", 1)
    assert time.perf_counter() - t < 5
    assert r.n_faces == 2 * n
    q = np.asarray(r.points)
    np.testing.assert_allclose(q[:n], 0.75 * p + 0.125 * (np.roll(p, 1, 0) + np.roll(p, -1, 0)),
                               atol=1e-15)
    rest = np.vstack([p.mean(axis=0), 0.5 * (p + np.roll(p, -1, 0))])
    np.testing.assert_allclose(np.sort(q[n:], axis=0), np.sort(rest, axis=0), atol=1e-12)


def test_doo_sabin_of_a_big_polygon_is_its_dense_mask():
    # Every face size up to the largest had its n weights (n cosines each) made, present or
    # not: 1.3e8 cosines for one 16,000-gon (5 s), and the mask itself is n^2 terms. Reference:
    # the dense mask a_0 = (n + 5) / 4n, a_j = (3 + 2 cos(2 pi j / n)) / 4n (CGAL's), in numpy.
    n = 3000
    m, p = ngon(n)
    j = np.arange(n)
    a = (3 + 2 * np.cos(2 * np.pi * j / n)) / (4 * n)
    a[0] = (n + 5) / (4 * n)
    W = a[(j[None, :] - j[:, None]) % n]  # row k: a_{(m - k) mod n} for vertex m
    np.testing.assert_allclose(np.asarray(lisse.subdivide(m, "doo-sabin", 1).points), W @ p,
                               atol=1e-14)
    big, _ = ngon(100_000)
    t = time.perf_counter()
    assert lisse.subdivide(big, "doo-sabin", 2).n_faces == 1
    assert time.perf_counter() - t < 5


def test_a_doo_sabin_plan_of_a_big_polygon_is_refused_by_the_memory_limit():
    # A plan's matrix holds the n-gon's n^2 entries (19 GB for a 40,000-gon), beyond the
    # estimate: it was allocated (std::bad_alloc under this 4 GB cap) instead of refused.
    out = run_isolated("""
        import numpy as np, lisse
        n = 40_000
        a = np.arange(n) * 2 * np.pi / n
        m = lisse.Mesh(np.c_[np.cos(a), np.sin(a), 0 * a], [np.arange(n)])
        try:
            lisse.SubdivisionPlan(m, "doo-sabin", 1, max_memory=10**9)
        except lisse.MemoryLimitError as e:
            print("refused:", e)
    """)
    assert "refused: subdividing 1 faces 1 levels (doo-sabin)" in out.stdout


# --- callback surfaces ---------------------------------------------------------------------------

class _NanBeyondHalf:
    domain_u = (0.0, 1.0)
    domain_v = (0.0, 1.0)

    def evaluate(self, u, v):
        return np.c_[u, v, np.where(u > 0.5, np.nan, u * v)]


@pytest.mark.parametrize("tessellate", [
    lambda s: surfaces.tessellate(s, 4, 4),
    lambda s: surfaces.tessellate_quadtree(s, 1e-3),
    lambda s: surfaces.tessellate_48(s, 1e-3),
])
def test_a_surface_that_answers_nan_is_refused_not_meshed(tessellate):
    # The tessellators made a Mesh of NaN vertices (one the Mesh constructor refuses); a
    # RevolutionSurface of sqrt(z - 0.5) below its zero did the same.
    with pytest.raises(ValueError, match=r"surface.evaluate\(u, v\): a non-finite value \(nan\) "
                                         r"at \(u, v\) = \((0\.[5-9]|1\.0)"):
        tessellate(_NanBeyondHalf())
    with pytest.raises(ValueError, match="non-finite"), np.errstate(invalid="ignore"):
        tessellate(surfaces.RevolutionSurface(lambda z: np.sqrt(z - 0.5), interval=(0, 1)))


def test_surfaces_without_a_domain_or_of_scalar_values_are_named():
    class NoDomain:
        def evaluate(self, u, v):
            return np.c_[u, v, u]

    class Scalar(_NanBeyondHalf):
        def evaluate(self, u, v):
            return 1.0

    with pytest.raises(ValueError, match="surface: expected domain_u and domain_v"):
        surfaces.tessellate(NoDomain())  # AttributeError before
    with pytest.raises(ValueError, match=r"expected an \(N, d\) array"):
        surfaces.tessellate(Scalar())  # IndexError: tuple index out of range
    with pytest.raises(ValueError, match=r"expected an \(N, d\) array"):
        surfaces.tessellate_triangle(Scalar())  # the same, by its own path


def _coons():
    a = curves.Bezier([[0, 0, 0], [1, 0, 0]])
    b = curves.Bezier([[0, 1, 0], [1, 1, 1]])
    left = curves.Bezier([[0, 0, 0], [0, 1, 0]])
    right = curves.Bezier([[1, 0, 0], [1, 1, 1]])
    return a, b, left, right


@pytest.mark.parametrize("du, dv", [(-1, 1), (0.5, 0.5), ("1", 0), (1, None)])
def test_derivative_orders_of_a_generic_surface_are_checked(du, dv):
    # (-1, 1) and (0.5, 0.5) answered the mixed derivative d2S/dudv, "1" a Python TypeError
    s = surfaces.CoonsPatch(*_coons())
    with pytest.raises(ValueError, match="du|dv"):
        s.derivative(0.5, 0.5, du, dv)


def test_the_mixed_derivative_of_a_coons_patch_is_still_its_closed_form():
    # S(u, v) = (u, v, u v) here: d2S/dudv = (0, 0, 1)
    s = surfaces.CoonsPatch(*_coons())
    np.testing.assert_allclose(s.derivative(0.3, 0.6, 1, 1), [0, 0, 1], atol=1e-6)


def test_coons_tolerance_must_be_a_number():
    a, b, left, right = _coons()
    off = curves.Bezier([[5, 0, 0], [0, 1, 0]])  # its start is no corner of the others
    with pytest.raises(ValueError, match="tolerance"):
        surfaces.CoonsPatch(a, b, off, right, tolerance=np.nan)  # NaN let the corners through
    with pytest.raises(ValueError, match="tolerance"):
        surfaces.CoonsPatch(a, b, left, right, tolerance="x")  # numpy's "can't multiply"


@pytest.mark.parametrize("profile", [
    curves.Bezier([[1, 0, 5], [1, 1, 5]]),  # its third coordinate was dropped
    curves.Bezier([[1], [2]]),              # an IndexError at the first evaluation
])
def test_a_revolution_profile_is_a_curve_in_the_rz_plane(profile):
    with pytest.raises(ValueError, match=r"profile: expected a curve in the \(r, z\) plane"):
        surfaces.RevolutionSurface(profile)


def test_surface_continuity_names_what_is_no_surface_and_a_nan_tolerance():
    s = surfaces.nurbs_sphere()
    with pytest.raises(TypeError, match="a: expected a lisse.surfaces surface"):
        surfaces.continuity(1, s)  # AttributeError before
    with pytest.raises(ValueError, match="tolerance"):
        surfaces.continuity(s, s, tolerance=np.nan)  # every level "none" before


def test_parametric_deviation_refuses_parameters_off_the_domain():
    # uv = 5 on the sphere's unit square answered a deviation of 2.0, measured off the surface
    s = surfaces.nurbs_sphere()
    m, uv = surfaces.tessellate(s, 4, 4, return_uv=True)
    assert np.isfinite(surfaces.parametric_deviation(s, m, uv))  # its own uv: measured
    uv[3] = 5.0
    with pytest.raises(ValueError, match=r"uv\[3\] = \[5.0, 5.0\]: outside the surface's domain"):
        surfaces.parametric_deviation(s, m, uv)


def test_face_varying_values_must_be_finite():
    # Mesh.set_uv refuses them; refine_face_varying and evaluate_face_varying answered NaN
    cube = lisse.shapes.cube()
    v = np.random.default_rng(0).random((24, 2))
    v[3] = np.nan
    with pytest.raises(ValueError, match="values: row 3 is not finite"):
        lisse.refine_face_varying(cube, v, np.arange(24))
    with pytest.raises(ValueError, match="values: row 3 is not finite"):
        lisse.SubdivisionSurface(cube).evaluate_face_varying([0], [[0.5, 0.5]], v, np.arange(24))


def test_bezier_triangles_are_held_to_the_kernels_degree():
    # de Casteljau on a triangle is degree^3 / 6 per point: degree 300 took minutes to
    # tessellate at the default n = 16
    n = curves.MAX_DEGREE + 1
    with pytest.raises(ValueError, match="degree"):
        surfaces.BezierTriangle(np.zeros(((n + 1) * (n + 2) // 2, 3)))


# --- curves --------------------------------------------------------------------------------------

def test_bezier_evaluation_and_split_of_a_huge_degree_are_refused():
    # Beyond degree 64 both are de Casteljau's degree^2 steps per point: one split or one
    # evaluation of degree 200,000 (a 3 MB array) took minutes.
    n = 200_000
    i = np.arange(n + 1) / n
    c = curves.Bezier(np.c_[i, i * i])
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="split: degree 200000 is above 10000"):
        c.split(0.5)
    for method in ("bernstein", "de-casteljau"):
        with pytest.raises(ValueError, match="evaluate: degree 200000 is above 10000"):
            c.evaluate([0.5], method=method)
    with pytest.raises(ValueError, match="evaluate: degree 199999 is above"):  # its hodograph
        c.derivative(0.5)
    assert time.perf_counter() - t0 < 5
    # up to the bound: P_i = (i/n, (i/n)^2) is (t, t^2 + t (1 - t) / n)
    n = curves.MAX_DE_CASTELJAU_DEGREE
    i = np.arange(n + 1) / n
    t = np.array([0.0, 0.3, 1.0])
    np.testing.assert_allclose(curves.Bezier(np.c_[i, i * i]).evaluate(t),
                               np.c_[t, t * t + t * (1 - t) / n], rtol=1e-10, atol=1e-15)


def test_a_high_order_hodograph_stops_at_its_overflow_or_its_zeros():
    # Each order was a pass over the points, on long after they overflowed: 4 s for order
    # 40,000 of degree 50,000.
    n = 50_000
    t0 = time.perf_counter()
    with pytest.raises(OverflowError, match="order-40000"):
        curves.Bezier(np.random.default_rng(0).random((n + 1, 2))).hodograph(40_000)
    # a line of degree n (control points i (1, 2), exact): its first hodograph is n (1, 2)
    # everywhere, the higher ones zero, of degree n - order
    line = curves.Bezier(np.c_[np.arange(n + 1), 2 * np.arange(n + 1)])
    h = line.hodograph(40_000)
    assert time.perf_counter() - t0 < 5
    assert h.degree == n - 40_000 and not h.control_points.any()
    np.testing.assert_array_equal(line.hodograph(1).control_points, [[n, 2 * n]] * n)


def test_a_polynomial_beyond_doubles_is_an_overflow_error():
    # 1 + 2 t + 3 t^2 at t = 1e200 came back inf
    with pytest.raises(OverflowError, match=r"poly_evaluate: the value at t\[1\]"):
        curves.poly_evaluate([1, 2, 3], [1.0, 1e200])
    np.testing.assert_allclose(curves.poly_evaluate([1, 2, 3], [2.0]), [[17.0]])


def test_curve_continuity_checks_its_tolerance_and_dimensions():
    a = curves.Bezier([[0, 0], [1, 1]])
    b = curves.Bezier([[1, 1], [2, 2]])
    with pytest.raises(ValueError, match="tolerance"):
        curves.continuity(a, b, np.nan)  # "none" for C2-joined lines before
    with pytest.raises(ValueError, match="different dimensions"):
        curves.continuity(a, curves.Bezier([[1, 1, 1], [2, 2, 2]]))  # numpy's broadcast words
    # any iterable of segments (a generator had "no len()"); two lines in a row join C2
    assert curves.continuity_report(x for x in (a, b)) == curves.continuity_report([a, b])
    assert curves.continuity(a, b)["level"] == "C2"
    # walked once, not copied: a list() of a huge zero-stride view's rows took 1.3 GB before its
    # first row was found to be no curve
    huge = np.broadcast_to(np.ones(3), (10**8, 3))
    t0 = time.perf_counter()
    with pytest.raises(TypeError, match="a: expected a lisse.curves"):
        curves.continuity_report(huge)
    assert time.perf_counter() - t0 < 1


@pytest.mark.parametrize("scale", [1e307, 1e-300])
def test_interpolation_through_points_near_the_ends_of_the_double_range(scale):
    # The chord lengths' squares overflowed ("t[1] = -nan is NaN", naming a t the caller never
    # gave) or vanished ("consecutive points coincide" for distinct points). The parameters
    # are scale-free: those of the unit points, and the curve passes through the points.
    unit = np.array([[0.0, 0], [1, 0], [-1, 1], [0.5, -1.75]])
    c, u = curves.BSpline.interpolate(unit * scale, 2)
    np.testing.assert_allclose(u, curves.BSpline.interpolate(unit, 2)[1], rtol=1e-14)
    np.testing.assert_allclose(c.evaluate(u) / scale, unit, rtol=1e-12, atol=1e-12)
    c, u = curves.BSpline.interpolate([[0, 0], [1.7e308, 0], [-1.7e308, 0.5]], 1)
    np.testing.assert_allclose(u, [0, 1.7 / (1.7 + 3.4), 1], rtol=1e-14)


# --- SVG paths built or edited as objects ------------------------------------------------------

def test_write_path_refuses_a_segment_that_is_no_bezier():
    # A BSpline segment was written as the cubic Bézier of its control points ("C1 1 2 0 1 1"):
    # another curve than the one in the path.
    p = svg.parse_path("M0 0 L1 1")
    p.subpaths[0].segments[0] = curves.BSpline([[0, 0], [1, 1], [2, 0], [1, 1]],
                                               [0, 0, 0, .5, 1, 1, 1], 2)
    with pytest.raises(ValueError, match="segment 0 is a lisse.curves.BSpline, not a lisse.curves"):
        svg.write_path(p)
    p.subpaths[0].segments[0] = "hello"  # AttributeError before
    with pytest.raises(ValueError, match="segment 0 is a str"):
        svg.flatten_path(p, 1e-3)
    with pytest.raises(ValueError, match="subpath 0 is a int, not a lisse.svg.Subpath"):
        svg.write_path(svg.Path([1]))
    with pytest.raises(ValueError, match="start"):
        svg.Subpath("ab")  # numpy's "could not convert string to float"
    # the pieces of a B-spline are Bézier segments, written as they are
    pieces = curves.BSpline([[0, 0], [1, 1], [2, 0], [1, 1]], [0, 0, 0, .5, 1, 1, 1], 2).to_bezier()
    sub = svg.Subpath(pieces[0].control_points[0])
    sub.segments = pieces
    back = svg.parse_path(svg.write_path(svg.Path([sub]))).subpaths[0].segments
    for x, y in zip(back, pieces):
        np.testing.assert_array_equal(x.control_points, y.control_points)


# --- meshes, shapes, conversions ---------------------------------------------------------------

@pytest.mark.parametrize("tag", ["boundary", "crease_method", "triangle_rule",
                                 "fvar_interpolation", "scheme"])
def test_tag_setters_name_a_value_that_is_no_word(tag):
    m = lisse.shapes.cube()
    with pytest.raises(TypeError, match=f"{tag}: expected a word") as info:
        setattr(m, tag, 5)  # nanobind's "incompatible function arguments" before
    assert "incompatible" not in str(info.value)
    with pytest.raises(ValueError, match=f"{tag}: unknown value"):
        setattr(m, tag, "\udcff")  # RuntimeError std::bad_cast (found by the pass-6 sweep)
    setattr(m, tag, None)
    assert getattr(m, tag) is None


@pytest.mark.parametrize("name, words", [("points", "points"),
                                         ("edge_sharpness", "edge_sharpness"),
                                         ("vertex_sharpness", "vertex_sharpness"),
                                         ("holes", "holes")])
def test_array_setters_name_none(name, words):
    # the setters refused None as nanobind ("incompatible function arguments"), found by the
    # pass-6 sweep cases (fuzz/api_sweep.py "mesh.holes=" ...)
    with pytest.raises(ValueError, match=words) as info:
        setattr(lisse.shapes.cube(), name, None)
    assert "incompatible" not in str(info.value)


@pytest.mark.parametrize("item, value, words", [
    (5, "abc", "Mesh state: an item is not of the type"),  # RuntimeError std::bad_cast before
    (7, np.full(6, 7, np.uint8), "holes: face 0 has 7"),   # held as is, shown as True
])
def test_a_hand_made_mesh_state_is_refused_in_lisses_words(item, value, words):
    state = list(lisse.shapes.cube().__getstate__())
    state[item] = value
    m = lisse.Mesh.__new__(lisse.Mesh)
    with pytest.raises(ValueError, match=words):
        m.__setstate__(tuple(state))


def test_revolution_profiles_and_ring_sharpness_are_checked():
    prof = [[1, 0], [1, 1], [1, 2]]
    # a negative radius turned its rings inside out; no profile at all met numpy's words
    for bad, words in [([[-1, 0], [-1, 1]], r"profile\[0\]: radius -1\.0 is negative"),
                       (np.zeros((0, 2)), "profile: expected")]:
        with pytest.raises(ValueError, match=words):
            lisse.shapes.revolution(bad)
    for bad, words in [([1, 2, 3, 4, 5, 6], "expected 3 values"),  # cut to 3 before
                       ([1], "expected 3 values"),                  # the rest left smooth
                       ([[1, 2], [3, 4]], "expected 3 values"),     # raveled
                       ([np.nan, 2, 3], r"ring_sharpness\[0\] = nan"),  # dropped
                       ([1, -3, 2], r"ring_sharpness\[1\] = -3")]:      # dropped
        with pytest.raises(ValueError, match=words):
            lisse.shapes.revolution(prof, 8, ring_sharpness=bad)
    m = lisse.shapes.revolution(prof, 8, ring_sharpness=[0, 2.5, 0])
    assert sorted(np.unique(m.edge_sharpness)) == [0, 2.5]
    assert (np.asarray(m.edge_sharpness) == 2.5).sum() == 8  # the ring at z = 1
    with pytest.raises(ValueError, match="crease_ring"):
        lisse.shapes.torus(8, 8, crease_ring=np.nan)  # no crease, silently, before


def test_conversions_refuse_what_they_cannot_read():
    import pyvista as pv  # a test dependency (third_party/requirements.txt)
    strips = pv.Sphere().strip()  # its triangles as strips: read as a mesh of no faces before
    with pytest.raises(ValueError, match="triangle strips"):
        lisse.from_pyvista(strips)
    assert lisse.from_pyvista(strips.triangulate()).n_faces == strips.triangulate().n_cells
    with pytest.raises(TypeError, match="tm: expected a trimesh.Trimesh"):
        lisse.from_trimesh(None)  # AttributeError before


def test_the_level_matrices_of_a_plan_of_no_levels():
    plan = lisse.SubdivisionPlan(lisse.shapes.cube(), levels=0)
    with pytest.raises(ValueError, match="a plan of 0 levels has no level matrices"):
        plan.matrix(0)  # "expected an integer 0..-1, got 0" before
    np.testing.assert_array_equal(plan.matrix().toarray(), np.eye(8))  # no levels: identity


def test_bisect_names_a_callable_that_does_not_answer_one_number():
    from lisse import implicit
    for f in (lambda t: np.full((1, 2), np.nan), lambda t: "x", lambda t: np.array([t - 0.3])):
        with pytest.raises(TypeError, match=r"f: expected one number from f\(0.0\)"):
            implicit.bisect(f, 0.0, 1.0)  # numpy's "only 0-dimensional arrays ..." before
    assert implicit.bisect(lambda t: np.float64(t - 0.3), 0.0, 1.0) == pytest.approx(0.3, abs=1e-12)


def test_a_deeply_nested_degree_is_named_not_a_recursion_error():
    deep = 0
    for _ in range(5000):
        deep = [deep]
    with pytest.raises(ValueError, match=r"degree: expected an integer 1\.\.15, got \[\[\["):
        lisse.curve_limit_points(np.random.default_rng(0).random((5, 2)), "chaikin", degree=deep)


@pytest.mark.parametrize("n", [101, 1000])
def test_a_long_curve_against_itself_is_one_overlap_quickly(n):
    # quadratic B-splines of random points: 101 ran past 120 s (a million seeds along the
    # diagonal, each compared with every kept one), 1,000 about 17 s after that was fixed (a
    # closest-point table of the whole curve made per stretch); the answer is the whole domain
    knots = np.r_[0, 0, np.arange(n), n - 1, n - 1]
    c = curves.BSpline(np.random.default_rng(0).random((n + 1, 2)), knots, 2)
    t0 = time.process_time()
    r = c.intersect(c)
    assert time.process_time() - t0 < 5  # a hang guard (CPU seconds): 0.01 and 0.5 s here
    np.testing.assert_allclose(r.overlaps, [[0, n - 1, 0, n - 1]], atol=1e-9)
    assert len(r.s) == 0  # (isolated points inside an overlap are not repeated)

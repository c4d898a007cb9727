"""Issue 13, fourth red-team pass: inputs the earlier passes (test_hostile*.py) did not reach.
Each test gives the input that crashed, answered wrongly or silently, or raised in a foreign
wording before, and asserts lisse's own error or the right answer (from a closed form or an
exact scaling computed here)."""
from __future__ import annotations

import copy
import pickle
import re
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import lisse
from lisse import implicit


def _cube_times(e):
    """lisse.shapes.cube() (side 1) with its points multiplied by 2^e (exact)."""
    cube = lisse.shapes.cube()
    return lisse.Mesh(np.ldexp(np.asarray(cube.points), e), np.asarray(cube.faces))


# ---- files -----------------------------------------------------------------------------------

@pytest.mark.parametrize("tag, words", [
    ("crease 2/1/0 0 3 1", "crease': no edge joins vertices 0 and 3"),
    ("crease 2/1/0 1 1 2", "crease': no edge joins vertices 1 and 1"),
])
def test_obj_crease_that_is_no_edge_names_its_line(tmp_path, tag, words):
    """was "m.obj: crease 0: no edge joins ..." (a ValueError, no line), while the OBJ reader's
    other errors are OSErrors naming file and line"""
    path = tmp_path / "m.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 1\nf 1 2 3\nt " + tag + "\n")
    with pytest.raises(OSError) as e:
        lisse.read(str(path))
    assert str(e.value) == f"{path}:6: tag '{words}"


# ---- the limit near the ends of the double range ---------------------------------------------

@pytest.mark.parametrize("backend", ["lisse", "opensubdiv"])
def test_normals_of_a_cage_near_1e308_are_the_unit_cages(backend):
    """A cube of corners (+-1.5e308, ...) has tangents beyond doubles (inf, as documented), and
    its normals were NaN; the limit scales with its cage and the normals not at all, so they are
    the unit cube's."""
    faces, uv = [0, 1, 3, 5, 2], [[0.5, 0.5], [0.1, 0.2], [0.0, 0.0], [1.0, 0.3], [0.7, 0.9]]
    unit = lisse.SubdivisionSurface(lisse.shapes.cube(), backend=backend)
    cube = lisse.shapes.cube()
    huge = lisse.SubdivisionSurface(lisse.Mesh(np.sign(cube.points) * 1.5e308, cube.faces),
                                    backend=backend)
    r = huge.evaluate(faces, uv, derivatives=1)
    assert not np.isfinite(r.du).all()  # the premise: tangents beyond doubles
    np.testing.assert_allclose(r.normals, unit.evaluate(faces, uv, derivatives=1).normals,
                               atol=1e-14)
    v = huge.vertex_limits()
    assert not np.isfinite(v.du).all()
    np.testing.assert_allclose(v.normals, unit.vertex_limits().normals, atol=1e-14)
    np.testing.assert_allclose(v.positions / 1.5e308 * 0.5, unit.vertex_limits().positions, rtol=1e-14)


def test_surface_points_still_pickle():
    cube = lisse.shapes.cube()
    r = lisse.SubdivisionSurface(lisse.Mesh(np.sign(cube.points) * 1.5e308, cube.faces)).evaluate([0], [[0.3, 0.4]], 1)
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(r)).normals, r.normals)


@pytest.mark.parametrize("backend", ["lisse", "opensubdiv"])
def test_closest_point_to_queries_near_a_cage_near_1e200(backend):
    """A query beside a cage of side 1e200 was refused ("a coordinate beyond 1e150"): the bound
    was absolute. The limit scales with its cage: each answer / s is the unit cube's."""
    q = np.array([[3.0, 0.1, 0.2], [0.1, 0.2, 0.3], [-0.4, 2.0, 7.0]])
    unit = lisse.SubdivisionSurface(lisse.shapes.cube(), backend=backend).closest_point(q)
    s = 2.0**664  # 1.2e200, a power of two: the scaling is exact
    big = lisse.SubdivisionSurface(_cube_times(664), backend=backend).closest_point(q * s)
    np.testing.assert_array_equal(big[0], unit[0])
    np.testing.assert_allclose(big[2] / s, unit[2], rtol=0, atol=1e-12)
    np.testing.assert_allclose(big[3] / s, unit[3], rtol=1e-12)


def test_closest_point_refuses_only_queries_too_far_for_the_cages_units():
    """The refusal is relative to the cage (1e150 times its largest coordinate), in lisse's
    words; a query 1e140 away from a unit cube is answered: its distance is |q| to double
    precision (the cube is 1e-140 of it)."""
    s = lisse.SubdivisionSurface(lisse.shapes.cube())
    with pytest.raises(ValueError, match=r"^points: row 1 lies beyond 1e150 times the cage's "
                                         r"largest coordinate"):
        s.closest_point([[0, 0, 0], [0, 1e151, 0]])
    d = s.closest_point([[0, 0, 1e140]])[3]
    assert d[0] == pytest.approx(1e140, rel=1e-15)
    tiny = lisse.SubdivisionSurface(_cube_times(-1000))
    with pytest.raises(ValueError, match="beyond 1e150 times"):
        tiny.closest_point([[1e-100, 0, 0]])


# ---- pickling and copying --------------------------------------------------------------------

def test_subdivision_plans_pickle_and_copy():
    """pickle, copy.copy and copy.deepcopy of a SubdivisionPlan raised "cannot pickle 'Plan'
    object"; the copy refines as the plan does."""
    cube = lisse.shapes.cube()
    plan = lisse.SubdivisionPlan(cube, levels=2, boundary="edge-only", progress=lambda d, t: None)
    values = np.arange(24.0).reshape(8, 3)
    for other in (pickle.loads(pickle.dumps(plan)), copy.copy(plan), copy.deepcopy(plan)):
        assert other.levels == 2 and other.options == plan.options
        np.testing.assert_array_equal(other.refine(values), plan.refine(values))


# ---- implicit solids -------------------------------------------------------------------------

@pytest.mark.parametrize("make, words", [
    (lambda: implicit.sphere(radius=-1.0), "radius: expected a number > 0, got -1.0"),
    (lambda: implicit.cylinder(radius=0), "radius: expected a number > 0, got 0.0"),
    (lambda: implicit.capsule(radius=-0.5), "radius: expected a number > 0, got -0.5"),
    (lambda: implicit.cone(slope=-2), "slope: expected a number > 0, got -2.0"),
    (lambda: implicit.torus(-1.0, 0.3), "major: expected a number > 0, got -1.0"),
    (lambda: implicit.torus(1.0, -0.3), "minor: expected a number > 0, got -0.3"),
    (lambda: implicit.box((0, 0, 0), (1, -1, 1)), "lo, hi: axis 1 has lo 0.0 >= hi -1.0"),
    (lambda: implicit.plane((0, 0, 0)), "normal: expected a non-zero vector"),
])
def test_solids_of_meaningless_sizes_are_refused(make, words):
    """Each was a Function whose zero set is empty (or everything, or a constant): no signed
    distance, and no word said so."""
    with pytest.raises(ValueError, match="^" + words.replace("(", r"\(").replace(")", r"\)")):
        make()


@pytest.mark.parametrize("make, name", [
    (lambda: implicit.sphere(radius="a"), "radius"),
    (lambda: implicit.sphere(radius=None), "radius"),
    (lambda: implicit.torus(1.0, [0.3]), "minor"),
    (lambda: implicit.plane(offset="x"), "offset"),
    (lambda: implicit.smooth_union(implicit.sphere(), implicit.box(), "k"), "k"),
])
def test_solid_parameters_that_are_not_numbers_are_named(make, name):
    """were float()'s words ("could not convert string to float: 'a'", a TypeError for None)"""
    with pytest.raises(ValueError, match=f"^{name}: expected a"):
        make()


def test_solids_of_positive_sizes_are_signed_distances():
    # closed forms: the distance from (2, 0, 0) to the unit sphere is 1, to the torus (1, 0.25)
    # (tube circle (1, 0, 0), radius 0.25) is (2 - 1)^2 - 0.25^2 in its implicit form
    p = [[2.0, 0.0, 0.0]]
    assert implicit.sphere(radius=1.0)(p)[0] == pytest.approx(1.0, abs=1e-15)
    assert implicit.torus(1.0, 0.25)(p)[0] == pytest.approx(1 - 0.0625, abs=1e-15)
    assert implicit.plane((0, 0, 2), 1.0)([[0, 0, 3.0]])[0] == pytest.approx(5.0)
    assert implicit.box((0, 0, 0), (1, 1, 1))([[0.5, 0.5, 3.0]])[0] == pytest.approx(2.0)


@pytest.mark.parametrize("s", [1e200, 1e300, 1e-300])
def test_spheres_and_cylinders_far_from_unit_size_are_meshed_as_the_unit_ones(s):
    """A sphere of radius 1e200 meshed into 8 triangles of NaN points (its squares overflowed
    at every grid point but the centre), one of radius 1e-300 into nothing (its squares
    vanished); the solids are now written in units of a power of two near their size, so the
    mesh is the unit solid's times s (to rounding), and the function's values are distances."""
    def mesh(f, r):
        m = implicit.surface(f, box=(-2 * r, 2 * r, -2 * r, 2 * r, -2 * r, 2 * r), resolution=16)
        return np.asarray(m.points) / r, np.asarray(m.face_vertices)
    for make in (lambda r: implicit.sphere(center=(r, 0, 0), radius=r),
                 lambda r: implicit.cylinder(radius=r)):
        unit, big = mesh(make(1.0), 1.0), mesh(make(s), s)
        np.testing.assert_array_equal(big[1], unit[1])
        np.testing.assert_allclose(big[0], unit[0], rtol=0, atol=1e-12)
        assert make(s)([[3 * s, 0, 0]])[0] / s == pytest.approx(make(1.0)([[3.0, 0, 0]])[0],
                                                                 rel=1e-15)


def test_a_function_that_overflows_in_its_box_makes_no_nan_vertices():
    """sqrt(x^2 + y^2 + z^2) - 1e200 is inf wherever x^2 overflows; an edge from inf to a
    negative value had its crossing at inf / inf = NaN. The crossing is now at the finite end
    (the mesh is degenerate, as the function's double values are)."""
    m = implicit.surface("sqrt(x^2 + y^2 + z^2) - 1e200", box=(-2e200, 2e200) * 3, resolution=16)
    assert np.isfinite(np.asarray(m.points)).all()


@pytest.mark.parametrize("major, minor, name", [(1e200, 0.3, "major"), (1.0, 1e-300, "minor")])
def test_a_torus_whose_squares_over_or_underflow_is_refused(major, minor, name):
    """The torus's implicit form is quadratic in lengths: radii 1e-300 gave an empty surface,
    1e200 one of inf values; refused, naming the radius."""
    with pytest.raises(ValueError, match=f"^{name}: expected a size in \\[1e-150, 1e150\\]"):
        implicit.torus(major, minor)


# ---- crease by angle -------------------------------------------------------------------------

@pytest.mark.parametrize("s", [5e-324, 1e-310, 1.7e308])
def test_crease_by_angle_of_a_cube_at_the_ends_of_the_double_range(s):
    """A cube of corners (+-5e-324, ...) had no crease at 30 degrees (its face normals, cross
    products of denormals, were 0); its 12 edges are at 90 degrees at every scale."""
    cube = lisse.shapes.cube()
    m = lisse.Mesh(np.sign(cube.points) * s, cube.faces)
    m.crease_by_angle(30)
    np.testing.assert_array_equal(m.edge_sharpness, np.full(12, 10.0))


def test_a_curve_that_overflows_in_its_box_has_no_nan_points():
    """the 2-D twin: a circle of radius 1e200 written by hand was a polyline with NaN points"""
    r = implicit.curve("sqrt(x^2 + y^2) - 1e200", box=[-2e200, 2e200, -2e200, 2e200])
    assert r.polylines and all(np.isfinite(p).all() for p in r.polylines)


def test_region_area_bounds_beyond_doubles_are_infinite_not_a_python_error():
    """A box 4e200 wide has an area of 1.6e401: region raised OverflowError ("integer division
    result too large for a float") turning its exact sums into doubles; the bounds are now
    rounded outward (inf above). The disc of radius 1e140 (area pi 1e280) keeps finite bounds
    around its area."""
    r = implicit.region("x^2 + y^2 - 1e280", box=[-4e200, 4e200, -4e200, 4e200], depth=4)
    lo, hi = r.area_bounds
    assert lo <= np.pi * 1e280 and hi == np.inf
    lo, hi = implicit.region("x^2 + y^2 - 1e280", box=[-2e140, 2e140, -2e140, 2e140]).area_bounds
    assert lo <= np.pi * 1e280 <= hi and np.isfinite(hi)


@pytest.mark.parametrize("rate", [[], np.zeros(0, dtype=np.int64)])
def test_tessellating_a_mesh_without_faces_by_an_empty_rate_array_says_so(rate):
    """was numpy's "zero-size array to reduction operation maximum which has no identity"
    (one rate for every face already said "every face is a hole")"""
    s = lisse.SubdivisionSurface(lisse.Mesh(np.zeros((3, 3)), []))
    with pytest.raises(ValueError, match="^tessellate: every face is a hole"):
        s.tessellate(rate)


def test_polygon_area_at_the_ends_of_the_double_range():
    """A 3e308 x 1e-300 rectangle (area 3e8) had area NaN (its width overflowed), a 1e-160
    square area 0 (its products vanished), a polygon with NaN a NaN area; an area beyond
    doubles (a triangle of legs 1e200) was inf. Closed forms: width * height."""
    from lisse import svg

    def rect(x0, x1, h):
        return [np.array([[x0, 0], [x1, 0], [x1, h], [x0, h]], dtype=float)]
    assert svg.polygon_area(rect(-1.5e308, 1.5e308, 1e-300)) == pytest.approx(3e8, rel=1e-15)
    assert svg.polygon_area(rect(0, 1e-160, 1e-160)) == pytest.approx(1e-320, rel=1e-3)  # denormal
    assert svg.polygon_area(rect(0, 3, 2)) == 6.0
    with pytest.raises(ValueError, match="area, .* exceeds double precision"):
        svg.polygon_area([np.array([[0, 0], [1e200, 0], [0, 1e200]])])
    with pytest.raises(ValueError, match="^polylines: point 4 .* is not finite"):
        svg.polygon_area(rect(0, 1, 1) + [np.array([[np.nan, 0], [1, 0], [0, 1]])])


def test_nested_smooth_blends_are_refused_before_their_text_explodes():
    """Each smooth blend repeats its operands in the expression text: 18 nested smooth_unions
    were 93 MB of text and 6.5 s to build, 24 would be 6 GB. The combination is refused, in
    lisse's words, once the text would pass MAX_EXPRESSION_LENGTH. Run in a worker 1 GB above
    its imports, so that a regression fails instead of exhausting the machine."""
    code = textwrap.dedent("""
        import resource
        from lisse import implicit
        vm = [int(l.split()[1]) * 1024 for l in open("/proc/self/status") if l.startswith("VmSize")][0]
        resource.setrlimit(resource.RLIMIT_AS, (vm + (1 << 30), vm + (1 << 30)))
        f, built = implicit.sphere(), []
        try:
            for i in range(40):
                f = implicit.smooth_union(f, implicit.sphere(center=(0.01 * i, 0, 0)), 0.1)
                built.append(len(f.expression))
        except ValueError as e:
            assert built[-1] <= implicit.MAX_EXPRESSION_LENGTH < 2 * built[-1] + 200, built
            assert f([[0.0, 0.0, 0.0]])[0] < 0  # the last one built still evaluates
            print("REFUSED", e)
    """)
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr[-2000:]
    assert re.match(r"REFUSED expression: combining these functions makes an expression of "
                    r"[0-9,]+ characters, more than 8,000,000", p.stdout), p.stdout

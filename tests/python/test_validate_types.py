"""Arrays of the wrong kind where numbers are expected (issue 13): text (even text of digits,
which numpy would parse), bytes, Python objects, complex numbers, booleans, records, dates and
ragged nestings are refused by every public function in lisse's words, naming the argument --
never numpy's UFuncTypeError / "could not convert string to float" / "inhomogeneous shape", and
never a silent answer (complex parts dropped, "1" parsed as 1, True taken as 1)."""
from __future__ import annotations

import numpy as np
import pytest

import lisse
from lisse import curves, implicit, schemes, shapes, surfaces, svg

NOT_NUMBERS = {
    "text": np.array([["a", "b", "c"]] * 4),
    "digits": np.array([["1", "2", "3"]] * 4),
    "bytes": np.array([[b"1", b"2", b"3"]] * 4),
    "objects": np.array([[1, None, 3]] * 4, dtype=object),
    "complex": np.ones((4, 3), complex),
    "booleans": np.ones((4, 3), bool),
    "records": np.zeros(4, dtype=[("x", float), ("y", float), ("z", float)]),
    "dates": np.zeros((4, 3), "datetime64[s]"),
    "ragged": [[1.0, 2.0, 3.0], [4.0, 5.0]],
    "text-list": [["a", "b", "c"]],
    "string": "abc",
}

NUMPY_WORDS = ("could not convert", "ufunc", "Cannot cast", "only length-1", "only 0-dimensional",
               "setting an array element", "inhomogeneous", "argument must be", "not supported",
               "invalid literal", "unsupported operand", "did not contain a loop", "np.str_",
               "np.bytes_")

_cube = shapes.cube()
_surf = lisse.SubdivisionSurface(_cube)
_plan = lisse.SubdivisionPlan(_cube, levels=1)
_bez = curves.Bezier([[0, 0], [1, 2], [2, 0]])
_bsp = curves.BSpline([[0, 0], [1, 2], [2, 0], [3, 1]], [0, 0, 0, 0.5, 1, 1, 1], 2)
_patch = surfaces.BezierPatch([[[i, j, (i * j) % 2] for j in range(3)] for i in range(3)])
_f2 = implicit.Function("x^2 + y^2 - 1", "xy")
_sphere = surfaces.nurbs_sphere()
_tess, _uv = surfaces.tessellate(_sphere, 4, 4, return_uv=True)
_K = [0, 0, 0, 1, 1, 1]
_P = [[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]

# (name of the argument, call with x in its place)
CALLS = {
    "Mesh points": ("points", lambda x: lisse.Mesh(x, [[0, 1, 2, 3]])),
    "Mesh faces": ("faces", lambda x: lisse.Mesh(_P, x)),
    "Mesh points setter": ("points", lambda x: setattr(_cube.copy(), "points", x)),
    "set_edge_sharpness edges": ("edges", lambda x: _cube.copy().set_edge_sharpness(x, 1.0)),
    "set_edge_sharpness values": ("values", lambda x: _cube.copy().set_edge_sharpness([[0, 1]], x)),
    "set_vertex_sharpness": ("vertices", lambda x: _cube.copy().set_vertex_sharpness(x, 1.0)),
    "set_uv values": ("uv", lambda x: _cube.copy().set_uv(x, np.arange(24))),
    "set_uv indices": ("uv indices", lambda x: _cube.copy().set_uv(np.zeros((24, 2)), x)),
    "from_soup": ("corners", lambda x: lisse.from_soup(x)),
    "plan.refine": ("values", lambda x: _plan.refine(x)),
    "refine_face_varying": ("values", lambda x: lisse.refine_face_varying(
        _cube, x, np.asarray(_cube.face_vertices), level=1)),
    "surface.evaluate faces": ("faces", lambda x: _surf.evaluate(x, [[0.3, 0.6]])),
    "surface.evaluate uv": ("uv", lambda x: _surf.evaluate([0, 1, 2, 3], x)),
    "surface.closest_point": ("points", lambda x: _surf.closest_point(x)),
    "surface.tessellate rate": ("rate", lambda x: _surf.tessellate(x)),
    "subdivide_curve": ("points", lambda x: lisse.subdivide_curve(x, "chaikin", 1)),
    "curve_limit_points": ("points", lambda x: lisse.curve_limit_points(x)),
    "Bezier": ("control_points", lambda x: curves.Bezier(x)),
    "Bezier weights": ("weights", lambda x: curves.Bezier([[0, 0], [1, 2], [2, 0]], x)),
    "BSpline control_points": ("control_points", lambda x: curves.BSpline(x, _K, 2)),
    "BSpline knots": ("knots", lambda x: curves.BSpline([[0, 0], [1, 2], [2, 0]], x, 2)),
    "bez.evaluate": ("t", lambda x: _bez.evaluate(x)),
    "bsp.evaluate": ("t", lambda x: _bsp.evaluate(x)),
    "bez.closest_point": ("points", lambda x: _bez.closest_point(x)),
    "bez.arc_length_parameter": ("s", lambda x: _bez.arc_length_parameter(x)),
    "bsp.refine": ("new_knots", lambda x: _bsp.refine(x)),
    "bernstein_basis": ("t", lambda x: curves.bernstein_basis(3, x)),
    "bspline_basis knots": ("knots", lambda x: curves.bspline_basis(x, 2, [0.5])),
    "bspline_basis_matrix": ("knots", lambda x: curves.bspline_basis_matrix(x, 2, [0.5])),
    "knot_vector_kind": ("knots", lambda x: curves.knot_vector_kind(x, 2)),
    "circular_arc": ("center", lambda x: curves.circular_arc(x, 1.0, 0.0, 1.0)),
    "nurbs_circle": ("center", lambda x: curves.nurbs_circle(x)),
    "conic": ("p1", lambda x: curves.conic((0, 0), x, (2, 0), 0.5)),
    "hermite": ("m0", lambda x: curves.hermite((0, 0), x, (1, 1), (0, 1))),
    "hermite_spline": ("tangents", lambda x: curves.hermite_spline([[0, 0], [1, 1]], x)),
    "polyline_distance": ("polyline", lambda x: curves.polyline_distance([[0.5, 1]], x)),
    "poly_evaluate": ("coeffs", lambda x: curves.poly_evaluate(x, [0.5])),
    "power_to_bernstein": ("coeffs", lambda x: curves.power_to_bernstein(x)),
    "BezierPatch": ("control_points", lambda x: surfaces.BezierPatch(x)),
    "patch.evaluate": ("u", lambda x: _patch.evaluate(x, [0.5])),
    "BSplineSurface knots_u": ("knots_u", lambda x: surfaces.BSplineSurface(
        np.zeros((3, 3, 3)), x, _K, 2, 2)),
    "BezierTriangle": ("control_points", lambda x: surfaces.BezierTriangle(x)),
    "parametric_deviation": ("uv", lambda x: surfaces.parametric_deviation(_sphere, _tess, x)),
    "nurbs_sphere": ("center", lambda x: surfaces.nurbs_sphere(x)),
    "Function call": ("points", lambda x: _f2(x)),
    "Function.interval": ("lo", lambda x: _f2.interval(x, [[1, 1]])),
    "Function.gradient": ("points", lambda x: _f2.gradient(x)),
    "implicit.curve box": ("box", lambda x: implicit.curve(_f2, x, depth=4)),
    "implicit.classify": ("hi", lambda x: implicit.classify(_f2, [[-1, -1]], x)),
    "point_in_polygon polygon": ("polygon", lambda x: implicit.point_in_polygon(x, [[0.5, 0.2]])),
    "point_in_polygon points": ("points", lambda x: implicit.point_in_polygon(
        [[0, 0], [1, 0], [1, 1]], x)),
    "implicit.sphere": ("center", lambda x: implicit.sphere(x)),
    "shapes.revolution": ("profile", lambda x: shapes.revolution(x)),
    "shapes.creased_cube": ("sharpness", lambda x: shapes.creased_cube(x)),
    "svg.polygon_area": ("polylines", lambda x: svg.polygon_area([x])),
    "icosphere_table": ("levels", lambda x: schemes.icosphere_table(x)),
}


# faces of different sizes are a valid face list, not a ragged array
PAIRS = [(c, k) for c in CALLS for k in NOT_NUMBERS if (c, k) != ("Mesh faces", "ragged")]


@pytest.mark.parametrize("call,kind", PAIRS)
def test_not_numbers_are_refused_naming_the_argument(call, kind):
    name, fn = CALLS[call]
    with pytest.raises((TypeError, ValueError)) as info:
        fn(NOT_NUMBERS[kind])
    text = str(info.value)
    assert name in text, text
    assert not any(w in text for w in NUMPY_WORDS), text
    assert type(info.value).__module__ in ("builtins", "lisse._validate"), type(info.value)


def test_the_refusal_says_what_was_given():
    with pytest.raises(TypeError, match=r"^points: expected a numeric array, got text such as '1' "):
        lisse.Mesh(NOT_NUMBERS["digits"], [[0, 1, 2]])
    with pytest.raises(TypeError, match=r"^points: expected a numeric array, got Python objects such as "
                                        r"None"):
        lisse.Mesh(NOT_NUMBERS["objects"], [[0, 1, 2]])
    with pytest.raises(TypeError, match="^control_points: expected a numeric array, got complex numbers"):
        curves.Bezier(np.array([[0, 0], [1, 1j]]))
    with pytest.raises(ValueError, match="^points: expected an array of numbers, got rows of "
                                         "different lengths"):
        lisse.Mesh([[0, 0, 0], [1, 0]], [[0, 1, 2]])


def test_the_refusal_is_both_a_type_and_a_value_error():
    # ValueError is what these checks raised before: callers catching it keep working
    with pytest.raises(ValueError):
        lisse.Mesh(NOT_NUMBERS["text"], [[0, 1, 2]])
    with pytest.raises(TypeError):
        lisse.Mesh(NOT_NUMBERS["text"], [[0, 1, 2]])


def test_numbers_in_other_dtypes_still_work():
    # float32, int8, uint64, a 0-d array where a scalar parameter is allowed: unchanged
    p32 = np.asarray(_P, np.float32)
    m = lisse.Mesh(p32, np.array([[0, 1, 2, 3]], np.uint64))
    np.testing.assert_array_equal(m.points, np.asarray(_P))
    np.testing.assert_allclose(_bez.evaluate(np.array(0.5)), _bez.evaluate(0.5))
    np.testing.assert_allclose(_bez.evaluate(np.array([0.5], np.float16)), [_bez.evaluate(0.5)])
    assert curves.Bezier(np.array([[0, 0], [1, 2], [2, 0]], np.int8)).degree == 2


def test_zero_d_arrays_where_a_sequence_is_needed_are_named():
    for fn, name in ((lambda: svg.polygon_area(np.array(1.0)), "polylines"),
                     (lambda: curves.bspline_basis(np.array(1.0), 2, [0.5]), "knots"),
                     (lambda: lisse.Mesh(np.array(1.0), [[0, 1, 2]]), "points"),
                     (lambda: curves.circular_arc(np.array(1.0), 1.0, 0.0, 1.0), "center")):
        with pytest.raises((TypeError, ValueError), match=name):
            fn()


def test_scalar_parameters_refuse_text_in_lisse_words():
    with pytest.raises(TypeError, match="^radius: expected a real number, got str"):
        curves.circular_arc((0, 0), "1", 0.0, 1.0)
    with pytest.raises(TypeError, match="^w: expected a real number, got NoneType"):
        curves.conic((0, 0), (1, 1), (2, 0), None)
    with pytest.raises(TypeError, match="^tolerance: expected a real number, got str"):
        lisse.from_soup(np.zeros((1, 3, 3)), tolerance="0")


def test_holes_refuse_text_rather_than_reading_it_as_true():
    m = _cube.copy()
    with pytest.raises((TypeError, ValueError), match="holes"):
        m.holes = np.array(["no"] * m.n_faces)
    with pytest.raises((TypeError, ValueError), match="holes"):
        m.holes = np.full(m.n_faces, 0.5)
    m.holes = np.array([1, 0, 0, 0, 0, 0])
    assert np.asarray(m.holes).tolist() == [True] + [False] * 5


@pytest.mark.parametrize("call,name", [
    (lambda x: _bez.segment(x, 0.9), "t0"), (lambda x: _bez.segment(0.1, x), "t1"),
    (lambda x: _bez.split(x), "t"), (lambda x: surfaces.nurbs_torus(major=x), "major"),
    (lambda x: surfaces.nurbs_torus(minor=x), "minor"),
    (lambda x: surfaces.tessellate_48(_sphere, x), "tolerance"),
    (lambda x: surfaces.tessellate_quadtree(_sphere, x), "tolerance"),
    (lambda x: lisse.icosphere(1, x), "radius")])
@pytest.mark.parametrize("kind", ["text", "digits", "records", "dates", "string"])
def test_scalar_parameters_given_arrays_get_lisse_words(call, name, kind):
    # these compared the argument with a number first: numpy's UFuncTypeError "ufunc 'greater'
    # did not contain a loop with signature matching types (StrDType, ...)"
    with pytest.raises(TypeError, match=f"^{name}: expected a real number, got "):
        call(NOT_NUMBERS[kind])


def test_deep_nestings_in_scalar_arguments_are_shown_bounded():
    # the message's own repr of a 5000-deep list raised RecursionError
    deep = [1.0]
    for _ in range(5000):
        deep = [deep]
    for fn, name in ((lambda: lisse.subdivide(_cube, levels=1, max_memory=deep), "max_memory"),
                     (lambda: _plan.matrix(level=deep), "level"),
                     (lambda: schemes.subdivide(shapes.icosahedron(), "sqrt3", 1,
                                                sqrt3_first_step=deep), "sqrt3_first_step"),
                     (lambda: lisse.set_memory_limit(deep), "nbytes"),
                     (lambda: _surf.evaluate([0], [[0.5, 0.5]], derivatives=deep), "derivatives"),
                     (lambda: curves.sample_adaptive(_bez.evaluate, deep, 1e-3), "domain"),
                     (lambda: lisse.Mesh(_P, deep), "faces"),
                     (lambda: implicit.bisect(lambda t: t - 0.3, deep, 1.0), "a"),
                     (lambda: implicit.surface(implicit.Function("x^2+y^2+z^2-1", "xyz"),
                                               resolution=[[1, 2], [3]]), "resolution")):
        with pytest.raises(ValueError, match=name) as info:
            fn()
        assert not any(w in str(info.value) for w in NUMPY_WORDS)

# Curves and surfaces: polynomials, Bézier (rational, triangles), B-splines / NURBS.
list(APPEND LISSE_CORE_SOURCES
  curves/domain.cpp
  curves/polynomial.cpp
  curves/bezier.cpp
  curves/bezier_triangle.cpp
  curves/bspline.cpp
  curves/bspline_surface.cpp
  curves/curve.cpp
  curves/normalise.cpp
  curves/knot_insertion.cpp
  curves/degree.cpp
  curves/interpolate.cpp
  curves/arc_length.cpp
  curves/closest_point.cpp
  curves/bounding_box.cpp
  curves/flatten.cpp
  curves/sample_adaptive.cpp
  curves/intersect.cpp
  curves/svg_parse.cpp
  curves/svg_write.cpp
)

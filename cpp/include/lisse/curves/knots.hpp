#pragma once
/// Operations that change a curve's representation but not its shape: knot insertion and
/// refinement (Boehm), decomposition into Bézier pieces, Bézier degree elevation and
/// least-squares degree reduction; and B-spline interpolation of points.
/// All work in homogeneous coordinates for rational curves. Errors: std::invalid_argument.
#include <string>
#include <vector>

#include "lisse/curves/curve.hpp"

namespace lisse::curves {

/// The same curve with knot u inserted `times` times (Boehm's algorithm). Requires
/// lo <= u < hi and multiplicity(u) + times <= degree.
Curve insertKnot(const Curve& c, double u, int times = 1);

/// Knot refinement: every value of x (n values, any order, repeats allowed) inserted, each
/// lo <= x < hi with the final multiplicity at most the degree.
Curve refineKnots(const Curve& c, const double* x, size_t n);

/// Bézier pieces, one per non-empty knot span of the domain, in order, each a Curve on [0, 1]
/// (isBezier() true). Works for clamped and unclamped knot vectors.
std::vector<Curve> toBezier(const Curve& c);

/// Degree elevation of a Bézier curve (`times` >= 0 raises): the same curve, degree + times.
Curve elevateBezier(const Curve& bezier, int times = 1);

/// Least-squares degree reduction of a Bézier curve of degree n >= 1: the degree n-1 curve
/// whose elevation is nearest (homogeneous least squares) with both end points kept; exact
/// when the curve was elevated.
Curve reduceBezierDegree(const Curve& bezier);

enum class Parametrization { Chord, Centripetal, Uniform };
/// "chord" | "centripetal" | "uniform"; anything else throws naming `parametrization`.
Parametrization parseParametrization(const std::string& word);

/// Global interpolation (Piegl & Tiller 9.2.1): the degree min(degree, n-1) clamped B-spline
/// through points (n by d, n >= 2) at parameters `params` (n values in [0, 1], filled in):
/// knots by averaging, the banded collocation system solved by Gaussian elimination without
/// pivoting (stable: the matrix is totally positive). O(n degree^2). Throws when two
/// consecutive points coincide (chord and centripetal parameters need distinct neighbours).
Curve interpolatePoints(const double* points, size_t n, int d, int degree, Parametrization par,
                        std::vector<double>& params);

}  // namespace lisse::curves

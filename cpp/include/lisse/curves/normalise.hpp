#pragma once
/// Moving and scaling curves before measuring them. The geometry algorithms compare squared
/// lengths and sums of basis-function multiples of the control points; done on the caller's
/// coordinates they overflow near 1e300 (lengths become inf, differences NaN), underflow in
/// denormals (lengths become 0) and, far from the origin, carry rounding relative to the
/// position rather than the curve's size (coincident control points at (1, 1) give a speed of
/// 1e-16 noise that no adaptive quadrature converges on). The algorithms therefore work on
/// the curves moved so that `origin` is 0 and scaled by a power of two (exact) so that the
/// largest coordinate is at most 2, and map their results back.
#include <vector>

#include "lisse/curves/curve.hpp"

namespace lisse::curves {

struct Normalisation {
  std::vector<double> origin;  ///< dim values subtracted from every point
  double scale = 1.0;          ///< a power of two: original = origin + scale * normalised
};

/// The frame of the curves together (all of the same dim, at least one): origin the first
/// control point of the first curve, scale a power of two with every |coordinate - origin| at
/// most 2 scale (1 when every control point is the origin). Never overflows.
Normalisation normalisationOf(const std::vector<const Curve*>& curves);

/// Weights whose ratio is above this are refused: the geometry forms products of two weights
/// (a rational curve's squared speed, its squared distances' denominators), which would
/// overflow or underflow.
constexpr double kMaxWeightRatio = 1e150;

/// Weights scaled by one power of two (exact; the curve is unchanged) so that the largest is in
/// [0.5, 1): weights near 1e300 or 1e-300 then neither overflow nor underflow in products.
/// Throws std::invalid_argument naming `weights` when max / min > kMaxWeightRatio.
void normaliseWeights(std::vector<double>& weights);

/// The curve in frame n, its weights normalised (normaliseWeights; the knots unchanged: the
/// same parametrisation).
Curve normalised(const Curve& c, const Normalisation& n);

/// Points (K by dim) into frame n, in place.
void toFrame(const Normalisation& n, double* points, size_t K);

}  // namespace lisse::curves

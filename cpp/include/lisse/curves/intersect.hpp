#pragma once
/// Curve-curve intersection of Bézier / B-spline / NURBS curves of the same dimension.
#include <cstddef>
#include <vector>

#include "lisse/curves/curve.hpp"

namespace lisse::curves {

struct Intersections {
  std::vector<double> s, t, points;  ///< K, K, K by dim: a(s) = b(t), sorted by s
  /// Overlaps: M rows (s0, s1, t0, t1), the parameter intervals on which the curves coincide
  /// (a([s0, s1]) = b([t0, t1]); t1 < t0 when b runs the other way). Isolated points inside an
  /// overlap are not repeated in s / t.
  std::vector<double> overlaps;
};

/// Recursive subdivision of the Bézier pieces, pruned by control-point boxes (convex hull) and,
/// in the plane, by each piece's fat line (the band along its chord holding its control
/// points), until both pieces are flat within 1e-3 sqrt(tolerance) of the data's size or are
/// nearly straight and cross; each surviving pair's chord intersection seeds Gauss-Newton on
/// |a(s) - b(t)|^2 (converges at tangencies); candidates within sqrt(tolerance) in both
/// parameters, or at the same point, are merged.
/// The curves are tested for coincidence when the subdivision keeps more candidate pairs than
/// isolated intersections can produce, when more distinct points are found than Bézout allows
/// (m n per pair of pieces), or when flat pieces lie alongside each other: piece ends of each
/// curve lying on the other, with the curves agreeing between them, become overlap intervals,
/// and pairs inside them are dropped.
/// Bounds: maxDepth halvings and maxPairs live pairs (std::length_error naming the bound).
Intersections intersect(const Curve& a, const Curve& b, double tolerance = 1e-10,
                        int maxDepth = 64, size_t maxPairs = 1 << 22);

}  // namespace lisse::curves

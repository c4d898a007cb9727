// Adaptive flattening of Bézier curves by recursive halving (explicit stack, bounded).
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "bezier_detail.hpp"
#include "lisse/curves/geometry.hpp"

namespace lisse::curves {

void flattenBezier(const Curve& c, double tolerance, int maxDepth, size_t maxPoints,
                   bool skipFirst, Polyline& out) {
  if (!c.isBezier()) throw std::invalid_argument("flatten: expected a Bézier curve");
  if (!(tolerance > 0))
    throw std::invalid_argument("tolerance must be > 0, got " + std::to_string(tolerance));
  const int d = c.dim, dh = c.homogeneousDim(), n1 = c.degree + 1;
  const bool rational = c.rational();
  double scale = 0.0;
  for (double x : c.points) scale = std::max(scale, std::abs(x));
  tolerance = std::max(tolerance, kMinRelativeTolerance * scale);
  out.tolerance = std::max(out.tolerance, tolerance);
  const size_t row = static_cast<size_t>(n1) * dh;
  std::vector<double> stack = c.homogeneous(), P(static_cast<size_t>(n1) * d);
  std::vector<int> depths = {0};
  auto emit = [&](const double* h) {
    if (out.points.size() / d >= maxPoints) {
      std::ostringstream s;
      s << "flatten: more than max_points = " << maxPoints << " points are needed for tolerance "
        << tolerance << "; raise the tolerance or max_points";
      throw std::length_error(s.str());
    }
    for (int k = 0; k < d; ++k) out.points.push_back(rational ? h[k] / h[d] : h[k]);
  };
  if (!skipFirst) emit(stack.data());
  while (!depths.empty()) {
    const int depth = depths.back();
    depths.pop_back();
    const size_t base = stack.size() - row;
    const double* h = &stack[base];
    detail::project(h, n1, dh, rational, P.data());
    if (detail::chordDeviation(P.data(), n1, d) <= tolerance) {
      emit(h + (n1 - 1) * dh);
      stack.resize(base);
      continue;
    }
    if (depth >= maxDepth) {
      std::ostringstream s;
      s << "flatten: a piece is still farther than tolerance " << tolerance
        << " from its chord after max_depth = " << maxDepth << " halvings";
      throw std::length_error(s.str());
    }
    // De Casteljau at 1/2: the right half replaces the piece, the left half goes on top.
    std::vector<double> left(row), right(row);
    detail::halve(h, n1, dh, left.data(), right.data());
    std::copy(right.begin(), right.end(), stack.begin() + base);
    stack.insert(stack.end(), left.begin(), left.end());
    depths.push_back(depth + 1);
    depths.push_back(depth + 1);
  }
}

}  // namespace lisse::curves

#include "lisse/curves/normalise.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace lisse::curves {
namespace {

// The power of two 2^e >= m (m > 0, finite), e kept in [-1000, 1023] so that 2^e and 2^-e are
// both normal numbers; 1 for m == 0.
double powerOfTwoAbove(double m) {
  if (!(m > 0)) return 1.0;
  int e = 0;
  std::frexp(m, &e);  // m = f 2^e, 0.5 <= f < 1
  return std::ldexp(1.0, std::clamp(e, -1000, 1023));
}

// (p - o) / scale without overflow: the difference is exact when p and o are near each other
// (Sterbenz) and otherwise rounded by at most an ulp of the extent; it overflows only when
// |p - o| > DBL_MAX, and then the halves do not.
double inFrame(double p, double o, double inv) {
  const double diff = p - o;
  return std::isfinite(diff) ? diff * inv : (p / 2 - o / 2) * (2 * inv);
}

}  // namespace

Normalisation normalisationOf(const std::vector<const Curve*>& curves) {
  Normalisation n;
  const int d = curves.front()->dim;
  n.origin.assign(curves.front()->points.begin(), curves.front()->points.begin() + d);
  // Largest |coordinate - origin| without forming the difference (1e308 - -1e308 overflows):
  // halves.
  double m = 0.0;
  for (const Curve* c : curves)
    for (size_t i = 0; i < c->points.size(); ++i)
      m = std::max(m, std::abs(c->points[i] / 2 - n.origin[i % d] / 2));
  n.scale = powerOfTwoAbove(m);  // |coordinate - origin| <= 2 m: at most 2 in the frame
  return n;
}

void normaliseWeights(std::vector<double>& w) {
  if (w.empty()) return;
  const auto [lo, hi] = std::minmax_element(w.begin(), w.end());
  if (!(*hi <= kMaxWeightRatio * *lo)) {
    std::ostringstream s;
    s << "weights: the largest (" << *hi << ") is more than " << kMaxWeightRatio << " times the smallest ("
      << *lo << "): products of weights, which the curve's geometry forms, overflow double precision";
    throw std::invalid_argument(s.str());
  }
  int e = 0;
  std::frexp(*hi, &e);  // *hi = f 2^e, 0.5 <= f < 1: the largest becomes f, the smallest >= 1e-150 f
  for (double& x : w) x = std::ldexp(x, -e);
}

Curve normalised(const Curve& c, const Normalisation& n) {
  Curve out = c;
  const int d = c.dim;
  const double inv = 1.0 / n.scale;  // a power of two: exact
  for (size_t i = 0; i < out.points.size(); ++i) out.points[i] = inFrame(out.points[i], n.origin[i % d], inv);
  normaliseWeights(out.weights);
  return out;
}

void toFrame(const Normalisation& n, double* points, size_t K) {
  const int d = static_cast<int>(n.origin.size());
  const double inv = 1.0 / n.scale;
  for (size_t i = 0; i < K * static_cast<size_t>(d); ++i) points[i] = inFrame(points[i], n.origin[i % d], inv);
}

}  // namespace lisse::curves

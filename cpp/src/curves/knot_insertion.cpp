// Boehm knot insertion on homogeneous points, and the Bézier decomposition built on it.
#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "lisse/curves/knots.hpp"

namespace lisse::curves {
namespace {

/// Inserts u once into the span k (knots[k] <= u <= knots[k+1], knots[k] < knots[k+1]):
/// h gains one row, knots one value.
void insertOnce(std::vector<double>& h, int dh, std::vector<double>& U, int p, double u, int k) {
  const size_t n = h.size() / dh;
  std::vector<double> out((n + 1) * dh);
  for (int i = 0; i <= k - p; ++i)
    for (int c = 0; c < dh; ++c) out[i * dh + c] = h[i * dh + c];
  for (size_t i = k; i < n; ++i)
    for (int c = 0; c < dh; ++c) out[(i + 1) * dh + c] = h[i * dh + c];
  for (int i = std::max(k - p + 1, 1); i <= k; ++i) {
    const double a = (u - U[i]) / (U[i + p] - U[i]);
    for (int c = 0; c < dh; ++c)
      out[i * dh + c] = (1 - a) * h[(i - 1) * dh + c] + a * h[i * dh + c];
  }
  h.swap(out);
  U.insert(U.begin() + k + 1, u);
}

int multiplicity(const std::vector<double>& U, double u) {
  return static_cast<int>(std::upper_bound(U.begin(), U.end(), u) -
                          std::lower_bound(U.begin(), U.end(), u));
}

/// The span to insert u into: knots[k] <= u < knots[k+1], or for u at the right end of the
/// domain the last span ending there.
int insertionSpan(const std::vector<double>& U, double u, double hi) {
  const auto it = u < hi ? std::upper_bound(U.begin(), U.end(), u)
                         : std::lower_bound(U.begin(), U.end(), u);
  return static_cast<int>(it - U.begin()) - 1;
}

void checkInsertion(const Curve& c, const std::vector<double>& U, double u, int times) {
  std::ostringstream s;
  s.precision(17);
  if (!(u >= c.lo() && u < c.hi())) {
    s << "u = " << u << " must be in [" << c.lo() << ", " << c.hi() << ") to insert a knot";
    throw std::invalid_argument(s.str());
  }
  if (times < 0) throw std::invalid_argument("times must be >= 0");
  const int m = multiplicity(U, u);
  if (m + times > c.degree) {
    s << "insert_knot: multiplicity " << m << " + " << times << " would exceed the degree "
      << c.degree;
    throw std::invalid_argument(s.str());
  }
}

}  // namespace

Curve insertKnot(const Curve& c, double u, int times) {
  checkInsertion(c, c.knots, u, times);
  std::vector<double> h = c.homogeneous(), U = c.knots;
  const int dh = c.homogeneousDim();
  for (int r = 0; r < times; ++r) insertOnce(h, dh, U, c.degree, u, insertionSpan(U, u, c.hi()));
  return Curve::fromHomogeneous(h, dh, std::move(U), c.degree, c.rational());
}

Curve refineKnots(const Curve& c, const double* x, size_t n) {
  std::vector<double> X(x, x + n);
  std::sort(X.begin(), X.end());
  std::vector<double> h = c.homogeneous(), U = c.knots;
  const int dh = c.homogeneousDim();
  for (double u : X) {
    checkInsertion(c, U, u, 1);
    insertOnce(h, dh, U, c.degree, u, insertionSpan(U, u, c.hi()));
  }
  return Curve::fromHomogeneous(h, dh, std::move(U), c.degree, c.rational());
}

std::vector<Curve> toBezier(const Curve& c) {
  const int p = c.degree, dh = c.homogeneousDim();
  const std::vector<double> b = c.breaks();
  std::vector<double> h = c.homogeneous(), U = c.knots;
  // Every break (the domain ends included) raised to multiplicity p: the pieces then share
  // their end control points and each span's p+1 points are its Bézier points.
  for (double v : b)
    for (int m = multiplicity(U, v); m < p; ++m) insertOnce(h, dh, U, p, v, insertionSpan(U, v, c.hi()));
  std::vector<Curve> pieces;
  pieces.reserve(b.size() - 1);
  std::vector<double> unit(2 * static_cast<size_t>(p + 1), 0.0);
  std::fill(unit.begin() + p + 1, unit.end(), 1.0);
  for (size_t i = 0; i + 1 < b.size(); ++i) {
    const int k = static_cast<int>(std::upper_bound(U.begin(), U.end(), b[i]) - U.begin()) - 1;
    std::vector<double> seg(h.begin() + static_cast<size_t>(k - p) * dh,
                            h.begin() + static_cast<size_t>(k + 1) * dh);
    pieces.push_back(Curve::fromHomogeneous(seg, dh, unit, p, c.rational()));
  }
  return pieces;
}

}  // namespace lisse::curves

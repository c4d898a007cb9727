// Global B-spline interpolation with a banded solve (no pivoting: the collocation matrix of
// B-splines at increasing sites is totally positive, so elimination without pivoting is stable,
// de Boor 1976).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "bspline_detail.hpp"
#include "lisse/curves/knots.hpp"

namespace lisse::curves {

Parametrization parseParametrization(const std::string& word) {
  if (word == "chord") return Parametrization::Chord;
  if (word == "centripetal") return Parametrization::Centripetal;
  if (word == "uniform") return Parametrization::Uniform;
  throw std::invalid_argument("parametrization: expected 'chord', 'centripetal' or 'uniform'");
}

Curve interpolatePoints(const double* Q, size_t n, int d, int degree, Parametrization par,
                        std::vector<double>& u) {
  if (n < 2) throw std::invalid_argument("points: expected at least 2 point(s)");
  if (d < 1) throw std::invalid_argument("points: need at least one coordinate");
  if (n > static_cast<size_t>(1) << 30) throw std::invalid_argument("points: too many points");
  for (size_t i = 0; i < n * d; ++i)
    if (!std::isfinite(Q[i])) throw std::invalid_argument("points: values must be finite");
  if (degree < 0 || degree > kMaxDegree)
    throw std::invalid_argument("degree = " + std::to_string(degree) + " must be in [0, " +
                                std::to_string(kMaxDegree) + "]");
  const int p = static_cast<int>(std::min<size_t>(degree, n - 1));
  // Parameters.
  // Chord lengths of the points divided by a power of two (exact) that brings the largest
  // coordinate to [1/2, 1): the parameters are ratios of lengths, and the squares of the
  // differences overflowed from about 1e154 ("t[1] = -nan is NaN" for points 1e307 apart) and
  // vanished below about 1e-154 ("consecutive points coincide" for distinct ones).
  double largest = 0.0;
  for (size_t i = 0; i < n * d; ++i) largest = std::max(largest, std::abs(Q[i]));
  int e = 0;
  std::frexp(largest, &e);
  std::vector<double> seg(n - 1);
  double total = 0.0;
  for (size_t i = 0; i + 1 < n; ++i) {
    double s = 0.0;
    for (int c = 0; c < d; ++c) {
      const double x = std::ldexp(Q[(i + 1) * d + c], -e) - std::ldexp(Q[i * d + c], -e);
      s += x * x;
    }
    s = std::sqrt(s);
    seg[i] = par == Parametrization::Centripetal ? std::sqrt(s) : s;
    total += seg[i];
  }
  if (par == Parametrization::Uniform || total == 0.0) {
    std::fill(seg.begin(), seg.end(), 1.0);
    total = double(n - 1);
  }
  for (size_t i = 0; i + 1 < n; ++i)
    if (seg[i] == 0.0)
      throw std::invalid_argument("points: consecutive points coincide (points[" +
                                  std::to_string(i) + "] and [" + std::to_string(i + 1) +
                                  "]); chord-length parameters need distinct neighbours");
  u.assign(n, 0.0);
  double acc = 0.0;
  for (size_t i = 1; i < n; ++i) {
    acc += seg[i - 1];
    u[i] = acc / total;
  }
  u[n - 1] = 1.0;
  // Knots by averaging p consecutive parameters (a running sum).
  std::vector<double> U(n + p + 1, 0.0);
  std::fill(U.end() - (p + 1), U.end(), 1.0);
  for (size_t j = 1; j + p < n; ++j) {
    double sum = 0.0;
    for (int i = 0; i < p; ++i) sum += u[j + i];
    U[j + p] = sum / p;
  }
  // Banded collocation matrix: row i holds basis functions span-p .. span at u[i], stored
  // column-offset by (col - i + p) in a 2p+1 wide band.
  const int bw = 2 * p + 1;
  std::vector<double> band(n * bw, 0.0), Nb(p + 1);
  const int nc = static_cast<int>(n);
  int span = p;
  for (size_t i = 0; i < n; ++i) {
    while (span < nc - 1 && U[span + 1] <= u[i]) ++span;  // sites increase: scan forward
    basisFunctions(U.data(), p, span, u[i], Nb.data());
    for (int j = 0; j <= p; ++j) {
      const long offset = long(span) - p + j - long(i) + p;
      if (offset < 0 || offset >= bw) {
        if (Nb[j] == 0.0) continue;
        throw std::logic_error("interpolate: collocation entry outside the band");
      }
      band[i * bw + offset] = Nb[j];
    }
  }
  auto at = [&](size_t r, size_t c) -> double& { return band[r * bw + (c + p - r)]; };
  std::vector<double> X(Q, Q + n * d);
  for (size_t k = 0; k < n; ++k) {
    const double pivot = at(k, k);
    if (pivot == 0.0) throw std::invalid_argument("interpolate: singular collocation matrix");
    const size_t last = std::min(n - 1, k + p);
    for (size_t r = k + 1; r <= last; ++r) {
      const double f = at(r, k) / pivot;
      if (f == 0.0) continue;
      for (size_t c = k; c <= last; ++c) at(r, c) -= f * at(k, c);
      for (int c = 0; c < d; ++c) X[r * d + c] -= f * X[k * d + c];
    }
  }
  for (size_t k = n; k-- > 0;) {
    const size_t last = std::min(n - 1, k + p);
    for (size_t c = k + 1; c <= last; ++c) {
      const double f = at(k, c);
      for (int j = 0; j < d; ++j) X[k * d + j] -= f * X[c * d + j];
    }
    const double inv = 1.0 / at(k, k);
    for (int j = 0; j < d; ++j) X[k * d + j] *= inv;
  }
  Curve c;
  c.degree = p;
  c.dim = d;
  c.points = std::move(X);
  c.knots = std::move(U);
  return c;
}

}  // namespace lisse::curves

// Boehm knot insertion on homogeneous points, and the Bézier decomposition built on it.
#include <algorithm>
#include <cmath>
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
  if (times > c.degree - m) {  // not m + times: it wraps for times near 2^31 (then 2^31 loops)
    s << "insert_knot: multiplicity " << m << " + " << times << " would exceed the degree "
      << c.degree;
    throw std::invalid_argument(s.str());
  }
}

/// Inserts the sorted knots X (each in [U[p], U[n+1]], the multiplicities already checked) all
/// at once: Piegl & Tiller's RefineKnotVectCurve (A5.4), O((n + |X|) p) where inserting one at
/// a time (insertOnce) copies every point per knot, quadratic in the knots.
void insertAll(std::vector<double>& h, int dh, std::vector<double>& U, int p,
               const std::vector<double>& X, double hi) {
  if (X.empty()) return;
  const int n = static_cast<int>(h.size() / dh) - 1, m = n + p + 1;
  const int r = static_cast<int>(X.size()) - 1;
  const int a = insertionSpan(U, X.front(), hi), b = insertionSpan(U, X.back(), hi) + 1;
  std::vector<double> Q(static_cast<size_t>(n + r + 2) * dh), Ubar(static_cast<size_t>(m + r + 2));
  auto row = [dh](std::vector<double>& v, int i) { return v.data() + static_cast<size_t>(i) * dh; };
  for (int j = 0; j <= a - p; ++j) std::copy_n(row(h, j), dh, row(Q, j));
  for (int j = b - 1; j <= n; ++j) std::copy_n(row(h, j), dh, row(Q, j + r + 1));
  for (int j = 0; j <= a; ++j) Ubar[j] = U[j];
  for (int j = b + p; j <= m; ++j) Ubar[j + r + 1] = U[j];
  int i = b + p - 1, k = b + p + r;
  for (int j = r; j >= 0; --j) {
    while (X[j] <= U[i] && i > a) {
      std::copy_n(row(h, i - p - 1), dh, row(Q, k - p - 1));
      Ubar[k] = U[i];
      --k;
      --i;
    }
    std::copy_n(row(Q, k - p), dh, row(Q, k - p - 1));
    for (int l = 1; l <= p; ++l) {
      const int ind = k - p + l;
      double alpha = Ubar[k + l] - X[j];
      if (alpha == 0.0) {
        std::copy_n(row(Q, ind), dh, row(Q, ind - 1));
      } else {
        alpha /= Ubar[k + l] - U[i - p + l];
        double* q0 = row(Q, ind - 1);
        const double* q1 = row(Q, ind);
        for (int c = 0; c < dh; ++c) q0[c] = alpha * q0[c] + (1 - alpha) * q1[c];
      }
    }
    Ubar[k] = X[j];
    --k;
  }
  h.swap(Q);
  U.swap(Ubar);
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
  for (double u : X)  // in the domain (and not NaN, which has no place in a sort) first
    if (!(u >= c.lo() && u < c.hi())) checkInsertion(c, c.knots, u, 1);
  std::sort(X.begin(), X.end());
  // Each distinct value checked once with all its repeats (as inserting them one by one would).
  for (size_t i = 0, j = 0; i < X.size(); i = j) {
    while (j < X.size() && X[j] == X[i]) ++j;
    checkInsertion(c, c.knots, X[i], static_cast<int>(std::min<size_t>(j - i, 1 << 30)));
  }
  std::vector<double> h = c.homogeneous(), U = c.knots;
  const int dh = c.homogeneousDim();
  insertAll(h, dh, U, c.degree, X, c.hi());
  return Curve::fromHomogeneous(h, dh, std::move(U), c.degree, c.rational());
}

std::vector<Curve> toBezier(const Curve& c) {
  const int p = c.degree, dh = c.homogeneousDim();
  const std::vector<double> b = c.breaks();
  std::vector<double> h = c.homogeneous(), U = c.knots;
  // Every break (the domain ends included) raised to multiplicity p: the pieces then share
  // their end control points and each span's p+1 points are its Bézier points.
  std::vector<double> X;
  for (double v : b)
    for (int m = multiplicity(U, v); m < p; ++m) X.push_back(v);
  insertAll(h, dh, U, p, X, c.hi());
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

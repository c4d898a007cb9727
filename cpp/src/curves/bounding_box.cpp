// Exact bounding boxes: per Bézier piece, the extremes of each coordinate are at the ends or at
// sign changes of its derivative (the numerator X'W - XW' for rational pieces), isolated in
// Bernstein form by de Casteljau subdivision (no sign change in the coefficients: no root).
#include <algorithm>
#include <cmath>

#include "bspline_detail.hpp"
#include "lisse/curves/geometry.hpp"
#include "lisse/curves/knots.hpp"
#include "lisse/curves/normalise.hpp"

namespace lisse::curves {
namespace {

int signChanges(const std::vector<double>& g) {
  int changes = 0, last = 0;
  for (double v : g) {
    const int s = (v > 0) - (v < 0);
    if (s != 0) {
      if (last != 0 && s != last) ++changes;
      last = s;
    }
  }
  return changes;
}

void halves(const std::vector<double>& g, std::vector<double>& l, std::vector<double>& r) {
  const size_t n = g.size();
  std::vector<double> w = g;
  l.resize(n);
  r.resize(n);
  for (size_t k = 0; k < n; ++k) {
    l[k] = w[0];
    r[n - 1 - k] = w[n - 1 - k];
    for (size_t i = 0; i + 1 < n - k; ++i) w[i] = 0.5 * (w[i] + w[i + 1]);
  }
}

/// Parameters in (t0, t1) where the Bernstein polynomial g changes sign (to ~1e-14), bounded
/// by `budget` subdivisions.
void signChangesAt(const std::vector<double>& g, double t0, double t1, int& budget,
                   std::vector<double>& out) {
  if (--budget < 0 || signChanges(g) == 0) return;
  if (t1 - t0 < 1e-14) {
    out.push_back((t0 + t1) / 2);
    return;
  }
  std::vector<double> l, r;
  halves(g, l, r);
  const double m = (t0 + t1) / 2;
  if (l.back() == 0.0) out.push_back(m);  // a zero exactly at the split hides from both halves
  signChangesAt(l, t0, m, budget, out);
  signChangesAt(r, m, t1, budget, out);
}

/// (sum a_i B_i^m)(sum b_j B_j^k) in the degree m+k Bernstein basis.
std::vector<double> bernsteinProduct(const std::vector<double>& a, const std::vector<double>& b) {
  const int m = static_cast<int>(a.size()) - 1, k = static_cast<int>(b.size()) - 1;
  const std::vector<double> cm = detail::binomialRow(m), ck = detail::binomialRow(k),
                            cmk = detail::binomialRow(m + k);
  std::vector<double> out(m + k + 1, 0.0);
  for (int i = 0; i <= m; ++i)
    for (int j = 0; j <= k; ++j) out[i + j] += cm[i] * ck[j] / cmk[i + j] * a[i] * b[j];
  return out;
}

}  // namespace

void boundingBox(const Curve& original, double* lo, double* hi) {
  // (weights near 1e300 or 1e-300 scaled to near 1: their products below neither overflow nor
  // vanish; the curve is unchanged)
  Curve c = original;
  normaliseWeights(c.weights);
  const int d = c.dim;
  std::fill(lo, lo + d, INFINITY);
  std::fill(hi, hi + d, -INFINITY);
  std::vector<double> P(d);
  for (const Curve& piece : toBezier(c)) {
    const int n = piece.degree, dh = piece.homogeneousDim();
    const std::vector<double> h = piece.homogeneous();
    std::vector<double> ts = {0.0, 1.0};
    for (int k = 0; k < d && n >= 1; ++k) {
      std::vector<double> g(n);
      for (int i = 0; i < n; ++i) g[i] = h[(i + 1) * dh + k] - h[i * dh + k];
      if (piece.rational()) {
        std::vector<double> x(n + 1), w(n + 1), wd(n);
        for (int i = 0; i <= n; ++i) {
          x[i] = h[i * dh + k];
          w[i] = h[i * dh + d];
        }
        for (int i = 0; i < n; ++i) wd[i] = w[i + 1] - w[i];
        const std::vector<double> a = bernsteinProduct(g, w), b = bernsteinProduct(wd, x);
        g = a;
        for (size_t i = 0; i < g.size(); ++i) g[i] -= b[i];
      }
      int budget = 4096;
      signChangesAt(g, 0.0, 1.0, budget, ts);
    }
    CurveEvaluator e(piece);
    for (double t : ts) {
      e.point(t, P.data());
      for (int k = 0; k < d; ++k) {
        lo[k] = std::min(lo[k], P[k]);
        hi[k] = std::max(hi[k], P[k]);
      }
    }
  }
}

}  // namespace lisse::curves

#pragma once
// Lower bounds on the squared distance from a query to a (rational) Bézier piece, for the
// branch-and-bound that certifies closest points (closest_point.cpp).
//
// For a piece of homogeneous points (w_i P_i, w_i), i = 0..n, and a query x, write
// a_i = w_i (P_i - x). The squared distance is N(u) / D(u) with
//   N(u) = |sum_i B_i^n(u) a_i|^2 = sum_k N_k B_k^2n(u),  N_k = sum_{i+j=k} c_ij a_i . a_j,
//   D(u) = (sum_i B_i^n(u) w_i)^2 = sum_k D_k B_k^2n(u),  D_k = sum_{i+j=k} c_ij w_i w_j,
// c_ij = C(n,i) C(n,j) / C(2n,i+j) (products of Bernstein polynomials). With positive weights
// every D_k > 0, so N / D >= beta on the piece wherever every coefficient of
// G = N - beta D is positive (a Bernstein polynomial with positive coefficients is positive).
// This bound converges quadratically under subdivision, and is tight where the distance is
// nearly constant: at the centre of a circle G's coefficients are all (R^2 - beta) D_k, where
// the control-point boxes' bounds would need millions of subdivisions to come within 1e-12.
#include <algorithm>
#include <cmath>
#include <vector>

#include "bspline_detail.hpp"
#include "lisse/curves/bspline.hpp"

namespace lisse::curves::detail {

class DistanceBound {
 public:
  /// Degree n, dimension d, rational: h holds (w_i P_i, w_i) rows of d + 1, else P_i rows of d.
  DistanceBound(int n, int d, bool rational) : n_(n), d_(d), rational_(rational) {
    const int m = 2 * n + 1;
    const std::vector<double> cn = binomialRow(n), c2n = binomialRow(2 * n);
    c_.resize(static_cast<size_t>(n + 1) * (n + 1));
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j) c_[i * (n + 1) + j] = (i == j ? 1.0 : 2.0) * cn[i] * cn[j] / c2n[i + j];
    N_.resize(m), D_.resize(m), E_.resize(m), G_.resize(m), a_.resize(static_cast<size_t>(n + 1) * d), norm_.resize(n + 1);
  }

  /// The coefficients of N, D and E (E_k bounds the rounding of N_k) for the piece h and x.
  void set(const double* h, const double* x) {
    // (the dimension known at compile time for planar and spatial curves: this runs for every
    // run that may hold a nearer point, a few per query)
    if (d_ == 2) return setOf<2>(h, x);
    if (d_ == 3) return setOf<3>(h, x);
    setOf<0>(h, x);
  }

  /// min_k N_k / D_k: no point of the piece is nearer (squared) than this, up to rounding.
  double lower() const {
    double lb = INFINITY;
    for (size_t k = 0; k < N_.size(); ++k) lb = std::min(lb, N_[k] / D_[k]);
    return lb;
  }

  /// The local parameter (k / 2n) of the smallest N_k / D_k: where the piece comes nearest.
  double nearestParameter() const {
    size_t at = 0;
    for (size_t k = 1; k < N_.size(); ++k)
      if (N_[k] / D_[k] < N_[at] / D_[at]) at = k;
    return n_ > 0 ? double(at) / (2 * n_) : 0.0;
  }

  /// Whether the last `beyond` that failed found G convex (second differences positive).
  bool convex() const { return convex_; }

  /// True when every point of the piece is, beyond rounding, at squared distance >= beta: every
  /// coefficient of N - beta D is positive by more than its rounding; or G is convex there (its
  /// second differences positive) and its quadratic minorant about u0 (a local parameter, best
  /// near the minimum) is positive.
  bool beyond(double beta, double u0) {
    const int m = 2 * n_ + 1;
    bool positive = true;
    double margin = 0.0;
    for (int k = 0; k < m; ++k) {
      G_[k] = N_[k] - beta * D_[k];
      const double e = E_[k] + gamma_ * beta * D_[k];
      margin = std::max(margin, e);
      positive = positive && G_[k] > e;
    }
    convex_ = false;
    if (positive) return true;
    if (m < 3) return false;
    // G'' >= 2n (2n - 1) min_k (second difference) in u; G(u) >= G(u0) + G'(u0)(u - u0) +
    // G''min (u - u0)^2 / 2 >= G(u0) - G'(u0)^2 / (2 G''min)
    double second = INFINITY;
    for (int k = 0; k + 2 < m; ++k) second = std::min(second, G_[k + 2] - 2 * G_[k + 1] + G_[k]);
    if (!(second > 8 * margin)) return false;
    convex_ = true;
    const double curvature = double(m - 1) * (m - 2) * (second - 4 * margin);
    double value, slope;
    valueAndSlope(u0, value, slope);
    slope = std::abs(slope) + 4 * (m - 1) * margin;  // (G's rounding in the differences)
    return value - slope * slope / (2 * curvature) > 4 * margin;
  }

 private:
  template <int kD>
  void setOf(const double* __restrict h, const double* __restrict x) {
    const int n = n_, d = kD > 0 ? kD : d_, dh = rational_ ? d + 1 : d, m = 2 * n + 1;
    double* __restrict a = a_.data();
    double* __restrict norm = norm_.data();
    double* __restrict N = N_.data();
    double* __restrict D = D_.data();
    double* __restrict E = E_.data();
    const double* __restrict c = c_.data();
    for (int i = 0; i <= n; ++i) {
      const double w = rational_ ? h[i * dh + d] : 1.0;
      double s = 0.0;
      for (int k = 0; k < d; ++k) s += std::abs(a[i * d + k] = h[i * dh + k] - w * x[k]);
      norm[i] = s;
    }
    for (int k = 0; k < m; ++k) N[k] = 0.0, E[k] = 0.0, D[k] = rational_ ? 0.0 : 1.0;
    for (int i = 0; i <= n; ++i)
      for (int j = i; j <= n; ++j) {
        const double cij = c[i * (n + 1) + j];  // (doubled off the diagonal)
        double dot = 0.0;
        for (int k = 0; k < d; ++k) dot += a[i * d + k] * a[j * d + k];
        N[i + j] += cij * dot;
        E[i + j] += cij * norm[i] * norm[j];
        if (rational_) D[i + j] += cij * h[i * dh + d] * h[j * dh + d];
      }
    // rounding of the sums, the a_i (one ulp of each term) and of G below, a few ulps per
    // operation: (d + 2n + 8) eps covers them with room
    gamma_ = (d + m + 8) * 2.220446049250313e-16;
    for (int k = 0; k < m; ++k) E[k] *= gamma_;
  }

  /// G and dG/du at u (de Casteljau on G's 2n + 1 coefficients).
  void valueAndSlope(double u, double& value, double& slope) const {
    const int m = 2 * n_ + 1;
    double b[2 * kMaxDegree + 1];  // (a Curve's degree is at most kMaxDegree)
    std::copy(G_.begin(), G_.end(), b);
    for (int r = m - 1; r >= 1; --r) {
      if (r == 1) slope = (m - 1) * (b[1] - b[0]);
      for (int i = 0; i < r; ++i) b[i] = (1 - u) * b[i] + u * b[i + 1];
    }
    if (m == 1) slope = 0.0;
    value = b[0];
  }
  int n_, d_;
  bool rational_, convex_ = false;
  double gamma_ = 0.0;
  std::vector<double> c_, N_, D_, E_, G_, a_, norm_;
};

}  // namespace lisse::curves::detail

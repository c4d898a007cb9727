#pragma once
// Point and two derivatives of a curve from its Bézier pieces and their hodographs: what the
// Newton iterations of closest point and intersection evaluate, without the B-spline basis.
#include <algorithm>
#include <cstddef>
#include <vector>

#include "lisse/curves/bspline.hpp"
#include "lisse/curves/curve.hpp"
#include "lisse/curves/knots.hpp"

namespace lisse::curves::detail {

/// The curve as its Bézier pieces with their first and second hodographs (homogeneous), for
/// point + two derivatives at a parameter in O(degree^2) without the B-spline basis machinery.
class PieceEvaluator {
 public:
  explicit PieceEvaluator(const Curve& c)
      : n_(c.degree), d_(c.dim), dh_(c.homogeneousDim()), rational_(c.rational()), breaks_(c.breaks()) {
    const size_t pieces = breaks_.size() - 1, n = static_cast<size_t>(n_);
    h0_.reserve(pieces * (n + 1) * dh_);
    h1_.reserve(pieces * n * dh_);
    if (n_ >= 1) h2_.reserve(pieces * (n - 1) * dh_);
    // A Bézier curve is its own single piece (no knot insertion to find it).
    if (c.isBezier()) {
      addPiece(c.homogeneous());
    } else {
      for (const Curve& piece : toBezier(c)) addPiece(piece.homogeneous());
    }
    acc_.resize(3 * static_cast<size_t>(dh_));
  }
  /// out: (order+1) by dim, order <= 2.
  void derivatives(double t, int order, double* out) {
    // The homogeneous dimension known at compile time for the usual curves (3-D, 3-D rational
    // or 2-D rational, 2-D): the loops over it unroll; for polynomial cubics, the usual case,
    // the degree too.
    if (n_ == 3) {
      if (dh_ == 3) return derivativesOf<3, 3>(t, order, out);
      if (dh_ == 2) return derivativesOf<2, 3>(t, order, out);
    }
    if (dh_ == 3) return derivativesOf<3>(t, order, out);
    if (dh_ == 4) return derivativesOf<4>(t, order, out);
    if (dh_ == 2) return derivativesOf<2>(t, order, out);
    derivativesOf<0>(t, order, out);
  }
  void point(double t, double* out) { derivatives(t, 0, out); }
  /// Piece j's homogeneous Bézier points (degree + 1 by the homogeneous dimension).
  const double* bezier(size_t j) const { return &h0_[j * (n_ + 1) * dh_]; }
  /// The piece the next parameters are probably in (saves the search when it is).
  void expectPiece(size_t j) { piece_ = std::min(j, breaks_.size() - 2); }

 private:
  void addPiece(const std::vector<double>& h) {
    h0_.insert(h0_.end(), h.begin(), h.end());
    for (int i = 0; i < n_; ++i)
      for (int k = 0; k < dh_; ++k) h1_.push_back(n_ * (h[(i + 1) * dh_ + k] - h[i * dh_ + k]));
    for (int i = 0; i + 1 < n_; ++i)
      for (int k = 0; k < dh_; ++k)
        h2_.push_back(n_ * (n_ - 1) * (h[(i + 2) * dh_ + k] - 2 * h[(i + 1) * dh_ + k] + h[i * dh_ + k]));
  }
  template <int kDh, int kN = 0>
  void derivativesOf(double t, int order, double* out) {
    const int dh = kDh > 0 ? kDh : dh_, n = kN > 0 ? kN : n_;
    // The piece: most calls (Newton steps) stay in the previous one.
    const size_t pieces = breaks_.size() - 1;
    size_t j = piece_;
    if (!(breaks_[j] <= t && (t < breaks_[j + 1] || j + 1 == pieces))) {
      j = std::upper_bound(breaks_.begin(), breaks_.end(), t) - breaks_.begin();
      j = std::min(std::max<size_t>(j, 1), pieces) - 1;
      piece_ = j;
    }
    const double a = breaks_[j], len = breaks_[j + 1] - a, u = (t - a) / len;
    // Bernstein bases of degrees n-2, n-1, n by the triangle recursion: degree n-2 in place,
    // then one step each into the next row (on the stack, no copies: this runs several times
    // per query).
    double B[3][kMaxDegree + 1];  // degrees n, n-1, n-2
    const double v = 1 - u;
    double* w = B[2];
    w[0] = 1.0;
    for (int m = 1; m <= n - 2; ++m) {
      double saved = 0.0;
      for (int i = 0; i < m; ++i) {
        const double temp = w[i];
        w[i] = saved + v * temp;
        saved = u * temp;
      }
      w[m] = saved;
    }
    // row `to` of degree m from row `from` of degree m - 1
    auto raise = [&](const double* from, double* to, int m) {
      to[0] = v * from[0];
      for (int i = 1; i < m; ++i) to[i] = v * from[i] + u * from[i - 1];
      to[m] = u * from[m - 1];
    };
    if (n >= 2) raise(B[2], B[1], n - 1);
    else B[1][0] = 1.0;
    if (n >= 1) raise(B[1], B[0], n);
    else B[0][0] = 1.0;
    // the accumulators on the stack when their size is known
    double stackAcc[3 * (kDh > 0 ? kDh : 1)];
    double* acc = kDh > 0 ? stackAcc : acc_.data();
    double* A[3] = {&acc[0], &acc[dh], &acc[2 * dh]};
    for (int c = 0; c < 3 * dh; ++c) acc[c] = 0.0;
    const double* rows[3] = {&h0_[j * (n + 1) * dh], h1_.empty() ? nullptr : &h1_[j * n * dh],
                             h2_.empty() ? nullptr : &h2_[j * (n - 1) * dh]};
    const double scale[3] = {1.0, 1.0 / len, 1.0 / (len * len)};
    for (int k = 0; k <= 2; ++k) {
      const int terms = n + 1 - k;
      if (k > order && !rational_) break;
      if (terms <= 0 || !rows[k]) continue;
      for (int i = 0; i < terms; ++i)
        for (int c = 0; c < dh; ++c) A[k][c] += B[k][i] * rows[k][i * dh + c];
      for (int c = 0; c < dh; ++c) A[k][c] *= scale[k];
    }
    const int d = d_;
    if (!rational_) {
      for (int k = 0; k <= order; ++k)
        for (int c = 0; c < d; ++c) out[k * d + c] = A[k][c];
      return;
    }
    const double w0 = A[0][d], w1 = A[1][d], w2 = A[2][d];
    for (int c = 0; c < d; ++c) {
      const double c0 = A[0][c] / w0, c1 = (A[1][c] - w1 * c0) / w0;
      out[c] = c0;
      if (order >= 1) out[d + c] = c1;
      if (order >= 2) out[2 * d + c] = (A[2][c] - 2 * w1 * c1 - w2 * c0) / w0;
    }
  }
  int n_, d_, dh_;
  bool rational_;
  size_t piece_ = 0;
  std::vector<double> breaks_, h0_, h1_, h2_, acc_;
};

}  // namespace lisse::curves::detail

#pragma once
// Inline pieces shared by the curve and surface kernels.
#include <vector>

#include "lisse/curves/bspline.hpp"

namespace lisse::curves::detail {

/// Piegl & Tiller A2.2: the p+1 non-zero basis functions at u in knot span `span`. P > 0: the
/// degree known at compile time (unrolled by the compiler); P == 0: the runtime degree p.
template <int P>
inline void basisA22(const double* U, int p, int span, double u, double* N) {
  constexpr int kSize = P > 0 ? P + 1 : kMaxDegree + 1;
  const int degree = P > 0 ? P : p;
  double left[kSize], right[kSize];
  N[0] = 1.0;
  for (int j = 1; j <= degree; ++j) {
    left[j] = u - U[span + 1 - j];
    right[j] = U[span + j] - u;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      const double temp = N[r] / (right[r + 1] + left[j - r]);
      N[r] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    N[j] = saved;
  }
}

template <int P>
inline void basisFixed(const double* U, int span, double u, double* N) {
  basisA22<P>(U, P, span, u, N);
}

/// Homogeneous control points (w P, w) when weights are given, else a copy: n by dh.
inline std::vector<double> homogeneousPoints(const double* ctrl, size_t n, int d, const double* w,
                                             int& dh) {
  dh = w ? d + 1 : d;
  std::vector<double> h(n * dh);
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < d; ++c) h[i * dh + c] = w ? w[i] * ctrl[i * d + c] : ctrl[i * d + c];
    if (w) h[i * dh + d] = w[i];
  }
  return h;
}

/// Span lookup in O(1) for any knot vector: the domain is cut into uniform buckets, each holding
/// the span at its start; a short forward scan finishes (exact, the bucket only seeds it).
/// Falls back to findSpan outside the domain.
struct SpanFinder {
  const double* U;
  int nCtrl, p;
  double lo, hi;
  int buckets;
  std::vector<int> table;
  SpanFinder(const double* knots, int n, int degree)
      : U(knots), nCtrl(n), p(degree), lo(knots[degree]), hi(knots[n]), buckets(4 * n + 4) {
    table.resize(buckets + 1);
    for (int b = 0; b <= buckets; ++b)
      table[b] = findSpan(U, nCtrl, p, lo + (hi - lo) * b / buckets, p);
  }
  int operator()(double u) const {
    if (!(u >= lo && u < hi)) return findSpan(U, nCtrl, p, u, p);
    // (u - lo) / (hi - lo) is in [0, 1]: a precomputed buckets / (hi - lo) was inf for a
    // denormal domain, and 0 * inf = NaN cast to int indexed far outside the table (a crash)
    const double x = (u - lo) / (hi - lo) * buckets;
    const int b = x < buckets ? static_cast<int>(x) : buckets;
    int k = table[b];
    while (k > p && u < U[k]) --k;  // rounding of the bucket index
    while (k < nCtrl - 1 && u >= U[k + 1]) ++k;
    return k;
  }
};

void checkWeights(const double* w, size_t n);
/// Throws std::invalid_argument naming `name` for an order above kMaxRationalOrder.
void checkRationalOrder(int order, const char* name);
std::vector<double> binomialRow(int n);  // C(n, 0..n)

}  // namespace lisse::curves::detail

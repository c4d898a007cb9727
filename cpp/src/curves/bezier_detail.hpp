#pragma once
// Inline pieces shared by flattening, sampling, intersection and polyline distances: halving by
// de Casteljau in homogeneous coordinates, projection, point-segment distance, chord deviation.
#include <algorithm>
#include <cmath>
#include <vector>

namespace lisse::curves::detail {

/// De Casteljau at 1/2 of h (n1 rows of dh): left and right halves, n1 rows each. right may be
/// h itself (halving in place); left must not overlap either. The triangle is reduced inside
/// `right`, whose row n1-1-k is final after k steps: no scratch.
inline void halve(const double* h, int n1, int dh, double* left, double* right) {
  if (right != h) std::copy(h, h + static_cast<size_t>(n1) * dh, right);
  double* w = right;
  for (int k = 0; k < n1; ++k) {
    for (int j = 0; j < dh; ++j) left[k * dh + j] = w[j];
    for (int i = 0; i + 1 < n1 - k; ++i)
      for (int j = 0; j < dh; ++j) w[i * dh + j] = 0.5 * (w[i * dh + j] + w[(i + 1) * dh + j]);
  }
}

/// Projected points (divided by the last homogeneous coordinate when rational): n1 by d.
inline void project(const double* h, int n1, int dh, bool rational, double* P) {
  const int d = rational ? dh - 1 : dh;
  for (int i = 0; i < n1; ++i)
    for (int k = 0; k < d; ++k) P[i * d + k] = rational ? h[i * dh + k] / h[i * dh + d] : h[i * dh + k];
}

/// Squared distance of v from the segment a b (all d coordinates).
inline double segmentDistance2(const double* v, const double* a, const double* b, int d) {
  double L2 = 0.0, s = 0.0;
  for (int k = 0; k < d; ++k) {
    L2 += (b[k] - a[k]) * (b[k] - a[k]);
    s += (v[k] - a[k]) * (b[k] - a[k]);
  }
  s = L2 > 0 ? std::clamp(s / L2, 0.0, 1.0) : 0.0;
  double e = 0.0;
  for (int k = 0; k < d; ++k) {
    const double x = v[k] - a[k] - s * (b[k] - a[k]);
    e += x * x;
  }
  return e;
}

/// Largest distance of the points P (n1 by d) from the segment P[0] P[n1-1].
inline double chordDeviation(const double* P, int n1, int d) {
  const double* b = P + static_cast<size_t>(n1 - 1) * d;
  double worst = 0.0;
  for (int i = 1; i + 1 < n1; ++i) worst = std::max(worst, segmentDistance2(P + static_cast<size_t>(i) * d, P, b, d));
  return std::sqrt(worst);
}

}  // namespace lisse::curves::detail

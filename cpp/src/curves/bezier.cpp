#include "lisse/curves/bezier.hpp"

#include <stdexcept>
#include <string>
#include <vector>

#include "parallel.hpp"

namespace lisse::curves {
namespace {

constexpr int kMaxBernsteinDegree = 64;

// Homogeneous control points (w P, w) when weights are given, else a copy: (n+1) by dh.
std::vector<double> homogeneous(const double* ctrl, int n, int d, const double* w, int& dh) {
  dh = w ? d + 1 : d;
  std::vector<double> h(static_cast<size_t>(n + 1) * dh);
  for (int i = 0; i <= n; ++i) {
    const double wi = w ? w[i] : 1.0;
    for (int c = 0; c < d; ++c) h[i * dh + c] = w ? wi * ctrl[i * d + c] : ctrl[i * d + c];
    if (w) h[i * dh + d] = wi;
  }
  return h;
}

inline void store(const double* acc, int d, bool rational, double* o) {
  if (rational) {  // divided, not times 1 / w: that overflows for weights below 1e-308
    for (int c = 0; c < d; ++c) o[c] = acc[c] / acc[d];
  } else {
    for (int c = 0; c < d; ++c) o[c] = acc[c];
  }
}

// Degree N, homogeneous width DH, compile-time: the basis in closed form, unrolled sums.
template <int N, int DH, bool R>
void bernsteinFixed(const double* P, const double* t, size_t count, double lo, double hi,
                    Outside o, double* out) {
  constexpr int d = R ? DH - 1 : DH;
  detail::parallelChunks(count, [&](size_t b, size_t e) {
    for (size_t k = b; k < e; ++k) {
      const double x = applyOutside(t[k], lo, hi, o), s = 1.0 - x;
      double B[N + 1];
      if constexpr (N == 1) {
        B[0] = s; B[1] = x;
      } else if constexpr (N == 2) {
        B[0] = s * s; B[1] = 2.0 * s * x; B[2] = x * x;
      } else {
        const double s2 = s * s, x2 = x * x;
        B[0] = s2 * s; B[1] = 3.0 * x * s2; B[2] = 3.0 * x2 * s; B[3] = x2 * x;
      }
      double acc[DH];
      for (int c = 0; c < DH; ++c) acc[c] = B[0] * P[c];
      for (int i = 1; i <= N; ++i)
        for (int c = 0; c < DH; ++c) acc[c] += B[i] * P[i * DH + c];
      store(acc, d, R, out + k * d);
    }
  });
}

void bernsteinGeneric(const double* P, int n, int dh, bool rational, const double* t, size_t count,
                      Outside o, double* out) {
  const int d = rational ? dh - 1 : dh;
  std::vector<double> binom(n + 1);
  binom[0] = 1.0;
  for (int i = 1; i <= n; ++i) binom[i] = binom[i - 1] * (n - i + 1) / i;
  detail::parallelChunks(count, [&](size_t b, size_t e) {
    std::vector<double> tp(n + 1), acc(dh);
    for (size_t k = b; k < e; ++k) {
      const double x = applyOutside(t[k], 0.0, 1.0, o), s = 1.0 - x;
      tp[0] = 1.0;
      for (int i = 1; i <= n; ++i) tp[i] = tp[i - 1] * x;
      for (int c = 0; c < dh; ++c) acc[c] = 0.0;
      double sp = 1.0;  // s^(n-i), built from i = n down
      for (int i = n; i >= 0; --i, sp *= s) {
        const double B = binom[i] * tp[i] * sp;
        for (int c = 0; c < dh; ++c) acc[c] += B * P[i * dh + c];
      }
      store(acc.data(), d, rational, out + k * d);
    }
  });
}

void deCasteljau(const double* P, int n, int dh, bool rational, const double* t, size_t count,
                 Outside o, double* out) {
  const int d = rational ? dh - 1 : dh;
  const size_t m = static_cast<size_t>(n + 1) * dh;
  detail::parallelChunks(count, [&](size_t b, size_t e) {
    std::vector<double> Q(m);
    for (size_t k = b; k < e; ++k) {
      const double x = applyOutside(t[k], 0.0, 1.0, o), s = 1.0 - x;
      std::copy(P, P + m, Q.begin());
      for (int r = 1; r <= n; ++r)
        for (int i = 0; i <= n - r; ++i)
          for (int c = 0; c < dh; ++c) Q[i * dh + c] = s * Q[i * dh + c] + x * Q[(i + 1) * dh + c];
      store(Q.data(), d, rational, out + k * d);
    }
  });
}

template <int N>
bool dispatchFixed(const double* P, int dh, bool r, const double* t, size_t count, Outside o,
                   double* out) {
  switch (r ? dh * 2 + 1 : dh * 2) {
    case 4: bernsteinFixed<N, 2, false>(P, t, count, 0, 1, o, out); return true;
    case 6: bernsteinFixed<N, 3, false>(P, t, count, 0, 1, o, out); return true;
    case 8: bernsteinFixed<N, 4, false>(P, t, count, 0, 1, o, out); return true;
    case 7: bernsteinFixed<N, 3, true>(P, t, count, 0, 1, o, out); return true;
    case 9: bernsteinFixed<N, 4, true>(P, t, count, 0, 1, o, out); return true;
    default: return false;
  }
}

}  // namespace

void bezierEvaluate(const double* ctrl, int n, int d, const double* weights, const double* t,
                    size_t N, BezierMethod m, Outside o, double* out) {
  if (n < 0) throw std::invalid_argument("control_points: need at least one point");
  if (d < 1) throw std::invalid_argument("control_points: need at least one coordinate");
  if (weights)
    for (int i = 0; i <= n; ++i)
      if (!(weights[i] > 0))
        throw std::invalid_argument("weights[" + std::to_string(i) + "] must be > 0");
  checkParameters(t, N, 0.0, 1.0, o, "t");
  int dh = 0;
  const std::vector<double> P = homogeneous(ctrl, n, d, weights, dh);
  const bool r = weights != nullptr;
  if (m == BezierMethod::Bernstein) {
    if (n == 1 && dispatchFixed<1>(P.data(), dh, r, t, N, o, out)) return;
    if (n == 2 && dispatchFixed<2>(P.data(), dh, r, t, N, o, out)) return;
    if (n == 3 && dispatchFixed<3>(P.data(), dh, r, t, N, o, out)) return;
    // Beyond, C(n, i) t^i (1-t)^(n-i) meets an overflowing C(n, i) (n > 1029) times an
    // underflowed power: NaN, not the curve. De Casteljau is exact there, in O(n^2).
    if (n <= kMaxBernsteinDegree) {
      bernsteinGeneric(P.data(), n, dh, r, t, N, o, out);
      return;
    }
  }
  deCasteljau(P.data(), n, dh, r, t, N, o, out);
}

void bezierSplit(const double* ctrl, int n, int d, double t, double* left, double* right) {
  std::vector<double> Q(ctrl, ctrl + static_cast<size_t>(n + 1) * d);
  const double s = 1.0 - t;
  for (int c = 0; c < d; ++c) {
    left[c] = Q[c];
    right[n * d + c] = Q[n * d + c];
  }
  for (int r = 1; r <= n; ++r) {
    for (int i = 0; i <= n - r; ++i)
      for (int c = 0; c < d; ++c) Q[i * d + c] = s * Q[i * d + c] + t * Q[(i + 1) * d + c];
    for (int c = 0; c < d; ++c) {
      left[r * d + c] = Q[c];
      right[(n - r) * d + c] = Q[(n - r) * d + c];
    }
  }
}

}  // namespace lisse::curves

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "lisse/curves/bezier.hpp"
#include "parallel.hpp"

namespace lisse::curves {

void bezierTriangleEvaluate(const double* ctrl, int n, int d, const double* weights,
                            const double* st, size_t N, Outside o, double* out) {
  if (n < 0) throw std::invalid_argument("degree must be >= 0");
  const int m = (n + 1) * (n + 2) / 2;
  if (weights)
    for (int i = 0; i < m; ++i)
      if (!(weights[i] > 0))
        throw std::invalid_argument("weights[" + std::to_string(i) + "] must be > 0");
  for (size_t k = 0; k < N; ++k) {
    const double s = st[2 * k], t = st[2 * k + 1];
    const bool bad = std::isnan(s) || std::isnan(t) ||
                     (o == Outside::Error && (s < 0 || t < 0 || s + t > 1));
    if (bad) {
      std::ostringstream msg;
      msg.precision(17);
      msg << "st[" << k << "] = (" << s << ", " << t << ") is "
          << (std::isnan(s) || std::isnan(t) ? "NaN" : "outside the triangle s, t >= 0, s + t <= 1");
      throw std::invalid_argument(msg.str());
    }
  }
  const bool r = weights != nullptr;
  const int dh = r ? d + 1 : d;
  std::vector<double> P(static_cast<size_t>(m) * dh);
  for (int i = 0; i < m; ++i) {
    const double w = r ? weights[i] : 1.0;
    for (int c = 0; c < d; ++c) P[i * dh + c] = r ? w * ctrl[i * d + c] : ctrl[i * d + c];
    if (r) P[i * dh + d] = w;
  }
  auto index = [](int deg, int i, int j) { return j * (deg + 1) - j * (j - 1) / 2 + i; };
  detail::parallelChunks(N, [&](size_t b, size_t e) {
    std::vector<double> A(P.size()), B(P.size());
    for (size_t k = b; k < e; ++k) {
      double s = st[2 * k], t = st[2 * k + 1];
      if (o == Outside::Clamp) {
        s = std::max(s, 0.0);
        t = std::max(t, 0.0);
        if (s + t > 1) {
          const double sum = s + t;
          s /= sum;
          t /= sum;
        }
      }
      const double l1 = 1.0 - s - t;
      std::copy(P.begin(), P.end(), A.begin());
      for (int deg = n; deg > 0; --deg) {  // A holds a degree-deg array; B gets degree deg-1
        for (int j = 0; j < deg; ++j)
          for (int i = 0; i + j < deg; ++i) {
            const double* p0 = &A[index(deg, i, j) * dh];
            const double* p1 = &A[index(deg, i + 1, j) * dh];
            const double* p2 = &A[index(deg, i, j + 1) * dh];
            double* q = &B[index(deg - 1, i, j) * dh];
            for (int c = 0; c < dh; ++c) q[c] = l1 * p0[c] + s * p1[c] + t * p2[c];
          }
        std::swap(A, B);
      }
      double* res = out + k * d;
      const double w = r ? A[d] : 1.0;  // divided: 1 / w overflows for w below 1e-308
      for (int c = 0; c < d; ++c) res[c] = A[c] / w;
    }
  });
}

}  // namespace lisse::curves

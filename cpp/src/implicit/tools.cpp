// Point-in-polygon and sampled ranges (tools.hpp).
#include "lisse/implicit/tools.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <vector>

#include "lisse/core/interrupt.hpp"
#include "lisse/implicit/eval.hpp"

namespace lisse::implicit {

void pointInPolygon(const double* v, size_t n, const double* p, size_t m, uint8_t* inside) {
  for (size_t q = 0; q < m; ++q) {
    core::pollInterrupt();  // each query walks every edge: a million-edge polygon takes long
    const double tx = p[2 * q], ty = p[2 * q + 1];
    bool in = false;
    for (size_t i = 0, j = n - 1; i < n; j = i++) {
      const double xi = v[2 * i], yi = v[2 * i + 1], xj = v[2 * j], yj = v[2 * j + 1];
      if ((yi > ty) != (yj > ty) && tx < (xj - xi) * (ty - yi) / (yj - yi) + xi) in = !in;
    }
    inside[q] = in;
  }
}

void sampledRanges(const Tape& tape, const double* c, const double* h, size_t S, int samples,
                   double* out) {
  if (samples < 2) throw std::invalid_argument("samples: expected >= 2");
  const int d = tape.dims();
  std::vector<double> t(samples);  // as numpy.linspace(-1, 1, samples)
  const double step = 2.0 / (samples - 1);
  for (int i = 0; i < samples; ++i) t[i] = i * step - 1.0;
  t[samples - 1] = 1.0;
  size_t total = 1;
  for (int a = 0; a < d; ++a) total *= static_cast<size_t>(samples);
  constexpr size_t kBlock = 1 << 16;
  std::vector<double> pts(kBlock * d), vals(kBlock);
  for (size_t k = 0; k < S; ++k) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (size_t start = 0; start < total; start += kBlock) {
      core::pollInterrupt();
      const size_t m = std::min(kBlock, total - start);
      for (size_t r = 0; r < m; ++r) {
        size_t idx = start + r;
        for (int a = d - 1; a >= 0; --a) {  // the last axis fastest, as meshgrid(ij).reshape
          pts[r * d + a] = c[a] + h[k] * t[idx % samples];
          idx /= samples;
        }
      }
      evalPoints(tape, pts.data(), m, vals.data());
      for (size_t r = 0; r < m; ++r) lo = std::min(lo, vals[r]), hi = std::max(hi, vals[r]);
    }
    out[k] = hi - lo;
  }
}

}  // namespace lisse::implicit

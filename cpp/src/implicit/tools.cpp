// Point-in-polygon and sampled ranges (tools.hpp).
#include "lisse/implicit/tools.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <limits>
#include <stdexcept>
#include <vector>

#include "lisse/core/interrupt.hpp"
#include "lisse/implicit/eval.hpp"

namespace lisse::implicit {
namespace {

/// Where the ray's line y = ty meets edge (i, j), operation for operation as W. R. Franklin's
/// test computes it: the accelerated test below must reproduce its answers bit for bit,
/// boundary points included.
inline double crossingX(const double* e, double ty) {
  return (e[2] - e[0]) * (ty - e[1]) / (e[3] - e[1]) + e[0];
}

/// Queries sorted by y, so that the queries an edge's y-range [ylo, yhi) holds (the ones whose
/// ray it may cross) are one index range [a, b); a tree halves that order down to kLeaf
/// queries. An edge is handed down only as far as it needs to be: once it spans a node's whole
/// y-range, a conservative x-interval [L, R] bounds every crossing abscissa it can have there,
/// so the queries left of L (in the node's x order) cross it, those right of R do not, and
/// only the few between are computed. Half as tall a node halves that interval.
class PolygonTree {
 public:
  PolygonTree(const double* v, size_t n, const double* p, size_t m, uint8_t* inside)
      : inside_(inside) {
    std::vector<uint32_t> order(m);
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](uint32_t u, uint32_t w) { return p[2 * u + 1] < p[2 * w + 1]; });
    x_.resize(m), y_.resize(m), id_ = std::move(order), parity_.assign(m, 0);
    for (size_t k = 0; k < m; ++k) x_[k] = p[2 * id_[k]], y_[k] = p[2 * id_[k] + 1];
    std::vector<uint32_t> live;
    for (size_t i = 0, j = n - 1; i < n; j = i++) {
      if ((i & 0xffff) == 0) core::pollInterrupt();
      const double yi = v[2 * i + 1], yj = v[2 * j + 1];
      if (yi == yj) continue;  // never (yi > ty) != (yj > ty)
      const auto a = std::lower_bound(y_.begin(), y_.end(), std::min(yi, yj)) - y_.begin();
      const auto b = std::lower_bound(y_.begin(), y_.end(), std::max(yi, yj)) - y_.begin();
      if (a == b) continue;
      live.push_back(static_cast<uint32_t>(edges_.size()));
      edges_.push_back({{v[2 * i], yi, v[2 * j], yj}, static_cast<uint32_t>(a), static_cast<uint32_t>(b)});
    }
    std::vector<uint32_t> byX(m);
    std::iota(byX.begin(), byX.end(), 0u);
    std::stable_sort(byX.begin(), byX.end(), [&](uint32_t u, uint32_t w) { return x_[u] < x_[w]; });
    solve(0, m, byX, live);
    for (size_t k = 0; k < m; ++k) inside_[id_[k]] = parity_[k];
  }

 private:
  struct Edge {
    double c[4];    // xi, yi, xj, yj
    uint32_t a, b;  // the y-sorted queries [a, b) lie in its y-range
  };
  static constexpr size_t kLeaf = 32;
  // Handing an edge down costs about as much as computing a few dozen crossings.
  static constexpr size_t kAmbiguous = 96;

  void cross(const Edge& e, size_t q) { parity_[q] ^= x_[q] < crossingX(e.c, y_[q]); }

  /// [L, R] holding crossingX(e, ty) for every ty in [y0, y1] (e spans them), so that x < L
  /// crosses and x >= R does not; false when e is too large for the bound (it is then
  /// computed at every query).
  static bool bracket(const Edge& e, double y0, double y1, double& L, double& R) {
    if (y0 == y1) {  // one ray line: the crossing itself, exactly
      L = R = crossingX(e.c, y0);
      return true;
    }
    const double xi = e.c[0], xj = e.c[2], dy = std::abs(e.c[3] - e.c[1]);
    constexpr double kHuge = 0x1p1020;
    if (!(std::max({std::abs(xi), std::abs(xj), std::abs(e.c[1]), std::abs(e.c[3])}) <= kHuge &&
          std::abs(xj - xi) * dy <= kHuge))
      return false;
    // Each of the five roundings of crossingX is relative (no overflow: |xj - xi| |ty - yi| <=
    // |xj - xi| |yj - yi|) except an underflowing product (2^-1075 absolute, divided by dy),
    // so |crossingX - exact| <= 7.01 u (|xi| + |xj|) + 2^-1073 / dy + 2^-1074, u = 2^-53. The
    // exact abscissa is linear in ty, so between its values at y0 and y1, each within that
    // error of crossingX there; 4 errors cover the two bounds and the rounding of L and R.
    const double err = 0x1p-50 * (std::abs(xi) + std::abs(xj)) + 0x1p-1072 / dy + 0x1p-1073;
    const double x0 = crossingX(e.c, y0), x1 = crossingX(e.c, y1);
    L = std::min(x0, x1) - 4 * err;
    R = std::max(x0, x1) + 4 * err;
    return true;
  }

  /// Queries [l, r) of the y order, byX the same queries in x order; edges: those whose query
  /// range [a, b) meets [l, r).
  void solve(size_t l, size_t r, const std::vector<uint32_t>& byX, const std::vector<uint32_t>& edges) {
    core::pollInterrupt();
    const size_t mid = l + (r - l) / 2, size = r - l;
    const bool leaf = size <= kLeaf;
    std::vector<double> xs(size);
    for (size_t k = 0; k < size; ++k) xs[k] = x_[byX[k]];
    std::vector<uint8_t> flip(size + 1, 0);  // flip[k]: the queries before byX[k] all cross
    std::vector<uint32_t> left, right;
    for (size_t n = 0; n < edges.size(); ++n) {
      if ((n & 0xfff) == 0) core::pollInterrupt();
      if (n + 16 < edges.size()) __builtin_prefetch(&edges_[edges[n + 16]]);  // (lists are sparse)
      const Edge& e = edges_[edges[n]];
      const size_t a = std::max<size_t>(e.a, l), b = std::min<size_t>(e.b, r);
      double L, R;
      if (leaf || (a == l && b == r && !bracket(e, y_[l], y_[r - 1], L, R))) {
        for (size_t q = a; q < b; ++q) cross(e, q);
        continue;
      }
      if (a == l && b == r) {
        const size_t k0 = std::lower_bound(xs.begin(), xs.end(), L) - xs.begin();
        const size_t k1 = std::lower_bound(xs.begin() + k0, xs.end(), R) - xs.begin();
        if (k1 - k0 <= kAmbiguous) {
          flip[k0] ^= 1;  // x < L: left of every crossing the edge can have here
          for (size_t k = k0; k < k1; ++k) cross(e, byX[k]);
          continue;  // (x >= R: right of them)
        }
      }
      if (a < mid) left.push_back(edges[n]);
      if (b > mid) right.push_back(edges[n]);
    }
    uint8_t acc = 0;
    for (size_t k = size; k-- > 0;) parity_[byX[k]] ^= acc ^= flip[k + 1];
    if (leaf) return;
    xs = {};
    std::vector<uint32_t> lx, rx;  // byX split, each in x order still
    lx.reserve(mid - l), rx.reserve(r - mid);
    for (uint32_t q : byX) (q < mid ? lx : rx).push_back(q);
    if (!left.empty()) solve(l, mid, lx, left);
    left = {}, lx = {};
    if (!right.empty()) solve(mid, r, rx, right);
  }

  uint8_t* inside_;
  std::vector<double> x_, y_;      // queries in y order
  std::vector<uint32_t> id_;       // their input positions
  std::vector<uint8_t> parity_;
  std::vector<Edge> edges_;
};

}  // namespace


void pointInPolygon(const double* v, size_t n, const double* p, size_t m, uint8_t* inside) {
  if (n > UINT32_MAX || m > UINT32_MAX)
    throw std::invalid_argument("pointInPolygon: more than 2^32 - 1 vertices or points");
  for (size_t k = 0; k < 2 * n; ++k)
    if (!std::isfinite(v[k])) throw std::invalid_argument("pointInPolygon: non-finite vertex");
  for (size_t k = 0; k < 2 * m; ++k)
    if (!std::isfinite(p[k])) throw std::invalid_argument("pointInPolygon: non-finite point");
  PolygonTree{v, n, p, m, inside};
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

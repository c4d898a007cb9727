// Crossing location and chaining shared by the quadtree and 4-8 curve methods.
#include "polylines.hpp"

#include <cmath>

#include "lisse/core/interrupt.hpp"
#include "lisse/implicit/eval.hpp"

namespace lisse::implicit::detail {

void locateCrossings(const Tape& tape, Locate locate, double tolerance, std::vector<double> pa,
                     std::vector<double> pb, std::vector<double> fa, std::vector<double> fb,
                     double* out, int64_t* pointEvals) {
  const size_t V = fa.size();
  if (locate == Locate::Midpoint || locate == Locate::Linear) {
    for (size_t q = 0; q < V; ++q) {
      const double t = locate == Locate::Midpoint ? 0.5 : crossingFraction(fa[q], fb[q]);
      for (int c = 0; c < 2; ++c) out[2 * q + c] = pa[2 * q + c] + t * (pb[2 * q + c] - pa[2 * q + c]);
    }
    return;
  }
  // bisection on [pa, pb], all edges at once
  std::vector<size_t> active(V);
  for (size_t q = 0; q < V; ++q) active[q] = q;
  for (int it = 0; it < 80 && !active.empty(); ++it) {
    core::pollInterrupt();
    std::vector<double> pts;
    pts.reserve(2 * active.size());
    for (size_t q : active)
      for (int c = 0; c < 2; ++c) pts.push_back(0.5 * (pa[2 * q + c] + pb[2 * q + c]));
    std::vector<double> fv(active.size());
    evalPoints(tape, pts.data(), active.size(), fv.data());
    *pointEvals += static_cast<int64_t>(active.size());
    std::vector<size_t> next;
    for (size_t r = 0; r < active.size(); ++r) {
      const size_t q = active[r];
      const double m0 = pts[2 * r], m1 = pts[2 * r + 1];
      out[2 * q] = m0, out[2 * q + 1] = m1;
      const bool collapsed = (m0 == pa[2 * q] && m1 == pa[2 * q + 1]) ||
                             (m0 == pb[2 * q] && m1 == pb[2 * q + 1]);
      if (std::isnan(fv[r])) {  // f undefined inside the bracket: keep it (its ends are
        const double t = crossingFraction(fa[q], fb[q]);  // finite, of opposite signs)
        for (int c = 0; c < 2; ++c) out[2 * q + c] = pa[2 * q + c] + t * (pb[2 * q + c] - pa[2 * q + c]);
        continue;
      }
      if (std::fabs(fv[r]) <= tolerance || collapsed) continue;
      if ((fv[r] < 0) == (fa[q] < 0)) pa[2 * q] = m0, pa[2 * q + 1] = m1, fa[q] = fv[r];
      else pb[2 * q] = m0, pb[2 * q + 1] = m1, fb[q] = fv[r];
      next.push_back(q);
    }
    active = std::move(next);
  }
}

void chainSegments(const std::vector<std::pair<int32_t, int32_t>>& segs, size_t V,
                   CurveResult& res) {
  std::vector<int32_t> nextV(V, -1);
  std::vector<char> hasIn(V, 0), used(V, 0);
  for (const auto& [a, b] : segs) {
    nextV[a] = b;
    hasIn[b] = 1;
  }
  auto walk = [&](int32_t s0) {
    int32_t v = s0;
    bool isClosed = false;
    while (v >= 0 && !used[v]) {
      used[v] = 1;
      res.chainVertices.push_back(v);
      v = nextV[v];
      if (v == s0) {
        isClosed = true;
        res.chainVertices.push_back(v);
        break;
      }
    }
    res.chainOffsets.push_back(static_cast<int32_t>(res.chainVertices.size()));
    res.closed.push_back(isClosed);
  };
  for (size_t q = 0; q < V; ++q)
    if (!hasIn[q] && !used[q]) walk(static_cast<int32_t>(q));
  for (size_t q = 0; q < V; ++q)
    if (!used[q]) walk(static_cast<int32_t>(q));
}

}  // namespace lisse::implicit::detail

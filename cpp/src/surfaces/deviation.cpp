// parametricDeviation: how far a tessellation's flat triangles are from the surface, measured
// through the vertices' parameters (see tessellate.hpp).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "lisse/surfaces/tessellate.hpp"

namespace lisse::surfaces {

double parametricDeviation(const Surface& s, const Mesh& mesh, const double* uv, int samples) {
  if (samples < 1 || samples > 1024)
    throw std::invalid_argument("samples: expected 1..1024, got " + std::to_string(samples));
  if (s.dimension() > 3)
    throw std::invalid_argument("parametric_deviation: the surface must have at most 3 coordinates");
  const Domain& dom = s.domain();
  const auto& P = mesh.points();
  const auto& off = mesh.faceOffsets();
  const auto& fv = mesh.faceVertices();
  auto point = [&](int32_t v) { return glm::dvec3(P[3 * v], P[3 * v + 1], P[3 * v + 2]); };

  std::vector<glm::dvec2> bary;  // (b1, b2); b0 = 1 - b1 - b2
  for (int a = 0; a <= samples; ++a)
    for (int b = 0; b <= samples - a; ++b)
      bary.emplace_back(static_cast<double>(a) / samples, static_cast<double>(b) / samples);

  // A triangle spanning more than half a closed period has a welded seam vertex (carried at the
  // low end): that corner is taken at the high end instead.
  auto unwrap = [](double* c, bool closed, double lo, double hi) {
    if (!closed) return;
    const double mn = std::min({c[0], c[1], c[2]}), mx = std::max({c[0], c[1], c[2]});
    if (mx - mn > (hi - lo) / 2)
      for (int k = 0; k < 3; ++k)
        if (c[k] == lo) c[k] = hi;
  };

  constexpr size_t kBatch = size_t(1) << 20;
  const int d = s.dimension();
  std::vector<double> q, S;
  std::vector<glm::dvec3> lin;
  double worst = 0.0;
  auto flush = [&]() {
    const size_t n = lin.size();
    if (n == 0) return;
    S.resize(n * d);
    s.evaluate(q.data(), n, S.data());
    for (size_t k = 0; k < n; ++k) {
      glm::dvec3 p(0.0);
      for (int c = 0; c < d; ++c) p[c] = S[k * d + c];
      // scaled by the largest component: glm::distance squares it, and a sphere of radius
      // 1e300 deviated by "inf"
      const glm::dvec3 e = glm::abs(p - lin[k]);
      const double m = std::max({e.x, e.y, e.z});
      if (m > 0) worst = std::max(worst, m * glm::length(e / m));
    }
    q.clear();
    lin.clear();
  };
  for (int32_t f = 0; f < mesh.numFaces(); ++f)
    for (int32_t k = off[f] + 1; k + 1 < off[f + 1]; ++k) {
      const int32_t v[3] = {fv[off[f]], fv[k], fv[k + 1]};
      double us[3], vs[3];
      for (int i = 0; i < 3; ++i) us[i] = uv[2 * v[i]], vs[i] = uv[2 * v[i] + 1];
      unwrap(us, dom.closedU, dom.u0, dom.u1);
      unwrap(vs, dom.closedV, dom.v0, dom.v1);
      const glm::dvec2 t0(us[0], vs[0]), t1(us[1], vs[1]), t2(us[2], vs[2]);
      const glm::dvec3 p0 = point(v[0]), p1 = point(v[1]), p2 = point(v[2]);
      for (const glm::dvec2& b : bary) {
        const double b0 = 1 - b.x - b.y;
        const glm::dvec2 t = b0 * t0 + b.x * t1 + b.y * t2;
        q.push_back(std::clamp(t.x, dom.u0, dom.u1));
        q.push_back(std::clamp(t.y, dom.v0, dom.v1));
        lin.push_back(b0 * p0 + b.x * p1 + b.y * p2);
      }
      if (lin.size() >= kBatch) flush();
    }
  flush();
  return worst;
}

}  // namespace lisse::surfaces

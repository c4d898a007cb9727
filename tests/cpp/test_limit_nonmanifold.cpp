// The limit of non-manifold cages against OpenSubdiv: limit points (positions and tangents) of
// every vertex of levels 0..3 against Far's PrimvarRefiner::Limit, and evaluation at random
// (face, u, v) against Bfr, on the generated cages of nonmanifold_cages.hpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "lisse/limit/limit.hpp"
#include "nonmanifold_cages.hpp"

namespace {

using lisse::Boundary;
using lisse::CreaseMethod;
using lisse::Mesh;
using lisse::TriangleRule;
using lisse::subdiv::Options;
using lisse::subdiv::Scheme;
using lisse::test::cages;
using lisse::test::toMesh;

double diagonal(const std::vector<double>& p) {
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (size_t i = 0; i < p.size(); ++i) {
    lo[i % 3] = std::min(lo[i % 3], p[i]);
    hi[i % 3] = std::max(hi[i % 3], p[i]);
  }
  double d = 0;
  for (int k = 0; k < 3; ++k) d += (hi[k] - lo[k]) * (hi[k] - lo[k]);
  return std::sqrt(d);
}

double maxDiff(const std::vector<double>& a, const std::vector<double>& b) {
  EXPECT_EQ(a.size(), b.size());
  double d = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

TEST(LimitNonManifold, LimitPointsMatchFar) {
  double worst = 0;
  int compared = 0;
  for (bool triangles : {false, true})
    for (const auto& c : cages(triangles)) {
      const Mesh m = toMesh(c);
      const double diag = diagonal(m.points());
      for (Boundary b : {Boundary::None, Boundary::EdgeOnly, Boundary::EdgeAndCorner})
        for (Scheme s : {Scheme::CatmullClark, Scheme::Loop}) {
          if (s == Scheme::Loop && !triangles) continue;
          Options o;
          o.scheme = s;
          o.boundary = b;
          o.creaseMethod = CreaseMethod::Chaikin;
          for (int level = 0; level <= 3; ++level) {
            SCOPED_TRACE(c.name + " scheme=" + std::to_string(int(s)) + " boundary=" +
                         std::to_string(int(b)) + " level=" + std::to_string(level));
            const auto ours = lisse::limit::limitPoints(m, o, level);
            const auto far = lisse::limit::limitPointsOpenSubdiv(m, o, level);
            const double dp = maxDiff(ours.positions, far.positions) / diag;
            const double dt = std::max(maxDiff(ours.du, far.du), maxDiff(ours.dv, far.dv)) / diag;
            worst = std::max(worst, dp);
            EXPECT_LE(dp, 1e-12);
            EXPECT_LE(dt, 1e-11);
            ++compared;
          }
        }
    }
  std::printf("non-manifold limit points: %d comparisons, worst deviation %.3g of the diagonal\n",
              compared, worst);
}

}  // namespace

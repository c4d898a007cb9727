// The limit layer without Python: tessellation (watertight, per-face rates, points on the limit
// as Bfr evaluates them), closest points (offset points recovered, NaN refused), limit points and
// face-varying refinement / evaluation against OpenSubdiv's Far and Bfr.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "lisse/limit/closest_point.hpp"
#include "lisse/limit/limit.hpp"
#include "lisse/limit/tessellate.hpp"
#include "lisse/mesh/io.hpp"
#include "lisse/subdiv/face_varying.hpp"
#include "test_meshes.hpp"
#include "limit/domain_crossing.hpp"
#include "limit/masks.hpp"

namespace {

using lisse::Mesh;
using namespace lisse::limit;
using lisse::subdiv::Options;
using lisse::subdiv::Scheme;

std::string corpusDir() {
  const char* env = std::getenv("LISSE_CORPUS");
  return env && *env ? env : LISSE_CORPUS_DIR;
}
Mesh corpus(const std::string& name) {
  return Mesh::fromData(lisse::io::readMesh(corpusDir() + "/" + name + ".obj"));
}

double maxAbsDiff(const double* a, const double* b, size_t n) {
  double m = 0;
  for (size_t i = 0; i < n; ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

TEST(Tessellate, WatertightAndOnTheLimitAsBfrEvaluatesIt) {
  for (const char* name : {"catmark_cube", "catmark_pyramid", "catmark_hole_test1", "loop_icosahedron"}) {
    const Mesh cage = corpus(name);
    Options o;
    o.boundary = lisse::Boundary::EdgeOnly;
    if (std::string(name).rfind("loop", 0) == 0) o.scheme = Scheme::Loop;
    const Tessellation t = tessellate(cage, o, nullptr, 4);
    EXPECT_TRUE(t.mesh.isManifold()) << name;
    if (!cage.hasHoles()) {
      EXPECT_EQ(t.mesh.isClosed(), cage.isClosed()) << name;
      EXPECT_EQ(t.mesh.boundaryLoops().size(), cage.boundaryLoops().size()) << name;
    }
    // the points are Bfr's limit at the pattern's (face, u, v)
    const TessellationPattern pat = tessellationPattern(cage, o, nullptr, 4);
    ASSERT_TRUE(std::is_sorted(pat.faces.begin(), pat.faces.end()));
    const Evaluation bfr = evaluateOpenSubdiv(cage, o, pat.faces.data(), pat.uv.data(),
                                              static_cast<int64_t>(pat.faces.size()), 0);
    EXPECT_LT(maxAbsDiff(t.mesh.points().data(), bfr.positions.data(), bfr.positions.size()), 1e-10)
        << name;
    for (size_t i = 0; i < t.normals.size(); i += 3) {
      const double l = std::hypot(t.normals[i], t.normals[i + 1], t.normals[i + 2]);
      ASSERT_NEAR(l, 1.0, 1e-12) << name << " normal " << i / 3;
    }
  }
}

TEST(Tessellate, PerFaceRatesLeaveNoTJunction) {
  const Mesh cage = corpus("catmark_nonquads");
  std::mt19937 rng(3);
  std::vector<int32_t> rates(cage.numFaces());
  for (auto& r : rates) r = 1 + static_cast<int32_t>(rng() % 6);
  const Tessellation t = tessellate(cage, Options{}, rates.data());
  EXPECT_TRUE(t.mesh.isManifold());
  EXPECT_EQ(t.mesh.isClosed(), cage.isClosed());
  EXPECT_EQ(t.mesh.boundaryLoops().size(), cage.boundaryLoops().size());
  const Tessellation uniform = tessellate(cage, Options{}, nullptr, 6);
  EXPECT_LT(t.mesh.numVertices(), uniform.mesh.numVertices());
  std::vector<int32_t> bad(cage.numFaces(), 0);
  EXPECT_THROW(tessellate(cage, Options{}, bad.data()), std::invalid_argument);
}

TEST(ClosestPoint, RecoversOffsetPointsAndRefusesNaN) {
  const Mesh cage = lisse::test::cube();
  const Options o;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0.02, 0.98);
  const int n = 200;
  std::vector<int32_t> faces(n);
  std::vector<double> uv(2 * n);
  for (int i = 0; i < n; ++i) faces[i] = i % 6, uv[2 * i] = U(rng), uv[2 * i + 1] = U(rng);
  const Evaluation e = evaluate(cage, o, faces.data(), uv.data(), n, 1);
  const double h = 0.05;
  std::vector<double> q(3 * n);
  for (int i = 0; i < n; ++i) {
    const double* du = &e.du[3 * i];
    const double* dv = &e.dv[3 * i];
    double nrm[3] = {du[1] * dv[2] - du[2] * dv[1], du[2] * dv[0] - du[0] * dv[2],
                     du[0] * dv[1] - du[1] * dv[0]};
    const double l = std::hypot(nrm[0], nrm[1], nrm[2]);
    for (int k = 0; k < 3; ++k) q[3 * i + k] = e.positions[3 * i + k] + h * nrm[k] / l;
  }
  const ClosestPoints cp = closestPoints(cage, o, q.data(), n);
  for (int i = 0; i < n; ++i) {
    ASSERT_NEAR(cp.distances[i], h, 1e-9) << i;
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(cp.positions[3 * i + k], e.positions[3 * i + k], 1e-7);
  }
  q[4] = std::nan("");
  EXPECT_THROW(closestPoints(cage, o, q.data(), n), std::invalid_argument);
}

// A point on a side of a (sub-)face domain and its image across the side are the same limit
// point, as Bfr evaluates both; a boundary or non-manifold edge is not crossed.
TEST(ClosestPoint, DomainCrossingKeepsTheLimitPoint) {
  using lisse::limit::detail::DomainCrossing;
  using lisse::limit::detail::DomainPoint;
  using lisse::limit::detail::Side;
  for (const char* name : {"catmark_nonquads", "catmark_xord_boundary", "catmark_hole_test2",
                           "catmark_nonman_edges", "loop_xord_boundary", "loop_icosahedron"}) {
    const Mesh cage = corpus(name);
    Options o;
    const bool loop = std::string(name).rfind("loop", 0) == 0;
    if (loop) o.scheme = Scheme::Loop;
    const auto skip = unevaluableFaces(cage, o);
    const DomainCrossing crossing(cage, loop, skip);
    std::vector<int32_t> faces;
    std::vector<double> uv;
    int refused = 0;
    for (int32_t f = 0; f < cage.numFaces(); ++f) {
      if (skip[f]) continue;
      const int32_t n = cage.faceSizes()[f];
      const int32_t d = static_cast<int32_t>(std::ceil(std::sqrt(static_cast<double>(n))));
      for (int32_t i = 0; i < (loop || n == 4 ? 1 : n); ++i) {
        DomainPoint p;
        p.face = f;
        if (!loop && n != 4) p.lo = {i % d, i / d}, p.hi = p.lo + 0.5;
        for (double w : {0.0, 0.3, 0.5, 0.85}) {
          const glm::dvec2 a = p.lo + w * (p.hi - p.lo);
          std::vector<std::pair<Side, glm::dvec2>> sides = {{Side::UMin, {p.lo.x, a.y}},
                                                            {Side::VMin, {a.x, p.lo.y}}};
          if (loop) {
            sides.push_back({Side::Hypotenuse, {1 - w, w}});
          } else {
            sides.push_back({Side::UMax, {p.hi.x, a.y}});
            sides.push_back({Side::VMax, {a.x, p.hi.y}});
          }
          for (const auto& [side, at] : sides) {
            p.uv = at;
            DomainPoint q;
            if (!crossing.cross(p, side, q)) {
              ++refused;
              continue;
            }
            ASSERT_FALSE(skip[q.face]) << name;
            ASSERT_TRUE(q.uv.x >= q.lo.x && q.uv.x <= q.hi.x && q.uv.y >= q.lo.y && q.uv.y <= q.hi.y)
                << name << " face " << f;
            faces.insert(faces.end(), {f, q.face});
            uv.insert(uv.end(), {at.x, at.y, q.uv.x, q.uv.y});
          }
        }
      }
    }
    const Evaluation e = evaluateOpenSubdiv(cage, o, faces.data(), uv.data(),
                                            static_cast<int64_t>(faces.size()), 0);
    for (size_t k = 0; k < faces.size(); k += 2)
      for (int c = 0; c < 3; ++c)
        ASSERT_NEAR(e.positions[3 * k + c], e.positions[3 * k + 3 + c], 1e-12)
            << name << " face " << faces[k] << " (" << uv[2 * k] << ", " << uv[2 * k + 1]
            << ") -> face " << faces[k + 1] << " (" << uv[2 * k + 2] << ", " << uv[2 * k + 3] << ")";
    EXPECT_GT(faces.size(), 0u) << name;
    if (!cage.isClosed()) EXPECT_GT(refused, 0) << name;  // its boundary edges
  }
}

TEST(LimitPoints, MatchFar) {
  const Mesh cage = corpus("catmark_cube_creases1");
  const Options o;
  const LimitPoints ours = limitPoints(cage, o, 3), far = limitPointsOpenSubdiv(cage, o, 3);
  ASSERT_EQ(ours.positions.size(), far.positions.size());
  EXPECT_LT(maxAbsDiff(ours.positions.data(), far.positions.data(), ours.positions.size()), 1e-12);
}

// A cage near 1.5e308 has tangents beyond double's range (inf, as documented) but unit normals:
// the limit scales with its cage and its normals not at all, so they are those of the same cage
// divided by 2^64 (exact; OpenSubdiv's there), through either backend. (C++ had no normals:
// made from the overflowed tangents they were NaN, and Python re-evaluated the scaled cage.)
TEST(LimitNormals, FiniteForACageNearTheLargestDouble) {
  const Mesh unit = corpus("catmark_cube_creases1");
  for (const double s : {1e308, 1.5e308}) {
    std::vector<double> p = unit.points();
    const double largest = *std::max_element(p.begin(), p.end(), [](double a, double b) { return std::abs(a) < std::abs(b); });
    for (double& x : p) x *= s / std::abs(largest);
    Mesh huge(unit), small(unit);
    huge.setPoints(p);
    for (double& x : p) x = std::ldexp(x, -64);
    small.setPoints(p);
    const Options o;
    const std::vector<int32_t> faces = {0, 1, 2, 3, 4, 5};
    const std::vector<double> uv = {0.5, 0.5, 0.1, 0.2, 0.0, 0.0, 1.0, 0.3, 0.7, 0.9, 0.25, 0.0};
    for (const bool far : {false, true}) {
      const LimitPoints a = far ? limitPointsOpenSubdiv(huge, o, 3) : limitPoints(huge, o, 3);
      const Evaluation c = far ? evaluateOpenSubdiv(huge, o, faces.data(), uv.data(), 6, 1)
                               : evaluate(huge, o, faces.data(), uv.data(), 6, 1);
      // the references: OpenSubdiv's, of the cage divided by 2^64; and the same backend's
      const LimitPoints b = limitPointsOpenSubdiv(small, o, 3);
      const Evaluation d = evaluateOpenSubdiv(small, o, faces.data(), uv.data(), 6, 1);
      const Evaluation e = far ? d : evaluate(small, o, faces.data(), uv.data(), 6, 1);
      EXPECT_FALSE(std::all_of(a.du.begin(), a.du.end(), [](double x) { return std::isfinite(x); }))
          << "the premise: tangents beyond doubles";
      ASSERT_EQ(a.normals.size(), a.du.size());
      ASSERT_EQ(c.normals.size(), c.du.size());
      EXPECT_LE(maxAbsDiff(a.normals.data(), b.normals.data(), a.normals.size()), 1e-12) << s << far;
      // (Bfr approximates the limit at the extraordinary corners, uv (0, 0): 3e-12 off ours)
      EXPECT_LE(maxAbsDiff(c.normals.data(), d.normals.data(), c.normals.size()), 1e-10) << s << far;
      EXPECT_LE(maxAbsDiff(c.normals.data(), e.normals.data(), c.normals.size()), 1e-12) << s << far;
      for (size_t i = 0; i < a.normals.size(); i += 3)
        EXPECT_NEAR(std::hypot(a.normals[i], a.normals[i + 1], a.normals[i + 2]), 1.0, 1e-14);
      for (size_t i = 0; i < c.normals.size(); i += 3)
        EXPECT_NEAR(std::hypot(c.normals[i], c.normals[i + 1], c.normals[i + 2]), 1.0, 1e-14);
    }
  }
}

TEST(FaceVarying, RefinementAndEvaluationMatchOpenSubdivInEveryMode) {
  const Mesh cage = corpus("catmark_fvar_bound1");
  ASSERT_TRUE(cage.faceVarying().has_value());
  const auto& fvar = *cage.faceVarying();
  const int width = fvar.width;
  for (int mode = 0; mode < 6; ++mode) {
    Options o;
    o.boundary = lisse::Boundary::EdgeOnly;
    o.fvarLinear = static_cast<lisse::FVarLinear>(mode);
    const auto ours = lisse::subdiv::refineFaceVarying(cage, o, 2, fvar.values, width, fvar.indices);
    const auto far = refineFaceVaryingOpenSubdiv(cage, o, 2, fvar.values, width, fvar.indices);
    ASSERT_EQ(ours.indices.size(), far.indices.size());
    double worst = 0;
    for (size_t c = 0; c < ours.indices.size(); ++c)
      for (int k = 0; k < width; ++k)
        worst = std::max(worst, std::abs(ours.values[ours.indices[c] * width + k] -
                                         far.values[far.indices[c] * width + k]));
    EXPECT_LT(worst, 1e-12) << "mode " << mode;
    std::vector<int32_t> faces;
    std::vector<double> uv;
    for (int32_t f = 0; f < cage.numFaces(); ++f) faces.push_back(f), uv.push_back(0.3), uv.push_back(0.4);
    const int64_t n = static_cast<int64_t>(faces.size());
    const auto a = evaluateFaceVarying(cage, o, fvar.values, width, fvar.indices, faces.data(), uv.data(), n);
    const auto b = evaluateFaceVaryingOpenSubdiv(cage, o, fvar.values, width, fvar.indices,
                                                 faces.data(), uv.data(), n);
    EXPECT_LT(maxAbsDiff(a.data(), b.data(), a.size()), 1e-12) << "mode " << mode;
  }
}

}  // namespace

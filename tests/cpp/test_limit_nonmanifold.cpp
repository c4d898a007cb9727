// The limit of non-manifold cages against OpenSubdiv: limit points (positions and tangents) of
// every vertex of levels 0..3 against Far's PrimvarRefiner::Limit, and evaluation at random
// (face, u, v) against Bfr, on the generated cages of nonmanifold_cages.hpp.
#include <gtest/gtest.h>
#include <opensubdiv/far/primvarRefiner.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <random>
#include <string>
#include <vector>

#include "lisse/limit/limit.hpp"
#include "lisse/mesh/io.hpp"
#include "far_reference.hpp"
#include "nonmanifold_cages.hpp"

namespace {

using lisse::Boundary;
using lisse::CreaseMethod;
using lisse::Mesh;
using lisse::TriangleRule;
using lisse::subdiv::Options;
using lisse::subdiv::Scheme;
using lisse::test::cages;
using lisse::test::corpusDir;
using lisse::test::diagonal;
using lisse::test::toMesh;

template <typename A, typename B>
double maxDiff(const A& a, const B& b) {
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

// Exact evaluation at random (face, u, v) against Bfr (approximation levels 10). Bfr sees only
// the manifold subset of faces around each corner of a face, so at a non-manifold vertex it
// ignores semi-sharp edges of the other subsets, where Far's refinement (and so ours) decays
// them all together: the inner wall with unequal semi-sharp edges on both sides of its fin
// vertex is the one cage where the two disagree, and there ours equals Far's limit point.
TEST(LimitNonManifold, EvaluateMatchesBfr) {
  for (bool triangles : {false, true})
    for (const auto& c : cages(triangles)) {
      const Mesh m = toMesh(c);
      for (Scheme s : {Scheme::CatmullClark, Scheme::Loop}) {
        if (s == Scheme::Loop && !triangles) continue;
        Options o;
        o.scheme = s;
        o.boundary = Boundary::EdgeOnly;
        std::mt19937 rng(7);
        std::uniform_real_distribution<double> U(0, 1);
        std::vector<int32_t> faces;
        std::vector<double> uv;
        for (int i = 0; i < 300; ++i) {
          const int32_t f = static_cast<int32_t>(rng() % m.numFaces());
          double u = U(rng), v = U(rng);
          if (m.faceSizes()[f] == 3 && s == Scheme::Loop) {
            if (u + v > 1) u = 1 - u, v = 1 - v;
          } else if (m.faceSizes()[f] != 4) {
            u *= 0.5, v *= 0.5;  // the first quad sub-face
          }
          faces.push_back(f);
          uv.insert(uv.end(), {u, v});
        }
        SCOPED_TRACE(c.name + " scheme=" + std::to_string(int(s)));
        const auto a = lisse::limit::evaluate(m, o, faces.data(), uv.data(), faces.size(), 1);
        const auto b = lisse::limit::evaluateOpenSubdiv(m, o, faces.data(), uv.data(), faces.size(), 1);
        const double diag = diagonal(m.points());
        const double dp = maxDiff(a.positions, b.positions) / diag;
        const double dd = std::max(maxDiff(a.du, b.du), maxDiff(a.dv, b.dv)) / diag;
        if (c.name.rfind("innerwall", 0) == 0 && c.name.find("+creases") != std::string::npos) {
          EXPECT_GT(dp, 1e-4);  // Bfr's subsets (above); ours is Far's limit point:
          // the first face at the fin vertex 1, at that corner
          const int32_t c1 = static_cast<int32_t>(
              std::find(m.faceVertices().begin(), m.faceVertices().end(), 1) - m.faceVertices().begin());
          const int32_t f0 = static_cast<int32_t>(
              std::upper_bound(m.faceOffsets().begin(), m.faceOffsets().end(), c1) - m.faceOffsets().begin() - 1);
          const int k = c1 - m.faceOffsets()[f0];
          const double quad[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}}, tri[3][2] = {{0, 0}, {1, 0}, {0, 1}};
          const double* corner = m.faceSizes()[f0] == 3 ? tri[k] : quad[k];
          const auto at = lisse::limit::evaluate(m, o, &f0, corner, 1, 0);
          const auto far = lisse::limit::limitPointsOpenSubdiv(m, o, 3);
          for (int k = 0; k < 3; ++k) EXPECT_NEAR(at.positions[k], far.positions[3 + k], 1e-12 * diag);
          continue;
        }
        EXPECT_LE(dp, 1e-12);
        EXPECT_LE(dd, 1e-10);
      }
    }
}

// Far's limit positions alone (PrimvarRefinerReal<double>::Limit without tangents, whose
// buffers hold any vertex), from a refiner built here with OpenSubdiv's API.
struct FarPoint {
  double p[3];
  void Clear() { p[0] = p[1] = p[2] = 0; }
  void AddWithWeight(const FarPoint& s, double w) {
    for (int k = 0; k < 3; ++k) p[k] += w * s.p[k];
  }
};
std::vector<double> farLimitPositions(const Mesh& m, const Options& o, int level) {
  namespace Far = OpenSubdiv::Far;
  const auto r = lisse::test::farRefiner(m, o);
  Far::TopologyRefiner::UniformOptions uo(level);
  uo.fullTopologyInLastLevel = true;
  r->RefineUniform(uo);
  std::vector<FarPoint> pts(m.numVertices());
  for (int32_t v = 0; v < m.numVertices(); ++v)
    for (int k = 0; k < 3; ++k) pts[v].p[k] = m.points()[3 * v + k];
  Far::PrimvarRefinerReal<double> pr(*r);
  for (int l = 1; l <= level; ++l) {
    std::vector<FarPoint> next(r->GetLevel(l).GetNumVertices());
    pr.Interpolate(l, pts, next);
    pts.swap(next);
  }
  std::vector<FarPoint> lim(pts.size());
  pr.Limit(pts, lim);
  std::vector<double> out;
  for (const auto& x : lim) out.insert(out.end(), {x.p[0], x.p[1], x.p[2]});
  return out;
}

// The options of a corpus shape: its scheme by name, the rest from its tags.
Options corpusOptions(const std::string& name, const Mesh& m) {
  Options o;
  o.scheme = name.rfind("loop_", 0) == 0 ? Scheme::Loop : Scheme::CatmullClark;
  o.boundary = m.tags().boundary.value_or(Boundary::EdgeOnly);
  o.creaseMethod = m.tags().creaseMethod.value_or(CreaseMethod::Uniform);
  o.triangleRule = m.tags().triangleRule.value_or(TriangleRule::CatmullClark);
  return o;
}

// The ten non-manifold corpus shapes: limit points and tangents of levels 0..3 against Far.
TEST(LimitNonManifold, CorpusLimitPointsMatchFar) {
  double worst = 0;
  for (const std::string& name : lisse::test::nonManifoldCorpus()) {
    const Mesh m = lisse::test::meshFromData(lisse::io::readMesh(corpusDir() + "/" + name + ".obj"));
    const Options o = corpusOptions(name, m);
    const double diag = diagonal(m.points());
    for (int level = 0; level <= 3; ++level) {
      SCOPED_TRACE(name + " level=" + std::to_string(level));
      const auto ours = lisse::limit::limitPoints(m, o, level);
      const double dp = maxDiff(ours.positions, farLimitPositions(m, o, level)) / diag;
      worst = std::max(worst, dp);
      EXPECT_LE(dp, 1e-12);
      // Tangents: Far 3.5 overruns its mask buffers on catmark_nonman_edge100 beyond level 0
      // (200 faces at a vertex of max valence 102): our backend refuses, naming the vertex.
      if (name == "catmark_nonman_edge100" && level > 0) {
        EXPECT_THROW(lisse::limit::limitPointsOpenSubdiv(m, o, level), std::runtime_error);
        continue;
      }
      const auto far = lisse::limit::limitPointsOpenSubdiv(m, o, level);
      EXPECT_LE(maxDiff(ours.positions, far.positions) / diag, 1e-12);
      const double dt = std::max(maxDiff(ours.du, far.du), maxDiff(ours.dv, far.dv)) / diag;
      EXPECT_LE(dt, 1e-11);
    }
  }
  std::printf("non-manifold corpus limit points: worst deviation %.3g of the diagonal\n", worst);
}

// The ten non-manifold corpus shapes, one point per evaluate() call (so each face is refined on
// its own one-ring, level after level) at points along and next to the sides of every face, the
// degenerate sides of catmark_nonman_edges and the quadpoles included, against Bfr.
TEST(LimitNonManifold, CorpusOnePointPerCallMatchesBfr) {
  double worst = 0;
  for (const std::string& name : lisse::test::nonManifoldCorpus()) {
    const Mesh m = lisse::test::meshFromData(lisse::io::readMesh(corpusDir() + "/" + name + ".obj"));
    const Options o = corpusOptions(name, m);
    const bool loop = o.scheme == Scheme::Loop;
    static const double quadUv[5][2] = {{0.5, 0}, {0.125, 0.125}, {0.75, 0.375}, {0.375, 0.625},
                                        {0.125, 0.875}};
    static const double triUv[5][2] = {{0.5, 0}, {0.125, 0.125}, {0.5, 0.25}, {0.25, 0.625},
                                       {0, 0.875}};
    std::vector<int32_t> faces;
    std::vector<double> uv, ours;
    for (int32_t f = 0; f < m.numFaces(); ++f) {
      const double scale = !loop && m.faceSizes()[f] != 4 ? 0.5 : 1.0;  // n-gon: sub-face 0
      for (const auto& p : loop ? triUv : quadUv) {
        const double at[2] = {scale * p[0], scale * p[1]};
        lisse::limit::Evaluation e;
        try {
          e = lisse::limit::evaluate(m, o, &f, at, 1, 0);
        } catch (const std::invalid_argument&) {
          break;  // a hole (boundary 'none'), for both backends
        }
        faces.push_back(f);
        uv.insert(uv.end(), at, at + 2);
        ours.insert(ours.end(), e.positions.begin(), e.positions.end());
      }
    }
    SCOPED_TRACE(name);
    ASSERT_GT(faces.size(), 4 * static_cast<size_t>(m.numFaces()) / 2);
    const auto bfr = lisse::limit::evaluateOpenSubdiv(m, o, faces.data(), uv.data(), faces.size(), 0);
    const double dp = maxDiff(ours, bfr.positions) / diagonal(m.points());
    worst = std::max(worst, dp);
    EXPECT_LE(dp, 1e-12);
  }
  std::printf("non-manifold corpus, one point per call: worst deviation from Bfr %.3g\n", worst);
}

}  // namespace

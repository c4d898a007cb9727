// lisse::surfaces tessellators against closed forms: the exact NURBS torus and sphere (every
// vertex on the quadric), a parabolic sheet whose flat-triangle error is h^2 / 4 exactly, a
// planar patch (no error, no refinement); properties: watertight and crack-free meshes, Euler
// characteristics, the tolerance met as measured, lattice points equal to direct evaluation bit
// for bit, one core equals all, and the documented bounds and errors.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <stdexcept>
#include <utility>
#include <vector>

#include "lisse/surfaces/surface.hpp"
#include "lisse/surfaces/tessellate.hpp"

using namespace lisse;
using namespace lisse::surfaces;

namespace {

const double kS = std::sqrt(0.5);

// The 9-point NURBS circle: (x, y) and weights, knots 0 0 0 1/4 1/4 1/2 1/2 3/4 3/4 1 1 1.
const double kCircle[9][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}, {1, 0}};
const double kCircleW[9] = {1, kS, 1, kS, 1, kS, 1, kS, 1};
const std::vector<double> kCircleKnots = {0, 0, 0, .25, .25, .5, .5, .75, .75, 1, 1, 1};

// The torus of tube radius r around the circle of radius R in z = 0 (u around the tube).
BSplineSurface torus(double R, double r) {
  std::vector<double> P, W;
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j) {
      const double rho = R + r * kCircle[i][0];
      P.insert(P.end(), {rho * kCircle[j][0], rho * kCircle[j][1], r * kCircle[i][1]});
      W.push_back(kCircleW[i] * kCircleW[j]);
    }
  return BSplineSurface(P, 9, 9, 3, W, kCircleKnots, 2, kCircleKnots, 2, true, true);
}

// The unit sphere: the semicircle from the south to the north pole (u) revolved (v).
BSplineSurface sphere() {
  const double half[5][2] = {{0, -1}, {1, -1}, {1, 0}, {1, 1}, {0, 1}};
  const double hw[5] = {1, kS, 1, kS, 1};
  std::vector<double> P, W;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 9; ++j) {
      P.insert(P.end(), {half[i][0] * kCircle[j][0], half[i][0] * kCircle[j][1], half[i][1]});
      W.push_back(hw[i] * kCircleW[j]);
    }
  return BSplineSurface(P, 5, 9, 3, W, {0, 0, 0, .5, .5, 1, 1, 1}, 2, kCircleKnots, 2, false, true);
}

// S(u, v) = (u, v, u^2) as a quadratic x linear Bézier patch (control z = 0, 0, 1 along u).
BSplineSurface parabolicSheet() {
  std::vector<double> P;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j) P.insert(P.end(), {0.5 * i, double(j), i == 2 ? 1.0 : 0.0});
  return BSplineSurface(P, 3, 2, 3, {}, {0, 0, 0, 1, 1, 1}, 2, {0, 0, 1, 1}, 1);
}

// A 10 x 10 bicubic sheet x = u, y = v with one raised control point: local detail.
BSplineSurface bumpySheet() {
  const int n = 10;
  std::vector<double> K = {0, 0, 0, 0};
  for (int i = 1; i < n - 3; ++i) K.push_back(double(i) / (n - 3));
  K.insert(K.end(), {1, 1, 1, 1});
  std::vector<double> P;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double gi = (K[i + 1] + K[i + 2] + K[i + 3]) / 3, gj = (K[j + 1] + K[j + 2] + K[j + 3]) / 3;
      P.insert(P.end(), {gi, gj, (i == 2 && j == 2) ? 0.6 : 0.0});
    }
  return BSplineSurface(P, n, n, 3, {}, K, 3, K, 3);
}

// Every edge in exactly two faces (a closed surface) or in one face only along the domain
// boundary: the conformity check of a tessellation, through the mesh's own edge table.
bool onlyDomainBoundaryOpen(const Tessellation& t) {
  const Mesh& m = t.mesh;
  std::vector<int> uses(m.numEdges(), 0);
  for (int32_t e : m.faceEdges()) ++uses[e];
  for (int32_t e = 0; e < m.numEdges(); ++e) {
    if (uses[e] == 2) continue;
    const int32_t a = m.edgeVertices()[2 * e], b = m.edgeVertices()[2 * e + 1];
    const double ua = t.uv[2 * a], va = t.uv[2 * a + 1], ub = t.uv[2 * b], vb = t.uv[2 * b + 1];
    const bool onSide = (ua == ub && (ua == 0 || ua == 1)) || (va == vb && (va == 0 || va == 1));
    if (!onSide) return false;
  }
  return true;
}

std::vector<double> evaluateAt(const Surface& s, const std::vector<double>& uv) {
  std::vector<double> out(uv.size() / 2 * s.dimension());
  s.evaluate(uv.data(), uv.size() / 2, out.data());
  return out;
}

}  // namespace

TEST(Uniform, TorusIsExactAndClosed) {
  const double R = 1.0, r = 0.4;
  const BSplineSurface s = torus(R, r);
  for (bool tri : {false, true}) {
    const Tessellation t = tessellateUniform(s, 24, 12, tri);
    EXPECT_TRUE(t.mesh.isClosed());
    EXPECT_EQ(t.mesh.eulerCharacteristic(), 0);
    EXPECT_EQ(t.mesh.numVertices(), 24 * 12);
    EXPECT_EQ(t.mesh.numFaces(), (tri ? 2 : 1) * 24 * 12);
    const auto& P = t.mesh.points();
    for (int32_t v = 0; v < t.mesh.numVertices(); ++v) {
      const double x = P[3 * v], y = P[3 * v + 1], z = P[3 * v + 2];
      EXPECT_NEAR(std::hypot(std::hypot(x, y) - R, z), r, 1e-14);
    }
  }
}

TEST(Uniform, SphereHasOneVertexPerPole) {
  const BSplineSurface s = sphere();
  const std::vector<bool> poles = poleSides(s);
  EXPECT_TRUE(poles[0] && poles[1]);
  EXPECT_FALSE(poles[2] || poles[3]);
  const Tessellation t = tessellateUniform(s, 12, 24, false);
  EXPECT_TRUE(t.mesh.isClosed());
  EXPECT_EQ(t.mesh.eulerCharacteristic(), 2);
  EXPECT_EQ(t.mesh.numVertices(), 11 * 24 + 2);
  const auto& P = t.mesh.points();
  for (int32_t v = 0; v < t.mesh.numVertices(); ++v)
    EXPECT_NEAR(std::sqrt(P[3 * v] * P[3 * v] + P[3 * v + 1] * P[3 * v + 1] + P[3 * v + 2] * P[3 * v + 2]),
                1.0, 1e-14);
}

TEST(Uniform, OpenPatchCountsAndDeviationClosedForm) {
  const BSplineSurface s = parabolicSheet();
  for (int n : {4, 8, 16}) {
    const Tessellation t = tessellateUniform(s, n, 3, true);
    EXPECT_EQ(t.mesh.numVertices(), (n + 1) * 4);
    EXPECT_EQ(t.mesh.numFaces(), 2 * 3 * n);
    // z = u^2 against its linear interpolation over a triangle: the barycentric variance of u,
    // largest (h^2 / 4) at the midpoint of an edge along u.
    const double h = 1.0 / n;
    EXPECT_NEAR(parametricDeviation(s, t.mesh, t.uv.data(), 4), h * h / 4, 1e-15);
  }
}

TEST(Quadtree, ParabolaRefinesToTheClosedFormCellSize) {
  // Edge-midpoint error h^2 / 4 <= tol / 2: for tol = 1e-3 the cells stop at h = 1/32.
  const BSplineSurface s = parabolicSheet();
  QuadtreeOptions o;
  o.tolerance = 1e-3;
  const Tessellation t = tessellateQuadtree(s, o);
  EXPECT_EQ(t.mesh.numFaces(), 2 * 32 * 32);
  EXPECT_EQ(t.mesh.numVertices(), 33 * 33);
  EXPECT_NEAR(parametricDeviation(s, t.mesh, t.uv.data(), 6), 1.0 / 4096, 1e-15);
}

TEST(Quadtree, PlanarPatchStopsAtMinDepth) {
  std::vector<double> P = {0, 0, 0, 0, 1, 0.5, 2, 0, 0.25, 2, 1, 0.75};
  const BSplineSurface plane(P, 2, 2, 3, {}, {0, 0, 1, 1}, 1, {0, 0, 1, 1}, 1);
  QuadtreeOptions q;
  q.minDepth = 2;
  EXPECT_EQ(tessellateQuadtree(plane, q).mesh.numFaces(), 2 * 16);
  FourEightOptions f;
  f.minDepth = 3;
  const Tessellation t = tessellateFourEight(plane, f);
  EXPECT_EQ(t.mesh.numFaces(), 2 << 3);
  EXPECT_LE(parametricDeviation(plane, t.mesh, t.uv.data(), 4), 1e-15);
}

TEST(Adaptive, MeetToleranceAndConform) {
  const BSplineSurface s = bumpySheet();
  for (double tol : {1e-2, 1e-3}) {
    QuadtreeOptions q;
    q.tolerance = tol;
    const Tessellation a = tessellateQuadtree(s, q);
    EXPECT_LE(parametricDeviation(s, a.mesh, a.uv.data(), 6), tol);
    EXPECT_TRUE(onlyDomainBoundaryOpen(a));
    FourEightOptions f;
    f.tolerance = tol;
    const Tessellation b = tessellateFourEight(s, f);
    EXPECT_LE(parametricDeviation(s, b.mesh, b.uv.data(), 6), tol);
    EXPECT_TRUE(onlyDomainBoundaryOpen(b));
    // Adaptivity pays: fewer vertices than the uniform grid of the finest cell size.
    const Tessellation u = tessellateUniform(s, 64, 64, true);
    EXPECT_LT(a.mesh.numVertices(), u.mesh.numVertices());
    EXPECT_LT(b.mesh.numVertices(), u.mesh.numVertices());
  }
}

TEST(Adaptive, ClosedSurfacesAreWatertight) {
  const BSplineSurface t = torus(1.0, 0.4);
  const BSplineSurface s = sphere();
  QuadtreeOptions q;
  q.tolerance = 2e-3;
  FourEightOptions f;
  f.tolerance = 2e-3;
  for (const Tessellation& m : {tessellateQuadtree(t, q), tessellateFourEight(t, f)}) {
    EXPECT_TRUE(m.mesh.isClosed());
    EXPECT_EQ(m.mesh.eulerCharacteristic(), 0);
  }
  for (const Tessellation& m : {tessellateQuadtree(s, q), tessellateFourEight(s, f)}) {
    EXPECT_TRUE(m.mesh.isClosed());
    EXPECT_EQ(m.mesh.eulerCharacteristic(), 2);
  }
  q.conforming = false;  // T-junctions: open edges inside the domain
  EXPECT_FALSE(tessellateQuadtree(t, q).mesh.isClosed());
}

TEST(Adaptive, EdgeTablesAgreeWithTheValidatingMeshConstructor) {
  // The tessellators number edges themselves (Mesh::fromTrusted): the validating constructor
  // must find the same edges, closedness and Euler characteristic from the faces alone.
  const BSplineSurface t = torus(1.0, 0.4), s = sphere(), b = bumpySheet();
  QuadtreeOptions q;
  q.tolerance = 3e-3;
  FourEightOptions f;
  f.tolerance = 3e-3;
  for (const BSplineSurface* surface : {&t, &s, &b})
    for (bool conforming : {true, false}) {
      q.conforming = conforming;
      const Tessellation all[3] = {tessellateQuadtree(*surface, q), tessellateFourEight(*surface, f),
                                   tessellateUniform(*surface, 9, 7, conforming)};
      for (int k = 0; k < 3; ++k) {
        const Mesh& m = all[k].mesh;
        const Mesh checked(m.points(), m.faceSizes(), m.faceVertices());
        EXPECT_EQ(checked.numEdges(), m.numEdges());
        EXPECT_EQ(checked.isClosed(), m.isClosed());
        EXPECT_EQ(checked.eulerCharacteristic(), m.eulerCharacteristic());
        // T-junctions (quadtree leaves as quads) may leave a vertex with two fans.
        if (k > 0 || conforming) EXPECT_TRUE(checked.isManifold());
      }
    }
}

TEST(Adaptive, LatticePointsAreDirectEvaluationsBitForBit) {
  const BSplineSurface s = torus(1.0, 0.3);
  QuadtreeOptions q;
  q.tolerance = 1e-3;
  FourEightOptions f;
  f.tolerance = 1e-3;
  for (const Tessellation& t : {tessellateQuadtree(s, q), tessellateFourEight(s, f),
                                tessellateUniform(s, 7, 5, false)}) {
    const std::vector<double> direct = evaluateAt(s, t.uv);
    ASSERT_EQ(direct.size(), t.mesh.points().size());
    EXPECT_EQ(std::memcmp(direct.data(), t.mesh.points().data(), direct.size() * sizeof(double)), 0);
  }
}

TEST(Adaptive, OneCoreEqualsAll) {
  const BSplineSurface s = bumpySheet();
  QuadtreeOptions q;
  q.tolerance = 1e-4;
  FourEightOptions f;
  f.tolerance = 1e-4;
  const Tessellation a = tessellateQuadtree(s, q), b = tessellateFourEight(s, f);
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const Tessellation a1 = tessellateQuadtree(s, q), b1 = tessellateFourEight(s, f);
  EXPECT_EQ(a.mesh.points(), a1.mesh.points());
  EXPECT_EQ(a.mesh.faceVertices(), a1.mesh.faceVertices());
  EXPECT_EQ(b.mesh.points(), b1.mesh.points());
  EXPECT_EQ(b.mesh.faceVertices(), b1.mesh.faceVertices());
}

TEST(Callback, SameMeshAsTheKernelAndErrorsPropagate) {
  const BSplineSurface s = torus(1.0, 0.4);
  int calls = 0;
  const CallbackSurface c(s.domain(), 3, [&](const double* uv, size_t n, double* out) {
    ++calls;
    s.evaluate(uv, n, out);
  });
  FourEightOptions f;
  f.tolerance = 1e-3;
  const Tessellation a = tessellateFourEight(s, f), b = tessellateFourEight(c, f);
  EXPECT_EQ(a.mesh.faceVertices(), b.mesh.faceVertices());
  EXPECT_EQ(a.mesh.points(), b.mesh.points());
  EXPECT_LE(calls, 2 * (f.maxDepth + 2));  // one batch per level, not per point
  const CallbackSurface bad(s.domain(), 3, [](const double*, size_t, double*) {
    throw std::runtime_error("evaluation failed");
  });
  EXPECT_THROW(tessellateQuadtree(bad, QuadtreeOptions()), std::runtime_error);
}

TEST(Bounds, DepthsToleranceBudgetDimension) {
  const BSplineSurface s = bumpySheet();
  QuadtreeOptions q;
  q.maxDepth = kQuadtreeMaxDepth + 1;
  EXPECT_THROW(tessellateQuadtree(s, q), std::invalid_argument);
  q = QuadtreeOptions();
  q.minDepth = 9;  // above maxDepth 8
  EXPECT_THROW(tessellateQuadtree(s, q), std::invalid_argument);
  q = QuadtreeOptions();
  q.tolerance = std::nan("");
  EXPECT_THROW(tessellateQuadtree(s, q), std::invalid_argument);
  q = QuadtreeOptions();
  q.tolerance = 1e-9;
  q.maxCells = 1000;
  EXPECT_THROW(tessellateQuadtree(s, q), std::length_error);
  FourEightOptions f;
  f.tolerance = 1e-9;
  f.maxCells = 1000;
  EXPECT_THROW(tessellateFourEight(s, f), std::length_error);
  f = FourEightOptions();
  f.maxDepth = -1;
  EXPECT_THROW(tessellateFourEight(s, f), std::invalid_argument);
  EXPECT_THROW(tessellateUniform(s, 0, 4, false), std::invalid_argument);
  EXPECT_THROW(tessellateUniform(s, 1 << 14, 1 << 14, false), std::invalid_argument);
  const CallbackSurface line(Domain{}, 1, [](const double*, size_t n, double* out) {
    for (size_t k = 0; k < n; ++k) out[k] = 0.0;
  });
  EXPECT_THROW(tessellateUniform(line, 2, 2, false), std::invalid_argument);
  EXPECT_THROW(parametricDeviation(s, tessellateUniform(s, 2, 2, false).mesh, nullptr, 0),
               std::invalid_argument);
}

TEST(Triangle, GridOfAQuadraticBezierTriangle) {
  // Degree 2 in 3-D: the nodes' closed form sum_ijk 2! / (i! j! k!) l0^k s^i t^j P_ijk.
  std::vector<double> P;
  for (int k = 0; k < 6; ++k) P.insert(P.end(), {std::sin(k + 1.0), std::cos(2.0 * k), 0.1 * k * k});
  const BezierTriangleSurface tri(P, 2, 3, {});
  const int n = 8;
  const Tessellation t = tessellateTriangle(tri, n);
  EXPECT_EQ(t.mesh.numFaces(), n * n);
  EXPECT_EQ(t.mesh.numVertices(), (n + 1) * (n + 2) / 2);
  EXPECT_EQ(t.mesh.eulerCharacteristic(), 1);
  // index(i, j) = j (n+1) - j (j-1) / 2 + i for degree 2: (0,0) 0, (1,0) 1, (2,0) 2, (0,1) 3,
  // (1,1) 4, (0,2) 5.
  const int idx[3][3] = {{0, 3, 5}, {1, 4, -1}, {2, -1, -1}};
  for (int32_t v = 0; v < t.mesh.numVertices(); ++v) {
    const double s = t.uv[2 * v], u = t.uv[2 * v + 1], l0 = 1 - s - u;
    for (int c = 0; c < 3; ++c) {
      double want = 0;
      for (int i = 0; i <= 2; ++i)
        for (int j = 0; i + j <= 2; ++j) {
          const int k = 2 - i - j;
          const double coef = 2.0 / (std::tgamma(i + 1) * std::tgamma(j + 1) * std::tgamma(k + 1));
          want += coef * std::pow(s, i) * std::pow(u, j) * std::pow(l0, k) * P[3 * idx[i][j] + c];
        }
      EXPECT_NEAR(t.mesh.points()[3 * v + c], want, 1e-14);
    }
  }
}

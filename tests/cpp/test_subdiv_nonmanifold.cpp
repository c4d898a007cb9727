// Our kernels on non-manifold cages against the OpenSubdiv backend (Far, the installed 3.5):
// edges with 1, 3..6 faces or two faces in the same direction, solids sharing a vertex, an
// inner wall, flaps and fans, creases across and along the non-manifold parts; Catmull-Clark
// (both triangle rules), Loop and bilinear, every boundary mode and crease method; positions
// (1e-12 of the diagonal), faces, edges, sharpness and holes; Plan refine and matrix against
// Far's stencils; one thread equals all.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "lisse/mesh/io.hpp"
#include "lisse/mesh/mesh.hpp"
#include "lisse/subdiv/plan.hpp"
#include "lisse/subdiv/subdivide.hpp"
#include "far_reference.hpp"
#include "nonmanifold_cages.hpp"

namespace {

using lisse::Boundary;
using lisse::CreaseMethod;
using lisse::Mesh;
using lisse::TriangleRule;
using namespace lisse::subdiv;

using lisse::test::Cage;
using lisse::test::cages;
using lisse::test::corpusDir;
using lisse::test::diagonal;
using lisse::test::options;
using lisse::test::toMesh;

double worst = 0;
int compared = 0;

void expectMatches(const Mesh& cage, const Options& o, int levels, const std::string& what) {
  SCOPED_TRACE(what + " levels=" + std::to_string(levels));
  const Mesh ours = subdivide(cage, o, levels);
  const Mesh ref = subdivideOpenSubdiv(cage, o, levels);
  ASSERT_EQ(ours.numVertices(), ref.numVertices());
  ASSERT_EQ(ours.numFaces(), ref.numFaces());
  ASSERT_EQ(ours.numEdges(), ref.numEdges());
  EXPECT_EQ(ours.faceSizes(), ref.faceSizes());
  EXPECT_EQ(ours.faceVertices(), ref.faceVertices());
  EXPECT_EQ(ours.edgeVertices(), ref.edgeVertices());  // Vtr's edge numbering too
  EXPECT_EQ(ours.faceEdges(), ref.faceEdges());
  double dev = 0;
  for (size_t i = 0; i < ours.points().size(); ++i)
    dev = std::max(dev, std::abs(ours.points()[i] - ref.points()[i]));
  dev /= std::max(diagonal(ref.points()), 1e-300);
  worst = std::max(worst, dev);
  EXPECT_LE(dev, 1e-12);
  EXPECT_EQ(ours.edgeSharpness(), ref.edgeSharpness());
  EXPECT_EQ(ours.vertexSharpness(), ref.vertexSharpness());
  EXPECT_EQ(ours.holes(), ref.holes());
  ++compared;
}


TEST(SubdivideNonManifold, GeneratedCagesMatchOpenSubdiv) {
  for (bool triangles : {false, true})
    for (const Cage& c : cages(triangles)) {
      const Mesh m = toMesh(c);
      for (Boundary b : {Boundary::None, Boundary::EdgeOnly, Boundary::EdgeAndCorner})
        for (CreaseMethod cm : {CreaseMethod::Uniform, CreaseMethod::Chaikin}) {
          std::vector<Options> os = {options(Scheme::CatmullClark, b, cm, TriangleRule::CatmullClark),
                                     options(Scheme::CatmullClark, b, cm, TriangleRule::Smooth),
                                     options(Scheme::Bilinear, b, cm, TriangleRule::CatmullClark)};
          if (triangles) os.push_back(options(Scheme::Loop, b, cm, TriangleRule::CatmullClark));
          for (const Options& o : os)
            for (int l = 1; l <= 3; ++l)
              expectMatches(m, o, l,
                            c.name + " scheme=" + std::to_string(int(o.scheme)) + " boundary=" +
                                std::to_string(int(b)) + " crease=" + std::to_string(int(cm)) +
                                " tri=" + std::to_string(int(o.triangleRule)));
        }
    }
  std::printf("non-manifold cages: %d comparisons, worst deviation %.3g of the diagonal\n",
              compared, worst);
}

// A triangle mesh like VTK's airplane.ply: a closed-ish triangulated strip with one edge that
// a third triangle shares.
TEST(SubdivideNonManifold, ThreeFaceEdgeInATriangleMesh) {
  Cage c;
  const int n = 8;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < n; ++i) {
      const double t = 2 * M_PI * i / n;
      c.points.insert(c.points.end(), {std::cos(t), std::sin(t), double(j) + 0.1 * (i % 2)});
    }
  for (int i = 0; i < n; ++i) {
    const int a = i, b = (i + 1) % n, d = n + i, e = n + (i + 1) % n;
    c.sizes.insert(c.sizes.end(), {3, 3});
    c.verts.insert(c.verts.end(), {a, b, e, a, e, d});
  }
  // A third triangle on the strip's diagonal (0, n + 1), run in the direction of the second.
  c.points.insert(c.points.end(), {2, 0.2, 0.6});
  c.sizes.push_back(3);
  c.verts.insert(c.verts.end(), {0, n + 1, 2 * n});
  const Mesh m = toMesh(c);
  for (Scheme s : {Scheme::Loop, Scheme::CatmullClark})
    for (Boundary b : {Boundary::EdgeOnly, Boundary::None})
      for (int l = 1; l <= 3; ++l)
        expectMatches(m, options(s, b, CreaseMethod::Uniform, TriangleRule::CatmullClark), l,
                      "airplane-like");
}

// The ten non-manifold corpus shapes with their own tags (the regression harness's defaults:
// boundary edge-only), levels 1-3, and also under every boundary mode.
TEST(SubdivideNonManifold, CorpusShapesMatchOpenSubdiv) {
  int shapes = 0;
  for (const std::string& name : lisse::test::nonManifoldCorpus()) {
    const Mesh m = lisse::test::meshFromData(lisse::io::readMesh(corpusDir() + "/" + name + ".obj"));
    const Scheme s = name.rfind("loop_", 0) == 0 ? Scheme::Loop : Scheme::CatmullClark;
    const Boundary own = m.tags().boundary.value_or(Boundary::EdgeOnly);
    for (Boundary b : {own, Boundary::None, Boundary::EdgeAndCorner})
      for (int l = 1; l <= 3; ++l)
        expectMatches(m,
                      options(s, b, m.tags().creaseMethod.value_or(CreaseMethod::Uniform),
                           m.tags().triangleRule.value_or(TriangleRule::CatmullClark)),
                      l, name + " boundary=" + std::to_string(int(b)));
    ++shapes;
  }
  EXPECT_EQ(shapes, 10);
  std::printf("non-manifold corpus shapes: %d, worst deviation so far %.3g of the diagonal\n",
              shapes, worst);
}

// Faces that repeat a vertex, as OpenSubdiv allows: an edge twice in one face (Vtr makes a
// second instance), a degenerate edge (v, v), a polygon touching itself at a vertex.
TEST(SubdivideNonManifold, FacesRepeatingAVertex) {
  Cage a, b, c, d;
  a.name = "repeated edge";
  a.points = {0, 0, 0, 1, 0, 0, 2, 0.5, 0, 1, 1, 0.2, 0, 1, 0.1};
  a.sizes = {5};
  a.verts = {0, 1, 2, 1, 3};
  b.name = "degenerate edge";
  b.points = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  b.sizes = {4};
  b.verts = {0, 0, 1, 2};
  c.name = "polygon touching itself";
  c.points = {0, 0, 0, 1, 0, 0, 1, 1, 0, -1, 0, 0.1, -1, -1, 0.2, 2, 2, 0, -2, -2, 0};
  c.sizes = {6, 3, 3};
  c.verts = {0, 1, 2, 0, 3, 4, 2, 1, 5, 4, 3, 6};
  for (const Cage& x : {a, b, c})
    for (Scheme s : {Scheme::CatmullClark, Scheme::Bilinear})
      for (Boundary bd : {Boundary::None, Boundary::EdgeOnly, Boundary::EdgeAndCorner})
        for (int l = 1; l <= 3; ++l)
          expectMatches(toMesh(x), options(s, bd, CreaseMethod::Uniform, TriangleRule::CatmullClark), l,
                        x.name);
}

TEST(SubdivideNonManifold, PlanRefineAndMatrixMatchFarStencils) {
  for (bool triangles : {false, true})
    for (const Cage& c : cages(triangles)) {
      const Mesh m = toMesh(c);
      for (Scheme s : {Scheme::CatmullClark, Scheme::Loop}) {
        if (s == Scheme::Loop && !triangles) continue;
        const Options o = options(s, Boundary::EdgeOnly, CreaseMethod::Chaikin, TriangleRule::CatmullClark);
        SCOPED_TRACE(c.name + " scheme=" + std::to_string(int(s)));
        const Plan plan(m, o, 2);
        const Mesh direct = subdivide(m, o, 2);
        EXPECT_EQ(plan.refine(m.points(), 3), direct.points());
        const SparseMatrix a = plan.matrix();
        const SparseMatrix ref = openSubdivStencils(m, o, 2);
        ASSERT_EQ(ref.rows, a.rows);
        double dev = 0;
        for (int64_t i = 0; i < a.rows; ++i) {
          std::vector<double> x(a.cols, 0.0), y(a.cols, 0.0);
          for (int64_t k = a.rowOffsets[i]; k < a.rowOffsets[i + 1]; ++k) x[a.columns[k]] += a.weights[k];
          for (int64_t k = ref.rowOffsets[i]; k < ref.rowOffsets[i + 1]; ++k)
            y[ref.columns[k]] += ref.weights[k];
          for (int64_t j = 0; j < a.cols; ++j) dev = std::max(dev, std::abs(x[j] - y[j]));
        }
        EXPECT_LE(dev, 1e-12);
      }
    }
}

TEST(SubdivideNonManifold, OneThreadEqualsAll) {
  for (const Cage& c : cages(true)) {
    const Mesh m = toMesh(c);
    for (Scheme s : {Scheme::CatmullClark, Scheme::Loop}) {
      const Options o = options(s, Boundary::EdgeAndCorner, CreaseMethod::Chaikin, TriangleRule::Smooth);
      const Mesh all = subdivide(m, o, 3);
      Mesh one;
      {
        tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
        one = subdivide(m, o, 3);
      }
      EXPECT_EQ(one.points(), all.points()) << c.name;
      EXPECT_EQ(one.faceVertices(), all.faceVertices()) << c.name;
    }
  }
}

}  // namespace

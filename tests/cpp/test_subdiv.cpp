// Our own subdivision kernels against the OpenSubdiv backend: positions (1e-12 of the bounding
// box diagonal), faces by index, child sharpness and holes, on generated meshes and the whole
// OpenSubdiv regression corpus; plus Plan (refine, matrix), levels composing, bad requests.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <dirent.h>
#include <random>
#include <string>
#include <vector>

#include "lisse/core/errors.hpp"
#include "lisse/mesh/manifold.hpp"
#include "lisse/mesh/io.hpp"
#include "lisse/subdiv/plan.hpp"
#include "lisse/subdiv/subdivide.hpp"
#include "far_reference.hpp"
#include "test_meshes.hpp"

namespace {

using lisse::Boundary;
using lisse::CreaseMethod;
using lisse::Mesh;
using lisse::TriangleRule;
using namespace lisse::subdiv;

using lisse::test::diagonal;
using lisse::test::options;

double maxDeviation(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

double worstRelative = 0;  // the largest deviation seen, relative to the diagonal

// Same counts, same faces, points within 1e-12 of the diagonal, same child sharpness and holes.
void expectMatchesOpenSubdiv(const Mesh& cage, const Options& o, int levels,
                             const std::string& what) {
  SCOPED_TRACE(what + " levels=" + std::to_string(levels));
  const Mesh ours = subdivide(cage, o, levels);
  const Mesh ref = subdivideOpenSubdiv(cage, o, levels);
  ASSERT_EQ(ours.numVertices(), ref.numVertices());
  ASSERT_EQ(ours.numFaces(), ref.numFaces());
  ASSERT_EQ(ours.numEdges(), ref.numEdges());
  EXPECT_EQ(ours.faceSizes(), ref.faceSizes());
  EXPECT_EQ(ours.faceVertices(), ref.faceVertices());
  const double diag = std::max(diagonal(ref.points()), 1e-300);
  const double dev = maxDeviation(ours.points(), ref.points()) / diag;
  worstRelative = std::max(worstRelative, dev);
  EXPECT_LE(dev, 1e-12);
  EXPECT_EQ(ours.vertexSharpness(), ref.vertexSharpness());
  EXPECT_EQ(ours.holes(), ref.holes());
  int bad = 0;
  for (int32_t e = 0; e < ours.numEdges() && bad < 5; ++e) {
    const int32_t a = ours.edgeVertices()[2 * e], b = ours.edgeVertices()[2 * e + 1];
    const int32_t r = ref.findEdge(a, b);
    ASSERT_GE(r, 0) << "edge (" << a << ", " << b << ") missing in OpenSubdiv's result";
    if (ours.edgeSharpness()[e] != ref.edgeSharpness()[r]) {
      ++bad;
      ADD_FAILURE() << "edge (" << a << ", " << b << ") sharpness " << ours.edgeSharpness()[e]
                    << " vs " << ref.edgeSharpness()[r];
    }
  }
}

// ---- generated meshes --------------------------------------------------------------------

using lisse::test::cube;
using lisse::test::grid;

// A fan of k triangles around a centre (valence k, closed by a cone apex below).
Mesh pole(int k) {
  std::vector<double> p = {0, 0, 1, 0, 0, -1};
  std::vector<int32_t> sizes, verts;
  for (int i = 0; i < k; ++i) {
    const double t = 2 * M_PI * i / k;
    p.insert(p.end(), {std::cos(t), std::sin(t), 0.1 * (i % 3)});
  }
  for (int i = 0; i < k; ++i) {
    const int a = 2 + i, b = 2 + (i + 1) % k;
    sizes.insert(sizes.end(), {3, 3});
    verts.insert(verts.end(), {0, a, b, 1, b, a});
  }
  return Mesh(p, sizes, verts);
}

// Mixed triangles, quads, a pentagon and a hexagon, open.
Mesh mixed() {
  std::vector<double> p = {0, 0, 0, 1, 0, 0, 2, 0, 0.2, 3, 0, 0, 0, 1, 0.1, 1, 1, 0.3, 2, 1, 0,
                           3, 1, 0.1, 0, 2, 0, 1, 2.2, 0.2, 2, 2, 0, 3, 2, 0.3, 1.5, 3, 0.1};
  std::vector<int32_t> sizes = {4, 3, 3, 4, 5, 6};
  std::vector<int32_t> verts = {0, 1, 5, 4, 1, 2, 5, 2, 6, 5, 2, 3, 7, 6,
                                4, 5, 9, 12, 8, 5, 6, 7, 11, 10, 9};
  return Mesh(p, sizes, verts);
}

Mesh icosahedron() {
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<double> p = {-1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, 0, 0, -1, t, 0, 1, t,
                           0, -1, -t, 0, 1, -t, t, 0, -1, t, 0, 1, -t, 0, -1, -t, 0, 1};
  std::vector<int32_t> f = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4,
                            11, 10, 2, 10, 7, 6, 7, 1, 8, 3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8,
                            3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
  return Mesh(p, std::vector<int32_t>(20, 3), f);
}


TEST(Subdivide, CubeWithFractionalCreasesAndCorners) {
  Mesh m = cube();
  m.setEdgeSharpness(0, 1, 0.3);
  m.setEdgeSharpness(1, 3, 1.5);
  m.setEdgeSharpness(3, 2, 2.5);
  m.setEdgeSharpness(2, 4, 12.0);
  m.setEdgeSharpness(5, 7, 0.7);
  m.setVertexSharpness(6, 1.7);
  m.setVertexSharpness(7, 0.4);
  for (auto c : {CreaseMethod::Uniform, CreaseMethod::Chaikin})
    for (int l = 1; l <= 4; ++l) expectMatchesOpenSubdiv(m, options(Scheme::CatmullClark, Boundary::EdgeAndCorner, c), l, "cube");
}

TEST(Subdivide, ChaikinJunctions) {
  // Three and four semi-sharp edges meeting at vertices (Chaikin averages them, in float).
  Mesh m = cube();
  m.setEdgeSharpness(0, 1, 0.9);
  m.setEdgeSharpness(0, 2, 2.2);
  m.setEdgeSharpness(0, 6, 3.7);
  m.setEdgeSharpness(1, 3, 1.1);
  m.setEdgeSharpness(1, 7, 0.35);
  for (auto c : {CreaseMethod::Uniform, CreaseMethod::Chaikin})
    for (int l = 1; l <= 4; ++l) expectMatchesOpenSubdiv(m, options(Scheme::CatmullClark, Boundary::EdgeAndCorner, c), l, "junctions");
}

TEST(Subdivide, OpenGridBoundaryModesAndHoles) {
  Mesh m = grid(4);
  m.setEdgeSharpness(5, 6, 1.5);
  m.setEdgeSharpness(6, 7, 0.5);
  m.setEdgeSharpness(0, 1, 10);  // a user-infinite boundary edge (kept by `none`)
  m.setHole(5, true);
  for (auto b : {Boundary::None, Boundary::EdgeOnly, Boundary::EdgeAndCorner})
    for (auto c : {CreaseMethod::Uniform, CreaseMethod::Chaikin})
      for (int l = 1; l <= 3; ++l) expectMatchesOpenSubdiv(m, options(Scheme::CatmullClark, b, c), l, "grid");
}

TEST(Subdivide, MixedPolygonsBothTriangleRules) {
  Mesh m = mixed();
  m.setEdgeSharpness(1, 5, 0.8);
  for (auto t : {TriangleRule::CatmullClark, TriangleRule::Smooth})
    for (auto b : {Boundary::EdgeOnly, Boundary::EdgeAndCorner})
      for (int l = 1; l <= 3; ++l) expectMatchesOpenSubdiv(m, options(Scheme::CatmullClark, b, CreaseMethod::Uniform, t), l, "mixed");
  for (int l = 1; l <= 3; ++l) expectMatchesOpenSubdiv(m, options(Scheme::Bilinear), l, "mixed bilinear");
}

TEST(Subdivide, SmoothTrianglesAndHighValence) {
  for (int k : {3, 5, 17, 64})
    for (auto t : {TriangleRule::CatmullClark, TriangleRule::Smooth})
      for (int l = 1; l <= 2; ++l) {
        expectMatchesOpenSubdiv(pole(k), options(Scheme::CatmullClark, Boundary::EdgeOnly, CreaseMethod::Uniform, t), l, "pole " + std::to_string(k));
      }
  for (int k : {3, 5, 17, 64})
    for (int l = 1; l <= 3; ++l) expectMatchesOpenSubdiv(pole(k), options(Scheme::Loop), l, "loop pole");
}

TEST(Subdivide, LoopIcosahedronWithCreasesAndGrid) {
  Mesh m = icosahedron();
  m.setEdgeSharpness(0, 11, 1.3);
  m.setEdgeSharpness(11, 5, 2.6);
  m.setEdgeSharpness(5, 0, 0.4);
  m.setEdgeSharpness(0, 1, 3.0);
  m.setVertexSharpness(3, 2.2);
  for (auto c : {CreaseMethod::Uniform, CreaseMethod::Chaikin})
    for (int l = 1; l <= 3; ++l) expectMatchesOpenSubdiv(m, options(Scheme::Loop, Boundary::EdgeAndCorner, c), l, "icosahedron");
  Mesh g = grid(3, true);
  for (auto b : {Boundary::None, Boundary::EdgeOnly, Boundary::EdgeAndCorner})
    for (int l = 1; l <= 3; ++l) expectMatchesOpenSubdiv(g, options(Scheme::Loop, b), l, "loop grid");
}

TEST(Subdivide, IsolatedAndBowtieVertices) {
  // Two triangles sharing only a vertex (non-manifold), plus an isolated vertex.
  Mesh m({0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1, 0, 5, 5, 5}, {3, 3}, {0, 1, 2, 0, 3, 4});
  for (auto s : {Scheme::CatmullClark, Scheme::Loop, Scheme::Bilinear})
    for (int l = 1; l <= 3; ++l) expectMatchesOpenSubdiv(m, options(s), l, "bowtie");
}

// ---- the OpenSubdiv regression corpus ------------------------------------------------------

std::string corpusDir() {
  const char* env = std::getenv("LISSE_CORPUS");
  return env && *env ? env : LISSE_CORPUS_DIR;
}

Options optionsFromTags(const Mesh& m, Scheme s) {
  Options o;
  o.scheme = s;
  o.boundary = m.tags().boundary.value_or(Boundary::EdgeOnly);  // the harness's default
  o.creaseMethod = m.tags().creaseMethod.value_or(CreaseMethod::Uniform);
  o.triangleRule = m.tags().triangleRule.value_or(TriangleRule::CatmullClark);
  return o;
}

TEST(Subdivide, OpenSubdivCorpus) {
  DIR* dir = opendir(corpusDir().c_str());
  if (!dir) GTEST_SKIP() << "corpus not found at " << corpusDir();
  std::vector<std::string> names;
  while (dirent* d = readdir(dir)) {
    std::string n = d->d_name;
    if (n.size() > 4 && n.substr(n.size() - 4) == ".obj") names.push_back(n);
  }
  closedir(dir);
  std::sort(names.begin(), names.end());
  int compared = 0;
  for (const auto& name : names) {
    const Scheme s = name.rfind("loop_", 0) == 0       ? Scheme::Loop
                     : name.rfind("bilinear_", 0) == 0 ? Scheme::Bilinear
                                                       : Scheme::CatmullClark;
    Mesh m = Mesh::fromData(lisse::io::readMesh(corpusDir() + "/" + name));
    // Non-manifold edges: the Mesh holds them (issue 16); the kernels' rules for them are
    // compared once they have them.
    if (!lisse::nonManifoldEdges(m).empty()) continue;
    const Options o = optionsFromTags(m, s);
    for (int l = 1; l <= 3; ++l) expectMatchesOpenSubdiv(m, o, l, name);
    ++compared;
  }
  EXPECT_GT(compared, 100);
  std::printf("corpus: %d shapes compared, worst deviation %.3g of the diagonal\n", compared,
              worstRelative);
}

// ---- composition, Plan, errors --------------------------------------------------------------

void expectSameMesh(const Mesh& a, const Mesh& b) {
  ASSERT_EQ(a.numVertices(), b.numVertices());
  EXPECT_EQ(a.faceVertices(), b.faceVertices());
  EXPECT_EQ(a.edgeVertices(), b.edgeVertices());
  EXPECT_LE(maxDeviation(a.points(), b.points()), 1e-12 * diagonal(a.points()));
  EXPECT_EQ(a.edgeSharpness(), b.edgeSharpness());
  EXPECT_EQ(a.vertexSharpness(), b.vertexSharpness());
  EXPECT_EQ(a.holes(), b.holes());
}

TEST(Subdivide, OneLevelTwiceEqualsTwoLevels) {
  Mesh m = cube();
  m.setEdgeSharpness(0, 1, 2.5);
  m.setEdgeSharpness(1, 3, 1.25);
  m.setVertexSharpness(2, 1.5);
  m.setHole(3, true);
  for (auto c : {CreaseMethod::Uniform, CreaseMethod::Chaikin}) {
    const Options o = options(Scheme::CatmullClark, Boundary::EdgeAndCorner, c);
    expectSameMesh(subdivide(subdivide(m, o, 1), o, 1), subdivide(m, o, 2));
    expectSameMesh(subdivide(subdivide(m, o, 2), o, 1), subdivide(m, o, 3));
  }
  Mesh g = grid(3);
  g.setEdgeSharpness(5, 6, 1.5);
  const Options o = options(Scheme::CatmullClark, Boundary::EdgeAndCorner);
  expectSameMesh(subdivide(subdivide(g, o, 1), o, 1), subdivide(g, o, 2));
  const Options lo = options(Scheme::Loop);
  expectSameMesh(subdivide(subdivide(icosahedron(), lo, 1), lo, 1), subdivide(icosahedron(), lo, 2));
}

TEST(Plan, RefineAndMatrixMatchSubdivide) {
  Mesh m = grid(3);
  m.setEdgeSharpness(5, 6, 1.5);
  m.setEdgeSharpness(6, 10, 0.5);
  m.setVertexSharpness(9, 0.7);
  for (auto s : {Scheme::CatmullClark, Scheme::Bilinear}) {
    for (auto c : {CreaseMethod::Uniform, CreaseMethod::Chaikin}) {
      const Options o = options(s, Boundary::EdgeOnly, c);
      const Plan plan(m, o, 3);
      const Mesh direct = subdivide(m, o, 3);
      EXPECT_EQ(plan.mesh().points(), direct.points());
      EXPECT_EQ(plan.refine(m.points(), 3), direct.points());
      // Width 1 and 5 columns refine like the points.
      std::vector<double> wide(m.numVertices() * 5);
      std::mt19937 rng(7);
      std::uniform_real_distribution<double> u(-1, 1);
      for (auto& x : wide) x = u(rng);
      const std::vector<double> r5 = plan.refine(wide, 5);
      for (int col = 0; col < 5; ++col) {
        std::vector<double> one(m.numVertices());
        for (int i = 0; i < m.numVertices(); ++i) one[i] = wide[5 * i + col];
        const std::vector<double> r1 = plan.refine(one, 1);
        for (int64_t i = 0; i < plan.numVertices(); ++i) EXPECT_NEAR(r1[i], r5[5 * i + col], 1e-14);
      }
      const SparseMatrix a = plan.matrix();
      ASSERT_EQ(a.rows, plan.numVertices());
      ASSERT_EQ(a.cols, m.numVertices());
      for (int64_t i = 0; i < a.rows; ++i) {
        double sum = 0;
        for (int64_t k = a.rowOffsets[i]; k < a.rowOffsets[i + 1]; ++k) sum += a.weights[k];
        EXPECT_NEAR(sum, 1.0, 1e-13);
        for (int d = 0; d < 5; ++d) {
          double x = 0;
          for (int64_t k = a.rowOffsets[i]; k < a.rowOffsets[i + 1]; ++k)
            x += a.weights[k] * wide[5 * a.columns[k] + d];
          EXPECT_NEAR(x, r5[5 * i + d], 1e-13);
        }
      }
      // Same matrix as OpenSubdiv's stencils (rows in the same vertex order).
      const SparseMatrix ref = openSubdivStencils(m, o, 3);
      ASSERT_EQ(ref.rows, a.rows);
      for (int64_t i = 0; i < a.rows; ++i) {
        std::vector<double> x(a.cols, 0.0), y(a.cols, 0.0);
        for (int64_t k = a.rowOffsets[i]; k < a.rowOffsets[i + 1]; ++k) x[a.columns[k]] += a.weights[k];
        for (int64_t k = ref.rowOffsets[i]; k < ref.rowOffsets[i + 1]; ++k) y[ref.columns[k]] += ref.weights[k];
        for (int64_t j = 0; j < a.cols; ++j) EXPECT_NEAR(x[j], y[j], 1e-12);
      }
    }
  }
  const Options lo = options(Scheme::Loop);
  const Plan lp(icosahedron(), lo, 2);
  EXPECT_EQ(lp.refine(icosahedron().points(), 3), subdivide(icosahedron(), lo, 2).points());
}

TEST(Subdivide, BadRequests) {
  EXPECT_THROW(subdivide(cube(), options(), -1), std::invalid_argument);
  EXPECT_THROW(subdivide(cube(), options(Scheme::Loop), 1), lisse::TopologyError);
  try {
    subdivide(cube(), options(), 6, 1 << 20);
    ADD_FAILURE() << "no memory refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("MiB"), std::string::npos);
  }
  EXPECT_GT(estimateBytes(cube(), options(), 3), 0);
  EXPECT_EQ(subdivide(cube(), options(), 0).points(), cube().points());
}

}  // namespace

// The OpenSubdiv backend: counts, the limit it converges to, stencils against Interpolate,
// tags carried to the children, and OpenSubdiv's failures turned into exceptions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include <vector>

#include "lisse/core/errors.hpp"
#include "lisse/subdiv/subdivide.hpp"
#include "far_reference.hpp"
#include "test_meshes.hpp"

namespace {

using lisse::Boundary;
using lisse::CreaseMethod;
using lisse::Mesh;
using lisse::TriangleRule;
using namespace lisse::subdiv;

using lisse::test::cube;
using lisse::test::grid;

Mesh octahedron() {
  return Mesh({1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1},
              std::vector<int32_t>(8, 3),
              {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5});
}

Options catmark(Boundary b = Boundary::EdgeOnly) {
  Options o;
  o.boundary = b;
  return o;
}

// Applies a CSR matrix (rows x cols) to #cols by 3 points.
std::vector<double> applyMatrix(const SparseMatrix& m, const std::vector<double>& points) {
  std::vector<double> out(3 * m.rows, 0.0);
  for (int64_t r = 0; r < m.rows; ++r)
    for (int64_t k = m.rowOffsets[r]; k < m.rowOffsets[r + 1]; ++k)
      for (int c = 0; c < 3; ++c) out[3 * r + c] += m.weights[k] * points[3 * m.columns[k] + c];
  return out;
}

double maxAbsDiff(const std::vector<double>& a, const std::vector<double>& b) {
  EXPECT_EQ(a.size(), b.size());
  double d = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

// Largest distance from a point of a to its nearest point of b (small meshes only).
double pointSetDistance(const std::vector<double>& a, const std::vector<double>& b) {
  double worst = 0;
  for (size_t i = 0; i < a.size(); i += 3) {
    double best = INFINITY;
    for (size_t j = 0; j < b.size(); j += 3)
      best = std::min(best, std::hypot(a[i] - b[j], a[i + 1] - b[j + 1], a[i + 2] - b[j + 2]));
    worst = std::max(worst, best);
  }
  return worst;
}

int count(const std::vector<double>& v, double value) {
  return static_cast<int>(std::count(v.begin(), v.end(), value));
}

TEST(OpenSubdivBackend, CubeCounts) {
  Mesh r1 = subdivideOpenSubdiv(cube(), catmark(), 1);
  EXPECT_EQ(r1.numVertices(), 26);
  EXPECT_EQ(r1.numFaces(), 24);
  EXPECT_EQ(r1.numEdges(), 48);
  EXPECT_TRUE(r1.isQuadMesh());
  EXPECT_TRUE(r1.isClosed());
  Mesh r2 = subdivideOpenSubdiv(cube(), catmark(), 2);
  EXPECT_EQ(r2.numVertices(), 98);
  EXPECT_EQ(r2.numFaces(), 96);
  EXPECT_EQ(r2.numEdges(), 192);
  EXPECT_EQ(r2.eulerCharacteristic(), 2);
  EXPECT_TRUE(r2.isManifold());
}

TEST(OpenSubdivBackend, VertexChildrenComeFirst) {
  // OpenSubdiv's default order: the children of the base vertices keep their indices. Cube
  // vertex (-1,-1,1) moves to (Q + 2R)/3 = (-5/9, -5/9, 5/9).
  Mesh r = subdivideOpenSubdiv(cube(), catmark(), 1);
  EXPECT_NEAR(r.points()[0], -5.0 / 9, 1e-15);
  EXPECT_NEAR(r.points()[1], -5.0 / 9, 1e-15);
  EXPECT_NEAR(r.points()[2], 5.0 / 9, 1e-15);
}

TEST(OpenSubdivBackend, CubeCornerConvergesToItsLimit) {
  // Catmull-Clark limit mask at a valence-3 vertex of an all-quad mesh: V 3/8, edge neighbours
  // 1/6, diagonal neighbours 1/24, so cube vertex (-1,-1,1) has limit (-1/2,-1/2,1/2). Vertex 0
  // stays vertex 0 at every level, and its error shrinks geometrically.
  double previous = INFINITY;
  for (int levels = 1; levels <= 7; ++levels) {
    Mesh r = subdivideOpenSubdiv(cube(), catmark(), levels);
    const double error = std::hypot(r.points()[0] + 0.5, r.points()[1] + 0.5, r.points()[2] - 0.5);
    EXPECT_LT(error, 0.5 * previous) << "level " << levels;
    previous = error;
  }
  EXPECT_LT(previous, 1e-3);
}

TEST(OpenSubdivBackend, LevelZeroIsACopyAndLimitsAreChecked) {
  Mesh c = cube();
  c.setEdgeSharpness(0, 1, 2.0);
  Mesh r = subdivideOpenSubdiv(c, catmark(), 0);
  EXPECT_TRUE(r.points() == c.points());
  EXPECT_TRUE(r.faceVertices() == c.faceVertices());
  EXPECT_TRUE(r.edgeSharpness() == c.edgeSharpness());
  EXPECT_THROW(subdivideOpenSubdiv(c, catmark(), 16), std::invalid_argument);
  EXPECT_THROW(subdivideOpenSubdiv(c, catmark(), -1), std::invalid_argument);
  EXPECT_THROW(openSubdivStencils(c, catmark(), 16), std::invalid_argument);
  SparseMatrix identity = openSubdivStencils(c, catmark(), 0);
  EXPECT_EQ(maxAbsDiff(applyMatrix(identity, c.points()), c.points()), 0.0);
}

TEST(OpenSubdivBackend, StencilsMatchInterpolate) {
  Mesh creased = cube();
  creased.setEdgeSharpness(0, 1, 2.5);
  creased.setEdgeSharpness(1, 3, 0.5);
  creased.setVertexSharpness(7, 1.5);
  Options chaikin = catmark();
  chaikin.creaseMethod = CreaseMethod::Chaikin;
  Options loop;
  loop.scheme = Scheme::Loop;
  Options smoothTris = catmark(Boundary::EdgeAndCorner);
  smoothTris.triangleRule = TriangleRule::Smooth;
  struct Case {
    const char* name;
    Mesh mesh;
    Options options;
  };
  const Case cases[] = {{"cube", cube(), catmark()},
                        {"creased cube", creased, catmark()},
                        {"creased cube, chaikin", creased, chaikin},
                        {"grid, edge-and-corner", grid(3), catmark(Boundary::EdgeAndCorner)},
                        {"grid, boundary none", grid(3), catmark(Boundary::None)},
                        {"triangle grid, smooth triangles", grid(2, true), smoothTris},
                        {"octahedron, loop", octahedron(), loop}};
  for (const Case& c : cases)
    for (int levels = 1; levels <= 3; ++levels) {
      SCOPED_TRACE(std::string(c.name) + ", levels " + std::to_string(levels));
      Mesh refined = subdivideOpenSubdiv(c.mesh, c.options, levels);
      SparseMatrix s = openSubdivStencils(c.mesh, c.options, levels);
      ASSERT_EQ(s.rows, refined.numVertices());
      ASSERT_EQ(s.cols, c.mesh.numVertices());
      EXPECT_LT(maxAbsDiff(applyMatrix(s, c.mesh.points()), refined.points()), 1e-12);
      for (int64_t r = 0; r < s.rows; ++r) {  // partition of unity
        double sum = 0;
        for (int64_t k = s.rowOffsets[r]; k < s.rowOffsets[r + 1]; ++k) sum += s.weights[k];
        ASSERT_NEAR(sum, 1.0, 1e-12) << "row " << r;
      }
    }
}

TEST(OpenSubdivBackend, CreaseSharpnessDecaysOnTheChildren) {
  Mesh c = cube();
  c.setEdgeSharpness(0, 1, 2.5);
  c.setVertexSharpness(5, 1.25);
  Mesh r1 = subdivideOpenSubdiv(c, catmark(), 1);
  EXPECT_EQ(count(r1.edgeSharpness(), 1.5), 2);
  EXPECT_EQ(count(r1.edgeSharpness(), 0.0), r1.numEdges() - 2);
  EXPECT_EQ(r1.vertexSharpness()[5], 0.25);  // vertex children keep their indices
  Mesh r2 = subdivideOpenSubdiv(c, catmark(), 2);
  EXPECT_EQ(count(r2.edgeSharpness(), 0.5), 4);
  EXPECT_FALSE(subdivideOpenSubdiv(c, catmark(), 3).hasSharpness());
  // The sharp child edges are the halves of the parent edge: they touch vertices 0 and 1.
  for (int32_t e = 0; e < r1.numEdges(); ++e)
    if (r1.edgeSharpness()[e] > 0) {
      const int32_t a = r1.edgeVertices()[2 * e], b = r1.edgeVertices()[2 * e + 1];
      EXPECT_TRUE(a == 0 || a == 1 || b == 0 || b == 1) << a << "-" << b;
    }
}

TEST(OpenSubdivBackend, OneLevelTwiceEqualsTwoLevels) {
  Mesh c = cube();
  c.setEdgeSharpness(0, 1, 2.5);
  c.setEdgeSharpness(1, 3, 1.0);
  c.setVertexSharpness(6, 3.0);
  for (Options o : {catmark(), [] {
         Options ch = catmark();
         ch.creaseMethod = CreaseMethod::Chaikin;
         return ch;
       }()}) {
    Mesh once = subdivideOpenSubdiv(c, o, 3);
    Mesh twice = subdivideOpenSubdiv(subdivideOpenSubdiv(subdivideOpenSubdiv(c, o, 1), o, 1), o, 1);
    ASSERT_EQ(once.numVertices(), twice.numVertices());
    EXPECT_LT(pointSetDistance(once.points(), twice.points()), 1e-14);
    EXPECT_LT(pointSetDistance(twice.points(), once.points()), 1e-14);
  }
}

// Far's own hole tags of the last level, from a refiner built with OpenSubdiv's API alone (the
// reference for the output's holes).
std::vector<uint8_t> farHoles(const Mesh& m, Boundary boundary, int levels) {
  const auto r = lisse::test::farRefiner(m, catmark(boundary));
  r->RefineUniform(OpenSubdiv::Far::TopologyRefiner::UniformOptions(levels));
  const OpenSubdiv::Far::TopologyLevel& last = r->GetLevel(levels);
  std::vector<uint8_t> out(last.GetNumFaces());
  for (int32_t f = 0; f < last.GetNumFaces(); ++f) out[f] = last.IsFaceHole(f);
  return out;
}

TEST(OpenSubdivBackend, DerivedTagsAreNotStored) {
  // edge-and-corner pins the grid's corners and every boundary edge is infinitely sharp inside
  // OpenSubdiv; the output keeps only the user's tags (none here), yet the corner stays put.
  Mesh g = grid(3);
  Mesh r = subdivideOpenSubdiv(g, catmark(Boundary::EdgeAndCorner), 2);
  EXPECT_FALSE(r.hasSharpness());
  EXPECT_EQ(r.points()[0], g.points()[0]);
  EXPECT_EQ(r.points()[1], g.points()[1]);
}

TEST(OpenSubdivBackend, BoundaryNoneHolesAreStored) {
  // boundary none: Far excludes the faces at boundary vertices from the limit surface by
  // tagging them as holes, at every level. Unlike derived sharpness (which any later
  // refinement derives again), those faces must not be drawn, so the output carries Far's
  // tags: a 3x3 grid keeps only its middle face's children. An infinitely sharp boundary
  // edge keeps its faces (selective interpolation, OpenSubdiv >= 3.4.1).
  Mesh g = grid(3);
  for (int levels = 1; levels <= 2; ++levels) {
    const Mesh r = subdivideOpenSubdiv(g, catmark(Boundary::None), levels);
    EXPECT_EQ(r.holes(), farHoles(g, Boundary::None, levels));
    EXPECT_EQ(std::count(r.holes().begin(), r.holes().end(), 0), 1 << (2 * levels));
    EXPECT_EQ(subdivide(g, catmark(Boundary::None), levels).holes(), r.holes());
  }
  Mesh s = grid(3);
  s.setEdgeSharpness(0, 1, 10.0);
  s.setEdgeSharpness(1, 2, 10.0);
  s.setEdgeSharpness(2, 3, 10.0);
  s.setHole(4, true);
  for (Boundary b : {Boundary::None, Boundary::EdgeOnly}) {
    const Mesh r = subdivideOpenSubdiv(s, catmark(b), 2);
    EXPECT_EQ(r.holes(), farHoles(s, b, 2));
    EXPECT_EQ(subdivide(s, catmark(b), 2).holes(), r.holes());
  }
}

TEST(OpenSubdivBackend, HolesFollowTheirFaces) {
  Mesh c = cube();
  c.setHole(2, true);
  Mesh r1 = subdivideOpenSubdiv(c, catmark(), 1);
  Mesh r2 = subdivideOpenSubdiv(c, catmark(), 2);
  EXPECT_EQ(std::count(r1.holes().begin(), r1.holes().end(), 1), 4);
  EXPECT_EQ(std::count(r2.holes().begin(), r2.holes().end(), 1), 16);
  for (int f = 0; f < 4; ++f) EXPECT_TRUE(r1.holes()[8 + f]);  // children by parent face
}

TEST(OpenSubdivBackend, FaceVaryingIsRefined) {
  // One UV square per cube face (24 values); the default fvar rule (all linear) makes the
  // child values bilinear: a face's centre value is (0.5, 0.5).
  Mesh c = cube();
  lisse::FaceVarying uv;
  for (int f = 0; f < 6; ++f) {
    uv.values.insert(uv.values.end(), {0, 0, 1, 0, 1, 1, 0, 1});
    for (int k = 0; k < 4; ++k) uv.indices.push_back(4 * f + k);
  }
  c.setFaceVarying(uv);
  Mesh r = subdivideOpenSubdiv(c, catmark(), 1);
  ASSERT_TRUE(r.faceVarying().has_value());
  const auto& fv = *r.faceVarying();
  ASSERT_EQ(static_cast<int64_t>(fv.indices.size()), r.numCorners());
  // Child face 0 of face 0: corners (parent corner 0, edge 0, face centre, edge 3).
  const int centre = fv.indices[2];
  EXPECT_DOUBLE_EQ(fv.values[2 * centre], 0.5);
  EXPECT_DOUBLE_EQ(fv.values[2 * centre + 1], 0.5);
}

TEST(OpenSubdivBackend, LoopNeedsTriangles) {
  Options loop;
  loop.scheme = Scheme::Loop;
  try {
    subdivideOpenSubdiv(grid(1), loop, 1);
    FAIL() << "no exception";
  } catch (const lisse::TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("face 0"), std::string::npos) << e.what();
  }
  EXPECT_THROW(openSubdivStencils(cube(), loop, 1), lisse::TopologyError);
  EXPECT_EQ(subdivideOpenSubdiv(octahedron(), loop, 1).numFaces(), 32);
}

TEST(OpenSubdivBackend, OpenSubdivErrorsBecomeExceptions) {
  // A face with more than 65535 vertices passes lisse's checks but exceeds OpenSubdiv's valence
  // limit: its factory fails, and the reason it reported ends up in the exception.
  const int n = 70000;
  std::vector<double> p;
  std::vector<int32_t> verts;
  for (int i = 0; i < n; ++i) {
    p.insert(p.end(), {std::cos(2 * M_PI * i / n), std::sin(2 * M_PI * i / n), 0.0});
    verts.push_back(i);
  }
  Mesh big(p, {n}, verts);
  try {
    subdivideOpenSubdiv(big, catmark(), 1);
    FAIL() << "no exception";
  } catch (const lisse::TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("65535"), std::string::npos) << e.what();
  }
  EXPECT_THROW(openSubdivStencils(big, catmark(), 1), lisse::TopologyError);
  // The recorded message does not leak into the next, successful call.
  EXPECT_EQ(subdivideOpenSubdiv(cube(), catmark(), 1).numFaces(), 24);
}

}  // namespace

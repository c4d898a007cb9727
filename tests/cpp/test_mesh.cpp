// lisse::Mesh and its half-edges, checked against OpenMesh's own add_face construction.
#include <gtest/gtest.h>

#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include "lisse/core/errors.hpp"
#include "lisse/mesh/crease_angle.hpp"
#include "lisse/mesh/crease_chains.hpp"
#include "lisse/mesh/mesh.hpp"
#include "lisse/mesh/openmesh.hpp"

using lisse::Mesh;

namespace {

Mesh cube() {
  std::vector<double> p = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
  std::vector<int32_t> f = {0, 3, 2, 1, 4, 5, 6, 7, 0, 1, 5, 4, 1, 2, 6, 5, 2, 3, 7, 6, 3, 0, 4, 7};
  return Mesh(p, std::vector<int32_t>(6, 4), f);
}

// A 3x3 grid of quads (open, one boundary loop), vertices row by row.
Mesh grid(int n = 3) {
  std::vector<double> p;
  std::vector<int32_t> f;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) p.insert(p.end(), {double(i), double(j), 0.0});
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      int a = j * (n + 1) + i;
      f.insert(f.end(), {a, a + 1, a + n + 2, a + n + 1});
    }
  return Mesh(p, std::vector<int32_t>(n * n, 4), f);
}

// The same faces through OpenMesh's add_face: our numbering must be its numbering.
void expectSameAsOpenMesh(const Mesh& m) {
  lisse::PolyMesh om;
  for (int v = 0; v < m.numVertices(); ++v)
    om.add_vertex(lisse::PolyMesh::Point(m.points()[3 * v], m.points()[3 * v + 1], m.points()[3 * v + 2]));
  for (int f = 0; f < m.numFaces(); ++f) {
    std::vector<OpenMesh::VertexHandle> vs;
    for (int c = m.faceOffsets()[f]; c < m.faceOffsets()[f + 1]; ++c) vs.emplace_back(m.faceVertices()[c]);
    ASSERT_TRUE(om.add_face(vs).is_valid());
  }
  const auto& he = m.halfEdges();
  ASSERT_EQ(int(om.n_edges()), m.numEdges());
  for (int h = 0; h < he.numHalfedges(); ++h) {
    OpenMesh::HalfedgeHandle hh(h);
    EXPECT_EQ(om.from_vertex_handle(hh).idx(), he.origin[h]) << "half-edge " << h;
    EXPECT_EQ(om.to_vertex_handle(hh).idx(), he.target(h));
    EXPECT_EQ(om.face_handle(hh).idx(), he.face[h]);
    if (he.face[h] >= 0) EXPECT_EQ(om.next_halfedge_handle(hh).idx(), he.next[h]);
  }
  for (int f = 0; f < m.numFaces(); ++f) EXPECT_EQ(om.halfedge_handle(OpenMesh::FaceHandle(f)).idx(), he.faceHalfedge[f]);
  // The filled PolyMesh walks like OpenMesh's own: same face-vertex order from fv_range.
  const lisse::PolyMesh& filled = m.openMesh();
  for (auto fh : om.faces()) {
    std::vector<int> a, b;
    for (auto vh : om.fv_range(fh)) a.push_back(vh.idx());
    for (auto vh : filled.fv_range(OpenMesh::FaceHandle(fh.idx()))) b.push_back(vh.idx());
    EXPECT_EQ(a, b);
  }
  for (auto vh : filled.vertices()) {
    int count = 0;
    for (auto h : filled.voh_range(vh)) { (void)h; ++count; }
    EXPECT_EQ(count, int(om.valence(OpenMesh::VertexHandle(vh.idx()))));
    EXPECT_EQ(filled.is_boundary(vh), om.is_boundary(OpenMesh::VertexHandle(vh.idx())));
  }
}

}  // namespace

TEST(Mesh, CubeCountsAndTopology) {
  Mesh m = cube();
  EXPECT_EQ(m.numVertices(), 8);
  EXPECT_EQ(m.numEdges(), 12);
  EXPECT_TRUE(m.isClosed());
  EXPECT_TRUE(m.isManifold());
  EXPECT_TRUE(m.isQuadMesh());
  EXPECT_EQ(m.eulerCharacteristic(), 2);
  EXPECT_EQ(m.genus(), 0);
  EXPECT_TRUE(m.boundaryLoops().empty());
  for (int v : m.valences()) EXPECT_EQ(v, 3);
  expectSameAsOpenMesh(m);
}

TEST(Mesh, GridBoundary) {
  Mesh m = grid();
  EXPECT_FALSE(m.isClosed());
  ASSERT_EQ(m.boundaryLoops().size(), 1u);
  EXPECT_EQ(m.boundaryLoops()[0].size(), 12u);
  EXPECT_EQ(m.eulerCharacteristic(), 1);
  EXPECT_EQ(m.genus(), 0);
  auto adj = m.faceAdjacency();
  EXPECT_EQ(adj[0], -1);  // face 0, edge (0,1) is on the boundary
  EXPECT_EQ(adj[1], 1);   // edge (1,5) is shared with face 1
  expectSameAsOpenMesh(m);
}

TEST(Mesh, NonManifoldVertexIsHeldAndCirculated) {
  // Two triangles touching at vertex 0 only (a bowtie).
  std::vector<double> p = {0, 0, 0, 1, 0, 0, 1, 1, 0, -1, 0, 0, -1, -1, 0};
  Mesh m(p, {3, 3}, {0, 1, 2, 0, 3, 4});
  EXPECT_FALSE(m.isManifold());
  EXPECT_EQ(m.findEdge(0, 4), m.findEdge(4, 0));
  EXPECT_GE(m.findEdge(0, 4), 0);
  EXPECT_GE(m.findEdge(0, 2), 0);
  EXPECT_EQ(m.findEdge(1, 3), -1);
  EXPECT_EQ(m.boundaryLoops().size(), 1u);  // the fans are linked into one loop through 0
}

TEST(Mesh, HoldsWhatHalfEdgesCannotAndTheirViewsRefuse) {
  std::vector<double> p(5 * 3, 0.0);
  for (int i = 0; i < 5; ++i) p[3 * i] = i;
  // Held (OpenSubdiv takes them); only the half-edges refuse, when asked for.
  EXPECT_THROW(Mesh(p, {3, 3, 3}, {0, 1, 2, 1, 0, 3, 0, 1, 4}).halfEdges(),
               lisse::TopologyError);                                                 // 3 faces
  EXPECT_THROW(Mesh(p, {3, 3}, {0, 1, 2, 0, 1, 3}).halfEdges(), lisse::TopologyError);  // same way
  EXPECT_THROW(Mesh(p, {3}, {0, 1, 1}).halfEdges(), lisse::TopologyError);  // repeated vertex
  EXPECT_THROW(Mesh(p, {3}, {0, 1, 7}), std::invalid_argument);             // out of range
  EXPECT_THROW(Mesh(p, {2}, {0, 1}), std::invalid_argument);                // too small
  try {
    Mesh(p, {3, 3, 3}, {0, 1, 2, 1, 0, 3, 0, 1, 4}).openMesh();
    ADD_FAILURE() << "the OpenMesh view of a three-face edge was built";
  } catch (const lisse::TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("edge (0, 1)"), std::string::npos) << e.what();
  }
  std::vector<double> bad = p;
  bad[4] = std::nan("");
  EXPECT_THROW(Mesh(bad, {3}, {0, 1, 2}), std::invalid_argument);
}

TEST(Mesh, SharpnessByVertexPairAndRoundTripThroughData) {
  Mesh m = cube();
  m.setEdgeSharpness(0, 1, 2.5);
  m.setVertexSharpness(6, 3.0);
  m.setHole(2, true);
  EXPECT_THROW(m.setEdgeSharpness(0, 6, 1.0), std::invalid_argument);  // not an edge
  EXPECT_THROW(m.setEdgeSharpness(0, 1, -1.0), std::invalid_argument);
  Mesh back = Mesh::fromData(m.toData());
  EXPECT_EQ(back.edgeSharpness(), m.edgeSharpness());
  EXPECT_EQ(back.vertexSharpness(), m.vertexSharpness());
  EXPECT_EQ(back.holes(), m.holes());
}

TEST(Mesh, TrustedKernelNumberingGivesTheSameHalfEdgeStructure) {
  Mesh m = grid(4);
  // Reverse the edge numbering and flip every edge: the structure must still be consistent.
  const int E = m.numEdges();
  std::vector<int32_t> ev(2 * E), fe(m.faceEdges().size());
  for (int e = 0; e < E; ++e) {
    ev[2 * (E - 1 - e)] = m.edgeVertices()[2 * e + 1];
    ev[2 * (E - 1 - e) + 1] = m.edgeVertices()[2 * e];
  }
  for (size_t c = 0; c < fe.size(); ++c) fe[c] = E - 1 - m.faceEdges()[c];
  Mesh t = Mesh::fromTrusted(m.points(), m.faceSizes(), m.faceOffsets(), m.faceVertices(), ev, fe,
                             {}, {}, {});
  EXPECT_EQ(t.boundaryLoops().size(), 1u);
  EXPECT_EQ(t.eulerCharacteristic(), m.eulerCharacteristic());
  EXPECT_EQ(t.faceAdjacency(), m.faceAdjacency());
  EXPECT_EQ(t.valences(), m.valences());
}

TEST(Mesh, FromOpenMesh) {
  Mesh m = cube();
  Mesh back = lisse::fromOpenMesh(m.openMesh());
  EXPECT_EQ(back.faceVertices(), m.faceVertices());
  EXPECT_EQ(back.points(), m.points());
}

TEST(CreaseByAngle, CubeGetsTwelveEdgesAndEightCorners) {
  Mesh m = cube();
  const auto r = lisse::creaseByAngle(m, 30.0, 10.0, true, 10.0);
  EXPECT_EQ(r.edges, 12);
  EXPECT_EQ(r.corners, 8);
  for (double s : m.edgeSharpness()) EXPECT_EQ(s, 10.0);
  for (double s : m.vertexSharpness()) EXPECT_EQ(s, 10.0);
  Mesh flat = grid();
  EXPECT_EQ(lisse::creaseByAngle(flat, 0.0, 1.0, true, 1.0).edges, 0);  // flat: no angle > 0
  EXPECT_THROW(lisse::creaseByAngle(flat, 180.0, 1.0, true, 0.0), std::invalid_argument);
  EXPECT_THROW(lisse::creaseByAngle(flat, 10.0, -1.0, true, 0.0), std::invalid_argument);
}

TEST(AdoptEdgeNumbering, MovesSharpnessWithItsEdgesAndRefusesAWrongOne) {
  Mesh m = cube();
  m.setEdgeSharpness(0, 3, 2.5);
  std::vector<int32_t> edges = m.edgeVertices(), faceEdges = m.faceEdges();
  // Reverse the edge order and flip every edge: the same edges, numbered another way.
  const int32_t ne = m.numEdges();
  std::vector<int32_t> newEdges(2 * ne);
  for (int32_t e = 0; e < ne; ++e) {
    newEdges[2 * (ne - 1 - e)] = edges[2 * e + 1];
    newEdges[2 * (ne - 1 - e) + 1] = edges[2 * e];
  }
  for (auto& e : faceEdges) e = ne - 1 - e;
  Mesh copy = m;
  copy.adoptEdgeNumbering(newEdges, faceEdges);
  EXPECT_EQ(copy.edgeSharpness()[copy.findEdge(0, 3)], 2.5);
  EXPECT_EQ(copy.halfEdges().numEdges(), ne);
  std::vector<int32_t> wrong = faceEdges;
  std::swap(wrong[0], wrong[1]);
  EXPECT_THROW(copy.adoptEdgeNumbering(newEdges, wrong), std::invalid_argument);
}

TEST(CreaseChains, LoopsAndRunsOfEqualSharpness) {
  Mesh m = cube();
  // The top face's four edges: one closed loop of equal sharpness.
  m.setEdgeSharpness(4, 5, 2.0);
  m.setEdgeSharpness(5, 6, 2.0);
  m.setEdgeSharpness(6, 7, 2.0);
  m.setEdgeSharpness(7, 4, 2.0);
  auto c = lisse::creaseChains(m);
  ASSERT_EQ(c.lengths, std::vector<int32_t>({5}));
  EXPECT_EQ(c.indices.front(), c.indices.back());
  EXPECT_EQ(c.sharpness, std::vector<double>({2.0}));
  // A different sharpness on one edge splits the loop at its two ends.
  m.setEdgeSharpness(6, 7, 3.0);
  c = lisse::creaseChains(m);
  ASSERT_EQ(c.lengths, std::vector<int32_t>({4, 2}));
  EXPECT_EQ(c.indices, std::vector<int32_t>({6, 5, 4, 7, 6, 7}));
  EXPECT_EQ(c.sharpness, std::vector<double>({2.0, 3.0}));
}

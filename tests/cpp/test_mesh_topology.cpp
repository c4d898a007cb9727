// The Mesh's edges and non-manifold tags against OpenSubdiv's own: Far::TopologyRefinerFactory
// builds its base level from the same face-vertices (Vtr's completeTopologyFromFaceVertices), and
// our numbering, orientation, creases by vertex pair and non-manifold classes must be its.
#include <dirent.h>

#include <algorithm>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include "lisse/core/errors.hpp"
#include "lisse/mesh/io.hpp"
#include "lisse/mesh/manifold.hpp"
#include "lisse/mesh/mesh.hpp"

using lisse::Mesh;
namespace Far = OpenSubdiv::Far;
namespace Sdc = OpenSubdiv::Sdc;

namespace {

std::string corpusDir() {
  const char* env = std::getenv("LISSE_CORPUS");
  return env && *env ? env : LISSE_CORPUS_DIR;
}

std::vector<std::string> corpusFiles() {
  std::vector<std::string> files;
  if (DIR* d = opendir(corpusDir().c_str())) {
    while (dirent* e = readdir(d)) {
      std::string n = e->d_name;
      if (n.size() > 4 && n.substr(n.size() - 4) == ".obj") files.push_back(corpusDir() + "/" + n);
    }
    closedir(d);
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Far's base level from the mesh's faces and its creases/corners stated by vertex pair (as a
// file states them), Catmull-Clark rules (edge numbering does not depend on the scheme).
std::unique_ptr<Far::TopologyRefiner> farOf(const Mesh& m, const lisse::MeshData& d) {
  Far::TopologyDescriptor desc;
  desc.numVertices = m.numVertices();
  desc.numFaces = m.numFaces();
  desc.numVertsPerFace = m.faceSizes().data();
  desc.vertIndicesPerFace = m.faceVertices().data();
  std::vector<float> creaseWeights(d.creaseSharpness.begin(), d.creaseSharpness.end());
  desc.numCreases = static_cast<int>(creaseWeights.size());
  desc.creaseVertexIndexPairs = d.creaseVertices.data();
  desc.creaseWeights = creaseWeights.data();
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  Sdc::Options options;
  options.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
  return std::unique_ptr<Far::TopologyRefiner>(
      Factory::Create(desc, Factory::Options(Sdc::SCHEME_CATMARK, options)));
}

void expectSameAsFar(const lisse::MeshData& data, const std::string& name) {
  Mesh m = Mesh::fromData(data);
  auto refiner = farOf(m, data);
  ASSERT_TRUE(refiner) << name;
  const Far::TopologyLevel& level = refiner->GetLevel(0);
  ASSERT_EQ(level.GetNumEdges(), m.numEdges()) << name;
  for (int e = 0; e < m.numEdges(); ++e) {
    auto ev = level.GetEdgeVertices(e);
    ASSERT_EQ(ev[0], m.edgeVertices()[2 * e]) << name << " edge " << e;
    ASSERT_EQ(ev[1], m.edgeVertices()[2 * e + 1]) << name << " edge " << e;
  }
  for (int f = 0; f < m.numFaces(); ++f) {
    auto fe = level.GetFaceEdges(f);
    for (int i = 0; i < fe.size(); ++i)
      ASSERT_EQ(fe[i], m.faceEdges()[m.faceOffsets()[f] + i]) << name << " face " << f;
  }
  // Creases stated by vertex pair land on the same edge (Far sharpens boundary and non-manifold
  // edges itself, so compare the others).
  const std::vector<int32_t> nmEdges = lisse::nonManifoldEdges(m);
  for (int e = 0; e < m.numEdges(); ++e) {
    EXPECT_EQ(level.IsEdgeNonManifold(e),
              std::binary_search(nmEdges.begin(), nmEdges.end(), e)) << name << " edge " << e;
    if (!level.IsEdgeBoundary(e) && !level.IsEdgeNonManifold(e))
      EXPECT_FLOAT_EQ(level.GetEdgeSharpness(e), static_cast<float>(m.edgeSharpness()[e]))
          << name << " edge " << e;
  }
  const std::vector<int32_t> nmVerts = lisse::nonManifoldVertices(m);
  std::vector<uint8_t> used(m.numVertices(), 0);
  for (int32_t v : m.faceVertices()) used[v] = 1;
  for (int v = 0; v < m.numVertices(); ++v)
    if (used[v])
      EXPECT_EQ(level.IsVertexNonManifold(v),
                std::binary_search(nmVerts.begin(), nmVerts.end(), v)) << name << " vertex " << v;
  EXPECT_EQ(m.isManifold(), nmEdges.empty() && nmVerts.empty());
}

lisse::MeshData faces(int numVertices, std::vector<int32_t> sizes, std::vector<int32_t> verts) {
  lisse::MeshData d;
  d.points.assign(3 * numVertices, 0.0);
  for (int v = 0; v < numVertices; ++v) d.points[3 * v] = v;  // distinct, finite
  d.faceSizes = std::move(sizes);
  d.faceVertices = std::move(verts);
  return d;
}

}  // namespace

TEST(MeshTopology, EdgesAndNonManifoldTagsAreFarsOnTheWholeCorpus) {
  const auto files = corpusFiles();
  ASSERT_EQ(files.size(), 122u) << "corpus at " << corpusDir();
  std::vector<std::string> noHalfEdges, nonManifold;
  for (const auto& f : files) {
    lisse::MeshData d = lisse::io::readMesh(f);
    expectSameAsFar(d, f);
    const Mesh m = Mesh::fromData(d);
    const std::string name = f.substr(f.rfind('/') + 1);
    if (!m.isManifold()) nonManifold.push_back(name);
    try {
      m.halfEdges();
    } catch (const lisse::TopologyError&) {
      noHalfEdges.push_back(name);
    }
  }
  // The ten shapes with non-manifold edges (or faces repeating a vertex) and the two
  // "nonman_verts" shapes (a closed fan touching another fan at a vertex) have no half-edges;
  // catmark_gregory_test4 has a vertex with two open fans, which half-edges hold.
  const std::vector<std::string> noHalfEdgeShapes = {
      "catmark_fan.obj", "catmark_nonman_edge100.obj", "catmark_nonman_edges.obj",
      "catmark_nonman_quadpole360.obj", "catmark_nonman_quadpole64.obj",
      "catmark_nonman_quadpole8.obj", "catmark_nonman_verts.obj", "catmark_val2_nonman.obj",
      "loop_nonman_edge100.obj", "loop_nonman_edges.obj", "loop_nonman_verts.obj",
      "loop_val2_interior.obj"};
  EXPECT_EQ(noHalfEdges, noHalfEdgeShapes);
  std::vector<std::string> expectedNonManifold = noHalfEdgeShapes;
  expectedNonManifold.push_back("catmark_gregory_test4.obj");
  std::sort(expectedNonManifold.begin(), expectedNonManifold.end());
  EXPECT_EQ(nonManifold, expectedNonManifold);
}

TEST(MeshTopology, HandMadeNonManifoldConnectivityIsFars) {
  // Three triangles on edge (0, 1); two faces along (0, 1) the same way; a degenerate corner; a
  // face running along (1, 2) twice; two quads sharing only vertex 0; a bow tie; a face visiting
  // vertex 0 twice (a pinched hexagon).
  expectSameAsFar(faces(5, {3, 3, 3}, {0, 1, 2, 1, 0, 3, 0, 1, 4}), "three on an edge");
  expectSameAsFar(faces(4, {3, 3}, {0, 1, 2, 0, 1, 3}), "same direction");
  expectSameAsFar(faces(4, {4, 3}, {0, 1, 1, 2, 2, 1, 3}), "degenerate corner");
  expectSameAsFar(faces(3, {4}, {0, 1, 2, 1}), "along a pair twice");
  expectSameAsFar(faces(7, {4, 4}, {0, 1, 2, 3, 0, 4, 5, 6}), "quads sharing a vertex");
  expectSameAsFar(faces(5, {3, 3}, {0, 1, 2, 0, 3, 4}), "bow tie");
  expectSameAsFar(faces(5, {6}, {0, 1, 2, 0, 3, 4}), "pinched face");
  // Creases by vertex pair next to a three-face edge, on it, and on a pair a face runs along twice.
  lisse::MeshData d = faces(7, {3, 3, 3, 3, 4}, {0, 1, 2, 1, 0, 3, 0, 1, 4, 2, 1, 5, 4, 5, 6, 5});
  d.creaseVertices = {2, 1, 0, 1, 5, 6};
  d.creaseSharpness = {2.0, 1.5, 3.0};
  expectSameAsFar(d, "creases");
}

TEST(MeshTopology, HalfEdgeViewsRefuseOnlyWhenAskedAndNameTheElement) {
  std::vector<double> p(7 * 3, 0.0);
  for (int i = 0; i < 7; ++i) p[3 * i] = i;
  auto message = [](const Mesh& m) {
    try {
      m.halfEdges();
    } catch (const lisse::TopologyError& e) {
      return std::string(e.what());
    }
    return std::string("built");
  };
  Mesh three(p, {3, 3, 3}, {0, 1, 2, 1, 0, 3, 0, 1, 4});  // held
  EXPECT_EQ(three.numEdges(), 7);
  EXPECT_FALSE(three.isManifold());
  EXPECT_EQ(lisse::nonManifoldEdges(three), std::vector<int32_t>{0});
  EXPECT_NE(message(three).find("edge (0, 1) is shared by 3 faces (0, 1, 2)"), std::string::npos)
      << message(three);
  EXPECT_THROW(three.openMesh(), lisse::TopologyError);
  EXPECT_THROW(three.boundaryLoops(), lisse::TopologyError);
  EXPECT_FALSE(three.isClosed());
  EXPECT_EQ(three.eulerCharacteristic(), 5 - 7 + 3);
  EXPECT_EQ(three.findEdge(1, 0), 0);
  Mesh same(p, {3, 3}, {0, 1, 2, 0, 1, 3});
  EXPECT_NE(message(same).find("faces 0, 1 both run along edge (0, 1) in the same direction"),
            std::string::npos) << message(same);
  Mesh repeat(p, {3}, {0, 1, 1});
  EXPECT_NE(message(repeat).find("face 0 repeats vertex 1"), std::string::npos) << message(repeat);
  // Two tetrahedra sharing vertex 0: closed fans a half-edge circulation cannot link.
  Mesh tets(p, std::vector<int32_t>(8, 3),
            {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 0, 5, 4, 0, 4, 6, 0, 6, 5, 4, 5, 6});
  EXPECT_EQ(lisse::nonManifoldVertices(tets), std::vector<int32_t>{0});
  EXPECT_TRUE(lisse::nonManifoldEdges(tets).empty());
  EXPECT_NE(message(tets).find("vertex 0: its faces form several fans"), std::string::npos)
      << message(tets);
  EXPECT_TRUE(tets.isClosed());
}

#pragma once
/// lisse::Mesh: the polygon mesh a user holds. Flat arrays (points, faces in CSR form) with their
/// edges, per-edge crease sharpness, per-vertex corner sharpness, per-face hole flags, the
/// subdivision options read from a file's tags and optional face-varying (UV) data.
/// A Mesh holds any connectivity OpenSubdiv accepts: edges in one, two or more faces, faces
/// running along an edge in either direction, vertices whose faces form several fans, faces
/// repeating a vertex. Its edges are numbered as OpenSubdiv numbers them (lisse/mesh/edges.hpp).
/// The half-edge arrays and the OpenMesh PolyMesh (double points) are built from the same arrays
/// on first use, with the same indices, for the meshes a half-edge structure can hold; asking
/// for them on another mesh throws TopologyError naming the first offending face, edge or vertex.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lisse/core/options.hpp"
#include "lisse/mesh/edges.hpp"
#include "lisse/mesh/half_edges.hpp"
#include "lisse/mesh/mesh_data.hpp"

namespace lisse {

struct PolyMesh;  // OpenMesh::PolyMesh_ArrayKernelT with double points: lisse/mesh/openmesh.hpp

/// Face-varying values: values #T by width; indices one per face corner.
struct FaceVarying {
  int width = 2;
  std::vector<double> values;
  std::vector<int32_t> indices;
};

class Mesh {
 public:
  Mesh();
  /// points: #V by 3 (row-major); faceSizes: #F; faceVertices: sum(faceSizes).
  /// Validates all of it (finite points, indices in range, faces of >= 3 vertices) and numbers
  /// the edges (lisse::numberEdges). Throws std::invalid_argument; any connectivity is held.
  Mesh(std::vector<double> points, std::vector<int32_t> faceSizes,
       std::vector<int32_t> faceVertices);
  /// From what a file or caller states: creases by vertex pairs (an edge that does not exist is
  /// an error naming it), corners, holes, tags and UVs, all validated. Throws
  /// std::invalid_argument (TopologyError among them); a crease or corner tag refused where
  /// the data names its file and line (MeshData::source, creaseLines, cornerLines) is an
  /// IoError naming them, as the readers' own errors are.
  static Mesh fromData(MeshData data);

  /// For kernels whose output is valid by construction: no validation, and the kernel's edge
  /// numbering is kept (one edge per vertex pair except where OpenSubdiv makes more, as in
  /// lisse::numberEdges). edgeVertices #E by 2; faceEdges one per corner (the edge
  /// from corner c to c+1); edgeSharpness #E, vertexSharpness #V, holes #F (empty = all zero).
  /// The half-edge arrays are derived on first use.
  static Mesh fromTrusted(std::vector<double> points, std::vector<int32_t> faceSizes,
                          std::vector<int32_t> faceOffsets, std::vector<int32_t> faceVertices,
                          std::vector<int32_t> edgeVertices, std::vector<int32_t> faceEdges,
                          std::vector<double> edgeSharpness, std::vector<double> vertexSharpness,
                          std::vector<uint8_t> holes);

  Mesh(const Mesh&);
  Mesh& operator=(const Mesh&);
  Mesh(Mesh&&) noexcept;
  Mesh& operator=(Mesh&&) noexcept;
  ~Mesh();

  /// Takes another numbering (and orientation) of this mesh's own edges, such as a kernel
  /// output's, e.g. to restore a pickled mesh exactly. edgeVertices #E by 2, faceEdges one per
  /// corner (the edge from corner c to c+1). Throws std::invalid_argument naming the first
  /// corner whose edge does not join its two vertices or that breaks the one-to-one mapping.
  /// Edge sharpness moves with its edge; the half-edges are rebuilt on next use.
  void adoptEdgeNumbering(std::vector<int32_t> edgeVertices, std::vector<int32_t> faceEdges);

  /// Back to the file view (creases as vertex pairs with non-zero sharpness, etc.).
  MeshData toData() const;

  int32_t numVertices() const { return static_cast<int32_t>(points_.size() / 3); }
  int32_t numFaces() const { return static_cast<int32_t>(faceSizes_.size()); }
  int32_t numEdges() const { return static_cast<int32_t>(edgeVertices_.size() / 2); }
  int64_t numCorners() const { return static_cast<int64_t>(faceVertices_.size()); }

  const std::vector<double>& points() const { return points_; }  ///< #V by 3
  /// Replaces the points (same count, finite); the OpenMesh view is rebuilt on next use.
  void setPoints(std::vector<double> points);
  const std::vector<int32_t>& faceSizes() const { return faceSizes_; }
  const std::vector<int32_t>& faceOffsets() const { return faceOffsets_; }  ///< #F+1
  const std::vector<int32_t>& faceVertices() const { return faceVertices_; }
  const std::vector<int32_t>& edgeVertices() const { return edgeVertices_; }  ///< #E by 2
  const std::vector<int32_t>& faceEdges() const { return faceEdges_; }  ///< per corner
  /// Half-edge arrays (same edge numbering), derived on first use. Throws TopologyError naming
  /// the first offending face, edge or vertex when a half-edge mesh cannot hold this one
  /// (lisse::buildHalfEdges).
  const HalfEdges& halfEdges() const;
  /// Each vertex's edges (increasing), derived on first use.
  const VertexEdges& vertexEdges() const;

  /// The edge joining a and b (either direction), or -1; where OpenSubdiv made several edges on
  /// one vertex pair, the lowest-numbered (the one Far's findEdge, hence its creases, takes).
  int32_t findEdge(int32_t a, int32_t b) const;

  const std::vector<double>& edgeSharpness() const { return edgeSharpness_; }      ///< #E
  const std::vector<double>& vertexSharpness() const { return vertexSharpness_; }  ///< #V
  const std::vector<uint8_t>& holes() const { return holes_; }                     ///< #F
  /// Setters validate (finite, >= 0; indices in range) and name the offending element.
  void setEdgeSharpness(int32_t edge, double sharpness);
  void setEdgeSharpness(int32_t a, int32_t b, double sharpness);  ///< by vertex pair
  void setVertexSharpness(int32_t vertex, double sharpness);
  void setHole(int32_t face, bool hole);
  void setAllEdgeSharpness(std::vector<double> values);    ///< #E
  void setAllVertexSharpness(std::vector<double> values);  ///< #V
  void setAllHoles(std::vector<uint8_t> values);           ///< #F, each 0 or 1

  const MeshTags& tags() const { return tags_; }
  MeshTags& tags() { return tags_; }
  const std::optional<FaceVarying>& faceVarying() const { return faceVarying_; }
  void setFaceVarying(std::optional<FaceVarying> fvar);  ///< validated against the corners

  bool hasSharpness() const;  ///< any edge or vertex sharpness > 0
  bool hasHoles() const;

  // Topological queries.
  /// #V: number of incident edges (a degenerate edge counts twice, as in OpenSubdiv).
  std::vector<int32_t> valences() const;
  /// Boundary loops, each the vertices in order along its boundary half-edges. Needs the
  /// half-edges (TopologyError otherwise).
  std::vector<std::vector<int32_t>> boundaryLoops() const;
  /// Per corner: the face across that corner's edge, or -1 (the classic adjacency table). Needs
  /// the half-edges (TopologyError otherwise): with three faces on an edge there is no "the".
  std::vector<int32_t> faceAdjacency() const;
  /// V - E + F over the vertices used by faces, with this mesh's edges (any connectivity).
  int64_t eulerCharacteristic() const;
  bool isClosed() const;  ///< no edge in exactly one face (any connectivity)
  /// No non-manifold edge or vertex (lisse/mesh/manifold.hpp).
  bool isManifold() const;
  bool isTriangleMesh() const;
  bool isQuadMesh() const;
  int32_t numConnectedComponents() const;  ///< of faces (isolated vertices not counted)
  /// Genus of a closed orientable manifold: (2*components - chi)/2; with boundaries the loops
  /// are counted as discs: (2*components - chi - loops)/2. Needs the half-edges (boundary
  /// loops): TopologyError naming the offending element otherwise.
  int64_t genus() const;

  /// The OpenMesh half-edge mesh with the same indices, built on first use; TopologyError as
  /// halfEdges() when a half-edge mesh cannot hold this one.
  const PolyMesh& openMesh() const;

 private:
  std::vector<double> points_;
  std::vector<int32_t> faceSizes_, faceOffsets_, faceVertices_;
  std::vector<int32_t> edgeVertices_, faceEdges_;
  mutable std::shared_ptr<const HalfEdges> halfEdges_;  // shared: immutable once built
  mutable std::shared_ptr<const VertexEdges> vertexEdges_;  // for findEdge, built on first use
  std::vector<double> edgeSharpness_, vertexSharpness_;
  std::vector<uint8_t> holes_;
  MeshTags tags_;
  std::optional<FaceVarying> faceVarying_;
  mutable std::shared_ptr<PolyMesh> openMesh_;  // cache; reset when points change
};

/// Prefix sums #F+1 of face sizes; throws std::invalid_argument if a size is < 3 or the sum
/// overflows int32.
std::vector<int32_t> faceOffsetsOf(const std::vector<int32_t>& faceSizes);

}  // namespace lisse

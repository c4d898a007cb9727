#pragma once
/// Flat half-edge connectivity, for the meshes a half-edge structure can hold (see
/// buildHalfEdges). For a mesh built from a face list the numbering is OpenMesh's (and
/// OpenSubdiv's): edges in the order they first appear when walking the faces in order (corner c
/// to corner c+1),
/// half-edge 2e runs the way edge e first appears and 2e+1 is its twin. Kernel outputs keep the
/// kernel's edge numbering. Either way the OpenMesh PolyMesh filled from these arrays
/// (lisse::fillOpenMesh) has the same vertex, edge, half-edge and face indices.
#include <cstdint>
#include <vector>

namespace lisse {

struct HalfEdges {
  std::vector<int32_t> edgeVertices;    ///< #E by 2: half-edge 2e runs edgeVertices[2e] -> [2e+1]
  std::vector<int32_t> cornerHalfedge;  ///< per face corner c: the half-edge leaving corner c
  std::vector<int32_t> next;            ///< #H: next half-edge in its face (or boundary loop)
  std::vector<int32_t> origin;          ///< #H: vertex the half-edge leaves
  std::vector<int32_t> face;            ///< #H: its face, -1 for a boundary half-edge
  std::vector<int32_t> vertexHalfedge;  ///< #V: one outgoing half-edge (a boundary one when the
                                        ///< vertex is on the boundary), -1 for an isolated vertex
  std::vector<int32_t> faceHalfedge;    ///< #F: the half-edge entering the face's first corner
                                        ///< (OpenMesh's: its face circulators start there)

  int32_t numEdges() const { return static_cast<int32_t>(edgeVertices.size() / 2); }
  int32_t numHalfedges() const { return static_cast<int32_t>(next.size()); }
  static int32_t twin(int32_t h) { return h ^ 1; }
  int32_t target(int32_t h) const { return origin[h ^ 1]; }
  int32_t faceEdge(int32_t corner) const { return cornerHalfedge[corner] >> 1; }
  bool isBoundary(int32_t h) const { return face[h] < 0; }
  bool isBoundaryEdge(int32_t e) const { return face[2 * e] < 0 || face[2 * e + 1] < 0; }
};

/// Builds the half-edges of a face list (edges numbered by lisse::numberEdges, i.e. as OpenSubdiv
/// and OpenMesh number them). faceOffsets: #F+1 prefix sums of the face sizes; indices must be
/// in range. Throws lisse::TopologyError when a half-edge mesh cannot hold the connectivity,
/// naming the first offending element: a face repeating a vertex (first by face), then an edge
/// used by more than two faces or twice in one direction (first by edge number), then a vertex
/// whose faces form several fans one of which is closed (several open fans are held: circulation
/// links them through their boundary half-edges, as OpenMesh does).
HalfEdges buildHalfEdges(int32_t numVertices, const std::vector<int32_t>& faceOffsets,
                         const std::vector<int32_t>& faceVertices);

/// The same for a given edge numbering (faceEdges: one edge per corner, the edge from corner c to
/// c+1; edgeVertices #E by 2, e.g. a kernel's or lisse::numberEdges'): keeps it, with half-edge
/// 2e running edgeVertices[2e] -> [2e+1]. Same checks and errors as buildHalfEdges.
HalfEdges buildHalfEdgesFromEdges(int32_t numVertices, const std::vector<int32_t>& faceOffsets,
                                  const std::vector<int32_t>& faceVertices,
                                  const std::vector<int32_t>& faceEdges,
                                  std::vector<int32_t> edgeVertices);

}  // namespace lisse

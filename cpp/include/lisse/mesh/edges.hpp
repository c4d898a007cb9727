#pragma once
/// The edges of a face list, for any connectivity OpenSubdiv accepts (edges in one, two or more
/// faces, faces running along an edge in either direction, faces repeating a vertex), numbered
/// exactly as OpenSubdiv's Vtr numbers them (Vtr::internal::Level::completeTopologyFromFaceVertices,
/// which Far::TopologyRefinerFactory uses when only face-vertices are given):
///   walking the faces in order and each face's corners in order, the corner c -> c+1 (vertices
///   a -> b) takes the edge already joining a and b (the first one created) unless
///   - a == b (a degenerate edge, from a face repeating a vertex consecutively): always a new
///     edge, or
///   - that edge is already used by this same face (a face running along a and b twice): a new
///     edge instance;
///   otherwise a new edge is created, oriented a -> b.
/// So every unordered vertex pair is one edge, except for those two Far-made duplicates.
#include <cstdint>
#include <vector>

namespace lisse {

struct EdgeNumbering {
  std::vector<int32_t> edgeVertices;  ///< #E by 2, each edge oriented as its first corner
  std::vector<int32_t> faceEdges;     ///< per corner c: the edge from corner c to c+1
};

/// faceOffsets: #F+1 prefix sums; faceVertices already checked to be in [0, numVertices).
EdgeNumbering numberEdges(int32_t numVertices, const std::vector<int32_t>& faceOffsets,
                          const std::vector<int32_t>& faceVertices);

/// Edges incident to each vertex, in increasing edge order (CSR): the edges of vertex v are
/// edges[offsets[v] .. offsets[v+1]); a degenerate edge (v, v) is listed once.
struct VertexEdges {
  std::vector<int64_t> offsets;  ///< #V+1
  std::vector<int32_t> edges;
};
VertexEdges vertexEdgesOf(int32_t numVertices, const std::vector<int32_t>& edgeVertices);

/// The edge joining a and b that OpenSubdiv's Level::findEdge gives (the lowest-numbered one
/// when Far made duplicates; for a == b the first degenerate edge at a), or -1.
int32_t findEdgeIn(const VertexEdges& ve, const std::vector<int32_t>& edgeVertices, int32_t a,
                   int32_t b);

}  // namespace lisse

#pragma once
/// The explicit repair for those who need half-edges: a manifold copy of any Mesh, made by
/// duplicating vertices only (faces, their order and their corner order are kept).
#include <cstdint>
#include <vector>

#include "lisse/mesh/mesh.hpp"

namespace lisse {

struct SplitNonManifold {
  Mesh mesh;                       ///< manifold: isManifold() and halfEdges() hold
  std::vector<int32_t> vertexMap;  ///< per output vertex: the input vertex it copies
};

/// Each vertex becomes one vertex per fan of its faces (faces joined across manifold edges);
/// the input vertex keeps its index for the fan of its first corner, the other fans get new
/// vertices appended in order of their first corner. Where that is not yet enough (a face
/// visiting a vertex twice, an edge whose faces stay joined around both its ends, as on a Moebius
/// band or at a degenerate edge) the offending corner gets a vertex of its own, until every edge
/// has one face or two running along it in opposite directions and every vertex one fan.
/// Output face f is input face f with corners mapped: faceVertices_out[c] maps back to
/// faceVertices_in[c]. Edge sharpness goes to the output edges on the same corners, vertex
/// sharpness to every copy, holes, tags and face-varying data are kept.
SplitNonManifold splitNonManifold(const Mesh& mesh);

}  // namespace lisse

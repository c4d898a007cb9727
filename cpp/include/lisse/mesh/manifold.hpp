#pragma once
/// Where a Mesh is not manifold, in the classes OpenSubdiv's Vtr tags as non-manifold
/// (Level::ETag::_nonManifold, VTag::_nonManifold; Far::TopologyLevel::IsEdgeNonManifold /
/// IsVertexNonManifold), so the answers agree with Far's on the same faces.
#include <cstdint>
#include <vector>

namespace lisse {

class Mesh;

/// Edges (increasing) that are non-manifold: used by more than two faces; used by two faces
/// running along it in the same direction; degenerate (both ends the same vertex: a face repeating
/// a vertex consecutively); or one of the several edges OpenSubdiv makes on one vertex pair when a
/// face runs along that pair twice (the first and the extra ones).
std::vector<int32_t> nonManifoldEdges(const Mesh& mesh);

/// Vertices (increasing) that are non-manifold: an end of a non-manifold edge; visited twice by
/// one face; or whose faces form more than one fan (faces around the vertex joined across its
/// manifold edges make more than one group: two solids sharing the vertex, a bow tie).
/// Vertices used by no face are not listed (OpenSubdiv tags those too; they have no faces to
/// subdivide).
std::vector<int32_t> nonManifoldVertices(const Mesh& mesh);

/// Per edge: 1 when it is manifold (one face, or two faces running along it in opposite
/// directions, with distinct ends and not duplicated), 0 otherwise.
std::vector<uint8_t> manifoldEdgeFlags(const Mesh& mesh);

/// Per corner: its fan, the smallest corner of the group of corners at the same vertex whose
/// faces are joined across manifold edges (flags from manifoldEdgeFlags). A manifold vertex has
/// one fan; split_non_manifold makes one vertex per fan.
std::vector<int32_t> cornerFans(const Mesh& mesh, const std::vector<uint8_t>& manifoldEdge);

}  // namespace lisse

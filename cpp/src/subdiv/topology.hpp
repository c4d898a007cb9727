#pragma once
/// One level of a subdivision hierarchy as flat int32 arrays (the kernel's data, like
/// OpenSubdiv's Vtr::Level, but corner-based): made once from a Mesh for level 0, then level to
/// level by refine.hpp. No handles, no pointers, no per-element allocation.
///
/// A face corner c is the half-edge leaving cornerVert[c] inside its face; cornerTwin[c] is the
/// corner of the neighbouring face along the same edge (-1 on a boundary). Walking
/// c -> cornerTwin[prev(c)] turns around a vertex in OpenSubdiv's order (counter-clockwise,
/// starting, on a boundary, at the face whose leading edge is the boundary).
#include <cstdint>
#include <utility>
#include <vector>

#include "lisse/mesh/mesh.hpp"
#include "lisse/subdiv/options.hpp"

namespace lisse::subdiv {

struct Level {
  int32_t numVertices = 0, numEdges = 0, numFaces = 0;
  /// 3 or 4 when every face has that size (always the case after one level), 0 for mixed faces.
  int faceSize = 0;
  std::vector<int32_t> faceOffsets;  ///< #F+1 (only when faceSize == 0)
  std::vector<int32_t> cornerFace;   ///< per corner (only when faceSize == 0)

  std::vector<int32_t> cornerVert;  ///< per corner: its vertex (the face-vertex list)
  /// per corner: 2*edge + dir, dir = 1 when the corner's vertex is edgeVerts[2*edge+1]. In the
  /// last level of a hierarchy (plainEdges) it holds the edge alone: that is the output.
  std::vector<int32_t> cornerEdge;
  bool plainEdges = false;
  std::vector<int32_t> cornerTwin;  ///< per corner: the corner across its edge, or -1
  std::vector<int32_t> edgeVerts;   ///< #E by 2
  std::vector<int32_t> edgeCorner;  ///< #E: a corner running along the edge (its first face)
  /// #V: where the walk around the vertex starts (OpenSubdiv's first face), -1 for isolated
  /// and non-manifold vertices (several fans, or on a non-manifold edge), which keep explicit
  /// edge and corner lists instead (Vtr's vertex-edge and vertex-face order).
  std::vector<int32_t> vertCorner;
  std::vector<int32_t> nonManifoldVerts;    ///< ids (ascending)
  std::vector<int32_t> nonManifoldOffsets;  ///< CSR into nonManifoldEdges (#nonManifold+1)
  std::vector<int32_t> nonManifoldEdges;    ///< incident edges, OpenSubdiv's order
  std::vector<int32_t> nonManifoldCornerOffsets;  ///< CSR into nonManifoldCorners
  std::vector<int32_t> nonManifoldCorners;  ///< the vertex's corners, one per incident face
  /// Non-manifold edges (Vtr's: one of 3+ faces, 2 faces in the same direction, or repeated in
  /// a face), ascending, with their corners in face order (CSR). Their corners have no twin;
  /// they are infinitely sharp, so no mask needs their faces.
  std::vector<int32_t> nonManifoldEdgeList;
  std::vector<int32_t> nonManifoldEdgeCornerOffsets;
  std::vector<int32_t> nonManifoldEdgeCorners;

  // Sharpness in single precision, as OpenSubdiv keeps it (so values and decay match it bit
  // for bit). Boundary edges are infinitely sharp (10), as in Far.
  std::vector<float> edgeSharpness;  ///< #E
  std::vector<float> vertSharpness;  ///< #V
  std::vector<int32_t> sharpEdges;   ///< edges with sharpness > 0 (ascending)
  std::vector<int32_t> sharpVerts;   ///< vertices with sharpness > 0 (ascending)
  /// Aligned with sharpEdges / sharpVerts: 1 where the sharpness was derived from the topology
  /// (boundary edges; edge-and-corner corners and non-manifold vertices) rather than tagged by
  /// the user. The output Mesh, like the OpenSubdiv backend's, keeps only the user's values,
  /// since every refinement derives the others again.
  std::vector<uint8_t> sharpEdgeDerived, sharpVertDerived;
  std::vector<uint8_t> holes;        ///< #F user holes and their children, empty when none
  /// Aligned with the PARENT's sharpEdges: 1 when both child edges are still sharp (the edge
  /// point then takes the crease mask, else the crease-to-smooth blend).
  std::vector<uint8_t> parentCrease;
  /// Last levels only (plainEdges): the output Mesh's arrays, made after the topology, when
  /// the parent can be gone (the dense float sharpness arrays above are then left empty).
  std::vector<double> outEdgeSharpness, outVertSharpness;
  std::vector<int32_t> outFaceSizes, outFaceOffsets;
  /// Last levels, until the output arrays exist: the user's (not derived) child sharpness.
  std::vector<std::pair<int32_t, float>> userEdgeSharpness, userVertSharpness;
  /// #V: the vertex rule (rules.hpp Rule bits); empty until tagRules().
  std::vector<uint8_t> vertRule;
  /// Vertices whose rule is not Smooth (ascending); filled by tagRules().
  std::vector<int32_t> specialVerts;

  int64_t numCorners() const { return static_cast<int64_t>(cornerVert.size()); }
  int32_t faceOf(int32_t c) const {
    return faceSize == 4 ? c >> 2 : faceSize == 3 ? c / 3 : cornerFace[c];
  }
  int32_t faceBegin(int32_t f) const { return faceSize ? f * faceSize : faceOffsets[f]; }
  int32_t faceLength(int32_t f) const {
    return faceSize ? faceSize : faceOffsets[f + 1] - faceOffsets[f];
  }
  int32_t next(int32_t c) const {
    if (faceSize == 4) return (c & ~3) | ((c + 1) & 3);
    if (faceSize == 3) return c % 3 == 2 ? c - 2 : c + 1;
    const int32_t f = cornerFace[c];
    return c + 1 < faceOffsets[f + 1] ? c + 1 : faceOffsets[f];
  }
  int32_t prev(int32_t c) const {
    if (faceSize == 4) return (c & ~3) | ((c + 3) & 3);
    if (faceSize == 3) return c % 3 == 0 ? c + 2 : c - 1;
    const int32_t f = cornerFace[c];
    return c > faceOffsets[f] ? c - 1 : faceOffsets[f + 1] - 1;
  }
  int32_t edgeOf(int32_t c) const { return cornerEdge[c] >> 1; }
  int32_t dirOf(int32_t c) const { return cornerEdge[c] & 1; }
  bool hasHoles() const { return !holes.empty(); }
};

/// Level 0 from a Mesh, with Far's base-level tagging (prepareComponentTagsAndSharpness):
/// boundary and non-manifold edges infinitely sharp, `edge-and-corner` corners (one face, two
/// edges) and non-manifold / isolated vertices given vertex sharpness 10 (except OpenSubdiv
/// 3.5's interior non-manifold crease, the "fin": two non-manifold edges, no boundary, more
/// faces than edges), `none`'s holes (every face at a boundary vertex with a boundary edge the
/// user did not make infinitely sharp, for Catmull-Clark and Loop), and the rules tagged. Any
/// connectivity OpenSubdiv accepts: a mesh whose edges are not all manifold gets Vtr's edge
/// numbering (its face-vertex order) rebuilt from the face vertices. Loop requires triangles
/// (TopologyError naming the face).
Level buildBaseLevel(const Mesh& cage, const Options& options);

/// The level restricted to `faces` (in that order): vertices and edges renumbered in order of
/// first appearance (vertexMap: new -> old vertex), every tag kept as the level has it (the
/// non-manifold lists, sharpness, holes), so a region of a refined level refines as the level
/// does, unlike a fresh base level of the same faces (which would re-derive Far's base-level
/// tags, e.g. merge the two halves of a split degenerate edge). Edges that lose a face and
/// vertices that lose a corner in the region become infinitely sharp: only the interior of the
/// region is meant to be used. region.cpp.
Level restrictLevel(const Level& level, const std::vector<int32_t>& faces,
                    std::vector<int32_t>& vertexMap);

/// Fills vertRule and specialVerts from the level's sharpness (OpenSubdiv's rule is a function of
/// the vertex sharpness and the number of sharp incident edges at every level).
void tagRules(Level& level);

/// The incident edges of a vertex in OpenSubdiv's order (ring walk, or the explicit list of a
/// non-manifold vertex), appended to `edges`; also the corners leaving the vertex (one per
/// face, Vtr's vertex-face order) to `corners` when it is not null.
void vertexEdges(const Level& level, int32_t v, std::vector<int32_t>& edges,
                 std::vector<int32_t>* corners = nullptr);

}  // namespace lisse::subdiv

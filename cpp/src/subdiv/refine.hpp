#pragma once
/// One level of uniform refinement, level -> level: child topology by fixed arithmetic on the
/// parent's corners, edges and vertices (OpenSubdiv's Vtr numbering), child sharpness (uniform
/// decay or Chaikin, in float like Sdc), child holes and rules.
///
/// Numbering (Vtr's default, orderVerticesFromFacesFirst = false):
///   child vertices: [children of vertices (same index), of faces (Catmull-Clark / bilinear),
///                    of edges];
///   child faces: Catmull-Clark one per parent corner (face f's children at its corner offsets),
///                Loop four per triangle (4f + k, the middle one last);
///   child edges: [children of faces, one per parent corner (Loop: three per triangle),
///                 two per parent edge (2e + k, k the end vertex)].
#include <cstdint>
#include <vector>

#include "lisse/mesh/mesh.hpp"

#include "lisse/subdiv/options.hpp"
#include "lisse/subdiv/plan.hpp"
#include "subdiv/topology.hpp"

namespace lisse::subdiv {

/// Counts of the level after `parent` (int64 so a request can be sized before it is made).
struct LevelCounts {
  int64_t vertices = 0, edges = 0, faces = 0, corners = 0;
};
LevelCounts childCounts(const LevelCounts& parent, Scheme scheme);

/// The child of `parent`. With `last` the child holds only what an output Mesh needs
/// (cornerVert, cornerEdge as plain edge ids, edgeVerts, sharpness, holes); otherwise it is a
/// full level, ready to be refined again (rules tagged).
/// points, when given, is sized (child.numVertices by width) together with the child's arrays.
Level refineLevel(const Level& parent, const Options& options, bool last,
                  std::vector<double>* points = nullptr, int width = 3);

struct Refined {
  Level last;
  std::vector<double> points;
};
/// The last level of `parent` refined with its points (#V by 3), as refineLevel(..., last = true)
/// and interpolate() make it, releasing the parent as it goes: the points first (interpolate()
/// reads the whole parent), then the topology (which reads only the parent's corners and edge
/// vertices), then, the parent gone, the rest of the output (sharpness, face sizes and
/// offsets), so the peak is about the output alone.
Refined refineLastReleasing(Level&& parent, std::vector<double>&& points, const Options& options);

/// `base` refined `levels` >= 1 times with its points (#V by 3): the last level (refined with
/// last = true) and its points. parents, when given, receives every parent level in order;
/// without it each level is released as its child is made (refineLastReleasing for the last).
Refined refineLevels(Level base, std::vector<double> points, const Options& options, int levels,
                     std::vector<Level>* parents = nullptr);

/// The output Mesh of a last level (refineLevel(..., last = true)), its arrays moved in: faces,
/// edges in the kernel's numbering, sharpness widened to double, holes. points: #V by 3.
Mesh toMesh(Level&& last, std::vector<double> points);

/// More levels than any mesh can be refined to (a single quad would have 4^kMaxRefineLevels faces).
constexpr int kMaxRefineLevels = 64;

/// Throws std::invalid_argument for levels outside 0..kMaxRefineLevels, core::MemoryLimitError for an
/// estimate above maxBytes (0: lisse::core::memoryLimit()) for that footprint.
void checkRequest(const Mesh& cage, const Options& options, int levels, int64_t maxBytes,
                  Footprint footprint = Footprint::OutputAndParent);

/// First index of the child vertices of faces and of edges in the child level.
inline int32_t firstChildOfFaces(const Level& parent) { return parent.numVertices; }
inline int32_t firstChildOfEdges(const Level& parent, Scheme scheme) {
  return parent.numVertices + (scheme == Scheme::Loop ? 0 : parent.numFaces);
}

}  // namespace lisse::subdiv

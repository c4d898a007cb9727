// subdivide(): refine level by level, each level's topology, sharpness and points made once and
// the parent freed; the last level builds only what the output Mesh holds.
#include "lisse/subdiv/subdivide.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <stdexcept>
#include <string>

#include "lisse/core/interrupt.hpp"
#include "lisse/core/memory.hpp"
#include "lisse/core/progress.hpp"
#include "core/unit_frame.hpp"
#include "subdiv/interpolate.hpp"
#include "lisse/subdiv/plan.hpp"
#include "subdiv/refine.hpp"

namespace lisse::subdiv {

int64_t estimateBytes(const Mesh& cage, const Options& options, int levels, Footprint footprint) {
  if (levels < 0) throw std::invalid_argument("levels must be >= 0, got " + std::to_string(levels));
  LevelCounts c{cage.numVertices(), cage.numEdges(), cage.numFaces(), cage.numCorners()};
  if (levels == 0) return 24 * c.vertices + 16 * c.corners + 16 * c.edges + 9 * c.faces;
  // A full level: corner vertex, edge and twin (and face, for mixed faces), edge vertices,
  // corner and sharpness, vertex corner and sharpness and rule, points.
  auto full = [](const LevelCounts& l) {
    return 16 * l.corners + 16 * l.edges + 8 * l.vertices + 24 * l.vertices;
  };
  // OpenSubdiv's Far keeps every level's Vtr::Level (face-vertex and face-edge lists, edge-face
  // and vertex-face/edge lists with their local indices and offsets, sharpness, tags) and each
  // refinement's parent-child maps.
  auto vtrLevel = [](const LevelCounts& l) {
    return 14 * l.corners + 9 * l.faces + 45 * l.edges + 22 * l.vertices;
  };
  auto vtrRefinement = [](const LevelCounts& p, const LevelCounts& ch) {
    return 8 * p.corners + 4 * p.faces + 12 * p.edges + 4 * p.vertices +
           5 * (ch.faces + ch.edges + ch.vertices);
  };
  LevelCounts parent = c;
  int64_t parents = 0, far = vtrLevel(c);
  for (int l = 0; l < levels; ++l) {
    parent = c;
    parents += full(parent);
    c = childCounts(c, options.scheme);
    far += vtrLevel(c) + vtrRefinement(parent, c);
    if (c.corners > (int64_t(1) << 40)) break;  // absurd already; avoid overflow
  }
  // Output mesh: points, face sizes and offsets, corner vertices and edges, edge vertices,
  // sharpness (double), vertex sharpness (double), holes.
  const int64_t out = 24 * c.vertices + 8 * c.faces + 8 * c.corners + 8 * c.edges +
                      8 * c.edges + 8 * c.vertices + c.faces;
  switch (footprint) {
    case Footprint::Output:
      // refineLastReleasing: the whole parent beside the child's points and topology, then
      // the output alone (the parent released).
      return std::max(out, full(parent) + 24 * c.vertices + 8 * c.corners + 8 * c.edges);
    case Footprint::AllLevels:
      return out + parents;
    case Footprint::OpenSubdiv:
      // Far's levels beside the output, and the last two levels' rows of points.
      return far + out + 24 * (c.vertices + parent.vertices);
    case Footprint::OutputAndParent:
    default:
      // The last parent level kept beside the output, with float working copies of the
      // sharpness (what a caller of refineLevel holds, e.g. limitPoints).
      return out + 4 * c.edges + 4 * c.vertices + full(parent);
  }
}

Mesh toMesh(Level&& L, std::vector<double> points) {
  if (!L.plainEdges)
    for (auto& e : L.cornerEdge) e >>= 1;
  return Mesh::fromTrusted(std::move(points), std::move(L.outFaceSizes),
                           std::move(L.outFaceOffsets), std::move(L.cornerVert),
                           std::move(L.edgeVerts), std::move(L.cornerEdge),
                           std::move(L.outEdgeSharpness), std::move(L.outVertSharpness),
                           std::move(L.holes));
}

void checkRequest(const Mesh& cage, const Options& options, int levels, int64_t maxBytes,
                  Footprint footprint) {
  if (levels < 0) throw std::invalid_argument("levels must be >= 0, got " + std::to_string(levels));
  if (levels > kMaxRefineLevels)
    throw std::invalid_argument("levels: " + std::to_string(levels) + " is more than " +
                                std::to_string(kMaxRefineLevels) + " (no mesh can be refined that far)");
  core::checkMemory(estimateBytes(cage, options, levels, footprint),
                    "subdivide: " + std::to_string(levels) + " levels of this mesh",
                    "; ask for fewer levels or raise the memory limit", maxBytes);
}

Refined refineLevels(Level level, std::vector<double> points, const Options& options, int levels,
                     std::vector<Level>* parents) {
  // progress=: level l costs about 4^l (each level has about four times its parent's elements)
  auto weight = [](int l) { return int64_t(1) << (2 * std::min(l, 24)); };
  int64_t total = 0;
  for (int l = 1; l <= levels; ++l) total += weight(l);
  core::progressAddTotal(total);
  for (int l = 1; l <= levels; ++l) {
    core::pollInterrupt();  // between levels; the kernels' loops poll per block too
    if (l > 1) core::progressAdvance(weight(l - 1));
    if (l == levels && !parents) {
      Refined r = refineLastReleasing(std::move(level), std::move(points), options);
      core::progressAdvance(weight(levels));
      return r;
    }
    std::vector<double> next;
    Level child = refineLevel(level, options, l == levels, &next, 3);
    interpolate(level, child, options, points.data(), next.data(), 3);
    points.swap(next);
    if (parents) parents->push_back(std::move(level));
    level = std::move(child);
  }
  if (levels > 0) core::progressAdvance(weight(levels));
  return {std::move(level), std::move(points)};
}

Mesh subdivide(const Mesh& cage, const Options& options, int levels, int64_t maxBytes) {
  checkRequest(cage, options, levels, maxBytes, Footprint::Output);
  if (levels == 0) return cage;
  // (points near the ends of double's range refined scaled by a power of two: the rules' sums
  // of points near 1e308 overflowed to inf)
  return core::inFrame(
      cage, core::kRefinementWindow,
      [&](const Mesh& c) {
        Refined r = refineLevels(buildBaseLevel(c, options), c.points(), options, levels);
        Mesh out = toMesh(std::move(r.last), std::move(r.points));
        out.tags() = c.tags();  // the file's option tags travel with the mesh, as in the backend
        return out;
      },
      [](Mesh& m, int e) { core::scaleMeshPoints(m, e); });
}

Mesh subdivide(const Mesh& cage, const Options& options, int levels) {
  return subdivide(cage, options, levels, 0);
}

}  // namespace lisse::subdiv

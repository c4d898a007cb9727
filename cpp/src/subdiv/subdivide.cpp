// subdivide(): refine level by level, each level's topology, sharpness and points made once and
// the parent freed; the last level builds only what the output Mesh holds.
#include "lisse/subdiv/subdivide.hpp"

#include <tbb/parallel_for.h>

#include <stdexcept>
#include <string>

#include "lisse/core/interrupt.hpp"
#include "lisse/core/memory.hpp"
#include "lisse/core/progress.hpp"
#include "subdiv/interpolate.hpp"
#include "lisse/subdiv/plan.hpp"
#include "subdiv/refine.hpp"

namespace lisse::subdiv {

int64_t estimateBytes(const Mesh& cage, const Options& options, int levels) {
  if (levels < 0) throw std::invalid_argument("levels must be >= 0, got " + std::to_string(levels));
  LevelCounts c{cage.numVertices(), cage.numEdges(), cage.numFaces(), cage.numCorners()};
  if (levels == 0) return 24 * c.vertices + 16 * c.corners + 16 * c.edges + 9 * c.faces;
  LevelCounts parent = c;
  for (int l = 0; l < levels; ++l) {
    parent = c;
    c = childCounts(c, options.scheme);
    if (c.corners > (int64_t(1) << 40)) break;  // absurd already; avoid overflow
  }
  // Output mesh: points, face sizes/offsets/vertices/edges, edge vertices, sharpness (double,
  // with the float working copy), holes.
  const int64_t out = 24 * c.vertices + 8 * c.faces + 8 * c.corners + 8 * c.edges +
                      12 * c.edges + 12 * c.vertices + c.faces;
  // Last parent level: corner arrays, edge and vertex arrays, points.
  const int64_t par = 12 * parent.corners + 16 * parent.edges + 8 * parent.vertices +
                      24 * parent.vertices + 4 * parent.corners;
  return out + par;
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

void checkRequest(const Mesh& cage, const Options& options, int levels, int64_t maxBytes) {
  if (levels < 0) throw std::invalid_argument("levels must be >= 0, got " + std::to_string(levels));
  if (levels > kMaxRefineLevels)
    throw std::invalid_argument("levels: " + std::to_string(levels) + " is more than " +
                                std::to_string(kMaxRefineLevels) + " (no mesh can be refined that far)");
  core::checkMemory(estimateBytes(cage, options, levels),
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
  checkRequest(cage, options, levels, maxBytes);
  Level base = buildBaseLevel(cage, options);
  if (levels == 0) return cage;
  Refined r = refineLevels(std::move(base), cage.points(), options, levels);
  Mesh out = toMesh(std::move(r.last), std::move(r.points));
  out.tags() = cage.tags();  // the file's option tags travel with the mesh, as in the backend
  return out;
}

Mesh subdivide(const Mesh& cage, const Options& options, int levels) {
  return subdivide(cage, options, levels, 0);
}

}  // namespace lisse::subdiv

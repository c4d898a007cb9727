#pragma once
// What the OpenSubdiv references share (the subdivision backend and the limit references): a
// Far refiner of a lisse::Mesh with its creases, corners, holes and options, OpenSubdiv's
// messages turned into exceptions, and rows of a flat buffer as primvars. Internal: it exposes
// OpenSubdiv's types, so it stays out of the public headers.
#include <opensubdiv/far/topologyRefiner.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "lisse/mesh/mesh.hpp"
#include "lisse/subdiv/options.hpp"

namespace lisse::subdiv::osd {

namespace Far = OpenSubdiv::Far;

/// The base (unrefined) refiner of the cage: its faces, the creases and corners with sharpness
/// > 0 (OpenSubdiv's floats; >= 10 is infinitely sharp there), holes, and one face-varying
/// channel when fvarIndices is given (one per corner, numFVarValues values). Throws
/// TopologyError for a non-triangle under Loop (naming the face) or what OpenSubdiv rejects
/// (with its message).
std::unique_ptr<Far::TopologyRefiner> baseRefiner(const Mesh& cage, const Options& options,
                                                  int numFVarValues = 0,
                                                  const int32_t* fvarIndices = nullptr);

/// Loop accepts triangles only: TopologyError naming the first other face.
void requireTriangles(const Mesh& cage, const Options& options);

/// Uniform refinement to `levels` (0..15) with full topology in the last level (needed for its
/// edges and by PrimvarRefiner::Limit).
void refineUniform(Far::TopologyRefiner& refiner, int levels);

/// OpenSubdiv reports through global callbacks; these keep this thread's messages since the
/// last startMessages() (baseRefiner starts them).
void startMessages();
const std::string& messages();

/// Rows of a flat #N by width buffer as PrimvarRefinerReal's element type: it only calls
/// Clear() and AddWithWeight() on dst[i].
struct Row {
  double* p;
  int width;
  void Clear() const {
    for (int k = 0; k < width; ++k) p[k] = 0;
  }
  void AddWithWeight(const Row& src, double w) const {
    for (int k = 0; k < width; ++k) p[k] += w * src.p[k];
  }
};
struct Rows {
  double* data;
  int width;
  Row operator[](int i) const { return Row{data + static_cast<size_t>(i) * width, width}; }
};

}  // namespace lisse::subdiv::osd

#pragma once
/// A subdivision Plan: the topology refined once (every level kept, with its sharpness and
/// rules), then any vertex data refined level by level with the same kernels as subdivide().
/// The per-level topology is the factorised stencil: applying it costs one gather per mask
/// weight, and it is far smaller than an explicit stencil table.
#include <cstdint>
#include <memory>
#include <vector>

#include "lisse/mesh/mesh.hpp"
#include "lisse/subdiv/options.hpp"
#include "lisse/subdiv/subdivide.hpp"

namespace lisse::subdiv {

class Plan {
 public:
  /// Refines the cage's topology `levels` times (levels >= 0) and its points once.
  /// Throws like subdivide() (including the memory estimate check against maxBytes; 0 means
  /// lisse::core::memoryLimit()).
  Plan(const Mesh& cage, const Options& options, int levels, int64_t maxBytes = 0);
  ~Plan();
  Plan(Plan&&) noexcept;
  Plan& operator=(Plan&&) noexcept;

  /// The refined mesh (points = the refined cage points, child sharpness, holes).
  const Mesh& mesh() const { return mesh_; }
  int levels() const;
  int64_t numBaseVertices() const { return numBase_; }
  int64_t numVertices() const { return mesh_.numVertices(); }

  /// in: numBaseVertices() by width (row-major), out: numVertices() by width.
  void refine(const double* in, int64_t width, double* out) const;
  std::vector<double> refine(const std::vector<double>& in, int64_t width) const;

  /// numVertices() by numBaseVertices(): the matrix whose product with base data equals refine().
  SparseMatrix matrix() const;
  /// One level's matrix: vertices of level l+1 by vertices of level l (0 <= l < levels()).
  SparseMatrix levelMatrix(int level) const;

 private:
  struct Kernel;  // the kept levels (the kernel's internal topology) and scratch buffers
  Options options_;
  int64_t numBase_ = 0;
  std::unique_ptr<Kernel> kernel_;
  Mesh mesh_;
};

/// What a refinement holds at its peak.
enum class Footprint {
  Output,           ///< subdivide(): the output mesh (each parent released as its child is made)
  OutputAndParent,  ///< the last parent level beside the output (refineLevel's callers)
  AllLevels,        ///< Plan: every parent level kept beside the output
  OpenSubdiv,       ///< subdivideOpenSubdiv(): Far's every level beside the output
};
/// Bytes a refinement of `levels` levels holds at its peak, computed from element counts before
/// anything is allocated (measured peaks are within a few percent above it, the rest being
/// the allocator's and threads' own).
int64_t estimateBytes(const Mesh& cage, const Options& options, int levels,
                      Footprint footprint = Footprint::OutputAndParent);

}  // namespace lisse::subdiv

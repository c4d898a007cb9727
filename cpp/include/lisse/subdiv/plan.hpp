#pragma once
/// A subdivision Plan: the topology refined once (every level kept, with its sharpness and
/// rules), then any vertex data refined level by level with the same kernels as subdivide().
/// The per-level topology is the factorised stencil: applying it costs one gather per mask
/// weight, and it is far smaller than an explicit stencil table.
#include <cstdint>
#include <mutex>
#include <vector>

#include "lisse/mesh/mesh.hpp"
#include "lisse/subdiv/options.hpp"
#include "lisse/subdiv/subdivide.hpp"
#include "lisse/subdiv/topology.hpp"

namespace lisse::subdiv {

class Plan {
 public:
  /// Refines the cage's topology `levels` times (levels >= 0) and its points once.
  /// Throws like subdivide() (including the memory estimate check against maxBytes; 0 means
  /// lisse::core::memoryLimit()).
  Plan(const Mesh& cage, const Options& options, int levels, int64_t maxBytes = 0);

  /// The refined mesh (points = the refined cage points, child sharpness, holes).
  const Mesh& mesh() const { return mesh_; }
  int levels() const { return static_cast<int>(levels_.size()); }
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
  Options options_;
  int64_t numBase_ = 0;
  std::vector<Level> levels_;      // parents: levels 0 .. L-1
  Level last_;  // the last level, reduced to what interpolate() reads: its parentCrease flags
  Mesh mesh_;
  // Intermediate levels' values, kept between refine() calls: fresh pages for them cost as much
  // as the interpolation (the kernel zero-fills them). A concurrent caller that finds them in
  // use allocates its own.
  mutable std::mutex scratchMutex_;
  mutable std::vector<double> scratchA_, scratchB_;
};

/// Bytes that subdivide(cage, options, levels) needs at its peak (the output mesh plus the last
/// parent level), computed from element counts before anything is allocated.
int64_t estimateBytes(const Mesh& cage, const Options& options, int levels);

}  // namespace lisse::subdiv

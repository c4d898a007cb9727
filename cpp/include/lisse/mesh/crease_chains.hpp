#pragma once
/// The mesh's sharp edges as crease chains, the form USD's UsdGeomMesh stores (creaseIndices,
/// creaseLengths, creaseSharpnesses): fewer, longer creases than one per edge.
#include <cstdint>
#include <vector>

#include "lisse/mesh/mesh.hpp"

namespace lisse {

struct CreaseChains {
  std::vector<int32_t> indices;  ///< the chains' vertices, chain after chain
  std::vector<int32_t> lengths;  ///< vertices per chain (>= 2): chain i has lengths[i] - 1 edges
  std::vector<double> sharpness;  ///< one per chain: every edge of a chain has this sharpness
};

/// Every edge with sharpness > 0 exactly once, grouped into maximal paths of equal sharpness:
/// a chain passes through a vertex only when exactly two sharp edges meet there and their
/// sharpness is equal; a closed loop repeats its first vertex at the end. So one sharpness per
/// chain is exact. Deterministic: chains start at the lowest-numbered open end, then loops in
/// edge order. O(V + E).
CreaseChains creaseChains(const Mesh& mesh);

}  // namespace lisse

#pragma once
/// Polygon soup (every face lists its own corner positions, as in STL) -> indexed mesh, by
/// merging corners closer than a tolerance.
#include <cstdint>
#include <vector>

namespace lisse {

struct WeldResult {
  std::vector<double> points;         ///< #V by 3: the first corner of each cluster
  std::vector<int32_t> faceVertices;  ///< one per input corner
};

/// cornerPoints: #C by 3. Each corner within `tolerance` (Euclidean: dx^2 + dy^2 + dz^2 <=
/// tolerance^2 in doubles; for a tolerance outside [1e-150, 1e150], whose square under- or
/// overflows, the same in units of the tolerance) of an already kept point is merged into the
/// lowest-numbered such point, else kept (tolerance 0 merges exact duplicates only).
/// Deterministic, O(C) expected through a flat hash grid of cells 2 * tolerance wide (mostly 8
/// cells looked up per corner), at any scale of coordinates and tolerance.
WeldResult weldCorners(const std::vector<double>& cornerPoints, double tolerance);

}  // namespace lisse

#pragma once
// What the tessellators share: a cache of evaluated lattice points (each evaluated once, in
// batches) and the assembly of faces given by lattice corners into a Mesh (seams welded, poles
// collapsed, faces cleaned). Private to src/surfaces.
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "lisse/surfaces/surface.hpp"
#include "lisse/surfaces/tessellate.hpp"

namespace lisse::surfaces::detail {

/// int64 keys (>= -16) -> int32 values; open addressing with linear probing (the tessellators'
/// maps hold up to a few million lattice points and are hit several times per point).
class KeyIndex {
 public:
  explicit KeyIndex(size_t expected = 1024);
  /// The value stored for key, or -1.
  int32_t find(int64_t key) const;
  /// Stores value for key unless the key is present; returns the value stored for key.
  int32_t insert(int64_t key, int32_t value);
  size_t size() const { return size_; }

 private:
  void grow();
  size_t slot(uint64_t k) const { return static_cast<size_t>((k * 0x9E3779B97F4A7C15ull) >> shift_); }
  std::vector<uint64_t> keys_;
  std::vector<int32_t> values_;
  int shift_ = 64;
  size_t size_ = 0;
};

/// Surface points on one lattice Ru x Rv, evaluated on demand in batches.
class LatticePoints {
 public:
  LatticePoints(const Surface& s, int64_t Ru, int64_t Rv);
  const Surface& surface() const { return surface_; }
  int64_t Ru() const { return Ru_; }
  int64_t Rv() const { return Rv_; }
  int64_t key(int64_t i, int64_t j) const { return i * (Rv_ + 1) + j; }
  /// ij: n by 2 lattice points; rows: n row indices of their evaluated points. The points not
  /// yet known are evaluated in one batch.
  void ensure(const int64_t* ij, size_t n, int32_t* rows);
  const glm::dvec3& point(int32_t row) const { return points_[static_cast<size_t>(row)]; }
  size_t evaluations() const { return points_.size(); }

 private:
  const Surface& surface_;
  std::unique_ptr<LatticeEvaluator> eval_;
  int64_t Ru_, Rv_;
  KeyIndex index_;
  std::vector<glm::dvec3> points_;
  std::vector<int64_t> pending_;
  std::vector<double> scratch_;
};

/// Faces by lattice corners (ij: 2 per corner, faceSizes per face) -> Tessellation. Corners on a
/// closed direction's far side are the near side's; corners on a pole side are one vertex per
/// pole (adjacent poles are one vertex). Per face, repeated consecutive vertices are merged; a
/// face left with fewer than 3 or with repeated vertices is dropped. Vertices are numbered in
/// order of first appearance; a pole vertex takes the parameters of its first corner.
Tessellation assemble(LatticePoints& points, const std::vector<bool>& poles,
                      const std::vector<int32_t>& faceSizes, const std::vector<int64_t>& ij);

/// Throws std::invalid_argument unless the surface has 2 or 3 coordinates.
void requirePlanarOrSpatial(const Surface& s, const char* what);

}  // namespace lisse::surfaces::detail

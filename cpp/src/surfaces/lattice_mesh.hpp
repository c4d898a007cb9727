#pragma once
// What the tessellators share: a cache of evaluated lattice points (each evaluated once, in
// batches) and the assembly of faces given by lattice corners into a Mesh (seams welded, poles
// collapsed, faces cleaned). Private to src/surfaces.
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/vec3.hpp>

#include "core/huge_pages.hpp"
#include "lisse/surfaces/surface.hpp"
#include "lisse/surfaces/tessellate.hpp"

namespace lisse::surfaces::detail {

/// A hint to load the cache line at p ahead of a read (the tessellators' passes read their
/// stores at random, and wait on memory more than they compute). No effect on any value.
inline void prefetch(const void* p) {
#if defined(__GNUC__) || defined(__clang__)
  __builtin_prefetch(p);
#else
  (void)p;
#endif
}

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
  struct Slot {
    uint64_t key;
    int32_t value;
  };
  std::vector<Slot> slots_;  // key and value side by side: one cache line per probe
  int shift_ = 64;
  size_t size_ = 0;
};

/// One int32 per point of the lattice [0, Ru] x [0, Rv] (-1 when unset): a dense array when the
/// lattice has at most 2^26 points (zero pages from calloc, so only the parts touched take
/// memory), else a hash of the points used. Not thread-safe.
class LatticeMap {
 public:
  LatticeMap(int64_t Ru, int64_t Rv);
  int32_t get(int64_t i, int64_t j) const {
    return dense_ ? dense_.get()[i * (Rv_ + 1) + j] - 1 : sparse_.find(i * (Rv_ + 1) + j);
  }
  /// Stores value (>= 0) at (i, j) unless one is stored; returns the value stored there.
  int32_t insert(int64_t i, int64_t j, int32_t value) {
    if (dense_) {
      int32_t& v = dense_.get()[i * (Rv_ + 1) + j];  // value + 1; 0 = unset
      if (v == 0) v = value + 1;
      return v - 1;
    }
    return sparse_.insert(i * (Rv_ + 1) + j, value);
  }

 private:
  struct Free {
    void operator()(int32_t* p) const;
  };
  int64_t Rv_;
  std::unique_ptr<int32_t, Free> dense_;
  KeyIndex sparse_;
};

/// Surface points on one lattice Ru x Rv, evaluated on demand in batches. Rows are numbered in
/// order of evaluation; each row remembers its lattice point.
class LatticePoints {
 public:
  LatticePoints(const Surface& s, int64_t Ru, int64_t Rv);
  const Surface& surface() const { return surface_; }
  int64_t Ru() const { return Ru_; }
  int64_t Rv() const { return Rv_; }
  /// Room for this many points (address space only until they are evaluated): saves the copies
  /// of a growing store.
  void reserve(size_t n);
  /// ij: n by 2 lattice points; rows: n row indices of their evaluated points. The points not
  /// yet known are evaluated in one batch.
  void ensure(const int64_t* ij, size_t n, int32_t* rows);
  /// Evaluates n lattice points (ij: n by 2) the caller knows to be new, in one batch, without
  /// indexing them (find() does not see them; a tessellator that shares rows through its own
  /// structure needs no index). Their rows are evaluations() before the call, onward.
  void evaluateNew(const int64_t* ij, size_t n);
  /// The row of lattice point (i, j), -1 when it is not evaluated.
  int32_t find(int64_t i, int64_t j) const { return index_ ? index_->get(i, j) : -1; }
  const glm::dvec3& point(int32_t row) const { return points_[static_cast<size_t>(row)]; }
  /// prefetch() of row's point (row may be any value: only an evaluated row's is fetched).
  void prefetchPoint(int32_t row) const {
    if (row >= 0 && static_cast<size_t>(row) < points_.size()) prefetch(&points_[static_cast<size_t>(row)]);
  }
  /// prefetch() of row's lattice point, likewise.
  void prefetchLattice(int32_t row) const {
    if (row >= 0 && static_cast<size_t>(row) < points_.size()) prefetch(&ij_[2 * static_cast<size_t>(row)]);
  }
  int64_t i(int32_t row) const { return ij_[2 * static_cast<size_t>(row)]; }
  int64_t j(int32_t row) const { return ij_[2 * static_cast<size_t>(row) + 1]; }
  size_t evaluations() const { return points_.size(); }

 private:
  const Surface& surface_;
  std::unique_ptr<LatticeEvaluator> eval_;
  int64_t Ru_, Rv_;
  std::unique_ptr<LatticeMap> index_;  // made by the first ensure(): evaluateNew needs none
  std::vector<glm::dvec3> points_;
  std::vector<int32_t> ij_;  // 2 per row (lattice sizes are at most 2^26 per side)
  std::vector<int64_t> pending_;
  std::vector<double> scratch_;
  void append(const int64_t* ij, size_t m);
};

/// The rows of a tessellation's corners when a tessellator knows them for its own lattice
/// points: a closed direction's far side (u = u1, v = v1) is the near side's point, found among
/// the points evaluated on the near side (an index of the seams' points only, built when made)
/// or, when none was, evaluated with the other missing ones in one batch by resolve().
class SeamRows {
 public:
  SeamRows(LatticePoints& points, const Domain& d);
  /// The row of the canonical point of `row`'s lattice point; a marker (<= -2) for resolve()
  /// when that point is not evaluated yet.
  int32_t canonical(int32_t row);
  /// canonical(row) when that needs no evaluation, else ~row (< 0). Reads only: callable from
  /// several threads at once (while canonical() is not).
  int32_t known(int32_t row) const;
  /// prefetch() of what known(row) reads (nothing when no direction is closed).
  void prefetch(int32_t row) const {
    if (d_.closedU || d_.closedV) points_.prefetchLattice(row);
  }
  /// Evaluates the points canonical() asked for and not known; replaces their markers in rows.
  void resolve(std::vector<int32_t>& rows);

 private:
  // Whether row's lattice point is on a closed direction's far seam; (i, j): its canonical
  // lattice point there.
  bool onFarSeam(int32_t row, int64_t& i, int64_t& j) const;

  LatticePoints& points_;
  Domain d_;
  int64_t R_;
  KeyIndex index_;
  std::vector<int64_t> pending_;
};

/// The face corners handed to assemble, one row of `points` each: a corner's point is its
/// canonical lattice point (a closed direction's far side is the near side). A caller gives the
/// row when it knows it for the canonical point, else the corner's lattice point, which
/// resolve() canonicalises and looks up (evaluating the ones not known in one batch, in corner
/// order).
class CornerRows {
 public:
  void reserve(size_t n) { rows_.reserve(n); }
  void known(int32_t row) { rows_.push_back(row); }
  void lookUp(int64_t i, int64_t j) {
    at_.push_back(rows_.size());
    ij_.push_back(i), ij_.push_back(j);
    rows_.push_back(-1);
  }
  size_t size() const { return rows_.size(); }
  std::vector<int32_t> resolve(LatticePoints& points) &&;

 private:
  std::vector<int32_t> rows_;
  std::vector<size_t> at_;
  std::vector<int64_t> ij_;
};

/// Faces by corner rows (faceSizes per face, cornerRows from CornerRows::resolve) ->
/// Tessellation. Corners on a pole side are one vertex per pole (adjacent poles are one
/// vertex). Per face, repeated consecutive vertices are merged; a face left with fewer than 3 or
/// with repeated vertices is dropped. Vertices are numbered in order of first appearance; a pole
/// vertex takes the parameters of its first corner.
/// The faces must form a mesh whose edges each lie in at most two faces, consistently oriented
/// (all the tessellators' outputs are, by construction): edges are numbered here in order of
/// first appearance in the corners (smaller vertex first) and the Mesh is not re-validated.
/// With 2^16 corners or more and more than one TBB thread, the edges are numbered on a second
/// thread behind the face cleaning (same numbers as one thread).
Tessellation assemble(const LatticePoints& points, const std::vector<bool>& poles,
                      const std::vector<int32_t>& faceSizes, std::vector<int32_t> cornerRows);

using core::assignLarge;  // (core/huge_pages.hpp: large stores offered huge pages)
using core::preferHugePages;

/// Throws std::invalid_argument unless the surface has 2 or 3 coordinates.
void requirePlanarOrSpatial(const Surface& s, const char* what);

}  // namespace lisse::surfaces::detail

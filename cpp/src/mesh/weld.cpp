// Soup welding: each corner joins the first kept point within the tolerance, else is kept.
#include "lisse/core/interrupt.hpp"
#include "lisse/mesh/weld.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace lisse {
namespace {

/// Per axis a cell index, or (bit a of `exact` set) the coordinate's own bits.
struct Key {
  uint64_t k[3];
  uint64_t exact = 0;
  bool operator==(const Key& o) const {
    return k[0] == o.k[0] && k[1] == o.k[1] && k[2] == o.k[2] && exact == o.exact;
  }
};

uint64_t hashOf(const Key& key) {
  uint64_t h = key.k[0] * 0x9E3779B97F4A7C15ull;
  h ^= (key.k[1] + 0x632BE59BD9B4E019ull + (h << 6) + (h >> 2)) * 0xBF58476D1CE4E5B9ull;
  h ^= (key.k[2] + 0x94D049BB133111EBull + (h << 6) + (h >> 2)) * 0x94D049BB133111EBull;
  h ^= key.exact * 0xD6E8FEB86659FD93ull;
  return h ^ (h >> 31);
}

/// Key -> the newest kept point under that key, open addressing with linear probing in one
/// flat array (a std::unordered_map's node per cell, chased on each of the lookups of every
/// corner, was most of the time). Slots hold the key's hash only: a match is confirmed by
/// `keyOf(head)` (the key recomputed from the kept point, which the caller reads anyway). A bit
/// per slot, set where some key's probe starts, answers most lookups of absent cells from a
/// bitmap 1/128 of the table's size (in cache) instead of a table slot (in memory).
class HeadTable {
 public:
  HeadTable() : slots_(1024, {0, -1}), starts_(1024 / 64, 0) {}
  void prefetch(uint64_t h) const {
    if (starts(h)) __builtin_prefetch(&slots_[h & (slots_.size() - 1)]);
  }
  /// The head under key (hash h), or -1.
  template <class KeyOf>
  int32_t find(const Key& key, uint64_t h, KeyOf keyOf) const {
    if (!starts(h)) return -1;
    for (size_t s = h & (slots_.size() - 1);; s = (s + 1) & (slots_.size() - 1)) {
      const Slot& x = slots_[s];
      if (x.head < 0) return -1;
      if (x.hash == h && keyOf(x.head) == key) return x.head;
    }
  }
  /// Makes head the newest under key; returns the previous one, or -1 for a new key.
  template <class KeyOf>
  int32_t push(const Key& key, uint64_t h, KeyOf keyOf, int32_t head) {
    if (2 * (used_ + 1) > slots_.size()) grow();
    for (size_t s = h & (slots_.size() - 1);; s = (s + 1) & (slots_.size() - 1)) {
      Slot& x = slots_[s];
      if (x.head < 0) {
        x = {h, head};
        mark(h);
        ++used_;
        return -1;
      }
      if (x.hash == h && keyOf(x.head) == key) return std::exchange(x.head, head);
    }
  }

 private:
  struct Slot {
    uint64_t hash;
    int32_t head;  // -1: empty
  };
  bool starts(uint64_t h) const {
    const size_t s = h & (slots_.size() - 1);
    return starts_[s >> 6] >> (s & 63) & 1;
  }
  void mark(uint64_t h) {
    const size_t s = h & (slots_.size() - 1);
    starts_[s >> 6] |= uint64_t(1) << (s & 63);
  }
  void grow() {
    std::vector<Slot> old(2 * slots_.size(), {0, -1});
    old.swap(slots_);
    starts_.assign(slots_.size() / 64, 0);
    for (const Slot& x : old)
      if (x.head >= 0) {
        size_t s = x.hash & (slots_.size() - 1);
        while (slots_[s].head >= 0) s = (s + 1) & (slots_.size() - 1);
        slots_[s] = x;
        mark(x.hash);
      }
  }
  std::vector<Slot> slots_;      // a power of two, at most half full
  std::vector<uint64_t> starts_;  // bit s: some key's home slot is s
  size_t used_ = 0;
};

uint64_t bits(double x) {
  x += 0.0;  // -0.0 -> +0.0, so the two zeros weld
  uint64_t b;
  std::memcpy(&b, &x, 8);
  return b;
}

/// Beyond 2^54 cells from the origin neighbouring doubles are more than 4 tolerances apart, so
/// points within the tolerance have that coordinate equal: the coordinate itself is the key.
/// (A cell index clamped to +-4e18 put all such points into one crowded cell: hours for a soup
/// at 1e20 with a tolerance of 1e-3, or at 1 with 1e-200.)
constexpr double kExactBeyond = 0x1p54;

/// The keys along one axis that can hold a point within the tolerance of x: cells first and
/// the next count - 1, or x's own value (exact). A point passing the distance test lies within
/// T = tol (1 + 4u) of x on each axis (u = 2^-53: the squares and the subtraction each round by
/// u), i.e. half a cell and a hair, so of the three cells around x's only the two on the side
/// of x's half are reachable: x / cell and the neighbour's round by less than eps of a cell
/// (2u (1 + 2 |x / cell|) and then some). Within eps of the middle, all three. `own`: x's key.
struct AxisCells {
  uint64_t first, own;
  int count;
  bool exact;
};
AxisCells axisCells(double x, double cell) {
  const double f = x / cell;
  if (!(std::abs(f) <= kExactBeyond)) return {bits(x), bits(x), 1, true};
  const double c = std::floor(f);
  const uint64_t ci = static_cast<uint64_t>(static_cast<int64_t>(c));
  const double frac = f - c, eps = 1e-3 + 0x1p-50 * std::abs(f);
  if (frac < 0.5 - eps) return {ci - 1, ci, 2, false};
  if (frac >= 0.5 + eps) return {ci, ci, 2, false};
  return {ci - 1, ci, 3, false};
}

}  // namespace

WeldResult weldCorners(const std::vector<double>& corners, double tolerance) {
  if (corners.size() % 3)
    throw std::invalid_argument("weldCorners: cornerPoints size " +
                                std::to_string(corners.size()) + " is not a multiple of 3");
  if (!(tolerance >= 0) || !std::isfinite(tolerance))
    throw std::invalid_argument("weldCorners: tolerance must be finite and >= 0");
  for (double x : corners)
    if (!std::isfinite(x)) throw std::invalid_argument("weldCorners: non-finite coordinate");
  if (corners.size() / 3 > static_cast<size_t>(std::numeric_limits<int32_t>::max()))
    throw std::invalid_argument("weldCorners: too many corners");

  const size_t n = corners.size() / 3;
  WeldResult out;
  out.faceVertices.resize(n);
  auto keep = [&](size_t i) {
    out.points.insert(out.points.end(), corners.begin() + 3 * i, corners.begin() + 3 * i + 3);
    return static_cast<int32_t>(out.points.size() / 3 - 1);
  };

  // Slots fetched this many corners ahead: the lookups of one corner wait on memory, those of
  // the next ones can already be on their way.
  constexpr size_t kAhead = 8;
  auto point = [&](int32_t q) { return &out.points[3 * static_cast<size_t>(q)]; };

  if (tolerance == 0) {
    auto keyAt = [](const double* p) { return Key{{bits(p[0]), bits(p[1]), bits(p[2])}}; };
    auto keyOf = [&](int32_t q) { return keyAt(point(q)); };
    HeadTable seen;  // (a point's cell is itself)
    for (size_t i = 0; i < n; ++i) {
      if ((i & 0xffff) == 0) core::pollInterrupt();  // Ctrl-C on a soup of millions of corners
      if (i + kAhead < n) seen.prefetch(hashOf(keyAt(&corners[3 * (i + kAhead)])));
      const Key key = keyAt(&corners[3 * i]);
      const uint64_t h = hashOf(key);
      int32_t q = seen.find(key, h, keyOf);
      if (q < 0) seen.push(key, h, keyOf, q = keep(i));
      out.faceVertices[i] = q;
    }
    return out;
  }

  // Cells twice the tolerance: two points within the tolerance are then at most one cell apart
  // even after rounding in x / cell, and on each axis mostly on one known side (axisCells).
  const double cell = 2 * tolerance;
  // The distance test as it always was, except where the tolerance's square under- or
  // overflows (it then merged points 1e-162 apart at a tolerance of 1e-200, or 3 tolerances
  // apart at 1e155): there in units of the tolerance.
  const bool plain = tolerance >= 1e-150 && tolerance <= 1e150;
  const double tol2 = tolerance * tolerance;
  auto within = [&](const double* p, const double* r) {
    const double ex = p[0] - r[0], ey = p[1] - r[1], ez = p[2] - r[2];
    if (plain) return ex * ex + ey * ey + ez * ez <= tol2;
    const double sx = ex / tolerance, sy = ey / tolerance, sz = ez / tolerance;
    return sx * sx + sy * sy + sz * sz <= 1.0;
  };
  auto cellKey = [&](const double* p) {
    Key key;
    for (int a = 0; a < 3; ++a) {
      const AxisCells c = axisCells(p[a], cell);
      key.k[a] = c.own;
      key.exact |= uint64_t(c.exact) << a;
    }
    return key;
  };
  auto keyOf = [&](int32_t q) { return cellKey(point(q)); };
  auto around = [&](const double* p, auto visit) {
    const AxisCells x = axisCells(p[0], cell), y = axisCells(p[1], cell), z = axisCells(p[2], cell);
    const uint64_t exact = uint64_t(x.exact) | uint64_t(y.exact) << 1 | uint64_t(z.exact) << 2;
    for (int dx = 0; dx < x.count; ++dx)
      for (int dy = 0; dy < y.count; ++dy)
        for (int dz = 0; dz < z.count; ++dz)
          visit(Key{{x.first + dx, y.first + dy, z.first + dz}, exact});
  };
  HeadTable head;                   // cell -> newest kept point in it
  std::vector<int32_t> nextInCell;  // per kept point, the one kept before it in its cell; -1 ends
  for (size_t i = 0; i < n; ++i) {
    if ((i & 0xffff) == 0) core::pollInterrupt();
    if (i + kAhead < n) around(&corners[3 * (i + kAhead)], [&](const Key& k) { head.prefetch(hashOf(k)); });
    const double* p = &corners[3 * i];
    int32_t best = -1;  // the lowest-numbered kept point in range: independent of visit order
    around(p, [&](const Key& k) {
      for (int32_t q = head.find(k, hashOf(k), keyOf); q >= 0; q = nextInCell[q])
        if (within(p, point(q)) && (best < 0 || q < best)) best = q;
    });
    if (best < 0) {
      best = keep(i);
      const Key k = cellKey(p);
      nextInCell.push_back(head.push(k, hashOf(k), keyOf, best));
    }
    out.faceVertices[i] = best;
  }
  return out;
}

}  // namespace lisse

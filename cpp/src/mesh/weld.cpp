// Soup welding: each corner joins the first kept point within the tolerance, else is kept.
#include "lisse/core/interrupt.hpp"
#include "lisse/mesh/weld.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace lisse {
namespace {

struct Key {
  uint64_t k[3];
  bool operator==(const Key& o) const { return k[0] == o.k[0] && k[1] == o.k[1] && k[2] == o.k[2]; }
};
struct KeyHash {
  size_t operator()(const Key& key) const {
    uint64_t h = key.k[0] * 0x9E3779B97F4A7C15ull;
    h ^= (key.k[1] + 0x632BE59BD9B4E019ull + (h << 6) + (h >> 2)) * 0xBF58476D1CE4E5B9ull;
    h ^= (key.k[2] + 0x94D049BB133111EBull + (h << 6) + (h >> 2)) * 0x94D049BB133111EBull;
    return static_cast<size_t>(h ^ (h >> 31));
  }
};

uint64_t bits(double x) {
  x += 0.0;  // -0.0 -> +0.0, so the two zeros weld
  uint64_t b;
  std::memcpy(&b, &x, 8);
  return b;
}

// Cell coordinate, clamped so that huge coordinates / tiny tolerances cannot overflow the
// integer; clamping keeps neighbours within one cell, only making the far cells crowded.
uint64_t cellOf(double x, double cell) {
  double c = std::floor(x / cell);
  constexpr double kLimit = 4.0e18;
  c = std::min(std::max(c, -kLimit), kLimit);
  return static_cast<uint64_t>(static_cast<int64_t>(c));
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

  if (tolerance == 0) {
    std::unordered_map<Key, int32_t, KeyHash> seen;
    seen.reserve(n);
    for (size_t i = 0; i < n; ++i) {
      if ((i & 0xffff) == 0) core::pollInterrupt();  // Ctrl-C on a soup of millions of corners
      const double* p = &corners[3 * i];
      auto [it, fresh] = seen.try_emplace(Key{{bits(p[0]), bits(p[1]), bits(p[2])}}, 0);
      if (fresh) it->second = keep(i);
      out.faceVertices[i] = it->second;
    }
    return out;
  }

  // Cells twice the tolerance: two points within the tolerance are then at most one cell apart
  // even after rounding in x / cell, so the 27 neighbouring cells always hold every candidate.
  const double cell = 2 * tolerance;
  const double tol2 = tolerance * tolerance;
  std::unordered_map<Key, int32_t, KeyHash> head;  // cell -> first kept point in it
  std::vector<int32_t> nextInCell;                 // per kept point, -1 ends the list
  head.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    if ((i & 0xffff) == 0) core::pollInterrupt();
    const double* p = &corners[3 * i];
    uint64_t c[3] = {cellOf(p[0], cell), cellOf(p[1], cell), cellOf(p[2], cell)};
    int32_t best = -1;  // the lowest-numbered kept point in range: independent of visit order
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = head.find(Key{{c[0] + dx, c[1] + dy, c[2] + dz}});
          if (it == head.end()) continue;
          for (int32_t q = it->second; q >= 0; q = nextInCell[q]) {
            const double* r = &out.points[3 * static_cast<size_t>(q)];
            double ex = p[0] - r[0], ey = p[1] - r[1], ez = p[2] - r[2];
            if (ex * ex + ey * ey + ez * ez <= tol2 && (best < 0 || q < best)) best = q;
          }
        }
    if (best < 0) {
      best = keep(i);
      auto [it, fresh] = head.try_emplace(Key{{c[0], c[1], c[2]}}, best);
      nextInCell.push_back(fresh ? -1 : it->second);
      it->second = best;
    }
    out.faceVertices[i] = best;
  }
  return out;
}

}  // namespace lisse

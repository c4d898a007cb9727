#include "lattice_mesh.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace lisse::surfaces::detail {

// ---------------------------------------------------------------------------------- KeyIndex

namespace {
constexpr uint64_t kEmpty = std::numeric_limits<uint64_t>::max();
constexpr int64_t kKeyOffset = 16;  // keys >= -16 are stored as key + 16
}  // namespace

KeyIndex::KeyIndex(size_t expected) {
  size_t cap = 16;
  shift_ = 60;
  while (cap < 2 * expected) {
    cap *= 2;
    --shift_;
  }
  keys_.assign(cap, kEmpty);
  values_.assign(cap, -1);
}

int32_t KeyIndex::find(int64_t key) const {
  const uint64_t k = static_cast<uint64_t>(key + kKeyOffset);
  const size_t mask = keys_.size() - 1;
  for (size_t s = slot(k);; s = (s + 1) & mask) {
    if (keys_[s] == k) return values_[s];
    if (keys_[s] == kEmpty) return -1;
  }
}

int32_t KeyIndex::insert(int64_t key, int32_t value) {
  if (2 * (size_ + 1) > keys_.size()) grow();
  const uint64_t k = static_cast<uint64_t>(key + kKeyOffset);
  const size_t mask = keys_.size() - 1;
  for (size_t s = slot(k);; s = (s + 1) & mask) {
    if (keys_[s] == k) return values_[s];
    if (keys_[s] == kEmpty) {
      keys_[s] = k;
      values_[s] = value;
      ++size_;
      return value;
    }
  }
}

void KeyIndex::grow() {
  std::vector<uint64_t> keys(keys_.size() * 2, kEmpty);
  std::vector<int32_t> values(keys.size(), -1);
  keys.swap(keys_);
  values.swap(values_);
  --shift_;
  const size_t mask = keys_.size() - 1;
  for (size_t i = 0; i < keys.size(); ++i) {
    if (keys[i] == kEmpty) continue;
    size_t s = slot(keys[i]);
    while (keys_[s] != kEmpty) s = (s + 1) & mask;
    keys_[s] = keys[i];
    values_[s] = values[i];
  }
}

// ----------------------------------------------------------------------------- LatticePoints

LatticePoints::LatticePoints(const Surface& s, int64_t Ru, int64_t Rv)
    : surface_(s), eval_(s.lattice(Ru, Rv)), Ru_(Ru), Rv_(Rv) {}

void LatticePoints::ensure(const int64_t* ij, size_t n, int32_t* rows) {
  // New points get the next rows; duplicates inside the batch resolve to the first.
  const size_t first = points_.size();
  pending_.clear();
  for (size_t k = 0; k < n; ++k) {
    const int64_t i = ij[2 * k], j = ij[2 * k + 1];
    const size_t next = first + pending_.size() / 2;
    if (next > static_cast<size_t>(std::numeric_limits<int32_t>::max()))
      throw std::length_error("tessellation: more than 2^31 evaluated points");
    const int32_t row = index_.insert(key(i, j), static_cast<int32_t>(next));
    if (static_cast<size_t>(row) == next) {
      pending_.push_back(i);
      pending_.push_back(j);
    }
    rows[k] = row;
  }
  const size_t m = pending_.size() / 2;
  if (m == 0) return;
  const int d = surface_.dimension();
  scratch_.resize(m * d);
  eval_->evaluate(pending_.data(), m, scratch_.data());
  points_.resize(first + m);
  for (size_t k = 0; k < m; ++k) {
    const double* p = &scratch_[k * d];
    points_[first + k] = glm::dvec3(p[0], p[1], d == 3 ? p[2] : 0.0);
  }
}

// ---------------------------------------------------------------------------------- assemble

namespace {

// Union of adjacent pole sides (they share a corner, so they are one point).
std::array<int, 4> poleGroups(const std::vector<bool>& poles, const Domain& d) {
  std::array<int, 4> g{0, 1, 2, 3};
  auto join = [&](int a, int b) {
    if (!poles[a] || !poles[b]) return;
    const int lo = std::min(g[a], g[b]), hi = std::max(g[a], g[b]);
    for (int& x : g)
      if (x == hi) x = lo;
  };
  join(0, 2), join(0, 3), join(1, 2), join(1, 3);
  if (d.closedU) join(0, 1);
  if (d.closedV) join(2, 3);
  return g;
}

}  // namespace

Tessellation assemble(LatticePoints& points, const std::vector<bool>& poles,
                      const std::vector<int32_t>& faceSizes, const std::vector<int64_t>& ij) {
  const Domain& dom = points.surface().domain();
  const int64_t Ru = points.Ru(), Rv = points.Rv();
  const std::array<int, 4> group = poleGroups(poles, dom);
  // The vertex key of a corner: seams first (the far side is the near one), then poles.
  auto canonical = [&](int64_t x, int64_t y) -> int64_t {
    if (dom.closedU && x == Ru) x = 0;
    if (dom.closedV && y == Rv) y = 0;
    if (poles[0] && x == 0) return -1 - group[0];
    if (poles[1] && x == Ru) return -1 - group[1];
    if (poles[2] && y == 0) return -1 - group[2];
    if (poles[3] && y == Rv) return -1 - group[3];
    return points.key(x, y);
  };

  // Faces cleaned: consecutive repeats merged (also around the end), then kept only with >= 3
  // distinct vertices. Vertices numbered by first appearance; each remembers its lattice point.
  KeyIndex vertexOf(ij.size() / 4 + 16);
  std::vector<int64_t> vertexIJ;  // 2 per vertex
  std::vector<int32_t> sizes, corners;
  sizes.reserve(faceSizes.size());
  corners.reserve(ij.size() / 2);
  std::vector<int64_t> keys, raw;
  size_t c = 0;
  for (const int32_t n : faceSizes) {
    keys.clear();
    raw.clear();
    for (int32_t k = 0; k < n; ++k, ++c) {
      const int64_t x = ij[2 * c], y = ij[2 * c + 1];
      const int64_t key = canonical(x, y);
      if (!keys.empty() && keys.back() == key) continue;
      keys.push_back(key);
      // Welded seams keep the near side's parameters; poles keep their first corner's.
      raw.push_back(key >= 0 ? key / (Rv + 1) : x);
      raw.push_back(key >= 0 ? key % (Rv + 1) : y);
    }
    while (keys.size() > 1 && keys.front() == keys.back()) {
      keys.pop_back();
      raw.resize(raw.size() - 2);
    }
    if (keys.size() < 3) continue;
    std::vector<int64_t> sorted(keys);
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) continue;
    for (size_t k = 0; k < keys.size(); ++k) {
      const int32_t next = static_cast<int32_t>(vertexIJ.size() / 2);
      const int32_t v = vertexOf.insert(keys[k], next);
      if (v == next) {
        vertexIJ.push_back(raw[2 * k]);
        vertexIJ.push_back(raw[2 * k + 1]);
      }
      corners.push_back(v);
    }
    sizes.push_back(static_cast<int32_t>(keys.size()));
  }
  if (sizes.empty()) throw std::invalid_argument("tessellation produced no faces");

  const size_t nv = vertexIJ.size() / 2;
  std::vector<int32_t> rows(nv);
  points.ensure(vertexIJ.data(), nv, rows.data());
  std::vector<double> xyz(3 * nv), uv(2 * nv);
  for (size_t v = 0; v < nv; ++v) {
    const glm::dvec3& p = points.point(rows[v]);
    xyz[3 * v] = p.x, xyz[3 * v + 1] = p.y, xyz[3 * v + 2] = p.z;
    uv[2 * v] = Surface::latticeParameter(dom.u0, dom.u1, vertexIJ[2 * v], Ru);
    uv[2 * v + 1] = Surface::latticeParameter(dom.v0, dom.v1, vertexIJ[2 * v + 1], Rv);
  }
  return Tessellation{Mesh(std::move(xyz), std::move(sizes), std::move(corners)), std::move(uv)};
}

void requirePlanarOrSpatial(const Surface& s, const char* what) {
  if (s.dimension() != 2 && s.dimension() != 3)
    throw std::invalid_argument(std::string(what) + ": the surface must have 2 or 3 coordinates, "
                                "got " + std::to_string(s.dimension()));
}

}  // namespace lisse::surfaces::detail

// The adaptive quadtree tessellator (see tessellate.hpp for the contract).
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include <glm/geometric.hpp>

#include "lattice_mesh.hpp"
#include "lisse/surfaces/tessellate.hpp"

namespace lisse::surfaces {
namespace {

struct Cell {
  int64_t x, y, size;  // lower-left corner and side on the lattice
  // Rows of the evaluated points at the corners (lower-left, lower-right, upper-right,
  // upper-left) and at the centre, -1 when not known: a child inherits its corners from its
  // parent's test, so a test looks up only the five points inside (and assemble none of these).
  int32_t row[5] = {-1, -1, -1, -1, -1};
};

void validate(const QuadtreeOptions& o) {
  if (!(o.tolerance > 0) || !std::isfinite(o.tolerance))
    throw std::invalid_argument("tolerance must be > 0, got " + std::to_string(o.tolerance));
  if (o.maxDepth < 0 || o.maxDepth > kQuadtreeMaxDepth)
    throw std::invalid_argument("max_depth: expected 0.." + std::to_string(kQuadtreeMaxDepth) +
                                ", got " + std::to_string(o.maxDepth));
  if (o.minDepth < 0 || o.minDepth > o.maxDepth)
    throw std::invalid_argument("min_depth: expected 0..max_depth = " +
                                std::to_string(o.maxDepth) + ", got " + std::to_string(o.minDepth));
  if (o.maxCells < 1) throw std::invalid_argument("max_cells: expected >= 1");
}

// Largest distance between the surface at a cell's edge midpoints and centre and the cell's flat
// pieces there. p: the 3 x 3 grid of the cell, row-major in y (p[3 j + i] at (x + i h, y + j h)).
double cellError(const glm::dvec3* p[9]) {
  const glm::dvec3 &c00 = *p[0], &c10 = *p[2], &c01 = *p[6], &c11 = *p[8];
  double e = glm::distance(*p[1], 0.5 * (c00 + c10));          // bottom
  e = std::max(e, glm::distance(*p[7], 0.5 * (c01 + c11)));     // top
  e = std::max(e, glm::distance(*p[3], 0.5 * (c00 + c01)));     // left
  e = std::max(e, glm::distance(*p[5], 0.5 * (c10 + c11)));     // right
  e = std::max(e, glm::distance(*p[4], 0.25 * (c00 + c10 + c01 + c11)));  // bilinear centre
  return std::max(e, glm::distance(*p[4], 0.5 * (c00 + c11)));  // the diagonal's midpoint
}

// The leaves, level by level: one batch of evaluations per tested level (per chunk of a large one).
std::vector<Cell> leaves(detail::LatticePoints& points, const QuadtreeOptions& o) {
  std::vector<Cell> out, cells{{0, 0, points.Ru()}}, next;
  std::vector<int64_t> ij;
  std::vector<int32_t> rows, unknown, found;
  constexpr int kGridOfRow[5] = {0, 2, 8, 6, 4};  // Cell::row's points in the 3 x 3 grid
  constexpr size_t kChunk = size_t(1) << 15;         // cells tested per batch of evaluations
  // leaves: a lower bound of the leaves the tree will have by `depth`.
  auto overBudget = [&](int64_t leaves, int depth) {
    if (leaves > o.maxCells)
      throw std::length_error("tessellate_quadtree: more than max_cells = " +
                              std::to_string(o.maxCells) + " leaves needed by depth " +
                              std::to_string(depth) + " (raise tolerance or max_cells)");
  };
  for (int depth = 0; depth <= o.maxDepth && !cells.empty(); ++depth) {
    std::vector<uint8_t> flat(cells.size(), depth == o.maxDepth ? 1 : 0);
    if (depth >= o.minDepth && depth < o.maxDepth) {
      // Tested in chunks, in cell order (the rows handed out are those of one batch): a cell
      // that splits adds 3 leaves at least, so once out + cells + 3 splits exceeds the budget
      // the call must fail, and fails before the rest of the level is evaluated (a hostile
      // tolerance then costs about a quarter of the budget's evaluations, not all of them).
      rows.assign(9 * cells.size(), -1);
      int64_t splits = 0;
      for (size_t k0 = 0; k0 < cells.size(); k0 += kChunk) {
        const size_t k1 = std::min(cells.size(), k0 + kChunk);
        // The grid points without a known row are looked up in grid order (the order in which
        // all nine would be: the same rows are handed out).
        ij.clear();
        unknown.clear();
        for (size_t k = k0; k < k1; ++k) {
          const Cell& c = cells[k];
          for (int r = 0; r < 5; ++r) rows[9 * k + kGridOfRow[r]] = c.row[r];
          const int64_t h = c.size / 2;
          for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i) {
              if (rows[9 * k + 3 * j + i] >= 0) continue;
              unknown.push_back(static_cast<int32_t>(9 * k + 3 * j + i));
              ij.push_back(c.x + i * h), ij.push_back(c.y + j * h);
            }
        }
        found.resize(unknown.size());
        points.ensure(ij.data(), unknown.size(), found.data());
        for (size_t m = 0; m < unknown.size(); ++m) rows[unknown[m]] = found[m];
        for (size_t k = k0; k < k1; ++k)
          for (int r = 0; r < 5; ++r) cells[k].row[r] = rows[9 * k + kGridOfRow[r]];
        const double limit = 0.5 * o.tolerance;
        tbb::parallel_for(tbb::blocked_range<size_t>(k0, k1, 1024),
                          [&](const tbb::blocked_range<size_t>& r) {
                            for (size_t k = r.begin(); k < r.end(); ++k) {
                              const glm::dvec3* p[9];
                              for (int q = 0; q < 9; ++q) p[q] = &points.point(rows[9 * k + q]);
                              flat[k] = cellError(p) <= limit;
                            }
                          });
        for (size_t k = k0; k < k1; ++k) splits += !flat[k];
        overBudget(static_cast<int64_t>(out.size() + cells.size()) + 3 * splits, depth + 1);
      }
    }
    next.clear();
    for (size_t k = 0; k < cells.size(); ++k) {
      const Cell& c = cells[k];
      if (flat[k]) {
        out.push_back(c);
        continue;
      }
      const int64_t h = c.size / 2;
      const bool tested = depth >= o.minDepth;  // then its 3 x 3 grid's rows are this level's
      const int32_t* g = tested ? &rows[9 * k] : nullptr;
      auto child = [&](int64_t x, int64_t y, int i, int j) {  // (i, j): its lower-left in the grid
        Cell n{x, y, h};
        if (tested) {
          n.row[0] = g[3 * j + i], n.row[1] = g[3 * j + i + 1];
          n.row[2] = g[3 * (j + 1) + i + 1], n.row[3] = g[3 * (j + 1) + i];
        }
        next.push_back(n);
      };
      child(c.x, c.y, 0, 0), child(c.x + h, c.y, 1, 0), child(c.x, c.y + h, 0, 1),
          child(c.x + h, c.y + h, 1, 1);
    }
    overBudget(static_cast<int64_t>(out.size() + next.size()), depth + 1);
    cells.swap(next);
  }
  return out;
}

// Which lattice points are leaf corners (a closed direction's far side counted as its near
// side): a flag per evaluated point, and per seam line. Needs the rows of all leaf corners.
class LeafCorners {
 public:
  LeafCorners(const std::vector<Cell>& L, const detail::LatticePoints& points, const Domain& d)
      : points_(points), R_(points.Ru()), d_(d), flag_(points.evaluations(), 0),
        seamU_(d.closedU ? R_ + 1 : 0, 0), seamV_(d.closedV ? R_ + 1 : 0, 0) {
    for (const Cell& c : L) {
      const int64_t x1 = c.x + c.size, y1 = c.y + c.size;
      mark(c.x, c.y, c.row[0]), mark(x1, c.y, c.row[1]), mark(x1, y1, c.row[2]),
          mark(c.x, y1, c.row[3]);
    }
  }
  /// Appends the leaf corners strictly inside the axis-parallel segment a-b, in order from a.
  /// In a quadtree a corner lies inside a leaf's edge only if the edge's midpoint is one (the
  /// cell across was split there), so halving finds them all; depth <= log2 |b - a|.
  void between(int64_t ax, int64_t ay, int64_t bx, int64_t by, std::vector<int64_t>& out) const {
    const int64_t len = std::abs(bx - ax) + std::abs(by - ay);
    if (len < 2) return;
    const int64_t mx = (ax + bx) / 2, my = (ay + by) / 2;
    if (!has(mx, my)) return;
    between(ax, ay, mx, my, out);
    out.push_back(mx), out.push_back(my);
    between(mx, my, bx, by, out);
  }

 private:
  // The seam flag of (x, y) after wrapping, or nullptr when it is not on a seam.
  uint8_t* seam(int64_t x, int64_t y) const {
    if (d_.closedV && y == R_) y = 0;
    if (d_.closedU && (x == 0 || x == R_)) return &seamU_[y];
    if (d_.closedV && y == 0) return &seamV_[x];
    return nullptr;
  }
  void mark(int64_t x, int64_t y, int32_t row) {
    if (uint8_t* f = seam(x, y))
      *f = 1;
    else if (row >= 0)  // always, when every leaf's corners were looked up (see the caller)
      flag_[row] = 1;
  }
  bool has(int64_t x, int64_t y) const {
    if (const uint8_t* f = seam(x, y)) return *f != 0;
    const int32_t row = points_.find(x, y);
    return row >= 0 && flag_[row] != 0;
  }
  const detail::LatticePoints& points_;
  int64_t R_;
  Domain d_;
  std::vector<uint8_t> flag_;
  mutable std::vector<uint8_t> seamU_, seamV_;
};

}  // namespace

Tessellation tessellateQuadtree(const Surface& s, const QuadtreeOptions& o) {
  detail::requirePlanarOrSpatial(s, "tessellate_quadtree");
  validate(o);
  const int64_t R = int64_t(1) << (o.maxDepth + 1);
  detail::LatticePoints points(s, R, R);
  // A tested cell evaluates at most 5 new points: room for them up to the budget (capped).
  points.reserve(static_cast<size_t>(std::min<int64_t>(5 * o.maxCells + 9, int64_t(1) << 23)));
  const std::vector<bool> poles = poleSides(s);
  const std::vector<Cell> L = leaves(points, o);
  std::vector<int32_t> sizes;
  detail::CornerRows rows;
  const Domain& dom = s.domain();
  // A corner's row when the tree knows it for (x, y); a closed direction's far side is another
  // lattice point than the near side that assemble uses, so its row is looked up.
  auto corner = [&](int64_t x, int64_t y, int32_t row) {
    const bool farSide = (dom.closedU && x == R) || (dom.closedV && y == R);
    if (!farSide && row < 0) row = points.find(x, y);
    if (farSide || row < 0)
      rows.lookUp(x, y);
    else
      rows.known(row);
  };
  auto finish = [&] {
    std::vector<int32_t> cornerRows = std::move(rows).resolve(points);
    return detail::assemble(points, poles, sizes, std::move(cornerRows));
  };
  if (!o.conforming) {
    sizes.assign(L.size(), 4);
    rows.reserve(4 * L.size());
    for (const Cell& c : L)
      corner(c.x, c.y, c.row[0]), corner(c.x + c.size, c.y, c.row[1]),
          corner(c.x + c.size, c.y + c.size, c.row[2]), corner(c.x, c.y + c.size, c.row[3]);
    return finish();
  }
  // Every leaf is tested or the child of a tested cell unless no level is tested; then all
  // leaves have the same size and no corner lies inside another leaf's edge.
  std::optional<LeafCorners> leafCorners;
  if (o.minDepth < o.maxDepth) leafCorners.emplace(L, points, s.domain());
  sizes.reserve(2 * L.size() + L.size() / 4);  // two triangles per plain leaf, room for fans
  rows.reserve(3 * sizes.capacity());
  std::vector<int64_t> ring;  // 2 per ring vertex, counter-clockwise from the lower-left corner
  std::vector<int32_t> ringRow;  // per ring vertex: the leaf's row at its corners, else -1
  for (const Cell& c : L) {
    const int64_t x0 = c.x, y0 = c.y, x1 = c.x + c.size, y1 = c.y + c.size;
    ringRow.clear();
    auto side = [&](int64_t ax, int64_t ay, int64_t bx, int64_t by, int32_t rowA) {
      ring.insert(ring.end(), {ax, ay});
      ringRow.push_back(rowA);
      if (leafCorners) leafCorners->between(ax, ay, bx, by, ring);
      ringRow.resize(ring.size() / 2, -1);
    };
    ring.clear();
    side(x0, y0, x1, y0, c.row[0]);
    side(x1, y0, x1, y1, c.row[1]);
    side(x1, y1, x0, y1, c.row[2]);
    side(x0, y1, x0, y0, c.row[3]);
    const size_t n = ring.size() / 2;
    if (n == 4) {
      for (int k : {0, 1, 2, 0, 2, 3}) corner(ring[2 * k], ring[2 * k + 1], ringRow[k]);
      sizes.insert(sizes.end(), {3, 3});
      continue;
    }
    const int64_t cx = c.x + c.size / 2, cy = c.y + c.size / 2;
    for (size_t k = 0; k < n; ++k) {
      const size_t l = (k + 1) % n;
      corner(cx, cy, c.row[4]), corner(ring[2 * k], ring[2 * k + 1], ringRow[k]),
          corner(ring[2 * l], ring[2 * l + 1], ringRow[l]);
      sizes.push_back(3);
    }
  }
  return finish();
}

}  // namespace lisse::surfaces

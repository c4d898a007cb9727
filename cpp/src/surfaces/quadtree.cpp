// The adaptive quadtree tessellator (see tessellate.hpp for the contract).
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include <glm/geometric.hpp>

#include "lattice_mesh.hpp"
#include "lisse/surfaces/tessellate.hpp"

namespace lisse::surfaces {
namespace {

// A cell of one level of the tree. Its 3 x 3 grid of points, row-major in y (grid[3 j + i] at
// (x + i h, y + j h), h half its side): the corners come from its parent's grid (or, for the
// root, are evaluated first), the four edge midpoints and the centre from its test. A midpoint
// is shared with the same-level neighbour across that edge (the one that tests first evaluates
// it), so every lattice point is evaluated once and the tree needs no index of the lattice (a
// closed direction's two sides are different lattice points: each side its own). Rows: -1 not
// known, <= -2 point -2 - r of the batch being gathered.
struct Cell {
  int32_t x, y;
  int32_t grid[9] = {-1, -1, -1, -1, -1, -1, -1, -1, -1};
  // Same-level neighbours left, right, below, above (-1: none at this level, i.e. a coarser
  // leaf or the domain's boundary); bit d of acrossSeam: link d crosses a closed seam.
  int32_t nb[4] = {-1, -1, -1, -1};
  int32_t child = -1;  // its first child in the next level (the four are consecutive), -1: leaf
  uint8_t acrossSeam = 0;
};
enum Side { kLeft = 0, kRight = 1, kBelow = 2, kAbove = 3 };
constexpr int kMidpointOf[4] = {3, 5, 1, 7};  // the grid slot of the midpoint of each side
constexpr int kOpposite[4] = {kRight, kLeft, kAbove, kBelow};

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

// The tree, level by level, breadth first: one batch of evaluations per tested level (per chunk
// of a large one). Every level above maxDepth is tested, the shallow ones too (they split
// anyway; their points are then known for their children).
class Tree {
 public:
  Tree(detail::LatticePoints& points, const QuadtreeOptions& o, const Domain& d)
      : points_(points), o_(o) {
    const int32_t R = static_cast<int32_t>(points.Ru());
    const int64_t corners[8] = {0, 0, R, 0, R, R, 0, R};
    points.evaluateNew(corners, 4);
    Cell root;
    root.x = root.y = 0;
    root.grid[0] = 0, root.grid[2] = 1, root.grid[8] = 2, root.grid[6] = 3;
    if (d.closedU) root.nb[kLeft] = root.nb[kRight] = 0, root.acrossSeam |= 1 << kLeft | 1 << kRight;
    if (d.closedV) root.nb[kBelow] = root.nb[kAbove] = 0, root.acrossSeam |= 1 << kBelow | 1 << kAbove;
    levels.push_back({root});
    build();
  }

  std::vector<std::vector<Cell>> levels;
  int64_t leaves = 0;

 private:
  void overBudget(int64_t count, int depth) const {
    if (count > o_.maxCells)
      throw std::length_error("tessellate_quadtree: more than max_cells = " +
                              std::to_string(o_.maxCells) + " leaves needed by depth " +
                              std::to_string(depth) + " (raise tolerance or max_cells)");
  }

  void build() {
    std::vector<uint8_t> split;
    constexpr size_t kChunk = size_t(1) << 15;  // cells tested per batch of evaluations
    for (int depth = 0;; ++depth) {
      std::vector<Cell>& cells = levels[depth];
      const int32_t h = static_cast<int32_t>(points_.Ru() >> (depth + 1));
      split.assign(cells.size(), 0);
      if (depth < o_.maxDepth) {
        // Tested in chunks, in cell order: a cell that splits adds 3 leaves at least, so once
        // leaves + cells + 3 splits exceeds the budget the call must fail, and fails before
        // the rest of the level is evaluated (a hostile tolerance then costs about a quarter
        // of the budget's evaluations, not all of them).
        int64_t splits = 0;
        for (size_t k0 = 0; k0 < cells.size(); k0 += kChunk) {
          const size_t k1 = std::min(cells.size(), k0 + kChunk);
          gather(cells, k0, k1, h);
          const double limit = 0.5 * o_.tolerance;
          const bool shallow = depth < o_.minDepth;
          tbb::parallel_for(tbb::blocked_range<size_t>(k0, k1, 1024),
                            [&](const tbb::blocked_range<size_t>& r) {
                              for (size_t k = r.begin(); k < r.end(); ++k) {
                                const glm::dvec3* p[9];
                                for (int q = 0; q < 9; ++q) p[q] = &points_.point(cells[k].grid[q]);
                                split[k] = shallow || cellError(p) > limit;
                              }
                            });
          for (size_t k = k0; k < k1; ++k) splits += split[k];
          overBudget(leaves + static_cast<int64_t>(cells.size()) + 3 * splits, depth + 1);
        }
      }
      // The children, four per split cell in cell order, and their same-level neighbours:
      // siblings inside, the children of the parent's neighbour outside (when it split).
      int32_t n = 0;
      for (size_t k = 0; k < cells.size(); ++k)
        if (split[k]) cells[k].child = n, n += 4;
        else ++leaves;
      overBudget(leaves + n, depth + 1);
      if (n == 0) return;
      std::vector<Cell> next;
      detail::assignLarge(next, static_cast<size_t>(n), Cell{});
      const std::vector<Cell>& cur = levels[depth];
      tbb::parallel_for(tbb::blocked_range<size_t>(0, cur.size(), 2048), [&](const tbb::blocked_range<size_t>& range) {
      for (size_t k = range.begin(); k < range.end(); ++k) {
        const Cell& c = cur[k];
        if (c.child < 0) continue;
        // The child of neighbour `side` at position q (0 lower-left, 1 lower-right, 2 upper-left,
        // 3 upper-right), -1 when that neighbour is a leaf or absent.
        auto across = [&](int side, int q) {
          const int32_t m = c.nb[side];
          return m >= 0 && cur[m].child >= 0 ? cur[m].child + q : -1;
        };
        const int32_t b = c.child;
        const int32_t outer[4][4] = {  // per child: left, right, below, above
            {across(kLeft, 1), b + 1, across(kBelow, 2), b + 2},
            {b, across(kRight, 0), across(kBelow, 3), b + 3},
            {across(kLeft, 3), b + 3, b, across(kAbove, 0)},
            {b + 2, across(kRight, 2), b + 1, across(kAbove, 1)}};
        const bool outside[4][4] = {{true, false, true, false},
                                    {false, true, true, false},
                                    {true, false, false, true},
                                    {false, true, false, true}};
        for (int q = 0; q < 4; ++q) {
          Cell& ch = next[static_cast<size_t>(b + q)];
          const int i = q & 1, j = q >> 1;  // its lower-left in the parent's grid
          ch.x = c.x + i * h, ch.y = c.y + j * h;
          ch.grid[0] = c.grid[3 * j + i], ch.grid[2] = c.grid[3 * j + i + 1];
          ch.grid[6] = c.grid[3 * (j + 1) + i], ch.grid[8] = c.grid[3 * (j + 1) + i + 1];
          for (int side = 0; side < 4; ++side) {
            ch.nb[side] = outer[q][side];
            if (outside[q][side] && (c.acrossSeam >> side & 1)) ch.acrossSeam |= uint8_t(1 << side);
          }
        }
      }
      });
      levels.push_back(std::move(next));
    }
  }

  // Whether a cell evaluates the midpoint of `side`: its right and upper ones always, its left
  // and lower ones when no same-level neighbour (this side of a seam) has them. A level is in
  // Morton order (children lower-left, lower-right, upper-left, upper-right of cells in Morton
  // order) and a Morton code grows with x and with y, so the neighbours left and below come
  // first: each midpoint is evaluated once, by the cell that would meet it first.
  static bool owns(const Cell& c, int side) {
    return side == kRight || side == kAbove || c.nb[side] < 0 || (c.acrossSeam >> side & 1);
  }
  // The midpoints and centres of cells [k0, k1): the new ones evaluated in one batch (cell
  // order; per cell its sides left, right, below, above, then its centre), the others taken
  // from the neighbour that evaluated them. Parallel, with the same rows for any thread count.
  void gather(std::vector<Cell>& cells, size_t k0, size_t k1, int32_t h) {
    std::vector<int32_t> offset(k1 - k0 + 1, 0);
    for (size_t k = k0; k < k1; ++k) {
      int32_t n = 1;
      for (int side = 0; side < 4; ++side) n += owns(cells[k], side);
      offset[k - k0 + 1] = offset[k - k0] + n;
    }
    const int32_t first = static_cast<int32_t>(points_.evaluations());
    pending_.resize(2 * static_cast<size_t>(offset.back()));
    const size_t grain = 2048;
    tbb::parallel_for(tbb::blocked_range<size_t>(k0, k1, grain), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t k = r.begin(); k < r.end(); ++k) {
        Cell& c = cells[k];
        const int32_t mx[5] = {c.x, c.x + 2 * h, c.x + h, c.x + h, c.x + h};
        const int32_t my[5] = {c.y + h, c.y + h, c.y, c.y + 2 * h, c.y + h};
        int32_t at = offset[k - k0];
        auto take = [&](int slot, int q) {
          pending_[2 * static_cast<size_t>(at)] = mx[q], pending_[2 * static_cast<size_t>(at) + 1] = my[q];
          c.grid[slot] = first + at++;
        };
        for (int side = 0; side < 4; ++side)
          if (owns(c, side)) take(kMidpointOf[side], side);
        take(4, 4);
      }
    });
    points_.evaluateNew(pending_.data(), pending_.size() / 2);
    tbb::parallel_for(tbb::blocked_range<size_t>(k0, k1, grain), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t k = r.begin(); k < r.end(); ++k) {
        Cell& c = cells[k];
        for (int side : {kLeft, kBelow})
          if (!owns(c, side)) c.grid[kMidpointOf[side]] = cells[c.nb[side]].grid[kMidpointOf[kOpposite[side]]];
      }
    });
  }

  detail::LatticePoints& points_;
  const QuadtreeOptions& o_;
  std::vector<int64_t> pending_;
};

// Calls emit(row) for the leaf corners strictly inside the side of a leaf that faces cell m of
// `level` (its same-level neighbour there), in the order the leaf's counter-clockwise boundary
// meets them. facing: the neighbour's side that touches the leaf. In a quadtree a corner lies
// inside a leaf's side only where the cell across split, so the walk follows the splits down;
// depth <= maxDepth - level.
template <class Emit>
void hanging(const std::vector<std::vector<Cell>>& levels, size_t level, int32_t m, int facing,
             Emit&& emit) {
  const Cell& c = levels[level][m];
  if (c.child < 0) return;
  // The two children along the facing side, in the leaf's direction (its boundary runs
  // counter-clockwise, so opposite to the neighbour's).
  static constexpr int kChildren[4][2] = {{0, 2}, {3, 1}, {1, 0}, {2, 3}};
  hanging(levels, level + 1, c.child + kChildren[facing][0], facing, emit);
  emit(c.grid[kMidpointOf[facing]]);
  hanging(levels, level + 1, c.child + kChildren[facing][1], facing, emit);
}

// Per side of a leaf (bottom, right, top, left, counter-clockwise): its first corner's grid slot.
constexpr int kCorner[4] = {0, 2, 8, 6};
constexpr int kSideOf[4] = {kBelow, kRight, kAbove, kLeft};

// The leaf's boundary, counter-clockwise from its lower-left corner: corners and hanging vertices.
template <class Emit>
void ring(const std::vector<std::vector<Cell>>& levels, size_t level, const Cell& c, Emit&& emit) {
  for (int k = 0; k < 4; ++k) {
    emit(c.grid[kCorner[k]]);
    const int side = kSideOf[k];
    if (c.nb[side] >= 0) hanging(levels, level, c.nb[side], kOpposite[side], emit);
  }
}

}  // namespace

Tessellation tessellateQuadtree(const Surface& s, const QuadtreeOptions& o) {
  detail::requirePlanarOrSpatial(s, "tessellate_quadtree");
  validate(o);
  const int64_t R = int64_t(1) << (o.maxDepth + 1);
  detail::LatticePoints points(s, R, R);
  // A tested cell evaluates at most 5 new points: room for them up to the budget (capped).
  points.reserve(static_cast<size_t>(std::min<int64_t>(5 * o.maxCells + 9, int64_t(1) << 23)));
  const std::vector<bool> poles = poleSides(s);
  const Tree tree(points, o, s.domain());
  detail::SeamRows seams(points, s.domain());
  // The leaves in level order, cells in order within a level: the faces' order.
  struct Leaf {
    int32_t level, index;
  };
  std::vector<Leaf> leaves;
  leaves.reserve(static_cast<size_t>(tree.leaves));
  for (size_t level = 0; level < tree.levels.size(); ++level)
    for (size_t k = 0; k < tree.levels[level].size(); ++k)
      if (tree.levels[level][k].child < 0)
        leaves.push_back({static_cast<int32_t>(level), static_cast<int32_t>(k)});
  auto cell = [&](const Leaf& l) -> const Cell& { return tree.levels[l.level][l.index]; };
  // Each leaf's corners at offsets counted first, so that leaves are written in parallel.
  // conforming = false: a quad per leaf. conforming = true: a leaf with no neighbour vertex on
  // its sides is two triangles (00, 10, 11), (00, 11, 01); otherwise a fan from its centre
  // through its corners and those vertices.
  std::vector<int64_t> at(leaves.size() + 1, 0);
  const size_t grain = 1024;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, leaves.size(), grain), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t k = r.begin(); k < r.end(); ++k) {
      if (!o.conforming) {
        at[k + 1] = 4;
        continue;
      }
      int64_t n = 0;
      ring(tree.levels, leaves[k].level, cell(leaves[k]), [&](int32_t) { ++n; });
      at[k + 1] = n == 4 ? 6 : 3 * n;
    }
  });
  for (size_t k = 0; k < leaves.size(); ++k) at[k + 1] += at[k];
  if (at.back() > std::numeric_limits<int32_t>::max())
    throw std::length_error("tessellate_quadtree: more than 2^31 corners");
  std::vector<int32_t> corners, sizes;
  detail::assignLarge(corners, static_cast<size_t>(at.back()), 0);
  if (o.conforming)
    detail::assignLarge(sizes, corners.size() / 3, 3);
  else
    detail::assignLarge(sizes, leaves.size(), 4);
  // Far-seam corners whose near point is indexed are looked up here (reads only); the others
  // are left as ~row for the serial pass below.
  tbb::parallel_for(tbb::blocked_range<size_t>(0, leaves.size(), grain), [&](const tbb::blocked_range<size_t>& r) {
    std::vector<int32_t> boundary;
    for (size_t k = r.begin(); k < r.end(); ++k) {
      int32_t* out = &corners[static_cast<size_t>(at[k])];
      const Cell& c = cell(leaves[k]);
      if (!o.conforming) {
        for (int q = 0; q < 4; ++q) out[q] = seams.known(c.grid[kCorner[q]]);
        continue;
      }
      if (at[k + 1] - at[k] == 6) {  // no neighbour vertex on its sides: no walk needed
        for (int q : {0, 1, 2, 0, 2, 3}) *out++ = seams.known(c.grid[kCorner[q]]);
        continue;
      }
      boundary.clear();
      ring(tree.levels, leaves[k].level, c, [&](int32_t row) { boundary.push_back(seams.known(row)); });
      const size_t n = boundary.size();
      const int32_t centre = c.grid[4];  // tested: a neighbour at its level split
      for (size_t q = 0; q < n; ++q) {
        *out++ = centre, *out++ = boundary[q], *out++ = boundary[(q + 1) % n];
      }
    }
  });
  for (int32_t& r : corners)
    if (r < 0) r = seams.canonical(~r);
  seams.resolve(corners);
  return detail::assemble(points, poles, sizes, std::move(corners));
}

}  // namespace lisse::surfaces

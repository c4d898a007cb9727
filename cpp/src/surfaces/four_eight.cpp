// The adaptive 4-8 tessellator (see tessellate.hpp): a bintree of right triangles on the
// lattice with ROAM-style neighbour links (Duchaineau et al. 1997), so the neighbour across a
// hypotenuse is found in O(1) and a split forces the coarser neighbour's split first.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include <glm/geometric.hpp>

#include "lattice_mesh.hpp"
#include "lisse/surfaces/tessellate.hpp"

namespace lisse::surfaces {
namespace {

// Triangle (a, b, c): apex a, hypotenuse b-c. Edge slots: 0 = b-c, 1 = a-b, 2 = c-a. Each slot
// holds the neighbour across it and the neighbour's slot for the same edge (-1: domain boundary),
// plus kAcrossSeam when the link crosses a closed direction's seam (the two sides' edges are
// then different lattice segments, u = u1 and u = u0). 48 bytes: the lattice coordinates are
// those of the corners' rows, so the tree is small and its pages few.
struct Tri {
  int32_t nb[3] = {-1, -1, -1};
  // Rows of the evaluated points: the corners a, b, c, then the midpoints of the edges in slot
  // order; -1: not known yet, <= -2: point -2 - r of the batch being gathered (Bintree::pend).
  // A child inherits three from its parent (its corners and its hypotenuse's midpoint), and an
  // edge's midpoint is handed across the edge's link, so every lattice point is evaluated once
  // (a closed direction's two sides are different lattice points: each side its own) and no
  // index of the lattice is needed. The corners are always known (or pending).
  int32_t row[6] = {-1, -1, -1, -1, -1, -1};
  int8_t nbSlot[3] = {-1, -1, -1};
  int8_t depth = 0;
  bool alive = true;
  int32_t tested = -1;  // its place in the sequence of all tests so far (-1: not tested)
};
constexpr int8_t kAcrossSeam = 4;

class Bintree {
 public:
  // rootRows: the rows of the corners A = (0,0), B = (R,0), C = (R,R), D = (0,R).
  Bintree(const detail::LatticePoints& points, const Domain& d, int64_t maxCells,
          const int32_t rootRows[4])
      : points_(points), maxCells_(maxCells) {
    // A bintree with maxCells leaves has fewer than 2 maxCells nodes: room for them (capped), so
    // the array is not copied as it grows.
    tris.reserve(static_cast<size_t>(std::min<int64_t>(2 * maxCells + 2, int64_t(1) << 22)));
    detail::preferHugePages(tris.data(), tris.capacity() * sizeof(Tri));
    // (B, C, A) and (D, A, C).
    Tri t0, t1;
    const int32_t r0[3] = {rootRows[1], rootRows[2], rootRows[0]},
                  r1[3] = {rootRows[3], rootRows[0], rootRows[2]};
    for (int v = 0; v < 3; ++v) t0.row[v] = r0[v], t1.row[v] = r1[v];
    add(t0);
    add(t1);
    link(0, 0, 1, 0, false);                  // the diagonal
    if (d.closedU) link(0, 1, 1, 1, true);   // B-C (u = u1) is D-A (u = u0)
    if (d.closedV) link(0, 2, 1, 2, true);   // A-B (v = v0) is C-D (v = v1)
  }

  std::vector<Tri> tris;
  /// The lattice points of the batch being gathered (2 per point; see Tri::row).
  std::vector<int64_t> pending;
  /// The triangles bisection made with a marker among their rows (forced splits of triangles
  /// not tested yet): those to resolve after a round of splits.
  std::vector<int32_t> marked;

  /// The lattice point of a row or of a marker of the batch.
  void lattice(int32_t r, int64_t& x, int64_t& y) const {
    if (r >= 0) {
      x = points_.i(r), y = points_.j(r);
    } else {
      x = pending[2 * static_cast<size_t>(-2 - r)], y = pending[2 * static_cast<size_t>(-2 - r) + 1];
    }
  }
  /// The row (or marker) of the midpoint of t's edge in slot s, set from the neighbour across it
  /// when that one knows it for the same lattice point (not across a seam), else a new point.
  int32_t edgeMidpoint(int32_t t, int s) {
    static constexpr int kEnds[3][2] = {{1, 2}, {0, 1}, {2, 0}};
    int32_t& r = tris[t].row[3 + s];
    if (r != -1) return r;
    const int32_t n = tris[t].nb[s];
    if (n >= 0 && !(tris[t].nbSlot[s] & kAcrossSeam)) {
      const int32_t across = tris[n].row[3 + tris[t].nbSlot[s]];
      if (across != -1) return r = across;
    }
    int64_t ax, ay, bx, by;
    lattice(tris[t].row[kEnds[s][0]], ax, ay);
    lattice(tris[t].row[kEnds[s][1]], bx, by);
    pending.push_back((ax + bx) / 2), pending.push_back((ay + by) / 2);
    return r = static_cast<int32_t>(-1 - static_cast<int64_t>(pending.size() / 2));
  }
  /// Replaces the markers of t's rows by the rows of the batch evaluated from row `first`.
  void resolve(int32_t t, int32_t first) {
    for (int32_t& r : tris[t].row)
      if (r <= -2) r = first + (-2 - r);
  }

  /// Splits t, first splitting its hypotenuse neighbour while that one is coarser; appends every
  /// triangle made. Recursion depth <= t's depth (each step goes one level coarser).
  void split(int32_t t, std::vector<int32_t>& made) {
    if (tris[t].nb[0] >= 0 && (tris[t].nbSlot[0] & ~kAcrossSeam) != 0) split(tris[t].nb[0], made);
    const int32_t u = tris[t].nb[0];  // now absent or sharing the hypotenuse (a diamond)
    const bool seam = u >= 0 && (tris[t].nbSlot[0] & kAcrossSeam);
    // The children's corner at the hypotenuse's midpoint: known from a test, or a new point
    // (a forced split of a triangle made in this round, not tested yet).
    edgeMidpoint(t, 0);
    if (u >= 0) edgeMidpoint(u, 0);
    const auto [t0, t1] = bisect(t);
    made.push_back(t0), made.push_back(t1);
    if (u < 0) return;
    const auto [u0, u1] = bisect(u);
    made.push_back(u0), made.push_back(u1);
    link(t0, 2, u1, 1, seam);
    link(t1, 1, u0, 2, seam);
  }

  int64_t alive() const { return alive_; }

 private:
  int32_t add(const Tri& t) {
    if (alive_ + 1 > maxCells_)
      throw std::length_error("tessellate_48: more than max_cells = " + std::to_string(maxCells_) +
                              " triangles needed (raise tolerance or max_cells)");
    tris.push_back(t);
    ++alive_;
    return static_cast<int32_t>(tris.size() - 1);
  }
  void link(int32_t a, int sa, int32_t b, int sb, bool seam) {
    const int8_t flag = seam ? kAcrossSeam : 0;
    tris[a].nb[sa] = b, tris[a].nbSlot[sa] = static_cast<int8_t>(sb | flag);
    tris[b].nb[sb] = a, tris[b].nbSlot[sb] = static_cast<int8_t>(sa | flag);
  }
  // Hands t's outer link in slot s to (child, slot 0).
  void inherit(int32_t t, int s, int32_t child) {
    const int32_t n = tris[t].nb[s];
    const int8_t ns = tris[t].nbSlot[s];
    if (n >= 0) link(child, 0, n, ns & ~kAcrossSeam, (ns & kAcrossSeam) != 0);
  }
  // (a, b, c) -> (m, a, b), (m, c, a) with m the hypotenuse midpoint; their links: the first's
  // hypotenuse is a-b, the second's c-a, and they share m-a.
  std::pair<int32_t, int32_t> bisect(int32_t t) {
    Tri c0, c1;
    {
      const Tri& p = tris[t];
      c0.row[0] = c1.row[0] = p.row[3];
      c0.row[1] = p.row[0], c0.row[2] = p.row[1], c0.row[3] = p.row[4];  // hypotenuse a-b
      c1.row[1] = p.row[2], c1.row[2] = p.row[0], c1.row[3] = p.row[5];  // hypotenuse c-a
      c0.depth = c1.depth = static_cast<int8_t>(p.depth + 1);
    }
    const int32_t i0 = add(c0), i1 = add(c1);
    bool pendingRow = false;
    for (int q = 0; q < 6; ++q) pendingRow |= c0.row[q] <= -2 || c1.row[q] <= -2;
    if (pendingRow) marked.push_back(i0), marked.push_back(i1);
    tris[t].alive = false;
    alive_ -= 1;
    inherit(t, 1, i0);
    inherit(t, 2, i1);
    link(i0, 1, i1, 2, false);
    return {i0, i1};
  }

  const detail::LatticePoints& points_;
  int64_t maxCells_;
  int64_t alive_ = 0;
};

void validate(const FourEightOptions& o) {
  if (!(o.tolerance > 0) || !std::isfinite(o.tolerance))
    throw std::invalid_argument("tolerance must be > 0, got " + std::to_string(o.tolerance));
  if (o.maxDepth < 0 || o.maxDepth > kFourEightMaxDepth)
    throw std::invalid_argument("max_depth: expected 0.." + std::to_string(kFourEightMaxDepth) +
                                ", got " + std::to_string(o.maxDepth));
  if (o.minDepth < 0 || o.minDepth > o.maxDepth)
    throw std::invalid_argument("min_depth: expected 0..max_depth = " +
                                std::to_string(o.maxDepth) + ", got " + std::to_string(o.minDepth));
  if (o.maxCells < 2) throw std::invalid_argument("max_cells: expected >= 2");
}

}  // namespace

Tessellation tessellateFourEight(const Surface& s, const FourEightOptions& o) {
  detail::requirePlanarOrSpatial(s, "tessellate_48");
  validate(o);
  const int64_t R = int64_t(1) << (o.maxDepth / 2 + 2);
  detail::LatticePoints points(s, R, R);
  // A tested triangle evaluates at most 3 new points, 2 maxCells at most are tested (capped).
  points.reserve(static_cast<size_t>(std::min<int64_t>(6 * o.maxCells + 9, int64_t(1) << 23)));
  const int64_t rootCorners[8] = {0, 0, R, 0, R, R, 0, R};
  points.evaluateNew(rootCorners, 4);
  const int32_t rootRows[4] = {0, 1, 2, 3};
  Bintree tree(points, s.domain(), o.maxCells, rootRows);
  std::vector<int32_t> pending{0, 1}, next, tested;
  std::vector<uint8_t> want;
  constexpr size_t kChunk = size_t(1) << 15;  // triangles tested per batch of evaluations
  // Evaluates the batch gathered and resolves its markers in triangles [ts, te) of `list`.
  auto evaluateBatch = [&](const std::vector<int32_t>& list, size_t ts, size_t te) {
    const int32_t first = static_cast<int32_t>(points.evaluations());
    points.evaluateNew(tree.pending.data(), tree.pending.size() / 2);
    tree.pending.clear();
    for (size_t k = ts; k < te; ++k) tree.resolve(list[k], first);
  };
  // The edge midpoints of tested triangles [k0, k1) (chunkStart: the first one's place among
  // all tests), in parallel with the rows of the sequential rule: a midpoint not known yet is
  // evaluated by the first tested triangle that meets it (in test order; its neighbour across
  // takes it unless the link crosses a seam), per triangle in slot order, so the same rows for
  // any thread count. Then each one's test (its three edge midpoints against the chords) into
  // want[k].
  int32_t testsSoFar = 0;
  constexpr size_t kAhead = 8;  // prefetch distance, in triangles
  std::vector<uint8_t> owns;
  std::vector<int32_t> offset;
  std::vector<int64_t> batch;
  auto gatherMidpoints = [&](const std::vector<int32_t>& list, size_t k0, size_t k1,
                             int32_t chunkStart) {
    std::vector<Tri>& tris = tree.tris;
    owns.assign(3 * (k1 - k0), 0);
    offset.assign(k1 - k0 + 1, 0);
    const size_t grain = 2048;
    tbb::parallel_for(tbb::blocked_range<size_t>(k0, k1, grain), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t k = r.begin(); k < r.end(); ++k) {
        if (k + kAhead < r.end()) {  // the neighbours the triangle kAhead on reads
          const Tri& A = tris[list[k + kAhead]];
          for (int e = 0; e < 3; ++e)
            if (A.row[3 + e] == -1 && A.nb[e] >= 0) detail::prefetch(&tris[A.nb[e]]);
        }
        const Tri& T = tris[list[k]];
        for (int e = 0; e < 3; ++e) {
          if (T.row[3 + e] != -1) continue;
          const int32_t n = T.nb[e];
          bool other = false;  // the neighbour across knows it or meets it first
          if (n >= 0 && !(T.nbSlot[e] & kAcrossSeam)) {
            const Tri& N = tris[n];
            other = N.row[3 + T.nbSlot[e]] != -1 || (N.tested >= chunkStart && N.tested < T.tested);
          }
          owns[3 * (k - k0) + e] = !other;
        }
      }
    });
    for (size_t k = k0; k < k1; ++k) {
      const uint8_t* o3 = &owns[3 * (k - k0)];
      offset[k - k0 + 1] = offset[k - k0] + o3[0] + o3[1] + o3[2];
    }
    const int32_t first = static_cast<int32_t>(points.evaluations());
    batch.resize(2 * static_cast<size_t>(offset.back()));
    tbb::parallel_for(tbb::blocked_range<size_t>(k0, k1, grain), [&](const tbb::blocked_range<size_t>& r) {
      static constexpr int kEnds[3][2] = {{1, 2}, {0, 1}, {2, 0}};
      for (size_t k = r.begin(); k < r.end(); ++k) {
        Tri& T = tris[list[k]];
        int32_t at = offset[k - k0];
        for (int e = 0; e < 3; ++e) {
          if (!owns[3 * (k - k0) + e]) continue;
          const int32_t a = T.row[kEnds[e][0]], b = T.row[kEnds[e][1]];
          batch[2 * static_cast<size_t>(at)] = (points.i(a) + points.i(b)) / 2;
          batch[2 * static_cast<size_t>(at) + 1] = (points.j(a) + points.j(b)) / 2;
          T.row[3 + e] = first + at++;
        }
      }
    });
    points.evaluateNew(batch.data(), batch.size() / 2);
    // The midpoints taken from the neighbour across, and the test, while T is in cache; the
    // points of the triangle kAhead on (evaluated at different times, far apart in the store)
    // are fetched meanwhile, those it knows yet.
    const double limit = 0.5 * o.tolerance;
    tbb::parallel_for(tbb::blocked_range<size_t>(k0, k1, grain), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t k = r.begin(); k < r.end(); ++k) {
        if (k + kAhead < r.end())
          for (int q = 0; q < 6; ++q) points.prefetchPoint(tris[list[k + kAhead]].row[q]);
        Tri& T = tris[list[k]];
        for (int e = 0; e < 3; ++e)
          if (T.row[3 + e] == -1) T.row[3 + e] = tris[T.nb[e]].row[3 + T.nbSlot[e]];
        auto P = [&](int q) -> const glm::dvec3& { return points.point(T.row[q]); };
        double d = glm::distance(P(3), 0.5 * (P(1) + P(2)));
        d = std::max(d, glm::distance(P(4), 0.5 * (P(0) + P(1))));
        d = std::max(d, glm::distance(P(5), 0.5 * (P(2) + P(0))));
        want[k] = T.depth < o.minDepth || d > limit;
      }
    });
  };
  while (!pending.empty()) {
    // Every live triangle above maxDepth is tested, the shallow ones too (they split anyway,
    // but their points are then known for their children): its three edge midpoints (b-c,
    // a-b, c-a) against the chords. In chunks: every triangle that splits (wanted or shallow)
    // is bisected, by itself or by a forced split, each bisection adding one, so once alive +
    // those exceed the budget the call fails, before the rest of the level is evaluated.
    tested.clear();
    for (const int32_t t : pending) {
      Tri& T = tree.tris[t];
      if (T.alive && T.depth < o.maxDepth) {
        T.tested = testsSoFar + static_cast<int32_t>(tested.size());
        tested.push_back(t);
      }
    }
    want.assign(tested.size(), 0);
    int64_t wanted = 0;
    for (size_t k0 = 0; k0 < tested.size(); k0 += kChunk) {
      const size_t k1 = std::min(tested.size(), k0 + kChunk);
      gatherMidpoints(tested, k0, k1, testsSoFar + static_cast<int32_t>(k0));  // and tests
      for (size_t k = k0; k < k1; ++k) wanted += want[k];
      if (tree.alive() + wanted > o.maxCells)
        throw std::length_error("tessellate_48: more than max_cells = " +
                                std::to_string(o.maxCells) +
                                " triangles needed (raise tolerance or max_cells)");
    }
    testsSoFar += static_cast<int32_t>(tested.size());
    // Split in order the tested ones that want it (a forced split may have split one already).
    next.clear();
    for (size_t k = 0; k < tested.size(); ++k)
      if (want[k] && tree.tris[tested[k]].alive) tree.split(tested[k], next);
    evaluateBatch(tree.marked, 0, tree.marked.size());  // the corners forced splits made
    tree.marked.clear();
    pending.swap(next);
  }
  // A closed direction's far side (u = u1 or v = v1) is the near side's point: the links
  // across the seam make the two sides' vertices the same, each side evaluating its own.
  detail::SeamRows seams(points, s.domain());
  // The live triangles in tree order, written in parallel at their places (counted per block
  // first); far-seam corners whose near point is known are looked up there (reads only), the
  // others left as ~row for the serial pass below (none, see above: a safeguard).
  std::vector<int32_t> sizes, cornerRows;
  detail::assignLarge(sizes, static_cast<size_t>(tree.alive()), 3);
  detail::assignLarge(cornerRows, 3 * sizes.size(), 0);
  const size_t nt = tree.tris.size(), block = 8192, nb = (nt + block - 1) / block;
  std::vector<int64_t> start(nb + 1, 0);
  tbb::parallel_for(size_t(0), nb, [&](size_t b) {
    int64_t n = 0;
    for (size_t t = b * block; t < std::min(nt, (b + 1) * block); ++t) n += tree.tris[t].alive;
    start[b + 1] = n;
  });
  for (size_t b = 0; b < nb; ++b) start[b + 1] += start[b];
  tbb::parallel_for(size_t(0), nb, [&](size_t b) {
    int32_t* out = &cornerRows[3 * static_cast<size_t>(start[b])];
    const size_t end = std::min(nt, (b + 1) * block);
    for (size_t t = b * block; t < end; ++t) {
      if (t + kAhead < end && tree.tris[t + kAhead].alive)
        for (int v = 0; v < 3; ++v) seams.prefetch(tree.tris[t + kAhead].row[v]);
      const Tri& T = tree.tris[t];
      if (!T.alive) continue;
      for (int v = 0; v < 3; ++v) *out++ = seams.known(T.row[v]);
    }
  });
  for (int32_t& r : cornerRows)
    if (r < 0) r = seams.canonical(~r);
  seams.resolve(cornerRows);
  return detail::assemble(points, poleSides(s), sizes, std::move(cornerRows));
}

}  // namespace lisse::surfaces

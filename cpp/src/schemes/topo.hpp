#pragma once
// Internal to lisse::schemes: flat corner-based half-edges of one level, and the sparse-matrix
// builder every scheme step uses. A corner c of face f is also the half-edge leaving it (from
// fv[c] to fv[next(c)]); twin[c] is the corner of the opposite half-edge, -1 on a boundary.
#include <algorithm>
#include <cstdint>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/parallel.hpp"
#include "lisse/core/interrupt.hpp"
#include "lisse/schemes/schemes.hpp"

namespace lisse::schemes::detail {

struct Topo {
  int32_t nv = 0, nf = 0;
  std::vector<int32_t> off, fv;  // faces: off #F+1, fv per corner
  std::vector<int32_t> cface;    // per corner: its face
  std::vector<int32_t> twin;     // per corner: the opposite half-edge's corner, or -1
  std::vector<int32_t> cedge;    // per corner: its edge
  std::vector<int32_t> edgeV;    // #E by 2 (the direction of the edge's first corner)
  std::vector<int32_t> edgeC;    // #E by 2: the corners on either side ([2e+1] = -1: boundary)
  std::vector<uint8_t> vboundary;  // per vertex
  // Vertex rings (built when asked): for vertex v, entries ringOff[v] .. ringOff[v+1]: the
  // neighbours in the order of the corner walk c -> twin(prev(c)); ringC the outgoing corner
  // (-1 for the closing boundary neighbour), ringE the edge. For a boundary vertex the first
  // and last entries are its two boundary neighbours.
  std::vector<int32_t> ringOff, ringV, ringC, ringE;
  std::vector<int32_t> ringPos;   // per corner: its index in its vertex's ring (with rings)
  std::vector<int32_t> vstart;    // per vertex: an outgoing corner (the boundary one), or -1
  // Creases (loop-warren, butterfly; empty = none): per edge its sharpness (>= 10: a crease),
  // per vertex its sharpness (>= 10: a corner). Carried to the children.
  std::vector<double> esharp, vsharp;
  bool crease(int32_t e) const { return !esharp.empty() && esharp[e] > 0; }
  /// A boundary or crease edge (the "sharp" edges the crease rules follow).
  bool sharpEdge(int32_t e) const { return edgeC[2 * e + 1] < 0 || crease(e); }
  bool corner(int32_t v) const { return !vsharp.empty() && vsharp[v] > 0; }

  int32_t numCorners() const { return static_cast<int32_t>(fv.size()); }
  int32_t numEdges() const { return static_cast<int32_t>(edgeV.size() / 2); }
  int32_t size(int32_t f) const { return off[f + 1] - off[f]; }
  int32_t next(int32_t c) const { return c + 1 < off[cface[c] + 1] ? c + 1 : off[cface[c]]; }
  int32_t prev(int32_t c) const { return c > off[cface[c]] ? c - 1 : off[cface[c] + 1] - 1; }
  int32_t valence(int32_t v) const { return ringOff[v + 1] - ringOff[v]; }
  bool boundaryEdge(int32_t e) const { return edgeC[2 * e + 1] < 0; }
};

/// Builds the level-0 topology of a mesh from its own edges (faceEdges, edgeVertices: no
/// search), with the mesh's edge numbering. `ringExtras`: also ringC, ringE and ringPos (sqrt3
/// reads only ringV). Non-manifold vertices: the generic build's TopologyError.
Topo buildTopo(const Mesh& mesh, bool rings, bool ringExtras);
/// Builds twins, edges and boundary flags (and rings when `rings`; a vertex with more than one
/// fan of faces is then a TopologyError naming it). The faces must be manifold along edges.
Topo buildTopo(int32_t nv, std::vector<int32_t> off, std::vector<int32_t> fv, bool rings);
Topo buildTopo(const Mesh& mesh, bool rings);
/// Writes vertex v's ring (ringOff set) from its start corner c0: the neighbour across each
/// outgoing corner of the walk c -> twin(prev(c)), then on a boundary the closing neighbour;
/// with Extras also ringC, ringE and ringPos. Walks at most maxCorners outgoing corners and
/// returns how many it walked, or maxCorners + 1 when the fan goes on (a non-manifold vertex).
template <bool Extras, typename Next, typename Prev>
int32_t writeRing(Topo& t, int32_t v, int32_t c0, int32_t maxCorners, Next next, Prev prev) {
  int32_t k = t.ringOff[v], visited = 0;
  for (int32_t c = c0;; ++visited) {
    if (visited == maxCorners) return maxCorners + 1;
    t.ringV[k] = t.fv[next(c)];
    if constexpr (Extras) {
      t.ringC[k] = c;
      t.ringE[k] = t.cedge[c];
      t.ringPos[c] = k - t.ringOff[v];
    }
    ++k;
    const int32_t p = prev(c), q = t.twin[p];
    if (q < 0) {
      t.ringV[k] = t.fv[p];
      if constexpr (Extras) t.ringC[k] = -1, t.ringE[k] = t.cedge[p];
      return visited + 1;
    }
    if (q == c0) return visited + 1;
    c = q;
  }
}

/// The ring size of vertex v walked from vstart (its outgoing corners, plus the closing
/// neighbour on a boundary); an interior ring's vstart moves to its lowest corner, where
/// buildTopo starts it (so a mesh refined in one call or level by level has the same rings).
template <typename Prev>
int32_t ringSizeFromStart(Topo& t, int32_t v, Prev prev) {
  const int32_t c0 = t.vstart[v];
  if (c0 < 0) return 0;
  int32_t n = 0, lowest = c0;
  for (int32_t c = c0;;) {
    ++n;
    lowest = std::min(lowest, c);
    const int32_t q = t.twin[prev(c)];
    if (q < 0) return n + 1;
    if (q == c0) {
      t.vstart[v] = lowest;
      return n;
    }
    c = q;
  }
}

/// For a child made by construction (off, fv, twin, cedge, edgeV, edgeC, vboundary, vstart
/// set): fills cface and, when `rings`, the rings (walks from vstart; no manifold checks).
void finishTopo(Topo& t, bool rings);

/// What a step needs besides the topology: the points (#V by 3), whether to build the step's
/// matrix (SubdivisionPlan) or only the new points, and whether the child needs rings (it is
/// refined again).
struct StepIn {
  const std::vector<double>* points = nullptr;
  bool matrix = false;
  bool childRings = true;
};

/// The output of one step: the child topology (made by construction), its points and, when
/// asked, the step's matrix.
struct StepOut {
  Topo child;
  std::vector<double> points;
  SparseMatrix s;
};

StepOut dooSabinStep(const Topo& t, const StepIn& in);
StepOut sqrt3Step(const Topo& t, bool borderStep, const StepIn& in);
StepOut triangleSplitStep(const Topo& t, Scheme scheme, const StepIn& in);  // midpoint, loop-warren, butterfly
StepOut fourEightCenterStep(const Topo& t, const StepIn& in);  // polygons -> triangles (apex, a, b)
StepOut fourEightBisectStep(const Topo& t, const StepIn& in);  // triangles (apex, a, b): bisect (a, b)

constexpr size_t kGrain = 4096;

/// A vector of n copies of `value`, for the large arrays a step fills: the fresh pages (from
/// 256 KiB on) are faulted in by both cores (MADV_POPULATE_WRITE per 2 MiB block, after
/// MADV_HUGEPAGE on the aligned interior) before the value fill, instead of one page fault per
/// 4 KiB inside a serial memset. Contents are exactly std::vector<T>(n, value); only the page
/// faulting differs (a no-op where the memory is already mapped or the kernel lacks it).
template <typename T>
std::vector<T> freshVector(size_t n, T value = T()) {
  std::vector<T> v;
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr uintptr_t kHuge = uintptr_t(1) << 21, kPage = 4096;
  if (n * sizeof(T) >= (size_t(1) << 18)) {
    v.reserve(n);
    const uintptr_t s = reinterpret_cast<uintptr_t>(v.data());
    const uintptr_t e = reinterpret_cast<uintptr_t>(v.data() + n);
    const uintptr_t hb = (s + kHuge - 1) & ~(kHuge - 1), he = e & ~(kHuge - 1);
    if (he > hb) madvise(reinterpret_cast<void*>(hb), he - hb, MADV_HUGEPAGE);
#if defined(MADV_POPULATE_WRITE)
    const uintptr_t pb = (s + kPage - 1) & ~(kPage - 1), pe = e & ~(kPage - 1);
    if (pe > pb) {
      const int64_t blocks = static_cast<int64_t>((pe - pb + kHuge - 1) / kHuge);
      tbb::parallel_for(int64_t(0), blocks, [&](int64_t i) {
        const uintptr_t x = pb + static_cast<uintptr_t>(i) * kHuge, y = std::min(pe, x + kHuge);
        madvise(reinterpret_cast<void*>(x), y - x, MADV_POPULATE_WRITE);  // best effort
      });
    }
#endif
  }
#endif
  if (value == T())
    v.resize(n);  // value-initialised: one memset
  else
    v.resize(n, value);
  return v;
}

/// The schemes' parallel loop: core::parallelFor (core/parallel.hpp) in blocks of kGrain.
template <typename F>
void parallelFor(int64_t n, F f) {
  core::parallelFor(n, kGrain, kGrain, f);
}

/// A copy of `src` made as freshVector does (pages faulted in by both cores, copied in blocks).
template <typename T>
std::vector<T> freshCopy(const std::vector<T>& src) {
  std::vector<T> v = freshVector<T>(src.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, src.size(), size_t(1) << 15),
                    [&](const tbb::blocked_range<size_t>& r) {
                      std::copy(src.begin() + r.begin(), src.begin() + r.end(), v.begin() + r.begin());
                    });
  return v;
}

/// Builds a CSR matrix: cap(row) bounds a row's entries; fill(row, columns*, weights*) writes
/// them and returns how many it wrote (duplicate columns allowed only if the caller merges).
template <typename Cap, typename Fill>
SparseMatrix buildMatrix(int32_t rows, int32_t cols, Cap cap, Fill fill) {
  SparseMatrix s;
  s.rows = rows;
  s.cols = cols;
  std::vector<int64_t> padded(static_cast<size_t>(rows) + 1, 0);
  parallelFor(rows, [&](int64_t r) { padded[r + 1] = cap(static_cast<int32_t>(r)); });
  for (int32_t r = 0; r < rows; ++r) padded[r + 1] += padded[r];
  std::vector<int32_t> columns(static_cast<size_t>(padded[rows]));
  std::vector<double> weights(columns.size());
  std::vector<int32_t> count(rows);
  bool full = true;
  parallelFor(rows, [&](int64_t r) {
    count[r] = fill(static_cast<int32_t>(r), columns.data() + padded[r], weights.data() + padded[r]);
  });
  for (int32_t r = 0; r < rows && full; ++r) full = count[r] == padded[r + 1] - padded[r];
  if (full) {
    s.rowOffsets = std::move(padded);
    s.columns = std::move(columns);
    s.weights = std::move(weights);
    return s;
  }
  s.rowOffsets.assign(static_cast<size_t>(rows) + 1, 0);
  for (int32_t r = 0; r < rows; ++r) s.rowOffsets[r + 1] = s.rowOffsets[r] + count[r];
  s.columns.resize(static_cast<size_t>(s.rowOffsets[rows]));
  s.weights.resize(s.columns.size());
  parallelFor(rows, [&](int64_t r) {
    for (int32_t i = 0; i < count[r]; ++i) {
      s.columns[s.rowOffsets[r] + i] = columns[padded[r] + i];
      s.weights[s.rowOffsets[r] + i] = weights[padded[r] + i];
    }
  });
  return s;
}

/// A step's rows: either the matrix (then points = S P, as SubdivisionPlan computes them) or
/// only the points, each row's stencil evaluated directly (a per-block scratch buffer, no
/// matrix). Deterministic: every row is summed by one task in stencil order.
template <typename Cap, typename Fill>
void computeRows(StepOut& o, int32_t rows, int32_t cols, Cap cap, Fill fill, const StepIn& in) {
  const std::vector<double>& p = *in.points;
  if (in.matrix) {
    o.s = buildMatrix(rows, cols, cap, fill);
    o.points = apply(o.s, p, 3);
    return;
  }
  o.points.resize(3 * static_cast<size_t>(rows));
  auto block = [&](int64_t r0, int64_t r1) {
    std::vector<int32_t> cs(64);
    std::vector<double> ws(64);
    for (int64_t r = r0; r < r1; ++r) {
      const int32_t n = cap(static_cast<int32_t>(r));
      if (static_cast<size_t>(n) > cs.size()) cs.resize(n), ws.resize(n);
      const int32_t k = fill(static_cast<int32_t>(r), cs.data(), ws.data());
      double x = 0, y = 0, z = 0;
      for (int32_t i = 0; i < k; ++i) {
        const double* q = p.data() + 3 * static_cast<int64_t>(cs[i]);
        x += ws[i] * q[0], y += ws[i] * q[1], z += ws[i] * q[2];
      }
      double* out = o.points.data() + 3 * r;
      out[0] = x, out[1] = y, out[2] = z;
    }
  };
  core::parallelBlocks(rows, kGrain, kGrain, block);
}

/// Adds weight w for column c to a small row being built (merging duplicates).
inline int32_t addEntry(int32_t* cols, double* w, int32_t n, int32_t c, double weight) {
  for (int32_t i = 0; i < n; ++i)
    if (cols[i] == c) {
      w[i] += weight;
      return n;
    }
  cols[n] = c;
  w[n] = weight;
  return n + 1;
}

}  // namespace lisse::schemes::detail

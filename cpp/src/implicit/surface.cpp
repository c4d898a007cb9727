// Marching cubes, uniform and interval-pruned, with one deterministic vertex order: edge
// vertices by slot p (x- and y-edges of plane p, then z-edges between planes p and p + 1),
// each slot in (type, j, i) order; then the extra (polygon-centre) vertices in cell order.
#include <tbb/blocked_range.h>
#include <tbb/task_arena.h>
#include <tbb/parallel_for.h>
#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>

#include "lisse/core/interrupt.hpp"
#include "lisse/core/memory.hpp"
#include "lisse/core/progress.hpp"
#include "lisse/implicit/enumerate.hpp"
#include "lisse/implicit/eval.hpp"
#include "lisse/mesh/mesh.hpp"
#include "buckets.hpp"
#include "mc_table.hpp"
#include "polylines.hpp"
#include "tile_program.hpp"

namespace lisse::implicit {

namespace {

struct Grid {
  int64_t nx, ny, nz;  // cells
  double box[6];
  int64_t P() const { return (nx + 1) * (ny + 1); }
  double x(int64_t i) const { return lattice(box[0], box[1], i, nx); }
  double y(int64_t j) const { return lattice(box[2], box[3], j, ny); }
  double z(int64_t k) const { return lattice(box[4], box[5], k, nz); }
};

// ---- uniform grid: evaluation fused with meshing, slab by slab --------------------------------
// Each task owns a run of layers; it evaluates its planes one at a time (the first plane of the
// next run is evaluated again, same bits), so no 3-D field is materialised. Triangles are stored
// per layer with vertex ids relative to the layer's first slot and fixed up once the slot sizes
// are known, so the output does not depend on the partition or the thread count.

struct PlaneState {
  std::vector<double> f;     // P values
  std::vector<uint8_t> s;    // P sign codes (detail::signCode: 1 if f < 0, 2 if NaN)
  std::vector<uint8_t> row;  // per row: bit 0 a value < 0, bit 1 a value >= 0, bit 2 a NaN
                             // (a run of rows whose bits 0 | 1 OR to less than 3 crosses nothing)
  std::vector<int32_t> id;   // 2P: local slot index of crossing x- and y-edges
  std::vector<uint32_t> stamp;  // with known corners: the load that last wrote each value
  uint32_t loads = 0;
  std::vector<double> pts;   // positions of those, in slot order
  int32_t nxy = 0;
};

// Sparse: only the cells of the leaf blocks are meshed and only their corners evaluated (or
// looked up); their edges are the candidates for vertices. The blocks are painted into row
// bitmaps of the layers in flight, so corners, edges and cells come out in the uniform method's
// (j, i) order by scanning words, without sorting or hashing.

// Bit rows of one layer: row j of cells (bit i = cell (i, j)), one spare bit for the shifts.
struct LayerBits {
  int64_t layer = -1;
  std::vector<uint64_t> w;  // rows * wpr
};

// out = a | b over n words
inline void orRows(const uint64_t* a, const uint64_t* b, uint64_t* out, int64_t n) {
  for (int64_t t = 0; t < n; ++t) out[t] = a[t] | b[t];
}
// out = a | (a << 1) over n words: cell bit i marks the corners (or y-edges) i and i + 1
inline void dilateRow(const uint64_t* a, uint64_t* out, int64_t n) {
  uint64_t carry = 0;
  for (int64_t t = 0; t < n; ++t) {
    out[t] = a[t] | (a[t] << 1) | carry;
    carry = a[t] >> 63;
  }
}
template <class F>
inline void forBits(const uint64_t* row, int64_t n, int64_t limit, F&& f) {
  for (int64_t t = 0; t < n; ++t)
    for (uint64_t b = row[t]; b; b &= b - 1) {
      const int64_t i = 64 * t + __builtin_ctzll(b);
      if (i < limit) f(i);
    }
}
// The cells the sparse pass meshes: the octree's leaf blocks, cells [i0, i1) x [j0, j1) x
// [k0, k1), at most `span` cells per axis, bucketed by k0. With known values, each block holds f
// at its lattice points (i fastest, then j, then k), computed before meshing (on a shortened
// tape): the pass evaluates nothing. A corner shared by neighbouring blocks has the same value
// in each.
struct LeafBlock {
  int32_t i0, i1, j0, j1, k0, k1;
  const double* values;  // with known values
  int64_t at;            // (while the octree runs: the offset of `values` in its batch)
};
struct LeafBlocks {
  Buckets<LeafBlock> byLayer;
  int32_t span = 1;
  bool known = false;
  /// f(block) for each block with cells in layer k (k0 <= k < k1)
  template <class F>
  void inLayer(int64_t k, F&& f) const {
    for (int64_t l = std::max<int64_t>(0, k - span + 1); l <= k; ++l)
      for (const LeafBlock& b : byLayer[l])
        if (b.k1 > k) f(b);
  }
  /// f(block) for each block with lattice points in plane p (k0 <= p <= k1)
  template <class F>
  void atPlane(int64_t p, int64_t nz, F&& f) const {
    for (int64_t l = std::max<int64_t>(0, p - span); l <= std::min(p, nz - 1); ++l)
      for (const LeafBlock& b : byLayer[l])
        if (b.k1 >= p) f(b);
  }
};

// bits [a, b) of a bit row set (on) or cleared
inline void setBits(uint64_t* row, int64_t a, int64_t b, bool on) {
  for (int64_t t = a / 64; t <= (b - 1) / 64; ++t) {
    const int64_t lo = std::max(a, 64 * t) - 64 * t, hi = std::min(b, 64 * t + 64) - 64 * t;
    const uint64_t m = (hi == 64 ? ~uint64_t(0) : (uint64_t(1) << hi) - 1) & ~((uint64_t(1) << lo) - 1);
    row[t] = on ? row[t] | m : row[t] & ~m;
  }
}

// Removes the points no triangle refers to, renumbering the others in their order.
void dropUnusedVertices(SurfaceResult& res) {
  const size_t V = res.points.size() / 3;
  std::vector<int32_t> id(V, 0);
  for (int32_t v : res.triangles) id[v] = 1;
  int32_t n = 0;
  for (size_t v = 0; v < V; ++v) {
    if (!id[v]) continue;
    for (int d = 0; d < 3; ++d) res.points[3 * n + d] = res.points[3 * v + d];
    id[v] = n++;
  }
  res.points.resize(3 * static_cast<size_t>(n));
  for (int32_t& v : res.triangles) v = id[v];
}

template <bool Sparse>
SurfaceResult fusedMC(const Tape& tape, const Grid& g, const std::vector<double>& xs,
                      const std::vector<double>& ys, const std::vector<double>& zs,
                      const LeafBlocks* leaves, bool mayBeNaN) {
  const mc::Table& T = mc::table();
  const bool known = Sparse && leaves->known;
  const int64_t nx = g.nx, ny = g.ny, nz = g.nz, W = nx + 1, P = g.P();
  core::Progress* progress = core::currentProgress();  // ticked per layer from any thread
  if (progress) progress->addTotal(nz);
  // (with known corners nothing is evaluated here: no plane of hoisted clauses either)
  std::unique_ptr<GridEvaluator> evp;
  if (!known) evp = std::make_unique<GridEvaluator>(tape, xs.data(), xs.size(), ys.data(), ys.size());
  std::vector<std::vector<double>> slotPts(nz + 1), extras(nz);
  std::vector<std::vector<int32_t>> tris(nz);
  std::vector<int64_t> slotSize(nz + 1, 0), cellsMeshed(nz, 0), evals;
  std::vector<uint8_t> undefinedCells(nz, 0);  // per layer: a cell skipped for a NaN corner
  const int64_t CH = std::max<int64_t>(2, std::min<int64_t>(8, (nz + 15) / 16));
  const int64_t nChunks = (nz + CH - 1) / CH;
  evals.assign(nChunks, 0);
  static const int kEdgeType[12] = {0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2};
  // per case, the edges whose corners differ in sign; per edge, its first corner's offset in a
  // plane from the cell's
  uint16_t crossing[256];
  int64_t edgeAt[12];
  for (int e = 0; e < 12; ++e) {
    const int c0 = T.edgeCorners[e][0];
    edgeAt[e] = ((c0 >> 1) & 1) * W + (c0 & 1);
  }
  for (int cse = 0; cse < 256; ++cse) {
    crossing[cse] = 0;
    for (int e = 0; e < 12; ++e)
      if (((cse >> T.edgeCorners[e][0]) ^ (cse >> T.edgeCorners[e][1])) & 1)
        crossing[cse] = static_cast<uint16_t>(crossing[cse] | (1u << e));
  }
  struct ChunkState {
    GridEvaluator::Scratch scratch;
    PlaneState st[2];
    std::vector<int32_t> idz;
    std::vector<double> zpts, kvals;
    std::vector<uint8_t> cs;
    std::vector<int64_t> keys;
    LayerBits layers[2];                 // bitmaps of the two layers in use
    std::vector<uint64_t> zero, edgeRows, cornerRows;
  };
  const int64_t wpr = (nx + 1) / 64 + 1;  // words per bit row: nx + 1 bits plus a spare
  tbb::enumerable_thread_specific<ChunkState> tls;
  auto work = [&](int64_t c) {
    const int64_t k0 = c * CH, k1 = std::min(nz, k0 + CH);
    ChunkState& cst = tls.local();
    if (cst.st[0].f.size() != static_cast<size_t>(P)) {
      for (auto& q : cst.st) {
        q.f.resize(P);
        q.s.resize(P);
        q.row.resize(ny + 1);
        q.id.assign(2 * P, 0);
        if (known) q.stamp.assign(P, 0);
      }
      cst.idz.assign(P, 0);
      cst.cs.resize(nx);
      if (Sparse) {
        for (auto& L : cst.layers) L.w.assign(ny * wpr, 0), L.layer = -1;
        cst.zero.assign(wpr, 0);
        cst.edgeRows.resize((ny + 1) * wpr), cst.cornerRows.resize((ny + 1) * wpr);
      }
    }
    // a layer's bitmap: the cells of its blocks, row by row
    auto paint = [&](LayerBits& L, bool on) {
      leaves->inLayer(L.layer, [&](const LeafBlock& b) {
        for (int64_t j = b.j0; j < b.j1; ++j) setBits(&L.w[j * wpr], b.i0, b.i1, on);
      });
    };
    auto release = [&](LayerBits& L) {  // clear a slot through its layer's blocks
      if (L.layer >= 0) paint(L, false);
      L.layer = -1;
    };
    auto& scratch = cst.scratch;
    auto& st = cst.st;
    auto& idz = cst.idz;
    auto& zpts = cst.zpts;
    auto& cs = cst.cs;
    auto& keys = cst.keys;
    auto& kvals = cst.kvals;
    // The bitmaps of layers a and b in the two slots (a slot keeps its layer until it
    // is needed for another: the bits of a layer never change).
    auto ensure = [&](int64_t a, int64_t b) {
      for (int64_t layer : {a, b}) {
        if (layer < 0 || layer >= nz) continue;
        LayerBits* slot = nullptr;
        for (auto& L : cst.layers)
          if (L.layer == layer) slot = &L;
        if (slot) continue;
        for (auto& L : cst.layers)
          if (L.layer < 0 || (L.layer != a && L.layer != b)) slot = &L;
        release(*slot);
        slot->layer = layer;
        paint(*slot, true);
      }
    };
    // row j of the bitmap of a layer made present by ensure (zeros outside the grid)
    auto cellRow = [&](int64_t layer, int64_t j) -> const uint64_t* {
      if (layer < 0 || layer >= nz || j < 0 || j >= ny) return cst.zero.data();
      for (auto& L : cst.layers)
        if (L.layer == layer) return L.w.data() + j * wpr;
      throw std::logic_error("surface: layer bitmap not loaded");
    };
    // Rows j = 0..ny of plane p's candidates: x-edges (cells i of rows j - 1, j in layers k - 1,
    // k: edgeRows) and corners (their dilation: cornerRows); or, with one layer, the corners
    // whose z-edges belong to that layer's cells.
    auto planeRows = [&](int64_t l0, int64_t l1) {
      uint64_t *E = cst.edgeRows.data(), *K = cst.cornerRows.data();
      for (int64_t j = 0; j <= ny; ++j, E += wpr, K += wpr) {
        orRows(cellRow(l0, j), cellRow(l0, j - 1), E, wpr);
        if (l1 != l0) {
          orRows(E, cellRow(l1, j), E, wpr);
          orRows(E, cellRow(l1, j - 1), E, wpr);
        }
        dilateRow(E, K, wpr);
      }
    };
    auto load = [&](PlaneState& q, int64_t p) {
      const double* f = q.f.data();
      uint8_t* sg = q.s.data();
      int32_t cnt = 0;
      q.pts.clear();
      const double z = zs[p];
      auto push = [&](int64_t r, int64_t r2, double xa, double ya, double xb, double yb) {
        double fa = f[r], fb = f[r2];
        const double sc = detail::crossingFraction(fa, fb);
        q.pts.insert(q.pts.end(), {xa + sc * (xb - xa), ya + sc * (yb - ya), z + sc * (z - z)});
      };
      if constexpr (Sparse) {
        ensure(p - 1, p);
        planeRows(p - 1, p);
        keys.clear();
        for (int64_t j = 0; j <= ny; ++j)
          forBits(&cst.cornerRows[j * wpr], wpr, W, [&](int64_t i) { keys.push_back(j * W + i); });
        const size_t nk = keys.size();
        if (known) {  // the plane's known values straight into the plane, each stamped
          const uint32_t load = ++q.loads;
          leaves->atPlane(p, nz, [&](const LeafBlock& b) {
            const int64_t ni = b.i1 - b.i0 + 1, nj = b.j1 - b.j0 + 1;
            const double* v = b.values + (p - b.k0) * nj * ni;
            for (int64_t j = b.j0; j <= b.j1; ++j)
              for (int64_t i = b.i0, r = j * W + i; i <= b.i1; ++i, ++r) q.f[r] = *v++, q.stamp[r] = load;
          });
          for (size_t t = 0; t < nk; ++t) {
            const int64_t r = keys[t];
            if (q.stamp[r] != load) throw std::logic_error("surface: a leaf corner was not evaluated");
            q.s[r] = mayBeNaN ? detail::signCode(q.f[r]) : q.f[r] < 0;
          }
        } else {
          kvals.resize(nk);
          evp->points(z, keys.data(), nk, kvals.data(), scratch);
          evals[c] += static_cast<int64_t>(nk);
          for (size_t t = 0; t < nk; ++t) {
            q.f[keys[t]] = kvals[t];
            q.s[keys[t]] = mayBeNaN ? detail::signCode(kvals[t]) : kvals[t] < 0;
          }
        }
        // x-edges of row j: cells i of rows j - 1, j; then y-edges of row j: cells i - 1, i of
        // row j, i.e. the dilated cells of row j (recomputed into the spare corner rows)
        for (int64_t j = 0; j <= ny; ++j)
          forBits(&cst.edgeRows[j * wpr], wpr, nx, [&](int64_t i) {
            const int64_t r = j * W + i;
            if ((sg[r] ^ sg[r + 1]) != 1) return;  // (NaN ends: no vertex)
            q.id[r] = cnt++;
            push(r, r + 1, xs[i], ys[j], xs[i + 1], ys[j]);
          });
        uint64_t* Y = cst.cornerRows.data();
        for (int64_t j = 0; j < ny; ++j) {
          orRows(cellRow(p - 1, j), cellRow(p, j), cst.edgeRows.data(), wpr);
          dilateRow(cst.edgeRows.data(), Y, wpr);
          forBits(Y, wpr, W, [&](int64_t i) {
            const int64_t r = j * W + i;
            if ((sg[r] ^ sg[r + W]) != 1) return;
            q.id[P + r] = cnt++;
            push(r, r + W, xs[i], ys[j], xs[i], ys[j + 1]);
          });
        }
        q.nxy = cnt;
        return;
      }
      evp->plane(zs[p], q.f.data(), scratch);
      evals[c] += P;
      for (int64_t j = 0; j <= ny; ++j) {
        // (local row pointers and width: through the captures W was reloaded per value, since
        // a byte store may alias anything)
        const double* fr = f + j * W;
        uint8_t* sr = sg + j * W;
        const int64_t w = W;
        uint8_t any = 0, all = 1;
        if (mayBeNaN) {
          for (int64_t i = 0; i < w; ++i) {
            const uint8_t b = detail::signCode(fr[i]);
            sr[i] = b;
            any |= b;
            all &= b;
          }
        } else {  // (the same codes: no value is NaN)
          for (int64_t i = 0; i < w; ++i) {
            const uint8_t b = fr[i] < 0;
            sr[i] = b;
            any |= b;
            all &= b;
          }
        }
        if (any & 2) {  // with a NaN (rare): which signs the defined values have
          uint8_t nonneg = 0;
          for (int64_t i = 0; i < w; ++i) nonneg |= sr[i] == 0;
          q.row[j] = static_cast<uint8_t>(4 | (any & 1) | (nonneg << 1));
        } else {
          q.row[j] = static_cast<uint8_t>(any | (all ? 0 : 2));
        }
      }
      for (int64_t j = 0; j <= ny; ++j) {
        if ((q.row[j] & 3) != 3) continue;
        for (int64_t i = 0; i < nx; ++i) {
          const int64_t r = j * W + i;
          if ((sg[r] ^ sg[r + 1]) == 1) {
            q.id[r] = cnt++;
            push(r, r + 1, xs[i], ys[j], xs[i + 1], ys[j]);
          }
        }
      }
      for (int64_t j = 0; j < ny; ++j) {
        if (((q.row[j] | q.row[j + 1]) & 3) != 3) continue;
        for (int64_t i = 0; i <= nx; ++i) {
          const int64_t r = j * W + i;
          if ((sg[r] ^ sg[r + W]) == 1) {
            q.id[P + r] = cnt++;
            push(r, r + W, xs[i], ys[j], xs[i], ys[j + 1]);
          }
        }
      }
      q.nxy = cnt;
    };
    load(st[0], k0);
    int a = 0;
    for (int64_t k = k0; k < k1; ++k) {
      core::pollInterrupt();
      if (progress) progress->advance(1);
      PlaneState& A = st[a];
      PlaneState& B = st[1 - a];
      load(B, k + 1);
      // z-edges between planes k and k + 1 complete slot k
      zpts.clear();
      int32_t cnt = A.nxy;
      const double za = zs[k], zb = zs[k + 1];
      auto zedge = [&](int64_t r) {
        idz[r] = cnt++;
        double fa = A.f[r], fb = B.f[r];
        const double sc = detail::crossingFraction(fa, fb);
        const double x = xs[r % W], y = ys[r / W];
        zpts.insert(zpts.end(), {x + sc * (x - x), y + sc * (y - y), za + sc * (zb - za)});
      };
      if constexpr (Sparse) {
        ensure(k, k);
        planeRows(k, k);
        for (int64_t j = 0; j <= ny; ++j)
          forBits(&cst.cornerRows[j * wpr], wpr, W, [&](int64_t i) {
            if ((A.s[j * W + i] ^ B.s[j * W + i]) == 1) zedge(j * W + i);
          });
      } else {
        for (int64_t j = 0; j <= ny; ++j) {
          if (((A.row[j] | B.row[j]) & 3) != 3) continue;
          for (int64_t i = 0; i <= nx; ++i) {
            const int64_t r = j * W + i;
            if ((A.s[r] ^ B.s[r]) == 1) zedge(r);
          }
        }
      }
      const int32_t off1 = cnt;
      slotSize[k] = cnt;
      auto& sp = slotPts[k];
      sp.reserve(A.pts.size() + zpts.size());
      sp.assign(A.pts.begin(), A.pts.end());
      sp.insert(sp.end(), zpts.begin(), zpts.end());
      // cells of layer k
      auto& out = tris[k];
      auto& ex = extras[k];
      const double *lo = A.f.data(), *hi = B.f.data();
      const uint8_t *s0 = A.s.data(), *s1 = B.s.data();
      int64_t meshed = 0;
      // the cell's case, of corners known to be defined
      auto caseOf = [&](int64_t r) {
        return static_cast<uint8_t>(s0[r] | (s0[r + 1] << 1) | (s0[r + W] << 2) |
                                    (s0[r + W + 1] << 3) | (s1[r] << 4) | (s1[r + 1] << 5) |
                                    (s1[r + W] << 6) | (s1[r + W + 1] << 7));
      };
      // the case, 0 (nothing) with a NaN corner: "undefined = no surface"
      auto definedCaseOf = [&](int64_t r) {
        const uint8_t any = s0[r] | s0[r + 1] | s0[r + W] | s0[r + W + 1] | s1[r] | s1[r + 1] |
                            s1[r + W] | s1[r + W + 1];
        if (detail::undefinedCorner(any)) {
          undefinedCells[k] = 1;
          return uint8_t(0);
        }
        return caseOf(r);
      };
      auto cell = [&](int64_t i, int64_t j, int cse) {
          if (cse == 0 || cse == 255) return;
          ++meshed;
          const int64_t r0 = j * W + i;
          double v[8] = {lo[r0], lo[r0 + 1], lo[r0 + W], lo[r0 + W + 1],
                         hi[r0], hi[r0 + 1], hi[r0 + W], hi[r0 + W + 1]};
          int dec = 0;
          for (uint8_t amb = T.ambiguous[cse], fc = 0; amb; amb >>= 1, ++fc) {
            if (!(amb & 1)) continue;
            const int* q = T.faceCorners[fc];
            double p02 = v[q[0]] * v[q[2]], p13 = v[q[1]] * v[q[3]];
            bool connected = v[q[0]] < 0 ? p02 > p13 : p13 > p02;  // asymptotic decider
            if (connected) dec |= 1 << fc;
          }
          const mc::Entry& en = T.entries[cse * 64 + dec];
          // the ids of the crossing edges (the only ones a triangle or extra vertex uses)
          int32_t gid[13] = {};
          for (uint32_t em = crossing[cse]; em; em &= em - 1) {
            const int e = __builtin_ctz(em);
            const int64_t rr = r0 + edgeAt[e];
            const int t = kEdgeType[e];
            gid[e] = t == 2 ? idz[rr] : (T.edgeCorners[e][0] >> 2 ? off1 + B.id[t * P + rr]
                                                                   : A.id[t * P + rr]);
          }
          if (en.extra) {
            double m[3] = {0, 0, 0};
            int n = 0;
            for (int e = 0; e < 12; ++e) {
              if (!((en.extraEdges >> e) & 1)) continue;
              const int32_t id = gid[e];
              const double* q = id < A.nxy   ? &A.pts[3 * id]
                                : id < off1 ? &zpts[3 * (id - A.nxy)]
                                            : &B.pts[3 * (id - off1)];
              for (int d = 0; d < 3; ++d) m[d] += q[d];
              ++n;
            }
            gid[12] = -1 - static_cast<int32_t>(ex.size() / 3);
            for (int d = 0; d < 3; ++d) ex.push_back(m[d] / n);
          }
          for (int t = 0; t < en.count; ++t)
            for (int cc = 0; cc < 3; ++cc) out.push_back(gid[en.tri[t][cc]]);
      };
      if constexpr (Sparse) {
        for (int64_t j = 0; j < ny; ++j)
          forBits(cellRow(k, j), wpr, nx, [&](int64_t i) {
            cell(i, j, mayBeNaN ? definedCaseOf(j * W + i) : caseOf(j * W + i));
          });
      } else {
        for (int64_t j = 0; j < ny; ++j) {
          const uint8_t rows = A.row[j] | A.row[j + 1] | B.row[j] | B.row[j + 1];
          if ((rows & 3) != 3) continue;
          const int64_t rj = j * W;
          if (rows & 4)
            for (int64_t i = 0; i < nx; ++i) cs[i] = definedCaseOf(rj + i);
          else
            for (int64_t i = 0; i < nx; ++i) cs[i] = caseOf(rj + i);
          for (int64_t i = 0; i < nx; ++i) cell(i, j, cs[i]);
        }
      }
      cellsMeshed[k] = meshed;
      if (k + 1 == nz) {  // the last plane is a slot of its own (no z-edges)
        slotPts[nz] = B.pts;
        slotSize[nz] = B.nxy;
      }
      a = 1 - a;
    }
  };
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, nChunks, 1),
                    [&](const tbb::blocked_range<int64_t>& r) {
                      for (int64_t c = r.begin(); c != r.end(); ++c) work(c);
                    });
  // Assembly in slot / layer order.
  std::vector<int64_t> base(nz + 2, 0), extraBase(nz + 1), triBase(nz + 1, 0);
  for (int64_t p = 0; p <= nz; ++p) base[p + 1] = base[p] + slotSize[p];
  extraBase[0] = base[nz + 1];
  for (int64_t k = 0; k < nz; ++k) {
    extraBase[k + 1] = extraBase[k] + static_cast<int64_t>(extras[k].size() / 3);
    triBase[k + 1] = triBase[k] + static_cast<int64_t>(tris[k].size());
  }
  if (extraBase[nz] > std::numeric_limits<int32_t>::max())
    throw std::length_error("surface: more than 2^31 - 1 vertices");
  SurfaceResult res;
  res.points.resize(3 * extraBase[nz]);
  res.triangles.resize(triBase[nz]);
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, nz + 1), [&](const tbb::blocked_range<int64_t>& r) {
    for (int64_t p = r.begin(); p != r.end(); ++p) {
      std::copy(slotPts[p].begin(), slotPts[p].end(), res.points.begin() + 3 * base[p]);
      if (p == nz) continue;
      std::copy(extras[p].begin(), extras[p].end(), res.points.begin() + 3 * extraBase[p]);
      int32_t* dst = res.triangles.data() + triBase[p];
      const int32_t b = static_cast<int32_t>(base[p]), eb = static_cast<int32_t>(extraBase[p]);
      for (int32_t v : tris[p]) *dst++ = v >= 0 ? b + v : eb + (-1 - v);
    }
  });
  for (int64_t k = 0; k < nz; ++k) res.cellsMeshed += cellsMeshed[k];
  for (int64_t e : evals) res.pointEvals += e;
  // A crossing edge whose cells all have a NaN corner made a vertex no triangle uses: dropped
  // (keeping the order), so that the output is the same whichever cells were visited.
  if (std::find(undefinedCells.begin(), undefinedCells.end(), 1) != undefinedCells.end())
    dropUnusedVertices(res);
  return res;
}

}  // namespace

SurfaceResult marchingCubes(const Tape& tape, const double box[6], const int res[3],
                            const SurfaceOptions& options) {
  if (tape.dims() != 3) throw std::invalid_argument("f: a surface needs a function of 3 variables");
  Grid g{res[0], res[1], res[2], {}};
  std::copy(box, box + 6, g.box);
  for (int a = 0; a < 3; ++a)
    if (res[a] < 1) throw std::invalid_argument("resolution: expected >= 1 cells per axis");
  // Neither method holds the 3-D grid: each thread keeps two planes of values, signs, vertex
  // ids and (with known corners) load stamps, and the z-edge ids (about 48 bytes per grid point
  // of a layer).
  const int64_t threads = std::max(1, tbb::this_task_arena::max_concurrency());
  core::checkMemory(core::saturatingMul(core::saturatingMul(g.nx + 1, g.ny + 1), 48 * threads),
                    "resolution: the working planes of a " + std::to_string(g.nx) + "x" +
                        std::to_string(g.ny) + " layer",
                    "; use fewer cells along x and y");
  if (g.nx * g.ny >= (int64_t(1) << 31))
    throw std::invalid_argument("resolution: a " + std::to_string(g.nx) + "x" +
                                std::to_string(g.ny) +
                                " layer has more than 2^31 grid points; use fewer cells along x "
                                "and y");
  std::vector<double> xs(g.nx + 1), ys(g.ny + 1), zs(g.nz + 1);
  for (int64_t i = 0; i <= g.nx; ++i) xs[i] = g.x(i);
  for (int64_t j = 0; j <= g.ny; ++j) ys[j] = g.y(j);
  for (int64_t k = 0; k <= g.nz; ++k) zs[k] = g.z(k);
  // Whether f may be NaN in the box at all (the interval flags are sound: a box holding a NaN
  // point is flagged): if not, the corners take the plain signs, one comparison per value, and
  // the cubes skip the NaN test.
  const double lo[3] = {box[0], box[2], box[4]}, hi[3] = {box[1], box[3], box[5]};
  const bool mayBeNaN = mayBeUndefined(tape, lo, hi);
  if (!options.interval) {
    SurfaceResult r = fusedMC<false>(tape, g, xs, ys, zs, nullptr, mayBeNaN);
    r.rootTape = static_cast<int64_t>(tape.size());
    return r;
  }
  // Octree over index ranges, level by level (large batches for the evaluator). A range of at
  // most leafCells cells per axis whose enclosure holds 0 is a leaf: its cells are listed per
  // layer and the sparse pass meshes them (its corners cost less than 8 more boxes; a cell
  // whose corners agree in sign yields nothing, as on the uniform grid).
  // Two ways to evaluate a level: one tape for all boxes with the one-variable clauses looked up
  // per range (IntervalLattice; the Interval oracle on a tape without min/max), or each box on
  // its own shortened tape by the chosen oracle, the leaves' corners on the tape their block
  // was enclosed on (its parent's shortened tape), one tile program per run of sibling leaves.
  if (g.nx * g.ny > std::numeric_limits<int32_t>::max())
    throw std::length_error("resolution: more than 2^31 - 1 cells per layer");
  // Flags, to drop the boxes where f is NaN throughout (kNowhere), for a level only while a box
  // of the level above that was split may be NaN (a kNowhere box lies in a kUndefined one):
  // log(x^2 + y^2 + z^2) + 0.5 is undefined only about the origin, whose boxes soon drop out.
  bool nowhere = mayBeNaN && mayBeNowhere(tape, lo, hi);
  const bool perBox = options.oracle != Oracle::Interval ||
                      (options.shorten && tape.numChoices() > 0);
  struct Range { int32_t i0, i1, j0, j1, k0, k1, tape; };
  // where a box splits along an axis (a range of one cell stays whole)
  auto halfway = [](int32_t a, int32_t b) { return b - a > 1 ? (a + b) / 2 : b; };
  // A leaf block is at most leafCells cells per axis. On shortened tapes (per box), a 4^3 block's
  // 125 corners cost less than its 8 children's enclosures and shortenings (CSG scene of 64
  // primitives at 256^3: 0.54 -> 0.28 s CPU); on one tape, corners are evaluated on the root
  // tape, where 2^3 blocks are cheaper (sphere at 256^3: 0.49 vs 0.60 s CPU).
  const int32_t leafCells = perBox ? 4 : 2;
  auto isLeaf = [&](const Range& b) {
    return b.i1 - b.i0 <= leafCells && b.j1 - b.j0 <= leafCells && b.k1 - b.k0 <= leafCells;
  };
  std::vector<Range> level{{0, static_cast<int32_t>(g.nx), 0, static_cast<int32_t>(g.ny), 0,
                            static_cast<int32_t>(g.nz), 0}};
  std::vector<TapePtr> tapes{TapePtr(TapePtr(), &tape)};  // non-owning alias of the root
  // the leaf blocks by first layer, one list per batch and level (see gather), and their
  // corner values, one array per batch and level (the blocks point into them)
  std::vector<std::vector<std::pair<int32_t, LeafBlock>>> blockLists;
  std::vector<std::vector<double>> valueArrays;
  SurfaceResult out;
  constexpr size_t kChunk = 4096;
  struct Batch {
    std::vector<int32_t> keys;
    std::vector<double> lo, hi, rlo, rhi, pts;
    std::vector<uint8_t> choices, flags;  // flags: only where some box may be kNowhere
    std::vector<Range> next;
    std::vector<TapePtr> newTapes;                     // referred to as -1 - index by `next`
    std::vector<std::pair<int32_t, LeafBlock>> leaves;  // (k0, block)
    std::vector<double> values;  // the leaves' corner values, at their blocks' offsets
    int64_t clauses = 0, points = 0, pointClauses = 0;
    bool splitUndefined = false;  // a box split may be NaN: the next level wants flags
    // the leaf blocks' corners: the program of the tape of the current run of leaves
    int32_t progTape = -1;
    std::optional<TileProgram> prog;
    PointTiles tiles;
  };
  std::vector<Batch> batches;
  // The ranges every box of the current level takes along each axis (all boxes of a level come
  // from the same halvings), and each range's number by its first index.
  const std::vector<double>* axis[3] = {&xs, &ys, &zs};
  std::vector<std::pair<int32_t, int32_t>> ranges[3];
  std::vector<int32_t> rangeOf[3];
  for (int a = 0; a < 3; ++a) {
    ranges[a] = {{0, static_cast<int32_t>(axis[a]->size() - 1)}};
    rangeOf[a].assign(axis[a]->size(), 0);
  }
  while (!level.empty()) {
    core::pollInterrupt();
    core::progressAddTotal(static_cast<int64_t>(level.size()));
    std::unique_ptr<IntervalLattice> lattice;
    if (!perBox) {
      std::vector<double> rangeLo[3], rangeHi[3];
      for (int a = 0; a < 3; ++a)
        for (size_t r = 0; r < ranges[a].size(); ++r) {
          rangeLo[a].push_back((*axis[a])[ranges[a][r].first]);
          rangeHi[a].push_back((*axis[a])[ranges[a][r].second]);
          rangeOf[a][ranges[a][r].first] = static_cast<int32_t>(r);
        }
      lattice = std::make_unique<IntervalLattice>(tape, rangeLo, rangeHi);
    }
    const size_t n = level.size(), nb = (n + kChunk - 1) / kChunk;
    if (batches.size() < nb) batches.resize(nb);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, nb), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t c = r.begin(); c != r.end(); ++c) {
        core::pollInterrupt();
        const size_t a = c * kChunk, m = std::min(n, a + kChunk) - a;
        Batch& bt = batches[c];
        bt.rlo.resize(m), bt.rhi.resize(m);
        bt.flags.assign(nowhere ? m : 0, 0);
        uint8_t* flags = nowhere ? bt.flags.data() : nullptr;
        bt.next.clear(), bt.leaves.clear(), bt.newTapes.clear(), bt.values.clear();
        bt.clauses = bt.points = bt.pointClauses = 0;
        bt.splitUndefined = false;
        bt.progTape = -1;  // (tape numbers are per level)
        std::vector<int32_t> boxTape(m, 0);  // the tape each surviving box hands down
        if (!perBox) {
          bt.keys.resize(3 * m);
          for (size_t q = 0; q < m; ++q) {
            const Range& b = level[a + q];
            bt.keys[3 * q] = rangeOf[0][b.i0];
            bt.keys[3 * q + 1] = rangeOf[1][b.j0];
            bt.keys[3 * q + 2] = rangeOf[2][b.k0];
          }
          lattice->eval(bt.keys.data(), m, bt.rlo.data(), bt.rhi.data(), flags);
          bt.clauses += static_cast<int64_t>(m * tape.size());
        } else {
          // runs of boxes sharing a tape (siblings are contiguous), one oracle call per run
          for (size_t q0 = 0; q0 < m;) {
            size_t q1 = q0;
            while (q1 < m && level[a + q1].tape == level[a + q0].tape) ++q1;
            const int32_t tid = level[a + q0].tape;
            const Tape& t = *tapes[tid];
            const size_t len = q1 - q0, ts = t.size();
            bt.lo.resize(3 * len), bt.hi.resize(3 * len);
            for (size_t q = 0; q < len; ++q) {
              const Range& b = level[a + q0 + q];
              bt.lo[3 * q] = xs[b.i0], bt.hi[3 * q] = xs[b.i1];
              bt.lo[3 * q + 1] = ys[b.j0], bt.hi[3 * q + 1] = ys[b.j1];
              bt.lo[3 * q + 2] = zs[b.k0], bt.hi[3 * q + 2] = zs[b.k1];
            }
            // (leaves evaluate their corners on the tape they were enclosed on: shortening
            // a tape for one block of points costs more than it saves)
            bool inner = false;
            for (size_t q = q0; q < q1; ++q) inner |= !isLeaf(level[a + q]);
            const bool choose = options.shorten && t.numChoices() > 0 && inner;
            if (choose) bt.choices.assign(len * ts, 0);
            enclose(t, bt.lo.data(), bt.hi.data(), len, options.oracle, bt.rlo.data() + q0,
                    bt.rhi.data() + q0, choose ? bt.choices.data() : nullptr, true,
                    flags ? flags + q0 : nullptr);
            bt.clauses += static_cast<int64_t>(len * ts);
            for (size_t q = 0; q < len; ++q) {
              boxTape[q0 + q] = tid;
              if (!choose || bt.rlo[q0 + q] > 0 || bt.rhi[q0 + q] < 0 ||
                  (flags && (flags[q0 + q] & kNowhere)) || isLeaf(level[a + q0 + q]))
                continue;
              if (TapePtr sh = t.shorten(&bt.choices[q * ts])) {
                bt.newTapes.push_back(std::move(sh));
                boxTape[q0 + q] = -static_cast<int32_t>(bt.newTapes.size());
              }
            }
            q0 = q1;
          }
        }
        for (size_t q = 0; q < m; ++q) {
          // (f NaN throughout the box: no surface, as the uniform grid's NaN corners give)
          if (bt.rlo[q] > 0 || bt.rhi[q] < 0 || (flags && (flags[q] & kNowhere))) continue;
          const Range& b = level[a + q];
          if (isLeaf(b)) {
            const int64_t at = static_cast<int64_t>(bt.values.size());
            bt.leaves.push_back({b.k0, LeafBlock{b.i0, b.i1, b.j0, b.j1, b.k0, b.k1, nullptr, at}});
            if (perBox) {  // the block's corners on the block's tape
              const int32_t tid = boxTape[q];  // (a leaf's own tape: never a new one)
              const Tape& t = *tapes[tid];
              if (bt.progTape != tid) {  // leaves sharing a tape are contiguous (siblings)
                bt.prog.emplace(t, std::vector<uint8_t>(t.size(), 1));
                bt.progTape = tid;
              }
              bt.pts.clear();
              for (int32_t k = b.k0; k <= b.k1; ++k)
                for (int32_t j = b.j0; j <= b.j1; ++j)
                  for (int32_t i = b.i0; i <= b.i1; ++i) bt.pts.insert(bt.pts.end(), {xs[i], ys[j], zs[k]});
              const size_t np = bt.pts.size() / 3;
              bt.values.resize(at + np);
              bt.tiles.eval(t, *bt.prog, bt.pts.data(), np, bt.values.data() + at);
              bt.points += static_cast<int64_t>(np);
              bt.pointClauses += static_cast<int64_t>(np * t.size());
            }
            continue;
          }
          bt.splitUndefined |= flags && (flags[q] & kUndefined);
          const int32_t is[3] = {b.i0, halfway(b.i0, b.i1), b.i1};
          const int32_t js[3] = {b.j0, halfway(b.j0, b.j1), b.j1};
          const int32_t ks[3] = {b.k0, halfway(b.k0, b.k1), b.k1};
          for (int ch = 0; ch < 8; ++ch) {
            const int dx = ch & 1, dy = (ch >> 1) & 1, dz = ch >> 2;
            const Range sub{is[dx], is[dx + 1], js[dy], js[dy + 1], ks[dz], ks[dz + 1], boxTape[q]};
            if (sub.i0 < sub.i1 && sub.j0 < sub.j1 && sub.k0 < sub.k1) bt.next.push_back(sub);
          }
        }
      }
    });
    out.intervalEvals += static_cast<int64_t>(n);
    out.levelBoxes.push_back(static_cast<int64_t>(n));
    out.levelClauses.push_back(0);
    std::vector<Range> next;
    size_t total = 0;
    for (size_t c = 0; c < nb; ++c) total += batches[c].next.size();
    next.reserve(total);
    nowhere = false;
    for (size_t c = 0; c < nb; ++c) nowhere |= batches[c].splitUndefined;
    // the tapes still in use: those the next level refers to (older ones are released)
    std::vector<TapePtr> nextTapes;
    std::vector<int32_t> renumber(tapes.size(), -1);
    for (size_t c = 0; c < nb; ++c) {
      Batch& bt = batches[c];
      out.levelClauses.back() += bt.clauses;
      out.leafPoints += bt.points;
      out.leafPointClauses += bt.pointClauses;
      std::vector<int32_t> local(bt.newTapes.size(), -1);
      for (Range sub : bt.next) {
        int32_t& slot = sub.tape >= 0 ? renumber[sub.tape] : local[-1 - sub.tape];
        if (slot < 0) {
          slot = static_cast<int32_t>(nextTapes.size());
          nextTapes.push_back(sub.tape >= 0 ? tapes[sub.tape] : bt.newTapes[-1 - sub.tape]);
        }
        sub.tape = slot;
        next.push_back(sub);
      }
      bt.newTapes.clear();
      if (!bt.leaves.empty()) {  // (a moved vector keeps its buffer: the pointers stay valid)
        valueArrays.push_back(std::move(bt.values));
        for (auto& kb : bt.leaves) kb.second.values = valueArrays.back().data() + kb.second.at;
        blockLists.push_back(std::move(bt.leaves));
      }
      bt.leaves.clear(), bt.values.clear();  // (moved from: valid, now made empty)
    }
    tapes = std::move(nextTapes);
    core::progressAdvance(static_cast<int64_t>(level.size()));
    level = std::move(next);
    for (auto& rs : ranges) {
      std::vector<std::pair<int32_t, int32_t>> finer;
      for (auto [r0, r1] : rs) {
        finer.push_back({r0, halfway(r0, r1)});
        if (halfway(r0, r1) < r1) finer.push_back({halfway(r0, r1), r1});
      }
      rs = std::move(finer);
    }
  }
  LeafBlocks leaves;
  leaves.byLayer = gather(blockLists, g.nz);
  leaves.span = leafCells;
  leaves.known = perBox;
  SurfaceResult r = fusedMC<true>(tape, g, xs, ys, zs, &leaves, mayBeNaN);
  r.intervalEvals = out.intervalEvals;
  r.levelBoxes = std::move(out.levelBoxes);
  r.levelClauses = std::move(out.levelClauses);
  r.leafPoints = out.leafPoints;
  r.leafPointClauses = out.leafPointClauses;
  r.pointEvals += out.leafPoints;
  r.rootTape = static_cast<int64_t>(tape.size());
  return r;
}

}  // namespace lisse::implicit

namespace lisse::implicit {

Mesh surfaceMesh(SurfaceResult&& r) {
  const size_t V = r.points.size() / 3, F = r.triangles.size() / 3, C = 3 * F;
  std::vector<int32_t> count(V + 1, 0);
  for (size_t c = 0; c < C; ++c) {
    int32_t a = r.triangles[c], b = r.triangles[(c % 3 == 2) ? c - 2 : c + 1];
    count[std::min(a, b) + 1]++;
  }
  for (size_t v = 0; v < V; ++v) count[v + 1] += count[v];
  std::vector<int32_t> fill(count.begin(), count.end() - 1), other(C), corner(C);
  for (size_t c = 0; c < C; ++c) {
    int32_t a = r.triangles[c], b = r.triangles[(c % 3 == 2) ? c - 2 : c + 1];
    int32_t s = fill[std::min(a, b)]++;
    other[s] = std::max(a, b);
    corner[s] = static_cast<int32_t>(c);
  }
  std::vector<int32_t> edgeVertices, faceEdges(C);
  edgeVertices.reserve(3 * C / 2 + 2);
  for (size_t v = 0; v < V; ++v) {
    const int32_t first = static_cast<int32_t>(edgeVertices.size() / 2);
    for (int32_t s = count[v]; s < count[v + 1]; ++s) {
      int32_t id = -1;
      for (int32_t e = first; e < static_cast<int32_t>(edgeVertices.size() / 2); ++e)
        if (edgeVertices[2 * e + 1] == other[s]) id = e;
      if (id < 0) {
        id = static_cast<int32_t>(edgeVertices.size() / 2);
        edgeVertices.push_back(static_cast<int32_t>(v));
        edgeVertices.push_back(other[s]);
      }
      faceEdges[corner[s]] = id;
    }
  }
  std::vector<int32_t> sizes(F, 3), offsets(F + 1);
  for (size_t f = 0; f <= F; ++f) offsets[f] = static_cast<int32_t>(3 * f);
  return Mesh::fromTrusted(std::move(r.points), std::move(sizes), std::move(offsets),
                           std::move(r.triangles), std::move(edgeVertices), std::move(faceEdges),
                           {}, {}, {});
}

}  // namespace lisse::implicit

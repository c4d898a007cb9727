// Tessellation of the limit surface: the sampling pattern (points shared along cage edges and
// vertices, exact fractions along each edge so faces of different rates meet where their points
// coincide, stitched cells), then one evaluation of all points.
#include "lisse/core/interrupt.hpp"
#include "lisse/core/progress.hpp"
#include "lisse/core/memory.hpp"
#include "lisse/limit/tessellate.hpp"

#include <tbb/cache_aligned_allocator.h>
#include <tbb/combinable.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>

#include <glm/glm.hpp>

#include "core/always_inline.hpp"
#include "core/huge_pages.hpp"
#include "limit/masks.hpp"
#include "limit/regular_patches.hpp"
#include "limit/unit_frame.hpp"
#include "lisse/subdiv/subdivide.hpp"

namespace lisse::limit {
namespace {

constexpr int kMaxRate = 1 << 14;

using core::resizeLarge;  // (the output mesh's and the points' arrays: huge pages)
// (the output arrays every element of which is written: polygons, corners, edges, points)
using core::resizeUninitialised;

// For a call's scratch arrays: TBB's allocator (its scalable allocator where installed, which
// keeps freed large blocks for the next call where malloc may hand them back to the system: a
// small tessellation repeated then does not fault its scratch memory in every time), elements
// left uninitialised until written.
template <class T>
using Scratch = std::vector<T, DefaultInitAllocator<T, tbb::cache_aligned_allocator>>;

// A point along an edge: num/den of the way from the edge's first vertex (edgeVertices order).
struct Sample {
  int32_t num, den, owner;
};
inline bool less(int64_t n1, int64_t d1, int64_t n2, int64_t d2) { return n1 * d2 < n2 * d1; }

struct Builder {
  const Mesh& cage;
  const bool loop;
  std::vector<int32_t> rate;  // per face (0 for a face without surface)
  Scratch<int32_t> edgeFaces;  // #E by 2, live faces only, -1 where none
  Scratch<int64_t> sampleOffset;  // #E + 1
  Scratch<Sample> samples;
  Scratch<int32_t> sampleId;
  // The corner (index into faceVertices) that owns each vertex's point: the first corner of
  // its lowest live face with it (a face may list a vertex twice; one point, not two).
  Scratch<int32_t> vertexOwner, vertexId;
  Scratch<int64_t> faceBase;  // first point of each face (#F + 1)

  Builder(const Mesh& c, bool isLoop) : cage(c), loop(isLoop) {}

  int size(int32_t f) const { return cage.faceSizes()[f]; }
  // The edge from corner k of face f to corner k+1, and whether it runs the edge's own way.
  int32_t edgeOf(int32_t f, int k, bool& forward) const {
    const int32_t c = cage.faceOffsets()[f] + k;
    const int32_t e = cage.faceEdges()[c];
    forward = cage.edgeVertices()[2 * e] == cage.faceVertices()[c];
    return e;
  }
  int32_t vertexOf(int32_t f, int k) const {
    const int n = size(f);
    return cage.faceVertices()[cage.faceOffsets()[f] + ((k % n) + n) % n];
  }

  // Merged samples of every edge (the union of i / rate over its live faces), with owners.
  void buildEdges() {
    const int32_t ne = cage.numEdges(), nf = cage.numFaces();
    edgeFaces.assign(2 * static_cast<size_t>(ne), -1);
    const auto& off = cage.faceOffsets();
    const auto& fe = cage.faceEdges();
    for (int32_t f = 0; f < nf; ++f) {
      if (!rate[f]) continue;
      for (int32_t c = off[f]; c < off[f + 1]; ++c) {
        int32_t* slot = &edgeFaces[2 * static_cast<size_t>(fe[c])];
        if (slot[0] < 0 || slot[1] < 0 || rate[f] == rate[slot[1]] || rate[slot[0]] == rate[slot[1]]) {
          (slot[0] < 0 ? slot[0] : slot[1]) = f;
        } else if (rate[f] != rate[slot[0]]) {
          // An edge of more than two faces (non-manifold) is sampled by the rates of the two
          // it keeps: a third rate would have points there that neither has (and its polygons
          // would overrun the counts made from them).
          throw std::invalid_argument(
              "rate: faces " + std::to_string(slot[0]) + ", " + std::to_string(slot[1]) + " and " +
              std::to_string(f) + " share edge " + std::to_string(fe[c]) +
              " (non-manifold) with three different rates; give the faces of such an edge at "
              "most two rates");
        }  // (else f's samples are slot[0]'s, which the edge has)
      }
    }
    sampleOffset.assign(static_cast<size_t>(ne) + 1, 0);
    for (int32_t e = 0; e < ne; ++e) {
      const int32_t a = edgeFaces[2 * e], b = edgeFaces[2 * e + 1];
      int64_t n = 0;
      if (a >= 0 && b >= 0) {
        n = rate[a] - 1 + rate[b] - 1 - (std::gcd(rate[a], rate[b]) - 1);
      } else if (a >= 0 || b >= 0) {
        n = rate[a >= 0 ? a : b] - 1;
      }
      sampleOffset[e + 1] = sampleOffset[e] + n;
    }
    samples.resize(static_cast<size_t>(sampleOffset[ne]));
    sampleId.assign(samples.size(), -1);
    tbb::parallel_for(tbb::blocked_range<int32_t>(0, ne, 4096), [&](const auto& range) {
      for (int32_t e = range.begin(); e < range.end(); ++e) mergeEdge(e);
    });
  }

  void mergeEdge(int32_t e) {
    int32_t a = edgeFaces[2 * e], b = edgeFaces[2 * e + 1];
    if (a < 0) std::swap(a, b);
    if (a < 0) return;
    if (b >= 0 && b < a) std::swap(a, b);  // a: the lower face, which owns shared samples
    Sample* out = samples.data() + sampleOffset[e];
    const int32_t ra = rate[a], rb = b >= 0 ? rate[b] : 0;
    int32_t i = 1, j = 1;
    while (i < ra || (b >= 0 && j < rb)) {
      const bool takeA = i < ra && (!(b >= 0 && j < rb) || !less(j, rb, i, ra));
      const bool takeB = b >= 0 && j < rb && (!(i < ra) || !less(i, ra, j, rb));
      if (takeA) {
        *out++ = {i, ra, a};
        ++i;
        if (takeB) ++j;  // the same fraction: one point, owned by a
      } else {
        *out++ = {j, rb, b};
        ++j;
      }
    }
  }

  // The id of the sample num/den (along the edge's own direction) on edge e, den the rate of a
  // face on e.
  int32_t edgePoint(int32_t e, int64_t num, int64_t den) const {
    // Only that face's den - 1 samples on the edge: sample k is (k + 1) / den.
    if (sampleOffset[e + 1] - sampleOffset[e] == den - 1) return sampleId[sampleOffset[e] + num - 1];
    const Sample* lo = samples.data() + sampleOffset[e];
    const Sample* hi = samples.data() + sampleOffset[e + 1];
    const Sample* s = std::lower_bound(lo, hi, 0, [&](const Sample& x, int) {
      return less(x.num, x.den, num, den);
    });
    return s < hi && s->num * den == num * s->den ? sampleId[s - samples.data()] : -1;
  }
  // The point i / r of the way along side k of face f (from corner k to corner k+1).
  int32_t sidePoint(int32_t f, int k, int64_t i, int64_t r) const {
    const int n = size(f);
    k = ((k % n) + n) % n;
    if (i == 0) return vertexId[vertexOf(f, k)];
    if (i == r) return vertexId[vertexOf(f, k + 1)];
    bool forward;
    const int32_t e = edgeOf(f, k, forward);
    return forward ? edgePoint(e, i, r) : edgePoint(e, r - i, r);
  }
};

// Rates per face: 0 where the face has no surface; even for Catmull-Clark / bilinear cages with
// any non-quad (an n-gon's quad sub-faces take half the rate along each half of their edges).
std::vector<int32_t> faceRates(const Mesh& cage, const subdiv::Options& options,
                               const int32_t* rates, int rate) {
  const int32_t nf = cage.numFaces();
  std::vector<int32_t> r(nf);
  for (int32_t f = 0; f < nf; ++f) {
    const int32_t x = rates ? rates[f] : rate;
    if (x < 1 || x > kMaxRate)
      throw std::invalid_argument("rate: expected integers 1.." + std::to_string(kMaxRate) +
                                  ", got " + std::to_string(x) + (rates ? " for face " +
                                  std::to_string(f) : std::string()));
    r[f] = x;
  }
  const auto& sizes = cage.faceSizes();
  if (options.scheme != subdiv::Scheme::Loop &&
      std::any_of(sizes.begin(), sizes.end(), [](int32_t s) { return s != 4; }))
    for (auto& x : r) x += x % 2;
  const auto bad = unevaluableFaces(cage, options);
  bool any = false;
  for (int32_t f = 0; f < nf; ++f) {
    if (bad[f]) r[f] = 0;
    any |= r[f] > 0;
  }
  if (!any) throw std::invalid_argument("tessellate: every face is a hole");
  return r;
}

// Where face f's own points go (each row: the uv it is evaluated at).
struct FaceGrid {
  int n, r, d;  // face size, rate, n-gon sub-face grid width
  bool loop;
  int half() const { return r / 2; }
  // uv of the point at fraction s along side k (from corner k).
  void sideUv(int k, double s, double* uv) const {
    if (loop) {
      const double t[3][2] = {{s, 0}, {1 - s, s}, {0, 1 - s}};
      uv[0] = t[k][0], uv[1] = t[k][1];
    } else if (n == 4) {
      const double t[4][2] = {{s, 0}, {1, s}, {1 - s, 1}, {0, 1 - s}};
      uv[0] = t[k][0], uv[1] = t[k][1];
    } else if (s <= 0.5) {  // sub-face k, along its u side
      uv[0] = k % d + s, uv[1] = k / d;
    } else {  // sub-face k+1, along its v side (from corner k+1)
      const int k1 = (k + 1) % n;
      uv[0] = k1 % d, uv[1] = k1 / d + (1 - s);
    }
  }
  double cornerU(int k) const { return loop ? (k == 1) : n == 4 ? (k == 1 || k == 2) : k % d; }
  double cornerV(int k) const { return loop ? (k == 2) : n == 4 ? (k >= 2) : k / d; }
  int64_t interiorCount() const {
    if (loop) return static_cast<int64_t>(r - 1) * (r - 2) / 2;
    if (n == 4) return static_cast<int64_t>(r - 1) * (r - 1);
    const int64_t h = half();
    return 1 + n * (h - 1) + n * (h - 1) * (h - 1);
  }
};

// One polygon after another into the output arrays (from a face's first polygon and corner):
// corners (point id, uv in this face); a side along a cage edge also passes through the
// neighbour's points between its ends.
struct PolygonWriter {
  const Builder& B;
  int32_t f;
  int32_t* sizes;
  int32_t* verts;
  double* uv;      // nullptr: corner uvs not wanted
  int32_t* first;  // nullptr, or -1 per corner (the grid formulas fill in what they know)
  size_t poly = 0, at = 0, start = 0;
  void begin() { start = at; }
  void corner(int32_t id, double u, double v) {
    verts[at] = id;
    if (uv) uv[2 * at] = u, uv[2 * at + 1] = v;
    if (first) first[at] = -1;
    ++at;
  }
  // The side from fraction (i0 / r) to (i1 / r) of face side k (r: this face's rate), whose
  // corner uvs are uv0, uv1: the edge points strictly between (in that order).
  void along(int k, int64_t i0, int64_t i1, int64_t r, const double* uv0, const double* uv1) {
    const int n = B.size(f);
    k = ((k % n) + n) % n;
    bool forward;
    const int32_t e = B.edgeOf(f, k, forward);
    const int64_t lo = B.sampleOffset[e], hi = B.sampleOffset[e + 1];
    if (hi - lo <= r - 1) return;  // the edge carries this face's points only
    // fractions along the edge's own direction
    int64_t a = forward ? i0 : r - i0, b = forward ? i1 : r - i1;
    const bool up = a < b;
    if (!up) std::swap(a, b);
    const Sample* first = B.samples.data() + lo;
    const Sample* last = B.samples.data() + hi;
    const Sample* s0 = std::upper_bound(first, last, 0, [&](int, const Sample& x) {
      return less(a, r, x.num, x.den);
    });
    const Sample* s1 = std::lower_bound(first, last, 0, [&](const Sample& x, int) {
      return less(x.num, x.den, b, r);
    });
    if (s1 <= s0) return;
    const double ta = static_cast<double>(a) / r, tb = static_cast<double>(b) / r;
    auto put = [&](const Sample* s) {
      const double t = static_cast<double>(s->num) / s->den;
      const double w = up ? (t - ta) / (tb - ta) : (tb - t) / (tb - ta);
      corner(B.sampleId[s - B.samples.data()], uv0[0] + w * (uv1[0] - uv0[0]),
             uv0[1] + w * (uv1[1] - uv0[1]));
    };
    if (up) {
      for (const Sample* s = s0; s < s1; ++s) put(s);
    } else {
      for (const Sample* s = s1; s-- > s0;) put(s);
    }
  }
  void end() { sizes[poly++] = static_cast<int32_t>(at - start); }
};

// A tessellation's edge and vertex sharpness and holes (all zero), as Mesh::fromTrusted would
// make them, but side by side and through resizeLarge.
struct Smooth {
  std::vector<double> edges, vertices;
  std::vector<uint8_t> holes;
  Smooth(size_t ne, size_t nv, size_t nf) {
    tbb::parallel_invoke([&] { resizeLarge(edges, ne); }, [&] { resizeLarge(vertices, nv); },
                         [&] { holes.resize(nf); });
  }
};

// The tessellation as a Mesh without the general validation (a manifold by construction: every
// polygon side is a cell side of at most two cells): edges numbered in the order of their first
// corner, pointing the way that corner goes. first[c] is the first corner of corner c's side
// where the grid already tells (-1 elsewhere: those sides are matched here, by their points).
Mesh polygonMesh(std::vector<double> points, std::vector<int32_t> sizes, std::vector<int32_t> verts,
                 std::vector<int32_t> first) {
  const int32_t nv = static_cast<int32_t>(points.size() / 3);
  const size_t nc = verts.size();
  std::vector<int32_t> offsets(sizes.size() + 1, 0);
  for (size_t f = 0; f < sizes.size(); ++f) offsets[f + 1] = offsets[f] + sizes[f];
  // the corners left open, with the corner after each (in its polygon)
  std::vector<int32_t> open, after;
  auto anyBelow0 = [](const int32_t* x, size_t n) {  // parallel: a serial pass would be a long one
    return tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, n, 65536), false,
        [&](const tbb::blocked_range<size_t>& r, bool any) {
          for (size_t i = r.begin(); !any && i < r.end(); ++i) any = x[i] < 0;
          return any;
        },
        [](bool a, bool b) { return a || b; });
  };
  const bool anyOpen = anyBelow0(first.data(), nc);
  for (size_t f = 0; anyOpen && f < sizes.size(); ++f)
    for (int32_t c = offsets[f]; c < offsets[f + 1]; ++c)
      if (first[c] < 0) open.push_back(c), after.push_back(c + 1 < offsets[f + 1] ? c + 1 : offsets[f]);
  const size_t no = open.size();
  // open corners bucketed by their side's lower vertex, in corner order
  auto lower = [&](size_t k) { return std::min(verts[open[k]], verts[after[k]]); };
  auto upper = [&](size_t k) { return std::max(verts[open[k]], verts[after[k]]); };
  std::vector<int32_t> start(no ? static_cast<size_t>(nv) + 1 : 1, 0), bucket(no);
  for (size_t k = 0; k < no; ++k) ++start[lower(k) + 1];
  for (int32_t v = 0; no && v < nv; ++v) start[v + 1] += start[v];
  {
    std::vector<int32_t> fill(start.begin(), start.end() - 1);
    for (size_t k = 0; k < no; ++k) bucket[fill[lower(k)]++] = static_cast<int32_t>(k);
  }
  // the first corner of each open side (buckets are independent); a large bucket (a point on
  // many sides: the centre of a fan of 20,000 faces) sorted by the upper vertex, not scanned
  // pairwise (quadratic: 27 s there)
  tbb::parallel_for(tbb::blocked_range<int32_t>(0, no ? nv : 0, 16384), [&](const auto& range) {
    std::vector<std::pair<int32_t, int32_t>> byUpper;  // (upper vertex, place in the bucket)
    for (int32_t v = range.begin(); v < range.end(); ++v) {
      if (start[v + 1] - start[v] > 16) {
        byUpper.clear();
        for (int32_t i = start[v]; i < start[v + 1]; ++i) byUpper.emplace_back(upper(bucket[i]), i);
        std::sort(byUpper.begin(), byUpper.end());
        for (size_t g = 0; g < byUpper.size(); ++g) {
          const bool lead = g == 0 || byUpper[g].first != byUpper[g - 1].first;
          const int32_t k = bucket[byUpper[g].second];
          first[open[k]] = lead ? open[k] : first[open[bucket[byUpper[g - 1].second]]];
        }
        continue;
      }
      for (int32_t i = start[v]; i < start[v + 1]; ++i) {
        const int32_t k = bucket[i], hi = upper(k);
        first[open[k]] = open[k];
        for (int32_t j = start[v]; j < i; ++j)
          if (upper(bucket[j]) == hi) {
            first[open[k]] = first[open[bucket[j]]];
            break;
          }
      }
    }
  });
  // Edge numbers in corner order, in place of `first`: blocks of corners count their first
  // corners; each first corner takes its number, stored as ~number so that the others can still
  // tell it from a corner index; the others copy theirs from their first corner; last the first
  // corners write their edge's ends.
  constexpr size_t kBlock = 65536;
  const size_t blocks = (nc + kBlock - 1) / kBlock;
  auto blockEnd = [&](size_t b) { return std::min(nc, (b + 1) * kBlock); };
  std::vector<int32_t> blockBase(blocks + 1, 0);
  tbb::parallel_for(size_t(0), blocks, [&](size_t b) {
    int32_t k = 0;
    for (size_t c = b * kBlock; c < blockEnd(b); ++c) k += first[c] == int32_t(c);
    blockBase[b + 1] = k;
  });
  for (size_t b = 0; b < blocks; ++b) blockBase[b + 1] += blockBase[b];
  std::vector<int32_t>& faceEdges = first;
  tbb::parallel_for(size_t(0), blocks, [&](size_t b) {
    int32_t e = blockBase[b];
    for (size_t c = b * kBlock; c < blockEnd(b); ++c)
      if (first[c] == int32_t(c)) faceEdges[c] = ~e++;
  });
  tbb::parallel_for(size_t(0), blocks, [&](size_t b) {
    for (size_t c = b * kBlock; c < blockEnd(b); ++c)
      if (first[c] >= 0) faceEdges[c] = ~first[first[c]];
  });
  std::vector<int32_t> edgeVerts(2 * static_cast<size_t>(blockBase[blocks]));
  tbb::parallel_for(tbb::blocked_range<int32_t>(0, static_cast<int32_t>(sizes.size()), 16384),
                    [&](const auto& range) {
    for (int32_t f = range.begin(); f < range.end(); ++f)
      for (int32_t c = offsets[f]; c < offsets[f + 1]; ++c)
        if (faceEdges[c] < 0) {
          const int32_t e = faceEdges[c] = ~faceEdges[c];
          edgeVerts[2 * e] = verts[c], edgeVerts[2 * e + 1] = verts[c + 1 < offsets[f + 1] ? c + 1 : offsets[f]];
        }
  });
  Smooth zero(edgeVerts.size() / 2, points.size() / 3, sizes.size());
  return Mesh::fromTrusted(std::move(points), std::move(sizes), std::move(offsets), std::move(verts),
                           std::move(edgeVerts), std::move(first), std::move(zero.edges),
                           std::move(zero.vertices), std::move(zero.holes));
}

// Where each face's points are (from begin[f] to begin[f + 1]), and for quad faces where their
// interior grid points are: (i / r, j / r) for 1 <= i, j < r, row by row (i fastest) from point
// start[f] to begin[f + 1] (-1 for the other faces).
struct QuadGrids {
  Scratch<int64_t> begin, start;
  std::vector<int32_t> rate;
  // The points' uv in place of the pattern's, written only where no formula tells them: every
  // point of a face without interior grid (start -1), a quad face's points before start.
  Scratch<double> uv;

  int64_t numPoints() const { return begin.empty() ? 0 : begin.back(); }
  // The face of point i (the last face whose points start at or before it: faces without points
  // come before it).
  int32_t faceOf(int64_t i) const {
    return static_cast<int32_t>(std::upper_bound(begin.begin(), begin.end(), i) - begin.begin() - 1);
  }
  // The uv of point i of face f (as buildPattern placed it).
  void uvOf(int32_t f, int64_t i, double* out) const {
    if (start[f] >= 0 && i >= start[f]) {
      const int64_t k = i - start[f], r = rate[f];
      out[0] = static_cast<double>(k % (r - 1) + 1) / static_cast<double>(r);
      out[1] = static_cast<double>(k / (r - 1) + 1) / static_cast<double>(r);
    } else {
      out[0] = uv[2 * i], out[1] = uv[2 * i + 1];
    }
  }
};

// Edge numbers by formula, for a cage whose live faces are all quads and whose every edge joins
// two of them of the same rate (or is on the boundary): the numbering polygonMesh finds by
// matching (edges in the order of their first corner, pointing that corner's way), computed per
// cell. A face owns side k (that side's cell sides come first in it) when the side is on the
// boundary or its neighbour is a higher face; cells are in rows, corners c = 0..3 from the
// bottom side counter-clockwise, and a cell's bottom and left sides are the top of the cell below
// and the right of the cell before.
struct GridEdges {
  bool used = false;
  std::vector<uint8_t> own;   // #F: bit k set when the face owns its side k
  Scratch<int64_t> base;  // #F + 1: the face's first edge
  std::vector<int32_t> edgeVerts;
  // The edge of face f (rate r) whose first corner is corner c of cell (i, j).
  LISSE_ALWAYS_INLINE int64_t id(int32_t f, int64_t r, int64_t i, int64_t j, int c) const {
    const int o0 = own[f] & 1, o1 = own[f] >> 1 & 1, o2 = own[f] >> 2 & 1, o3 = own[f] >> 3 & 1;
    const int bottom = j == 0 ? o0 : 0, top = j + 1 < r ? 1 : o2;
    int64_t k = base[f] + j * (2 * r - 1 + o1 + o3) + (j > 0 ? r * o0 : 0) + i * (bottom + 1 + top) +
                (i > 0 ? o3 : 0);
    if (c >= 1) k += bottom;
    if (c >= 2) k += i + 1 < r ? 1 : o1;
    if (c >= 3) k += top;
    return k;
  }
  // The edge of segment m (from corner k) of face f's side k.
  LISSE_ALWAYS_INLINE int64_t side(int32_t f, int64_t r, int k, int64_t m) const {
    switch (k) {
      case 0: return id(f, r, m, 0, 0);
      case 1: return id(f, r, r - 1, m, 1);
      case 2: return id(f, r, r - 1 - m, r - 1, 2);
      default: return id(f, r, 0, r - 1 - m, 3);
    }
  }
};

// The pattern; without polygon uvs and faces when polygonUv is false (tessellate needs neither),
// and with, in *first (when given), each corner's first corner of its side where the cell grid
// tells (-1 elsewhere; see polygonMesh), and in *grids (when given) the quad faces' grids. With
// gridEdges, when the cage allows (see GridEdges; then gridEdges->used), *first holds instead
// each corner's edge and gridEdges->edgeVerts the edges' ends: the mesh needs no matching.
TessellationPattern buildPattern(const Mesh& cage, const subdiv::Options& options,
                                 const int32_t* rates, int rate, bool polygonUv,
                                 std::vector<int32_t>* first, QuadGrids* grids = nullptr,
                                 GridEdges* gridEdges = nullptr,
                                 const std::function<void(int64_t)>* pointsPlaced = nullptr) {
  const bool loop = options.scheme == subdiv::Scheme::Loop;
  const int32_t nf = cage.numFaces(), nv = cage.numVertices();
  if (loop)
    for (int32_t f = 0; f < nf; ++f)
      if (cage.faceSizes()[f] != 3)
        throw std::invalid_argument("tessellate: face " + std::to_string(f) +
                                    " is not a triangle (Loop)");
  Builder B(cage, loop);
  B.rate = faceRates(cage, options, rates, rate);
  B.buildEdges();
  // Faces per task: about 4,096 points' work each, so that a tessellation of a few thousand
  // points runs in a few tasks (every parallel phase has its cost of waking the other threads,
  // a few microseconds, but these phases are most of a small call's time).
  const int32_t maxRate = *std::max_element(B.rate.begin(), B.rate.end());
  const int32_t grain = std::max<int32_t>(1, 4096 / (maxRate * maxRate));
  const auto& off = cage.faceOffsets();
  const auto& fv = cage.faceVertices();
  auto grid = [&](int32_t f) {
    const int n = cage.faceSizes()[f];
    return FaceGrid{n, B.rate[f], n == 4 ? 2 : subfaceGrid(n), loop};  // (a call each face: kept off quads)
  };

  // Owners: a vertex belongs to the first corner of its lowest live face that has it; then the
  // number of points of each face.
  B.vertexOwner.assign(nv, -1);
  for (int32_t f = nf - 1; f >= 0; --f)
    if (B.rate[f])
      for (int32_t c = off[f + 1] - 1; c >= off[f]; --c) B.vertexOwner[fv[c]] = c;
  // With them (in the same pass), the number of its polygons and of their corners (a side
  // along a cage edge takes the neighbour's extra points there), at polyBase[f + 1] and
  // cornerBase[f + 1] until summed.
  Scratch<int64_t> count(nf, 0);
  Scratch<int64_t> polyBase(static_cast<size_t>(nf) + 1, 0), cornerBase(static_cast<size_t>(nf) + 1, 0);
  tbb::parallel_for(tbb::blocked_range<int32_t>(0, nf, 4 * grain), [&](const auto& range) {
    for (int32_t f = range.begin(); f < range.end(); ++f) {
      if (!B.rate[f]) continue;
      const FaceGrid g = grid(f);
      const int64_t r = g.r, h = g.half();
      int64_t k = g.interiorCount();
      const int64_t polys = loop || g.n == 4 ? r * r : g.n * h * h;
      int64_t corners = (loop ? 3 : 4) * polys;
      for (int32_t c = off[f]; c < off[f + 1]; ++c) {
        k += B.vertexOwner[fv[c]] == c;
        const int32_t e = cage.faceEdges()[c];
        for (int64_t s = B.sampleOffset[e]; s < B.sampleOffset[e + 1]; ++s)
          k += B.samples[s].owner == f;
        corners += B.sampleOffset[e + 1] - B.sampleOffset[e] - (r - 1);
      }
      count[f] = k;
      polyBase[f + 1] = polys, cornerBase[f + 1] = corners;
    }
  });
  B.faceBase.assign(static_cast<size_t>(nf) + 1, 0);
  for (int32_t f = 0; f < nf; ++f) {
    B.faceBase[f + 1] = B.faceBase[f] + count[f];
    polyBase[f + 1] += polyBase[f], cornerBase[f + 1] += cornerBase[f];
  }
  if (grids) {
    grids->begin = B.faceBase;
    grids->start.assign(nf, -1), grids->rate.assign(B.rate.begin(), B.rate.end());
    for (int32_t f = 0; f < nf; ++f)
      if (B.rate[f] && !loop && cage.faceSizes()[f] == 4)
        grids->start[f] = B.faceBase[f + 1] - grid(f).interiorCount();
  }
  const int64_t np = B.faceBase[nf];
  if (np > INT32_MAX) throw std::invalid_argument("rate: the tessellation would exceed 2^31 points");
  // points, uv, polygons, positions, tangents and normals: about 160 bytes a point
  core::checkMemory(core::saturatingMul(160, np),
                    "tessellate: " + std::to_string(np) + " points", "; use a lower rate");

  // Each face writes its own points: vertices it owns, edge samples it owns, its interior.
  TessellationPattern out;
  int32_t* pointFaces = nullptr;  // (not with grids)
  double* pointUv;
  if (grids) {
    resizeLarge(grids->uv, 2 * np);
    pointUv = grids->uv.data();
  } else {
    tbb::parallel_invoke([&] { out.faces.resize(np); }, [&] { out.uv.resize(2 * np); });
    pointFaces = out.faces.data(), pointUv = out.uv.data();
  }
  B.vertexId.assign(nv, -1);
  tbb::parallel_for(tbb::blocked_range<int32_t>(0, nf, grain), [&](const auto& range) {
    core::pollInterrupt();
    for (int32_t f = range.begin(); f < range.end(); ++f) {
      if (!B.rate[f]) continue;
      const FaceGrid g = grid(f);
      int64_t id = B.faceBase[f];
      auto put = [&](double u, double v) {
        if (pointFaces) pointFaces[id] = f;
        pointUv[2 * id] = u, pointUv[2 * id + 1] = v;
        return static_cast<int32_t>(id++);
      };
      for (int k = 0; k < g.n; ++k)
        if (B.vertexOwner[fv[off[f] + k]] == off[f] + k)
          B.vertexId[fv[off[f] + k]] = put(g.cornerU(k), g.cornerV(k));
      for (int k = 0; k < g.n; ++k) {
        bool forward;
        const int32_t e = B.edgeOf(f, k, forward);
        for (int64_t s = B.sampleOffset[e]; s < B.sampleOffset[e + 1]; ++s) {
          if (B.samples[s].owner != f) continue;
          const double t = static_cast<double>(B.samples[s].num) / B.samples[s].den;
          double uv[2];
          g.sideUv(k, forward ? t : 1 - t, uv);
          B.sampleId[s] = put(uv[0], uv[1]);
        }
      }
      const int r = g.r;
      if (loop) {
        for (int j = 1; j < r; ++j)
          for (int i = 1; i + j < r; ++i) put(static_cast<double>(i) / r, static_cast<double>(j) / r);
      } else if (g.n == 4) {
        if (!grids)  // (grids tell them: QuadGrids::uvOf)
          for (int j = 1; j < r; ++j)
            for (int i = 1; i < r; ++i) put(static_cast<double>(i) / r, static_cast<double>(j) / r);
      } else {
        const int h = g.half();
        put(0.5, 0.5);  // the centre: corner (1/2, 1/2) of sub-face 0
        for (int k = 0; k < g.n; ++k)  // spoke k: sub-face k's v = 1/2 line
          for (int i = 1; i < h; ++i) put(k % g.d + 0.5 * i / h, k / g.d + 0.5);
        for (int k = 0; k < g.n; ++k)
          for (int j = 1; j < h; ++j)
            for (int i = 1; i < h; ++i) put(k % g.d + 0.5 * i / h, k / g.d + 0.5 * j / h);
      }
    }
  });

  // Polygons, face by face (cells in rows), written in place (from polyBase, cornerBase).
  // Border sides on an edge between two quad faces of the same rate (or on the boundary edge of a
  // quad face) meet their twin through a pair of slots per edge segment: segment s (from the
  // s-th point along the edge's own direction) of edge e is pair sampleOffset[e] + e + s; the
  // lower face's corner goes in its first slot, the other face's in the second. Their corners
  // hold -2 - pair until the pairs are read.
  const int32_t ne = cage.numEdges();
  std::vector<uint8_t> paired;
  Scratch<int32_t> slots;
  if (first) {
    paired.assign(ne, 0);
    if (!loop)
      tbb::parallel_for(tbb::blocked_range<int32_t>(0, ne, 16384), [&](const auto& range) {
        for (int32_t e = range.begin(); e < range.end(); ++e) {
          const int32_t a = B.edgeFaces[2 * e], b = B.edgeFaces[2 * e + 1];
          paired[e] = a >= 0 && a != b && B.size(a) == 4 && (b < 0 || (B.size(b) == 4 && B.rate[a] == B.rate[b]));
        }
      });
  }
  // Every live face a quad with paired sides: edges by formula (GridEdges), no slots.
  GridEdges* G = nullptr;
  if (first && gridEdges && !loop) {
    bool all = true;
    for (int32_t f = 0; all && f < nf; ++f)
      if (B.rate[f]) {
        all = B.size(f) == 4;
        for (int32_t c = off[f]; all && c < off[f + 1]; ++c) all = paired[cage.faceEdges()[c]];
      }
    if (all) {
      G = gridEdges;
      G->own.assign(nf, 0);
      G->base.assign(static_cast<size_t>(nf) + 1, 0);
      for (int32_t f = 0; f < nf; ++f) {
        int64_t owned = 0;
        if (B.rate[f]) {
          const int64_t r = B.rate[f];
          for (int k = 0; k < 4; ++k) {
            const int32_t e = cage.faceEdges()[off[f] + k];
            const int32_t a = B.edgeFaces[2 * e], b = B.edgeFaces[2 * e + 1];
            const int32_t other = a == f ? b : a;
            if (other < 0 || f < other) G->own[f] |= uint8_t(1u << k), owned += r;
          }
          owned += 2 * r * (r - 1);
        }
        G->base[f + 1] = G->base[f] + owned;
      }
      if (G->base[nf] > INT32_MAX) G = nullptr;  // beyond int32 edge numbers: matched instead
    }
  }
  if (G) G->used = true;
  // The caller's work on the points (they are all placed, the polygons' count known) may start
  // beside the polygons.
  if (pointsPlaced) (*pointsPlaced)(polyBase[nf]);
  // The output arrays, filled side by side (each fill is a serial pass over fresh memory).
  tbb::parallel_invoke(
      [&] {
        resizeUninitialised(out.polySizes, polyBase[nf]);
        if (polygonUv) out.polyFaces.resize(polyBase[nf]);
      },
      [&] { resizeUninitialised(out.polyVertices, cornerBase[nf]); },
      [&] {
        if (first) resizeUninitialised(*first, cornerBase[nf]);
      },
      [&] {
        if (G) resizeUninitialised(G->edgeVerts, 2 * static_cast<size_t>(G->base[nf]));
        else if (first) slots.assign(2 * (B.samples.size() + static_cast<size_t>(ne)), -1);
      },
      [&] {
        if (polygonUv) out.polyUv.resize(2 * cornerBase[nf]);
      });
  // (The points evaluated beside this loop, tessellate's, are reported from here: the calling
  // thread's share of their work may be none.)
  core::Progress* progress = core::currentProgress();
  tbb::parallel_for(tbb::blocked_range<int32_t>(0, nf, grain), [&](const auto& range) {
    core::pollInterrupt();
    if (progress) progress->advance(0);
    std::vector<int32_t> gid;  // the ids of one (sub-)face's grid points, row by row
    std::vector<int32_t> rightCorner, topCorner;  // per cell of a quad face (local corner index)
    std::vector<int64_t> tops;  // GridEdges: the top edges of the row of cells below
    for (int32_t f = range.begin(); f < range.end(); ++f) {
      if (!B.rate[f]) continue;
      const FaceGrid g = grid(f);
      const int r = g.r;
      const int64_t interior = B.faceBase[f + 1] - g.interiorCount();
      if (polygonUv)
        std::fill(out.polyFaces.begin() + polyBase[f], out.polyFaces.begin() + polyBase[f + 1], f);
      int32_t* firstHere = first ? first->data() + cornerBase[f] : nullptr;
      PolygonWriter W{B, f, out.polySizes.data() + polyBase[f], out.polyVertices.data() + cornerBase[f],
                      polygonUv ? out.polyUv.data() + 2 * cornerBase[f] : nullptr, firstHere};
      const int w = r + 1;
      if (loop) {
        gid.assign(static_cast<size_t>(w) * w, -1);
        int64_t next = interior;
        for (int j = 0; j <= r; ++j)
          for (int i = 0; i + j <= r; ++i) {
            int32_t& id = gid[j * w + i];
            if (j == 0) id = B.sidePoint(f, 0, i, r);
            else if (i + j == r) id = B.sidePoint(f, 1, j, r);
            else if (i == 0) id = B.sidePoint(f, 2, r - j, r);
            else id = static_cast<int32_t>(next++);  // interior points in row order
          }
        for (int j = 0; j < r; ++j)
          for (int i = 0; i + j < r; ++i) {
            const double p0[2] = {double(i) / r, double(j) / r}, p1[2] = {double(i + 1) / r, double(j) / r},
                         p2[2] = {double(i) / r, double(j + 1) / r};
            W.begin();
            W.corner(gid[j * w + i], p0[0], p0[1]);
            if (j == 0) W.along(0, i, i + 1, r, p0, p1);
            W.corner(gid[j * w + i + 1], p1[0], p1[1]);
            if (i + j + 1 == r) W.along(1, j, j + 1, r, p1, p2);
            W.corner(gid[(j + 1) * w + i], p2[0], p2[1]);
            if (i == 0) W.along(2, r - j - 1, r - j, r, p2, p0);
            W.end();
            if (i + j < r - 1) {
              W.begin();
              W.corner(gid[j * w + i + 1], p1[0], p1[1]);
              W.corner(gid[(j + 1) * w + i + 1], double(i + 1) / r, double(j + 1) / r);
              W.corner(gid[(j + 1) * w + i], p2[0], p2[1]);
              W.end();
            }
          }
      } else if (g.n == 4) {
        // The face's sides, once: edge, direction, whether the edge carries only this face's
        // r - 1 samples (then sample m / r is the edge's sample m or r - m, no search, and no
        // side passes through extra points).
        struct Side {
          int32_t e;
          bool forward, plain;
        } side[4];
        for (int k = 0; k < 4; ++k) {
          side[k].e = B.edgeOf(f, k, side[k].forward);
          side[k].plain = B.sampleOffset[side[k].e + 1] - B.sampleOffset[side[k].e] == r - 1;
        }
        // the corners' points, without Builder::sidePoint's modular arithmetic
        const int32_t* corner = &fv[off[f]];
        auto sidePoint = [&](int k, int m) {
          const Side& S = side[k];
          if (m == 0) return B.vertexId[corner[k]];
          if (m == r) return B.vertexId[corner[(k + 1) & 3]];
          if (!S.plain) return B.sidePoint(f, k, m, r);
          return B.sampleId[B.sampleOffset[S.e] + (S.forward ? m : r - m) - 1];
        };
        gid.resize(static_cast<size_t>(w) * w);
        for (int j = 0; j <= r; ++j)
          for (int i = 0; i <= r; ++i) {
            int32_t& id = gid[j * w + i];
            if (j == 0) id = sidePoint(0, i);
            else if (i == r) id = sidePoint(1, j);
            else if (j == r) id = sidePoint(2, r - i);
            else if (i == 0) id = sidePoint(3, r - j);
            else id = static_cast<int32_t>(interior + static_cast<int64_t>(j - 1) * (r - 1) + (i - 1));
          }
        // With GridEdges: per side the neighbour owning it, that side's index there, and
        // whether its segments run the other way (segment m here is r - 1 - m there).
        struct Across {
          int32_t face;
          int side;
          bool reversed;
        } across[4] = {};
        for (int k = 0; G && k < 4; ++k) {
          if (G->own[f] >> k & 1) continue;
          const int32_t e = side[k].e, a = B.edgeFaces[2 * e];
          const int32_t b = a == f ? B.edgeFaces[2 * e + 1] : a;
          int kb = 0;
          while (cage.faceEdges()[off[b] + kb] != e) ++kb;
          bool fb;
          B.edgeOf(b, kb, fb);
          across[k] = {b, kb, fb != side[k].forward};
        }
        if (G) {
          // The cells (4 corners each: every side is plain) and their edges by formula.
          int32_t* sizes = out.polySizes.data() + polyBase[f];
          int32_t* V = out.polyVertices.data() + cornerBase[f];
          int32_t* E = firstHere;
          int32_t* ends = G->edgeVerts.data();
          const int own = G->own[f];
          // (both inlined: out of line, a call per border cell was a third of this loop's work)
          auto owned = [&](int c, int64_t id) LISSE_INLINE_LAMBDA {  // corner c of the cell at V is its side's first
            ends[2 * id] = V[c], ends[2 * id + 1] = V[(c + 1) & 3];
            E[c] = static_cast<int32_t>(id);
          };
          auto border = [&](int k, int m, int c) LISSE_INLINE_LAMBDA {
            if (own >> k & 1) return owned(c, G->side(f, r, k, m));
            const Across& A = across[k];
            E[c] = static_cast<int32_t>(G->side(A.face, r, A.side, A.reversed ? r - 1 - m : m));
          };
          // GridEdges::id run incrementally: a row's cells each take `step` edges (one more at
          // i = 0 when the face owns its left side); a cell's bottom edge is the top one of the
          // cell below (tops: that row's), its left edge the right one of the cell before.
          const int o0 = own & 1, o1 = own >> 1 & 1, o2 = own >> 2 & 1, o3 = own >> 3 & 1;
          tops.resize(r);
          for (int j = 0; j < r; ++j) {
            const int bottom = j == 0 ? o0 : 0, top = j + 1 < r ? 1 : o2, step = bottom + 1 + top;
            int64_t cell = G->base[f] + j * (2 * static_cast<int64_t>(r) - 1 + o1 + o3) + (j > 0 ? r * o0 : 0);
            int64_t right = -1;
            for (int i = 0; i < r; ++i, V += 4, E += 4) {
              const int32_t* row = &gid[j * w + i];
              V[0] = row[0], V[1] = row[1], V[2] = row[w + 1], V[3] = row[w];
              *sizes++ = 4;
              if (i == 1) cell += o3;  // cell 0 had its left side too
              const int64_t e1 = cell + bottom, e2 = e1 + (i + 1 < r ? 1 : o1);
              if (j > 0) E[0] = static_cast<int32_t>(tops[i]);
              else border(0, i, 0);
              if (i + 1 < r) owned(1, e1);
              else border(1, j, 1);
              if (j + 1 < r) owned(2, e2);
              else border(2, r - 1 - i, 2);
              if (i > 0) E[3] = static_cast<int32_t>(right);
              else border(3, r - 1 - j, 3);
              tops[i] = e2, right = e1;
              cell += step;
            }
          }
          continue;
        }
        const double step = 1.0 / r;
        if (first) rightCorner.resize(static_cast<size_t>(r) * r), topCorner.resize(rightCorner.size());
        for (int j = 0; j < r; ++j)
          for (int i = 0; i < r; ++i) {
            const double p[4][2] = {{i * step, j * step}, {(i + 1) * step, j * step},
                                    {(i + 1) * step, (j + 1) * step}, {i * step, (j + 1) * step}};
            const int32_t* row = &gid[j * w + i];
            W.begin();
            const auto c0 = static_cast<int32_t>(W.at);
            W.corner(row[0], p[0][0], p[0][1]);
            if (j == 0 && !side[0].plain) W.along(0, i, i + 1, r, p[0], p[1]);
            const auto c1 = static_cast<int32_t>(W.at);
            W.corner(row[1], p[1][0], p[1][1]);
            if (i + 1 == r && !side[1].plain) W.along(1, j, j + 1, r, p[1], p[2]);
            const auto c2 = static_cast<int32_t>(W.at);
            W.corner(row[w + 1], p[2][0], p[2][1]);
            if (j + 1 == r && !side[2].plain) W.along(2, r - i - 1, r - i, r, p[2], p[3]);
            const auto c3 = static_cast<int32_t>(W.at);
            W.corner(row[w], p[3][0], p[3][1]);
            if (i == 0 && !side[3].plain) W.along(3, r - j - 1, r - j, r, p[3], p[0]);
            W.end();
            if (!first) continue;
            // Sides inside the face's grid: the bottom one is the top of the cell below, the
            // left one the right of the cell before (both written earlier); the right and top
            // ones come first here. Sides on the face's border are left to polygonMesh.
            const int32_t base = static_cast<int32_t>(cornerBase[f]), cell = j * r + i;
            rightCorner[cell] = c1, topCorner[cell] = c2;
            if (j > 0) firstHere[c0] = base + topCorner[cell - r];
            if (i + 1 < r) firstHere[c1] = base + c1;
            if (j + 1 < r) firstHere[c2] = base + c2;
            if (i > 0) firstHere[c3] = base + rightCorner[cell - 1];
            // border sides: side k of the face, cell m along it (from corner k)
            auto border = [&](int k, int m, int32_t c) {
              const int32_t e = side[k].e;
              if (!paired[e]) return;
              const int64_t pair = B.sampleOffset[e] + e + (side[k].forward ? m : r - 1 - m);
              slots[2 * pair + (f == B.edgeFaces[2 * e] ? 0 : 1)] = base + c;
              firstHere[c] = static_cast<int32_t>(-2 - pair);
            };
            if (j == 0) border(0, i, c0);
            if (i + 1 == r) border(1, j, c1);
            if (j + 1 == r) border(2, r - 1 - i, c2);
            if (i == 0) border(3, r - 1 - j, c3);
          }
      } else {
        // sub-face k at corner k: u along side k (first half), v along side k-1 reversed (first
        // half); (h, h) is the centre, the line i = h is spoke k+1, the line j = h spoke k.
        const int h = g.half(), n = g.n, hw = h + 1;
        gid.resize(static_cast<size_t>(hw) * hw);
        for (int k = 0; k < n; ++k) {
          for (int j = 0; j <= h; ++j)
            for (int i = 0; i <= h; ++i) {
              int32_t& id = gid[j * hw + i];
              if (j == 0) id = B.sidePoint(f, k, i, r);
              else if (i == 0) id = B.sidePoint(f, k - 1, r - j, r);
              else if (i == h && j == h) id = static_cast<int32_t>(interior);
              else if (i == h) id = static_cast<int32_t>(interior + 1 + static_cast<int64_t>((k + 1) % n) * (h - 1) + (j - 1));
              else if (j == h) id = static_cast<int32_t>(interior + 1 + static_cast<int64_t>(k) * (h - 1) + (i - 1));
              else id = static_cast<int32_t>(interior + 1 + static_cast<int64_t>(n) * (h - 1) +
                                             static_cast<int64_t>(k) * (h - 1) * (h - 1) +
                                             static_cast<int64_t>(j - 1) * (h - 1) + (i - 1));
            }
          const double cu = k % g.d, cv = k / g.d;
          for (int j = 0; j < h; ++j)
            for (int i = 0; i < h; ++i) {
              const double p[4][2] = {{cu + 0.5 * i / h, cv + 0.5 * j / h}, {cu + 0.5 * (i + 1) / h, cv + 0.5 * j / h},
                                      {cu + 0.5 * (i + 1) / h, cv + 0.5 * (j + 1) / h}, {cu + 0.5 * i / h, cv + 0.5 * (j + 1) / h}};
              const int32_t* row = &gid[j * hw + i];
              W.begin();
              W.corner(row[0], p[0][0], p[0][1]);
              if (j == 0) W.along(k, i, i + 1, r, p[0], p[1]);
              W.corner(row[1], p[1][0], p[1][1]);
              W.corner(row[hw + 1], p[2][0], p[2][1]);
              W.corner(row[hw], p[3][0], p[3][1]);
              if (i == 0) W.along(k - 1, r - j - 1, r - j, r, p[3], p[0]);
              W.end();
            }
        }
      }
    }
  });
  if (first && !G) {
    int32_t* F = first->data();
    tbb::parallel_for(tbb::blocked_range<int64_t>(0, cornerBase[nf], 65536), [&](const auto& range) {
      for (int64_t c = range.begin(); c < range.end(); ++c) {
        if (F[c] > -2) continue;
        const int32_t* pair = &slots[2 * static_cast<size_t>(-2 - static_cast<int64_t>(F[c]))];
        F[c] = pair[1] < 0 ? pair[0] : pair[0] < 0 ? pair[1] : std::min(pair[0], pair[1]);
      }
    });
  }
  return out;
}

}  // namespace

TessellationPattern tessellationPattern(const Mesh& cage, const subdiv::Options& options,
                                        const int32_t* rates, int rate) {
  return buildPattern(cage, options, rates, rate, true, nullptr);
}

namespace {

// Faces whose limit is a single point: every face sharing a vertex with them (their one-ring,
// all their patch depends on, under any scheme, rule or boundary) has all its points equal to
// theirs. There a degenerate normal has nothing to find 1e-7 inward, and looking for it walked
// the deepest levels (17 s for a random soup of 30,000 coincident triangles).
std::vector<uint8_t> pointLimitFaces(const Mesh& cage) {
  const auto& off = cage.faceOffsets();
  const auto& fv = cage.faceVertices();
  const auto& P = cage.points();
  const int32_t nf = cage.numFaces();
  auto same = [&](int32_t a, int32_t b) {
    return P[3 * a] == P[3 * b] && P[3 * a + 1] == P[3 * b + 1] && P[3 * a + 2] == P[3 * b + 2];
  };
  std::vector<int32_t> face(nf, -1);  // a vertex of the face when all its points are equal
  for (int32_t f = 0; f < nf; ++f) {
    bool all = true;
    for (int32_t c = off[f] + 1; all && c < off[f + 1]; ++c) all = same(fv[c], fv[off[f]]);
    if (all) face[f] = fv[off[f]];
  }
  // per vertex: -2 no face yet, -1 its faces are not all one same point, else that point's vertex
  std::vector<int32_t> vert(static_cast<size_t>(cage.numVertices()), -2);
  for (int32_t f = 0; f < nf; ++f)
    for (int32_t c = off[f]; c < off[f + 1]; ++c) {
      int32_t& v = vert[fv[c]];
      if (face[f] < 0) v = -1;
      else if (v == -2) v = face[f];
      else if (v >= 0 && !same(v, face[f])) v = -1;
    }
  std::vector<uint8_t> constant(nf, 0);
  for (int32_t f = 0; f < nf; ++f) {
    bool all = face[f] >= 0;
    for (int32_t c = off[f]; all && c < off[f + 1]; ++c) all = vert[fv[c]] >= 0;
    constant[f] = all;
  }
  return constant;
}

}  // namespace

Evaluation evaluateWith(Backend backend, const Mesh& cage, const subdiv::Options& options,
                        const int32_t* faces, const double* uv, int64_t n, int derivatives) {
  return backend == Backend::OpenSubdiv
             ? evaluateOpenSubdiv(cage, options, faces, uv, n, derivatives)
             : evaluate(cage, options, faces, uv, n, derivatives);
}

namespace {

// The bicubic B-spline basis and its derivative at t (as limit::evaluate has them). This and the
// patch's kernels below are forced inline: GCC kept them out of line, a call per point (a
// seventh of the points' instructions went to calls and spills).
LISSE_ALWAYS_INLINE void basis(double t, double* b, double* d) {
  const double s = 1 - t, t2 = t * t, t3 = t2 * t;
  b[0] = s * s * s / 6, b[1] = (3 * t3 - 6 * t2 + 4) / 6, b[2] = (-3 * t3 + 3 * t2 + 3 * t + 1) / 6,
  b[3] = t3 / 6;
  d[0] = -s * s / 2, d[1] = (3 * t2 - 4 * t) / 2, d[2] = (-3 * t2 + 2 * t + 1) / 2, d[3] = t2 / 2;
}

// A regular bicubic patch (16 control points, row by row, u fastest), evaluated in
// tensor-product order: the rows first contracted with the v basis, then the u basis.
struct Patch {
  std::array<glm::dvec3, 16> G;  // (a copy: the outputs written through double* cannot alias it)
  explicit Patch(const std::array<glm::dvec3, 16>& g) : G(g) {}
  // The v basis b and its derivative d applied down each column.
  LISSE_ALWAYS_INLINE void columns(const double* b, const double* d, glm::dvec3* C, glm::dvec3* E) const {
    for (int c = 0; c < 4; ++c) {
      C[c] = b[0] * G[c] + b[1] * G[4 + c] + b[2] * G[8 + c] + b[3] * G[12 + c];
      E[c] = d[0] * G[c] + d[1] * G[4 + c] + d[2] * G[8 + c] + d[3] * G[12 + c];
    }
  }
  // The position and du x dv from the columns and the u basis.
  LISSE_ALWAYS_INLINE static void point(const glm::dvec3* C, const glm::dvec3* E, const double* b, const double* d,
                    double* position, double* cross) {
    const glm::dvec3 p = b[0] * C[0] + b[1] * C[1] + b[2] * C[2] + b[3] * C[3];
    const glm::dvec3 pu = d[0] * C[0] + d[1] * C[1] + d[2] * C[2] + d[3] * C[3];
    const glm::dvec3 pv = b[0] * E[0] + b[1] * E[1] + b[2] * E[2] + b[3] * E[3];
    const glm::dvec3 n = glm::cross(pu, pv);
    for (int k = 0; k < 3; ++k) position[k] = p[k], cross[k] = n[k];
  }
  // The u basis b and its derivative d applied along each row (the transpose of columns()).
  LISSE_ALWAYS_INLINE void rows(const double* b, const double* d, glm::dvec3* R, glm::dvec3* F) const {
    for (int c = 0; c < 4; ++c) {
      const glm::dvec3* g = &G[4 * c];
      R[c] = b[0] * g[0] + b[1] * g[1] + b[2] * g[2] + b[3] * g[3];
      F[c] = d[0] * g[0] + d[1] * g[1] + d[2] * g[2] + d[3] * g[3];
    }
  }
  // The position and du x dv from the rows and the v basis.
  LISSE_ALWAYS_INLINE static void pointFromRows(const glm::dvec3* R, const glm::dvec3* F, const double* b, const double* d,
                            double* position, double* cross) {
    const glm::dvec3 p = b[0] * R[0] + b[1] * R[1] + b[2] * R[2] + b[3] * R[3];
    const glm::dvec3 pu = b[0] * F[0] + b[1] * F[1] + b[2] * F[2] + b[3] * F[3];
    const glm::dvec3 pv = d[0] * R[0] + d[1] * R[1] + d[2] * R[2] + d[3] * R[3];
    const glm::dvec3 n = glm::cross(pu, pv);
    for (int k = 0; k < 3; ++k) position[k] = p[k], cross[k] = n[k];
  }
  void at(double u, double v, double* position, double* cross) const {
    double bu[4], du[4], bv[4], dv[4];
    basis(u, bu, du), basis(v, bv, dv);
    glm::dvec3 C[4], E[4];
    columns(bv, dv, C, E);
    point(C, E, bu, du, position, cross);
  }
  // The interior grid points (i / r, j / r), 1 <= i, j < r, row by row: each row's columns are
  // shared by its points, so a point costs about a quarter of a general evaluation.
  void interior(int r, double* positions, double* crosses) const {
    thread_local std::vector<double> B, D;  // the basis at k / r, k = 1..r-1, 4 per k
    B.resize(4 * static_cast<size_t>(r)), D.resize(B.size());
    for (int k = 1; k < r; ++k) basis(static_cast<double>(k) / r, &B[4 * (k - 1)], &D[4 * (k - 1)]);
    size_t at = 0;
    for (int j = 1; j < r; ++j) {
      glm::dvec3 C[4], E[4];
      columns(&B[4 * (j - 1)], &D[4 * (j - 1)], C, E);
      for (int i = 1; i < r; ++i, ++at)
        point(C, E, &B[4 * (i - 1)], &D[4 * (i - 1)], positions + 3 * at, crosses + 3 * at);
    }
  }
};

// The regular bicubic patches of the cage's quad faces (our backend, findPatches): regular[f]
// when face f is one, grids its control points (set where regular).
struct QuadPatches {
  Scratch<std::array<glm::dvec3, 16>> grids;
  Scratch<uint8_t> regular;
};

// One face's points along its sides, one after another: points on one side share v (sides 0 and
// 2) or u (sides 1 and 3), so the patch contracted along that direction (columns or rows) serves
// the next ones too; each point then costs a quarter of a general one.
struct SidePoints {
  const Patch& P;
  double cu = -1, cv = -1, lastU = -1;  // (uv are in [0, 1]: -1 matches none)
  glm::dvec3 C[4], E[4], R[4], F[4];    // columns at v = cv, rows at u = cu
  explicit SidePoints(const Patch& patch) : P(patch) {}
  void at(double u, double v, double* position, double* cross) {
    double bu[4], du[4], bv[4], dv[4];
    if (v != cv && u != cu) {  // contract along the direction shared with the previous point
      if (u == lastU) basis(u, bu, du), P.rows(bu, du, R, F), cu = u;
      else basis(v, bv, dv), P.columns(bv, dv, C, E), cv = v;
    }
    lastU = u;
    if (v == cv) {
      basis(u, bu, du);
      Patch::point(C, E, bu, du, position, cross);
    } else {
      basis(v, bv, dv);
      Patch::pointFromRows(R, F, bv, dv, position, cross);
    }
  }
};

// du x dv made unit in place (0 where it is 0); returns its length. (One test for the three
// divisions, so that the compiler may pair them: each is correctly rounded either way.)
inline double unit(double* c) {
  const double l = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
  if (l > 0) {
    c[0] /= l, c[1] /= l, c[2] /= l;
  } else {
    c[0] = c[1] = c[2] = 0.0;
  }
  return l;
}

// A point whose du x dv is at most `threshold` long: its index and that length.
struct ShortCross {
  int32_t point;
  double length;
};

// Positions and unit normals (#P by 3 each, allocated here) of the pattern's points (at
// q.uvOf): on regular quad faces from the face's patch (patchPoints), the others through
// evaluate() on the shared base level, or evaluateWith for Bfr (otherPoints). The two are meant
// to run side by side (the evaluator's serial set-up overlaps the patch points' parallel work);
// each writes its own points, so the result does not depend on the schedule. The normals are
// made unit as they are written (while in cache); the points whose du x dv is at most
// `threshold` long are listed (finish(): in point order) for the caller's test of degenerate
// tangents.
struct PatternEvaluation {
  Backend backend;
  const Mesh& cage;
  const subdiv::Options& options;
  const EvaluationBase* base;  // (our backend)
  const QuadGrids& q;
  const QuadPatches& patches;
  std::vector<double>& positions;
  Buffer& normals;
  double threshold;
  core::Progress* progress = core::currentProgress();
  std::vector<int32_t> others;  // the points not on a patch, in order
  std::vector<int32_t> otherFaces;  // theirs
  Evaluation ev;                // theirs
  tbb::enumerable_thread_specific<std::vector<ShortCross>> shortLists;  // a list per thread
  // big: max(1, the largest |coordinate|), taken as the points are written (max is exact, so
  // the order of combination does not matter)
  tbb::combinable<double> largest{[] { return 1.0; }};

  PatternEvaluation(Backend b, const Mesh& c, const subdiv::Options& o, const EvaluationBase* base0,
                    const QuadGrids& grids, const QuadPatches& p, std::vector<double>& pos,
                    Buffer& nor, double t)
      : backend(b), cage(c), options(o), base(base0), q(grids), patches(p), positions(pos),
        normals(nor), threshold(t) {}
  bool onPatch(int32_t f) const { return !patches.regular.empty() && patches.regular[f] && q.start[f] >= 0; }
  void normalise(double* c, int64_t first, int64_t n) {
    for (int64_t k = 0; k < n; ++k)
      if (const double l = unit(c + 3 * k); l <= threshold)
        shortLists.local().push_back({static_cast<int32_t>(first + k), l});
  }
  void keep(const double* p, int64_t n) {
    // one running max per coordinate: three independent chains (named, so that they stay in
    // registers: as an array they went through memory, a fifth of the patch points' time)
    double m0 = 1.0, m1 = 1.0, m2 = 1.0;
    for (int64_t k = 0; k < n; ++k, p += 3)
      m0 = std::max(m0, std::abs(p[0])), m1 = std::max(m1, std::abs(p[1])), m2 = std::max(m2, std::abs(p[2]));
    double& all = largest.local();
    all = std::max({all, m0, m1, m2});
  }
  int64_t numPoints() const { return q.numPoints(); }

  // Which points are not on a patch; counts the patch points for progress= as evaluate()'s are.
  void listOthers() {
    const int32_t nf = cage.numFaces();
    others.clear(), otherFaces.clear();
    for (int32_t f = 0; f < nf; ++f)
      if (!onPatch(f))
        for (int64_t k = q.begin[f]; k < q.begin[f + 1]; ++k)
          others.push_back(static_cast<int32_t>(k)), otherFaces.push_back(f);
    if (progress) progress->addTotal(numPoints() - static_cast<int64_t>(others.size()));
  }
  // The progress is made current in both tasks (either may run on a worker thread); Ctrl-C is
  // polled per block.
  void otherPoints() {
    const int64_t no = static_cast<int64_t>(others.size());
    if (!no) return;
    core::ProgressScope scope(progress);
    std::vector<double> uv(2 * no);
    for (int64_t k = 0; k < no; ++k) q.uvOf(otherFaces[k], others[k], &uv[2 * k]);
    const int32_t* faces = otherFaces.data();
    ev = base ? evaluate(*base, cage, options, faces, uv.data(), no, 1)
              : evaluateWith(backend, cage, options, faces, uv.data(), no, 1);
  }
  void patchPoints() {
    core::ProgressScope scope(progress);
    const int64_t np = numPoints();
    const int32_t nf = cage.numFaces();
    if (positions.size() != 3 * static_cast<size_t>(np)) resizeUninitialised(positions, 3 * static_cast<size_t>(np));
    resizeLarge(normals, 3 * static_cast<size_t>(np));
    const int32_t maxRate = std::max(1, *std::max_element(q.rate.begin(), q.rate.end()));
    // about 2,048 points per task, as evaluate()'s pass 1 (so that even a small
    // tessellation's points, the bulk of its work, are shared by the threads)
    tbb::parallel_for(tbb::blocked_range<int32_t>(0, nf, std::max(1, 2048 / (maxRate * maxRate))),
                      [&](const auto& r) {
      core::pollInterrupt();
      int64_t done = 0;
      for (int32_t f = r.begin(); f < r.end(); ++f) {
        if (!onPatch(f)) continue;
        double* P3 = positions.data();
        double* N3 = normals.data();
        const Patch P(patches.grids[f]);
        SidePoints S(P);
        for (int64_t k = q.begin[f]; k < q.start[f]; ++k)  // its corners' and edges' points
          S.at(q.uv[2 * k], q.uv[2 * k + 1], P3 + 3 * k, N3 + 3 * k);
        P.interior(q.rate[f], P3 + 3 * q.start[f], N3 + 3 * q.start[f]);
        keep(P3 + 3 * q.begin[f], q.begin[f + 1] - q.begin[f]);
        normalise(N3 + 3 * q.begin[f], q.begin[f], q.begin[f + 1] - q.begin[f]);
        done += q.begin[f + 1] - q.begin[f];
      }
      if (progress) progress->advance(done);
    });
  }
  // The others' results into place (after both); big and the short crosses, in point order.
  void finish(double& big, std::vector<ShortCross>& shortCrosses) {
    const int64_t no = static_cast<int64_t>(others.size());
    if (no)
      tbb::parallel_for(tbb::blocked_range<int64_t>(0, no, 16384), [&](const auto& r) {
        for (int64_t k = r.begin(); k < r.end(); ++k) {
          const size_t i = static_cast<size_t>(others[k]);
          const glm::dvec3 n = glm::cross(glm::dvec3(ev.du[3 * k], ev.du[3 * k + 1], ev.du[3 * k + 2]),
                                          glm::dvec3(ev.dv[3 * k], ev.dv[3 * k + 1], ev.dv[3 * k + 2]));
          for (int c = 0; c < 3; ++c) positions[3 * i + c] = ev.positions[3 * k + c], normals[3 * i + c] = n[c];
          normalise(&normals[3 * i], static_cast<int64_t>(i), 1);
        }
        keep(ev.positions.data() + 3 * r.begin(), static_cast<int64_t>(r.size()));
      });
    big = largest.combine([](double a, double b) { return std::max(a, b); });
    shortCrosses.clear();
    for (const auto& list : shortLists) shortCrosses.insert(shortCrosses.end(), list.begin(), list.end());
    std::sort(shortCrosses.begin(), shortCrosses.end(),
              [](const ShortCross& a, const ShortCross& b) { return a.point < b.point; });
  }
  // All of it, the two parts side by side.
  void run(double& big, std::vector<ShortCross>& shortCrosses) {
    listOthers();
    tbb::parallel_invoke([&] { otherPoints(); }, [&] { patchPoints(); });
    finish(big, shortCrosses);
  }
};

// Our backend's base level, built once and shared with evaluate() for the other points (the
// schemes evaluate() takes), and the cage's regular patches (Catmull-Clark).
void findPatches(const Mesh& cage, const subdiv::Options& options, EvaluationBasePtr& base,
                 QuadPatches& patches) {
  if (options.scheme == subdiv::Scheme::Bilinear) return;  // (evaluate() refuses it)
  base = prepareEvaluationBase(cage, options);
  if (options.scheme != subdiv::Scheme::CatmullClark) return;
  const int32_t nf = cage.numFaces();
  patches.grids.resize(static_cast<size_t>(nf));
  patches.regular.resize(static_cast<size_t>(nf));
  tbb::parallel_for(tbb::blocked_range<int32_t>(0, nf, 1024), [&](const tbb::blocked_range<int32_t>& r) {
    for (int32_t f = r.begin(); f < r.end(); ++f)
      patches.regular[f] = regularQuadPatch(*base, f, patches.grids[f]);
  });
}

Tessellation tessellateInFrame(const Mesh& cage, const subdiv::Options& options, const int32_t* rates,
                               int rate, Backend backend) {
  std::vector<int32_t> first;
  QuadGrids grids;
  TessellationPattern pat;
  QuadPatches patches;
  EvaluationBasePtr base;
  GridEdges gridEdges;
  Buffer normals;
  std::vector<double> pts;
  // Degenerate tangents: |du x dv| <= 1e-14 big^2, big = max(1, the largest |coordinate| of the
  // points). On a B-spline patch the coordinates are at most 3 times the cage's largest
  // (convex combinations of control points, a phantom point 2a - b at most 3 times as far
  // out): with that bound (and a margin) the evaluation lists the candidates as it makes the
  // normals unit, and the test below picks the degenerate ones among them. Where the bound
  // fails (not proven for every patch Bfr builds), the evaluation runs again listing every
  // point.
  double cageBig = 1;
  for (const double x : cage.points()) cageBig = std::max(cageBig, std::abs(x));
  const double bound = 4 * cageBig;
  PatternEvaluation eval(backend, cage, options, nullptr, grids, patches, pts, normals,
                         1e-14 * bound * bound);
  // The mesh's offsets and zero sharpness (all quads, edges by formula), made while the points
  // are evaluated.
  std::vector<int32_t> offsets;
  std::optional<Smooth> zero;
  core::Progress* progress = core::currentProgress();
  {
    // Three stages overlap: (1) the pattern's points || the base level and its regular patches;
    // then, once both are there, (2) the other points' evaluation (mostly serial: set up first)
    // || the patch points || the pattern's polygons (the rest of buildPattern).
    tbb::task_group tasks;
    tasks.run([&] {
      if (backend == Backend::Lisse) findPatches(cage, options, base, patches);
    });
    const std::function<void(int64_t)> pointsPlaced = [&](int64_t polygons) {
      tasks.wait();
      eval.base = base.get();
      eval.listOthers();
      tasks.run([&] {
        eval.otherPoints();
      });
      tasks.run([&] {
        eval.patchPoints();
      });
      if (gridEdges.used)
        tasks.run([&, polygons] {
          resizeUninitialised(offsets, static_cast<size_t>(polygons) + 1);
          tbb::parallel_for(tbb::blocked_range<size_t>(0, offsets.size(), 65536), [&](const auto& r) {
            for (size_t k = r.begin(); k < r.end(); ++k) offsets[k] = static_cast<int32_t>(4 * k);
          });
          zero.emplace(static_cast<size_t>(gridEdges.base[cage.numFaces()]), grids.numPoints(),
                       static_cast<size_t>(polygons));
        });
    };
    {
      core::ProgressScope scope(progress);
      pat = buildPattern(cage, options, rates, rate, false, &first, &grids, &gridEdges, &pointsPlaced);
    }
    tasks.wait();
  }
  double big;
  std::vector<ShortCross> candidates;
  eval.finish(big, candidates);
  if (big > bound) {
    PatternEvaluation again(backend, cage, options, base.get(), grids, patches, pts, normals,
                            std::numeric_limits<double>::infinity());
    again.run(big, candidates);
  }
  const double scale = big * big;
  std::vector<int32_t> bad;
  for (const ShortCross& s : candidates)
    if (s.length <= 1e-14 * scale) bad.push_back(s.point);
  // Degenerate tangents: the normal from 1e-7 of the way towards the (sub-)face's centre;
  // none on a face whose limit is one point (its normal stays zero).
  if (!bad.empty()) {
    const std::vector<uint8_t> constant = pointLimitFaces(cage);
    bad.erase(std::remove_if(bad.begin(), bad.end(),
                             [&](int32_t i) { return constant[grids.faceOf(i)] != 0; }),
              bad.end());
  }
  if (!bad.empty()) {
    std::vector<int32_t> f(bad.size());
    std::vector<double> uv(2 * bad.size());
    for (size_t k = 0; k < bad.size(); ++k) {
      const int32_t i = bad[k];
      f[k] = grids.faceOf(i);
      double at[2];
      grids.uvOf(f[k], i, at);
      const double u = at[0], v = at[1];
      double cu, cv;
      if (options.scheme == subdiv::Scheme::Loop) cu = cv = 1.0 / 3.0;
      else if (cage.faceSizes()[f[k]] == 4) cu = cv = 0.5;
      else cu = std::floor(u) + 0.25, cv = std::floor(v) + 0.25;
      uv[2 * k] = u + 1e-7 * (cu - u), uv[2 * k + 1] = v + 1e-7 * (cv - v);
    }
    const int64_t nb = static_cast<int64_t>(f.size());
    Evaluation in = base ? evaluate(*base, cage, options, f.data(), uv.data(), nb, 1)
                         : evaluateWith(backend, cage, options, f.data(), uv.data(), nb, 1);
    for (size_t k = 0; k < bad.size(); ++k) {
      double* c = &normals[3 * static_cast<size_t>(bad[k])];
      const glm::dvec3 n = glm::cross(glm::dvec3(in.du[3 * k], in.du[3 * k + 1], in.du[3 * k + 2]),
                                      glm::dvec3(in.dv[3 * k], in.dv[3 * k + 1], in.dv[3 * k + 2]));
      for (int c3 = 0; c3 < 3; ++c3) c[c3] = n[c3];
      unit(c);
    }
  }
  Tessellation result;
  if (gridEdges.used) {  // all quads, edges numbered already
    result.mesh = Mesh::fromTrusted(std::move(pts), std::move(pat.polySizes), std::move(offsets),
                                    std::move(pat.polyVertices), std::move(gridEdges.edgeVerts),
                                    std::move(first), std::move(zero->edges),
                                    std::move(zero->vertices), std::move(zero->holes));
  } else {
    result.mesh = polygonMesh(std::move(pts), std::move(pat.polySizes), std::move(pat.polyVertices),
                              std::move(first));
  }
  result.normals = std::move(normals);
  return result;
}

}  // namespace

Tessellation tessellate(const Mesh& cage, const subdiv::Options& options, const int32_t* rates,
                        int rate, Backend backend) {
  return detail::inUnitFrame(cage, [&](const Mesh& c) { return tessellateInFrame(c, options, rates, rate, backend); });
}

}  // namespace lisse::limit

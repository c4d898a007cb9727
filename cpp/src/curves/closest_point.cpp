// Closest points: seeds from the local minima of a dense sampling, then safeguarded Newton.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "lisse/core/interrupt.hpp"
#include "lisse/core/memory.hpp"
#include "core/huge_pages.hpp"
#include "bezier_detail.hpp"
#include "closest_point_bound.hpp"
#include "lisse/curves/bspline.hpp"
#include "lisse/curves/geometry.hpp"
#include "lisse/curves/normalise.hpp"
#include "lisse/curves/knots.hpp"
#include "parallel.hpp"
#include "piece_evaluator.hpp"

namespace lisse::curves {
namespace {

using detail::PieceEvaluator;

double squaredDistance(const double* a, const double* b, int d) {
  double s = 0.0;
  for (int c = 0; c < d; ++c) s += (a[c] - b[c]) * (a[c] - b[c]);
  return s;
}

/// Safeguarded Newton on C'(t).(C(t) - q) = 0 from t (E: CurveEvaluator or PieceEvaluator).
/// kDim > 0: the dimension, known at compile time (it is d). distance2, when given, receives
/// the squared distance from q to the curve at the returned parameter; foot, when given, the
/// point and the first derivative there (2 by d).
template <int kDim = 0, class E>
double footFrom(E& e, int dimension, double lo, double hi, const double* q, double t,
                int iterations, double* distance2 = nullptr, double* foot = nullptr) {
  const int d = kDim > 0 ? kDim : dimension;
  const double range = hi - lo;
  // Scratch on the stack for the usual dimensions (this runs once per query and seed).
  constexpr int kStack = 4;
  double stackD[3 * kStack], stackDn[3 * kStack];
  std::vector<double> heapD, heapDn;
  double *D = stackD, *Dn = stackDn;
  if (d > kStack) {
    heapD.resize(3 * static_cast<size_t>(d)), heapDn.resize(3 * static_cast<size_t>(d));
    D = heapD.data(), Dn = heapDn.data();
  }
  e.derivatives(t, 2, D);
  double best = squaredDistance(D, q, d);
  // The nearest point visited: where the iteration cannot settle (a minimum at a corner of a
  // curve that is only C0 there, steps shortened into a worse place) it is the answer.
  double keptT = t, kept = best;
  for (int it = 0; it < iterations; ++it) {
    double f = 0.0, fp = 0.0;
    for (int k = 0; k < d; ++k) {
      const double r = D[k] - q[k];
      f += D[d + k] * r;
      fp += D[2 * d + k] * r + D[d + k] * D[d + k];
    }
    const double step = fp > 0 ? f / fp : (f > 0 ? 1e-3 : (f < 0 ? -1e-3 : 0.0)) * range;
    const double tn = std::clamp(t - step, lo, hi);
    if (tn == t) break;
    e.derivatives(tn, 2, Dn);
    const double dn = squaredDistance(Dn, q, d);
    // Newton converges quadratically: a step below 1e-12 of the domain lands on the foot point
    // to rounding, and is taken even if the distance (flat there: it changes by the square of
    // the step) rounds the other way.
    const bool settled = std::abs(tn - t) <= 1e-12 * range;
    if (dn <= best || settled) {
      t = tn;
      best = dn;
      std::swap(D, Dn);
      if (settled) break;
    } else {  // a step that increased the distance is shortened and retried
      t = std::clamp(t - step / 4, lo, hi);
      e.derivatives(t, 2, D);
      best = squaredDistance(D, q, d);
    }
    if (best < kept) kept = best, keptT = t;
  }
  // (a settled step may round a hair farther than the point before it, and is the better foot)
  if (best > kept * (1 + 1e-9)) {
    best = kept, t = keptT;
    if (foot) e.derivatives(t, 2, D);
  }
  if (distance2) *distance2 = best;  // best is always the distance at t
  if (foot) std::copy(D, D + 2 * d, foot);  // the point and the tangent at t
  return t;
}

/// The homogeneous Bézier points h (n+1 by dh) restricted to [u0, u1] of [0, 1] (two de
/// Casteljau splits), written over h.
void restrict(double* h, int n, int dh, double u0, double u1) {
  // (the table of a long spline restricts millions of times: the left part on the stack for the
  // usual degrees and dimensions)
  constexpr int kStack = 64;
  double stackLeft[kStack];
  thread_local std::vector<double> heapLeft;
  double* left = stackLeft;
  if ((n + 1) * dh > kStack) heapLeft.resize(static_cast<size_t>(n + 1) * dh), left = heapLeft.data();
  auto split = [&](double u, bool keepLeft) {
    // after the triangle, h[i] is the left part's point i when keepLeft (the top of column i),
    // else the right part's point i (the bottom of column n - i)
    for (int c = 0; c < dh; ++c) left[c] = h[c];
    for (int m = 1; m <= n; ++m) {
      for (int i = 0; i + m <= n; ++i)
        for (int c = 0; c < dh; ++c) h[i * dh + c] = (1 - u) * h[i * dh + c] + u * h[(i + 1) * dh + c];
      for (int c = 0; c < dh; ++c) left[m * dh + c] = h[c];
    }
    // h[i] now holds the right part's point i (the last entries of each level)
    if (keepLeft) std::copy(left, left + (n + 1) * dh, h);
  };
  if (u1 < 1) split(u1, true);
  if (u0 > 0) split(u0 / u1, false);
}

/// The curve sampled for closest-point queries: samplesPerPiece + 1 samples per Bézier piece
/// (piece i holds samples i*S .. i*S + S, its end shared with the next piece), each piece cut
/// into up to four runs of consecutive samples. Each run has the box of the Bézier control
/// points of the curve between its end samples (the convex hull property, which holds for
/// positive weights too: no point of the run is nearer than its box); a piece's box is the union
/// of its runs'. Boxes are kept as centre and half-width per coordinate, in groups of four, so
/// that a query measures four boxes per vector step without a branch.
struct SampleTable {
  int d = 0;
  size_t pieces = 0, S = 0, count = 0, runs = 0, groups = 0;  // groups: pieces rounded up to 4
  std::vector<double> ts, ps;                                  // count, count by d
  std::vector<double> deviation;  // count - 1: the curve between samples j and j+1 is within
                                  // deviation[j] of the segment between them
  std::vector<double> reach;      // count: the curve between the neighbours of sample i is within
                                  // reach[i] of it
  std::vector<size_t> runStart;                                // runs + 1 sample offsets in a piece
  std::vector<double> pieceC, pieceH;  // coordinate k of piece i at k * groups + i
  std::vector<double> runC, runH;      // coordinate k of run m of piece i at (i * d + k) * 4 + m
};

/// Centre and half-width of [lo, hi], the half-width widened by a few ulps of the coordinates so
/// that the rounded distance to the box never exceeds the true distance to the run.
void storeInterval(double lo, double hi, double& centre, double& half) {
  centre = 0.5 * (lo + hi);
  half = 0.5 * (hi - lo) + 4 * 2.220446049250313e-16 * std::max(std::abs(lo), std::abs(hi));
}

SampleTable sampleCurve(const Curve& c, size_t S, const PieceEvaluator& pe) {
  SampleTable tab;
  const int d = tab.d = c.dim;
  const std::vector<double> br = c.breaks();
  const size_t pieces = tab.pieces = br.size() - 1;
  tab.S = S;
  const size_t count = tab.count = pieces * S + 1;
  // (a long spline's table is read at random by each query: its stores offered huge pages)
  core::resizeLarge(tab.ts, count);
  core::resizeLarge(tab.ps, count * d);
  for (size_t i = 0; i < pieces; ++i)
    for (size_t k = 0; k < S; ++k) tab.ts[i * S + k] = br[i] + (br[i + 1] - br[i]) * double(k) / S;
  tab.ts[count - 1] = br.back();
  // (the table of a long spline takes a while: its passes are parallel, each entry computed on
  // its own, so the table does not depend on the thread count)
  detail::parallelChunks(count, [&](size_t b, size_t e) {
    CurveEvaluator ev(c);
    for (size_t i = b; i < e; ++i) {
      if ((i & 0xffff) == 0) core::pollInterrupt();
      ev.point(tab.ts[i], &tab.ps[i * d]);
    }
  });
  // Each sample interval's deviation from its chord: the largest distance of the Bézier control
  // points of the curve over the interval from the segment between its end samples. The curve
  // there lies in their convex hull, so within that distance of the segment.
  const int n = c.degree, dh = c.homogeneousDim();
  // The pieces' Bézier points as the evaluator has them (a Bézier curve's as toBezier gives them:
  // the evaluator holds its own, which may differ from them in the last bit)
  const std::vector<Curve> bz = c.isBezier() ? toBezier(c) : std::vector<Curve>{};
  const std::vector<double> single = c.isBezier() ? bz[0].homogeneous() : std::vector<double>{};
  auto bezier = [&](size_t i) { return c.isBezier() ? single.data() : pe.bezier(i); };
  core::assignLarge(tab.deviation, count - 1, 0.0);
  detail::parallelChunks(pieces, [&](size_t b, size_t e) {
    std::vector<double> h, P(static_cast<size_t>(n + 1) * d);
    for (size_t i = b; i < e; ++i) {
      if ((i & 1023) == 0) core::pollInterrupt();
      const double* h0 = bezier(i);
      for (size_t k = 0; k < S; ++k) {
        h.assign(h0, h0 + (n + 1) * dh);
        restrict(h.data(), n, dh, double(k) / S, double(k + 1) / S);
        detail::project(h.data(), n + 1, dh, dh > d, P.data());
        const size_t j = i * S + k;
        double worst = 0.0;
        for (int m = 0; m <= n; ++m)
          worst = std::max(worst, detail::segmentDistance2(&P[m * d], &tab.ps[j * d], &tab.ps[(j + 1) * d], d));
        tab.deviation[j] = std::sqrt(worst);
      }
    }
  });
  // So every point of the curve between a sample's neighbours is within `reach` of the sample.
  core::assignLarge(tab.reach, count, 0.0);
  for (size_t j = 0; j + 1 < count; ++j) {
    const double r = std::sqrt(squaredDistance(&tab.ps[j * d], &tab.ps[(j + 1) * d], d)) + tab.deviation[j];
    tab.reach[j] = std::max(tab.reach[j], r);
    tab.reach[j + 1] = r;
  }
  const size_t runs = tab.runs = std::min<size_t>(4, S);
  tab.runStart.resize(runs + 1);
  for (size_t m = 0; m <= runs; ++m) tab.runStart[m] = m * S / runs;
  const size_t groups = tab.groups = (pieces + 3) / 4 * 4;
  // Padding boxes (the pieces past the last, the runs past `runs`) lie infinitely far away.
  core::assignLarge(tab.pieceC, groups * d, 0.0), core::assignLarge(tab.pieceH, groups * d, -1e300);
  core::assignLarge(tab.runC, pieces * d * 4, 0.0), core::assignLarge(tab.runH, pieces * d * 4, -1e300);
  detail::parallelChunks(pieces, [&](size_t b, size_t e) {
    std::vector<double> h, pieceLo(d), pieceHi(d);
    for (size_t i = b; i < e; ++i) {
      if ((i & 1023) == 0) core::pollInterrupt();
      const double* h0 = bezier(i);
      std::fill(pieceLo.begin(), pieceLo.end(), INFINITY);
      std::fill(pieceHi.begin(), pieceHi.end(), -INFINITY);
      for (size_t m = 0; m < runs; ++m) {
        h.assign(h0, h0 + (n + 1) * dh);
        restrict(h.data(), n, dh, double(tab.runStart[m]) / S, double(tab.runStart[m + 1]) / S);
        for (int k = 0; k < d; ++k) {
          double lo = INFINITY, hi = -INFINITY;
          for (int j = 0; j <= n; ++j) {
            const double x = dh > d ? h[j * dh + k] / h[j * dh + d] : h[j * dh + k];
            lo = std::min(lo, x), hi = std::max(hi, x);
          }
          storeInterval(lo, hi, tab.runC[(i * d + k) * 4 + m], tab.runH[(i * d + k) * 4 + m]);
          pieceLo[k] = std::min(pieceLo[k], lo), pieceHi[k] = std::max(pieceHi[k], hi);
        }
      }
      for (int k = 0; k < d; ++k) storeInterval(pieceLo[k], pieceHi[k], tab.pieceC[k * groups + i], tab.pieceH[k * groups + i]);
    }
  });
  return tab;
}

/// Squared distances from x to n boxes (n a multiple of 4; coordinate k of box r at C[k * stride
/// + r], H likewise): out n. Written in groups of four with fixed trip counts so that the
/// compiler vectorises it at -O2; max(y, 0) as (y + |y|) / 2 keeps it branch-free.
template <int kDim>
void boxDistances(const double* __restrict C, const double* __restrict H, size_t stride, int dimension,
                  const double* __restrict x, size_t n, double* __restrict out) {
  const int d = kDim > 0 ? kDim : dimension;
  for (size_t b = 0; b < n; b += 4)
    for (int l = 0; l < 4; ++l) out[b + l] = 0.0;
  for (int k = 0; k < d; ++k) {
    const double xk = x[k], *c = C + k * stride, *h = H + k * stride;
    for (size_t b = 0; b < n; b += 4)
      for (int l = 0; l < 4; ++l) {
        const double y = std::abs(xk - c[b + l]) - h[b + l];
        const double g = 0.5 * (y + std::abs(y));
        out[b + l] += g * g;
      }
  }
}

/// Sorts v ascending: insertion sort for the few entries a query usually has (std::sort's
/// set-up costs more than the sort there), std::sort beyond.
template <class T>
void sortSmall(std::vector<T>& v) {
  if (v.size() > 24) return std::sort(v.begin(), v.end());
  for (size_t i = 1; i < v.size(); ++i) {
    const T x = v[i];
    size_t j = i;
    for (; j > 0 && x < v[j - 1]; --j) v[j] = v[j - 1];
    v[j] = x;
  }
}

/// The index of the smallest of v[0 .. n) (the first of equals), the minimum kept in a register
/// (std::min_element re-reads it through the index, a dependency chain through memory).
size_t nearestBox(const double* v, size_t n) {
  size_t at = 0;
  double m = v[0];
  for (size_t i = 1; i < n; ++i)
    if (v[i] < m) m = v[i], at = i;
  return at;
}

/// Curves of fewer pieces, or fewer queries, are scanned: the tree costs about as much to make
/// as 150 scans, and a query on a curve of a few hundred pieces takes as long either way
/// (measured on random cubics; the benchmark's curves have 57 pieces).
constexpr size_t kTreeMinPieces = 400, kTreeMinQueries = 256;

/// Queries per parallel block: one query costs microseconds on a short curve and milliseconds
/// beside a long tangled one (where a block of the evaluators' 16,384 left one thread with all
/// of 3,000 queries); a block's scratch is made once per block.
constexpr size_t kQueryGrain = 32;

/// The runs of a long curve in a bounding-volume hierarchy, for queries that would otherwise
/// measure every piece's box. A tangled curve has thousands of piece boxes about every point,
/// so the leaves hold runs (a quarter piece), not pieces: consecutive runs in the Morton order
/// of their boxes' centres, kLeaf to a leaf, the leaves paired up level by level (an odd last
/// node carried up). A query's reads are what it waits for (the tree is far larger than the
/// caches): each node is one record, a node's two children are next to each other, a leaf's
/// runs are one block, and a run's samples are consecutive in the table.
struct RunTree {
  static constexpr int kLeaf = 8;
  /// node j at j * (2d + 1): its box's centres and half-widths, then the number of its first
  /// child (the second follows it) or, for a leaf, -1 - the leaf's number
  std::vector<double> nodes;
  size_t root = 0;
  /// leaf j at j * (2d + 2) * kLeaf: its runs' box centres (coordinate k of slot l at
  /// k * kLeaf + l) and half-widths, then each run's sample count (0: padding, at the end) and
  /// first sample
  std::vector<double> leaves;
};

/// Bytes a RunTree of the table takes, with the Morton order while it is made (about).
double runTreeBytes(const SampleTable& tab) {
  const double runs = double(tab.pieces * tab.runs), d = tab.d;
  return 8.0 * (runs * (2 * d + 2) + 2 * runs / RunTree::kLeaf * (4 * d + 1)) + 24.0 * runs;
}

/// x's low bits spread out to every `dims`-th bit (1 to 3 dimensions).
uint64_t spreadBits(uint64_t x, int dims) {
  if (dims == 1) return x;
  if (dims == 2) {
    x &= 0xffffffffull;
    x = (x | x << 16) & 0x0000ffff0000ffffull, x = (x | x << 8) & 0x00ff00ff00ff00ffull;
    x = (x | x << 4) & 0x0f0f0f0f0f0f0f0full, x = (x | x << 2) & 0x3333333333333333ull;
    return (x | x << 1) & 0x5555555555555555ull;
  }
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffull, x = (x | x << 16) & 0x1f0000ff0000ffull;
  x = (x | x << 8) & 0x100f00f00f00f00full, x = (x | x << 4) & 0x10c30c30c30c30c3ull;
  return (x | x << 2) & 0x1249249249249249ull;
}

RunTree buildRunTree(const SampleTable& tab) {
  RunTree tree;
  const int d = tab.d, dims = std::min(d, 3);  // (beyond three, the order of the first three)
  const size_t R = tab.pieces * tab.runs, L = RunTree::kLeaf, leafSize = (2 * d + 2) * L;
  auto runC = [&](size_t r, int k) { return tab.runC[(r / tab.runs * d + k) * 4 + r % tab.runs]; };
  auto runH = [&](size_t r, int k) { return tab.runH[(r / tab.runs * d + k) * 4 + r % tab.runs]; };
  // The runs in the Morton order of their centres (ties by index: one order for every build).
  std::vector<double> lo(d, INFINITY), hi(d, -INFINITY);
  for (size_t r = 0; r < R; ++r)
    for (int k = 0; k < dims; ++k) lo[k] = std::min(lo[k], runC(r, k)), hi[k] = std::max(hi[k], runC(r, k));
  const double cells = std::ldexp(1.0, dims == 1 ? 62 : dims == 2 ? 32 : 21) - 1;
  std::vector<std::pair<uint64_t, uint32_t>> order(R);
  for (size_t r = 0; r < R; ++r) {
    if ((r & 0xffff) == 0) core::pollInterrupt();
    uint64_t code = 0;
    for (int k = 0; k < dims; ++k) {
      const double f = hi[k] > lo[k] ? (runC(r, k) - lo[k]) / (hi[k] - lo[k]) : 0.0;
      code |= spreadBits(static_cast<uint64_t>(std::clamp(f, 0.0, 1.0) * cells), dims) << k;
    }
    order[r] = {code, static_cast<uint32_t>(r)};
  }
  std::sort(order.begin(), order.end());
  // The leaves, filled in the runs' order (the table's reads in tree order would each miss the
  // caches), padding boxes infinitely far away.
  const size_t leaves = (R + L - 1) / L;
  std::vector<uint32_t> slot(R);  // each run's place in the tree order
  for (size_t p = 0; p < R; ++p) slot[order[p].second] = static_cast<uint32_t>(p);
  std::vector<std::pair<uint64_t, uint32_t>>().swap(order);
  core::assignLarge(tree.leaves, leaves * leafSize, 0.0);
  for (size_t j = 0; j < leaves; ++j) std::fill_n(&tree.leaves[j * leafSize + d * L], d * L, -1e300);
  std::vector<double> tag(leaves);  // each node's: see RunTree::nodes
  std::vector<double> boxLo(leaves * d, INFINITY), boxHi(leaves * d, -INFINITY);  // before widening
  for (size_t j = 0; j < leaves; ++j) tag[j] = -1.0 - double(j);
  for (size_t r = 0; r < R; ++r) {
    if ((r & 0xffff) == 0) core::pollInterrupt();
    const size_t j = slot[r] / L, l = slot[r] % L, m = r % tab.runs;
    double* leaf = &tree.leaves[j * leafSize];
    for (int k = 0; k < d; ++k) {
      const double c = runC(r, k), h = runH(r, k);
      leaf[k * L + l] = c, leaf[(d + k) * L + l] = h;
      boxLo[j * d + k] = std::min(boxLo[j * d + k], c - h), boxHi[j * d + k] = std::max(boxHi[j * d + k], c + h);
    }
    leaf[2 * d * L + l] = double(tab.runStart[m + 1] - tab.runStart[m] + 1);
    leaf[(2 * d + 1) * L + l] = double(r / tab.runs * tab.S + tab.runStart[m]);
  }
  for (size_t begin = 0, end = leaves; end - begin > 1; begin = end, end = tag.size())
    for (size_t j = begin; j < end; j += 2) {
      const size_t other = std::min(j + 1, end - 1);  // (j itself: carried up)
      tag.push_back(other == j ? tag[j] : double(j));
      for (int k = 0; k < d; ++k)
        boxLo.push_back(std::min(boxLo[j * d + k], boxLo[other * d + k])), boxHi.push_back(std::max(boxHi[j * d + k], boxHi[other * d + k]));
    }
  tree.root = tag.size() - 1;
  core::resizeLarge(tree.nodes, tag.size() * (2 * d + 1));
  for (size_t j = 0; j < tag.size(); ++j) {
    double* node = &tree.nodes[j * (2 * d + 1)];
    for (int k = 0; k < d; ++k) storeInterval(boxLo[j * d + k], boxHi[j * d + k], node[k], node[d + k]);
    node[2 * d] = tag[j];
  }
  return tree;
}

}  // namespace

double closestParameterFrom(CurveEvaluator& e, const double* q, double t, int iterations) {
  const Curve& c = e.curve();
  return footFrom(e, c.dim, c.lo(), c.hi(), q, t, iterations);
}

namespace {
ClosestPoints closestPointsInFrame(const Curve& c, const double* q, size_t K, int samplesPerPiece,
                                   int seeds, int iterations);
}  // namespace

ClosestPoints closestPoints(const Curve& original, const double* query, size_t K,
                            int samplesPerPiece, int seeds, int iterations) {
  const int d = original.dim;
  for (size_t i = 0; i < K * d; ++i)
    if (!std::isfinite(query[i])) {
      std::ostringstream s;
      s << "points[" << i / d << "] is not finite";
      throw std::invalid_argument(s.str());
    }
  // In the curve's own frame (normalise.hpp): squared distances of a curve and queries near
  // 1e300, or in denormals, neither overflow nor vanish. A query so far from the curve (over
  // 1e150 times its size) that its squared distance overflows even there is refused.
  const Normalisation frame = normalisationOf({&original});
  const Curve c = normalised(original, frame);
  std::vector<double> q(query, query + K * d);
  toFrame(frame, q.data(), K);
  for (size_t i = 0; i < K * d; ++i)
    if (!(std::abs(q[i]) <= 1e150)) {
      std::ostringstream s;
      s << "points[" << i / d << "] is more than 1e150 times the curve's size away from it: "
        << "its squared distance overflows";
      throw std::invalid_argument(s.str());
    }
  ClosestPoints out = closestPointsInFrame(c, q.data(), K, samplesPerPiece, seeds, iterations);
  for (size_t i = 0; i < out.point.size(); ++i)
    out.point[i] = frame.origin[i % d] + frame.scale * out.point[i];
  for (double& x : out.distance) x *= frame.scale;
  return out;
}

namespace {
ClosestPoints closestPointsInFrame(const Curve& c, const double* q, size_t K, int samplesPerPiece,
                                   int seeds, int iterations) {
  const int d = c.dim;
  if (samplesPerPiece < 1 || samplesPerPiece > 1 << 20)
    throw std::invalid_argument("samples_per_piece must be in [1, 2^20]");
  if (seeds < 1) throw std::invalid_argument("seeds must be >= 1");
  if (iterations < 0 || iterations > 10000)
    throw std::invalid_argument("iterations must be in [0, 10000]");
  const PieceEvaluator evaluator(c);
  const SampleTable tab = sampleCurve(c, static_cast<size_t>(samplesPerPiece), evaluator);
  const size_t pieces = tab.pieces, S = tab.S, count = tab.count, runs = tab.runs;
  const std::vector<double>& ts = tab.ts;
  const std::vector<double>& ps = tab.ps;
  const std::vector<size_t>& runStart = tab.runStart;
  // A long curve's runs in a tree (a query then measures the runs about it, not every piece's
  // box), for enough queries to pay for it and where it fits in the memory limit (else the
  // scan: it needs no more than the table).
  const bool useTree = pieces >= kTreeMinPieces && K >= kTreeMinQueries && pieces * runs < (size_t(1) << 31) &&
                       runTreeBytes(tab) <= 0.5 * double(core::memoryLimit());
  const RunTree tree = useTree ? buildRunTree(tab) : RunTree{};
  ClosestPoints out;
  out.t.resize(K);
  out.point.resize(K * d);
  out.distance.resize(K);
  out.residual.resize(K);
  std::vector<unsigned char> capped(K, 0);  // the queries whose certification hit its bounds
  const std::vector<double> breaks = c.breaks();
  const int n = c.degree, dh = c.homogeneousDim();
  const size_t hSize = static_cast<size_t>(n + 1) * dh;
  const double lo = c.lo(), hi = c.hi();
  // The query loop with the dimension known at compile time for planar and spatial curves (its
  // distance loops then unroll), any other dimension at run time.
  auto queries = [&](auto dimension) {
    constexpr int kDim = decltype(dimension)::value;
    const int d = kDim > 0 ? kDim : c.dim;
    detail::parallelChunks(K, [&](size_t b, size_t e) {
      PieceEvaluator ev = evaluator;
      // (the exhaustive scan's distances to every sample, measured on demand)
      std::vector<double> d2, pieceD2(useTree ? 0 : tab.groups);
      std::vector<size_t> stamp;  // d2[i] is this query's when stamp[i] == k + 1
      if (!useTree) core::resizeLarge(d2, count), core::assignLarge(stamp, count, size_t(0));
      std::vector<double> D(2 * static_cast<size_t>(d)), foot(D.size());
      double runD2[RunTree::kLeaf];
      std::vector<std::pair<double, size_t>> minima;  // (squared distance, sample)
      std::vector<size_t> scanned;                    // the scan's runs whose samples were measured
      // the tree's: the runs whose samples were measured (first sample, count), their distances
      // in turn, the nodes to visit (box distance, node)
      std::vector<std::pair<size_t, size_t>> scannedRuns;
      std::vector<double> scannedBox;  // the boxes' squared distances of either's runs, in turn
      std::vector<double> scannedD2;
      // the certification's: the candidate runs (piece, local u0, u1), the survivors of the
      // first test (bound, index into candidates), the nodes to visit and their points
      struct Node {
        size_t piece;
        double u0, u1;
      };
      std::vector<Node> candidates, nodes;
      std::vector<std::pair<double, size_t>> survivors;
      std::vector<double> nodeH, h(hSize), left(hSize);
      detail::DistanceBound bound(n, d, dh > d);
      std::vector<std::pair<double, size_t>> heap;
      for (size_t k = b; k < e; ++k) {
        if ((k & 15) == 0) core::pollInterrupt();  // a query scans every piece of a long spline
        const double* x = q + k * d;
        auto measure = [&](size_t i) { return squaredDistance(&ps[i * d], x, d); };
        auto dist2 = [&](size_t i) {
          if (stamp[i] != k + 1) d2[i] = measure(i), stamp[i] = k + 1;
          return d2[i];
        };
        // No point of the curve between sample i's neighbours is nearer than this.
        auto basinBound = [&](size_t i) {
          double bound = INFINITY;
          for (size_t j = i > 0 ? i - 1 : 0; j <= i && j + 1 < count; ++j)
            bound = std::min(bound, std::sqrt(detail::segmentDistance2(x, &ps[j * d], &ps[(j + 1) * d], d)) - tab.deviation[j]);
          return bound;
        };
        // The nearest sample so far: every sample is a point of the curve, so no run whose box
        // is farther can hold the closest point.
        double nearest = INFINITY;
        scanned.clear(), scannedRuns.clear(), scannedBox.clear();
        minima.clear();
        if (useTree) {
          // Best first by the boxes' distances: the nearest sample found early prunes the rest.
          // A node is skipped only when its box is farther than the nearest sample by more
          // than rounding; a run's own box, measured as the scan measures it, decides as there.
          const int stride = 2 * d + 1;
          auto nodeD2 = [&](size_t j) {
            const double* box = &tree.nodes[j * stride];
            double s = 0.0;
            for (int i = 0; i < d; ++i) {
              const double y = std::abs(x[i] - box[i]) - box[d + i];
              if (y > 0) s += y * y;
            }
            return s;
          };
          auto beyond = [&](double bound) { return bound > nearest * (1 + 1e-12); };
          auto later = [](const std::pair<double, size_t>& a, const std::pair<double, size_t>& b) { return a > b; };
          constexpr size_t L = RunTree::kLeaf;
          heap.assign(1, {nodeD2(tree.root), tree.root});
          scannedD2.clear();
          while (!heap.empty()) {  // (each node is pushed once, by its parent)
            std::pop_heap(heap.begin(), heap.end(), later);
            const auto [bound, j] = heap.back();
            heap.pop_back();
            if (beyond(bound)) break;
            const double tag = tree.nodes[j * stride + 2 * d];
            if (tag >= 0) {
              for (size_t child = size_t(tag); child <= size_t(tag) + 1; ++child) {
                const double b2 = nodeD2(child);
                if (!beyond(b2)) heap.emplace_back(b2, child), std::push_heap(heap.begin(), heap.end(), later);
              }
              continue;
            }
            const double* leaf = &tree.leaves[size_t(-1.0 - tag) * (2 * d + 2) * L];
            boxDistances<kDim>(leaf, leaf + d * L, L, d, x, L, runD2);
            for (size_t l = 0; l < L && leaf[2 * d * L + l] > 0; ++l) {
              if (!(runD2[l] <= nearest)) continue;
              const size_t n = size_t(leaf[2 * d * L + l]), first = size_t(leaf[(2 * d + 1) * L + l]);
              for (size_t i = first; i < first + n; ++i) {
                scannedD2.push_back(measure(i));
                nearest = std::min(nearest, scannedD2.back());
              }
              scannedRuns.emplace_back(first, n), scannedBox.push_back(runD2[l]);
            }
          }
          // The local minima as the scan finds them below, from the distances just measured.
          // A tangled curve has hundreds about a query; those that no point between their
          // neighbours can make nearer than the nearest sample are left out here (the
          // refinement below skips them: its best is never farther), so that they are not
          // sorted.
          const double reachable = std::sqrt(nearest);
          const double* di2 = scannedD2.data();
          for (const auto& [first, n] : scannedRuns) {
            for (size_t u = 0; u < n; ++u) {
              const size_t i = first + u;
              const double di = di2[u], li = reachable + tab.reach[i];
              if (di > li * li && di > nearest) continue;  // (the nearest: li * li may round below it)
              if ((i == 0 || di <= (u > 0 ? di2[u - 1] : measure(i - 1))) &&
                  (i + 1 == count || di <= (u + 1 < n ? di2[u + 1] : measure(i + 1))) &&
                  (di <= nearest || basinBound(i) <= reachable))
                minima.emplace_back(di, i);
            }
            di2 += n;
          }
        } else {
          auto runsOf = [&](size_t i) {
            boxDistances<kDim>(&tab.runC[i * d * 4], &tab.runH[i * d * 4], 4, d, x, 4, runD2);
          };
          auto scanRun = [&](size_t r, double box) {
            const size_t first = r / runs * S, m = r % runs;
            for (size_t i = first + runStart[m]; i <= first + runStart[m + 1]; ++i) nearest = std::min(nearest, dist2(i));
            scanned.push_back(r), scannedBox.push_back(box);
          };
          boxDistances<kDim>(tab.pieceC.data(), tab.pieceH.data(), tab.groups, d, x, tab.groups, pieceD2.data());
          // The samples of the run whose box is nearest (in the piece whose box is nearest) first:
          // their distance is the first bound that prunes the other runs.
          const size_t a = nearestBox(pieceD2.data(), pieces);
          runsOf(a);
          const size_t firstRun = a * runs + nearestBox(runD2, runs);
          scanRun(firstRun, runD2[firstRun - a * runs]);
          // Then every run whose box is nearer than the nearest sample so far (which shrinks as
          // runs are measured; sorting them by their bounds costs more than it prunes).
          for (size_t i = 0; i < pieces; ++i) {
            if (pieceD2[i] > nearest) continue;
            runsOf(i);
            for (size_t m = 0; m < runs; ++m)
              if (runD2[m] <= nearest && i * runs + m != firstRun) scanRun(i * runs + m, runD2[m]);
          }
          // The local minima of the sampled distance in the measured runs that may lead to a foot
          // point nearer than the nearest sample (the nearest sample is one: its neighbours are
          // measured, or in runs whose boxes are farther). Neighbours outside the measured runs
          // are measured as needed; a sample two runs share is found twice.
          const double reachable = std::sqrt(nearest);
          for (const size_t r : scanned) {
            const size_t first = r / runs * S, m = r % runs;
            for (size_t i = first + runStart[m]; i <= first + runStart[m + 1]; ++i) {
              const double di = d2[i], li = reachable + tab.reach[i];
              if (di > li * li && di > nearest) continue;  // (the nearest sample always: li * li may round below it)
              if ((i == 0 || di <= dist2(i - 1)) && (i + 1 == count || di <= dist2(i + 1))) minima.emplace_back(di, i);
            }
          }
        }
        sortSmall(minima);
        minima.erase(std::unique(minima.begin(), minima.end()), minima.end());
        // The deepest minima refined, each after the first skipped when its basinBound is farther
        // than the best foot point found.
        // Newton starts at the vertex of the parabola through the squared distances at the
        // sample and its neighbours (measured by the minima test): nearer the foot point than
        // the sample, a step saved.
        auto sampleAt = [&](size_t i) { return useTree ? measure(i) : dist2(i); };
        auto startAt = [&](size_t i) {
          if (i == 0 || i + 1 == count) return ts[i];
          const double t0 = ts[i - 1], t1 = ts[i], t2 = ts[i + 1], f0 = sampleAt(i - 1), f1 = sampleAt(i), f2 = sampleAt(i + 1);
          const double a = (t1 - t0) * (f1 - f2), b = (t1 - t2) * (f1 - f0), den = a - b;
          if (!(den < 0)) return t1;  // flat: no vertex
          return std::clamp(t1 - 0.5 * ((t1 - t0) * a - (t1 - t2) * b) / den, t0, t2);
        };
        // The nearest sample is a point of the curve too: the answer where Newton cannot settle
        // nearer (at a corner of a curve that is only C0 there).
        double bestT = ts[minima[0].second], best = minima[0].first;
        bool footFound = false;
        int refined = 0;
        for (const auto& [sampleD2, i] : minima) {
          if (refined == seeds) break;
          if (refined > 0 && basinBound(i) > std::sqrt(best)) continue;
          ++refined;
          double dd;
          ev.expectPiece(std::min(i / S, pieces - 1));
          const double start = startAt(i);
          double t = footFrom<kDim>(ev, d, lo, hi, x, start, iterations, &dd, foot.data());
          // The parabola's vertex assumes the distance is parabolic between the neighbours;
          // where the curve folds back near the query it is not, and Newton from the vertex
          // can end on the other branch, farther than the sample: then from the sample itself.
          if (dd > sampleD2 && start != ts[i])
            t = footFrom<kDim>(ev, d, lo, hi, x, ts[i], iterations, &dd, foot.data());
          // (a foot point is preferred to the sample when they agree to rounding: its residual
          // is the smaller)
          if (dd < best || (!footFound && dd <= best * (1 + 1e-9))) {
            best = dd;
            bestT = t;
            footFound = true;
            std::swap(foot, D);
          }
        }
        // Certified: no point of the curve nearer than the answer by more than tau (see
        // kCertifyTolerance), by branch and bound over the runs that may hold a nearer point
        // (those whose boxes are nearer than the nearest sample: all the others are farther
        // than the answer).
        candidates.clear();
        double beta = -1.0;  // (set below)
        if (useTree) {
          for (const auto& [first, m] : scannedRuns) {
            const size_t piece = first / S, at = first - piece * S;
            candidates.push_back({piece, double(at) / S, double(at + m - 1) / S});
          }
        } else {
          for (const size_t r : scanned)
            candidates.push_back({r / runs, double(runStart[r % runs]) / S, double(runStart[r % runs + 1]) / S});
        }
        auto tOf = [&](const Node& v, double u) {
          const double a = breaks[v.piece], b = breaks[v.piece + 1];
          return a + (b - a) * (v.u0 + (v.u1 - v.u0) * u);
        };
        auto pointsOf = [&](const Node& v, double* out) {
          const double* h0 = evaluator.bezier(v.piece);
          std::copy(h0, h0 + hSize, out);
          restrict(out, n, dh, v.u0, v.u1);
        };
        // beta: the squared distance a nearer point would have; none to look for when <= 0
        auto betaOf = [&]() {
          const double r = std::sqrt(best) - kCertifyTolerance * (1 + std::sqrt(best));
          return r > 0 ? r * r : -1.0;
        };
        // The local parameter of the answer in v (where v's bound is tightest), else -1.
        auto answerIn = [&](const Node& v) {
          const double t0 = tOf(v, 0), t1 = tOf(v, 1);
          return t0 <= bestT && bestT <= t1 && t1 > t0 ? (bestT - t0) / (t1 - t0) : -1.0;
        };
        survivors.clear();
        beta = betaOf();
        const double reach = std::sqrt(std::max(beta, 0.0)) * (1 + 1e-12);  // (rounding up)
        for (size_t j = 0; j < candidates.size() && beta > 0; ++j) {
          if (scannedBox[j] > beta) continue;  // (the box's distance, rounded up, is the bound)
          {
            // the run's sample intervals, each within its deviation of its chord: from the
            // samples just measured (in the caches), where the piece's points are not
            const Node& v = candidates[j];
            const size_t first = v.piece * S + size_t(std::lround(v.u0 * S)), last = v.piece * S + size_t(std::lround(v.u1 * S));
            bool farther = true;  // every interval farther than reach + its deviation
            for (size_t i = first; i < last && farther; ++i) {
              const double r = reach + tab.deviation[i];
              farther = detail::segmentDistance2(x, &ps[i * d], &ps[(i + 1) * d], d) > r * r;
            }
            if (farther) continue;
          }
          pointsOf(candidates[j], h.data());
          bound.set(h.data(), x);
          const double u = answerIn(candidates[j]);
          if (!bound.beyond(beta, u >= 0 ? u : bound.nearestParameter())) survivors.emplace_back(bound.lower(), j);
        }
        sortSmall(survivors);  // the nearest first: what they find prunes the rest
        size_t halvings = 0;
        for (const auto& survivor : survivors) {
          if (capped[k]) break;
          nodes.assign(1, candidates[survivor.second]);
          nodeH.resize(hSize);
          pointsOf(nodes[0], nodeH.data());
          while (!nodes.empty() && (beta = betaOf()) > 0) {
            const Node v = nodes.back();
            nodes.pop_back();
            std::copy(nodeH.end() - hSize, nodeH.end(), h.begin());
            nodeH.resize(nodeH.size() - hSize);
            bound.set(h.data(), x);
            double u = answerIn(v);
            if (bound.beyond(beta, u >= 0 ? u : bound.nearestParameter())) continue;
            // Where the distance is convex in v, Newton inside v from where it comes nearest
            // finds v's nearest point: a nearer point is the new answer, else the bound about
            // it proves v. Elsewhere v is halved (Newton there costs more than it proves).
            const double t0 = tOf(v, 0), t1 = tOf(v, 1);
            // (and the point where v's bound is lowest, a point of the curve: where the minimum
            // is flat, Newton is not tried or settles early, and this lowers the answer as v
            // is halved)
            {
              const double tm = tOf(v, bound.nearestParameter());
              ev.expectPiece(v.piece);
              ev.point(tm, foot.data());
              const double dm = squaredDistance(foot.data(), x, d);
              if (dm < best) best = dm, bestT = tm, footFound = false, beta = betaOf();
              if (!(beta > 0)) break;
            }
            if (bound.convex()) {
              ev.expectPiece(v.piece);
              double dd;
              const double t = footFrom<kDim>(ev, d, t0, t1, x, tOf(v, bound.nearestParameter()), iterations, &dd);
              if (dd < best) best = dd, bestT = t, footFound = false, beta = betaOf();
              if (!(beta > 0)) break;
              u = t1 > t0 ? (t - t0) / (t1 - t0) : 0.0;
              if (bound.beyond(beta, u)) continue;
            }
            // At the parameter's resolution (no double between v's ends), the ends are v's
            // representable points: the nearer one is a candidate, and v is done.
            const double mid = 0.5 * (v.u0 + v.u1);
            if (!(std::nextafter(t0, INFINITY) < t1 && v.u0 < mid && mid < v.u1)) {
              for (const double te : {t0, t1}) {
                ev.point(te, foot.data());
                const double de = squaredDistance(foot.data(), x, d);
                if (de < best) best = de, bestT = te, footFound = false;
              }
              continue;
            }
            if (halvings >= kCertifyHalvings) {
              capped[k] = 1;
              break;
            }
            ++halvings;
            nodeH.resize(nodeH.size() + 2 * hSize);
            double* right = &nodeH[nodeH.size() - 2 * hSize];  // visited second
            detail::halve(h.data(), n + 1, dh, left.data(), right);
            std::copy(left.begin(), left.end(), right + hSize);
            nodes.push_back({v.piece, mid, v.u1});
            nodes.push_back({v.piece, v.u0, mid});
          }
        }
        if (!footFound) ev.derivatives(bestT, 1, D.data());
        double dot = 0.0, n1 = 0.0, n2 = 0.0;
        for (int i = 0; i < d; ++i) {
          const double r = D[i] - x[i];
          out.point[k * d + i] = D[i];
          dot += D[d + i] * r;
          n1 += D[d + i] * D[d + i];
          n2 += r * r;
        }
        const double dist = std::sqrt(n2), denom = std::sqrt(n1) * dist;
        out.t[k] = bestT;
        out.distance[k] = dist;
        out.residual[k] = (bestT <= lo || bestT >= hi || !(denom > 0)) ? 0.0 : std::abs(dot) / denom;
      }
    }, kQueryGrain);
  };
  if (d == 3)
    queries(std::integral_constant<int, 3>{});
  else if (d == 2)
    queries(std::integral_constant<int, 2>{});
  else
    queries(std::integral_constant<int, 0>{});
  for (size_t k = 0; k < K; ++k)
    if (capped[k]) out.uncertified.push_back(k);
  return out;
}
}  // namespace

void polylineDistance(const double* q, size_t K, const double* P, size_t M, int d, double* out) {
  if (M == 0) throw std::invalid_argument("polyline: expected at least one point");
  detail::parallelChunks(K, [&](size_t b, size_t e) {
    for (size_t k = b; k < e; ++k) {
      const double* x = q + k * d;
      double best = squaredDistance(x, P, d);
      for (size_t i = 0; i + 1 < M; ++i) best = std::min(best, detail::segmentDistance2(x, P + i * d, P + (i + 1) * d, d));
      out[k] = std::sqrt(best);
    }
  });
}

}  // namespace lisse::curves

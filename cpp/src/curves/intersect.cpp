// Curve-curve intersection by subdivision + Gauss-Newton, with overlap detection.
#include "lisse/core/interrupt.hpp"
#include "lisse/curves/intersect.hpp"
#include "lisse/curves/normalise.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <unordered_map>

#include <glm/glm.hpp>

#include "bezier_detail.hpp"
#include "piece_evaluator.hpp"
#include "lisse/curves/geometry.hpp"
#include "lisse/curves/knots.hpp"

namespace lisse::curves {
namespace {

/// The Bézier pieces of one curve met in the subdivision, in flat pools that grow by whole
/// pieces (no allocation per piece once they have grown): homogeneous points, projected points,
/// and cached per piece its parameter interval, control-point box and whether it is flat
/// (control points within flatTol of the chord) or straight (within 1 % of it).
struct Pool {
  int n1 = 0, dh = 0, d = 0;
  bool rational = false;
  double flatTol = 0;
  struct Info {
    double t0, t1;
    bool flat, straight;
  };
  std::vector<double> h, proj, box;  // pieces by n1*dh; by n1*d; by 2d (lo, hi)
  std::vector<Info> info;

  Pool() = default;
  Pool(int n1_, int dh_, int d_, bool rational_, double flatTol_)
      : n1(n1_), dh(dh_), d(d_), rational(rational_), flatTol(flatTol_) {
    // Room for the pieces a typical pair of curves meets, so the pools rarely grow.
    constexpr size_t kTypical = 64;
    h.reserve(kTypical * n1 * dh);
    proj.reserve(kTypical * n1 * d);
    box.reserve(kTypical * 2 * d);
    info.reserve(kTypical);
  }

  size_t size() const { return info.size(); }
  size_t hStride() const { return static_cast<size_t>(n1) * dh; }
  size_t pStride() const { return static_cast<size_t>(n1) * d; }
  const double* points(size_t i) const { return &h[i * hStride()]; }
  /// Projected control points of piece i (n1 by d).
  const double* projected(size_t i) const { return &proj[i * pStride()]; }
  double t0(size_t i) const { return info[i].t0; }
  double t1(size_t i) const { return info[i].t1; }
  /// Adds a piece whose homogeneous points are already the last n1*dh values of h.
  size_t describe(double a, double b) {
    const size_t i = size();
    proj.resize(proj.size() + pStride());
    double* P = &proj[i * pStride()];
    detail::project(points(i), n1, dh, rational, P);
    for (int k = 0; k < d; ++k) {
      double lo = P[k], hi = P[k];
      for (int j = 1; j < n1; ++j) lo = std::min(lo, P[j * d + k]), hi = std::max(hi, P[j * d + k]);
      box.push_back(lo);
      box.push_back(hi);
    }
    const double deviation = detail::chordDeviation(P, n1, d);
    double length2 = 0.0;
    for (int k = 0; k < d; ++k) {
      const double c = P[(n1 - 1) * d + k] - P[k];
      length2 += c * c;
    }
    info.push_back({a, b, deviation <= flatTol, deviation <= 1e-2 * std::sqrt(length2)});
    return i;
  }
  size_t add(const double* hp, double a, double b) {
    h.insert(h.end(), hp, hp + hStride());
    return describe(a, b);
  }
  std::pair<size_t, size_t> halve(size_t i) {
    const size_t first = size();
    h.resize(h.size() + 2 * hStride());
    // left and right written straight into their slots (the resize may have moved h)
    detail::halve(&h[i * hStride()], n1, dh, &h[first * hStride()], &h[(first + 1) * hStride()]);
    const double a = info[i].t0, b = info[i].t1, m = (a + b) / 2;
    describe(a, m);
    describe(m, b);
    return {first, first + 1};
  }
  /// Last minus first projected control point of piece i, coordinate k.
  double chord(size_t i, int k) const {
    const double* P = projected(i);
    return P[(n1 - 1) * d + k] - P[k];
  }
  /// Drops the pieces from the n-th on.
  void trim(size_t n) {
    h.resize(n * hStride());
    proj.resize(n * pStride());
    box.resize(n * 2 * d);
    info.resize(n);
  }
};

struct Overlap {
  double s0, s1, t0, t1;
  bool contains(double a0, double a1, double b0, double b1, double m) const {
    const double tl = std::min(t0, t1), th = std::max(t0, t1);
    return a0 >= s0 - m && a1 <= s1 + m && b0 >= tl - m && b1 <= th + m;
  }
};

bool boxesApart(const Pool& A, size_t x, const Pool& B, size_t y, double slack) {
  const double* bx = &A.box[2 * x * A.d];
  const double* by = &B.box[2 * y * B.d];
  for (int k = 0; k < A.d; ++k)
    if (bx[2 * k] > by[2 * k + 1] + slack || by[2 * k] > bx[2 * k + 1] + slack) return true;
  return false;
}

/// Calls report(i, j) for every i < na and j < nb whose closed intervals [loA(i), hiA(i)] and
/// [loB(j), hiB(j)] overlap, by sorting both by their low ends and sweeping: O((na + nb) log +
/// the pairs reported), where testing every i against every j cost na nb (minutes for two
/// splines of 20,000 pieces). Pairs come in no particular order; Ctrl-C is polled.
template <class LoA, class HiA, class LoB, class HiB, class Report>
void sweepIntervals(size_t na, LoA loA, HiA hiA, size_t nb, LoB loB, HiB hiB, Report report) {
  std::vector<size_t> byA(na), byB(nb), liveA, liveB;
  std::iota(byA.begin(), byA.end(), size_t(0));
  std::iota(byB.begin(), byB.end(), size_t(0));
  std::sort(byA.begin(), byA.end(), [&](size_t u, size_t v) { return loA(u) < loA(v); });
  std::sort(byB.begin(), byB.end(), [&](size_t u, size_t v) { return loB(u) < loB(v); });
  // An interval starting at x meets every live one of the other side that ends at x or later;
  // those ending before x end before every later start too and leave.
  auto meet = [](std::vector<size_t>& live, double x, auto hi, auto pair) {
    for (size_t k = 0; k < live.size();)
      if (hi(live[k]) < x) {
        live[k] = live.back();
        live.pop_back();
      } else {
        pair(live[k++]);
      }
  };
  for (size_t a = 0, b = 0, step = 0; a < na || b < nb; ++step) {
    if ((step & 1023) == 0) core::pollInterrupt();
    if (b == nb || (a < na && loA(byA[a]) <= loB(byB[b]))) {
      const size_t i = byA[a++];
      meet(liveB, loA(i), hiB, [&](size_t j) { report(i, j); });
      liveA.push_back(i);
    } else {
      const size_t j = byB[b++];
      meet(liveA, loB(j), hiA, [&](size_t i) { report(i, j); });
      liveB.push_back(j);
    }
  }
}

/// The coordinate along which the boxes of pieces [0, na) of A and [0, nb) of B are narrowest
/// next to the span of all of them: sweeping along it pairs the fewest boxes that meet only
/// there (a first coordinate that is nearly constant along both curves paired every piece).
int sweepAxis(const Pool& A, size_t na, const Pool& B, size_t nb) {
  int best = 0;
  double bestRatio = INFINITY;
  for (int k = 0; k < A.d; ++k) {
    double lo = INFINITY, hi = -INFINITY, widths = 0.0;
    for (const auto& [P, n] : {std::pair<const Pool*, size_t>{&A, na}, {&B, nb}})
      for (size_t i = 0; i < n; ++i) {
        const double l = P->box[2 * (i * P->d + k)], h = P->box[2 * (i * P->d + k) + 1];
        lo = std::min(lo, l), hi = std::max(hi, h), widths += h - l;
      }
    const double ratio = widths / (hi - lo);
    if (ratio < bestRatio) best = k, bestRatio = ratio;
  }
  return best;
}

/// In the plane: whether the control points of y all lie beyond slack on one side of the band
/// along the chord of x that holds x's control points (its fat line). The convex hulls, hence
/// the pieces, are then apart, also where their axis-aligned boxes overlap (slanted pieces).
bool fatLineApart(const Pool& A, size_t x, const Pool& B, size_t y, double slack) {
  const double* P = A.projected(x);
  const double* Q = B.projected(y);
  const glm::dvec2 p0(P[0], P[1]), chord = glm::dvec2(P[2 * (A.n1 - 1)], P[2 * (A.n1 - 1) + 1]) - p0;
  const double length = glm::length(chord);
  if (!(length > 0)) return false;
  const glm::dvec2 normal = glm::dvec2(-chord.y, chord.x) / length;
  double lo = 0.0, hi = 0.0;  // the chord's ends are on the line
  for (int j = 1; j + 1 < A.n1; ++j) {
    const double h = glm::dot(normal, glm::dvec2(P[2 * j], P[2 * j + 1]) - p0);
    lo = std::min(lo, h), hi = std::max(hi, h);
  }
  bool below = true, above = true;
  for (int j = 0; j < B.n1 && (below || above); ++j) {
    const double h = glm::dot(normal, glm::dvec2(Q[2 * j], Q[2 * j + 1]) - p0);
    below = below && h < lo - slack;
    above = above && h > hi + slack;
  }
  return below || above;
}

/// Parameters (su, tv) in [0, 1]^2 of the closest approach of the chords of x and y.
/// The parameter (in [0, 1] over piece x) at fraction lam of its chord: lam for a polynomial
/// piece; for a rational one the degree-1 rational map through its end weights, t = lam w0 /
/// (lam w0 + (1 - lam) wn). (A middle weight of 1e8 puts the middle of the conic's first half's
/// chord at t ~ 1e-8, not 1/2: Newton from 1/2 found neither of its crossings with a line.)
double chordParameter(const Pool& P, size_t x, double lam) {
  if (!P.rational) return lam;
  const double w0 = P.points(x)[P.dh - 1], wn = P.points(x)[P.hStride() - 1];
  const double t = lam * w0 / (lam * w0 + (1 - lam) * wn);
  return std::isfinite(t) ? std::clamp(t, 0.0, 1.0) : lam;
}

glm::dvec2 chordSeed(const Pool& A, size_t x, const Pool& B, size_t y) {
  const int d = A.d;
  const double *p0 = A.projected(x), *p1 = p0 + (A.n1 - 1) * d;
  const double *q0 = B.projected(y), *q1 = q0 + (B.n1 - 1) * d;
  double uu = 0, uv = 0, vv = 0, ur = 0, vr = 0;
  for (int k = 0; k < d; ++k) {
    const double u = p1[k] - p0[k], v = q1[k] - q0[k], r = q0[k] - p0[k];
    uu += u * u, uv += u * v, vv += v * v, ur += u * r, vr += v * r;
  }
  const glm::dmat2 M(uu, -uv, -uv, vv);  // symmetric: column order does not matter
  glm::dvec2 st(0.5, 0.5);
  if (glm::determinant(M) != 0.0) st = glm::inverse(M) * glm::dvec2(ur, -vr);
  if (!std::isfinite(st.x) || !std::isfinite(st.y)) st = glm::dvec2(0.5, 0.5);
  st = glm::clamp(st, 0.0, 1.0);
  return glm::dvec2(chordParameter(A, x, st.x), chordParameter(B, y, st.y));
}

struct Problem {
  const Curve &a, &b;
  double tolerance, scale, keep, merge;
  int maxDepth;
  size_t maxPairs;
  Pool pa, pb;
  size_t piecesA = 0, piecesB = 0;
  bool flatAlongside = false;  // the subdivision met flat pieces that do not cross

  Problem(const Curve& A, const Curve& B, double tol, int depth, size_t pairs)
      : a(A), b(B), tolerance(tol), maxDepth(depth), maxPairs(pairs) {
    const int d = a.dim;
    std::vector<double> lo(d, INFINITY), hi(d, -INFINITY);
    for (const Curve* c : {&a, &b})
      for (size_t i = 0; i < c->points.size(); ++i) {
        lo[i % d] = std::min(lo[i % d], c->points[i]);
        hi[i % d] = std::max(hi[i % d], c->points[i]);
      }
    scale = 1e-300;
    for (int k = 0; k < d; ++k) scale = std::max(scale, hi[k] - lo[k]);
    keep = tolerance * std::max(scale, 1.0);
    merge = std::sqrt(tolerance);
    const double flatTol = 1e-3 * std::sqrt(tolerance) * scale;
    pa = Pool(a.degree + 1, a.homogeneousDim(), d, a.rational(), flatTol);
    pb = Pool(b.degree + 1, b.homogeneousDim(), d, b.rational(), flatTol);
    piecesA = pieces(a, pa);
    piecesB = pieces(b, pb);
  }

  static size_t pieces(const Curve& c, Pool& out) {
    if (c.isBezier()) {
      out.add(c.homogeneous().data(), 0.0, 1.0);
      return 1;
    }
    const std::vector<double> br = c.breaks();
    const std::vector<Curve> bz = toBezier(c);
    for (size_t i = 0; i < bz.size(); ++i) out.add(bz[i].homogeneous().data(), br[i], br[i + 1]);
    return bz.size();
  }

  /// Whether x and y are apart: their boxes, or in the plane their fat lines either way.
  bool apart(size_t x, size_t y, double slack) const {
    if (boxesApart(pa, x, pb, y, slack)) return true;
    return a.dim == 2 && (fatLineApart(pa, x, pb, y, slack) || fatLineApart(pb, y, pa, x, slack));
  }

  /// Seeds (s, t) from the subdivision; false when it stopped at `budget` pairs, or at the
  /// first flat pieces alongside each other when stopAlongside.
  bool subdivide(const std::vector<Overlap>& overlaps, size_t budget, std::vector<glm::dvec2>& seeds,
                 bool stopAlongside = false) {
    const double slack = 1e-9 * scale;
    struct Pair { size_t x, y; int depth; };
    // Pieces made by an earlier run are dropped (the pools keep only the curves' own pieces).
    pa.trim(piecesA);
    pb.trim(piecesB);
    std::vector<Pair> stack;
    stack.reserve(64);
    // The pairs of the curves' own pieces whose boxes meet, by a sweep (listing all piecesA *
    // piecesB pairs first took 10 GB for two splines of 20,000 pieces, and testing them all
    // seconds). In (x, y) order, as the full list had them; the pairs pruned here count as
    // processed, as popping them would have.
    const int k = sweepAxis(pa, piecesA, pb, piecesB);
    // The sweep's intervals are widened past the slack and its rounding, then boxesApart
    // decides exactly as it does for every other pair.
    double reach = 0.0;
    for (const Pool* P : {&pa, &pb})
      for (size_t i = 0; i < P->size(); ++i)
        reach = std::max({reach, std::abs(P->box[2 * (i * P->d + k)]), std::abs(P->box[2 * (i * P->d + k) + 1])});
    const double widen = 2 * slack + 1e-15 * reach;
    auto lo = [k](const Pool& P) { return [&P, k](size_t i) { return P.box[2 * (i * P.d + k)]; }; };
    auto hi = [k](const Pool& P) { return [&P, k](size_t i) { return P.box[2 * (i * P.d + k) + 1]; }; };
    sweepIntervals(
        piecesA, lo(pa), hi(pa), piecesB, [&](size_t y) { return lo(pb)(y) - widen; },
        [&](size_t y) { return hi(pb)(y) + widen; },
        [&](size_t x, size_t y) {
          if (boxesApart(pa, x, pb, y, slack)) return;
          stack.push_back({x, y, 0});
          if (stack.size() > maxPairs) {
            std::ostringstream s;
            s << "intersect: more than max_pairs = " << maxPairs << " pairs of the curves' pieces "
              << "have overlapping boxes; raise max_pairs";
            throw std::length_error(s.str());
          }
        });
    std::sort(stack.begin(), stack.end(), [](const Pair& u, const Pair& v) { return u.x < v.x || (u.x == v.x && u.y < v.y); });
    size_t processed = piecesA * piecesB - stack.size();
    while (!stack.empty()) {
      const Pair pr = stack.back();
      stack.pop_back();
      if (++processed > budget) return false;
      if ((processed & 4095) == 0) core::pollInterrupt();
      if (apart(pr.x, pr.y, slack)) continue;
      const Pool::Info &ix = pa.info[pr.x], &iy = pb.info[pr.y];
      if (std::any_of(overlaps.begin(), overlaps.end(), [&](const Overlap& o) {
            return o.contains(ix.t0, ix.t1, iy.t0, iy.t1, merge);
          }))
        continue;
      const bool xf = ix.flat, yf = iy.flat;
      if ((xf && yf) || pr.depth >= maxDepth || crossing(pr.x, pr.y)) {
        // Flat pieces side by side: a tangency, or coincident stretches that stay under the
        // budget (two equal lines meet here at depth 0).
        if (xf && yf && !crossing(pr.x, pr.y)) {
          flatAlongside = true;
          if (stopAlongside) return false;
        }
        const glm::dvec2 st = chordSeed(pa, pr.x, pb, pr.y);
        seeds.emplace_back(ix.t0 + st.x * (ix.t1 - ix.t0), iy.t0 + st.y * (iy.t1 - iy.t0));
        continue;
      }
      size_t xs[2] = {pr.x, pr.x}, ys[2] = {pr.y, pr.y};
      const int nx = xf ? 1 : 2, ny = yf ? 1 : 2;
      // (ix, iy are not used past here: halving may move the pools' storage)
      if (!xf) std::tie(xs[0], xs[1]) = pa.halve(pr.x);
      if (!yf) std::tie(ys[0], ys[1]) = pb.halve(pr.y);
      for (int i = 0; i < nx; ++i)
        for (int j = 0; j < ny; ++j) stack.push_back({xs[i], ys[j], pr.depth + 1});
      if (stack.size() > maxPairs) {
        std::ostringstream s;
        s << "intersect: more than max_pairs = " << maxPairs << " piece pairs are live at depth "
          << pr.depth + 1 << "; raise the tolerance";
        throw std::length_error(s.str());
      }
    }
    return true;
  }

  /// Two nearly straight pieces whose chords cross at more than ~11 degrees meet at most once,
  /// near the chords' crossing: Gauss-Newton converges from there, no need to subdivide on.
  bool crossing(size_t x, size_t y) const {
    if (!pa.info[x].straight || !pb.info[y].straight) return false;
    double uu = 0, vv = 0, uv = 0;
    for (int k = 0; k < a.dim; ++k) {
      const double u = pa.chord(x, k), v = pb.chord(y, k);
      uu += u * u, vv += v * v, uv += u * v;
    }
    return uu > 0 && vv > 0 && uv * uv <= 0.96 * uu * vv;  // sin^2(angle) >= 0.04
  }

  /// The points (n by d) within `keep` of some box of P's pieces [0, pieces), ascending: the
  /// only ones that can lie within keep of that curve (its pieces lie in their control points'
  /// boxes), so closest points are computed for these alone, not for every piece end (each
  /// costs a pass over all pieces). The boxes are widened past the rounding of the Bézier
  /// pieces and of the distances.
  std::vector<size_t> nearPieces(const std::vector<double>& pts, const Pool& P, size_t pieces) const {
    const int d = P.d;
    const size_t n = pts.size() / d;
    double reach = 1.0;
    for (size_t i = 0; i < pieces * 2 * d; ++i) reach = std::max(reach, std::abs(P.box[i]));
    const double m = keep + 1e-12 * reach;
    std::vector<char> near(n, 0);
    sweepIntervals(
        n, [&](size_t i) { return pts[i * d]; }, [&](size_t i) { return pts[i * d]; }, pieces,
        [&](size_t j) { return P.box[2 * j * d] - m; }, [&](size_t j) { return P.box[2 * j * d + 1] + m; },
        [&](size_t i, size_t j) {
          bool inside = true;
          for (int k = 1; k < d && inside; ++k)
            inside = pts[i * d + k] >= P.box[2 * (j * d + k)] - m && pts[i * d + k] <= P.box[2 * (j * d + k) + 1] + m;
          near[i] = near[i] || inside;
        });
    std::vector<size_t> out;
    for (size_t i = 0; i < n; ++i)
      if (near[i]) out.push_back(i);
    return out;
  }

  /// Where B's parameter turns back inside a coincident stretch [s0, s1] of A (its foot
  /// parameters t0, the five samples', t1): the s of the extreme of t(s), or NaN when t runs
  /// one way (within merge) or jumps (a closed curve's seam, not a fold).
  double foldOf(const Curve& A, CurveEvaluator& eA, const Curve& B, CurveEvaluator& eB, double s0,
                double s1, double t0, double t1, const std::vector<double>& mid) const {
    const double T[7] = {t0, mid[0], mid[1], mid[2], mid[3], mid[4], t1};
    const double S[7] = {s0, s0 + 0.125 * (s1 - s0), s0 + 0.3 * (s1 - s0), s0 + 0.5 * (s1 - s0),
                         s0 + 0.7 * (s1 - s0), s0 + 0.875 * (s1 - s0), s1};
    int hi = 0, lo = 0;
    for (int k = 1; k < 7; ++k) {
      if (std::abs(T[k] - T[k - 1]) > 0.25 * (B.hi() - B.lo())) return NAN;  // a seam
      if (T[k] > T[hi]) hi = k;
      if (T[k] < T[lo]) lo = k;
    }
    // an interior extreme standing out from both ends by more than merge
    int k = -1;
    if (hi > 0 && hi < 6 && T[hi] - std::max(t0, t1) > merge) k = hi;
    else if (lo > 0 && lo < 6 && std::min(t0, t1) - T[lo] > merge) k = lo;
    if (k < 0) return NAN;
    const double sign = k == hi ? 1.0 : -1.0;
    // golden-section search of sign * t(s) between the samples beside the extreme
    std::vector<double> P(A.dim);
    double from = T[k];
    auto t = [&](double s) {
      eA.point(s, P.data());
      from = closestParameterFrom(eB, P.data(), from);
      return sign * from;
    };
    double x0 = S[k - 1], x3 = S[k + 1];
    const double g = 0.6180339887498949;
    double x1 = x3 - g * (x3 - x0), x2 = x0 + g * (x3 - x0);
    double f1 = t(x1), f2 = t(x2);
    for (int it = 0; it < 80 && x3 - x0 > 1e-15 * (A.hi() - A.lo()); ++it) {
      if (f1 > f2) {
        x3 = x2, x2 = x1, f2 = f1;
        x1 = x3 - g * (x3 - x0), f1 = t(x1);
      } else {
        x0 = x1, x1 = x2, f1 = f2;
        x2 = x0 + g * (x3 - x0), f2 = t(x2);
      }
    }
    return 0.5 * (x0 + x3);
  }

  /// Foot points from a denser sampling than closest_point's default: a curve folding back
  /// along itself hides the foot between samples of its other branch at 16 per piece, and
  /// this runs only when coincidence is suspected.
  static ClosestPoints densePoints(const Curve& c, const double* q, size_t K) {
    constexpr int kSamples = 64;
    return curves::closestPoints(c, q, K, kSamples);
  }

  /// Piece ends of each curve that lie on the other, joined where the curves agree between:
  /// along a's parameter, then along b's (a stretch of b folding back along a has no piece
  /// end at its fold on a's side: a line against 2 t (1 - t) (1, 1) was one point, s = 0.43),
  /// a stretch found both ways kept once. Sorted by s0.
  std::vector<Overlap> findOverlaps() {
    const int d = a.dim;
    CurveEvaluator ea(a), eb(b);
    std::vector<glm::dvec2> cand;
    const std::vector<double> ba = a.breaks(), bb = b.breaks();
    std::vector<double> pts;
    auto onOther = [&](CurveEvaluator& e, const std::vector<double>& br, const Curve& other,
                       const Pool& P, size_t pieces, bool aFirst) {
      pts.resize(br.size() * d);
      for (size_t i = 0; i < br.size(); ++i) e.point(br[i], &pts[i * d]);
      const std::vector<size_t> near = nearPieces(pts, P, pieces);
      if (near.empty()) return;
      std::vector<double> q(near.size() * d);
      for (size_t n = 0; n < near.size(); ++n) std::copy_n(&pts[near[n] * d], d, &q[n * d]);
      const ClosestPoints on = densePoints(other, q.data(), near.size());
      for (size_t n = 0; n < near.size(); ++n)
        if (on.distance[n] <= keep)
          cand.push_back(aFirst ? glm::dvec2(br[near[n]], on.t[n]) : glm::dvec2(on.t[n], br[near[n]]));
    };
    onOther(ea, ba, b, pb, piecesB, true);
    onOther(eb, bb, a, pa, piecesA, false);
    std::vector<Overlap> out = stretches(a, ea, b, eb, cand);
    for (glm::dvec2& c : cand) std::swap(c.x, c.y);
    for (const Overlap& o : stretches(b, eb, a, ea, cand)) {  // (s on b, t on a): turned over
      const Overlap w = o.t0 <= o.t1 ? Overlap{o.t0, o.t1, o.s0, o.s1} : Overlap{o.t1, o.t0, o.s1, o.s0};
      if (std::none_of(out.begin(), out.end(), [&](const Overlap& k) {
            return k.contains(w.s0, w.s1, std::min(w.t0, w.t1), std::max(w.t0, w.t1), merge);
          }))
        out.push_back(w);
    }
    std::sort(out.begin(), out.end(), [](const Overlap& x, const Overlap& y) { return x.s0 < y.s0; });
    return out;
  }

  static constexpr size_t kSplit = static_cast<size_t>(-1);  // (see stretches)

  /// The coincident stretches of A along B between consecutive candidates (s on A, t on B),
  /// split where B's parameter turns back.
  std::vector<Overlap> stretches(const Curve& A, CurveEvaluator& eA, const Curve& B,
                                 CurveEvaluator& eB, std::vector<glm::dvec2> cand) const {
    const int d = A.dim;
    std::vector<double> P(d), pts;
    std::sort(cand.begin(), cand.end(), [](glm::dvec2 p, glm::dvec2 q) { return p.x < q.x; });
    std::vector<Overlap> out;
    const double fractions[] = {0.125, 0.3, 0.5, 0.7, 0.875};
    constexpr int kMaxFolds = 1024;  // a bound on the splits (each costs a few closest points)
    int folds = 0;
    // The feet on B of five points between each pair of consecutive candidates, pair i's at
    // 5 i: for the candidates as given in one call (a call per pair made B's sample table
    // anew each time: a curve of 1,000 pieces against itself took 17 s), for a pair a split
    // made in a call of its own.
    auto between = [&](size_t first, size_t pairs) {
      if (pairs == 0) return ClosestPoints{};
      pts.resize(5 * pairs * static_cast<size_t>(d));
      for (size_t i = 0; i < pairs; ++i) {
        const double s0 = cand[first + i].x, s1 = cand[first + i + 1].x;
        for (int k = 0; k < 5; ++k) eA.point(s0 + fractions[k] * (s1 - s0), &pts[(5 * i + k) * d]);
      }
      return densePoints(B, pts.data(), 5 * pairs);
    };
    const ClosestPoints given = between(0, cand.size() > 1 ? cand.size() - 1 : 0);
    std::vector<size_t> givenPair(cand.size() > 1 ? cand.size() - 1 : 0);  // cand pair -> given's
    std::iota(givenPair.begin(), givenPair.end(), size_t(0));
    for (size_t i = 0; i + 1 < cand.size(); ++i) {
      const double s0 = cand[i].x, s1 = cand[i + 1].x;
      if (!(s1 - s0 > merge * (A.hi() - A.lo()) * 1e-3)) continue;
      ClosestPoints mid;
      if (givenPair[i] != kSplit) {
        const size_t g = 5 * givenPair[i];
        mid.t.assign(given.t.begin() + g, given.t.begin() + g + 5);
        mid.distance.assign(given.distance.begin() + g, given.distance.begin() + g + 5);
      } else {
        mid = between(i, 1);
      }
      if (*std::max_element(mid.distance.begin(), mid.distance.end()) > keep) continue;
      // The ends' parameters on B: Newton from the nearest sample's foot, which follows the
      // stretch (at a closed curve's seam, the side it continues); where Newton cannot get
      // there (a far seed on a curve bending hard: steps of 1e-3 of the domain), the
      // candidate's own foot point, which lies on B within keep by construction.
      auto endOnB = [&](double s, double from, double candidate) {
        eA.point(s, P.data());
        const double t = closestParameterFrom(eB, P.data(), from);
        std::vector<double> Q(d);
        eB.point(t, Q.data());
        double e2 = 0.0;
        for (int k = 0; k < d; ++k) e2 += (P[k] - Q[k]) * (P[k] - Q[k]);
        return std::sqrt(e2) <= keep ? t : candidate;
      };
      const double t0 = endOnB(s0, mid.t[0], cand[i].y);
      const double t1 = endOnB(s1, mid.t[4], cand[i + 1].y);
      // A stretch of A that runs along B and back (a folding onto a line: 2 s (1 - s) (1, 1)
      // against t (1, 1)) was one overlap (0, 1, 0, 0), as if all of A lay at B(0). Where B's
      // parameter turns inside the stretch, it is split there, both halves checked again.
      const double turn = foldOf(A, eA, B, eB, s0, s1, t0, t1, mid.t);
      if (turn > s0 && turn < s1 && folds < kMaxFolds) {
        ++folds;
        eA.point(turn, P.data());
        cand.insert(cand.begin() + static_cast<std::ptrdiff_t>(i) + 1,
                    glm::dvec2(turn, closestParameterFrom(eB, P.data(), mid.t[2])));
        givenPair[i] = kSplit;  // (the pairs either side of the split are new)
        givenPair.insert(givenPair.begin() + static_cast<std::ptrdiff_t>(i) + 1, kSplit);
        --i;  // (unsigned: wraps to the same i after ++i)
        continue;
      }
      if (!out.empty() && std::abs(out.back().s1 - s0) <= 1e-9 * (A.hi() - A.lo()) &&
          std::abs(out.back().t1 - t0) <= merge &&
          (out.back().t1 - out.back().t0) * (t1 - t0) > 0) {
        out.back().s1 = s1;
        out.back().t1 = t1;
      } else {
        out.push_back({s0, s1, t0, t1});
      }
    }
    return out;
  }

  /// Gauss-Newton with a tiny Levenberg term (singular at tangencies), then filtering/merging.
  Intersections refine(const std::vector<glm::dvec2>& seeds, const std::vector<Overlap>& overlaps) {
    Intersections out;
    for (const Overlap& o : overlaps) out.overlaps.insert(out.overlaps.end(), {o.s0, o.s1, o.t0, o.t1});
    if (seeds.empty()) return out;  // (most pairs of curves apart end here: no evaluators made)
    const int d = a.dim;
    detail::PieceEvaluator ea(a), eb(b);
    std::vector<double> A(2 * static_cast<size_t>(d)), B(2 * static_cast<size_t>(d));
    struct Hit { double s, t; size_t p; };  // p: where its point starts in `points`
    std::vector<Hit> hits;
    std::vector<double> points;
    // Seeds closer than the merge distance in both parameters refine to one answer: keep one.
    std::vector<glm::dvec2> unique = seeds;
    std::sort(unique.begin(), unique.end(), [](glm::dvec2 p, glm::dvec2 q) { return p.x < q.x || (p.x == q.x && p.y < q.y); });
    size_t distinct = 0;
    for (size_t i = 0; i < unique.size(); ++i) {
      bool dup = false;
      for (size_t j = distinct; j-- > 0 && unique[i].x - unique[j].x < merge * 1e-3;)
        if (std::abs(unique[i].y - unique[j].y) < merge * 1e-3) { dup = true; break; }
      if (!dup) unique[distinct++] = unique[i];
    }
    unique.resize(distinct);
    for (glm::dvec2 st : unique) {
      double s = st.x, t = st.y;
      for (int it = 0; it < 60; ++it) {
        ea.derivatives(s, 1, A.data());
        eb.derivatives(t, 1, B.data());
        double g11 = 0, g12 = 0, g22 = 0, r1 = 0, r2 = 0;
        for (int k = 0; k < d; ++k) {
          const double r = A[k] - B[k], da = A[d + k], db = -B[d + k];
          g11 += da * da, g12 += da * db, g22 += db * db, r1 += da * r, r2 += db * r;
        }
        // Marquardt's scaling, each diagonal by its own size: one term 1e-14 (g11 + g22) held
        // the slow curve's step to 4 / 104 of its way beside a curve 1e8 times faster
        const glm::dmat2 G(g11 * (1 + 1e-14) + 1e-300, g12, g12, g22 * (1 + 1e-14) + 1e-300);
        const glm::dvec2 step = glm::inverse(G) * glm::dvec2(r1, r2);
        if (!std::isfinite(step.x) || !std::isfinite(step.y)) break;
        s = std::clamp(s - step.x, a.lo(), a.hi());
        t = std::clamp(t - step.y, b.lo(), b.hi());
        // converged when the steps are below the domains' resolution, or below the parameters'
        // own (a crossing at s = 5e-51 stopped after one step at 2.5e-51)
        const double eps = std::numeric_limits<double>::epsilon();
        if (std::abs(step.x) + std::abs(step.y) <= 1e-15 * (a.hi() - a.lo() + b.hi() - b.lo()) &&
            std::abs(step.x) <= eps * std::abs(s) + 1e-300 &&
            std::abs(step.y) <= eps * std::abs(t) + 1e-300)
          break;
      }
      ea.derivatives(s, 1, A.data());
      eb.derivatives(t, 1, B.data());
      double err = 0.0, va = 0.0, vb = 0.0;
      for (int k = 0; k < d; ++k) {
        err += (A[k] - B[k]) * (A[k] - B[k]);
        va += A[d + k] * A[d + k], vb += B[d + k] * B[d + k];
      }
      // One ulp of a parameter moves its point by the speed times that ulp: where a curve runs
      // fast (a rational middle weight of 3e7 against ends of 1), no s reaches keep, and one of
      // its two crossings with a line was dropped. The residual is held to keep plus that reach.
      const double ulps = 4 * std::numeric_limits<double>::epsilon();
      double reach = ulps * (std::sqrt(va) * std::abs(s) + std::sqrt(vb) * std::abs(t));
      if (!std::isfinite(reach)) reach = 0.0;  // a speed beyond doubles vouches for nothing
      if (!(std::sqrt(err) <= keep + reach)) continue;
      if (std::any_of(overlaps.begin(), overlaps.end(),
                      [&](const Overlap& o) { return o.contains(s, s, t, t, merge); }))
        continue;
      hits.push_back({s, t, points.size()});
      points.insert(points.end(), A.begin(), A.begin() + d);
    }
    std::stable_sort(hits.begin(), hits.end(), [](const Hit& x, const Hit& y) { return x.s < y.s; });
    // A duplicate of a kept hit has the same parameters (within merge in both: among the kept
    // hits within merge in s, kept in the order of s) or the same point (a closed curve's seam
    // gives two parameters: the kept points hashed in cells of merge * scale by their first
    // three coordinates, a duplicate in its own cell or a neighbour). A curve of 110 pieces
    // against itself left a million hits along the diagonal, each compared with every kept
    // one: minutes.
    const double cell = merge * scale;
    const int dims = std::min(d, 3);
    auto cellsOf = [&](const double* p, int64_t* c) {
      for (int k = 0; k < dims; ++k) c[k] = static_cast<int64_t>(std::clamp(std::floor(p[k] / cell), -1e15, 1e15));
    };
    auto keyOf = [&](const int64_t* c) {
      uint64_t h = 0;
      for (int k = 0; k < dims; ++k) h = h * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(c[k]);
      return h;
    };
    std::unordered_map<uint64_t, std::vector<size_t>> grid;  // cell -> kept hits
    std::vector<size_t> kept;
    for (size_t i = 0; i < hits.size(); ++i) {
      if ((i & 0xffff) == 0) core::pollInterrupt();
      const double* p = &points[hits[i].p];
      bool dup = false;
      for (size_t m = kept.size(); m-- > 0 && hits[i].s - hits[kept[m]].s < merge && !dup;)
        dup = std::abs(hits[i].t - hits[kept[m]].t) < merge;
      int64_t c[3], near[3];
      cellsOf(p, c);
      for (int o = 0, neighbours = dims == 1 ? 3 : dims == 2 ? 9 : 27; o < neighbours && !dup; ++o) {
        for (int k = 0, r = o; k < dims; ++k, r /= 3) near[k] = c[k] + r % 3 - 1;
        const auto at = grid.find(keyOf(near));
        if (at == grid.end()) continue;
        for (const size_t j : at->second) {
          const double* q = &points[hits[j].p];
          double dist = 0.0;
          for (int k = 0; k < d; ++k) dist += (p[k] - q[k]) * (p[k] - q[k]);
          if (std::sqrt(dist) < cell) dup = true;
        }
      }
      if (dup) continue;
      grid[keyOf(c)].push_back(i);
      kept.push_back(i);
      out.s.push_back(hits[i].s);
      out.t.push_back(hits[i].t);
      out.points.insert(out.points.end(), p, p + d);
    }
    return out;
  }
};

}  // namespace

namespace {
Intersections intersectInFrame(const Curve& a, const Curve& b, double tolerance, int maxDepth,
                               size_t maxPairs);
}  // namespace

Intersections intersect(const Curve& a, const Curve& b, double tolerance, int maxDepth,
                        size_t maxPairs) {
  if (a.dim != b.dim) throw std::invalid_argument("intersect: curves of different dimensions");
  // Both curves in one frame (normalise.hpp): near 1e300 the squared distances of the Newton
  // step overflowed and every intersection was lost; in denormals they vanished.
  const Normalisation frame = normalisationOf({&a, &b});
  Intersections out = intersectInFrame(normalised(a, frame), normalised(b, frame), tolerance,
                                       maxDepth, maxPairs);
  for (size_t i = 0; i < out.points.size(); ++i)
    out.points[i] = frame.origin[i % a.dim] + frame.scale * out.points[i];
  return out;
}

namespace {
Intersections intersectInFrame(const Curve& a, const Curve& b, double tolerance, int maxDepth,
                               size_t maxPairs) {
  if (!(tolerance > 0 && tolerance < 1))
    throw std::invalid_argument("tolerance must be in (0, 1), got " + std::to_string(tolerance));
  if (maxDepth < 0 || maxDepth > 200) throw std::invalid_argument("max_depth must be in [0, 200]");
  tolerance = std::max(tolerance, kMinRelativeTolerance);
  Problem pr(a, b, tolerance, maxDepth, maxPairs);
  // Isolated intersections of pieces of degrees m and n number at most m n per pair; far more
  // candidate pairs than that mean the curves (nearly) coincide somewhere.
  const size_t budget = 4096 + 64 * pr.pa.size() * pr.pb.size() * (a.degree + 1) * (b.degree + 1);
  std::vector<glm::dvec2> seeds;
  std::vector<Overlap> overlaps;
  // Coincidence can also stay within the budget: nearly straight stretches turn flat early,
  // so a curve folding back along itself, or a line against itself, meets few pairs. Then
  // flat pieces lie alongside each other (as at a tangency), or more distinct points than
  // Bézout allows (m n per pair of pieces, also for rational pieces) are found: the curves are
  // checked for coincidence (cheap next to the subdivision that found them), at the first
  // flat pieces alongside, so that the pairs inside an overlap are not subdivided to the end
  // (a curve of 200 pieces against itself: millions of pairs and seeds along the diagonal).
  // The subdivision is then run again, as it would have gone on, without those pairs.
  const bool checkFirst = !pr.subdivide(overlaps, budget, seeds, true);
  if (checkFirst) {
    overlaps = pr.findOverlaps();
    seeds.clear();
    pr.subdivide(overlaps, static_cast<size_t>(-1), seeds);
  }
  Intersections out = pr.refine(seeds, overlaps);
  const size_t bezout = pr.piecesA * pr.piecesB * static_cast<size_t>(std::max(a.degree, 1)) *
                        static_cast<size_t>(std::max(b.degree, 1));
  if (!checkFirst && out.s.size() > bezout) {
    overlaps = pr.findOverlaps();
    if (!overlaps.empty()) {
      seeds.clear();
      pr.subdivide(overlaps, static_cast<size_t>(-1), seeds);
      out = pr.refine(seeds, overlaps);
    }
  }
  return out;
}
}  // namespace

}  // namespace lisse::curves

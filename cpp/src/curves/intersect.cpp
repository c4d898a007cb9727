// Curve-curve intersection by subdivision + Gauss-Newton, with overlap detection.
#include "lisse/curves/intersect.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include <glm/glm.hpp>

#include "bezier_detail.hpp"
#include "lisse/curves/geometry.hpp"
#include "lisse/curves/knots.hpp"

namespace lisse::curves {
namespace {

/// The Bézier pieces of one curve met in the subdivision, in one flat pool (no allocation per
/// piece): homogeneous points, and cached per piece its parameter interval, control-point box
/// and whether it is flat (control points within flatTol of the chord).
struct Pool {
  int n1, dh, d;
  bool rational;
  double flatTol = 0;
  std::vector<double> h, box;  // pieces by n1*dh; pieces by 2d (lo, hi)
  std::vector<double> t0, t1;
  std::vector<char> flat, straight;  // flat: within flatTol; straight: within 1 % of the chord
  std::vector<double> chord;          // pieces by d: last - first control point
  std::vector<double> scratch;

  size_t size() const { return t0.size(); }
  const double* points(size_t i) const { return &h[i * n1 * dh]; }
  size_t add(const double* hp, double a, double b) {
    const size_t i = size();
    h.insert(h.end(), hp, hp + static_cast<size_t>(n1) * dh);
    t0.push_back(a);
    t1.push_back(b);
    scratch.resize(static_cast<size_t>(n1) * d);
    detail::project(hp, n1, dh, rational, scratch.data());
    for (int k = 0; k < d; ++k) {
      double lo = INFINITY, hi = -INFINITY;
      for (int j = 0; j < n1; ++j) lo = std::min(lo, scratch[j * d + k]), hi = std::max(hi, scratch[j * d + k]);
      box.push_back(lo);
      box.push_back(hi);
    }
    const double deviation = detail::chordDeviation(scratch.data(), n1, d);
    flat.push_back(deviation <= flatTol);
    double length2 = 0.0;
    for (int k = 0; k < d; ++k) {
      const double c = scratch[(n1 - 1) * d + k] - scratch[k];
      chord.push_back(c);
      length2 += c * c;
    }
    straight.push_back(deviation <= 1e-2 * std::sqrt(length2));
    return i;
  }
  std::pair<size_t, size_t> halve(size_t i) {
    std::vector<double> l(static_cast<size_t>(n1) * dh), r(l.size());
    detail::halve(points(i), n1, dh, l.data(), r.data());
    const double a = t0[i], b = t1[i], m = (a + b) / 2;
    const size_t li = add(l.data(), a, m);
    return {li, add(r.data(), m, b)};
  }
  /// End points (projected) of piece i.
  void ends(size_t i, double* first, double* last) const {
    const double* p = points(i);
    for (int k = 0; k < d; ++k) {
      first[k] = rational ? p[k] / p[d] : p[k];
      last[k] = rational ? p[(n1 - 1) * dh + k] / p[(n1 - 1) * dh + d] : p[(n1 - 1) * dh + k];
    }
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
  for (int k = 0; k < A.d; ++k) {
    const double xl = A.box[2 * (x * A.d + k)], xh = A.box[2 * (x * A.d + k) + 1];
    const double yl = B.box[2 * (y * B.d + k)], yh = B.box[2 * (y * B.d + k) + 1];
    if (xl > yh + slack || yl > xh + slack) return true;
  }
  return false;
}

/// Parameters (su, tv) in [0, 1]^2 of the closest approach of the chords of x and y.
glm::dvec2 chordSeed(const Pool& A, size_t x, const Pool& B, size_t y) {
  const int d = A.d;
  std::vector<double> p0(d), p1(d), q0(d), q1(d);
  A.ends(x, p0.data(), p1.data());
  B.ends(y, q0.data(), q1.data());
  double uu = 0, uv = 0, vv = 0, ur = 0, vr = 0;
  for (int k = 0; k < d; ++k) {
    const double u = p1[k] - p0[k], v = q1[k] - q0[k], r = q0[k] - p0[k];
    uu += u * u, uv += u * v, vv += v * v, ur += u * r, vr += v * r;
  }
  const glm::dmat2 M(uu, -uv, -uv, vv);  // symmetric: column order does not matter
  glm::dvec2 st(0.5, 0.5);
  if (glm::determinant(M) != 0.0) st = glm::inverse(M) * glm::dvec2(ur, -vr);
  if (!std::isfinite(st.x) || !std::isfinite(st.y)) st = glm::dvec2(0.5, 0.5);
  return glm::clamp(st, 0.0, 1.0);
}

struct Problem {
  const Curve &a, &b;
  double tolerance, scale, keep, merge;
  int maxDepth;
  size_t maxPairs;
  Pool pa, pb;
  size_t piecesA = 0, piecesB = 0;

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
    pa = Pool{a.degree + 1, a.homogeneousDim(), d, a.rational(), flatTol, {}, {}, {}, {}, {}, {}, {}, {}};
    pb = Pool{b.degree + 1, b.homogeneousDim(), d, b.rational(), flatTol, {}, {}, {}, {}, {}, {}, {}, {}};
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

  /// Seeds (s, t) from the subdivision; false when it stopped at `budget` pairs.
  bool subdivide(const std::vector<Overlap>& overlaps, size_t budget, std::vector<glm::dvec2>& seeds) {
    const double slack = 1e-9 * scale;
    struct Pair { size_t x, y; int depth; };
    // Pieces made by an earlier run are dropped (the pools keep only the curves' own pieces).
    auto trim = [](Pool& p, size_t n) {
      p.h.resize(n * p.n1 * p.dh);
      p.box.resize(n * 2 * p.d);
      p.t0.resize(n);
      p.t1.resize(n);
      p.flat.resize(n);
      p.straight.resize(n);
      p.chord.resize(n * p.d);
    };
    trim(pa, piecesA);
    trim(pb, piecesB);
    std::vector<Pair> stack;
    for (size_t x = 0; x < piecesA; ++x)
      for (size_t y = 0; y < piecesB; ++y) stack.push_back({x, y, 0});
    size_t processed = 0;
    while (!stack.empty()) {
      const Pair pr = stack.back();
      stack.pop_back();
      if (++processed > budget) return false;
      if (boxesApart(pa, pr.x, pb, pr.y, slack)) continue;
      if (std::any_of(overlaps.begin(), overlaps.end(), [&](const Overlap& o) {
            return o.contains(pa.t0[pr.x], pa.t1[pr.x], pb.t0[pr.y], pb.t1[pr.y], merge);
          }))
        continue;
      const bool xf = pa.flat[pr.x], yf = pb.flat[pr.y];
      if ((xf && yf) || pr.depth >= maxDepth || crossing(pr.x, pr.y)) {
        const glm::dvec2 st = chordSeed(pa, pr.x, pb, pr.y);
        seeds.emplace_back(pa.t0[pr.x] + st.x * (pa.t1[pr.x] - pa.t0[pr.x]),
                           pb.t0[pr.y] + st.y * (pb.t1[pr.y] - pb.t0[pr.y]));
        continue;
      }
      size_t xs[2] = {pr.x, pr.x}, ys[2] = {pr.y, pr.y};
      const int nx = xf ? 1 : 2, ny = yf ? 1 : 2;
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
    if (!pa.straight[x] || !pb.straight[y]) return false;
    double uu = 0, vv = 0, uv = 0;
    for (int k = 0; k < a.dim; ++k) {
      const double u = pa.chord[x * a.dim + k], v = pb.chord[y * a.dim + k];
      uu += u * u, vv += v * v, uv += u * v;
    }
    return uu > 0 && vv > 0 && uv * uv <= 0.96 * uu * vv;  // sin^2(angle) >= 0.04
  }

  /// Piece ends of each curve that lie on the other, joined where the curves agree between.
  std::vector<Overlap> findOverlaps() {
    const int d = a.dim;
    CurveEvaluator ea(a), eb(b);
    std::vector<double> P(d);
    std::vector<glm::dvec2> cand;
    const std::vector<double> ba = a.breaks(), bb = b.breaks();
    std::vector<double> pts(ba.size() * d);
    for (size_t i = 0; i < ba.size(); ++i) ea.point(ba[i], &pts[i * d]);
    ClosestPoints on = closestPoints(b, pts.data(), ba.size());
    for (size_t i = 0; i < ba.size(); ++i)
      if (on.distance[i] <= keep) cand.emplace_back(ba[i], on.t[i]);
    pts.resize(bb.size() * d);
    for (size_t i = 0; i < bb.size(); ++i) eb.point(bb[i], &pts[i * d]);
    on = closestPoints(a, pts.data(), bb.size());
    for (size_t i = 0; i < bb.size(); ++i)
      if (on.distance[i] <= keep) cand.emplace_back(on.t[i], bb[i]);
    std::sort(cand.begin(), cand.end(), [](glm::dvec2 p, glm::dvec2 q) { return p.x < q.x; });
    std::vector<Overlap> out;
    const double fractions[] = {0.125, 0.3, 0.5, 0.7, 0.875};
    for (size_t i = 0; i + 1 < cand.size(); ++i) {
      const double s0 = cand[i].x, s1 = cand[i + 1].x;
      if (!(s1 - s0 > merge * (a.hi() - a.lo()) * 1e-3)) continue;
      pts.resize(5 * static_cast<size_t>(d));
      for (int k = 0; k < 5; ++k) ea.point(s0 + fractions[k] * (s1 - s0), &pts[k * d]);
      const ClosestPoints mid = closestPoints(b, pts.data(), 5);
      if (*std::max_element(mid.distance.begin(), mid.distance.end()) > keep) continue;
      ea.point(s0, P.data());
      const double t0 = closestParameterFrom(eb, P.data(), mid.t[0]);
      ea.point(s1, P.data());
      const double t1 = closestParameterFrom(eb, P.data(), mid.t[4]);
      if (!out.empty() && std::abs(out.back().s1 - s0) <= 1e-9 * (a.hi() - a.lo()) &&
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
    const int d = a.dim;
    CurveEvaluator ea(a), eb(b);
    std::vector<double> A(2 * static_cast<size_t>(d)), B(2 * static_cast<size_t>(d));
    struct Hit { double s, t; std::vector<double> p; };
    std::vector<Hit> hits;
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
        const double lam = 1e-14 * (g11 + g22) + 1e-300;
        const glm::dmat2 G(g11 + lam, g12, g12, g22 + lam);
        const glm::dvec2 step = glm::inverse(G) * glm::dvec2(r1, r2);
        if (!std::isfinite(step.x) || !std::isfinite(step.y)) break;
        s = std::clamp(s - step.x, a.lo(), a.hi());
        t = std::clamp(t - step.y, b.lo(), b.hi());
        if (std::abs(step.x) + std::abs(step.y) <= 1e-15 * (a.hi() - a.lo() + b.hi() - b.lo())) break;
      }
      ea.point(s, A.data());
      eb.point(t, B.data());
      double err = 0.0;
      for (int k = 0; k < d; ++k) err += (A[k] - B[k]) * (A[k] - B[k]);
      if (!(std::sqrt(err) <= keep)) continue;
      if (std::any_of(overlaps.begin(), overlaps.end(),
                      [&](const Overlap& o) { return o.contains(s, s, t, t, merge); }))
        continue;
      hits.push_back({s, t, std::vector<double>(A.begin(), A.begin() + d)});
    }
    std::stable_sort(hits.begin(), hits.end(), [](const Hit& x, const Hit& y) { return x.s < y.s; });
    Intersections out;
    std::vector<size_t> kept;
    for (size_t i = 0; i < hits.size(); ++i) {
      // Same parameters, or the same point (a closed curve's seam gives two parameters).
      const bool dup = std::any_of(kept.begin(), kept.end(), [&](size_t j) {
        double dist = 0.0;
        for (int k = 0; k < d; ++k) dist += (hits[i].p[k] - hits[j].p[k]) * (hits[i].p[k] - hits[j].p[k]);
        return (std::abs(hits[i].s - hits[j].s) < merge && std::abs(hits[i].t - hits[j].t) < merge) ||
               std::sqrt(dist) < merge * scale;
      });
      if (dup) continue;
      kept.push_back(i);
      out.s.push_back(hits[i].s);
      out.t.push_back(hits[i].t);
      out.points.insert(out.points.end(), hits[i].p.begin(), hits[i].p.end());
    }
    for (const Overlap& o : overlaps) out.overlaps.insert(out.overlaps.end(), {o.s0, o.s1, o.t0, o.t1});
    return out;
  }
};

}  // namespace

Intersections intersect(const Curve& a, const Curve& b, double tolerance, int maxDepth,
                        size_t maxPairs) {
  if (a.dim != b.dim) throw std::invalid_argument("intersect: curves of different dimensions");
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
  if (!pr.subdivide(overlaps, budget, seeds)) {
    overlaps = pr.findOverlaps();
    seeds.clear();
    pr.subdivide(overlaps, static_cast<size_t>(-1), seeds);
  }
  return pr.refine(seeds, overlaps);
}

}  // namespace lisse::curves

// Curve-curve intersection by subdivision + Gauss-Newton, with overlap detection.
#include "lisse/curves/intersect.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include <glm/glm.hpp>

#include "bezier_detail.hpp"
#include "lisse/curves/geometry.hpp"
#include "lisse/curves/knots.hpp"

namespace lisse::curves {
namespace {

/// A Bézier piece in the subdivision: homogeneous points, projected points, parameter interval.
struct Segment {
  std::vector<double> h, P;
  double t0, t1;
};

struct Side {
  int n1, dh, d;
  bool rational;
  Segment make(std::vector<double> h, double t0, double t1) const {
    Segment s{std::move(h), std::vector<double>(static_cast<size_t>(n1) * d), t0, t1};
    detail::project(s.h.data(), n1, dh, rational, s.P.data());
    return s;
  }
  std::pair<Segment, Segment> halve(const Segment& s) const {
    std::vector<double> l(s.h.size()), r(s.h.size());
    detail::halve(s.h.data(), n1, dh, l.data(), r.data());
    const double m = (s.t0 + s.t1) / 2;
    return {make(std::move(l), s.t0, m), make(std::move(r), m, s.t1)};
  }
};

struct Overlap {
  double s0, s1, t0, t1;
  bool contains(double a0, double a1, double b0, double b1, double m) const {
    const double tl = std::min(t0, t1), th = std::max(t0, t1);
    return a0 >= s0 - m && a1 <= s1 + m && b0 >= tl - m && b1 <= th + m;
  }
};

bool boxesApart(const Segment& x, const Segment& y, int n1x, int n1y, int d, double slack) {
  for (int k = 0; k < d; ++k) {
    double xl = INFINITY, xh = -INFINITY, yl = INFINITY, yh = -INFINITY;
    for (int i = 0; i < n1x; ++i) xl = std::min(xl, x.P[i * d + k]), xh = std::max(xh, x.P[i * d + k]);
    for (int i = 0; i < n1y; ++i) yl = std::min(yl, y.P[i * d + k]), yh = std::max(yh, y.P[i * d + k]);
    if (xl > yh + slack || yl > xh + slack) return true;
  }
  return false;
}

/// Parameters (su, tv) in [0, 1]^2 of the closest approach of the chords of x and y.
glm::dvec2 chordSeed(const Segment& x, const Segment& y, int n1x, int n1y, int d) {
  double uu = 0, uv = 0, vv = 0, ur = 0, vr = 0;
  for (int k = 0; k < d; ++k) {
    const double u = x.P[(n1x - 1) * d + k] - x.P[k], v = y.P[(n1y - 1) * d + k] - y.P[k];
    const double r = y.P[k] - x.P[k];
    uu += u * u, uv += u * v, vv += v * v, ur += u * r, vr += v * r;
  }
  const glm::dmat2 A(uu, -uv, -uv, vv);  // symmetric: column order does not matter
  const double det = glm::determinant(A);
  glm::dvec2 st(0.5, 0.5);
  if (det != 0.0) st = glm::inverse(A) * glm::dvec2(ur, -vr);
  if (!std::isfinite(st.x) || !std::isfinite(st.y)) st = glm::dvec2(0.5, 0.5);
  return glm::clamp(st, 0.0, 1.0);
}

struct Problem {
  const Curve &a, &b;
  double tolerance, scale, keep, merge;
  int maxDepth;
  size_t maxPairs;
  std::vector<Segment> pa, pb;
  Side sa, sb;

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
    sa = {a.degree + 1, a.homogeneousDim(), d, a.rational()};
    sb = {b.degree + 1, b.homogeneousDim(), d, b.rational()};
    pieces(a, sa, pa);
    pieces(b, sb, pb);
  }

  static void pieces(const Curve& c, const Side& side, std::vector<Segment>& out) {
    const std::vector<double> br = c.breaks();
    const std::vector<Curve> bz = toBezier(c);
    for (size_t i = 0; i < bz.size(); ++i) out.push_back(side.make(bz[i].homogeneous(), br[i], br[i + 1]));
  }

  /// Seeds (s, t) from the subdivision; false when it stopped at `budget` pairs.
  bool subdivide(const std::vector<Overlap>& overlaps, size_t budget, std::vector<glm::dvec2>& seeds) {
    const int d = a.dim;
    const double flatTol = 1e-3 * std::sqrt(tolerance) * scale, slack = 1e-9 * scale;
    struct Pair { Segment x, y; int depth; };
    std::vector<Pair> stack;
    for (const Segment& x : pa)
      for (const Segment& y : pb) stack.push_back({x, y, 0});
    size_t processed = 0;
    while (!stack.empty()) {
      Pair pr = std::move(stack.back());
      stack.pop_back();
      if (++processed > budget) return false;
      const Segment &x = pr.x, &y = pr.y;
      if (boxesApart(x, y, sa.n1, sb.n1, d, slack)) continue;
      if (std::any_of(overlaps.begin(), overlaps.end(), [&](const Overlap& o) {
            return o.contains(x.t0, x.t1, y.t0, y.t1, merge);
          }))
        continue;
      const bool xf = detail::chordDeviation(x.P.data(), sa.n1, d) <= flatTol;
      const bool yf = detail::chordDeviation(y.P.data(), sb.n1, d) <= flatTol;
      if ((xf && yf) || pr.depth >= maxDepth) {
        const glm::dvec2 st = chordSeed(x, y, sa.n1, sb.n1, d);
        seeds.emplace_back(x.t0 + st.x * (x.t1 - x.t0), y.t0 + st.y * (y.t1 - y.t0));
        continue;
      }
      std::vector<Segment> xs, ys;
      if (xf) xs.push_back(x); else { auto h = sa.halve(x); xs.push_back(std::move(h.first)); xs.push_back(std::move(h.second)); }
      if (yf) ys.push_back(y); else { auto h = sb.halve(y); ys.push_back(std::move(h.first)); ys.push_back(std::move(h.second)); }
      for (const Segment& cx : xs)
        for (const Segment& cy : ys) stack.push_back({cx, cy, pr.depth + 1});
      if (stack.size() > maxPairs) {
        std::ostringstream s;
        s << "intersect: more than max_pairs = " << maxPairs << " piece pairs are live at depth "
          << pr.depth + 1 << "; raise the tolerance";
        throw std::length_error(s.str());
      }
    }
    return true;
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
      if (!out.empty() && out.back().s1 == s0 && std::abs(out.back().t1 - t0) <= merge &&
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
    for (glm::dvec2 st : seeds) {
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
        if (std::abs(step.x) + std::abs(step.y) < 1e-15) break;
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

// The curve geometry kernels without Python: shape-preserving operations (the curve must not
// move), closed forms (circle length and foot points, parabola box and intersections), bounds of
// the adaptive algorithms, and the SVG path parser.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <random>
#include <string>

#include "lisse/curves/curve.hpp"
#include "lisse/curves/geometry.hpp"
#include "lisse/curves/intersect.hpp"
#include "lisse/curves/knots.hpp"
#include "lisse/curves/svg.hpp"

namespace lc = lisse::curves;

namespace {

lc::Curve circle(double cx, double cy, double r) {
  const double h = std::sqrt(0.5);
  const double unit[9][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}, {1, 0}};
  std::vector<double> P, w;
  for (int i = 0; i < 9; ++i) {
    P.push_back(cx + r * unit[i][0]);
    P.push_back(cy + r * unit[i][1]);
    w.push_back(i % 2 ? h : 1.0);
  }
  const double U[12] = {0, 0, 0, .25, .25, .5, .5, .75, .75, 1, 1, 1};
  return lc::Curve::bspline(P.data(), 9, 2, U, 2, w.data());
}

lc::Curve randomSpline(std::mt19937& g, int n, int p, int d, bool rational) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> P(n * d), w(n), U(n + p + 1, 0.0), inner(n - p - 1);
  for (double& x : P) x = u(g) * 2 - 1;
  for (double& x : w) x = 0.5 + u(g);
  for (double& x : inner) x = u(g);
  std::sort(inner.begin(), inner.end());
  for (int i = 0; i < n - p - 1; ++i) U[p + 1 + i] = inner[i];
  for (int i = n; i < n + p + 1; ++i) U[i] = 1.0;
  return lc::Curve::bspline(P.data(), n, d, U.data(), p, rational ? w.data() : nullptr);
}

double maxDifference(const lc::Curve& a, const lc::Curve& b, double lo, double hi) {
  lc::CurveEvaluator ea(a), eb(b);
  std::vector<double> x(a.dim), y(a.dim);
  double worst = 0;
  for (int i = 0; i <= 400; ++i) {
    const double t = lo + (hi - lo) * i / 400;
    ea.point(t, x.data());
    eb.point(t, y.data());
    for (int k = 0; k < a.dim; ++k) worst = std::max(worst, std::abs(x[k] - y[k]));
  }
  return worst;
}

}  // namespace

TEST(Knots, InsertionRefinementAndBezierPiecesKeepTheCurve) {
  std::mt19937 g(1);
  for (bool rational : {false, true}) {
    const lc::Curve c = randomSpline(g, 9, 3, 3, rational);
    const lc::Curve ins = lc::insertKnot(c, 0.37, 2);
    EXPECT_EQ(ins.knots.size(), c.knots.size() + 2);
    EXPECT_LE(maxDifference(c, ins, 0, 1), 1e-13);
    const double x[] = {0.9, 0.1, 0.5, 0.5};
    EXPECT_LE(maxDifference(c, lc::refineKnots(c, x, 4), 0, 1), 1e-13);
    const std::vector<double> br = c.breaks();
    const std::vector<lc::Curve> pieces = lc::toBezier(c);
    ASSERT_EQ(pieces.size() + 1, br.size());
    lc::CurveEvaluator ec(c);
    std::vector<double> want(3), got(3);
    for (size_t i = 0; i < pieces.size(); ++i) {
      EXPECT_TRUE(pieces[i].isBezier());
      lc::CurveEvaluator ep(pieces[i]);
      for (double f : {0.0, 0.3, 0.8, 1.0}) {
        ec.point(br[i] + f * (br[i + 1] - br[i]), want.data());
        ep.point(f, got.data());
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], want[k], 1e-13);
      }
    }
  }
  const lc::Curve c = randomSpline(g, 6, 3, 2, false);
  EXPECT_THROW(lc::insertKnot(c, 1.0), std::invalid_argument);
  EXPECT_THROW(lc::insertKnot(c, 0.5, 4), std::invalid_argument);
}

TEST(Degree, ElevationAndReductionRoundTrip) {
  std::mt19937 g(2);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> P(12), w = {1.0, 0.7, 1.3, 0.9, 1.1, 1.0};
  for (double& x : P) x = u(g);
  for (const double* wp : {static_cast<const double*>(nullptr), static_cast<const double*>(w.data())}) {
    const lc::Curve b = lc::Curve::bezier(P.data(), 6, 2, wp);
    const lc::Curve up = lc::elevateBezier(b, 3);
    EXPECT_EQ(up.degree, 8);
    EXPECT_LE(maxDifference(b, up, 0, 1), 1e-14);
    const lc::Curve down = lc::reduceBezierDegree(lc::elevateBezier(b, 1));
    EXPECT_EQ(down.degree, 5);
    EXPECT_LE(maxDifference(b, down, 0, 1), 1e-12);
  }
}

TEST(Interpolation, PassesThroughThePoints) {
  std::mt19937 g(3);
  std::normal_distribution<double> n01;
  std::vector<double> Q(3 * 200);
  double acc[3] = {0, 0, 0};
  for (size_t i = 0; i < Q.size(); ++i) Q[i] = acc[i % 3] += n01(g);
  std::vector<double> u;
  const lc::Curve c = lc::interpolatePoints(Q.data(), 200, 3, 3, lc::Parametrization::Chord, u);
  lc::CurveEvaluator e(c);
  std::vector<double> x(3);
  for (size_t i = 0; i < 200; ++i) {
    e.point(u[i], x.data());
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(x[k], Q[3 * i + k], 1e-10);
  }
  const double repeated[6] = {0, 0, 1, 1, 1, 1};
  EXPECT_THROW(lc::interpolatePoints(repeated, 3, 2, 3, lc::Parametrization::Chord, u), std::invalid_argument);
}

TEST(ArcLength, CircleAndItsInverse) {
  const lc::Curve c = circle(1, 2, 1.5);
  const lc::ArcLengthTable table = lc::arcLengthTable(c);
  EXPECT_NEAR(table.length(), 3 * M_PI, 1e-13);
  lc::CurveEvaluator e(c);
  std::vector<double> s, t(8), p(2);
  for (int i = 0; i < 8; ++i) s.push_back(0.1 + i * 1.1);
  lc::arcLengthParameters(table, s.data(), s.size(), t.data());
  for (int i = 0; i < 8; ++i) {
    e.point(t[i], p.data());
    EXPECT_NEAR(p[0], 1 + 1.5 * std::cos(s[i] / 1.5), 1e-12);
    EXPECT_NEAR(p[1], 2 + 1.5 * std::sin(s[i] / 1.5), 1e-12);
  }
  const double bad = 100.0;
  EXPECT_THROW(lc::arcLengthParameters(table, &bad, 1, t.data()), std::invalid_argument);
}

TEST(ClosestPoint, RadialProjectionOnACircle) {
  const lc::Curve c = circle(0, 0, 2);
  std::mt19937 g(4);
  std::normal_distribution<double> n01;
  std::vector<double> q(2 * 300);
  for (double& x : q) x = 3 * n01(g);
  const lc::ClosestPoints r = lc::closestPoints(c, q.data(), 300);
  for (int i = 0; i < 300; ++i) {
    const double len = std::hypot(q[2 * i], q[2 * i + 1]);
    EXPECT_NEAR(r.point[2 * i], 2 * q[2 * i] / len, 1e-12);
    EXPECT_NEAR(r.point[2 * i + 1], 2 * q[2 * i + 1] / len, 1e-12);
    EXPECT_NEAR(r.distance[i], std::abs(len - 2), 1e-12);
  }
  q[0] = NAN;
  EXPECT_THROW(lc::closestPoints(c, q.data(), 1), std::invalid_argument);
}

TEST(BoundingBox, ParabolaAndCircle) {
  const double P[6] = {0, 0, 1, 2, 2, 0};
  double lo[2], hi[2];
  lc::boundingBox(lc::Curve::bezier(P, 3, 2, nullptr), lo, hi);
  EXPECT_NEAR(lo[0], 0, 1e-15);
  EXPECT_NEAR(lo[1], 0, 1e-15);
  EXPECT_NEAR(hi[0], 2, 1e-15);
  EXPECT_NEAR(hi[1], 1, 1e-15);
  lc::boundingBox(circle(1, -1, 3), lo, hi);
  EXPECT_NEAR(lo[0], -2, 1e-14);
  EXPECT_NEAR(hi[0], 4, 1e-14);
  EXPECT_NEAR(lo[1], -4, 1e-14);
  EXPECT_NEAR(hi[1], 2, 1e-14);
}

TEST(Intersect, ParabolaLineCirclesAndOverlaps) {
  const double parab[6] = {-1, 1, 0, -1, 1, 1};  // y = x^2 on [-1, 1]
  const double line[4] = {-2, 0.5, 2, 0.5};
  const lc::Curve a = lc::Curve::bezier(parab, 3, 2, nullptr), b = lc::Curve::bezier(line, 2, 2, nullptr);
  const lc::Intersections r = lc::intersect(a, b);
  ASSERT_EQ(r.s.size(), 2u);
  EXPECT_NEAR(r.points[0], -std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(r.points[2], std::sqrt(0.5), 1e-12);
  EXPECT_TRUE(r.overlaps.empty());
  // A curve against itself: one overlap over the whole domain, no point cloud, quickly.
  const auto t0 = std::chrono::steady_clock::now();
  const lc::Intersections self = lc::intersect(circle(0, 0, 1), circle(0, 0, 1));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  EXPECT_TRUE(self.s.empty());
  ASSERT_EQ(self.overlaps.size(), 4u);
  EXPECT_NEAR(self.overlaps[0], 0, 1e-12);
  EXPECT_NEAR(self.overlaps[1], 1, 1e-12);
  EXPECT_NEAR(self.overlaps[2], 0, 1e-9);
  EXPECT_NEAR(self.overlaps[3], 1, 1e-9);
  // A cubic against its own middle piece [0.2, 0.7], re-parametrised to [0, 1].
  const double cubic[8] = {0, 0, 1, 3, 2, -3, 3, 0};
  const lc::Curve c = lc::Curve::bezier(cubic, 4, 2, nullptr);
  const double cut[2] = {0.2, 0.7};
  const std::vector<lc::Curve> parts = lc::toBezier(lc::refineKnots(c, cut, 2));
  const lc::Intersections part = lc::intersect(c, parts[1]);
  ASSERT_EQ(part.overlaps.size(), 4u);
  EXPECT_NEAR(part.overlaps[0], 0.2, 1e-9);
  EXPECT_NEAR(part.overlaps[1], 0.7, 1e-9);
  EXPECT_NEAR(part.overlaps[2], 0.0, 1e-9);
  EXPECT_NEAR(part.overlaps[3], 1.0, 1e-9);
}

TEST(Bounds, AdaptiveAlgorithmsStopWithAClearError) {
  // A tolerance far below the resolution of the data is raised to it (and says so).
  const double cubic[8] = {0, 0, 1, 1e31, 2, 2, 3, 3};
  lc::Polyline line;
  const auto t0 = std::chrono::steady_clock::now();
  lc::flattenBezier(lc::Curve::bezier(cubic, 4, 2, nullptr), 1e-3, 40, 100000, false, line);
  EXPECT_GE(line.tolerance, lc::kMinRelativeTolerance * 1e31);
  EXPECT_LT(line.points.size(), 2 * 100000u);
  // An attainable but demanding tolerance meets the output bound.
  const double wiggle[8] = {0, 0, 1, 3, 2, -3, 3, 0};
  lc::Polyline fine;
  EXPECT_THROW(lc::flattenBezier(lc::Curve::bezier(wiggle, 4, 2, nullptr), 1e-12, 40, 1000, false, fine),
               std::length_error);
  const lc::Curve c = circle(0, 0, 1);
  lc::CurveEvaluator e(c);
  auto f = [&](const double* t, size_t n, double* out) {
    for (size_t i = 0; i < n; ++i) e.point(t[i], out + 2 * i);
  };
  try {
    lc::sampleAdaptive(f, 2, 0, 1, 1e-300, 0, 4, 30, 3, 100000);
    ADD_FAILURE() << "no error";
  } catch (const std::length_error& err) {
    EXPECT_NE(std::string(err.what()).find("max_samples = 100000"), std::string::npos);
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
  // An attainable tolerance is met.
  const lc::Samples s = lc::sampleAdaptive(f, 2, 0, 1, 1e-4);
  EXPECT_EQ(s.tolerance, 1e-4);
  EXPECT_GT(s.t.size(), 20u);
}

TEST(Svg, ParseWriteAndErrors) {
  const lc::SvgPath p = lc::parseSvgPath("M 10 20 L 30 40 H 50 V 10 Q 60 0 70 10 T 90 10 C 1 2 3 4 5 6 Z m1 1 a 5 5 0 0 1 10 0");
  ASSERT_EQ(p.subpaths(), 2u);
  EXPECT_EQ(p.closed[0], 1);
  const std::vector<int8_t> kinds = {1, 1, 1, 2, 2, 3, 1, 4, 4};
  EXPECT_EQ(p.kind, kinds);
  EXPECT_DOUBLE_EQ(p.points[8 * 4 + 2], 80);  // T reflects the previous control point (60, 0)
  EXPECT_DOUBLE_EQ(p.points[8 * 4 + 3], 20);
  const lc::SvgPath again = lc::parseSvgPath(lc::writeSvgPath(p));
  EXPECT_EQ(again.kind, p.kind);
  ASSERT_EQ(again.points.size(), p.points.size());
  for (size_t i = 0; i < p.points.size(); ++i)  // exact but for the arcs' recomputed centres
    EXPECT_NEAR(again.points[i], p.points[i], p.kind[i / 8] == 4 ? 1e-12 : 0.0);
  auto position = [](const std::string& d) -> long {
    try {
      lc::parseSvgPath(d);
    } catch (const lc::SvgSyntaxError& e) {
      return static_cast<long>(e.position);
    }
    return -1;
  };
  EXPECT_EQ(position("M 0 0 L 1 x"), 10);
  EXPECT_EQ(position("M 0 0 C 1 2 3 4 5"), 17);
  EXPECT_EQ(position("M 0 0 A 5 5 0 2 0 10 10"), 14);
  EXPECT_EQ(position("M \xc3\xa9 0"), 2);  // a two-byte character counts once
  EXPECT_EQ(position(std::string("M 0 0 \xff\x00 1", 10)), 6);
  EXPECT_EQ(position("M 1e400 0"), 2);
  std::vector<int64_t> offsets;
  double used = 0;
  lc::flattenSvgPath(lc::parseSvgPath("M 0 0 C 1 1e31 2 2 3 3"), 1e-3, 100000, offsets, used);
  EXPECT_GT(used, 1e15);
  EXPECT_THROW(lc::flattenSvgPath(lc::parseSvgPath("M 0 0 C 1 3 2 -3 3 0"), 1e-12, 1000, offsets, used),
               std::length_error);
}

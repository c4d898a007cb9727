// The lattice shortcuts of the implicit evaluators against the plain ones, bit for bit: a
// surface method may take either path and must produce the same mesh.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "lisse/implicit/eval.hpp"

using namespace lisse::implicit;

namespace {

const char* kExpressions[] = {
    "sin(x)*cos(y) + sin(y)*cos(z) + sin(z)*cos(x)",
    "(sqrt(x^2 + y^2) - 0.7)^2 + z^2 - 0.09",
    "log(x) + sqrt(y - 0.2) - exp(z) / (x - 0.1)",  // domains and a pole: flags
    "min(x^3 - y, max(abs(z) - 0.5, 1 / y)) + tan(x * z)",
    "x - 0.3",  // the output clause over one axis
};

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

std::vector<double> grid(int n, double x0, double x1) {
  std::vector<double> v(n + 1);
  for (int i = 0; i <= n; ++i) v[i] = lattice(x0, x1, i, n);
  return v;
}

}  // namespace

TEST(IntervalLattice, SameBitsAsBoxEvaluation) {
  std::mt19937 rng(7);
  for (const char* e : kExpressions) {
    const TapePtr tape = compile(e, "xyz");
    std::vector<double> axisLo[3], axisHi[3];
    const int counts[3] = {5, 64, 3};
    for (int a = 0; a < 3; ++a) {
      const int steps = 2 * counts[a];
      const std::vector<double> xs = grid(steps, -1.3 + 0.2 * a, 1.1);
      for (int r = 0; r < counts[a]; ++r) {  // ranges of one or two steps, some overlapping
        const int i0 = static_cast<int>(rng() % (steps - 1));
        axisLo[a].push_back(xs[i0]);
        axisHi[a].push_back(xs[i0 + 1 + static_cast<int>(rng() % 2)]);
      }
    }
    const size_t n = 3000;
    std::vector<int32_t> keys(3 * n);
    std::vector<double> lo(3 * n), hi(3 * n);
    for (size_t q = 0; q < n; ++q)
      for (int a = 0; a < 3; ++a) {
        keys[3 * q + a] = static_cast<int32_t>(rng() % counts[a]);
        lo[3 * q + a] = axisLo[a][keys[3 * q + a]];
        hi[3 * q + a] = axisHi[a][keys[3 * q + a]];
      }
    std::vector<double> l1(n), h1(n), l2(n), h2(n);
    std::vector<uint8_t> f1(n), f2(n);
    evalIntervals(*tape, lo.data(), hi.data(), n, l1.data(), h1.data(), f1.data());
    const IntervalLattice lat(*tape, axisLo, axisHi);
    lat.eval(keys.data(), n, l2.data(), h2.data(), f2.data());
    for (size_t q = 0; q < n; ++q) {
      ASSERT_TRUE(sameBits(l1[q], l2[q]) && sameBits(h1[q], h2[q])) << e << " box " << q;
      ASSERT_EQ(f1[q], f2[q]) << e << " box " << q;
    }
  }
}

TEST(GridEvaluator, PointsSameBitsAsPlane) {
  std::mt19937 rng(11);
  for (const char* e : kExpressions) {
    const TapePtr tape = compile(e, "xyz");
    const std::vector<double> xs = grid(70, -1.2, 1.3), ys = grid(9, -0.8, 1.0);
    const GridEvaluator ev(*tape, xs.data(), xs.size(), ys.data(), ys.size());
    GridEvaluator::Scratch scratch;
    for (double z : {-0.35, 0.0, 0.9}) {
      std::vector<double> plane(xs.size() * ys.size());
      ev.plane(z, plane.data(), scratch);
      std::vector<int64_t> index;
      for (size_t i = 0; i < plane.size(); ++i)
        if (rng() % 3 == 0) index.push_back(static_cast<int64_t>(i));
      std::vector<double> some(index.size());
      ev.points(z, index.data(), index.size(), some.data(), scratch);
      for (size_t t = 0; t < index.size(); ++t)
        ASSERT_TRUE(sameBits(some[t], plane[index[t]])) << e << " point " << index[t] << " z " << z;
    }
  }
}

// Every oracle encloses the point values of f in a box (smooth expressions, so the centred forms
// apply); the intersection is inside each; a tape shortened to a box gives the same bits there.
TEST(Enclose, OraclesContainPointValuesAndBestIsNarrowest) {
  const char* smooth[] = {"x^3 - 3*x*y^2 + z*0.7", "sin(3*x + y) + cos(x*z)",
                          "(x^2 + y^2)^2 - 2*(x^2 - y^2) + exp(z) / (2 + y^2)"};
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0), w(1e-4, 0.3);
  const Oracle all[] = {Oracle::Interval, Oracle::Affine, Oracle::MeanValue, Oracle::Taylor,
                        Oracle::Best};
  for (const char* e : smooth) {
    const TapePtr tape = compile(e, "xyz");
    for (int b = 0; b < 200; ++b) {
      double lo[3], hi[3];
      for (int a = 0; a < 3; ++a) {
        const double c = u(rng), h = w(rng);
        lo[a] = c - h, hi[a] = c + h;
      }
      double elo[5], ehi[5];
      for (int o = 0; o < 5; ++o) enclose(*tape, lo, hi, 1, all[o], &elo[o], &ehi[o]);
      for (int o = 0; o < 4; ++o) EXPECT_TRUE(elo[4] >= elo[o] && ehi[4] <= ehi[o]) << e;
      std::vector<double> pts;
      for (int s = 0; s < 64; ++s)
        for (int a = 0; a < 3; ++a)
          pts.push_back(lo[a] + (hi[a] - lo[a]) * (0.5 + 0.5 * u(rng)));
      std::vector<double> v(64);
      evalPoints(*tape, pts.data(), 64, v.data());
      for (int s = 0; s < 64; ++s)
        for (int o = 0; o < 5; ++o)
          ASSERT_TRUE(elo[o] <= v[s] && v[s] <= ehi[o]) << e << " oracle " << o;
    }
  }
}

TEST(Enclose, UnknownOracleNameThrows) {
  EXPECT_THROW(oracleFromName("moore"), std::invalid_argument);
  EXPECT_EQ(oracleFromName("mean-value"), Oracle::MeanValue);
}

TEST(Tape, ShortenedTapeSameBitsInsideTheBox) {
  const TapePtr tape = compile(
      "min(min(sqrt(x^2 + y^2 + z^2) - 0.3, sqrt((x - 2)^2 + y^2 + z^2) - 0.3), "
      "max(abs(x + 2) - 0.2, abs(y) - 0.2))", "xyz");
  const double lo[3] = {-0.5, -0.5, -0.5}, hi[3] = {0.5, 0.5, 0.5};
  std::vector<uint8_t> choices(tape->size(), 0);
  double a, b;
  evalIntervals(*tape, lo, hi, 1, &a, &b, nullptr, choices.data());
  const TapePtr s = tape->shorten(choices.data());
  ASSERT_TRUE(s);
  EXPECT_LT(s->size(), tape->size() / 2);
  EXPECT_LT(s->constValue().size(), tape->constValue().size());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<double> pts(3 * 500), v1(500), v2(500);
  for (double& p : pts) p = u(rng);
  evalPoints(*tape, pts.data(), 500, v1.data());
  evalPoints(*s, pts.data(), 500, v2.data());
  for (int i = 0; i < 500; ++i) ASSERT_TRUE(sameBits(v1[i], v2[i]));
}

// ---- point in polygon: the accelerated test against the brute-force PNPOLY, bit for bit -----

#include "lisse/implicit/tools.hpp"

namespace {

void bruteForcePnpoly(const std::vector<double>& v, const std::vector<double>& p, std::vector<uint8_t>& in) {
  const size_t n = v.size() / 2;
  for (size_t q = 0; q < p.size() / 2; ++q) {
    const double tx = p[2 * q], ty = p[2 * q + 1];
    bool c = false;
    for (size_t i = 0, j = n - 1; i < n; j = i++) {
      const double xi = v[2 * i], yi = v[2 * i + 1], xj = v[2 * j], yj = v[2 * j + 1];
      if ((yi > ty) != (yj > ty) && tx < (xj - xi) * (ty - yi) / (yj - yi) + xi) c = !c;
    }
    in[q] = c;
  }
}

}  // namespace

TEST(PointInPolygon, MatchesBruteForceOnBoundariesAndAtAnyScale) {
  std::mt19937_64 g(13);
  std::normal_distribution<double> normal;
  for (int kind = 0; kind < 3; ++kind)
    for (double scale : {1.0, 1e305, 1e-300, 1e-318}) {
      const size_t n = 2000, m = 6000;
      std::vector<double> v(2 * n), p(2 * m);
      for (size_t i = 0; i < n; ++i) {
        const double t = 3.14159 * 0.999 * i;
        const double x = kind == 0 ? normal(g) : kind == 1 ? (g() % 6) * 0.25 : std::cos(t);
        const double y = kind == 0 ? normal(g) : kind == 1 ? (g() % 6) * 0.25 : std::sin(t);
        v[2 * i] = x * scale, v[2 * i + 1] = y * scale;
      }
      for (size_t q = 0; q < m; ++q) {
        const size_t i = g() % n, j = (i + 1) % n;
        switch (q % 4) {
          case 0: p[2 * q] = v[2 * i], p[2 * q + 1] = v[2 * i + 1]; break;  // vertices
          case 1: p[2 * q] = (v[2 * i] + v[2 * j]) / 2, p[2 * q + 1] = (v[2 * i + 1] + v[2 * j + 1]) / 2; break;
          case 2: p[2 * q] = normal(g) * scale, p[2 * q + 1] = v[2 * i + 1]; break;  // vertex heights
          default: p[2 * q] = normal(g) * scale, p[2 * q + 1] = normal(g) * scale;
        }
      }
      std::vector<uint8_t> fast(m), slow(m);
      pointInPolygon(v.data(), n, p.data(), m, fast.data());
      bruteForcePnpoly(v, p, slow);
      EXPECT_EQ(fast, slow) << "kind " << kind << " scale " << scale;
    }
  const double square[] = {0, 0, 1, 0, 1, 1, 0, 1}, nan[] = {0.5, NAN};
  uint8_t out[1];
  EXPECT_THROW(pointInPolygon(square, 4, nan, 1, out), std::invalid_argument);
}

// lisse::schemes against closed forms and properties. Mesh schemes: counts of faces, edges and
// vertices per scheme, Loop-Warren's and sqrt3's vertex rules and Doo-Sabin's face-point rule
// written out here, butterfly and four-point interpolation, partition of unity of every level
// matrix, affine invariance, one core equals all. Curve schemes: Chaikin's and the cubic
// scheme's limit points against the uniform B-splines in closed form, de Rham at 1/4 = Chaikin,
// four-point interpolation and cubic precision, corners, bounds. The icosphere's closed forms.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

#include "lisse/core/errors.hpp"
#include "lisse/schemes/curves.hpp"
#include "lisse/schemes/icosphere.hpp"
#include "lisse/schemes/schemes.hpp"
#include "test_meshes.hpp"

using namespace lisse;
using namespace lisse::schemes;

namespace {

// A closed torus of n x m quads (major radius 2, minor 0.7), vertex (i, j) = i m + j.
Mesh quadTorus(int n, int m) {
  std::vector<double> p;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const double a = 2 * M_PI * i / n, b = 2 * M_PI * j / m;
      p.insert(p.end(), {(2 + 0.7 * std::cos(b)) * std::cos(a), (2 + 0.7 * std::cos(b)) * std::sin(a),
                         0.7 * std::sin(b)});
    }
  std::vector<int32_t> sizes, verts;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const int i1 = (i + 1) % n, j1 = (j + 1) % m;
      sizes.push_back(4);
      verts.insert(verts.end(), {i * m + j, i1 * m + j, i1 * m + j1, i * m + j1});
    }
  return Mesh(p, sizes, verts);
}

Mesh triangulated(const Mesh& q) {
  std::vector<int32_t> sizes, verts;
  const auto& fv = q.faceVertices();
  for (int32_t f = 0; f < q.numFaces(); ++f) {
    const int32_t* c = &fv[4 * f];
    verts.insert(verts.end(), {c[0], c[1], c[2], c[0], c[2], c[3]});
    sizes.insert(sizes.end(), {3, 3});
  }
  return Mesh(q.points(), sizes, verts);
}

std::vector<std::vector<int32_t>> neighbours(const Mesh& m) {
  std::vector<std::vector<int32_t>> nb(m.numVertices());
  for (int32_t e = 0; e < m.numEdges(); ++e) {
    const int32_t a = m.edgeVertices()[2 * e], b = m.edgeVertices()[2 * e + 1];
    nb[a].push_back(b);
    nb[b].push_back(a);
  }
  return nb;
}

double pointDistance(const std::vector<double>& P, int32_t v, const double* q) {
  return std::sqrt(std::pow(P[3 * v] - q[0], 2) + std::pow(P[3 * v + 1] - q[1], 2) +
                   std::pow(P[3 * v + 2] - q[2], 2));
}

// Uniform B-spline basis pieces with knots 0..degree+1 (degree 2 and 3), closed form.
double quadraticBasis(double x) {
  if (x < 0 || x >= 3) return 0;
  if (x < 1) return x * x / 2;
  if (x < 2) return (-2 * x * x + 6 * x - 3) / 2;
  return (3 - x) * (3 - x) / 2;
}
double cubicBasis(double x) {
  if (x < 0 || x >= 4) return 0;
  if (x < 1) return x * x * x / 6;
  if (x < 2) return (-3 * x * x * x + 12 * x * x - 12 * x + 4) / 6;
  if (x < 3) return (3 * x * x * x - 24 * x * x + 60 * x - 44) / 6;
  return (4 - x) * (4 - x) * (4 - x) / 6;
}

// The closed uniform B-spline of a polygon (n by 2) at u: sum_j p[j mod n] N(u - j).
std::vector<double> closedSpline(const std::vector<double>& p, int degree, double u) {
  const int n = static_cast<int>(p.size() / 2);
  std::vector<double> out(2, 0.0);
  for (int j = static_cast<int>(std::floor(u)) - degree - 1; j <= static_cast<int>(u) + 1; ++j) {
    const double w = degree == 2 ? quadraticBasis(u - j) : cubicBasis(u - j);
    const int k = ((j % n) + n) % n;
    out[0] += w * p[2 * k], out[1] += w * p[2 * k + 1];
  }
  return out;
}

const std::vector<double> kPolygon = {0, 0, 3, -1, 4, 2, 2, 4, -1, 3, -2, 1, -1.5, -0.5};

}  // namespace

// ------------------------------------------------------------------------------ mesh schemes

TEST(MeshSchemes, CountsOnAClosedTorus) {
  const Mesh q = quadTorus(8, 6), t = triangulated(q);
  const int64_t V = q.numVertices(), E = q.numEdges(), F = q.numFaces();
  // Doo-Sabin: one face per face, edge and vertex; one vertex per corner.
  const Mesh ds = subdivide(q, Scheme::DooSabin, 1).mesh;
  EXPECT_EQ(ds.numFaces(), F + E + V);
  EXPECT_EQ(ds.numVertices(), 4 * F);
  const int64_t Vt = t.numVertices(), Et = t.numEdges(), Ft = t.numFaces();
  for (Scheme s : {Scheme::LoopWarren, Scheme::Midpoint, Scheme::Butterfly}) {
    const Mesh r = subdivide(t, s, 1).mesh;
    EXPECT_EQ(r.numVertices(), Vt + Et) << toString(s);
    EXPECT_EQ(r.numFaces(), 4 * Ft) << toString(s);
  }
  const Mesh r3 = subdivide(t, Scheme::Sqrt3, 1).mesh;
  EXPECT_EQ(r3.numVertices(), Vt + Ft);
  EXPECT_EQ(r3.numFaces(), 3 * Ft);
  for (Scheme s : {Scheme::DooSabin, Scheme::Sqrt3, Scheme::FourEight, Scheme::LoopWarren,
                   Scheme::Midpoint, Scheme::Butterfly}) {
    const Mesh r = subdivide(s == Scheme::DooSabin || s == Scheme::FourEight ? q : t, s, 2).mesh;
    EXPECT_TRUE(r.isClosed()) << toString(s);
    EXPECT_EQ(r.eulerCharacteristic(), 0) << toString(s);
  }
}

TEST(MeshSchemes, VertexRulesInClosedForm) {
  const Mesh t = triangulated(quadTorus(8, 6));
  const auto nb = neighbours(t);
  const auto& P = t.points();
  // Loop with Warren's weights: beta = 3 / (8 n) (n > 3), 3/16 for n = 3.
  const Mesh loop = subdivide(t, Scheme::LoopWarren, 1).mesh;
  // sqrt3 (Kobbelt): alpha_n = (4 - 2 cos(2 pi / n)) / 9, v' = (1 - alpha) v + alpha mean(nb).
  const Mesh sq = subdivide(t, Scheme::Sqrt3, 1).mesh;
  // Butterfly interpolates: old vertices stay.
  const Mesh bf = subdivide(t, Scheme::Butterfly, 1).mesh;
  for (int32_t v = 0; v < t.numVertices(); ++v) {
    const int n = static_cast<int>(nb[v].size());
    double sum[3] = {0, 0, 0};
    for (int32_t w : nb[v])
      for (int c = 0; c < 3; ++c) sum[c] += P[3 * w + c];
    const double beta = n > 3 ? 3.0 / (8 * n) : 3.0 / 16;
    const double alpha = (4 - 2 * std::cos(2 * M_PI / n)) / 9;
    double warren[3], kobbelt[3];
    for (int c = 0; c < 3; ++c) {
      warren[c] = (1 - n * beta) * P[3 * v + c] + beta * sum[c];
      kobbelt[c] = (1 - alpha) * P[3 * v + c] + alpha * sum[c] / n;
    }
    EXPECT_LT(pointDistance(loop.points(), v, warren), 1e-13);
    EXPECT_LT(pointDistance(sq.points(), v, kobbelt), 1e-13);
    EXPECT_LT(pointDistance(bf.points(), v, &P[3 * v]), 1e-15);
  }
}

TEST(MeshSchemes, DooSabinFacePointsOfRegularQuads) {
  // On quads the Doo-Sabin point of corner v of face f is (9 v + 3 e1 + 3 e2 + o) / 16 (e1, e2
  // the corner's neighbours in f, o the opposite corner): the biquadratic B-spline rule.
  const Mesh q = quadTorus(6, 5);
  const Mesh r = subdivide(q, Scheme::DooSabin, 1).mesh;
  const auto& P = q.points();
  const auto& R = r.points();
  // Every predicted point is one of the refined vertices.
  for (int32_t f = 0; f < q.numFaces(); ++f)
    for (int k = 0; k < 4; ++k) {
      const int32_t* c = &q.faceVertices()[4 * f];
      double want[3];
      for (int d = 0; d < 3; ++d)
        want[d] = (9 * P[3 * c[k] + d] + 3 * P[3 * c[(k + 1) % 4] + d] + 3 * P[3 * c[(k + 3) % 4] + d] +
                   P[3 * c[(k + 2) % 4] + d]) / 16;
      double best = INFINITY;
      for (int32_t v = 0; v < r.numVertices(); ++v) best = std::min(best, pointDistance(R, v, want));
      EXPECT_LT(best, 1e-14);
    }
}

TEST(MeshSchemes, LevelMatricesArePartitionsOfUnityAndAffineInvariant) {
  const Mesh q = quadTorus(6, 5), t = triangulated(q);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  double A[3][3], b[3];
  for (auto& row : A)
    for (double& x : row) x = U(rng);
  for (double& x : b) x = U(rng);
  auto affine = [&](const std::vector<double>& P) {
    std::vector<double> out(P.size());
    for (size_t v = 0; v < P.size() / 3; ++v)
      for (int r = 0; r < 3; ++r)
        out[3 * v + r] = A[r][0] * P[3 * v] + A[r][1] * P[3 * v + 1] + A[r][2] * P[3 * v + 2] + b[r];
    return out;
  };
  for (Scheme s : {Scheme::DooSabin, Scheme::Sqrt3, Scheme::FourEight, Scheme::LoopWarren,
                   Scheme::Midpoint, Scheme::Butterfly}) {
    const Mesh& in = s == Scheme::DooSabin || s == Scheme::FourEight ? q : t;
    const Result r = subdivide(in, s, 2);
    for (const SparseMatrix& S : r.levels)
      for (int32_t row = 0; row < S.rows; ++row) {
        double sum = 0;
        for (int64_t k = S.rowOffsets[row]; k < S.rowOffsets[row + 1]; ++k) sum += S.weights[k];
        EXPECT_NEAR(sum, 1.0, 1e-14) << toString(s) << " row " << row;
      }
    Mesh moved = in;
    moved.setPoints(affine(in.points()));
    const std::vector<double> want = affine(r.mesh.points());
    const std::vector<double> got = subdivide(moved, s, 2).mesh.points();
    ASSERT_EQ(got.size(), want.size());
    for (size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], want[i], 1e-12) << toString(s);
  }
}

TEST(MeshSchemes, OneCoreEqualsAll) {
  const Mesh q = quadTorus(40, 30), t = triangulated(q);
  std::vector<std::vector<double>> all;
  const Scheme schemes[] = {Scheme::DooSabin, Scheme::Sqrt3, Scheme::LoopWarren, Scheme::Butterfly};
  for (Scheme s : schemes) all.push_back(subdivide(s == Scheme::DooSabin ? q : t, s, 2).mesh.points());
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  for (size_t k = 0; k < 4; ++k) {
    const Scheme s = schemes[k];
    EXPECT_EQ(subdivide(s == Scheme::DooSabin ? q : t, s, 2).mesh.points(), all[k]) << toString(s);
  }
}

TEST(MeshSchemes, ErrorsNameTheProblem) {
  EXPECT_THROW(schemeFromString("loop"), std::invalid_argument);
  EXPECT_THROW(subdivide(test::cube(), Scheme::LoopWarren, 1), TopologyError);  // quads
  Mesh sharp = test::cube();
  sharp.setEdgeSharpness(0, 2.0);
  EXPECT_THROW(subdivide(sharp, Scheme::DooSabin, 1), std::invalid_argument);
}

// ----------------------------------------------------------------------------- curve schemes

TEST(CurveSchemes, ClosedLimitsAreTheUniformBSplines) {
  // After L levels fine point m carries N(2^L u - m - d (2^L - 1)); its limit point sits at the
  // centre (odd degree) or the knot after it (even degree) of that B-spline.
  const size_t n = kPolygon.size() / 2;
  for (auto [scheme, degree] : {std::pair{CurveScheme::Chaikin, 2}, {CurveScheme::CubicBSpline, 3}}) {
    for (int L : {0, 1, 3, 6}) {
      CurveOptions o;
      o.closed = true;
      const std::vector<double> fine = subdivideCurve(kPolygon.data(), n, 2, scheme, L, o);
      ASSERT_EQ(fine.size(), 2 * n << L);
      const std::vector<double> lim = curveLimitPoints(fine.data(), fine.size() / 2, 2, scheme, o);
      const double c = degree % 2 ? (degree + 1) / 2 : degree / 2 + 1;
      for (size_t m = 0; m < lim.size() / 2; ++m) {
        const double u = (c + m + degree * ((1 << L) - 1)) / double(1 << L);
        const std::vector<double> ref = closedSpline(kPolygon, degree, u);
        EXPECT_NEAR(lim[2 * m], ref[0], 1e-12);
        EXPECT_NEAR(lim[2 * m + 1], ref[1], 1e-12);
      }
    }
  }
}

TEST(CurveSchemes, ChaikinConvergesToTheQuadraticBSpline) {
  // The refined polygon itself approaches the curve: O(4^-L) away after L levels.
  const size_t n = kPolygon.size() / 2;
  CurveOptions o;
  o.closed = true;
  const int L = 8;
  const std::vector<double> fine = subdivideCurve(kPolygon.data(), n, 2, CurveScheme::Chaikin, L, o);
  double worst = 0;
  for (size_t m = 0; m < fine.size() / 2; ++m) {
    const double u = (1.5 + m + 2 * ((1 << L) - 1)) / double(1 << L);
    const std::vector<double> ref = closedSpline(kPolygon, 2, u);
    worst = std::max(worst, std::hypot(fine[2 * m] - ref[0], fine[2 * m + 1] - ref[1]));
  }
  EXPECT_LT(worst, 5.0 / (1 << (2 * L)) * 10);
  EXPECT_GT(worst, 0.0);
}

TEST(CurveSchemes, LaneRiesenfeldDegreeOneAndDeRhamQuarter) {
  const size_t n = kPolygon.size() / 2;
  CurveOptions o;
  o.degree = 1;
  const std::vector<double> lin = subdivideCurve(kPolygon.data(), n, 2, CurveScheme::LaneRiesenfeld, 1, o);
  ASSERT_EQ(lin.size(), 2 * (2 * n - 1));
  for (size_t i = 0; i + 1 < n; ++i) {
    EXPECT_EQ(lin[4 * i], kPolygon[2 * i]);
    EXPECT_DOUBLE_EQ(lin[4 * i + 2], 0.5 * (kPolygon[2 * i] + kPolygon[2 * i + 2]));
  }
  o = CurveOptions();
  o.closed = true;
  const auto a = subdivideCurve(kPolygon.data(), n, 2, CurveScheme::DeRham, 3, o);
  const auto b = subdivideCurve(kPolygon.data(), n, 2, CurveScheme::Chaikin, 3, o);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-15);
}

TEST(CurveSchemes, FourPointInterpolatesWithCubicPrecision) {
  std::vector<double> p;
  for (int i = 0; i < 10; ++i) p.insert(p.end(), {double(i), 0.3 * i * i * i - 2.0 * i * i + i - 4});
  for (bool closed : {false, true}) {
    CurveOptions o;
    o.closed = closed;
    const auto fine = subdivideCurve(p.data(), 10, 2, CurveScheme::FourPoint, 4, o);
    for (int i = 0; i < 10; ++i) {
      EXPECT_EQ(fine[2 * 16 * i], p[2 * i]);
      EXPECT_EQ(fine[2 * 16 * i + 1], p[2 * i + 1]);
    }
  }
  const auto one = subdivideCurve(p.data(), 10, 2, CurveScheme::FourPoint, 1);
  for (size_t k = 3; k + 3 < one.size() / 2; k += 2) {
    const double x = one[2 * k];
    EXPECT_NEAR(one[2 * k + 1], 0.3 * x * x * x - 2 * x * x + x - 4, 1e-12);
  }
}

TEST(CurveSchemes, CornersStaySharpAndOpenEndsStay) {
  const std::vector<double> square = {0, 0, 1, 0, 1, 1, 0, 1};
  for (CurveScheme s : {CurveScheme::Chaikin, CurveScheme::CubicBSpline, CurveScheme::FourPoint,
                        CurveScheme::DeRham}) {
    CurveOptions o;
    o.closed = true;
    o.corners = {0, 1, 2, 3};
    const auto fine = subdivideCurve(square.data(), 4, 2, s, 3, o);
    for (size_t k = 0; k < fine.size() / 2; ++k) {  // every point on a side of the square
      const double x = fine[2 * k], y = fine[2 * k + 1];
      EXPECT_TRUE(std::abs(x) < 1e-15 || std::abs(x - 1) < 1e-15 || std::abs(y) < 1e-15 ||
                  std::abs(y - 1) < 1e-15) << toString(s);
    }
    const auto open = subdivideCurve(kPolygon.data(), kPolygon.size() / 2, 2, s, 3);
    EXPECT_EQ(open[0], kPolygon[0]);
    EXPECT_EQ(open[open.size() - 1], kPolygon[kPolygon.size() - 1]);
  }
}

TEST(CurveSchemes, BoundsAndErrors) {
  const size_t n = kPolygon.size() / 2;
  EXPECT_THROW(curveSchemeFromString("chaikn"), std::invalid_argument);
  CurveOptions o;
  o.degree = 4;
  EXPECT_THROW(subdivideCurve(kPolygon.data(), n, 2, CurveScheme::LaneRiesenfeld, 1, o),
               std::invalid_argument);  // open needs degree <= 3
  o.closed = true;
  EXPECT_NO_THROW(subdivideCurve(kPolygon.data(), n, 2, CurveScheme::LaneRiesenfeld, 1, o));
  o = CurveOptions();
  o.ratio = 0.7;
  EXPECT_THROW(subdivideCurve(kPolygon.data(), n, 2, CurveScheme::DeRham, 1, o), std::invalid_argument);
  EXPECT_THROW(curveLimitPoints(kPolygon.data(), n, 2, CurveScheme::DeRham, o), std::invalid_argument);
  o = CurveOptions();
  o.corners = {99};
  EXPECT_THROW(subdivideCurve(kPolygon.data(), n, 2, CurveScheme::Chaikin, 1, o), std::invalid_argument);
  EXPECT_THROW(subdivideCurve(kPolygon.data(), n, 2, CurveScheme::Chaikin, -1), std::invalid_argument);
  EXPECT_THROW(subdivideCurve(kPolygon.data(), n, 2, CurveScheme::Chaikin, 21), std::invalid_argument);
  // 7 points, 20 levels: 7 * 2^20 points fit; 100 points do not (checked before allocating).
  std::vector<double> many(200, 1.0);
  EXPECT_THROW(subdivideCurve(many.data(), 100, 2, CurveScheme::Chaikin, 20), std::invalid_argument);
  std::vector<double> nan = {0, 0, std::nan(""), 1};
  EXPECT_THROW(subdivideCurve(nan.data(), 2, 2, CurveScheme::Chaikin, 1), std::invalid_argument);
}

// A degree, ratio or tension a scheme does not take is refused, not ignored (chaikin at degree 5
// was chaikin); the scheme's own degree is accepted.
TEST(CurveSchemes, OptionsTheSchemeDoesNotTakeAreRefused) {
  const size_t n = kPolygon.size() / 2;
  auto refused = [&](CurveScheme s, const CurveOptions& o) {
    EXPECT_THROW(subdivideCurve(kPolygon.data(), n, 2, s, 1, o), std::invalid_argument) << toString(s);
    EXPECT_THROW(curveLimitPoints(kPolygon.data(), n, 2, s, o), std::invalid_argument) << toString(s);
  };
  CurveOptions o;
  o.degree = 5;
  for (CurveScheme s : {CurveScheme::Chaikin, CurveScheme::CubicBSpline, CurveScheme::DeRham, CurveScheme::FourPoint})
    refused(s, o);
  o.degree = 2;
  refused(CurveScheme::CubicBSpline, o);
  EXPECT_EQ(subdivideCurve(kPolygon.data(), n, 2, CurveScheme::Chaikin, 2, o),
            subdivideCurve(kPolygon.data(), n, 2, CurveScheme::Chaikin, 2));
  EXPECT_EQ(curveLimitPoints(kPolygon.data(), n, 2, CurveScheme::DeRham, o),  // de-rham at 1/4
            curveLimitPoints(kPolygon.data(), n, 2, CurveScheme::Chaikin));
  o.ratio = 0.1;
  EXPECT_THROW(subdivideCurve(kPolygon.data(), n, 2, CurveScheme::DeRham, 1, o), std::invalid_argument);
  o = CurveOptions();
  o.ratio = 0.25;
  refused(CurveScheme::Chaikin, o);
  o = CurveOptions();
  o.tension = 1.0 / 16;
  EXPECT_THROW(subdivideCurve(kPolygon.data(), n, 2, CurveScheme::CubicBSpline, 1, o), std::invalid_argument);
  EXPECT_NO_THROW(subdivideCurve(kPolygon.data(), n, 2, CurveScheme::FourPoint, 1, o));
}

// -------------------------------------------------------------------------------- icosphere

TEST(Icosphere, CountsRadiiAndTheIcosahedronsClosedForms) {
  for (int level = 0; level <= 4; ++level) {
    const Mesh m = icosphere(level, 2.0);
    EXPECT_EQ(m.numFaces(), 20 << (2 * level));
    EXPECT_TRUE(m.isClosed());
    EXPECT_EQ(m.eulerCharacteristic(), 2);
    const SphereFit fit = sphereFit(m, 2.0);
    EXPECT_LT(fit.vertexDeviation, 1e-14);
    if (level > 0) EXPECT_LT(fit.deviation, sphereFit(icosphere(level - 1, 2.0), 2.0).deviation);
  }
  // Level 0, circumradius 1: edge 4 / sqrt(10 + 2 sqrt 5); the faces come closest at their
  // centroids, the inradius a (3 + sqrt 5) / (4 sqrt 3).
  const SphereFit f = sphereFit(icosphere(0), 1.0);
  const double a = 4 / std::sqrt(10 + 2 * std::sqrt(5.0));
  EXPECT_NEAR(f.edgeMin, a, 1e-14);
  EXPECT_NEAR(f.edgeMax, a, 1e-14);
  EXPECT_NEAR(f.deviation, 1 - a * (3 + std::sqrt(5.0)) / (4 * std::sqrt(3.0)), 1e-14);
  EXPECT_THROW(icosphere(-1), std::invalid_argument);
  EXPECT_THROW(icosphere(1, -1.0), std::invalid_argument);
  EXPECT_THROW(sphereFit(test::cube(), 1.0), TopologyError);
}

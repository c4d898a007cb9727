// Curve subdivision (see lisse/schemes/curves.hpp). Each level is a fixed stencil per output
// point; the arithmetic is written in the order of the reference formulas (e.g. Chaikin as two
// averagings) so that equal schemes give equal bits (de Rham at 1/4 and Chaikin differ by at
// most one rounding).
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

#include "lisse/schemes/curves.hpp"

namespace lisse::schemes {
namespace {

// A polyline: rows of d doubles.
struct Poly {
  int d;
  std::vector<double> v;
  size_t rows() const { return v.size() / d; }
  double* row(size_t i) { return &v[i * d]; }
  const double* row(size_t i) const { return &v[i * d]; }
};

bool isSpline(CurveScheme s) {
  return s == CurveScheme::Chaikin || s == CurveScheme::CubicBSpline ||
         s == CurveScheme::LaneRiesenfeld;
}

double ratioOf(const CurveOptions& o) { return o.ratio.value_or(0.25); }
double tensionOf(const CurveOptions& o) { return o.tension.value_or(1.0 / 16.0); }

// The one degree a scheme is of: 0 for lane-riesenfeld (any), -1 for none: the limits of de-rham
// (but at 1/4, where it is chaikin) and four-point are no B-splines.
int ownDegree(CurveScheme s, const CurveOptions& o) {
  switch (s) {
    case CurveScheme::LaneRiesenfeld: return 0;
    case CurveScheme::Chaikin: return 2;
    case CurveScheme::CubicBSpline: return 3;
    case CurveScheme::DeRham: return ratioOf(o) == 0.25 ? 2 : -1;
    case CurveScheme::FourPoint: return -1;
  }
  return -1;
}

// The options a scheme does not take, refused by name: a degree 5 given to chaikin, or a ratio
// to four-point, was silently ignored (the scheme's own was used).
void checkApplicable(CurveScheme s, const CurveOptions& o) {
  const std::string name = toString(s);
  const int own = ownDegree(s, o);
  if (o.degree && own < 0)
    throw std::invalid_argument("degree: " + name + " has no degree (its limit is no B-spline), got " +
                                std::to_string(*o.degree));
  if (o.degree && own > 0 && *o.degree != own)
    throw std::invalid_argument("degree: " + name + " is of degree " + std::to_string(own) + ", got " +
                                std::to_string(*o.degree) + " (lane-riesenfeld takes any degree)");
  if (o.ratio && s != CurveScheme::DeRham)
    throw std::invalid_argument("ratio: only de-rham takes a ratio, not " + name);
  if (o.tension && s != CurveScheme::FourPoint)
    throw std::invalid_argument("tension: only four-point takes a tension, not " + name);
}

// (after checkApplicable)
int splineDegree(CurveScheme s, const CurveOptions& o) {
  if (s == CurveScheme::Chaikin) return 2;
  if (s == CurveScheme::CubicBSpline) return 3;
  const int degree = o.degree.value_or(3);
  if (degree < 1 || degree > 15)
    throw std::invalid_argument("degree: expected an integer 1..15, got " + std::to_string(degree));
  return degree;
}

// Closed Lane-Riesenfeld level: duplicate, then `degree` averagings 0.5 (q[i] + q[i+1]).
Poly laneRiesenfeldClosed(const Poly& p, int degree) {
  const size_t n = p.rows(), m = 2 * n;
  const int d = p.d;
  Poly q{d, std::vector<double>(m * d)}, t{d, std::vector<double>(m * d)};
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < d; ++c) q.row(2 * i)[c] = q.row(2 * i + 1)[c] = p.row(i)[c];
  for (int k = 0; k < degree; ++k) {
    for (size_t i = 0; i < m; ++i) {
      const double* a = q.row(i);
      const double* b = q.row((i + 1) % m);
      for (int c = 0; c < d; ++c) t.row(i)[c] = 0.5 * (a[c] + b[c]);
    }
    std::swap(q.v, t.v);
  }
  return q;
}

// Open level with the ends kept (ghost points: degree 2 doubled ends, degree 3 reflected ends).
Poly laneRiesenfeldOpen(const Poly& p, int degree) {
  const size_t n = p.rows();
  const int d = p.d;
  if (degree < 1 || degree > 3)
    throw std::invalid_argument("lane-riesenfeld of degree " + std::to_string(degree) +
                                ": open curves and corners need degree <= 3 (closed curves take "
                                "any degree)");
  const size_t m = degree == 2 ? 2 * n : 2 * n - 1;
  Poly q{d, std::vector<double>(m * d)};
  for (int c = 0; c < d; ++c) {
    q.row(0)[c] = p.row(0)[c];
    q.row(m - 1)[c] = p.row(n - 1)[c];
  }
  for (size_t i = 0; i + 1 < n; ++i) {
    const double* a = p.row(i);
    const double* b = p.row(i + 1);
    for (int c = 0; c < d; ++c) {
      if (degree == 2) {
        q.row(2 * i + 1)[c] = 0.75 * a[c] + 0.25 * b[c];
        q.row(2 * i + 2)[c] = 0.25 * a[c] + 0.75 * b[c];
      } else {
        q.row(2 * i + 1)[c] = 0.5 * (a[c] + b[c]);
      }
    }
  }
  for (size_t i = 1; i + 1 < n; ++i)
    for (int c = 0; c < d; ++c) {
      if (degree == 1) q.row(2 * i)[c] = p.row(i)[c];
      if (degree == 3)
        q.row(2 * i)[c] = 0.125 * p.row(i - 1)[c] + 0.75 * p.row(i)[c] + 0.125 * p.row(i + 1)[c];
    }
  return q;
}

// De Rham corner cutting: two points per edge at ratio and 1 - ratio; open ends kept.
Poly deRham(const Poly& p, double ratio, bool closed) {
  const size_t n = p.rows(), edges = closed ? n : n - 1;
  const int d = p.d;
  const size_t m = closed ? 2 * edges : 2 * edges + 2;
  const size_t first = closed ? 0 : 1;
  Poly q{d, std::vector<double>(m * d)};
  for (size_t i = 0; i < edges; ++i) {
    const double* a = p.row(i);
    const double* b = p.row((i + 1) % n);
    for (int c = 0; c < d; ++c) {
      q.row(first + 2 * i)[c] = (1 - ratio) * a[c] + ratio * b[c];
      q.row(first + 2 * i + 1)[c] = ratio * a[c] + (1 - ratio) * b[c];
    }
  }
  if (!closed)
    for (int c = 0; c < d; ++c) {
      q.row(0)[c] = p.row(0)[c];
      q.row(m - 1)[c] = p.row(n - 1)[c];
    }
  return q;
}

// Four-point: old points kept, one new point per edge; open ends use reflected ghosts.
Poly fourPoint(const Poly& p, double w, bool closed) {
  const size_t n = p.rows(), edges = closed ? n : n - 1;
  const int d = p.d;
  Poly q{d, std::vector<double>((n + edges) * d)};
  std::vector<double> ghost0(d), ghostN(d);
  for (int c = 0; c < d; ++c) {
    ghost0[c] = 2 * p.row(0)[c] - p.row(1)[c];
    ghostN[c] = 2 * p.row(n - 1)[c] - p.row(n - 2)[c];
  }
  // Point i of the extended polygon (i = -1 .. n).
  auto at = [&](int64_t i) -> const double* {
    if (closed) return p.row(static_cast<size_t>((i % int64_t(n) + int64_t(n)) % int64_t(n)));
    if (i < 0) return ghost0.data();
    if (i >= int64_t(n)) return ghostN.data();
    return p.row(static_cast<size_t>(i));
  };
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < d; ++c) q.row(2 * i)[c] = p.row(i)[c];
  for (size_t i = 0; i < edges; ++i) {
    const int64_t k = static_cast<int64_t>(i);
    const double *pm = at(k - 1), *p0 = at(k), *p1 = at(k + 1), *p2 = at(k + 2);
    for (int c = 0; c < d; ++c)
      q.row(2 * i + 1)[c] = -w * (pm[c] + p2[c]) + (0.5 + w) * (p0[c] + p1[c]);
  }
  return q;
}

Poly oneLevel(const Poly& p, CurveScheme s, bool closed, int degree, const CurveOptions& o) {
  if (isSpline(s)) return closed ? laneRiesenfeldClosed(p, degree) : laneRiesenfeldOpen(p, degree);
  if (s == CurveScheme::DeRham) return deRham(p, ratioOf(o), closed);
  return fourPoint(p, tensionOf(o), closed);
}

Poly refine(Poly p, CurveScheme s, bool closed, int degree, int levels, const CurveOptions& o) {
  for (int l = 0; l < levels; ++l) p = oneLevel(p, s, closed, degree, o);
  return p;
}

// Rows after `levels` levels of n rows (for the size check before any allocation).
int64_t rowsAfter(int64_t n, CurveScheme s, bool closed, int degree, int levels) {
  for (int l = 0; l < levels && n <= kMaxCurvePoints; ++l) {
    if (closed) n = 2 * n;
    else if (s == CurveScheme::DeRham || (isSpline(s) && degree == 2)) n = 2 * n;
    else n = 2 * n - 1;
  }
  return n;
}

void checkPoints(const double* points, size_t n, int d) {
  if (d < 1 || n < 2)
    throw std::invalid_argument("points: expected shape (N, d) with N >= 2 and d >= 1");
  for (size_t i = 0; i < n * static_cast<size_t>(d); ++i)
    if (!std::isfinite(points[i]))
      throw std::invalid_argument("points: expected finite coordinates (row " +
                                  std::to_string(i / d) + ")");
}

}  // namespace

CurveScheme curveSchemeFromString(const std::string& w) {
  if (w == "chaikin") return CurveScheme::Chaikin;
  if (w == "de-rham") return CurveScheme::DeRham;
  if (w == "lane-riesenfeld") return CurveScheme::LaneRiesenfeld;
  if (w == "cubic-bspline") return CurveScheme::CubicBSpline;
  if (w == "four-point") return CurveScheme::FourPoint;
  throw std::invalid_argument("scheme: expected one of 'chaikin', 'de-rham', 'lane-riesenfeld', "
                              "'cubic-bspline', 'four-point', got '" + w + "'");
}

std::string toString(CurveScheme s) {
  switch (s) {
    case CurveScheme::Chaikin: return "chaikin";
    case CurveScheme::DeRham: return "de-rham";
    case CurveScheme::LaneRiesenfeld: return "lane-riesenfeld";
    case CurveScheme::CubicBSpline: return "cubic-bspline";
    case CurveScheme::FourPoint: return "four-point";
  }
  return "?";
}

std::vector<double> subdivideCurve(const double* points, size_t n, int d, CurveScheme s,
                                   int levels, const CurveOptions& o) {
  checkPoints(points, n, d);
  if (levels < 0 || levels > kMaxCurveLevels)
    throw std::invalid_argument("levels: expected an integer 0.." +
                                std::to_string(kMaxCurveLevels) + ", got " + std::to_string(levels));
  checkApplicable(s, o);
  const int degree = isSpline(s) ? splineDegree(s, o) : 0;
  if (s == CurveScheme::DeRham && !(ratioOf(o) > 0 && ratioOf(o) < 0.5))
    throw std::invalid_argument("ratio: expected a number in (0, 0.5), got " + std::to_string(ratioOf(o)));
  if (s == CurveScheme::FourPoint && !(tensionOf(o) > -0.5 && tensionOf(o) < 0.5))
    throw std::invalid_argument("tension: expected a number in (-0.5, 0.5), got " +
                                std::to_string(tensionOf(o)));
  if (o.closed && n < 3) throw std::invalid_argument("points: a closed curve needs at least 3 points");
  std::set<int64_t> cs;
  for (const int64_t c : o.corners) {
    if (c < 0 || c >= static_cast<int64_t>(n))
      throw std::invalid_argument("corners: indices must be in 0.." + std::to_string(n - 1) +
                                  ", got " + std::to_string(c));
    cs.insert(c);
  }
  Poly p{d, std::vector<double>(points, points + n * d)};
  auto checkSize = [&](int64_t rows) {
    if (rows > kMaxCurvePoints)
      throw std::invalid_argument("levels: " + std::to_string(levels) + " levels of " +
                                  std::to_string(n) + " points exceed 2^26 output points");
  };
  if (cs.empty()) {
    checkSize(rowsAfter(static_cast<int64_t>(n), s, o.closed, degree, levels));
    return refine(std::move(p), s, o.closed, degree, levels, o).v;
  }

  // Cut at the corners into open pieces (a closed curve is first rotated to start at a corner
  // and repeats it at the end).
  std::vector<int64_t> cuts;
  if (o.closed) {
    const int64_t first = *cs.begin();
    Poly r{d, {}};
    for (int64_t k = 0; k <= static_cast<int64_t>(n); ++k) {
      const double* row = p.row(static_cast<size_t>((first + k) % static_cast<int64_t>(n)));
      r.v.insert(r.v.end(), row, row + d);
    }
    p = std::move(r);
    std::set<int64_t> shifted{static_cast<int64_t>(n)};
    for (const int64_t c : cs) shifted.insert((c - first) % static_cast<int64_t>(n));
    cuts.assign(shifted.begin(), shifted.end());
  } else {
    cs.insert(0);
    cs.insert(static_cast<int64_t>(n) - 1);
    cuts.assign(cs.begin(), cs.end());
  }
  int64_t total = 0;
  for (size_t k = 0; k + 1 < cuts.size() && total <= kMaxCurvePoints; ++k)
    total += rowsAfter(cuts[k + 1] - cuts[k] + 1, s, false, degree, levels);
  checkSize(total);
  Poly out{d, {}};
  for (size_t k = 0; k + 1 < cuts.size(); ++k) {
    Poly piece{d, std::vector<double>(p.row(cuts[k]), p.row(cuts[k + 1]) + d)};
    piece = refine(std::move(piece), s, false, degree, levels, o);
    const size_t skip = out.v.empty() ? 0 : d;  // the joint is the previous piece's end
    out.v.insert(out.v.end(), piece.v.begin() + skip, piece.v.end());
  }
  if (o.closed) out.v.resize(out.v.size() - d);  // the repeated first corner
  return out.v;
}

double cardinalBSpline(int degree, double x) {
  double total = 0.0, binom = 1.0, factorial = 1.0;
  for (int k = 0; k <= degree + 1; ++k) {
    const double t = std::max(x - k, 0.0);
    total += (k % 2 ? -1.0 : 1.0) * binom * std::pow(t, degree);
    binom = binom * (degree + 1 - k) / (k + 1);
  }
  for (int k = 2; k <= degree; ++k) factorial *= k;
  return total / factorial;
}

std::vector<double> curveLimitPoints(const double* points, size_t n, int d, CurveScheme s,
                                     const CurveOptions& o) {
  checkPoints(points, n, d);
  checkApplicable(s, o);
  const std::vector<double> p(points, points + n * d);
  if (s == CurveScheme::FourPoint) return p;
  int degree;
  if (s == CurveScheme::DeRham) {
    if (ratioOf(o) != 0.25)
      throw std::invalid_argument("limit_points: de-rham has a closed-form limit only at ratio "
                                  "0.25 (chaikin)");
    degree = 2;
  } else {
    degree = splineDegree(s, o);
  }
  auto row = [&](size_t i) { return &p[i * d]; };
  std::vector<double> out;
  if (!o.closed) {
    if (degree > 3) throw std::invalid_argument("limit_points: open curves need degree <= 3");
    if (degree == 1) return p;
    out.insert(out.end(), row(0), row(0) + d);
    if (degree == 2)
      for (size_t i = 0; i + 1 < n; ++i)
        for (int c = 0; c < d; ++c) out.push_back(0.5 * (row(i)[c] + row(i + 1)[c]));
    else
      for (size_t i = 1; i + 1 < n; ++i)
        for (int c = 0; c < d; ++c)
          out.push_back((row(i - 1)[c] + 4 * row(i)[c] + row(i + 1)[c]) / 6.0);
    out.insert(out.end(), row(n - 1), row(n - 1) + d);
    return out;
  }
  if (n < 3) throw std::invalid_argument("points: a closed curve needs at least 3 points");
  // S(u) = sum_j p[j] N(u - j); point i is S at u = i + c, the centre of p[i]'s B-spline (odd
  // degree) or the knot after it (even degree: the middle of edge i).
  const int c0 = degree % 2 ? (degree + 1) / 2 : degree / 2 + 1;
  out.assign(n * d, 0.0);
  for (int off = c0 - degree; off <= c0; ++off) {
    const double w = cardinalBSpline(degree, c0 - off);
    if (w == 0.0) continue;
    for (size_t i = 0; i < n; ++i) {
      const int64_t j = ((static_cast<int64_t>(i) + off) % int64_t(n) + int64_t(n)) % int64_t(n);
      for (int c = 0; c < d; ++c) out[i * d + c] += w * row(static_cast<size_t>(j))[c];
    }
  }
  return out;
}

}  // namespace lisse::schemes

#pragma once
/// Measuring and sampling curves: arc length and its inverse, closest points, exact bounding
/// boxes, adaptive flattening and adaptive sampling of any parametric function.
///
/// Every adaptive algorithm here is bounded (depth, iterations, output size) by an argument with
/// a documented default; when a bound is hit it throws std::length_error naming the bound, it
/// never returns a silently coarser answer. Tolerances below what double precision can resolve
/// (kMinRelativeTolerance times the size of the data) are raised to that floor; the result says
/// which tolerance was used so the caller can warn.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "lisse/curves/curve.hpp"

namespace lisse::curves {

/// Relative resolution floor for tolerances: 8 ulps of the data's magnitude.
constexpr double kMinRelativeTolerance = 8 * 2.220446049250313e-16;
/// Default output bound of flatten / sampleAdaptive (points).
constexpr size_t kDefaultMaxPoints = 1000000;

// ------------------------------------------------------------------------------- arc length

/// The arc-length table of a curve: the domain cut into pieces on which 16-point Gauss-Legendre
/// has converged (each piece accepted when it agrees with the sum of its halves to
/// `tolerance` relative to the whole length), with, per piece, the Legendre coefficients of the
/// speed so that partial lengths inside a piece are exact integrals of the same interpolant.
struct ArcLengthTable {
  std::vector<double> edges;       ///< pieces + 1 parameters
  std::vector<double> cumulative;  ///< pieces + 1 lengths from the domain start
  std::vector<double> legendre;    ///< pieces by 16 coefficients of the speed on each piece
  double length() const { return cumulative.back(); }
  /// Arc length from the domain start to parameter t (clamped to the domain).
  double lengthAt(double t) const;
  /// Parameter at arc length s in [0, length()] (Newton on the piece's integral, bisection
  /// safeguard, at most 50 steps).
  double parameterAt(double s) const;
};

/// Throws std::invalid_argument for tolerance <= 0 or NaN; raises it to kMinRelativeTolerance;
/// std::length_error when more than maxPieces pieces would be needed.
ArcLengthTable arcLengthTable(const Curve& c, double tolerance = 1e-13, size_t maxPieces = 1 << 20);

/// Parameters at arc lengths s (N values, each in [0, length] up to 1e-12 relative: outside
/// throws naming s[i]); out N. Parallel for large N.
void arcLengthParameters(const ArcLengthTable& table, const double* s, size_t N, double* out);

// ---------------------------------------------------------------------------- closest point

struct ClosestPoints {
  std::vector<double> t, point, distance, residual;  ///< K, K by dim, K, K
  /// The queries (ascending) whose certification hit its bounds (see closestPoints).
  std::vector<size_t> uncertified;
};

/// The closest points' certificate: no point of the curve is nearer to a query than the
/// distance returned minus kCertifyTolerance (size + distance), size the curve's (the largest
/// |control point - first control point|, rounded up to a power of two).
constexpr double kCertifyTolerance = 1e-12;
/// The certification's bound per query: halvings of the runs, in all. (Each branch also ends
/// by itself, at the parameter's resolution: heavy weights can crowd a piece's points into
/// 1e-12 of its parameter range, and the search goes that deep there.)
constexpr size_t kCertifyHalvings = size_t(1) << 16;

/// Closest points on c to queries q (K by dim), certified: no point of the curve (at a double
/// parameter) is nearer to a query than the distance returned minus kCertifyTolerance (size +
/// distance). The fast path: the `seeds` deepest local minima of the squared distance over
/// samplesPerPiece+1 samples per polynomial piece, each refined by safeguarded Newton on
/// C'(t).(C(t) - q) = 0 (at most `iterations` steps, clamped to the domain); samples are
/// measured only in runs (quarter pieces) whose control-point box is nearer than the nearest
/// sample so far (no farther run can hold the answer). Then branch and bound over those runs
/// proves the answer or finds a nearer one: a run is dropped when the Bernstein coefficients
/// of its squared distance (closest_point_bound.hpp; rational pieces too) show it farther, or
/// when its distance is convex there and the quadratic minorant about its Newton foot point
/// does; else the point where its bound is lowest and Newton (where convex) may lower the
/// answer, and it is halved. At most kCertifyHalvings halvings per query: the queries that
/// reach it (none known) keep the nearest point found and are listed in `uncertified`.
/// residual = |C'.(C - q)| / (|C'| |C - q|) (0 at the domain ends). Parallel over queries;
/// results do not depend on the thread count. NaN queries throw naming points[i]; weights in
/// ratio above kMaxWeightRatio throw naming weights.
ClosestPoints closestPoints(const Curve& c, const double* q, size_t K, int samplesPerPiece = 16,
                            int seeds = 3, int iterations = 30);

/// Refines one foot point from parameter t0 (safeguarded Newton as above): the parameter.
double closestParameterFrom(CurveEvaluator& e, const double* q, double t0, int iterations = 30);

/// Distance of each query q (K by d) to the polyline P (M >= 1 rows of d): out K. Brute force
/// over the segments (O(K M)), parallel over queries; used to measure flattening.
void polylineDistance(const double* q, size_t K, const double* P, size_t M, int d, double* out);

// ------------------------------------------------------------------------------ bounding box

/// Exact axis-aligned box of the curve: lo, hi (dim each) from the end points and the zeros of
/// each coordinate's derivative (numerator for rational pieces), per Bézier piece.
void boundingBox(const Curve& c, double* lo, double* hi);

// ------------------------------------------------------------------------------ flattening

struct Polyline {
  std::vector<double> points;  ///< M by dim
  double tolerance = 0;        ///< the tolerance used (raised to the resolution floor if needed)
};

/// Adaptive flattening of a Bézier curve: recursive halving until each piece's control polygon
/// is within tolerance of its chord (convex hull: the curve is then within tolerance of the
/// polyline). Appends to `out` (without the first point when `skipFirst`). Bounds: maxDepth
/// halvings (std::length_error when a piece is still not flat there) and maxPoints output rows.
void flattenBezier(const Curve& bezier, double tolerance, int maxDepth, size_t maxPoints,
                   bool skipFirst, Polyline& out);

// ------------------------------------------------------------------------ adaptive sampling

/// f(t, n, out): the curve's points at n parameters, out n by dim.
using CurveFunction = std::function<void(const double* t, size_t n, double* out)>;

struct Samples {
  std::vector<double> t, points;  ///< M, M by dim (sorted by t)
  double tolerance = 0;           ///< used (raised to the resolution floor if needed)
};

/// Adaptive sampling of f over [a, b] to a chord tolerance: an interval is accepted when
/// `probes` pseudo-random points inside it (one within 45-55 %, where it is split otherwise) lie
/// within tolerance of its chord. Level by level: f is called once per level with all probes.
/// Deterministic for a given seed. Bounds: maxDepth levels and maxSamples output points
/// (std::length_error naming the bound). The floor of the tolerance is relative to the largest
/// coordinate of the initial samples.
Samples sampleAdaptive(const CurveFunction& f, int dim, double a, double b, double tolerance,
                       uint64_t seed = 0, int initial = 4, int maxDepth = 30, int probes = 3,
                       size_t maxSamples = kDefaultMaxPoints);

}  // namespace lisse::curves

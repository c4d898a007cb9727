#pragma once
/// lisse::schemes curve subdivision: refinement of polylines by the classic stationary schemes,
/// and the exact limit points of the B-spline ones.
///
///   chaikin          corner cutting 1/4 - 3/4; its limit is the uniform quadratic B-spline
///   de-rham          corner cutting at `ratio` in (0, 1/2) (1/4 is Chaikin)
///   lane-riesenfeld  the uniform B-spline of `degree` (1..15): duplicate, then `degree`
///                    averagings of neighbours (Lane & Riesenfeld 1980)
///   cubic-bspline    lane-riesenfeld of degree 3
///   four-point       Dyn-Levin-Gregory, interpolating: new point -w, 1/2 + w, 1/2 + w, -w of
///                    its four neighbours (w = `tension` in (-1/2, 1/2); 1/16: cubic precision)
///
/// Closed polylines wrap around; open ones keep their end points by ghost points (doubled ends
/// for degree 2, reflected ends 2 p0 - p1 for degree 3 and four-point; degree 1 is linear).
/// Open curves and corners need degree <= 3. Corners (point indices) stay sharp: the curve is
/// cut there into open pieces, each refined with its ends kept, and joined again.
/// Points: n by d rows (row-major), any d >= 1. Errors: std::invalid_argument naming the
/// argument (points, levels, degree, ratio, tension, corners, scheme).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace lisse::schemes {

enum class CurveScheme { Chaikin, DeRham, LaneRiesenfeld, CubicBSpline, FourPoint };

/// "chaikin", "de-rham", "lane-riesenfeld", "cubic-bspline", "four-point"; anything else throws
/// std::invalid_argument listing them.
CurveScheme curveSchemeFromString(const std::string& word);
std::string toString(CurveScheme s);

/// degree, ratio and tension left unset are the scheme's own. A value for a scheme that has no
/// such parameter is refused (std::invalid_argument naming it), not ignored: degree only for
/// the B-spline schemes, and for chaikin (2) and cubic-bspline (3) only their own degree;
/// ratio for de-rham only, tension for four-point only.
struct CurveOptions {
  bool closed = false;           ///< the last point joins the first (then n >= 3)
  std::vector<int64_t> corners;  ///< indices in [0, n) that stay sharp (any order, repeats ok)
  std::optional<int> degree;     ///< lane-riesenfeld's (unset: 3); chaikin is 2, cubic-bspline 3
  std::optional<double> ratio;   ///< de-rham's (unset: 1/4)
  std::optional<double> tension; ///< four-point's (unset: 1/16)
};

/// At most this many levels, and at most kMaxCurvePoints points out (checked before allocating).
constexpr int kMaxCurveLevels = 20;
constexpr int64_t kMaxCurvePoints = int64_t(1) << 26;

/// Refines `points` (n by d, n >= 2, finite) `levels` times: returns m by d. Closed: m = n 2^L
/// (no corners); open, per level: degree 2 (chaikin) and de-rham m -> 2 m, degree 1 and 3 and
/// four-point m -> 2 m - 1. The output size is checked against kMaxCurvePoints first.
std::vector<double> subdivideCurve(const double* points, size_t n, int d, CurveScheme scheme,
                                   int levels, const CurveOptions& options = CurveOptions());

/// Exact points of the limit curve of the B-spline schemes, from a control polygon (n by d):
/// odd degree: the limit of every control point (cubic: (p[i-1] + 4 p[i] + p[i+1]) / 6), one per
/// point; even degree: the limit at the knots, i.e. at the edges (chaikin: the edge midpoints),
/// one per edge of a closed polygon, and for an open one its end points around the n - 1 edges.
/// Open curves use subdivideCurve's ghost points, so the ends are the end points (degree <= 3).
/// de-rham only at ratio 1/4 (= chaikin: other ratios have no spline limit); four-point
/// interpolates, so its limit points are the points. Corners are not taken into account.
std::vector<double> curveLimitPoints(const double* points, size_t n, int d, CurveScheme scheme,
                                     const CurveOptions& options = CurveOptions());

/// The uniform B-spline of `degree` with knots 0, 1, ..., degree + 1 at x (closed form).
double cardinalBSpline(int degree, double x);

}  // namespace lisse::schemes

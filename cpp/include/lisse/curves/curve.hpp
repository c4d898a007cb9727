#pragma once
/// One value type for every curve the geometry algorithms take: a B-spline or NURBS curve of any
/// degree and dimension (a Bézier curve is the B-spline on knots 0^(n+1) 1^(n+1)). Holds its own
/// data (copied in), so results can be returned by value and outlive the caller's arrays.
///
/// Invariants (checked by the factories, std::invalid_argument otherwise): dim >= 1,
/// 0 <= degree <= kMaxDegree, points count * dim finite values, knots valid for validateKnots,
/// weights empty (polynomial) or one finite positive value per point.
#include <cstddef>
#include <vector>

#include "lisse/curves/bspline.hpp"

namespace lisse::curves {

struct Curve {
  int degree = 0;
  int dim = 0;
  std::vector<double> points;   ///< count() by dim, row-major
  std::vector<double> weights;  ///< count() values, or empty for a polynomial curve
  std::vector<double> knots;    ///< count() + degree + 1 values

  /// A Bézier curve: ctrl (n+1) by d; weights n+1 values or nullptr.
  static Curve bezier(const double* ctrl, int nPlusOne, int d, const double* weights);
  /// A B-spline: ctrl nCtrl by d, knots nCtrl + degree + 1, weights nCtrl or nullptr.
  static Curve bspline(const double* ctrl, int nCtrl, int d, const double* knots, int degree,
                       const double* weights);
  /// From homogeneous rows (w P, w) when `rational`, else plain points: h is count by dh.
  static Curve fromHomogeneous(const std::vector<double>& h, int dh, std::vector<double> knots,
                               int degree, bool rational);

  int count() const { return static_cast<int>(points.size() / static_cast<size_t>(dim)); }
  bool rational() const { return !weights.empty(); }
  double lo() const { return knots[degree]; }
  double hi() const { return knots[count()]; }
  /// Homogeneous rows (w P, w) (dim + 1 columns) for a rational curve, else the points.
  std::vector<double> homogeneous() const;
  int homogeneousDim() const { return rational() ? dim + 1 : dim; }
  /// The distinct knot values in [lo, hi]: the ends of the polynomial pieces.
  std::vector<double> breaks() const;
  /// Whether the knot vector is 0^(degree+1) 1^(degree+1): a single Bézier piece on [0, 1].
  bool isBezier() const;
};

/// Point and derivative evaluation at one parameter at a time, for the iterative algorithms
/// (Newton steps, quadrature). Keeps the homogeneous points; not thread-safe (scratch inside),
/// make one per thread. Parameters outside the domain continue the end pieces.
class CurveEvaluator {
 public:
  explicit CurveEvaluator(const Curve& c);
  const Curve& curve() const { return *c_; }
  /// out: (order+1) by dim, row k the k-th derivative at u (order <= kMaxDegree).
  void derivatives(double u, int order, double* out);
  /// out: dim values, the point at u.
  void point(double u, double* out);

 private:
  const Curve* c_;
  std::vector<double> h_;
  std::vector<double> ders_, a_;
  int dh_, span_;
};

}  // namespace lisse::curves

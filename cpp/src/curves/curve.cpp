#include "lisse/curves/curve.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "bspline_detail.hpp"

namespace lisse::curves {

namespace {

void checkPoints(const double* p, size_t n, int d) {
  if (d < 1) throw std::invalid_argument("control_points: need at least one coordinate");
  for (size_t i = 0; i < n * static_cast<size_t>(d); ++i)
    if (!std::isfinite(p[i]))
      throw std::invalid_argument("control_points: values must be finite (control_points[" +
                                  std::to_string(i / d) + "])");
}

}  // namespace

Curve Curve::bezier(const double* ctrl, int nPlusOne, int d, const double* w) {
  if (nPlusOne < 1) throw std::invalid_argument("control_points: need at least one point");
  std::vector<double> U(2 * static_cast<size_t>(nPlusOne), 0.0);
  std::fill(U.begin() + nPlusOne, U.end(), 1.0);
  return bspline(ctrl, nPlusOne, d, U.data(), nPlusOne - 1, w);
}

Curve Curve::bspline(const double* ctrl, int nCtrl, int d, const double* knots, int degree,
                     const double* w) {
  validateKnots(knots, nCtrl + degree + 1, nCtrl, degree, "knots");
  checkPoints(ctrl, nCtrl, d);
  detail::checkWeights(w, nCtrl);
  Curve c;
  c.degree = degree;
  c.dim = d;
  c.points.assign(ctrl, ctrl + static_cast<size_t>(nCtrl) * d);
  if (w) c.weights.assign(w, w + nCtrl);
  c.knots.assign(knots, knots + nCtrl + degree + 1);
  return c;
}

Curve Curve::fromHomogeneous(const std::vector<double>& h, int dh, std::vector<double> knots,
                             int degree, bool rational) {
  Curve c;
  c.degree = degree;
  c.dim = rational ? dh - 1 : dh;
  const size_t n = h.size() / dh;
  c.points.resize(n * c.dim);
  if (rational) c.weights.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const double w = rational ? h[i * dh + c.dim] : 1.0;
    for (int k = 0; k < c.dim; ++k) c.points[i * c.dim + k] = h[i * dh + k] / w;
    if (rational) c.weights[i] = w;
  }
  c.knots = std::move(knots);
  return c;
}

std::vector<double> Curve::homogeneous() const {
  int dh = 0;
  return detail::homogeneousPoints(points.data(), count(), dim,
                                   rational() ? weights.data() : nullptr, dh);
}

std::vector<double> Curve::breaks() const {
  std::vector<double> b;
  for (int i = degree; i <= count(); ++i)
    if (b.empty() || knots[i] != b.back()) b.push_back(knots[i]);
  return b;
}

bool Curve::isBezier() const {
  const int n = count();
  if (n != degree + 1) return false;
  for (int i = 0; i <= degree; ++i)
    if (knots[i] != 0.0 || knots[n + i] != 1.0) return false;
  return true;
}

CurveEvaluator::CurveEvaluator(const Curve& c)
    : c_(&c), h_(c.homogeneous()), dh_(c.homogeneousDim()), span_(c.degree) {}

void CurveEvaluator::point(double u, double* out) { derivatives(u, 0, out); }

void CurveEvaluator::derivatives(double u, int order, double* out) {
  const Curve& c = *c_;
  const int p = c.degree, w = p + 1, d = c.dim, dh = dh_;
  const double* U = c.knots.data();
  span_ = findSpan(U, c.count(), p, u, span_);
  ders_.resize(static_cast<size_t>(order + 1) * w);
  if (order == 0)
    basisFunctions(U, p, span_, u, ders_.data());
  else
    basisDerivatives(U, p, span_, u, order, ders_.data());
  a_.assign(static_cast<size_t>(order + 1) * dh, 0.0);
  const double* q = h_.data() + static_cast<size_t>(span_ - p) * dh;
  for (int k = 0; k <= order; ++k)
    for (int j = 0; j <= p; ++j) {
      const double Nj = ders_[k * w + j];
      for (int i = 0; i < dh; ++i) a_[k * dh + i] += Nj * q[j * dh + i];
    }
  if (!c.rational()) {
    std::copy(a_.begin(), a_.end(), out);
    return;
  }
  // Leibniz rule for the quotient of the homogeneous derivatives (Piegl & Tiller A4.2).
  const double w0 = a_[d];
  for (int k = 0; k <= order; ++k) {
    for (int i = 0; i < d; ++i) {
      double v = a_[k * dh + i], binom = 1.0;
      for (int j = 1; j <= k; ++j) {
        binom = binom * (k - j + 1) / j;
        v -= binom * a_[j * dh + d] * out[(k - j) * d + i];
      }
      out[k * d + i] = v / w0;
    }
  }
}

}  // namespace lisse::curves

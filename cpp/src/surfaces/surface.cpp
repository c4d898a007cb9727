#include "lisse/surfaces/surface.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "lisse/curves/bezier.hpp"
#include "lisse/curves/bspline.hpp"

namespace lisse::surfaces {
namespace {

// The default lattice evaluator: lattice points -> parameters -> Surface::evaluate.
class GenericLattice : public LatticeEvaluator {
 public:
  GenericLattice(const Surface& s, int64_t Ru, int64_t Rv) : s_(s), Ru_(Ru), Rv_(Rv) {}
  void evaluate(const int64_t* ij, size_t n, double* out) override {
    const Domain& d = s_.domain();
    uv_.resize(2 * n);
    for (size_t k = 0; k < n; ++k) {
      uv_[2 * k] = Surface::latticeParameter(d.u0, d.u1, ij[2 * k], Ru_);
      uv_[2 * k + 1] = Surface::latticeParameter(d.v0, d.v1, ij[2 * k + 1], Rv_);
    }
    s_.evaluate(uv_.data(), n, out);
  }

 private:
  const Surface& s_;
  int64_t Ru_, Rv_;
  std::vector<double> uv_;
};

}  // namespace

Surface::Surface(Domain domain, int dimension) : domain_(domain), dimension_(dimension) {
  // u1 - u0 finite too: lattice parameters are lo + (hi - lo) * i / R, and an infinite width
  // makes them NaN (a 4 x 4 grid over [-1e308, 1e308] came back as 12 faces of NaN points)
  if (!(std::isfinite(domain.u0) && std::isfinite(domain.u1) && domain.u0 < domain.u1 &&
        std::isfinite(domain.u1 - domain.u0)))
    throw std::invalid_argument("domain_u: expected finite u0 < u1 whose width u1 - u0 is finite");
  if (!(std::isfinite(domain.v0) && std::isfinite(domain.v1) && domain.v0 < domain.v1 &&
        std::isfinite(domain.v1 - domain.v0)))
    throw std::invalid_argument("domain_v: expected finite v0 < v1 whose width v1 - v0 is finite");
  if (dimension < 1) throw std::invalid_argument("dimension: expected >= 1");
}

double Surface::latticeParameter(double lo, double hi, int64_t i, int64_t R) {
  if (i == R) return hi;
  return lo + (hi - lo) * (static_cast<double>(i) / static_cast<double>(R));
}

std::unique_ptr<LatticeEvaluator> Surface::lattice(int64_t Ru, int64_t Rv) const {
  return std::make_unique<GenericLattice>(*this, Ru, Rv);
}

CallbackSurface::CallbackSurface(Domain domain, int dimension, Function f)
    : Surface(domain, dimension), f_(std::move(f)) {
  if (!f_) throw std::invalid_argument("CallbackSurface: no function");
}

void CallbackSurface::evaluate(const double* uv, size_t n, double* out) const {
  if (n == 0) return;
  f_(uv, n, out);
  // The tessellators make meshes of these values, and a Mesh holds finite points only: a NaN
  // (a profile sqrt(z - 0.5) below its zero) came back as a Mesh of NaN vertices, which the
  // Mesh constructor itself refuses, and an inf as a cell refined down to max_cells.
  const size_t d = static_cast<size_t>(dimension());
  for (size_t i = 0; i < n * d; ++i)
    if (!std::isfinite(out[i])) {
      const size_t k = i / d;
      throw std::invalid_argument("surface.evaluate(u, v): a non-finite value (" +
                                  std::to_string(out[i]) + ") at (u, v) = (" +
                                  std::to_string(uv[2 * k]) + ", " +
                                  std::to_string(uv[2 * k + 1]) + ")");
    }
}

BezierTriangleSurface::BezierTriangleSurface(std::vector<double> ctrl, int degree, int d,
                                             std::vector<double> weights)
    : Surface(Domain{}, d), ctrl_(std::move(ctrl)), weights_(std::move(weights)), degree_(degree) {
  if (degree < 0) throw std::invalid_argument("degree: expected >= 0");
  const size_t m = static_cast<size_t>(degree + 1) * (degree + 2) / 2;
  if (ctrl_.size() != m * static_cast<size_t>(d))
    throw std::invalid_argument("control_points: expected (n+1)(n+2)/2 = " + std::to_string(m) +
                                " rows of " + std::to_string(d));
  if (!weights_.empty() && weights_.size() != m)
    throw std::invalid_argument("weights: expected " + std::to_string(m) + " values");
}

void BezierTriangleSurface::evaluate(const double* st, size_t n, double* out) const {
  curves::bezierTriangleEvaluate(ctrl_.data(), degree_, dimension(),
                                 weights_.empty() ? nullptr : weights_.data(), st, n,
                                 curves::Outside::Error, out);
}

std::vector<bool> poleSides(const Surface& s) {
  constexpr int kSamples = 9;
  const Domain& d = s.domain();
  const int dim = s.dimension();
  // Rows 0..35: 9 points along each side; rows 36..39: the corners (u0 v0, u1 v0, u0 v1, u1 v1).
  std::vector<double> uv(2 * (4 * kSamples + 4));
  for (int side = 0; side < 4; ++side)
    for (int k = 0; k < kSamples; ++k) {
      const double f = static_cast<double>(k) / (kSamples - 1);
      double* p = &uv[2 * (side * kSamples + k)];
      if (side < 2) {
        p[0] = side == 0 ? d.u0 : d.u1;
        p[1] = k == kSamples - 1 ? d.v1 : d.v0 + f * (d.v1 - d.v0);
      } else {
        p[0] = k == kSamples - 1 ? d.u1 : d.u0 + f * (d.u1 - d.u0);
        p[1] = side == 2 ? d.v0 : d.v1;
      }
    }
  const double corners[8] = {d.u0, d.v0, d.u1, d.v0, d.u0, d.v1, d.u1, d.v1};
  std::copy(corners, corners + 8, uv.begin() + 2 * 4 * kSamples);
  std::vector<double> P(static_cast<size_t>(4 * kSamples + 4) * dim);
  s.evaluate(uv.data(), 4 * kSamples + 4, P.data());
  // Largest per-coordinate extent of rows [first, first + count).
  auto spread = [&](int first, int count) {
    double worst = 0.0;
    for (int c = 0; c < dim; ++c) {
      double lo = P[first * dim + c], hi = lo;
      for (int r = first; r < first + count; ++r) {
        lo = std::min(lo, P[r * dim + c]);
        hi = std::max(hi, P[r * dim + c]);
      }
      worst = std::max(worst, hi - lo);
    }
    return worst;
  };
  const double cornerSpread = spread(4 * kSamples, 4);
  std::vector<bool> pole(4);
  for (int side = 0; side < 4; ++side) {
    const double along = spread(side * kSamples, kSamples);
    const double scale = std::max({cornerSpread, along, 1.0});
    pole[side] = along <= 1e-12 * scale;
  }
  return pole;
}

}  // namespace lisse::surfaces

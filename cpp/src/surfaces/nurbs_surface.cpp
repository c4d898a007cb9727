// BSplineSurface: evaluate() is lisse::curves::bsplineSurfaceEvaluate; lattice() caches the
// knot span and the basis functions of every lattice line it meets, so the tessellators pay
// only the (pu+1)(pv+1) weighted sum per point. The sum runs in the same order as the curves
// kernel, so a lattice point equals evaluate() at its parameters bit for bit.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "lisse/curves/bspline.hpp"
#include "lisse/surfaces/surface.hpp"

namespace lisse::surfaces {
namespace {

Domain domainOf(const std::vector<double>& KU, int nu, int pu, const std::vector<double>& KV,
                int nv, int pv, bool closedU, bool closedV) {
  if (nu < pu + 1 || nv < pv + 1 || KU.size() != static_cast<size_t>(nu + pu + 1) ||
      KV.size() != static_cast<size_t>(nv + pv + 1) || pu < 0 || pv < 0)
    throw std::invalid_argument("BSplineSurface: knots_u / knots_v do not match the net");
  curves::validateKnots(KU.data(), nu + pu + 1, nu, pu, "knots_u");
  curves::validateKnots(KV.data(), nv + pv + 1, nv, pv, "knots_v");
  return Domain{KU[pu], KU[nu], KV[pv], KV[nv], closedU, closedV};
}

// Lattice lines cached up to this many per direction (2^18 + 1 lines: a few MB); finer lattices
// compute the basis per point.
constexpr int64_t kMaxCachedLines = (int64_t(1) << 18) + 1;

// Span and basis values of the lattice lines of one direction, filled on first use.
struct LineCache {
  const double* knots;
  int nCtrl, degree;
  double lo, hi;
  int64_t R;
  bool dense;
  std::vector<int32_t> span;  // -1: not computed yet
  std::vector<double> basis;  // (R + 1) by (degree + 1)

  LineCache(const std::vector<double>& K, int n, int p, double a, double b, int64_t lines)
      : knots(K.data()), nCtrl(n), degree(p), lo(a), hi(b), R(lines),
        dense(lines + 1 <= kMaxCachedLines) {
    if (dense) {
      span.assign(static_cast<size_t>(R + 1), -1);
      basis.resize(static_cast<size_t>(R + 1) * (p + 1));
    }
  }
  void compute(int64_t i, int32_t& s, double* N) const {
    const double u = Surface::latticeParameter(lo, hi, i, R);
    s = curves::findSpan(knots, nCtrl, degree, u, degree);
    curves::basisFunctions(knots, degree, s, u, N);
  }
  // Fills the lines the batch needs (serially marked, computed in parallel).
  void prepare(const int64_t* ij, size_t n, int axis) {
    if (!dense) return;
    std::vector<int64_t> missing;
    for (size_t k = 0; k < n; ++k) {
      const int64_t i = ij[2 * k + axis];
      if (span[i] == -1) {
        span[i] = -2;  // claimed
        missing.push_back(i);
      }
    }
    tbb::parallel_for(tbb::blocked_range<size_t>(0, missing.size(), 256),
                      [&](const tbb::blocked_range<size_t>& r) {
                        for (size_t k = r.begin(); k < r.end(); ++k) {
                          const int64_t i = missing[k];
                          int32_t s;
                          compute(i, s, &basis[static_cast<size_t>(i) * (degree + 1)]);
                          span[i] = s;
                        }
                      });
  }
};

}  // namespace

BSplineSurface::BSplineSurface(std::vector<double> ctrl, int nu, int nv, int d,
                               std::vector<double> weights, std::vector<double> knotsU, int pu,
                               std::vector<double> knotsV, int pv, bool closedU, bool closedV)
    : Surface(domainOf(knotsU, nu, pu, knotsV, nv, pv, closedU, closedV), d),
      ctrl_(std::move(ctrl)), weights_(std::move(weights)), knotsU_(std::move(knotsU)),
      knotsV_(std::move(knotsV)), nu_(nu), nv_(nv), pu_(pu), pv_(pv) {
  const size_t n = static_cast<size_t>(nu) * nv;
  if (ctrl_.size() != n * d)
    throw std::invalid_argument("control_points: expected nu * nv * d = " +
                                std::to_string(n * d) + " values");
  if (!weights_.empty() && weights_.size() != n)
    throw std::invalid_argument("weights: expected shape (nu, nv) = (" + std::to_string(nu) +
                                ", " + std::to_string(nv) + ")");
  for (size_t i = 0; i < weights_.size(); ++i)
    if (!(weights_[i] > 0) || !std::isfinite(weights_[i]))
      throw std::invalid_argument("weights[" + std::to_string(i) + "] must be finite and > 0");
  const bool r = !weights_.empty();
  const int dh = r ? d + 1 : d;
  homogeneous_.resize(n * dh);
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < d; ++c)
      homogeneous_[i * dh + c] = r ? weights_[i] * ctrl_[i * d + c] : ctrl_[i * d + c];
    if (r) homogeneous_[i * dh + d] = weights_[i];
  }
}

void BSplineSurface::evaluate(const double* uv, size_t n, double* out) const {
  std::vector<double> u(n), v(n);
  for (size_t k = 0; k < n; ++k) {
    u[k] = uv[2 * k];
    v[k] = uv[2 * k + 1];
  }
  curves::bsplineSurfaceEvaluate(ctrl_.data(), nu_, nv_, dimension(),
                                 weights_.empty() ? nullptr : weights_.data(), knotsU_.data(), pu_,
                                 knotsV_.data(), pv_, u.data(), v.data(), n, 0, 0,
                                 curves::Outside::Clamp, out);
}

// Column curves: for lattice line j (v fixed) the nu homogeneous points
// D_j[a] = sum_b N_b(v_j) Pw[a][b], so a point (i, j) is sum_a N_a(u_i) D_j[a], (pu + 1)
// multiply-adds per coordinate. Kept for every line met while (Rv + 1) nu dh <= 2^22 doubles.
constexpr size_t kMaxColumnDoubles = size_t(1) << 22;

class BSplineLattice : public LatticeEvaluator {
 public:
  BSplineLattice(const BSplineSurface& s, int64_t Ru, int64_t Rv)
      : s_(s),
        U_(s.knotsU_, s.nu_, s.pu_, s.domain().u0, s.domain().u1, Ru),
        V_(s.knotsV_, s.nv_, s.pv_, s.domain().v0, s.domain().v1, Rv),
        dh_(s.weights_.empty() ? s.dimension() : s.dimension() + 1),
        columns_(V_.dense && static_cast<size_t>(Rv + 1) * s.nu_ * dh_ <= kMaxColumnDoubles) {
    if (columns_) {
      columnDone_.assign(static_cast<size_t>(Rv + 1), 0);
      // Not zero-filled: a line's curves are written before columnDone_ says they are there.
      column_.reset(new double[static_cast<size_t>(Rv + 1) * s.nu_ * dh_]);
    }
  }

  void evaluate(const int64_t* ij, size_t n, double* out) override {
    U_.prepare(ij, n, 0);
    V_.prepare(ij, n, 1);
    if (columns_) prepareColumns(ij, n);
    const size_t grain = 2048;
    if (n < 2 * grain) {
      run(ij, 0, n, out);
      return;
    }
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, grain),
                      [&](const tbb::blocked_range<size_t>& r) { run(ij, r.begin(), r.end(), out); });
  }

 private:
  // The column curves of the lines the batch meets and that are not known yet.
  void prepareColumns(const int64_t* ij, size_t n) {
    std::vector<int64_t> missing;
    for (size_t k = 0; k < n; ++k) {
      const int64_t j = ij[2 * k + 1];
      if (!columnDone_[j]) columnDone_[j] = 1, missing.push_back(j);
    }
    const int nu = s_.nu_, nv = s_.nv_, pv = s_.pv_, dh = dh_;
    const double* Pw = s_.homogeneous_.data();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, missing.size(), 64),
                      [&](const tbb::blocked_range<size_t>& r) {
                        for (size_t k = r.begin(); k < r.end(); ++k) {
                          const int64_t j = missing[k];
                          const int32_t sv = V_.span[j];
                          const double* Nv = &V_.basis[static_cast<size_t>(j) * (pv + 1)];
                          double* D = &column_[static_cast<size_t>(j) * nu * dh];
                          for (int a = 0; a < nu; ++a) {
                            const double* row = &Pw[(static_cast<size_t>(a) * nv + (sv - pv)) * dh];
                            double* t = D + a * dh;
                            for (int c = 0; c < dh; ++c) t[c] = 0.0;
                            for (int b = 0; b <= pv; ++b)
                              for (int c = 0; c < dh; ++c) t[c] += Nv[b] * row[b * dh + c];
                          }
                        }
                      });
  }

  // Points [b, e): the weighted sum of the (pu+1)(pv+1) homogeneous control points, v inner
  // (the curves kernel's order), through the column curves when they are kept.
  void run(const int64_t* ij, size_t b, size_t e, double* out) const {
    const int pu = s_.pu_, pv = s_.pv_, nu = s_.nu_, nv = s_.nv_, d = s_.dimension(), dh = dh_;
    const bool rational = !s_.weights_.empty();
    const double* Pw = s_.homogeneous_.data();
    double Nu[curves::kMaxDegree + 1], Nv[curves::kMaxDegree + 1], acc[8], tmp[8];
    for (size_t k = b; k < e; ++k) {
      int32_t su, sv;
      const double* bu = line(U_, ij[2 * k], su, Nu);
      for (int c = 0; c < dh; ++c) acc[c] = 0.0;
      if (columns_) {
        const double* D = &column_[(static_cast<size_t>(ij[2 * k + 1]) * nu + (su - pu)) * dh];
        for (int i = 0; i <= pu; ++i)
          for (int c = 0; c < dh; ++c) acc[c] += bu[i] * D[i * dh + c];
      } else {
        const double* bv = line(V_, ij[2 * k + 1], sv, Nv);
        for (int i = 0; i <= pu; ++i) {
          for (int c = 0; c < dh; ++c) tmp[c] = 0.0;
          const double* row = &Pw[(static_cast<size_t>(su - pu + i) * nv + (sv - pv)) * dh];
          for (int j = 0; j <= pv; ++j)
            for (int c = 0; c < dh; ++c) tmp[c] += bv[j] * row[j * dh + c];
          for (int c = 0; c < dh; ++c) acc[c] += bu[i] * tmp[c];
        }
      }
      double* res = out + k * d;
      if (rational)
        for (int c = 0; c < d; ++c) res[c] = acc[c] / acc[d];
      else
        for (int c = 0; c < d; ++c) res[c] = acc[c];
    }
  }
  // The cached basis of line i, or computed into scratch when the lattice is too fine to cache.
  static const double* line(const LineCache& L, int64_t i, int32_t& s, double* scratch) {
    if (L.dense) {
      s = L.span[i];
      return &L.basis[static_cast<size_t>(i) * (L.degree + 1)];
    }
    L.compute(i, s, scratch);
    return scratch;
  }

  const BSplineSurface& s_;
  LineCache U_, V_;
  int dh_;
  bool columns_;
  std::vector<uint8_t> columnDone_;
  std::unique_ptr<double[]> column_;
};

std::unique_ptr<LatticeEvaluator> BSplineSurface::lattice(int64_t Ru, int64_t Rv) const {
  if (dimension() > 7) return Surface::lattice(Ru, Rv);  // beyond the stack scratch
  return std::make_unique<BSplineLattice>(*this, Ru, Rv);
}

}  // namespace lisse::surfaces

#include <algorithm>
#include <vector>

#include "bspline_detail.hpp"
#include "lisse/curves/bspline.hpp"
#include "parallel.hpp"

namespace lisse::curves {

void bsplineSurfaceEvaluate(const double* ctrl, int nu, int nv, int d, const double* weights,
                            const double* KU, int pu, const double* KV, int pv, const double* u,
                            const double* v, size_t N, int du, int dv, Outside o, double* out) {
  validateKnots(KU, nu + pu + 1, nu, pu, "knots_u");
  validateKnots(KV, nv + pv + 1, nv, pv, "knots_v");
  if (d < 1) throw std::invalid_argument("control_points: need at least one coordinate");
  if (du < 0 || dv < 0) throw std::invalid_argument("derivative orders must be >= 0");
  if (weights) {
    detail::checkRationalOrder(du, "du");
    detail::checkRationalOrder(dv, "dv");
  } else {  // zero beyond the degrees
    du = std::min(du, pu + 1);
    dv = std::min(dv, pv + 1);
  }
  detail::checkWeights(weights, static_cast<size_t>(nu) * nv);
  const double ulo = KU[pu], uhi = KU[nu], vlo = KV[pv], vhi = KV[nv];
  checkParameters(u, N, ulo, uhi, o, "u");
  checkParameters(v, N, vlo, vhi, o, "v");
  int dh = 0;
  const std::vector<double> Pw =
      detail::homogeneousPoints(ctrl, static_cast<size_t>(nu) * nv, d, weights, dh);
  const bool r = weights != nullptr;
  std::vector<std::vector<double>> binoms;
  for (int k = 0; k <= std::max(du, dv); ++k) binoms.push_back(detail::binomialRow(k));
  detail::parallelChunks(N, [&](size_t b, size_t e) {
    const int wu = pu + 1, wv = pv + 1;
    std::vector<double> Du(static_cast<size_t>(du + 1) * wu), Dv(static_cast<size_t>(dv + 1) * wv);
    // A[k][l] homogeneous partials (k <= du, l <= dv), S[k][l] rational ones; tmp one row of v.
    std::vector<double> A(static_cast<size_t>(du + 1) * (dv + 1) * dh);
    std::vector<double> S(static_cast<size_t>(du + 1) * (dv + 1) * d), tmp(dh);
    auto a = [&](int k, int l) { return &A[(static_cast<size_t>(k) * (dv + 1) + l) * dh]; };
    auto s = [&](int k, int l) { return &S[(static_cast<size_t>(k) * (dv + 1) + l) * d]; };
    int su = pu, sv = pv;
    for (size_t idx = b; idx < e; ++idx) {
      const double x = applyOutside(u[idx], ulo, uhi, o), y = applyOutside(v[idx], vlo, vhi, o);
      su = findSpan(KU, nu, pu, x, su);
      sv = findSpan(KV, nv, pv, y, sv);
      basisDerivatives(KU, pu, su, x, du, Du.data());
      basisDerivatives(KV, pv, sv, y, dv, Dv.data());
      const int k0 = r ? 0 : du, l0 = r ? 0 : dv;
      for (int k = k0; k <= du; ++k)
        for (int l = l0; l <= dv; ++l) {
          double* acc = a(k, l);
          for (int c = 0; c < dh; ++c) acc[c] = 0.0;
          for (int i = 0; i <= pu; ++i) {
            for (int c = 0; c < dh; ++c) tmp[c] = 0.0;
            const double* row = &Pw[(static_cast<size_t>(su - pu + i) * nv + (sv - pv)) * dh];
            for (int j = 0; j <= pv; ++j) {
              const double Nj = Dv[l * wv + j];
              for (int c = 0; c < dh; ++c) tmp[c] += Nj * row[j * dh + c];
            }
            const double Ni = Du[k * wu + i];
            for (int c = 0; c < dh; ++c) acc[c] += Ni * tmp[c];
          }
        }
      double* res = out + idx * d;
      if (!r) {
        for (int c = 0; c < d; ++c) res[c] = a(du, dv)[c];
        continue;
      }
      const double w00 = a(0, 0)[d];
      for (int k = 0; k <= du; ++k)
        for (int l = 0; l <= dv; ++l)
          for (int c = 0; c < d; ++c) {
            double val = a(k, l)[c];
            for (int j = 1; j <= l; ++j) val -= binoms[l][j] * a(0, j)[d] * s(k, l - j)[c];
            for (int i = 1; i <= k; ++i) {
              val -= binoms[k][i] * a(i, 0)[d] * s(k - i, l)[c];
              double v2 = 0.0;
              for (int j = 1; j <= l; ++j) v2 += binoms[l][j] * a(i, j)[d] * s(k - i, l - j)[c];
              val -= binoms[k][i] * v2;
            }
            s(k, l)[c] = val / w00;
          }
      for (int c = 0; c < d; ++c) res[c] = s(du, dv)[c];
    }
  });
}

}  // namespace lisse::curves

// The range oracles behind one entry point: Moore's natural extension, affine arithmetic, the
// mean-value form (Caprani-Madsen) and the second-order Taylor form, and their intersection.
// The centred forms are evaluated in outward-rounded interval arithmetic on the enclosures of
// interval automatic differentiation (eval_interval_ad.cpp).
#include <algorithm>
#include <cfenv>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "interval_ops.hpp"
#include "lisse/core/interrupt.hpp"
#include "lisse/implicit/eval.hpp"


namespace lisse::implicit {
namespace {

using namespace detail;

inline Iv meet(Iv a, Iv b) { return {std::max(a.lo, b.lo), std::min(a.hi, b.hi)}; }
inline bool finite(Iv a) { return std::isfinite(a.lo) && std::isfinite(a.hi); }

template <bool R>
struct Forms {
  const Tape& tape;
  size_t d;
  // the box centre (a point of the box whatever the rounding) and X - c, rounded outward
  void centre(const double* lo, const double* hi, double* c, Iv* delta) const {
    for (size_t i = 0; i < d; ++i) {
      c[i] = std::min(hi[i], std::max(lo[i], 0.5 * lo[i] + 0.5 * hi[i]));
      if (!std::isfinite(c[i])) c[i] = std::isfinite(lo[i]) ? lo[i] : hi[i];
      delta[i] = {subD<R>(lo[i], c[i]), hi[i] - c[i]};
    }
  }
  Iv add(Iv a, Iv b) const { return {addD<R>(a.lo, b.lo), a.hi + b.hi}; }
  // The requested centred forms of one box; natural = the natural extension from the same pass.
  // flag: the natural extension's IntervalFlag bits.
  void box(const double* lo, const double* hi, bool meanValue, bool taylor, Iv* natural,
           Iv* mv, Iv* ty, uint8_t* choices, uint8_t& flag) const {
    const int order = taylor ? 2 : 1;
    double v[2], g[6], h[18], c[3];
    Iv delta[3];
    flag = 0;
    jet(lo, hi, order, v, g, h, &flag, choices);
    *natural = {v[0], v[1]};
    *mv = *ty = *natural;
    if (flag) return;  // f may be undefined in the box: not continuous there, no centred form
    centre(lo, hi, c, delta);
    double cv[2], cg[6];
    uint8_t cflag = 0;
    jet(c, c, 1, cv, cg, nullptr, &cflag, nullptr);
    const Iv fc{cv[0], cv[1]};
    if (meanValue) {
      Iv s = fc;
      for (size_t i = 0; i < d; ++i) s = add(s, ivMul<R>({g[2 * i], g[2 * i + 1]}, delta[i]));
      if (finite(s)) *mv = meet(s, *natural);
    }
    if (taylor && !cflag) {
      Iv lin = fc;
      for (size_t i = 0; i < d; ++i) lin = add(lin, ivMul<R>({cg[2 * i], cg[2 * i + 1]}, delta[i]));
      Iv diag{0.0, 0.0}, off{0.0, 0.0};
      for (size_t i = 0; i < d; ++i)
        for (size_t j = i; j < d; ++j) {
          const Iv hij{h[2 * (i * d + j)], h[2 * (i * d + j) + 1]};
          if (i == j) diag = add(diag, ivMul<R>(hij, ivSquare<R>(delta[i])));
          else off = add(off, ivMul<R>(hij, ivMul<R>(delta[i], delta[j])));
        }
      const Iv s = add(lin, add({0.5 * diag.lo, 0.5 * diag.hi}, off));  // 1/2 sum_ij, i != j twice
      if (finite(s)) *ty = meet(s, *natural);
    }
  }
  // one box (the rounding mode is already upward here; the call sets and restores the same)
  void jet(const double* lo, const double* hi, int order, double* v, double* g, double* h,
           uint8_t* flag, uint8_t* choices) const {
    evalIntervalDerivatives(tape, lo, hi, 1, order, v, g, h, flag, choices, R);
  }
};

template <bool R>
void encloseImpl(const Tape& tape, const double* lo, const double* hi, size_t n, Oracle oracle,
                 double* outLo, double* outHi, uint8_t* choices, bool rounded, uint8_t* flags) {
  const size_t d = static_cast<size_t>(tape.dims()), m = tape.size();
  if (oracle == Oracle::Interval) {
    evalIntervals(tape, lo, hi, n, outLo, outHi, flags, choices, rounded);
    return;
  }
  if (oracle == Oracle::Affine) {
    evalAffine(tape, lo, hi, n, outLo, outHi, rounded);
    if (choices || flags) {
      std::vector<double> a(n), b(n);
      evalIntervals(tape, lo, hi, n, a.data(), b.data(), flags, choices, rounded);
    }
    return;
  }
  const Forms<R> forms{tape, d};
  const bool mv = oracle == Oracle::MeanValue || oracle == Oracle::Best;
  const bool ty = oracle == Oracle::Taylor || oracle == Oracle::Best;
  std::vector<double> alo, ahi;
  if (oracle == Oracle::Best) {
    alo.resize(n), ahi.resize(n);
    evalAffine(tape, lo, hi, n, alo.data(), ahi.data(), rounded);
  }
  UpwardScope scope(rounded);
  for (size_t p = 0; p < n; ++p) {
    if ((p & 63) == 0) core::pollInterrupt();  // Ctrl-C (the rounding mode is restored)
    Iv nat, a, b;
    uint8_t flag;
    forms.box(lo + p * d, hi + p * d, mv, ty, &nat, &a, &b, choices ? choices + p * m : nullptr,
              flag);
    if (flags) flags[p] = flag;
    Iv r = oracle == Oracle::MeanValue ? a : oracle == Oracle::Taylor ? b : meet(a, b);
    if (oracle == Oracle::Best) r = meet(r, {alo[p], ahi[p]});
    outLo[p] = r.lo, outHi[p] = r.hi;
  }
}

}  // namespace

Oracle oracleFromName(const std::string& name) {
  static const char* names[] = {"interval", "affine", "mean-value", "taylor", "best"};
  for (int i = 0; i < 5; ++i)
    if (name == names[i]) return static_cast<Oracle>(i);
  throw std::invalid_argument("oracle: unknown '" + name +
                              "' (expected interval, affine, mean-value, taylor or best)");
}

void enclose(const Tape& tape, const double* lo, const double* hi, size_t n, Oracle oracle,
             double* outLo, double* outHi, uint8_t* choices, bool rounded, uint8_t* flags) {
  if (rounded) encloseImpl<true>(tape, lo, hi, n, oracle, outLo, outHi, choices, rounded, flags);
  else encloseImpl<false>(tape, lo, hi, n, oracle, outLo, outHi, choices, rounded, flags);
}

}  // namespace lisse::implicit
